// primitives: twenty of the field library's 3D primitives on a grid, each set
// on the floor by its own bounding box and coloured by a palette function.

fn palette(t) {
    rgb(0.5 + 0.45 * cos(6.2831853 * t), 0.5 + 0.45 * cos(6.2831853 * (t + 0.33)), 0.5 + 0.45 * cos(6.2831853 * (t + 0.67)))
}

let shapes = [
    sphere(0.45),
    box3([0.38, 0.38, 0.38]),
    round_box([0.4, 0.4, 0.4], 0.1),
    box_frame([0.38, 0.38, 0.38], 0.04),
    torus(0.35, 0.12),
    capped_torus(120.0, 0.35, 0.1).rotate_x(-90.0),
    link(0.15, 0.25, 0.08),
    capped_cylinder(0.4, 0.32),
    rounded_cylinder(0.28, 0.08, 0.35),
    capped_cone(0.4, 0.42, 0.12),
    round_cone(0.3, 0.12, 0.45),
    hex_prism([0.35, 0.3]),
    tri_prism([0.6, 0.3]),
    octahedron(0.5),
    pyramid(0.9).scale(0.8),
    ellipsoid([0.45, 0.28, 0.35]),
    cut_sphere(0.45, -0.2),
    cut_hollow_sphere(0.45, 0.15, 0.03),
    solid_angle(40.0, 0.55),
    vertical_capsule(0.45, 0.22),
];

let all = [];
for i in 0..shapes.len() {
    let s = shapes[i];
    let x = (i % 5 - 2) * 1.15;
    let z = (i / 5 - 1.5) * 1.15;
    all.push(s.translate(x, -s.bounds_min().y, z).material(#{ color: palette(i / 20.0), specular: 0.5 }));
}

scene(union_all(all) | plane().material(#{ color: rgb(0.85, 0.85, 0.85), specular: 0.05 }))
    .camera(look_at(vec3(0.0, 4.6, -6.2), vec3(0.0, 0.0, 0.2), 40.0))
    .light(sun(vec3(-0.5, 0.9, -0.5)).soft_shadows(14.0))
    .settings(#{ spp: 2 })

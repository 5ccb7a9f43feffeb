// blend: smooth unions melt shapes together and blend their materials. Five
// coloured spheres around a sixth, each joined with a smooth union, and the
// whole blob melted into the floor.

let colors = [rgb(0.9, 0.2, 0.15), rgb(0.95, 0.7, 0.1), rgb(0.2, 0.75, 0.3), rgb(0.15, 0.45, 0.95), rgb(0.7, 0.25, 0.85)];
let blob = sphere(0.75).translate(0.0, 1.0, 0.0).material(#{ color: rgb(0.92, 0.92, 0.92), specular: 0.6 });
for i in 0..5 {
    let a = 6.2831853 * i / 5.0;
    let ball = sphere(0.42)
        .translate(1.05 * cos(a), 1.0 + 0.35 * sin(2.0 * a), 1.05 * sin(a))
        .material(#{ color: colors[i], specular: 0.6, shininess: 64.0 });
    blob = blob.smooth_union(ball, 0.35);
}

let floor = plane().material(#{ color: rgb(0.8, 0.78, 0.74), specular: 0.1 });
let shape = blob.smooth_union(floor, 0.4);

scene(shape)
    .camera(look_at(vec3(0.0, 2.6, -4.2), vec3(0.0, 0.8, 0.0), 42.0))
    .light(sun(vec3(-0.5, 0.9, -0.4)).intensity(1.2).soft_shadows(10.0))
    .light(point_light(vec3(2.5, 2.0, -2.5), 2.0).color(rgb(0.6, 0.7, 1.0)).no_shadows())
    .settings(#{ spp: 2, sky: sky(rgb(0.3, 0.4, 0.6), rgb(0.8, 0.8, 0.85), rgb(0.4, 0.4, 0.4)) })

// showcase: the article's scene — spheres, a box and a ground plane with smooth
// blends, soft shadows, ambient occlusion, reflections and fog.

let ball = sphere(1.0).translate(0.0, 1.0, 0.0);
let cube = round_box(vec3(0.75, 0.75, 0.75), 0.12).rotate_y(30.0).translate(2.1, 0.75, 0.6);
let blob = ball.smooth_union(cube, 0.45).material(#{ color: rgb(0.85, 0.25, 0.08), specular: 0.5 });

let small = sphere(0.45).translate(-1.5, 0.45, -0.9)
    .smooth_union(sphere(0.3).translate(-1.05, 0.3, -1.35), 0.25)
    .material(#{ color: rgb(0.08, 0.3, 0.85), specular: 0.6, shininess: 64.0 });

let chrome = #{ color: rgb(0.9, 0.9, 0.9), specular: 0.9, shininess: 128.0, reflectivity: 0.7 };
let mirror = sphere(0.8).translate(-2.3, 0.8, 1.4).material(chrome);

// one map, two shapes: equal materials share a tag
let green = #{ color: rgb(0.12, 0.6, 0.2) };
let ring = torus(0.6, 0.15).rotate_x(70.0).translate(0.9, 0.6, -1.6).material(green);
let pillar = capped_cylinder(1.2, 0.25).translate(3.4, 1.2, 2.6).material(green);

let floor = #{
    color: rgb(0.75, 0.75, 0.75), specular: 0.05, reflectivity: 0.15,
    pattern: checker(rgb(0.3, 0.3, 0.3), 1.0),
};
let ground = plane().material(floor);

scene(blob | small | mirror | ring | pillar | ground)
    .camera(look_at(vec3(0.5, 2.4, -6.5), vec3(0.3, 0.8, 0.3), 42.0))
    .light(sun(vec3(-0.6, 0.75, -0.35)).intensity(1.6).color(rgb(1.0, 0.93, 0.82)).soft_shadows(12.0))
    .light(point_light(vec3(3.0, 3.0, -3.0), 3.0).color(rgb(1.0, 0.85, 0.6)))
    .settings(#{
        reflections: 2,
        // enough steps for floor rays at the horizon (about 330 at 100 units)
        march: #{ max_steps: 512 },
        fog: fog(rgb(0.62, 0.7, 0.82), 0.012),
        ambient: 0.22,
        sky: sky(rgb(0.18, 0.36, 0.75), rgb(0.62, 0.7, 0.82), rgb(0.3, 0.3, 0.3)),
    })

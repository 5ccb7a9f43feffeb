// mirrors: reflections up to four bounces deep — chrome and coloured glossy
// spheres on a mirror-polished checker floor.

let chrome = #{ color: rgb(0.95, 0.95, 0.95), specular: 1.0, shininess: 256.0, reflectivity: 0.85 };
let balls = [];
for i in 0..3 {
    let x = (i - 1) * 1.5;
    balls.push(sphere(0.6).translate(x, 0.6, 0.0).material(chrome));
}
let colors = [rgb(0.9, 0.2, 0.2), rgb(0.2, 0.8, 0.3), rgb(0.2, 0.4, 0.95), rgb(0.95, 0.75, 0.15)];
for i in 0..4 {
    let x = (i - 1.5) * 1.5;
    balls.push(sphere(0.3).translate(x, 0.3, -1.1).material(#{ color: colors[i], specular: 0.8, shininess: 128.0, reflectivity: 0.25 }));
}
let floor = plane().material(#{
    color: rgb(0.8, 0.8, 0.8), specular: 0.3, reflectivity: 0.4,
    pattern: checker(rgb(0.12, 0.12, 0.14), 0.75),
});

scene(union_all(balls) | floor)
    .camera(look_at(vec3(0.0, 1.5, -5.2), vec3(0.0, 0.45, 0.0), 40.0))
    .light(sun(vec3(-0.4, 0.8, -0.6)).soft_shadows(20.0))
    .light(point_light(vec3(0.0, 3.0, 2.0), 3.0).color(rgb(1.0, 0.8, 0.6)))
    .settings(#{ reflections: 4, spp: 2 })

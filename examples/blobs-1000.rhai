// blobs-1000: a thousand seeded random spheres, seen orthographically. The
// generator is the one the built-in scene uses, so the picture is the same.

let r = rng(1);
let balls = [];
for i in 0..1000 {
    let c = vec3(r.next(), r.next(), r.next()) * 1.6 - 0.8;
    let radius = 0.03 + 0.09 * r.next();
    balls.push(sphere(radius).translate(c));
}

scene(union_all(balls).material(#{ color: rgb(0.8, 0.5, 0.3) }))
    .camera(orthographic(vec3(0.0, 0.0, -2.0), vec3(0.0, 0.0, 0.0), 2.0))
    .light(sun(vec3(-0.5, 0.7, -0.6)))
    .settings(#{ ao: false, reflections: 0 })

// blobs-1000: 1000 seeded random spheres of radius 0.03
// to 0.12 in [-0.8, 0.8]^3, seen orthographically.
let r = rng(1);
let blobs = [];
for i in 0..1000 {
    let c = vec3(r.next(), r.next(), r.next()) * 1.6 - 0.8;
    blobs.push(sphere(0.03 + 0.09 * r.next()).translate(c));
}

scene(union_all(blobs).material(#{ color: rgb(0.8, 0.5, 0.3) }))
    .camera(orthographic([0.0, 0.0, -2.0], [0.0, 0.0, 0.0], 2.0))
    .light(sun(vec3(-0.5, 0.7, -0.6)))
    .settings(#{ ao: false, reflections: 0 })

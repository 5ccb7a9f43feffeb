// materials: the same sphere in six materials — matte, glossy, metallic
// mirror, a checker pattern, a noise pattern, and a soft fBm marble.

let looks = [
    #{ color: rgb(0.8, 0.3, 0.2), specular: 0.0 },
    #{ color: rgb(0.2, 0.5, 0.9), specular: 0.9, shininess: 128.0 },
    #{ color: rgb(0.95, 0.8, 0.5), specular: 1.0, shininess: 200.0, reflectivity: 0.6, metallic: 1.0 },
    #{ color: rgb(0.95, 0.95, 0.95), pattern: checker(rgb(0.1, 0.1, 0.1), 0.25) },
    #{ color: rgb(0.2, 0.6, 0.25), pattern: noise_pattern(rgb(0.9, 0.85, 0.3), perlin(4).frequency(4.0)) },
    #{ color: rgb(0.9, 0.9, 0.88), specular: 0.5, pattern: noise_pattern(rgb(0.3, 0.3, 0.35), perlin(9).frequency(2.5).fbm(4)) },
];
let row = [];
for i in 0..looks.len() {
    let x = (i - 2.5) * 1.1;
    row.push(sphere(0.45).translate(x, 0.45, 0.0).material(looks[i]));
}
let floor = plane().material(#{ color: rgb(0.55, 0.55, 0.58), specular: 0.05 });

scene(union_all(row) | floor)
    .camera(look_at(vec3(0.0, 1.8, -6.2), vec3(0.0, 0.4, 0.0), 36.0))
    .light(sun(vec3(-0.5, 0.8, -0.7)).soft_shadows(12.0))
    .settings(#{ reflections: 2, spp: 2 })

// terrain: a ground plane displaced by planar fBm,
// under a low sun.
let hills = perlin(11).planar().frequency(0.35).fbm(5, 2.0, 0.5);
let rock = #{
    color: rgb(0.45, 0.38, 0.3),
    specular: 0.05,
    pattern: noise_pattern(rgb(0.35, 0.5, 0.25),
                           value_noise(5).frequency(1.5)),
};

scene(plane(0.0).displace(hills, 1.2).material(rock))
    .camera(look_at([0.0, 3.0, -8.0], [0.0, 0.5, 4.0], 50.0))
    .light(sun(vec3(-0.7, 0.35, 0.2)).soft_shadows(8.0))
    .settings(#{
        fog: fog(rgb(0.72, 0.78, 0.88), 0.012),
        // (the fBm divides every step by its bound, 6.25: rays grazing the far
        // ridges need about 700 steps, so 512 left specks of sky there)
        march: #{ max_distance: 80.0, max_steps: 1024 },
        ao: false,
    })

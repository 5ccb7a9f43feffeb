// fractal: a power-8 Mandelbulb. Its distance is an estimate, not a bound, so
// the hit threshold is tighter than usual.

let bulb = mandelbulb(8, 8).material(#{ color: rgb(0.85, 0.7, 0.45), specular: 0.4 });

scene(bulb)
    .camera(look_at(vec3(0.0, 1.3, -2.85), vec3(0.0, 0.0, 0.0), 45.0))
    .light(sun(vec3(-0.5, 0.8, -0.6)).soft_shadows(8.0))
    .settings(#{
        march: #{ hit_epsilon: 0.0005, max_distance: 10.0 },
        sky: rgb(0.08, 0.09, 0.12),
        reflections: 0,
    })

// columns: an infinite grid of columns seen from low
// down: repetition, and glancing rays to the horizon.
let column = capped_cylinder(1.5, 0.3).round(0.05)
    .translate(0.0, 1.5, 0.0);
let columns = column.repeat(vec3(3.0, 0.0, 3.0))
    .material(#{ color: rgb(0.85, 0.8, 0.7) });
let floor = plane(0.0).material(#{
    color: rgb(0.75, 0.75, 0.75),
    specular: 0.05,
    pattern: checker(rgb(0.3, 0.3, 0.3), 1.0),
});

scene(columns | floor)
    .camera(look_at([1.5, 1.2, -1.5], [8.0, 1.5, 20.0], 60.0))
    .light(sun(vec3(-0.4, 0.6, -0.5)))
    .settings(#{
        fog: fog(rgb(0.75, 0.8, 0.9), 0.02),
        march: #{ max_distance: 150.0 },
    })

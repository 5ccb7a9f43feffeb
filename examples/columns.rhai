// columns: an infinite grid of columns — repetition, and many glancing rays
// toward the horizon. The floor comes from a shared file in lib/, below the scene.

import "lib/floor.rhai" as floor;

let column = capped_cylinder(1.5, 0.3).round(0.05).translate(0.0, 1.5, 0.0);
let grid = column.repeat(vec3(3.0, 0.0, 3.0)).material(#{ color: rgb(0.85, 0.8, 0.7) });

scene(grid | floor::ground())
    .camera(look_at(vec3(1.5, 1.2, -1.5), vec3(8.0, 1.5, 20.0), 60.0))
    .light(sun(vec3(-0.4, 0.6, -0.5)))
    .settings(#{
        fog: fog(rgb(0.75, 0.8, 0.9), 0.02),
        march: #{ max_distance: 150.0 },
    })

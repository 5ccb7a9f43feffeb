// sphere: one sphere of radius 1 on the plane y = 0,
// the analytic reference.
let ball = sphere(1.0).translate(0.0, 1.0, 0.0)
    .material(#{ color: rgb(0.9, 0.35, 0.2) });
let floor = plane(0.0).material(#{
    color: rgb(0.75, 0.75, 0.75),
    specular: 0.05,
    pattern: checker(rgb(0.3, 0.3, 0.3), 1.0),
});

scene(ball | floor)
    .camera(look_at([0.0, 1.5, -4.0], [0.0, 1.0, 0.0], 45.0))
    .light(sun(vec3(-0.5, 0.8, -0.4)))

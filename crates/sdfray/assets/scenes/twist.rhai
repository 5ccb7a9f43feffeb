// twist: a box twisted about y. The twist raises the
// Lipschitz bound above 1; every step is divided by it.
let bar = box3(vec3(0.5, 1.5, 0.5)).twist(1.2)
    .translate(0.0, 1.5, 0.0)
    .material(#{ color: rgb(0.7, 0.3, 0.85), specular: 0.5 });
let floor = plane(0.0).material(#{
    color: rgb(0.75, 0.75, 0.75),
    specular: 0.05,
    pattern: checker(rgb(0.3, 0.3, 0.3), 1.0),
});

scene(bar | floor)
    .camera(look_at([0.0, 2.0, -5.0], [0.0, 1.4, 0.0], 45.0))
    .light(sun(vec3(-0.6, 0.7, -0.4)))

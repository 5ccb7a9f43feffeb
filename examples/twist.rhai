// twist: a box twisted about y by 1.2 radians per unit of height. The twist
// raises the box's Lipschitz bound above 1, and the marcher divides its steps
// near the box by it; the union with the floor rescales the box to the floor's
// bound, so the floor is marched in full steps (`sdfray check
// examples/twist.rhai` prints both bounds).

import "lib/floor.rhai" as floor;

let bar = box3(vec3(0.5, 1.5, 0.5)).twist(1.2).translate(0.0, 1.5, 0.0)
    .material(#{ color: rgb(0.7, 0.3, 0.85), specular: 0.5 });

scene(bar | floor::ground())
    .camera(look_at(vec3(0.0, 2.0, -5.0), vec3(0.0, 1.4, 0.0), 45.0))
    .light(sun(vec3(-0.6, 0.7, -0.4)))

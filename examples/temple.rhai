// temple: polar repetition and twists — a ring of fluted columns (built in a
// shared file) around a twisted tower, in the haze of distance fog.

import "lib/temple.rhai" as temple;

let ring = temple::column(2.4, 12).translate(2.2, 0.0, 0.0).repeat_polar(10);
let roof = torus(2.2, 0.18).translate(0.0, 2.5, 0.0);
let stones = (ring | roof).material(temple::MARBLE);

let tower = box3([0.45, 2.2, 0.45]).twist(0.8).translate(0.0, 2.2, 0.0)
    .material(#{ color: rgb(0.8, 0.3, 0.15), specular: 0.5 });
let steps = (cylinder([0.0, 0.0], 3.0) & plane([0.0, 1.0, 0.0], -0.15))
    | (cylinder([0.0, 0.0], 2.6) & plane([0.0, 1.0, 0.0], -0.3));
let ground = (steps.material(temple::MARBLE)) | plane().material(#{ color: rgb(0.55, 0.6, 0.45), specular: 0.02 });

scene(stones | tower | ground)
    .camera(look_at(vec3(0.0, 2.6, -8.0), vec3(0.0, 1.9, 0.0), 45.0))
    .light(sun(vec3(-0.6, 0.7, -0.3)).color(rgb(1.0, 0.92, 0.8)).intensity(1.2).soft_shadows(16.0))
    .settings(#{
        fog: fog(rgb(0.78, 0.8, 0.85), 0.03),
        sky: sky(rgb(0.45, 0.58, 0.8), rgb(0.78, 0.8, 0.85), rgb(0.6, 0.6, 0.6)),
        spp: 2,
    })

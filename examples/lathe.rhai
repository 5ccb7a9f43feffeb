// lathe: 2D shapes made solid — a vase and a chess pawn revolved around the y
// axis, a star and a heart extruded along z.

import "lib/floor.rhai" as floor;

// the vase's profile: a bulb, a neck and a lip, hollowed by onion
let profile = circle(0.55).translate(0.0, 0.7, 0.0)
    .smooth_union(box2([0.22, 0.5]).translate(0.0, 1.4, 0.0), 0.25)
    .smooth_union(box2([0.32, 0.04]).translate(0.0, 1.9, 0.0), 0.08);
// cut the top open: remove everything above y = 1.9
let vase = (profile.revolve().onion(0.03) - plane([0.0, -1.0, 0.0], 1.9)).translate(-1.5, 0.0, 0.6)
    .material(#{ color: rgb(0.2, 0.45, 0.7), specular: 0.8, shininess: 96.0 });

let pawn_profile = circle(0.25).translate(0.0, 1.15, 0.0)
    | uneven_capsule(0.42, 0.12, 0.85).translate(0.0, 0.05, 0.0)
    | box2([0.5, 0.08]).round(0.04).translate(0.0, 0.1, 0.0);
let pawn = pawn_profile.revolve().translate(-0.2, 0.0, 0.9)
    .material(#{ color: rgb(0.1, 0.1, 0.12), specular: 0.9, shininess: 128.0, reflectivity: 0.2 });

let badge = star(0.55, 5, 2.3).extrude(0.12).round(0.03).translate(0.9, 0.8, 0.2)
    .material(#{ color: rgb(0.95, 0.75, 0.15), specular: 0.7 });
let heart = heart(0.8).extrude(0.1).round(0.04).rotate_y(-25.0).translate(2.1, 0.1, 0.9)
    .material(#{ color: rgb(0.85, 0.15, 0.25), specular: 0.6 });

scene(vase | pawn | badge | heart | floor::ground())
    .camera(look_at(vec3(0.2, 1.8, -4.6), vec3(0.2, 0.8, 0.5), 42.0))
    .light(sun(vec3(-0.5, 0.8, -0.6)).soft_shadows(12.0))
    .settings(#{ spp: 2 })

// csg: constructive solid geometry with operators — `&` intersects, `-`
// subtracts, `|` unites — and their rounded and chamfered variants.

import "lib/floor.rhai" as floor;

// the classic: a box rounded by a sphere, drilled along all three axes
let body = round_box([0.75, 0.75, 0.75], 0.05) & sphere(1.0);
let drill = capped_cylinder(1.2, 0.42);
let holes = drill | drill.rotate_x(90.0) | drill.rotate_z(90.0);
let classic = (body - holes).rotate_y(30.0).translate(-1.6, 0.95, 0.0)
    .material(#{ color: rgb(0.85, 0.3, 0.2), specular: 0.5 });

// a hollow sphere (onion) with a slice taken out
let shell = sphere(0.85).onion(0.04) - box3([1.0, 1.0, 1.0]).translate(0.7, 0.7, -0.7);
let hollow = shell.translate(0.9, 0.95, 0.3).material(#{ color: rgb(0.95, 0.8, 0.3), specular: 0.7, shininess: 64.0 });

// filleted and chamfered joints
let slab = box3([0.6, 0.12, 0.6]);
let post = box3([0.15, 0.6, 0.15]).translate(0.0, 0.5, 0.0);
let fillet = slab.round_union(post, 0.15).translate(-0.5, 0.12, -1.7);
let chamfer = slab.chamfer_union(post, 0.15).translate(1.1, 0.12, -1.9);
let joints = (fillet | chamfer).material(#{ color: rgb(0.3, 0.55, 0.85), specular: 0.4 });

scene(classic | hollow | joints | floor::ground())
    .camera(look_at(vec3(0.4, 2.9, -6.0), vec3(0.0, 0.45, -0.4), 42.0))
    .light(sun(vec3(-0.6, 0.8, -0.5)).soft_shadows(14.0))
    .settings(#{ spp: 2 })

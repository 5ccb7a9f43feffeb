// menger: a Menger sponge (four levels of boxes and folds, a true bound) on a
// polished floor, lit from the front left so that the holes show their depth and
// the sponge casts a long shadow.

let sponge = menger(4).rotate_y(35.0).scale(0.9).translate(0.0, 0.9, 0.0)
    .material(#{ color: rgb(0.9, 0.86, 0.78), specular: 0.2 });
let floor = plane().material(#{ color: rgb(0.15, 0.16, 0.2), specular: 0.6, shininess: 96.0, reflectivity: 0.35 });

scene(sponge | floor)
    .camera(look_at(vec3(3.0, 2.3, -4.1), vec3(0.0, 0.6, 0.0), 40.0))
    .light(sun(vec3(-0.3, 0.5, -0.8)).color(rgb(1.0, 0.9, 0.75)).intensity(1.3).soft_shadows(24.0))
    .settings(#{
        ao: ao(6, 0.3, 1.2),
        reflections: 1,
        sky: sky(rgb(0.05, 0.06, 0.1), rgb(0.25, 0.22, 0.25), rgb(0.05, 0.05, 0.06)),
        march: #{ hit_epsilon: 0.0005 },
        spp: 2,
    })

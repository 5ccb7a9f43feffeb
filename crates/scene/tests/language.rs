//! What scripts can say: the language features the scene files rely on.

use glam::{Vec2, Vec3};
use sdfray_render::{Light, Projection, Shadows};
use sdfray_scene::{Content, Options, load_str};
use std::sync::{Arc, Mutex};

fn scene(src: &str) -> sdfray_render::Scene {
    match load_str("t.rhai", src, &Options::default()).unwrap_or_else(|e| panic!("{e}")).content {
        Content::Scene(s) => *s,
        Content::Figure(_) => panic!("a figure"),
    }
}

fn dist(src: &str, p: Vec3) -> f32 {
    scene(src).field.eval_reference(p)
}

#[test]
fn integers_arrays_and_vectors_are_interchangeable_where_it_makes_sense() {
    let a = dist("sphere(1).translate(0, 1, 0)", Vec3::new(0.0, 3.0, 0.0));
    let b = dist("sphere(1.0).translate([0.0, 1.0, 0.0])", Vec3::new(0.0, 3.0, 0.0));
    let c = dist("sphere(1.0).translate(vec3(0, 1, 0))", Vec3::new(0.0, 3.0, 0.0));
    assert!((a - 1.0).abs() < 1e-6 && a == b && b == c);
    // vector arithmetic and fields
    let d = dist(
        "let v = vec3(1, 2, 3) * 2 - vec3(2, 4, 6) + ([0, 0, 0].len() - 3); sphere(1).translate(v.x, v.y, v.z)",
        Vec3::ZERO,
    );
    assert!((d + 1.0).abs() < 1e-6, "{d}");
    let d = dist("let v = vec3(0, 0, 0); v.y = 2.0; sphere(1).translate(-v / 2)", Vec3::new(0.0, -1.0, 0.0));
    assert!((d + 1.0).abs() < 1e-6, "{d}");
    // a component set to a whole number
    let d = dist("let v = vec3(0, 0, 0); v.y = 2; v.z += 1; sphere(1).translate(v)", Vec3::new(0.0, 2.0, 1.0));
    assert!((d + 1.0).abs() < 1e-6, "{d}");
    // a number on either side, each operator, as in a shader: 1 - v is (1, 1, 1) - v
    let d = dist(
        "let v = (1.0 - vec3(1, 2, 3)) + (2 / vec3(1, 2, 4)) * (0.5 + vec3(1.5, 0, 0)) - (3 + vec3(-3, 0, 0)); \
         sphere(1).translate(v.x, v.y, v.z)",
        // (0, -1, -2) + (2, 1, 0.5) * (2, 0.5, 0.5) - (0, 3, 3) = (4, -3.5, -4.75)
        Vec3::new(4.0, -3.5, -4.75),
    );
    assert!((d + 1.0).abs() < 1e-6, "{d}");
    // whole floats where whole numbers are expected
    load_str("t.rhai", "menger(3.0)", &Options::default()).unwrap();
}

#[test]
fn a_2d_shape_moves_by_a_2d_vector() {
    let fig = |src: &str| match load_str("t.rhai", src, &Options::default()).unwrap_or_else(|e| panic!("{e}")).content {
        Content::Figure(f) => f.field,
        Content::Scene(_) => panic!("a scene"),
    };
    let p = Vec3::new(1.0, 0.5, 0.0);
    for src in [
        "circle(1.0).translate([1.0, 0.5])",
        "circle(1.0).translate(vec2(1.0, 0.5))",
        "circle(1.0).translate(1.0, 0.5, 0.0)",
        "circle(1.0).translate([1.0, 0.5, 7.0])",
    ] {
        assert!((fig(src).eval_reference(p) + 1.0).abs() < 1e-6, "{src}");
    }
    // (4, 4) - (0.5, 1.5) * (2, 2) = (3, 1)
    let moved = fig("let v = 4 - vec2(1, 3) / 2 * (1.0 + vec2(1, 1)); circle(1.0).translate(v)");
    assert!((moved.eval_reference(Vec3::new(3.0, 1.0, 0.0)) + 1.0).abs() < 1e-6);
    // and repeats, stretches and scales by one (a scale's z is 1, the others' 0)
    let same = |a: &str, b: &str| {
        let (fa, fb) = (fig(a), fig(b));
        for p in [Vec3::new(0.3, 0.1, 0.0), Vec3::new(2.6, -1.7, 0.0), Vec3::new(-4.1, 3.3, 0.0)] {
            assert!((fa.eval_reference(p) - fb.eval_reference(p)).abs() < 1e-6, "{a} against {b} at {p}");
        }
    };
    same("circle(0.3).repeat([2.0, 3.0])", "circle(0.3).repeat([2.0, 3.0, 0.0])");
    same(
        "circle(0.3).repeat_limited([1.0, 1.0], [2.0, 1.0])",
        "circle(0.3).repeat_limited([1.0, 1.0, 0.0], [2.0, 1.0, 0.0])",
    );
    same("circle(0.3).elongate([1.0, 0.5])", "circle(0.3).elongate([1.0, 0.5, 0.0])");
    same("circle(0.3).scale_xyz([2.0, 0.5])", "circle(0.3).scale_xyz([2.0, 0.5, 1.0])");
    // a 3D shape needs all three
    let e = load_str("t.rhai", "sphere(1.0).translate([1.0, 0.5])", &Options::default()).unwrap_err();
    assert_eq!((e.line, e.col), (1, 13));
    assert!(e.message.contains("translate: a 3D shape needs a vec3 or [x, y, z], got a 2D vector"), "{}", e.message);
    let e = load_str("t.rhai", "sphere(1.0).repeat([1.0, 0.5])", &Options::default()).unwrap_err();
    assert!(e.message.contains("repeat: a 3D shape needs a vec3"), "{}", e.message);
    let e = load_str("t.rhai", "circle(1.0).translate([1.0])", &Options::default()).unwrap_err();
    assert!(e.message.contains("(or, for a 2D shape, a vec2 or [x, y])"), "{}", e.message);
}

#[test]
fn operators_methods_and_functions_are_the_same_operations() {
    let p = Vec3::new(0.3, 0.2, 0.1);
    let a = dist("sphere(1) | box3([2, 0.2, 0.2])", p);
    let b = dist("sphere(1).union(box3([2, 0.2, 0.2]))", p);
    let c = dist("union(sphere(1), box3([2, 0.2, 0.2]))", p);
    assert!(a == b && b == c);
    let i = dist("sphere(1) & box3([2, 0.2, 0.2])", p);
    assert_eq!(i, dist("sphere(1).intersect(box3([2, 0.2, 0.2]))", p));
    let s = dist("sphere(1) - box3([2, 0.2, 0.2])", p);
    assert_eq!(s, dist("sphere(1).subtract(box3([2, 0.2, 0.2]))", p));
}

#[test]
fn loops_functions_and_variables_are_ordinary_rhai() {
    let s = scene(
        "fn post(x) { capped_cylinder(1.0, 0.1).translate(x, 1, 0) }
         let all = [];
         for i in 0..10 { all.push(post(i * 0.5)); }
         let row = union_all(all);
         if row.node_count() > 5 { row } else { sphere(1) }",
    );
    assert_eq!(s.field.node_count(), 21);
}

#[test]
fn equal_materials_share_a_tag_and_register_in_the_scene() {
    let s = scene(
        "let gold = #{ color: rgb(1.0, 0.8, 0.2), specular: 0.9 };
         let a = sphere(1).material(gold);
         let b = box3([1, 1, 1]).translate(3, 0, 0).material(#{ specular: 0.9, color: [1.0, 0.8, 0.2] });
         let c = torus(1, 0.2).translate(-3, 0, 0).material(rgb(0.1, 0.2, 0.3));
         let d = sphere(0.5).translate(0, 3, 0).material(7);
         scene(a | b | c | d).material(7, #{ color: rgb(0.5, 0.5, 0.5), reflectivity: 0.5 })",
    );
    let mut tags: Vec<u32> = s.materials.iter().map(|(t, _)| *t).collect();
    tags.sort();
    assert_eq!(tags, vec![1, 2, 7]);
    assert_eq!(s.material(1).color, Vec3::new(1.0, 0.8, 0.2));
    assert_eq!(s.material(1).specular, 0.9);
    assert_eq!(s.material(2).color, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(s.material(7).reflectivity, 0.5);
    assert_eq!(s.field.tags(), vec![0, 1, 2, 7]);
    // a map only a value left out of the scene carries is not the scene's
    let s = scene(
        "let unused = sphere(1.0).material(rgb(0.1, 0.9, 0.1));\nscene(sphere(1.0).material(rgb(0.9, 0.1, 0.1)))",
    );
    assert_eq!(s.materials.len(), 1);
    assert_eq!(s.materials[0].1.color, Vec3::new(0.9, 0.1, 0.1));
    // a tag set again takes the newest material; a scene value set later does
    // not change the one it came from; and many settings (each a new scene
    // value) are each kept once
    let s = scene(
        "let base = scene(sphere(1.0).material(3) | plane().material(4)).material(3, rgb(1.0, 0.0, 0.0));
         let other = base.material(3, rgb(0.0, 0.0, 1.0));
         let s = base.material(4, rgb(0.0, 1.0, 0.0)).material(3, rgb(0.5, 0.5, 0.5));
         for i in 0..20000 { s = s.material(4, rgb(0.0, (i % 10) / 10.0, 0.0)); }
         s",
    );
    let set: Vec<(u32, Vec3)> = s.materials.iter().map(|(t, m)| (*t, m.color)).collect();
    assert_eq!(set, vec![(3, Vec3::splat(0.5)), (4, Vec3::new(0.0, 0.9, 0.0))]);
    let s = scene(
        "let base = scene(sphere(1.0).material(3)).material(3, rgb(1.0, 0.0, 0.0));\nbase.material(3, rgb(0.0, 0.0, 1.0));\nbase",
    );
    assert_eq!(s.material(3).color, Vec3::X);
    // a tag no part carries is no material of the scene's
    let s = scene("scene(sphere(1.0).material(3)).material(3, rgb(1.0, 0.0, 0.0)).material(99, rgb(0.0, 0.0, 1.0))");
    assert_eq!(s.materials.iter().map(|(t, _)| *t).collect::<Vec<_>>(), vec![3]);
}

#[test]
fn a_bare_shape_gets_the_default_scene_and_the_first_light_replaces_the_sun() {
    let s = scene("sphere(1)");
    assert_eq!(s.lights.len(), 1);
    let s =
        scene("scene(sphere(1)).light(point_light([0, 3, 0], 2.0).no_shadows()).light(sun([0, 1, 0]).hard_shadows())");
    assert_eq!(s.lights.len(), 2);
    assert_eq!(s.lights[0], Light { shadows: Shadows::Off, ..Light::point(Vec3::new(0.0, 3.0, 0.0), 2.0) });
    assert_eq!(s.lights[1].shadows, Shadows::Hard);
    let s = scene("scene(sphere(1)).lights([])");
    assert!(s.lights.is_empty());
}

#[test]
fn cameras_and_every_setting_are_reachable() {
    let s = scene(
        "scene(sphere(1))
            .camera(orthographic([0, 0, -5], [0, 0, 0], 3.0).up([0, 1, 0.1]))
            .settings(#{
                march: #{ hit_epsilon: 0.0001, max_distance: 50, max_steps: 300, method: \"relaxed\", omega: 1.5, step_scale: 0.9 },
                normals: \"central\", normal_epsilon: 0.002, ao: ao(8, 0.4, 0.5), reflections: 3,
                fog: fog(rgb(0.5, 0.5, 0.5), 0.1), sky: rgb(0.1, 0.1, 0.1), ambient: 0.2,
                tonemap: \"reinhard\", exposure: 1.5, spp: 4, shadow_steps: 32,
            })
            .settings(#{ ao: false })",
    );
    assert_eq!(s.camera.projection, Projection::Orthographic { view_height: 3.0 });
    assert_eq!(s.camera.up, Vec3::new(0.0, 1.0, 0.1));
    let st = &s.settings;
    assert_eq!(st.march.method, sdfray_march::Method::Relaxed { omega: 1.5 });
    assert_eq!(
        (st.march.hit_epsilon, st.march.max_distance, st.march.max_steps, st.march.step_scale),
        (0.0001, 50.0, 300, 0.9)
    );
    assert_eq!(st.normals, sdfray_field::GradientMethod::Central);
    assert_eq!(
        (st.normal_epsilon, st.reflections, st.ambient, st.exposure, st.spp, st.shadow_steps),
        (0.002, 3, 0.2, 1.5, 4, 32)
    );
    assert_eq!(st.ao, None, "the second settings call switched AO off and kept the rest");
    assert_eq!(st.fog.map(|f| f.density), Some(0.1));
    assert_eq!(st.sky, sdfray_render::Sky::flat(Vec3::splat(0.1)));
    assert_eq!(st.tonemap, sdfray_render::Tonemap::Reinhard);
}

#[test]
fn a_2d_script_is_a_figure() {
    let l = load_str("t.rhai", "circle(1) | box2([2, 0.1])", &Options::default()).unwrap();
    let f = l.figure().expect("a figure");
    assert_eq!(f.field.dim(), sdfray_field::Dim::D2);
    let v = f.fit(2.0);
    assert_eq!(v.center, Vec2::ZERO);
    assert!(v.height >= 2.0);
    let l = load_str("t.rhai", "figure(circle(1)).view([1, 2], 5)", &Options::default()).unwrap();
    let v = l.figure().unwrap().fit(1.0);
    assert_eq!((v.center, v.height), (Vec2::new(1.0, 2.0), 5.0));
    // a fitted view holds circles beside a ground line (whose box has no end),
    // and one of a small shape far out is grown to the narrowest view there
    let l = load_str("t.rhai", "circle(1).translate([5, 5]) | half_plane([0, 1], 0)", &Options::default()).unwrap();
    let v = l.figure().unwrap().fit(1.0);
    assert!(v.center.y - v.height / 2.0 <= 0.0 && v.center.y + v.height / 2.0 >= 6.0, "{v:?}");
    let l = load_str("t.rhai", "circle(0.5).translate([5000, 0])", &Options::default()).unwrap();
    let f = l.figure().unwrap();
    assert!(f.fit_problem().is_none() && f.fit(1.0).height >= 2.0, "{:?}", f.fit(1.0));
    // and 2D shapes become solids
    let d = dist("circle(0.25).revolve(1.0)", Vec3::new(1.0, 0.0, 0.0));
    assert!((d + 0.25).abs() < 1e-5);
}

#[test]
fn a_file_of_the_other_kind_is_named_as_such() {
    let dir = std::env::temp_dir().join(format!("sdfray-kinds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (flat, solid) = (dir.join("flat.rhai"), dir.join("solid.rhai"));
    std::fs::write(&flat, "circle(1.0)").unwrap();
    std::fs::write(&solid, "sphere(1.0)").unwrap();
    let o = Options::default();
    assert_eq!(sdfray_scene::load_3d(&solid, &o).unwrap().field.dim(), sdfray_field::Dim::D3);
    assert_eq!(sdfray_scene::load_2d(&flat, &o).unwrap().field.dim(), sdfray_field::Dim::D2);
    let e = sdfray_scene::load_3d(&flat, &o).unwrap_err();
    assert!(e.message.starts_with("this script builds a 2D figure; a render needs a 3D scene"), "{e}");
    assert_eq!(e.files, std::slice::from_ref(&flat));
    // (placed where the script ends, with its line)
    assert_eq!((e.line, e.col, e.source_line.as_deref()), (1, 1, Some("circle(1.0)")), "{e}");
    let e = sdfray_scene::load_2d(&solid, &o).unwrap_err();
    assert_eq!(e.message, "this script builds a 3D scene; a figure needs a 2D shape");
    assert_eq!((e.line, e.col), (1, 1), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn print_goes_to_the_callback_and_rng_is_deterministic() {
    let lines = Arc::new(Mutex::new(Vec::new()));
    let sink = lines.clone();
    let opts = Options {
        on_print: Some(Arc::new(move |s: &str| sink.lock().unwrap().push(s.to_string()))),
        ..Options::default()
    };
    load_str(
        "t.rhai",
        "let r = rng(7); print(r.next()); print(rng(7).next()); print(sphere(1)); print(vec3(1, 2, 3)); \
         print(rng(8).next()); print(r.next()); let q = rng(7); for i in 0..100 { print(q.range(-2.0, 3.0)); } sphere(1)",
        &opts,
    )
    .unwrap();
    let l = lines.lock().unwrap();
    // a seed repeats; another seed, or the next draw, does not
    assert_eq!(l[0], l[1]);
    assert_ne!(l[0], l[4], "seeds 7 and 8 gave the same first number");
    assert_ne!(l[0], l[5], "the second draw repeated the first");
    assert_eq!(l[2], "shape(sphere, 3D, 1 node)");
    assert_eq!(l[3], "vec3(1.0, 2.0, 3.0)");
    // range stays in [lo, hi) and spreads over it
    let v: Vec<f64> = l[6..].iter().map(|x| x.parse().unwrap()).collect();
    assert_eq!(v.len(), 100);
    assert!(v.iter().all(|x| (-2.0..3.0).contains(x)), "{v:?}");
    assert!(v.iter().any(|&x| x < -1.0) && v.iter().any(|&x| x > 2.0), "{v:?}");
}

#[test]
fn queries_answer_questions_about_shapes() {
    let s = scene(
        "let s = box3([0.5, 1.5, 0.5]).twist(1.2); if s.lipschitz() > 1.0 && s.dim() == \"3D\" { s } else { sphere(1) }",
    );
    assert!(s.field.lipschitz() > 1.0);
    // a union takes its flattest part's bound; the steepest part's is asked apart
    let s = scene(
        "let u = box3([0.5, 1.5, 0.5]).twist(1.2) | plane([0, 1, 0], 0.0); if u.lipschitz() == 1.0 && u.steepest() > 1.0 { u } else { sphere(1) }",
    );
    assert!(s.field.steepest() > 1.0);
    // exactness in words, the library's own
    let exactness = "[sphere(1), sphere(1) | plane([0, 1, 0], 0.0), sphere(1).twist(1.0), mandelbulb(8, 4)]\
        .map(|s| s.exactness()) == [\"exact\", \"exact outside\", \"bound\", \"estimate\"]";
    let s = scene(&format!("if {exactness} {{ sphere(2) }} else {{ sphere(1) }}"));
    assert!((s.field.eval_reference(Vec3::ZERO) + 2.0).abs() < 1e-5);
    assert_eq!(sdfray_field::Exactness::ExactOutside.name(), "exact outside");
    let s = scene("let s = sphere(1); sphere(s.distance([0, 3, 0])).translate(s.bounds_max())");
    assert!((s.field.eval_reference(Vec3::ONE) + 2.0).abs() < 1e-5);
    // a 2D shape is asked at [x, y] (or a vec3, whose z it ignores); a 3D one is not
    let s = scene("let c = circle(1.0); sphere(c.distance([0.0, 3.0]) + c.distance(vec3(0.0, 3.0, 5.0)))");
    assert!((s.field.eval_reference(Vec3::ZERO) + 4.0).abs() < 1e-5);
    let e = sdfray_scene::load_str("q.rhai", "sphere(1.0).distance([0.0, 3.0])", &Default::default()).unwrap_err();
    assert!(e.message.contains("a 3D shape needs a vec3 or [x, y, z], got a 2D vector"), "{e}");
}

#[test]
fn imports_share_functions_and_exported_constants() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("imports-ok");
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    std::fs::write(dir.join("parts/leg.rhai"), "export const R = 0.1;\nfn leg(h) { capped_cylinder(h, global::R) }")
        .unwrap();
    std::fs::write(dir.join("table.rhai"), "import \"parts/leg.rhai\" as p;\nimport \"parts/leg\" as again;\np::leg(1.0).translate(p::R, 0, 0) | again::leg(2.0)").unwrap();
    let l = sdfray_scene::load(dir.join("table.rhai")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(l.files.len(), 2, "{:?}", l.files);
    assert!(l.files[1].ends_with("parts/leg.rhai"));
}

#[test]
fn an_import_is_relative_to_the_file_that_imports_it() {
    // a library folder whose files import each other by their own names works
    // from any scene above it
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("imports-nested");
    std::fs::create_dir_all(dir.join("scenes/kit/sub")).unwrap();
    std::fs::write(dir.join("scenes/kit/sub/r.rhai"), "export const R = 0.25;").unwrap();
    // (one import at the top, one inside a function that runs later, from the scene)
    std::fs::write(
        dir.join("scenes/kit/ball.rhai"),
        "import \"sub/r\" as r;\nfn ball() { sphere(r::R) | lazy() }\nfn lazy() { import \"sub/r\" as q; sphere(q::R) }",
    )
    .unwrap();
    for (scene, import) in [("scenes/a.rhai", "kit/ball"), ("b.rhai", "scenes/kit/ball")] {
        std::fs::write(dir.join(scene), format!("import \"{import}\" as k;\nk::ball()")).unwrap();
        let l = sdfray_scene::load(dir.join(scene)).unwrap_or_else(|e| panic!("{scene}: {e}"));
        let Content::Scene(s) = l.content else { panic!("{scene}: a figure") };
        assert!((s.field.eval_reference(Vec3::ZERO) + 0.25).abs() < 1e-6, "{scene}");
        assert!(l.files[2].ends_with("kit/sub/r.rhai"), "{scene}: {:?}", l.files);
    }
    // and still not above the scene's own folder
    std::fs::write(dir.join("scenes/kit/up.rhai"), "import \"../a\" as a;\nfn f() { 1 }").unwrap();
    std::fs::write(dir.join("scenes/c.rhai"), "import \"kit/up\" as u;\nsphere(1.0)").unwrap();
    let e = sdfray_scene::load(dir.join("scenes/c.rhai")).unwrap_err();
    assert!(
        e.message.contains(
            "only files in the scene's folder and the folders below it can be imported, by a path without `..`"
        ),
        "{e}"
    );
}

#[test]
fn the_library_types_cross_threads() {
    // (a compile-time check: a server or a render farm shares these across threads)
    fn shared<T: Send + Sync>() {}
    shared::<sdfray_field::Sdf>();
    shared::<sdfray_field::Tape>();
    shared::<sdfray_render::Scene>();
    shared::<sdfray_render::Compiled>();
    shared::<sdfray_render::Frame>();
    shared::<sdfray_scene::Loaded>();
    shared::<sdfray_scene::Options>();
    shared::<sdfray_scene::SceneError>();
}

#[test]
fn numbers_at_the_ends_of_the_f32_range_stay_what_they_say() {
    // a range wider than an f32 reaches still gives numbers inside it, and a
    // vector whose squared length overflows still normalizes
    let src = "let r = rng(1);\nfor i in 0..200 { let v = r.range(-3e38, 3e38); if !(v >= -3e38 && v < 3e38) { throw `${v}`; } }\nlet n = normalize([3e38, 3e38, 0.0]);\nsphere(1.0).translate(n * 2.0)";
    let d = dist(src, Vec3::new(2.0f32.sqrt(), 2.0f32.sqrt(), 0.0));
    assert!((d + 1.0).abs() < 1e-5, "distance {d} at the sphere's centre: normalize gave another direction");
}

/// A loaded script keeps where it gave the scene, its camera, its march
/// settings and each material tag its field carries, in the file (an imported
/// one too) where the call stands (a method at its name); what it never set has
/// no site.
#[test]
fn the_calls_that_gave_each_part_of_a_scene_are_kept() {
    let dir = std::env::temp_dir().join(format!("sdfray-sites-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("lib")).unwrap();
    std::fs::write(dir.join("lib/parts.rhai"), "fn dressed(s) {\n    s.material(9)\n}\nfn apply(f, s) { f.call(s) }\n")
        .unwrap();
    let main = "import \"lib/parts\" as p;\n\
                let ball = p::dressed(sphere(1.0));\n\
                let red = #{ color: rgb(1.0, 0.0, 0.0) };\n\
                let unused = sphere(0.5).material(red).material(7);\n\
                let left = sphere(0.5).translate(-2.0, 0.0, 0.0).material(red);\n\
                scene(ball | left | plane().material(7) | p::apply(|s| s.material(5), sphere(0.2)))\n    \
                    .camera(look_at([0.0, 1.0, -5.0], [0.0, 0.0, 0.0], 40.0))\n    \
                    .settings(#{ march: #{ max_steps: 300 } })\n    \
                    .settings(#{ spp: 2 })\n    \
                    .material(7, rgb(0.0, 1.0, 0.0))\n";
    let file = dir.join("s.rhai");
    std::fs::write(&file, main).unwrap();
    let loaded = sdfray_scene::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let shown = file.display().to_string();
    let at = |s: &Option<sdfray_scene::Site>| s.as_ref().map(|s| (s.file.clone(), s.line, s.col));
    let sites = &loaded.sites;
    assert_eq!(at(&sites.made), Some((shown.clone(), 6, 1)));
    assert_eq!(at(&sites.camera), Some((shown.clone(), 7, 6)));
    // (the settings that set the march, not the later ones)
    assert_eq!(at(&sites.march), Some((shown.clone(), 8, 6)));
    let march = sites.march.as_ref().unwrap();
    assert_eq!(march.source_line.as_deref(), Some("    .settings(#{ march: #{ max_steps: 300 } })"));
    assert_eq!(
        march.show("hello"),
        format!("{shown}:8:6: hello\n 8 |     .settings(#{{ march: #{{ max_steps: 300 }} }})\n   |      ^")
    );
    // the tags of the field's parts, where a shape of the scene took them: 9 in
    // the imported file; the map's on line 5 and 7 on line 6, not on the unused
    // shape of line 4 (which took both first) nor at `scene.material`
    let tags: Vec<(u32, String, usize, usize)> =
        sites.tags.iter().map(|(t, s)| (*t, s.file.clone(), s.line, s.col)).collect();
    let lib = dir.join("lib/parts.rhai").display().to_string();
    // (and 5 where its closure stands in the scene file, not in the module
    // that calls it)
    assert_eq!(
        tags,
        vec![(1, shown.clone(), 5, 50), (5, shown.clone(), 6, 58), (7, shown.clone(), 6, 29), (9, lib, 2, 7)]
    );

    // no part is steep: no site for it; a steep part's is the call that made it
    // steep (not what moved it after)
    assert_eq!(at(&sites.steep), None);
    let steep = "let s = sphere(1.0)\n    .scale_xyz([1.0, 1.0, 0.001])\n    .translate(0.0, 1.0, 0.0);\nscene(s.twist(0.1) | plane())";
    let l = load_str("st.rhai", steep, &Options::default()).unwrap();
    assert_eq!(at(&l.sites.steep), Some(("st.rhai".into(), 2, 6)));
    // a call that hands back the shape it was given made nothing
    let l = load_str(
        "u.rhai",
        "let s = sphere(1.0).scale_xyz([1.0, 1.0, 0.001]);\nscene(union_all([s]) | plane())",
        &Options::default(),
    )
    .unwrap();
    assert_eq!(at(&l.sites.steep), Some(("u.rhai".into(), 1, 21)));

    // a bare shape: made where the script ends, with its default camera there,
    // and no march settings
    let bare = load_str("b.rhai", "let a = 1;\nsphere(1.0) | plane()", &Options::default()).unwrap();
    assert_eq!(at(&bare.sites.made), Some(("b.rhai".into(), 2, 1)));
    assert_eq!((at(&bare.sites.camera), at(&bare.sites.march)), (at(&bare.sites.made), None));
    // a figure: its `figure(..)` call
    let fig = load_str("f.rhai", "let c = circle(1.0);\n  figure(c)", &Options::default()).unwrap();
    assert_eq!(at(&fig.sites.made), Some(("f.rhai".into(), 2, 3)));
    std::fs::remove_dir_all(&dir).ok();
}

/// Colours as pickers give them (sRGB) become linear; a web code too.
#[test]
fn srgb_and_hex_colours_are_made_linear() {
    let color = |expr: &str| scene(&format!("scene(sphere(1.0).material({expr}))")).material(1).color;
    let close = |a: Vec3, b: Vec3| (a - b).abs().max_element() < 1e-4;
    assert!(close(color("srgb(0.5, 0.5, 0.5)"), Vec3::splat(0.21404)), "{}", color("srgb(0.5, 0.5, 0.5)"));
    assert_eq!(color("srgb(1.0, 0.0, 1.0)"), Vec3::new(1.0, 0.0, 1.0));
    assert_eq!(color("hex(\"#FF00ff\")"), Vec3::new(1.0, 0.0, 1.0));
    assert!(close(color("hex(\"#808080\")"), Vec3::splat(0.21586)));
    assert_eq!(color("hex(\"#f0f\")"), color("hex(\"#ff00ff\")"));
    assert!(close(color("hex(\"#e07b39\")"), color("srgb(224.0 / 255.0, 123.0 / 255.0, 57.0 / 255.0)")));
    let err = |expr: &str| {
        load_str("t.rhai", &format!("scene(sphere(1.0).material({expr}))"), &Options::default()).unwrap_err().message
    };
    assert_eq!(err("srgb(1.5, 0.0, 0.0)"), "srgb: each component must be from 0 to 1, got 1.5");
    for bad in ["ff00ff", "#ff00f", "#ggg", "#ff00ff00", "", "#"] {
        assert_eq!(
            err(&format!("hex({bad:?})")),
            format!("hex: the code must be #rrggbb or #rgb in hexadecimal digits, got {bad:?}")
        );
    }
}

/// Many parts blend in a balanced tree of smooth unions: the same field as
/// the pairs nested by hand, and far more parts than a loop's nesting allows.
#[test]
fn smooth_union_all_blends_many_parts_in_a_balanced_tree() {
    let p = Vec3::new(0.3, 0.2, 0.1);
    let all = dist(
        "smooth_union_all([sphere(0.5), sphere(0.4).translate(0.7, 0.0, 0.0), sphere(0.3).translate(0.0, 0.6, 0.0)], 0.2)",
        p,
    );
    let by_hand = dist(
        "sphere(0.5).smooth_union(sphere(0.4).translate(0.7, 0.0, 0.0).smooth_union(sphere(0.3).translate(0.0, 0.6, 0.0), 0.2), 0.2)",
        p,
    );
    assert_eq!(all, by_hand);
    assert_eq!(dist("smooth_union_all([sphere(0.5)], 0.2)", p), dist("sphere(0.5)", p));
    // 5000 parts: a loop of smooth_union would nest 5000 levels, past the limit
    let many = "let parts = [];\nfor i in 0..5000 { parts.push(sphere(0.05).translate(i * 0.01, 0.0, 0.0)); }\nsmooth_union_all(parts, 0.02)";
    assert!(dist(many, Vec3::new(10.0, 1.0, 0.0)) > 0.9);
    let e = load_str("t.rhai", "smooth_union_all([], 0.2)", &Options::default()).unwrap_err();
    assert!(e.message.contains("at least one shape"), "{}", e.message);
    // the blend radius is checked however many shapes there are
    for src in ["smooth_union_all([sphere(0.5)], -1.0)", "smooth_union_all([sphere(0.5), sphere(0.4)], 0.0)"] {
        let e = load_str("t.rhai", src, &Options::default()).unwrap_err();
        assert!(e.message.contains("k must be positive"), "{src}: {}", e.message);
    }
}

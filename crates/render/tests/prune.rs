//! Interval culling and tape pruning change the work, not the image: on every
//! standard scene the pruned tracer hits the same pixels (≥ 99.9%) at the same
//! depth (within 1e-3) as the plain tracer, and with fewer evaluations on the
//! scenes with many primitives.

use sdfray_render::{Mode, RenderOptions, render, scenes};

fn depth(name: &str, prune: bool, w: u32, h: u32) -> (Vec<f32>, u64) {
    let c = scenes::by_name(name).expect("standard scene").compile().expect("compiles");
    let o = RenderOptions { mode: Mode::Depth, aovs: true, prune, ..RenderOptions::new(w, h) };
    let f = render(&c, &o, &|_, _| {}).expect("renders");
    (f.depth, f.stats.evals)
}

#[test]
fn pruned_tracing_matches_plain_tracing_on_every_standard_scene() {
    for (name, _) in scenes::SCENES {
        // large enough that a one-pixel line across the image (say at the horizon)
        // is more than 0.1% of it
        let (w, h) = (256, 256);
        let (plain, _) = depth(name, false, w, h);
        let (pruned, _) = depth(name, true, w, h);
        let n = plain.len();
        let mut same_mask = 0;
        let mut worst = 0.0f32;
        for (a, b) in plain.iter().zip(&pruned) {
            if a.is_finite() == b.is_finite() {
                same_mask += 1;
                if a.is_finite() {
                    worst = worst.max((a - b).abs());
                }
            }
        }
        assert!(same_mask as f64 >= 0.999 * n as f64, "{name}: hit masks differ on {} of {n} pixels", n - same_mask);
        assert!(worst <= 1e-3, "{name}: depth differs by {worst}");
    }
}

#[test]
fn pruning_cuts_the_work_on_many_primitives() {
    let (_, plain) = depth("blobs-1000", false, 192, 192);
    let (_, pruned) = depth("blobs-1000", true, 192, 192);
    // (an evaluation of a pruned tape counts one, as of the full tape, however
    // much shorter the tape: so these counts compare samples taken, and pruning
    // takes fewer by starting rays at the first cell that may hold surface;
    // measured: about 0.6, and a subdivision that stops early lands near 0.9)
    assert!((pruned as f64) < 0.75 * plain as f64, "pruned {pruned} evaluations, plain {plain}");
}

#[test]
fn pruned_tracing_matches_plain_tracing_through_blends() {
    // 300 spheres in a balanced tree of blends: the same hits at the same depths
    // as the plain tracer (each blend bounded at its sides' corners, and a side
    // far enough above its neighbours dropped)
    let c = scenes::blobs_blended(300, 2, 0.05).compile().expect("compiles");
    let run = |prune| {
        let o = RenderOptions { mode: Mode::Depth, aovs: true, prune, ..RenderOptions::new(96, 96) };
        render(&c, &o, &|_, _| {}).expect("renders")
    };
    let (plain, pruned) = (run(false), run(true));
    let same = plain.depth.iter().zip(&pruned.depth).filter(|(a, b)| a.is_finite() == b.is_finite()).count();
    assert!(same as f64 >= 0.999 * plain.depth.len() as f64, "hit masks differ on {} pixels", plain.depth.len() - same);
    let worst = plain
        .depth
        .iter()
        .zip(&pruned.depth)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    assert!(worst <= 1e-3, "depth differs by {worst}");
    // (evaluations count samples, whatever the tape's length: culling takes fewer
    // by starting rays where a cell may hold surface, measured 0.74 of the plain
    // tracer's; what pruning saves through the blends, the tapes' length, is
    // tested in the field crate and measured by `sdfray bench --cull`)
    assert!(
        (pruned.stats.evals as f64) < 0.85 * plain.stats.evals as f64,
        "{} against {}",
        pruned.stats.evals,
        plain.stats.evals
    );
}

#[test]
fn an_eye_touching_a_surface_does_not_recurse_forever() {
    use glam::Vec3;
    use sdfray_field::{Sdf, sphere};
    use sdfray_render::{Camera, Scene};
    // a long tape that does not prune near the eye, and an eye 3 mm from the surface:
    // the cell at the eye stays deeper than wide however thin it gets
    let mut s: Sdf = sphere(1.0);
    for i in 0..20 {
        let c = Vec3::new((i % 5) as f32 - 2.0, 0.8, (i / 5) as f32);
        s = s.smooth_union(&sphere(0.3).translate(c), 0.3);
    }
    let scene = Scene::new(s).with_camera(Camera::look_at(Vec3::new(0.0, 0.0, -1.003), Vec3::ZERO, 40.0));
    let c = scene.compile().expect("compiles");
    for prune in [true, false] {
        let o = RenderOptions { mode: Mode::Depth, prune, ..RenderOptions::new(48, 48) };
        let f = render(&c, &o, &|_, _| {}).expect("renders");
        assert!(f.stats.hits > 0);
    }
}

#[test]
fn pruning_cuts_the_secondary_work_of_the_showcase() {
    // shadow and reflection rays stop at their bundle's clear tail, jump the clear
    // stretches before it and step past the shapes their tapes drop (that they give nearly the same colours is
    // tested in the crate, on the same primary hits)
    let c = scenes::by_name("showcase").expect("standard scene").compile().expect("compiles");
    let shaded =
        |prune| render(&c, &RenderOptions { prune, ..RenderOptions::new(96, 64) }, &|_, _| {}).expect("renders");
    let (plain, pruned) = (shaded(false), shaded(true));
    // measured: 0.70 of the plain evaluations at this size (0.57 at 1024×1024)
    assert!(
        (pruned.stats.evals as f64) < 0.8 * plain.stats.evals as f64,
        "{} of {}",
        pruned.stats.evals,
        plain.stats.evals
    );
}

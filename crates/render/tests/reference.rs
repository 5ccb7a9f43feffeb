//! Reference images of every standard scene, rendered through the public API at
//! 96×54 and 1 sample per pixel, compared with the committed PNGs in
//! `tests/reference/NAME.png`; plus determinism (two renders are identical) and
//! thread-count independence (1 and 2 rayon threads give the same image).
//!
//! A render matches its reference when the mean absolute difference per channel
//! is at most 1.5/255 and at most 0.5% of the pixels differ by more than 8/255 in
//! any channel: loose enough for last-bit differences of the platform's `powf`,
//! `exp` and `tan`, tight enough to catch any change a person could see.
//!
//! After an intended change to the renderer or a scene, regenerate the references
//! and look at them before committing:
//!
//! ```text
//! SDFRAY_BLESS=1 cargo test --release -p sdfray-render --test reference
//! ```
//!
//! A failing comparison writes the render beside the test's scratch files
//! (`target/tmp/reference-NAME.actual.png`) for inspection.

use sdfray_render::{Frame, RenderOptions, decode_png, display_rgb8, encode_png, render, scenes};
use std::path::PathBuf;

const W: u32 = 96;
const H: u32 = 54;

fn reference_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests").join("reference").join(format!("{name}.png"))
}

/// `SDFRAY_BLESS=1` rewrites the reference files instead of checking them;
/// under CI it is refused, so a CI run always compares.
fn bless() -> bool {
    let on = std::env::var_os("SDFRAY_BLESS").is_some_and(|v| v == "1");
    assert!(!(on && std::env::var_os("CI").is_some()), "SDFRAY_BLESS=1 under CI: the references would not be checked");
    on
}

/// Render a standard scene at 1 spp: the frame and its display RGB8 bytes.
fn render_scene(name: &str) -> (Frame, Vec<u8>) {
    let mut scene = scenes::by_name(name).unwrap_or_else(|| panic!("{name} is a standard scene"));
    scene.settings.spp = 1;
    let c = scene.compile().unwrap_or_else(|e| panic!("{name} compiles: {e}"));
    let f = render(&c, &RenderOptions::new(W, H), &|_, _| {}).unwrap_or_else(|e| panic!("{name} renders: {e}"));
    let rgb = display_rgb8(&f, &c.scene().settings);
    (f, rgb)
}

/// (mean absolute difference per channel, in 1/255; fraction of pixels off by more than 8/255).
fn difference(a: &[u8], b: &[u8]) -> (f64, f64) {
    assert_eq!(a.len(), b.len());
    let total: u64 = a.iter().zip(b).map(|(x, y)| x.abs_diff(*y) as u64).sum();
    let off =
        a.chunks(3).zip(b.chunks(3)).filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| x.abs_diff(*y) > 8)).count();
    (total as f64 / a.len() as f64, off as f64 / (a.len() / 3) as f64)
}

#[test]
fn every_standard_scene_matches_its_reference() {
    assert_eq!(scenes::SCENES.len(), 7, "the issue names seven standard scenes");
    let mut failures = Vec::new();
    for (name, _) in scenes::SCENES {
        let (_, rgb) = render_scene(name);
        let path = reference_path(name);
        if bless() {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, encode_png(W, H, &rgb).unwrap()).unwrap();
            eprintln!("blessed {}", path.display());
            continue;
        }
        let bytes = std::fs::read(&path).unwrap_or_else(|e| {
            panic!(
                "{}: {e}; run `SDFRAY_BLESS=1 cargo test --release -p sdfray-render --test reference`",
                path.display()
            )
        });
        let (w, h, want) = decode_png(&bytes).unwrap();
        assert_eq!((w, h), (W, H), "{name}: the reference has another size");
        let (mean, off) = difference(&rgb, &want);
        eprintln!("{name}: mean |diff| {mean:.3}/255, {:.2}% of pixels off by > 8/255", off * 100.0);
        if mean > 1.5 || off > 0.005 {
            let actual = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("reference-{name}.actual.png"));
            std::fs::write(&actual, encode_png(W, H, &rgb).unwrap()).unwrap();
            failures.push(format!(
                "{name}: mean |diff| {mean:.3}/255, {:.2}% of pixels off by > 8/255 (render written to {})",
                off * 100.0,
                actual.display()
            ));
        }
    }
    assert!(failures.is_empty(), "renders differ from their references:\n{}", failures.join("\n"));
}

#[test]
fn the_references_cover_exactly_the_standard_scenes() {
    if bless() {
        return;
    }
    let dir = reference_path("x").parent().unwrap().to_path_buf();
    let mut found: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".png"))
        .collect();
    found.sort();
    let mut want: Vec<String> = scenes::SCENES.iter().map(|(n, _)| format!("{n}.png")).collect();
    want.sort();
    assert_eq!(found, want, "stale or missing reference images in {}", dir.display());
}

#[test]
fn every_standard_scene_is_a_sane_picture() {
    // Independent of the references: no NaN or negative radiance, and neither
    // black nor blown out where the rays hit something, nor everywhere.
    for (name, _) in scenes::SCENES {
        let mut scene = scenes::by_name(name).unwrap();
        scene.settings.spp = 1;
        let c = scene.compile().unwrap();
        let f = render(&c, &RenderOptions { aovs: true, ..RenderOptions::new(W, H) }, &|_, _| {}).unwrap();
        let rgb = display_rgb8(&f, &c.scene().settings);
        let n = (W * H) as usize;
        for (i, col) in f.color.iter().enumerate() {
            assert!(col.is_finite() && col.min_element() >= 0.0, "{name}: pixel {i} has radiance {col:?}");
        }
        let hit: Vec<usize> = (0..n).filter(|&i| f.depth[i].is_finite()).collect();
        assert!(hit.len() * 10 >= n, "{name}: only {} of {n} pixels hit anything", hit.len());
        let lum = |i: usize| (rgb[3 * i] as f64 + rgb[3 * i + 1] as f64 + rgb[3 * i + 2] as f64) / 3.0;
        let mean_hit = hit.iter().map(|&i| lum(i)).sum::<f64>() / hit.len() as f64;
        let mean_all = (0..n).map(lum).sum::<f64>() / n as f64;
        eprintln!("{name}: {} hits, mean display value {mean_hit:.1} on hits, {mean_all:.1} overall", hit.len());
        assert!(
            (40.0..=235.0).contains(&mean_hit),
            "{name}: surfaces are too dark or blown out (mean {mean_hit:.1}/255)"
        );
        assert!(
            (20.0..=240.0).contains(&mean_all),
            "{name}: the picture is too dark or blown out (mean {mean_all:.1}/255)"
        );
        // not a flat picture: some contrast among the surfaces
        let var = hit.iter().map(|&i| (lum(i) - mean_hit).powi(2)).sum::<f64>() / hit.len() as f64;
        assert!(var.sqrt() > 5.0, "{name}: surfaces are flat (std dev {:.1})", var.sqrt());
        // the steps statistics agree with the AOV
        assert_eq!(f.stats.rays, n as u64, "{name}: one primary ray per pixel at 1 spp");
        assert_eq!(f.stats.hits, hit.len() as u64, "{name}: hits in the stats vs the depth AOV");
        assert_eq!(f.stats.max_steps, *f.steps.iter().max().unwrap(), "{name}: max steps vs the steps AOV");
    }
}

fn same_pixels(a: &Frame, b: &Frame) -> bool {
    a.color.len() == b.color.len()
        && a.color.iter().zip(&b.color).all(|(x, y)| x.to_array().map(f32::to_bits) == y.to_array().map(f32::to_bits))
}

#[test]
fn renders_are_deterministic_and_independent_of_the_thread_count() {
    let pool = |n: usize| rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("a thread pool");
    let (one, two) = (pool(1), pool(2));
    for (name, _) in scenes::SCENES {
        let (a, rgb_a) = render_scene(name);
        let (b, rgb_b) = render_scene(name);
        assert!(same_pixels(&a, &b), "{name}: two renders differ");
        assert_eq!(rgb_a, rgb_b, "{name}: two renders differ");
        let (s1, s2) = (a.stats, b.stats);
        assert_eq!(
            (s1.rays, s1.hits, s1.steps, s1.max_steps, s1.secondary_rays, s1.evals),
            (s2.rays, s2.hits, s2.steps, s2.max_steps, s2.secondary_rays, s2.evals),
            "{name}: two renders count differently"
        );
        let (f1, _) = one.install(|| render_scene(name));
        let (f2, _) = two.install(|| render_scene(name));
        assert!(same_pixels(&a, &f1), "{name}: one thread renders another image");
        assert!(same_pixels(&a, &f2), "{name}: two threads render another image");
        assert_eq!(f1.stats.evals, f2.stats.evals, "{name}: the thread count changes the work");
    }
}

#[test]
fn a_shaded_multisample_render_is_deterministic_too() {
    // more than one sample per pixel goes through the stratified jitter
    let mut scene = scenes::by_name("showcase").unwrap();
    scene.settings.spp = 4;
    let c = scene.compile().unwrap();
    let o = RenderOptions::new(40, 24);
    let a = render(&c, &o, &|_, _| {}).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let b = pool.install(|| render(&c, &o, &|_, _| {})).unwrap();
    assert_eq!(a.stats.rays, 40 * 24 * 4);
    assert!(same_pixels(&a, &b), "a 4-spp render depends on the thread count");
}

//! Patterns are filtered over each sample's pixel footprint: a checker floor and
//! a noise floor running to the horizon, at one sample per pixel, against the
//! same floors supersampled 64 times (each sample's footprint an eighth of a
//! pixel, so the reference is all but unfiltered).
//!
//! Unfiltered, a pixel near the horizon covers many cells but takes the colour
//! of the one its centre ray hits: moiré, far from the reference. Filtered, it
//! takes the cells' average over its footprint (the noise: its octaves finer
//! than the footprint left out), as the supersampled reference does.

use glam::Vec3;
use sdfray_render::{Camera, Material, Pattern, RenderOptions, Scene, render};

const W: u32 = 64;
const H: u32 = 48;

fn checker() -> Pattern {
    Pattern::Checker { other: Vec3::ZERO, scale: 1.0 }
}

/// Four octaves of Perlin noise, the finest a tenth of a unit across.
fn noise() -> Pattern {
    Pattern::Noise { other: Vec3::ZERO, noise: sdfray_field::Noise::perlin(3).frequency(1.25).fbm(4, 2.0, 0.6) }
}

/// A floor of `pattern` under a camera looking at its horizon, lit by ambient
/// light alone (so the image is the albedo times a constant).
fn floor(pattern: Pattern, camera: Camera, spp: u32) -> Vec<f32> {
    let mut scene = Scene::new(sdfray_field::plane(Vec3::Y, 0.0).tag(1));
    scene.materials =
        vec![(1, Material { color: Vec3::ONE, specular: 0.0, diffuse: 0.0, pattern, ..Material::default() })];
    scene.lights.clear();
    scene.camera = camera;
    scene.settings.ambient = 1.0;
    scene.settings.ao = None;
    scene.settings.fog = None;
    scene.settings.spp = spp;
    scene.settings.march.max_distance = 200.0;
    scene.settings.march.max_steps = 2048;
    let c = scene.compile().unwrap();
    let frame = render(&c, &RenderOptions::new(W, H), &|_, _| {}).unwrap();
    frame.color.iter().map(|p| p.x).collect()
}

/// Mean absolute difference over the pixels of `rows` (all of them floor).
fn error(a: &[f32], b: &[f32], rows: std::ops::Range<u32>) -> f32 {
    let px: Vec<usize> = rows.flat_map(|y| (0..W).map(move |x| (y * W + x) as usize)).collect();
    px.iter().map(|&i| (a[i] - b[i]).abs()).sum::<f32>() / px.len() as f32
}

fn cameras() -> [(&'static str, Camera); 2] {
    [
        ("perspective", Camera::look_at(Vec3::new(0.3, 1.0, -4.0), Vec3::new(0.0, 0.6, 30.0), 50.0)),
        ("orthographic", Camera::orthographic(Vec3::new(0.3, 3.0, -4.0), Vec3::new(0.0, 0.0, 30.0), 4.0)),
    ]
}

#[test]
fn a_checker_floor_at_one_sample_matches_its_supersampled_self() {
    for (name, camera) in cameras() {
        let (one, truth) = (floor(checker(), camera, 1), floor(checker(), camera, 64));
        // (the rows of the floor: the lower half and a little more, up to the horizon)
        let far = error(&one, &truth, H / 2..H * 3 / 4);
        let near = error(&one, &truth, H * 3 / 4..H);
        // (point-sampled, as before the filter: far 0.077 and 0.069, near 0.018 and
        // 0.040; filtered: far 0.011 and 0.003, near 0.002 and 0.003)
        assert!(far < 0.025, "{name}: far rows off by {far} on average");
        assert!(near < 0.01, "{name}: near rows off by {near} on average");
    }
}

#[test]
fn a_noise_floor_at_one_sample_comes_near_its_supersampled_self() {
    // (fading octaves is an approximation, not the exact average the checker's
    // filter is: the far rows lose their fine octaves' contrast, as the
    // supersampled floor does, but not exactly as much)
    for (name, camera) in cameras() {
        let (one, truth) = (floor(noise(), camera, 1), floor(noise(), camera, 64));
        let far = error(&one, &truth, H / 2..H * 3 / 4);
        let near = error(&one, &truth, H * 3 / 4..H);
        // (point-sampled, as before the fading: far 0.0049 and 0.0048, near 0.0011
        // and 0.0048; faded: far 0.0019 and 0.0036, near 0.0010 and 0.0037; faded
        // by the footprint's widest side instead of the geometric mean of its
        // two widest, far 0.0023 and 0.0044)
        let (far_max, near_max) = if name == "perspective" { (0.003, 0.0013) } else { (0.0042, 0.0043) };
        assert!(far < far_max, "{name}: far rows off by {far} on average");
        assert!(near < near_max, "{name}: near rows off by {near} on average");
    }
}

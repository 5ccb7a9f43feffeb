//! Patterns are filtered over each sample's pixel footprint: a checker floor
//! running to the horizon, at one sample per pixel, against the same floor
//! supersampled 64 times (each sample's footprint an eighth of a pixel, so the
//! reference is all but unfiltered).
//!
//! Unfiltered, a pixel near the horizon covers many cells but takes the colour
//! of the one its centre ray hits: moiré, far from the reference. Filtered, it
//! takes the cells' average over its footprint, as the supersampled reference
//! does.

use glam::Vec3;
use sdfray_render::{Camera, Material, Pattern, RenderOptions, Scene, render};

const W: u32 = 64;
const H: u32 = 48;

/// A checker floor under a camera looking at its horizon, lit by ambient light
/// alone (so the image is the albedo times a constant).
fn floor(camera: Camera, spp: u32) -> Vec<f32> {
    let mut scene = Scene::new(sdfray_field::plane(Vec3::Y, 0.0).tag(1));
    scene.materials = vec![(
        1,
        Material {
            color: Vec3::ONE,
            specular: 0.0,
            diffuse: 0.0,
            pattern: Pattern::Checker { other: Vec3::ZERO, scale: 1.0 },
            ..Material::default()
        },
    )];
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

#[test]
fn a_checker_floor_at_one_sample_matches_its_supersampled_self() {
    for (name, camera) in [
        ("perspective", Camera::look_at(Vec3::new(0.3, 1.0, -4.0), Vec3::new(0.0, 0.6, 30.0), 50.0)),
        ("orthographic", Camera::orthographic(Vec3::new(0.3, 3.0, -4.0), Vec3::new(0.0, 0.0, 30.0), 4.0)),
    ] {
        let (one, truth) = (floor(camera, 1), floor(camera, 64));
        // (the rows of the floor: the lower half and a little more, up to the horizon)
        let far = error(&one, &truth, H / 2..H * 3 / 4);
        let near = error(&one, &truth, H * 3 / 4..H);
        // (point-sampled, as before the filter: far 0.077 and 0.069, near 0.018 and
        // 0.040; filtered: far 0.011 and 0.003, near 0.002 and 0.003)
        assert!(far < 0.025, "{name}: far rows off by {far} on average");
        assert!(near < 0.01, "{name}: near rows off by {near} on average");
    }
}

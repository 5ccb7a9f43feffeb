//! Material parameters seen in rendered pixels.

use glam::Vec3;
use sdfray_field::sphere;
use sdfray_render::{Camera, Material, RenderOptions, RenderSettings, Scene, render};

/// The centre pixel of a mirror ball seen head on: only its reflection (of
/// the sky behind the camera) lights it.
fn mirror_ball(metallic: f32) -> Vec3 {
    mirror_ball_of(Vec3::new(1.0, 0.6, 0.2), metallic)
}

fn mirror_ball_of(color: Vec3, metallic: f32) -> Vec3 {
    let gold = Material { color, diffuse: 0.0, specular: 0.0, reflectivity: 1.0, metallic, ..Material::default() };
    let scene = Scene::new(sphere(1.0).tag(1))
        .with_camera(Camera::look_at(Vec3::new(0.0, 0.0, -4.0), Vec3::ZERO, 20.0))
        .with_material(1, gold)
        .with_settings(RenderSettings { reflections: 1, ao: None, ambient: 0.0, ..RenderSettings::default() });
    let c = scene.compile().unwrap();
    let f = render(&c, &RenderOptions::new(9, 9), &|_, _| {}).unwrap();
    f.color[4 * 9 + 4]
}

/// A metal's reflection takes its colour; a clear coat's is the world's.
#[test]
fn a_metallic_reflection_is_tinted_by_the_base_colour() {
    let (clear, metal) = (mirror_ball(0.0), mirror_ball(1.0));
    assert!(clear.min_element() > 0.05, "the sky is reflected: {clear}");
    let ratio = metal / clear;
    assert!((ratio - Vec3::new(1.0, 0.6, 0.2)).abs().max_element() < 1e-3, "{metal} against {clear}: {ratio}");
    // half metallic: half way
    let half = mirror_ball(0.5) / clear;
    assert!((half - Vec3::new(1.0, 0.8, 0.6)).abs().max_element() < 1e-3, "{half}");
    // a colour brighter than white tints no brighter than white
    assert_eq!(mirror_ball_of(Vec3::new(5.0, 0.6, 0.2), 1.0).x, clear.x);
    // out of range: refused
    let m = Material { metallic: 1.5, ..Material::default() };
    assert_eq!(m.validate().unwrap_err(), "material: metallic must be between 0 and 1, got 1.5");
}

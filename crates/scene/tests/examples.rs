//! The example scenes: each standard scene's twin in `examples/` renders the same
//! image as the built-in Rust scene, and every example loads and renders.

use sdfray_render::{RenderOptions, Scene, display_rgb8, render, scenes};
use std::path::{Path, PathBuf};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn pixels(scene: &Scene, w: u32, h: u32) -> Vec<u8> {
    let c = scene.compile().unwrap_or_else(|e| panic!("compile: {e}"));
    let frame = render(&c, &RenderOptions::new(w, h), &|_, _| {}).unwrap();
    display_rgb8(&frame, &c.scene().settings)
}

fn sorted(mut m: Vec<(u32, sdfray_render::Material)>) -> Vec<(u32, sdfray_render::Material)> {
    m.sort_by_key(|(t, _)| *t);
    m
}

#[test]
fn every_standard_scene_has_a_twin_that_renders_the_same_image() {
    for (name, _) in scenes::SCENES {
        let path = examples().join(format!("{name}.rhai"));
        let loaded = sdfray_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let script = loaded.scene().unwrap_or_else(|| panic!("{name}: not a 3D scene")).clone();
        let rust = scenes::by_name(name).unwrap();
        assert_eq!(script.camera, rust.camera, "{name}: camera");
        assert_eq!(script.lights, rust.lights, "{name}: lights");
        assert_eq!(script.settings, rust.settings, "{name}: settings");
        assert_eq!(sorted(script.materials.clone()), sorted(rust.materials.clone()), "{name}: materials");
        assert_eq!(script.field.node_count(), rust.field.node_count(), "{name}: node count");
        let (a, b) = (pixels(&script, 64, 48), pixels(&rust, 64, 48));
        let worst = a.iter().zip(&b).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
        assert!(worst <= 1, "{name}: the script's image differs from the built-in one by up to {worst}/255");
    }
}

#[test]
fn every_example_loads_and_renders() {
    let mut n = 0;
    let mut figures = 0;
    for entry in std::fs::read_dir(examples()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "rhai") {
            continue;
        }
        n += 1;
        let loaded = sdfray_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(loaded.files.first().is_some_and(|f| f == &path), "{}: files start with the scene", path.display());
        match &loaded.content {
            sdfray_scene::Content::Scene(s) => {
                // the camera sees the scene (a tenth of the rays hit something), and
                // the picture has shading in it, not one flat colour
                let c = s.compile().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                let frame = render(&c, &RenderOptions::new(24, 16), &|_, _| {}).unwrap();
                let st = frame.stats;
                assert!(st.hits * 10 >= st.rays, "{}: {} of {} rays hit", path.display(), st.hits, st.rays);
                let px = display_rgb8(&frame, &c.scene().settings);
                let mut colours: Vec<&[u8]> = px.chunks(3).collect();
                colours.sort();
                colours.dedup();
                assert!(colours.len() >= 16, "{}: only {} colours", path.display(), colours.len());
            }
            sdfray_scene::Content::Figure(f) => {
                figures += 1;
                f.field.compile().unwrap();
            }
        }
    }
    assert!(n >= 12, "the gallery needs at least 12 examples, found {n}");
    assert!(figures >= 1, "the gallery needs a 2D scene");
}

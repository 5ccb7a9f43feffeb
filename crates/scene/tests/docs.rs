//! The reference `docs/scene-language.md` is generated from the bindings: it must
//! match the generator, and every example in it must run and return what it says.

use sdfray_scene::{functions, run_snippet};
use std::path::Path;

fn reference() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scene-language.md")
}

#[test]
fn the_reference_matches_the_bindings() {
    let want = sdfray_scene::docs::markdown();
    let path = reference();
    if bless() {
        std::fs::write(&path, &want).unwrap();
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        have == want,
        "docs/scene-language.md is out of date; regenerate it with\n  SDFRAY_BLESS=1 cargo test --release -p sdfray-scene --test docs"
    );
}

fn kind_of(type_name: &str) -> &str {
    match type_name {
        "f32" | "f64" => "float",
        "i64" => "int",
        "ImmutableString" | "String" | "string" => "string",
        other => other,
    }
}

#[test]
fn every_function_example_runs_and_returns_its_documented_type() {
    let mut n = 0;
    for f in functions() {
        let got = run_snippet(f.example).unwrap_or_else(|e| panic!("example of {f:?} fails:\n{e}"));
        let got = kind_of(&got);
        let want = if f.returns == "color" { "vec3" } else { f.returns };
        assert_eq!(got, want, "example of {f:?} returns {got}, the docs say {}", f.returns);
        n += 1;
    }
    assert!(n > 100, "only {n} functions are bound");
}

#[test]
fn every_rhai_block_in_the_reference_runs() {
    let text = sdfray_scene::docs::markdown();
    let mut blocks = 0;
    for part in text.split("```rhai\n").skip(1) {
        let code = part.split("\n```").next().unwrap();
        run_snippet(code).unwrap_or_else(|e| panic!("a block of the reference fails:\n{code}\n{e}"));
        blocks += 1;
    }
    assert!(blocks > 100);
}

#[test]
fn parameters_with_defaults_come_last_and_overloads_do_not_collide() {
    let all: Vec<_> = functions().collect();
    for f in &all {
        let first_default = f.params.iter().position(|p| p.default.is_some()).unwrap_or(f.params.len());
        assert!(
            f.params[first_default..].iter().all(|p| p.default.is_some()),
            "{f:?}: a required parameter after a default"
        );
        for g in &all {
            if std::ptr::eq(*f, *g) || f.name != g.name || f.recv != g.recv {
                continue;
            }
            let overlap = f.required() <= g.params.len() && g.required() <= f.params.len();
            assert!(!overlap, "{f:?} and {g:?} accept the same number of arguments");
        }
    }
}

#[test]
fn every_primitive_of_the_field_library_is_bound() {
    // the public primitive constructors of sdfray-field, read from its source
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../field/src");
    let mut missing = Vec::new();
    for file in ["prim3.rs", "prim2.rs", "fractal.rs"] {
        let src = std::fs::read_to_string(root.join(file)).unwrap();
        for line in src.lines() {
            if let Some(rest) = line.strip_prefix("pub fn ") {
                let name = rest.split(['(', '<']).next().unwrap();
                if !functions().any(|f| f.name == name) {
                    missing.push(format!("{file}: {name}"));
                }
            }
        }
    }
    assert!(missing.is_empty(), "primitives without a binding (add a line to crates/scene/src/prims.rs): {missing:?}");
}

/// `SDFRAY_BLESS=1` rewrites the reference files instead of checking them;
/// under CI it is refused, so a CI run always compares.
fn bless() -> bool {
    let on = std::env::var_os("SDFRAY_BLESS").is_some_and(|v| v == "1");
    assert!(!(on && std::env::var_os("CI").is_some()), "SDFRAY_BLESS=1 under CI: the references would not be checked");
    on
}

#[test]
fn the_noise_pattern_s_span_is_the_renderer_s() {
    // (the binding's doc states the number; the renderer holds it)
    let doc = std::fs::read_to_string(reference()).unwrap();
    let says = format!("by a noise: its mean in the middle, {} standard deviations", sdfray_render::NOISE_SPAN);
    assert!(doc.contains(&says), "docs/scene-language.md does not say: {says}");
}

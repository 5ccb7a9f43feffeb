//! `sdfray figure`, end to end: the real binary, in a fresh temporary directory
//! per test (removed afterwards).
//!
//! Covered: every figure kind to SVG and PNG (the PNG's size read back), the
//! shape and ray flags (negative numbers included), every error path (exit code
//! 2 and one line on stderr starting `error: `), and the committed figures of
//! docs/figures.md: regenerating them with the commands listed in [`DOCS`]
//! gives the same bytes. After an intended change, regenerate them with
//! `SDFRAY_BLESS=1 cargo test --release -p sdfray --test figure_cli`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

const BIN: &str = env!("CARGO_BIN_EXE_sdfray");

/// The figures embedded in docs/figures.md: file name and `sdfray figure` arguments.
const DOCS: &[(&str, &[&str])] = &[
    ("stepping.svg", &["stepping"]),
    ("stepping-miss.svg", &["stepping", "--angle", "40"]),
    ("scene.svg", &["scene"]),
    ("scene-step-limit.svg", &["scene", "--max-steps", "16"]),
    ("field.svg", &["field"]),
    ("fixed-vs-sphere.svg", &["fixed-vs-sphere"]),
    ("overshoot.svg", &["overshoot"]),
    ("normal.svg", &["normal"]),
    ("normal-corner.svg", &["normal", "--box", "0,0,1,0.5", "--point", "0.95,0.6", "--probe-eps", "0.2"]),
];

/// A fresh directory under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> TempDir {
        static N: AtomicUsize = AtomicUsize::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed);
        let p = std::env::temp_dir().join(format!("sdfray-figure-cli-{}-{n}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }

    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    fn files(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn figure(args: &[&str], out: &Path) -> Output {
    Command::new(BIN).arg("figure").args(args).arg("-o").arg(out).output().expect("run sdfray")
}

fn ok(args: &[&str], out: &Path) -> String {
    let o = figure(args, out);
    assert!(o.status.success(), "sdfray figure {args:?} failed: {}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out).expect("the svg was written")
}

/// Exit code 2 and exactly one line on stderr, starting `error: `.
fn fails(args: &[&str], out: &Path) -> String {
    let o = figure(args, out);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {o:?}");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(err.starts_with("error: "), "{args:?}: {err:?}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err:?}");
    err
}

/// The message of a one-line error, without `error: ` and the newline.
fn error(args: &[&str], out: &Path) -> String {
    let err = fails(args, out);
    err.trim_end().strip_prefix("error: ").unwrap_or(&err).to_string()
}

fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a png");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

#[test]
fn every_kind_writes_svg_and_png() {
    let dir = TempDir::new("kinds");
    for (kind, size) in [
        ("stepping", (720, 520)),
        ("scene", (720, 520)),
        ("normal", (720, 520)),
        ("field", (720, 520)),
        ("fixed-vs-sphere", (720, 760)),
        ("overshoot", (720, 760)),
    ] {
        let out = dir.join(&format!("{kind}.svg"));
        let svg = ok(&[kind, "--png"], &out);
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains(&format!("viewBox=\"0 0 {} {}\"", size.0, size.1)));
        let png = std::fs::read(dir.join(&format!("{kind}.png"))).unwrap();
        assert_eq!(png_size(&png), size, "{kind}");
    }
    // nothing but the outputs (no temporary files left)
    assert_eq!(dir.files().len(), 12, "{:?}", dir.files());
}

#[test]
fn without_output_a_figure_is_named_after_its_kind_in_the_working_directory() {
    let dir = TempDir::new("default-name");
    let named = ok(&["fixed-vs-sphere"], &dir.join("given.svg"));
    let o = Command::new(BIN)
        .current_dir(&dir.0)
        .args(["figure", "fixed-vs-sphere", "--png"])
        .output()
        .expect("run sdfray");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(dir.join("fixed-vs-sphere.svg")).unwrap(), named);
    assert_eq!(dir.files(), ["fixed-vs-sphere.png", "fixed-vs-sphere.svg", "given.svg"]);
}

#[test]
fn flags_set_the_scene_the_rays_and_the_size() {
    let dir = TempDir::new("flags");
    let out = dir.join("f.svg");
    let svg = ok(
        &[
            "scene",
            "--circle",
            "-1,0.5,0.4",
            "--circle=0.8,-0.2,0.3",
            "--box",
            "0.5,1,0.3,0.2",
            "--ground",
            "-0.9",
            "--origin",
            "-2.5,0.3",
            "--angle",
            "-10",
            "--rays",
            "5",
            "--spread",
            "40",
            "--size",
            "640x480",
            "--max-steps",
            "30",
            "--max-distance",
            "5",
            "--epsilon",
            "0.01",
        ],
        &out,
    );
    assert!(svg.contains("viewBox=\"0 0 640 480\""));
    assert_eq!(svg.matches("<g class=\"ray ").count(), 5);
    assert!(svg.contains("d &lt; ε = 0.01 · t &gt; 5 · 30 steps"), "the stop conditions are printed");
    // the direction as a vector, a view, and a stretched scene (L = 3)
    let svg = ok(&["stepping", "--dir", "1,0.2", "--view", "-3,-2,3,2", "--stretch", "3,1"], &out);
    assert!(svg.contains("L = 3"), "the Lipschitz bound is shown");
    assert!(svg.contains("orange ring: d(p)/L, a radius no surface comes within"), "the rings are d/L");
    let svg = ok(&["normal", "--point", "0.2,1.5", "--probe-eps", "0.05"], &out);
    assert!(svg.contains("ε = 0.05"));
    let svg = ok(&["fixed-vs-sphere", "--fixed-step", "0.05"], &out);
    assert!(svg.contains("Fixed steps of 0.05"));
    // an angle past whole turns is the angle it comes to (as an f32, 36000034
    // read 36000032), and numbers too small or large for decimals show as such
    assert_eq!(ok(&["stepping", "--angle", "36000034"], &out), ok(&["stepping", "--angle", "34"], &out));
    assert!(
        ok(&["stepping", "--epsilon", "1e-7", "--max-steps", "1"], &out)
            .contains("d &lt; ε = 1e-7 · t &gt; 6 · 1 step<")
    );
    assert!(ok(&["fixed-vs-sphere", "--fixed-step", "1e-7"], &out).contains("Fixed steps of 1e-7"));
    // an overshoot figure of a distance (L = 1) says that nothing overshoots
    let svg = ok(&["overshoot", "--circle", "0,0,1"], &out);
    assert!(svg.contains("L = 1 here: the field is a distance, so ignoring L changes nothing") && !svg.contains("1×"));
    // a small shape far out gets a view grown to what an f32 draws there, its
    // reach counted with the half that stays (a long, thin box; a wide probe)
    ok(&["field", "--box", "100000,0,50,0.001"], &out);
    ok(&["field", "--circle", "999500,999500,0.05"], &out);
    ok(&["normal", "--circle", "10000,0,1", "--point", "10001,0", "--probe-eps", "0.48"], &out);
    // a heading too long for its panel is set smaller, not cut at the edge
    let svg = ok(&["overshoot", "--stretch", "3,1", "--size", "640x400"], &out);
    assert!(svg.contains("class=\"heading\" font-size=\"11.7\"") && svg.contains("stepping over 1 surface<"), "{svg}");
    assert!(ok(&["field", "--circle", "0,0,0.001"], &out).contains(">−0.0008"));
}

#[test]
fn bad_flags_are_one_line_errors() {
    let dir = TempDir::new("errors");
    let out = dir.join("f.svg");
    assert!(fails(&["scene", "--rays", "0"], &out).contains("rays"));
    assert!(fails(&["stepping", "--dir", "0,0"], &out).contains("direction"));
    assert!(fails(&["stepping", "--size", "10x10"], &out).contains("size"));
    assert!(fails(&["stepping", "--circle", "0,0,-1"], &out).contains("circle"));
    assert!(fails(&["stepping", "--stretch", "0,1"], &out).contains("stretch"));
    // a negative factor reaches the check (not clap's "unexpected argument '-2'")
    assert!(
        fails(&["stepping", "--stretch", "-2,1"], &out)
            .contains("--stretch factors must be from 1e-9 to 1e9, got -2,1")
    );
    let err = fails(&["stepping", "--view", "0,0,1e39,1"], &out);
    assert!(err.contains("1e39 is not a finite number (the largest is about 3.4e38), in \"0,0,1e39,1\""), "{err}");
    let err = fails(&["stepping", "--view", "nan,0,1,1"], &out);
    assert!(err.contains("nan is not a number, in \"nan,0,1,1\""), "{err}");
    // the angle too, named by its flag
    let err = fails(&["stepping", "--angle", "inf"], &out);
    assert!(err.contains("'--angle <DEG>'") && err.contains("inf is not a finite number"), "{err}");
    // each message names the figure's own rule and the value that broke it
    let exact: [(&[&str], &str); 30] = [
        (
            &["stepping", "--max-steps", "0"],
            "figures draw every sample: --max-steps must be between 1 and 10000, got 0",
        ),
        (
            &["stepping", "--size", "16384x16384"],
            "--size: figure size must be 640x400 to 4096x4096 pixels (smaller, the labels overlap), got 16384x16384",
        ),
        (
            &["normal", "--point", "1e30,1e30"],
            "--point: the probe point must be within 1e6 of 0 on both axes, got 1e30,1e30",
        ),
        (
            &["stepping", "--origin", "-2e7,0"],
            "--origin: the ray's origin must be within 1e6 of 0 on both axes, got -2e7,0",
        ),
        (&["field", "--view", "1,1,0,0"], "--view must be X0,Y0,X1,Y1 with X1 above X0 and Y1 above Y0, got 1,1,0,0"),
        // a view past 1e6 drew NaN coordinates; a thin one is named as thin
        (
            &["stepping", "--view", "-1e38,-1e38,1e38,1e38"],
            "--view: the view must lie within 1e6 of 0 on both axes and be at least 0.0001 wide and high, and 4e-4 of its farthest coordinate (an f32 has too few steps across a narrower one), got (-1e38, -1e38)..(1e38, 1e38)",
        ),
        (
            &["stepping", "--view", "0,0,1e-30,1"],
            "--view: the view must lie within 1e6 of 0 on both axes and be at least 0.0001 wide and high, and 4e-4 of its farthest coordinate (an f32 has too few steps across a narrower one), got (0, 0)..(1e-30, 1)",
        ),
        // a flag the figure does not read is named, not ignored
        (
            &["stepping", "--rays", "5"],
            "--rays is not read by the stepping figure (see sdfray figure --help for which flags each figure reads)",
        ),
        (
            &["normal", "--fixed-step", "0.1", "--epsilon", "0.01"],
            "--epsilon, --fixed-step are not read by the normal figure (see sdfray figure --help for which flags each figure reads)",
        ),
        (
            &["field", "--angle", "30"],
            "--angle is not read by the field figure (see sdfray figure --help for which flags each figure reads)",
        ),
        (&["scene", "--ground", "inf"], "--ground must be a finite height within ±1e6, got inf"),
        // the shape flags by their flags' names and values (not the shapes they become)
        (&["field", "--ground", "1e30"], "--ground must be a finite height within ±1e6, got 1e30"),
        (
            &["overshoot", "--stretch", "1e9,1"],
            "--stretch 1e9,1 makes the field's Lipschitz bound over 1e6 (the larger factor over the smaller, times the scene's own 2.5, must stay within it)",
        ),
        (
            &["stepping", "--circle", "5e9,0,1"],
            "--circle X,Y,R needs X and Y within ±1e6 and R from 1e-9 to 1e9, got 5e9,0,1",
        ),
        (
            &["field", "--box", "0,0,0,0"],
            "--box X,Y,W,H needs X and Y within ±1e6 and W and H from 1e-9 to 1e9, got 0,0,0,0",
        ),
        (&["field", "--stretch", "1e-30,1"], "--stretch factors must be from 1e-9 to 1e9, got 1e-30,1"),
        // a view fitted to shapes out of reach is named as fitted, and the stretch that moved them
        (
            &["field", "--circle", "9e5,0,5e5"],
            "the view fitted to the shapes, (250000, -650000)..(1.55e6, 650000), must lie within 1e6 of 0 on both axes and be at least 0.0001 wide and high, and 4e-4 of its farthest coordinate (an f32 has too few steps across a narrower one): give one with --view X0,Y0,X1,Y1",
        ),
        (
            &["field", "--circle", "0,0,1", "--stretch", "1e9,1e9"],
            "the view fitted to the shapes, (-1.3e9, -1.3e9)..(1.3e9, 1.3e9), must lie within 1e6 of 0 on both axes and be at least 0.0001 wide and high, and 4e-4 of its farthest coordinate (an f32 has too few steps across a narrower one) (--stretch 1e9,1e9 stretches the shapes, and the view fitted to them): give one with --view X0,Y0,X1,Y1",
        ),
        // (and one grown to the narrowest view there, around a tiny shape far
        // out, which then reaches past 1e6)
        (
            &["field", "--circle", "999990,999990,1e-9"],
            "the view fitted to the shapes, (999789.3, 999789.3)..(1.0001907e6, 1.0001907e6), must lie within 1e6 of 0 on both axes and be at least 0.0001 wide and high, and 4e-4 of its farthest coordinate (an f32 has too few steps across a narrower one): give one with --view X0,Y0,X1,Y1",
        ),
        // (or a view of a small shape far out, too narrow for an f32's steps there
        // (the circle came out a diamond): grown to the narrowest, past 1e6)
        (
            &["normal", "--circle", "999990,999990,0.05", "--point", "999990.1,999990"],
            "the view around the probe point, (999789.25, 999789.3)..(1.0001906e6, 1.0001907e6), must lie within 1e6 of 0 on both axes and be at least 0.0001 wide and high, and 4e-4 of its farthest coordinate (an f32 has too few steps across a narrower one): give a point nearer 0, or a view with it",
        ),
        // (a ray's origin far from the shapes, which stretched the view fitted to both)
        (
            &["stepping", "--circle", "0,0,1", "--origin", "9e5,0"],
            "--origin: the view fitted to the shapes and the ray's origin, (-135001.16, -135001.16)..(1.0350001e6, 135001.16), must lie within 1e6 of 0 on both axes and be at least 0.0001 wide and high, and 4e-4 of its farthest coordinate (an f32 has too few steps across a narrower one): give an origin nearer the shapes, or a view with --view",
        ),
        // (a view that leaves out the normal figure's point: drawn off the canvas)
        (
            &["normal", "--point", "0.2,1.5", "--view", "5,5,6,6"],
            "--point: the probe point, on the surface at (0.13217767, 0.991226), lies outside the view (4.6477833, 5)..(6.3522167, 6): give a view that holds it, or a point inside this one",
        ),
        // what a ray travels is drawn: past 1e6 the rasterizer panicked on it
        (
            &["stepping", "--max-distance", "1e10"],
            "--max-distance: max distance must be positive and at most 1e6, got 1e10",
        ),
        (
            &["fixed-vs-sphere", "--fixed-step", "1e7"],
            "--fixed-step: fixed step must be positive and at most 1e6, got 1e7",
        ),
        (&["normal", "--probe-eps", "1e30"], "--probe-eps: the probe offset must be positive and at most 10, got 1e30"),
        // the flag at fault is named, as for render's flags: the one whose value
        // the message is about, whatever else is wrong
        (
            &["stepping", "--circle", "0,0,1", "--origin", "9.5e5,0", "--max-distance", "2e6"],
            "--max-distance: max distance must be positive and at most 1e6, got 2e6",
        ),
        (&["scene", "--spread", "400"], "--spread: spread must be 0 to 360 degrees, got 400"),
        (&["scene", "--rays", "0"], "--rays: rays must be 1 to 256, got 0"),
        (
            &["stepping", "--dir", "1e-30,0"],
            "--dir: the ray's direction must be finite and non-zero (a length of at least 1e-6), got 1e-30,0",
        ),
        (&["stepping", "--epsilon", "0"], "--epsilon: hit epsilon must be positive and finite, got 0"),
    ];
    for (args, msg) in exact {
        assert_eq!(error(args, &out), msg, "{args:?}");
    }
    // and at the bounds every drawn number is finite, as SVG and as PNG
    let far = TempDir::new("far");
    for kind in ["stepping", "overshoot", "fixed-vs-sphere"] {
        let mut args = vec![kind, "--origin", "0,5", "--dir", "1,0", "--max-distance", "1e6", "--png"];
        if kind == "fixed-vs-sphere" {
            args.extend(["--fixed-step", "1e6"]);
        }
        let svg = ok(&args, &far.join("far.svg"));
        assert!(!svg.contains("inf") && !svg.contains("NaN"), "{kind}");
    }
    assert!(fails(&["normal", "--probe-eps", "0"], &out).contains("probe offset"));
    // negative values reach the checks (clap alone would call them unknown flags)
    assert!(fails(&["scene", "--rays", "-5"], &out).contains("must not be negative"));
    assert!(fails(&["scene", "--spread", "-5"], &out).contains("spread"));
    assert!(fails(&["normal", "--probe-eps", "-0.1"], &out).contains("probe offset"));
    assert!(fails(&["stepping", "--png"], &dir.join("f.png")).contains(".svg"));
    // a figure is SVG whatever the output's name says
    assert!(fails(&["stepping"], &dir.join("f.png")).contains("must end in .svg"));
    assert!(fails(&["stepping"], &dir.join("f.txt")).contains("must end in .svg"));
    assert!(fails(&["stepping", "--limit", "operations=10"], &out).contains("--limit needs --scene-file"));
    assert!(fails(&["stepping"], &dir.join("missing/f.svg")).contains("does not exist"));
    assert!(dir.files().is_empty(), "a failed figure writes nothing: {:?}", dir.files());
    // flags that do not parse are clap's usage errors: exit 2, `error: …` first
    for (args, says) in [(&["nope"][..], "nope"), (&["stepping", "--origin", "1"][..], "2 comma-separated numbers")] {
        let o = figure(args, &out);
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.starts_with("error: ") && err.lines().next().unwrap().contains(says), "{err}");
    }
}

/// The SVGs committed under docs/figures/ are what the CLI makes.
#[test]
fn docs_figures_regenerate_identically() {
    let docs = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/figures");
    let bless = bless();
    let dir = TempDir::new("docs");
    let mut stale = Vec::new();
    for (name, args) in DOCS {
        if bless {
            ok(args, &docs.join(name));
            continue;
        }
        let fresh = ok(args, &dir.join(name));
        match std::fs::read_to_string(docs.join(name)) {
            Ok(committed) if committed == fresh => {}
            Ok(_) => stale.push(format!("{name} differs from `sdfray figure {}`", args.join(" "))),
            Err(_) => stale.push(format!("{name} is missing")),
        }
    }
    assert!(stale.is_empty(), "docs/figures is stale (regenerate with SDFRAY_BLESS=1):\n{}", stale.join("\n"));
    // and docs/figures.md embeds every one of them
    let md = std::fs::read_to_string(docs.join("../figures.md")).expect("docs/figures.md");
    for (name, _) in DOCS {
        assert!(md.contains(&format!("figures/{name}")), "docs/figures.md does not embed {name}");
    }
}

#[test]
fn a_2d_scene_file_draws_in_every_figure() {
    let dir = TempDir::new("scene-file");
    let script = dir.join("two.rhai");
    std::fs::write(
        &script,
        "figure(circle(0.5).translate(0.8, 0.2, 0.0) | half_plane([0.0, 1.0], 0.6)).view([0.0, 0.0], 3.0)\n",
    )
    .unwrap();
    let s = script.to_str().unwrap();
    for kind in ["stepping", "scene", "normal", "field", "fixed-vs-sphere", "overshoot"] {
        let svg = ok(&[kind, "--scene-file", s], &dir.join(&format!("{kind}.svg")));
        assert!(svg.starts_with("<svg") || svg.contains("<svg"), "{kind}: not an svg");
        // the scene changes the picture of every kind
        let plain = ok(&[kind], &dir.join(&format!("{kind}-plain.svg")));
        assert_ne!(svg, plain, "{kind}: --scene-file drew the figure's own scene");
    }
    // a 3D scene, a broken script, and a file together with shape flags are errors
    let solid = dir.join("solid.rhai");
    std::fs::write(&solid, "sphere(1.0)\n").unwrap();
    let o = figure(&["field", "--scene-file", solid.to_str().unwrap()], &dir.join("x.svg"));
    assert_eq!(o.status.code(), Some(2));
    let broken = dir.join("broken.rhai");
    std::fs::write(&broken, "circle(\n").unwrap();
    let o = figure(&["field", "--scene-file", broken.to_str().unwrap()], &dir.join("y.svg"));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("broken.rhai:"), "{o:?}");
    fails(&["field", "--scene-file", s, "--circle", "0,0,1"], &dir.join("z.svg"));
    // a shape no fitted view can hold is the script's error, at its place (as
    // `render` says it); a view given draws it
    let far = dir.join("far.rhai");
    std::fs::write(&far, "circle(1.0).translate([1e8, 0.0])\n").unwrap();
    let o = figure(&["field", "--scene-file", far.to_str().unwrap()], &dir.join("w.svg"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("far.rhai:1:1: the view fitted to the shape is 2.5 high about [1e8, 0]"), "{err}");
    ok(&["field", "--scene-file", far.to_str().unwrap(), "--view", "-1,-1,1,1"], &dir.join("v.svg"));
    // the normal figure's probe point goes onto the surface, from however far
    // (a far point's Newton step once crossed the shape); its view is around it
    ok(&["normal", "--point", "1e6,1e6"], &dir.join("n.svg"));
    let err = fails(&["normal", "--circle", "999999,0,0.5", "--point", "999999.5,0"], &dir.join("e.svg"));
    assert!(
        err.contains("the view around the probe point, (999998.75, -0.48)..(1.00000025e6, 0.48), must lie within 1e6"),
        "{err}"
    );
}

#[test]
fn limit_bounds_the_scene_file_s_script() {
    let dir = TempDir::new("limit");
    let script = dir.join("loop.rhai");
    std::fs::write(&script, "let r = 0.0;\nfor i in 0..2000 { r += 0.0001; }\nfigure(circle(0.5 + r))\n").unwrap();
    let s = script.to_str().unwrap();
    // the hint names a flag that figure has, and raising it lets the script finish
    let o = figure(&["field", "--scene-file", s, "--limit", "operations=500"], &dir.join("a.svg"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("raise the operations limit with --limit operations=N"), "{err}");
    ok(&["field", "--scene-file", s, "--limit", "operations=100000"], &dir.join("b.svg"));
    assert!(fails(&["field", "--scene-file", s, "--limit", "nope=1"], &dir.join("c.svg")).contains("unknown limit"));
}

#[test]
fn a_figure_never_overwrites_its_scene_file() {
    let dir = TempDir::new("no-overwrite");
    let script = dir.join("s.rhai");
    let text = "figure(circle(0.5))\n";
    std::fs::write(&script, text).unwrap();
    let s = script.to_str().unwrap();
    fails(&["field", "--scene-file", s], &script);
    assert_eq!(std::fs::read_to_string(&script).unwrap(), text);
    // nor through the --png sibling
    let png = dir.join("t.png");
    std::fs::write(&png, "keep").unwrap();
    let o = figure(&["field", "--scene-file", png.to_str().unwrap(), "--png"], &dir.join("t.svg"));
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&png).unwrap(), "keep");
    // nor a file the scene imports, reached through a link
    #[cfg(unix)]
    {
        std::fs::write(dir.join("lib.rhai"), "fn r() { 0.5 }\n").unwrap();
        std::fs::write(dir.join("fig.rhai"), "import \"lib\" as l;\nfigure(circle(l::r()))\n").unwrap();
        std::os::unix::fs::symlink("lib.rhai", dir.join("out.svg")).unwrap();
        let fig = dir.join("fig.rhai");
        let err = fails(&["field", "--scene-file", fig.to_str().unwrap()], &dir.join("out.svg"));
        assert!(err.contains("refusing to overwrite the input file"), "{err}");
        assert_eq!(std::fs::read_to_string(dir.join("lib.rhai")).unwrap(), "fn r() { 0.5 }\n");
    }
    // and figures that would draw a million samples are refused up front
    fails(&["stepping", "--max-steps", "1000000"], &dir.join("big.svg"));
}

/// `SDFRAY_BLESS=1` rewrites the reference files instead of checking them;
/// under CI it is refused, so a CI run always compares.
fn bless() -> bool {
    let on = std::env::var_os("SDFRAY_BLESS").is_some_and(|v| v == "1");
    assert!(!(on && std::env::var_os("CI").is_some()), "SDFRAY_BLESS=1 under CI: the references would not be checked");
    on
}

#[test]
fn the_scene_language_checks_a_view_by_the_figures_own_bounds() {
    // (the scene crate cannot name the figures crate: the two constants are one rule)
    assert_eq!(sdfray_scene::FIGURE_VIEW_REACH, sdfray_figures::MAX_COORD);
    assert_eq!(sdfray_scene::FIGURE_VIEW_SHARE, sdfray_figures::MIN_VIEW_SHARE);
    assert_eq!(sdfray_scene::FIGURE_VIEW_MIN_HEIGHT, sdfray_figures::MIN_VIEW);
}

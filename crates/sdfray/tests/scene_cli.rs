//! `sdfray render FILE`, `check`, `probe` and `render --watch` on scene files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn sdfray() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sdfray"))
}

fn run(args: &[&str]) -> Output {
    sdfray().args(args).output().expect("sdfray runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(name).display().to_string()
}

/// A fresh folder for one test.
fn folder(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scene-cli").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn no_panic(o: &Output) {
    let err = text(&o.stderr);
    assert!(!err.contains("panicked") && !err.contains("backtrace") && !err.contains("RUST_BACKTRACE"), "{err}");
}

#[test]
fn check_prints_a_one_line_summary() {
    let o = run(&["check", &example("showcase.rhai")]);
    no_panic(&o);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert_eq!(out.lines().count(), 1, "{out}");
    assert!(out.starts_with(&format!("{}: ok: 3D scene, 26 nodes, tape ", example("showcase.rhai"))), "{out}");
    assert!(
        out.contains("lipschitz 1.000, bounds (-inf, -inf, -inf)..(inf, inf, inf), 5 materials, 2 lights"),
        "{out}"
    );

    let o = run(&["check", &example("twist.rhai")]);
    // (the floor's bound, and the twisted box's beside it)
    assert!(
        text(&o.stdout)
            .contains("lipschitz 1.000 overall (1.511 near its steepest part, where steps shrink to match), "),
        "{}",
        text(&o.stdout)
    );
    let o = run(&["check", &example("shapes-2d.rhai")]);
    assert!(text(&o.stdout).contains(": ok: 2D figure, "), "{}", text(&o.stdout));
}

#[test]
fn a_shape_that_fails_to_compile_is_placed_where_the_script_ends() {
    // (its materials carry too many weights, found only when the tape compiles)
    let dir = folder("compile");
    let file = dir.join("weights.rhai");
    std::fs::write(
        &file,
        "let s = sphere(1.0).material(rgb(0.0, 0.0, 1.0));\nfor i in 1..2040 { s = s.xor(sphere(0.5).translate(i * 0.001, 0.0, 0.0).material(rgb(i / 2040.0, 0.0, 0.0))); }\ns\n",
    )
    .unwrap();
    let f = file.display().to_string();
    let out = dir.join("unused.png").display().to_string();
    for args in [vec!["check", &f], vec!["render", &f, "--size", "8x8", "-o", &out]] {
        let o = run(&args);
        no_panic(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = text(&o.stderr);
        assert!(err.starts_with(&format!("error: {f}:3:1: the shape's materials carry more than")), "{args:?}: {err}");
        assert!(err.contains("xor") && err.contains("\n 3 | s\n"), "{err}");
    }
    assert!(!dir.join("unused.png").exists());
}

#[test]
fn a_bad_scene_prints_its_diagnostic_and_exits_2() {
    let dir = folder("bad");
    let file = dir.join("bad.rhai");
    std::fs::write(&file, "let a = sphere(1.0);\nlet b = sphere(-1.0);\na | b\n").unwrap();
    let f = file.display().to_string();
    for args in [vec!["check", &f], vec!["render", &f, "-o", "unused.png"], vec!["probe", &f, "0", "0", "0"]] {
        let o = run(&args);
        no_panic(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert_eq!(
            text(&o.stderr),
            format!("error: {f}:2:9: sphere: r must be positive, got -1\n 2 | let b = sphere(-1.0);\n   |         ^\n"),
            "{args:?}"
        );
    }
    std::fs::write(&file, "sphree(1)").unwrap();
    let o = run(&["check", &f]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).starts_with(&format!("error: {f}:1:1: unknown function `sphree` (did you mean `sphere`?)"))
    );
}

#[test]
fn limits_are_raised_from_the_command_line() {
    let dir = folder("limits");
    let file = dir.join("loop.rhai");
    std::fs::write(&file, "let n = 0;\nfor i in 0..100000 { n += 1; }\nsphere(1)").unwrap();
    let f = file.display().to_string();
    let o = run(&["check", &f, "--limit", "operations=1000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains(
            "the script ran more than 1000 operations (an endless loop?); raise the operations limit with --limit operations=N"
        ),
        "{}",
        text(&o.stderr)
    );
    let o = run(&["check", &f, "--limit", "operations=10_000_000"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = run(&["check", &f, "--limit", "speed=1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("unknown limit `speed`"));
}

#[test]
fn a_script_that_fills_a_map_with_big_values_stops_at_the_memory_limit() {
    let dir = folder("memory");
    let file = dir.join("hoard.rhai");
    // every value is under the string limit and the map under its entry limit, but
    // together they would hold 2.6 GB
    let hoard = "let s = \"x\";\nfor i in 0..19 { s += s; }\nlet m = #{};\nfor i in 0..5000 { m[`k${i}`] = s + i; }\nsphere(1.0)";
    std::fs::write(&file, hoard).unwrap();
    let f = file.display().to_string();
    let o = run(&["check", &f, "--limit", "memory=64"]);
    no_panic(&o);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(err.contains("hoard.rhai:4:"), "{err}");
    assert!(
        err.contains("the script holds more than 64 MiB of memory; raise the memory limit with --limit memory=N"),
        "{err}"
    );
    // a script that holds little is not affected
    std::fs::write(&file, "let m = #{};\nfor i in 0..5000 { m[`k${i}`] = i; }\nsphere(1.0)").unwrap();
    let o = run(&["check", &f, "--limit", "memory=64"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
}

#[test]
fn probe_reports_distance_gradient_and_material() {
    let o = run(&["probe", &example("sphere.rhai"), "0", "3", "0"]);
    no_panic(&o);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    assert!(out.contains("distance  1.000000"), "{out}");
    let g: Vec<f32> = out.lines().nth(1).unwrap()["gradient  (".len()..]
        .split(')')
        .next()
        .unwrap()
        .split(", ")
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(g.len() == 3 && g[0].abs() < 1e-3 && (g[1] - 1.0).abs() < 1e-3 && g[2].abs() < 1e-3, "{out}");
    assert!(out.contains("material  1: color (0.900, 0.350, 0.200)"), "{out}");

    let o = run(&["probe", &example("sphere.rhai"), "--json", "0", "-0.5", "-2"]);
    let out = text(&o.stdout);
    assert!(out.starts_with("{\"distance\":-0.5,\"gradient\":["), "{out}");
    assert!(out.contains("\"material\":2"), "{out}");
    // (a signed exponent and a leading dot read as the numbers they are, not as flags)
    let o = run(&["probe", &example("sphere.rhai"), "--json", "0", "-5e-1", "-.2e+1"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(text(&o.stdout), out);

    // 2D scenes take X Y
    let o = run(&["probe", &example("shapes-2d.rhai"), "0", "5"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).starts_with("distance  "));
    // (two lines: a figure's materials show nowhere, so none is named)
    assert_eq!(text(&o.stdout).lines().count(), 2, "{}", text(&o.stdout));
    let o = run(&["probe", &example("shapes-2d.rhai"), "0", "5", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("is a 2D scene: give the point as X Y"));
    let o = run(&["probe", &example("sphere.rhai"), "0", "5"]);
    assert!(text(&o.stderr).contains("is a 3D scene: give the point as X Y Z"));
    // a point whose distance would overflow (inf, a NaN gradient) is refused, as
    // given (two coordinates for a 2D scene)
    for (file, p, shown) in
        [("sphere.rhai", &["1e20", "0", "0"][..], "got 1e20 0 0"), ("shapes-2d.rhai", &["nan", "0"], "got NaN 0")]
    {
        let mut args = vec!["probe".to_string(), example(file)];
        args.extend(p.iter().map(|s| s.to_string()));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2));
        let err = text(&o.stderr);
        assert!(
            err.contains("the point must be finite and within ±1e18 on every axis") && err.contains(shown),
            "{err}"
        );
    }
    // within the range, a part scaled down sees the point farther out, where its
    // field overflows: an error, not a distance of inf
    let dir = folder("probe-far");
    let file = dir.join("small.rhai");
    std::fs::write(&file, "sphere(1.0).scale(0.001)").unwrap();
    let o = run(&["probe", file.to_str().unwrap(), "1e17", "0", "0"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stdout));
    assert!(text(&o.stderr).contains("the field is not finite at (1e17, 0, 0): its f32 arithmetic overflows"));
    assert!(text(&run(&["probe", file.to_str().unwrap(), "1e16", "0", "0"]).stdout).contains("distance  1000000"));
    // where two materials blend, the colour they mix to, by weight
    let dir = folder("probe-blend");
    let file = dir.join("blend.rhai");
    std::fs::write(
        &file,
        "let a = sphere(1.0).material(#{ color: rgb(1.0, 0.0, 0.0) });\n\
         let b = sphere(1.0).translate(1.5, 0.0, 0.0).material(#{ color: rgb(0.0, 0.0, 1.0) });\n\
         a.smooth_union(b, 0.5)",
    )
    .unwrap();
    let f = file.display().to_string();
    let o = run(&["probe", &f, "--json", "0.75", "0", "0"]);
    let out = text(&o.stdout);
    assert!(out.contains("\"weights\":{\"1\":0.5,\"2\":0.5}") && out.contains("\"mixed_color\":[0.5,0,0.5]"), "{out}");
    let o = run(&["probe", &f, "0.75", "0", "0"]);
    assert!(text(&o.stdout).contains("mixed color (0.500, 0.000, 0.500)"), "{}", text(&o.stdout));
    // off-centre the weights differ: the mix pairs each weight with its own colour
    let json = |x: &str| -> serde_json::Value {
        serde_json::from_slice(&run(&["probe", &f, "--json", x, "0", "0"]).stdout).unwrap()
    };
    let colour = |x: &str| json(x)["color"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect::<Vec<_>>();
    let (deep_a, deep_b) = (json("-0.9"), json("2.4"));
    let by_tag = [(deep_a["material"].to_string(), colour("-0.9")), (deep_b["material"].to_string(), colour("2.4"))];
    let off = json("0.6");
    let w = off["weights"].as_object().unwrap();
    let mixed: Vec<f64> = off["mixed_color"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    for k in 0..3 {
        let want: f64 = by_tag.iter().map(|(t, c)| w[t.as_str()].as_f64().unwrap() * c[k]).sum();
        assert!((mixed[k] - want).abs() < 1e-3, "channel {k}: {} against {want} in {off}", mixed[k]);
    }
    assert!(mixed[0] > mixed[2], "nearer the red ball, the mix is redder: {off}");
    // away from the blend, one material and no mixed colour
    let o = run(&["probe", &f, "--json", "-0.9", "0", "0"]);
    assert!(!text(&o.stdout).contains("mixed_color"), "{}", text(&o.stdout));
    // a pattern's colour at the point, beside the base colour; and metallic
    let file = dir.join("checker.rhai");
    std::fs::write(
        &file,
        "sphere(1.0).material(#{ color: rgb(0.9, 0.9, 0.9), metallic: 0.25, pattern: checker(rgb(0.1, 0.2, 0.3), 0.5) })",
    )
    .unwrap();
    let f = file.display().to_string();
    let o = run(&["probe", &f, "--json", "0.3", "0.9", "0.2"]);
    let out = text(&o.stdout);
    assert!(out.contains("\"metallic\":0.25,\"color_here\":[0.1,0.2,0.3]"), "{out}");
    // (every property the text shows: the JSON has it too)
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!((&v["default"], &v["diffuse"], &v["shininess"]), (&false.into(), &1.into(), &32.into()), "{out}");
    let o = run(&["probe", &f, "0.3", "0.9", "0.2"]);
    let out = text(&o.stdout);
    assert!(out.contains("(a pattern: (0.100, 0.200, 0.300) here)") && out.contains("metallic 0.25"), "{out}");
    // a script limit applies to probe, and --limit raises it
    let o = run(&["probe", &example("showcase.rhai"), "--limit", "operations=50", "0", "1", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("raise the operations limit with --limit operations=N"), "{}", text(&o.stderr));
    let o = run(&["probe", &example("showcase.rhai"), "--limit", "operations=10000000", "0", "1", "0"]);
    assert!(o.status.success() && text(&o.stdout).starts_with("distance  "), "{}", text(&o.stderr));
}

fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[1..4], b"PNG");
    (u32::from_be_bytes(b[16..20].try_into().unwrap()), u32::from_be_bytes(b[20..24].try_into().unwrap()))
}

#[test]
fn render_takes_a_scene_file_and_flags_override_its_settings() {
    let dir = folder("render");
    let file = dir.join("s.rhai");
    std::fs::write(&file, "scene(sphere(1) | plane(1)).settings(#{ spp: 2 })").unwrap();
    let (f, out) = (file.display().to_string(), dir.join("s.png"));
    let o = run(&["render", &f, "--size", "40x30", "-o", &out.display().to_string(), "--stats", "json"]);
    no_panic(&o);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(png_size(&out), (40, 30));
    assert!(text(&o.stdout).contains("\"spp\":2"), "the script's setting: {}", text(&o.stdout));
    let o = run(&["render", &f, "--size", "40x30", "-o", &out.display().to_string(), "--stats", "json", "--spp", "1"]);
    assert!(text(&o.stdout).contains("\"spp\":1"), "the flag wins: {}", text(&o.stdout));

    // a 2D scene renders its distance field
    let out2 = dir.join("fig.png");
    let o = run(&["render", &example("shapes-2d.rhai"), "--size", "48x32", "-o", &out2.display().to_string()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(png_size(&out2), (48, 32));
    // and --stats json prints JSON for it too
    let o = run(&[
        "render",
        &example("shapes-2d.rhai"),
        "--size",
        "48x32",
        "-o",
        &out2.display().to_string(),
        "--stats",
        "json",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let so = text(&o.stdout);
    assert!(
        so.starts_with("{\"width\":48,\"height\":32,\"dim\":\"2d\",\"evals\":6144,") && so.ends_with("}\n"),
        "{so}"
    );

    // flags only a 3D render reads are errors for a 2D scene, not nothing
    let fig = example("shapes-2d.rhai");
    let out2 = out2.display().to_string();
    for (flags, said) in [
        (&["--spp", "2"][..], "--spp only applies to 3D scenes"),
        (&["--prune", "off"], "--prune only applies to 3D scenes"),
        (&["--threads", "2"], "--threads only applies to 3D scenes"),
        (&["--camera", "ortho", "--mode", "depth"], "--mode, --camera only apply to 3D scenes"),
        // (every such flag named at once, AOVs too)
        (&["--mode", "depth", "--aov", "depth"], "--aov, --mode only apply to 3D scenes"),
    ] {
        let mut args = vec!["render", fig.as_str(), "--size", "48x32", "-o", out2.as_str()];
        args.extend_from_slice(flags);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{flags:?}");
        assert!(text(&o.stderr).contains(said), "{flags:?}: {}", text(&o.stderr));
    }
    // an output that cannot be written is refused before the picture is drawn,
    // as for a 3D render; `.png` alone is a name without an extension
    let (missing, bare) = (dir.join("no-such-folder/q.png"), dir.join(".png"));
    for (out, said) in [
        (missing.display().to_string(), "output directory does not exist".to_string()),
        (bare.display().to_string(), format!("output needs a name before its extension, got {}", bare.display())),
    ] {
        let o = run(&["render", fig.as_str(), "--size", "48x32", "-o", out.as_str()]);
        assert_eq!(o.status.code(), Some(2), "{out}");
        assert!(text(&o.stderr).contains(&said), "{out}: {}", text(&o.stderr));
    }
    // a view too far out for the pixels' coordinates is refused, the script's or
    // one fitted to a shape that far out or that large, where the script ends, by
    // `check` as by `render`
    // (a view the script gives is checked where it gives it: see the scene tests)
    for (src, said) in [
        ("circle(1e8)", "far.rhai:1:1: the view fitted to the shape is 2.5e8 high about [0, 0]"),
        (
            "let c = circle(1.0);\nfigure(c.translate([1e9, 0.0]))",
            "far.rhai:2:1: the view fitted to the shape is 2.5 high about [1e9, 0]",
        ),
    ] {
        let g = dir.join("far.rhai");
        std::fs::write(&g, src).unwrap();
        for args in [&["check"][..], &["render", "--size", "48x32", "-o", out2.as_str()]] {
            let mut all = vec![args[0], g.to_str().unwrap()];
            all.extend_from_slice(&args[1..]);
            let o = run(&all);
            assert_eq!(o.status.code(), Some(2), "{src}");
            let err = text(&o.stderr);
            assert!(
                err.contains(said) && err.contains("give one with figure(..).view(center, height)"),
                "{src}: {err}"
            );
        }
        // (a probe needs no view, and `figure --view` gives its own)
        let o = run(&["probe", g.to_str().unwrap(), "0", "0"]);
        assert!(o.status.success(), "{src}: {}", text(&o.stderr));
        let svg = dir.join("far.svg");
        let o = run(&[
            "figure",
            "field",
            "--scene-file",
            g.to_str().unwrap(),
            "--view=-1,-1,1,1",
            "-o",
            svg.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{src}: {}", text(&o.stderr));
    }

    let o = run(&["render", &f, "--scene", "sphere"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(text(&o.stderr), "error: give a scene file or --scene, not both\n");
}

#[test]
fn render_never_overwrites_its_scene_file() {
    let dir = folder("overwrite");
    let file = dir.join("scene.png");
    std::fs::write(&file, "sphere(1)").unwrap();
    let f = file.display().to_string();
    let o = run(&["render", &f, "--size", "16x16", "-o", &f]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("refusing to overwrite the input file"), "{}", text(&o.stderr));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "sphere(1)");
}

fn wait_for(what: &str, mut ok: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ok() {
        assert!(start.elapsed() < Duration::from_secs(60), "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Wait out the file system's timestamp granularity before editing again.
fn edit(path: &Path, text: &str) {
    std::thread::sleep(Duration::from_millis(1100));
    std::fs::write(path, text).unwrap();
}

/// Run `sdfray render --watch file --size size -o out` while `body` edits and
/// checks; `body` gets the watcher's stderr so far. The watcher is stopped
/// whatever `body` does.
fn watching(file: &Path, size: &str, out: &Path, body: impl FnOnce(&dyn Fn() -> String)) {
    let log = file.with_extension("stderr.txt");
    let mut child = sdfray()
        .args(["render", "--watch", &file.display().to_string(), "--size", size, "-o", &out.display().to_string()])
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&log).unwrap())
        .spawn()
        .unwrap();
    let log_text = || std::fs::read_to_string(&log).unwrap_or_default();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| body(&log_text)));
    child.kill().ok();
    child.wait().ok();
    if let Err(e) = result {
        std::panic::resume_unwind(e);
    }
}

#[test]
fn watch_re_renders_on_every_change_and_keeps_the_last_good_image() {
    let dir = folder("watch");
    std::fs::create_dir_all(dir.join("lib")).unwrap();
    let part = dir.join("lib/part.rhai");
    std::fs::write(&part, "fn ball() { sphere(1).material(rgb(0.9, 0.1, 0.1)) }").unwrap();
    let file = dir.join("w.rhai");
    std::fs::write(&file, "import \"lib/part\" as p;\np::ball() | plane(1)").unwrap();
    let out = dir.join("w.png");
    watching(&file, "32x24", &out, |log_text| {
        let renders = || log_text().matches("rendered in").count();
        wait_for("the first render", || renders() == 1 && out.exists());
        assert!(log_text().contains("watching 2 files for changes"), "{}", log_text());
        let first = std::fs::read(&out).unwrap();

        // a broken edit: the diagnostic, and the image stays
        edit(&file, "import \"lib/part\" as p;\np::ball() | sphere(-1)");
        wait_for("the diagnostic", || log_text().contains("sphere: r must be positive, got -1"));
        assert!(
            log_text().contains(&format!("error: {}:2:13: sphere: r must be positive, got -1", file.display())),
            "{}",
            log_text()
        );
        assert!(log_text().contains("keeping the last good image"));
        assert_eq!(std::fs::read(&out).unwrap(), first);

        // fixed again: a new render
        edit(&file, "import \"lib/part\" as p;\np::ball() | plane(0.5)");
        wait_for("the second render", || renders() == 2);
        let second = std::fs::read(&out).unwrap();
        assert_ne!(second, first);

        // an edit of the imported file re-renders too
        edit(&part, "fn ball() { sphere(1).material(rgb(0.1, 0.1, 0.9)) }");
        wait_for("the third render", || renders() == 3);
        assert_ne!(std::fs::read(&out).unwrap(), second);

        // an import that does not exist yet is watched for: creating it renders
        edit(&file, "import \"lib/part\" as p;\nimport \"lib/later\" as l;\np::ball() | l::floor()");
        wait_for("the missing import", || log_text().contains("cannot import \"lib/later\""));
        edit(&dir.join("lib/later.rhai"), "fn floor() { plane(0.25) }");
        wait_for("the render once it exists", || renders() == 4);
    });
}

#[test]
fn watch_of_a_scene_file_that_is_not_there_is_an_error_at_once() {
    let dir = folder("watch-missing");
    let mut child = sdfray()
        .args(["render", "--watch", &dir.join("nothere.rhai").display().to_string(), "--size", "8x8"])
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // (a mistyped name, not a file to wait for: bounded, and killed if it waits)
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
    while child.try_wait().unwrap().is_none() {
        if std::time::Instant::now() > deadline {
            child.kill().ok();
            panic!("--watch of a missing scene file waited instead of failing");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert!(err.contains("nothere.rhai") && err.contains("cannot read"), "{err}");
    assert!(!err.contains("watching"), "{err}");
}

#[test]
fn watch_keeps_watching_when_the_output_cannot_be_written_for_a_while() {
    let dir = folder("watch-output");
    let file = dir.join("w.rhai");
    std::fs::write(&file, "sphere(-1)").unwrap();
    let outdir = dir.join("out");
    std::fs::create_dir_all(&outdir).unwrap();
    let out = outdir.join("w.png");
    watching(&file, "16x12", &out, |log_text| {
        let renders = || log_text().matches("rendered in").count();
        // broken from the start: there is no last good image to keep
        wait_for("the diagnostic", || log_text().contains("sphere: r must be positive"));
        assert!(!log_text().contains("keeping the last good image"), "{}", log_text());
        edit(&file, "sphere(1)");
        wait_for("the first render", || renders() == 1 && out.exists());
        // the output's folder goes away: an error, and the watch goes on
        std::fs::remove_dir_all(&outdir).unwrap();
        edit(&file, "sphere(0.5)");
        wait_for("the output error", || log_text().contains("output directory does not exist"));
        // (the last good image went with its folder: none is said to be kept)
        assert!(!log_text().contains("keeping the last good image"), "{}", log_text());
        std::fs::create_dir_all(&outdir).unwrap();
        edit(&file, "sphere(0.75)");
        wait_for("a render into the folder again", || renders() == 2 && out.exists());
    });
}

#[test]
fn a_scene_that_is_not_a_regular_file_is_an_error_not_a_hang() {
    // a device that never ends, and a named pipe that nobody writes (opening it
    // would block forever)
    let dir = std::env::temp_dir().join(format!("sdfray-fifo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fifo = dir.join("pipe.rhai");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success());
    let mut paths = vec!["/dev/zero".to_string()];
    if made {
        paths.push(fifo.display().to_string());
    }
    for path in &paths {
        for cmd in ["check", "render"] {
            let mut child = sdfray()
                .args([cmd, path.as_str()])
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap();
            // a hang fails the test instead of stalling it
            let start = std::time::Instant::now();
            while child.try_wait().unwrap().is_none() {
                if start.elapsed() > std::time::Duration::from_secs(20) {
                    child.kill().ok();
                    panic!("{cmd} {path}: still running after 20 s");
                }
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            let o = child.wait_with_output().unwrap();
            no_panic(&o);
            assert_eq!(o.status.code(), Some(2), "{cmd} {path}: {o:?}");
            assert!(text(&o.stderr).contains("not a regular file"), "{cmd} {path}: {}", text(&o.stderr));
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_scene_that_is_probably_a_mistake_is_warned_about_not_refused() {
    let dir = folder("warnings");
    // (stderr with the folder taken out of the files' names)
    let warned = |name: &str, src: &str, args: &[&str]| -> (String, String) {
        let file = dir.join(name);
        std::fs::write(&file, src).unwrap();
        let f = file.display().to_string();
        let mut all = vec![args[0], f.as_str()];
        all.extend_from_slice(&args[1..]);
        let o = sdfray().args(&all).current_dir(&dir).output().unwrap();
        no_panic(&o);
        assert!(o.status.success(), "{name}: {}", text(&o.stderr));
        (text(&o.stdout), text(&o.stderr).replace(&format!("{}/", dir.display()), ""))
    };
    // an intersection of shapes that do not meet: empty bounds, and a warning at
    // the end of the script (a bare shape)
    let (out, err) = warned("empty.rhai", "sphere(1.0) & sphere(1.0).translate(5.0, 0.0, 0.0)", &["check"]);
    assert!(out.contains(", bounds empty, "), "{out}");
    assert_eq!(
        err,
        "warning: empty.rhai:1:1: the shape is empty (it intersects parts that do not overlap, or revolves a profile that lies wholly past the axis), so nothing will be drawn\n \
         1 | sphere(1.0) & sphere(1.0).translate(5.0, 0.0, 0.0)\n   | ^\n"
    );
    // a camera inside a solid, in check and before a render, at its `.camera(..)`
    let inside = "scene(sphere(5.0) | plane()).camera(look_at([0.0, 1.0, 0.0], [0.0, 1.0, 3.0], 40.0))";
    for args in [&["check"][..], &["render", "--size", "16x16", "-o", "inside.png"]] {
        let (_, err) = warned("inside.rhai", inside, args);
        assert!(
            err.starts_with("warning: inside.rhai:1:30: the camera is inside a shape (distance -4.000 at the eye"),
            "{args:?}: {err}"
        );
        assert!(err.ends_with(&format!(" 1 | {inside}\n   | {}^\n", " ".repeat(29))), "{err}");
    }
    // a camera the flags changed is theirs: no place in the file
    let (_, err) = warned("inside.rhai", inside, &["render", "--size", "16x16", "-o", "o.png", "--camera", "ortho"]);
    assert!(err.starts_with("warning: part of the orthographic view starts inside a shape"), "{err}");
    // the default camera inside: at the `scene(..)` call
    let (_, err) = warned("default.rhai", "let big = sphere(10.0);\nscene(big)", &["check"]);
    assert!(err.starts_with("warning: default.rhai:2:1: the camera is inside a shape"), "{err}");
    // an ε too fine for the scene's scale: at the `scene(..)` call, which made
    // the scene that large, when no `.settings(..)` set it
    let far = "let b = sphere(1.0).translate(1000000.0, 0.0, 0.0);\nscene(b)";
    let (_, err) = warned("far.rhai", far, &["check"]);
    assert!(err.starts_with("warning: far.rhai:2:1: the hit distance ε = 0.001 is below what f32 resolves"), "{err}");
    assert!(
        err.contains("(raise it, with --epsilon or the script's `march: #{ hit_epsilon: .. }` setting, to"),
        "{err}"
    );
    // a step scale that makes every ray crawl, at its `.settings(..)`; but where
    // the flags set the march, it is theirs, and has no place in the file
    let crawl = "scene(sphere(1.0)).settings(#{ march: #{ step_scale: 0.000001, max_steps: 1000000 } })";
    let (_, err) = warned("crawl.rhai", crawl, &["check"]);
    assert!(err.starts_with("warning: crawl.rhai:1:20: with step_scale 1e-6 a ray needs about 1151292"), "{err}");
    let (_, err) = warned(
        "plain.rhai",
        "scene(sphere(1.0)).settings(#{ spp: 1 })",
        &["render", "--size", "8x8", "--march", "fixed", "--fixed-step", "0.01", "-o", "f.png"],
    );
    assert!(err.starts_with("warning: with fixed steps of 0.01 a ray needs about 10000 steps"), "{err}");
    // a numeric tag nobody dressed, at the `.material(7)` that gave it
    let (_, err) = warned("bare.rhai", "scene(sphere(1.0).material(7) | plane())", &["check"]);
    assert!(err.starts_with("warning: bare.rhai:1:19: material tag 7 used but never given a material"), "{err}");
    // a material given to a tag no shape carries (a mistyped tag), at the
    // `scene.material(..)` that gave it, by check and render alike
    let given =
        "scene(sphere(1.0).material(3))\n    .material(3, rgb(0.9, 0.1, 0.1))\n    .material(7, rgb(0.2, 0.6, 0.9))";
    for args in [&["check"][..], &["render", "--size", "8x8", "-o", "g.png"]] {
        let (_, err) = warned("given.rhai", given, args);
        assert!(
            err.starts_with(
                "warning: given.rhai:3:6: material tag 7 given a material but no shape carries it: it shows nowhere"
            ),
            "{args:?}: {err}"
        );
    }
    // many of them: the first few and a count, at the first one's call
    let many = "let s = []; for i in 1..=30 { s.push(sphere(0.1).translate(i.to_float(), 0.0, 0.0).material(i)); }
                scene(union_all(s))";
    let col = many.find("material").unwrap() + 1;
    let (_, err) = warned("many.rhai", many, &["check"]);
    assert!(
        err.starts_with(&format!(
            "warning: many.rhai:1:{col}: material tags 1, 2, 3, 4, 5, 6, 7, 8, and 22 more used but never given a material"
        )),
        "{err}"
    );
    // a material no part shows, at the call that gave it; a figure's materials,
    // before its picture is drawn
    let twice = "scene(sphere(1.0).material(rgb(0.0, 0.0, 1.0)).material(rgb(1.0, 0.0, 0.0)))";
    let (_, err) = warned("twice.rhai", twice, &["check"]);
    let col = twice.rfind("material").unwrap() + 1;
    assert!(
        err.starts_with(&format!("warning: twice.rhai:1:{col}: material 2 (color 1.000, 0.000, 0.000) never seen")),
        "{err}"
    );
    let fig = "figure(circle(1.0).material(rgb(1.0, 0.0, 0.0)) | circle(0.5).translate([2.0, 0.0]))";
    let (_, err) = warned("fig.rhai", fig, &["render", "--size", "16x16", "-o", "fig.png"]);
    assert!(err.starts_with("warning: fig.rhai:1:20: a 2D figure draws its distance field"), "{err}");
    let (_, err) = warned("fig7.rhai", "figure(circle(1.0).material(7))", &["check"]);
    assert!(err.starts_with("warning: fig7.rhai:1:20: a 2D figure draws its distance field"), "{err}");
    // none for any example of the gallery
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    for e in std::fs::read_dir(&examples).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|x| x == "rhai") {
            let o = run(&["check", &path.display().to_string()]);
            assert!(o.status.success() && o.stderr.is_empty(), "{}: {}", path.display(), text(&o.stderr));
        }
    }
    // none of these for a plain scene
    let (_, err) = warned(
        "fine.rhai",
        "scene(sphere(1.0).material(7) | plane()).material(7, #{ color: rgb(1.0, 0.0, 0.0) })",
        &["check"],
    );
    assert_eq!(err, "");
    // a view straight down needs no up of its own
    let down = "scene(sphere(1.0) | plane()).camera(look_at([0.5, 4.0, 0.0], [0.5, 0.0, 0.0], 40.0))";
    let (_, err) = warned("down.rhai", down, &["render", "--size", "16x16", "-o", "down.png"]);
    assert_eq!(err, "");
}

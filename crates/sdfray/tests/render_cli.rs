//! `sdfray render`, `sdfray scenes` and `sdfray bench`, end to end: the real
//! binary run in a fresh temporary directory per test (removed afterwards).
//!
//! Covered: the no-argument default (the showcase at 960x540 in the working
//! directory), every render flag, PNG and EXR beauty output, AOVs read back with
//! the `exr` crate, `--stats` in both formats, every error path (exit code 2 and
//! exactly one line on stderr, `error: ` and then lowercase, never a panic), and
//! atomic output (no temporary file left behind; an existing output survives a
//! failed render unchanged).

use sdfray_render::{RenderOptions, decode_png, display_rgb8, render, scenes};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

const BIN: &str = env!("CARGO_BIN_EXE_sdfray");

/// A fresh directory under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> TempDir {
        static N: AtomicUsize = AtomicUsize::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed);
        let p = std::env::temp_dir().join(format!("sdfray-render-cli-{}-{n}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }

    fn path(&self) -> &Path {
        &self.0
    }

    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    /// File names in the directory, sorted.
    fn names(&self) -> Vec<String> {
        let mut v: Vec<String> =
            std::fs::read_dir(&self.0).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
        v.sort();
        v
    }

    /// No temporary file of an atomic write is left in the directory.
    fn assert_no_tmp(&self, ctx: &str) {
        let tmp: Vec<String> = self.names().into_iter().filter(|n| n.ends_with(".tmp") || n.contains(".tmp")).collect();
        assert!(tmp.is_empty(), "{ctx}: temporary files left behind: {tmp:?}");
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .env_remove("SDFRAY_NO_SIMD")
        .env_remove("SDFRAY_SIMD")
        .output()
        .unwrap_or_else(|e| panic!("cannot run {BIN}: {e}"))
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Run and expect success; returns (stdout, stderr).
fn ok(dir: &TempDir, args: &[&str]) -> (String, String) {
    let out = run(dir.path(), args);
    let (so, se) = (text(&out.stdout), text(&out.stderr));
    assert!(out.status.success(), "sdfray {args:?} failed ({:?}):\nstdout: {so}\nstderr: {se}", out.status);
    assert!(!se.contains("panicked"), "sdfray {args:?} panicked: {se}");
    dir.assert_no_tmp(&format!("sdfray {args:?}"));
    (so, se)
}

/// Run and expect the error contract: exit code 2, exactly one line on stderr,
/// `error: ` then a lowercase word, no panic, nothing on stdout. Returns the line.
fn fails(dir: &TempDir, args: &[&str]) -> String {
    let out = run(dir.path(), args);
    let (so, se) = (text(&out.stdout), text(&out.stderr));
    let ctx = format!("sdfray {args:?}");
    assert_eq!(out.status.code(), Some(2), "{ctx}: exit status {:?}, stderr: {se}", out.status);
    assert!(!se.contains("panicked"), "{ctx} panicked: {se}");
    assert!(so.is_empty(), "{ctx}: printed on stdout: {so}");
    let lines: Vec<&str> = se.lines().collect();
    assert_eq!(lines.len(), 1, "{ctx}: expected exactly one line on stderr, got:\n{se}");
    assert!(se.ends_with('\n'), "{ctx}: the error line is not terminated");
    let msg =
        lines[0].strip_prefix("error: ").unwrap_or_else(|| panic!("{ctx}: {se:?} does not start with \"error: \""));
    let first = msg.chars().next().unwrap_or_else(|| panic!("{ctx}: an empty error message"));
    assert!(!first.is_uppercase(), "{ctx}: the message starts with a capital: {msg:?}");
    assert!(
        first.is_lowercase() || first == '-' || first == '"',
        "{ctx}: the message does not start with a word: {msg:?}"
    );
    dir.assert_no_tmp(&ctx);
    msg.to_string()
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        b.len() > 24 && &b[..8] == b"\x89PNG\r\n\x1a\n" && &b[12..16] == b"IHDR",
        "{} is not a PNG",
        path.display()
    );
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

fn png_pixels(path: &Path) -> (u32, u32, Vec<u8>) {
    decode_png(&std::fs::read(path).unwrap()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// An EXR's size and channels by name (row-major, top row first).
fn read_exr(path: &Path) -> (usize, usize, BTreeMap<String, Vec<f32>>) {
    let image =
        exr::prelude::read_first_flat_layer_from_file(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let layer = &image.layer_data;
    let (w, h) = (layer.size.0, layer.size.1);
    let mut ch = BTreeMap::new();
    for c in &layer.channel_data.list {
        let v = match &c.sample_data {
            exr::prelude::FlatSamples::F32(v) => v.clone(),
            other => panic!("{}: channel {} is not f32: {other:?}", path.display(), c.name),
        };
        assert_eq!(v.len(), w * h, "{}: channel {} has the wrong length", path.display(), c.name);
        ch.insert(c.name.to_string(), v);
    }
    (w, h, ch)
}

// ---------------------------------------------------------------------------
// A small JSON reader for the `--stats json` and `bench --json` output.

#[derive(Clone, Debug, PartialEq)]
enum Json {
    Null,
    Bool(bool),
    Num(f64),
    Str(String),
    Arr(Vec<Json>),
    Obj(Vec<(String, Json)>),
}

impl Json {
    fn parse(s: &str) -> Json {
        let b = s.trim().as_bytes();
        let mut i = 0;
        let v = Json::value(b, &mut i);
        assert_eq!(i, b.len(), "trailing characters after JSON in {s:?}");
        v
    }

    fn ws(b: &[u8], i: &mut usize) {
        while *i < b.len() && b[*i].is_ascii_whitespace() {
            *i += 1;
        }
    }

    fn value(b: &[u8], i: &mut usize) -> Json {
        Json::ws(b, i);
        let v = match b.get(*i).copied() {
            Some(b'{') => {
                *i += 1;
                let mut items = Vec::new();
                Json::ws(b, i);
                if b.get(*i) == Some(&b'}') {
                    *i += 1;
                } else {
                    loop {
                        Json::ws(b, i);
                        let Json::Str(k) = Json::value(b, i) else { panic!("an object key must be a string") };
                        Json::ws(b, i);
                        assert_eq!(b.get(*i), Some(&b':'), "expected ':' at {i}");
                        *i += 1;
                        let v = Json::value(b, i);
                        assert!(items.iter().all(|(x, _): &(String, Json)| *x != k), "duplicate key {k:?}");
                        items.push((k, v));
                        Json::ws(b, i);
                        match b.get(*i) {
                            Some(b',') => *i += 1,
                            Some(b'}') => {
                                *i += 1;
                                break;
                            }
                            c => panic!("expected ',' or '}}' at {i}, got {c:?}"),
                        }
                    }
                }
                Json::Obj(items)
            }
            Some(b'[') => {
                *i += 1;
                let mut items = Vec::new();
                Json::ws(b, i);
                if b.get(*i) == Some(&b']') {
                    *i += 1;
                } else {
                    loop {
                        items.push(Json::value(b, i));
                        Json::ws(b, i);
                        match b.get(*i) {
                            Some(b',') => *i += 1,
                            Some(b']') => {
                                *i += 1;
                                break;
                            }
                            c => panic!("expected ',' or ']' at {i}, got {c:?}"),
                        }
                    }
                }
                Json::Arr(items)
            }
            Some(b'"') => {
                *i += 1;
                let start = *i;
                while b[*i] != b'"' {
                    assert_ne!(b[*i], b'\\', "escapes are not expected here");
                    *i += 1;
                }
                *i += 1;
                Json::Str(String::from_utf8(b[start..*i - 1].to_vec()).unwrap())
            }
            Some(b't') if b[*i..].starts_with(b"true") => {
                *i += 4;
                Json::Bool(true)
            }
            Some(b'f') if b[*i..].starts_with(b"false") => {
                *i += 5;
                Json::Bool(false)
            }
            Some(b'n') if b[*i..].starts_with(b"null") => {
                *i += 4;
                Json::Null
            }
            _ => {
                let start = *i;
                while *i < b.len() && matches!(b[*i], b'-' | b'+' | b'.' | b'e' | b'E' | b'0'..=b'9') {
                    *i += 1;
                }
                let s = std::str::from_utf8(&b[start..*i]).unwrap();
                Json::Num(s.parse().unwrap_or_else(|_| panic!("not a JSON number: {s:?} at {start}")))
            }
        };
        Json::ws(b, i);
        v
    }

    fn get(&self, key: &str) -> &Json {
        match self {
            Json::Obj(items) => items
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v)
                .unwrap_or_else(|| panic!("no key {key:?} in {self:?}")),
            _ => panic!("not an object: {self:?}"),
        }
    }

    fn num(&self, key: &str) -> f64 {
        match self.get(key) {
            Json::Num(n) => *n,
            v => panic!("{key} is not a number: {v:?}"),
        }
    }
}

const STATS_KEYS: [&str; 11] = [
    "width",
    "height",
    "spp",
    "rays",
    "hits",
    "out_of_steps",
    "mean_steps",
    "max_steps",
    "evals_per_pixel",
    "seconds",
    "mrays_per_s",
];

/// Check one stats object against the image it describes.
fn check_stats(j: &Json, w: u32, h: u32, spp: u32, ctx: &str) {
    for k in STATS_KEYS {
        let v = j.num(k);
        assert!(v.is_finite() && v >= 0.0, "{ctx}: {k} = {v}");
    }
    assert_eq!((j.num("width"), j.num("height"), j.num("spp")), (w as f64, h as f64, spp as f64), "{ctx}");
    let rays = j.num("rays");
    assert_eq!(rays, (w * h * spp) as f64, "{ctx}: one primary ray per sample");
    assert!(j.num("hits") + j.num("out_of_steps") <= rays, "{ctx}: more hits and step-outs than rays");
    assert!(j.num("mean_steps") <= j.num("max_steps"), "{ctx}: mean steps above the maximum");
    assert!(j.num("mean_steps") >= 1.0 || rays == 0.0, "{ctx}: every ray takes a step");
    assert!(j.num("evals_per_pixel") >= j.num("mean_steps") * spp as f64 * 0.99, "{ctx}: fewer evaluations than steps");
}

/// `--stats json` of a render, parsed.
fn stats(dir: &TempDir, args: &[&str]) -> Json {
    let mut a = args.to_vec();
    a.extend(["--stats", "json"]);
    let (so, _) = ok(dir, &a);
    let lines: Vec<&str> = so.lines().collect();
    assert_eq!(lines.len(), 1, "--stats json prints one line: {so}");
    Json::parse(lines[0])
}

// ---------------------------------------------------------------------------

#[test]
fn no_arguments_renders_the_showcase_at_960x540_in_the_working_directory() {
    let dir = TempDir::new("default");
    let (so, se) = ok(&dir, &[]);
    assert!(so.is_empty() && se.is_empty(), "the default render is quiet off a terminal: {so:?} {se:?}");
    assert_eq!(dir.names(), ["showcase.png"]);
    assert_eq!(png_size(&dir.join("showcase.png")), (960, 540));
    // `render` without flags is the same command
    let sub = TempDir::new("default-render");
    ok(&sub, &["render"]);
    assert_eq!(sub.names(), ["showcase.png"]);
    assert_eq!(std::fs::read(dir.join("showcase.png")).unwrap(), std::fs::read(sub.join("showcase.png")).unwrap());
    // and the help says so
    let (help, _) = ok(&dir, &["--help"]);
    assert!(help.contains("With no command, sdfray renders the built-in showcase to ./showcase.png"), "{help}");
}

#[test]
fn scenes_lists_all_seven_with_descriptions() {
    let dir = TempDir::new("scenes");
    let (so, _) = ok(&dir, &["scenes"]);
    let names: Vec<&str> = so.lines().map(|l| l.split_whitespace().next().unwrap_or("")).collect();
    let all = ["sphere", "showcase", "columns", "twist", "terrain", "fractal", "blobs-1000", "blobs-N"];
    assert_eq!(names, all, "{so}");
    assert!(so.ends_with("blobs-N      blobs-1000 with N spheres, N from 1 to 100000\n"), "{so}");
    for line in so.lines() {
        assert!(line.split_whitespace().count() >= 3, "a scene without a description: {line:?}");
    }
    assert!(dir.names().is_empty(), "`scenes` writes nothing");
}

#[test]
fn blobs_of_any_count_render_by_name() {
    // `blobs-N` is the culling benchmark's scene at any size, one name per count
    let dir = TempDir::new("blobs-n");
    for n in ["1", "40", "2500"] {
        let name = format!("blobs-{n}");
        let j = stats(&dir, &["render", "--scene", &name, "--size", "24x24", "--mode", "normals"]);
        let lib = sdfray_render::scenes::by_name(&name).unwrap().compile().unwrap();
        let f = sdfray_render::render(
            &lib,
            &sdfray_render::RenderOptions {
                mode: sdfray_render::Mode::Normals,
                ..sdfray_render::RenderOptions::new(24, 24)
            },
            &|_, _| {},
        )
        .unwrap();
        assert_eq!(j.num("hits"), f.stats.hits as f64, "{name}");
        assert!(f.stats.hits > 0, "{name}");
    }
}

#[test]
fn scene_output_and_size_flags_match_the_library_render() {
    let dir = TempDir::new("scene");
    for name in ["sphere", "twist", "blobs-1000"] {
        let out = format!("{name}-out.png");
        ok(&dir, &["render", "--scene", name, "-o", &out, "--size", "40x30"]);
        let (w, h, cli) = png_pixels(&dir.join(&out));
        assert_eq!((w, h), (40, 30));
        // the very image the library renders with the same defaults
        let c = scenes::by_name(name).unwrap().compile().unwrap();
        let f = render(&c, &RenderOptions::new(40, 30), &|_, _| {}).unwrap();
        assert_eq!(cli, display_rgb8(&f, &c.scene().settings), "{name}: the CLI image differs from the library's");
    }
    // without -o the image is SCENE.png in the working directory; sizes are WxH or WXH
    ok(&dir, &["render", "--scene", "columns", "--size", "17X9"]);
    assert_eq!(png_size(&dir.join("columns.png")), (17, 9));
    // an output in a subdirectory that exists
    std::fs::create_dir(dir.join("sub")).unwrap();
    ok(&dir, &["render", "--scene", "sphere", "--size", "8x6", "--output", "sub/s.png"]);
    assert_eq!(png_size(&dir.join("sub/s.png")), (8, 6));
}

#[test]
fn spp_changes_the_rays_and_the_image() {
    let dir = TempDir::new("spp");
    let one = stats(&dir, &["render", "--scene", "sphere", "--size", "24x16", "--spp", "1", "-o", "a.png"]);
    check_stats(&one, 24, 16, 1, "--spp 1");
    let four = stats(&dir, &["render", "--scene", "sphere", "--size", "24x16", "--spp", "4", "-o", "b.png"]);
    check_stats(&four, 24, 16, 4, "--spp 4");
    assert_ne!(png_pixels(&dir.join("a.png")).2, png_pixels(&dir.join("b.png")).2, "4 spp looks exactly like 1 spp");
}

/// The distance to the ground y = 0 of the centre column's ray in row `py` of an
/// image `h` high, for the `sphere` scene's camera (eye (0, 1.5, −4), target
/// (0, 1, 0), 45°), by the pinned camera formula (in the centre column sx = 0).
fn ground_t(h: usize, py: usize) -> f32 {
    let forward = glam::Vec3::new(0.0, -0.5, 4.0).normalize();
    let right = forward.cross(glam::Vec3::Y).normalize();
    let up = right.cross(forward);
    let sy = (1.0 - (py as f32 + 0.5) / h as f32 * 2.0) * 22.5f32.to_radians().tan();
    let dir = (forward + sy * up).normalize();
    -1.5 / dir.y
}

#[test]
fn aovs_are_written_beside_the_image_as_valid_exr() {
    let dir = TempDir::new("aov");
    // an odd size: the centre pixel's ray is the camera's forward axis, which meets
    // the sphere of radius 1 at (0, 1, 0) from the eye (0, 1.5, −4) at √16.25 − 1
    let (w, h) = (65usize, 49usize);
    ok(
        &dir,
        &["render", "--scene", "sphere", "--size", "65x49", "-o", "img.png", "--aov", "depth,normal,steps,material"],
    );
    assert_eq!(dir.names(), ["img.depth.exr", "img.material.exr", "img.normal.exr", "img.png", "img.steps.exr"]);
    let centre = (h / 2) * w + w / 2;
    let (top_left, bottom) = (0, (h - 1) * w + w / 2);

    let (ew, eh, depth) = read_exr(&dir.join("img.depth.exr"));
    assert_eq!((ew, eh), (w, h));
    assert_eq!(depth.keys().collect::<Vec<_>>(), ["Z"]);
    let z = &depth["Z"];
    let t = 16.25f32.sqrt() - 1.0;
    assert!((z[centre] - t).abs() < 2e-3, "centre depth {} vs analytic {t}", z[centre]);
    assert_eq!(z[top_left], f32::INFINITY, "the sky has infinite depth");
    let t_ground = ground_t(h, h - 1);
    assert!((z[bottom] - t_ground).abs() < 1e-2, "bottom depth {} vs the ground's {t_ground}", z[bottom]);

    let (_, _, normal) = read_exr(&dir.join("img.normal.exr"));
    assert_eq!(normal.keys().collect::<Vec<_>>(), ["B", "G", "R"]);
    let n = [normal["R"][centre], normal["G"][centre], normal["B"][centre]];
    let want = [0.0, 0.5 / 16.25f32.sqrt(), -4.0 / 16.25f32.sqrt()];
    assert!(n.iter().zip(want).all(|(a, b)| (a - b).abs() < 5e-3), "centre normal {n:?} vs {want:?}");
    assert_eq!([normal["R"][top_left], normal["G"][top_left], normal["B"][top_left]], [0.0; 3]);
    assert!((normal["G"][bottom] - 1.0).abs() < 1e-3, "the ground's normal is +y");

    let (_, _, steps) = read_exr(&dir.join("img.steps.exr"));
    assert_eq!(steps.keys().collect::<Vec<_>>(), ["Y"]);
    assert!(steps["Y"].iter().all(|&s| (1.0..=256.0).contains(&s) && s.fract() == 0.0), "steps are whole and in range");
    assert!(steps["Y"][centre] <= 4.0, "head-on at an exact sphere takes a few steps, not {}", steps["Y"][centre]);

    let (_, _, material) = read_exr(&dir.join("img.material.exr"));
    assert_eq!(material.keys().collect::<Vec<_>>(), ["Y"]);
    assert_eq!((material["Y"][centre], material["Y"][bottom], material["Y"][top_left]), (1.0, 2.0, -1.0));

    // one AOV alone, repeated names collapse, and AOVs beside an EXR beauty
    ok(
        &dir,
        &["render", "--scene", "sphere", "--size", "8x8", "-o", "one.exr", "--aov", "depth,depth", "--aov", "steps"],
    );
    for f in ["one.exr", "one.depth.exr", "one.steps.exr"] {
        assert!(dir.join(f).is_file(), "{f} missing: {:?}", dir.names());
    }
    assert!(!dir.join("one.normal.exr").exists());
}

#[test]
fn exr_beauty_is_linear_float_rgb() {
    let dir = TempDir::new("exr");
    ok(&dir, &["render", "--scene", "sphere", "--size", "32x24", "-o", "b.exr"]);
    let (w, h, ch) = read_exr(&dir.join("b.exr"));
    assert_eq!((w, h), (32, 24));
    assert_eq!(ch.keys().collect::<Vec<_>>(), ["B", "G", "R"]);
    for (k, v) in &ch {
        assert!(v.iter().all(|x| x.is_finite() && *x >= 0.0), "channel {k} has a negative or non-finite value");
    }
    // linear: the sky at the top is bright blue-white, and not tone mapped to ≤ 1 by force
    let top = [ch["R"][0], ch["G"][0], ch["B"][0]];
    assert!(top[2] > top[0] && top[2] > 0.5, "the sky pixel {top:?}");
    // an upper-case extension is an EXR too
    ok(&dir, &["render", "--scene", "sphere", "--size", "4x4", "-o", "c.EXR"]);
    assert_eq!(read_exr(&dir.join("c.EXR")).0, 4);
    // a visualization's EXR shows its PNG's picture: the linear values, encoded
    // for the screen as a viewer does, are the PNG's bytes
    for mode in ["depth", "normals", "steps"] {
        for out in ["v.png", "v.exr"] {
            ok(&dir, &["render", "--scene", "sphere", "--size", "16x12", "--mode", mode, "-o", out]);
        }
        let (_, _, png) = png_pixels(&dir.join("v.png"));
        let (_, _, exr) = read_exr(&dir.join("v.exr"));
        for (i, px) in png.chunks(3).enumerate() {
            for (c, name) in ["R", "G", "B"].iter().enumerate() {
                let shown = sdfray_render::color::to_u8(sdfray_render::color::srgb_encode(exr[*name][i]));
                assert!(shown.abs_diff(px[c]) <= 1, "{mode} pixel {i} {name}: exr shows {shown}, png {}", px[c]);
            }
        }
    }
}

#[test]
fn march_methods_and_their_parameters_change_the_work() {
    let dir = TempDir::new("march");
    let base = ["render", "--scene", "sphere", "--size", "48x32", "--mode", "depth", "-o", "m.png"];
    let with = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        let j = stats(&dir, &a);
        check_stats(&j, 48, 32, 1, &format!("{extra:?}"));
        j
    };
    let sphere = with(&["--march", "sphere"]);
    let default = with(&[]);
    assert_eq!(sphere.num("mean_steps"), default.num("mean_steps"), "sphere tracing is the default");
    let fixed = with(&["--march", "fixed"]);
    let fixed_fine = with(&["--march", "fixed", "--fixed-step", "0.02"]);
    assert!(fixed.num("mean_steps") > 2.0 * sphere.num("mean_steps"), "the fixed step is the slow baseline");
    assert!(fixed_fine.num("mean_steps") > fixed.num("mean_steps"), "a smaller --fixed-step takes more steps");
    let relaxed = with(&["--march", "relaxed"]);
    let relaxed_19 = with(&["--march", "relaxed", "--relaxation", "1.9"]);
    let relaxed_1 = with(&["--march", "relaxed", "--relaxation", "1"]);
    assert_eq!(relaxed_1.num("mean_steps"), sphere.num("mean_steps"), "ω = 1 is plain sphere tracing");
    assert_ne!(relaxed.num("mean_steps"), sphere.num("mean_steps"), "--march relaxed changes the steps");
    assert_ne!(relaxed_19.num("mean_steps"), relaxed.num("mean_steps"), "--relaxation changes the steps");
    // over-relaxation finds the same surfaces (the fixed step runs out of steps on far ones)
    for j in [&relaxed, &relaxed_19] {
        assert!((j.num("hits") - sphere.num("hits")).abs() <= 0.03 * sphere.num("hits"), "hits {j:?} vs {sphere:?}");
    }
}

#[test]
fn a_scene_s_own_method_takes_its_parameter_flag() {
    let dir = TempDir::new("own-method");
    std::fs::write(
        dir.join("r.rhai"),
        "scene(sphere(1.0)).settings(#{ march: #{ method: \"relaxed\", omega: 1.9 } })\n",
    )
    .unwrap();
    std::fs::write(dir.join("f.rhai"), "scene(sphere(1.0)).settings(#{ march: #{ method: \"fixed\", step: 0.1 } })\n")
        .unwrap();
    let base = ["render", "r.rhai", "--size", "48x32", "--mode", "depth", "-o", "m.png"];
    let with = |file: &str, extra: &[&str]| {
        let mut a = base.to_vec();
        a[1] = file;
        a.extend_from_slice(extra);
        stats(&dir, &a).num("mean_steps")
    };
    let own = with("r.rhai", &[]);
    // the flag overrides the scene's ω without --march; --march relaxed alone keeps it
    assert_ne!(with("r.rhai", &["--relaxation", "1.2"]), own, "--relaxation changes a relaxed scene's steps");
    assert_eq!(with("r.rhai", &["--relaxation", "1.9"]), own, "the scene's ω is 1.9");
    assert_eq!(with("r.rhai", &["--march", "relaxed"]), own, "--march relaxed keeps the scene's ω");
    assert_ne!(with("r.rhai", &["--march", "relaxed", "--relaxation", "1.6"]), own);
    let fixed = with("f.rhai", &[]);
    assert_ne!(with("f.rhai", &["--fixed-step", "0.05"]), fixed, "--fixed-step changes a fixed scene's steps");
    assert_eq!(with("f.rhai", &["--march", "fixed"]), fixed, "--march fixed keeps the scene's step");
    // a scene that marches otherwise says so
    let msg = fails(&dir, &["render", "f.rhai", "--size", "8x8", "--relaxation", "1.2"]);
    assert!(msg.contains("--relaxation needs --march relaxed (the scene marches fixed)"), "{msg}");
    let msg = fails(&dir, &["render", "r.rhai", "--size", "8x8", "--fixed-step", "0.1"]);
    assert!(msg.contains("--fixed-step needs --march fixed (the scene marches relaxed)"), "{msg}");
    let msg = fails(&dir, &["render", "r.rhai", "--size", "8x8", "--march", "sphere", "--relaxation", "1.2"]);
    assert!(msg.ends_with("--relaxation needs --march relaxed"), "{msg}");
}

#[test]
fn a_flag_s_bad_value_is_the_flag_s_error_not_the_scene_file_s() {
    let dir = TempDir::new("flag-values");
    std::fs::write(dir.join("s.rhai"), "let ball = sphere(1.0);\nscene(ball)\n").unwrap();
    for (flags, want) in [
        (&["--max-steps", "0"][..], "--max-steps: max steps must be between 1 and"),
        (&["--spp", "0"], "--spp: samples per pixel must be between 1 and 1024, got 0"),
        (&["--epsilon", "0"], "--epsilon: hit epsilon must be positive and finite, got 0"),
        // (a number past f32's range is named as written, not as the inf it reads as)
        (&["--epsilon", "NaN"], "'--epsilon <E>': NaN is not a number"),
        (&["--max-distance", "1e39"], "'--max-distance <D>': 1e39 is not a finite number"),
        (&["--max-distance", "0"], "--max-distance: max distance must be positive"),
        (&["--march", "relaxed", "--relaxation", "2"], "--relaxation: relaxation omega must be in [1, 2), got 2"),
        (&["--march", "fixed", "--fixed-step", "0"], "--fixed-step: fixed step must be positive"),
        (&["--camera", "ortho", "--view-height", "0"], "--view-height: view height must be positive"),
    ] {
        let mut args = vec!["render", "s.rhai", "--size", "8x8", "-o", "x.png"];
        args.extend_from_slice(flags);
        let msg = fails(&dir, &args);
        assert!(msg.contains(want), "{flags:?}: {msg}");
        // (not placed in the file, which is fine)
        assert!(!msg.contains("s.rhai:"), "{flags:?}: {msg}");
    }
    // the scene's own bad setting is still the scene's, placed in it
    std::fs::write(dir.join("b.rhai"), "scene(sphere(1.0))\n    .settings(#{ march: #{ max_steps: 0 } })\n").unwrap();
    let out = run(dir.path(), &["render", "b.rhai", "--size", "8x8", "-o", "x.png", "--spp", "2"]);
    let msg = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{msg}");
    assert!(msg.starts_with("error: b.rhai:2:6: settings: max steps must be between"), "{msg}");
    // numbers clap alone would take for flags: a signed exponent, a leading dot
    for (flags, want) in [
        (&["--epsilon", "-1e-3"][..], "--epsilon: hit epsilon must be positive and finite, got -0.001"),
        (&["--max-distance", "-.5"], "--max-distance: max distance must be positive"),
        // (named as typed)
        (&["--epsilon", "-1e+39"], "'--epsilon <E>': -1e+39 is not a finite number"),
    ] {
        let mut args = vec!["render", "s.rhai", "--size", "8x8", "-o", "x.png"];
        args.extend_from_slice(flags);
        let msg = fails(&dir, &args);
        assert!(msg.contains(want), "{flags:?}: {msg}");
    }
    // an output that names a folder, however spelt, is refused before the render
    for out in ["x.png/", "x.png/."] {
        let msg = fails(&dir, &["render", "s.rhai", "--size", "8x8", "-o", out]);
        assert!(msg.contains("output path has no file name"), "{out}: {msg}");
    }
    // a warning that a flag's value caused is not placed in the file either (a
    // hit distance wider than the scene puts the eye "on a surface")
    let (_, err) = ok(&dir, &["render", "s.rhai", "--size", "8x8", "-o", "x.png", "--epsilon", "3e38"]);
    assert!(err.contains("within the hit distance"), "{err}");
    assert!(!err.contains("s.rhai:"), "{err}");
}

#[test]
fn epsilon_max_steps_and_max_distance_are_the_three_stop_conditions() {
    let dir = TempDir::new("stop");
    let base = ["render", "--scene", "sphere", "--size", "48x32", "--mode", "depth", "-o", "s.png"];
    let with = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        stats(&dir, &a)
    };
    let loose = with(&["--epsilon", "0.01"]);
    let tight = with(&["--epsilon", "0.00001", "--max-steps", "5000"]);
    assert!(tight.num("mean_steps") > loose.num("mean_steps"), "a smaller epsilon takes more steps");
    let few = with(&["--max-steps", "3"]);
    assert!(few.num("max_steps") <= 3.0, "--max-steps 3: {few:?}");
    assert!(few.num("hits") < loose.num("hits"), "three steps reach fewer surfaces");
    // the sphere's front is 3.03 from the eye and the ground further: nothing within 2
    let near = with(&["--max-distance", "2"]);
    assert_eq!(near.num("hits"), 0.0, "--max-distance 2: {near:?}");
    let far = with(&["--max-distance", "1000", "--max-steps", "2000"]);
    assert!(far.num("hits") > loose.num("hits") * 0.9);
}

#[test]
fn normal_estimators_give_nearly_the_same_normals() {
    let dir = TempDir::new("normals");
    let mut got = Vec::new();
    for n in ["central", "forward", "tetra"] {
        let out = format!("{n}.png");
        ok(&dir, &["render", "--scene", "sphere", "--size", "33x25", "--normals", n, "-o", &out, "--aov", "normal"]);
        let (_, _, ch) = read_exr(&dir.join(&format!("{n}.normal.exr")));
        got.push(ch);
    }
    let centre = 12 * 33 + 16;
    for ch in &got[1..] {
        for k in ["R", "G", "B"] {
            assert!((ch[k][centre] - got[0][k][centre]).abs() < 5e-3, "{k} at the centre differs between estimators");
        }
    }
    // and they are three computations, no two of them the same
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        assert!(got[a] != got[b], "estimators {a} and {b} give bit-identical normals");
    }
    // `tetrahedron`, as scene files spell it, is the same estimator
    ok(
        &dir,
        &[
            "render",
            "--scene",
            "sphere",
            "--size",
            "33x25",
            "--normals",
            "tetrahedron",
            "-o",
            "t.png",
            "--aov",
            "normal",
        ],
    );
    assert!(read_exr(&dir.join("t.normal.exr")).2 == got[2], "--normals tetrahedron is not tetra");
}

#[test]
fn thread_counts_give_identical_images() {
    let dir = TempDir::new("threads");
    for n in ["1", "2", "3"] {
        ok(&dir, &["render", "--scene", "showcase", "--size", "48x27", "--threads", n, "-o", &format!("t{n}.png")]);
    }
    let one = std::fs::read(dir.join("t1.png")).unwrap();
    assert_eq!(one, std::fs::read(dir.join("t2.png")).unwrap(), "1 and 2 threads differ");
    assert_eq!(one, std::fs::read(dir.join("t3.png")).unwrap(), "1 and 3 threads differ");
}

#[test]
fn modes_show_depth_normals_and_steps() {
    let dir = TempDir::new("modes");
    let (w, h) = (33usize, 25usize);
    let mut imgs = BTreeMap::new();
    for m in ["shaded", "depth", "normals", "steps"] {
        ok(&dir, &["render", "--scene", "sphere", "--size", "33x25", "--mode", m, "-o", &format!("{m}.png")]);
        imgs.insert(m, png_pixels(&dir.join(&format!("{m}.png"))).2);
    }
    let px = |m: &str, i: usize| [imgs[m][3 * i], imgs[m][3 * i + 1], imgs[m][3 * i + 2]];
    let centre = (h / 2) * w + w / 2;
    // the sky: black in depth and normals, the sky colour when shaded
    assert_eq!(px("depth", 0), [0, 0, 0]);
    assert_eq!(px("normals", 0), [0, 0, 0]);
    assert!(px("shaded", 0)[2] > 150, "a shaded sky is bright");
    // depth: grey, 1 − √(t / max distance)
    let d = px("depth", centre);
    let want = (255.0 * (1.0 - ((16.25f32.sqrt() - 1.0) / 100.0).sqrt())).round() as i32;
    assert!(d[0] == d[1] && d[1] == d[2] && (d[0] as i32 - want).abs() <= 1, "centre depth colour {d:?} vs {want}");
    // normals: n·½ + ½ encoded as it is
    let n = px("normals", centre);
    let want = [0.5, 0.5 + 0.25 / 16.25f32.sqrt(), 0.5 - 2.0 / 16.25f32.sqrt()].map(|v| (v * 255.0).round() as i32);
    assert!(n.iter().zip(want).all(|(a, b)| (*a as i32 - b).abs() <= 2), "normal colour {n:?} vs {want:?}");
    // steps: a heatmap, cooler where the ray hit the sphere head-on than at the horizon
    assert_ne!(imgs["steps"], imgs["depth"]);
    assert!(imgs.values().collect::<std::collections::BTreeSet<_>>().len() == 4, "the modes must differ");
}

#[test]
fn camera_projection_and_view_height() {
    let dir = TempDir::new("camera");
    let r = |extra: &[&str], out: &str| {
        let mut a = vec!["render", "--scene", "sphere", "--size", "32x24", "-o", out];
        a.extend_from_slice(extra);
        ok(&dir, &a);
        png_pixels(&dir.join(out)).2
    };
    let persp = r(&[], "p.png");
    assert_eq!(persp, r(&["--camera", "perspective"], "p2.png"), "the sphere scene's camera is perspective");
    let ortho = r(&["--camera", "ortho"], "o.png");
    let ortho3 = r(&["--camera", "ortho", "--view-height", "3"], "o3.png");
    let ortho6 = r(&["--camera", "ortho", "--view-height", "6"], "o6.png");
    assert_ne!(persp, ortho);
    assert_ne!(ortho3, ortho6, "--view-height changes the view");
    // the orthographic scene can be seen in perspective too
    ok(&dir, &["render", "--scene", "blobs-1000", "--size", "16x16", "--camera", "perspective", "-o", "bp.png"]);
    ok(
        &dir,
        &[
            "render",
            "--scene",
            "blobs-1000",
            "--size",
            "16x16",
            "--camera",
            "ortho",
            "--view-height",
            "1",
            "-o",
            "bo.png",
        ],
    );
    assert_ne!(png_pixels(&dir.join("bp.png")).2, png_pixels(&dir.join("bo.png")).2);
    // a scene whose own camera is orthographic takes --view-height as it is
    ok(&dir, &["render", "--scene", "blobs-1000", "--size", "16x16", "--view-height", "1", "-o", "bv.png"]);
    assert_eq!(png_pixels(&dir.join("bv.png")).2, png_pixels(&dir.join("bo.png")).2);
}

#[test]
fn pruning_on_and_off_give_the_same_picture() {
    let dir = TempDir::new("prune");
    for scene in ["showcase", "blobs-1000"] {
        let on = stats(&dir, &["render", "--scene", scene, "--size", "64x36", "--prune", "on", "-o", "on.png"]);
        let off = stats(&dir, &["render", "--scene", scene, "--size", "64x36", "--prune", "off", "-o", "off.png"]);
        // (the same picture, from less work: the flag is not ignored)
        assert!(
            on.num("evals_per_pixel") < 0.9 * off.num("evals_per_pixel"),
            "{scene}: pruning took {} evaluations a pixel, none pruned {}",
            on.num("evals_per_pixel"),
            off.num("evals_per_pixel")
        );
        let (a, b) = (png_pixels(&dir.join("on.png")).2, png_pixels(&dir.join("off.png")).2);
        let off = a
            .chunks(3)
            .zip(b.chunks(3))
            .filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| x.abs_diff(*y) > 8))
            .count();
        assert!(off * 100 <= a.len() / 3, "{scene}: {off} pixels differ with --prune off");
    }
}

/// On a terminal (a pseudo-terminal from util-linux's `script`, which Debian
/// always has) `render` ends by saying what it wrote; to a pipe it says nothing.
#[cfg(target_os = "linux")]
#[test]
fn an_interactive_render_says_what_it_wrote() {
    let dir = TempDir::new("tty");
    // (the binary's path quoted for the shell `script` runs it with)
    let cmd = format!("'{}' render --scene sphere --size 24x12 -o a.png --aov depth", BIN.replace('\'', "'\\''"));
    let out = Command::new("script").args(["-qec", &cmd, "/dev/null"]).current_dir(dir.path()).output();
    let out = out.expect("util-linux's script runs the binary on a pseudo-terminal");
    assert!(out.status.success(), "{}", text(&out.stderr));
    let said = text(&out.stdout);
    assert!(said.contains("wrote a.png, a.depth.exr (24x12 in "), "{said:?}");
    assert_eq!(dir.names(), ["a.depth.exr", "a.png"]);
    let (so, se) = ok(&dir, &["render", "--scene", "sphere", "--size", "24x12", "-o", "a.png"]);
    assert!(so.is_empty() && se.is_empty(), "{so:?} {se:?}");
}

#[test]
fn stats_print_one_line_as_text_or_json() {
    let dir = TempDir::new("stats");
    let (so, se) = ok(&dir, &["render", "--scene", "sphere", "--size", "20x10", "--stats", "-o", "a.png"]);
    assert!(so.is_empty(), "--stats prints text on stderr only: {so:?}");
    assert_eq!(se.lines().count(), 1, "{se}");
    assert!(se.contains("20x10") && se.contains("rays") && se.contains("Mrays/s"), "{se}");
    let (so, se) = ok(&dir, &["render", "--scene", "sphere", "--size", "20x10", "--stats", "text", "-o", "a.png"]);
    assert!(so.is_empty() && se.lines().count() == 1);
    let (so, se) = ok(&dir, &["render", "--scene", "sphere", "--size", "20x10", "--stats", "json", "-o", "a.png"]);
    assert!(se.is_empty(), "--stats json prints on stdout only: {se:?}");
    let j = Json::parse(so.trim());
    check_stats(&j, 20, 10, 1, "--stats json");
    let Json::Obj(items) = &j else { unreachable!() };
    for k in STATS_KEYS {
        assert!(items.iter().any(|(x, _)| x == k), "--stats json lacks {k}: {so}");
    }
    // rays that run out of steps are counted: a budget of 12 leaves more of the
    // floor's rays short than the scene's own (with which only some grazing the
    // horizon run out)
    let few = stats(&dir, &["render", "--scene", "sphere", "--size", "20x10", "--max-steps", "12", "-o", "c.png"]);
    assert!(few.num("out_of_steps") > 10.0 && j.num("out_of_steps") < few.num("out_of_steps"), "{few:?} {j:?}");
    let (_, se) =
        ok(&dir, &["render", "--scene", "sphere", "--size", "20x10", "--max-steps", "12", "--stats", "-o", "c.png"]);
    assert!(se.contains("% out of steps"), "{se}");
    // a shaded showcase also casts secondary rays
    let j = stats(&dir, &["render", "--size", "20x10", "--spp", "2", "-o", "b.png"]);
    check_stats(&j, 20, 10, 2, "showcase --spp 2");
    assert!(j.num("hits") > 0.0 && j.num("seconds") > 0.0 && j.num("mrays_per_s") > 0.0);
}

#[test]
fn every_error_path_exits_2_with_one_lowercase_line() {
    let dir = TempDir::new("errors");
    let r = |extra: &[&str]| {
        let mut a = vec!["render", "--scene", "sphere"];
        if !extra.contains(&"-o") {
            a.extend(["-o", "out.png"]);
        }
        if !extra.contains(&"--size") {
            a.extend(["--size", "8x8"]);
        }
        a.extend_from_slice(extra);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["render".into(), "--scene".into(), "nope".into(), "--size".into(), "8x8".into()], "unknown scene"),
        (vec!["render".into(), "--scene".into(), "blobs-0".into(), "--size".into(), "8x8".into()], "blobs-N"),
        (vec!["render".into(), "--scene".into(), "blobs-100001".into(), "--size".into(), "8x8".into()], "blobs-N"),
        (vec!["render".into(), "--scene".into(), "blobs-01".into(), "--size".into(), "8x8".into()], "blobs-N"),
        (vec!["render".into(), "--scene".into(), "blobs-+5".into(), "--size".into(), "8x8".into()], "blobs-N"),
        (r(&["--size", "0x0"]), "--size: the width"),
        (r(&["--size", "100000x100000"]), "--size: image size must be between 1x1 and 16384x16384"),
        (r(&["--size", "abc"]), "--size must look like 640x480, got \"abc\""),
        (r(&["--size", "8x"]), "--size must look like 640x480"),
        // a side that does not fit, or is negative, is named (not "a bad format",
        // nor clap's "unexpected argument")
        (r(&["--size", "4294967296x1"]), "the width 4294967296 is too large"),
        (r(&["--size", "-5x10"]), "the width must be a positive number of pixels, got -5"),
        (r(&["--size", "10x-3"]), "the height must be a positive number of pixels, got -3"),
        (r(&["--size", "0x0"]), "the width must be a positive number of pixels, got 0"),
        (r(&["--size", "10x0"]), "the height must be a positive number of pixels, got 0"),
        (r(&["--size", "-o", "x.png"]), "got the flag \"-o\": give the size right after --size"),
        (r(&["--size", "--spp", "2"]), "got the flag \"--spp\": give the size right after --size"),
        (r(&["--aov", "bogus"]), "aov"),
        (r(&["--aov", "depth,bogus"]), "aov"),
        (r(&["--aov", ""]), "--aov got an empty name"),
        (r(&["--aov", "depth,,normal"]), "--aov got an empty name"),
        (r(&["-o", "out.jpg"]), ".png or .exr"),
        // a misspelt flag or command keeps clap's suggestion, on the one line
        (r(&["--sise", "8x8"]), "unexpected argument '--sise' found; tip: a similar argument exists: '--size'"),
        (vec!["rendr".into()], "unrecognized subcommand 'rendr'; tip: a similar subcommand exists: 'render'"),
        // render's arguments with no command name it (the one that runs with none)
        (
            vec!["--scene".into(), "sphere".into()],
            "unexpected argument '--scene' found (did you mean `sdfray render --scene sphere`?)",
        ),
        (vec!["my scene.rhai".into()], "unrecognized subcommand 'my scene.rhai' (did you mean `sdfray render …`?)"),
        (vec!["--bogus".into()], "unexpected argument '--bogus' found (see --help)"),
        // a point of −inf, which clap took for a flag, is told as probe tells inf
        (
            vec!["probe".into(), "a.rhai".into(), "0".into(), "-inf".into(), "0".into()],
            "the point must be finite and within ±1e18 on every axis, got 0 -inf 0",
        ),
        // a point with commas, as the figures' flags take one
        (
            vec!["probe".into(), "a.rhai".into(), "1,2".into(), "3".into()],
            "(give the point as X Y Z, separated by spaces: sdfray probe scene.rhai 0 1.5 0)",
        ),
        (r(&["-o", "out"]), ".png or .exr"),
        (r(&["-o", ".png"]), "output needs a name before its extension, got .png"),
        (r(&["--threads", "0"]), "--threads must be between 1 and 1024"),
        (r(&["--epsilon", "-1"]), "epsilon"),
        (r(&["--epsilon=-1"]), "epsilon"),
        (r(&["--epsilon", "0"]), "epsilon"),
        (r(&["--max-steps", "0"]), "max steps"),
        (r(&["--march", "relaxed", "--relaxation", "2.5"]), "relaxation"),
        (r(&["--march", "relaxed", "--relaxation", "0.5"]), "relaxation"),
        (r(&["--march", "fixed", "--fixed-step", "0"]), "fixed step"),
        (r(&["--max-distance", "0"]), "max distance"),
        (r(&["--spp", "0"]), "samples per pixel"),
        (r(&["--spp", "4294967297"]), "invalid value '4294967297' for '--spp <N>': is too large"),
        (r(&["--max-steps", "2.5"]), "invalid value '2.5' for '--max-steps <N>': must be a whole number"),
        (r(&["--spp", "+"]), "invalid value '+' for '--spp <N>': must be a whole number"),
        (r(&["--spp", "++5"]), "invalid value '++5' for '--spp <N>': must be a whole number"),
        (r(&["--view-height", "2"]), "--view-height needs an orthographic camera: add --camera ortho"),
        (r(&["--camera", "perspective", "--view-height", "2"]), "not --camera perspective's"),
        (r(&["--camera", "ortho", "--view-height", "0"]), "view height"),
        (r(&["-o", "missing/deeper/out.png"]), "does not exist"),
        // a negative count is named as such (clap alone would call it an unknown flag)
        (r(&["--spp", "-1"]), "must not be negative"),
        (r(&["--threads", "-2"]), "must not be negative"),
        (r(&["--max-steps", "1.5"]), "whole number"),
        (r(&["--stats", "yaml"]), "text or json"),
    ];
    for (args, needle) in &cases {
        let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        let msg = fails(&dir, &a);
        assert!(msg.contains(needle), "sdfray {a:?}: {msg:?} does not mention {needle:?}");
        assert!(dir.names().is_empty(), "sdfray {a:?} left files: {:?}", dir.names());
    }
    // the missing output directory is not created
    assert!(!dir.join("missing").exists());
    // an unwritable place: a directory where the file should go
    std::fs::create_dir(dir.join("taken.png")).unwrap();
    let msg = fails(&dir, &["render", "--scene", "sphere", "--size", "8x8", "-o", "taken.png"]);
    assert!(msg.contains("taken.png"), "{msg}");
    assert!(dir.join("taken.png").is_dir(), "the directory in the way survives");
    // and a file where its folder should be
    std::fs::write(dir.join("plain"), "x").unwrap();
    let msg = fails(&dir, &["render", "--scene", "sphere", "--size", "8x8", "-o", "plain/out.png"]);
    assert!(msg.contains("the output's folder is not a directory: plain"), "{msg}");
    #[cfg(target_os = "linux")]
    {
        // and a file system that refuses new files, even to root
        let msg =
            fails(&dir, &["render", "--scene", "sphere", "--size", "8x8", "-o", "/proc/sdfray-render-cli-test.png"]);
        assert!(msg.starts_with("cannot"), "{msg}");
    }
}

#[test]
fn a_steep_field_renders_with_a_warning() {
    let dir = TempDir::new("steep");
    // squashed to a thousandth: L = 1000 near the sphere (the floor's is 1); the
    // warning stands at the squashing call
    std::fs::write(dir.join("flat.rhai"), "plane([0, 1, 0], 0.0) | sphere(1.0).scale_xyz([1, 1, 0.001])").unwrap();
    std::fs::write(dir.join("fine.rhai"), "plane([0, 1, 0], 0.0) | sphere(1.0)").unwrap();
    let out = run(dir.path(), &["render", "flat.rhai", "--size", "16x12"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(err.contains("warning: flat.rhai:1:37: part of the field has Lipschitz bound 1000"), "{err}");
    let out = run(dir.path(), &["render", "fine.rhai", "--size", "16x12"]);
    assert!(!text(&out.stderr).contains("warning"), "{}", text(&out.stderr));
    // check says so too, beside its summary
    let out = run(dir.path(), &["check", "flat.rhai"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("ok: 3D"), "{}", text(&out.stdout));
    assert!(
        text(&out.stderr).contains("warning: flat.rhai:1:37: part of the field has Lipschitz bound 1000"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn scene_file_mistakes_get_a_hint() {
    let dir = TempDir::new("hints");
    // a limit bounds a script: a standard scene has none to bound
    assert!(
        fails(&dir, &["render", "--scene", "sphere", "--limit", "operations=5"]).contains("--limit needs a scene file")
    );
    // the cull suite's plot is SVG
    assert!(fails(&dir, &["bench", "--cull", "--plot", "p.png"]).contains("--plot must end in .svg"));
    assert!(fails(&dir, &["bench", "--scenes", "nope"]).contains("expected one of: sphere, showcase"));
    std::fs::write(dir.join("big.rhai"), "scene(sphere(1e300))").unwrap();
    std::fs::write(dir.join("flat.rhai"), "circle(1.0)").unwrap();
    // a literal past f32's range reads as inf: say why
    // (scene errors show the line and a caret under the message)
    let out = run(dir.path(), &["render", "big.rhai", "--size", "8x8"]);
    let msg = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{msg}");
    assert!(msg.starts_with("error: big.rhai:1:7: ") && msg.contains("got inf") && msg.contains("32-bit"), "{msg}");
    // the word after a bare --stats is its format: a scene there gets a hint
    let msg = fails(&dir, &["render", "--stats", "flat.rhai", "--size", "8x8"]);
    assert!(msg.contains("put it before --stats"), "{msg}");
    // a 2D scene refuses the flags it would ignore, naming them
    let msg = fails(&dir, &["render", "flat.rhai", "--size", "8x8", "--spp", "4", "--camera", "ortho"]);
    assert!(msg.contains("--spp, --camera") && msg.contains("3D"), "{msg}");
    assert_eq!(dir.names(), ["big.rhai", "flat.rhai"], "an error wrote a file");
    // and renders without them
    ok(&dir, &["render", "flat.rhai", "--size", "8x8", "--stats"]);
    assert!(dir.join("flat.png").exists());
}

#[test]
fn a_failed_render_leaves_an_existing_output_unchanged() {
    let dir = TempDir::new("atomic");
    let out = dir.join("keep.png");
    std::fs::write(&out, b"the previous image").unwrap();
    for bad in [
        &["--max-steps", "0"][..],
        &["--aov", "nope"],
        &["--size", "0x0"],
        &["--threads", "0"],
        &["--march", "relaxed", "--relaxation", "2.5"],
    ] {
        let mut a = vec!["render", "--scene", "sphere", "-o", "keep.png"];
        if !bad.contains(&"--size") {
            a.extend(["--size", "8x8"]);
        }
        a.extend_from_slice(bad);
        fails(&dir, &a);
        assert!(std::fs::read(&out).unwrap() == b"the previous image", "{bad:?} touched the existing output");
        assert_eq!(dir.names(), ["keep.png"]);
    }
    // a successful render replaces it, atomically, leaving nothing else
    ok(&dir, &["render", "--scene", "sphere", "--size", "8x8", "-o", "keep.png"]);
    assert_eq!(png_size(&out), (8, 8));
    assert_eq!(dir.names(), ["keep.png"]);
}

#[cfg(unix)]
#[test]
fn an_output_that_is_a_link_is_replaced_not_written_through() {
    let dir = TempDir::new("link");
    std::fs::create_dir(dir.join("other")).unwrap();
    use std::os::unix::fs::PermissionsExt;
    let target = dir.join("other").join("victim.txt");
    std::fs::write(&target, b"not an image").unwrap();
    std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o777)).unwrap();
    std::os::unix::fs::symlink("other/victim.txt", dir.join("img.png")).unwrap();
    ok(&dir, &["render", "--scene", "sphere", "--size", "8x8", "-o", "img.png"]);
    // the link is now the image, with a new file's mode, not the target's; the
    // file it led to is as it was
    assert_eq!(png_size(&dir.join("img.png")), (8, 8));
    let meta = std::fs::symlink_metadata(dir.join("img.png")).unwrap();
    assert!(!meta.file_type().is_symlink());
    assert_ne!(meta.permissions().mode() & 0o777, 0o777, "the image took the link target's mode");
    assert_eq!(std::fs::read(&target).unwrap(), b"not an image");
    assert_eq!(dir.names(), ["img.png", "other"]);
    // a link to a directory is replaced too, not refused as a directory
    std::os::unix::fs::symlink("other", dir.join("dir.png")).unwrap();
    ok(&dir, &["render", "--scene", "sphere", "--size", "8x8", "-o", "dir.png"]);
    assert_eq!(png_size(&dir.join("dir.png")), (8, 8));
    // and a link to the scene file is refused, the scene untouched
    std::fs::write(dir.join("s.rhai"), "sphere(1.0)").unwrap();
    std::os::unix::fs::symlink("s.rhai", dir.join("s.png")).unwrap();
    let err = fails(&dir, &["render", "s.rhai", "--size", "8x8", "-o", "s.png"]);
    assert!(err.contains("refusing to overwrite the input file s.rhai: the output s.png is that file"), "{err}");
    assert_eq!(std::fs::read_to_string(dir.join("s.rhai")).unwrap(), "sphere(1.0)");
}

#[test]
fn a_failed_aov_write_leaves_the_existing_image_unchanged() {
    let dir = TempDir::new("atomic-aov");
    let out = dir.join("img.png");
    std::fs::write(&out, b"the previous image").unwrap();
    // the depth AOV cannot be written: a directory is in its way
    std::fs::create_dir(dir.join("img.depth.exr")).unwrap();
    fails(&dir, &["render", "--scene", "sphere", "--size", "8x8", "-o", "img.png", "--aov", "depth"]);
    assert!(std::fs::read(&out).unwrap() == b"the previous image", "the beauty image was replaced by a failed render");
    // an AOV whose name is too long for the file system (the image's is not):
    // refused before the render, nothing written
    let long = format!("{}.png", "b".repeat(248));
    let err = fails(&dir, &["render", "--scene", "sphere", "--size", "8x8", "-o", &long, "--aov", "depth"]);
    assert!(err.contains("output file name is 258 bytes long, over the 255 a file system takes"), "{err}");
    assert_eq!(dir.names(), ["img.depth.exr", "img.png"]);
}

#[test]
fn bench_runs_every_scene_as_a_table_and_as_json() {
    let dir = TempDir::new("bench");
    let names = ["sphere", "showcase", "columns", "twist", "terrain", "fractal", "blobs-1000"];
    let (so, _) = ok(&dir, &["bench", "--size", "32x32", "--repeat", "1"]);
    for name in names {
        let row = so.lines().find(|l| l.split_whitespace().next() == Some(name));
        let row = row.unwrap_or_else(|| panic!("bench table lacks {name}:\n{so}"));
        let nums: Vec<f64> = row.split_whitespace().skip(1).map(|x| x.parse().unwrap()).collect();
        assert!(nums.len() >= 8 && nums.iter().all(|x| x.is_finite() && *x >= 0.0), "bad row {row:?}");
    }
    let (so, _) = ok(&dir, &["bench", "--size", "32x32", "--repeat", "1", "--json"]);
    let Json::Arr(rows) = Json::parse(so.trim()) else { panic!("bench --json is not an array: {so}") };
    let got: Vec<&Json> = rows.iter().map(|r| r.get("scene")).collect();
    assert_eq!(got, names.map(|n| Json::Str(n.into())).iter().collect::<Vec<_>>());
    for r in &rows {
        assert_eq!((r.num("width"), r.num("height")), (32.0, 32.0));
        for run in ["plain", "relaxed", "fixed", "shaded"] {
            check_stats(r.get(run), 32, 32, 1, &format!("bench {:?} {run}", r.get("scene")));
        }
        for k in
            ["relaxed_over_plain_steps", "relaxed_over_plain_time", "fixed_over_plain_steps", "fixed_over_plain_time"]
        {
            assert!(r.num(k).is_finite() && r.num(k) > 0.0, "{k} in {r:?}");
        }
    }
    // the culling suite, with its plot and the showcase's effects one at a time
    let (so, _) = ok(&dir, &["bench", "--cull", "--size", "16x16", "--repeat", "1", "--json", "--plot", "p.svg"]);
    let r = Json::parse(so.trim());
    let Json::Arr(blobs) = r.get("blobs") else { panic!("no blobs in {so}") };
    assert_eq!(blobs.iter().map(|b| b.num("spheres")).collect::<Vec<_>>(), [10.0, 100.0, 1000.0, 10_000.0]);
    assert!(r.get("showcase_evals_per_ray").num("pruned") > 0.0, "{so}");
    // many materials beside one: both timed, and the ratio theirs (to the printed rounding)
    let m = r.get("materials");
    let (one, each) = (m.num("one_seconds"), m.num("each_seconds"));
    assert!(one > 0.0 && each > 0.0, "{so}");
    let rounding = (each / one) * (0.5e-6 / one + 0.5e-6 / each) + 0.5e-3;
    assert!((each / one - m.num("each_over_one")).abs() <= rounding * 1.01, "{so}");
    // the blended spheres, pruned and not, and their ratio
    let b = r.get("blended");
    let (on, off) = (b.num("pruned_seconds"), b.num("unpruned_seconds"));
    assert!(on > 0.0 && off > 0.0 && b.num("k") > 0.0, "{so}");
    let rounding = (off / on) * (0.5e-6 / on + 0.5e-6 / off) + 0.5e-3;
    assert!((off / on - b.num("speedup")).abs() <= rounding * 1.01, "{so}");
    let Json::Arr(effects) = r.get("showcase_effects") else { panic!("no effects in {so}") };
    assert_eq!(effects.len(), 5, "{so}");
    // each effect adds field evaluations (normals, AO taps, shadow rays, reflection rays)
    let evals: Vec<f64> = effects.iter().map(|e| e.num("evals")).collect();
    assert!(evals.windows(2).all(|w| w[1] > w[0]), "evaluations {evals:?}");
    // the reported ratio divides the table's last frame by its first (not, say, the
    // unpruned primary run): equal up to the printed rounding (seconds to 1e-6, the
    // ratio to 1e-3)
    let (first, last) = (effects[0].num("seconds"), effects.last().unwrap().num("seconds"));
    let rounding = (last / first) * (0.5e-6 / first + 0.5e-6 / last) + 0.5e-3;
    let ratio = r.num("showcase_shaded_over_primary");
    assert!((last / first - ratio).abs() <= rounding * 1.01, "{} against {ratio} in {so}", last / first);
    assert!(std::fs::read_to_string(dir.join("p.svg")).unwrap().starts_with("<svg"), "the plot is not SVG");
    std::fs::remove_file(dir.join("p.svg")).unwrap();
    // only some scenes, and a bad scene name is an error
    let (so, _) = ok(&dir, &["bench", "--size", "8x8", "--repeat", "1", "--scenes", "sphere,twist", "--json"]);
    let Json::Arr(rows) = Json::parse(so.trim()) else { panic!() };
    assert_eq!(rows.len(), 2);
    let nope = fails(&dir, &["bench", "--size", "8x8", "--repeat", "1", "--scenes", "nope"]);
    assert!(nope.contains("or blobs-N for N from 1 to 100000"), "{nope}");
    let empty = fails(&dir, &["bench", "--size", "8x8", "--repeat", "1", "--scenes", ","]);
    assert!(empty.contains("--scenes got an empty name"), "{empty}");
    let twice = fails(&dir, &["bench", "--size", "8x8", "--repeat", "1", "--scenes", "sphere,twist,sphere"]);
    assert!(twice.contains("--scenes names \"sphere\" twice (the second time at position 3)"), "{twice}");
    // --prune off marches blobs-1000 from the camera: more steps, the same hits;
    // --threads 1 gives the same counts (they do not depend on the threads)
    let blobs = |extra: &[&str]| {
        let mut args = vec!["bench", "--size", "16x16", "--repeat", "1", "--scenes", "blobs-1000", "--json"];
        args.extend_from_slice(extra);
        let Json::Arr(rows) = Json::parse(ok(&dir, &args).0.trim()) else { panic!("bench {extra:?}") };
        let plain = rows[0].get("plain");
        (plain.num("mean_steps"), plain.num("hits"))
    };
    let (on, off, one) = (blobs(&[]), blobs(&["--prune", "off"]), blobs(&["--threads", "1"]));
    assert!(off.0 > on.0 && off.1 == on.1, "pruned {on:?}, unpruned {off:?}");
    assert_eq!(one, on);
    for n in ["0", "1001"] {
        assert!(fails(&dir, &["bench", "--repeat", n]).contains("1..=1000"), "--repeat {n}");
    }
    // the primary-ray suite: its ratios are the rates it prints, divided
    let (so, _) = ok(&dir, &["bench", "--primary", "--size", "32x32", "--repeat", "1", "--json"]);
    let p = Json::parse(so.trim());
    let rate = |k: &str| {
        let v = p.num(k);
        assert!(v.is_finite() && v > 0.0, "{k} in {so}");
        v
    };
    let (all, one, scalar) =
        (rate("packets_all_threads_mrays"), rate("packets_one_thread_mrays"), rate("scalar_one_thread_mrays"));
    // (each rate is printed to 1e-3, each ratio to 1e-3)
    let near = |got: f64, a: f64, b: f64| (got - a / b).abs() <= (a / b) * (0.6e-3 / a + 0.6e-3 / b) + 0.6e-3;
    assert!(near(rate("batching_gain"), one, scalar), "{so}");
    assert!(near(rate("thread_scaling"), all, one), "{so}");
    // the suites measure fixed scenes: flags they would ignore are errors
    for args in [["--cull", "--primary"], ["--cull", "--scenes=sphere"], ["--primary", "--scenes=twist"]] {
        let msg = fails(&dir, &["bench", "--size", "8x8", args[0], args[1]]);
        assert!(msg.contains("cannot be used with"), "{args:?}: {msg}");
    }
    // a missing argument is named
    let msg = fails(&dir, &["check"]);
    assert!(msg.contains("not provided: <SCENE"), "{msg}");
    let msg = fails(&dir, &["figure"]);
    assert!(msg.contains("not provided: <KIND>"), "{msg}");
    fails(&dir, &["bench", "--size", "0x8"]);
    assert!(dir.names().is_empty(), "bench writes no files (but the plot asked for)");
}

#[cfg(target_os = "linux")]
#[test]
fn a_stdout_or_stderr_that_cannot_be_written_is_an_error_not_a_panic() {
    let dir = TempDir::new("dev-full");
    let full = || std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    for args in [&["scenes"][..], &["render", "--scene", "sphere", "--size", "8x8", "-o", "a.png", "--stats", "json"]] {
        let out = Command::new(BIN).args(args).current_dir(dir.path()).stdout(full()).output().unwrap();
        let se = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {:?}, stderr: {se}", out.status);
        assert_eq!(se.trim_end(), "error: cannot write to stdout: no space left on device", "{args:?}");
    }
    // a failing stderr: the error has nowhere to go, but the exit status still says so
    let out = Command::new(BIN).args(["render", "--scene", "nope"]).current_dir(dir.path()).stderr(full()).output();
    let out = out.unwrap();
    assert_eq!(out.status.code(), Some(2), "{:?}", out.status);
}

#[test]
fn any_output_name_the_file_system_takes_can_be_written() {
    // 255 bytes, the longest name most file systems allow: the temporary file
    // beside it must not need a longer one
    let dir = TempDir::new("long-name");
    let name = format!("{}.png", "d".repeat(251));
    ok(&dir, &["render", "--scene", "sphere", "--size", "8x8", "-o", &name]);
    assert_eq!(png_size(&dir.join(&name)), (8, 8));
    assert_eq!(dir.names(), [name]);
}

#[cfg(unix)]
#[test]
fn a_scene_file_name_that_is_not_utf8_names_its_outputs_byte_for_byte() {
    use std::ffi::OsStr;
    use std::os::unix::ffi::OsStrExt;
    let dir = TempDir::new("non-utf8");
    let scene = OsStr::from_bytes(b"n\xffu.v2.rhai");
    std::fs::write(dir.path().join(scene), "scene(sphere(1.0))").unwrap();
    let out = Command::new(BIN)
        .arg("render")
        .arg(scene)
        .args(["--size", "8x8", "--aov", "depth"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let mut names: Vec<Vec<u8>> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().as_bytes().to_vec()).collect();
    names.sort();
    let want: [&[u8]; 3] = [b"n\xffu.v2.depth.exr", b"n\xffu.v2.png", b"n\xffu.v2.rhai"];
    assert_eq!(names, want.map(<[u8]>::to_vec));
}

/// The SIMD level is picked once per process, so each narrower level runs in a
/// process of its own with `SDFRAY_SIMD` capping it (on an AVX-512 machine, AVX2
/// and baseline). Every multiversioned loop a shaded frame runs (the batch
/// kernel, the packet and shadow marchers' lane updates, the lighting and
/// specular kernels, the display encoding) must give the same bits at every
/// level: the image and both AOVs are compared byte for byte.
#[test]
fn simd_and_baseline_renders_are_bit_identical() {
    use sdfray_field::SimdLevel;
    let dir = TempDir::new("simd");
    let narrower: &[SimdLevel] = match sdfray_field::detected_simd_level() {
        SimdLevel::Avx512 => &[SimdLevel::Avx2, SimdLevel::Baseline],
        SimdLevel::Avx2 => &[SimdLevel::Baseline],
        SimdLevel::Baseline => &[],
    };
    for scene in ["showcase", "twist", "columns", "fractal"] {
        let args = |out: &str| {
            ["render", "--scene", scene, "--size", "48x32", "--aov", "depth,normal", "-o", out].map(String::from)
        };
        ok(&dir, &args(&format!("{scene}-simd.png")).each_ref().map(|s| s.as_str()));
        for level in narrower {
            let name = level.name();
            let run = Command::new(BIN)
                .args(args(&format!("{scene}-{name}.png")))
                .args(["--stats", "json"])
                .current_dir(dir.path())
                .env_remove("SDFRAY_NO_SIMD")
                .env("SDFRAY_SIMD", name)
                .output()
                .unwrap();
            assert!(run.status.success(), "{scene} at {name}: {}", text(&run.stderr));
            // (the run says the level it took: the cap took effect)
            assert!(text(&run.stdout).contains(&format!("\"simd\":\"{name}\"")), "{}", text(&run.stdout));
            for ext in ["png", "depth.exr", "normal.exr"] {
                let a = std::fs::read(dir.join(&format!("{scene}-simd.{ext}"))).unwrap();
                let b = std::fs::read(dir.join(&format!("{scene}-{name}.{ext}"))).unwrap();
                assert!(a == b, "{scene}: the {ext} differs between the widest and the {name} code");
            }
        }
    }
}

/// A stop signal while the outputs are being written removes the temporary
/// files and leaves every output whole or absent. The signal is sent the moment
/// a temporary file appears (the image is large so that the write lasts).
#[cfg(unix)]
#[test]
fn a_stop_while_writing_leaves_no_temporary_file_and_no_partial_output() {
    let dir = TempDir::new("stop");
    for (signal, code) in [("-INT", 130), ("-TERM", 143), ("-HUP", 129)] {
        // (a few tries: the signal must land while a temporary file exists, and
        // the process stop by it, at least once; each try checks what is left)
        let mut stopped_while_writing = false;
        for _ in 0..8 {
            for f in dir.names() {
                std::fs::remove_file(dir.join(&f)).unwrap();
            }
            let mut child = Command::new(BIN)
                .args([
                    "render",
                    "--scene",
                    "sphere",
                    "--mode",
                    "depth",
                    "--size",
                    "2000x1500",
                    "--aov",
                    "depth,normal",
                ])
                .args(["-o", "big.exr"])
                .current_dir(dir.path())
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .spawn()
                .unwrap();
            let temp = || dir.names().iter().any(|n| n.starts_with(".sdfray-"));
            // (a busy poll: the write takes tens of milliseconds; waited for up to the render's end)
            let mut caught = false;
            while child.try_wait().unwrap().is_none() {
                if temp() {
                    caught = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap().success();
                    break;
                }
            }
            let status = child.wait().unwrap();
            let names = dir.names();
            assert!(!temp(), "{signal}: temporary files left: {names:?}");
            let outputs = ["big.depth.exr", "big.exr", "big.normal.exr"];
            let present = outputs.iter().filter(|o| names.contains(&o.to_string())).count();
            assert!(present == 0 || present == 3, "{signal}: some outputs only: {names:?}");
            if caught {
                // stopped while writing, or (a rename already under way) finished
                assert!(status.code() == Some(code) || status.success(), "{signal}: {status:?}");
                if status.code() == Some(code) {
                    stopped_while_writing = true;
                    break;
                }
            }
        }
        assert!(stopped_while_writing, "{signal}: never landed while the outputs were being written");
    }
}

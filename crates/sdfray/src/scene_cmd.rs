//! Scene files on the command line: `sdfray check`, `sdfray probe`, the 2D
//! picture `sdfray render` makes of a 2D scene, and `--watch`.
//!
//! `check` loads, validates and compiles a script and prints one line (or the
//! diagnostic, exit 2); `probe` evaluates the compiled tape at one point. Watching
//! polls the stamps (size, modification and change times, inode) of the scene
//! and every file it imported, every 200 ms; a broken edit prints its diagnostic and leaves the last good image in
//! place. Rejected: a file-notification crate (inotify and friends), which adds a
//! dependency, behaves differently per platform and over network mounts, and
//! saves nothing a 200 ms poll of a handful of files costs.

use crate::cli::RenderArgs;
use crate::output::write_atomic;
use crate::stamp::{Stamp, of as stamp};
use anyhow::{Result, bail};
use clap::Args;
use glam::{Vec2, Vec3};
use sdfray_field::{BatchEval, Dim, GradientMethod, PointEval, gradient};
use sdfray_scene::{Content, Figure, Loaded, Options, SceneError, Sites};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// `sdfray check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// The scene file.
    #[arg(value_name = "SCENE.rhai")]
    pub file: PathBuf,
    /// Set a script limit (to raise it, mostly): NAME=N (operations, call_levels, expr_depth, string_size, array_size, map_size, nodes, memory, seconds).
    #[arg(long = "limit", value_name = "NAME=N")]
    pub limit: Vec<String>,
}

/// `sdfray probe`.
#[derive(Args, Debug)]
pub struct ProbeArgs {
    /// The scene file.
    #[arg(value_name = "SCENE.rhai")]
    pub file: PathBuf,
    /// The point: X Y Z (X Y for a 2D scene).
    #[arg(value_names = ["X", "Y", "Z"], num_args = 2..=3, required = true, allow_negative_numbers = true)]
    pub coords: Vec<f32>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Set a script limit (to raise it, mostly): NAME=N (see `sdfray check --help`).
    #[arg(long = "limit", value_name = "NAME=N")]
    pub limit: Vec<String>,
}

/// Load options: the limits from `--limit`, `print` to stderr.
pub fn options(limits: &[String]) -> Result<Options> {
    let mut o = Options {
        on_print: Some(Arc::new(|s: &str| errln!("{s}"))),
        memory: Some(crate::counting::probe()),
        ..Options::default()
    };
    o.limits.apply_all(limits).map_err(anyhow::Error::msg)?;
    Ok(o)
}

/// Load a scene file; the files it read (even when it fails) go to `inputs`.
pub fn load(file: &Path, limits: &[String], inputs: &mut Vec<PathBuf>) -> Result<Loaded> {
    let opts = options(limits)?;
    match sdfray_scene::load_with(file, &opts) {
        Ok(l) => {
            inputs.extend(l.files.iter().cloned());
            Ok(l)
        }
        Err(e) => {
            inputs.extend(e.files.iter().cloned());
            if inputs.is_empty() {
                inputs.push(file.to_path_buf());
            }
            Err(flagged(e).into())
        }
    }
}

/// The farthest out `probe` evaluates a point, on any axis: past it, a
/// distance's squares overflow f32, and the answer would be inf or NaN.
pub const FARTHEST: f32 = 1e18;

/// A script stopped by a limit that can be raised says how on the command
/// line: the library's `raise the NAME limit` gets `with --limit NAME=N`.
pub fn flagged(mut e: SceneError) -> SceneError {
    if let sdfray_scene::ErrorKind::Limit(Some(l)) = e.kind
        && e.message.ends_with(&l.raise())
    {
        e.message.push_str(&format!(" with --limit {}=N", l.name()));
    }
    e
}

/// The name of a scene file without folder and extension (`examples/x.rhai` →
/// `x`), byte for byte (a name that is not UTF-8 stays as it is).
pub fn stem(file: &Path) -> std::ffi::OsString {
    file.file_stem().map(|s| s.to_os_string()).unwrap_or_else(|| "scene".into())
}

fn fmt_bound(v: f32) -> String {
    // (large bounds in exponent form: 1e38, not 39 digits)
    if v.is_finite() && v.abs() >= 1e6 {
        format!("{v:e}")
    } else if v.is_finite() {
        format!("{v:.3}")
    } else if v > 0.0 {
        "inf".into()
    } else {
        "-inf".into()
    }
}

/// `sdfray check`.
pub fn check(a: &CheckArgs) -> Result<()> {
    let loaded = load(&a.file, &a.limit, &mut Vec::new())?;
    let field = loaded.field();
    let (what, tape_len, extra, warnings) = match &loaded.content {
        Content::Scene(s) => {
            // the full validation a render does (camera, lights, settings, materials)
            let c = s.compile().map_err(|e| loaded.error_at_end(e.to_string()))?;
            let (lights, mats) = (s.lights.len(), s.materials.len());
            let plural = |n: usize| if n == 1 { "" } else { "s" };
            let extra = format!(", {mats} material{}, {lights} light{}", plural(mats), plural(lights));
            let mut warnings = crate::warnings::scene(&c, crate::warnings::DEFAULT_ASPECT);
            warnings.extend(crate::warnings::unused_materials(&loaded.sites));
            ("3D scene", c.tape().len(), extra, warnings)
        }
        Content::Figure(fig) => {
            let tape = field.compile().map_err(|e| loaded.error_at_end(e.to_string()))?;
            // (what `render` draws it in)
            if let Some(why) = fig.fit_problem() {
                return Err(loaded.error_at_end(why).into());
            }
            ("2D figure", tape.len(), String::new(), crate::warnings::field(field))
        }
    };
    let b = field.bounds();
    let bounds = match field.dim() {
        _ if crate::warnings::is_empty(field) => "empty".to_string(),
        Dim::D3 => format!(
            "({}, {}, {})..({}, {}, {})",
            fmt_bound(b.min.x),
            fmt_bound(b.min.y),
            fmt_bound(b.min.z),
            fmt_bound(b.max.x),
            fmt_bound(b.max.y),
            fmt_bound(b.max.z)
        ),
        Dim::D2 => {
            format!(
                "({}, {})..({}, {})",
                fmt_bound(b.min.x),
                fmt_bound(b.min.y),
                fmt_bound(b.max.x),
                fmt_bound(b.max.y)
            )
        }
    };
    // (a union takes its flattest part's bound: the steepest part's is shown beside it)
    let steepest = if field.steepest() > field.lipschitz() {
        format!(" overall ({:.3} near its steepest part, where steps shrink to match)", field.steepest())
    } else {
        String::new()
    };
    outln!(
        "{}: ok: {what}, {} node{}, tape {tape_len} instruction{}, lipschitz {:.3}{steepest}, bounds {bounds}{extra}",
        a.file.display(),
        field.node_count(),
        if field.node_count() == 1 { "" } else { "s" },
        if tape_len == 1 { "" } else { "s" },
        field.lipschitz()
    )?;
    for w in warnings {
        errln!("{}", w.shown(Some(&loaded.sites)));
    }
    Ok(())
}

fn num(v: f32) -> String {
    if v.is_finite() { format!("{v}") } else { "null".into() }
}

/// `sdfray probe`.
pub fn probe(a: &ProbeArgs) -> Result<()> {
    let loaded = load(&a.file, &a.limit, &mut Vec::new())?;
    let field = loaded.field();
    let dim = field.dim();
    let p = match (dim, a.coords.as_slice()) {
        (Dim::D3, [x, y, z]) => Vec3::new(*x, *y, *z),
        (Dim::D2, [x, y]) => Vec3::new(*x, *y, 0.0),
        (Dim::D3, _) => bail!("{} is a 3D scene: give the point as X Y Z", a.file.display()),
        (Dim::D2, _) => bail!("{} is a 2D scene: give the point as X Y", a.file.display()),
    };
    if !(p.is_finite() && p.abs().max_element() <= FARTHEST) {
        let shown: Vec<String> = a.coords.iter().map(|&c| sdfray_field::readable(c)).collect();
        bail!("the point must be finite and within ±{FARTHEST:e} on every axis, got {}", shown.join(" "));
    }
    let tape = field.compile()?;
    let mats = field.compile_materials()?;
    let mut eval = PointEval::new(&tape);
    let d = eval.eval(p);
    // (within the range, a part scaled down still sees the point that much farther
    // out, where its f32 arithmetic can overflow)
    if !d.is_finite() {
        bail!(
            "the field is not finite at ({}): its f32 arithmetic overflows this far out (a part scaled down by s sees the point 1/s times farther away); probe nearer the shape",
            a.coords.iter().map(|&c| sdfray_field::readable(c)).collect::<Vec<_>>().join(", ")
        );
    }
    // a step that stays well above the f32 spacing of the point's coordinates
    let g = gradient(&mut eval, p, GradientMethod::Central, 1e-3 * p.length().max(1.0));
    let mut out = vec![0.0; mats.tags.len() + 1];
    PointEval::new(&mats.tape).eval_all(p, &mut out);
    let weights: Vec<(u32, f32)> = mats.tags.iter().copied().zip(out[1..].iter().copied()).collect();
    let (tag, _) = weights.iter().copied().fold((0, f32::NEG_INFINITY), |b, w| if w.1 > b.1 { w } else { b });
    let material = loaded.scene().map(|s| s.material(tag));
    // a patterned material's colour at the point (its base colour is only one of two;
    // a point's, unfiltered: the renderer averages it over each sample's footprint)
    let patterned =
        material.as_ref().filter(|m| !matches!(m.pattern, sdfray_render::Pattern::Solid)).map(|m| m.albedo(p));
    // the weights strictly between 0 and 1; where two or more materials blend,
    // the colour the renderer mixes from them by weight
    let partial: Vec<(u32, f32)> = weights.iter().copied().filter(|w| w.1 > 1e-6 && w.1 < 1.0 - 1e-6).collect();
    let total: f32 = weights.iter().map(|w| w.1.max(0.0)).sum();
    let mixed = loaded
        .scene()
        .filter(|_| partial.len() > 1 && total > 0.0)
        // (each material's colour at the point: a pattern's, not its base colour)
        .map(|s| weights.iter().map(|&(t, w)| s.material(t).albedo(p) * (w.max(0.0) / total)).sum::<glam::Vec3>());
    let grad: Vec<f32> = if dim == Dim::D2 { vec![g.x, g.y] } else { vec![g.x, g.y, g.z] };
    if a.json {
        let g: Vec<String> = grad.iter().map(|v| num(*v)).collect();
        let w: Vec<String> =
            weights.iter().filter(|(_, w)| *w > 0.0).map(|(t, w)| format!("\"{t}\":{}", num(*w))).collect();
        let mut m = match &material {
            // (what the text shows, in its order)
            Some(m) => format!(
                ",\"default\":{},\"color\":[{},{},{}],\"diffuse\":{},\"specular\":{},\"shininess\":{},\"reflectivity\":{},\"metallic\":{}",
                tag == 0,
                num(m.color.x),
                num(m.color.y),
                num(m.color.z),
                num(m.diffuse),
                num(m.specular),
                num(m.shininess),
                num(m.reflectivity),
                num(m.metallic)
            ),
            None => String::new(),
        };
        if let Some(c) = patterned {
            m.push_str(&format!(",\"color_here\":[{},{},{}]", num(c.x), num(c.y), num(c.z)));
        }
        if let Some(c) = mixed {
            m.push_str(&format!(",\"mixed_color\":[{},{},{}]", num(c.x), num(c.y), num(c.z)));
        }
        outln!(
            "{{\"distance\":{},\"gradient\":[{}],\"gradient_length\":{},\"material\":{tag},\"weights\":{{{}}}{m}}}",
            num(d),
            g.join(","),
            num(g_len(&grad)),
            w.join(",")
        )?;
    } else {
        let g: Vec<String> = grad.iter().map(|v| format!("{v:.4}")).collect();
        outln!("distance  {d:.6}")?;
        outln!("gradient  ({})  length {:.4}", g.join(", "), g_len(&grad))?;
        let blend: Vec<String> = partial.iter().map(|(t, w)| format!("{t}: {w:.3}")).collect();
        let blend = match mixed {
            Some(c) => format!(" (blend {}: mixed color ({:.3}, {:.3}, {:.3}))", blend.join(", "), c.x, c.y, c.z),
            None if !blend.is_empty() => format!(" (blend {})", blend.join(", ")),
            None => String::new(),
        };
        let here =
            patterned.map_or(String::new(), |c| format!(" (a pattern: ({:.3}, {:.3}, {:.3}) here)", c.x, c.y, c.z));
        match material {
            Some(m) => outln!(
                "material  {tag}{}: color ({:.3}, {:.3}, {:.3}){here}, diffuse {}, specular {}, shininess {}, reflectivity {}, metallic {}{blend}",
                if tag == 0 { " (default)" } else { "" },
                m.color.x,
                m.color.y,
                m.color.z,
                m.diffuse,
                m.specular,
                m.shininess,
                m.reflectivity,
                m.metallic
            )?,
            // (a figure's materials show nowhere: its tags are said only where it has some)
            None if tag == 0 && blend.is_empty() => {}
            None => outln!("material  {tag}{blend}")?,
        }
    }
    Ok(())
}

fn g_len(g: &[f32]) -> f32 {
    g.iter().map(|v| v * v).sum::<f32>().sqrt()
}

/// A 2D figure as an sRGB picture: Quilez's distance-field colouring (orange
/// outside, blue inside, bands of equal distance, the zero contour in white),
/// 2×2 supersampled.
pub fn picture_2d(fig: &Figure, w: u32, h: u32) -> Result<Vec<u8>> {
    let tape = fig.field.compile()?;
    let aspect = w as f32 / h as f32;
    let view = fig.fit(aspect);
    // (as for `sdfray figure`: past that, the pixels' coordinates lose their steps)
    let reach = view.center.abs().max_element() + 0.5 * view.height * aspect.max(1.0);
    // (the height against the reach a script's `view(..)` is checked by, whatever
    // the picture's aspect: a tall picture of a view the script took is drawn)
    let least = sdfray_figures::narrowest_view(view.center.abs().max_element() + view.height);
    if !(reach <= sdfray_figures::MAX_COORD && view.height >= least) {
        bail!(
            "the view must {}, got a view {} high about ({}, {}){}",
            sdfray_figures::view_rule(),
            sdfray_field::readable(view.height),
            sdfray_field::readable(view.center.x),
            sdfray_field::readable(view.center.y),
            if fig.view.is_some() {
                ""
            } else {
                " (fitted to the shape: give a view with figure(..).view(center, height))"
            }
        );
    }
    let px = view.height / h as f32;
    let origin = view.center - Vec2::new(w as f32, h as f32) * 0.5 * px;
    let period = view.height / 16.0;
    let mut eval = BatchEval::new(&tape);
    let n = (w * 2) as usize;
    let (mut xs, mut ys, zs, mut ds) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut rgb = Vec::with_capacity((w * h * 3) as usize);
    let mut acc = vec![Vec3::ZERO; w as usize];
    for row in 0..h {
        acc.iter_mut().for_each(|a| *a = Vec3::ZERO);
        for sy in 0..2 {
            // image rows go down, y goes up
            let y = origin.y + (h - row) as f32 * px - (sy as f32 + 0.5) * 0.5 * px;
            for i in 0..n {
                xs[i] = origin.x + (i as f32 + 0.5) * 0.5 * px;
                ys[i] = y;
            }
            eval.eval(&xs, &ys, &zs, &mut ds);
            for (i, d) in ds.iter().enumerate() {
                let d = *d;
                let base = if d > 0.0 { Vec3::new(0.9, 0.6, 0.3) } else { Vec3::new(0.65, 0.85, 1.0) };
                let mut c = base * (1.0 - (-6.0 * d.abs() / view.height * 2.0).exp());
                c *= 0.8 + 0.2 * (std::f32::consts::TAU * d / period).cos();
                let edge = (d.abs() / (1.5 * px)).clamp(0.0, 1.0);
                let t = 1.0 - edge * edge * (3.0 - 2.0 * edge);
                c = c.lerp(Vec3::ONE, t);
                if !d.is_finite() {
                    c = Vec3::ZERO;
                }
                acc[i / 2] += c * 0.25;
            }
        }
        for c in &acc {
            let c = c.clamp(Vec3::ZERO, Vec3::ONE);
            rgb.extend([(c.x * 255.0 + 0.5) as u8, (c.y * 255.0 + 0.5) as u8, (c.z * 255.0 + 0.5) as u8]);
        }
    }
    Ok(rgb)
}

/// `sdfray render` of a 2D scene: its distance field as a PNG. Returns the
/// file it wrote.
pub fn render_figure(
    a: &RenderArgs,
    fig: &Figure,
    sites: &Sites,
    name: &std::ffi::OsStr,
    size: (u32, u32),
    inputs: &[PathBuf],
) -> Result<Vec<PathBuf>> {
    let (w, h) = size;
    let out = a.output.clone().unwrap_or_else(|| crate::output::named(name, "png"));
    let ext = crate::output::output_extension(&out, &["png"])?;
    if ext != "png" {
        bail!("a 2D scene renders to .png, got {}", out.display());
    }
    // flags that only a 3D render reads: an error, not silently nothing (all of
    // them named at once)
    let given = [
        ("--aov", !a.aov.is_empty()),
        ("--spp", a.spp.is_some()),
        ("--march", a.march.is_some()),
        ("--relaxation", a.relaxation.is_some()),
        ("--fixed-step", a.fixed_step.is_some()),
        ("--epsilon", a.epsilon.is_some()),
        ("--max-steps", a.max_steps.is_some()),
        ("--max-distance", a.max_distance.is_some()),
        ("--normals", a.normals.is_some()),
        ("--mode", a.mode != crate::cli::ModeKind::Shaded),
        ("--camera", a.camera.is_some()),
        ("--view-height", a.view_height.is_some()),
        ("--prune", a.prune == crate::cli::Toggle::Off),
        // (the picture is drawn on one thread)
        ("--threads", a.threads.is_some()),
    ];
    let given: Vec<&str> = given.iter().filter(|g| g.1).map(|g| g.0).collect();
    if !given.is_empty() {
        let verb = if given.len() == 1 { "applies" } else { "apply" };
        bail!("a 2D scene is drawn as a distance picture: {} only {verb} to 3D scenes", given.join(", "));
    }
    // fail before the work (drawn on one thread, a big picture takes a while), not after it
    crate::output::check_output(&out, inputs)?;
    for w in crate::warnings::field(&fig.field) {
        errln!("{}", w.shown(Some(sites)));
    }
    let started = Instant::now();
    let png = sdfray_render::encode_png(w, h, &picture_2d(fig, w, h)?)?;
    write_atomic(&out, &png, inputs)?;
    // four samples per pixel (2×2)
    let (secs, evals) = (started.elapsed().as_secs_f64(), 4 * w as u64 * h as u64);
    match a.stats {
        Some(crate::cli::StatsFormat::Json) => outln!(
            "{{\"width\":{w},\"height\":{h},\"dim\":\"2d\",\"evals\":{evals},\"evals_per_pixel\":4.000,\"seconds\":{secs:.6}}}"
        )?,
        Some(crate::cli::StatsFormat::Text) => errln!("{w}x{h} 2D figure: {evals} evals (4/pixel), {secs:.3} s"),
        None => crate::output::tell_wrote(&[out.as_path()], (w, h), secs),
    }
    Ok(vec![out])
}

/// Run `once` now and again whenever the scene file or a file it read changes;
/// it returns the files it wrote. A failure of the scene (a diagnostic) is
/// printed and watching goes on, as is any failure once a render has worked (an
/// output folder gone for a while); any other failure of the first run (a bad
/// flag) ends the watch.
pub fn watch(file: &Path, mut once: impl FnMut(&mut Vec<PathBuf>) -> Result<Vec<PathBuf>>) -> Result<()> {
    let mut watched = vec![file.to_path_buf()];
    let mut rendered = false;
    // (the last good render's files: kept, unless the user removed them)
    let mut wrote: Vec<PathBuf> = Vec::new();
    loop {
        // stamped before the render reads them, so that a save during the render
        // is a change too (and starts the next one at once)
        let read_from: Vec<(PathBuf, Stamp)> = watched.iter().map(|f| (f.clone(), stamp(f))).collect();
        let mut files = Vec::new();
        let started = Instant::now();
        match once(&mut files) {
            Ok(out) => {
                rendered = true;
                wrote = out;
                watched = files;
                if !watched.iter().any(|f| f == file) {
                    watched.insert(0, file.to_path_buf());
                }
                errln!(
                    "rendered in {:.2} s; watching {} file{} for changes (ctrl-c to stop)",
                    started.elapsed().as_secs_f64(),
                    watched.len(),
                    if watched.len() == 1 { "" } else { "s" }
                );
            }
            // a broken scene, or (once a render worked: the flags are good) an
            // output that cannot be written now, is reported and watched past;
            // a scene file that is not there at the start is a mistyped name
            Err(e) if rendered || (e.downcast_ref::<SceneError>().is_some() && file.exists()) => {
                for f in files {
                    if !watched.contains(&f) {
                        watched.push(f);
                    }
                }
                let kept =
                    if rendered && wrote.iter().all(|f| f.exists()) { "keeping the last good image; " } else { "" };
                errln!("error: {}\n{kept}watching for changes", crate::with_causes(&e));
            }
            Err(e) => return Err(e),
        }
        // (a file this render read first is stamped now)
        let before: Vec<Stamp> = watched
            .iter()
            .map(|f| read_from.iter().find(|(g, _)| g == f).map_or_else(|| stamp(f), |(_, s)| *s))
            .collect();
        while watched.iter().map(|f| stamp(f)).collect::<Vec<_>>() == before {
            std::thread::sleep(Duration::from_millis(200));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_save_during_the_render_starts_the_next_one() {
        let dir = std::env::temp_dir().join(format!("sdfray-watch-race-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("scene.rhai");
        std::fs::write(&file, "scene(sphere(1.0))").unwrap();
        let (done, finished) = std::sync::mpsc::channel();
        let watched = file.clone();
        // (the watch never returns once a render worked: the second render parks
        // its thread for good)
        std::thread::spawn(move || {
            let mut calls = 0;
            let _ = watch(&watched, |_| {
                calls += 1;
                if calls == 1 {
                    // the user saves while the first render runs
                    std::fs::write(&watched, "scene(sphere(2.0) | sphere(0.5))").unwrap();
                    return Ok(Vec::new());
                }
                let _ = done.send(calls);
                loop {
                    std::thread::park();
                }
            });
        });
        let r = finished.recv_timeout(Duration::from_secs(20)).expect("the save during the render went unnoticed");
        assert_eq!(r, 2);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

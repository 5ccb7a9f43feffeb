//! `sdfray render`: a scene to an image, with AOVs and statistics.
//!
//! Rejected: writing the image before the AOVs are encoded (a failure between them
//! would leave a new image beside old AOVs): every file is encoded first, then all
//! are written together.

use crate::cli::{CameraKind, MarchKind, ModeKind, NormalsKind, RenderArgs, StatsFormat, parse_size};
use crate::output::{check_output, sibling, write_all_atomic};
use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use sdfray_field::GradientMethod;
use sdfray_march::Method;
use sdfray_render::{Aov, Frame, Mode, Projection, RenderOptions, Scene, Stats, scenes};
use sdfray_scene::Sites;
use std::io::IsTerminal;
use std::path::PathBuf;

/// Apply the command-line overrides to a scene's settings and camera. A
/// flag's bad value is the flag's error (`--max-steps: max steps must be …`),
/// not the scene file's: each is checked as it is applied, where the scene's
/// own settings and camera are good (a bad one of those is the scene's error,
/// placed in its file when it is compiled).
pub fn apply_overrides(scene: &mut Scene, a: &RenderArgs) -> Result<()> {
    let valid = |scene: &Scene| scene.settings.validate().and_then(|_| scene.camera.validate());
    let checked = valid(scene).is_ok();
    let check = |scene: &Scene, flag: &str| match valid(scene) {
        // (the camera's own messages name it: the flag says what it is here)
        Err(e) if checked => Err(anyhow::anyhow!("{flag}: {}", e.strip_prefix("camera: ").unwrap_or(&e))),
        _ => Ok(()),
    };
    if let Some(n) = a.spp {
        scene.settings.spp = n;
        check(scene, "--spp")?;
    }
    // the method: the flag's, else the scene's; its parameter from the flag, else
    // from the scene if it marches that way, else the default
    let s = &mut scene.settings;
    let (scene_kind, scene_name) = match s.march.method {
        Method::Sphere => (MarchKind::Sphere, "sphere"),
        Method::Fixed { .. } => (MarchKind::Fixed, "fixed"),
        Method::Relaxed { .. } => (MarchKind::Relaxed, "relaxed"),
    };
    let kind = a.march.unwrap_or(scene_kind);
    let why = if a.march.is_some() { String::new() } else { format!(" (the scene marches {scene_name})") };
    if a.relaxation.is_some() && kind != MarchKind::Relaxed {
        bail!("--relaxation needs --march relaxed{why}");
    }
    if a.fixed_step.is_some() && kind != MarchKind::Fixed {
        bail!("--fixed-step needs --march fixed{why}");
    }
    s.march.method = match (kind, s.march.method) {
        (MarchKind::Sphere, _) => Method::Sphere,
        (MarchKind::Fixed, Method::Fixed { step }) => Method::Fixed { step: a.fixed_step.unwrap_or(step) },
        (MarchKind::Fixed, _) => Method::Fixed { step: a.fixed_step.unwrap_or(Method::DEFAULT_STEP) },
        (MarchKind::Relaxed, Method::Relaxed { omega }) => Method::Relaxed { omega: a.relaxation.unwrap_or(omega) },
        (MarchKind::Relaxed, _) => Method::Relaxed { omega: a.relaxation.unwrap_or(Method::DEFAULT_OMEGA) },
    };
    let method_flag = match (a.relaxation, a.fixed_step) {
        (Some(_), _) => "--relaxation",
        (_, Some(_)) => "--fixed-step",
        _ => "--march",
    };
    check(scene, method_flag)?;
    if let Some(e) = a.epsilon {
        scene.settings.march.hit_epsilon = e;
        check(scene, "--epsilon")?;
    }
    if let Some(n) = a.max_steps {
        scene.settings.march.max_steps = n;
        check(scene, "--max-steps")?;
    }
    if let Some(d) = a.max_distance {
        scene.settings.march.max_distance = d;
        check(scene, "--max-distance")?;
    }
    if let Some(n) = a.normals {
        scene.settings.normals = match n {
            NormalsKind::Central => GradientMethod::Central,
            NormalsKind::Forward => GradientMethod::Forward,
            NormalsKind::Tetra => GradientMethod::Tetrahedron,
        };
    }
    match a.camera {
        Some(CameraKind::Ortho) => {
            let cam = &mut scene.camera;
            // by default, the view height that the perspective view has at the target
            let h = a.view_height.unwrap_or_else(|| cam.height_at_target());
            cam.projection = Projection::Orthographic { view_height: h };
        }
        Some(CameraKind::Perspective) => {
            if a.view_height.is_some() {
                bail!("--view-height sets an orthographic camera's view, not --camera perspective's");
            }
            // for an orthographic scene, the perspective view that frames the
            // target as the scene's view does
            let fov_y = scene.camera.fov_at_target();
            scene.camera.projection = Projection::Perspective { fov_y };
        }
        // the scene's own camera: its view height, if it is orthographic
        None => match (a.view_height, &mut scene.camera.projection) {
            (Some(h), Projection::Orthographic { view_height }) => *view_height = h,
            (Some(_), Projection::Perspective { .. }) => {
                bail!(
                    "--view-height needs an orthographic camera: add --camera ortho (the scene's camera is a perspective one)"
                )
            }
            (None, _) => {}
        },
    }
    check(scene, if a.view_height.is_some() { "--view-height" } else { "--camera" })?;
    Ok(())
}

/// Parse the AOV list.
fn parse_aovs(list: &[String]) -> Result<Vec<Aov>> {
    let mut out = Vec::new();
    for name in list.iter().map(|s| s.trim()) {
        if name.is_empty() {
            bail!("--aov got an empty name (expected a comma-separated list of depth, normal, steps or material)");
        }
        let aov = Aov::parse(name)
            .with_context(|| format!("unknown aov {name:?} (expected depth, normal, steps or material)"))?;
        if !out.contains(&aov) {
            out.push(aov);
        }
    }
    Ok(out)
}

/// The statistics as one JSON object, with the SIMD level the kernels ran at.
pub fn stats_json(st: &Stats) -> String {
    format!(
        "{{\"width\":{},\"height\":{},\"spp\":{},\"rays\":{},\"hits\":{},\"out_of_steps\":{},\"mean_steps\":{:.4},\"max_steps\":{},\"secondary_rays\":{},\"evals\":{},\"evals_per_pixel\":{:.3},\"seconds\":{:.6},\"mrays_per_s\":{:.4},\"simd\":\"{}\"}}",
        st.width,
        st.height,
        st.spp,
        st.rays,
        st.hits,
        st.out_of_steps,
        st.mean_steps(),
        st.max_steps,
        st.secondary_rays,
        st.evals,
        st.evals_per_pixel(),
        st.seconds,
        st.mrays_per_s(),
        sdfray_field::simd_level().name()
    )
}

/// The statistics as one line of text.
pub fn stats_text(st: &Stats) -> String {
    format!(
        "{}x{} at {} spp: {} rays, {:.1}% hit, {:.1}% out of steps, {:.1} steps/ray (max {}), {:.0} evals/pixel, {:.3} s, {:.2} Mrays/s",
        st.width,
        st.height,
        st.spp,
        st.rays,
        if st.rays > 0 { 100.0 * st.hits as f64 / st.rays as f64 } else { 0.0 },
        if st.rays > 0 { 100.0 * st.out_of_steps as f64 / st.rays as f64 } else { 0.0 },
        st.mean_steps(),
        st.max_steps,
        st.evals_per_pixel(),
        st.seconds,
        st.mrays_per_s()
    )
}

/// A rayon pool with `threads` workers (all cores by default).
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 || n > 1024 {
            bail!("--threads must be between 1 and 1024, got {n}");
        }
        b = b.num_threads(n);
    }
    b.build().context("cannot start worker threads")
}

/// Render with a progress bar on an interactive stderr.
pub fn render_with_progress(c: &sdfray_render::Compiled, o: &RenderOptions) -> Result<Frame> {
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(0);
        b.set_style(
            ProgressStyle::with_template("{spinner} rendering [{bar:30}] {percent}% {elapsed} eta {eta}")
                .expect("valid template")
                .progress_chars("=> "),
        );
        Some(b)
    } else {
        None
    };
    let f = sdfray_render::render(c, o, &|done, total| {
        if let Some(b) = &bar {
            b.set_length(total as u64);
            b.set_position(done as u64);
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(f?)
}

/// `sdfray render`.
pub fn run(a: &RenderArgs) -> Result<()> {
    match (&a.file, a.watch) {
        (Some(file), true) => crate::scene_cmd::watch(file, |inputs| render_once(a, inputs)),
        (None, true) => bail!("--watch needs a scene file: sdfray render --watch scene.rhai"),
        _ => render_once(a, &mut Vec::new()).map(drop),
    }
}

/// One render; the files a scene script read go to `inputs` (never overwritten).
/// Returns the files it wrote.
fn render_once(a: &RenderArgs, inputs: &mut Vec<PathBuf>) -> Result<Vec<PathBuf>> {
    let (w, h) = parse_size(&a.size)?;
    // (where a scene file gave each part, to place its warnings)
    // (and where the script ends, for what is wrong with the whole it built)
    let mut end = None;
    let (name, mut scene, sites) = match &a.file {
        Some(file) => {
            if a.scene.is_some() {
                bail!("give a scene file or --scene, not both");
            }
            let loaded = crate::scene_cmd::load(file, &a.limit, inputs)?;
            let name = crate::scene_cmd::stem(file);
            if let sdfray_scene::Content::Figure(f) = &loaded.content
                && let Some(why) = f.fit_problem()
            {
                return Err(loaded.error_at_end(why).into());
            }
            end = Some(loaded.error_at_end(""));
            match loaded.content {
                sdfray_scene::Content::Scene(s) => (name, *s, Some(loaded.sites)),
                sdfray_scene::Content::Figure(f) => {
                    return crate::scene_cmd::render_figure(a, &f, &loaded.sites, &name, (w, h), inputs);
                }
            }
        }
        None => {
            if !a.limit.is_empty() {
                bail!("--limit needs a scene file (it bounds the script): sdfray render --limit NAME=N scene.rhai");
            }
            let name: String = a.scene.clone().unwrap_or_else(|| "showcase".into());
            let scene = scenes::by_name(&name).with_context(|| scenes::unknown(&name))?;
            (name.into(), scene, None)
        }
    };
    // (what the flags changed is theirs: its warnings have no place in the file)
    let (march, camera) = (scene.settings.march, scene.camera);
    apply_overrides(&mut scene, a)?;
    let sites = sites.map(|s| Sites {
        march: s.march.filter(|_| scene.settings.march == march),
        camera: s.camera.filter(|_| scene.camera == camera),
        ..s
    });
    let aovs = parse_aovs(&a.aov)?;
    let out = a.output.clone().unwrap_or_else(|| crate::output::named(&name, "png"));
    let ext = crate::output::output_extension(&out, &["png", "exr"])?;
    if ext != "png" && ext != "exr" {
        bail!("output must end in .png or .exr, got {}", out.display());
    }
    // fail before the work, not after it
    check_output(&out, inputs)?;
    for aov in &aovs {
        check_output(&sibling(&out, &format!("{}.exr", aov.name())), inputs)?;
    }
    let compiled = scene.compile().map_err(|e| match &end {
        Some(at) => anyhow::Error::new(sdfray_scene::SceneError { message: e.to_string(), ..at.clone() }),
        None => anyhow::Error::new(e),
    })?;
    let unused = sites.as_ref().and_then(crate::warnings::unused_materials);
    for w in crate::warnings::scene(&compiled, w as f32 / h as f32).into_iter().chain(unused) {
        errln!("{}", w.shown(sites.as_ref()));
    }
    let mode = match a.mode {
        ModeKind::Shaded => Mode::Shaded,
        ModeKind::Depth => Mode::Depth,
        ModeKind::Normals => Mode::Normals,
        ModeKind::Steps => Mode::Steps,
    };
    let opts = RenderOptions {
        mode,
        aovs: !aovs.is_empty(),
        prune: a.prune == crate::cli::Toggle::On,
        ..RenderOptions::new(w, h)
    };
    let pool = pool(a.threads)?;
    let frame = pool.install(|| render_with_progress(&compiled, &opts))?;
    // (what the frame showed: rays that ran out of steps near the eye are holes)
    if let Some(w) = crate::warnings::out_of_steps(&frame.stats, &compiled.scene().settings.march) {
        errln!("{}", w.shown(sites.as_ref()));
    }
    // encode everything first, then write: a failed encode leaves no file behind
    // (the display pass on the render's threads, as many as --threads says)
    let s = &compiled.scene().settings;
    let beauty = if ext == "exr" {
        sdfray_render::beauty_exr(&frame, s)?
    } else {
        sdfray_render::encode_png(w, h, &pool.install(|| sdfray_render::display_rgb8(&frame, s)))?
    };
    let mut files = vec![(out.clone(), beauty)];
    for aov in &aovs {
        files.push((sibling(&out, &format!("{}.exr", aov.name())), sdfray_render::aov_exr(&frame, *aov)?));
    }
    write_all_atomic(&files, inputs)?;
    match a.stats {
        Some(StatsFormat::Json) => outln!("{}", stats_json(&frame.stats))?,
        Some(StatsFormat::Text) => errln!("{}", stats_text(&frame.stats)),
        None => {
            let names: Vec<&std::path::Path> = files.iter().map(|f| f.0.as_path()).collect();
            crate::output::tell_wrote(&names, (w, h), frame.stats.seconds);
        }
    }
    Ok(files.into_iter().map(|f| f.0).collect())
}

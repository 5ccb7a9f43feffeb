//! `sdfray bench`: every standard scene rendered side by side with each marcher,
//! in one run, so that ratios compare like with like.
//!
//! Rejected: criterion (a harness that times one benchmark after another, on a
//! clock that moves ±30% between them; here the runs a ratio divides alternate, so
//! a slow phase slows both sides alike).

use crate::cli::{BenchArgs, parse_size};
use crate::render_cmd::pool;
use anyhow::{Context, Result};
use sdfray_march::Method;
use sdfray_render::{Compiled, Mode, RenderOptions, Stats, render, scenes};

/// One measurement: the fastest of `repeat` renders, after one that is not timed
/// (the first render of a scene pays for cold caches, fresh pages and threads
/// waking: with `--repeat 1` it was the only one, and its ratios were off by 3×).
fn measure(c: &Compiled, o: &RenderOptions, repeat: u32) -> Result<Stats> {
    render(c, o, &|_, _| {})?;
    let mut best: Option<Stats> = None;
    for _ in 0..repeat.max(1) {
        let f = render(c, o, &|_, _| {})?;
        if best.is_none_or(|b| f.stats.seconds < b.seconds) {
            best = Some(f.stats);
        }
    }
    Ok(best.expect("at least one run"))
}

/// As [`measure`] for several renders, alternated run by run, so that a slow
/// phase of a shared machine slows each alike (their ratios are what is reported);
/// each is run once untimed first.
fn measure_alternated(runs: &[(&Compiled, &RenderOptions)], repeat: u32) -> Result<Vec<Stats>> {
    for (c, o) in runs {
        render(c, o, &|_, _| {})?;
    }
    let mut best: Vec<Option<Stats>> = vec![None; runs.len()];
    for _ in 0..repeat.max(1) {
        for ((c, o), best) in runs.iter().zip(&mut best) {
            let f = render(c, o, &|_, _| {})?;
            if best.is_none_or(|s| f.stats.seconds < s.seconds) {
                *best = Some(f.stats);
            }
        }
    }
    Ok(best.into_iter().map(|s| s.expect("at least one run")).collect())
}

fn with_method(mut scene: sdfray_render::Scene, m: Method) -> Result<Compiled> {
    scene.settings.march.method = m;
    Ok(scene.compile()?)
}

/// What the bench is measuring, as a spinner on an interactive stderr (a suite
/// runs for tens of seconds before its last line); nothing on a pipe or a file.
struct Progress(Option<indicatif::ProgressBar>);

impl Progress {
    fn new() -> Progress {
        use std::io::IsTerminal as _;
        Progress(std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new_spinner();
            b.set_style(indicatif::ProgressStyle::with_template("{spinner} {msg} {elapsed}").expect("valid template"));
            b.enable_steady_tick(std::time::Duration::from_millis(120));
            b
        }))
    }

    /// Say what is measured now.
    fn at(&self, what: String) {
        if let Some(b) = &self.0 {
            b.set_message(what);
        }
    }

    /// Run `f` (which prints) with the spinner off the line.
    fn print<T>(&self, f: impl FnOnce() -> T) -> T {
        match &self.0 {
            Some(b) => b.suspend(f),
            None => f(),
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }
}

/// `sdfray bench`.
pub fn run(a: &BenchArgs) -> Result<()> {
    if a.cull {
        return cull_suite(a);
    }
    if a.primary {
        return primary_suite(a);
    }
    if a.plot.is_some() {
        anyhow::bail!("--plot needs --cull");
    }
    let (w, h) = parse_size(&a.size)?;
    let names: Vec<String> =
        if a.scenes.is_empty() { scenes::SCENES.iter().map(|s| s.0.to_string()).collect() } else { a.scenes.clone() };
    if names.iter().any(|n| n.trim().is_empty()) {
        anyhow::bail!("--scenes got an empty name (expected a comma-separated list of scenes, see `sdfray scenes`)");
    }
    if let Some((i, twice)) = names.iter().enumerate().find(|(i, n)| names[..*i].contains(n)) {
        anyhow::bail!("--scenes names {twice:?} twice (the second time at position {})", i + 1);
    }
    // (every name is checked before the first row is printed)
    let picked = names
        .iter()
        .map(|name| scenes::by_name(name).with_context(|| scenes::unknown(name)))
        .collect::<Result<Vec<_>>>()?;
    let pool = pool(a.threads)?;
    let progress = Progress::new();
    // (the table's rows are printed as they are measured; JSON once, at the end)
    if !a.json {
        print_header(w, h)?;
    }
    let mut rows = Vec::new();
    for (i, (name, scene)) in names.iter().zip(picked).enumerate() {
        progress.at(format!("measuring {name} ({} of {})", i + 1, names.len()));
        // primary rays only: the marchers are what is compared
        let prune = a.prune == crate::cli::Toggle::On;
        let o = RenderOptions { mode: Mode::Depth, prune, ..RenderOptions::new(w, h) };
        let plain = with_method(scene.clone(), Method::Sphere)?;
        let relaxed = with_method(scene.clone(), Method::Relaxed { omega: Method::DEFAULT_OMEGA })?;
        let fixed = with_method(scene.clone(), Method::Fixed { step: 0.05 })?;
        let shaded = scene.compile()?;
        let all = RenderOptions { prune, ..RenderOptions::new(w, h) };
        let runs = [(&plain, &o), (&relaxed, &o), (&fixed, &o), (&shaded, &all)];
        let m = pool.install(|| measure_alternated(&runs, a.repeat))?;
        if !a.json {
            progress.print(|| print_row(name, &m[0], &m[1], &m[2], &m[3]))?;
        }
        rows.push((name.clone(), m[0], m[1], m[2], m[3]));
    }
    if a.json {
        let items: Vec<String> = rows
            .iter()
            .map(|(n, p, r, f, s)| {
                format!(
                    "{{\"scene\":\"{n}\",\"width\":{w},\"height\":{h},\"plain\":{},\"relaxed\":{},\"fixed\":{},\"shaded\":{},\"relaxed_over_plain_steps\":{:.4},\"relaxed_over_plain_time\":{:.4},\"fixed_over_plain_steps\":{:.4},\"fixed_over_plain_time\":{:.4}}}",
                    crate::render_cmd::stats_json(p),
                    crate::render_cmd::stats_json(r),
                    crate::render_cmd::stats_json(f),
                    crate::render_cmd::stats_json(s),
                    r.mean_steps() / p.mean_steps().max(1e-9),
                    r.seconds / p.seconds.max(1e-9),
                    f.mean_steps() / p.mean_steps().max(1e-9),
                    f.seconds / p.seconds.max(1e-9),
                )
            })
            .collect();
        outln!("[{}]", items.join(","))?;
    }
    Ok(())
}

/// The default suite's table header.
fn print_header(w: u32, h: u32) -> Result<()> {
    outln!("primary rays at {w}x{h} (depth mode); shaded = all effects at the scene's settings")?;
    outln!("pl = plain sphere tracing, relax = over-relaxed, fixed = fixed steps; a ratio below 1 beats plain")?;
    outln!(
        "{:<12} {:>9} {:>9} {:>10} {:>10} {:>9} {:>9} {:>9} {:>9}",
        "scene",
        "ms/frame",
        "Mrays/s",
        "steps/ray",
        "evals/px",
        "relax÷pl",
        "relax÷pl",
        "fixed÷pl",
        "fixed÷pl"
    )?;
    outln!(
        "{:<12} {:>9} {:>9} {:>10} {:>10} {:>9} {:>9} {:>9} {:>9}   shaded ms",
        "",
        "",
        "",
        "",
        "",
        "(steps)",
        "(time)",
        "(steps)",
        "(time)"
    )?;
    Ok(())
}

/// One row of the default suite's table: a scene's plain, relaxed, fixed and shaded runs.
fn print_row(n: &str, p: &Stats, r: &Stats, f: &Stats, s: &Stats) -> Result<()> {
    outln!(
        "{:<12} {:>9.1} {:>9.2} {:>10.1} {:>10.1} {:>9.2} {:>9.2} {:>9.2} {:>9.2}   {:>9.1}",
        n,
        p.seconds * 1e3,
        p.mrays_per_s(),
        p.mean_steps(),
        p.evals_per_pixel(),
        r.mean_steps() / p.mean_steps().max(1e-9),
        r.seconds / p.seconds.max(1e-9),
        f.mean_steps() / p.mean_steps().max(1e-9),
        f.seconds / p.seconds.max(1e-9),
        s.seconds * 1e3,
    )?;
    Ok(())
}

/// The blend radius of the culling suite's blended `blobs-1000` (about two thirds
/// of the mean sphere radius of 0.075: neighbours merge where they nearly touch).
const BLEND_K: f32 = 0.05;

/// `sdfray bench --cull`: what interval culling and tape pruning buy, side by side.
fn cull_suite(a: &BenchArgs) -> Result<()> {
    let (w, h) = parse_size(&a.size)?;
    if let Some(p) = &a.plot {
        if crate::output::output_extension(p, &["svg"])? != "svg" {
            anyhow::bail!("the plot is SVG: --plot must end in .svg, got {}", p.display());
        }
        crate::output::check_output(p, &[])?;
    }
    let pool = pool(a.threads)?;
    let normals = |prune| RenderOptions { mode: Mode::Normals, prune, ..RenderOptions::new(w, h) };
    let progress = Progress::new();
    // time against scene size: blobs-N, depth and normals, pruned and not
    let mut rows = Vec::new();
    for n in [10usize, 100, 1000, 10_000] {
        progress.at(format!("measuring blobs-{n}, pruned and unpruned"));
        let c = scenes::blobs(n, 1).compile()?;
        let (on, off) = pool.install(|| -> Result<_> {
            let m = measure_alternated(&[(&c, &normals(true)), (&c, &normals(false))], a.repeat)?;
            Ok((m[0], m[1]))
        })?;
        rows.push((n, on, off));
    }
    // blobs-1000 blended: the same spheres in a tree of smooth unions, pruned and not
    // (what culling and pruning do through blends)
    progress.at("measuring blobs-1000 blended, pruned and unpruned".into());
    let blended = scenes::blobs_blended(1000, 1, BLEND_K).compile()?;
    let blend =
        pool.install(|| measure_alternated(&[(&blended, &normals(true)), (&blended, &normals(false))], a.repeat))?;
    // blobs-1000 shaded, a material per sphere against one: what shading many
    // materials costs (the weights follow what is near the hits)
    let (one, each) = (scenes::blobs(1000, 1).compile()?, scenes::blobs_in_colours(1000, 1).compile()?);
    let shade = RenderOptions::new(w, h);
    progress.at("measuring blobs-1000 in one material and in a material per sphere".into());
    let mats = pool.install(|| measure_alternated(&[(&one, &shade), (&each, &shade)], a.repeat))?;
    let mats_ratio = mats[1].seconds / mats[0].seconds.max(1e-9);
    // showcase: evaluations per primary ray, pruned + relaxed against plain
    let show = scenes::showcase();
    let plain = with_method(show.clone(), Method::Sphere)?;
    let relaxed = with_method(show.clone(), Method::Relaxed { omega: Method::DEFAULT_OMEGA })?;
    let depth = |prune| RenderOptions { mode: Mode::Depth, prune, ..RenderOptions::new(w, h) };
    let (off, on, all) = (depth(false), depth(true), RenderOptions { prune: true, ..RenderOptions::new(w, h) });
    // and where the shaded frame's time goes: the showcase with its effects
    // turned on one at a time (lights without shadows, + AO, + shadows; the full
    // frame adds reflections)
    let effects = showcase_effects(&show)?;
    let mut runs = vec![(&plain, &off), (&plain, &on), (&relaxed, &off), (&relaxed, &on), (&plain, &all)];
    runs.extend(effects.iter().map(|(_, c)| (c, &all)));
    progress.at("measuring the showcase: marchers and effects".into());
    let m = pool.install(|| measure_alternated(&runs, a.repeat))?;
    // (primary-only is the pruned plain depth run)
    let (p_plain, p_pruned, p_relaxed, p_both, shaded, primary) = (m[0], m[1], m[2], m[3], m[4], m[1]);
    let steps: Vec<(&str, Stats)> = [("primary rays (depth mode)", primary)]
        .into_iter()
        .chain(effects.iter().zip(&m[5..]).map(|((name, _), s)| (*name, *s)))
        .chain([("+ reflections: the shaded frame", shaded)])
        .collect();
    drop(progress);
    let per_ray = |s: &Stats| s.mean_steps();
    let ratio = shaded.seconds / primary.seconds.max(1e-9);
    if a.json {
        let blobs: Vec<String> = rows
            .iter()
            .map(|(n, on, off)| {
                format!(
                    "{{\"spheres\":{n},\"pruned_seconds\":{:.6},\"unpruned_seconds\":{:.6},\"speedup\":{:.3}}}",
                    on.seconds,
                    off.seconds,
                    off.seconds / on.seconds.max(1e-9)
                )
            })
            .collect();
        outln!(
            "{{\"width\":{w},\"height\":{h},\"blobs\":[{}],\"materials\":{{\"one_seconds\":{:.6},\"each_seconds\":{:.6},\"each_over_one\":{:.3}}},\"blended\":{{\"k\":{BLEND_K},\"pruned_seconds\":{:.6},\"unpruned_seconds\":{:.6},\"speedup\":{:.3}}},\"showcase_evals_per_ray\":{{\"plain\":{:.3},\"pruned\":{:.3},\"relaxed\":{:.3},\"pruned_relaxed\":{:.3}}},\"showcase_shaded_over_primary\":{:.3},\"showcase_effects\":[{}]}}",
            blobs.join(","),
            mats[0].seconds,
            mats[1].seconds,
            mats_ratio,
            blend[0].seconds,
            blend[1].seconds,
            blend[1].seconds / blend[0].seconds.max(1e-9),
            per_ray(&p_plain),
            per_ray(&p_pruned),
            per_ray(&p_relaxed),
            per_ray(&p_both),
            ratio,
            steps
                .iter()
                .map(|(name, s)| format!("{{\"frame\":\"{name}\",\"seconds\":{:.6},\"evals\":{}}}", s.seconds, s.evals))
                .collect::<Vec<_>>()
                .join(",")
        )?;
    } else {
        outln!("blobs-N at {w}x{h}, depth and normals (primary rays), fastest of {}", a.repeat.max(1))?;
        outln!("{:>8} {:>12} {:>12} {:>9}", "spheres", "pruned ms", "unpruned ms", "speedup")?;
        for (n, on, off) in &rows {
            outln!(
                "{:>8} {:>12.1} {:>12.1} {:>8.1}x",
                n,
                on.seconds * 1e3,
                off.seconds * 1e3,
                off.seconds / on.seconds.max(1e-9)
            )?;
        }
        outln!(
            "{:>8} {:>12.1} {:>12.1} {:>8.1}x   (blobs-1000 blended: smooth_union_all, k = {BLEND_K})",
            "blended",
            blend[0].seconds * 1e3,
            blend[1].seconds * 1e3,
            blend[1].seconds / blend[0].seconds.max(1e-9)
        )?;
        outln!()?;
        outln!(
            "blobs-1000 at {w}x{h}, shaded: a material per sphere {:.1} ms, one material {:.1} ms ({mats_ratio:.2}x)",
            mats[1].seconds * 1e3,
            mats[0].seconds * 1e3
        )?;
        outln!()?;
        outln!("showcase at {w}x{h}: field evaluations per primary ray")?;
        outln!("  plain sphere tracing     {:>7.2}", per_ray(&p_plain))?;
        outln!(
            "  pruned                   {:>7.2}  ({:.2} of plain)",
            per_ray(&p_pruned),
            per_ray(&p_pruned) / per_ray(&p_plain)
        )?;
        outln!(
            "  relaxed                  {:>7.2}  ({:.2} of plain)",
            per_ray(&p_relaxed),
            per_ray(&p_relaxed) / per_ray(&p_plain)
        )?;
        outln!(
            "  pruned and relaxed       {:>7.2}  ({:.2} of plain)",
            per_ray(&p_both),
            per_ray(&p_both) / per_ray(&p_plain)
        )?;
        outln!()?;
        outln!("showcase at {w}x{h}: where a shaded frame's time goes (each line adds one effect)")?;
        outln!("  {:<36} {:>9} {:>8} {:>10}", "frame", "ms", "÷ depth", "M evals")?;
        for (name, s) in &steps {
            outln!(
                "  {:<36} {:>9.1} {:>8.2} {:>10.1}",
                name,
                s.seconds * 1e3,
                s.seconds / primary.seconds.max(1e-9),
                s.evals as f64 / 1e6
            )?;
        }
        outln!("showcase shaded ÷ primary-only time: {ratio:.2}")?;
    }
    if let Some(path) = &a.plot {
        crate::output::write_atomic(path, plot_svg(&rows).as_bytes(), &[])?;
    }
    Ok(())
}

/// The showcase with its effects added one at a time, short of the full frame:
/// its lights without shadows (normals, materials, Blinn–Phong, fog), then with
/// ambient occlusion, then with shadows (the full frame adds reflections).
fn showcase_effects(show: &sdfray_render::Scene) -> Result<Vec<(&'static str, Compiled)>> {
    let mut lit = show.clone();
    lit.settings.reflections = 0;
    let ao = lit.settings.ao.take();
    let shadows: Vec<_> = lit.lights.iter().map(|l| l.shadows).collect();
    for l in &mut lit.lights {
        l.shadows = sdfray_render::Shadows::Off;
    }
    let mut with_ao = lit.clone();
    with_ao.settings.ao = ao;
    let mut with_shadows = with_ao.clone();
    for (l, s) in with_shadows.lights.iter_mut().zip(shadows) {
        l.shadows = s;
    }
    Ok(vec![
        ("+ normals, materials, lights, fog", lit.compile()?),
        ("+ ambient occlusion", with_ao.compile()?),
        ("+ shadows", with_shadows.compile()?),
    ])
}

/// A log–log plot of render time against sphere count, pruned and unpruned.
fn plot_svg(rows: &[(usize, Stats, Stats)]) -> String {
    let (w, h, m, ml) = (560.0f64, 320.0f64, 48.0f64, 100.0f64);
    let xs: Vec<f64> = rows.iter().map(|r| (r.0 as f64).log10()).collect();
    let all: Vec<f64> =
        rows.iter().flat_map(|r| [r.1.seconds, r.2.seconds]).map(|s| (s.max(1e-6) * 1e3).log10()).collect();
    let (x0, x1) =
        (xs.iter().cloned().fold(f64::INFINITY, f64::min), xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max));
    let (y0, y1) = (
        all.iter().cloned().fold(f64::INFINITY, f64::min).floor(),
        all.iter().cloned().fold(f64::NEG_INFINITY, f64::max).ceil(),
    );
    let px = |x: f64| ml + (x - x0) / (x1 - x0).max(1e-9) * (w - ml - m);
    let py = |y: f64| h - m - (y - y0) / (y1 - y0).max(1e-9) * (h - 2.0 * m);
    let line = |sel: &dyn Fn(&(usize, Stats, Stats)) -> f64, color: &str| {
        let pts: Vec<String> = rows
            .iter()
            .map(|r| format!("{:.1},{:.1}", px((r.0 as f64).log10()), py((sel(r).max(1e-6) * 1e3).log10())))
            .collect();
        let dots: String = pts
            .iter()
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap_or(("0", "0"));
                format!("<circle cx=\"{x}\" cy=\"{y}\" r=\"3.5\" fill=\"{color}\"/>")
            })
            .collect();
        format!("<polyline fill=\"none\" stroke=\"{color}\" stroke-width=\"2.5\" points=\"{}\"/>{dots}", pts.join(" "))
    };
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    // axes, decades and labels
    svg += &format!("<line x1=\"{ml}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#333\"/>", h - m, w - m, h - m);
    svg += &format!("<line x1=\"{ml}\" y1=\"{m}\" x2=\"{ml}\" y2=\"{}\" stroke=\"#333\"/>", h - m);
    for r in rows {
        let x = px((r.0 as f64).log10());
        svg += &format!("<text x=\"{x:.1}\" y=\"{}\" text-anchor=\"middle\">{}</text>", h - m + 18.0, r.0);
    }
    let mut d = y0;
    while d <= y1 + 1e-9 {
        let y = py(d);
        svg += &format!(
            "<line x1=\"{ml}\" y1=\"{y:.1}\" x2=\"{}\" y2=\"{y:.1}\" stroke=\"#ddd\"/><text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            w - m,
            ml - 6.0,
            y + 4.0,
            format_ms(10f64.powf(d))
        );
        d += 1.0;
    }
    svg +=
        &format!("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">spheres (log)</text>", (ml + w - m) / 2.0, h - 12.0);
    svg += &format!(
        "<text x=\"14\" y=\"{}\" transform=\"rotate(-90 14 {})\" text-anchor=\"middle\">ms per frame (log)</text>",
        h / 2.0,
        h / 2.0
    );
    svg += &line(&|r| r.2.seconds, "#c0392b");
    svg += &line(&|r| r.1.seconds, "#1f6fb2");
    svg += &format!("<text x=\"{}\" y=\"{}\" fill=\"#c0392b\">unpruned</text>", ml + 10.0, m + 4.0);
    svg += &format!("<text x=\"{}\" y=\"{}\" fill=\"#1f6fb2\">pruned</text>", ml + 10.0, m + 20.0);
    svg += "\n</svg>\n";
    svg
}

fn format_ms(v: f64) -> String {
    if v >= 1.0 { format!("{v:.0} ms") } else { format!("{v} ms") }
}

/// `sdfray bench --primary`: primary rays of `sphere` (depth mode): the packet
/// marcher on all threads and on one, against one ray at a time through the point
/// evaluator (the shader way), all at the same settings.
fn primary_suite(a: &BenchArgs) -> Result<()> {
    let (w, h) = parse_size(&a.size)?;
    let c = scenes::sphere_scene().compile()?;
    let o = RenderOptions { mode: Mode::Depth, prune: false, ..RenderOptions::new(w, h) };
    let progress = Progress::new();
    progress.at("measuring packets on all threads, on one, and one ray at a time".into());
    let all = pool(a.threads)?.install(|| measure(&c, &o, a.repeat))?;
    let one = pool(Some(1))?.install(|| measure(&c, &o, a.repeat))?;
    // one ray at a time: the scalar marcher and the point evaluator
    let cam = c.scene().camera.rays(w, h);
    let mut best = f64::INFINITY;
    let mut hits = 0u64;
    // (the first pass is not timed, as in `measure`)
    for run in 0..=a.repeat.max(1) {
        let start = std::time::Instant::now();
        let mut ev = sdfray_field::PointEval::new(c.tape());
        hits = 0;
        for py in 0..h {
            for px in 0..w {
                let ray = cam.ray(px, py, glam::Vec2::splat(0.5));
                let t =
                    sdfray_march::march(&mut |p| ev.eval(p), c.lipschitz(), &ray, &c.scene().settings.march, &mut ());
                hits += t.outcome.is_hit() as u64;
            }
        }
        if run > 0 {
            best = best.min(start.elapsed().as_secs_f64());
        }
    }
    drop(progress);
    let rays = (w * h) as f64;
    let mr = |s: f64| rays / s / 1e6;
    if a.json {
        outln!(
            "{{\"width\":{w},\"height\":{h},\"packets_all_threads_mrays\":{:.3},\"packets_one_thread_mrays\":{:.3},\"scalar_one_thread_mrays\":{:.3},\"batching_gain\":{:.3},\"thread_scaling\":{:.3}}}",
            all.mrays_per_s(),
            one.mrays_per_s(),
            mr(best),
            one.mrays_per_s() / mr(best),
            all.mrays_per_s() / one.mrays_per_s().max(1e-9)
        )?;
        return Ok(());
    }
    outln!(
        "sphere at {w}x{h}, depth mode (primary rays, hit at d < {}, max distance {}, {} steps)",
        c.scene().settings.march.hit_epsilon,
        c.scene().settings.march.max_distance,
        c.scene().settings.march.max_steps
    )?;
    outln!("  packets, all threads          {:>8.2} Mrays/s  ({:.1} ms)", all.mrays_per_s(), all.seconds * 1e3)?;
    outln!("  packets, one thread           {:>8.2} Mrays/s  ({:.1} ms)", one.mrays_per_s(), one.seconds * 1e3)?;
    outln!("  one ray at a time, one thread {:>8.2} Mrays/s  ({:.1} ms, {hits} hits)", mr(best), best * 1e3)?;
    outln!("  batching gain (one thread)        {:.1}x", one.mrays_per_s() / mr(best))?;
    outln!("  thread scaling                    {:.2}x", all.mrays_per_s() / one.mrays_per_s().max(1e-9))?;
    Ok(())
}

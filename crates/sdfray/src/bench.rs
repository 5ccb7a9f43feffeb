//! `sdfray bench`: every standard scene rendered side by side with each marcher,
//! in one run, so that ratios compare like with like.

use crate::cli::{BenchArgs, parse_size};
use crate::render_cmd::pool;
use anyhow::{Context, Result};
use sdfray_march::Method;
use sdfray_render::{Compiled, Mode, RenderOptions, Stats, render, scenes};

/// One measurement: the fastest of `repeat` renders.
fn measure(c: &Compiled, o: &RenderOptions, repeat: u32) -> Result<Stats> {
    let mut best: Option<Stats> = None;
    for _ in 0..repeat.max(1) {
        let f = render(c, o, &|_, _| {})?;
        if best.is_none_or(|b| f.stats.seconds < b.seconds) {
            best = Some(f.stats);
        }
    }
    Ok(best.expect("at least one run"))
}

fn with_method(mut scene: sdfray_render::Scene, m: Method) -> Result<Compiled> {
    scene.settings.march.method = m;
    Ok(scene.compile()?)
}

/// `sdfray bench`.
pub fn run(a: &BenchArgs) -> Result<()> {
    let (w, h) = parse_size(&a.size)?;
    let names: Vec<String> = if a.scenes.is_empty() {
        scenes::SCENES.iter().map(|s| s.0.to_string()).collect()
    } else {
        a.scenes.clone()
    };
    let pool = pool(a.threads)?;
    let mut rows = Vec::new();
    for name in &names {
        let scene = scenes::by_name(name).with_context(|| format!("unknown scene {name:?}"))?;
        // primary rays only: the marchers are what is compared
        let o = RenderOptions { mode: Mode::Depth, ..RenderOptions::new(w, h) };
        let plain = with_method(scene.clone(), Method::Sphere)?;
        let relaxed = with_method(scene.clone(), Method::Relaxed { omega: 1.6 })?;
        let fixed = with_method(scene.clone(), Method::Fixed { step: 0.05 })?;
        let shaded = scene.compile()?;
        let (p, r, f, s) = pool.install(|| -> Result<_> {
            Ok((
                measure(&plain, &o, a.repeat)?,
                measure(&relaxed, &o, a.repeat)?,
                measure(&fixed, &o, a.repeat)?,
                measure(&shaded, &RenderOptions::new(w, h), a.repeat)?,
            ))
        })?;
        rows.push((name.clone(), p, r, f, s));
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
        println!("[{}]", items.join(","));
        return Ok(());
    }
    println!("primary rays at {w}x{h} (depth mode); shaded = all effects at the scene's settings");
    println!(
        "{:<12} {:>9} {:>9} {:>10} {:>10} {:>9} {:>9} {:>9} {:>9}",
        "scene", "ms/frame", "Mrays/s", "steps/ray", "evals/px", "relax÷pl", "relax÷pl", "fixed÷pl", "fixed÷pl"
    );
    println!(
        "{:<12} {:>9} {:>9} {:>10} {:>10} {:>9} {:>9} {:>9} {:>9}   shaded ms",
        "", "", "", "", "", "(steps)", "(time)", "(steps)", "(time)"
    );
    for (n, p, r, f, s) in &rows {
        println!(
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
        );
    }
    Ok(())
}

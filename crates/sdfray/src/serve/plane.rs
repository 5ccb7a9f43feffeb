//! The 2D panels' work: scenes to fields (cached), traces, field backgrounds,
//! values, probes and whole figures, all through `sdfray-figures`, the code
//! behind `sdfray figure`.
//!
//! The browser draws what this returns and computes nothing itself: every
//! sample, ring radius, touch point, stop reason, iso-line and probe value
//! comes from the library's `trace`, `fan`, `probe`, `project_to_surface` and
//! `FieldGrid`. Traces come back as data rather than as the figures' SVG so
//! that dragging can redraw at 60 Hz (the background is fetched only when the
//! scene or the view changes). Rejected: a JavaScript marcher (it would teach
//! one algorithm and render with another) and sending the whole figure SVG on
//! every drag (the field background dominates its cost).

use super::api::*;
use glam::{Vec2, Vec3, Vec4};
use sdfray_field::{Sdf, box2, circle, half_plane, readable, rounded_box2};
use sdfray_figures::{
    Field2, FieldGrid, FigureKind, FigureOptions, Ray2, Rect, fan, method_name, nice_step, probe, project_to_surface,
    scenes, simplify_loop, skipped_surfaces, svg, touch_points, trace,
};
use sdfray_march::{MarchSettings, Method};
use std::fmt::Write;
use std::sync::{Arc, Condvar, Mutex};
use std::time::Instant;

/// A compiled 2D scene and the view its script asked for.
pub struct PlaneField {
    /// The compiled field.
    pub field: Field2,
    /// The script's `figure(..).view(..)`, as a centre and a height.
    pub view: Option<(Vec2, f32)>,
    /// The files the script imported: the cached field is stale once one changes.
    pub imports: super::Imports,
}

/// Compiled 2D scenes, most recently used first.
pub struct PlaneCache {
    entries: Mutex<Vec<(PlaneScene, Arc<PlaneField>)>>,
    /// How many 2D scripts run now (at most [`MAX_CONCURRENT_SCRIPTS`]), and
    /// the signal that one has finished.
    scripts: (Mutex<usize>, Condvar),
    /// How long a script waits for a slot before it is refused.
    queue_timeout: std::time::Duration,
}

/// The most 2D scene scripts run at once. Each may hold up to the memory
/// limit (1 GiB by default), and the 2D endpoints take more requests at once
/// than renders do: six scripts filling their memory at once took 6.3 GB.
/// (Renders run theirs inside their own slots, [`MAX_CONCURRENT_RENDERS`].)
pub const MAX_CONCURRENT_SCRIPTS: usize = 2;

const CACHE_ENTRIES: usize = 32;

impl PlaneCache {
    /// An empty cache, whose scripts wait at most `queue_timeout` for a slot.
    pub fn new(queue_timeout: std::time::Duration) -> PlaneCache {
        PlaneCache { entries: Mutex::new(Vec::new()), scripts: (Mutex::new(0), Condvar::new()), queue_timeout }
    }

    /// The field of `scene`, compiled once and reused while it stays in the cache.
    pub fn get(&self, scene: &PlaneScene) -> Result<Arc<PlaneField>, ApiError> {
        if let Some(f) = self.cached(scene) {
            return Ok(f);
        }
        // a script runs in one of a few slots (held until its field is cached)
        let _slot = match scene.script {
            Some(_) => {
                let slot = self.script_slot()?;
                // (another request for the same script may have built it meanwhile)
                if let Some(f) = self.cached(scene) {
                    return Ok(f);
                }
                Some(slot)
            }
            None => None,
        };
        let built = Arc::new(build(scene)?);
        let mut e = self.entries.lock().unwrap_or_else(|p| p.into_inner());
        // (a request for the same scene may have built it meanwhile, from other files)
        e.retain(|(k, _)| k != scene);
        e.insert(0, (scene.clone(), built.clone()));
        super::trim_cache(&mut e, CACHE_ENTRIES, |(_, f)| f.field.tape().len());
        Ok(built)
    }

    /// The cached field of `scene`, moved to the front.
    fn cached(&self, scene: &PlaneScene) -> Option<Arc<PlaneField>> {
        let mut e = self.entries.lock().unwrap_or_else(|p| p.into_inner());
        let i = e.iter().position(|(k, _)| k == scene)?;
        let hit = e.remove(i);
        // (an imported file changed: build again)
        if !hit.1.imports.current() {
            return None;
        }
        let f = hit.1.clone();
        e.insert(0, hit);
        Some(f)
    }

    /// How many 2D scripts run now.
    pub fn scripts_running(&self) -> usize {
        *self.scripts.0.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// One of the [`MAX_CONCURRENT_SCRIPTS`] slots, once one is free (given back
    /// when dropped, however the script ends); 503 if none frees within the
    /// queue timeout (as for renders, [`RENDER_QUEUE_SECONDS`] unless told).
    fn script_slot(&self) -> Result<ScriptSlot<'_>, ApiError> {
        let (count, freed) = &self.scripts;
        let deadline = Instant::now() + self.queue_timeout;
        let mut n = count.lock().unwrap_or_else(|p| p.into_inner());
        while *n >= MAX_CONCURRENT_SCRIPTS {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(ApiError::new(
                    axum::http::StatusCode::SERVICE_UNAVAILABLE,
                    format!(
                        "all {MAX_CONCURRENT_SCRIPTS} 2D script slots stayed busy for {} s; try again",
                        self.queue_timeout.as_secs_f32()
                    ),
                ));
            }
            n = freed.wait_timeout(n, left).unwrap_or_else(|p| p.into_inner()).0;
        }
        *n += 1;
        Ok(ScriptSlot(&self.scripts))
    }
}

/// A held 2D script slot.
struct ScriptSlot<'a>(&'a (Mutex<usize>, Condvar));

impl Drop for ScriptSlot<'_> {
    fn drop(&mut self) {
        *self.0.0.lock().unwrap_or_else(|p| p.into_inner()) -= 1;
        self.0.1.notify_one();
    }
}

/// A function that builds a scene.
type Builder = fn() -> Sdf;

/// The built-in 2D scenes by name.
pub const BUILTINS: [(&str, Builder); 5] = [
    ("stepping-circle", scenes::stepping_circle),
    ("circles-and-ground", scenes::circles_and_ground),
    ("unit-circle", scenes::unit_circle),
    ("thin-wall", scenes::thin_wall),
    ("squashed-ellipse", scenes::squashed_ellipse),
];

/// Build and compile a 2D scene.
fn build(spec: &PlaneScene) -> Result<PlaneField, ApiError> {
    let shapes = !spec.circles.is_empty() || !spec.boxes.is_empty() || spec.ground.is_some();
    let sources = usize::from(spec.builtin.is_some()) + usize::from(spec.script.is_some()) + usize::from(shapes);
    if sources != 1 {
        return Err(ApiError::invalid(
            "a 2D scene needs exactly one of builtin, script, or shapes (circles, boxes, ground)",
        ));
    }
    let mut imports = super::Imports::default();
    let (sdf, view) = if let Some(name) = &spec.builtin {
        let f = BUILTINS.iter().find(|(n, _)| n == name).ok_or_else(|| {
            let names: Vec<&str> = BUILTINS.iter().map(|(n, _)| *n).collect();
            ApiError::invalid(format!("unknown built-in 2D scene {name:?} (known: {})", names.join(", ")))
        })?;
        (f.1(), None)
    } else if let Some(src) = &spec.script {
        ApiError::check_script(src)?;
        let (loaded, read) = super::load_script(src, &super::script_options()).map_err(|e| ApiError::scene(&e))?;
        imports = read;
        match loaded.figure() {
            Some(fig) => {
                let view = fig.view.map(|v| (v.center, v.height));
                // (the page widens the view to its own aspect: a view it cannot
                // ask the field of would leave the panel drawing the old scene;
                // told at the `.view(..)` call, as the script's own errors are)
                if let Some((c, h)) = view
                    && !(c.abs().max_element() <= MAX_VIEW_CENTRE && h <= MAX_VIEW_HEIGHT)
                {
                    let message = format!(
                        "view: the explorer shows views centred within ±{MAX_VIEW_CENTRE} and at most {MAX_VIEW_HEIGHT} high, got centre [{}, {}] and height {}",
                        readable(c.x),
                        readable(c.y),
                        readable(h)
                    );
                    let mut e = loaded.error_at_end(message);
                    if let Some(at) = &loaded.sites.camera {
                        (e.file, e.line, e.col, e.source_line) =
                            (at.file.clone(), at.line, at.col, at.source_line.clone());
                    }
                    return Err(ApiError::scene(&e));
                }
                (fig.field.clone(), view)
            }
            None => {
                return Err(ApiError::invalid(
                    "this script builds a 3D scene; the 2D panels need a 2D shape (circle, box2, …) or figure(..)",
                ));
            }
        }
    } else {
        let n = spec.circles.len() + spec.boxes.len();
        ensure(n <= MAX_SHAPES, || format!("at most {MAX_SHAPES} shapes, got {n}"))?;
        let at = |s: Sdf, c: Vec2| s.translate(Vec3::new(c.x, c.y, 0.0));
        let mut parts = Vec::new();
        for c in &spec.circles {
            let centre = point("circle center", c.center)?;
            ensure(c.radius.is_finite() && c.radius > 0.0 && c.radius <= MAX_COORD, || {
                format!("circle radius must be positive and at most {MAX_COORD}, got {}", c.radius)
            })?;
            parts.push(at(circle(c.radius), centre));
        }
        for b in &spec.boxes {
            let centre = point("box center", b.center)?;
            let half = point("box half", b.half)?;
            ensure(half.x > 0.0 && half.y > 0.0, || {
                format!("box half extents must be positive, got {}, {}", half.x, half.y)
            })?;
            ensure(b.round.is_finite() && b.round >= 0.0 && b.round <= half.min_element(), || {
                format!("box round must be from 0 to the smaller half extent, got {}", b.round)
            })?;
            let shape = if b.round > 0.0 { rounded_box2(half, Vec4::splat(b.round)) } else { box2(half) };
            parts.push(at(shape, centre));
        }
        if let Some(y) = spec.ground {
            parts.push(half_plane(Vec2::Y, -coord("ground", y)?));
        }
        (Sdf::union_all(parts), None)
    };
    let field = Field2::new(&sdf).map_err(|e| ApiError::invalid(e.to_string()))?;
    Ok(PlaneField { field, view, imports })
}

fn arr(v: Vec2) -> [f32; 2] {
    [v.x, v.y]
}

/// March settings from a request, with the explorer's defaults and limits.
pub fn march_settings(m: &MarchSpec) -> Result<MarchSettings, ApiError> {
    let eps = m.epsilon.unwrap_or(1e-3);
    ensure(eps.is_finite() && (1e-6..=1.0).contains(&eps), || {
        format!("epsilon must be from 0.000001 to 1, got {eps}")
    })?;
    let max_steps = m.max_steps.unwrap_or(64);
    ensure((1..=MAX_TRACE_STEPS).contains(&max_steps), || {
        format!("max_steps must be from 1 to {MAX_TRACE_STEPS}, got {max_steps}")
    })?;
    let max_distance = m.max_distance.unwrap_or(6.5);
    ensure(max_distance.is_finite() && max_distance > 0.0 && max_distance <= MAX_COORD, || {
        format!("max_distance must be positive and at most {MAX_COORD}, got {max_distance}")
    })?;
    let method = match m.method {
        MethodName::Sphere => Method::Sphere,
        MethodName::Fixed => {
            let step = m.step.unwrap_or(0.4);
            ensure(step.is_finite() && (1e-3..=100.0).contains(&step), || {
                format!("step must be from 0.001 to 100, got {step}")
            })?;
            Method::Fixed { step }
        }
        MethodName::Relaxed => {
            let omega = m.omega.unwrap_or(Method::DEFAULT_OMEGA);
            ensure(omega.is_finite() && (1.0..2.0).contains(&omega), || {
                format!("omega must be in [1, 2), got {omega}")
            })?;
            Method::Relaxed { omega }
        }
    };
    let s = MarchSettings { hit_epsilon: eps, max_distance, max_steps, method, step_scale: 1.0 };
    s.validate().map_err(|e| ApiError::invalid(e.to_string()))?;
    Ok(s)
}

/// A ray direction given as `dir` or as `angle` (degrees), if either.
fn direction(dir: Option<[f32; 2]>, angle: Option<f32>) -> Result<Option<Vec2>, ApiError> {
    match (dir, angle) {
        (Some(_), Some(_)) => Err(ApiError::invalid("give dir or angle, not both")),
        (Some(d), None) => point("dir", d).map(Some),
        (None, Some(a)) => {
            ensure(a.is_finite(), || format!("angle must be finite, got {a}"))?;
            Ok(Some(Vec2::from_angle(a.to_radians())))
        }
        (None, None) => Ok(None),
    }
}

/// The rays of a trace request.
fn rays(req: &TraceRequest) -> Result<Vec<Ray2>, ApiError> {
    let origin = point("origin", req.origin)?;
    let dir =
        direction(req.dir, req.angle)?.ok_or_else(|| ApiError::invalid("give the ray direction as dir or angle"))?;
    ensure(dir.length_squared() > 1e-12, || "dir must not be zero".into())?;
    let count = req.rays.unwrap_or(1);
    ensure((1..=MAX_RAYS).contains(&count), || format!("rays must be from 1 to {MAX_RAYS}, got {count}"))?;
    let spread = req.spread.unwrap_or(0.0);
    ensure(spread.is_finite() && (0.0..=360.0).contains(&spread), || {
        format!("spread must be from 0 to 360 degrees, got {}", readable(spread))
    })?;
    Ok(fan(origin, dir, count, spread))
}

/// `POST /api/trace`: march every ray of the request (asking `go_on` before each).
pub fn traces(f: &PlaneField, req: &TraceRequest, go_on: &dyn Fn() -> bool) -> Result<TraceResponse, ApiError> {
    let start = Instant::now();
    // (as in the scene language: a method's parameter without its method is a
    // mistake; a figure's `step` is its fixed-step comparison, whatever the method)
    let m = &req.march;
    ensure(m.step.is_none() || m.method == MethodName::Fixed, || "march: step needs method \"fixed\"".into())?;
    ensure(m.omega.is_none() || m.method == MethodName::Relaxed, || "march: omega needs method \"relaxed\"".into())?;
    let settings = march_settings(m)?;
    let rays = rays(req)?;
    let samples = rays.len() as u64 * settings.max_steps as u64;
    ensure(samples <= MAX_TRACE_SAMPLES, || {
        format!("rays × max_steps must be at most {MAX_TRACE_SAMPLES}, got {} × {}", rays.len(), settings.max_steps)
    })?;
    let field = &f.field;
    let mut out = Vec::with_capacity(rays.len());
    let mut counts = Counts::default();
    for ray in &rays {
        if !go_on() {
            return Err(left());
        }
        let t = trace(field, ray, &settings).map_err(|e| ApiError::invalid(e.to_string()))?;
        match t.outcome {
            sdfray_march::Outcome::Hit => counts.hit += 1,
            sdfray_march::Outcome::MissMaxDistance => counts.miss_max_distance += 1,
            sdfray_march::Outcome::MissMaxSteps => counts.miss_max_steps += 1,
        }
        // where each ring meets the surface (exact distances only), as the figures draw it
        let touches = touch_points(field, &t);
        let samples = t
            .samples
            .iter()
            .zip(touches)
            .map(|(s, touch)| SampleOut {
                t: s.t,
                p: arr(s.point),
                d: s.distance,
                r: s.radius,
                step: s.step,
                touch: touch.map(arr),
            })
            .collect();
        // stepping over a surface only happens when steps are not the safe distance
        let skipped = if matches!(settings.method, Method::Sphere) {
            Vec::new()
        } else {
            skipped_surfaces(field, &t).into_iter().map(arr).collect()
        };
        out.push(TraceOut {
            origin: arr(t.ray.origin),
            dir: arr(t.ray.dir),
            outcome: t.outcome.name(),
            steps: t.steps(),
            t_end: if t.t_end.is_finite() { t.t_end } else { settings.max_distance },
            end: arr(t.end()),
            ended_inside: t.ended_inside(),
            samples,
            skipped,
        });
    }
    Ok(TraceResponse {
        lipschitz: field.lipschitz(),
        exactness: field.sdf().exactness().name(),
        method: method_name(settings.method),
        epsilon: settings.hit_epsilon,
        max_steps: settings.max_steps,
        max_distance: settings.max_distance,
        traces: out,
        counts,
        ms: start.elapsed().as_secs_f64() * 1e3,
        view: f.view.map(|(c, h)| RectSpec { min: arr(c - Vec2::splat(0.5 * h)), max: arr(c + Vec2::splat(0.5 * h)) }),
    })
}

/// The answer to a request whose work stopped because its client left (which
/// no one reads).
fn left() -> ApiError {
    ApiError::new(axum::http::StatusCode::SERVICE_UNAVAILABLE, "the request was given up")
}

/// A rectangle from the request, checked.
fn rect(name: &str, r: &RectSpec) -> Result<Rect, ApiError> {
    let (a, b) = (point(name, r.min)?, point(name, r.max)?);
    ensure(b.x > a.x && b.y > a.y, || format!("{name} must have max above min on both axes"))?;
    // (and wide enough for an f32's steps where it lies, as a figure's view)
    let reach = a.abs().max_element().max(b.abs().max_element());
    let least = sdfray_figures::narrowest_view(reach);
    ensure(b.x - a.x >= least && b.y - a.y >= least && b.x - a.x > 1e-4 && b.y - a.y > 1e-4, || {
        format!(
            "{name} must be more than {} wide and high (0.0001, and {:e} of its farthest coordinate: an f32 has too few steps across a narrower one), got {} by {}",
            readable(least),
            sdfray_figures::MIN_VIEW_SHARE,
            readable(b.x - a.x),
            readable(b.y - a.y)
        )
    })?;
    Ok(Rect::new(a, b))
}

/// The default view of a scene: the script's, or its shapes' extent with a
/// margin (`Sdf::finite_span`: a ground line beside circles fits both), grown
/// to the narrowest view there (as the figures fit theirs).
fn default_view(f: &PlaneField, aspect: f32) -> Rect {
    if let Some((c, h)) = f.view {
        let half = Vec2::new(h * aspect, h) * 0.5;
        return Rect::new(c - half, c + half);
    }
    let fallback = Rect::new(Vec2::new(-2.6, -1.3), Vec2::new(2.6, 1.8));
    let r = sdfray_figures::shapes_extent(f.field.sdf(), fallback);
    let r = if r.size().max_element() < 1e3 { r } else { fallback };
    sdfray_figures::widened(r.expand(0.15 * r.size().max_element().max(0.1)))
}

/// Path data for polylines in plane coordinates, rounded to `decimals`.
fn path(lines: &[Vec<Vec2>], closed: bool, decimals: usize, out: &mut String) {
    for l in lines {
        for (i, p) in l.iter().enumerate() {
            let _ = write!(
                out,
                "{}{} {}",
                if i == 0 { 'M' } else { 'L' },
                svg::fixed(p.x, decimals),
                svg::fixed(p.y, decimals)
            );
        }
        if closed && !l.is_empty() {
            out.push('Z');
        }
    }
}

/// `POST /api/field`: the field as colour bands, iso-lines and the surface,
/// the same construction as the figures' background.
/// `go_on` is asked between blocks of samples (see [`FieldGrid::sample_while`]).
pub fn field(f: &PlaneField, req: &FieldRequest, go_on: &dyn Fn() -> bool) -> Result<FieldResponse, ApiError> {
    let start = Instant::now();
    let [w, h] = req.size;
    ensure((16..=MAX_FIELD_SIDE).contains(&w) && (16..=MAX_FIELD_SIDE).contains(&h), || {
        format!("size must be 16 to {MAX_FIELD_SIDE} pixels a side, got {w}x{h}")
    })?;
    let cell = req.cell.unwrap_or(4.0);
    ensure(cell.is_finite() && (1.0..=32.0).contains(&cell), || {
        format!("cell must be from 1 to 32 pixels, got {cell}")
    })?;
    let (nx, ny) = ((w as f32 / cell).ceil() as usize + 1, (h as f32 / cell).ceil() as usize + 1);
    ensure(nx * ny <= MAX_FIELD_SAMPLES, || {
        format!("the grid would have {} samples, over the limit of {MAX_FIELD_SAMPLES}: use a larger cell", nx * ny)
    })?;
    let aspect = w as f32 / h as f32;
    let world = match &req.view {
        Some(v) => rect("view", v)?,
        // (held to a given view's rule: a shape far out fits no view that can be sent back)
        None => {
            let v = default_view(f, aspect);
            let spec = RectSpec { min: v.min.to_array(), max: v.max.to_array() };
            rect("view", &spec).map_err(|_| {
                ApiError::invalid(format!(
                    "the view fitted to the shapes, ({}, {})..({}, {}), must lie within ±{MAX_COORD} of 0 and be wide enough to draw there: give a view",
                    readable(v.min.x),
                    readable(v.min.y),
                    readable(v.max.x),
                    readable(v.max.y)
                ))
            })?
        }
    }
    .fit_aspect(aspect);
    let scale = w as f32 / world.size().x;
    let grid = FieldGrid::sample_while(&f.field, world, nx, ny, go_on).ok_or_else(left)?;
    let (lo, hi) = grid.range();
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (0.0, 1.0) };
    // iso-levels: multiples of a nice step, about 12 over the range (as the figures)
    let step = nice_step((hi - lo) / 12.0);
    let levels: Vec<f32> = ((lo / step).ceil() as i64..=(hi / step).floor() as i64).map(|k| k as f32 * step).collect();
    // enough decimals for a tenth of a pixel; simplification to a third of one
    let decimals = ((scale * 10.0).log10().ceil().max(0.0) as usize).min(6);
    let tol = 0.3 / scale;
    let top = levels.last().map_or(hi, |&c| c + 0.5 * step);
    let mut bands = Vec::new();
    for &c in levels.iter().rev() {
        let loops: Vec<Vec<Vec2>> = grid.contour(c).iter().map(|l| simplify_loop(l, tol)).collect();
        let mut d = String::new();
        path(&loops, true, decimals, &mut d);
        if !d.is_empty() {
            bands.push(BandOut { level: c, color: svg::field_color(c - 0.5 * step, lo, hi), d });
        }
    }
    let mut iso = String::new();
    for &c in levels.iter().filter(|&&c| c != 0.0) {
        path(&grid.iso_lines(c), false, decimals, &mut iso);
    }
    let mut surface = String::new();
    path(&grid.iso_lines(0.0), false, decimals, &mut surface);
    // the legend: one piece per band from the deepest inside to the farthest outside
    let (llo, lhi) = (lo.min(0.0), hi.max(0.0));
    let mut edges = vec![llo];
    edges.extend(levels.iter().copied().filter(|&c| c > llo && c < lhi));
    if llo < 0.0 && lhi > 0.0 && !edges.contains(&0.0) {
        edges.push(0.0);
        edges.sort_by(f32::total_cmp);
    }
    edges.push(lhi);
    let legend = edges
        .windows(2)
        .map(|e| LegendOut { from: e[0], to: e[1], color: svg::field_color(0.5 * (e[0] + e[1]), lo, hi) })
        .collect();
    Ok(FieldResponse {
        view: RectSpec { min: arr(world.min), max: arr(world.max) },
        scale,
        lo,
        hi,
        step,
        levels,
        background: svg::field_color(top, lo, hi),
        bands,
        iso,
        surface,
        legend,
        lipschitz: f.field.lipschitz(),
        exactness: f.field.sdf().exactness().name(),
        ms: start.elapsed().as_secs_f64() * 1e3,
    })
}

/// `POST /api/value`: the field at each point.
pub fn values(f: &PlaneField, req: &ValueRequest) -> Result<ValueResponse, ApiError> {
    let n = req.points.len();
    ensure((1..=MAX_VALUE_POINTS).contains(&n), || {
        format!("points must hold 1 to {MAX_VALUE_POINTS} points, got {n}")
    })?;
    let pts = req.points.iter().map(|&p| point("point", p)).collect::<Result<Vec<_>, _>>()?;
    let mut eval = f.field.evaluator();
    Ok(ValueResponse { values: pts.into_iter().map(&mut eval).collect() })
}

/// `POST /api/probe`: the four probes around a (snapped) point.
pub fn probe_at(f: &PlaneField, req: &ProbeRequest) -> Result<ProbeResponse, ApiError> {
    let p = point("point", req.point)?;
    let eps = req.eps.unwrap_or(0.12);
    // (as the trace's ε: below it the stencil's samples round to one value)
    ensure(eps.is_finite() && (1e-6..=10.0).contains(&eps), || format!("eps must be from 0.000001 to 10, got {eps}"))?;
    let p = if req.snap.unwrap_or(true) { project_to_surface(&f.field, p, 1e-3) } else { p };
    let bad = |e: sdfray_figures::FigureError| ApiError::invalid(e.to_string());
    let pr = probe(&f.field, p, eps).map_err(bad)?;
    let reference = probe(&f.field, p, 1e-4).map_err(bad)?;
    let s = |s: sdfray_figures::ProbeSample| ProbeSampleOut { p: arr(s.point), d: s.value };
    // (a vanishing gradient has no direction: no normal, rather than a made-up one)
    let (n, rn) = (pr.defined_normal(), reference.defined_normal());
    Ok(ProbeResponse {
        point: arr(pr.point),
        value: pr.value,
        eps,
        left: s(pr.left),
        right: s(pr.right),
        below: s(pr.below),
        above: s(pr.above),
        gradient: arr(pr.gradient),
        gradient_length: pr.gradient.length(),
        normal: n.map(arr),
        reference_normal: rn.map(arr),
        error_degrees: n.zip(rn).map(|(a, b)| a.dot(b).clamp(-1.0, 1.0).acos().to_degrees()),
    })
}

/// `POST /api/figure`: one of the CLI's figures, as SVG (asking `go_on`
/// before each trace and between blocks of field samples).
pub fn figure(cache: &PlaneCache, req: &FigureRequest, go_on: &dyn Fn() -> bool) -> Result<String, ApiError> {
    let kind = FigureKind::from_name(&req.kind).ok_or_else(|| {
        let names: Vec<&str> = FigureKind::ALL.iter().map(|k| k.name()).collect();
        ApiError::invalid(format!("unknown figure {:?} (known: {})", req.kind, names.join(", ")))
    })?;
    // a script's scene brings its view, as `sdfray figure --scene-file` takes it
    let (scene, centred_view) = match &req.scene {
        Some(s) => {
            let f = cache.get(s)?;
            (Some(f.field.sdf().clone()), f.view)
        }
        None => (None, None),
    };
    let march = req.march.map(|m| march_settings(&m)).transpose()?;
    let opts = FigureOptions {
        scene,
        view: req.view.as_ref().map(|v| rect("view", v)).transpose()?,
        centred_view,
        size: req.size.map(|[w, h]| (w, h)),
        origin: req.origin.map(|p| point("origin", p)).transpose()?,
        dir: direction(req.dir, req.angle)?,
        rays: req.rays,
        spread: req.spread,
        hit_epsilon: march.map(|m| m.hit_epsilon),
        max_steps: march.map(|m| m.max_steps),
        max_distance: march.map(|m| m.max_distance),
        fixed_step: req.march.and_then(|m| m.step),
        probe_eps: req.probe_eps,
        point: req.point.map(|p| point("point", p)).transpose()?,
    };
    if let Some((w, h)) = opts.size {
        let ((lw, lh), most) = (sdfray_figures::MIN_SIZE, MAX_FIGURE_SIDE);
        ensure((lw..=most).contains(&w) && (lh..=most).contains(&h), || {
            format!("figure size must be {lw}x{lh} to {most}x{most} pixels, got {w}x{h}")
        })?;
    }
    sdfray_figures::render_while(kind, &opts, go_on).map_err(|e| match e {
        sdfray_figures::FigureError::Stopped => left(),
        e => ApiError::invalid(e.to_string()),
    })
}

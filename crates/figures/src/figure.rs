//! The six figures: what each one shows, its defaults (the article's), and its
//! drawing.
//!
//! One entry point, [`render`], takes a [`FigureKind`] and [`FigureOptions`]
//! whose every field is optional: unset means "the article's default for this
//! figure". The CLI maps its flags onto the options one to one, and a scene
//! from anywhere (built in, flags, a scene file) is just `Some(sdf)`.
//! Rejected: one options struct per figure, which would make the CLI and the
//! explorer repeat six near-identical sets of flags and defaults.

use crate::draw::{self, FieldInfo, TraceStyle};
use crate::error::{FigureError, bad};
use crate::field2::Field2;
use crate::grid::Rect;
use crate::probe::{probe, project_to_surface};
use crate::scenes;
use crate::svg::{Svg, View, fixed, num, palette, pretty, signed};
use crate::trace::{Ray2, Trace2, fan, method_name, skipped_surfaces, surface_entry, trace, trace_with_lipschitz};
use glam::Vec2;
use sdfray_field::{Sdf, readable};
use sdfray_march::{MarchSettings, Method, Outcome};

/// Which figure to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FigureKind {
    /// One ray sphere-traced towards a circle, each sample with its safe ring.
    Stepping,
    /// A fan of rays through circles and a ground line, coloured by stop reason.
    Scene,
    /// The four gradient probes around a surface point and the normal.
    Normal,
    /// The field as a heatmap with iso-distance lines and the zero contour.
    Field,
    /// The same ray with fixed steps and with sphere tracing.
    FixedVsSphere,
    /// A non-conservative field (L > 1) traced without and with the 1/L correction.
    Overshoot,
}

impl FigureKind {
    /// Every figure, in the article's order.
    pub const ALL: [FigureKind; 6] = [
        FigureKind::Stepping,
        FigureKind::Scene,
        FigureKind::Normal,
        FigureKind::Field,
        FigureKind::FixedVsSphere,
        FigureKind::Overshoot,
    ];

    /// The name used on the command line and for file names.
    pub fn name(self) -> &'static str {
        match self {
            FigureKind::Stepping => "stepping",
            FigureKind::Scene => "scene",
            FigureKind::Normal => "normal",
            FigureKind::Field => "field",
            FigureKind::FixedVsSphere => "fixed-vs-sphere",
            FigureKind::Overshoot => "overshoot",
        }
    }

    /// The figure named `name`.
    pub fn from_name(name: &str) -> Option<FigureKind> {
        FigureKind::ALL.into_iter().find(|k| k.name() == name)
    }

    /// One line about what the figure shows.
    pub fn about(self) -> &'static str {
        match self {
            FigureKind::Stepping => "one ray sphere-traced towards a circle, each sample with its safe ring",
            FigureKind::Scene => "a fan of rays through circles and a ground line, coloured by stop reason",
            FigureKind::Normal => "the four gradient probes around a surface point and the normal they give",
            FigureKind::Field => "the scene's signed distance as a heatmap with iso-distance lines",
            FigureKind::FixedVsSphere => "the same ray with fixed steps and with sphere tracing",
            FigureKind::Overshoot => "a field with L > 1 traced without and with the 1/L correction",
        }
    }

    /// The article's scene for this figure.
    pub fn default_scene(self) -> Sdf {
        match self {
            FigureKind::Stepping => scenes::stepping_circle(),
            FigureKind::Scene | FigureKind::Field => scenes::circles_and_ground(),
            FigureKind::Normal => scenes::unit_circle(),
            FigureKind::FixedVsSphere => scenes::thin_wall(),
            FigureKind::Overshoot => scenes::squashed_ellipse(),
        }
    }

    /// Whether the figure has two panels stacked.
    fn panels(self) -> usize {
        match self {
            FigureKind::FixedVsSphere | FigureKind::Overshoot => 2,
            _ => 1,
        }
    }
}

/// A figure's options. `None` everywhere means the article's figure.
#[derive(Clone, Debug, Default)]
pub struct FigureOptions {
    /// The 2D scene (default: the figure's built-in scene).
    pub scene: Option<Sdf>,
    /// The part of the plane shown (default: the figure's, or fitted to a custom scene).
    pub view: Option<Rect>,
    /// The part shown as its centre and the height it spans (a scene file's
    /// `figure(..).view(c, h)`), the width following the plot's aspect;
    /// [`view`](Self::view) wins when both are set.
    pub centred_view: Option<(Vec2, f32)>,
    /// Image size in pixels.
    pub size: Option<(u32, u32)>,
    /// The rays' origin. The default is the article figure's (for `stepping`,
    /// (−1.4, −0.47)), not fitted to a custom scene: a ray that starts inside a
    /// surface is a hit at its start, with no rings to draw.
    pub origin: Option<Vec2>,
    /// The ray direction (the centre of a fan).
    pub dir: Option<Vec2>,
    /// Rays in the fan (`scene`).
    pub rays: Option<u32>,
    /// The fan's spread in degrees (`scene`).
    pub spread: Option<f32>,
    /// Hit threshold ε of the march.
    pub hit_epsilon: Option<f32>,
    /// Maximum steps of the march.
    pub max_steps: Option<u32>,
    /// Maximum distance of the march.
    pub max_distance: Option<f32>,
    /// The fixed step (`fixed-vs-sphere`).
    pub fixed_step: Option<f32>,
    /// The probe offset ε (`normal`).
    pub probe_eps: Option<f32>,
    /// The probed point (`normal`; moved onto the surface).
    pub point: Option<Vec2>,
}

impl FigureOptions {
    /// The options set here that figure `kind` does not read, by field name
    /// (`"rays"`, `"fixed_step"`, …): the scene, view and size apply to every
    /// figure; a ray and its march to those that trace one; the fan to `scene`;
    /// the fixed step to `fixed-vs-sphere`; the probe to `normal`.
    pub fn unread(&self, kind: FigureKind) -> Vec<&'static str> {
        use FigureKind as K;
        let traces = matches!(kind, K::Stepping | K::Scene | K::FixedVsSphere | K::Overshoot);
        let set = [
            ("origin", self.origin.is_some(), traces),
            ("dir", self.dir.is_some(), traces),
            ("rays", self.rays.is_some(), kind == K::Scene),
            ("spread", self.spread.is_some(), kind == K::Scene),
            ("hit_epsilon", self.hit_epsilon.is_some(), traces),
            ("max_steps", self.max_steps.is_some(), traces),
            ("max_distance", self.max_distance.is_some(), traces),
            ("fixed_step", self.fixed_step.is_some(), kind == K::FixedVsSphere),
            ("probe_eps", self.probe_eps.is_some(), kind == K::Normal),
            ("point", self.point.is_some(), kind == K::Normal),
        ];
        set.iter().filter(|(_, given, read)| *given && !read).map(|(name, _, _)| *name).collect()
    }
}

/// Largest image side.
pub const MAX_SIZE: u32 = 4096;
/// The smallest figure, width by height: the footer's legend and notes need
/// the width, the headings and two panels the height.
pub const MIN_SIZE: (u32, u32) = (640, 400);
/// Most rays in a fan.
pub const MAX_RAYS: u32 = 256;
/// Most steps of a figure's march: a figure draws every sample (a ring, a
/// point and a label each).
pub const MAX_STEPS: u32 = 10_000;
/// Most samples a figure draws in all (its rays times their steps): bounds the
/// work, the memory and the size of the SVG.
pub const MAX_SAMPLES: u64 = 65_536;
/// The farthest a ray's origin or the probed point may lie from 0 on an axis:
/// past it an `f32` has too few steps across a view to draw in.
pub const MAX_COORD: f32 = 1e6;

/// The largest offset of the normal figure's probes (as the explorer's probe).
pub const MAX_PROBE_EPS: f32 = 10.0;
/// The narrowest a view may be, on either axis (world units).
pub const MIN_VIEW: f32 = 1e-4;
/// The narrowest a view may be against its farthest coordinate from 0: about
/// 3400 steps of an `f32` there, four or more per pixel of a figure's plot (a
/// circle of radius 0.05 about (999990, 999990), fitted, was drawn as a
/// diamond, its normal the wrong way round).
pub const MIN_VIEW_SHARE: f32 = 4e-4;

/// The narrowest a view may be whose farthest coordinate from 0 is `reach`.
pub fn narrowest_view(reach: f32) -> f32 {
    MIN_VIEW.max(MIN_VIEW_SHARE * reach)
}

/// A view's rule, as its errors state it.
pub fn view_rule() -> String {
    format!(
        "lie within {MAX_COORD:e} of 0 on both axes and be at least {MIN_VIEW} wide and high, and {MIN_VIEW_SHARE:e} of its farthest coordinate (an f32 has too few steps across a narrower one)"
    )
}

/// A view's corners as messages show them: `(x0, y0)..(x1, y1)`.
pub(crate) fn corners(lo: Vec2, hi: Vec2) -> String {
    format!("({}, {})..({}, {})", readable(lo.x), readable(lo.y), readable(hi.x), readable(hi.y))
}

/// A point as `x,y` as the command line takes it, large values in exponent form.
fn show(p: Vec2) -> String {
    format!("{},{}", readable(p.x), readable(p.y))
}

/// The article's defaults for one figure.
struct Defaults {
    view: Rect,
    size: (u32, u32),
    origin: Vec2,
    dir: Vec2,
    rays: u32,
    spread: f32,
    max_distance: f32,
    max_steps: u32,
    fixed_step: f32,
    probe_eps: f32,
    point: Vec2,
}

fn defaults(kind: FigureKind) -> Defaults {
    let rect = |x0: f32, y0: f32, x1: f32, y1: f32| Rect::new(Vec2::new(x0, y0), Vec2::new(x1, y1));
    let base = Defaults {
        view: rect(-2.6, -1.3, 2.6, 1.8),
        size: (720, 520),
        origin: Vec2::new(-2.4, 0.2),
        dir: Vec2::from_angle((-5f32).to_radians()),
        rays: 9,
        spread: 60.0,
        max_distance: 6.5,
        max_steps: 64,
        fixed_step: 0.4,
        probe_eps: 0.12,
        point: Vec2::from_angle(50f32.to_radians()),
    };
    match kind {
        FigureKind::Stepping => Defaults {
            view: rect(-2.2, -1.3, 2.2, 1.3),
            origin: Vec2::new(-1.4, -0.47),
            dir: Vec2::from_angle(34f32.to_radians()),
            max_distance: 6.0,
            ..base
        },
        FigureKind::Scene | FigureKind::Field => base,
        FigureKind::Normal => {
            Defaults { view: Rect::new(base.point - Vec2::new(0.75, 0.45), base.point + Vec2::new(0.75, 0.45)), ..base }
        }
        FigureKind::FixedVsSphere => Defaults {
            view: rect(-2.5, -0.9, 2.6, 1.4),
            size: (720, 760),
            origin: Vec2::new(-2.3, 0.1),
            dir: Vec2::new(1.0, 0.03),
            max_distance: 4.6,
            ..base
        },
        FigureKind::Overshoot => Defaults {
            view: rect(-2.6, -1.2, 2.6, 1.8),
            size: (720, 760),
            origin: Vec2::new(-2.0, 1.0),
            dir: Vec2::new(1.0, -0.6),
            max_distance: 4.5,
            ..base
        },
    }
}

/// Options with every default filled in and checked, and the caller's
/// question whether to go on (asked before each trace and between blocks of
/// field samples).
struct Resolved<'a> {
    go_on: &'a dyn Fn() -> bool,
    kind: FigureKind,
    field: Field2,
    view: Rect,
    size: (u32, u32),
    ray: Ray2,
    rays: u32,
    spread: f32,
    settings: MarchSettings,
    fixed_step: f32,
    probe_eps: f32,
    point: Vec2,
}

fn resolve<'a>(kind: FigureKind, o: &FigureOptions, go_on: &'a dyn Fn() -> bool) -> Result<Resolved<'a>, FigureError> {
    let d = defaults(kind);
    let custom = o.scene.is_some();
    let scene = o.scene.clone().unwrap_or_else(|| kind.default_scene());
    let field = Field2::new(&scene)?;
    let size = o.size.unwrap_or(d.size);
    if !(MIN_SIZE.0..=MAX_SIZE).contains(&size.0) || !(MIN_SIZE.1..=MAX_SIZE).contains(&size.1) {
        return Err(bad(format!(
            "figure size must be {}x{} to {MAX_SIZE}x{MAX_SIZE} pixels (smaller, the labels overlap), got {}x{}",
            MIN_SIZE.0, MIN_SIZE.1, size.0, size.1
        )));
    }
    let origin = o.origin.unwrap_or(d.origin);
    let dir = o.dir.unwrap_or(d.dir);
    if !origin.is_finite() {
        return Err(bad(format!("the ray's origin must be finite, got {}", show(origin))));
    }
    if !dir.is_finite() || dir.length_squared() < 1e-12 {
        return Err(bad(format!(
            "the ray's direction must be finite and non-zero (a length of at least 1e-6), got {}",
            show(dir)
        )));
    }
    if origin.abs().max_element() > MAX_COORD {
        return Err(bad(format!(
            "the ray's origin must be within {MAX_COORD:e} of 0 on both axes, got {}",
            show(origin)
        )));
    }
    let rays = o.rays.unwrap_or(d.rays);
    if !(1..=MAX_RAYS).contains(&rays) {
        return Err(bad(format!("rays must be 1 to {MAX_RAYS}, got {rays}")));
    }
    let spread = o.spread.unwrap_or(d.spread);
    if !(spread.is_finite() && (0.0..=360.0).contains(&spread)) {
        return Err(bad(format!("spread must be 0 to 360 degrees, got {}", readable(spread))));
    }
    let fixed_step = o.fixed_step.unwrap_or(d.fixed_step);
    let probe_eps = o.probe_eps.unwrap_or(d.probe_eps);
    if !(probe_eps.is_finite() && probe_eps > 0.0 && probe_eps <= MAX_PROBE_EPS) {
        return Err(bad(format!(
            "the probe offset must be positive and at most {MAX_PROBE_EPS}, got {}",
            readable(probe_eps)
        )));
    }
    // (what a ray may travel and step is drawn: bounded as coordinates are, so
    // that every drawn point is finite)
    let max_distance = o.max_distance.unwrap_or(d.max_distance);
    if max_distance.is_finite() && max_distance > MAX_COORD {
        return Err(bad(format!(
            "max distance must be positive and at most {MAX_COORD:e}, got {}",
            readable(max_distance)
        )));
    }
    if fixed_step.is_finite() && fixed_step > MAX_COORD {
        return Err(bad(format!(
            "fixed step must be positive and at most {MAX_COORD:e}, got {}",
            readable(fixed_step)
        )));
    }
    let max_steps = o.max_steps.unwrap_or(d.max_steps);
    if !(1..=MAX_STEPS).contains(&max_steps) {
        return Err(bad(format!("figures draw every sample: max steps must be 1 to {MAX_STEPS}, got {max_steps}")));
    }
    // (only the fan draws more than one ray)
    let traced = if kind == FigureKind::Scene { u64::from(rays) } else { 1 };
    if traced * u64::from(max_steps) > MAX_SAMPLES {
        return Err(bad(format!(
            "figures draw every sample: rays × max steps must be at most {MAX_SAMPLES}, got {rays} × {max_steps}"
        )));
    }
    let settings = MarchSettings {
        hit_epsilon: o.hit_epsilon.unwrap_or(1e-3),
        max_distance,
        max_steps,
        method: Method::Sphere,
        step_scale: 1.0,
    };
    settings.validate()?;
    MarchSettings { method: Method::Fixed { step: fixed_step }, ..settings }.validate()?;
    // the probed point lies on the surface
    let point = if kind == FigureKind::Normal {
        let asked = o.point.unwrap_or(d.point);
        if !(asked.is_finite() && asked.abs().max_element() <= MAX_COORD) {
            return Err(bad(format!(
                "the probe point must be within {MAX_COORD:e} of 0 on both axes, got {}",
                show(asked)
            )));
        }
        let p = project_to_surface(&field, asked, 1e-3);
        if !p.is_finite() {
            return Err(bad("the probe point must be finite"));
        }
        p
    } else {
        o.point.unwrap_or(d.point)
    };
    let view = match (o.view, o.centred_view) {
        (Some(v), _) => v,
        (None, Some((c, h))) => {
            if !(h.is_finite() && h > 0.0) {
                return Err(bad(format!("the view's height must be positive, got {}", readable(h))));
            }
            // (the plot's own aspect: `View` widens a rectangle to it, and would
            // heighten one narrower than the plot is tall)
            let plot = layout(size, kind.panels()).panels[0].1.size();
            let half = Vec2::new(h * plot.x / plot.y, h) * 0.5;
            Rect::new(c - half, c + half)
        }
        (None, None) if custom => widened(fit_view(kind, &scene, origin, point, probe_eps, d.view)),
        (None, None) if kind == FigureKind::Normal => {
            widened(Rect::new(point - Vec2::new(0.75, 0.45), point + Vec2::new(0.75, 0.45)))
        }
        (None, None) => d.view,
    };
    let fits_view = |view: &Rect| {
        let reach = reach(view);
        reach <= MAX_COORD && view.size().min_element() >= narrowest_view(reach)
    };
    let fits = fits_view(&view);
    // (a view made for the figure is named as such: no view was given)
    let given = o.view.is_some() || o.centred_view.is_some();
    if !fits && !given && kind == FigureKind::Normal {
        return Err(bad(format!(
            "the view around the probe point, {}, must {}: give a point nearer 0, or a view with it",
            corners(view.min, view.max),
            view_rule()
        )));
    }
    // (a ray's origin far from the shapes stretches the view fitted to both)
    if !fits && !given && custom && fits_view(&fit_view(FigureKind::Field, &scene, origin, point, probe_eps, d.view)) {
        return Err(bad(format!(
            "the view fitted to the shapes and the ray's origin, {}, must {}: give an origin nearer the shapes, or a view with --view",
            corners(view.min, view.max),
            view_rule()
        )));
    }
    if !fits && !given && custom {
        return Err(FigureError::FittedView(view.min, view.max));
    }
    if !fits {
        return Err(bad(format!("the view must {}, got {}", view_rule(), corners(view.min, view.max))));
    }
    // (a view given, by a flag or the scene file, can leave out the point the
    // normal figure is about: it was drawn off the canvas)
    let plot = layout(size, kind.panels()).panels[0].1.size();
    let shown = view.fit_aspect(plot.x / plot.y);
    if kind == FigureKind::Normal && !shown.contains(point) {
        return Err(bad(format!(
            "the probe point, on the surface at ({}, {}), lies outside the view {}: give a view that holds it, or a point inside this one",
            readable(point.x),
            readable(point.y),
            corners(shown.min, shown.max)
        )));
    }
    Ok(Resolved {
        kind,
        field,
        view,
        size,
        go_on,
        ray: Ray2::new(origin, dir),
        rays,
        spread,
        settings,
        fixed_step,
        probe_eps,
        point,
    })
}

/// An automatic view grown about its centre to the narrowest a view may be
/// there ([`narrowest_view`]; its reach grows with it, by half the size): a
/// small shape far out is drawn small, not refused for a view nobody gave;
/// one past [`MAX_COORD`] already is returned as it is.
pub fn widened(view: Rect) -> Rect {
    // (a view out of reach already is told as it is)
    if reach(&view) > MAX_COORD {
        return view;
    }
    let (c, half) = (view.center(), view.size() * 0.5);
    // the reach is the centre's farthest coordinate and the larger half: the
    // one that stays, or half of what the view grows to; a thousandth over, and
    // a few f32 steps at the reach (the corners round)
    let at = c.abs().max_element();
    let reach = at + half.max_element();
    let least = MIN_VIEW.max(MIN_VIEW_SHARE * reach).max(MIN_VIEW_SHARE * at / (1.0 - 0.5 * MIN_VIEW_SHARE)) * 1.001
        + 8.0 * f32::EPSILON * reach;
    let half = half.max(Vec2::splat(0.5 * least));
    Rect::new(c - half, c + half)
}

/// Where a 2D scene's shapes lie, per axis as far as that is finite
/// ([`Sdf::finite_span`]: a ground line beside circles holds both); on an axis
/// where nothing is finite, `fallback`'s extent (all of `fallback` where
/// nothing is on either).
pub fn shapes_extent(scene: &Sdf, fallback: Rect) -> Rect {
    let on = |k: usize, lo: f32, hi: f32| scene.finite_span(k).unwrap_or((lo, hi));
    let ((x0, x1), (y0, y1)) = (on(0, fallback.min.x, fallback.max.x), on(1, fallback.min.y, fallback.max.y));
    Rect::new(Vec2::new(x0, y0), Vec2::new(x1, y1))
}

/// How far a view reaches from 0: its farthest coordinate.
fn reach(view: &Rect) -> f32 {
    view.min.abs().max_element().max(view.max.abs().max_element())
}

/// A view for a custom scene: its bounds (where finite) and the ray origin, or
/// the probe's neighbourhood for the normal figure, with a margin.
fn fit_view(kind: FigureKind, scene: &Sdf, origin: Vec2, point: Vec2, eps: f32, fallback: Rect) -> Rect {
    if kind == FigureKind::Normal {
        let h = (4.0 * eps).max(0.3);
        return Rect::new(point - Vec2::new(h * 1.6, h), point + Vec2::new(h * 1.6, h));
    }
    let mut r = shapes_extent(scene, fallback);
    if kind != FigureKind::Field {
        r = r.include(origin);
    }
    r.expand(0.15 * r.size().max_element().max(0.1))
}

/// Whether figure `kind` can be drawn with `options`: [`render`]'s errors
/// before any drawing (a caller can find which option is at fault by adding
/// them one at a time).
pub fn check(kind: FigureKind, options: &FigureOptions) -> Result<(), FigureError> {
    resolve(kind, options, &|| true).map(|_| ())
}

/// Draw figure `kind` with `options`, as an SVG document.
pub fn render(kind: FigureKind, options: &FigureOptions) -> Result<String, FigureError> {
    render_while(kind, options, &|| true)
}

/// As [`render`], asking `go_on` before each trace and between blocks of field
/// samples whether to continue ([`FigureError::Stopped`] once it says no), for
/// a caller that may give up on a slow scene (a server whose client left).
pub fn render_while(
    kind: FigureKind,
    options: &FigureOptions,
    go_on: &dyn Fn() -> bool,
) -> Result<String, FigureError> {
    let r = resolve(kind, options, go_on)?;
    match kind {
        FigureKind::Stepping => stepping(&r),
        FigureKind::Scene => scene(&r),
        FigureKind::Normal => normal(&r),
        FigureKind::Field => field(&r),
        FigureKind::FixedVsSphere => fixed_vs_sphere(&r),
        FigureKind::Overshoot => overshoot(&r),
    }
}

impl Resolved<'_> {
    /// A trace of `ray` with `settings`, unless the caller said stop.
    fn trace(&self, ray: &Ray2, settings: &MarchSettings) -> Result<Trace2, FigureError> {
        if !(self.go_on)() {
            return Err(FigureError::Stopped);
        }
        trace(&self.field, ray, settings)
    }

    /// The field's background in `view` (see [`draw::field_background`]).
    fn background(&self, svg: &mut Svg, view: &View, id: &str) -> Result<FieldInfo, FigureError> {
        draw::field_background(svg, view, &self.field, id, self.go_on).ok_or(FigureError::Stopped)
    }
}

// ---- layout ---------------------------------------------------------------------------

const MARGIN: f32 = 14.0;
const HEADING: f32 = 26.0;
const FOOTER: f32 = 60.0;

/// Where each panel's heading and plot go, and the footer.
struct Layout {
    panels: Vec<(Vec2, Rect)>,
    footer: Rect,
}

fn layout(size: (u32, u32), n: usize) -> Layout {
    let (w, h) = (size.0 as f32, size.1 as f32);
    let plot_h = ((h - 2.0 * MARGIN - FOOTER) / n as f32 - HEADING).max(8.0);
    let panels = (0..n)
        .map(|i| {
            let top = MARGIN + i as f32 * (HEADING + plot_h);
            (Vec2::new(MARGIN, top + 17.0), draw::px_rect(MARGIN, top + HEADING, w - 2.0 * MARGIN, plot_h))
        })
        .collect();
    Layout { panels, footer: draw::px_rect(MARGIN, h - MARGIN - FOOTER, w - 2.0 * MARGIN, FOOTER) }
}

/// The legend at the footer's left and notes at its right.
fn footer(svg: &mut Svg, l: &Layout, info: &FieldInfo, notes: &[String]) {
    let f = l.footer;
    let width = (f.size().x * 0.4).clamp(120.0, 290.0);
    draw::legend(svg, Vec2::new(f.min.x, f.min.y + 8.0), width, info);
    // one note per line; an empty note leaves its line free (for a key)
    for (i, n) in notes.iter().enumerate().filter(|(_, n)| !n.is_empty()) {
        draw::note(svg, Vec2::new(f.max.x, f.min.y + 20.0 + 15.0 * i as f32), n, "end");
    }
}

fn new_svg(r: &Resolved, title: &str) -> (Svg, Layout) {
    let svg = Svg::new(r.size.0, r.size.1, title, r.kind.about());
    (svg, layout(r.size, r.kind.panels()))
}

/// The three stop conditions, as the marcher tests them: the safe distance d/L
/// below ε (d itself where the field's bound L is 1, as in the article's scenes).
fn stop_note(s: &MarchSettings, field: &Field2) -> String {
    let d = if field.lipschitz() > 1.0 { "d/L" } else { "d" };
    format!(
        "stops: {d} < ε = {} · t > {} · {} step{}",
        pretty(s.hit_epsilon),
        pretty(s.max_distance),
        s.max_steps,
        plural(s.max_steps as usize)
    )
}

fn lipschitz_note(field: &Field2) -> Option<String> {
    let l = field.lipschitz();
    (l != 1.0).then(|| format!("Lipschitz bound L = {}: each step is d(p)/L", pretty(l)))
}

/// What the orange rings are: the distance, or its bound over L.
fn ring_note(field: &Field2) -> String {
    match (field.lipschitz(), draw::rings_touch(field, field.lipschitz())) {
        (l, _) if l != 1.0 => "orange ring: d(p)/L, a radius no surface comes within".to_string(),
        (_, true) => "orange ring: d(p), the distance to the nearest surface".to_string(),
        _ => "orange ring: d(p), at most the distance to the nearest surface (this field is a bound)".to_string(),
    }
}

/// A clipped group for drawings over the field.
fn overlay(svg: &mut Svg, id: &str) {
    svg.open("g", &[("class", "overlay".into()), ("clip-path", format!("url(#{id}-clip)"))]);
}

fn steps(n: usize) -> String {
    if n == 1 { "1 step".into() } else { format!("{n} steps") }
}

fn trace_summary(t: &Trace2) -> String {
    let n = steps(t.steps());
    match t.outcome {
        // (a ray that starts inside stops at its first sample: not a surface found)
        Outcome::Hit if starts_inside(t) => "it starts inside the shape (d < 0 at its first sample)".into(),
        Outcome::Hit => format!("hit in {n}"),
        Outcome::MissMaxDistance => format!("missed (max distance) after {n}"),
        Outcome::MissMaxSteps => format!("missed (out of steps) after {n}"),
    }
}

/// Whether a trace's first sample is inside a shape.
fn starts_inside(t: &Trace2) -> bool {
    t.samples.first().is_some_and(|s| s.distance < 0.0)
}

/// Label the last sample of a trace that ended inside a shape, and mark where
/// the ray really entered it.
fn landed_inside(svg: &mut Svg, view: &View, field: &Field2, t: &Trace2) {
    if let (true, Some(s)) = (t.ended_inside() && !starts_inside(t), t.samples.last()) {
        let at = view.p(s.point) + Vec2::new(0.0, 20.0);
        draw::label(svg, at, &format!("landed inside: d = {}", signed(s.distance, 2)), 11.0, palette::WARN, "middle");
        if let Some(p) = surface_entry(field, t) {
            draw::entry_mark(svg, view, p);
        }
    }
}

// ---- the figures ----------------------------------------------------------------------

fn stepping(r: &Resolved) -> Result<String, FigureError> {
    let t = r.trace(&r.ray, &r.settings)?;
    let (mut svg, l) = new_svg(r, "Distance-guided stepping");
    let (head, plot) = l.panels[0];
    let view = View::new(r.view, plot);
    let info = r.background(&mut svg, &view, "p0")?;
    overlay(&mut svg, "p0");
    let style = TraceStyle {
        color: palette::INK,
        ring_opacity: 1.0,
        ring_fill: true,
        labels: true,
        radii: true,
        touch: true,
        squares: false,
    };
    draw::rings(&mut svg, &view, &r.field, &t, &style, &mut Vec::new());
    draw::ray(&mut svg, &view, &t, &style);
    draw::origin(&mut svg, &view, r.ray.origin, &[r.ray.dir]);
    svg.close("g");
    draw::frame(&mut svg, &view);
    draw::heading(&mut svg, head, plot.size().x, &format!("Sphere tracing one ray: {}", trace_summary(&t)));
    let notes = vec![
        ring_note(&r.field),
        lipschitz_note(&r.field).unwrap_or_else(|| "each step: pₙ₊₁ = pₙ + d(pₙ)·r̂".to_string()),
        stop_note(&r.settings, &r.field),
    ];
    footer(&mut svg, &l, &info, &notes);
    Ok(svg.finish())
}

fn scene(r: &Resolved) -> Result<String, FigureError> {
    let rays = fan(r.ray.origin, r.ray.dir, r.rays, r.spread);
    let traces = rays.iter().map(|ray| r.trace(ray, &r.settings)).collect::<Result<Vec<_>, _>>()?;
    let (mut svg, l) = new_svg(r, "A 2D ray-marching scene");
    let (head, plot) = l.panels[0];
    let view = View::new(r.view, plot);
    let info = r.background(&mut svg, &view, "p0")?;
    overlay(&mut svg, "p0");
    // every ring under every ray (the shared first ring once)
    let mut seen = Vec::new();
    for t in &traces {
        draw::rings(&mut svg, &view, &r.field, t, &scene_style(t.outcome), &mut seen);
    }
    for t in &traces {
        draw::ray(&mut svg, &view, t, &scene_style(t.outcome));
    }
    draw::origin(&mut svg, &view, r.ray.origin, &[]);
    svg.close("g");
    draw::frame(&mut svg, &view);
    let n = traces.len();
    draw::heading(
        &mut svg,
        head,
        plot.size().x,
        &format!("A fan of {n} ray{}: each step is the distance to the nearest shape", if n == 1 { "" } else { "s" }),
    );
    // the key: one swatch per stop reason, with counts
    let f = l.footer;
    let mut x = f.max.x;
    let y = f.min.y + 20.0;
    svg.open("g", &[("class", "key".into())]);
    for o in [Outcome::MissMaxSteps, Outcome::MissMaxDistance, Outcome::Hit] {
        let count = traces.iter().filter(|t| t.outcome == o).count();
        let label = match o {
            Outcome::Hit => format!("hit ({count})"),
            Outcome::MissMaxDistance => format!("max distance ({count})"),
            Outcome::MissMaxSteps => format!("max steps ({count})"),
        };
        draw::note(&mut svg, Vec2::new(x, y), &label, "end");
        x -= 6.0 * label.chars().count() as f32 + 26.0;
        svg.leaf(
            "line",
            &[
                ("class", o.name().into()),
                ("x1", num(x)),
                ("y1", num(y - 4.0)),
                ("x2", num(x + 18.0)),
                ("y2", num(y - 4.0)),
                ("stroke", draw::outcome_color(o).into()),
                ("stroke-width", "3".into()),
            ],
        );
        x -= 16.0;
    }
    svg.close("g");
    let notes = vec![
        String::new(),
        lipschitz_note(&r.field).unwrap_or_else(|| {
            if draw::rings_touch(&r.field, r.field.lipschitz()) {
                "each ring touches the nearest shape (white dot)".to_string()
            } else {
                "each ring stays clear of the shapes (the field is a bound here, so a ring can stop short)".to_string()
            }
        }),
        stop_note(&r.settings, &r.field),
    ];
    footer(&mut svg, &l, &info, &notes);
    Ok(svg.finish())
}

fn scene_style(o: Outcome) -> TraceStyle {
    TraceStyle {
        color: draw::outcome_color(o),
        ring_opacity: 0.6,
        ring_fill: false,
        labels: false,
        radii: false,
        touch: true,
        squares: false,
    }
}

fn normal(r: &Resolved) -> Result<String, FigureError> {
    let pr = probe(&r.field, r.point, r.probe_eps)?;
    let (mut svg, l) = new_svg(r, "Gradient samples and surface normal");
    let (head, plot) = l.panels[0];
    let view = View::new(r.view, plot);
    let info = r.background(&mut svg, &view, "p0")?;
    overlay(&mut svg, "p0");
    let p = view.p(pr.point);
    let line = |svg: &mut Svg, class: &str, a: Vec2, b: Vec2, color: &str, width: &str, dash: &str| {
        svg.leaf(
            "line",
            &[
                ("class", class.into()),
                ("x1", num(a.x)),
                ("y1", num(a.y)),
                ("x2", num(b.x)),
                ("y2", num(b.y)),
                ("stroke", color.into()),
                ("stroke-width", width.into()),
                ("stroke-dasharray", dash.into()),
            ],
        );
    };
    // where the gradient vanishes (a circle's centre) no direction is nearer the
    // surface than another: no normal is drawn, and the heading says so
    let defined = pr.defined_normal().is_some();
    // the tangent, dashed
    let tan = Vec2::new(pr.normal.y, -pr.normal.x);
    if defined {
        line(
            &mut svg,
            "tangent",
            view.p(pr.point - tan * 10.0),
            view.p(pr.point + tan * 10.0),
            palette::MUTED,
            "1",
            "5 4",
        );
    }
    // the stencil: red left–right, purple below–above, through p
    line(&mut svg, "stencil", view.p(pr.left.point), view.p(pr.right.point), palette::PROBE_X, "1.4", "3 2");
    line(&mut svg, "stencil", view.p(pr.below.point), view.p(pr.above.point), palette::PROBE_Y, "1.4", "3 2");
    // the normal: the two differences as components, and their sum normalized
    let len = 0.28 * plot.size().y;
    let n_px = if defined { Vec2::new(pr.normal.x, -pr.normal.y) } else { Vec2::new(0.0, -1.0) };
    if defined {
        let (gx, gy) = (p + Vec2::new(n_px.x * len, 0.0), p + Vec2::new(0.0, n_px.y * len));
        if (gx - p).length() > 8.0 {
            draw::arrow(&mut svg, p, gx, palette::PROBE_X, 1.4, "component component-x");
        }
        if (gy - p).length() > 8.0 {
            draw::arrow(&mut svg, p, gy, palette::PROBE_Y, 1.4, "component component-y");
        }
        let tip = p + n_px * len;
        line(&mut svg, "guide", gx, tip, palette::MUTED, "0.8", "2 3");
        line(&mut svg, "guide", gy, tip, palette::MUTED, "0.8", "2 3");
        draw::arrow(&mut svg, p, tip, palette::HIT, 3.0, "normal");
        draw::label(&mut svg, tip + n_px * 14.0 + Vec2::new(0.0, 4.0), "n", 14.0, palette::HIT, "middle");
    }
    // the probes and their values; labels sit off the axes, on the side away
    // from the normal, so neither the arrows nor each other cover them
    let off = view.len(pr.eps).max(40.0);
    let side_x = if n_px.x >= 0.0 { -1.0 } else { 1.0 };
    let side_y = if n_px.y >= 0.0 { -1.0 } else { 1.0 };
    let ax = if side_x > 0.0 { "start" } else { "end" };
    let probes = [
        (pr.left, palette::PROBE_X, "left", "d(p−εx)", Vec2::new(-off + 4.0, side_y * 16.0 + 4.0), "end"),
        (pr.right, palette::PROBE_X, "right", "d(p+εx)", Vec2::new(off - 4.0, side_y * 16.0 + 4.0), "start"),
        (pr.below, palette::PROBE_Y, "below", "d(p−εy)", Vec2::new(side_x * 10.0, off + 4.0), ax),
        (pr.above, palette::PROBE_Y, "above", "d(p+εy)", Vec2::new(side_x * 10.0, -off + 4.0), ax),
    ];
    for (s, color, which, name, at, anchor) in probes {
        let c = view.p(s.point);
        let axis = if which == "left" || which == "right" { "probe-x" } else { "probe-y" };
        svg.leaf(
            "circle",
            &[
                ("class", format!("probe {axis} {which}")),
                ("data-value", fixed(s.value, 5)),
                ("cx", num(c.x)),
                ("cy", num(c.y)),
                ("r", "5".into()),
                ("fill", color.into()),
                ("stroke", "#ffffff".into()),
                ("stroke-width", "1.5".into()),
            ],
        );
        draw::label(&mut svg, p + at, &format!("{name} = {}", signed(s.value, 3)), 11.5, color, anchor);
    }
    svg.leaf(
        "circle",
        &[
            ("class", "point".into()),
            ("cx", num(p.x)),
            ("cy", num(p.y)),
            ("r", "4.5".into()),
            ("fill", "#000000".into()),
            ("stroke", "#ffffff".into()),
            ("stroke-width", "1.5".into()),
        ],
    );
    svg.close("g");
    draw::frame(&mut svg, &view);
    let title = if defined {
        format!("Normal from four probes (ε = {}): n = ({}, {})", pretty(pr.eps), num(pr.normal.x), num(pr.normal.y))
    } else {
        format!("Four probes (ε = {}): ∇d = 0, so there is no normal here", pretty(pr.eps))
    };
    draw::heading(&mut svg, head, plot.size().x, &title);
    let (p_x, p_y) = (num(pr.point.x), num(pr.point.y));
    let notes = vec![
        "∇d ≈ (d(p+εx) − d(p−εx), d(p+εy) − d(p−εy)) / 2ε".to_string(),
        if defined {
            format!("= ({}, {}),  n = ∇d / |∇d|", signed(pr.gradient.x, 3), signed(pr.gradient.y, 3))
        } else {
            "= (0, 0): n = ∇d / |∇d| is undefined".to_string()
        },
        if pr.value.abs() < 1e-3 && !defined {
            format!(
                "p = ({p_x}, {p_y}): d(p) = {} but ∇d = 0, a seam where shapes meet, not a boundary",
                signed(pr.value, 3)
            )
        } else if pr.value.abs() < 1e-3 {
            format!("p = ({p_x}, {p_y}) on the surface: d(p) = {}", signed(pr.value, 3))
        } else {
            format!("p = ({p_x}, {p_y}), off the surface: d(p) = {}", signed(pr.value, 3))
        },
    ];
    footer(&mut svg, &l, &info, &notes);
    Ok(svg.finish())
}

fn field(r: &Resolved) -> Result<String, FigureError> {
    let (mut svg, l) = new_svg(r, "A signed distance field");
    let (head, plot) = l.panels[0];
    let view = View::new(r.view, plot);
    let info = r.background(&mut svg, &view, "p0")?;
    draw::frame(&mut svg, &view);
    draw::heading(
        &mut svg,
        head,
        plot.size().x,
        "The signed distance field: negative inside, zero on the surface, positive outside",
    );
    let mut notes = vec![
        format!("thin lines: iso-distance every {}", pretty(info.step)),
        "bold line: the surface, d = 0".to_string(),
    ];
    if r.field.lipschitz() != 1.0 {
        notes.push(format!("Lipschitz bound L = {}", pretty(r.field.lipschitz())));
    }
    footer(&mut svg, &l, &info, &notes);
    Ok(svg.finish())
}

fn fixed_vs_sphere(r: &Resolved) -> Result<String, FigureError> {
    let fixed = MarchSettings { method: Method::Fixed { step: r.fixed_step }, ..r.settings };
    let tf = r.trace(&r.ray, &fixed)?;
    let ts = r.trace(&r.ray, &r.settings)?;
    let (mut svg, l) = new_svg(r, "Fixed steps against sphere tracing");
    let mut info = None;
    for (i, t) in [&tf, &ts].into_iter().enumerate() {
        let id = format!("p{i}");
        let (head, plot) = l.panels[i];
        let view = View::new(r.view, plot);
        info = Some(r.background(&mut svg, &view, &id)?);
        overlay(&mut svg, &id);
        let style = if i == 0 {
            TraceStyle {
                color: palette::FIXED,
                ring_opacity: 0.4,
                ring_fill: false,
                labels: false,
                radii: false,
                touch: false,
                squares: true,
            }
        } else {
            TraceStyle {
                color: palette::INK,
                ring_opacity: 1.0,
                ring_fill: true,
                labels: false,
                radii: false,
                touch: true,
                squares: false,
            }
        };
        let skipped = trace_panel(&mut svg, &view, r, t, &style);
        let mut text = format!("{}: {}", capitalize(&method_name(t.settings.method)), trace_summary(t));
        if !skipped.is_empty() {
            text.push_str(&format!(", stepping over {} surface{}", skipped.len(), plural(skipped.len())));
        }
        draw::heading(&mut svg, head, plot.size().x, &text);
    }
    let notes = vec![
        format!("fixed step {}: {} · sphere tracing: {}", pretty(r.fixed_step), steps(tf.steps()), steps(ts.steps())),
        "a fixed step can jump past a thin shape; d(p) cannot".to_string(),
        stop_note(&r.settings, &r.field),
    ];
    footer(&mut svg, &l, &info.expect("two panels"), &notes);
    Ok(svg.finish())
}

/// One traced ray in a comparison panel: its rings, the ray, its origin, marks where
/// it stepped over or landed inside a surface; closes the panel's group and frames
/// it. Returns the surfaces stepped over.
fn trace_panel(svg: &mut Svg, view: &View, r: &Resolved, t: &Trace2, style: &TraceStyle) -> Vec<Vec2> {
    draw::rings(svg, view, &r.field, t, style, &mut Vec::new());
    draw::ray(svg, view, t, style);
    draw::origin(svg, view, r.ray.origin, &[r.ray.dir]);
    let skipped = skipped_surfaces(&r.field, t);
    for p in &skipped {
        draw::skipped_mark(svg, view, *p, "stepped over");
    }
    landed_inside(svg, view, &r.field, t);
    svg.close("g");
    draw::frame(svg, view);
    skipped
}

fn overshoot(r: &Resolved) -> Result<String, FigureError> {
    let lip = r.field.lipschitz();
    let naive = trace_with_lipschitz(&r.field, &r.ray, &r.settings, 1.0)?;
    let safe = r.trace(&r.ray, &r.settings)?;
    let (mut svg, l) = new_svg(r, "Why the Lipschitz bound matters");
    let mut info = None;
    for (i, t) in [&naive, &safe].into_iter().enumerate() {
        let id = format!("p{i}");
        let (head, plot) = l.panels[i];
        let view = View::new(r.view, plot);
        info = Some(r.background(&mut svg, &view, &id)?);
        overlay(&mut svg, &id);
        let style = TraceStyle {
            color: if i == 0 { palette::WARN } else { palette::INK },
            ring_opacity: 1.0,
            ring_fill: true,
            labels: false,
            radii: false,
            touch: false,
            squares: false,
        };
        let skipped = trace_panel(&mut svg, &view, r, t, &style);
        let what = if i == 0 {
            format!("Ignoring L = {} (steps of d)", pretty(lip))
        } else {
            format!("With the 1/L correction (steps of d/{})", pretty(lip))
        };
        let mut text = format!("{what}: {}", trace_summary(t));
        if !skipped.is_empty() {
            text.push_str(&format!(", stepping over {} surface{}", skipped.len(), plural(skipped.len())));
        } else if t.outcome.is_hit() && t.ended_inside() && !starts_inside(t) {
            text.push_str(", but inside the shape");
        }
        draw::heading(&mut svg, head, plot.size().x, &text);
    }
    // (a field of L = 1 is a distance already: both panels step alike)
    let notes = if lip > 1.0 {
        vec![
            format!("here d(p) can be up to {}× the true distance", pretty(lip)),
            format!("d(p)/L is safe again: {} instead of {}", steps(safe.steps()), steps(naive.steps())),
            stop_note(&r.settings, &r.field),
        ]
    } else {
        vec![
            "L = 1 here: the field is a distance, so ignoring L changes nothing".to_string(),
            "a stretch (--stretch 3,1), a twist or a bend makes a field steeper".to_string(),
            stop_note(&r.settings, &r.field),
        ]
    };
    footer(&mut svg, &l, &info.expect("two panels"), &notes);
    Ok(svg.finish())
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

fn capitalize(s: &str) -> String {
    let mut c = s.chars();
    c.next().map(|f| f.to_uppercase().collect::<String>() + c.as_str()).unwrap_or_default()
}

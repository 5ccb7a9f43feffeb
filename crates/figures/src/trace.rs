//! The 2D march with a recorder: every sample, its distance, its safe ring and
//! the stop reason, for sphere tracing and for fixed steps.
//!
//! This is a thin layer over [`sdfray_march::march`], the very loop that the 3D
//! renderer runs (generic over `Vec2`), so a figure cannot disagree with the
//! renderer about a step, a stop condition or the Lipschitz division.
//! Rejected: a separate, simpler 2D loop for figures, which would teach one
//! algorithm and render with another.

use crate::error::{FigureError, bad};
use crate::field2::{Field2, pruned_near};
use glam::Vec2;
use sdfray_field::PointEval;
use sdfray_march::{MarchSettings, Method, Outcome, Ray, Sample, march};

/// A ray in the plane: an origin and a unit direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray2 {
    /// Where the ray starts.
    pub origin: Vec2,
    /// Unit direction (normalized by [`Ray2::new`]).
    pub dir: Vec2,
}

impl Ray2 {
    /// A ray from `origin` towards `dir` (normalized; zero stays zero and is
    /// refused by [`trace`]; a direction whose squared length overflows, such
    /// as (1e30, 1e30), is scaled down first, not lost).
    pub fn new(origin: Vec2, dir: Vec2) -> Ray2 {
        let m = dir.abs().max_element();
        let dir = if m.is_finite() && m > 1.0 { dir / m } else { dir };
        Ray2 { origin, dir: dir.normalize_or_zero() }
    }

    /// A ray from `origin` at `degrees` counter-clockwise from +x.
    pub fn from_angle(origin: Vec2, degrees: f32) -> Ray2 {
        Ray2 { origin, dir: Vec2::from_angle(degrees.to_radians()) }
    }

    /// The point at distance `t`.
    pub fn at(&self, t: f32) -> Vec2 {
        self.origin + self.dir * t
    }
}

/// A fan of `count` rays from `origin`, spread evenly over `spread_degrees`
/// and centred on `dir` (one ray: just `dir`). A full turn (360°) spaces them
/// evenly around the circle, without a ray at both ends. At most
/// [`MAX_RAYS`](crate::MAX_RAYS) rays: a larger `count` is taken as that.
pub fn fan(origin: Vec2, dir: Vec2, count: u32, spread_degrees: f32) -> Vec<Ray2> {
    let count = count.min(crate::MAX_RAYS);
    let centre = dir.normalize_or_zero();
    let full = spread_degrees >= 360.0;
    (0..count)
        .map(|i| {
            // evenly spaced angles from −spread/2 to +spread/2; a full turn has count
            // gaps, not count − 1 (−180° and +180° are one direction), with one ray
            // along `dir` whatever the count
            let f = if count <= 1 {
                0.0
            } else if full {
                (i as f32 - (count / 2) as f32) / count as f32
            } else {
                i as f32 / (count - 1) as f32 - 0.5
            };
            let rot = Vec2::from_angle((f * spread_degrees).to_radians());
            Ray2 { origin, dir: rot.rotate(centre) }
        })
        .collect()
}

/// One sample of a 2D march.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceSample {
    /// Distance along the ray.
    pub t: f32,
    /// The sample point.
    pub point: Vec2,
    /// The field value there, `d(p)`.
    pub distance: f32,
    /// The radius of the safe ring: `max(d(p), 0) / L`, the disc that holds no
    /// surface (equal to the field value for an exact field, L = 1).
    pub radius: f32,
    /// The step taken from here: `d(p) / L` for sphere tracing, the fixed step
    /// otherwise, 0 for the last sample of a hit, and negative where the
    /// over-relaxed march steps back (its fallback).
    pub step: f32,
}

/// A recorded 2D march: every sample and how it ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace2 {
    /// The ray.
    pub ray: Ray2,
    /// The settings it was marched with.
    pub settings: MarchSettings,
    /// The Lipschitz bound the steps were divided by.
    pub lipschitz: f32,
    /// Every sample, in order.
    pub samples: Vec<TraceSample>,
    /// Which of the three stop conditions ended it.
    pub outcome: Outcome,
    /// Where the march stopped along the ray (for a miss, past the last sample).
    pub t_end: f32,
}

impl Trace2 {
    /// Samples evaluated.
    pub fn steps(&self) -> usize {
        self.samples.len()
    }

    /// The hit point (the last sample), if the ray hit.
    pub fn hit(&self) -> Option<Vec2> {
        if self.outcome.is_hit() { self.samples.last().map(|s| s.point) } else { None }
    }

    /// Where the drawn ray ends: the hit, or the stopping point clamped to the
    /// maximum distance.
    pub fn end(&self) -> Vec2 {
        match self.hit() {
            Some(p) => p,
            None => self.ray.at(self.t_end.min(self.settings.max_distance)),
        }
    }

    /// Whether the ray ended inside a shape (a fixed step or an overshooting
    /// step that landed past the surface).
    pub fn ended_inside(&self) -> bool {
        self.samples.last().is_some_and(|s| s.distance < 0.0)
    }
}

/// March `ray` through `field`, dividing every step by the field's Lipschitz bound.
pub fn trace(field: &Field2, ray: &Ray2, settings: &MarchSettings) -> Result<Trace2, FigureError> {
    trace_with_lipschitz(field, ray, settings, field.lipschitz())
}

/// March `ray` through `field` as if its Lipschitz bound were `lipschitz`
/// (pass 1 to show what a marcher that ignores L does).
pub fn trace_with_lipschitz(
    field: &Field2,
    ray: &Ray2,
    settings: &MarchSettings,
    lipschitz: f32,
) -> Result<Trace2, FigureError> {
    settings.validate()?;
    if !(ray.origin.is_finite() && ray.dir.is_finite()) || ray.dir.length_squared() < 1e-12 {
        return Err(bad("the ray needs a finite origin and a non-zero direction"));
    }
    if !(lipschitz.is_finite() && lipschitz > 0.0) {
        return Err(bad(format!("the lipschitz bound must be positive, got {lipschitz}")));
    }
    // the shared marcher, recording every sample
    let mut f = field.evaluator();
    let mut recorded: Vec<Sample<Vec2>> = Vec::new();
    let r = Ray::new(ray.origin, ray.dir.normalize());
    let summary = march(&mut f, lipschitz, &r, settings, &mut recorded);
    // the safe ring of each sample: the disc of radius d / L
    let samples = recorded
        .iter()
        .map(|s| TraceSample {
            t: s.t,
            point: s.point,
            distance: s.distance,
            radius: s.distance.max(0.0) / lipschitz,
            step: s.step,
        })
        .collect();
    Ok(Trace2 {
        ray: Ray2 { origin: ray.origin, dir: r.dir },
        settings: *settings,
        lipschitz,
        samples,
        outcome: summary.outcome,
        t_end: summary.t,
    })
}

/// The first point in `(a, b]` along the ray where the field is negative: a
/// dense scan, then bisection of the entry.
fn first_inside(f: &mut impl FnMut(Vec2) -> f32, ray: &Ray2, a: f32, b: f32) -> Option<Vec2> {
    const SCAN: usize = 64;
    let mut prev = a;
    for k in 1..=SCAN {
        let t = a + (b - a) * k as f32 / SCAN as f32;
        if f(ray.at(t)) < 0.0 {
            let (mut lo, mut hi) = (prev, t);
            for _ in 0..24 {
                let mid = 0.5 * (lo + hi);
                if f(ray.at(mid)) < 0.0 { hi = mid } else { lo = mid }
            }
            return Some(ray.at(hi));
        }
        prev = t;
    }
    None
}

/// Where the march stepped over a surface without sampling it: for each pair of
/// consecutive samples that are both outside (and from the last sample to the
/// end of a miss), the first point between them where the field is negative.
/// Sphere tracing of a conservative field never has any; fixed steps and steps
/// that ignore L can. A long tape is pruned to each stretch's box before the
/// scan (the points of `o + t·d` between two samples lie in the box of the
/// two, coordinate by coordinate), so a union of thousands of shapes costs the
/// scan the few near the stretch.
pub fn skipped_surfaces(field: &Field2, trace: &Trace2) -> Vec<Vec2> {
    let tape = field.tape();
    let mut f = field.evaluator();
    let ends: Vec<f32> = trace
        .samples
        .iter()
        .map(|s| s.t)
        .chain((!trace.outcome.is_hit()).then_some(trace.t_end.min(trace.settings.max_distance)))
        .collect();
    let mut out = Vec::new();
    for w in ends.windows(2) {
        // an end inside: the march saw this surface (late, maybe)
        let (a, b) = (trace.ray.at(w[0]), trace.ray.at(w[1]));
        if f(a) < 0.0 || f(b) < 0.0 {
            continue;
        }
        match pruned_near(tape, a, b) {
            Some(near) => {
                let mut ev = PointEval::new(&near);
                out.extend(first_inside(&mut |p: Vec2| ev.eval(p.extend(0.0)), &trace.ray, w[0], w[1]));
            }
            None => out.extend(first_inside(&mut f, &trace.ray, w[0], w[1])),
        }
    }
    out
}

/// For a march that ended inside a shape, where the ray really entered it
/// (between the last two samples).
pub fn surface_entry(field: &Field2, trace: &Trace2) -> Option<Vec2> {
    if !trace.ended_inside() {
        return None;
    }
    let n = trace.samples.len();
    let a = if n >= 2 { trace.samples[n - 2].t } else { 0.0 };
    let mut f = field.evaluator();
    first_inside(&mut f, &trace.ray, a, trace.samples[n - 1].t)
}

/// A short description of a method (`"sphere tracing"`, `"fixed steps of 0.4"`).
pub fn method_name(m: Method) -> String {
    match m {
        Method::Sphere => "sphere tracing".into(),
        Method::Fixed { step } => format!("fixed steps of {}", crate::svg::pretty(step)),
        Method::Relaxed { omega } => format!("over-relaxed sphere tracing (ω = {})", crate::svg::pretty(omega)),
    }
}

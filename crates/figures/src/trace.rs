//! The 2D march with a recorder: every sample, its distance, its safe ring and
//! the stop reason, for sphere tracing and for fixed steps.
//!
//! This is a thin layer over [`sdfray_march::march`], the very loop that the 3D
//! renderer runs (generic over `Vec2`), so a figure cannot disagree with the
//! renderer about a step, a stop condition or the Lipschitz division. Along
//! a long ray the field is evaluated with the tape pruned to a box around the
//! stretch ahead (boxes grown or shrunk by what they keep), as the renderer's
//! cells do: the same distances, for less work.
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
    /// step that landed past the surface): its last sample deeper than the
    /// hit's tolerance, not one a rounding below zero that is a hit like any.
    pub fn ended_inside(&self) -> bool {
        self.samples.last().is_some_and(|s| s.distance / self.lipschitz <= -self.settings.hit_epsilon)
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
    let r = Ray::new(ray.origin, ray.dir.normalize());
    let mut along = AlongRay::new(field, r.dir);
    let mut f = |p: Vec2| along.eval(p);
    let mut recorded: Vec<Sample<Vec2>> = Vec::new();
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

/// A long tape pruned to boxes along one ray, each kept while what is asked
/// lies in it: a union of thousands of shapes then costs a sample the few
/// shapes near the ray, with the same values (a pruned tape is exact in its
/// box, to within the rounding of a sum its program may order differently).
/// A box reaches ahead of the stretch it is made for by a number of stretches
/// that adapts to the scene: halved when a box kept more than a sixteenth of
/// the tape (in a dense scene a long box keeps every shape along its length),
/// doubled when it kept less than a sixty-fourth (in a sparse one a long box
/// is nearly free per sample), from 1 to [`REACH`].
///
/// Rejected: fixed stretches of the ray's range (a range of 1000 holds every
/// shape of a small scene in each stretch), pruning once to the whole path's
/// box (the same), and a box per stretch between two samples (an interval
/// pass over the whole tape per sample: 200 s for 64 rays of 1000 fixed steps
/// past 20 000 circles).
pub(crate) struct Boxes<'a> {
    tape: &'a sdfray_field::Tape,
    dir: Vec2,
    /// The box's corners and its tape.
    near: Option<(Vec2, Vec2, sdfray_field::Tape)>,
    /// How many stretches the next box reaches ahead.
    reach: f32,
    /// How far around its path a box holds what is asked (a gradient's stencil).
    margin: f32,
    /// Boxes made (for the tests).
    pub(crate) made: u32,
}

/// How many times the stretch it is made for a box reaches ahead, at most.
const REACH: f32 = 128.0;

impl<'a> Boxes<'a> {
    pub(crate) fn new(tape: &'a sdfray_field::Tape, dir: Vec2) -> Boxes<'a> {
        Boxes { tape, dir, near: None, reach: REACH, margin: 0.0, made: 0 }
    }

    /// Boxes that hold what is asked `margin` around the path, not only on it.
    pub(crate) fn with_margin(mut self, margin: f32) -> Boxes<'a> {
        self.margin = margin;
        self
    }

    /// Whether pruning can pay: the tape is long.
    fn worth_it(&self) -> bool {
        self.tape.ssa().len() > crate::field2::PRUNE_ABOVE
    }

    /// The current box's tape, if the box holds `a` and `b`.
    fn holding(&self, a: Vec2, b: Vec2) -> Option<&sdfray_field::Tape> {
        let (lo, hi, t) = self.near.as_ref()?;
        let m = Vec2::splat(self.margin);
        let inside = |p: Vec2| (p - m).cmpge(*lo).all() && (p + m).cmple(*hi).all();
        (inside(a) && inside(b)).then_some(t)
    }

    /// A new box for the stretch from `a` to `b`: from a stretch behind `a` (the
    /// over-relaxed march steps back) to its reach ahead, a little wider than
    /// the path so that rounding in the points never leaves it.
    fn make(&mut self, a: Vec2, b: Vec2) {
        let len = (b - a).length();
        let (from, to) = (a - self.dir * len, a + self.dir * len * self.reach);
        let pad = Vec2::splat(1e-4 * (len + from.abs().max(to.abs()).max_element()) + 2.0 * self.margin);
        // (`b` lies between the two: a box reaches at least one stretch ahead)
        let (lo, hi) = (from.min(to) - pad, from.max(to) + pad);
        self.near = pruned_near(self.tape, lo, hi).map(|t| (lo, hi, t));
        self.made += 1;
        // the next box longer or shorter, by what this one kept
        if let Some((_, _, t)) = &self.near {
            let (kept, all) = (t.ssa().len(), self.tape.ssa().len());
            if kept * 16 > all {
                self.reach = (self.reach * 0.5).max(1.0);
            } else if kept * 64 < all {
                self.reach = (self.reach * 2.0).min(REACH);
            }
        }
    }

    /// A tape exact on the stretch from `a` to `b` (`None`: run the whole tape).
    fn covering(&mut self, a: Vec2, b: Vec2) -> Option<&sdfray_field::Tape> {
        if !self.worth_it() {
            return None;
        }
        if self.holding(a, b).is_none() {
            self.make(a, b);
        }
        self.holding(a, b)
    }
}

/// The field along one march: [`Boxes`] once [`BEFORE_BOX`] samples in a row
/// fell outside every box (so a short march never pays for pruning).
pub(crate) struct AlongRay<'a> {
    full: PointEval<'a>,
    boxes: Boxes<'a>,
    /// Samples in a row outside every box.
    outside: u32,
    /// The previous sample.
    last: Option<Vec2>,
    /// Samples that ran the whole tape (for the tests).
    pub(crate) whole: u32,
}

/// Samples in a row outside every box before one is made.
const BEFORE_BOX: u32 = 2;

impl<'a> AlongRay<'a> {
    pub(crate) fn new(field: &'a Field2, dir: Vec2) -> AlongRay<'a> {
        let tape = field.tape();
        AlongRay { full: PointEval::new(tape), boxes: Boxes::new(tape, dir), outside: 0, last: None, whole: 0 }
    }

    pub(crate) fn eval(&mut self, p: Vec2) -> f32 {
        let last = self.last.replace(p);
        if let Some(t) = self.boxes.holding(p, p) {
            self.outside = 0;
            return PointEval::new(t).eval(p.extend(0.0));
        }
        self.whole += 1;
        let d = self.full.eval(p.extend(0.0));
        self.outside += 1;
        // (the box is for the samples after this one: a stretch as long as the last step)
        if let Some(q) = last.filter(|q| *q != p && self.outside >= BEFORE_BOX && self.boxes.worth_it()) {
            self.boxes.make(p, p + (p - q).length() * self.boxes.dir);
            self.outside = 0;
        }
        d
    }
}

/// The first point in `(a, b]` along the ray where the field is negative: a
/// dense scan, then bisection of the entry.
fn first_inside(f: &mut impl FnMut(Vec2) -> f32, ray: &Ray2, a: f32, b: f32) -> Option<Vec2> {
    const SCAN: usize = 64;
    let mut prev = a;
    for k in 1..=SCAN {
        // (the last is `b` itself: a pruned tape is exact up to there, not an ulp past)
        let t = if k == SCAN { b } else { a + (b - a) * k as f32 / SCAN as f32 };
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

/// [`first_inside`] through `near`, a tape exact on the stretch, or else the whole field.
fn first_inside_on(field: &Field2, near: Option<&sdfray_field::Tape>, ray: &Ray2, a: f32, b: f32) -> Option<Vec2> {
    match near {
        Some(t) => {
            let mut ev = PointEval::new(t);
            first_inside(&mut |p: Vec2| ev.eval(p.extend(0.0)), ray, a, b)
        }
        None => first_inside(&mut field.evaluator(), ray, a, b),
    }
}

/// Where the march stepped over a surface without sampling it: for each pair of
/// consecutive samples that are both outside (and from the last sample to the
/// end of a miss), the first point between them where the field is negative.
/// Sphere tracing of a conservative field never has any; fixed steps and steps
/// that ignore L can. A surface that the march came back to (an over-relaxed
/// step that jumped it falls back to before it) was not stepped over, and is
/// left out. A stretch that its two ends' safe discs cover holds no
/// surface and is not scanned; the others are scanned through a long tape
/// pruned to boxes along the ray (a stretch lies in any box that holds its two
/// ends), so a union of thousands of shapes costs the scan the few near the ray.
pub fn skipped_surfaces(field: &Field2, trace: &Trace2) -> Vec<Vec2> {
    let mut f = field.evaluator();
    let mut boxes = Boxes::new(field.tape(), trace.ray.dir);
    // each end and its field value: the samples', and a miss's end
    let mut ends: Vec<(f32, f32)> = trace.samples.iter().map(|s| (s.t, s.distance)).collect();
    if !trace.outcome.is_hit() {
        let t = trace.t_end.min(trace.settings.max_distance);
        ends.push((t, f(trace.ray.at(t))));
    }
    // (the field's own bound, whatever the march divided by)
    let inv_l = 1.0 / field.lipschitz();
    // the nearest the march came back to after each stretch: the least t of
    // the ends past it
    let mut back = vec![f32::INFINITY; ends.len() + 1];
    for i in (0..ends.len()).rev() {
        back[i] = back[i + 1].min(ends[i].0);
    }
    let mut out = Vec::new();
    for (i, w) in ends.windows(2).enumerate() {
        // an end inside: the march saw this surface (late, maybe)
        let ((ta, da), (tb, db)) = (w[0], w[1]);
        if da < 0.0 || db < 0.0 {
            continue;
        }
        // the two ends' safe discs cover the stretch: no surface in it
        if (da + db) * inv_l >= tb - ta {
            continue;
        }
        let near = boxes.covering(trace.ray.at(ta), trace.ray.at(tb));
        let found = first_inside_on(field, near, &trace.ray, ta, tb);
        // (not a surface the march stepped back to before)
        out.extend(found.filter(|p| (*p - trace.ray.origin).dot(trace.ray.dir) < back[i + 2]));
    }
    out
}

/// Where each sample's safe ring touches the nearest surface: `p − d·n`, with
/// `n` the field's gradient direction by central differences of step 1e-3,
/// for samples outside a field that is an exact distance there (`None` for
/// the others). A long tape runs pruned to boxes along the ray, as the march.
pub fn touch_points(field: &Field2, trace: &Trace2) -> Vec<Option<Vec2>> {
    const H: f32 = 1e-3;
    let exact = field.sdf().exactness() >= sdfray_field::Exactness::ExactOutside && field.lipschitz() == 1.0;
    let mut full = field.evaluator();
    let mut boxes = Boxes::new(field.tape(), trace.ray.dir).with_margin(H);
    let s = &trace.samples;
    (0..s.len())
        .map(|i| {
            let (p, d) = (s[i].point, s[i].distance);
            if !(exact && d > 0.0) {
                return None;
            }
            // the stretch to the next sample (the last: the point itself)
            let next = s.get(i + 1).map_or(p, |n| n.point);
            let stencil = |f: &mut dyn FnMut(Vec2) -> f32| {
                Vec2::new(f(p + Vec2::X * H) - f(p - Vec2::X * H), f(p + Vec2::Y * H) - f(p - Vec2::Y * H))
            };
            let g = match boxes.covering(p, next) {
                Some(near) => {
                    let mut ev = PointEval::new(near);
                    stencil(&mut |q: Vec2| ev.eval(q.extend(0.0)))
                }
                None => stencil(&mut full),
            };
            g.try_normalize().map(|n| p - n * d)
        })
        .collect()
}

/// For a march that ended inside a shape, where the ray really entered it
/// (between the last two samples).
pub fn surface_entry(field: &Field2, trace: &Trace2) -> Option<Vec2> {
    if !trace.ended_inside() {
        return None;
    }
    let n = trace.samples.len();
    let (a, b) = (if n >= 2 { trace.samples[n - 2].t } else { 0.0 }, trace.samples[n - 1].t);
    // (a long tape pruned to the stretch's box, as in `skipped_surfaces`)
    let near = pruned_near(field.tape(), trace.ray.at(a), trace.ray.at(b));
    first_inside_on(field, near.as_ref(), &trace.ray, a, b)
}

/// A short description of a method (`"sphere tracing"`, `"fixed steps of 0.4"`).
pub fn method_name(m: Method) -> String {
    match m {
        Method::Sphere => "sphere tracing".into(),
        Method::Fixed { step } => format!("fixed steps of {}", crate::svg::pretty(step)),
        Method::Relaxed { omega } => format!("over-relaxed sphere tracing (ω = {})", crate::svg::pretty(omega)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use sdfray_field::{Sdf, circle};

    /// A march along 400 circles on a line: the trace through the boxes' short
    /// tapes is the trace through the whole tape (the same samples, to within
    /// rounding: the whole tape's program may order a sum differently), for
    /// every method, and a long march runs few samples on the whole tape.
    #[test]
    fn a_trace_through_pruned_boxes_is_the_trace_through_the_whole_tape() {
        let sdf = Sdf::union_all((0..400).map(|i| circle(0.02).translate(Vec3::new(i as f32 * 0.1, 0.0, 0.0))));
        let field = Field2::new(&sdf).unwrap();
        assert!(field.tape().ssa().len() > crate::field2::PRUNE_ABOVE);
        let methods = [Method::Fixed { step: 0.01 }, Method::Sphere, Method::Relaxed { omega: 1.6 }];
        for method in methods {
            for (origin, dir) in [
                (Vec2::new(-1.0, 0.03), Vec2::X),
                (Vec2::new(-1.0, 0.5), Vec2::new(1.0, -0.02)),
                (Vec2::new(20.0, 3.0), Vec2::new(-0.3, -1.0)),
            ] {
                let settings =
                    MarchSettings { method, max_steps: 4000, max_distance: 50.0, hit_epsilon: 1e-4, step_scale: 1.0 };
                let ray = Ray2::new(origin, dir);
                let got = trace(&field, &ray, &settings).unwrap();
                // the same march through the whole tape
                let mut whole = field.evaluator();
                let mut want: Vec<Sample<Vec2>> = Vec::new();
                let summary = march(&mut whole, 1.0, &Ray::new(ray.origin, ray.dir), &settings, &mut want);
                let close = |a: f32, b: f32| (a - b).abs() <= 1e-4;
                assert_eq!(got.outcome, summary.outcome, "{method:?} from {origin}");
                assert!(close(got.t_end, summary.t), "{method:?}: {} against {}", got.t_end, summary.t);
                assert_eq!(got.samples.len(), want.len(), "{method:?} from {origin}");
                for (g, w) in got.samples.iter().zip(&want) {
                    assert!(close(g.t, w.t) && close(g.distance, w.distance), "{method:?}: {g:?} against {w:?}");
                }
            }
        }
        // fixed steps along the row: thousands of samples, a few on the whole tape
        let ray = Ray2::new(Vec2::new(-1.0, 0.03), Vec2::X);
        let mut along = AlongRay::new(&field, ray.dir);
        let s = MarchSettings {
            method: Method::Fixed { step: 0.01 },
            max_steps: 4000,
            max_distance: 50.0,
            ..MarchSettings::default()
        };
        let mut rec: Vec<Sample<Vec2>> = Vec::new();
        march(&mut |p: Vec2| along.eval(p), 1.0, &Ray::new(ray.origin, ray.dir), &s, &mut rec);
        assert!(
            rec.len() > 3000 && along.whole * 20 < rec.len() as u32,
            "{} of {} on the whole tape",
            along.whole,
            rec.len()
        );
    }

    /// The thin wall met head on: an over-relaxed step jumps it and falls back
    /// to before it, then hits it; sphere tracing ends a rounding below zero.
    /// Neither stepped over the wall, and neither ended inside it; fixed steps
    /// too long for it do both.
    #[test]
    fn a_surface_the_march_came_back_to_was_not_stepped_over() {
        let field = Field2::new(&crate::scenes::thin_wall()).unwrap();
        let ray = Ray2::from_angle(Vec2::new(-1.4, 0.5), 0.0);
        let run = |method| trace(&field, &ray, &MarchSettings { method, ..MarchSettings::default() }).unwrap();
        let relaxed = run(Method::Relaxed { omega: 1.6 });
        let wall = relaxed.hit().expect("a hit");
        // (the march went past the wall and back)
        assert!(relaxed.samples.iter().any(|s| s.t > relaxed.t_end + 0.01), "{relaxed:?}");
        assert_eq!(skipped_surfaces(&field, &relaxed), Vec::<Vec2>::new());
        for t in [&relaxed, &run(Method::Sphere)] {
            assert!(!t.ended_inside(), "{:?}", t.samples.last());
            assert!((t.hit().unwrap() - wall).length() < 1e-2);
        }
        let fixed = run(Method::Fixed { step: 0.5 });
        assert!(!skipped_surfaces(&field, &fixed).is_empty() || fixed.ended_inside(), "{fixed:?}");
    }

    /// Fixed steps through a row of small circles step over every one (the
    /// samples fall halfway between a circle and the next): the scan
    /// finds the same ones with boxes as with the whole tape between every two
    /// samples, making a box per tens of stretches, not one per stretch.
    #[test]
    fn skipped_surfaces_are_found_through_boxes_too() {
        let sdf =
            Sdf::union_all((0..400).map(|i| circle(0.004).translate(Vec3::new(i as f32 * 0.1 + 0.0125, 0.0, 0.0))));
        let field = Field2::new(&sdf).unwrap();
        let s = MarchSettings {
            method: Method::Fixed { step: 0.025 },
            max_steps: 3000,
            max_distance: 45.0,
            ..MarchSettings::default()
        };
        let ray = Ray2::new(Vec2::new(0.0, 0.001), Vec2::X);
        let trace = trace(&field, &ray, &s).unwrap();
        let got = skipped_surfaces(&field, &trace);
        // the scan of every stretch through the whole tape
        let mut f = field.evaluator();
        let mut want = Vec::new();
        let ts: Vec<f32> = trace.samples.iter().map(|s| s.t).chain([trace.t_end.min(s.max_distance)]).collect();
        for w in ts.windows(2) {
            if f(ray.at(w[0])) >= 0.0 && f(ray.at(w[1])) >= 0.0 {
                want.extend(first_inside(&mut f, &ray, w[0], w[1]));
            }
        }
        assert_eq!(want.len(), 400, "the ray steps over every circle");
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(&want) {
            assert!((*g - *w).length() < 1e-4, "{g} against {w}");
        }
        let mut boxes = Boxes::new(field.tape(), ray.dir);
        for w in ts.windows(2) {
            boxes.covering(ray.at(w[0]), ray.at(w[1]));
        }
        assert!(boxes.made * 20 < ts.len() as u32, "{} boxes for {} stretches", boxes.made, ts.len());
    }

    /// Touch points through boxes are those of the whole tape's stencil; a
    /// field that is not an exact distance has none.
    #[test]
    fn touch_points_through_boxes_match_the_whole_tape() {
        let sdf = Sdf::union_all((0..400).map(|i| circle(0.02).translate(Vec3::new(i as f32 * 0.1, 0.0, 0.0))));
        let field = Field2::new(&sdf).unwrap();
        let s = MarchSettings {
            method: Method::Fixed { step: 0.01 },
            max_steps: 2000,
            max_distance: 45.0,
            ..MarchSettings::default()
        };
        let trace = trace(&field, &Ray2::new(Vec2::new(-1.0, 0.03), Vec2::X), &s).unwrap();
        let got = touch_points(&field, &trace);
        let mut f = field.evaluator();
        let h = 1e-3;
        assert_eq!(got.len(), trace.samples.len());
        for (t, s) in got.iter().zip(&trace.samples) {
            let p = s.point;
            let g = Vec2::new(f(p + Vec2::X * h) - f(p - Vec2::X * h), f(p + Vec2::Y * h) - f(p - Vec2::Y * h));
            let want = g.try_normalize().map(|n| p - n * s.distance).unwrap();
            assert!((t.unwrap() - want).length() < 1e-4, "{t:?} against {want}");
        }
        let squashed = Field2::new(&circle(1.0).scale_xyz(Vec3::new(2.0, 1.0, 1.0))).unwrap();
        let t = super::trace(&squashed, &Ray2::new(Vec2::new(-4.0, 0.0), Vec2::X), &MarchSettings::default()).unwrap();
        assert!(touch_points(&squashed, &t).iter().all(Option::is_none));
    }
}

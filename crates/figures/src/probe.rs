//! The gradient probe of the article's third figure: four samples around a
//! point, the gradient they reconstruct, and the normal.
//!
//! Central differences in x and y, exactly the article's formula
//! `∇d(p) ≈ (d(p+εx) − d(p−εx), d(p+εy) − d(p−εy))`, divided by 2ε so that the
//! gradient of an exact field has length 1. Rejected: reusing
//! [`sdfray_field::gradient`] alone, which returns only the vector; a figure
//! must show every probe point and the value it read.

use crate::error::{FigureError, bad};
use crate::field2::Field2;
use glam::Vec2;

/// One probe: where the field was read and what it said.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeSample {
    /// The probe point, `p ± ε` along one axis.
    pub point: Vec2,
    /// The field value there.
    pub value: f32,
}

/// The four probes around a point and what they reconstruct.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Probe {
    /// The probed point.
    pub point: Vec2,
    /// The probe offset ε.
    pub eps: f32,
    /// The field value at the point itself.
    pub value: f32,
    /// `p − εx`.
    pub left: ProbeSample,
    /// `p + εx`.
    pub right: ProbeSample,
    /// `p − εy`.
    pub below: ProbeSample,
    /// `p + εy`.
    pub above: ProbeSample,
    /// The central-difference gradient `((r − l) / 2ε, (a − b) / 2ε)`.
    pub gradient: Vec2,
    /// The normalized gradient: the surface normal (+y if the gradient vanishes:
    /// see [`Probe::defined_normal`]).
    pub normal: Vec2,
}

impl Probe {
    /// The normal, or `None` where the probes show no direction: no slope
    /// along either axis past what rounding leaves (a circle's centre, where no
    /// direction is nearer the surface than another), or a ridge through p's
    /// value (on a seam where two shapes' faces meet inside their union the
    /// field is 0 and falls every way, and its gradient, from where the point
    /// stopped a hair off the seam, drew a normal into the shape).
    /// Rejected: a floor on the gradient's length grown with the coordinates
    /// (it hid true normals far out probed with small offsets), and a least
    /// share of the spread that is slope (a point stopped 1e-6 off a seam,
    /// probed 1e-4 away, passed it; a shape smaller than the offset failed it).
    pub fn defined_normal(&self) -> Option<Vec2> {
        let c = self.value;
        let probes = [self.left.value, self.right.value, self.below.value, self.above.value];
        let rounding = 4.0 * f32::EPSILON * probes.iter().fold(c.abs(), |m, v| m.max(v.abs()));
        let slope = (self.right.value - self.left.value).abs().max((self.above.value - self.below.value).abs());
        // a ridge through p's own value: nothing rises above it, and the probes
        // differ by no more than p's own offset from 0 explains (a point stopped
        // δ off a seam reads −δ, its probes 2δ apart); a wall of a gap narrower
        // than the offset, or a concave corner, differs by more
        let rises = probes.iter().any(|&v| v > c + rounding);
        let ridge = !rises && slope <= 4.0 * c.abs() + rounding;
        (slope > rounding && !ridge && self.gradient.length() > 0.0).then_some(self.normal)
    }
}

/// Probe `field` around `p` with offset `eps`.
pub fn probe(field: &Field2, p: Vec2, eps: f32) -> Result<Probe, FigureError> {
    if !(eps.is_finite() && eps > 0.0) {
        return Err(bad(format!("the probe offset must be positive, got {eps}")));
    }
    if !p.is_finite() {
        return Err(bad("the probe point must be finite"));
    }
    let mut f = field.evaluator();
    let mut at = |o: Vec2| ProbeSample { point: p + o, value: f(p + o) };
    // the four probes: left/right along x, below/above along y
    let (left, right) = (at(Vec2::new(-eps, 0.0)), at(Vec2::new(eps, 0.0)));
    let (below, above) = (at(Vec2::new(0.0, -eps)), at(Vec2::new(0.0, eps)));
    let value = at(Vec2::ZERO).value;
    // their differences: the gradient, then the normal
    let gradient = Vec2::new(right.value - left.value, above.value - below.value) / (2.0 * eps);
    let normal = gradient.try_normalize().unwrap_or(Vec2::Y);
    Ok(Probe { point: p, eps, value, left, right, below, above, gradient, normal })
}

/// Move `p` onto the surface: Newton steps `p ← p − f(p)·∇f / |∇f|²`, each
/// halved while it would not lower `|f|`, at most 32 of them, nine tenths of a
/// step while `|f| > 1e-3`. For an exact field the steps go straight to the
/// nearest surface point, each leaving a tenth of the way; a flatter or
/// steeper field takes a few more. (A field that is not a distance, a displaced
/// one, is followed down its gradient to a surface point, not always the
/// nearest.) The gradient's offset is `eps`, grown with the point's distance
/// from the origin and with its value (at 1000 out, an offset
/// of a thousandth is a few roundings of the point: the gradient came out 2%
/// short and the step crossed to the far side). Returns `p` unchanged where the
/// gradient vanishes.
///
/// Rejected: steps of the value along the unit normal (no crossing, but on a
/// field flatter than a distance, a stretched circle's, each step shrank the
/// value by a constant factor only, and 32 of them stopped off the surface).
pub fn project_to_surface(field: &Field2, p: Vec2, eps: f32) -> Vec2 {
    let mut f = field.evaluator();
    let mut q = p;
    for _ in 0..32 {
        let d = f(q);
        if d.abs() < 1e-6 {
            break;
        }
        let h = eps.max(1e-5).max(1e-5 * q.abs().max_element()).max(1e-3 * d.abs());
        let g = Vec2::new(f(q + Vec2::X * h) - f(q - Vec2::X * h), f(q + Vec2::Y * h) - f(q - Vec2::Y * h)) / (2.0 * h);
        if g.is_nan() || g.length_squared() < 1e-12 {
            break;
        }
        // Newton's step, halved until it lowers |f| (a curved field can send it
        // past); nine tenths of it while far off, where the gradient's rounding
        // (parts in 1e5 at 1e6 out) would land a whole step tens of units aside,
        // on any side of a small shape: each shorter step aims again
        let part = if d.abs() > 1e-3 { 0.9 } else { 1.0 };
        let mut step = g * (part * d / g.length_squared());
        let mut moved = false;
        for _ in 0..24 {
            let c = q - step;
            if f(c).abs() < d.abs() {
                (q, moved) = (c, true);
                break;
            }
            step *= 0.5;
        }
        if !moved {
            break;
        }
    }
    if q.is_finite() { q } else { p }
}

//! Fractal distance estimators: the Mandelbulb and the Menger sponge.
//!
//! These are the article's example of fields that are only *estimates*: the
//! Mandelbulb's `½·ln|w|·|w| / |dw|` is not a proved bound, so a marcher that
//! trusts it fully may overshoot by a little (use a `step_scale` below 1), and
//! far from the set by a lot, so there it is capped by the distance to the ball
//! that provably holds the set (from 6 units away a ray stepped into a power-8
//! bulb on the estimate alone). The
//! Menger sponge, by contrast, is a true bound built from boxes and folds.
//! Iterations are unrolled at compile time with escaped orbits frozen by
//! `select`, so the estimator stays branch-free and runs on the tape.
//!
//! Rejected: loops that stop when an orbit escapes (the tape has no loops or
//! branches, and the lanes of one block escape at different iterations).

use crate::aabb::Aabb;
use crate::error::{self, FieldError};
use crate::num::{Num, V3, v2, v3};
use crate::sdf::{Dim, Exactness, Node, Sdf};
use glam::Vec3;
use std::ops::RangeInclusive;

/// A fractal and its parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum Fractal {
    /// The Mandelbulb `w ← w^n + p` in spherical coordinates, inside the ball of
    /// [`Fractal::mandelbulb_radius`] (2 for power 2, 1.104 for power 8).
    Mandelbulb {
        /// Integer power (2 to 16; 8 is the classic).
        power: u32,
        /// Orbit iterations (1 to 32).
        iterations: u32,
    },
    /// The Menger sponge in the cube [−1, 1]³.
    Menger {
        /// Recursion levels (1 to 8).
        iterations: u32,
    },
}

/// `x^n` by repeated squaring (n ≥ 1).
fn powi<T: Num>(x: T, n: u32) -> T {
    let mut result: Option<T> = None;
    let (mut base, mut n) = (x, n);
    while n > 0 {
        if n & 1 == 1 {
            result = Some(match result {
                Some(r) => r * base,
                None => base,
            });
        }
        n >>= 1;
        if n > 0 {
            base = base.square();
        }
    }
    result.unwrap_or(T::lit(1.0))
}

impl Fractal {
    /// The radius of the ball that holds a power-`power` Mandelbulb: 2^(1/(n−1)).
    /// Outside it every orbit grows: |w^n| = |w|^n in the bulb's spherical
    /// coordinates, so from |p| = r with r^(n−1) > 2, |w^n + p| ≥ |w|·(|w|^(n−1) − 1) > |w|
    /// at every step (2 for power 2, 1.104 for power 8).
    pub fn mandelbulb_radius(power: u32) -> f32 {
        2f32.powf(1.0 / (power.max(2) - 1) as f32)
    }

    /// An upper bound on the tape ops the estimator records, by its iterations
    /// (a test holds it to compiled tapes; see [`crate::MAX_TAPE_OPS`]).
    pub fn ops(&self) -> usize {
        match self {
            Fractal::Mandelbulb { iterations, .. } => 16 + 44 * *iterations as usize,
            Fractal::Menger { iterations } => 20 + 44 * *iterations as usize,
        }
    }

    /// The Mandelbulb's powers.
    pub const MANDELBULB_POWER: RangeInclusive<u32> = 2..=16;
    /// The Mandelbulb's orbit iterations.
    pub const MANDELBULB_ITERATIONS: RangeInclusive<u32> = 1..=32;
    /// The Menger sponge's levels.
    pub const MENGER_ITERATIONS: RangeInclusive<u32> = 1..=8;

    pub(crate) fn name(&self) -> &'static str {
        match self {
            Fractal::Mandelbulb { .. } => "mandelbulb",
            Fractal::Menger { .. } => "menger",
        }
    }

    fn validate(&self) -> Result<(), FieldError> {
        match self {
            Fractal::Mandelbulb { power, iterations } => {
                let (p, i) = (Fractal::MANDELBULB_POWER, Fractal::MANDELBULB_ITERATIONS);
                error::holds("mandelbulb", "power", "between 2 and 16", p.contains(power), power)?;
                error::holds("mandelbulb", "iterations", "between 1 and 32", i.contains(iterations), iterations)
            }
            Fractal::Menger { iterations } => {
                let i = Fractal::MENGER_ITERATIONS;
                error::holds("menger", "iterations", "between 1 and 8", i.contains(iterations), iterations)
            }
        }
    }

    /// The distance estimate at `p`. A fractal built with numbers outside its
    /// ranges (which [`mandelbulb`] and [`menger`] refuse) is evaluated with them
    /// clamped into the ranges: its loop stays bounded and its powers defined.
    pub fn eval<T: Num>(&self, p: V3<T>) -> T {
        let clamp = |v: u32, r: RangeInclusive<u32>| v.clamp(*r.start(), *r.end());
        match self {
            Fractal::Mandelbulb { power, iterations } => {
                let power = &clamp(*power, Fractal::MANDELBULB_POWER);
                let iterations = &clamp(*iterations, Fractal::MANDELBULB_ITERATIONS);
                let (n, radius) = (*power as f32, Fractal::mandelbulb_radius(*power));
                let mut w = p;
                let mut m = w.length2();
                let mut dz = T::lit(1.0);
                for _ in 0..*iterations {
                    // the derivative: dz ← n·r^(n−1)·dz + 1
                    let r = m.sqrt();
                    let dz_next = powi(r, power - 1) * dz * n + 1.0;
                    // w ← w^n + p in spherical coordinates
                    let theta = v2(w.x, w.z).length().atan2(w.y) * n;
                    let phi = w.x.atan2(w.z) * n;
                    let rn = powi(r, *power);
                    let st = theta.sin();
                    let w_next = v3(st * phi.sin(), theta.cos(), st * phi.cos()).scale(rn).add(p);
                    // freeze orbits that have escaped (|w|² > 256)
                    let live = m.rsub(256.0);
                    w = v3(live.select(w_next.x, w.x), live.select(w_next.y, w.y), live.select(w_next.z, w.z));
                    dz = live.select(dz_next, dz);
                    m = w.length2();
                }
                // the Hubbard–Douady estimate ½·ln|w|·|w| / |dz| = ¼·ln(m)·√m / dz; the
                // origin's orbit stays at w = 0, where ln(m)·√m would be −∞·0 = NaN
                let estimate = m.max_c(1e-30).ln() * m.sqrt() * 0.25 / dz;
                // far from the set the estimate overshoots, by more the farther
                // (a power-8 bulb's is 5.7 at |p| = 6.3, where no point of it is
                // nearer than 5.2: a ray from the default camera stepped into it);
                // there the distance to the ball that holds the set is a proved
                // bound, and is taken. Near the ball the estimate is taken where it
                // is the larger: no point of the set is nearer than the ball, so an
                // estimate below that only shortens steps, and a rounding of it
                // grew past its box (the ball's distance is at least the box's)
                let ball = p.length() - radius;
                (ball - MANDELBULB_TRUSTED).select(ball, estimate.max(ball))
            }
            Fractal::Menger { iterations } => {
                let iterations = &clamp(*iterations, Fractal::MENGER_ITERATIONS);
                // start from the cube, then carve a cross at every level
                let q = p.abs().sub_c([1.0, 1.0, 1.0]);
                let mut d = q.max_c(0.0).length() + q.max_elem().min_c(0.0);
                let mut s = 1.0f32;
                for _ in 0..*iterations {
                    let a = v3((p.x * s).modulo(2.0) - 1.0, (p.y * s).modulo(2.0) - 1.0, (p.z * s).modulo(2.0) - 1.0);
                    s *= 3.0;
                    // the cross of this level: |1 − 3|a|| per axis (Quilez)
                    let r =
                        v3((a.x.abs() * 3.0).rsub(1.0), (a.y.abs() * 3.0).rsub(1.0), (a.z.abs() * 3.0).rsub(1.0)).abs();
                    let (da, db, dc) = (r.x.max(r.y), r.y.max(r.z), r.z.max(r.x));
                    let c = (da.min(db).min(dc) - 1.0) / s;
                    d = d.max(c);
                }
                d
            }
        }
    }
}

/// How far outside [`Fractal::mandelbulb_radius`] the Mandelbulb's estimate is
/// taken where it is above the distance to the ball (inside that ball, as it
/// is); beyond, the distance to the ball (which the estimate passes far away).
const MANDELBULB_TRUSTED: f32 = 0.5;

/// A power-`power` Mandelbulb distance estimate with `iterations` orbit steps.
pub fn mandelbulb(power: u32, iterations: u32) -> Sdf {
    let f = Fractal::Mandelbulb { power, iterations };
    if let Err(e) = f.validate() {
        return Sdf::invalid(e);
    }
    let bounds = Aabb::centered(Vec3::splat(Fractal::mandelbulb_radius(power)));
    Sdf::from_node(Node::Fractal(f), Dim::D3, Exactness::Estimate, 1.0, bounds)
}

/// A Menger sponge filling [−1, 1]³ with `iterations` levels.
pub fn menger(iterations: u32) -> Sdf {
    let f = Fractal::Menger { iterations };
    if let Err(e) = f.validate() {
        return Sdf::invalid(e);
    }
    Sdf::from_node(Node::Fractal(f), Dim::D3, Exactness::Bound, 1.0, Aabb::centered(Vec3::ONE))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fractal_out_of_its_ranges_evaluates_as_the_nearest_in_them() {
        // (built directly: the constructors refuse these numbers)
        let p = V3 { x: 0.3f32, y: 0.2, z: -0.4 };
        let eval = |f: Fractal| f.eval(p);
        let bulb = |power, iterations| Fractal::Mandelbulb { power, iterations };
        assert_eq!(eval(bulb(0, u32::MAX)), eval(bulb(2, 32)));
        assert_eq!(eval(bulb(99, 0)), eval(bulb(16, 1)));
        assert_eq!(eval(Fractal::Menger { iterations: u32::MAX }), eval(Fractal::Menger { iterations: 8 }));
        assert_eq!(eval(Fractal::Menger { iterations: 0 }), eval(Fractal::Menger { iterations: 1 }));
    }

    #[test]
    fn the_mandelbulbs_ball_holds_its_surface_and_far_off_its_estimate_does_not_overshoot() {
        // seeded points (an LCG: the field crate has no generator of its own),
        // for every power and a few iteration counts
        let mut state = 0x5eed_b01bu64;
        let mut unit = move || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        for power in Fractal::MANDELBULB_POWER {
            let radius = Fractal::mandelbulb_radius(power);
            for iterations in [1, 4, 8] {
                let f = Fractal::Mandelbulb { power, iterations };
                let mut surface = Vec::new();
                for _ in 0..6000 {
                    // over [−2.5, 2.5]³
                    let p = V3 { x: unit() * 5.0 - 2.5, y: unit() * 5.0 - 2.5, z: unit() * 5.0 - 2.5 };
                    let (d, r) = (f.eval(p), p.length());
                    // outside the ball every orbit escapes: the estimate is positive
                    assert!(r <= radius || d > 0.0, "power {power}, {iterations} iterations, at {r}: {d}");
                    if d <= 0.0 {
                        surface.push(p);
                    }
                }
                assert!(!surface.is_empty(), "power {power}, {iterations} iterations: no point of the set sampled");
                // far off, the estimate is no more than the distance to any point
                // of the set (before the cap it was: 5.7 at 6.3 from a power-8 bulb)
                for _ in 0..200 {
                    let dir = V3 { x: unit() - 0.5, y: unit() - 0.5, z: unit() - 0.5 };
                    let at = radius + MANDELBULB_TRUSTED + unit() * 20.0;
                    let p = dir.scale(at / dir.length().max(1e-3));
                    let nearest = surface.iter().map(|q| p.sub(*q).length()).fold(f32::INFINITY, f32::min);
                    let d = f.eval(p);
                    assert!(d <= nearest, "power {power}, {iterations} iterations, at {p:?}: {d} past {nearest}");
                }
            }
        }
        // the ball's radius: 2 for power 2, 2^(1/7) for power 8
        assert_eq!(Fractal::mandelbulb_radius(2), 2.0);
        assert!((Fractal::mandelbulb_radius(8) - 1.104_089_5).abs() < 1e-6);
    }
}

//! The scalar marcher: one ray through any field closure, 2D or 3D, with an
//! optional recorder. Figures, probes and tests use it; renderers use the packet
//! marcher, which follows the same [`RayState`] rule.
//!
//! Rejected: the packet marcher with one ray (a block's copies and lane bookkeeping
//! for one point a step, and no recorder).

use crate::settings::MarchSettings;
use crate::state::{RayState, Step};
use crate::trace::{Recorder, Sample, Trace};
use glam::{Vec2, Vec3};
use std::ops::{Add, Mul};

/// A point type a ray can move through (`Vec2` for figures, `Vec3` for scenes).
pub trait Point: Copy + Add<Output = Self> + Mul<f32, Output = Self> {
    /// The squared length, as a vector.
    fn length_squared(self) -> f32;
}
impl Point for Vec2 {
    #[inline]
    fn length_squared(self) -> f32 {
        Vec2::length_squared(self)
    }
}
impl Point for Vec3 {
    #[inline]
    fn length_squared(self) -> f32 {
        Vec3::length_squared(self)
    }
}

/// A ray: origin, unit direction, and the segment `[t_min, t_max]` to search.
///
/// The direction must have length 1: a march's steps are distances along it, so a
/// longer one would step past surfaces. [`Ray::new`] normalizes it; a ray built
/// field by field is the caller's to keep unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray<P> {
    /// Origin.
    pub origin: P,
    /// Unit direction.
    pub dir: P,
    /// Start of the search.
    pub t_min: f32,
    /// End of the search (further limited by the settings' max distance).
    pub t_max: f32,
}

impl<P: Point> Ray<P> {
    /// A ray searched from 0 to the settings' max distance, its direction
    /// normalized (one of length 1 already, to a few ulps, is kept bit for bit;
    /// a zero or non-finite one is kept as given, and marches nowhere).
    pub fn new(origin: P, dir: P) -> Self {
        let l2 = dir.length_squared();
        let dir = if (l2 - 1.0).abs() > 1e-6 && l2 > 0.0 && l2.is_finite() { dir * (1.0 / l2.sqrt()) } else { dir };
        Ray { origin, dir, t_min: 0.0, t_max: f32::INFINITY }
    }

    /// The point at distance `t`.
    #[inline(always)]
    pub fn at(&self, t: f32) -> P {
        self.origin + self.dir * t
    }
}

/// March one ray through `field` (whose Lipschitz bound is `lipschitz`), giving
/// every sample to `rec`. Always terminates within `settings.max_steps` samples
/// (at most [`crate::MAX_STEPS_LIMIT`]), whatever the settings; it does not
/// validate them otherwise: call [`MarchSettings::validate`] first to reject a
/// NaN epsilon or a relaxation outside [1, 2). A ray that starts inside a surface
/// (d < ε at its first sample) is a hit at its start.
pub fn march<P: Point>(
    field: &mut impl FnMut(P) -> f32,
    lipschitz: f32,
    ray: &Ray<P>,
    settings: &MarchSettings,
    rec: &mut impl Recorder<P>,
) -> Trace {
    let settings = &settings.bounded();
    let inv_l = crate::settings::inv_lipschitz(lipschitz);
    let mut st = RayState::new(ray.t_min, ray.t_max, settings);
    let mut last_d = f32::INFINITY;
    loop {
        // stop when out of range or out of steps
        if let Some(outcome) = st.limit(settings) {
            return st.finish(outcome, last_d);
        }
        // sample the field at the current point
        let t = st.t;
        let point = ray.at(t);
        let d = field(point);
        last_d = d;
        match st.advance(d, inv_l, settings) {
            Step::Advance(step) => rec.record(Sample { t, point, distance: d, step }),
            Step::Done(outcome) => {
                rec.record(Sample { t, point, distance: d, step: 0.0 });
                return st.finish(outcome, d);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_made_with_a_long_direction_still_hits_the_near_side() {
        // the unit sphere seen from z = -4: the hit is at t = 3 whatever the length
        // of the direction given (a three-unit one stepped through the sphere)
        let mut sphere = |p: Vec3| p.length() - 1.0;
        for dir in [Vec3::Z, Vec3::Z * 3.0, Vec3::Z * 0.25] {
            let ray = Ray::new(Vec3::new(0.0, 0.0, -4.0), dir);
            assert_eq!(ray.dir, Vec3::Z);
            let t = march(&mut sphere, 1.0, &ray, &MarchSettings::default(), &mut ());
            assert_eq!(t.outcome, crate::Outcome::Hit);
            assert!((t.t - 3.0).abs() < 1e-3, "{dir}: t = {}", t.t);
        }
        // a unit direction is kept bit for bit
        let d = Vec3::new(0.3, -0.4, 0.1).normalize();
        assert_eq!(Ray::new(Vec3::ZERO, d).dir, d);
        // a zero direction is kept, and the march still ends (t grows, the point
        // does not move, so it runs out of range)
        let ray = Ray::new(Vec3::new(0.0, 0.0, -4.0), Vec3::ZERO);
        assert_eq!(ray.dir, Vec3::ZERO);
        let t = march(&mut sphere, 1.0, &ray, &MarchSettings::default(), &mut ());
        assert_eq!(t.outcome, crate::Outcome::MissMaxDistance);
    }
}

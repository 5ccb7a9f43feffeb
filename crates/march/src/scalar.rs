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
pub trait Point: Copy + Add<Output = Self> + Mul<f32, Output = Self> {}
impl Point for Vec2 {}
impl Point for Vec3 {}

/// A ray: origin, unit direction, and the segment `[t_min, t_max]` to search.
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
    /// A ray searched from 0 to the settings' max distance.
    pub fn new(origin: P, dir: P) -> Self {
        Ray { origin, dir, t_min: 0.0, t_max: f32::INFINITY }
    }

    /// The point at distance `t`.
    #[inline(always)]
    pub fn at(&self, t: f32) -> P {
        self.origin + self.dir * t
    }
}

/// March one ray through `field` (whose Lipschitz bound is `lipschitz`), giving
/// every sample to `rec`. Always terminates within `settings.max_steps` samples.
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

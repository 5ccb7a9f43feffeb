//! [`RayState`]: one ray's march as a state machine, shared by every marcher.
//!
//! The scalar marcher (one ray, any point type, with a recorder) and the packet
//! marcher (many rays through the batch evaluator) both drive this one update
//! rule, so they cannot disagree about a step, a stop condition or the
//! over-relaxation fallback. Rejected: one loop per marcher and method (six
//! near-copies of the same arithmetic).

use crate::settings::{MarchSettings, Method};
use crate::trace::{Outcome, Trace};

/// The state of one ray between samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayState {
    /// Where the next sample is taken.
    pub t: f32,
    /// The far end of this ray's search (at most the settings' max distance).
    pub t_max: f32,
    /// Samples evaluated so far.
    pub steps: u32,
    /// Current relaxation factor (drops to 1 after a failed relaxed step, back
    /// to the method's ω once the field grows again).
    omega: f32,
    /// Last sample whose safe sphere was trusted, its radius and the step taken.
    last_t: f32,
    last_r: f32,
    last_step: f32,
}

/// What one sample did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// Moved on by this much (negative: stepped back after a failed relaxed step).
    Advance(f32),
    /// The march ended.
    Done(Outcome),
}

impl RayState {
    /// A ray starting at `t_min`, searching up to `t_max` (clamped to the settings).
    pub fn new(t_min: f32, t_max: f32, s: &MarchSettings) -> RayState {
        let omega = match s.method {
            Method::Relaxed { omega } => omega,
            _ => 1.0,
        };
        RayState {
            t: t_min.max(0.0),
            t_max: t_max.min(s.max_distance),
            steps: 0,
            omega,
            last_t: t_min.max(0.0),
            last_r: 0.0,
            last_step: 0.0,
        }
    }

    /// Before sampling: the stop condition that already holds, if any.
    #[inline]
    pub fn limit(&self, s: &MarchSettings) -> Option<Outcome> {
        if self.t > self.t_max {
            Some(Outcome::MissMaxDistance)
        } else if self.steps >= s.max_steps {
            Some(Outcome::MissMaxSteps)
        } else {
            None
        }
    }

    /// Take the sample `d` (the field value at `t`), divided by the Lipschitz bound.
    #[inline]
    pub fn advance(&mut self, d: f32, inv_lipschitz: f32, s: &MarchSettings) -> Step {
        self.steps += 1;
        // the safe distance: no surface is closer than d / L
        let r = d * inv_lipschitz;
        match s.method {
            Method::Fixed { step } => {
                // the naive baseline: a hit only if a sample lands near or inside the surface
                if r < s.hit_epsilon {
                    return Step::Done(Outcome::Hit);
                }
                self.t += step;
                Step::Advance(step)
            }
            Method::Sphere | Method::Relaxed { .. } => {
                // over-relaxation check: the previous sphere and this one must overlap,
                // otherwise the relaxed step may have jumped over a surface; and a step
                // that landed inside (r < 0) did cross one (the spheres of a head-on
                // approach to a flat face only touch: |r| + last_r == last_step)
                let crossed = r < 0.0 && self.last_step > 0.0;
                if self.omega > 1.0 && self.steps > 1 && (crossed || r.abs() + self.last_r < self.last_step) {
                    let back = self.last_t + self.last_r * s.step_scale;
                    let delta = back - self.t;
                    self.t = back;
                    self.omega = 1.0;
                    return Step::Advance(delta);
                }
                if r < s.hit_epsilon {
                    return Step::Done(Outcome::Hit);
                }
                // back in open space (the field grows again after a fallback): relax again
                if let Method::Relaxed { omega } = s.method
                    && self.omega == 1.0
                    && self.steps > 1
                    && r > self.last_r
                {
                    self.omega = omega;
                }
                // advance by the safe distance (times ω while relaxing); a relaxed step
                // that would leave the segment is not checked by a next sample, so
                // it falls back to the plain, safe step (segments resume from there)
                let relaxed = r * self.omega * s.step_scale;
                let step = if self.t + relaxed > self.t_max { r * s.step_scale } else { relaxed };
                self.last_t = self.t;
                self.last_r = r;
                self.last_step = step;
                self.t += step;
                Step::Advance(step)
            }
        }
    }

    /// The summary of a finished march.
    pub fn finish(&self, outcome: Outcome, distance: f32) -> Trace {
        Trace { outcome, t: self.t, steps: self.steps, evals: self.steps, distance }
    }
}

//! The packet marcher: many rays advanced together through the batch evaluator.
//!
//! Rays live in the lanes of one evaluator block, with their state in
//! structure-of-arrays form. Each round computes every lane's sample point
//! straight into the evaluator's input registers, runs the tape once for the
//! block, and advances all lanes with one vectorized update (the same arithmetic
//! as [`RayState`], which the scalar marcher uses; a test checks both give
//! identical traces). A lane whose ray finishes is refilled from the queue of
//! rays not yet started, so blocks stay full while work remains; once the queue
//! is empty the live lanes are kept contiguous and the block runs only as wide as
//! they need (in steps of 16 lanes).
//!
//! Rejected: gathering active rays into fresh arrays every round, and a scalar
//! per-lane update through [`RayState`] — measured, either bookkeeping cost more
//! than evaluating the field.
//!
//! [`RayState`]: crate::RayState

// lane loops index several structure-of-arrays fields by the same lane number
#![allow(clippy::needless_range_loop)]

use crate::lanes::F;
use crate::scalar::Ray;
use crate::settings::{MarchSettings, Method};
use crate::trace::{Outcome, Trace};
use glam::Vec3;
use sdfray_field::{BatchEval, LANES, Tape, multiversion};

/// Marches packets of rays through one tape; reuse one per thread.
#[derive(Debug)]
pub struct PacketMarcher<'t> {
    eval: BatchEval<'t>,
}

lanes! {
    /// The rays in the block's lanes, structure of arrays.
    struct Lanes {
        f32: [ox, oy, oz, dx, dy, dz, t, t_max, omega, last_t, last_r, last_step],
        u32: [
            steps,
            /// Steps spent before this march (evaluations = steps − steps0).
            steps0,
            ray,
            /// 0 = marching, else the outcome code of the finished lane.
            done,
        ],
    }
}

/// Whether a march's last step may cross the rays' ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    /// It may: the samples are those of one march over the whole range.
    Overshoot,
    /// It may not: it stops at the end (the tape is trusted only up to there).
    Clamp,
}

const HIT: u32 = 1;
const MISS_DISTANCE: u32 = 2;
const MISS_STEPS: u32 = 3;

impl<'t> PacketMarcher<'t> {
    /// A marcher for `tape`.
    pub fn new(tape: &'t Tape) -> Self {
        PacketMarcher { eval: BatchEval::new(tape) }
    }

    /// The batch evaluator (for shading work on the same tape).
    pub fn evaluator(&mut self) -> &mut BatchEval<'t> {
        &mut self.eval
    }

    /// March every ray; `out[i]` receives ray `i`'s trace.
    ///
    /// # Panics
    /// If `out` and `rays` differ in length.
    pub fn march(&mut self, rays: &[Ray<Vec3>], lipschitz: f32, s: &MarchSettings, out: &mut [Trace]) {
        self.march_resume(rays, None, lipschitz, s, out, End::Overshoot);
    }

    /// March every ray, ray `i` having already spent `steps[i]` of its step budget
    /// (a march continued across depth segments); `out[i].steps` counts all of them.
    /// With [`End::Clamp`], no step by the field crosses a ray's end: a step that
    /// would stops there, and the ray misses at exactly `t_max` (for a tape trusted
    /// only up to it; a later march resumes there). Fixed steps keep their length:
    /// where they land does not depend on the field.
    ///
    /// # Panics
    /// If `out`, `rays` and `steps` differ in length.
    pub fn march_resume(
        &mut self,
        rays: &[Ray<Vec3>],
        steps: Option<&[u32]>,
        lipschitz: f32,
        s: &MarchSettings,
        out: &mut [Trace],
        end: End,
    ) {
        assert_eq!(rays.len(), out.len(), "one trace per ray");
        assert!(steps.is_none_or(|v| v.len() == rays.len()), "one step count per ray");
        let s = &s.bounded();
        let inv_l = crate::settings::inv_lipschitz(lipschitz);
        let omega0 = match s.method {
            Method::Relaxed { omega } => omega,
            _ => 1.0,
        };
        let mut ln = Lanes::take();
        let mut next = 0usize;
        loop {
            // refill free lanes from the queue (rays that start past their range finish at once)
            while ln.n < LANES && next < rays.len() {
                let r = &rays[next];
                let (t0, t1) = (r.t_min.max(0.0), r.t_max.min(s.max_distance));
                let steps0 = steps.map_or(0, |v| v[next]);
                if t0 > t1 || steps0 >= s.max_steps {
                    let outcome = if t0 > t1 { Outcome::MissMaxDistance } else { Outcome::MissMaxSteps };
                    out[next] = Trace { outcome, t: t0, steps: steps0, evals: 0, distance: f32::INFINITY };
                } else {
                    let l = ln.n;
                    (ln.ox[l], ln.oy[l], ln.oz[l]) = (r.origin.x, r.origin.y, r.origin.z);
                    (ln.dx[l], ln.dy[l], ln.dz[l]) = (r.dir.x, r.dir.y, r.dir.z);
                    (ln.t[l], ln.t_max[l], ln.omega[l]) = (t0, t1, omega0);
                    (ln.last_t[l], ln.last_r[l], ln.last_step[l]) = (t0, 0.0, 0.0);
                    (ln.steps[l], ln.ray[l], ln.done[l]) = (steps0, next as u32, 0);
                    ln.steps0[l] = steps0;
                    ln.n += 1;
                }
                next += 1;
            }
            if ln.n == 0 {
                break;
            }
            let n = ln.n;
            let w = n.div_ceil(16) * 16;
            // every lane's sample point, straight into the evaluator's inputs
            {
                let (xs, ys, zs) = self.eval.block_inputs();
                sample_points!(ln, xs, ys, zs, w);
            }
            // evaluate the block once
            let ds = self.eval.run_block(w);
            // advance all lanes at once (the RayState rule, vectorized)
            let any_done = match end {
                End::Overshoot => advance_mv(&mut ln, ds, inv_l, s, w),
                End::Clamp => advance_clamped_mv(&mut ln, ds, inv_l, s, w),
            };
            if !any_done {
                continue;
            }
            // retire finished lanes by moving the last live lane in (highest first:
            // the finished lanes above l are gone, so the last lane is live)
            for l in crate::lanes::descending(crate::lanes::mask_mv(&ln.done, n)) {
                let outcome = match ln.done[l] {
                    HIT => Outcome::Hit,
                    MISS_DISTANCE => Outcome::MissMaxDistance,
                    _ => Outcome::MissMaxSteps,
                };
                out[ln.ray[l] as usize] = Trace {
                    outcome,
                    t: ln.t[l],
                    steps: ln.steps[l],
                    evals: ln.steps[l] - ln.steps0[l],
                    distance: ds[l],
                };
                let last = ln.n - 1;
                ln.copy_lane(l, last);
                ln.n -= 1;
            }
        }
        Lanes::give(ln);
    }
}

multiversion!(fn advance_mv(ln: &mut Lanes, ds: &F, inv_l: f32, s: &MarchSettings, w: usize) -> bool => advance_lanes::<false>);
multiversion!(fn advance_clamped_mv(ln: &mut Lanes, ds: &F, inv_l: f32, s: &MarchSettings, w: usize) -> bool => advance_lanes::<true>);

/// Advance every lane by its sample (branch-free, so it vectorizes); returns
/// whether any live lane finished. With `CLAMP`, no step goes past `t_max`, and
/// reaching it is a miss (a separate copy: the plain march pays nothing for it).
#[inline(always)]
fn advance_lanes<const CLAMP: bool>(ln: &mut Lanes, ds: &F, inv_l: f32, s: &MarchSettings, w: usize) -> bool {
    let w = w.min(LANES);
    let omega0 = match s.method {
        Method::Relaxed { omega } => omega,
        _ => 1.0,
    };
    let (eps, scale, max_steps) = (s.hit_epsilon, s.step_scale, s.max_steps);
    match s.method {
        Method::Fixed { step } => {
            for l in 0..w {
                // the naive baseline: a hit only if a sample lands near or inside
                let hit = ds[l] * inv_l < eps;
                ln.steps[l] = ln.steps[l].wrapping_add(1);
                ln.t[l] = if hit { ln.t[l] } else { ln.t[l] + step };
            }
        }
        Method::Sphere | Method::Relaxed { .. } => {
            for l in 0..w {
                // the safe distance: no surface is closer than d / L
                let r = ds[l] * inv_l;
                // relaxed steps must keep consecutive safe spheres overlapping and must
                // not land inside (a crossed surface), as in RayState
                let crossed = (r < 0.0) & (ln.last_step[l] > 0.0);
                let fail =
                    (ln.omega[l] > 1.0) & (ln.steps[l] > 0) & (crossed | (r.abs() + ln.last_r[l] < ln.last_step[l]));
                let hit = !fail & (r < eps);
                let keep = !fail & !hit;
                let t = ln.t[l];
                // back in open space (the field grows again after a fallback): relax again
                let reopen =
                    !fail & !hit & (omega0 > 1.0) & (ln.omega[l] == 1.0) & (ln.steps[l] > 0) & (r > ln.last_r[l]);
                ln.omega[l] = if reopen { omega0 } else { ln.omega[l] };
                // a relaxed step leaving the segment falls back to the plain one
                let relaxed = r * ln.omega[l] * scale;
                let step = if t + relaxed > ln.t_max[l] { r * scale } else { relaxed };
                // on a failed relaxed step, go back to the last safe sphere's edge
                let new_t = if fail { ln.last_t[l] + ln.last_r[l] * scale } else { t + step };
                ln.last_t[l] = if keep { t } else { ln.last_t[l] };
                ln.last_r[l] = if keep { r } else { ln.last_r[l] };
                ln.last_step[l] = if keep { step } else { ln.last_step[l] };
                ln.omega[l] = if fail { 1.0 } else { ln.omega[l] };
                ln.steps[l] = ln.steps[l].wrapping_add(1);
                let new_t = if CLAMP { new_t.min(ln.t_max[l]) } else { new_t };
                ln.t[l] = if hit { t } else { new_t };
                ln.done[l] = if hit { HIT } else { 0 };
            }
        }
    }
    if let Method::Fixed { .. } = s.method {
        for l in 0..w {
            ln.done[l] = if ds[l] * inv_l < eps { HIT } else { 0 };
        }
    }
    // the range and step limits, in the order RayState checks them (arithmetic
    // instead of an if-chain, so that this loop vectorizes too)
    let n = ln.n;
    let mut any = 0u32;
    for l in 0..w {
        let hit = (ln.done[l] != 0) as u32;
        let far = if CLAMP { ln.t[l] >= ln.t_max[l] } else { ln.t[l] > ln.t_max[l] } as u32;
        let out = (ln.steps[l] >= max_steps) as u32;
        let code = hit * HIT + (1 - hit) * (far * MISS_DISTANCE + (1 - far) * out * MISS_STEPS);
        ln.done[l] = code;
        any |= code * ((l < n) as u32);
    }
    any != 0
}

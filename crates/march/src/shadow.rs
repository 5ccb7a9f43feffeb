//! Shadow rays in packets: hard shadows and Quilez's soft-shadow penumbra
//! estimate, marched through the batch evaluator.
//!
//! A shadow ray walks from a surface toward a light by the safe distance and
//! ends dark when it comes within ε of a surface. Soft shadows also track, at
//! every sample, how closely the ray passes the field relative to how far it
//! has come (Quilez's improved estimate, from the closest approach between two
//! consecutive safe spheres); the smallest such ratio, scaled by the penumbra
//! sharpness `k`, is how much of the light stays visible.
//!
//! As in the packet marcher, rays live in structure-of-arrays lanes of one
//! evaluator block, each round writes the sample points straight into the
//! evaluator's inputs, the update is branch-free so it vectorizes, and finished
//! lanes are refilled from the queue. A march can stop at a fraction of every
//! ray's range and resume later from [`ShadowState`] with another tape (the
//! renderer's pruned depth segments), or jump a stretch proved clear
//! ([`ShadowState::skip_to`]). Rejected: a per-lane update through an
//! index list into the bundle's state (measured: the gathers, scatters and
//! bounds checks cost more than evaluating a 100-instruction tape).

// lane loops index several structure-of-arrays fields by the same lane number
#![allow(clippy::needless_range_loop)]

use crate::lanes::F;
use crate::packet::End;
use glam::Vec3;
use sdfray_field::{BatchEval, LANES, multiversion};

/// How a shadow ray darkens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Penumbra {
    /// Lit or not: dark once a sample comes within ε of a surface.
    Hard,
    /// Quilez's penumbra estimate with sharpness `k` (2 very soft, 32 nearly hard).
    Soft {
        /// Sharpness.
        k: f32,
    },
}

/// What every shadow ray of a march shares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowSettings {
    /// Hard or soft.
    pub penumbra: Penumbra,
    /// Most samples per ray.
    pub max_steps: u32,
    /// Closer than this to a surface (in safe distance) is dark.
    pub eps: f32,
}

/// One shadow ray: from `origin` (already off the surface) along `dir` to `t_end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowRay {
    /// Start.
    pub origin: Vec3,
    /// Unit direction toward the light.
    pub dir: Vec3,
    /// Where the ray ends (the light, or the maximum distance).
    pub t_end: f32,
}

/// A shadow ray's state between samples: where it is and what it has seen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowState {
    /// Where the next sample is taken.
    pub t: f32,
    /// The previous sample's safe distance (`1e20` before the first, and after a
    /// [`skip_to`](Self::skip_to)).
    pub ph: f32,
    /// The visible fraction so far: 1 lit, 0 dark (and ended).
    pub res: f32,
    /// Samples taken.
    pub steps: u32,
}

impl ShadowState {
    /// A ray before its first sample.
    pub const START: ShadowState = ShadowState { t: 0.0, ph: 1e20, res: 1.0, steps: 0 };

    /// Whether the ray's march is over: dark, past its end, or out of steps.
    #[inline]
    pub fn ended(&self, ray: &ShadowRay, s: &ShadowSettings) -> bool {
        self.res == 0.0 || self.t >= ray.t_end || self.steps >= s.max_steps
    }

    /// Jump over a stretch where, by a proof of the caller's (an interval bound),
    /// no sample could end the ray or lower its estimate: a ray still marching and
    /// short of the fraction `at` of its range moves there, and its next sample
    /// starts the closest-approach estimate afresh (no previous safe sphere).
    #[inline]
    pub fn skip_to(&mut self, ray: &ShadowRay, s: &ShadowSettings, at: f32) {
        let t = at * ray.t_end;
        if !self.ended(ray, s) && self.t < t {
            (self.t, self.ph) = (t, ShadowState::START.ph);
        }
    }

    /// The light factor (1 lit, 0 dark): soft penumbras are smoothstepped.
    #[inline]
    pub fn light(&self, s: &ShadowSettings) -> f32 {
        match s.penumbra {
            Penumbra::Hard => self.res,
            Penumbra::Soft { .. } => {
                let c = self.res.clamp(0.0, 1.0);
                c * c * (3.0 - 2.0 * c)
            }
        }
    }
}

lanes! {
    /// The rays in the block's lanes, structure of arrays.
    struct Lanes {
        f32: [ox, oy, oz, dx, dy, dz, t, ph, res, t_stop, t_end],
        u32: [
            steps,
            ray,
            /// Nonzero once the lane's march is over (ended or stopped).
            done,
        ],
    }
}

/// Where a march pauses, as a fraction of every ray's range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pause {
    /// The fraction (1 or more: the rays' ends).
    pub at: f32,
    /// Whether a step may cross the pause ([`End::Clamp`]: one that would ends
    /// there, and the next march takes its sample at the pause, for a tape
    /// trusted only up to it).
    pub end: End,
}

impl Pause {
    /// March to the rays' ends.
    pub const END: Pause = Pause { at: 1.0, end: End::Overshoot };
}

/// March the rays `which` (distinct indices into `rays` and `state`) with `eval`
/// until each has ended or reached the `pause`; their states are updated in
/// place. Each sample is divided by `lipschitz`, the field's bound (as in
/// [`crate::march`]). Returns the samples taken. Lanes past the live ones are evaluated and
/// advanced with the block, as in the packet marcher, but never read back.
///
/// # Panics
/// If `rays` and `state` differ in length or an index is out of range.
pub fn march_shadows(
    eval: &mut BatchEval<'_>,
    rays: &[ShadowRay],
    state: &mut [ShadowState],
    which: &[u32],
    pause: Pause,
    lipschitz: f32,
    s: &ShadowSettings,
) -> u64 {
    assert_eq!(rays.len(), state.len(), "one state per shadow ray");
    // (bounded whatever a caller passes: see `MarchSettings::bounded`)
    let s = &ShadowSettings { max_steps: s.max_steps.min(crate::MAX_STEPS_LIMIT), ..*s };
    let inv_lipschitz = crate::settings::inv_lipschitz(lipschitz);
    let mut ln = Lanes::take();
    let mut evals = 0u64;
    let mut next = 0usize;
    loop {
        // refill free lanes from the queue (rays already over or past the stop are skipped)
        while ln.n < LANES && next < which.len() {
            let i = which[next] as usize;
            next += 1;
            let (r, st) = (&rays[i], &state[i]);
            let t_stop = if pause.at >= 1.0 { f32::INFINITY } else { pause.at * r.t_end };
            if st.ended(r, s) || st.t >= t_stop {
                continue;
            }
            let l = ln.n;
            (ln.ox[l], ln.oy[l], ln.oz[l]) = (r.origin.x, r.origin.y, r.origin.z);
            (ln.dx[l], ln.dy[l], ln.dz[l]) = (r.dir.x, r.dir.y, r.dir.z);
            (ln.t[l], ln.ph[l], ln.res[l], ln.steps[l]) = (st.t, st.ph, st.res, st.steps);
            (ln.t_stop[l], ln.t_end[l], ln.ray[l], ln.done[l]) = (t_stop, r.t_end, i as u32, 0);
            ln.n += 1;
        }
        if ln.n == 0 {
            break;
        }
        let n = ln.n;
        let w = n.div_ceil(16) * 16;
        // every lane's sample point, straight into the evaluator's inputs
        {
            let (xs, ys, zs) = eval.block_inputs();
            sample_points!(ln, xs, ys, zs, w);
        }
        let ds = eval.run_block(w);
        evals += n as u64;
        // take every lane's sample at once
        let any = if pause.end == End::Clamp {
            advance_clamped_mv(&mut ln, ds, inv_lipschitz, s, w)
        } else {
            advance_mv(&mut ln, ds, inv_lipschitz, s, w)
        };
        if !any {
            continue;
        }
        // retire finished lanes by moving the last live lane in (highest first)
        for l in crate::lanes::descending(crate::lanes::mask_mv(&ln.done, n)) {
            state[ln.ray[l] as usize] = ShadowState { t: ln.t[l], ph: ln.ph[l], res: ln.res[l], steps: ln.steps[l] };
            let last = ln.n - 1;
            ln.copy_lane(l, last);
            ln.n -= 1;
        }
    }
    Lanes::give(ln);
    evals
}

multiversion!(fn advance_mv(ln: &mut Lanes, ds: &F, inv_l: f32, s: &ShadowSettings, w: usize) -> bool => advance_lanes::<false>);
multiversion!(fn advance_clamped_mv(ln: &mut Lanes, ds: &F, inv_l: f32, s: &ShadowSettings, w: usize) -> bool => advance_lanes::<true>);

/// Take every lane's sample (branch-free, so it vectorizes); returns whether any
/// live lane finished. With `CLAMP`, no step goes past the stop (a separate copy:
/// the plain march pays nothing for it).
#[inline(always)]
fn advance_lanes<const CLAMP: bool>(ln: &mut Lanes, ds: &F, inv_l: f32, s: &ShadowSettings, w: usize) -> bool {
    let w = w.min(LANES);
    let (eps, max_steps) = (s.eps, s.max_steps);
    match s.penumbra {
        Penumbra::Hard => {
            for l in 0..w {
                // the safe distance: no surface is closer than d / L
                let h = ds[l] * inv_l;
                ln.res[l] = if h < eps { 0.0 } else { ln.res[l] };
                // advance by the safe distance, never stalling (nor past a clamped stop)
                let t1 = ln.t[l] + h.max(eps);
                ln.t[l] = if CLAMP { t1.min(ln.t_stop[l]) } else { t1 };
                ln.steps[l] = ln.steps[l].wrapping_add(1);
            }
        }
        Penumbra::Soft { k } => {
            for l in 0..w {
                let h = ds[l] * inv_l;
                // the closest approach between this safe sphere and the previous one;
                // y is capped at the step (ph): past it the spheres' intersection lies
                // behind the previous sample, and uncapped (h ≥ 2·ph, which fields that
                // are estimates produce as the ray leaves them) d would collapse to 0
                // and wrongly shadow the point
                let ph = ln.ph[l];
                let y = if ph < 1e19 { (h * h / (2.0 * ph)).min(ph) } else { 0.0 };
                let d = (h * h - y * y).max(0.0).sqrt();
                // the smallest approach-to-distance ratio so far; dark once it vanishes
                let r = ln.res[l].min(k * d / (ln.t[l] - y).max(1e-4));
                ln.res[l] = if (r < 1e-3) | (h < eps) { 0.0 } else { r };
                // advance by the safe distance, never stalling (nor past a clamped
                // stop: then the step taken is the safe sphere the next sample sees)
                let (t0, t1) = (ln.t[l], ln.t[l] + h.max(eps));
                let clamped = CLAMP && t1 > ln.t_stop[l];
                ln.t[l] = if clamped { ln.t_stop[l] } else { t1 };
                ln.ph[l] = if clamped { ln.t_stop[l] - t0 } else { h };
                ln.steps[l] = ln.steps[l].wrapping_add(1);
            }
        }
    }
    // over: dark, past the end, out of steps, or past the stop (arithmetic, so it vectorizes)
    let n = ln.n;
    let mut any = 0u32;
    for l in 0..w {
        let over =
            (ln.res[l] == 0.0) | (ln.t[l] >= ln.t_end[l]) | (ln.steps[l] >= max_steps) | (ln.t[l] >= ln.t_stop[l]);
        ln.done[l] = over as u32;
        any |= (over & (l < n)) as u32;
    }
    any != 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use sdfray_field::{plane, sphere};

    /// The plain per-ray loop the packet version must match sample for sample.
    fn reference(f: &mut dyn FnMut(Vec3) -> f32, r: &ShadowRay, s: &ShadowSettings) -> ShadowState {
        let mut st = ShadowState::START;
        while !st.ended(r, s) {
            let h = f(r.origin + r.dir * st.t);
            match s.penumbra {
                Penumbra::Hard => {
                    if h < s.eps {
                        st.res = 0.0;
                    }
                }
                Penumbra::Soft { k } => {
                    let y = if st.ph < 1e19 { (h * h / (2.0 * st.ph)).min(st.ph) } else { 0.0 };
                    let d = (h * h - y * y).max(0.0).sqrt();
                    let res = st.res.min(k * d / (st.t - y).max(1e-4));
                    st.res = if res < 1e-3 || h < s.eps { 0.0 } else { res };
                    st.ph = h;
                }
            }
            st.t += h.max(s.eps);
            st.steps += 1;
        }
        st
    }

    fn scene() -> sdfray_field::Sdf {
        sphere(0.5).translate(Vec3::new(0.0, 1.0, 0.0)).union(&plane(Vec3::Y, 0.0))
    }

    fn rays(n: usize) -> Vec<ShadowRay> {
        // seeded rays from the floor toward a high light, some passing the sphere
        let mut seed = 0x2545_f491u32;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed as f32 / u32::MAX as f32
        };
        (0..n)
            .map(|_| {
                let origin = Vec3::new(4.0 * rnd() - 2.0, 0.01, 4.0 * rnd() - 2.0);
                let light = Vec3::new(0.3 * rnd(), 5.0, 0.3 * rnd());
                ShadowRay { origin, dir: (light - origin).normalize(), t_end: origin.distance(light) }
            })
            .collect()
    }

    #[test]
    fn packets_match_the_per_ray_loop_exactly() {
        let f = scene();
        let tape = f.compile().unwrap();
        let mut eval = BatchEval::new(&tape);
        let rays = rays(700);
        let which: Vec<u32> = (0..rays.len() as u32).collect();
        // a field steeper than 1 (here, as if L = 4) steps by its distance ÷ L
        for (penumbra, l) in [
            (Penumbra::Hard, 1.0),
            (Penumbra::Soft { k: 8.0 }, 1.0),
            (Penumbra::Hard, 4.0),
            (Penumbra::Soft { k: 8.0 }, 4.0),
        ] {
            let inv_l = 1.0 / l;
            let s = ShadowSettings { penumbra, max_steps: 256, eps: 1e-3 };
            let mut state = vec![ShadowState::START; rays.len()];
            march_shadows(&mut eval, &rays, &mut state, &which, Pause::END, l, &s);
            let mut pe = sdfray_field::PointEval::new(&tape);
            let mut dark = 0;
            for (r, st) in rays.iter().zip(&state) {
                let want = reference(&mut |p| pe.eval(p) * inv_l, r, &s);
                assert_eq!(*st, want, "{penumbra:?} 1/L {inv_l} ray {r:?}");
                dark += (st.res < 0.5) as u32;
            }
            // the sphere shadows some of the floor, not all of it
            assert!(dark > 0 && dark < rays.len() as u32, "{penumbra:?} 1/L {inv_l}: {dark} dark");
        }
    }

    #[test]
    fn a_march_stopped_and_resumed_is_the_same_march() {
        let tape = scene().compile().unwrap();
        let mut eval = BatchEval::new(&tape);
        let rays = rays(300);
        let which: Vec<u32> = (0..rays.len() as u32).collect();
        let s = ShadowSettings { penumbra: Penumbra::Soft { k: 16.0 }, max_steps: 64, eps: 1e-3 };
        let mut whole = vec![ShadowState::START; rays.len()];
        let e1 = march_shadows(&mut eval, &rays, &mut whole, &which, Pause::END, 1.0, &s);
        let mut parts = vec![ShadowState::START; rays.len()];
        let mut e2 = 0;
        for stop in [0.1, 0.3, 0.6, 1.0] {
            e2 += march_shadows(&mut eval, &rays, &mut parts, &which, Pause { at: stop, end: End::Overshoot }, 1.0, &s);
            if stop < 1.0 {
                // every ray has ended or passed this stop
                for (r, st) in rays.iter().zip(&parts) {
                    assert!(st.ended(r, &s) || st.t >= stop * r.t_end);
                }
            }
        }
        assert_eq!(whole, parts);
        assert_eq!(e1, e2);
    }

    #[test]
    fn a_clamped_pause_is_never_stepped_past() {
        let tape = scene().compile().unwrap();
        let mut eval = BatchEval::new(&tape);
        let rays = rays(300);
        let which: Vec<u32> = (0..rays.len() as u32).collect();
        for penumbra in [Penumbra::Hard, Penumbra::Soft { k: 16.0 }] {
            let s = ShadowSettings { penumbra, max_steps: 256, eps: 1e-3 };
            let mut whole = vec![ShadowState::START; rays.len()];
            march_shadows(&mut eval, &rays, &mut whole, &which, Pause::END, 1.0, &s);
            let mut parts = vec![ShadowState::START; rays.len()];
            for at in [0.05, 0.2, 0.5, 1.0] {
                let pause = Pause { at, end: if at < 1.0 { End::Clamp } else { End::Overshoot } };
                march_shadows(&mut eval, &rays, &mut parts, &which, pause, 1.0, &s);
                if at < 1.0 {
                    // every ray that goes on stands exactly at the pause
                    for (r, st) in rays.iter().zip(&parts) {
                        let stop = at * r.t_end;
                        assert!(st.t <= stop, "{penumbra:?}: {} past {stop}", st.t);
                        assert!(st.res == 0.0 || st.steps >= s.max_steps || st.t == stop, "{penumbra:?}: {st:?}");
                    }
                }
            }
            // the extra samples at the pauses change the verdict of (almost) no ray,
            // and a soft estimate only by how it is sampled
            let mut differ = 0;
            for (a, b) in whole.iter().zip(&parts) {
                let (la, lb) = (a.light(&s), b.light(&s));
                differ += ((la - lb).abs() > 0.05) as u32;
            }
            assert!(differ * 100 <= rays.len() as u32, "{penumbra:?}: {differ} of {} rays differ", rays.len());
        }
    }

    #[test]
    fn a_skip_moves_only_marching_rays_short_of_it() {
        let s = ShadowSettings { penumbra: Penumbra::Soft { k: 16.0 }, max_steps: 8, eps: 1e-3 };
        let r = ShadowRay { origin: Vec3::ZERO, dir: Vec3::Y, t_end: 10.0 };
        let mid = ShadowState { t: 1.0, ph: 0.5, res: 0.7, steps: 3 };
        let mut st = mid;
        st.skip_to(&r, &s, 0.4);
        // moved to 4 with a fresh estimate, its verdict so far and its steps kept
        assert_eq!(st, ShadowState { t: 4.0, ph: ShadowState::START.ph, ..mid });
        // already past the point, dark, or out of steps: left alone
        for st0 in
            [ShadowState { t: 5.0, ..mid }, ShadowState { res: 0.0, ..mid }, ShadowState { steps: s.max_steps, ..mid }]
        {
            let mut st = st0;
            st.skip_to(&r, &s, 0.4);
            assert_eq!(st, st0);
        }
        // and a skipped march resumes from there
        let tape = scene().compile().unwrap();
        let mut eval = BatchEval::new(&tape);
        let mut state = [st];
        march_shadows(&mut eval, &[r], &mut state, &[0], Pause::END, 1.0, &s);
        assert!(state[0].t > 4.0 && state[0].steps > 3, "{:?}", state[0]);
    }

    #[test]
    fn every_shadow_march_terminates_within_its_step_budget() {
        // a ray grazing inside a huge flat slab would crawl: the budget ends it
        let tape = plane(Vec3::Y, 0.0).compile().unwrap();
        let mut eval = BatchEval::new(&tape);
        let rays = vec![ShadowRay { origin: Vec3::new(0.0, 0.002, 0.0), dir: Vec3::X, t_end: 1e6 }; 3];
        let s = ShadowSettings { penumbra: Penumbra::Hard, max_steps: 10, eps: 1e-3 };
        let mut state = vec![ShadowState::START; 3];
        let evals = march_shadows(&mut eval, &rays, &mut state, &[0, 1, 2], Pause::END, 1.0, &s);
        assert_eq!(evals, 30);
        assert!(state.iter().all(|st| st.steps == 10 && st.res == 1.0));
    }
}

//! Shading a batch of rays: normals, materials, lights with shadows, ambient
//! occlusion, reflections and fog, all through batch evaluation. Each ray comes
//! with its footprint's cone ([`crate::footprint`]), over which patterns are
//! averaged.
//!
//! Work is organised as whole-batch passes rather than per-pixel recursion: all
//! normals of a tile's hits in one batch call, all AO taps in another, every
//! shadow ray of a light marched as one packet, every reflection ray as one
//! packet (a long tape's in groups by direction) shaded by the same function
//! one level deeper. Per-pixel recursion
//! (the shader way) would evaluate one point at a time and lose the SIMD batch.
//!
//! With pruning on, AO taps use the tape pruned to the box of every tap, and a
//! tile's shadow rays toward one light (and its reflection rays) form a
//! [`crate::bundle`]: they march in one packet only up to the bundle's proved
//! clear tail, part by part with tapes exact below the least value the rays
//! need, and jump the clear parts. Their samples move past the shapes those
//! tapes drop, so colours differ slightly from the full march's (by how much is
//! in [`crate::bundle`]; tested on every standard scene).

use crate::bundle::{self, BundleSettings, Cut, Rays};
use crate::footprint::{Beams, Cone, Footprint};
use crate::frame::Stats;
use crate::light::Shadows;
use crate::lighting::{self, Surfaces};
use crate::scene::Compiled;
use glam::Vec3;
use sdfray_field::{Aabb, BatchEval, GradientMethod, Tape};
use sdfray_march::{
    End, PacketMarcher, Pause, Penumbra, Ray, ShadowRay, ShadowSettings, ShadowState, Trace, march_shadows,
};
use std::sync::Arc;

/// Per-thread scratch for shading.
pub(crate) struct Shader<'t> {
    pub marcher: PacketMarcher<'t>,
    pub mat_eval: BatchEval<'t>,
    pub stats: Stats,
    /// The full distance tape, shared, when secondary rays are pruned (`None`: they
    /// use the full tape throughout).
    pub prune: Option<Arc<Tape>>,
}

/// Hits of a batch: position, normal, view direction, ray distance.
struct Hits {
    index: Vec<usize>,
    p: Vec<Vec3>,
    n: Vec<Vec3>,
    dir: Vec<Vec3>,
    t: Vec<f32>,
}

/// Split points into SoA coordinate vectors.
fn soa(points: &[Vec3]) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    (points.iter().map(|p| p.x).collect(), points.iter().map(|p| p.y).collect(), points.iter().map(|p| p.z).collect())
}

/// Evaluate the distance tape at the `n` points of `points`, a block at a time,
/// writing them straight into the evaluator's inputs (no point list, no
/// structure-of-arrays copy).
fn eval_with(eval: &mut BatchEval<'_>, n: usize, points: impl Iterator<Item = Vec3>, stats: &mut Stats) -> Vec<f32> {
    let mut out = vec![0.0; n];
    let mut points = points.take(n);
    for start in (0..n).step_by(sdfray_field::LANES) {
        let w = (n - start).min(sdfray_field::LANES);
        {
            let (xs, ys, zs) = eval.block_inputs();
            for (l, p) in (0..w).zip(&mut points) {
                (xs[l], ys[l], zs[l]) = (p.x, p.y, p.z);
            }
            // padding lanes repeat the last point, so they stay finite
            let (lx, ly, lz) = (xs[w - 1], ys[w - 1], zs[w - 1]);
            xs[w..].fill(lx);
            ys[w..].fill(ly);
            zs[w..].fill(lz);
        }
        out[start..start + w].copy_from_slice(&eval.run_block(w)[..w]);
    }
    stats.evals += n as u64;
    out
}

/// How far the normal turns across the footprint of each reflecting hit of
/// `refl`, measured against the hits of its neighbours on the grid: the normal
/// turned by `|n' − n|` over the rays' separation at the hit, scaled to the
/// hit's cone width. Along each axis of the grid the neighbour is the next
/// pixel's sample, else the previous one's, where it lies on the same mirror (a
/// reflecting hit, its normal within 90°, no farther than a few separations
/// across the surface); the hit takes the more of the two axes' turns, so that
/// a cone stays round by its sharper bend. Zero without a grid, or with no such
/// neighbour. (Squared throughout, one root a hit: this runs for every hit that
/// reflects, a floor's included.)
fn mirror_turns(hits: &Hits, rays: &[Ray<Vec3>], beams: &Beams, reflect: &[f32], refl: &[usize]) -> Vec<f32> {
    let Some(grid) = &beams.grid else { return vec![0.0; refl.len()] };
    let mut hit_of = vec![usize::MAX; rays.len()];
    for (k, &i) in hits.index.iter().enumerate() {
        hit_of[i] = k;
    }
    refl.iter()
        .map(|&i| {
            let (ray, p, n, d, t) = (hits.index[i], hits.p[i], hits.n[i], hits.dir[i], hits.t[i]);
            let slant = n.dot(d).abs().max(0.25);
            // the most turn per separation, squared
            let mut most = 0.0f32;
            let place = grid.place(ray);
            for axis in 0..2 {
                for side in [1, -1] {
                    let Some(r) = grid.neighbour(place, axis, side) else { continue };
                    let j = hit_of[r];
                    if j == usize::MAX || reflect[j] <= 0.0 || n.dot(hits.n[j]) <= 0.0 {
                        continue;
                    }
                    // (the same normal turns by nothing, wherever the neighbour is: a
                    // flat floor's hits end here)
                    let dn2 = (hits.n[j] - n).length_squared();
                    if dn2 == 0.0 {
                        break;
                    }
                    // the rays' separation at this hit's distance, across its ray
                    let q = rays[r].at(t) - p;
                    let apart2 = (q - d * q.dot(d)).length_squared();
                    // (on the same surface, the neighbour's hit is about a separation
                    // away, stretched by the slant: not a surface behind or in front)
                    let chord2 = (hits.p[j] - p).length_squared();
                    if !(apart2 > 0.0 && chord2 * slant * slant <= 16.0 * apart2) {
                        continue;
                    }
                    most = most.max(dn2 / apart2);
                    break;
                }
            }
            // (a unit normal turns by at most 2, a half turn)
            (most.sqrt() * beams.cones[ray].at(t)).min(2.0)
        })
        .collect()
}

/// Normals at many points by the gradient stencil, in one batch.
pub(crate) fn normals(
    eval: &mut BatchEval<'_>,
    points: &[Vec3],
    method: GradientMethod,
    eps: f32,
    stats: &mut Stats,
) -> Vec<Vec3> {
    let stencil = method.stencil();
    // every stencil sample of every point
    let m = stencil.len();
    let d = eval_with(
        eval,
        points.len() * m,
        points.iter().flat_map(|p| stencil.iter().map(move |s| *p + s.0 * eps)),
        stats,
    );
    // weight the samples into gradients and normalize
    points
        .iter()
        .enumerate()
        .map(|(i, _)| {
            let mut g = Vec3::ZERO;
            for (k, (_, w)) in stencil.iter().enumerate() {
                g += *w * d[i * stencil.len() + k];
            }
            g.try_normalize().unwrap_or(Vec3::Y)
        })
        .collect()
}

/// March the pieces `seg` of the rays `idx` (a depth cell, or a part of a bundle)
/// with `tape`, continuing each ray's trace in `traces` (steps and evaluations
/// add up); with `normals`, the normal at each new hit is taken with the same
/// tape (exact within the piece's margin); with [`End::Clamp`], no step leaves the
/// piece (see [`bundle::Part::clamp`]). Returns the rays that left the piece (their
/// traces end past it, or at its end when clamped, where the next piece resumes).
#[allow(clippy::too_many_arguments)]
pub(crate) fn march_piece(
    tape: &Tape,
    end: End,
    rays: &[Ray<Vec3>],
    idx: &[usize],
    seg: &[Ray<Vec3>],
    lipschitz: f32,
    march: &sdfray_march::MarchSettings,
    traces: &mut [Trace],
    normals_out: Option<(&mut [Vec3], GradientMethod, f32)>,
    stats: &mut Stats,
) -> Vec<usize> {
    let steps0: Vec<u32> = idx.iter().map(|&i| traces[i].steps).collect();
    let mut marcher = PacketMarcher::new(tape);
    let mut tr = vec![Trace::EMPTY; seg.len()];
    marcher.march_resume(seg, Some(&steps0), lipschitz, march, &mut tr, end);
    let (mut hits, mut left) = (Vec::new(), Vec::new());
    for (k, &i) in idx.iter().enumerate() {
        let evals = traces[i].evals + tr[k].evals;
        traces[i] = tr[k];
        traces[i].evals = evals;
        match tr[k].outcome {
            sdfray_march::Outcome::Hit => hits.push(i),
            sdfray_march::Outcome::MissMaxSteps => {}
            // past the piece: the next one resumes there
            sdfray_march::Outcome::MissMaxDistance => left.push(i),
        }
    }
    if let Some((out, method, eps)) = normals_out
        && !hits.is_empty()
    {
        let pts: Vec<Vec3> = hits.iter().map(|&i| rays[i].at(traces[i].t)).collect();
        let ns = normals(marcher.evaluator(), &pts, method, eps, stats);
        for (k, &i) in hits.iter().enumerate() {
            out[i] = ns[k];
        }
    }
    left
}

/// Weights tapes at least this long (scenes of many materials) are pruned to each
/// batch's hits before they run: there most tags settle to a constant weight,
/// mostly 0, and only the few left are evaluated. Shorter ones run whole: the
/// interval pass and the simplification cost about what they would save
/// (callgrind, shaded, one thread: pruning every weights tape took 0.1–0.5% more
/// instructions on the standard scenes whose tapes are 13–35 ops long, and 2.5%
/// fewer on the showcase's 132 ops at 512×512, 1492 → 1455 M, bit for bit).
const PRUNE_WEIGHTS: usize = 64;

/// Material weights at hit points, the hits of `traces` (their field values bound
/// the pruning, see [`hit_cap`]), with the weights-only material tape: each tag that some hit weighs (by its
/// index in the tags, in order) with its weight at every hit; a tag no hit weighs
/// is left out (most batches see one or two of a scene's materials).
///
/// Rejected: one weight row per tag of the scene for every batch, from the whole
/// weights tape. With 10 000 materials that was 10 000 rows per tile and a tape
/// of 250 000 mostly settled selects run at every hit: 4.9 s of a 7.7 s frame at
/// 512×512. Pruning the weights alone to the hits' box kept 99% of it: a union's
/// select reads both its sides, and a tile's box is deep. So it is the distance
/// and weights tape that is pruned, below the cap, where the unions' selects go
/// with the sides their `min`s drop.
fn material_weights(
    c: &Compiled,
    eval: &mut BatchEval<'_>,
    points: &[Vec3],
    traces: &[Trace],
    stats: &mut Stats,
) -> Vec<(usize, Vec<f32>)> {
    let n = points.len();
    if n == 0 {
        return Vec::new();
    }
    stats.evals += n as u64;
    let (xs, ys, zs) = soa(points);
    // the rows of `tape`'s outputs that some hit weighs, as the tags `tags`
    let run = |eval: &mut BatchEval<'_>, tags: &[usize]| -> Vec<(usize, Vec<f32>)> {
        let mut bufs: Vec<Vec<f32>> = vec![vec![0.0; n]; tags.len()];
        {
            let mut slices: Vec<&mut [f32]> = bufs.iter_mut().map(|b| b.as_mut_slice()).collect();
            eval.eval_all(&xs, &ys, &zs, &mut slices);
        }
        tags.iter().copied().zip(bufs).filter(|(_, w)| w.iter().any(|&x| x > 0.0)).collect()
    };
    let ntags = c.materials.tags.len();
    if c.materials.weights.len() < PRUNE_WEIGHTS {
        return run(eval, &(0..ntags).collect::<Vec<_>>());
    }
    // prune to the hits' box below the cap; split the settled tags from the rest
    let t = weights_near(c, points, hit_cap(c, traces));
    let mut rows = Vec::new();
    let mut open = Vec::new();
    for k in 0..ntags {
        // (output 0 is the distance)
        match t.output_constant(1 + k) {
            Some(w) if w > 0.0 => rows.push((k, vec![w; n])),
            Some(_) => {}
            None => open.push(k),
        }
    }
    if !open.is_empty() {
        let outputs: Vec<usize> = open.iter().map(|k| 1 + k).collect();
        let weights = t.with_outputs(&outputs);
        rows.extend(run(&mut BatchEval::new(&weights), &open));
        // (by tag, as the whole tape gives them: the blend sums them in this order)
        rows.sort_unstable_by_key(|r| r.0);
    }
    rows
}

/// The distance-and-weights tape pruned to the box of `points`, exact below `cap`
/// (with room for the rounding of points far from the origin).
fn weights_near(c: &Compiled, points: &[Vec3], cap: f32) -> Arc<Tape> {
    let far = points.iter().fold(0.0f32, |m, p| m.max(p.abs().max_element()));
    pruned_near(&c.materials.tape, points, 0.0, cap + 1e-5 * (1.0 + far) * c.lipschitz)
}

/// A value the field stays below at the hits of `traces` (their last samples'
/// values, with room for the hit points being computed again from `t`): what
/// [`material_weights`] needs. +∞ where a value is not finite.
fn hit_cap(c: &Compiled, traces: &[Trace]) -> f32 {
    let mut top = c.scene.settings.march.hit_epsilon.max(0.0);
    for t in traces.iter().filter(|t| t.outcome.is_hit()) {
        if !t.distance.is_finite() {
            return f32::INFINITY;
        }
        top = top.max(t.distance);
    }
    // (the margin is far below any gap between shapes that pruning could use)
    2.0 * top * c.lipschitz.max(1.0) + 1e-4
}

/// The dominant tag at each point (for the material AOV); `traces` as for
/// [`material_weights`].
pub(crate) fn dominant_tags(
    c: &Compiled,
    eval: &mut BatchEval<'_>,
    points: &[Vec3],
    traces: &[Trace],
    stats: &mut Stats,
) -> Vec<f32> {
    let rows = material_weights(c, eval, points, traces, stats);
    let tags = &c.materials.tags;
    (0..points.len())
        .map(|i| {
            // (the last of equal weights, as over every tag; a tag left out weighs nothing)
            let best = rows.iter().max_by(|a, b| a.1[i].total_cmp(&b.1[i])).map_or(0, |r| r.0);
            tags[best] as f32
        })
        .collect()
}

/// `tape` pruned to the box around `points` grown by `grow`, exact below `cap`
/// (`+∞`: everywhere; see [`IntervalEval::eval_below`]); the tape itself when
/// nothing prunes or the points have no finite box.
fn pruned_near(tape: &Arc<Tape>, points: &[Vec3], grow: f32, cap: f32) -> Arc<Tape> {
    let (lo, hi) = points.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    if !(lo.is_finite() && hi.is_finite()) {
        return tape.clone();
    }
    // rounding of the points computed from these: a relative margin
    let g = Vec3::splat(grow + 1e-5 * (1.0 + lo.abs().max(hi.abs()).max_element()));
    bundle::bound(tape, &Aabb::new(lo - g, hi + g), true, cap).1
}

/// Whether a segment whose field is at least `lo` (times `inv_l`) up to `tb` can
/// change no shadow ray's result: no sample there can end the ray, and none can
/// lower its penumbra estimate below 1 (the estimate's `d` is at least `h/√2`,
/// its denominator at most `tb`).
fn shadow_clear(kind: Shadows, lo: f32, tb: f32, inv_l: f32, eps: f32) -> bool {
    let h = lo * inv_l;
    match kind {
        Shadows::Off => true,
        Shadows::Hard => h >= eps,
        Shadows::Soft { k } => h >= eps && k * h >= std::f32::consts::SQRT_2 * tb.max(1e-4) * 1.001,
    }
}

/// The least field value (in field units, Lipschitz bound `l`) that
/// [`shadow_clear`] passes for a segment whose rays end by `tb`: at or above it, a
/// sample neither ends a shadow ray nor lowers its estimate, so a shadow march
/// needs the field only below it.
fn shadow_cap(kind: Shadows, tb: f32, l: f32, eps: f32) -> f32 {
    let h = match kind {
        Shadows::Off => 0.0,
        Shadows::Hard => eps,
        Shadows::Soft { k } => eps.max(std::f32::consts::SQRT_2 * tb.max(1e-4) * 1.001 / k.max(1e-6)),
    };
    h * l * 1.001
}

/// Soft or hard shadow factor for many rays toward a light (1 = lit, 0 = shadowed),
/// marched in one packet by [`march_shadows`]; with a bundle `cut`, only up to its
/// clear tail (past it, every ray's estimate stands), part by part with the
/// parts' tapes, and jumping its clear parts (a jump takes no step of the budget).
#[allow(clippy::too_many_arguments)]
fn shadow_rays(
    full: &mut BatchEval<'_>,
    cut: Option<&Cut>,
    lipschitz: f32,
    rays: &Rays<'_>,
    kind: Shadows,
    max_steps: u32,
    eps: f32,
    stats: &mut Stats,
) -> Vec<f32> {
    let n = rays.origins.len();
    let penumbra = match kind {
        Shadows::Off => return vec![1.0; n],
        Shadows::Hard => Penumbra::Hard,
        Shadows::Soft { k } => Penumbra::Soft { k },
    };
    let cfg = ShadowSettings { penumbra, max_steps, eps };
    let sr: Vec<ShadowRay> =
        (0..n).map(|i| ShadowRay { origin: rays.origins[i], dir: rays.dirs[i], t_end: rays.t_max[i] }).collect();
    let mut st = vec![ShadowState::START; n];
    stats.secondary_rays += n as u64;
    let all: Vec<u32> = (0..n as u32).collect();
    stats.evals += match cut {
        None => march_shadows(full, &sr, &mut st, &all, Pause::END, lipschitz, &cfg),
        // part by part, in order, each with its tape (exact below the cap)
        Some(c) => c
            .parts
            .iter()
            .map(|p| match &p.tape {
                Some(tape) => march_shadows(&mut BatchEval::new(tape), &sr, &mut st, &all, p.pause(), lipschitz, &cfg),
                // a clear part: no sample there could change a result
                None => {
                    for (r, st) in sr.iter().zip(&mut st) {
                        st.skip_to(r, &cfg, p.end);
                    }
                    0
                }
            })
            .sum(),
    };
    st.iter().map(|s| s.light(&cfg)).collect()
}

/// Ambient occlusion at many hits: 1 = open, 0 = fully occluded.
fn ambient_occlusion(
    eval: &mut BatchEval<'_>,
    ao: &crate::settings::AmbientOcclusion,
    inv_l: f32,
    p: &[Vec3],
    n: &[Vec3],
    stats: &mut Stats,
) -> Vec<f32> {
    let taps = ao.samples as usize;
    // tap distances along the normal, and their weights (falling off with distance)
    let hs: Vec<f32> = (0..taps).map(|i| 0.01 + ao.distance * (i as f32 + 1.0) / taps as f32).collect();
    let ws: Vec<f32> = (0..taps).map(|i| 0.95f32.powi(i as i32)).collect();
    let norm: f32 = hs.iter().zip(&ws).map(|(h, w)| h * w).sum();
    let d =
        eval_with(eval, p.len() * taps, p.iter().zip(n).flat_map(|(p, n)| hs.iter().map(move |h| *p + *n * *h)), stats);
    (0..p.len())
        .map(|i| {
            // how much closer the geometry is than the tap distance, weighted; a
            // tap inside geometry is fully occluded, no more (its negative distance
            // would outweigh the open taps and clamp the whole crease to black)
            let occ: f32 = (0..taps).map(|k| (hs[k] - d[i * taps + k].max(0.0) * inv_l).max(0.0) * ws[k]).sum();
            (1.0 - ao.strength * occ / norm).clamp(0.0, 1.0)
        })
        .collect()
}

/// The bundle cut of reflection rays starting `first` off their surfaces (with
/// `jump`, the rays may jump its clear parts), and each ray's range.
fn reflection_cut(
    full: &Arc<Tape>,
    c: &Compiled,
    rays: &[Ray<Vec3>],
    first: f32,
    jump: bool,
) -> Option<(Cut, Vec<f32>)> {
    let s = &c.scene.settings;
    let inv_l = 1.0 / c.lipschitz.max(1e-6);
    let (origins, dirs): (Vec<Vec3>, Vec<Vec3>) = rays.iter().map(|r| (r.origin, r.dir)).unzip();
    let t_max: Vec<f32> = rays.iter().map(|r| r.t_max.min(s.march.max_distance)).collect();
    let hit_eps = s.march.hit_epsilon;
    let clear = |lo: f32, _| lo * inv_l >= hit_eps * 1.001;
    // a reflection ray needs the field only below the hit threshold (its normals
    // are taken afterwards, with a tape exact around its hits); the cap passes the
    // test, as `BundleSettings::below` asks (rounded up where the product rounds
    // below it)
    let mut cap = hit_eps * c.lipschitz * 1.001;
    for _ in 0..4 {
        if clear(cap, 0.0) {
            break;
        }
        cap = cap.next_up();
    }
    bundle::cut(
        full,
        &Rays { origins: &origins, dirs: &dirs, t_max: &t_max },
        &BundleSettings { first: 4.0 * first, below: &|_| cap, jump },
        &clear,
    )
    .map(|cut| (cut, t_max))
}

impl<'t> Shader<'t> {
    /// Fresh scratch for shading `c`, with the full tape for pruning secondary
    /// rays (`None`: they use the full tape throughout).
    pub fn new(c: &'t Compiled, prune: Option<Arc<Tape>>) -> Self {
        Shader {
            marcher: PacketMarcher::new(&c.tape),
            mat_eval: BatchEval::new(&c.materials.weights),
            stats: Stats::default(),
            prune,
        }
    }

    /// Shade a batch of rays, each with its footprint's cone (for filtering
    /// patterns) and its trace; `depth` counts reflection bounces.
    pub fn shade(
        &mut self,
        c: &'t Compiled,
        rays: &[Ray<Vec3>],
        beams: &Beams,
        traces: &[Trace],
        normals_in: Option<&[Vec3]>,
        depth: u32,
    ) -> Vec<Vec3> {
        debug_assert_eq!(beams.cones.len(), rays.len(), "a cone for every ray");
        let s = &c.scene.settings;
        let inv_l = 1.0 / c.lipschitz.max(1e-6);
        let mut out: Vec<Vec3> = rays.iter().map(|r| s.sky.color(r.dir)).collect();
        // collect the hits
        let m = traces.iter().filter(|t| t.outcome.is_hit()).count();
        let mut hits = Hits {
            index: Vec::with_capacity(m),
            p: Vec::with_capacity(m),
            n: Vec::new(),
            dir: Vec::with_capacity(m),
            t: Vec::with_capacity(m),
        };
        for (i, (r, tr)) in rays.iter().zip(traces).enumerate() {
            if tr.outcome.is_hit() {
                hits.index.push(i);
                hits.p.push(r.at(tr.t));
                hits.dir.push(r.dir);
                hits.t.push(tr.t);
            }
        }
        if hits.index.is_empty() {
            return out;
        }
        hits.n = match normals_in {
            Some(n) if n.len() == rays.len() => hits.index.iter().map(|&i| n[i]).collect(),
            _ => normals(self.marcher.evaluator(), &hits.p, s.normals, s.normal_epsilon, &mut self.stats),
        };
        // surface properties: blend the materials by the field's weights
        let weights = material_weights(c, &mut self.mat_eval, &hits.p, traces, &mut self.stats);
        let nh = hits.index.len();
        let mut albedo = vec![Vec3::ZERO; nh];
        let mut diffuse = vec![0.0f32; nh];
        let mut specular = vec![0.0f32; nh];
        let mut shininess = vec![0.0f32; nh];
        let mut reflect = vec![0.0f32; nh];
        let mut metal = vec![0.0f32; nh];
        for (k, w) in &weights {
            let m = &c.mats[*k];
            let solid = matches!(m.pattern, crate::material::Pattern::Solid);
            let pattern = m.prepare();
            for i in 0..nh {
                // a weight of zero (or below) adds exactly nothing: a select, not a branch
                // (away from blends weights are 0 or 1, in an order no branch predicts)
                let wi = if w[i] > 0.0 { w[i] } else { 0.0 };
                if solid {
                    albedo[i] += m.color * wi;
                } else if wi > 0.0 {
                    // (a pattern averaged over the sample's footprint on the surface)
                    let w = beams.cones[hits.index[i]].at(hits.t[i]);
                    albedo[i] += pattern.albedo_over(hits.p[i], &Footprint::on_surface(w, hits.n[i], hits.dir[i])) * wi;
                }
                diffuse[i] += m.diffuse * wi;
                specular[i] += m.specular * wi;
                shininess[i] += m.shininess * wi;
                reflect[i] += m.reflectivity * wi;
                metal[i] += m.metallic * wi;
            }
        }
        for sh in &mut shininess {
            *sh = sh.max(1.0);
        }
        // ambient occlusion (reflected surfaces are seen small and blended: they skip
        // it), with the tape pruned to the box of every tap
        let ao = match &s.ao {
            Some(ao) if ao.strength > 0.0 && depth == 0 => {
                let reach = 0.01 + ao.distance.abs();
                match &self.prune {
                    Some(full) => {
                        // (a tap's field at or above its distance adds no occlusion:
                        // the taps need the field only below the farthest one)
                        let t = pruned_near(full, &hits.p, reach, reach * c.lipschitz * 1.001);
                        ambient_occlusion(&mut BatchEval::new(&t), ao, inv_l, &hits.p, &hits.n, &mut self.stats)
                    }
                    None => ambient_occlusion(self.marcher.evaluator(), ao, inv_l, &hits.p, &hits.n, &mut self.stats),
                }
            }
            _ => vec![1.0; nh],
        };
        // ambient sky light
        let col: Vec<Vec3> = (0..nh)
            .map(|i| {
                let n = hits.n[i];
                let sky = s.sky.ground.lerp(s.sky.zenith, 0.5 + 0.5 * n.y);
                albedo[i] * sky * (s.ambient * ao[i])
            })
            .collect();
        // direct light: one shadow bundle per light, only for surfaces that face it,
        // and the light added in passes over the hits as arrays
        let offset = (s.march.hit_epsilon * 10.0).max(s.normal_epsilon * 2.0);
        let mut surf = Surfaces::new(&hits.p, &hits.n, &hits.dir);
        surf.albedo = [0, 1, 2].map(|c| albedo.iter().map(|a| a[c]).collect());
        (surf.diffuse, surf.specular, surf.shininess) = (diffuse, specular, shininess);
        let mut rgb = [0, 1, 2].map(|k| col.iter().map(|c| c[k]).collect::<Vec<f32>>());
        let (mut pow, mut shadowed) = (Vec::with_capacity(nh), vec![0.0f32; nh]);
        for light in &c.scene.lights {
            let toward = lighting::toward(light, &surf);
            // (a light without shadows marches nothing: every hit facing it is lit)
            if light.shadows == Shadows::Off {
                for (sh, &ndl) in shadowed.iter_mut().zip(&toward.ndl) {
                    *sh = if ndl > 0.0 { 1.0 } else { 0.0 };
                }
                lighting::add_light(light, &surf, &toward, &shadowed, &mut rgb, &mut pow);
                continue;
            }
            let mut lit = Vec::with_capacity(nh);
            let (mut o, mut d, mut tm) = (Vec::with_capacity(nh), Vec::with_capacity(nh), Vec::with_capacity(nh));
            for i in 0..nh {
                if toward.ndl[i] > 0.0 {
                    lit.push(i);
                    o.push(hits.p[i] + hits.n[i] * offset);
                    d.push(Vec3::new(toward.l[0][i], toward.l[1][i], toward.l[2][i]));
                    tm.push(toward.dist(i).min(s.march.max_distance));
                }
            }
            let shadow = Rays { origins: &o, dirs: &d, t_max: &tm };
            let eps = s.march.hit_epsilon;
            let cut = match (&self.prune, light.shadows) {
                (Some(full), Shadows::Hard | Shadows::Soft { .. }) => {
                    // shadow rays need the field only below the cap: the shapes above it
                    // drop out (the floor a ray leaves, the shapes it passes far from)
                    let below = |tb: f32| shadow_cap(light.shadows, tb, c.lipschitz, eps);
                    let bs = BundleSettings { first: 4.0 * offset, below: &below, jump: true };
                    bundle::cut(full, &shadow, &bs, &|lo, tb| shadow_clear(light.shadows, lo, tb, inv_l, eps))
                }
                _ => None,
            };
            let sh = shadow_rays(
                self.marcher.evaluator(),
                cut.as_ref(),
                c.lipschitz,
                &shadow,
                light.shadows,
                s.shadow_steps,
                eps,
                &mut self.stats,
            );
            // (facing away, or in full shadow: the light adds exactly nothing)
            shadowed.fill(0.0);
            for (k, &i) in lit.iter().enumerate() {
                shadowed[i] = sh[k];
            }
            lighting::add_light(light, &surf, &toward, &shadowed, &mut rgb, &mut pow);
        }
        let mut col: Vec<Vec3> = (0..nh).map(|i| Vec3::new(rgb[0][i], rgb[1][i], rgb[2][i])).collect();
        // reflections: one bundle of mirror rays, shaded one level deeper
        if depth < s.reflections {
            let refl: Vec<usize> = (0..nh).filter(|&i| reflect[i] > 0.0).collect();
            if !refl.is_empty() {
                let rays2: Vec<Ray<Vec3>> = refl
                    .iter()
                    .map(|&i| {
                        let n = hits.n[i];
                        let d = hits.dir[i] - 2.0 * hits.dir[i].dot(n) * n;
                        Ray::new(hits.p[i] + n * offset, d)
                    })
                    .collect();
                // (each starts as wide as its parent was at the mirror, and spreads as it
                // did, and by twice the turn of the mirror's normal across it more)
                let turns = mirror_turns(&hits, rays, beams, &reflect, &refl);
                let parents: Vec<usize> = refl.iter().map(|&i| hits.index[i]).collect();
                let beams2 = Beams {
                    cones: parents
                        .iter()
                        .zip(&refl)
                        .zip(&turns)
                        .map(|((&r, &i), &turn)| {
                            let parent = beams.cones[r];
                            Cone { width: parent.at(hits.t[i]), spread: parent.spread + 2.0 * turn }
                        })
                        .collect(),
                    grid: beams.grid.as_ref().map(|g| g.subset(&parents)),
                };
                self.stats.secondary_rays += rays2.len() as u64;
                let (tr2, n2) = self.reflect(c, &rays2, offset);
                let c2 = self.shade(c, &rays2, &beams2, &tr2, n2.as_deref(), depth + 1);
                for (k, &i) in refl.iter().enumerate() {
                    // a metal's reflection takes its colour, a clear coat's does not
                    // (a colour may pass 1: a tint never brightens the reflection)
                    let tint = Vec3::ONE.lerp(albedo[i].min(Vec3::ONE), metal[i]);
                    col[i] = col[i].lerp(c2[k] * tint, reflect[i]);
                }
            }
        }
        // distance fog
        if let Some(f) = &s.fog {
            for (c, t) in col.iter_mut().zip(&hits.t) {
                let a = 1.0 - (-f.density * t).exp();
                *c = c.lerp(f.color, a);
            }
        }
        for (k, &i) in hits.index.iter().enumerate() {
            out[i] = col[k];
        }
        out
    }

    /// March reflection rays as one packet: with the full tape, or (pruning on, not
    /// over-relaxed) up to their bundle's clear tail (past it they miss) part by
    /// part with the parts' tapes, jumping the clear parts (where no ray can hit;
    /// a jump takes no step of the budget), and the normals at the hits with a
    /// tape pruned exactly around them (the parts' tapes are exact only below ε).
    fn reflect(&mut self, c: &Compiled, rays: &[Ray<Vec3>], first: f32) -> (Vec<Trace>, Option<Vec<Vec3>>) {
        // a long tape's bundle in groups of like directions (below)
        let long = self.prune.as_ref().is_some_and(|t| t.len() >= bundle::PRUNE_SEARCH);
        let groups = if long { by_direction(rays) } else { Vec::new() };
        if groups.len() < 2 {
            return self.reflect_bundle(c, rays, first);
        }
        let mut traces = vec![Trace::EMPTY; rays.len()];
        let mut normals_out = vec![Vec3::ZERO; rays.len()];
        for g in &groups {
            let sub: Vec<Ray<Vec3>> = g.iter().map(|&i| rays[i]).collect();
            let (tr, ns) = self.reflect_bundle(c, &sub, first);
            // (marched whole: the normals at its hits with the whole tape)
            let ns = ns.unwrap_or_else(|| {
                let s = &c.scene.settings;
                let pts: Vec<Vec3> = sub.iter().zip(&tr).map(|(r, t)| r.at(t.t)).collect();
                normals(self.marcher.evaluator(), &pts, s.normals, s.normal_epsilon, &mut self.stats)
            });
            for (k, &i) in g.iter().enumerate() {
                (traces[i], normals_out[i]) = (tr[k], ns[k]);
            }
        }
        (traces, Some(normals_out))
    }

    /// [`reflect`](Self::reflect) for one bundle.
    fn reflect_bundle(&mut self, c: &Compiled, rays: &[Ray<Vec3>], first: f32) -> (Vec<Trace>, Option<Vec<Vec3>>) {
        let s = &c.scene.settings;
        let mut traces = vec![Trace::EMPTY; rays.len()];
        // (not for over-relaxation: its step depends on where the range ends, so a
        // shortened range would change the samples)
        let relaxed = matches!(s.march.method, sdfray_march::Method::Relaxed { .. });
        // (nor jumps for fixed steps: they would move the hits off the step grid)
        let fixed = matches!(s.march.method, sdfray_march::Method::Fixed { .. });
        let cut = self
            .prune
            .clone()
            .filter(|_| !relaxed)
            .and_then(|full| reflection_cut(&full, c, rays, first, !fixed).map(|(cut, t_max)| (cut, t_max, full)));
        let Some((cut, t_max, full)) = cut else {
            self.marcher.march(rays, c.lipschitz, &s.march, &mut traces);
            self.stats.evals += traces.iter().map(|t| t.evals as u64).sum::<u64>();
            return (traces, None);
        };
        // part by part up to the stop, each with its tape; whatever passes it misses
        for (i, r) in rays.iter().enumerate() {
            traces[i] = Trace { outcome: sdfray_march::Outcome::MissMaxDistance, t: r.t_min.max(0.0), ..Trace::EMPTY };
        }
        let mut live: Vec<usize> = (0..rays.len()).collect();
        for p in &cut.parts {
            if live.is_empty() {
                break;
            }
            // a clear part: no ray can hit there, so it jumps to the end
            let Some(tape) = &p.tape else {
                for &i in &live {
                    traces[i].t = traces[i].t.max(p.end * t_max[i]);
                }
                continue;
            };
            let part: Vec<Ray<Vec3>> = live
                .iter()
                .map(|&i| Ray {
                    t_min: traces[i].t,
                    t_max: if p.end >= 1.0 { t_max[i] } else { p.end * t_max[i] },
                    ..rays[i]
                })
                .collect();
            live = march_piece(
                tape,
                p.step_end(),
                rays,
                &live,
                &part,
                c.lipschitz,
                &s.march,
                &mut traces,
                None,
                &mut self.stats,
            );
        }
        self.stats.evals += traces.iter().map(|t| t.evals as u64).sum::<u64>();
        // the normals at the hits, with the tape pruned (exactly) around them
        let hits: Vec<usize> = (0..rays.len()).filter(|&i| traces[i].outcome.is_hit()).collect();
        let pts: Vec<Vec3> = hits.iter().map(|&i| rays[i].at(traces[i].t)).collect();
        let mut out = vec![Vec3::ZERO; rays.len()];
        if !pts.is_empty() {
            let tape = pruned_near(&full, &pts, 2.0 * (s.normal_epsilon * 1.75 + s.march.hit_epsilon), f32::INFINITY);
            let ns = normals(&mut BatchEval::new(&tape), &pts, s.normals, s.normal_epsilon, &mut self.stats);
            for (k, &i) in hits.iter().enumerate() {
                out[i] = ns[k];
            }
        }
        (traces, Some(out))
    }
}

/// Reflection rays in groups of like directions (by the cube face their
/// direction points through, and a square of it, `DIRECTION_BINS` to a side),
/// each its own bundle, marched in a fixed order (and shaded together). A tile's
/// reflection rays off curved surfaces fan out over a hemisphere, so one
/// bundle's boxes soon hold most of a scene, and so does every part's tape; a
/// group's boxes grow by far less.
/// For long tapes only: each bundle costs its own interval passes, which a short
/// tape's marching does not repay (smaller shadow bundles on the showcase: 12%
/// and 29% more instructions, see [`bundle`]).
fn by_direction(rays: &[Ray<Vec3>]) -> Vec<Vec<usize>> {
    let k = DIRECTION_BINS;
    let bin = |d: Vec3| {
        // the major axis, its sign, and the other two coordinates over it
        let axis = major_axis(d);
        let (u, v) = (d[(axis + 1) % 3], d[(axis + 2) % 3]);
        let m = d[axis].abs().max(f32::MIN_POSITIVE);
        let cell = |w: f32| (((w / m + 1.0) * 0.5 * k as f32) as usize).min(k - 1);
        ((axis * 2 + (d[axis] < 0.0) as usize) * k + cell(u)) * k + cell(v)
    };
    let mut groups: std::collections::BTreeMap<usize, Vec<usize>> = std::collections::BTreeMap::new();
    for (i, r) in rays.iter().enumerate() {
        groups.entry(bin(r.dir)).or_default().push(i);
    }
    groups.into_values().collect()
}

/// The axis along which `d` is longest (the first of equals; 0 for NaN).
fn major_axis(d: Vec3) -> usize {
    let a = d.abs();
    if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    }
}

/// Squares to a cube face's side in [`by_direction`] (measured with callgrind on
/// `blobs-1000` lit by two point lights, every surface reflecting, 256×256, one
/// thread: one bundle 23.6 G instructions; 1, 2, 3 and 4 squares 19.1, 21.8,
/// 32.9 and 39.7 G: past the faces, the groups' own interval passes cost more
/// than their shorter tapes save. Shading each group's hits as its own batch
/// too, their shadows as bundles of their own, cost 25.3 G with one square; and
/// shadow bundles split by the octant of their origins' box, 19.9 G for the
/// reflected hits' and 21.7 G for all, where the sunlit `blobs-1000` went from
/// 2.15 to 4.91 G.)
const DIRECTION_BINS: usize = 1;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenes;
    use glam::Vec2;

    /// Each AO tap counts at most as fully occluded: on a floor under a ball
    /// that the outer taps reach into, the occlusion is partial (a tap inside
    /// the ball used to count its depth too, and clamped the crease to black);
    /// out in the open it is none, and with every tap inside it is total.
    #[test]
    fn an_ao_tap_inside_geometry_counts_as_occluded_no_more() {
        let ao = crate::settings::AmbientOcclusion::default();
        // the floor y = 0 and a ball whose bottom is 0.35 above it: the taps at
        // 0.41 and 0.51 (of 0.11 … 0.51) are inside the ball
        let ball = sdfray_field::sphere(0.5).translate(Vec3::new(0.0, 0.85, 0.0));
        let field = sdfray_field::plane(Vec3::Y, 0.0).union(&ball);
        let tape = field.compile().unwrap();
        let mut eval = BatchEval::new(&tape);
        let p = [Vec3::ZERO, Vec3::new(5.0, 0.0, 0.0), Vec3::new(0.0, 0.6, 0.0)];
        // (the last point: inside the ball, facing up into it)
        let n = [Vec3::Y; 3];
        let a = ambient_occlusion(&mut eval, &ao, 1.0, &p, &n, &mut Stats::default());
        assert!(a[0] > 0.1 && a[0] < 0.9, "under the ball: {}", a[0]);
        assert_eq!(a[1], 1.0, "in the open");
        assert_eq!(a[2], 0.0, "every tap inside");
    }

    #[test]
    fn mirror_rays_go_by_the_cube_face_of_their_direction() {
        let mut rnd = crate::seeded::uniform(0x0d1c_e5ed);
        let rays: Vec<Ray<Vec3>> = (0..500)
            .map(|_| Ray::new(Vec3::ZERO, Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize_or(Vec3::X)))
            .chain([Ray::new(Vec3::ZERO, Vec3::NAN), Ray::new(Vec3::ZERO, Vec3::ZERO)])
            .collect();
        let groups = by_direction(&rays);
        assert_eq!(groups.len(), 6, "{} groups", groups.len());
        // every ray once, in order within its group
        let mut seen: Vec<usize> = groups.iter().flatten().copied().collect();
        assert!(groups.iter().all(|g| g.windows(2).all(|w| w[0] < w[1])));
        seen.sort_unstable();
        assert_eq!(seen, (0..rays.len()).collect::<Vec<_>>());
        // a group's directions point through one face: one major axis, one sign
        let face = |d: Vec3| (major_axis(d), d[major_axis(d)] < 0.0);
        for g in &groups {
            let finite: Vec<Vec3> = g.iter().map(|&i| rays[i].dir).filter(|d| d.length() > 0.5).collect();
            assert!(finite.windows(2).all(|w| face(w[0]) == face(w[1])), "{finite:?}");
        }
        // the same rays, the same groups
        assert_eq!(by_direction(&rays), groups);
    }

    #[test]
    fn the_shadow_cap_is_the_least_value_the_clear_test_passes() {
        for kind in [Shadows::Hard, Shadows::Soft { k: 2.0 }, Shadows::Soft { k: 12.0 }, Shadows::Soft { k: 64.0 }] {
            for l in [1.0, 1.7, 4.0] {
                for tb in [0.0, 1e-3, 0.05, 1.0, 30.0, 100.0] {
                    let (eps, cap) = (1e-3, shadow_cap(kind, tb, l, 1e-3));
                    assert!(shadow_clear(kind, cap, tb, 1.0 / l, eps), "{kind:?}, L {l}, tb {tb}: cap {cap}");
                    // and not far above the least one: within 1% of it
                    assert!(!shadow_clear(kind, cap * 0.99, tb, 1.0 / l, eps), "{kind:?}, L {l}, tb {tb}: cap {cap}");
                }
            }
        }
    }

    #[test]
    fn many_materials_weigh_the_same_pruned_to_a_tile_as_from_the_whole_tape() {
        // 400 spheres of their own materials, a tenth of them smooth-blended into a
        // neighbour (fractional weights), over a floor of another
        let mut rnd = crate::seeded::uniform(0x5eed_0400);
        let mut parts = vec![sdfray_field::plane(Vec3::Y, 0.8).tag(1)];
        for i in 0..400u32 {
            let at = Vec3::new(rnd(), rnd(), rnd()) * 1.6 - 0.8;
            let ball = sdfray_field::sphere(0.04 + 0.06 * rnd()).translate(at).tag(2 + i);
            parts.push(if i % 10 == 0 {
                let near = sdfray_field::sphere(0.05).translate(at + Vec3::new(0.1, 0.0, 0.0)).tag(1000 + i);
                ball.smooth_union(&near, 0.05)
            } else {
                ball
            });
        }
        let mut scene = crate::Scene::new(sdfray_field::Sdf::union_all(parts));
        scene.camera = crate::Camera::orthographic(Vec3::new(0.0, 0.3, -2.0), Vec3::ZERO, 2.0);
        let c = scene.compile().unwrap();
        assert!(c.materials.weights.len() >= PRUNE_WEIGHTS, "the weights tape runs whole");
        let ntags = c.materials.tags.len();
        let (w, h, tile) = (64, 64, 16);
        let cam = c.scene.camera.rays(w, h);
        let mut marcher = PacketMarcher::new(&c.tape);
        let mut full = BatchEval::new(&c.materials.weights);
        let (mut pruned_ops, mut fractional, mut batches) = (0, 0, 0);
        for (tx, ty) in (0..(w / tile) * (h / tile)).map(|k| (k % (w / tile) * tile, k / (w / tile) * tile)) {
            let rays: Vec<Ray<Vec3>> =
                (0..tile * tile).map(|i| cam.ray(tx + i % tile, ty + i / tile, Vec2::splat(0.5))).collect();
            let mut traces = vec![Trace::EMPTY; rays.len()];
            marcher.march(&rays, c.lipschitz, &c.scene.settings.march, &mut traces);
            let pts: Vec<Vec3> =
                rays.iter().zip(&traces).filter(|(_, t)| t.outcome.is_hit()).map(|(r, t)| r.at(t.t)).collect();
            if pts.is_empty() {
                continue;
            }
            batches += 1;
            let rows = material_weights(&c, &mut full, &pts, &traces, &mut Stats::default());
            // the whole tape's weights at the same points
            let (xs, ys, zs) = soa(&pts);
            let mut whole = vec![vec![0.0f32; pts.len()]; ntags];
            let mut slices: Vec<&mut [f32]> = whole.iter_mut().map(|b| b.as_mut_slice()).collect();
            BatchEval::new(&c.materials.weights).eval_all(&xs, &ys, &zs, &mut slices);
            let listed: Vec<usize> = rows.iter().map(|r| r.0).collect();
            assert!(listed.windows(2).all(|p| p[0] < p[1]), "tile ({tx}, {ty}): rows out of order {listed:?}");
            for (k, whole) in whole.iter().enumerate() {
                match rows.iter().find(|r| r.0 == k) {
                    Some((_, row)) => {
                        for (i, (a, b)) in row.iter().zip(whole).enumerate() {
                            assert_eq!(a.to_bits(), b.to_bits(), "tile ({tx}, {ty}), tag {k}, hit {i}: {a} vs {b}");
                        }
                        fractional += row.iter().filter(|&&x| x > 0.0 && x < 1.0).count();
                    }
                    None => assert!(whole.iter().all(|&x| x <= 0.0), "tile ({tx}, {ty}): tag {k} left out"),
                }
            }
            // (what ran: the tape pruned to the tile)
            pruned_ops += weights_near(&c, &pts, hit_cap(&c, &traces)).len();
        }
        // (the tiles' tapes were short: a 16-pixel tile's box, the depth of the
        // scene, holds about a tenth of the spheres; and blends were among the hits)
        assert!(batches >= 12, "{batches} tiles with hits");
        let whole_ops = batches * c.materials.tape.len();
        assert!(pruned_ops * 4 < whole_ops, "pruned tapes of {pruned_ops} ops in all, of {whole_ops}");
        assert!(fractional > 0, "no blended hit");
    }

    #[test]
    fn fixed_step_reflections_are_the_full_march_s_own() {
        // fixed steps neither jump nor stop at a part's end: their samples are the
        // full march's, so are their hits (the parts' tapes are exact below ε)
        let mut scene = scenes::showcase();
        scene.settings.march.method = sdfray_march::Method::Fixed { step: 0.05 };
        let c = scene.compile().unwrap();
        let (w, h) = (48, 32);
        let cam = c.scene.camera.rays(w, h);
        // (camera rays, marched as if they were a tile's reflection rays: their
        // bundle has no clear tail, the floor reaches past every segment, so even
        // the rays that miss march alike)
        let rays: Vec<Ray<Vec3>> = (0..w * h).map(|i| cam.ray(i % w, i / w, Vec2::splat(0.5))).collect();
        let reflect = |prune: Option<Arc<Tape>>| Shader::new(&c, prune).reflect(&c, &rays, 0.01);
        let ((plain, _), (pruned, normals)) = (reflect(None), reflect(Some(Arc::new(c.tape.clone()))));
        // (the pruned path ran: its normals come from it)
        assert!(normals.is_some());
        // and these rays have clear stretches they would jump if they could
        let (cut, _) = reflection_cut(&Arc::new(c.tape.clone()), &c, &rays, 0.01, true).unwrap();
        assert!(cut.parts.iter().any(|p| p.tape.is_none()), "no clear part to jump");
        assert!(plain.iter().filter(|t| t.outcome.is_hit()).count() > rays.len() / 2);
        for (k, (a, b)) in plain.iter().zip(&pruned).enumerate() {
            assert_eq!((a.outcome, a.t.to_bits(), a.steps), (b.outcome, b.t.to_bits(), b.steps), "ray {k}");
        }
    }

    #[test]
    fn shadow_rays_jump_clear_stretches_and_see_the_same() {
        // rays leaving a floor, a sphere some of them hit, then open space, then a
        // row of spheres that they pass close by (the floor drops for the cap, so
        // the stretch next to it is clear)
        let mut f = sdfray_field::plane(Vec3::Y, 0.0);
        f = f.union(&sdfray_field::sphere(0.2).translate(Vec3::new(0.0, 0.6, 1.0)));
        for x in [3.0, 3.6, 4.2] {
            f = f.union(&sdfray_field::sphere(0.4).translate(Vec3::new(x, 2.6, 0.0)));
        }
        let tape = Arc::new(f.compile().unwrap());
        let mut rnd = crate::seeded::uniform(0x1234_5677);
        let n = 256;
        let o: Vec<Vec3> = (0..n).map(|_| Vec3::new(-1.0 + 0.2 * rnd(), 0.01, 0.7 + 0.2 * rnd())).collect();
        let d = vec![Vec3::new(1.0, 0.6, 0.0).normalize(); n];
        let tm = vec![20.0; n];
        let rays = Rays { origins: &o, dirs: &d, t_max: &tm };
        let (eps, k) = (1e-3, 12.0);
        for kind in [Shadows::Hard, Shadows::Soft { k }] {
            let below = |tb: f32| shadow_cap(kind, tb, 1.0, eps);
            let clear = |lo, tb| shadow_clear(kind, lo, tb, 1.0, eps);
            let cut = |jump| bundle::cut(&tape, &rays, &BundleSettings { first: 0.04, below: &below, jump }, &clear);
            let (cut, marched) = (cut(true).unwrap(), cut(false).unwrap());
            assert!(cut.parts.iter().any(|p| p.tape.is_none()), "{kind:?}: no clear part");
            let mut full = BatchEval::new(&tape);
            let (mut plain_stats, mut pruned_stats, mut marched_stats) =
                (Stats::default(), Stats::default(), Stats::default());
            let plain = shadow_rays(&mut full, None, 1.0, &rays, kind, 256, eps, &mut plain_stats);
            let pruned = shadow_rays(&mut full, Some(&cut), 1.0, &rays, kind, 256, eps, &mut pruned_stats);
            // (the same cut, its clear stretches marched instead)
            shadow_rays(&mut full, Some(&marched), 1.0, &rays, kind, 256, eps, &mut marched_stats);
            assert!(
                pruned_stats.evals < marched_stats.evals,
                "{kind:?}: {} evaluations jumping, {} marching",
                pruned_stats.evals,
                marched_stats.evals
            );
            // some rays are shadowed, some (nearly) lit
            assert!(plain.iter().any(|&l| l < 0.1) && plain.iter().any(|&l| l > 0.6), "{kind:?}");
            let off = plain.iter().zip(&pruned).filter(|(a, b)| (*a - *b).abs() > 0.02).count();
            assert!(off * 50 <= n, "{kind:?}: {off} of {n} rays differ by more than 0.02");
            assert!(
                pruned_stats.evals * 10 < plain_stats.evals * 9,
                "{kind:?}: {} evaluations with the cut, {} without",
                pruned_stats.evals,
                plain_stats.evals
            );
        }
    }

    #[test]
    fn pruned_secondary_rays_give_nearly_the_same_colours_on_every_standard_scene() {
        let relaxed = {
            let mut s = scenes::showcase();
            s.settings.march.method = sdfray_march::Method::Relaxed { omega: 1.6 };
            ("showcase, relaxed", s)
        };
        // (fixed steps march the parts too, unclamped: where they land does not
        // depend on the field)
        let fixed = {
            let mut s = scenes::showcase();
            s.settings.march.method = sdfray_march::Method::Fixed { step: 0.05 };
            ("showcase, fixed steps", s)
        };
        // (a long tape whose mirror rays fan out: their bundles go by direction)
        let mirrors = {
            let mut s = scenes::blobs(300, 7);
            s.settings.reflections = 1;
            s.materials = vec![(1, crate::Material { reflectivity: 0.5, ..crate::Material::default() })];
            s.lights.push(crate::Light::point(Vec3::new(0.3, -0.2, -1.2), 1.0));
            ("300 mirror blobs", s)
        };
        let all =
            scenes::SCENES.iter().map(|(n, _)| (*n, scenes::by_name(n).unwrap())).chain([relaxed, fixed, mirrors]);
        for (name, scene) in all {
            let c = scene.compile().unwrap();
            let (w, h) = (48, 32);
            let cam = c.scene.camera.rays(w, h);
            let rays: Vec<Ray<Vec3>> = (0..w * h).map(|i| cam.ray(i % w, i / w, Vec2::splat(0.5))).collect();
            // the same primary hits for both, from the full tape
            let mut traces = vec![Trace::EMPTY; rays.len()];
            PacketMarcher::new(&c.tape).march(&rays, c.lipschitz, &c.scene.settings.march, &mut traces);
            let shade = |prune: Option<Arc<Tape>>| {
                let mut sh = Shader::new(&c, prune);
                let beams = Beams { cones: rays.iter().map(|r| cam.cone(r, 1)).collect(), grid: None };
                let col = sh.shade(&c, &rays, &beams, &traces, None, 0);
                (col, sh.stats.evals)
            };
            let (plain, plain_evals) = shade(None);
            let (pruned, pruned_evals) = shade(Some(Arc::new(c.tape.clone())));
            // secondary rays take other samples past the shapes their tapes dropped
            // (the same hits within ε, the same penumbra up to where it is sampled):
            // every colour within 4/255, and nearly all within 1/255
            let diff: Vec<f32> = plain.iter().zip(&pruned).map(|(a, b)| (*a - *b).abs().max_element()).collect();
            for (k, d) in diff.iter().enumerate() {
                assert!(*d <= 4.0 / 255.0, "{name}: pixel {k}: {} against {}", pruned[k], plain[k]);
            }
            let off = diff.iter().filter(|&&d| d > 1.0 / 255.0).count();
            assert!(off * 100 <= diff.len(), "{name}: {off} of {} pixels off by more than 1/255", diff.len());
            // (a step cut short at a part's end can add a sample)
            assert!(
                pruned_evals <= plain_evals + plain_evals / 50,
                "{name}: {pruned_evals} evaluations pruned, {plain_evals} plain"
            );
        }
    }
}

//! Shading a batch of rays: normals, materials, lights with shadows, ambient
//! occlusion, reflections and fog, all through batch evaluation.
//!
//! Work is organised as whole-batch passes rather than per-pixel recursion: all
//! normals of a tile's hits in one batch call, all AO taps in another, every
//! shadow ray of a light marched as one packet, every reflection ray as one
//! packet shaded by the same function one level deeper. Per-pixel recursion
//! (the shader way) would evaluate one point at a time and lose the SIMD batch.

use crate::frame::Stats;
use crate::light::Shadows;
use crate::scene::Compiled;
use glam::Vec3;
use sdfray_field::{BatchEval, GradientMethod};
use sdfray_march::{PacketMarcher, Ray, Trace};

/// Per-thread scratch for shading.
pub(crate) struct Shader<'t> {
    pub marcher: PacketMarcher<'t>,
    pub mat_eval: BatchEval<'t>,
    pub stats: Stats,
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

/// Evaluate the distance tape at many points.
fn eval_points(eval: &mut BatchEval<'_>, points: &[Vec3], stats: &mut Stats) -> Vec<f32> {
    let (xs, ys, zs) = soa(points);
    let mut out = vec![0.0; points.len()];
    eval.eval(&xs, &ys, &zs, &mut out);
    stats.evals += points.len() as u64;
    out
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
    // gather every stencil sample of every point
    let mut samples = Vec::with_capacity(points.len() * stencil.len());
    for p in points {
        for (o, _) in stencil {
            samples.push(*p + *o * eps);
        }
    }
    let d = eval_points(eval, &samples, stats);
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

/// Material weights at hit points: `out[i]` is the weight of each tag at hit `i`.
fn material_weights(eval: &mut BatchEval<'_>, ntags: usize, points: &[Vec3], stats: &mut Stats) -> Vec<Vec<f32>> {
    let (xs, ys, zs) = soa(points);
    let mut bufs: Vec<Vec<f32>> = vec![vec![0.0; points.len()]; ntags + 1];
    {
        let mut slices: Vec<&mut [f32]> = bufs.iter_mut().map(|b| b.as_mut_slice()).collect();
        eval.eval_all(&xs, &ys, &zs, &mut slices);
    }
    stats.evals += points.len() as u64;
    (0..points.len()).map(|i| (0..ntags).map(|k| bufs[k + 1][i]).collect()).collect()
}

/// The dominant tag at each point (for the material AOV).
pub(crate) fn dominant_tags(eval: &mut BatchEval<'_>, tags: &[u32], points: &[Vec3], stats: &mut Stats) -> Vec<f32> {
    material_weights(eval, tags.len(), points, stats)
        .iter()
        .map(|w| {
            let best = w.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).map(|(i, _)| i).unwrap_or(0);
            tags[best] as f32
        })
        .collect()
}

/// Soft or hard shadow factor for many rays toward a light (1 = lit, 0 = shadowed).
///
/// Soft shadows use Quilez's improved penumbra estimate: along the shadow ray,
/// the closest approach of the field to the ray, relative to the distance
/// travelled, estimates how much of the light is covered.
fn shadow_rays(
    eval: &mut BatchEval<'_>,
    inv_l: f32,
    origins: &[Vec3],
    dirs: &[Vec3],
    t_max: &[f32],
    kind: Shadows,
    max_steps: u32,
    eps: f32,
    stats: &mut Stats,
) -> Vec<f32> {
    let n = origins.len();
    let mut res = vec![1.0f32; n];
    if kind == Shadows::Off {
        return res;
    }
    let mut t = vec![0.0f32; n];
    let mut ph = vec![1e20f32; n];
    let mut active: Vec<usize> = (0..n).collect();
    let mut ds: Vec<f32> = Vec::new();
    stats.secondary_rays += n as u64;
    for _ in 0..max_steps {
        if active.is_empty() {
            break;
        }
        // evaluate the current sample of every active shadow ray, a block at a time,
        // writing the points straight into the evaluator's inputs
        ds.resize(active.len(), 0.0);
        for (chunk, out) in active.chunks(sdfray_field::LANES).zip(ds.chunks_mut(sdfray_field::LANES)) {
            {
                let (xs, ys, zs) = eval.block_inputs();
                for (l, &i) in chunk.iter().enumerate() {
                    let p = origins[i] + dirs[i] * t[i];
                    (xs[l], ys[l], zs[l]) = (p.x, p.y, p.z);
                }
                let last = chunk.len() - 1;
                let (lx, ly, lz) = (xs[last], ys[last], zs[last]);
                xs[chunk.len()..].fill(lx);
                ys[chunk.len()..].fill(ly);
                zs[chunk.len()..].fill(lz);
            }
            out.copy_from_slice(&eval.run_block(chunk.len())[..chunk.len()]);
        }
        stats.evals += active.len() as u64;
        let mut keep = 0;
        for k in 0..active.len() {
            let i = active[k];
            let h = ds[k] * inv_l;
            match kind {
                Shadows::Hard => {
                    if h < eps {
                        res[i] = 0.0;
                        continue;
                    }
                }
                Shadows::Soft { k: sharp } => {
                    // the penumbra estimate from the closest approach between two samples;
                    // y is capped at the step (ph): past it the spheres' intersection lies
                    // behind the previous sample, and uncapped (h ≥ 2·ph, which fields that
                    // are estimates produce as the ray leaves them) d would collapse to 0
                    // and wrongly shadow the point
                    let y = if ph[i] < 1e19 { (h * h / (2.0 * ph[i])).min(ph[i]) } else { 0.0 };
                    let d = (h * h - y * y).max(0.0).sqrt();
                    res[i] = res[i].min(sharp * d / (t[i] - y).max(1e-4));
                    ph[i] = h;
                    if res[i] < 1e-3 || h < eps {
                        res[i] = 0.0;
                        continue;
                    }
                }
                Shadows::Off => {}
            }
            // advance by the safe distance, never stalling
            t[i] += h.max(eps);
            if t[i] < t_max[i] {
                active[keep] = i;
                keep += 1;
            }
        }
        active.truncate(keep);
    }
    if let Shadows::Soft { .. } = kind {
        for r in &mut res {
            let c = r.clamp(0.0, 1.0);
            *r = c * c * (3.0 - 2.0 * c);
        }
    }
    res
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
    let mut pts = Vec::with_capacity(p.len() * taps);
    for (pi, ni) in p.iter().zip(n) {
        for h in &hs {
            pts.push(*pi + *ni * *h);
        }
    }
    let d = eval_points(eval, &pts, stats);
    (0..p.len())
        .map(|i| {
            // how much closer the geometry is than the tap distance, weighted
            let occ: f32 = (0..taps).map(|k| (hs[k] - d[i * taps + k] * inv_l).max(0.0) * ws[k]).sum();
            (1.0 - ao.strength * occ / norm).clamp(0.0, 1.0)
        })
        .collect()
}

impl<'t> Shader<'t> {
    /// Shade a batch of rays with their traces; `depth` counts reflection bounces.
    pub fn shade(
        &mut self,
        c: &'t Compiled,
        rays: &[Ray<Vec3>],
        traces: &[Trace],
        normals_in: Option<&[Vec3]>,
        depth: u32,
    ) -> Vec<Vec3> {
        let s = &c.scene.settings;
        let inv_l = 1.0 / c.lipschitz.max(1e-6);
        let mut out: Vec<Vec3> = rays.iter().map(|r| s.sky.color(r.dir)).collect();
        // collect the hits
        let mut hits = Hits { index: Vec::new(), p: Vec::new(), n: Vec::new(), dir: Vec::new(), t: Vec::new() };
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
        let weights = material_weights(&mut self.mat_eval, c.materials.tags.len(), &hits.p, &mut self.stats);
        let nh = hits.index.len();
        let mut albedo = vec![Vec3::ZERO; nh];
        let mut diffuse = vec![0.0f32; nh];
        let mut specular = vec![0.0f32; nh];
        let mut shininess = vec![0.0f32; nh];
        let mut reflect = vec![0.0f32; nh];
        for i in 0..nh {
            for (k, m) in c.mats.iter().enumerate() {
                let w = weights[i][k];
                if w <= 0.0 {
                    continue;
                }
                albedo[i] += m.albedo(hits.p[i]) * w;
                diffuse[i] += m.diffuse * w;
                specular[i] += m.specular * w;
                shininess[i] += m.shininess * w;
                reflect[i] += m.reflectivity * w;
            }
            shininess[i] = shininess[i].max(1.0);
        }
        // ambient occlusion
        let eval = self.marcher.evaluator();
        // (reflected surfaces are seen small and blended: they skip AO)
        let ao = match &s.ao {
            Some(ao) if ao.strength > 0.0 && depth == 0 => {
                ambient_occlusion(eval, ao, inv_l, &hits.p, &hits.n, &mut self.stats)
            }
            _ => vec![1.0; nh],
        };
        // ambient sky light
        let mut col: Vec<Vec3> = (0..nh)
            .map(|i| {
                let n = hits.n[i];
                let sky = s.sky.ground.lerp(s.sky.zenith, 0.5 + 0.5 * n.y);
                albedo[i] * sky * (s.ambient * ao[i])
            })
            .collect();
        // direct light: one shadow packet per light, only for surfaces that face it
        let offset = (s.march.hit_epsilon * 10.0).max(s.normal_epsilon * 2.0);
        for light in &c.scene.lights {
            let mut lit = Vec::new();
            let (mut o, mut d, mut tm) = (Vec::new(), Vec::new(), Vec::new());
            for i in 0..nh {
                let (l, dist) = light.toward(hits.p[i]);
                if hits.n[i].dot(l) > 0.0 {
                    lit.push(i);
                    o.push(hits.p[i] + hits.n[i] * offset);
                    d.push(l);
                    tm.push(dist.min(s.march.max_distance));
                }
            }
            let eval = self.marcher.evaluator();
            let sh = shadow_rays(
                eval,
                inv_l,
                &o,
                &d,
                &tm,
                light.shadows,
                s.shadow_steps,
                s.march.hit_epsilon,
                &mut self.stats,
            );
            for (k, &i) in lit.iter().enumerate() {
                let n = hits.n[i];
                let l = d[k];
                let v = -hits.dir[i];
                let ndl = n.dot(l).max(0.0);
                let rad = light.radiance(hits.p[i]) * sh[k];
                // Lambert diffuse plus Blinn-Phong specular
                let h = (l + v).normalize_or_zero();
                let spec = specular[i] * n.dot(h).max(0.0).powf(shininess[i]) * ndl;
                col[i] += (albedo[i] * diffuse[i] * ndl + Vec3::splat(spec)) * rad;
            }
        }
        // reflections: one packet of mirror rays, shaded one level deeper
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
                let mut tr2 = vec![Trace::EMPTY; rays2.len()];
                self.marcher.march(&rays2, c.lipschitz, &s.march, &mut tr2);
                self.stats.secondary_rays += rays2.len() as u64;
                self.stats.evals += tr2.iter().map(|t| t.evals as u64).sum::<u64>();
                let c2 = self.shade(c, &rays2, &tr2, None, depth + 1);
                for (k, &i) in refl.iter().enumerate() {
                    col[i] = col[i].lerp(c2[k], reflect[i]);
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
}

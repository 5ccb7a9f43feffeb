//! Direct light for a whole batch of hits toward one light: Lambert diffuse
//! plus the Blinn–Phong highlight, as structure-of-arrays passes that vectorize.
//!
//! Rejected: the per-hit loop over `Vec3`s (the direction to the light, the half
//! vector, `n·l`, the radiance, one hit at a time). It stayed scalar, and with the
//! showcase's two lights it was about half of the shading code's own time. Here
//! every step is a loop over plain `f32` slices, compiled for each SIMD level by
//! [`multiversion!`], and the specular power is [`specular::unit_powers`]' pass.
//! The arithmetic is the per-hit loop's, in the same order, so the images are
//! the same to the last bit. Measured (`perf`, the showcase's lights without
//! shadows at 1024×1024 on one thread): the shading code's own share went from
//! 0.44 to 0.30 of the primary rays' share, about a third of its time.

use crate::light::{Light, LightKind};
use crate::specular;
use glam::Vec3;
use sdfray_field::multiversion;

/// Hits as structure of arrays: position, normal and view direction (from the
/// eye toward the hit), and the blended surface terms.
#[derive(Default)]
pub(crate) struct Surfaces {
    pub p: [Vec<f32>; 3],
    pub n: [Vec<f32>; 3],
    pub v: [Vec<f32>; 3],
    pub albedo: [Vec<f32>; 3],
    pub diffuse: Vec<f32>,
    pub specular: Vec<f32>,
    pub shininess: Vec<f32>,
}

impl Surfaces {
    /// The hits' positions, normals and view directions, split into arrays (the
    /// surface terms are filled by the caller).
    pub fn new(p: &[Vec3], n: &[Vec3], v: &[Vec3]) -> Surfaces {
        let split = |a: &[Vec3]| {
            [a.iter().map(|x| x.x).collect(), a.iter().map(|x| x.y).collect(), a.iter().map(|x| x.z).collect()]
        };
        Surfaces { p: split(p), n: split(n), v: split(v), ..Surfaces::default() }
    }

    /// How many hits.
    pub fn len(&self) -> usize {
        let n = self.p[0].len();
        debug_assert!(
            [&self.diffuse, &self.specular, &self.shininess, &self.albedo[0]].iter().all(|v| v.len() == n),
            "the surface terms are filled for every hit"
        );
        n
    }
}

/// One light seen from every hit: the unit direction toward it, the squared
/// distance to it (∞ for a sun), and `n·l`.
pub(crate) struct Toward {
    pub l: [Vec<f32>; 3],
    pub dist2: Vec<f32>,
    pub ndl: Vec<f32>,
}

impl Toward {
    /// The distance to the light from hit `i` (∞ for a sun).
    pub fn dist(&self, i: usize) -> f32 {
        self.dist2[i].sqrt()
    }
}

/// The direction toward `light` from every hit of `s`.
pub(crate) fn toward(light: &Light, s: &Surfaces) -> Toward {
    let n = s.len();
    let mut t = Toward { l: [vec![0.0; n], vec![0.0; n], vec![0.0; n]], dist2: vec![0.0; n], ndl: vec![0.0; n] };
    let [lx, ly, lz] = &mut t.l;
    let [nx, ny, nz] = &s.n;
    match light.kind {
        // (a sun's direction is the same everywhere: normalized once)
        LightKind::Sun { direction } => {
            let d = direction.normalize();
            lx.fill(d.x);
            ly.fill(d.y);
            lz.fill(d.z);
            t.dist2.fill(f32::INFINITY);
        }
        LightKind::Point { position } => {
            let [px, py, pz] = &s.p;
            point_directions(position.to_array(), px, py, pz, lx, ly, lz, &mut t.dist2);
        }
    }
    dots(nx, ny, nz, lx, ly, lz, &mut t.ndl);
    t
}

/// Add `light` to `col` (linear RGB, one array per channel) at every hit of `s`,
/// each weighted by its shadow factor `shadow[i]` (0: in shadow, or facing away
/// from the light); `pow` is scratch.
pub(crate) fn add_light(
    light: &Light,
    s: &Surfaces,
    t: &Toward,
    shadow: &[f32],
    col: &mut [Vec<f32>; 3],
    pow: &mut Vec<f32>,
) {
    let n = s.len();
    // Blinn-Phong: n·h toward the half vector (nothing facing away from it),
    // raised to the shininess for the whole batch in one vectorized pass
    pow.clear();
    pow.resize(n, 0.0);
    let ([lx, ly, lz], [vx, vy, vz], [nx, ny, nz]) = (&t.l, &s.v, &s.n);
    half_dots(nx, ny, nz, lx, ly, lz, vx, vy, vz, pow);
    specular::unit_powers(pow, &s.shininess);
    // the radiance arriving (falling off with the squared distance from a point)
    let (c, point) = (light.color * light.intensity, matches!(light.kind, LightKind::Point { .. }));
    let [r, g, b] = col;
    let [ar, ag, ab] = &s.albedo;
    let (ndl, dist2, d, sp) = (&t.ndl, &t.dist2, &s.diffuse, &s.specular);
    accumulate(c.to_array(), point, ndl, dist2, shadow, pow, d, sp, ar, ag, ab, r, g, b);
}

// `point_directions(..)`: the unit direction and squared distance from each
// point to `at` (straight up where they coincide)
multiversion!(fn point_directions(at: [f32; 3], px: &[f32], py: &[f32], pz: &[f32], lx: &mut [f32], ly: &mut [f32], lz: &mut [f32], dist2: &mut [f32]) -> () => point_directions_lanes);

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn point_directions_lanes(
    at: [f32; 3],
    px: &[f32],
    py: &[f32],
    pz: &[f32],
    lx: &mut [f32],
    ly: &mut [f32],
    lz: &mut [f32],
    dist2: &mut [f32],
) {
    // (every slice cut to the output's length: the loop then needs no bounds checks)
    let n = dist2.len();
    let (px, py, pz, lx, ly, lz) = (&px[..n], &py[..n], &pz[..n], &mut lx[..n], &mut ly[..n], &mut lz[..n]);
    for i in 0..n {
        let (x, y, z) = (at[0] - px[i], at[1] - py[i], at[2] - pz[i]);
        let q = x * x + y * y + z * z;
        let d = q.sqrt();
        // (as `Light::toward`: straight up unless the distance is positive, NaN too)
        let up = d.is_nan() || d <= 0.0;
        lx[i] = if up { 0.0 } else { x / d };
        ly[i] = if up { 1.0 } else { y / d };
        lz[i] = if up { 0.0 } else { z / d };
        dist2[i] = q;
    }
}

// `dots(a, b, out)`: `out[i] = a[i]·b[i]`
multiversion!(fn dots(ax: &[f32], ay: &[f32], az: &[f32], bx: &[f32], by: &[f32], bz: &[f32], out: &mut [f32]) -> () => dots_lanes);

#[inline(always)]
fn dots_lanes(ax: &[f32], ay: &[f32], az: &[f32], bx: &[f32], by: &[f32], bz: &[f32], out: &mut [f32]) {
    // (every slice cut to the output's length: the loop then needs no bounds checks)
    let n = out.len();
    let (ax, ay, az, bx, by, bz) = (&ax[..n], &ay[..n], &az[..n], &bx[..n], &by[..n], &bz[..n]);
    for i in 0..n {
        out[i] = ax[i] * bx[i] + ay[i] * by[i] + az[i] * bz[i];
    }
}

// `half_dots(..)`: `out[i] = n[i]·h[i]` with `h` the unit half vector between the
// light direction `l` and the direction back to the eye, `−v` (0 where it is
// undefined)
multiversion!(fn half_dots(nx: &[f32], ny: &[f32], nz: &[f32], lx: &[f32], ly: &[f32], lz: &[f32], vx: &[f32], vy: &[f32], vz: &[f32], out: &mut [f32]) -> () => half_dots_lanes);

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn half_dots_lanes(
    nx: &[f32],
    ny: &[f32],
    nz: &[f32],
    lx: &[f32],
    ly: &[f32],
    lz: &[f32],
    vx: &[f32],
    vy: &[f32],
    vz: &[f32],
    out: &mut [f32],
) {
    // (every slice cut to the output's length: the loop then needs no bounds checks)
    let n = out.len();
    let (nx, ny, nz, lx, ly, lz) = (&nx[..n], &ny[..n], &nz[..n], &lx[..n], &ly[..n], &lz[..n]);
    let (vx, vy, vz) = (&vx[..n], &vy[..n], &vz[..n]);
    for i in 0..n {
        let (hx, hy, hz) = (lx[i] - vx[i], ly[i] - vy[i], lz[i] - vz[i]);
        // (as `Vec3::normalize_or_zero`: the reciprocal length, zero unless finite and positive)
        let rcp = 1.0 / (hx * hx + hy * hy + hz * hz).sqrt();
        let ok = rcp.is_finite() && rcp > 0.0;
        let (hx, hy, hz) = if ok { (hx * rcp, hy * rcp, hz * rcp) } else { (0.0, 0.0, 0.0) };
        out[i] = nx[i] * hx + ny[i] * hy + nz[i] * hz;
    }
}

// `accumulate(..)`: add each hit's Lambert diffuse and specular highlight
// (every slice its own argument: slices read from a struct could alias the
// outputs for all the compiler knows, and the loop stayed scalar)
multiversion!(fn accumulate(c: [f32; 3], point: bool, ndl: &[f32], dist2: &[f32], shadow: &[f32], pow: &[f32], diffuse: &[f32], specular: &[f32], ar: &[f32], ag: &[f32], ab: &[f32], r: &mut [f32], g: &mut [f32], b: &mut [f32]) -> () => accumulate_lanes);

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn accumulate_lanes(
    c: [f32; 3],
    point: bool,
    ndl: &[f32],
    dist2: &[f32],
    shadow: &[f32],
    pow: &[f32],
    diffuse: &[f32],
    specular: &[f32],
    ar: &[f32],
    ag: &[f32],
    ab: &[f32],
    r: &mut [f32],
    g: &mut [f32],
    b: &mut [f32],
) {
    // (every slice cut to the outputs' length, which they all have: the loop then
    // needs no bounds checks)
    let n = r.len();
    let (ndl, dist2, shadow, pow) = (&ndl[..n], &dist2[..n], &shadow[..n], &pow[..n]);
    let (diffuse, specular, ar, ag, ab) = (&diffuse[..n], &specular[..n], &ar[..n], &ag[..n], &ab[..n]);
    let (g, b) = (&mut g[..n], &mut b[..n]);
    for i in 0..n {
        let cos = ndl[i].max(0.0);
        // (the radiance as `Light::radiance`, then shadowed)
        let q = if point { dist2[i].max(1e-4) } else { 1.0 };
        let sh = shadow[i];
        // (a sun's q of 1 divides exactly: no branch in the loop)
        let (cr, cg, cb) = (c[0] / q, c[1] / q, c[2] / q);
        let spec = specular[i] * pow[i] * cos;
        let d = diffuse[i];
        r[i] += (ar[i] * d * cos + spec) * (cr * sh);
        g[i] += (ag[i] * d * cos + spec) * (cg * sh);
        b[i] += (ab[i] * d * cos + spec) * (cb * sh);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seeded;

    /// The per-hit loop these passes replace, over `Vec3`s.
    fn per_hit(light: &Light, p: Vec3, n: Vec3, v: Vec3, surface: (Vec3, f32, f32, f32), shadow: f32) -> Vec3 {
        let (albedo, diffuse, specular, shininess) = surface;
        let (l, _) = light.toward(p);
        if n.dot(l) <= 0.0 || shadow == 0.0 {
            return Vec3::ZERO;
        }
        let h = (l - v).normalize_or_zero();
        let pow = specular::pow_unit(n.dot(h), shininess);
        let ndl = n.dot(l).max(0.0);
        let rad = light.radiance(p) * shadow;
        (albedo * diffuse * ndl + Vec3::splat(specular * pow * ndl)) * rad
    }

    #[test]
    fn the_passes_are_the_per_hit_loop_to_the_last_bit() {
        let mut next = seeded::uniform(0x11a7);
        let mut unit = || Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize_or(Vec3::Y);
        let hits = 333;
        let p: Vec<Vec3> = (0..hits).map(|_| unit() * 3.0).collect();
        let n: Vec<Vec3> = (0..hits).map(|_| unit()).collect();
        let v: Vec<Vec3> = (0..hits).map(|_| unit()).collect();
        let mut next = seeded::uniform(0x11a8);
        let mut s = Surfaces::new(&p, &n, &v);
        s.albedo = [0, 1, 2].map(|_| (0..hits).map(|_| next()).collect());
        s.diffuse = (0..hits).map(|_| next()).collect();
        s.specular = (0..hits).map(|_| next()).collect();
        s.shininess = (0..hits).map(|_| 1.0 + 100.0 * next()).collect();
        // (a third in shadow, a third half lit)
        let shadow: Vec<f32> = (0..hits).map(|i| [0.0, 0.5, 1.0][i % 3]).collect();
        let lights = [
            Light::sun(Vec3::new(-0.6, 0.75, -0.35)),
            Light { intensity: 3.0, color: Vec3::new(1.0, 0.85, 0.6), ..Light::point(Vec3::new(3.0, 3.0, -3.0), 1.0) },
            // (one point light at a hit: its direction is straight up there)
            Light::point(p[7], 2.0),
        ];
        for light in &lights {
            let t = toward(light, &s);
            // as the shader does: a hit facing away gets no shadow factor
            let sh: Vec<f32> = (0..hits).map(|i| if t.ndl[i] > 0.0 { shadow[i] } else { 0.0 }).collect();
            let mut col = [vec![0.25; hits], vec![0.5; hits], vec![0.75; hits]];
            add_light(light, &s, &t, &sh, &mut col, &mut Vec::new());
            for i in 0..hits {
                let albedo = Vec3::new(s.albedo[0][i], s.albedo[1][i], s.albedo[2][i]);
                let want = Vec3::new(0.25, 0.5, 0.75)
                    + per_hit(light, p[i], n[i], v[i], (albedo, s.diffuse[i], s.specular[i], s.shininess[i]), sh[i]);
                let got = Vec3::new(col[0][i], col[1][i], col[2][i]);
                assert_eq!(got.to_array().map(f32::to_bits), want.to_array().map(f32::to_bits), "{light:?}, hit {i}");
                assert_eq!(t.dist(i), light.toward(p[i]).1, "{light:?}, hit {i}");
            }
        }
    }
}

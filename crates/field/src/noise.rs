//! Lattice noise: value noise and Perlin gradient noise in 2D and 3D, seeded.
//!
//! Noise is a fused tape op (one op, not dozens of arithmetic ops) because its
//! lattice hashing needs integer arithmetic that the float tape does not have.
//! Each kind carries a Lipschitz bound, so that displaced fields still trace
//! safely: value noise's is proved, gradient noise's measured with a 25% margin
//! (both derived below, and tested on fresh points). Hashing is integer-only and branch-free, so the batch
//! evaluator vectorizes it, and a seed always gives the same field on every machine.
//! fBm is not a kind: it is a sum of scaled noise ops built by [`crate::Noise`].

/// Which lattice noise to evaluate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NoiseKind {
    /// Value noise over (x, y): hashed lattice values in [−1, 1], quintic interpolation.
    Value2,
    /// Value noise over (x, y, z).
    Value3,
    /// Perlin gradient noise over (x, y): 8 unit gradients, quintic interpolation.
    Perlin2,
    /// Perlin gradient noise over (x, y, z): the 12 cube-edge gradients.
    Perlin3,
}

/// The derivative bound of the quintic fade `6t⁵ − 15t⁴ + 10t³` (at t = ½).
const FADE_SLOPE: f32 = 1.875;

impl NoiseKind {
    /// A Lipschitz bound of this noise (gradient norm over all of space).
    ///
    /// Value noise (proved): along one axis it is a convex blend (over the other
    /// axes) of fade-interpolations between lattice values at most 2 apart, so
    /// |∂n/∂x| ≤ 2·1.875 = 3.75 and |∇n| ≤ 3.75·√dims.
    ///
    /// Gradient noise (measured): the proved bound by the same argument,
    /// `(2·1.875·max|g·d| + 1)·√dims` (8.9 in 2D, 14.7 in 3D), is four to five
    /// times the true maximum, and every displaced field pays for it in steps. We
    /// use the largest gradient norm found (2.00 in 2D on 3 million random points;
    /// 3.75 in 3D, twice the fade's slope, near (4.5, 682.5, 491.5) for seed 0,
    /// where 3 million random points found only 3.08) with a 25% margin; the test
    /// `lipschitz_and_amplitude_bounds_hold` checks it on fresh points and at that
    /// one, and displaced fields report `Exactness::Bound`.
    pub fn lipschitz(self) -> f32 {
        match self {
            NoiseKind::Value2 => 2.0 * FADE_SLOPE * std::f32::consts::SQRT_2,
            NoiseKind::Value3 => 2.0 * FADE_SLOPE * 1.732_050_8,
            NoiseKind::Perlin2 => 2.0 * 1.25,
            NoiseKind::Perlin3 => 3.75 * 1.25,
        }
    }

    /// A bound on |n| (value noise interpolates values in [−1, 1]; gradient noise is
    /// bounded by Σ w·|g·d| ≤ max|g·d|).
    pub fn amplitude(self) -> f32 {
        match self {
            NoiseKind::Value2 | NoiseKind::Value3 => 1.0,
            NoiseKind::Perlin2 => std::f32::consts::SQRT_2,
            NoiseKind::Perlin3 => 2.0,
        }
    }

    /// The standard deviation of this noise over space, measured (on a million
    /// seeded points, three seeds, within 0.1% of each other; the mean is 0): the
    /// scale a pattern maps its colours by, where the bound ([`amplitude`](Self::amplitude))
    /// is reached almost nowhere (for Perlin noise it is 7.4 deviations out in 3D).
    /// The test `deviations_hold` checks them on fresh points.
    pub fn deviation(self) -> f32 {
        match self {
            NoiseKind::Value2 => 0.452,
            NoiseKind::Value3 => 0.401,
            NoiseKind::Perlin2 => 0.216,
            NoiseKind::Perlin3 => 0.270,
        }
    }

    /// Whether this kind reads z.
    pub fn is_3d(self) -> bool {
        matches!(self, NoiseKind::Value3 | NoiseKind::Perlin3)
    }
}

/// Evaluate noise of `kind` at a point.
#[inline(always)]
pub fn eval(kind: NoiseKind, seed: u32, x: f32, y: f32, z: f32) -> f32 {
    match kind {
        NoiseKind::Value2 => value2(seed, x, y),
        NoiseKind::Value3 => value3(seed, x, y, z),
        NoiseKind::Perlin2 => perlin2(seed, x, y),
        NoiseKind::Perlin3 => perlin3(seed, x, y, z),
    }
}

/// An integer hash (a PCG-style permutation of the lattice coordinates and seed).
#[inline(always)]
fn hash(seed: u32, x: i32, y: i32, z: i32) -> u32 {
    let mut h = seed
        .wrapping_mul(0x9E37_79B9)
        .wrapping_add((x as u32).wrapping_mul(0x85EB_CA6B))
        .wrapping_add((y as u32).wrapping_mul(0xC2B2_AE35))
        .wrapping_add((z as u32).wrapping_mul(0x27D4_EB2F));
    h ^= h >> 15;
    h = h.wrapping_mul(0x2C1B_3C6D);
    h ^= h >> 12;
    h = h.wrapping_mul(0x297A_2D39);
    h ^= h >> 15;
    h
}

/// A hashed lattice value in [−1, 1].
#[inline(always)]
fn lattice(seed: u32, x: i32, y: i32, z: i32) -> f32 {
    (hash(seed, x, y, z) >> 8) as f32 * (2.0 / 16_777_215.0) - 1.0
}

#[inline(always)]
fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

#[inline(always)]
fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

/// Split a coordinate into its lattice cell (clamped to the i32 range) and fraction.
#[inline(always)]
fn cell(v: f32) -> (i32, f32) {
    let f = v.floor();
    (f.clamp(-2.0e9, 2.0e9) as i32, v - f)
}

#[inline(always)]
fn value2(seed: u32, x: f32, y: f32) -> f32 {
    let (ix, fx) = cell(x);
    let (iy, fy) = cell(y);
    let (u, v) = (fade(fx), fade(fy));
    let a = lerp(lattice(seed, ix, iy, 0), lattice(seed, ix + 1, iy, 0), u);
    let b = lerp(lattice(seed, ix, iy + 1, 0), lattice(seed, ix + 1, iy + 1, 0), u);
    lerp(a, b, v)
}

#[inline(always)]
fn value3(seed: u32, x: f32, y: f32, z: f32) -> f32 {
    let (ix, fx) = cell(x);
    let (iy, fy) = cell(y);
    let (iz, fz) = cell(z);
    let (u, v, w) = (fade(fx), fade(fy), fade(fz));
    let l = |dx, dy, dz| lattice(seed, ix + dx, iy + dy, iz + dz);
    let a = lerp(lerp(l(0, 0, 0), l(1, 0, 0), u), lerp(l(0, 1, 0), l(1, 1, 0), u), v);
    let b = lerp(lerp(l(0, 0, 1), l(1, 0, 1), u), lerp(l(0, 1, 1), l(1, 1, 1), u), v);
    lerp(a, b, w)
}

/// Dot of one of 8 unit gradients (chosen by the hash) with (x, y).
#[inline(always)]
fn grad2(h: u32, x: f32, y: f32) -> f32 {
    const D: f32 = std::f32::consts::FRAC_1_SQRT_2;
    let (gx, gy) = match h & 7 {
        0 => (1.0, 0.0),
        1 => (-1.0, 0.0),
        2 => (0.0, 1.0),
        3 => (0.0, -1.0),
        4 => (D, D),
        5 => (-D, D),
        6 => (D, -D),
        _ => (-D, -D),
    };
    gx * x + gy * y
}

/// Dot of one of the 12 cube-edge gradients (Perlin 2002) with (x, y, z).
#[inline(always)]
fn grad3(h: u32, x: f32, y: f32, z: f32) -> f32 {
    let h = h % 12;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 { y } else { z };
    (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
}

#[inline(always)]
fn perlin2(seed: u32, x: f32, y: f32) -> f32 {
    let (ix, fx) = cell(x);
    let (iy, fy) = cell(y);
    let (u, v) = (fade(fx), fade(fy));
    let g = |dx: i32, dy: i32| grad2(hash(seed, ix + dx, iy + dy, 0), fx - dx as f32, fy - dy as f32);
    lerp(lerp(g(0, 0), g(1, 0), u), lerp(g(0, 1), g(1, 1), u), v)
}

#[inline(always)]
fn perlin3(seed: u32, x: f32, y: f32, z: f32) -> f32 {
    let (ix, fx) = cell(x);
    let (iy, fy) = cell(y);
    let (iz, fz) = cell(z);
    let (u, v, w) = (fade(fx), fade(fy), fade(fz));
    let g = |dx: i32, dy: i32, dz: i32| {
        grad3(hash(seed, ix + dx, iy + dy, iz + dz), fx - dx as f32, fy - dy as f32, fz - dz as f32)
    };
    let a = lerp(lerp(g(0, 0, 0), g(1, 0, 0), u), lerp(g(0, 1, 0), g(1, 1, 0), u), v);
    let b = lerp(lerp(g(0, 0, 1), g(1, 0, 1), u), lerp(g(0, 1, 1), g(1, 1, 1), u), v);
    lerp(a, b, w)
}

/// The mean and the standard deviation of samples (for the tests of noise
/// deviations, here and in `noise_field`).
#[cfg(test)]
pub(crate) fn mean_and_deviation(v: &[f64]) -> (f64, f64) {
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    (mean, (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Rng(u64);
    impl Rng {
        fn f(&mut self) -> f32 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((self.0 >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
        }
    }

    const KINDS: [NoiseKind; 4] = [NoiseKind::Value2, NoiseKind::Value3, NoiseKind::Perlin2, NoiseKind::Perlin3];

    #[test]
    fn deviations_hold() {
        // fresh seeded points over many lattice cells, and a seed of their own
        let mut r = Rng(0x5d_e71a);
        for k in KINDS {
            let v: Vec<f64> =
                (0..200_000).map(|_| eval(k, 99, r.f() * 300.0, r.f() * 300.0, r.f() * 300.0) as f64).collect();
            let (mean, sd) = mean_and_deviation(&v);
            assert!(mean.abs() < 0.01, "{k:?}: mean {mean}");
            assert!(
                (sd / k.deviation() as f64 - 1.0).abs() < 0.03,
                "{k:?}: deviation {sd}, taken as {}",
                k.deviation()
            );
        }
    }

    #[test]
    fn deterministic_and_seeded() {
        for k in KINDS {
            let a = eval(k, 7, 1.3, -2.7, 0.4);
            assert_eq!(a, eval(k, 7, 1.3, -2.7, 0.4));
            assert_ne!(a, eval(k, 8, 1.3, -2.7, 0.4));
        }
    }

    #[test]
    fn lipschitz_and_amplitude_bounds_hold() {
        let mut r = Rng(42);
        for k in KINDS {
            let l = k.lipschitz();
            for _ in 0..200_000 {
                let p = [r.f() * 20.0, r.f() * 20.0, r.f() * 20.0];
                let d = [r.f() * 0.01, r.f() * 0.01, r.f() * 0.01];
                let a = eval(k, 3, p[0], p[1], p[2]);
                let b = eval(k, 3, p[0] + d[0], p[1] + d[1], p[2] + d[2]);
                let dist = if k.is_3d() {
                    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                } else {
                    (d[0] * d[0] + d[1] * d[1]).sqrt()
                };
                assert!((a - b).abs() <= l * dist + 1e-5, "{k:?}");
                assert!(a.abs() <= k.amplitude() + 1e-5, "{k:?} amplitude {a}");
            }
        }
        // the steepest place found for 3D gradient noise (seed 0): a secant
        // across it of 3.75, well above what random points find
        let (p, h) = ([4.5, 682.5, 491.5], 0.02);
        let secant = (0..3)
            .map(|i| {
                let (mut lo, mut hi) = (p, p);
                lo[i] -= h;
                hi[i] += h;
                let g =
                    eval(NoiseKind::Perlin3, 0, hi[0], hi[1], hi[2]) - eval(NoiseKind::Perlin3, 0, lo[0], lo[1], lo[2]);
                (g / (2.0 * h)).powi(2)
            })
            .sum::<f32>()
            .sqrt();
        assert!(secant > 3.7 && secant <= NoiseKind::Perlin3.lipschitz(), "{secant}");
    }
}

//! Branch-free elementary functions shared by every evaluator.
//!
//! The point, batch and tree-walking evaluators must agree to the last few ulps, and
//! the batch evaluator must vectorize. `std`'s `sin`/`atan2` call libm per lane, which
//! blocks vectorization and may differ between platforms, so all evaluators use these
//! polynomial versions instead (absolute error below 1e-6 for `sin`/`cos` on
//! |x| < 1e4, below 1e-5 rad for `atan2`). The smooth min lives here for the same
//! reason: one definition, which the point and batch evaluators, the interval
//! pass's corners and the simplifier's folding all compute bit for bit.

use std::f32::consts::{FRAC_PI_2, PI};

/// GLSL-style sign: −1, 0 or +1.
#[inline(always)]
pub fn sign(x: f32) -> f32 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Sine by Cody–Waite range reduction to [−π/2, π/2] and a degree-11 odd polynomial.
#[inline(always)]
pub fn sin(x: f32) -> f32 {
    // reduce: x = k·π + r with |r| ≤ π/2
    let k = (x * (1.0 / PI) + 0.5).floor();
    sin_reduced((x - k * 3.140_625) - k * 9.676_536e-4, k)
}

/// `(−1)^k · sin(r)` for |r| ≤ π/2: the Taylor polynomial (error < 6e-8 there).
#[inline(always)]
fn sin_reduced(r: f32, k: f32) -> f32 {
    let r2 = r * r;
    let p = r
        * (1.0
            + r2 * (-1.0 / 6.0
                + r2 * (1.0 / 120.0 + r2 * (-1.0 / 5040.0 + r2 * (1.0 / 362_880.0 + r2 * (-1.0 / 39_916_800.0))))));
    // sin(kπ + r) = (−1)^k sin(r), held to [−1, 1]: past about 1e7 radians the
    // reduction leaves |r| beyond π/2 (x's own rounding is more than π there),
    // where the polynomial grows without bound, and the interval evaluator
    // takes [−1, 1] for a wide argument
    let parity = k - 2.0 * (k * 0.5).floor();
    (p * (1.0 - 2.0 * parity)).clamp(-1.0, 1.0)
}

/// Natural logarithm by exponent extraction and an odd series in
/// `s = (m − 1)/(m + 1)` for the mantissa m in [√½, √2) (relative error < 1e-7).
#[inline(always)]
pub fn ln(x: f32) -> f32 {
    let bits = x.to_bits();
    // split x = m · 2^e with m in [1, 2), then move m into [√½, √2)
    let mut e = ((bits >> 23) & 0xff) as i32 - 127;
    let mut m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    if m > std::f32::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let l = 2.0 * s * (1.0 + s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0 + s2 * (1.0 / 9.0)))));
    let r = e as f32 * std::f32::consts::LN_2 + l;
    // the special cases of ln: 0 → −∞, negative or NaN → NaN, ∞ → ∞, subnormals → below ln(f32::MIN_POSITIVE)
    if x > 0.0 && x < f32::INFINITY {
        if bits < 0x0080_0000 { -87.5 } else { r }
    } else if x == 0.0 {
        f32::NEG_INFINITY
    } else if x == f32::INFINITY {
        f32::INFINITY
    } else {
        f32::NAN
    }
}

/// Cosine as `sin(x + π/2)`, with π/2 added after the range reduction: adding it
/// to x first rounds away up to half an ulp of x (3e-5 at |x| ≈ 1000).
#[inline(always)]
pub fn cos(x: f32) -> f32 {
    // x + π/2 = k·π + r with |r| ≤ π/2
    let k = (x * (1.0 / PI) + 1.0).floor();
    sin_reduced(((x - k * 3.140_625) - k * 9.676_536e-4) + FRAC_PI_2, k)
}

/// `atan2(y, x)` by octant reduction and a degree-11 odd polynomial for atan on [0, 1].
#[inline(always)]
pub fn atan2(y: f32, x: f32) -> f32 {
    let ax = x.abs();
    let ay = y.abs();
    let mx = ax.max(ay);
    let mn = ax.min(ay);
    // the ratio in [0, 1] (0 at the origin)
    let a = if mx > 0.0 { mn / mx } else { 0.0 };
    let s = a * a;
    let mut r = a
        * (0.999_977_26
            + s * (-0.332_623_47 + s * (0.193_543_46 + s * (-0.116_432_87 + s * (0.052_653_32 + s * -0.011_721_2)))));
    // unfold the octants
    if ay > ax {
        r = FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 { -r } else { r }
}

/// Quilez's polynomial smooth minimum of `a` and `b` with radius `k` (> 0): the
/// value of the tape's smooth-min op in every evaluator, bit for bit.
///
/// It is `mix(b, a, h) − k·h·(1 − h)` with `h = clamp((b − a)/2k + 1/2, 0, 1)`,
/// written as `min(a, b)` minus a bulge that vanishes once `|a − b| ≥ k`, so that a
/// NaN side gives the other (as `min` does) and the bulge never exceeds `k/4`.
/// It rises with both operands (its gradient is `(h, 1 − h)`), so over a box its
/// bounds are its values at the corners ([`crate::IntervalEval`]); as rounded,
/// to within about an ulp of `|value| + k`.
#[inline(always)]
pub fn smooth_min(a: f32, b: f32, k: f32) -> f32 {
    // (dividing by k, not multiplying by 1/k: a subnormal k would make 1/k infinite)
    let q = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - q * q * (0.25 * k)
}

#[cfg(test)]
mod tests {

    #[test]
    fn the_smooth_min_rises_with_its_operands_to_within_the_intervals_slack() {
        // (seeded; one ulp up in either operand never lowers the rounded blend by
        // more than the slack `IntervalEval` widens its corners by, and a side k
        // below the other is the blend bit for bit)
        let mut s = 0x5eed_5a1du64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 40) as f32 / (1u64 << 24) as f32
        };
        let mut worst = 0.0f32;
        for _ in 0..200_000 {
            let k = 0.001 + 2.0 * next();
            let a = (next() - 0.5) * 4.0 * k;
            let b = a + (next() - 0.5) * 3.0 * k;
            let v = smooth_min(a, b, k);
            for (x, y) in [(a.next_up(), b), (a, b.next_up())] {
                let dip = (v - smooth_min(x, y, k)) / ((v.abs() + k) * f32::EPSILON);
                worst = worst.max(dip);
            }
            if b - a > k {
                assert_eq!(smooth_min(a, b, k).to_bits(), a.to_bits(), "{a} {b} {k}");
            }
        }
        assert!(worst < 8.0, "a dip of {worst} ε·(|v| + k)");
    }
    use super::*;

    #[test]
    fn sin_cos_match_std() {
        let mut x = -1000.0f32;
        while x < 1000.0 {
            assert!((sin(x) - x.sin()).abs() < 2e-5, "sin {x}");
            assert!((cos(x) - x.cos()).abs() < 2e-5, "cos {x}");
            x += 0.0137;
        }
        // (and never leave [−1, 1], however large the angle)
        let mut x = 1e6f32;
        while x < 3e38 {
            for v in [sin(x), cos(x), sin(-x), cos(-x)] {
                assert!((-1.0..=1.0).contains(&v), "{x}: {v}");
            }
            x *= 1.013;
        }
    }

    #[test]
    fn ln_matches_std() {
        let mut x = 1e-30f32;
        while x < 1e30 {
            assert!((ln(x) - x.ln()).abs() <= 2e-6 * x.ln().abs().max(1.0), "ln {x}");
            x *= 1.37;
        }
        assert_eq!(ln(0.0), f32::NEG_INFINITY);
        assert!(ln(-1.0).is_nan());
    }

    #[test]
    fn atan2_matches_std() {
        for i in 0..2000 {
            let t = i as f32 * 0.00314159 * 2.0;
            for r in [1e-3f32, 0.5, 3.0, 1e4] {
                let (y, x) = (r * t.sin(), r * t.cos());
                assert!((atan2(y, x) - y.atan2(x)).abs() < 2e-5, "atan2 {y} {x}");
            }
        }
        assert_eq!(atan2(0.0, 0.0), 0.0);
    }
}

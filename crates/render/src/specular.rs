//! The Blinn-Phong specular power `(n·h)^s` of a whole batch of hits in one
//! vectorized pass: `2^(s · log2 x)` with polynomial `log2` and `exp2`.
//!
//! Rejected: `f32::powf` per hit inside the shading loop. Each is a libm call
//! that keeps the loop scalar; they were 5% of a showcase frame (8% of one
//! without shadows). Also rejected: a table of powers, since blended
//! shininess is continuous. The polynomials are good to about 1e-6 relative
//! wherever the power is above 1e-3, far below one level of an 8-bit image.

use sdfray_field::multiversion;

/// 2 / ln 2: `log2 m = (2 / ln 2) · atanh z` with `z = (m − 1) / (m + 1)`.
const LOG2_SCALE: f32 = std::f32::consts::LOG2_E * 2.0;

/// `x^s` for `x` in [0, 1] and `s > 0` (`x ≤ 0` gives exactly 0, a subnormal `x`
/// is read as 2^-126): shininess powers here, and the sRGB curve's `1 / 2.4` in
/// [`crate::color`] (above its linear segment, so never near 2^-126).
#[inline(always)]
pub(crate) fn pow_unit(x: f32, s: f32) -> f32 {
    // split x = m · 2^e with m in [√½, √2)
    let bits = x.max(f32::MIN_POSITIVE).to_bits();
    let e = ((bits >> 23) as i32 - 127) as f32;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let high = m > std::f32::consts::SQRT_2;
    let (m, e) = (if high { m * 0.5 } else { m }, if high { e + 1.0 } else { e });
    // log2 m by the atanh series (|z| ≤ 0.172: the z¹¹ term is below 1e-9)
    let z = (m - 1.0) / (m + 1.0);
    let z2 = z * z;
    let series = 1.0 + z2 * (1.0 / 3.0 + z2 * (1.0 / 5.0 + z2 * (1.0 / 7.0 + z2 * (1.0 / 9.0))));
    let log2x = e + LOG2_SCALE * z * series;
    // 2^y = 2^k · 2^f with k the nearest integer, |f| ≤ ½ (y is held at −126 or
    // above: a power below 2^-126 comes out as 2^-126, about 1e-38)
    let y = (s * log2x).max(-126.0);
    let k = (y + 0.5).floor();
    let f = (y - k) * std::f32::consts::LN_2;
    // e^f by Taylor to f⁷ (|f| ≤ 0.35: the f⁸ term is below 6e-9)
    let p = 1.0
        + f * (1.0
            + f * (1.0 / 2.0
                + f * (1.0 / 6.0 + f * (1.0 / 24.0 + f * (1.0 / 120.0 + f * (1.0 / 720.0 + f * (1.0 / 5040.0)))))));
    // (2^k from k + 127 read off the mantissa of k + 127 + 2^23: integer bit
    // operations that vectorize, where a float-to-int cast would not)
    let biased = (k + (127.0 + 8_388_608.0)).to_bits() & 0x007f_ffff;
    let scale = f32::from_bits(biased << 23);
    if x > 0.0 { p * scale } else { 0.0 }
}

// `unit_powers(x, s)`: `x[k] ← x[k]^s[k]` for every `k`, vectorized (see `pow_unit`)
multiversion!(pub(crate) fn unit_powers(x: &mut [f32], s: &[f32]) -> () => powers);

#[inline(always)]
fn powers(x: &mut [f32], s: &[f32]) {
    for (x, &s) in x.iter_mut().zip(s) {
        *x = pow_unit(*x, s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seeded;

    #[test]
    fn powers_match_powf_on_seeded_samples() {
        let mut next = seeded::uniform(0x5bec);
        for _ in 0..200_000 {
            let x = next();
            let s = 1.0 + 255.0 * next();
            let (got, want) = (pow_unit(x, s), x.powf(s));
            // relative where the power shows, absolute where it is negligible
            assert!((got - want).abs() <= 2e-6 * want + 1e-9, "{x}^{s}: {got} against {want}");
        }
    }

    #[test]
    fn the_ends_are_exact_enough() {
        assert_eq!(pow_unit(0.0, 8.0), 0.0);
        assert_eq!(pow_unit(-0.5, 8.0), 0.0);
        assert!((pow_unit(1.0, 200.0) - 1.0).abs() < 1e-6);
        assert!(pow_unit(f32::MIN_POSITIVE, 1.0) <= 1e-37);
        // the batch pass is the scalar function, lane for lane
        let mut x = vec![0.0, 0.25, 0.5, 0.999, 1.0, 0.1, 0.7, 0.3, 0.9];
        let s = vec![1.0, 2.0, 32.0, 128.0, 7.5, 3.0, 64.0, 1.5, 10.0];
        let want: Vec<f32> = x.iter().zip(&s).map(|(&x, &s)| pow_unit(x, s)).collect();
        unit_powers(&mut x, &s);
        for (g, w) in x.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-7 * w.abs(), "{g} against {w}");
        }
    }
}

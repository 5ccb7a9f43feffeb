//! Colour transforms: tone mapping, the sRGB transfer function, and the heatmap
//! used for step-count images.
//!
//! Rejected: a lookup table for the sRGB curve (a table per precision, and a
//! gather per channel that does not vectorize; the display pass in `encode`
//! computes it with a vectorized polynomial power instead).

use crate::settings::Tonemap;
use glam::Vec3;

/// The largest component of a colour (of a light, a material, the sky or the
/// fog), and the largest diffuse, specular, ambient or exposure: with a light's
/// intensity at most [`crate::MAX_INTENSITY`], every product of the
/// shading stays finite (radiance of at most 1e12 / 1e-4 times a colour, a
/// diffuse and a specular of 1e6 each).
pub const MAX_COLOR: f32 = 1e6;

/// Whether every component of `c` lies in [0, [`MAX_COLOR`]] (a NaN does not).
pub fn in_range(c: Vec3) -> bool {
    c.is_finite() && c.min_element() >= 0.0 && c.max_element() <= MAX_COLOR
}

/// The message for a colour that is not [`in_range`]: `WHAT must be between 0
/// and 1e6 in every component, got [..]`.
pub fn out_of_range(what: &str, c: Vec3) -> String {
    format!("{what} must be between 0 and 1e6 in every component, got {}", sdfray_field::readable_all(&c.to_array()))
}

/// [`tonemap`] of one channel (every curve acts on each channel alone), for
/// passes over plain `f32`s.
#[inline(always)]
pub(crate) fn tonemap1(x: f32, t: Tonemap, exposure: f32) -> f32 {
    // (a radiance past 1e18 is white in every curve: capped so that the curves'
    // squares stay finite, and an infinite one does not become NaN; NaN and −0
    // go to +0, where `f32::clamp` would keep a NaN for the clamp curve's `min` to
    // turn white)
    let c = x * exposure;
    let c = if c > 0.0 { c } else { 0.0 };
    let c = if c < 1e18 { c } else { 1e18 };
    match t {
        Tonemap::Clamp => c.min(1.0),
        Tonemap::Reinhard => c / (1.0 + c),
        Tonemap::Aces => {
            // Narkowicz 2015 fit of the ACES reference rendering transform
            let (a, b, cc, d, e) = (2.51, 0.03, 2.43, 0.59, 0.14);
            ((c * (a * c + b)) / (c * (cc * c + d) + e)).clamp(0.0, 1.0)
        }
    }
}

/// [`srgb_encode`] with the power as [`crate::specular::pow_unit`]'s polynomial,
/// which vectorizes (within about 2e-7 of `powf`: a value that lands that close
/// to the middle between two 8-bit levels may round to the other one).
#[inline(always)]
pub(crate) fn srgb_encode_unit(v: f32) -> f32 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.003_130_8 { v * 12.92 } else { 1.055 * crate::specular::pow_unit(v, 1.0 / 2.4) - 0.055 }
}

/// Tone map linear radiance to [0, 1].
pub fn tonemap(c: Vec3, t: Tonemap, exposure: f32) -> Vec3 {
    c.map(|x| tonemap1(x, t, exposure))
}

/// The sRGB transfer function (linear → encoded), per component.
pub fn srgb_encode(v: f32) -> f32 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.003_130_8 { v * 12.92 } else { 1.055 * v.powf(1.0 / 2.4) - 0.055 }
}

/// The inverse sRGB transfer function (encoded → linear).
pub fn srgb_decode(v: f32) -> f32 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.040_45 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) }
}

/// Quantize an encoded [0, 1] value to 8 bits.
pub fn to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// A perceptual heatmap (dark blue → cyan → yellow → red) for t in [0, 1],
/// returned as display (sRGB-encoded) colour.
pub fn heatmap(t: f32) -> Vec3 {
    let t = t.clamp(0.0, 1.0);
    let stops = [
        Vec3::new(0.05, 0.03, 0.25),
        Vec3::new(0.0, 0.45, 0.85),
        Vec3::new(0.1, 0.85, 0.75),
        Vec3::new(0.95, 0.9, 0.2),
        Vec3::new(0.95, 0.15, 0.1),
    ];
    let x = t * (stops.len() - 1) as f32;
    let i = (x.floor() as usize).min(stops.len() - 2);
    stops[i].lerp(stops[i + 1], x - i as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vectorized_srgb_encoding_is_the_scalar_one_to_a_level() {
        let mut next = crate::seeded::uniform(0x5a6b);
        let (mut off, n) = (0, 300_000);
        for k in 0..n {
            // uniform, and crowded near black where the curve is steepest
            let v = if k % 2 == 0 { next() } else { next().powi(6) };
            let (a, b) = (srgb_encode_unit(v), srgb_encode(v));
            assert!((a - b).abs() <= 4e-7, "{v}: {a} against {b}");
            let (qa, qb) = (to_u8(a), to_u8(b));
            assert!(qa.abs_diff(qb) <= 1, "{v}: level {qa} against {qb}");
            off += (qa != qb) as usize;
        }
        assert!(off * 20_000 <= n, "{off} of {n} values on another 8-bit level");
        // and each curve on one channel is the colour curves' `Vec3` form (as they
        // were written before the per-channel one), to the bit, bad values
        // included (NaN is black, not white)
        let reference = |c: Vec3, t: Tonemap, exposure: f32| {
            let c = (c * exposure).clamp(Vec3::ZERO, Vec3::splat(1e18));
            match t {
                Tonemap::Clamp => c.min(Vec3::ONE),
                Tonemap::Reinhard => c / (Vec3::ONE + c),
                Tonemap::Aces => {
                    let (a, b, cc, d, e) = (2.51, 0.03, 2.43, 0.59, 0.14);
                    ((c * (a * c + b)) / (c * (cc * c + d) + e)).clamp(Vec3::ZERO, Vec3::ONE)
                }
            }
        };
        for t in [Tonemap::Clamp, Tonemap::Reinhard, Tonemap::Aces] {
            for e in [1.3, 0.0] {
                for x in [0.0, -0.0, -1.0, 0.01, 0.3, 1.0, 4.0, 1e20, f32::INFINITY, f32::NEG_INFINITY, f32::NAN] {
                    let want = reference(Vec3::splat(x), t, e).x;
                    assert_eq!(tonemap1(x, t, e).to_bits(), want.to_bits(), "{t:?} {x} at exposure {e}");
                }
            }
            assert_eq!(tonemap1(f32::NAN, t, 1.0), 0.0, "{t:?}");
        }
    }

    #[test]
    fn overexposure_is_white_in_every_curve_never_black_or_nan() {
        for t in [Tonemap::Clamp, Tonemap::Reinhard, Tonemap::Aces] {
            for c in [1e3, 1e20, 3e38, f32::INFINITY] {
                let out = tonemap(Vec3::splat(c), t, 1.0);
                assert!(out.is_finite() && out.min_element() > 0.99, "{t:?} at {c}: {out}");
                let out = tonemap(Vec3::splat(1.0), t, c);
                assert!(out.is_finite() && out.min_element() > 0.99, "{t:?} at exposure {c}: {out}");
            }
            assert_eq!(tonemap(Vec3::ZERO, t, 1.0), Vec3::ZERO);
            assert!(tonemap(Vec3::splat(f32::NAN), t, 1.0).is_finite());
        }
    }
}

//! [`Material`]: how a surface reflects light, and procedural patterns.
//!
//! Materials are looked up by the tag the field carries (`Sdf::tag(tag)`);
//! where smooth unions blend two tagged shapes, the renderer blends their
//! materials with the field's blend weights. Colours are linear RGB.
//!
//! Patterns are averaged over each sample's [`Footprint`]: the checker by its
//! exact tent-filtered integral, the noise by fading out the octaves finer than
//! the footprint. Rejected: the material of the nearest shape alone (a smooth
//! blend would show a seam where the tag flips): the weights blend colours as
//! the field blends shapes; and fading the checker to its mean colour with
//! distance (a guess at the footprint that blurs near cells seen at a slant and
//! leaves far ones seen head on aliased).

use crate::color::{MAX_COLOR, in_range, out_of_range};
use crate::footprint::Footprint;
use glam::Vec3;
use sdfray_field::Noise;

/// A procedural colour pattern over the surface.
#[derive(Clone, Debug, PartialEq, Default)]
pub enum Pattern {
    /// The base colour everywhere.
    #[default]
    Solid,
    /// A 3D checkerboard of the base colour and `other`, cells of size `scale`.
    Checker {
        /// The second colour.
        other: Vec3,
        /// Cell size in world units.
        scale: f32,
    },
    /// Blend from the base colour to `other` by a noise field: its mean halfway,
    /// [`NOISE_SPAN`] standard deviations either side (or its bound, if nearer) at
    /// each colour.
    Noise {
        /// The second colour.
        other: Vec3,
        /// The noise.
        noise: Noise,
    },
}

/// A Blinn-Phong material with optional mirror reflection.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Base colour (linear RGB).
    pub color: Vec3,
    /// Diffuse weight.
    pub diffuse: f32,
    /// Specular weight.
    pub specular: f32,
    /// Blinn-Phong exponent.
    pub shininess: f32,
    /// Mirror reflection weight in [0, 1].
    pub reflectivity: f32,
    /// How much the reflection takes the surface's colour, in [0, 1]: 0 a clear
    /// coat (reflects the world as it is: glass, lacquer, water), 1 a metal
    /// (gold reflects in gold).
    pub metallic: f32,
    /// Surface pattern.
    pub pattern: Pattern,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            color: Vec3::splat(0.7),
            diffuse: 1.0,
            specular: 0.3,
            shininess: 32.0,
            reflectivity: 0.0,
            metallic: 0.0,
            pattern: Pattern::Solid,
        }
    }
}

impl Material {
    /// A default material of colour `color`.
    pub fn color(color: Vec3) -> Material {
        Material { color, ..Material::default() }
    }

    /// Check the parameters.
    pub fn validate(&self) -> Result<(), String> {
        // (bounded so that shading stays finite: see `color::MAX_COLOR`)
        let ok = |v: f32| v.is_finite() && (0.0..=MAX_COLOR).contains(&v);
        if !in_range(self.color) {
            return Err(out_of_range("material: color", self.color));
        }
        for (name, v) in [("diffuse", self.diffuse), ("specular", self.specular)] {
            if !ok(v) {
                return Err(format!("material: {name} must be between 0 and 1e6, got {}", sdfray_field::readable(v)));
            }
        }
        if !(self.shininess.is_finite() && self.shininess >= 1.0 && self.shininess <= 10_000.0) {
            return Err(format!("material: shininess must be between 1 and 10000, got {}", self.shininess));
        }
        if !(0.0..=1.0).contains(&self.reflectivity) {
            return Err(format!("material: reflectivity must be between 0 and 1, got {}", self.reflectivity));
        }
        if !(0.0..=1.0).contains(&self.metallic) {
            return Err(format!("material: metallic must be between 0 and 1, got {}", self.metallic));
        }
        match &self.pattern {
            Pattern::Solid => Ok(()),
            Pattern::Checker { other, scale } => {
                if !in_range(*other) {
                    Err(out_of_range("material: checker other", *other))
                } else if !(scale.is_finite() && *scale > 0.0) {
                    Err(format!("material: checker scale must be positive and finite, got {scale}"))
                } else {
                    Ok(())
                }
            }
            Pattern::Noise { other, noise } => {
                noise.validate().map_err(|e| e.to_string())?;
                if in_range(*other) { Ok(()) } else { Err(out_of_range("material: noise_pattern other", *other)) }
            }
        }
    }

    /// The albedo at world point `p`.
    pub fn albedo(&self, p: Vec3) -> Vec3 {
        self.albedo_over(p, &Footprint::POINT)
    }

    /// The albedo at `p` averaged over a sample's footprint `f` there: the checker
    /// by its exact integral under a tent of the footprint box's spread (its
    /// variance: half-width w/√2; a box's average rings), so a pixel
    /// that spans many cells takes their average rather than the colour of one;
    /// the noise pattern with the octaves finer than the footprint's size faded
    /// out ([`Noise::eval_over`], an approximation).
    pub fn albedo_over(&self, p: Vec3, f: &Footprint) -> Vec3 {
        self.prepare().albedo_over(p, f)
    }

    /// The material ready to colour many points: what its pattern needs of the
    /// whole material, worked out once (a noise's span sums over its octaves).
    pub(crate) fn prepare(&self) -> Prepared<'_> {
        let span = match &self.pattern {
            Pattern::Noise { noise, .. } => (NOISE_SPAN * noise.deviation()).min(noise.amplitude()).max(1e-6),
            Pattern::Solid | Pattern::Checker { .. } => 1.0,
        };
        Prepared { m: self, span }
    }
}

/// A [`Material`] with what its pattern needs of it worked out ([`Material::prepare`]).
pub(crate) struct Prepared<'a> {
    m: &'a Material,
    /// A noise pattern's span: the noise's value at either colour.
    span: f32,
}

impl Prepared<'_> {
    /// [`Material::albedo_over`].
    pub fn albedo_over(&self, p: Vec3, f: &Footprint) -> Vec3 {
        let m = self.m;
        match &m.pattern {
            Pattern::Solid => m.color,
            Pattern::Checker { other, scale } => {
                // the parity is the product of one square wave per axis (+1 on even
                // cells), and the filter a product of one tent per axis: its average
                // is the product of theirs
                let (q, w) = (p / *scale, f.widths / *scale);
                let s = square_wave(q.x, w.x) * square_wave(q.y, w.y) * square_wave(q.z, w.z);
                // (exactly one colour or the other where the wave is ±1)
                let t = 0.5 + 0.5 * s;
                m.color * t + *other * (1.0 - t)
            }
            Pattern::Noise { other, noise } => {
                // the noise's mean at the middle, `NOISE_SPAN` deviations either
                // side (or its bound, if nearer) at each colour; the octaves finer
                // than the footprint faded out
                let n = noise.eval_over(p, f.size) / self.span;
                m.color.lerp(*other, (n * 0.5 + 0.5).clamp(0.0, 1.0))
            }
        }
    }
}

/// How many standard deviations of its noise a noise pattern spans from its
/// mean to each of its colours, at most the noise's bound (clamped past them:
/// about 1% of the surface for Perlin noise and for sums of octaves, nothing for
/// one octave of value noise, whose bound is 2.2 and 2.5 deviations out in 2D and
/// 3D). The bound alone would be the exact span, but Perlin noise reaches it
/// almost nowhere (7.4 deviations out in 3D, 6.5 in 2D): mapped by it, a pattern
/// kept to the middle third of its two colours' range on 98% of the surface, and
/// fBm sums, whose bound adds the octaves' amplitudes while their deviations add
/// in squares, less still.
pub const NOISE_SPAN: f32 = 2.5;

/// Filters (in cells: a box's width, a tent's half-width) below this take the
/// square wave's value at the point: differences of nearly equal terms would be
/// rounding, and the average differs from the value only within this of a cell's
/// edge.
const MIN_FILTER: f32 = 1e-3;

/// Past this, an f32 may hold no fraction finer than a half: [`floor_small`]'s
/// trick no longer holds, and a box this wide averages any wave to 0.
const LARGE: f32 = 4_194_304.0;

/// The tent-weighted average about `x` of the square wave that is +1 on the
/// cells `[2k, 2k + 1)` and −1 on the others, for a footprint `w` wide: the
/// tent's half-width is `w/√2`, so that it spreads as far (the same variance) as
/// the box `[x − w/2, x + w/2]`. A box's average rings: it swings by up to
/// `1/w` as the box slides across the cells, which the samples' jitter turns
/// into grain that more samples per pixel make worse (each sample's footprint is
/// a smaller share of its pixel); the tent's swings fall off as `1/w²`.
fn square_wave(x: f32, w: f32) -> f32 {
    // (±∞ or NaN: the point's answer as the unfiltered checker gave it)
    if !x.is_finite() {
        return -1.0;
    }
    let m = in_period(x);
    let a = w * std::f32::consts::FRAC_1_SQRT_2;
    // (a tent this wide averages any wave to 0 but for a millionth; a NaN width is a point)
    if a >= TENT_WIDE {
        return 0.0;
    }
    if a.is_nan() || a < MIN_FILTER {
        return at_point(m);
    }
    if a < 0.5 {
        // at most one cell edge under the tent, the nearest: its two sides
        // weighed by the tent's mass on each (well conditioned, where the
        // second difference below divides rounding by a²)
        let e = floor_small(m + 0.5);
        let d = m - e;
        // (an even edge has the −1 cell before it, an odd one the +1 cell)
        let before = if e == 1.0 { 1.0 } else { -1.0 };
        // the tent's mass past the edge: its CDF at d, from −a to a
        let past = if d <= -a {
            0.0
        } else if d < 0.0 {
            (a + d) * (a + d) / (2.0 * a * a)
        } else if d < a {
            1.0 - (a - d) * (a - d) / (2.0 * a * a)
        } else {
            1.0
        };
        return before - 2.0 * before * past;
    }
    // the second difference of the wave's second integral S₂ across the tent,
    // over a²: S₂ gains 1 a period, and within one it is u²/2 up to u = 1 and
    // 2u − u²/2 − 1 after
    let s2 = |v: f32| {
        let k = floor_small(v * 0.5);
        let u = v - 2.0 * k;
        k + if u <= 1.0 { 0.5 * u * u } else { 2.0 * u - 0.5 * u * u - 1.0 }
    };
    ((s2(m + a) - 2.0 * s2(m) + s2(m - a)) / (a * a)).clamp(-1.0, 1.0)
}

/// Tents wider than this (in cells) average the wave to 0 within a millionth.
const TENT_WIDE: f32 = 1024.0;

/// Finite `x` with its whole periods of 2 taken off, in [0, 2] (to an ulp;
/// exactly, by libm, past `LARGE`, where every x is a multiple of a half): far
/// from the origin a filter's ends would otherwise round to the spacing of x's
/// floats, an error that the division by its width then magnifies.
fn in_period(x: f32) -> f32 {
    if x.abs() < LARGE { x - 2.0 * floor_small(x * 0.5) } else { x.rem_euclid(2.0) }
}

/// The square wave's value at `m` in [0, 2] (unfiltered).
fn at_point(m: f32) -> f32 {
    if m < 1.0 { 1.0 } else { -1.0 }
}

/// The average over `[x − w/2, x + w/2]` of the square wave that is +1 on the
/// cells `[2k, 2k + 1)` and −1 on the others: the difference of its integral, the
/// triangle wave `1 − 2|fract(x/2) − 1/2|`, across the box, over `w`.
#[cfg(test)]
fn box_wave(x: f32, w: f32) -> f32 {
    // (±∞ or NaN: the point's answer as the unfiltered checker gave it)
    if !x.is_finite() {
        return -1.0;
    }
    let m = in_period(x);
    // (a box of every cell, or of more than could be told apart: the mean; a NaN
    // width is a point)
    if w >= LARGE {
        return 0.0;
    }
    if w.is_nan() || w < MIN_FILTER {
        return at_point(m);
    }
    let tri = |v: f32| (v * 0.5 - floor_small(v * 0.5) - 0.5).abs();
    (2.0 * (tri(m - 0.5 * w) - tri(m + 0.5 * w)) / w).clamp(-1.0, 1.0)
}

/// `x.floor()` for `|x| <` [`LARGE`], without the libm call that the baseline
/// x86-64 target makes of it (it has no rounding instruction, and the checker
/// takes seven a hit on a floor, nine in general); −0 comes out as +0.
#[inline]
fn floor_small(x: f32) -> f32 {
    // round to the nearest whole number by adding and taking away 1.5·2^23 (at that
    // magnitude an f32 holds only whole numbers), then step down if that went up
    const MAGIC: f32 = 12_582_912.0;
    let r = (x + MAGIC) - MAGIC;
    if r > x { r - 1.0 } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker() -> Material {
        Material {
            color: Vec3::ONE,
            pattern: Pattern::Checker { other: Vec3::ZERO, scale: 0.5 },
            ..Material::default()
        }
    }

    /// A footprint of box `w` (and no size: the checker reads only the box).
    fn boxed(w: Vec3) -> Footprint {
        Footprint { widths: w, size: 0.0 }
    }

    #[test]
    fn far_from_the_origin_a_small_box_inside_a_cell_is_that_cell() {
        // 5·10³ and 5·10⁴ cells out, where f32 spacing is 5e-4 and 4e-3 of a cell: a
        // box of 0.02 cells well inside one cell is that cell's colour, not grey
        // (rounded to the spacing, the box's ends were off by up to a fifth of it)
        let m = checker();
        for far in [5e3f32, 5e4] {
            for k in 0..50 {
                // (cell centres: scale 0.5, so a cell is 0.5 wide; its centre is at a quarter past)
                let c = Vec3::new(far + k as f32, -far - 3.0 * k as f32, 7.0 + far * 0.5) * 0.5 + 0.25;
                let got = m.albedo_over(c, &boxed(Vec3::splat(0.01)));
                assert!((got - m.albedo(c)).abs().max_element() < 1e-3, "at {c}: {got}");
            }
        }
    }

    #[test]
    fn a_box_of_any_size_at_any_point_gives_a_finite_colour() {
        let m = checker();
        let odd = [f32::INFINITY, f32::NEG_INFINITY, f32::NAN, f32::MAX, 1e30, 0.3];
        for x in odd {
            for w in odd.iter().map(|w| w.abs()).chain([0.0, 1e-3, 0.01]) {
                let c = m.albedo_over(Vec3::new(x, 0.3, -0.7), &boxed(Vec3::splat(w)));
                assert!(c.is_finite() && c.cmpge(Vec3::ZERO).all() && c.cmple(Vec3::ONE).all(), "x {x}, w {w}: {c}");
            }
        }
        // a box of every cell: both colours equally, near the origin and far out
        // (past 2^22 cells too, where every coordinate is whole)
        for p in [Vec3::splat(0.3), Vec3::new(1e7, -3e7, 2.5e6), Vec3::splat(5e3)] {
            assert_eq!(m.albedo_over(p, &boxed(Vec3::splat(f32::INFINITY))), Vec3::splat(0.5), "at {p}");
            let wide = m.albedo_over(p, &boxed(Vec3::splat(2e3)));
            assert!((wide - Vec3::splat(0.5)).abs().max_element() < 1e-3, "at {p}: {wide}");
        }
    }

    #[test]
    fn the_filtered_checker_is_the_checker_s_tent_weighted_average() {
        // seeded footprints of every size from a hundredth of a cell to many
        // cells, flat ones (a floor's) among them: the closed form against the
        // mean of 40³ point samples of the unfiltered checker on a grid over the
        // tents (half-width w/√2 per axis), each weighed by the tents' product
        let m = checker();
        let mut rnd = crate::seeded::uniform(0xc4ec_4e25);
        for k in 0..60 {
            let p = Vec3::new(rnd(), rnd(), rnd()) * 20.0 - 10.0;
            let size = |r: f32| 0.005 * 400f32.powf(r);
            let mut w = Vec3::new(size(rnd()), size(rnd()), size(rnd()));
            if k % 3 == 0 {
                w.y = 0.0;
            }
            let a = w * std::f32::consts::FRAC_1_SQRT_2;
            let n = 40;
            let (mut sum, mut total) = (0.0, 0.0);
            for i in 0..n {
                for j in 0..n {
                    for l in 0..n {
                        // (a sample's place in [−1, 1] across the tent, and its weight)
                        let f = |a: usize| (a as f32 + 0.5) / n as f32 * 2.0 - 1.0;
                        let u = Vec3::new(f(i), f(j), f(l));
                        let weight = (1.0 - u.x.abs()) * (1.0 - u.y.abs()) * (1.0 - u.z.abs());
                        sum += m.albedo(p + a * u).x * weight;
                        total += weight;
                    }
                }
            }
            let (got, want) = (m.albedo_over(p, &boxed(w)).x, sum / total);
            // (the grid's own error: a cell edge crossing it shifts the mean by up
            // to a row of samples per axis)
            assert!((got - want).abs() < 0.04, "at {p} over {w}: {got} against {want}");
        }
    }

    #[test]
    fn the_tent_does_not_ring_as_a_box_does() {
        // slid across the cells, a box 5.3 cells wide swings the wave's average
        // by up to a tenth; the tent of the same spread by well under a hundredth
        let swing = |f: fn(f32, f32) -> f32| (0..400).map(|i| f(i as f32 * 0.01, 5.3).abs()).fold(0.0, f32::max);
        let (boxed, tent) = (swing(box_wave), swing(square_wave));
        assert!(boxed > 0.1 && tent < 0.01, "box {boxed}, tent {tent}");
        // (and both are the wave itself for a tiny footprint, its mean for a huge one)
        for x in [0.25f32, 1.5, -0.7, 13.2] {
            let point = if x.rem_euclid(2.0) < 1.0 { 1.0 } else { -1.0 };
            assert_eq!((square_wave(x, 1e-4), box_wave(x, 1e-4)), (point, point));
            assert_eq!((square_wave(x, 1e9), box_wave(x, 1e9)), (0.0, 0.0));
        }
    }

    #[test]
    fn a_noise_pattern_spans_most_of_its_two_colours() {
        // over seeded points, a tenth of the surface within a fifth of each colour,
        // and little of it at either colour exactly; mapped by the noise's bound,
        // the Perlin patterns kept within 0.35–0.65 and 0.41–0.59 on 98% of it
        let mut rnd = crate::seeded::uniform(0xc0_1005);
        for noise in [
            Noise::perlin(4).frequency(4.0),
            Noise::perlin(9).frequency(2.5).fbm(4, 2.0, 0.5),
            Noise::value(5).frequency(1.5),
            Noise::value(3).fbm(5, 2.0, 0.5).planar(),
        ] {
            let m = Material {
                color: Vec3::ZERO,
                pattern: Pattern::Noise { other: Vec3::ONE, noise },
                ..Material::default()
            };
            let mut t: Vec<f32> =
                (0..20_000).map(|_| m.albedo(Vec3::new(rnd(), rnd(), rnd()) * 40.0 - 20.0).x).collect();
            t.sort_by(f32::total_cmp);
            let (p5, p95) = (t[1000], t[19_000]);
            let ends = t.iter().filter(|&&x| x == 0.0 || x == 1.0).count();
            assert!(p5 < 0.2 && p95 > 0.8, "{:?}: 5th and 95th percentiles {p5} and {p95}", m.pattern);
            assert!(ends < 1000, "{:?}: {ends} of 20000 at either colour", m.pattern);
        }
    }

    #[test]
    fn the_fast_floor_is_floor_below_its_bound() {
        let mut rnd = crate::seeded::uniform(0xf1_00e5);
        let edge = [0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 2.5, 3.5, -2.5, 4_194_303.5, -4_194_303.5, 4_194_303.0];
        let random = (0..4000).map(|k| (rnd() - 0.5) * 10f32.powi(k % 7));
        for x in edge.into_iter().chain(random) {
            // (by value: −0 may come out as +0)
            assert_eq!(floor_small(x), x.floor(), "floor({x})");
        }
    }

    #[test]
    fn a_tiny_footprint_is_the_point_and_a_huge_one_the_mean() {
        let m = checker();
        let mut rnd = crate::seeded::uniform(0x5a11_f007);
        for _ in 0..200 {
            let p = Vec3::new(rnd(), rnd(), rnd()) * 8.0 - 4.0;
            // (away from cell edges, a footprint of a thousandth of a cell changes nothing)
            let cell = p / 0.5;
            if (cell - cell.round()).abs().min_element() < 0.01 {
                continue;
            }
            assert_eq!(m.albedo_over(p, &boxed(Vec3::splat(1e-4))), m.albedo(p), "at {p}");
            assert_eq!(m.albedo_over(p, &Footprint::POINT), m.albedo(p), "at {p}");
            let small = m.albedo_over(p, &boxed(Vec3::splat(2e-3)));
            assert!((small - m.albedo(p)).abs().max_element() < 1e-3, "at {p}: {small}");
            // a box of many cells: both colours equally, within a cell's share
            let big = m.albedo_over(p, &boxed(Vec3::splat(40.0)));
            assert!((big - Vec3::splat(0.5)).abs().max_element() < 0.02, "at {p}: {big}");
        }
        // (a solid material is its colour whatever the footprint)
        let solid = Material::color(Vec3::new(0.2, 0.4, 0.6));
        assert_eq!(solid.albedo_over(Vec3::ONE, &boxed(Vec3::splat(5.0))), solid.color);
    }
}

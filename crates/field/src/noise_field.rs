//! [`Noise`]: a seeded noise field (value or Perlin, fBm octaves) for displacement
//! and material patterns.
//!
//! A `Noise` lowers to a sum of fused noise ops, one per octave, each at its own
//! frequency and seed (`seed + octave`), so octaves do not correlate. Its Lipschitz
//! bound is the sum over octaves of `amplitude · frequency · L_kind`.
//!
//! For patterns, [`Noise::eval_over`] leaves out the octaves finer than a
//! sample's footprint, which the sample could only alias.
//!
//! Rejected: one seed for every octave (the octaves would share a lattice and their
//! features line up), fBm as a loop (the tape has none), and for patterns the
//! octaves' exact box averages (no closed form for lattice noise: it would take
//! samples, the cost fading spares).

use crate::error::{self, FieldError};
use crate::noise::NoiseKind;
use crate::num::{Num, V3};

/// The lattice noise a [`Noise`] sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NoiseBasis {
    /// Value noise.
    Value,
    /// Perlin gradient noise.
    Perlin,
}

/// A seeded fractal noise field in 2D (x, z) or 3D.
///
/// ```
/// use sdfray_field::Noise;
/// let n = Noise::perlin(7).frequency(2.0).fbm(4, 2.0, 0.5);
/// assert_eq!(n.eval(glam::Vec3::new(0.3, 0.1, 0.2)), n.eval(glam::Vec3::new(0.3, 0.1, 0.2)));
/// ```
#[derive(Clone, Debug, PartialEq)]
#[must_use = "a noise's methods return the changed noise"]
pub struct Noise {
    /// Value or Perlin.
    pub basis: NoiseBasis,
    /// Seed of the first octave.
    pub seed: u32,
    /// Lattice cells per unit of the first octave.
    pub frequency: f32,
    /// Number of octaves (1 to 16).
    pub octaves: u32,
    /// Frequency ratio between octaves.
    pub lacunarity: f32,
    /// Amplitude ratio between octaves.
    pub gain: f32,
    /// Whether the noise varies in 3D; 2D noise reads (x, z) only (terrain).
    pub three_d: bool,
}

/// The highest frequency any octave may have.
const MAX_FREQUENCY: f32 = 1e6;

/// How many octaves a fractal sum ([`Noise::fbm`]) may take.
pub const OCTAVES: std::ops::RangeInclusive<u32> = 1..=16;

impl Noise {
    /// One octave of 3D value noise at frequency 1.
    pub fn value(seed: u32) -> Noise {
        Noise { basis: NoiseBasis::Value, seed, frequency: 1.0, octaves: 1, lacunarity: 2.0, gain: 0.5, three_d: true }
    }

    /// One octave of 3D Perlin noise at frequency 1.
    pub fn perlin(seed: u32) -> Noise {
        Noise { basis: NoiseBasis::Perlin, ..Noise::value(seed) }
    }

    /// Set the base frequency.
    pub fn frequency(mut self, f: f32) -> Noise {
        self.frequency = f;
        self
    }

    /// Fractal sum: `octaves` octaves, each `lacunarity` times the frequency and
    /// `gain` times the amplitude of the previous one.
    pub fn fbm(mut self, octaves: u32, lacunarity: f32, gain: f32) -> Noise {
        self.octaves = octaves;
        self.lacunarity = lacunarity;
        self.gain = gain;
        self
    }

    /// Make the noise 2D over (x, z) (for heightfields) instead of 3D.
    pub fn planar(mut self) -> Noise {
        self.three_d = false;
        self
    }

    /// Check the parameters.
    pub fn validate(&self) -> Result<(), FieldError> {
        error::positive("noise", "frequency", self.frequency)?;
        error::holds("noise", "octaves", "between 1 and 16", OCTAVES.contains(&self.octaves), self.octaves)?;
        error::positive("noise", "lacunarity", self.lacunarity)?;
        error::check("noise", "gain", "between 0 and 1", self.gain, |v| (0.0..=1.0).contains(&v))?;
        // past this the lattice coordinates lose every fractional bit (and overflow
        // to NaN further on): noise there is no longer noise
        // (the last octave's, or with a lacunarity below 1 the first's)
        let last =
            self.frequency * self.lacunarity.powi(self.octaves.clamp(*OCTAVES.start(), *OCTAVES.end()) as i32 - 1);
        let top = last.max(self.frequency);
        // (a rule on a derived number, shown as it is: not the ±1e9 bound on
        // numbers given)
        error::holds("noise", "frequency", "at most 1e6 at the highest octave", top <= MAX_FREQUENCY, error::num(top))?;
        Ok(())
    }

    fn kind(&self) -> NoiseKind {
        match (self.basis, self.three_d) {
            (NoiseBasis::Value, false) => NoiseKind::Value2,
            (NoiseBasis::Value, true) => NoiseKind::Value3,
            (NoiseBasis::Perlin, false) => NoiseKind::Perlin2,
            (NoiseBasis::Perlin, true) => NoiseKind::Perlin3,
        }
    }

    /// The octaves as (amplitude, frequency, seed).
    fn octave_list(&self) -> impl Iterator<Item = (f32, f32, u32)> + '_ {
        (0..self.octaves.min(16)).map(move |i| {
            (self.gain.powi(i as i32), self.frequency * self.lacunarity.powi(i as i32), self.seed.wrapping_add(i))
        })
    }

    /// A Lipschitz bound of the whole sum.
    pub fn lipschitz(&self) -> f32 {
        let l = self.kind().lipschitz();
        self.octave_list().map(|(a, f, _)| a * f * l).sum()
    }

    /// The standard deviation of the sum over space: its kind's
    /// ([`NoiseKind::deviation`]) times the root of the octaves' squared
    /// amplitudes, the octaves being independent (their seeds differ).
    pub fn deviation(&self) -> f32 {
        let d = self.kind().deviation();
        self.octave_list().map(|(a, _, _)| a * a).sum::<f32>().sqrt() * d
    }

    /// A bound on |noise|.
    pub fn amplitude(&self) -> f32 {
        let a = self.kind().amplitude();
        self.octave_list().map(|(g, _, _)| g * a).sum()
    }

    /// The noise at a point, for any [`Num`].
    pub fn eval_num<T: Num>(&self, p: V3<T>) -> T {
        self.sum_octaves(p, |_| 1.0)
    }

    /// The noise at a point.
    pub fn eval(&self, p: glam::Vec3) -> f32 {
        self.eval_num(crate::num::v3(p.x, p.y, p.z))
    }

    /// The noise at a point as a sample `w` wide sees it (`w` in world units: the
    /// size of its footprint on the surface): each octave is faded out, toward the noise's
    /// mean of 0, as the footprint grows from half a lattice cell of it to a whole
    /// one, past which a box filter would average the octave's features away.
    /// Octave clamping (Norton, Rockwood and Skolmoski, 1982): the octaves a
    /// sample could only alias are left out. `w` of 0 is [`eval`](Self::eval).
    pub fn eval_over(&self, p: glam::Vec3, w: f32) -> f32 {
        self.sum_octaves(crate::num::v3(p.x, p.y, p.z), |f| {
            // (how many of the octave's cells the footprint spans: ½ keeps all of
            // the octave, 1 none, smoothly between; NaN keeps it)
            let fade = (2.0 - 2.0 * w * f).clamp(0.0, 1.0);
            if fade.is_nan() { 1.0 } else { fade * fade * (3.0 - 2.0 * fade) }
        })
    }

    /// The sum of the octaves at `p`, each weighed by `weight` of its frequency
    /// (an octave of weight 0 is not evaluated).
    fn sum_octaves<T: Num>(&self, p: V3<T>, weight: impl Fn(f32) -> f32) -> T {
        let kind = self.kind();
        let mut sum = T::lit(0.0);
        for (a, f, seed) in self.octave_list() {
            let w = weight(f);
            if w == 0.0 {
                continue;
            }
            let (x, y, z) = if self.three_d { (p.x * f, p.y * f, p.z * f) } else { (p.x * f, p.z * f, T::lit(0.0)) };
            sum = sum + T::noise(kind, seed, x, y, z) * (a * w);
        }
        sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// Seeded points in [−10, 10]³.
    fn points(n: usize) -> Vec<Vec3> {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let mut f = move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 40) as f32 / (1u64 << 24) as f32) * 20.0 - 10.0
        };
        (0..n).map(|_| Vec3::new(f(), f(), f())).collect()
    }

    #[test]
    fn a_footprint_keeps_the_octaves_coarser_than_it_and_drops_the_finer() {
        let noises = [
            Noise::perlin(3).frequency(1.5).fbm(5, 2.0, 0.55),
            Noise::value(8).frequency(0.7).fbm(4, 2.0, 0.5).planar(),
        ];
        for n in &noises {
            for p in points(300) {
                // no footprint: the noise itself, bit for bit
                assert_eq!(n.eval_over(p, 0.0).to_bits(), n.eval(p).to_bits(), "{n:?} at {p}");
                // half a cell of octave m, so a whole cell of octave m + 1: the first
                // m + 1 octaves in full and none of the rest, as a shorter sum gives them
                for m in 0..n.octaves - 1 {
                    let f = n.frequency * n.lacunarity.powi(m as i32);
                    let fewer = Noise { octaves: m + 1, ..n.clone() };
                    assert_eq!(n.eval_over(p, 0.5 / f).to_bits(), fewer.eval(p).to_bits(), "{n:?} at {p}, m {m}");
                }
                // wider than a cell of the coarsest octave: nothing left but the mean
                assert_eq!(n.eval_over(p, 1.0 / n.frequency), 0.0);
                // (a NaN width keeps everything rather than nothing)
                assert_eq!(n.eval_over(p, f32::NAN).to_bits(), n.eval(p).to_bits());
            }
        }
    }

    #[test]
    fn a_sum_of_octaves_deviates_as_independent_octaves_would() {
        for n in [
            Noise::perlin(9).frequency(2.5).fbm(4, 2.0, 0.5),
            Noise::value(2).frequency(0.8).fbm(6, 2.0, 0.6),
            Noise::perlin(4).frequency(1.5).fbm(3, 2.0, 0.7).planar(),
        ] {
            let v: Vec<f64> = points(100_000).iter().map(|p| n.eval(*p * 10.0) as f64).collect();
            let (_, sd) = crate::noise::mean_and_deviation(&v);
            assert!(
                (sd / n.deviation() as f64 - 1.0).abs() < 0.06,
                "{n:?}: deviation {sd}, taken as {}",
                n.deviation()
            );
        }
    }

    #[test]
    fn between_half_a_cell_and_a_cell_an_octave_fades_steadily() {
        // one octave: as the footprint grows from half a cell to a whole one, the
        // noise shrinks toward 0 by a factor that never grows
        let n = Noise::perlin(5).frequency(2.0);
        for p in points(100) {
            let full = n.eval(p);
            let mut last = 1.0f32;
            for k in 0..=20 {
                let w = (0.5 + 0.5 * k as f32 / 20.0) / n.frequency;
                let got = n.eval_over(p, w);
                let share = if full == 0.0 { 0.0 } else { got / full };
                assert!((0.0..=last + 1e-6).contains(&share), "at {p}, w {w}: {share} after {last}");
                last = share;
            }
            assert_eq!(last, 0.0);
        }
    }
}

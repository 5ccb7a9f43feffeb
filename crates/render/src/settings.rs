//! [`RenderSettings`]: everything about how a scene is rendered that is not
//! geometry, light or camera: marching, normals, ambient occlusion, reflections,
//! fog, background and tone mapping. Scenes carry defaults; the command line
//! overrides them.
//!
//! Rejected: a bool per effect beside its parameters (an `Option` carries them
//! together: `ao: None` is off, `Some(..)` says how).

use glam::Vec3;
use sdfray_field::GradientMethod;
use sdfray_march::MarchSettings;

/// Ambient occlusion sampled along the normal (Quilez's 5-tap estimate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AmbientOcclusion {
    /// Samples along the normal (1 to 16).
    pub samples: u32,
    /// Distance of the farthest sample.
    pub distance: f32,
    /// How strongly occlusion darkens (0 = off).
    pub strength: f32,
}

impl Default for AmbientOcclusion {
    fn default() -> Self {
        AmbientOcclusion { samples: 5, distance: 0.5, strength: 1.0 }
    }
}

/// Exponential distance fog.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fog {
    /// Fog colour (linear RGB).
    pub color: Vec3,
    /// Density: transmittance is `exp(−density · t)`.
    pub density: f32,
}

/// A vertical sky gradient behind the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky {
    /// Colour at the zenith.
    pub zenith: Vec3,
    /// Colour at the horizon.
    pub horizon: Vec3,
    /// Colour below the horizon.
    pub ground: Vec3,
}

impl Default for Sky {
    fn default() -> Self {
        Sky { zenith: Vec3::new(0.25, 0.45, 0.85), horizon: Vec3::new(0.75, 0.82, 0.92), ground: Vec3::splat(0.35) }
    }
}

impl Sky {
    /// Check the colours: each finite and non-negative. `Err` names the first
    /// one that is not (`"zenith"`, `"horizon"` or `"ground"`), with its value.
    pub fn validate(&self) -> Result<(), (&'static str, Vec3)> {
        for (name, c) in [("zenith", self.zenith), ("horizon", self.horizon), ("ground", self.ground)] {
            if !crate::color::in_range(c) {
                return Err((name, c));
            }
        }
        Ok(())
    }

    /// A single flat colour.
    pub fn flat(c: Vec3) -> Sky {
        Sky { zenith: c, horizon: c, ground: c }
    }

    /// The sky colour seen in direction `dir`.
    pub fn color(&self, dir: Vec3) -> Vec3 {
        let y = dir.y;
        if y >= 0.0 {
            self.horizon.lerp(self.zenith, y.sqrt().min(1.0))
        } else {
            self.horizon.lerp(self.ground, (-y * 4.0).min(1.0))
        }
    }
}

/// How linear radiance becomes display colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Tonemap {
    /// Clamp to [0, 1].
    Clamp,
    /// Reinhard `c / (1 + c)`.
    Reinhard,
    /// The ACES filmic curve (Narkowicz's fit).
    #[default]
    Aces,
}

/// Rendering settings.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// Marching of primary and reflection rays.
    pub march: MarchSettings,
    /// Normal estimation stencil.
    pub normals: GradientMethod,
    /// Normal estimation step.
    pub normal_epsilon: f32,
    /// Ambient occlusion (None = off).
    pub ao: Option<AmbientOcclusion>,
    /// Maximum reflection depth (0 = no reflections).
    pub reflections: u32,
    /// Distance fog (None = off).
    pub fog: Option<Fog>,
    /// Background.
    pub sky: Sky,
    /// Ambient light strength (sky light on surfaces).
    pub ambient: f32,
    /// Tone mapping.
    pub tonemap: Tonemap,
    /// Exposure multiplier before tone mapping.
    pub exposure: f32,
    /// Samples per pixel.
    pub spp: u32,
    /// Most steps a shadow ray takes.
    pub shadow_steps: u32,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            march: MarchSettings::default(),
            normals: GradientMethod::Tetrahedron,
            normal_epsilon: 1e-3,
            ao: Some(AmbientOcclusion::default()),
            reflections: 1,
            fog: None,
            sky: Sky::default(),
            ambient: 0.35,
            tonemap: Tonemap::Aces,
            exposure: 1.0,
            spp: 1,
            shadow_steps: 64,
        }
    }
}

/// The most samples per pixel.
pub const MAX_SPP: u32 = 1024;

impl RenderSettings {
    /// Check every setting.
    pub fn validate(&self) -> Result<(), String> {
        self.march.validate().map_err(|e| e.to_string())?;
        // (past ±1e9 the stencil's samples, and the AO taps, overflow inside the
        // distance: the normals came out NaN, every one taken as +y)
        let most = sdfray_field::MAX_PARAM;
        if !(self.normal_epsilon.is_finite() && self.normal_epsilon > 0.0 && self.normal_epsilon <= most) {
            return Err(format!(
                "normal epsilon must be positive and at most 1e9, got {}",
                sdfray_field::readable(self.normal_epsilon)
            ));
        }
        if let Some(ao) = &self.ao {
            if !(1..=16).contains(&ao.samples) {
                return Err(format!("ao: samples must be between 1 and 16, got {}", ao.samples));
            }
            if !(ao.distance.is_finite() && ao.distance > 0.0 && ao.distance <= most) {
                return Err(format!(
                    "ao: distance must be positive and at most 1e9, got {}",
                    sdfray_field::readable(ao.distance)
                ));
            }
            if !(ao.strength.is_finite() && ao.strength >= 0.0) {
                return Err(format!("ao: strength must be finite and non-negative, got {}", ao.strength));
            }
        }
        if self.reflections > 8 {
            return Err(format!("reflections must be at most 8, got {}", self.reflections));
        }
        if let Some(f) = &self.fog {
            if !(f.density.is_finite() && f.density >= 0.0) {
                return Err(format!("fog: density must be finite and non-negative, got {}", f.density));
            }
            if !crate::color::in_range(f.color) {
                return Err(crate::color::out_of_range("fog: colour", f.color));
            }
        }
        // (bounded, as colours are, so that shading stays finite)
        if !(self.exposure.is_finite() && self.exposure > 0.0 && self.exposure <= crate::color::MAX_COLOR) {
            return Err(format!(
                "exposure must be positive and at most 1e6, got {}",
                sdfray_field::readable(self.exposure)
            ));
        }
        if !(self.ambient.is_finite() && (0.0..=crate::color::MAX_COLOR).contains(&self.ambient)) {
            return Err(format!("ambient must be between 0 and 1e6, got {}", sdfray_field::readable(self.ambient)));
        }
        self.sky.validate().map_err(|(name, c)| crate::color::out_of_range(&format!("sky: {name}"), c))?;
        if self.spp == 0 || self.spp > MAX_SPP {
            return Err(format!("samples per pixel must be between 1 and {MAX_SPP}, got {}", self.spp));
        }
        if self.shadow_steps == 0 || self.shadow_steps > 10_000 {
            return Err(format!("shadow steps must be between 1 and 10000, got {}", self.shadow_steps));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fog_needs_a_density_and_a_colour_each_said_apart() {
        let fog = |density, color| RenderSettings { fog: Some(Fog { density, color }), ..RenderSettings::default() };
        assert!(fog(0.1, Vec3::splat(0.5)).validate().is_ok());
        assert!(fog(-1.0, Vec3::splat(0.5)).validate().unwrap_err().starts_with("fog: density"));
        for bad in [Vec3::new(-0.1, 0.5, 0.5), Vec3::new(f32::NAN, 0.5, 0.5)] {
            assert!(fog(0.1, bad).validate().unwrap_err().starts_with("fog: colour"));
        }
    }

    #[test]
    fn skies_need_non_negative_finite_colours_of_at_most_a_million() {
        assert!(RenderSettings::default().validate().is_ok());
        let bad =
            [Vec3::new(-0.1, 0.5, 0.5), Vec3::new(f32::NAN, 0.5, 0.5), Vec3::splat(f32::INFINITY), Vec3::splat(2e6)];
        for bad in bad {
            let mut s = RenderSettings::default();
            s.sky.ground = bad;
            let e = s.validate().unwrap_err();
            assert!(e.starts_with("sky: ground must be between 0 and 1e6 in every component"), "{e}");
        }
        // (a bright sky is a colour too)
        let mut s = RenderSettings::default();
        s.sky.zenith = Vec3::splat(1e6);
        assert!(s.validate().is_ok());
    }
}

//! [`Light`]: directional (sun) and point lights, and their shadow settings.
//!
//! Rejected: area lights (their soft shadows need many rays per hit; the article's
//! penumbra estimate gives soft shadows from one).

use glam::Vec3;

/// The brightest a light may be (its intensity; see `color::MAX_COLOR`).
pub const MAX_INTENSITY: f32 = 1e12;

/// Where the light comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// A light at infinity; `direction` points from the scene toward the light.
    Sun {
        /// Direction toward the light (normalized on use).
        direction: Vec3,
    },
    /// A point light with inverse-square falloff.
    Point {
        /// Position.
        position: Vec3,
    },
}

/// How a light casts shadows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shadows {
    /// No shadow rays.
    Off,
    /// Hard shadows: any hit along the shadow ray blocks the light.
    Hard,
    /// Soft shadows by Quilez's improved penumbra estimate; larger `k` is sharper.
    Soft {
        /// Penumbra sharpness (2 = very soft, 32 = nearly hard).
        k: f32,
    },
}

/// A light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Sun or point.
    pub kind: LightKind,
    /// Linear RGB colour.
    pub color: Vec3,
    /// Intensity multiplier.
    pub intensity: f32,
    /// Shadows.
    pub shadows: Shadows,
}

impl Light {
    /// A white sun from `direction` with soft shadows (k = 16).
    pub fn sun(direction: Vec3) -> Light {
        Light {
            kind: LightKind::Sun { direction },
            color: Vec3::ONE,
            intensity: 1.0,
            shadows: Shadows::Soft { k: 16.0 },
        }
    }

    /// A white point light at `position` with hard shadows.
    pub fn point(position: Vec3, intensity: f32) -> Light {
        Light { kind: LightKind::Point { position }, color: Vec3::ONE, intensity, shadows: Shadows::Hard }
    }

    /// Check the parameters.
    pub fn validate(&self) -> Result<(), String> {
        match self.kind {
            LightKind::Sun { direction } if !(direction.is_finite() && direction.length() > 1e-6) => {
                return Err(format!(
                    "light: sun direction must be a finite, non-zero vector (a length of at least 1e-6), got {}",
                    sdfray_field::readable_all(&direction.to_array())
                ));
            }
            LightKind::Point { position } if !position.is_finite() => {
                return Err(format!("light: point position must be finite, got {position}"));
            }
            _ => {}
        }
        // (the bounds keep every product of the shading finite: see `color::MAX_COLOR`)
        if !crate::color::in_range(self.color) {
            return Err(crate::color::out_of_range("light: colour", self.color));
        }
        if !(self.intensity.is_finite() && (0.0..=MAX_INTENSITY).contains(&self.intensity)) {
            return Err(format!(
                "light: intensity must be between 0 and 1e12, got {}",
                sdfray_field::readable(self.intensity)
            ));
        }
        if let Shadows::Soft { k } = self.shadows
            && !(k.is_finite() && k > 0.0)
        {
            return Err(format!("light: soft shadow k must be finite and positive, got {k}"));
        }
        Ok(())
    }

    /// Direction toward the light from `p`, and the distance to it.
    pub fn toward(&self, p: Vec3) -> (Vec3, f32) {
        match self.kind {
            LightKind::Sun { direction } => (direction.normalize(), f32::INFINITY),
            LightKind::Point { position } => {
                let v = position - p;
                let d = v.length();
                (if d > 0.0 { v / d } else { Vec3::Y }, d)
            }
        }
    }

    /// The light's radiance arriving at `p` (before shadowing).
    pub fn radiance(&self, p: Vec3) -> Vec3 {
        match self.kind {
            LightKind::Sun { .. } => self.color * self.intensity,
            LightKind::Point { position } => self.color * self.intensity / (position - p).length_squared().max(1e-4),
        }
    }
}

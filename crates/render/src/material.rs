//! [`Material`]: how a surface reflects light, and procedural patterns.
//!
//! Materials are looked up by the tag the field carries (`Sdf::tag(tag)`);
//! where smooth unions blend two tagged shapes, the renderer blends their
//! materials with the field's blend weights. Colours are linear RGB.
//!
//! Rejected: the material of the nearest shape alone (a smooth blend would show a
//! seam where the tag flips): the weights blend colours as the field blends shapes.

use crate::color::{MAX_COLOR, in_range, out_of_range};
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
    /// Blend from the base colour to `other` by a noise field mapped to [0, 1].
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
        match &self.pattern {
            Pattern::Solid => self.color,
            Pattern::Checker { other, scale } => {
                let c = (p / *scale).floor();
                let parity = (c.x + c.y + c.z).rem_euclid(2.0);
                if parity < 0.5 { self.color } else { *other }
            }
            Pattern::Noise { other, noise } => {
                let t = (noise.eval(p) / noise.amplitude().max(1e-6) * 0.5 + 0.5).clamp(0.0, 1.0);
                self.color.lerp(*other, t)
            }
        }
    }
}

//! Axis-aligned bounding boxes of fields (possibly infinite).
//!
//! Every node knows a box that holds its surface. Twist and bend read it to derive
//! their Lipschitz bound; `sdfray check` prints it; renderers may use it to skip
//! empty space. Unbounded shapes (planes, infinite repetition) have infinite
//! extents; transforms of infinite boxes stay infinite instead of producing NaN.

use glam::{Mat3, Vec3};

/// A box `[min, max]`; components may be infinite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: Vec3,
    /// Upper corner.
    pub max: Vec3,
}

impl Aabb {
    /// All of space.
    pub const EVERYTHING: Aabb = Aabb { min: Vec3::NEG_INFINITY, max: Vec3::INFINITY };

    /// The box `[min, max]`.
    pub fn new(min: Vec3, max: Vec3) -> Aabb {
        Aabb { min, max }
    }

    /// The box centred on the origin with half extents `h`.
    pub fn centered(h: Vec3) -> Aabb {
        Aabb { min: -h, max: h }
    }

    /// Whether every extent is finite.
    pub fn is_finite(&self) -> bool {
        self.min.is_finite() && self.max.is_finite()
    }

    /// The smallest box holding both.
    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb { min: self.min.min(o.min), max: self.max.max(o.max) }
    }

    /// The overlap of both (may be empty: min > max).
    pub fn intersect(&self, o: &Aabb) -> Aabb {
        Aabb { min: self.min.max(o.min), max: self.max.min(o.max) }
    }

    /// Grow by `r` on every side.
    pub fn expand(&self, r: f32) -> Aabb {
        Aabb { min: self.min - Vec3::splat(r), max: self.max + Vec3::splat(r) }
    }

    /// Move by `v`.
    pub fn translate(&self, v: Vec3) -> Aabb {
        Aabb { min: self.min + v, max: self.max + v }
    }

    /// Scale per axis by positive factors.
    pub fn scale(&self, s: Vec3) -> Aabb {
        Aabb { min: self.min * s, max: self.max * s }
    }

    /// The box of this box's corners under a linear map.
    pub fn transform(&self, m: Mat3) -> Aabb {
        if !self.is_finite() {
            return Aabb::EVERYTHING;
        }
        let mut out = Aabb { min: Vec3::INFINITY, max: Vec3::NEG_INFINITY };
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            );
            let t = m * c;
            out.min = out.min.min(t);
            out.max = out.max.max(t);
        }
        out
    }

    /// The largest distance from the origin to a point of the box, in the plane of
    /// the two given axes (0 = x, 1 = y, 2 = z).
    pub fn radius_in_plane(&self, a: usize, b: usize) -> f32 {
        let ea = self.min[a].abs().max(self.max[a].abs());
        let eb = self.min[b].abs().max(self.max[b].abs());
        (ea * ea + eb * eb).sqrt()
    }
}

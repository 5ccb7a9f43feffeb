//! Axis-aligned bounding boxes of fields (possibly infinite).
//!
//! Every node knows a box that holds its surface. Twist and bend read it to derive
//! their Lipschitz bound; `sdfray check` prints it; renderers may use it to skip
//! empty space. Unbounded shapes (planes, infinite repetition) have infinite
//! extents; transforms of infinite boxes stay infinite instead of producing NaN.
//!
//! Rejected: leaving twist and bend's bound to the user (a guess too low
//! overshoots), and tight boxes found by sampling the field (a box must hold the
//! whole surface, and samples can miss a thin part).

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

    /// The box of this box's image under a linear map, axis by axis: output `i`
    /// spans the sum over `j` of `m[i][j]` times extent `j`. A zero coefficient
    /// adds nothing even where extent `j` is unbounded, so a 2D shape (unbounded
    /// in z) turned about z keeps its bounds in x and y; any other term with an
    /// unbounded extent makes that output unbounded.
    pub fn transform(&self, m: Mat3) -> Aabb {
        let (lo, hi) = (self.min.to_array(), self.max.to_array());
        let mut out = Aabb { min: Vec3::ZERO, max: Vec3::ZERO };
        for i in 0..3 {
            let (mut a, mut b) = (0.0f32, 0.0f32);
            for j in 0..3 {
                // m.col(j)[i] is the coefficient of input j in output i
                let c = m.col(j)[i];
                if c > 0.0 {
                    (a, b) = (a + c * lo[j], b + c * hi[j]);
                } else if c < 0.0 {
                    (a, b) = (a + c * hi[j], b + c * lo[j]);
                } else if c.is_nan() {
                    return Aabb::EVERYTHING;
                }
            }
            out.min[i] = a;
            out.max[i] = b;
        }
        // (a NaN map, or an empty box with unbounded sides: nothing is known)
        if out.min.is_nan() || out.max.is_nan() { Aabb::EVERYTHING } else { out }
    }

    /// The largest distance from the origin to a point of the box, in the plane of
    /// the two given axes (0 = x, 1 = y, 2 = z).
    ///
    /// # Panics
    /// If an axis is over 2.
    pub fn radius_in_plane(&self, a: usize, b: usize) -> f32 {
        let ea = self.min[a].abs().max(self.max[a].abs());
        let eb = self.min[b].abs().max(self.max[b].abs());
        (ea * ea + eb * eb).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    /// The box of the eight corners' images (for finite boxes).
    fn corners(b: &Aabb, m: Mat3) -> Aabb {
        let mut out = Aabb { min: Vec3::INFINITY, max: Vec3::NEG_INFINITY };
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { b.min.x } else { b.max.x },
                if i & 2 == 0 { b.min.y } else { b.max.y },
                if i & 4 == 0 { b.min.z } else { b.max.z },
            );
            (out.min, out.max) = (out.min.min(m * c), out.max.max(m * c));
        }
        out
    }

    #[test]
    fn a_finite_box_maps_to_the_box_of_its_corners() {
        let b = Aabb::new(Vec3::new(-1.0, 0.5, 2.0), Vec3::new(3.0, 1.5, 2.5));
        for (axis, deg) in [(Vec3::X, 30.0f32), (Vec3::Y, -75.0), (Vec3::new(1.0, 2.0, -0.5), 140.0)] {
            let m = Mat3::from_quat(Quat::from_axis_angle(axis.normalize(), deg.to_radians()));
            let (got, want) = (b.transform(m), corners(&b, m));
            assert!((got.min - want.min).abs().max_element() < 1e-5, "{axis} {deg}: {got:?} against {want:?}");
            assert!((got.max - want.max).abs().max_element() < 1e-5, "{axis} {deg}: {got:?} against {want:?}");
        }
    }

    #[test]
    fn an_unbounded_extent_spreads_only_where_the_map_moves_it() {
        // a 2D shape's box (unbounded in z) turned about z: bounded in x and y, as
        // the finite slice is
        let flat = Aabb::new(Vec3::new(9.5, 9.5, f32::NEG_INFINITY), Vec3::new(10.5, 10.5, f32::INFINITY));
        let m = Mat3::from_rotation_z(5f32.to_radians());
        let got = flat.transform(m);
        let slice = corners(&Aabb::new(Vec3::new(9.5, 9.5, 0.0), Vec3::new(10.5, 10.5, 0.0)), m);
        assert!((got.min.truncate() - slice.min.truncate()).abs().max_element() < 1e-5, "{got:?}");
        assert!((got.max.truncate() - slice.max.truncate()).abs().max_element() < 1e-5, "{got:?}");
        assert_eq!((got.min.z, got.max.z), (f32::NEG_INFINITY, f32::INFINITY));
        // turned about x, the unbounded z reaches y and z, not x
        let got = flat.transform(Mat3::from_rotation_x(0.3));
        assert!(got.min.x == 9.5 && got.max.x == 10.5, "{got:?}");
        assert!(got.min.y.is_infinite() && got.max.y.is_infinite() && got.min.z.is_infinite(), "{got:?}");
        // a NaN map: nothing is known
        assert_eq!(flat.transform(Mat3::from_cols(Vec3::NAN, Vec3::Y, Vec3::Z)), Aabb::EVERYTHING);
    }
}

//! 3D primitives: Inigo Quilez's distance functions, written once over [`Num`].
//!
//! Each variant of [`Prim3`] is one primitive with its parameters; the free
//! functions named after the primitives (`sphere`, `box3`, `torus`, …) build the
//! [`Sdf`] nodes. Every formula follows Quilez's "Distance Functions" article,
//! rewritten branch-free (`select` for the few real branches), so that the same
//! code is the reference evaluator and the tape. All are exact unless
//! [`Prim3::exactness`] says otherwise.

use crate::aabb::Aabb;
use crate::error::{self, FieldError};
use crate::num::{Num, V3, v2};
use crate::sdf::{Exactness, Sdf};
use glam::Vec3;

/// A 3D primitive and its parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum Prim3 {
    /// `sdSphere`: radius `r` about the origin.
    Sphere {
        /// Radius.
        r: f32,
    },
    /// `sdBox`: half extents `b`.
    Box {
        /// Half extents.
        b: Vec3,
    },
    /// `sdRoundBox`: half extents `b` (including the rounding), corner radius `r`.
    RoundBox {
        /// Half extents.
        b: Vec3,
        /// Corner radius.
        r: f32,
    },
    /// `sdTorus`: ring radius `major` in the xz plane, tube radius `minor`.
    Torus {
        /// Ring radius.
        major: f32,
        /// Tube radius.
        minor: f32,
    },
    /// `sdPlane`: the half-space `n·p + h ≤ 0` (n normalized).
    Plane {
        /// Unit normal.
        n: Vec3,
        /// Offset.
        h: f32,
    },
    /// `sdCapsule`: the segment `a`–`b` swept by radius `r`.
    Capsule {
        /// Start point.
        a: Vec3,
        /// End point.
        b: Vec3,
        /// Radius.
        r: f32,
    },
    /// `sdCappedCylinder`: radius `r` about the y axis, half height `h`.
    CappedCylinder {
        /// Half height.
        h: f32,
        /// Radius.
        r: f32,
    },
}

impl Prim3 {
    /// The primitive's name (as in the API).
    pub fn name(&self) -> &'static str {
        match self {
            Prim3::Sphere { .. } => "sphere",
            Prim3::Box { .. } => "box3",
            Prim3::RoundBox { .. } => "round_box",
            Prim3::Torus { .. } => "torus",
            Prim3::Plane { .. } => "plane",
            Prim3::Capsule { .. } => "capsule",
            Prim3::CappedCylinder { .. } => "capped_cylinder",
        }
    }

    /// Check the parameters.
    pub fn validate(&self) -> Result<(), FieldError> {
        let n = self.name();
        match self {
            Prim3::Sphere { r } => error::positive(n, "r", *r),
            Prim3::Box { b } => error::positive3(n, "b", *b),
            Prim3::RoundBox { b, r } => {
                error::positive3(n, "b", *b)?;
                error::check(n, "r", "non-negative and at most the smallest half extent", *r, |r| {
                    r >= 0.0 && r <= b.min_element()
                })
            }
            Prim3::Torus { major, minor } => {
                error::positive(n, "major", *major)?;
                error::positive(n, "minor", *minor)
            }
            Prim3::Plane { n: normal, h } => {
                error::finite3(n, "n", *normal)?;
                error::check(n, "n", "a non-zero vector", normal.length(), |l| l > 1e-6)?;
                error::finite(n, "h", *h)
            }
            Prim3::Capsule { a, b, r } => {
                error::finite3(n, "a", *a)?;
                error::finite3(n, "b", *b)?;
                error::positive(n, "r", *r)
            }
            Prim3::CappedCylinder { h, r } => {
                error::positive(n, "h", *h)?;
                error::positive(n, "r", *r)
            }
        }
    }

    /// Whether the formula is the exact distance.
    pub fn exactness(&self) -> Exactness {
        Exactness::Exact
    }

    /// A Lipschitz bound of the formula (1 for exact distances).
    pub fn lipschitz(&self) -> f32 {
        1.0
    }

    /// A box holding the surface.
    pub fn bounds(&self) -> Aabb {
        match self {
            Prim3::Sphere { r } => Aabb::centered(Vec3::splat(*r)),
            Prim3::Box { b } | Prim3::RoundBox { b, .. } => Aabb::centered(*b),
            Prim3::Torus { major, minor } => Aabb::centered(Vec3::new(major + minor, *minor, major + minor)),
            Prim3::Plane { .. } => Aabb::EVERYTHING,
            Prim3::Capsule { a, b, r } => Aabb::new(a.min(*b), a.max(*b)).expand(*r),
            Prim3::CappedCylinder { h, r } => Aabb::centered(Vec3::new(*r, *h, *r)),
        }
    }

    /// The signed distance at `p`.
    pub fn eval<T: Num>(&self, p: V3<T>) -> T {
        match self {
            Prim3::Sphere { r } => p.length() - *r,
            Prim3::Box { b } => box_dist(p, *b),
            Prim3::RoundBox { b, r } => box_dist(p, *b - Vec3::splat(*r)) - *r,
            Prim3::Torus { major, minor } => v2(p.xz().length() - *major, p.y).length() - *minor,
            Prim3::Plane { n, h } => {
                let n = n.normalize();
                p.dot_c(n.to_array()) + *h
            }
            Prim3::Capsule { a, b, r } => {
                let pa = p.sub_c(a.to_array());
                let ba = *b - *a;
                let bb = ba.length_squared();
                // project onto the segment, clamped to its ends
                let h = if bb > 0.0 { (pa.dot_c(ba.to_array()) / bb).clamp(0.0, 1.0) } else { T::lit(0.0) };
                pa.sub(crate::num::V3::lit(ba.x, ba.y, ba.z).scale(h)).length() - *r
            }
            Prim3::CappedCylinder { h, r } => {
                let d = v2(p.xz().length() - *r, p.y.abs() - *h);
                d.x.max(d.y).min_c(0.0) + d.max_c(0.0).length()
            }
        }
    }
}

/// `sdBox` with half extents `b` (a zero extent gives the exact distance to the
/// degenerate box).
fn box_dist<T: Num>(p: V3<T>, b: Vec3) -> T {
    let q = p.abs().sub_c(b.to_array());
    q.max_c(0.0).length() + q.max_elem().min_c(0.0)
}

/// A sphere of radius `r` about the origin.
pub fn sphere(r: f32) -> Sdf {
    Sdf::prim3(Prim3::Sphere { r })
}

/// A box with half extents `half` (Quilez's `sdBox`; `box` is a Rust keyword).
pub fn box3(half: Vec3) -> Sdf {
    Sdf::prim3(Prim3::Box { b: half })
}

/// A box with half extents `half` and corners rounded by `r`.
pub fn round_box(half: Vec3, r: f32) -> Sdf {
    Sdf::prim3(Prim3::RoundBox { b: half, r })
}

/// A torus in the xz plane: ring radius `major`, tube radius `minor`.
pub fn torus(major: f32, minor: f32) -> Sdf {
    Sdf::prim3(Prim3::Torus { major, minor })
}

/// The half-space below the plane with normal `n` at signed offset `h`
/// (`plane(Vec3::Y, 0.0)` is the ground y ≤ 0).
pub fn plane(n: Vec3, h: f32) -> Sdf {
    Sdf::prim3(Prim3::Plane { n, h })
}

/// A capsule: the segment from `a` to `b` with radius `r`.
pub fn capsule(a: Vec3, b: Vec3, r: f32) -> Sdf {
    Sdf::prim3(Prim3::Capsule { a, b, r })
}

/// A cylinder about the y axis with half height `h` and radius `r`.
pub fn capped_cylinder(h: f32, r: f32) -> Sdf {
    Sdf::prim3(Prim3::CappedCylinder { h, r })
}

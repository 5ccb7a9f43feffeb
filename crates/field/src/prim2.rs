//! 2D primitives: Inigo Quilez's 2D distance functions, written once over [`Num`].
//!
//! 2D fields read (x, y) and ignore z; they make the article's figures, and
//! [`Sdf::revolve`] and [`Sdf::extrude`] turn them into solids. Names follow
//! Quilez's "2D Distance Functions" article; where a 3D primitive has the same
//! name the 2D one ends in `2` (`box2`, `triangle2`).

use crate::aabb::Aabb;
use crate::error::{self, FieldError};
use crate::num::{Num, V2};
use crate::sdf::{Exactness, Sdf};
use glam::Vec2;

/// A 2D primitive and its parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum Prim2 {
    /// `sdCircle`: radius `r` about the origin.
    Circle {
        /// Radius.
        r: f32,
    },
    /// `sdBox`: half extents `b`.
    Box {
        /// Half extents.
        b: Vec2,
    },
    /// `sdSegment`: the segment `a`–`b` (unsigned, zero thickness; add `round`).
    Segment {
        /// Start point.
        a: Vec2,
        /// End point.
        b: Vec2,
    },
    /// The half-plane `n·p + h ≤ 0` (the article's "ground line" with n = +y).
    HalfPlane {
        /// Unit normal.
        n: Vec2,
        /// Offset.
        h: f32,
    },
}

impl Prim2 {
    /// The primitive's name (as in the API).
    pub fn name(&self) -> &'static str {
        match self {
            Prim2::Circle { .. } => "circle",
            Prim2::Box { .. } => "box2",
            Prim2::Segment { .. } => "segment",
            Prim2::HalfPlane { .. } => "half_plane",
        }
    }

    /// Check the parameters.
    pub fn validate(&self) -> Result<(), FieldError> {
        let n = self.name();
        match self {
            Prim2::Circle { r } => error::positive(n, "r", *r),
            Prim2::Box { b } => error::positive2(n, "b", *b),
            Prim2::Segment { a, b } => {
                error::finite2(n, "a", *a)?;
                error::finite2(n, "b", *b)
            }
            Prim2::HalfPlane { n: normal, h } => {
                error::finite2(n, "n", *normal)?;
                error::check(n, "n", "a non-zero vector", normal.length(), |l| l > 1e-6)?;
                error::finite(n, "h", *h)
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

    /// A box holding the curve (z is unbounded: a 2D field is the same at every z).
    pub fn bounds(&self) -> Aabb {
        let flat = |min: Vec2, max: Vec2| Aabb::new(min.extend(f32::NEG_INFINITY), max.extend(f32::INFINITY));
        match self {
            Prim2::Circle { r } => flat(Vec2::splat(-r), Vec2::splat(*r)),
            Prim2::Box { b } => flat(-*b, *b),
            Prim2::Segment { a, b } => flat(a.min(*b), a.max(*b)),
            Prim2::HalfPlane { .. } => Aabb::EVERYTHING,
        }
    }

    /// The signed distance at `p`.
    pub fn eval<T: Num>(&self, p: V2<T>) -> T {
        match self {
            Prim2::Circle { r } => p.length() - *r,
            Prim2::Box { b } => {
                let d = p.abs().sub_c(b.to_array());
                d.max_c(0.0).length() + d.max_elem().min_c(0.0)
            }
            Prim2::Segment { a, b } => {
                let pa = p.sub_c(a.to_array());
                let ba = *b - *a;
                let bb = ba.length_squared();
                let h = if bb > 0.0 { (pa.dot_c(ba.to_array()) / bb).clamp(0.0, 1.0) } else { T::lit(0.0) };
                pa.sub(V2::lit(ba.x, ba.y).scale(h)).length()
            }
            Prim2::HalfPlane { n, h } => {
                let n = n.normalize();
                p.dot_c(n.to_array()) + *h
            }
        }
    }
}

/// A circle of radius `r` about the origin.
pub fn circle(r: f32) -> Sdf {
    Sdf::prim2(Prim2::Circle { r })
}

/// A 2D box with half extents `half`.
pub fn box2(half: Vec2) -> Sdf {
    Sdf::prim2(Prim2::Box { b: half })
}

/// The segment from `a` to `b` (zero thickness: use `.round(r)` for a stroke).
pub fn segment(a: Vec2, b: Vec2) -> Sdf {
    Sdf::prim2(Prim2::Segment { a, b })
}

/// The half-plane below the line with normal `n` at offset `h`
/// (`half_plane(Vec2::Y, 0.0)` is the article's ground line y ≤ 0).
pub fn half_plane(n: Vec2, h: f32) -> Sdf {
    Sdf::prim2(Prim2::HalfPlane { n, h })
}

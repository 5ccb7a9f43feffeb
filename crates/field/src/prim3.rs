//! 3D primitives: Inigo Quilez's distance functions, written once over [`Num`].
//!
//! Each variant of [`Prim3`] is one primitive with its parameters; the free
//! functions named after the primitives (`sphere`, `box3`, `torus`, …) build the
//! [`Sdf`] nodes. Every formula follows Quilez's "Distance Functions" article,
//! rewritten branch-free (`select` for the few real branches), so that the same
//! code is the reference evaluator and the tape. Solids of revolution reuse the
//! 2D profiles of `prim2` on `(√(x² + z²), y)`. Angles are taken in degrees. All
//! are exact unless [`Prim3::exactness`] says otherwise.
//!
//! Rejected: each formula written twice, once for `f32` and once for the tape (two
//! copies that can drift apart), and branches in them (see `prim2`).

use crate::aabb::Aabb;
use crate::error::{self, FieldError};
use crate::num::{Num, V3, v2, v3};
use crate::prim2::{
    arc_box, hexagon_dist, isosceles_dist, pie_dist, sin_cos_deg, trapezoid_dist, tube_arc_exactness,
    uneven_capsule_dist,
};
use crate::sdf::{Exactness, Sdf};
use glam::{Vec2, Vec3};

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
    /// `sdBoxFrame`: the twelve edges of the box with half extents `b`, as square
    /// bars of half thickness `e` flush with the box's faces.
    BoxFrame {
        /// Half extents of the whole frame.
        b: Vec3,
        /// Half thickness of the bars.
        e: f32,
    },
    /// `sdTorus`: ring radius `major` in the xz plane, tube radius `minor`.
    Torus {
        /// Ring radius.
        major: f32,
        /// Tube radius.
        minor: f32,
    },
    /// `sdCappedTorus`: the part of a torus in the xy plane (ring radius `ra`, tube
    /// radius `rb`) spanning `±angle` degrees about +y, with round ends.
    CappedTorus {
        /// Half aperture in degrees, in (0, 180].
        angle: f32,
        /// Ring radius.
        ra: f32,
        /// Tube radius.
        rb: f32,
    },
    /// `sdLink`: a chain link: a torus in the xy plane (ring radius `r1`, tube
    /// radius `r2`) stretched along y by `le` on each side.
    Link {
        /// Half length of the straight parts.
        le: f32,
        /// Ring radius.
        r1: f32,
        /// Tube radius.
        r2: f32,
    },
    /// `sdCylinder`: the infinite vertical cylinder about the line `x = c.x, z = c.y`.
    Cylinder {
        /// Centre in the xz plane.
        c: Vec2,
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
    /// `sdCappedCylinder` (arbitrary orientation): the flat-ended cylinder of
    /// radius `r` from `a` to `b`.
    CappedCylinderBetween {
        /// Centre of one end.
        a: Vec3,
        /// Centre of the other end.
        b: Vec3,
        /// Radius.
        r: f32,
    },
    /// `sdRoundedCylinder`: a y-axis cylinder of radius `ra` and half height `h`
    /// (both including the rounding) with its rims rounded by `rb`.
    RoundedCylinder {
        /// Radius.
        ra: f32,
        /// Rim radius.
        rb: f32,
        /// Half height.
        h: f32,
    },
    /// `sdCone` (exact): apex at the origin, opening down the −y axis with half
    /// angle `angle` degrees, cut flat at `y = −h`.
    Cone {
        /// Half angle at the apex in degrees, in (0, 90).
        angle: f32,
        /// Height.
        h: f32,
    },
    /// `sdCappedCone`: a y-axis frustum of half height `h`, radius `r1` at the
    /// bottom and `r2` at the top.
    CappedCone {
        /// Half height.
        h: f32,
        /// Bottom radius.
        r1: f32,
        /// Top radius.
        r2: f32,
    },
    /// `sdRoundCone`: spheres of radius `r1` at the origin and `r2` at `(0, h, 0)`
    /// and their tangent cone.
    RoundCone {
        /// Bottom radius.
        r1: f32,
        /// Top radius.
        r2: f32,
        /// Distance between the centres (more than `|r1 − r2|`).
        h: f32,
    },
    /// `sdPlane`: the half-space `n·p + h ≤ 0` (n normalized).
    Plane {
        /// Unit normal.
        n: Vec3,
        /// Offset.
        h: f32,
    },
    /// `sdHexPrism`: a regular hexagon in xy of inradius `h.x` (flat top),
    /// extruded along z to half length `h.y`.
    HexPrism {
        /// Inradius (x) and half length (y).
        h: Vec2,
    },
    /// A triangular prism: an equilateral triangle in xy with inradius `h.x/2`
    /// (a corner up), extruded along z to half length `h.y`. Exact: the
    /// triangle's distance (`sdEquilateralTriangle`) extruded, not Quilez's
    /// `sdTriPrism`, a max of the faces' planes that underestimates off the
    /// edges (rounded, its corners grew twice the radius, past its box).
    TriPrism {
        /// Twice the inradius (x) and half length (y).
        h: Vec2,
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
    /// `sdVerticalCapsule`: the segment from the origin to `(0, h, 0)` swept by
    /// radius `r`.
    VerticalCapsule {
        /// Length of the segment.
        h: f32,
        /// Radius.
        r: f32,
    },
    /// `sdSolidAngle`: the part of the ball of radius `ra` within `angle` degrees
    /// of +y (a cone from the centre capped by the sphere).
    SolidAngle {
        /// Half angle in degrees, in (0, 180).
        angle: f32,
        /// Radius.
        ra: f32,
    },
    /// `sdCutSphere`: the ball of radius `r` above the plane `y = h`.
    CutSphere {
        /// Radius.
        r: f32,
        /// Height of the cut, in (−r, r).
        h: f32,
    },
    /// `sdCutHollowSphere`: a bowl: the spherical shell of radius `r` and half
    /// thickness `t` below the plane `y = h`, with a round rim.
    CutHollowSphere {
        /// Radius of the shell's middle surface.
        r: f32,
        /// Height of the cut, in (−r, r).
        h: f32,
        /// Half thickness.
        t: f32,
    },
    /// `sdOctahedron` (the exact version): `|x| + |y| + |z| ≤ s`.
    Octahedron {
        /// Distance from the centre to a corner.
        s: f32,
    },
    /// `sdPyramid`: a square base of side 1 centred in the plane y = 0, apex at
    /// `(0, h, 0)`. Quilez's formula measures the four sides only; the base is
    /// added (the nearest part from below, and a nearer wall from low inside).
    Pyramid {
        /// Height.
        h: f32,
    },
    /// An ellipsoid with semi-axes `r`: a bound, the largest of three 1-Lipschitz
    /// bounds, so L = 1 whatever the aspect ratio.
    ///
    /// - Quilez's improved `k0·(k0 − 1)/k1`, outside only, divided by its own L
    ///   (below): near exact for a round ellipsoid, but its L grows like the
    ///   square of the aspect ratio.
    /// - The scaled sphere's `(k0 − 1)·min(r)`: in the frame where the ellipsoid
    ///   is the unit sphere a point is `k0 − 1` from it, and a step there is at
    ///   most `1 / min(r)` times the step in space. A bound on both sides.
    /// - The exact distance to the bounding box `±r`, which holds the ellipsoid:
    ///   outside, the box is nearer than the ellipsoid; inside, a ball around
    ///   the point that fits the ellipsoid fits the box too, so the box's depth
    ///   is at least the ellipsoid's. A long or flat ellipsoid fills its box
    ///   closely but for the corners, so this is what keeps its steps long.
    ///
    /// The largest of lower bounds is a lower bound, and of 1-Lipschitz
    /// functions 1-Lipschitz. Inside Quilez's formula is left out: it tends to
    /// `−r` along each axis at the centre (different values along different
    /// axes), so it is discontinuous there and overestimates the depth.
    /// Rejected: Quilez's formula alone with its L, which is 153 at an aspect
    /// ratio of 20, so that every step near such an ellipsoid was divided by 153
    /// and most rays ran out of steps.
    ///
    /// Quilez's L, derived: outside, write p = λ·e with e on the surface (λ = k0 ≥ 1) and n
    /// the unit normal at e. Then ∇f = (1 + α)·n − α·m with α = 1 − 1/λ ∈ [0, 1)
    /// and `mᵢ = nᵢ·S/aᵢ`, `aᵢ = rᵢ²`, `S = Σ nⱼ²·aⱼ`. |∇f|² is a convex quadratic
    /// in α, so it peaks at α = 0 (|∇f| = 1, on the surface) or as α → 1, where it
    /// is `F(w) = Σ wᵢ·(2 − S/aᵢ)²` over the weights `wᵢ = nᵢ²`. For a fixed S, F
    /// is linear in w, so its maximum over the simplex lies on an edge (two
    /// non-zero weights): a cubic in one variable, maximized exactly per pair of
    /// axes. L = √max(1, F); it grows like 0.385·(max r / min r)² for elongated
    /// ellipsoids (1 for a sphere). And |∇((k0 − 1)·min r)| = min r·k1/k0 ≤ 1.
    /// The pieces meet continuously at k0 = 1 (all three are 0 or below there).
    Ellipsoid {
        /// Semi-axes.
        r: Vec3,
    },
    /// `udTriangle`: the unsigned distance to the triangle `a`, `b`, `c`.
    Triangle {
        /// First corner.
        a: Vec3,
        /// Second corner.
        b: Vec3,
        /// Third corner.
        c: Vec3,
    },
    /// `udQuad`: the unsigned distance to the planar convex quad `a`, `b`, `c`, `d`.
    Quad {
        /// First corner.
        a: Vec3,
        /// Second corner.
        b: Vec3,
        /// Third corner.
        c: Vec3,
        /// Fourth corner.
        d: Vec3,
    },
}

impl Prim3 {
    /// Whether the solid (or, for the flat triangle and quad, the surface) is a
    /// convex set: what lets a repetition of a symmetric part wider than its
    /// cell evaluate one copy (see `CellCopies`).
    pub(crate) fn convex(&self) -> bool {
        matches!(
            self,
            Prim3::Sphere { .. }
                | Prim3::Box { .. }
                | Prim3::RoundBox { .. }
                | Prim3::Cylinder { .. }
                | Prim3::CappedCylinder { .. }
                | Prim3::CappedCylinderBetween { .. }
                | Prim3::RoundedCylinder { .. }
                | Prim3::CappedCone { .. }
                | Prim3::RoundCone { .. }
                | Prim3::Plane { .. }
                | Prim3::HexPrism { .. }
                | Prim3::TriPrism { .. }
                | Prim3::Capsule { .. }
                | Prim3::VerticalCapsule { .. }
                | Prim3::CutSphere { .. }
                | Prim3::Octahedron { .. }
                | Prim3::Pyramid { .. }
                | Prim3::Ellipsoid { .. }
                | Prim3::Triangle { .. }
                | Prim3::Quad { .. }
        )
    }

    /// Whether the field is known to be unchanged by mirroring axis `axis`
    /// (`x_axis → −x_axis`); `false` where it is not, or not known (the domain
    /// repetitions evaluate a neighbour copy too for a part that is not).
    pub(crate) fn mirror_symmetric(&self, axis: usize) -> bool {
        match self {
            // centred on the origin, symmetric on every axis
            Prim3::Sphere { .. }
            | Prim3::Box { .. }
            | Prim3::RoundBox { .. }
            | Prim3::BoxFrame { .. }
            | Prim3::Torus { .. }
            | Prim3::Link { .. }
            | Prim3::CappedCylinder { .. }
            | Prim3::RoundedCylinder { .. }
            | Prim3::HexPrism { .. }
            | Prim3::Octahedron { .. }
            | Prim3::Ellipsoid { .. } => true,
            // about the y axis, not centred on y
            Prim3::Cone { .. }
            | Prim3::CappedCone { .. }
            | Prim3::RoundCone { .. }
            | Prim3::VerticalCapsule { .. }
            | Prim3::SolidAngle { .. }
            | Prim3::CutSphere { .. }
            | Prim3::CutHollowSphere { .. }
            | Prim3::Pyramid { .. }
            | Prim3::CappedTorus { .. }
            | Prim3::TriPrism { .. } => axis != 1,
            Prim3::Cylinder { c, .. } => match axis {
                0 => c.x == 0.0,
                1 => true,
                _ => c.y == 0.0,
            },
            Prim3::Plane { n, .. } => n[axis] == 0.0,
            Prim3::CappedCylinderBetween { .. }
            | Prim3::Capsule { .. }
            | Prim3::Triangle { .. }
            | Prim3::Quad { .. } => false,
        }
    }

    /// The primitive's name (as in the API).
    pub fn name(&self) -> &'static str {
        match self {
            Prim3::Sphere { .. } => "sphere",
            Prim3::Box { .. } => "box3",
            Prim3::RoundBox { .. } => "round_box",
            Prim3::BoxFrame { .. } => "box_frame",
            Prim3::Torus { .. } => "torus",
            Prim3::CappedTorus { .. } => "capped_torus",
            Prim3::Link { .. } => "link",
            Prim3::Cylinder { .. } => "cylinder",
            Prim3::CappedCylinder { .. } => "capped_cylinder",
            Prim3::CappedCylinderBetween { .. } => "capped_cylinder_between",
            Prim3::RoundedCylinder { .. } => "rounded_cylinder",
            Prim3::Cone { .. } => "cone",
            Prim3::CappedCone { .. } => "capped_cone",
            Prim3::RoundCone { .. } => "round_cone",
            Prim3::Plane { .. } => "plane",
            Prim3::HexPrism { .. } => "hex_prism",
            Prim3::TriPrism { .. } => "tri_prism",
            Prim3::Capsule { .. } => "capsule",
            Prim3::VerticalCapsule { .. } => "vertical_capsule",
            Prim3::SolidAngle { .. } => "solid_angle",
            Prim3::CutSphere { .. } => "cut_sphere",
            Prim3::CutHollowSphere { .. } => "cut_hollow_sphere",
            Prim3::Octahedron { .. } => "octahedron",
            Prim3::Pyramid { .. } => "pyramid",
            Prim3::Ellipsoid { .. } => "ellipsoid",
            Prim3::Triangle { .. } => "triangle",
            Prim3::Quad { .. } => "quad",
        }
    }

    /// Check the parameters.
    pub fn validate(&self) -> Result<(), FieldError> {
        let n = self.name();
        match self {
            Prim3::Sphere { r } => error::positive(n, "r", *r),
            Prim3::Box { b } => error::positive3(n, "half", *b),
            Prim3::RoundBox { b, r } => {
                error::positive3(n, "half", *b)?;
                error::check(n, "r", "non-negative and at most the smallest half extent", *r, |r| {
                    r >= 0.0 && r <= b.min_element()
                })
            }
            Prim3::BoxFrame { b, e } => {
                error::positive3(n, "half", *b)?;
                error::check(n, "e", "positive and below half the smallest half extent", *e, |e| {
                    e > 0.0 && 2.0 * e < b.min_element()
                })
            }
            Prim3::Torus { major, minor } => {
                error::positive(n, "major", *major)?;
                error::positive(n, "minor", *minor)
            }
            Prim3::CappedTorus { angle, ra, rb } => {
                error::check(n, "angle", "in (0, 180] degrees", *angle, |a| a > 0.0 && a <= 180.0)?;
                error::positive(n, "ra", *ra)?;
                error::positive(n, "rb", *rb)
            }
            Prim3::Link { le, r1, r2 } => {
                error::non_negative(n, "le", *le)?;
                error::positive(n, "r1", *r1)?;
                error::positive(n, "r2", *r2)
            }
            Prim3::Cylinder { c, r } => {
                error::finite2(n, "c", *c)?;
                error::positive(n, "r", *r)
            }
            Prim3::CappedCylinder { h, r } => {
                error::positive(n, "h", *h)?;
                error::positive(n, "r", *r)
            }
            Prim3::CappedCylinderBetween { a, b, r } => {
                error::finite3(n, "a", *a)?;
                error::finite3(n, "b", *b)?;
                // (a shorter axis has no direction f32 resolves)
                error::holds(
                    n,
                    "b",
                    "a point at least 1e-9 from a (nearer, 32-bit floats underflow inside the distance)",
                    a.as_dvec3().distance(b.as_dvec3()) >= error::MIN_SIZE as f64,
                    error::nums(&b.to_array()),
                )?;
                error::positive(n, "r", *r)
            }
            Prim3::RoundedCylinder { ra, rb, h } => {
                error::positive(n, "ra", *ra)?;
                error::positive(n, "h", *h)?;
                error::check(n, "rb", "non-negative and at most ra and h", *rb, |v| v >= 0.0 && v <= ra.min(*h))
            }
            Prim3::Cone { angle, h } => {
                error::check(n, "angle", "between 0 and 90 degrees (exclusive)", *angle, |a| a > 0.0 && a < 90.0)?;
                error::positive(n, "h", *h)
            }
            Prim3::CappedCone { h, r1, r2 } => {
                error::positive(n, "h", *h)?;
                error::non_negative(n, "r1", *r1)?;
                error::non_negative(n, "r2", *r2)?;
                error::check(n, "r2", "positive where r1 is 0", *r2, |v| v > 0.0 || *r1 > 0.0)
            }
            Prim3::RoundCone { r1, r2, h } => {
                error::positive(n, "r1", *r1)?;
                error::positive(n, "r2", *r2)?;
                error::check(n, "h", "more than |r1 - r2|", *h, |h| h > (r1 - r2).abs())
            }
            Prim3::Plane { n: normal, h } => {
                error::finite3(n, "n", *normal)?;
                error::holds(n, "n", "a non-zero vector", normal.length() > 1e-6, error::nums(&normal.to_array()))?;
                error::finite(n, "h", *h)
            }
            Prim3::HexPrism { h } | Prim3::TriPrism { h } => error::positive2(n, "h", *h),
            Prim3::Capsule { a, b, r } => {
                error::finite3(n, "a", *a)?;
                error::finite3(n, "b", *b)?;
                error::positive(n, "r", *r)
            }
            Prim3::VerticalCapsule { h, r } => {
                error::non_negative(n, "h", *h)?;
                error::positive(n, "r", *r)
            }
            Prim3::SolidAngle { angle, ra } => {
                error::check(n, "angle", "between 0 and 180 degrees (exclusive)", *angle, |a| a > 0.0 && a < 180.0)?;
                error::positive(n, "ra", *ra)
            }
            Prim3::CutSphere { r, h } => {
                error::positive(n, "r", *r)?;
                error::check(n, "h", "strictly between -r and r", *h, |h| h.abs() < *r)
            }
            Prim3::CutHollowSphere { r, h, t } => {
                error::positive(n, "r", *r)?;
                error::check(n, "h", "strictly between -r and r", *h, |h| h.abs() < *r)?;
                error::positive(n, "t", *t)
            }
            Prim3::Octahedron { s } => error::positive(n, "s", *s),
            Prim3::Pyramid { h } => error::positive(n, "h", *h),
            Prim3::Ellipsoid { r } => error::positive3(n, "r", *r),
            Prim3::Triangle { a, b, c } => {
                error::finite3(n, "a", *a)?;
                error::finite3(n, "b", *b)?;
                error::finite3(n, "c", *c)?;
                let scale = a.distance(*b).max(a.distance(*c)).max(b.distance(*c));
                let area = (*b - *a).cross(*c - *a).length();
                error::holds(
                    n,
                    "c",
                    "a corner off the line through a and b",
                    area > 1e-7 * scale * scale,
                    error::nums(&c.to_array()),
                )
            }
            Prim3::Quad { a, b, c, d } => {
                for (param, v) in [("a", a), ("b", b), ("c", c), ("d", d)] {
                    error::finite3(n, param, *v)?;
                }
                let scale = a.distance(*c).max(b.distance(*d));
                // the diagonals' cross product: the normal of a non-degenerate quad
                let nor = (*c - *a).cross(*d - *b);
                let area = nor.length();
                error::holds(
                    n,
                    "d",
                    "four corners spanning an area",
                    area > 1e-7 * scale * scale,
                    error::nums(&d.to_array()),
                )?;
                let nor = nor / area;
                let off_plane = [b, c, d].iter().map(|v| (**v - *a).dot(nor).abs()).fold(0.0, f32::max);
                error::holds(
                    n,
                    "d",
                    "a corner in the plane of the others",
                    off_plane <= 1e-4 * scale,
                    error::nums(&d.to_array()),
                )?;
                // convex: every corner turns the same way as the diagonals
                let v = [*a, *b, *c, *d];
                let turn = (0..4)
                    .map(|i| (v[(i + 1) % 4] - v[i]).cross(v[(i + 2) % 4] - v[(i + 1) % 4]).dot(nor))
                    .fold(f32::INFINITY, f32::min);
                // (a rule on a derived number: the corner is what is shown)
                error::holds(
                    n,
                    "d",
                    "corners in order around a convex quad",
                    turn > 1e-7 * scale * scale,
                    error::nums(&d.to_array()),
                )
            }
        }
    }

    /// Whether the formula is the exact distance.
    ///
    /// Tubes (torus, capped torus, link, the bowl of a cut hollow sphere) are exact
    /// while the tube does not overlap itself (tube radius at most the ring
    /// radius; where the arc is wider than a half circle, also `ra·sin(angle) ≥ rb`:
    /// for the bowl, rim radius ≥ t when cut above the centre); otherwise the inside
    /// is a bound ([`Exactness::ExactOutside`]). The triangular prism and the ellipsoid are
    /// bounds.
    pub fn exactness(&self) -> Exactness {
        match self {
            Prim3::Torus { major, minor } if minor > major => Exactness::ExactOutside,
            Prim3::Link { r1, r2, .. } if r2 > r1 => Exactness::ExactOutside,
            Prim3::CappedTorus { angle, ra, rb } => tube_arc_exactness(*angle, *ra, *rb),
            // the bowl's profile is an arc about −y reaching the angle whose cosine is −h/r
            Prim3::CutHollowSphere { r, h, t } => {
                tube_arc_exactness((-(*h as f64) / *r as f64).acos().to_degrees() as f32, *r, *t)
            }
            Prim3::Ellipsoid { .. } => Exactness::Bound,
            _ => Exactness::Exact,
        }
    }

    /// An upper bound on the tape ops the formula records (a test holds it to
    /// compiled tapes), for the bound on what a field may compile to
    /// ([`crate::MAX_TAPE_OPS`]).
    pub fn ops(&self) -> usize {
        match self {
            Prim3::Sphere { .. } => 6,
            Prim3::Box { .. } => 24,
            Prim3::RoundBox { .. } => 26,
            Prim3::Torus { .. } => 13,
            Prim3::Plane { .. } => 8,
            Prim3::Capsule { .. } => 31,
            Prim3::CappedCylinder { .. } => 21,
            Prim3::BoxFrame { .. } => 92,
            Prim3::CappedTorus { .. } => 28,
            Prim3::Link { .. } => 17,
            Prim3::Cylinder { .. } => 9,
            Prim3::CappedCylinderBetween { .. } => 54,
            Prim3::RoundedCylinder { .. } => 22,
            Prim3::Cone { .. } => 44,
            Prim3::CappedCone { .. } => 47,
            Prim3::RoundCone { .. } => 32,
            Prim3::HexPrism { .. } => 41,
            Prim3::TriPrism { .. } => 40,
            Prim3::VerticalCapsule { .. } => 13,
            Prim3::SolidAngle { .. } => 36,
            Prim3::CutSphere { .. } => 36,
            Prim3::CutHollowSphere { .. } => 27,
            Prim3::Octahedron { .. } => 73,
            Prim3::Pyramid { .. } => 76,
            Prim3::Ellipsoid { .. } => 52,
            Prim3::Triangle { .. } => 123,
            Prim3::Quad { .. } => 161,
        }
    }

    /// A Lipschitz bound of the formula: 1 for every one (exact distances, and
    /// the bounds' formulas are made 1-Lipschitz: see their variants).
    pub fn lipschitz(&self) -> f32 {
        1.0
    }

    /// A box holding the surface.
    pub fn bounds(&self) -> Aabb {
        let of_points = |pts: &[Vec3]| {
            let min = pts.iter().fold(Vec3::INFINITY, |m, p| m.min(*p));
            let max = pts.iter().fold(Vec3::NEG_INFINITY, |m, p| m.max(*p));
            Aabb::new(min, max)
        };
        // a solid of revolution about y from its profile's box in (ρ, y)
        let revolved =
            |rho: f32, ymin: f32, ymax: f32| Aabb::new(Vec3::new(-rho, ymin, -rho), Vec3::new(rho, ymax, rho));
        match self {
            Prim3::Sphere { r } => Aabb::centered(Vec3::splat(*r)),
            Prim3::Box { b } | Prim3::RoundBox { b, .. } | Prim3::BoxFrame { b, .. } => Aabb::centered(*b),
            Prim3::Torus { major, minor } => Aabb::centered(Vec3::new(major + minor, *minor, major + minor)),
            Prim3::CappedTorus { angle, ra, rb } => {
                let (s, c) = sin_cos_deg(*angle);
                arc_box(s, c, *ra).expand(*rb)
            }
            Prim3::Link { le, r1, r2 } => Aabb::centered(Vec3::new(r1 + r2, le + r1 + r2, *r2)),
            Prim3::Cylinder { c, r } => {
                Aabb::new(Vec3::new(c.x - r, f32::NEG_INFINITY, c.y - r), Vec3::new(c.x + r, f32::INFINITY, c.y + r))
            }
            Prim3::CappedCylinder { h, r } => Aabb::centered(Vec3::new(*r, *h, *r)),
            Prim3::CappedCylinderBetween { a, b, r } => {
                // the end disks' extent per axis: r·√(1 − dᵢ²) for the unit axis d
                let d = (*b - *a).normalize_or_zero();
                let e = (Vec3::ONE - d * d).max(Vec3::ZERO).powf(0.5) * *r;
                Aabb::new(a.min(*b) - e, a.max(*b) + e)
            }
            Prim3::RoundedCylinder { ra, h, .. } => Aabb::centered(Vec3::new(*ra, *h, *ra)),
            Prim3::Cone { angle, h } => revolved(h * (*angle as f64).to_radians().tan() as f32, -h, 0.0),
            Prim3::CappedCone { h, r1, r2 } => revolved(r1.max(*r2), -h, *h),
            Prim3::RoundCone { r1, r2, h } => revolved(r1.max(*r2), -r1, h + r2),
            Prim3::Plane { .. } => Aabb::EVERYTHING,
            Prim3::HexPrism { h } => Aabb::centered(Vec3::new(h.x * 2.0 / 3f32.sqrt(), h.x, h.y)),
            Prim3::TriPrism { h } => {
                Aabb::new(Vec3::new(-h.x * TRI_K, -h.x * 0.5, -h.y), Vec3::new(h.x * TRI_K, h.x, h.y))
            }
            Prim3::Capsule { a, b, r } => Aabb::new(a.min(*b), a.max(*b)).expand(*r),
            Prim3::VerticalCapsule { h, r } => revolved(*r, -r, h + r),
            Prim3::SolidAngle { angle, ra } => {
                let (s, c) = sin_cos_deg(*angle);
                let b = arc_box(s, c, *ra);
                revolved(b.max.x, b.min.y.min(0.0), b.max.y)
            }
            Prim3::CutSphere { r, h } => {
                let w = (r * r - h * h).max(0.0).sqrt();
                revolved(if *h < 0.0 { *r } else { w }, *h, *r)
            }
            Prim3::CutHollowSphere { r, h, t } => {
                // the rim ring, or the equator when cut above it
                let w = (r * r - h * h).max(0.0).sqrt();
                revolved(if *h > 0.0 { r + t } else { w + t }, -r - t, h + t)
            }
            Prim3::Octahedron { s } => Aabb::centered(Vec3::splat(*s)),
            Prim3::Pyramid { h } => Aabb::new(Vec3::new(-0.5, 0.0, -0.5), Vec3::new(0.5, *h, 0.5)),
            Prim3::Ellipsoid { r } => Aabb::centered(*r),
            Prim3::Triangle { a, b, c } => of_points(&[*a, *b, *c]),
            Prim3::Quad { a, b, c, d } => of_points(&[*a, *b, *c, *d]),
        }
    }

    /// The signed distance at `p`.
    pub fn eval<T: Num>(&self, p: V3<T>) -> T {
        match self {
            Prim3::Sphere { r } => p.length() - *r,
            Prim3::Box { b } => box_dist(p, *b),
            Prim3::RoundBox { b, r } => box_dist(p, *b - Vec3::splat(*r)) - *r,
            Prim3::BoxFrame { b, e } => {
                let q = p.abs().sub_c(b.to_array());
                let w = v3((q.x + *e).abs() - *e, (q.y + *e).abs() - *e, (q.z + *e).abs() - *e);
                // outside: the nearest of the three bars through p's octant corner
                let bar = |x: T, y: T, z: T| v3(x, y, z).max_c(0.0).length() + x.max(y.max(z)).min_c(0.0);
                let out = bar(q.x, w.y, w.z).min(bar(w.x, q.y, w.z)).min(bar(w.x, w.y, q.z));
                // inside: the nearest of the outer faces and the three tunnels through the frame
                // (the min of the bars above underestimates the depth near the inner edges)
                let u = q.add_c([2.0 * e; 3]);
                let tunnel = |s: T, t: T| v2(s.max_c(0.0), t.max_c(0.0)).length();
                let depth = (-q.max_elem()).min(tunnel(u.y, u.z)).min(tunnel(u.x, u.z)).min(tunnel(u.x, u.y));
                out.select(out, -depth)
            }
            Prim3::Torus { major, minor } => v2(p.xz().length() - *major, p.y).length() - *minor,
            Prim3::CappedTorus { angle, ra, rb } => {
                let (s, c) = sin_cos_deg(*angle);
                let px = p.x.abs();
                // past the end: the distance to the end's centre; else to the ring.
                // (Quilez's `√(|p|² + ra² − 2·ra·k)` is the same, expanded: near a
                // thin tube it cancels to nothing, an error of about ε·ra²/rb)
                let end = v3(px - ra * s, p.y - ra * c, p.z).length();
                let ring = v2(v2(px, p.y).length() - *ra, p.z).length();
                (px * c - p.y * s).select(end, ring) - *rb
            }
            Prim3::Link { le, r1, r2 } => {
                let qy = (p.y.abs() - *le).max_c(0.0);
                v2(v2(p.x, qy).length() - *r1, p.z).length() - *r2
            }
            Prim3::Cylinder { c, r } => v2(p.x - c.x, p.z - c.y).length() - *r,
            Prim3::CappedCylinder { h, r } => {
                let d = v2(p.xz().length() - *r, p.y.abs() - *h);
                d.x.max(d.y).min_c(0.0) + d.max_c(0.0).length()
            }
            Prim3::CappedCylinderBetween { a, b, r } => {
                // in the cylinder's own frame: the axial coordinate along the unit
                // axis and the radial distance from it, then `sdCappedCylinder`'s
                // 2D box. (Quilez's division-free form scales both by |b − a|² and
                // squares them again: for a short axis the products underflow, and
                // the field read 0 everywhere.)
                let (half, u) = cylinder_axis(*a, *b);
                let pa = p.sub_c(a.to_array());
                let h = pa.dot_c(u.to_array());
                let radial = pa.sub(c3::<T>(u).scale(h)).length();
                let d = v2(radial - *r, (h - half).abs() - half);
                d.x.max(d.y).min_c(0.0) + d.max_c(0.0).length()
            }
            Prim3::RoundedCylinder { ra, rb, h } => {
                let d = v2(p.xz().length() - (ra - rb), p.y.abs() - (h - rb));
                d.x.max(d.y).min_c(0.0) + d.max_c(0.0).length() - *rb
            }
            Prim3::Cone { angle, h } => {
                let t = (*angle as f64).to_radians().tan() as f32;
                isosceles_dist(v2(p.xz().length(), p.y), Vec2::new(h * t, -h))
            }
            Prim3::CappedCone { h, r1, r2 } => trapezoid_dist(v2(p.xz().length(), p.y), *r1, *r2, *h),
            Prim3::RoundCone { r1, r2, h } => uneven_capsule_dist(v2(p.xz().length(), p.y), *r1, *r2, *h),
            Prim3::Plane { n, h } => {
                let n = n.normalize();
                p.dot_c(n.to_array()) + *h
            }
            Prim3::HexPrism { h } => {
                let d = hexagon_dist(p.xy(), h.x);
                let dz = p.z.abs() - h.y;
                d.max(dz).min_c(0.0) + v2(d.max_c(0.0), dz.max_c(0.0)).length()
            }
            // the exact triangle extruded (Quilez's sdTriPrism, the max of the
            // faces' planes, is a bound: rounded, its corners grew twice the
            // radius, past the box of the triangle grown by it)
            Prim3::TriPrism { h } => {
                let d = crate::prim2::equilateral_dist(p.xy(), h.x * 0.5);
                let dz = p.z.abs() - h.y;
                d.max(dz).min_c(0.0) + v2(d.max_c(0.0), dz.max_c(0.0)).length()
            }
            Prim3::Capsule { a, b, r } => seg_d2(p, *a, *b).sqrt() - *r,
            Prim3::VerticalCapsule { h, r } => v3(p.x, p.y - p.y.clamp(0.0, *h), p.z).length() - *r,
            Prim3::SolidAngle { angle, ra } => {
                let (s, c) = sin_cos_deg(*angle);
                pie_dist(v2(p.xz().length(), p.y), s, c, *ra)
            }
            Prim3::CutSphere { r, h } => {
                let w = (r * r - h * h).sqrt();
                let q = v2(p.xz().length(), p.y);
                // which part is nearest: the sphere, the flat cut, or the rim
                let s = (q.x * q.x * (h - r) + (q.y * -2.0 + (h + r)) * (w * w)).max(q.x * *h - q.y * w);
                let cut = (q.x - w).select(v2(q.x - w, q.y - *h).length(), q.y.rsub(*h));
                s.select(cut, q.length() - *r)
            }
            Prim3::CutHollowSphere { r, h, t } => {
                let w = (r * r - h * h).sqrt();
                let q = v2(p.xz().length(), p.y);
                // above the rim's cone: the distance to the rim; else to the sphere
                let rim = v2(q.x - w, q.y - *h).length();
                let shell = (q.length() - *r).abs();
                (q.y * w - q.x * *h).select(rim, shell) - *t
            }
            Prim3::Octahedron { s } => {
                let p = p.abs();
                let m = p.x + p.y + p.z - *s;
                // near an edge or corner: the distance to the edge of the face beside p's largest axis
                let edge = |x: T, y: T, z: T| {
                    let k = ((z - y + *s) * 0.5).clamp(0.0, *s);
                    v3(x, y - *s + k, z - k).length()
                };
                let face = m * 0.577_350_26;
                (m - p.x * 3.0).select(
                    edge(p.x, p.y, p.z),
                    (m - p.y * 3.0).select(edge(p.y, p.z, p.x), (m - p.z * 3.0).select(edge(p.z, p.x, p.y), face)),
                )
            }
            Prim3::Pyramid { h } => {
                let m2 = h * h + 0.25;
                // fold into the octant x ≥ z ≥ 0 and centre on the base edge
                let (ax, az) = (p.x.abs(), p.z.abs());
                let (x, z) = (ax.max(az) - 0.5, ax.min(az) - 0.5);
                let q = v3(z, p.y * *h - x * 0.5, x * *h + p.y * 0.5);
                let s = (-q.x).max_c(0.0);
                let t = ((q.y - z * 0.5) / (m2 + 0.25)).clamp(0.0, 1.0);
                let a = (q.x + s).square() * m2 + q.y * q.y;
                let b = (q.x + t * 0.5).square() * m2 + (q.y - t * m2).square();
                let c = q.y.min(q.x * -m2 - q.y * 0.5);
                let d2 = (-c).select(a.min(b), T::lit(0.0));
                // Quilez's distance to the four sides, signed
                let sides = ((d2 + q.z * q.z) / m2).sqrt() * q.z.max(-p.y).sign();
                // the base: nearest from below, and a nearer wall than the sides from low inside
                let base = v3((ax - 0.5).max_c(0.0), p.y, (az - 0.5).max_c(0.0)).length();
                p.y.select(sides.max(-p.y), base)
            }
            Prim3::Ellipsoid { r } => {
                // Quilez's k0 = |p / r| and k1 = |p / r²|, each scaled by a power of
                // the smallest semi-axis m (a = m·k0, b = m²·k1), so that
                // k0·(k0 − 1)/k1 = a·(a − m)/b and (k0 − 1)·m = a − m: the same
                // bound, but p / r² squared no longer overflows for points far out
                // in the shape's frame (under a strong scale), where k1 became
                // infinite and the bound 0
                let m = r.min_element();
                let a = v3(p.x * (m / r.x), p.y * (m / r.y), p.z * (m / r.z)).length();
                let b =
                    v3(p.x * (m * m / (r.x * r.x)), p.y * (m * m / (r.y * r.y)), p.z * (m * m / (r.z * r.z))).length();
                let outside = a * (a - m) / b.max_c(1e-37) * (1.0 / ellipsoid_lipschitz(*r));
                // three bounds, each 1-Lipschitz, and the largest kept: Quilez's
                // outside (over its L), the scaled sphere's (a − m) and the
                // bounding box's exact distance
                (a - m).select(outside, a - m).max(a - m).max(box_dist(p, *r))
            }
            Prim3::Triangle { a, b, c } => {
                let nor = (*b - *a).cross(*a - *c);
                // inside the prism over the triangle when p is on the inner side of all three edges
                let side = |u: Vec3, v: Vec3| p.sub_c(u.to_array()).dot_c((v - u).cross(nor).to_array()).sign();
                let inside = side(*a, *b) + side(*b, *c) + side(*c, *a);
                let edges = seg_d2(p, *a, *b).min(seg_d2(p, *b, *c)).min(seg_d2(p, *c, *a));
                let plane = p.sub_c(a.to_array()).dot_c(nor.to_array()).square() / nor.length_squared();
                (inside - 2.0).select(plane, edges).sqrt()
            }
            Prim3::Quad { a, b, c, d } => {
                let nor = (*b - *a).cross(*a - *d);
                let side = |u: Vec3, v: Vec3| p.sub_c(u.to_array()).dot_c((v - u).cross(nor).to_array()).sign();
                let inside = side(*a, *b) + side(*b, *c) + side(*c, *d) + side(*d, *a);
                let edges = seg_d2(p, *a, *b).min(seg_d2(p, *b, *c)).min(seg_d2(p, *c, *d)).min(seg_d2(p, *d, *a));
                let plane = p.sub_c(a.to_array()).dot_c(nor.to_array()).square() / nor.length_squared();
                (inside - 3.0).select(plane, edges).sqrt()
            }
        }
    }
}

/// √3/2: the triangular prism's side normals are `(±√3/2, 1/2)`.
const TRI_K: f32 = 0.866_025_4;

/// A constant vector.
fn c3<T: Num>(v: Vec3) -> V3<T> {
    V3::lit(v.x, v.y, v.z)
}

/// `sdBox` with half extents `b` (a zero extent gives the exact distance to the
/// degenerate box).
fn box_dist<T: Num>(p: V3<T>, b: Vec3) -> T {
    let q = p.abs().sub_c(b.to_array());
    q.max_c(0.0).length() + q.max_elem().min_c(0.0)
}

/// A cylinder's axis from `a` to `b`: half its length and its unit direction
/// (in f64, then rounded once).
fn cylinder_axis(a: Vec3, b: Vec3) -> (f32, Vec3) {
    let ba = b.as_dvec3() - a.as_dvec3();
    let len = ba.length();
    ((len * 0.5) as f32, (ba / len).as_vec3())
}

/// The squared distance from `p` to the segment `a`–`b`.
fn seg_d2<T: Num>(p: V3<T>, a: Vec3, b: Vec3) -> T {
    let pa = p.sub_c(a.to_array());
    let ba = b - a;
    let bb = ba.length_squared();
    // project onto the segment, clamped to its ends
    let h = if bb > 0.0 { (pa.dot_c(ba.to_array()) / bb).clamp(0.0, 1.0) } else { T::lit(0.0) };
    pa.sub(c3::<T>(ba).scale(h)).length2()
}

/// The Lipschitz bound of Quilez's ellipsoid formula outside (derived on
/// [`Prim3::Ellipsoid`]): `√max(1, F)` with F maximized over each pair of axes.
fn ellipsoid_lipschitz(r: Vec3) -> f32 {
    let a = [r.x as f64 * r.x as f64, r.y as f64 * r.y as f64, r.z as f64 * r.z as f64];
    let mut f = 1.0f64;
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        f = f.max(ellipsoid_edge_max(a[i], a[j]));
    }
    // a relative margin for the f32 rounding of the formula
    (f.sqrt() * (1.0 + 1e-4)) as f32
}

/// The maximum over x ∈ [0, 1] of `F(x) = (1 − x)·(2 − S/A)² + x·(2 − S/B)²` with
/// `S = (1 − x)·A + x·B`: a cubic `1 + k1·x + k2·x² + k3·x³`, maximized at its
/// stationary points (F(0) = F(1) = 1).
fn ellipsoid_edge_max(a: f64, b: f64) -> f64 {
    let d = b - a;
    let u = d / a;
    let c0 = 2.0 * b - a;
    let k1 = -(2.0 * u + 1.0) + c0 * c0 / (b * b);
    let k2 = u * u + 2.0 * u - 2.0 * c0 * d / (b * b);
    let k3 = -u * u + d * d / (b * b);
    let f = |x: f64| 1.0 + x * (k1 + x * (k2 + x * k3));
    // roots of F' = k1 + 2·k2·x + 3·k3·x²
    let (qa, qb, qc) = (3.0 * k3, 2.0 * k2, k1);
    let mut best = 1.0f64;
    let mut consider = |x: f64| {
        if (0.0..=1.0).contains(&x) {
            best = best.max(f(x));
        }
    };
    if qa.abs() < 1e-300 {
        if qb != 0.0 {
            consider(-qc / qb);
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let s = disc.sqrt();
            consider((-qb + s) / (2.0 * qa));
            consider((-qb - s) / (2.0 * qa));
        }
    }
    best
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

/// The edges of a box with half extents `half`, as bars of half thickness `e`.
pub fn box_frame(half: Vec3, e: f32) -> Sdf {
    Sdf::prim3(Prim3::BoxFrame { b: half, e })
}

/// A torus in the xz plane: ring radius `major`, tube radius `minor`.
pub fn torus(major: f32, minor: f32) -> Sdf {
    Sdf::prim3(Prim3::Torus { major, minor })
}

/// A torus arc in the xy plane spanning `±angle` degrees about +y (ring radius `ra`, tube radius `rb`).
pub fn capped_torus(angle: f32, ra: f32, rb: f32) -> Sdf {
    Sdf::prim3(Prim3::CappedTorus { angle, ra, rb })
}

/// A chain link: a torus in the xy plane (radii `r1`, `r2`) stretched by `le` each way along y.
pub fn link(le: f32, r1: f32, r2: f32) -> Sdf {
    Sdf::prim3(Prim3::Link { le, r1, r2 })
}

/// An infinite vertical cylinder of radius `r` about the line `x = c.x, z = c.y`.
pub fn cylinder(c: Vec2, r: f32) -> Sdf {
    Sdf::prim3(Prim3::Cylinder { c, r })
}

/// A cylinder about the y axis with half height `h` and radius `r`.
pub fn capped_cylinder(h: f32, r: f32) -> Sdf {
    Sdf::prim3(Prim3::CappedCylinder { h, r })
}

/// A flat-ended cylinder of radius `r` from `a` to `b`.
pub fn capped_cylinder_between(a: Vec3, b: Vec3, r: f32) -> Sdf {
    Sdf::prim3(Prim3::CappedCylinderBetween { a, b, r })
}

/// A y-axis cylinder of radius `ra` and half height `h` with rims rounded by `rb`.
pub fn rounded_cylinder(ra: f32, rb: f32, h: f32) -> Sdf {
    Sdf::prim3(Prim3::RoundedCylinder { ra, rb, h })
}

/// A cone with its apex at the origin, half angle `angle` degrees, opening down to `y = −h`.
pub fn cone(angle: f32, h: f32) -> Sdf {
    Sdf::prim3(Prim3::Cone { angle, h })
}

/// A y-axis frustum of half height `h`, radius `r1` at the bottom and `r2` at the top.
pub fn capped_cone(h: f32, r1: f32, r2: f32) -> Sdf {
    Sdf::prim3(Prim3::CappedCone { h, r1, r2 })
}

/// Spheres of radius `r1` at the origin and `r2` at `(0, h, 0)` joined by their tangent cone.
pub fn round_cone(r1: f32, r2: f32, h: f32) -> Sdf {
    Sdf::prim3(Prim3::RoundCone { r1, r2, h })
}

/// The half-space `n̂·p + h ≤ 0` below the plane with normal `n` (normalized):
/// the surface lies at `−h` along `n̂`, so `plane(Vec3::Y, 0.0)` is the ground
/// y ≤ 0 and `plane(Vec3::Y, 2.0)` the ground y ≤ −2 (a floor at y = 2 is
/// `plane(Vec3::Y, -2.0)`).
pub fn plane(n: Vec3, h: f32) -> Sdf {
    Sdf::prim3(Prim3::Plane { n, h })
}

/// A hexagonal prism along z: inradius `h.x`, half length `h.y`.
pub fn hex_prism(h: Vec2) -> Sdf {
    Sdf::prim3(Prim3::HexPrism { h })
}

/// A triangular prism along z (a bound): inradius `h.x / 2`, half length `h.y`.
pub fn tri_prism(h: Vec2) -> Sdf {
    Sdf::prim3(Prim3::TriPrism { h })
}

/// A capsule: the segment from `a` to `b` with radius `r`.
pub fn capsule(a: Vec3, b: Vec3, r: f32) -> Sdf {
    Sdf::prim3(Prim3::Capsule { a, b, r })
}

/// A capsule from the origin up to `(0, h, 0)` with radius `r`.
pub fn vertical_capsule(h: f32, r: f32) -> Sdf {
    Sdf::prim3(Prim3::VerticalCapsule { h, r })
}

/// The part of the ball of radius `ra` within `angle` degrees of +y.
pub fn solid_angle(angle: f32, ra: f32) -> Sdf {
    Sdf::prim3(Prim3::SolidAngle { angle, ra })
}

/// The ball of radius `r` above the plane `y = h`.
pub fn cut_sphere(r: f32, h: f32) -> Sdf {
    Sdf::prim3(Prim3::CutSphere { r, h })
}

/// A bowl: the shell of radius `r` and half thickness `t` below the plane `y = h`.
pub fn cut_hollow_sphere(r: f32, h: f32, t: f32) -> Sdf {
    Sdf::prim3(Prim3::CutHollowSphere { r, h, t })
}

/// The octahedron `|x| + |y| + |z| ≤ s`.
pub fn octahedron(s: f32) -> Sdf {
    Sdf::prim3(Prim3::Octahedron { s })
}

/// A pyramid with a unit square base in the plane y = 0 and its apex at `(0, h, 0)`.
pub fn pyramid(h: f32) -> Sdf {
    Sdf::prim3(Prim3::Pyramid { h })
}

/// An ellipsoid with semi-axes `r` (a bound, with L = 1 at any aspect ratio).
pub fn ellipsoid(r: Vec3) -> Sdf {
    Sdf::prim3(Prim3::Ellipsoid { r })
}

/// The unsigned distance to the triangle `a`, `b`, `c`.
pub fn triangle(a: Vec3, b: Vec3, c: Vec3) -> Sdf {
    Sdf::prim3(Prim3::Triangle { a, b, c })
}

/// The unsigned distance to the planar convex quad `a`, `b`, `c`, `d`.
pub fn quad(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> Sdf {
    Sdf::prim3(Prim3::Quad { a, b, c, d })
}

//! 2D primitives: Inigo Quilez's 2D distance functions, written once over [`Num`].
//!
//! 2D fields read (x, y) and ignore z; they make the article's figures, and
//! [`Sdf::revolve`] and [`Sdf::extrude`] turn them into solids. Names follow
//! Quilez's "2D Distance Functions" article; where a 3D primitive has the same
//! name the 2D one ends in `2` (`box2`, `triangle2`). Every formula is rewritten
//! branch-free (`select` for the real branches), so the same code is the
//! reference evaluator and the tape. Angles are taken in degrees. All are exact
//! unless [`Prim2::exactness`] says otherwise; a few profiles are shared with the
//! 3D solids of revolution in `prim3`.
//!
//! Rejected: branches in the formulas (the tape has none, and the lanes of one
//! block take different sides), and a separate reference copy of each formula (two
//! copies to keep equal).

use crate::aabb::Aabb;
use crate::error::{self, FieldError};
use crate::num::{Num, V2, v2};
use crate::sdf::{Exactness, Sdf};
use glam::{Vec2, Vec4};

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
    /// `sdRoundedBox`: half extents `b` (including the rounding) with one corner
    /// radius per quadrant, in Quilez's order: `r.x` top right (x > 0, y > 0),
    /// `r.y` bottom right, `r.z` top left, `r.w` bottom left.
    RoundedBox {
        /// Half extents.
        b: Vec2,
        /// Corner radii (top right, bottom right, top left, bottom left).
        r: Vec4,
    },
    /// `sdOrientedBox`: the rectangle along the segment `a`–`b` with full
    /// thickness `th` across it.
    OrientedBox {
        /// One end of the centre line.
        a: Vec2,
        /// The other end of the centre line.
        b: Vec2,
        /// Full thickness across the centre line.
        th: f32,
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
    /// `sdTriangle`: the triangle with corners `a`, `b`, `c` (either winding).
    Triangle {
        /// First corner.
        a: Vec2,
        /// Second corner.
        b: Vec2,
        /// Third corner.
        c: Vec2,
    },
    /// `sdEquilateralTriangle`: side `2r`, centroid at the origin, a corner up.
    EquilateralTriangle {
        /// Half the side length.
        r: f32,
    },
    /// `sdTriangleIsosceles`: apex at the origin, base corners at `(±q.x, q.y)`.
    IsoscelesTriangle {
        /// Half base width (x) and signed height of the base (y).
        q: Vec2,
    },
    /// `sdRhombus`: corners at `(±b.x, 0)` and `(0, ±b.y)`.
    Rhombus {
        /// Half diagonals.
        b: Vec2,
    },
    /// `sdTrapezoid`: half width `r1` at `y = −he`, `r2` at `y = +he`.
    Trapezoid {
        /// Half width of the bottom edge.
        r1: f32,
        /// Half width of the top edge.
        r2: f32,
        /// Half height.
        he: f32,
    },
    /// `sdParallelogram`: horizontal edges of half width `wi` at `y = ±he`, the top
    /// one shifted right by `sk` and the bottom one left by `sk`.
    Parallelogram {
        /// Half width of the horizontal edges.
        wi: f32,
        /// Half height.
        he: f32,
        /// Horizontal skew of the top edge.
        sk: f32,
    },
    /// `sdPentagon`: regular, inradius `r`, a flat edge on top.
    Pentagon {
        /// Inradius (centre to edge).
        r: f32,
    },
    /// `sdHexagon`: regular, inradius `r`, a flat edge on top.
    Hexagon {
        /// Inradius (centre to edge).
        r: f32,
    },
    /// `sdOctogon`: regular, inradius `r`, a flat edge on top.
    Octagon {
        /// Inradius (centre to edge).
        r: f32,
    },
    /// `sdStar`: `n` tips at radius `r`, one pointing up, and `n` inner corners
    /// between them at radius `r·sin(π/m − π/n)/sin(π/m)`: `m` in `[2, n]` sets the
    /// sharpness (2 gives the regular n-gon, n the thinnest tips, whose inner
    /// corners reach the origin).
    Star {
        /// Tip radius.
        r: f32,
        /// Number of tips.
        n: u32,
        /// Sharpness, from 2 up to `n` (not included: there the tips are needles).
        m: f32,
    },
    /// `sdPie`: the disk sector of radius `r` spanning `±angle` degrees about +y.
    Pie {
        /// Half aperture in degrees, in (0, 180).
        angle: f32,
        /// Radius.
        r: f32,
    },
    /// `sdArc`: the circular arc of radius `ra` spanning `±angle` degrees about +y,
    /// thickened by `rb` (round ends).
    Arc {
        /// Half aperture in degrees, in (0, 180].
        angle: f32,
        /// Radius of the arc's centre line.
        ra: f32,
        /// Half thickness.
        rb: f32,
    },
    /// `sdRing`: the annulus of centre radius `r` and full thickness `th`, cut
    /// square at `±angle` degrees about +y.
    Ring {
        /// Half aperture in degrees, in (0, 180].
        angle: f32,
        /// Centre radius.
        r: f32,
        /// Full thickness.
        th: f32,
    },
    /// `sdEllipse`: semi-axes `ab`. The nearest point is found by five unrolled
    /// steps of the evolute iteration (trig-free, from a 45° start), which keeps
    /// the distance within 2e-5 of exact for aspect ratios up to
    /// [`ELLIPSE_EXACT_ASPECT`] (measured by the exactness tests; four steps
    /// leave 1e-4 at aspect 10). A more drawn-out ellipse is a bound, the larger
    /// of the scaled circle's `(|p / ab| − 1)·min(ab)` and the bounding box's
    /// distance (L = 1, as the ellipsoid's): the iteration's point lies on the
    /// ellipse but not yet nearest, so its distance is too long, 23 times the
    /// distance at aspect 100, and rays would step through the shape.
    Ellipse {
        /// Semi-axes along x and y.
        ab: Vec2,
    },
    /// `sdPolygon`: the closed polygon through `v` (any number ≥ 3 of vertices,
    /// convex or not, even self-intersecting: inside is decided by the even-odd
    /// rule).
    Polygon {
        /// The vertices in order.
        v: Vec<Vec2>,
    },
    /// `sdCross`: the plus sign made of two bars of half length `b.x` and half
    /// width `b.y` (Quilez's extra rounding `r` is left to `.round`; his inside
    /// formula is replaced by an exact one, as his overestimates the depth where
    /// `b.x < 2·b.y`).
    Cross {
        /// Half length (x) and half width (y) of each bar.
        b: Vec2,
    },
    /// `sdVesica`: the lens where two disks of radius `r` centred at `(±d, 0)`
    /// overlap.
    Vesica {
        /// Radius of both disks.
        r: f32,
        /// Half the distance between their centres.
        d: f32,
    },
    /// `sdMoon`: the disk of radius `ra` at the origin minus the disk of radius `rb`
    /// at `(d, 0)`.
    Moon {
        /// Offset of the removed disk along +x.
        d: f32,
        /// Radius of the kept disk.
        ra: f32,
        /// Radius of the removed disk.
        rb: f32,
    },
    /// `sdHeart`: Quilez's heart scaled by `s` (tip at the origin, lobes up, about
    /// 1.1·s tall).
    Heart {
        /// Scale.
        s: f32,
    },
    /// `sdEgg`: Moss's egg (a half disk below, arcs of twice the radius above)
    /// rounded by `rb`; `ra` is the radius of the bottom, rounding included.
    Egg {
        /// Bottom radius (including the rounding).
        ra: f32,
        /// Rounding radius, at most `ra`.
        rb: f32,
    },
    /// `sdUnevenCapsule`: disks of radius `r1` at the origin and `r2` at `(0, h)`
    /// and their tangent hull.
    UnevenCapsule {
        /// Bottom radius.
        r1: f32,
        /// Top radius.
        r2: f32,
        /// Distance between the centres (more than `|r1 − r2|`).
        h: f32,
    },
}

impl Prim2 {
    /// Whether the shape is a convex set (see `Prim3::convex`).
    pub(crate) fn convex(&self) -> bool {
        matches!(
            self,
            Prim2::Circle { .. }
                | Prim2::Box { .. }
                | Prim2::RoundedBox { .. }
                | Prim2::OrientedBox { .. }
                | Prim2::Segment { .. }
                | Prim2::HalfPlane { .. }
                | Prim2::Triangle { .. }
                | Prim2::EquilateralTriangle { .. }
                | Prim2::IsoscelesTriangle { .. }
                | Prim2::Rhombus { .. }
                | Prim2::Trapezoid { .. }
                | Prim2::Parallelogram { .. }
                | Prim2::Pentagon { .. }
                | Prim2::Hexagon { .. }
                | Prim2::Octagon { .. }
                | Prim2::Ellipse { .. }
                | Prim2::Vesica { .. }
                | Prim2::UnevenCapsule { .. }
        )
    }

    /// Whether the field is known to be unchanged by mirroring axis `axis` of
    /// the plane (0: x, 1: y); see `Prim3::mirror_symmetric`.
    pub(crate) fn mirror_symmetric(&self, axis: usize) -> bool {
        match self {
            Prim2::Circle { .. }
            | Prim2::Box { .. }
            | Prim2::Rhombus { .. }
            | Prim2::Hexagon { .. }
            | Prim2::Octagon { .. }
            | Prim2::Ellipse { .. }
            | Prim2::Cross { .. }
            | Prim2::Vesica { .. } => axis < 2,
            // about the y axis
            Prim2::EquilateralTriangle { .. }
            | Prim2::IsoscelesTriangle { .. }
            | Prim2::Trapezoid { .. }
            | Prim2::Pentagon { .. }
            | Prim2::Star { .. }
            | Prim2::Pie { .. }
            | Prim2::Arc { .. }
            | Prim2::Heart { .. }
            | Prim2::Egg { .. } => axis == 0,
            _ => false,
        }
    }

    /// The primitive's name (as in the API).
    pub fn name(&self) -> &'static str {
        match self {
            Prim2::Circle { .. } => "circle",
            Prim2::Box { .. } => "box2",
            Prim2::RoundedBox { .. } => "rounded_box2",
            Prim2::OrientedBox { .. } => "oriented_box2",
            Prim2::Segment { .. } => "segment",
            Prim2::HalfPlane { .. } => "half_plane",
            Prim2::Triangle { .. } => "triangle2",
            Prim2::EquilateralTriangle { .. } => "equilateral_triangle",
            Prim2::IsoscelesTriangle { .. } => "isosceles_triangle",
            Prim2::Rhombus { .. } => "rhombus",
            Prim2::Trapezoid { .. } => "trapezoid",
            Prim2::Parallelogram { .. } => "parallelogram",
            Prim2::Pentagon { .. } => "pentagon",
            Prim2::Hexagon { .. } => "hexagon",
            Prim2::Octagon { .. } => "octagon",
            Prim2::Star { .. } => "star",
            Prim2::Pie { .. } => "pie",
            Prim2::Arc { .. } => "arc",
            Prim2::Ring { .. } => "ring",
            Prim2::Ellipse { .. } => "ellipse",
            Prim2::Polygon { .. } => "polygon",
            Prim2::Cross { .. } => "cross",
            Prim2::Vesica { .. } => "vesica",
            Prim2::Moon { .. } => "moon",
            Prim2::Heart { .. } => "heart",
            Prim2::Egg { .. } => "egg",
            Prim2::UnevenCapsule { .. } => "uneven_capsule",
        }
    }

    /// Check the parameters.
    pub fn validate(&self) -> Result<(), FieldError> {
        let n = self.name();
        match self {
            Prim2::Circle { r } => error::positive(n, "r", *r),
            Prim2::Box { b } => error::positive2(n, "half", *b),
            Prim2::RoundedBox { b, r } => {
                error::positive2(n, "half", *b)?;
                let lim = b.min_element();
                for (param, v) in [("radii.x", r.x), ("radii.y", r.y), ("radii.z", r.z), ("radii.w", r.w)] {
                    error::check(n, param, "non-negative and at most the smallest half extent", v, |v| {
                        (0.0..=lim).contains(&v)
                    })?;
                }
                Ok(())
            }
            Prim2::OrientedBox { a, b, th } => {
                error::finite2(n, "a", *a)?;
                error::finite2(n, "b", *b)?;
                error::holds(n, "b", "a point other than a", a.distance(*b) > 0.0, error::nums(&b.to_array()))?;
                error::positive(n, "th", *th)
            }
            Prim2::Segment { a, b } => {
                error::finite2(n, "a", *a)?;
                error::finite2(n, "b", *b)
            }
            Prim2::HalfPlane { n: normal, h } => {
                error::finite2(n, "n", *normal)?;
                error::holds(n, "n", "a non-zero vector", normal.length() > 1e-6, error::nums(&normal.to_array()))?;
                error::finite(n, "h", *h)
            }
            Prim2::Triangle { a, b, c } => {
                error::finite2(n, "a", *a)?;
                error::finite2(n, "b", *b)?;
                error::finite2(n, "c", *c)?;
                let scale = (*b - *a).length().max((*c - *a).length()).max((*c - *b).length());
                let area = (*b - *a).perp_dot(*c - *a).abs();
                error::holds(
                    n,
                    "c",
                    "a corner off the line through a and b",
                    area > 1e-7 * scale * scale,
                    error::nums(&c.to_array()),
                )
            }
            Prim2::EquilateralTriangle { r } | Prim2::Pentagon { r } | Prim2::Hexagon { r } | Prim2::Octagon { r } => {
                error::positive(n, "r", *r)
            }
            Prim2::IsoscelesTriangle { q } => {
                error::positive(n, "q.x", q.x)?;
                error::check(n, "q.y", "non-zero", q.y, |v| v != 0.0)
            }
            Prim2::Rhombus { b } => error::positive2(n, "b", *b),
            Prim2::Trapezoid { r1, r2, he } => {
                error::non_negative(n, "r1", *r1)?;
                error::non_negative(n, "r2", *r2)?;
                error::check(n, "r2", "positive where r1 is 0", *r2, |v| v > 0.0 || *r1 > 0.0)?;
                error::positive(n, "he", *he)
            }
            Prim2::Parallelogram { wi, he, sk } => {
                error::positive(n, "wi", *wi)?;
                error::positive(n, "he", *he)?;
                error::finite(n, "sk", *sk)
            }
            Prim2::Star { r, n: tips, m } => {
                error::positive(n, "r", *r)?;
                error::check(n, "n", "between 3 and 1000", *tips as f32, |v| (3.0..=1000.0).contains(&v))?;
                // (at m = n the edges run along the radius: n needles, no area)
                error::check(n, "m", "at least 2 and below n", *m, |v| v >= 2.0 && v < *tips as f32)
            }
            Prim2::Pie { angle, r } => {
                error::check(n, "angle", "between 0 and 180 degrees (exclusive)", *angle, |a| a > 0.0 && a < 180.0)?;
                error::positive(n, "r", *r)
            }
            Prim2::Arc { angle, ra, rb } => {
                error::check(n, "angle", "in (0, 180] degrees", *angle, |a| a > 0.0 && a <= 180.0)?;
                error::positive(n, "ra", *ra)?;
                error::positive(n, "rb", *rb)
            }
            Prim2::Ring { angle, r, th } => {
                error::check(n, "angle", "in (0, 180] degrees", *angle, |a| a > 0.0 && a <= 180.0)?;
                error::positive(n, "r", *r)?;
                error::check(n, "th", "positive and below twice r", *th, |t| t > 0.0 && t < 2.0 * *r)
            }
            Prim2::Ellipse { ab } => error::positive2(n, "ab", *ab),
            Prim2::Polygon { v } => {
                if v.len() < 3 {
                    return Err(FieldError::TooFewVertices(v.len()));
                }
                // (every sample visits every edge: a bound on the polygon is one on its cost;
                // the rule's text is the constant's, checked as the crate compiles)
                const _: () = assert!(MAX_POLYGON_VERTICES == 65_536, "the rule below names the limit");
                error::holds(n, "vertices", "at most 65536", v.len() <= MAX_POLYGON_VERTICES, v.len())?;
                for p in v {
                    error::finite2(n, "vertices", *p)?;
                }
                // a polygon whose vertices all lie on one line has no inside
                let far = v.iter().copied().max_by(|a, b| a.distance(v[0]).total_cmp(&b.distance(v[0])));
                let axis = far.unwrap_or(v[0]) - v[0];
                let area = v.iter().map(|p| axis.perp_dot(*p - v[0]).abs()).fold(0.0, f32::max);
                let on_line = format!("{} vertices on one line", v.len());
                error::holds(
                    n,
                    "vertices",
                    "spread over more than one line",
                    area > 1e-7 * axis.length_squared(),
                    on_line,
                )
            }
            Prim2::Cross { b } => {
                error::positive2(n, "b", *b)?;
                error::check(n, "b.y", "at most b.x", b.y, |v| v <= b.x)
            }
            Prim2::Vesica { r, d } => {
                error::positive(n, "r", *r)?;
                error::check(n, "d", "non-negative and below r", *d, |d| d >= 0.0 && d < *r)
            }
            Prim2::Moon { d, ra, rb } => {
                error::positive(n, "ra", *ra)?;
                error::positive(n, "rb", *rb)?;
                error::check(n, "d", "positive and below ra + rb (the disks overlap)", *d, |d| d > 0.0 && d < ra + rb)?;
                error::check(n, "rb", "below ra + d (something is left)", *rb, |rb| rb < ra + d)
            }
            Prim2::Heart { s } => error::positive(n, "s", *s),
            Prim2::Egg { ra, rb } => {
                error::positive(n, "ra", *ra)?;
                error::check(n, "rb", "non-negative and at most ra", *rb, |v| v >= 0.0 && v <= *ra)
            }
            Prim2::UnevenCapsule { r1, r2, h } => {
                error::positive(n, "r1", *r1)?;
                error::positive(n, "r2", *r2)?;
                error::check(n, "h", "more than |r1 - r2|", *h, |h| h > (r1 - r2).abs())
            }
        }
    }

    /// Whether the formula is the exact distance.
    ///
    /// All are exact where the shape is a well-formed region. The thickened arc is
    /// a tube about a curve: its inside is exact only while the tube does not
    /// overlap itself (`rb ≤ ra`, and where the arc is wider than a half circle its
    /// ends stay `2·rb` apart: `ra·sin(angle) ≥ rb`); otherwise the inside is a
    /// bound ([`Exactness::ExactOutside`]).
    pub fn exactness(&self) -> Exactness {
        match self {
            Prim2::Arc { angle, ra, rb } => tube_arc_exactness(*angle, *ra, *rb),
            Prim2::Ellipse { ab } if !ellipse_exact(*ab) => Exactness::Bound,
            _ => Exactness::Exact,
        }
    }

    /// An upper bound on the tape ops the formula records (a test holds it to
    /// compiled tapes), for the bound on what a field may compile to
    /// ([`crate::MAX_TAPE_OPS`]).
    pub fn ops(&self) -> usize {
        match self {
            Prim2::Circle { .. } => 7,
            Prim2::Box { .. } => 17,
            Prim2::Segment { .. } => 21,
            Prim2::HalfPlane { .. } => 6,
            Prim2::RoundedBox { .. } => 29,
            Prim2::OrientedBox { .. } => 27,
            Prim2::Triangle { .. } => 82,
            Prim2::EquilateralTriangle { .. } => 29,
            Prim2::IsoscelesTriangle { .. } => 43,
            Prim2::Rhombus { .. } => 33,
            Prim2::Trapezoid { .. } => 43,
            Prim2::Parallelogram { .. } => 54,
            Prim2::Pentagon { .. } => 37,
            Prim2::Hexagon { .. } => 27,
            Prim2::Octagon { .. } => 38,
            Prim2::Star { .. } => 42,
            Prim2::Pie { .. } => 32,
            Prim2::Arc { .. } => 23,
            Prim2::Ring { .. } => 32,
            Prim2::Ellipse { .. } => 249,
            Prim2::Polygon { v } => 8 + 28 * v.len(),
            Prim2::Cross { .. } => 34,
            Prim2::Vesica { .. } => 22,
            Prim2::Moon { .. } => 37,
            Prim2::Heart { .. } => 38,
            Prim2::Egg { .. } => 27,
            Prim2::UnevenCapsule { .. } => 28,
        }
    }

    /// A Lipschitz bound of the formula (1 for exact distances).
    pub fn lipschitz(&self) -> f32 {
        1.0
    }

    /// A box holding the curve (z is unbounded: a 2D field is the same at every z).
    pub fn bounds(&self) -> Aabb {
        let flat = |min: Vec2, max: Vec2| Aabb::new(min.extend(f32::NEG_INFINITY), max.extend(f32::INFINITY));
        let sym = |h: Vec2| flat(-h, h);
        let of_points = |pts: &[Vec2]| {
            let min = pts.iter().fold(Vec2::INFINITY, |m, p| m.min(*p));
            let max = pts.iter().fold(Vec2::NEG_INFINITY, |m, p| m.max(*p));
            flat(min, max)
        };
        match self {
            Prim2::Circle { r } => sym(Vec2::splat(*r)),
            Prim2::Box { b } | Prim2::RoundedBox { b, .. } => sym(*b),
            Prim2::OrientedBox { a, b, th } => {
                // the four corners: the ends moved ±th/2 across the centre line
                let d = (*b - *a).normalize_or_zero().perp() * (*th * 0.5);
                of_points(&[*a + d, *a - d, *b + d, *b - d])
            }
            Prim2::Segment { a, b } => flat(a.min(*b), a.max(*b)),
            Prim2::HalfPlane { .. } => Aabb::EVERYTHING,
            Prim2::Triangle { a, b, c } => of_points(&[*a, *b, *c]),
            Prim2::EquilateralTriangle { r } => {
                let k = 3f32.sqrt();
                flat(Vec2::new(-r, -r / k), Vec2::new(*r, 2.0 * r / k))
            }
            Prim2::IsoscelesTriangle { q } => of_points(&[Vec2::ZERO, Vec2::new(-q.x, q.y), *q]),
            Prim2::Rhombus { b } => sym(*b),
            Prim2::Trapezoid { r1, r2, he } => sym(Vec2::new(r1.max(*r2), *he)),
            Prim2::Parallelogram { wi, he, sk } => sym(Vec2::new(wi + sk.abs(), *he)),
            // circumradius = inradius / cos(π/n)
            Prim2::Pentagon { r } => sym(Vec2::splat(r / (std::f32::consts::PI / 5.0).cos())),
            Prim2::Hexagon { r } => sym(Vec2::new(r / (std::f32::consts::PI / 6.0).cos(), *r)),
            Prim2::Octagon { r } => sym(Vec2::splat(r / (std::f32::consts::PI / 8.0).cos())),
            Prim2::Star { r, .. } => sym(Vec2::splat(*r)),
            Prim2::Pie { angle, r } => {
                let (s, c) = sin_cos_deg(*angle);
                let arc = arc_box(s, c, *r);
                let b = arc.union(&Aabb::new(glam::Vec3::ZERO, glam::Vec3::ZERO));
                flat(b.min.truncate(), b.max.truncate())
            }
            Prim2::Arc { angle, ra, rb } => {
                let (s, c) = sin_cos_deg(*angle);
                let b = arc_box(s, c, *ra).expand(*rb);
                flat(b.min.truncate(), b.max.truncate())
            }
            Prim2::Ring { angle, r, th } => {
                let (s, c) = sin_cos_deg(*angle);
                let (ri, ro) = (r - th * 0.5, r + th * 0.5);
                let b = arc_box(s, c, ro).union(&arc_box(s, c, ri));
                flat(b.min.truncate(), b.max.truncate())
            }
            Prim2::Ellipse { ab } => sym(*ab),
            Prim2::Polygon { v } => of_points(v),
            Prim2::Cross { b } => sym(Vec2::splat(b.x)),
            Prim2::Vesica { r, d } => sym(Vec2::new(r - d, (r * r - d * d).sqrt())),
            Prim2::Moon { ra, .. } => sym(Vec2::splat(*ra)),
            Prim2::Heart { s } => {
                // the lobes: circles of radius √2/4 about (±1/4, 3/4)
                let lobe = std::f32::consts::SQRT_2 / 4.0;
                flat(Vec2::new(-(0.25 + lobe), 0.0) * *s, Vec2::new(0.25 + lobe, 0.75 + lobe) * *s)
            }
            Prim2::Egg { ra, rb } => {
                let r = ra - rb;
                flat(Vec2::new(-ra, -ra), Vec2::new(*ra, 3f32.sqrt() * r + rb))
            }
            Prim2::UnevenCapsule { r1, r2, h } => {
                let w = r1.max(*r2);
                flat(Vec2::new(-w, -r1), Vec2::new(w, h + r2))
            }
        }
    }

    /// The signed distance at `p`.
    pub fn eval<T: Num>(&self, p: V2<T>) -> T {
        match self {
            Prim2::Circle { r } => p.length() - *r,
            Prim2::Box { b } => box_dist(p, *b),
            Prim2::RoundedBox { b, r } => {
                // the corner radius of p's quadrant
                let rr = p.x.select(p.y.select(T::lit(r.x), T::lit(r.y)), p.y.select(T::lit(r.z), T::lit(r.w)));
                let q = p.abs().sub_c(b.to_array());
                let q = v2(q.x + rr, q.y + rr);
                q.x.max(q.y).min_c(0.0) + q.max_c(0.0).length() - rr
            }
            Prim2::OrientedBox { a, b, th } => {
                let l = a.distance(*b);
                let d = (*b - *a) / l;
                // into the box's frame: centre at the origin, length along x
                let q = p.sub_c(((*a + *b) * 0.5).to_array());
                let q = v2(q.x * d.x + q.y * d.y, q.y * d.x - q.x * d.y);
                box_dist(q, Vec2::new(l * 0.5, *th * 0.5))
            }
            Prim2::Segment { a, b } => seg_d2(p, *a, *b).sqrt(),
            Prim2::HalfPlane { n, h } => {
                let n = n.normalize();
                p.dot_c(n.to_array()) + *h
            }
            Prim2::Triangle { a, b, c } => triangle_dist(p, *a, *b, *c),
            Prim2::EquilateralTriangle { r } => {
                let k = 3f32.sqrt();
                let x = p.x.abs() - *r;
                let y = p.y + *r / k;
                // reflect into the half beside the lower right edge
                let c = x + y * k;
                let (x, y) = (c.select((x - y * k) * 0.5, x), c.select((-(x * k) - y) * 0.5, y));
                let x = x - x.clamp(-2.0 * r, 0.0);
                -v2(x, y).length() * y.sign()
            }
            Prim2::IsoscelesTriangle { q } => isosceles_dist(p, *q),
            Prim2::Rhombus { b } => {
                let p = p.abs();
                let bb = b.length_squared();
                // ndot(b − 2p, b) / |b|²: where along the edge the nearest point lies
                let h = ((p.x * (-2.0 * b.x) + p.y * (2.0 * b.y) + (b.x * b.x - b.y * b.y)) / bb).clamp(-1.0, 1.0);
                let d = v2(p.x - (h.rsub(1.0) * (0.5 * b.x)), p.y - ((h + 1.0) * (0.5 * b.y))).length();
                d * (p.x * b.y + p.y * b.x - b.x * b.y).sign()
            }
            Prim2::Trapezoid { r1, r2, he } => trapezoid_dist(p, *r1, *r2, *he),
            Prim2::Parallelogram { wi, he, sk } => {
                let e = Vec2::new(*sk, *he);
                // fold the lower half onto the upper half
                let f = p.y.select(T::lit(1.0), T::lit(-1.0));
                let p = p.scale(f);
                // the top edge
                let w = p.sub_c(e.to_array());
                let wx = w.x - w.x.clamp(-*wi, *wi);
                let (dx, dy) = (v2(wx, w.y).length2(), -w.y);
                // the slanted edge on the side of p
                let s = p.x * e.y - p.y * e.x;
                let p = p.scale(s.select(T::lit(1.0), T::lit(-1.0)));
                let v = p.sub_c([*wi, 0.0]);
                let t = (v.dot_c(e.to_array()) / e.length_squared()).clamp(-1.0, 1.0);
                let v = v.sub(V2::lit(e.x, e.y).scale(t));
                let dx = dx.min(v.length2());
                let dy = dy.min(s.abs().rsub(wi * he));
                dx.sqrt() * (-dy).sign()
            }
            Prim2::Pentagon { r } => {
                let (kx, ky, kz) = (0.809_017, 0.587_785_24, 0.726_542_5);
                let p = v2(p.x.abs(), p.y);
                let p = reflect(p, -kx, ky);
                let p = reflect(p, kx, ky);
                flat_top_edge(p, *r, kz)
            }
            Prim2::Hexagon { r } => hexagon_dist(p, *r),
            Prim2::Octagon { r } => {
                let (kx, ky, kz) = (-0.923_879_5, 0.382_683_43, 0.414_213_57);
                let p = p.abs();
                let p = reflect(p, kx, ky);
                let p = reflect(p, -kx, ky);
                flat_top_edge(p, *r, kz)
            }
            Prim2::Star { r, n, m } => {
                let an = std::f64::consts::PI / *n as f64;
                let en = std::f64::consts::PI / *m as f64;
                let (acs, ecs) = ((an.cos() as f32, an.sin() as f32), (en.cos() as f32, en.sin() as f32));
                // fold the angle (measured from +y) into one tip's sector
                let bn = p.x.atan2(p.y).modulo((2.0 * an) as f32) - an as f32;
                let l = p.length();
                let q = v2(l * bn.cos(), l * bn.sin().abs());
                let q = q.sub_c([r * acs.0, r * acs.1]);
                // nearest point on the edge from the tip inward
                let t = (-(q.x * ecs.0 + q.y * ecs.1)).clamp(0.0, r * acs.1 / ecs.1);
                let q = v2(q.x + t * ecs.0, q.y + t * ecs.1);
                q.length() * q.x.sign()
            }
            Prim2::Pie { angle, r } => {
                let (s, c) = sin_cos_deg(*angle);
                pie_dist(p, s, c, *r)
            }
            Prim2::Arc { angle, ra, rb } => {
                let (s, c) = sin_cos_deg(*angle);
                let px = p.x.abs();
                // past the end: distance to the end point; else to the circle
                let end = v2(px - s * ra, p.y - c * ra).length();
                let circ = (v2(px, p.y).length() - *ra).abs();
                (px * c - p.y * s).select(end, circ) - *rb
            }
            // a full ring has no cut (at 180° the cut's edge, sin π rounded to
            // 1.2e-16, kept a slit of width 0 at −y)
            Prim2::Ring { angle, r, th } if *angle >= 180.0 => (p.length() - *r).abs() - th * 0.5,
            Prim2::Ring { angle, r, th } => {
                let (s, c) = sin_cos_deg(*angle);
                let px = p.x.abs();
                // rotate so that the cut's direction is +y and the kept side is x < 0
                let q = v2(px * c - p.y * s, px * s + p.y * c);
                let annulus = (q.length() - *r).abs() - th * 0.5;
                let cut = v2(q.x, (q.y.rsub(*r).abs() - th * 0.5).max_c(0.0)).length() * q.x.sign();
                annulus.max(cut)
            }
            // (a circle: the ellipse's solver read 0 at its centre)
            Prim2::Ellipse { ab } if ab.x == ab.y => p.length() - ab.x,
            Prim2::Ellipse { ab } if ellipse_exact(*ab) => ellipse_dist(p, *ab),
            Prim2::Ellipse { ab } => {
                let m = ab.min_element();
                let scaled = v2(p.x * (m / ab.x), p.y * (m / ab.y)).length() - m;
                scaled.max(box_dist(p, *ab))
            }
            Prim2::Polygon { v } => polygon_dist(p, v),
            Prim2::Cross { b } => {
                let p = p.abs();
                let (x, y) = (p.x.max(p.y), p.x.min(p.y));
                let q = v2(x - b.x, y - b.y);
                let k = q.x.max(q.y);
                // outside: the distance to the bar along x (the nearer one in this octant)
                let outside = q.max_c(0.0).length();
                // inside: to the bar's end or to the notch beyond the inner corner (b.y, b.y)
                // (Quilez's formula overestimates this where the arms are shorter than wide)
                let notch = v2(x.rsub(b.y).max_c(0.0), y.rsub(b.y).max_c(0.0)).length();
                let inside = -(x.rsub(b.x).min(notch));
                k.select(outside, inside)
            }
            // (of d = 0 a disk: the tip's test, 0 on the axis, took the axis for the tip)
            Prim2::Vesica { r, d } if *d == 0.0 => p.length() - *r,
            Prim2::Vesica { r, d } => {
                let p = p.abs();
                let b = (r * r - d * d).sqrt();
                let tip = v2(p.x, p.y - b).length();
                let circ = v2(p.x + *d, p.y).length() - *r;
                ((p.y - b) * *d - p.x * b).select(tip, circ)
            }
            // a bite wholly inside the disk (or touching it from inside) leaves no horns: the ring's two
            // circles are the distance (the horn's test, with the horn at the
            // axis, took the axis itself for a horn: 5.4 where the disk was 0.6 away)
            Prim2::Moon { d, ra, rb } if d + rb <= *ra => (p.length() - *ra).max(-(v2(p.x - *d, p.y).length() - *rb)),
            Prim2::Moon { d, ra, rb } => {
                let py = p.y.abs();
                let a = (ra * ra - rb * rb + d * d) / (2.0 * d);
                let b = (ra * ra - a * a).max(0.0).sqrt();
                // near a horn: the distance to the horn's point
                let c = (p.x * b - py * a) * *d - (py.rsub(b)).max_c(0.0) * (d * d);
                let horn = v2(p.x - a, py - b).length();
                let body = (v2(p.x, py).length() - *ra).max(-(v2(p.x - *d, py).length() - *rb));
                c.select(horn, body)
            }
            Prim2::Heart { s } => {
                let q = p.scale_c(1.0 / *s);
                let x = q.x.abs();
                let y = q.y;
                let lobe = v2(x - 0.25, y - 0.75).length() - std::f32::consts::SQRT_2 / 4.0;
                let t = (x + y).max_c(0.0) * 0.5;
                let low = v2(x, y - 1.0).length2().min(v2(x - t, y - t).length2()).sqrt() * (x - y).sign();
                (x + y - 1.0).select(lobe, low) * *s
            }
            Prim2::Egg { ra, rb } => {
                let k = 3f32.sqrt();
                let x = p.x.abs();
                let r = ra - rb;
                let bottom = p.length() - r;
                let top = v2(x, p.y - k * r).length();
                let side = v2(x + r, p.y).length() - 2.0 * r;
                p.y.select(((x + r) * k - p.y).select(side, top), bottom) - *rb
            }
            Prim2::UnevenCapsule { r1, r2, h } => uneven_capsule_dist(p, *r1, *r2, *h),
        }
    }
}

/// `(sin, cos)` of an angle in degrees, computed in f64 (so 180° gives sin 0, not
/// a tiny negative number).
pub(crate) fn sin_cos_deg(deg: f32) -> (f32, f32) {
    let r = (deg as f64).to_radians();
    (r.sin() as f32, r.cos() as f32)
}

/// The exactness of a tube of radius `rb` about an arc of radius `ra` spanning
/// `±angle` degrees: exact while the tube does not overlap itself.
///
/// For a point x at distance rb from its nearest arc point c, every other arc point
/// c' at angle Δ from c satisfies |x − c'|² ≥ rb² + 2·ra·(1 − cos Δ)·(ra − rb) in
/// the arc's interior, and near an end (where x may lean past the end) the extra
/// term is −2·rb·ra·sin Δ, which only matters for Δ beyond a half turn; there the
/// condition is `ra·sin(Δ/2) ≥ rb`, tightest at the full span: `ra·sin(angle) ≥ rb`.
pub(crate) fn tube_arc_exactness(angle: f32, ra: f32, rb: f32) -> Exactness {
    let (s, _) = sin_cos_deg(angle);
    if rb <= ra && (angle <= 90.0 || angle >= 180.0 || ra * s >= rb) {
        Exactness::Exact
    } else {
        Exactness::ExactOutside
    }
}

/// The box of the arc of radius `r` spanning `±angle` about +y (given as its sin and
/// cos), in the plane z = 0.
pub(crate) fn arc_box(s: f32, c: f32, r: f32) -> Aabb {
    // x reaches r once the arc passes the horizontal; y falls to the ends' height
    let x = if c <= 0.0 { r } else { r * s };
    Aabb::new(glam::Vec3::new(-x, r * c, 0.0), glam::Vec3::new(x, r, 0.0))
}

/// A constant vector.
fn c2<T: Num>(v: Vec2) -> V2<T> {
    V2::lit(v.x, v.y)
}

/// `sdBox` with half extents `b`.
pub(crate) fn box_dist<T: Num>(p: V2<T>, b: Vec2) -> T {
    let d = p.abs().sub_c(b.to_array());
    d.max_c(0.0).length() + d.max_elem().min_c(0.0)
}

/// The squared distance from `p` to the segment `a`–`b`.
pub(crate) fn seg_d2<T: Num>(p: V2<T>, a: Vec2, b: Vec2) -> T {
    let pa = p.sub_c(a.to_array());
    let ba = b - a;
    let bb = ba.length_squared();
    // project onto the segment, clamped to its ends
    let h = if bb > 0.0 { (pa.dot_c(ba.to_array()) / bb).clamp(0.0, 1.0) } else { T::lit(0.0) };
    pa.sub(c2::<T>(ba).scale(h)).length2()
}

/// Reflect `p` across the line through the origin with unit normal `(nx, ny)` when
/// it lies on the negative side (the fold of the regular polygons).
fn reflect<T: Num>(p: V2<T>, nx: f32, ny: f32) -> V2<T> {
    let t = (p.x * nx + p.y * ny).min_c(0.0) * 2.0;
    v2(p.x - t * nx, p.y - t * ny)
}

/// Signed distance to the flat top edge `y = r`, `|x| ≤ k·r`, of a folded regular
/// polygon (inside is below).
fn flat_top_edge<T: Num>(p: V2<T>, r: f32, k: f32) -> T {
    let q = v2(p.x - p.x.clamp(-k * r, k * r), p.y - r);
    q.length() * q.y.sign()
}

/// `sdHexagon`: inradius `r`, flat top (shared with the hexagonal prism).
pub(crate) fn hexagon_dist<T: Num>(p: V2<T>, r: f32) -> T {
    let (kx, ky, kz) = (-0.866_025_4, 0.5, 0.577_350_26);
    let p = reflect(p.abs(), kx, ky);
    flat_top_edge(p, r, kz)
}

/// `sdEquilateralTriangle`: centred, a corner up, inradius `inr` (shared with
/// the triangular prism). Fold onto the right half, then across the right
/// edge's normal onto the bottom edge's side, then the distance to that edge.
pub(crate) fn equilateral_dist<T: Num>(p: V2<T>, inr: f32) -> T {
    let k = 3f32.sqrt();
    // (half a side: the bottom edge runs from −r to r at y = −inr)
    let r = inr * k;
    let (x, y) = (p.x.abs() - r, p.y + inr);
    let past = x + y * k;
    let (fx, fy) = ((x - y * k) * 0.5, (x * -k - y) * 0.5);
    let (x, y) = (past.select(fx, x), past.select(fy, y));
    let x = x - x.clamp(-2.0 * r, 0.0);
    -(v2(x, y).length()) * y.sign()
}

/// `sdTriangle` with corners `a`, `b`, `c`.
fn triangle_dist<T: Num>(p: V2<T>, a: Vec2, b: Vec2, c: Vec2) -> T {
    // the winding, so that inside is negative for either order
    let s = (b - a).perp_dot(a - c).signum();
    // per edge: the squared distance, and which side of its line p is on (negative inside)
    let side = |v: Vec2, e: Vec2| {
        let w = p.sub_c(v.to_array());
        (w.x * e.y - w.y * e.x) * s
    };
    let d2 = seg_d2(p, a, b).min(seg_d2(p, b, c)).min(seg_d2(p, c, a));
    let sd = side(a, b - a).min(side(b, c - b)).min(side(c, a - c));
    -(d2.sqrt()) * sd.sign()
}

/// `sdTriangleIsosceles`: apex at the origin, base corners `(±q.x, q.y)` (shared
/// with the cone).
pub(crate) fn isosceles_dist<T: Num>(p: V2<T>, q: Vec2) -> T {
    let p = v2(p.x.abs(), p.y);
    // nearest points on the slanted side and on the base
    let a = p.sub(c2::<T>(q).scale((p.dot_c(q.to_array()) / q.length_squared()).clamp(0.0, 1.0)));
    let b = v2(p.x - (p.x / q.x).clamp(0.0, 1.0) * q.x, p.y - q.y);
    let s = -q.y.signum();
    let d = a.length2().min(b.length2());
    let side = ((p.x * q.y - p.y * q.x) * s).min((p.y - q.y) * s);
    -(d.sqrt()) * side.sign()
}

/// `sdTrapezoid` (shared with the capped cone): half widths `r1` at `y = −he` and
/// `r2` at `y = +he`.
pub(crate) fn trapezoid_dist<T: Num>(p: V2<T>, r1: f32, r2: f32, he: f32) -> T {
    let k1 = Vec2::new(r2, he);
    let k2 = Vec2::new(r2 - r1, 2.0 * he);
    let px = p.x.abs();
    // nearest point on the cap (top or bottom, whichever half p is in)
    let rr = p.y.select(T::lit(r2), T::lit(r1));
    let ca = v2(px - px.min(rr), p.y.abs() - he);
    // nearest point on the slanted side
    let t = ((p.x.abs() * -k2.x - p.y * k2.y + k1.dot(k2)) / k2.length_squared()).clamp(0.0, 1.0);
    let cb = v2(px - k1.x + t * k2.x, p.y - k1.y + t * k2.y);
    let s = cb.x.max(ca.y).select(T::lit(1.0), T::lit(-1.0));
    s * ca.length2().min(cb.length2()).sqrt()
}

/// `sdPie` (shared with the solid angle): the sector of radius `r` spanning the
/// angle with sine `s` and cosine `c` about +y.
pub(crate) fn pie_dist<T: Num>(p: V2<T>, s: f32, c: f32, r: f32) -> T {
    let px = p.x.abs();
    let l = v2(px, p.y).length() - r;
    let t = (px * s + p.y * c).clamp(0.0, r);
    let m = v2(px - t * s, p.y - t * c).length();
    l.max(m * (px * c - p.y * s).sign())
}

/// `sdUnevenCapsule` (shared with the round cone): disks of radius `r1` at the
/// origin and `r2` at `(0, h)`, and their tangent hull.
pub(crate) fn uneven_capsule_dist<T: Num>(p: V2<T>, r1: f32, r2: f32, h: f32) -> T {
    let b = (r1 - r2) / h;
    let a = (1.0 - b * b).sqrt();
    let q = v2(p.x.abs(), p.y);
    // which part is nearest: below the bottom tangent circle, above the top one, or the side
    let k = q.x * -b + q.y * a;
    let bottom = q.length() - r1;
    let top = v2(q.x, q.y - h).length() - r2;
    let side = q.x * a + q.y * b - r1;
    (-k).select(bottom, (k - a * h).select(top, side))
}

/// The ellipse with semi-axes `ab`: the nearest point by the evolute iteration.
///
/// Each step takes the current point on the quarter ellipse, the centre of
/// curvature there (on the evolute), and moves to where the ray from that centre
/// to p crosses the osculating circle, renormalized onto the ellipse. It is
/// trig-free and converges from the 45° start for every p in the first quadrant.
fn ellipse_dist<T: Num>(p: V2<T>, ab: Vec2) -> T {
    debug_assert!(ellipse_exact(ab));
    let (a, b) = (ab.x, ab.y);
    let pa = p.abs();
    let mut tx = T::lit(std::f32::consts::FRAC_1_SQRT_2);
    let mut ty = tx;
    let (kx, ky) = ((a * a - b * b) / a, (b * b - a * a) / b);
    for _ in 0..5 {
        let (x, y) = (tx * a, ty * b);
        // the centre of curvature
        let ex = tx * tx * tx * kx;
        let ey = ty * ty * ty * ky;
        let r = v2(x - ex, y - ey).length();
        let qx = pa.x - ex;
        let qy = pa.y - ey;
        let q = v2(qx, qy).length().max_c(1e-20);
        let f = r / q;
        tx = ((qx * f + ex) / a).clamp(0.0, 1.0);
        ty = ((qy * f + ey) / b).clamp(0.0, 1.0);
        let t = v2(tx, ty).length().max_c(1e-20);
        tx = tx / t;
        ty = ty / t;
    }
    let d = v2(pa.x - tx * a, pa.y - ty * b).length();
    // the sign of the implicit equation decides inside
    let g = (pa.x / a).square() + (pa.y / b).square() - 1.0;
    d * g.sign()
}

/// The largest ratio of an ellipse's axes that its iteration resolves (see
/// [`Prim2::Ellipse`]): past it an ellipse is a bound.
pub const ELLIPSE_EXACT_ASPECT: f32 = 20.0;

/// Whether an ellipse of semi-axes `ab` is within [`ELLIPSE_EXACT_ASPECT`].
fn ellipse_exact(ab: Vec2) -> bool {
    ab.max_element() <= ELLIPSE_EXACT_ASPECT * ab.min_element()
}

/// `sdPolygon`: the distance to the nearest edge, the sign by the even-odd rule
/// (a product of ±1 selects, one per edge the horizontal ray from p crosses).
fn polygon_dist<T: Num>(p: V2<T>, v: &[Vec2]) -> T {
    let Some(&v0) = v.first() else { return T::lit(f32::INFINITY) };
    let mut d = p.sub_c(v0.to_array()).length2();
    let mut s = T::lit(1.0);
    let one = T::lit(1.0);
    for i in 0..v.len() {
        let (vi, vj) = (v[i], v[(i + v.len() - 1) % v.len()]);
        let e = vj - vi;
        if e == Vec2::ZERO {
            continue;
        }
        d = d.min(seg_d2(p, vi, vj));
        // the crossing test: p.y ≥ vi.y, p.y < vj.y, p left of the edge, all or none
        let w = p.sub_c(vi.to_array());
        let c1 = (p.y - vi.y).select(one, -one);
        let c2 = (p.y - vj.y).select(-one, one);
        let c3 = (w.x * e.y - w.y * e.x).select(-one, one);
        let flip = (c1 * c2).min(c2 * c3).select(-one, one);
        s = s * flip;
    }
    s * d.sqrt()
}

/// A circle of radius `r` about the origin.
pub fn circle(r: f32) -> Sdf {
    Sdf::prim2(Prim2::Circle { r })
}

/// A 2D box with half extents `half`.
pub fn box2(half: Vec2) -> Sdf {
    Sdf::prim2(Prim2::Box { b: half })
}

/// A 2D box with half extents `half` and corner radii `radii` (top right, bottom right, top left, bottom left).
pub fn rounded_box2(half: Vec2, radii: Vec4) -> Sdf {
    Sdf::prim2(Prim2::RoundedBox { b: half, r: radii })
}

/// The rectangle along the segment `a`–`b` with full thickness `th`.
pub fn oriented_box2(a: Vec2, b: Vec2, th: f32) -> Sdf {
    Sdf::prim2(Prim2::OrientedBox { a, b, th })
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

/// The triangle with corners `a`, `b`, `c`.
pub fn triangle2(a: Vec2, b: Vec2, c: Vec2) -> Sdf {
    Sdf::prim2(Prim2::Triangle { a, b, c })
}

/// An equilateral triangle of side `2r` centred on the origin, a corner up.
pub fn equilateral_triangle(r: f32) -> Sdf {
    Sdf::prim2(Prim2::EquilateralTriangle { r })
}

/// An isosceles triangle with its apex at the origin and base corners `(±q.x, q.y)`.
pub fn isosceles_triangle(q: Vec2) -> Sdf {
    Sdf::prim2(Prim2::IsoscelesTriangle { q })
}

/// A rhombus with corners `(±b.x, 0)` and `(0, ±b.y)`.
pub fn rhombus(b: Vec2) -> Sdf {
    Sdf::prim2(Prim2::Rhombus { b })
}

/// A trapezoid of half height `he`, half width `r1` at the bottom and `r2` at the top.
pub fn trapezoid(r1: f32, r2: f32, he: f32) -> Sdf {
    Sdf::prim2(Prim2::Trapezoid { r1, r2, he })
}

/// A parallelogram with horizontal edges of half width `wi` at `y = ±he`, skewed by `sk`.
pub fn parallelogram(wi: f32, he: f32, sk: f32) -> Sdf {
    Sdf::prim2(Prim2::Parallelogram { wi, he, sk })
}

/// A regular pentagon with inradius `r`, flat edge on top.
pub fn pentagon(r: f32) -> Sdf {
    Sdf::prim2(Prim2::Pentagon { r })
}

/// A regular hexagon with inradius `r`, flat edge on top.
pub fn hexagon(r: f32) -> Sdf {
    Sdf::prim2(Prim2::Hexagon { r })
}

/// A regular octagon with inradius `r`, flat edge on top.
pub fn octagon(r: f32) -> Sdf {
    Sdf::prim2(Prim2::Octagon { r })
}

/// A star with `n` tips at radius `r` and sharpness `m` in `[2, n)`.
pub fn star(r: f32, n: u32, m: f32) -> Sdf {
    Sdf::prim2(Prim2::Star { r, n, m })
}

/// A disk sector of radius `r` spanning `±angle` degrees about +y.
pub fn pie(angle: f32, r: f32) -> Sdf {
    Sdf::prim2(Prim2::Pie { angle, r })
}

/// An arc of radius `ra` spanning `±angle` degrees about +y, thickened by `rb`.
pub fn arc(angle: f32, ra: f32, rb: f32) -> Sdf {
    Sdf::prim2(Prim2::Arc { angle, ra, rb })
}

/// An annulus of centre radius `r` and thickness `th`, cut square at `±angle` degrees about +y.
pub fn ring(angle: f32, r: f32, th: f32) -> Sdf {
    Sdf::prim2(Prim2::Ring { angle, r, th })
}

/// An ellipse with semi-axes `ab`.
pub fn ellipse(ab: Vec2) -> Sdf {
    Sdf::prim2(Prim2::Ellipse { ab })
}

/// Most vertices a [`polygon`] may have.
pub const MAX_POLYGON_VERTICES: usize = 65_536;

/// The closed polygon through `vertices` (3 to [`MAX_POLYGON_VERTICES`]; inside
/// by the even-odd rule).
pub fn polygon(vertices: impl Into<Vec<Vec2>>) -> Sdf {
    Sdf::prim2(Prim2::Polygon { v: vertices.into() })
}

/// A plus sign of two bars with half length `b.x` and half width `b.y`.
pub fn cross(b: Vec2) -> Sdf {
    Sdf::prim2(Prim2::Cross { b })
}

/// The lens where disks of radius `r` centred at `(±d, 0)` overlap.
pub fn vesica(r: f32, d: f32) -> Sdf {
    Sdf::prim2(Prim2::Vesica { r, d })
}

/// The disk of radius `ra` minus the disk of radius `rb` at `(d, 0)`.
pub fn moon(d: f32, ra: f32, rb: f32) -> Sdf {
    Sdf::prim2(Prim2::Moon { d, ra, rb })
}

/// Quilez's heart scaled by `s` (tip at the origin, about `1.1·s` tall).
pub fn heart(s: f32) -> Sdf {
    Sdf::prim2(Prim2::Heart { s })
}

/// Moss's egg with bottom radius `ra`, rounded by `rb`.
pub fn egg(ra: f32, rb: f32) -> Sdf {
    Sdf::prim2(Prim2::Egg { ra, rb })
}

/// The tangent hull of disks of radius `r1` at the origin and `r2` at `(0, h)`.
pub fn uneven_capsule(r1: f32, r2: f32, h: f32) -> Sdf {
    Sdf::prim2(Prim2::UnevenCapsule { r1, r2, h })
}

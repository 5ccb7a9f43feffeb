//! The primitive table: every 2D and 3D primitive and fractal of the field
//! library, one line each.
//!
//! To bind a new primitive, add one line: the group, its name (the same as the
//! Rust function), its parameters with kinds (and defaults, last), a one-line
//! description, an example, and the call. The engine registration, the error
//! messages and `docs/scene-language.md` all follow from the line (regenerate the
//! docs with `SDFRAY_BLESS=1 cargo test --release -p sdfray-scene --test docs`).
//! Rejected: deriving the bindings from the `Prim3`/`Prim2` enums, which carry no
//! defaults, descriptions or examples and would tie the script names to variant
//! names instead of the public functions.

use crate::table::{Func, Group as G, d, free, ok, p};
use crate::values::Kind::{Float as F, Int, Points, Vec2 as V2, Vec3 as V3, Vec4 as V4};
use crate::values::Lit;
use glam::Vec3;
use sdfray_field as f;

/// Every primitive.
#[rustfmt::skip]
pub(crate) static PRIMITIVES: &[Func] = &[
    // ---- 3D --------------------------------------------------------------------------
    free(G::Prim3, "sphere", &[p("r", F)], "shape", "A sphere of radius `r` about the origin.", "sphere(1.0)", |c| ok(f::sphere(c.f(0)?))),
    free(G::Prim3, "box3", &[p("half", V3)], "shape", "A box with half extents `half` (Quilez's `sdBox`).", "box3(vec3(1.0, 0.5, 0.5))", |c| ok(f::box3(c.v3(0)?))),
    free(G::Prim3, "round_box", &[p("half", V3), p("r", F)], "shape", "A box with half extents `half` and corners rounded by `r`.", "round_box([0.8, 0.8, 0.8], 0.1)", |c| ok(f::round_box(c.v3(0)?, c.f(1)?))),
    free(G::Prim3, "box_frame", &[p("half", V3), p("e", F)], "shape", "The edges of a box with half extents `half`, as bars of half thickness `e`.", "box_frame([1.0, 1.0, 1.0], 0.05)", |c| ok(f::box_frame(c.v3(0)?, c.f(1)?))),
    free(G::Prim3, "torus", &[p("major", F), p("minor", F)], "shape", "A torus in the xz plane: ring radius `major`, tube radius `minor`.", "torus(1.0, 0.25)", |c| ok(f::torus(c.f(0)?, c.f(1)?))),
    free(G::Prim3, "capped_torus", &[p("angle", F), p("ra", F), p("rb", F)], "shape", "A torus arc in the xy plane spanning `±angle` degrees about +y (ring radius `ra`, tube radius `rb`).", "capped_torus(120.0, 1.0, 0.2)", |c| ok(f::capped_torus(c.f(0)?, c.f(1)?, c.f(2)?))),
    free(G::Prim3, "link", &[p("le", F), p("r1", F), p("r2", F)], "shape", "A chain link: a torus in the xy plane (radii `r1`, `r2`) stretched by `le` each way along y.", "link(0.3, 0.5, 0.12)", |c| ok(f::link(c.f(0)?, c.f(1)?, c.f(2)?))),
    free(G::Prim3, "cylinder", &[p("c", V2), p("r", F)], "shape", "An infinite vertical cylinder of radius `r` about the line `x = c.x, z = c.y`.", "cylinder([0.0, 0.0], 0.5)", |c| ok(f::cylinder(c.v2(0)?, c.f(1)?))),
    free(G::Prim3, "capped_cylinder", &[p("h", F), p("r", F)], "shape", "A cylinder about the y axis with half height `h` and radius `r`.", "capped_cylinder(1.2, 0.25)", |c| ok(f::capped_cylinder(c.f(0)?, c.f(1)?))),
    free(G::Prim3, "capped_cylinder_between", &[p("a", V3), p("b", V3), p("r", F)], "shape", "A flat-ended cylinder of radius `r` from `a` to `b`.", "capped_cylinder_between([0.0, 0.0, 0.0], [1.0, 1.0, 0.0], 0.2)", |c| ok(f::capped_cylinder_between(c.v3(0)?, c.v3(1)?, c.f(2)?))),
    free(G::Prim3, "rounded_cylinder", &[p("ra", F), p("rb", F), p("h", F)], "shape", "A y-axis cylinder of radius `ra` and half height `h` with rims rounded by `rb`.", "rounded_cylinder(0.5, 0.1, 0.8)", |c| ok(f::rounded_cylinder(c.f(0)?, c.f(1)?, c.f(2)?))),
    free(G::Prim3, "cone", &[p("angle", F), p("h", F)], "shape", "A cone with its apex at the origin, half angle `angle` degrees, opening down to `y = -h`.", "cone(30.0, 1.5)", |c| ok(f::cone(c.f(0)?, c.f(1)?))),
    free(G::Prim3, "capped_cone", &[p("h", F), p("r1", F), p("r2", F)], "shape", "A y-axis frustum of half height `h`, radius `r1` at the bottom and `r2` at the top.", "capped_cone(1.0, 0.8, 0.3)", |c| ok(f::capped_cone(c.f(0)?, c.f(1)?, c.f(2)?))),
    free(G::Prim3, "round_cone", &[p("r1", F), p("r2", F), p("h", F)], "shape", "Spheres of radius `r1` at the origin and `r2` at `(0, h, 0)` joined by their tangent cone.", "round_cone(0.5, 0.2, 1.2)", |c| ok(f::round_cone(c.f(0)?, c.f(1)?, c.f(2)?))),
    free(G::Prim3, "plane", &[p("n", V3), p("h", F)], "shape", "The half-space `dot(n, p) + h <= 0` (`n` is normalized).", "plane([0.0, 1.0, 0.0], 0.0)", |c| ok(f::plane(c.v3(0)?, c.f(1)?))),
    free(G::Prim3, "plane", &[d("h", F, Lit::F(0.0))], "shape", "The ground: `plane([0, 1, 0], h)`, the half-space `y + h <= 0`, whose surface is at y = -h (`plane(0.5)` is a floor half a unit below the origin).", "plane()", |c| ok(f::plane(Vec3::Y, c.f(0)?))),
    free(G::Prim3, "hex_prism", &[p("h", V2)], "shape", "A hexagonal prism along z: inradius `h.x`, half length `h.y`.", "hex_prism([0.5, 0.3])", |c| ok(f::hex_prism(c.v2(0)?))),
    free(G::Prim3, "tri_prism", &[p("h", V2)], "shape", "A triangular prism along z (exact): inradius `h.x / 2`, half length `h.y`.", "tri_prism([0.8, 0.3])", |c| ok(f::tri_prism(c.v2(0)?))),
    free(G::Prim3, "capsule", &[p("a", V3), p("b", V3), p("r", F)], "shape", "The segment from `a` to `b` swept by radius `r`.", "capsule([0.0, 0.0, 0.0], [0.0, 2.0, 0.0], 0.3)", |c| ok(f::capsule(c.v3(0)?, c.v3(1)?, c.f(2)?))),
    free(G::Prim3, "vertical_capsule", &[p("h", F), p("r", F)], "shape", "A capsule from the origin up to `(0, h, 0)` with radius `r`.", "vertical_capsule(1.5, 0.3)", |c| ok(f::vertical_capsule(c.f(0)?, c.f(1)?))),
    free(G::Prim3, "solid_angle", &[p("angle", F), p("ra", F)], "shape", "The part of the ball of radius `ra` within `angle` degrees of +y.", "solid_angle(30.0, 1.0)", |c| ok(f::solid_angle(c.f(0)?, c.f(1)?))),
    free(G::Prim3, "cut_sphere", &[p("r", F), p("h", F)], "shape", "The ball of radius `r` above the plane `y = h`.", "cut_sphere(1.0, -0.4)", |c| ok(f::cut_sphere(c.f(0)?, c.f(1)?))),
    free(G::Prim3, "cut_hollow_sphere", &[p("r", F), p("h", F), p("t", F)], "shape", "A bowl: the shell of radius `r` and half thickness `t` below the plane `y = h`.", "cut_hollow_sphere(1.0, 0.3, 0.05)", |c| ok(f::cut_hollow_sphere(c.f(0)?, c.f(1)?, c.f(2)?))),
    free(G::Prim3, "octahedron", &[p("s", F)], "shape", "The octahedron `|x| + |y| + |z| <= s`.", "octahedron(1.0)", |c| ok(f::octahedron(c.f(0)?))),
    free(G::Prim3, "pyramid", &[p("h", F)], "shape", "A pyramid with a unit square base in the plane y = 0 and its apex at `(0, h, 0)`.", "pyramid(1.2)", |c| ok(f::pyramid(c.f(0)?))),
    free(G::Prim3, "ellipsoid", &[p("r", V3)], "shape", "An ellipsoid with semi-axes `r` (a bound, with L = 1 at any aspect ratio: the best of Quilez's estimate, a scaled sphere's and its box's).", "ellipsoid([1.0, 0.5, 0.7])", |c| ok(f::ellipsoid(c.v3(0)?))),
    free(G::Prim3, "triangle", &[p("a", V3), p("b", V3), p("c", V3)], "shape", "The unsigned distance to the triangle `a`, `b`, `c` (add `.round(r)` for thickness).", "triangle([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]).round(0.02)", |c| ok(f::triangle(c.v3(0)?, c.v3(1)?, c.v3(2)?))),
    free(G::Prim3, "quad", &[p("a", V3), p("b", V3), p("c", V3), p("d", V3)], "shape", "The unsigned distance to the planar convex quad `a`, `b`, `c`, `d`.", "quad([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0])", |c| ok(f::quad(c.v3(0)?, c.v3(1)?, c.v3(2)?, c.v3(3)?))),
    // ---- 2D --------------------------------------------------------------------------
    free(G::Prim2, "circle", &[p("r", F)], "shape", "A circle of radius `r` about the origin.", "circle(1.0)", |c| ok(f::circle(c.f(0)?))),
    free(G::Prim2, "box2", &[p("half", V2)], "shape", "A 2D box with half extents `half`.", "box2([1.0, 0.5])", |c| ok(f::box2(c.v2(0)?))),
    free(G::Prim2, "rounded_box2", &[p("half", V2), p("radii", V4)], "shape", "A 2D box with corner radii `[top right, bottom right, top left, bottom left]` (one number: all four).", "rounded_box2([1.0, 0.5], [0.1, 0.3, 0.0, 0.2])", |c| ok(f::rounded_box2(c.v2(0)?, c.v4(1)?))),
    free(G::Prim2, "oriented_box2", &[p("a", V2), p("b", V2), p("th", F)], "shape", "The rectangle along the segment `a`–`b` with full thickness `th`.", "oriented_box2([-1.0, 0.0], [1.0, 0.5], 0.3)", |c| ok(f::oriented_box2(c.v2(0)?, c.v2(1)?, c.f(2)?))),
    free(G::Prim2, "segment", &[p("a", V2), p("b", V2)], "shape", "The segment from `a` to `b` (zero thickness: add `.round(r)` for a stroke).", "segment([0.0, 0.0], [1.0, 1.0]).round(0.05)", |c| ok(f::segment(c.v2(0)?, c.v2(1)?))),
    free(G::Prim2, "half_plane", &[p("n", V2), p("h", F)], "shape", "The half-plane `dot(n, p) + h <= 0` (the article's ground line is `half_plane([0, 1], 0)`).", "half_plane([0.0, 1.0], 0.0)", |c| ok(f::half_plane(c.v2(0)?, c.f(1)?))),
    free(G::Prim2, "triangle2", &[p("a", V2), p("b", V2), p("c", V2)], "shape", "The triangle with corners `a`, `b`, `c`.", "triangle2([0.0, 1.0], [-1.0, -0.5], [1.0, -0.5])", |c| ok(f::triangle2(c.v2(0)?, c.v2(1)?, c.v2(2)?))),
    free(G::Prim2, "equilateral_triangle", &[p("r", F)], "shape", "An equilateral triangle of side `2r` centred on the origin, a corner up.", "equilateral_triangle(1.0)", |c| ok(f::equilateral_triangle(c.f(0)?))),
    free(G::Prim2, "isosceles_triangle", &[p("q", V2)], "shape", "An isosceles triangle with its apex at the origin and base corners `(±q.x, q.y)`.", "isosceles_triangle([0.5, -1.0])", |c| ok(f::isosceles_triangle(c.v2(0)?))),
    free(G::Prim2, "rhombus", &[p("b", V2)], "shape", "A rhombus with corners `(±b.x, 0)` and `(0, ±b.y)`.", "rhombus([1.0, 0.6])", |c| ok(f::rhombus(c.v2(0)?))),
    free(G::Prim2, "trapezoid", &[p("r1", F), p("r2", F), p("he", F)], "shape", "A trapezoid of half height `he`, half width `r1` at the bottom and `r2` at the top.", "trapezoid(1.0, 0.5, 0.6)", |c| ok(f::trapezoid(c.f(0)?, c.f(1)?, c.f(2)?))),
    free(G::Prim2, "parallelogram", &[p("wi", F), p("he", F), p("sk", F)], "shape", "A parallelogram with horizontal edges of half width `wi` at `y = ±he`, skewed by `sk`.", "parallelogram(1.0, 0.5, 0.3)", |c| ok(f::parallelogram(c.f(0)?, c.f(1)?, c.f(2)?))),
    free(G::Prim2, "pentagon", &[p("r", F)], "shape", "A regular pentagon with inradius `r`, flat edge on top.", "pentagon(1.0)", |c| ok(f::pentagon(c.f(0)?))),
    free(G::Prim2, "hexagon", &[p("r", F)], "shape", "A regular hexagon with inradius `r`, flat edge on top.", "hexagon(1.0)", |c| ok(f::hexagon(c.f(0)?))),
    free(G::Prim2, "octagon", &[p("r", F)], "shape", "A regular octagon with inradius `r`, flat edge on top.", "octagon(1.0)", |c| ok(f::octagon(c.f(0)?))),
    free(G::Prim2, "star", &[p("r", F), p("n", Int), p("m", F)], "shape", "A star with `n` tips (3 to 1000) at radius `r` and sharpness `m` in `[2, n)` (sharper nearer n).", "star(1.0, 5, 2.5)", |c| ok(f::star(c.f(0)?, c.count(1, "n", 3..=1000)?, c.f(2)?))),
    free(G::Prim2, "pie", &[p("angle", F), p("r", F)], "shape", "A disk sector of radius `r` spanning `±angle` degrees about +y.", "pie(60.0, 1.0)", |c| ok(f::pie(c.f(0)?, c.f(1)?))),
    free(G::Prim2, "arc", &[p("angle", F), p("ra", F), p("rb", F)], "shape", "An arc of radius `ra` spanning `±angle` degrees about +y, thickened by `rb`.", "arc(120.0, 1.0, 0.1)", |c| ok(f::arc(c.f(0)?, c.f(1)?, c.f(2)?))),
    free(G::Prim2, "ring", &[p("angle", F), p("r", F), p("th", F)], "shape", "An annulus of centre radius `r` and thickness `th`, cut square at `±angle` degrees about +y.", "ring(150.0, 1.0, 0.2)", |c| ok(f::ring(c.f(0)?, c.f(1)?, c.f(2)?))),
    free(G::Prim2, "ellipse", &[p("ab", V2)], "shape", "An ellipse with semi-axes `ab` (exact up to an aspect ratio of 20, a bound past it).", "ellipse([1.0, 0.5])", |c| ok(f::ellipse(c.v2(0)?))),
    free(G::Prim2, "polygon", &[p("vertices", Points)], "shape", "The closed polygon through `vertices` (at least 3; inside by the even-odd rule).", "polygon([[0.0, 1.0], [1.0, -1.0], [-1.0, -1.0]])", |c| ok(f::polygon(c.points(0)?))),
    free(G::Prim2, "cross", &[p("b", V2)], "shape", "A plus sign of two bars with half length `b.x` and half width `b.y` (with two vectors, `cross(a, b)` is the cross product).", "cross([1.0, 0.25])", |c| ok(f::cross(c.v2(0)?))),
    free(G::Prim2, "vesica", &[p("r", F), p("d", F)], "shape", "The lens where disks of radius `r` centred at `(±d, 0)` overlap.", "vesica(1.0, 0.6)", |c| ok(f::vesica(c.f(0)?, c.f(1)?))),
    free(G::Prim2, "moon", &[p("d", F), p("ra", F), p("rb", F)], "shape", "The disk of radius `ra` minus the disk of radius `rb` at `(d, 0)`.", "moon(0.4, 1.0, 0.8)", |c| ok(f::moon(c.f(0)?, c.f(1)?, c.f(2)?))),
    free(G::Prim2, "heart", &[p("s", F)], "shape", "Quilez's heart scaled by `s` (tip at the origin, about `1.1 * s` tall).", "heart(1.0)", |c| ok(f::heart(c.f(0)?))),
    free(G::Prim2, "egg", &[p("ra", F), p("rb", F)], "shape", "Moss's egg with bottom radius `ra`, rounded by `rb`.", "egg(0.8, 0.1)", |c| ok(f::egg(c.f(0)?, c.f(1)?))),
    free(G::Prim2, "uneven_capsule", &[p("r1", F), p("r2", F), p("h", F)], "shape", "The tangent hull of disks of radius `r1` at the origin and `r2` at `(0, h)`.", "uneven_capsule(0.5, 0.2, 1.2)", |c| ok(f::uneven_capsule(c.f(0)?, c.f(1)?, c.f(2)?))),
    // ---- fractals --------------------------------------------------------------------
    free(G::Fractal, "mandelbulb", &[d("power", Int, Lit::I(8)), d("iterations", Int, Lit::I(8))], "shape", "A Mandelbulb of `power` 2 to 16 with `iterations` 1 to 32 (a distance estimate: march it with a step scale below 1 if it shows holes).", "mandelbulb(8, 8)", |c| ok(f::mandelbulb(c.count(0, "power", f::Fractal::MANDELBULB_POWER)?, c.count(1, "iterations", f::Fractal::MANDELBULB_ITERATIONS)?))),
    free(G::Fractal, "menger", &[d("iterations", Int, Lit::I(4))], "shape", "A Menger sponge filling the cube [-1, 1]^3 with `iterations` levels (1 to 8).", "menger(3)", |c| ok(f::menger(c.count(0, "iterations", f::Fractal::MENGER_ITERATIONS)?))),
];

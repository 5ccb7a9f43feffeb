//! The evaluators against each other and against the field's own claims, over
//! seeded random compositions of every node kind the public API has:
//!
//! - point, batch and tree-walk (`eval_reference`) values agree; material tapes
//!   agree with distance tapes and their weights sum to 1;
//! - interval bounds contain every point value inside their box;
//! - tapes pruned by interval choices compute the same values inside the box;
//! - `|f(p) − f(q)| ≤ L·|p − q|` for every node kind (one test per kind);
//! - gradients and normals are unit length near exact surfaces and match the
//!   analytic normals of spheres, boxes and planes;
//! - bad parameters give `Err`, never a panic;
//! - the SIMD and baseline batch kernels give bit-identical results.
//!
//! Everything is seeded (a tiny PCG below), so every failure replays exactly. To
//! cover a new primitive, add one line to `primitive_table!`: the build fails
//! until every `Prim3`/`Prim2` variant has its line.

use glam::{Quat, Vec2, Vec3, Vec4};
use sdfray_field::*;

// ---- a tiny seeded PCG (PCG-XSH-RR 64/32) --------------------------------------------

#[derive(Clone, Debug)]
struct Pcg {
    state: u64,
    inc: u64,
}

impl Pcg {
    fn new(seed: u64) -> Pcg {
        let mut r = Pcg { state: 0, inc: (seed << 1) | 1 };
        r.next_u32();
        r.state = r.state.wrapping_add(0x853C_49E6_748F_EA9B ^ seed.rotate_left(29));
        r.next_u32();
        r
    }

    fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(self.inc);
        let x = (((old >> 18) ^ old) >> 27) as u32;
        x.rotate_right((old >> 59) as u32)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// Uniform in [lo, hi).
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in 0..n.
    fn below(&mut self, n: usize) -> usize {
        ((self.next_u32() as u64 * n as u64) >> 32) as usize
    }

    fn chance(&mut self, p: f32) -> bool {
        self.unit() < p
    }

    /// ±1.
    fn sign(&mut self) -> f32 {
        if self.chance(0.5) { 1.0 } else { -1.0 }
    }

    fn vec3(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }

    fn vec2(&mut self, lo: f32, hi: f32) -> Vec2 {
        Vec2::new(self.range(lo, hi), self.range(lo, hi))
    }

    /// A random unit vector.
    fn dir(&mut self) -> Vec3 {
        loop {
            let v = self.vec3(-1.0, 1.0);
            let l = v.length();
            if (0.1..=1.0).contains(&l) {
                return v / l;
            }
        }
    }

    /// A random unit vector in the plane.
    fn dir2(&mut self) -> Vec2 {
        let a = self.range(0.0, std::f32::consts::TAU);
        Vec2::new(a.cos(), a.sin())
    }

    /// A point of the box `[lo, hi]` (never outside it despite rounding).
    fn in_box(&mut self, lo: Vec3, hi: Vec3) -> Vec3 {
        let t = Vec3::new(self.unit(), self.unit(), self.unit());
        (lo + (hi - lo) * t).clamp(lo, hi)
    }
}

// ---- the primitive table: one line per primitive --------------------------------------

/// A primitive constructor: `make` builds a random valid instance, `bad` one with a
/// bad parameter.
struct Prim {
    variant: &'static str,
    make: fn(&mut Pcg) -> Sdf,
    bad: fn() -> Sdf,
}

/// Builds `PRIM3`/`PRIM2`, a compile-time check that every `Prim3`/`Prim2` variant
/// has a line, and one Lipschitz test per primitive.
macro_rules! primitive_table {
    (
        3D { $($v3:ident($r3:ident) => $make3:expr, bad: $bad3:expr;)* }
        2D { $($v2:ident($r2:ident) => $make2:expr, bad: $bad2:expr;)* }
    ) => {
        const PRIM3: &[Prim] = &[$(Prim { variant: stringify!($v3), make: |$r3: &mut Pcg| $make3, bad: || $bad3 },)*];
        const PRIM2: &[Prim] = &[$(Prim { variant: stringify!($v2), make: |$r2: &mut Pcg| $make2, bad: || $bad2 },)*];

        /// Fails to compile when a primitive has no line in `primitive_table!`.
        #[allow(dead_code)]
        fn every_primitive_variant_has_a_line_in_primitive_table(p3: &Prim3, p2: &Prim2) {
            match p3 {
                $(Prim3::$v3 { .. } => {})*
            }
            match p2 {
                $(Prim2::$v2 { .. } => {})*
            }
        }

        /// `|f(p) − f(q)| ≤ L·|p − q|` per primitive.
        #[allow(non_snake_case)]
        mod lipschitz_prim3 {
            $(#[test] fn $v3() { super::lipschitz_primitive(super::PRIM3, stringify!($v3)); })*
        }

        /// `|f(p) − f(q)| ≤ L·|p − q|` per primitive.
        #[allow(non_snake_case)]
        mod lipschitz_prim2 {
            $(#[test] fn $v2() { super::lipschitz_primitive(super::PRIM2, stringify!($v2)); })*
        }
    };
}

primitive_table! {
    3D {
        Sphere(r) => sphere(r.range(0.2, 1.5)), bad: sphere(-1.0);
        Box(r) => box3(r.vec3(0.1, 1.2)), bad: box3(Vec3::new(1.0, 0.0, 1.0));
        RoundBox(r) => { let b = r.vec3(0.2, 1.2); round_box(b, r.range(0.0, b.min_element())) }, bad: round_box(Vec3::ONE, 1.5);
        Torus(r) => torus(r.range(0.5, 1.3), r.range(0.05, 0.5)), bad: torus(1.0, f32::NAN);
        Plane(r) => plane(r.dir() * r.range(0.5, 2.0), r.range(-1.0, 1.0)), bad: plane(Vec3::ZERO, 0.0);
        Capsule(r) => capsule(r.vec3(-1.0, 1.0), r.vec3(-1.0, 1.0), r.range(0.05, 0.6)), bad: capsule(Vec3::ZERO, Vec3::X, 0.0);
        CappedCylinder(r) => capped_cylinder(r.range(0.1, 1.2), r.range(0.1, 1.0)), bad: capped_cylinder(-1.0, 1.0);
        BoxFrame(r) => { let b = r.vec3(0.3, 1.2); box_frame(b, r.range(0.02, 0.49 * b.min_element())) }, bad: box_frame(Vec3::ONE, 0.6);
        CappedTorus(r) => capped_torus(r.range(5.0, 180.0), r.range(0.4, 1.2), r.range(0.05, 0.4)), bad: capped_torus(0.0, 1.0, 0.2);
        Link(r) => link(r.range(0.0, 0.8), r.range(0.2, 0.8), r.range(0.05, 0.3)), bad: link(-0.1, 0.5, 0.1);
        Cylinder(r) => cylinder(r.vec2(-1.0, 1.0), r.range(0.1, 1.0)), bad: cylinder(Vec2::ZERO, 0.0);
        CappedCylinderBetween(r) => capped_cylinder_between(r.vec3(-1.0, 1.0), r.vec3(-1.0, 1.0), r.range(0.1, 0.6)), bad: capped_cylinder_between(Vec3::ONE, Vec3::ONE, 0.5);
        RoundedCylinder(r) => { let (ra, h) = (r.range(0.2, 1.0), r.range(0.2, 1.0)); rounded_cylinder(ra, r.range(0.0, ra.min(h)), h) }, bad: rounded_cylinder(0.5, 0.6, 1.0);
        Cone(r) => cone(r.range(5.0, 85.0), r.range(0.3, 1.5)), bad: cone(90.0, 1.0);
        CappedCone(r) => capped_cone(r.range(0.2, 1.0), r.range(0.0, 1.0), r.range(0.05, 1.0)), bad: capped_cone(1.0, 0.0, 0.0);
        RoundCone(r) => { let (r1, r2) = (r.range(0.1, 0.8), r.range(0.1, 0.8)); round_cone(r1, r2, (r1 - r2).abs() + r.range(0.05, 1.5)) }, bad: round_cone(0.5, 0.1, 0.3);
        HexPrism(r) => hex_prism(r.vec2(0.2, 1.2)), bad: hex_prism(Vec2::new(1.0, -1.0));
        TriPrism(r) => tri_prism(r.vec2(0.2, 1.2)), bad: tri_prism(Vec2::new(f32::NAN, 1.0));
        VerticalCapsule(r) => vertical_capsule(r.range(0.0, 1.5), r.range(0.1, 0.6)), bad: vertical_capsule(1.0, -0.2);
        SolidAngle(r) => solid_angle(r.range(5.0, 175.0), r.range(0.3, 1.5)), bad: solid_angle(180.0, 1.0);
        CutSphere(r) => { let rad = r.range(0.3, 1.5); cut_sphere(rad, r.range(-0.95, 0.95) * rad) }, bad: cut_sphere(1.0, 1.0);
        CutHollowSphere(r) => { let rad = r.range(0.3, 1.5); cut_hollow_sphere(rad, r.range(-0.95, 0.95) * rad, r.range(0.02, 0.3)) }, bad: cut_hollow_sphere(1.0, 0.5, 0.0);
        Octahedron(r) => octahedron(r.range(0.2, 1.5)), bad: octahedron(0.0);
        Pyramid(r) => pyramid(r.range(0.2, 2.0)), bad: pyramid(f32::NAN);
        Ellipsoid(r) => ellipsoid(r.vec3(0.2, 1.2)), bad: ellipsoid(Vec3::new(1.0, 0.0, 1.0));
        Triangle(r) => triangle(r.vec3(-1.0, 1.0), r.vec3(-1.0, 1.0), r.vec3(-1.0, 1.0)), bad: triangle(Vec3::ZERO, Vec3::X, Vec3::X * 3.0);
        Quad(r) => random_quad(r), bad: quad(Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0));
    }
    2D {
        Circle(r) => circle(r.range(0.2, 1.5)), bad: circle(f32::INFINITY);
        Box(r) => box2(r.vec2(0.1, 1.2)), bad: box2(Vec2::new(-1.0, 1.0));
        Segment(r) => segment(r.vec2(-1.2, 1.2), r.vec2(-1.2, 1.2)), bad: segment(Vec2::new(f32::NAN, 0.0), Vec2::ONE);
        HalfPlane(r) => half_plane(r.dir2() * r.range(0.5, 2.0), r.range(-1.0, 1.0)), bad: half_plane(Vec2::ZERO, 1.0);
        RoundedBox(r) => { let b = r.vec2(0.2, 1.2); let m = b.min_element(); rounded_box2(b, Vec4::new(r.range(0.0, m), r.range(0.0, m), r.range(0.0, m), r.range(0.0, m))) }, bad: rounded_box2(Vec2::ONE, Vec4::new(0.1, 2.0, 0.0, 0.0));
        OrientedBox(r) => oriented_box2(r.vec2(-1.2, 1.2), r.vec2(-1.2, 1.2), r.range(0.05, 0.8)), bad: oriented_box2(Vec2::ONE, Vec2::ONE, 0.1);
        Triangle(r) => triangle2(r.vec2(-1.2, 1.2), r.vec2(-1.2, 1.2), r.vec2(-1.2, 1.2)), bad: triangle2(Vec2::ZERO, Vec2::X, Vec2::X * 2.0);
        EquilateralTriangle(r) => equilateral_triangle(r.range(0.2, 1.2)), bad: equilateral_triangle(0.0);
        IsoscelesTriangle(r) => isosceles_triangle(Vec2::new(r.range(0.1, 1.0), r.range(0.2, 1.5) * r.sign())), bad: isosceles_triangle(Vec2::new(0.5, 0.0));
        Rhombus(r) => rhombus(r.vec2(0.1, 1.2)), bad: rhombus(Vec2::new(1.0, f32::NAN));
        Trapezoid(r) => trapezoid(r.range(0.0, 1.0), r.range(0.05, 1.0), r.range(0.1, 1.0)), bad: trapezoid(0.0, 0.0, 1.0);
        Parallelogram(r) => parallelogram(r.range(0.1, 1.0), r.range(0.1, 1.0), r.range(-0.8, 0.8)), bad: parallelogram(1.0, -1.0, 0.0);
        Pentagon(r) => pentagon(r.range(0.2, 1.2)), bad: pentagon(-1.0);
        Hexagon(r) => hexagon(r.range(0.2, 1.2)), bad: hexagon(f32::NAN);
        Octagon(r) => octagon(r.range(0.2, 1.2)), bad: octagon(0.0);
        Star(r) => { let n = 3 + r.below(6) as u32; star(r.range(0.3, 1.3), n, r.range(2.0, n as f32)) }, bad: star(1.0, 5, 6.0);
        Pie(r) => pie(r.range(5.0, 175.0), r.range(0.2, 1.3)), bad: pie(180.0, 1.0);
        Arc(r) => arc(r.range(5.0, 180.0), r.range(0.3, 1.2), r.range(0.02, 0.4)), bad: arc(90.0, 1.0, 0.0);
        Ring(r) => { let rad = r.range(0.3, 1.2); ring(r.range(5.0, 180.0), rad, r.range(0.02, 1.9 * rad)) }, bad: ring(90.0, 0.5, 1.0);
        Ellipse(r) => ellipse(Vec2::new(r.range(0.2, 1.2), r.range(0.2, 1.2))), bad: ellipse(Vec2::new(1.0, 0.0));
        Polygon(r) => { let n = 3 + r.below(6); polygon((0..n).map(|_| r.vec2(-1.2, 1.2)).collect::<Vec<_>>()) }, bad: polygon(vec![Vec2::ZERO, Vec2::X, Vec2::X * 2.0]);
        Cross(r) => { let x = r.range(0.2, 1.2); cross(Vec2::new(x, r.range(0.05, x))) }, bad: cross(Vec2::new(0.5, 1.0));
        Vesica(r) => { let rad = r.range(0.3, 1.3); vesica(rad, r.range(0.0, 0.95 * rad)) }, bad: vesica(1.0, 1.0);
        Moon(r) => { let (ra, rb) = (r.range(0.3, 1.2), r.range(0.2, 1.2)); moon(r.range((rb - ra).max(0.0) + 0.02, ra + rb - 0.02), ra, rb) }, bad: moon(0.0, 1.0, 0.5);
        Heart(r) => heart(r.range(0.3, 1.5)), bad: heart(-1.0);
        Egg(r) => { let ra = r.range(0.2, 1.2); egg(ra, r.range(0.0, ra)) }, bad: egg(0.5, 1.0);
        UnevenCapsule(r) => { let (r1, r2) = (r.range(0.1, 0.8), r.range(0.1, 0.8)); uneven_capsule(r1, r2, (r1 - r2).abs() + r.range(0.05, 1.5)) }, bad: uneven_capsule(0.5, 0.2, 0.2);
    }
}

/// The fractals: a random instance and one with a bad parameter each.
const FRACTALS: [Prim; 2] = [
    Prim {
        variant: "mandelbulb",
        make: |r| mandelbulb(2 + r.below(7) as u32, 1 + r.below(5) as u32),
        bad: || mandelbulb(1, 4),
    },
    Prim { variant: "menger", make: |r| menger(1 + r.below(4) as u32), bad: || menger(9) },
];

/// Fails to compile when a fractal is added: give it a line in `FRACTALS`.
#[allow(dead_code)]
fn every_fractal_has_a_line_in_fractals(f: &Fractal) -> &'static str {
    match f {
        Fractal::Mandelbulb { .. } => FRACTALS[0].variant,
        Fractal::Menger { .. } => FRACTALS[1].variant,
    }
}

/// A planar convex quad: four corners in order on a circle.
fn random_quad(r: &mut Pcg) -> Sdf {
    let (c, n) = (r.vec3(-0.5, 0.5), r.dir());
    let u = n.any_orthonormal_vector();
    let v = n.cross(u);
    let (rad, a0) = (r.range(0.3, 1.2), r.range(0.0, std::f32::consts::TAU));
    let corner = |k: f32, jitter: f32| {
        let a = a0 + k * std::f32::consts::FRAC_PI_2 + jitter;
        c + (u * a.cos() + v * a.sin()) * rad
    };
    let j = [r.range(-0.4, 0.4), r.range(-0.4, 0.4), r.range(-0.4, 0.4), r.range(-0.4, 0.4)];
    quad(corner(0.0, j[0]), corner(1.0, j[1]), corner(2.0, j[2]), corner(3.0, j[3]))
}

// ---- combinations: one entry per CombineOp --------------------------------------------

type Combinator = fn(&Sdf, &Sdf, f32) -> Sdf;

const COMBINATORS: [(CombineOp, Combinator); 12] = [
    (CombineOp::Intersect, |a, b, _| a.intersect(b)),
    (CombineOp::Subtract, |a, b, _| a.subtract(b)),
    (CombineOp::Xor, |a, b, _| a.xor(b)),
    (CombineOp::SmoothUnion, |a, b, k| a.smooth_union(b, k)),
    (CombineOp::SmoothIntersect, |a, b, k| a.smooth_intersect(b, k)),
    (CombineOp::SmoothSubtract, |a, b, k| a.smooth_subtract(b, k)),
    (CombineOp::ChamferUnion, |a, b, k| a.chamfer_union(b, k)),
    (CombineOp::ChamferIntersect, |a, b, k| a.chamfer_intersect(b, k)),
    (CombineOp::ChamferSubtract, |a, b, k| a.chamfer_subtract(b, k)),
    (CombineOp::RoundUnion, |a, b, k| a.round_union(b, k)),
    (CombineOp::RoundIntersect, |a, b, k| a.round_intersect(b, k)),
    (CombineOp::RoundSubtract, |a, b, k| a.round_subtract(b, k)),
];

/// Fails to compile when a `CombineOp` is added: give it a line in `COMBINATORS`.
fn combinator_index(op: CombineOp) -> usize {
    match op {
        CombineOp::Intersect => 0,
        CombineOp::Subtract => 1,
        CombineOp::Xor => 2,
        CombineOp::SmoothUnion => 3,
        CombineOp::SmoothIntersect => 4,
        CombineOp::SmoothSubtract => 5,
        CombineOp::ChamferUnion => 6,
        CombineOp::ChamferIntersect => 7,
        CombineOp::ChamferSubtract => 8,
        CombineOp::RoundUnion => 9,
        CombineOp::RoundIntersect => 10,
        CombineOp::RoundSubtract => 11,
    }
}

#[test]
fn tables_cover_every_combination_and_primitive() {
    for (i, (op, f)) in COMBINATORS.iter().enumerate() {
        assert_eq!(combinator_index(*op), i, "{op:?} is in the wrong slot");
        let s = f(&sphere(1.0), &box3(Vec3::splat(0.7)).translate(Vec3::X), 0.3);
        s.check().unwrap();
        assert_eq!(s.kind_name(), op.name(), "{op:?} builds the wrong node");
    }
    // every line of the primitive table builds a different primitive of its dimension
    let mut r = Pcg::new(1);
    for (table, dim) in [(PRIM3, Dim::D3), (PRIM2, Dim::D2)] {
        let mut names: Vec<&str> = Vec::new();
        for p in table {
            let s = (p.make)(&mut r);
            s.check().unwrap_or_else(|e| panic!("{}: {e}", p.variant));
            assert_eq!(s.dim(), dim, "{}", p.variant);
            assert!(s.children().is_empty(), "{} is not a primitive", p.variant);
            assert!(!names.contains(&s.kind_name()), "two lines build {}", s.kind_name());
            names.push(s.kind_name());
        }
    }
}

// ---- the random field generator -------------------------------------------------------

/// What the generator may use.
#[derive(Clone, Copy, Debug)]
struct Gen {
    /// Twist, bend, the repetitions and the Mandelbulb: their Lipschitz bounds hold
    /// only inside a cylinder or for symmetric children, or (the Mandelbulb, an
    /// estimate) not at all, so the random-composition Lipschitz test leaves them out
    /// (the others have their own tests with the right children).
    warps: bool,
}

const ANY: Gen = Gen { warps: true };
const SAFE: Gen = Gen { warps: false };

fn random_noise(r: &mut Pcg) -> Noise {
    let seed = r.next_u32();
    let mut n = if r.chance(0.5) { Noise::value(seed) } else { Noise::perlin(seed) };
    n = n.frequency(r.range(0.4, 3.0));
    if r.chance(0.4) {
        n = n.fbm(2 + r.below(3) as u32, r.range(1.8, 2.3), r.range(0.3, 0.7));
    }
    if r.chance(0.3) {
        n = n.planar();
    }
    n
}

/// The axes of `a` in the plane (a 2D shape has no z to mirror): z alone becomes y.
fn planar(a: Axes) -> Axes {
    match (a.has(0), a.has(1)) {
        (true, true) => Axes::X | Axes::Y,
        (true, false) => Axes::X,
        _ => Axes::Y,
    }
}

fn random_axes(r: &mut Pcg) -> Axes {
    let all = [Axes::X, Axes::Y, Axes::Z];
    let mut a = all[r.below(3)];
    for ax in all {
        if r.chance(0.3) {
            a = a | ax;
        }
    }
    a
}

fn random_combine(r: &mut Pcg, a: &Sdf, b: &Sdf) -> Sdf {
    match r.below(COMBINATORS.len() + 3) {
        12 => a | b,
        13 => a & b,
        14 => a - b,
        i => (COMBINATORS[i].1)(a, b, r.range(0.05, 0.6)),
    }
}

fn leaf2(r: &mut Pcg) -> Sdf {
    let s = (PRIM2[r.below(PRIM2.len())].make)(r);
    if r.chance(0.5) { s.translate(r.vec3(-1.0, 1.0)) } else { s }
}

fn leaf3(r: &mut Pcg, g: Gen) -> Sdf {
    let s = match r.below(40) {
        0..4 => leaf2(r).revolve(r.range(-0.3, 1.5)),
        4..8 => leaf2(r).extrude(r.range(0.1, 1.0)),
        8 => menger(1 + r.below(3) as u32).scale(r.range(0.5, 1.5)),
        9 if g.warps => mandelbulb(2 + r.below(7) as u32, 1 + r.below(4) as u32),
        _ => (PRIM3[r.below(PRIM3.len())].make)(r),
    };
    if r.chance(0.6) { s.translate(r.vec3(-1.5, 1.5)) } else { s }
}

/// Bound an unbounded field (twist and bend need a finite box).
fn bounded(s: Sdf) -> Sdf {
    if s.bounds().is_finite() { s } else { s.intersect(&sphere(2.5)) }
}

/// A random 3D field of at most `depth` levels of operators.
fn gen3(r: &mut Pcg, depth: u32, g: Gen) -> Sdf {
    if depth == 0 || r.chance(0.1) {
        return leaf3(r, g);
    }
    let d = depth - 1;
    loop {
        let s = match r.below(24) {
            0 => gen3(r, d, g).union(&gen3(r, d, g)),
            1 => {
                let n = 2 + r.below(4);
                Sdf::union_all((0..n).map(|_| gen3(r, d, g)).collect::<Vec<_>>())
            }
            2 | 3 => {
                let (a, b) = (gen3(r, d, g), gen3(r, d, g));
                random_combine(r, &a, &b)
            }
            4 => gen3(r, d, g).round(r.range(0.0, 0.3)),
            5 => gen3(r, d, g).onion(r.range(0.02, 0.2)),
            6 => gen3(r, d, g).translate(r.vec3(-1.5, 1.5)),
            7 => gen3(r, d, g).rotate(r.dir(), r.range(-180.0, 180.0)),
            8 => gen3(r, d, g).rotate_euler(r.vec3(-180.0, 180.0)),
            9 => {
                let (s, a) = (gen3(r, d, g), r.range(-90.0, 90.0));
                match r.below(4) {
                    0 => s.rotate_x(a),
                    1 => s.rotate_y(a),
                    2 => s.rotate_z(a),
                    _ => s.rotate_quat(Quat::from_axis_angle(r.dir(), a.to_radians())),
                }
            }
            10 => gen3(r, d, g).scale(r.range(0.4, 2.0)),
            11 => gen3(r, d, g).scale_xyz(r.vec3(0.5, 2.0)),
            12 => gen3(r, d, g).mirror(random_axes(r)),
            13 if g.warps => {
                let p = Vec3::new(r.range(0.0, 1.0), r.range(0.0, 1.0), r.range(0.0, 1.0));
                let period = Vec3::select(p.cmplt(Vec3::splat(0.4)), Vec3::ZERO, p * 4.0 + 1.0);
                let part = gen3(r, d, g);
                match countable(part.repeat(fit_period(&part, period))) {
                    Some(s) => s,
                    None => continue,
                }
            }
            14 if g.warps => {
                let period = r.vec3(1.0, 3.0);
                let count = Vec3::new(r.below(3) as f32, r.below(3) as f32, r.below(3) as f32);
                let part = gen3(r, d, g);
                match countable(part.repeat_limited(fit_period(&part, period), count)) {
                    Some(s) => s,
                    None => continue,
                }
            }
            15 if g.warps => gen3(r, d, g).repeat_polar(1 + r.below(9) as u32),
            16 => gen3(r, d, g).elongate(r.vec3(0.0, 0.6)),
            17 if g.warps => bounded(gen3(r, d, g)).twist(r.range(-1.5, 1.5)),
            18 if g.warps => bounded(gen3(r, d, g)).bend(r.range(-0.8, 0.8)),
            19 => {
                let n = random_noise(r);
                gen3(r, d, g).displace(&n, r.range(-0.25, 0.25))
            }
            20 => gen3(r, d, g).tag(1 + r.below(4) as u32),
            21 => gen2(r, d, g).revolve(r.range(-0.3, 1.5)),
            22 => gen2(r, d, g).extrude(r.range(0.1, 1.0)),
            23 => leaf3(r, g),
            _ => continue,
        };
        return s;
    }
}

/// A random 2D field of at most `depth` levels of operators.
fn gen2(r: &mut Pcg, depth: u32, g: Gen) -> Sdf {
    if depth == 0 || r.chance(0.25) {
        return leaf2(r);
    }
    let d = depth - 1;
    loop {
        let s = match r.below(17) {
            0 => gen2(r, d, g).union(&gen2(r, d, g)),
            1 => {
                let n = 2 + r.below(3);
                Sdf::union_all((0..n).map(|_| gen2(r, d, g)).collect::<Vec<_>>())
            }
            2 | 3 => {
                let (a, b) = (gen2(r, d, g), gen2(r, d, g));
                random_combine(r, &a, &b)
            }
            4 => gen2(r, d, g).round(r.range(0.0, 0.3)),
            5 => gen2(r, d, g).onion(r.range(0.02, 0.2)),
            6 => gen2(r, d, g).translate(r.vec3(-1.5, 1.5)),
            7 => {
                let (s, a) = (gen2(r, d, g), r.range(-180.0, 180.0));
                match r.below(3) {
                    0 => s.rotate_z(a),
                    1 => s.rotate(Vec3::NEG_Z * 2.0, a),
                    _ => s.rotate_euler(Vec3::new(0.0, 0.0, a)),
                }
            }
            8 => gen2(r, d, g).scale(r.range(0.4, 2.0)),
            9 => gen2(r, d, g).scale_xyz(r.vec3(0.5, 2.0)),
            10 => gen2(r, d, g).mirror(planar(random_axes(r))),
            11 if g.warps => {
                let period = Vec3::new(r.range(1.0, 4.0), r.range(0.0, 4.0), 0.0);
                let part = gen2(r, d, g);
                match countable(part.repeat(fit_period(&part, period))) {
                    Some(s) => s,
                    None => continue,
                }
            }
            12 if g.warps => {
                let count = Vec3::new(r.below(3) as f32, r.below(3) as f32, 0.0);
                let period = r.vec3(1.0, 3.0).with_z(0.0);
                let part = gen2(r, d, g);
                match countable(part.repeat_limited(fit_period(&part, period), count)) {
                    Some(s) => s,
                    None => continue,
                }
            }
            13 if g.warps => gen2(r, d, g).repeat_polar(1 + r.below(9) as u32),
            14 => gen2(r, d, g).elongate(r.vec3(0.0, 0.6)),
            15 => {
                let n = random_noise(r);
                gen2(r, d, g).displace(&n, r.range(-0.25, 0.25))
            }
            16 => gen2(r, d, g).tag(1 + r.below(4) as u32),
            _ => continue,
        };
        return s;
    }
}

/// A repetition the generator keeps: `None` where it refused its part for
/// changing without end along an axis it repeats on (a plane drawn as the
/// part), and the generator draws again.
fn countable(s: Sdf) -> Option<Sdf> {
    let refused = s.check().is_err_and(|e| e.to_string().contains("within a bounded span along"));
    (!refused).then_some(s)
}

/// A random valid field: mostly 3D, sometimes 2D.
fn random_field(r: &mut Pcg, g: Gen) -> Sdf {
    let depth = 2 + r.below(4) as u32;
    let s = if r.chance(0.2) { gen2(r, depth, g) } else { gen3(r, depth, g) };
    s.check().unwrap_or_else(|e| panic!("the generator built an invalid field: {e}"));
    s
}

/// Points as structure of arrays: uniform in a box, plus points on the axes and the
/// origin (where lengths, angles and folds hit their special cases).
fn sample_points(r: &mut Pcg, n: usize) -> [Vec<f32>; 3] {
    let mut xs = Vec::with_capacity(n);
    let mut ys = Vec::with_capacity(n);
    let mut zs = Vec::with_capacity(n);
    for i in 0..n {
        let mut p = r.vec3(-4.0, 4.0);
        match i % 16 {
            0 => p = Vec3::ZERO,
            1 => p *= Vec3::Y,
            2 => p *= Vec3::X,
            3 => p *= Vec3::new(1.0, 1.0, 0.0),
            _ => {}
        }
        xs.push(p.x);
        ys.push(p.y);
        zs.push(p.z);
    }
    [xs, ys, zs]
}

/// The field's tree of node kinds, for failure messages: `union(sphere, translate(box3))`.
fn describe(s: &Sdf) -> String {
    let kids = s.children();
    if kids.is_empty() {
        return s.kind_name().to_string();
    }
    let inner: Vec<String> = kids.iter().map(describe).collect();
    format!("{}({})", s.kind_name(), inner.join(", "))
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-5 * a.abs().max(b.abs()) + 1e-6
}

fn same_bits(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// The node kinds other than primitives and combinations.
const OP_KINDS: [&str; 18] = [
    "union",
    "round",
    "onion",
    "revolve",
    "extrude",
    "translate",
    "rotate",
    "scale",
    "scale_xyz",
    "mirror",
    "repeat",
    "repeat_limited",
    "repeat_polar",
    "elongate",
    "twist",
    "bend",
    "displace",
    "material",
];

/// Every node kind name the tables know: operators, combinations, primitives.
fn every_kind() -> Vec<&'static str> {
    let mut r = Pcg::new(0);
    let mut kinds: Vec<&str> = OP_KINDS.to_vec();
    kinds.extend(COMBINATORS.iter().map(|(op, _)| op.name()));
    kinds.extend(PRIM3.iter().chain(PRIM2).map(|p| (p.make)(&mut r).kind_name()));
    kinds.extend(FRACTALS.iter().map(|f| (f.make)(&mut r).kind_name()));
    kinds
}

fn kinds_in(s: &Sdf, seen: &mut std::collections::BTreeSet<&'static str>) {
    seen.insert(s.kind_name());
    for c in s.children() {
        kinds_in(&c, seen);
    }
}

/// The fields of `point_batch_and_reference_agree` hold every node kind.
#[test]
fn generator_builds_every_node_kind() {
    let mut seen = std::collections::BTreeSet::new();
    for seed in 0..FIELDS {
        kinds_in(&random_field(&mut Pcg::new(seed), ANY), &mut seen);
    }
    for k in every_kind() {
        assert!(seen.contains(k), "no random field has a {k} node");
    }
}

// ---- evaluator agreement --------------------------------------------------------------

/// Random fields in the agreement test.
const FIELDS: u64 = 600;

#[test]
fn point_batch_and_reference_agree() {
    let mut instrs = 0;
    for seed in 0..FIELDS {
        let mut r = Pcg::new(seed);
        let s = random_field(&mut r, ANY);
        let tape = s.compile().unwrap();
        instrs += tape.len();
        let [xs, ys, zs] = sample_points(&mut r, 1000);
        let mut pe = PointEval::new(&tape);
        let pv: Vec<f32> = (0..xs.len()).map(|i| pe.eval(Vec3::new(xs[i], ys[i], zs[i]))).collect();
        for (i, &v) in pv.iter().enumerate() {
            let p = Vec3::new(xs[i], ys[i], zs[i]);
            assert!(v.is_finite(), "seed {seed}: {} is {v} at {p}", describe(&s));
            let reference = s.eval_reference(p);
            assert!(close(v, reference), "seed {seed}: point {v} vs reference {reference} at {p} for {}", describe(&s));
        }
        let mut be = BatchEval::new(&tape);
        for len in [1, 63, 64, 65, 1000] {
            let off = r.below(xs.len() - len + 1);
            let range = off..off + len;
            let mut out = vec![f32::NAN; len];
            be.eval(&xs[range.clone()], &ys[range.clone()], &zs[range.clone()], &mut out);
            for (i, &b) in out.iter().enumerate() {
                let v = pv[off + i];
                assert!(close(v, b), "seed {seed}: batch {b} vs point {v} (len {len}, index {i}) for {}", describe(&s));
            }
        }
    }
    // the generator builds real work, not just single primitives
    assert!(instrs > FIELDS as usize * 40, "fields too small: {instrs} instructions in {FIELDS} fields");
}

/// `tagged_parts` names each tagged part once, by the identity its clones
/// share, leftmost first; its tags are `tags()` but the default.
#[test]
fn tagged_parts_are_named_once_by_identity() {
    let red = sphere(1.0).tag(1);
    let blue = sphere(0.5).translate(Vec3::X).tag(2);
    // `red` twice (one part shared), `blue` once, a part tagged twice
    let s = red.union(&blue).union(&red).union(&sphere(0.2).tag(3).tag(4));
    let parts = s.tagged_parts();
    let ids: Vec<usize> = parts.iter().map(|p| p.1).collect();
    let tags: Vec<u32> = parts.iter().map(|p| p.0).collect();
    assert_eq!(tags, vec![1, 2, 4, 3]);
    assert_eq!((ids[0], ids[1]), (red.id(), blue.id()));
    assert_eq!(red.clone().id(), red.id());
    assert_ne!(sphere(1.0).tag(1).id(), red.id());
    let mut all = tags.clone();
    all.push(0);
    all.sort_unstable();
    assert_eq!(all, s.tags());
    assert_eq!(sphere(1.0).tagged_parts(), vec![]);
}

/// `steep_part` is the part whose own operation made the field steep: not
/// what moved it or joined it with flatter parts after.
#[test]
fn the_steep_part_is_the_one_made_steep() {
    let squashed = sphere(1.0).scale_xyz(Vec3::new(1.0, 1.0, 0.001));
    let s = squashed.translate(Vec3::Y).union(&sphere(0.5)).twist(0.1);
    assert!(s.steepest() > STEEP_PART, "{}", s.steepest());
    assert_eq!(s.steep_part(STEEP_PART).map(|p| p.id()), Some(squashed.id()));
    // of two steep operations, the one that raised the bound the most
    let mild = sphere(1.0).scale_xyz(Vec3::new(1.0, 1.0, 0.0099));
    let twisted = mild.twist(40.0);
    assert!(mild.steepest() > STEEP_PART && twisted.steepest() > 30.0 * mild.steepest());
    assert_eq!(twisted.union(&sphere(1.0)).steep_part(STEEP_PART).map(|p| p.id()), Some(twisted.id()));
    // none past the steepest, nor in a field of exact parts
    assert!(s.steep_part(s.steepest()).is_none());
    assert_eq!(sphere(1.0).union(&sphere(2.0)).steep_part(STEEP_PART).map(|p| p.id()), None);
}

#[test]
fn material_tapes_agree_with_distance_tapes() {
    let mut tagged = 0;
    for seed in 1000..1200 {
        let mut r = Pcg::new(seed);
        let s = random_field(&mut r, ANY);
        let tape = s.compile().unwrap();
        let mt = s.compile_materials().unwrap();
        assert_eq!(mt.tags, s.tags());
        assert_eq!(mt.tape.outputs().len(), 1 + mt.tags.len());
        assert!(mt.tags.contains(&0));
        if mt.tags.len() > 1 {
            tagged += 1;
        }
        let n = mt.tape.outputs().len();
        let [xs, ys, zs] = sample_points(&mut r, 65);
        let mut pe = PointEval::new(&tape);
        let mut pm = PointEval::new(&mt.tape);
        let mut pw = PointEval::new(&mt.weights);
        assert_eq!(mt.weights.outputs().len(), mt.tags.len());
        assert!(mt.weights.len() <= mt.tape.len());
        let mut point_all = vec![vec![0.0f32; xs.len()]; n];
        let mut row = vec![0.0f32; n];
        let mut wrow = vec![0.0f32; n - 1];
        for i in 0..xs.len() {
            let p = Vec3::new(xs[i], ys[i], zs[i]);
            pm.eval_all(p, &mut row);
            // the weights-only tape gives the same weights, bit for bit
            pw.eval_all(p, &mut wrow);
            for (a, b) in wrow.iter().zip(&row[1..]) {
                assert!(same_bits(*a, *b), "seed {seed}: weights-only {wrow:?} vs {:?} at {p}", &row[1..]);
            }
            let d = pe.eval(p);
            assert!(same_bits(row[0], d), "seed {seed}: material distance {} vs {d} at {p}", row[0]);
            assert_eq!(pm.eval(p).to_bits(), row[0].to_bits());
            let sum: f32 = row[1..].iter().sum();
            assert!((sum - 1.0).abs() < 1e-5, "seed {seed}: weights {:?} sum to {sum} at {p}", &row[1..]);
            for &w in &row[1..] {
                assert!((-1e-6..=1.0 + 1e-6).contains(&w), "seed {seed}: weight {w} at {p}");
            }
            let (rd, rw) = s.eval_reference_materials(p);
            assert!(close(rd, d), "seed {seed}: reference distance {rd} vs {d}");
            for (a, b) in rw.iter().zip(&row[1..]) {
                assert!((a - b).abs() < 1e-5, "seed {seed}: reference weights {rw:?} vs {:?} at {p}", &row[1..]);
            }
            for (k, v) in row.iter().enumerate() {
                point_all[k][i] = *v;
            }
        }
        // the batch evaluator's eval_all, on an odd length
        let mut bufs = vec![vec![f32::NAN; xs.len()]; n];
        let mut outs: Vec<&mut [f32]> = bufs.iter_mut().map(|b| b.as_mut_slice()).collect();
        BatchEval::new(&mt.tape).eval_all(&xs, &ys, &zs, &mut outs);
        for k in 0..n {
            for i in 0..xs.len() {
                assert!(close(bufs[k][i], point_all[k][i]), "seed {seed}: batch output {k} at {i}");
            }
        }
    }
    assert!(tagged > 20, "only {tagged} fields had material tags");
}

// ---- SIMD dispatch --------------------------------------------------------------------

/// What `SDFRAY_SIMD` (or `SDFRAY_NO_SIMD`) caps the level at, if anything.
fn capped_at() -> Option<SimdLevel> {
    if std::env::var_os("SDFRAY_NO_SIMD").is_some() {
        return Some(SimdLevel::Baseline);
    }
    match std::env::var("SDFRAY_SIMD").ok()?.trim().to_ascii_lowercase().as_str() {
        "avx2" => Some(SimdLevel::Avx2),
        "baseline" => Some(SimdLevel::Baseline),
        _ => None,
    }
}

#[test]
fn simd_level_matches_the_cpu() {
    assert_eq!(detected_simd_level(), detected_level());
    let expected = match (capped_at(), detected_level()) {
        (Some(SimdLevel::Baseline), _) => SimdLevel::Baseline,
        (Some(SimdLevel::Avx2), SimdLevel::Avx512) => SimdLevel::Avx2,
        (_, d) => d,
    };
    assert_eq!(simd_level(), expected);
}

#[cfg(target_arch = "x86_64")]
fn detected_level() -> SimdLevel {
    if is_x86_feature_detected!("avx512f") && is_x86_feature_detected!("avx512vl") && is_x86_feature_detected!("fma") {
        SimdLevel::Avx512
    } else if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
        SimdLevel::Avx2
    } else {
        SimdLevel::Baseline
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn detected_level() -> SimdLevel {
    SimdLevel::Baseline
}

/// A hash of the batch values of many random fields; also checks that they equal
/// the point evaluator's bit for bit.
fn batch_checksum() -> u64 {
    let mut h = 0xCBF2_9CE4_8422_2325u64;
    for seed in 2000..2150 {
        let mut r = Pcg::new(seed);
        let s = random_field(&mut r, ANY);
        let tape = s.compile().unwrap();
        let [xs, ys, zs] = sample_points(&mut r, 333);
        let mut out = vec![0.0; xs.len()];
        BatchEval::new(&tape).eval(&xs, &ys, &zs, &mut out);
        let mut pe = PointEval::new(&tape);
        for (i, &v) in out.iter().enumerate() {
            let p = pe.eval(Vec3::new(xs[i], ys[i], zs[i]));
            assert!(same_bits(v, p), "seed {seed}: batch {v} vs point {p} at {i} ({:?})", simd_level());
            h = (h ^ v.to_bits() as u64).wrapping_mul(0x100_0000_01B3);
        }
    }
    h
}

/// The SIMD level is fixed per process, so each narrower level's kernel runs in
/// a child process of this test binary with `SDFRAY_SIMD` capping it (on an
/// AVX-512 machine: AVX2 and baseline); every level must produce the same bits.
#[test]
fn simd_and_baseline_kernels_are_bit_identical() {
    const NAME: &str = "simd_and_baseline_kernels_are_bit_identical";
    let sum = batch_checksum();
    if capped_at().is_some() {
        // a child (or a whole run under a cap)
        println!("CHECKSUM {} {sum:016x}", simd_level().name());
        return;
    }
    let narrower: Vec<SimdLevel> = match simd_level() {
        SimdLevel::Avx512 => vec![SimdLevel::Avx2, SimdLevel::Baseline],
        SimdLevel::Avx2 => vec![SimdLevel::Baseline],
        // (nothing narrower to compare with: the CPU has neither AVX2 nor AVX-512)
        SimdLevel::Baseline => vec![],
    };
    let exe = std::env::current_exe().expect("test binary path");
    for level in narrower {
        let out = std::process::Command::new(&exe)
            .args([NAME, "--exact", "--nocapture", "--test-threads=1"])
            .env("SDFRAY_SIMD", level.name())
            .env_remove("SDFRAY_NO_SIMD")
            .output()
            .expect("run the test binary again");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{level:?} run failed:\n{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
        let child = stdout
            .lines()
            .find_map(|l| l.split("CHECKSUM ").nth(1))
            .unwrap_or_else(|| panic!("no checksum in the child's output:\n{stdout}"));
        // (the child names the level it ran: the cap took effect)
        assert_eq!(
            child.trim(),
            format!("{} {sum:016x}", level.name()),
            "{:?} and {level:?} kernels differ",
            simd_level()
        );
    }
}

// ---- intervals ------------------------------------------------------------------------

/// A random box: tiny, small, large or a single point.
fn random_box(r: &mut Pcg) -> (Vec3, Vec3) {
    let c = r.vec3(-3.5, 3.5);
    let size = match r.below(4) {
        0 => 0.0,
        1 => r.range(1e-4, 0.05),
        2 => r.range(0.05, 1.0),
        _ => r.range(1.0, 8.0),
    };
    let half = r.vec3(0.2, 1.0) * size;
    (c - half, c + half)
}

fn intervals(lo: Vec3, hi: Vec3) -> (Interval, Interval, Interval) {
    (Interval::new(lo.x, hi.x), Interval::new(lo.y, hi.y), Interval::new(lo.z, hi.z))
}

fn corners(lo: Vec3, hi: Vec3) -> impl Iterator<Item = Vec3> {
    (0..8).map(move |i| {
        Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

#[test]
fn interval_bounds_contain_point_values() {
    for seed in 3000..3500 {
        let mut r = Pcg::new(seed);
        let s = random_field(&mut r, ANY);
        let tape = s.compile().unwrap();
        let mut ie = IntervalEval::new(&tape);
        let mut pe = PointEval::new(&tape);
        for _ in 0..12 {
            let (lo, hi) = random_box(&mut r);
            let (x, y, z) = intervals(lo, hi);
            let iv = ie.eval(x, y, z);
            assert!(iv.lo <= iv.hi, "seed {seed}: empty or NaN interval {iv:?}");
            let inside: Vec<Vec3> = (0..40).map(|_| r.in_box(lo, hi)).collect();
            for p in corners(lo, hi).chain(inside) {
                let v = pe.eval(p);
                assert!(
                    iv.contains(v),
                    "seed {seed}: {v} at {p} is outside {iv:?} over [{lo}, {hi}] for {}:\n{:?}",
                    describe(&s),
                    tape.instrs()
                );
            }
        }
    }
}

/// Far from the origin trig arguments are large (a twist turns by k·y) and every
/// rounding error is bigger: the bounds must still hold.
#[test]
fn interval_bounds_hold_far_from_the_origin() {
    for seed in 3500..3900 {
        let mut r = Pcg::new(seed);
        // a tall box keeps the twisted coordinates' bounds tight; others are random
        let c = if seed % 2 == 0 { box3(Vec3::new(0.5, 1000.0, 0.7)) } else { bounded(gen3(&mut r, 2, SAFE)) };
        let s = c.twist(r.range(0.5, 3.0)).translate(Vec3::new(0.0, -r.range(0.0, 800.0), 0.0));
        let tape = s.compile().unwrap();
        let mut ie = IntervalEval::new(&tape);
        let mut pe = PointEval::new(&tape);
        for _ in 0..20 {
            let centre = r.vec3(-3.0, 3.0) * Vec3::new(1.0, 300.0, 1.0);
            let mut half = r.vec3(0.0, 1.0) * 10f32.powf(r.range(-7.0, 0.0));
            // some coordinates exact (degenerate intervals): the tightest bounds
            for i in 0..3 {
                if r.chance(0.4) {
                    half[i] = 0.0;
                }
            }
            let (lo, hi) = (centre - half, centre + half);
            let (x, y, z) = intervals(lo, hi);
            let iv = ie.eval(x, y, z);
            for p in corners(lo, hi).chain((0..30).map(|_| r.in_box(lo, hi))) {
                let v = pe.eval(p);
                assert!(iv.contains(v), "seed {seed}: {v} at {p} is outside {iv:?} for {}", describe(&s));
            }
            assert!(iv.lo <= iv.hi && iv.lo.is_finite() && iv.hi.is_finite(), "seed {seed}: {iv:?}");
            // and far out they stay tight: a box's bounds within a few times the
            // field's own slope across the box (the twist's rotated intervals
            // overestimate: 6.7 times at worst over these seeds), plus f32's
            // spacing out there
            if seed % 2 == 0 {
                let spread = s.lipschitz() * (hi - lo).length();
                // (outward rounding at coordinates up to ~2000, over the tape's ops)
                let slack = 1e-5 * (centre.abs().max_element() + 1000.0);
                let width = iv.hi - iv.lo;
                assert!(
                    width <= 12.0 * spread + slack,
                    "seed {seed}: {iv:?} is {width} wide, the slope allows {spread} (+ {slack})"
                );
            }
        }
    }
}

#[test]
fn pruned_tapes_agree_inside_their_box() {
    let (mut shorter, mut boxes) = (0, 0);
    for seed in 4000..4500 {
        let mut r = Pcg::new(seed);
        let s = random_field(&mut r, ANY);
        let tape = s.compile().unwrap();
        let mut ie = IntervalEval::new(&tape);
        let mut pe = PointEval::new(&tape);
        for _ in 0..12 {
            let (lo, hi) = random_box(&mut r);
            let (x, y, z) = intervals(lo, hi);
            ie.eval(x, y, z);
            let small = tape.simplify(ie.choices());
            boxes += 1;
            assert!(small.len() <= tape.len(), "seed {seed}: pruning grew the tape");
            if small.len() < tape.len() {
                shorter += 1;
            }
            let mut ps = PointEval::new(&small);
            let inside: Vec<Vec3> = (0..40).map(|_| r.in_box(lo, hi)).collect();
            for p in corners(lo, hi).chain(inside) {
                let (full, pruned) = (pe.eval(p), ps.eval(p));
                assert!(
                    same_bits(full, pruned),
                    "seed {seed}: pruned {pruned} vs full {full} at {p} for {}",
                    describe(&s)
                );
            }
        }
    }
    assert!(shorter * 5 > boxes, "pruning rarely shortened a tape: {shorter} of {boxes}");
}

/// `eval_below`: below the cap the pruned tape gives the tape's bits, at or above
/// it the pruned value is too, and it is never below the tape (it only drops
/// members of the output's union).
#[test]
fn tapes_pruned_below_a_cap_agree_below_it() {
    let (mut shorter, mut boxes) = (0, 0);
    for seed in 4500..4800 {
        let mut r = Pcg::new(seed);
        // a union of random fields and a floor, so that the output's tree of mins has members
        let members: Vec<Sdf> = (0..r.below(5) + 1)
            .map(|_| {
                let depth = 2 + r.below(3) as u32;
                gen3(&mut r, depth, ANY)
            })
            .collect();
        // (or a tree of blends: a blend passes its cap on, raised by its radius)
        let joined =
            if seed % 2 == 0 { Sdf::union_all(members) } else { Sdf::smooth_union_all(members, r.range(0.05, 1.0)) };
        let s = joined.union(&plane(Vec3::Y, r.range(0.5, 3.0)));
        let tape = s.compile().unwrap();
        let mut ie = IntervalEval::new(&tape);
        let mut pe = PointEval::new(&tape);
        for _ in 0..12 {
            let (lo, hi) = random_box(&mut r);
            let (x, y, z) = intervals(lo, hi);
            ie.eval(x, y, z);
            let exact = tape.simplify(ie.choices()).len();
            let cap = if r.chance(0.1) { f32::INFINITY } else { r.range(0.0, 2.0) };
            ie.eval_below(x, y, z, cap);
            let small = tape.simplify(ie.choices());
            boxes += 1;
            // the exact choices unless the cap allowed others: the same tape when
            // it did not
            assert!(ie.capped() || small.len() == exact, "seed {seed}: capped() missed a drop");
            shorter += (small.len() < exact) as u32;
            let mut ps = PointEval::new(&small);
            let inside: Vec<Vec3> = (0..40).map(|_| r.in_box(lo, hi)).collect();
            for p in corners(lo, hi).chain(inside) {
                let (full, pruned) = (pe.eval(p), ps.eval(p));
                let what =
                    || format!("seed {seed}: pruned {pruned} vs full {full} at {p}, cap {cap}, for {}", describe(&s));
                if full < cap {
                    assert!(same_bits(full, pruned), "{}", what());
                } else {
                    assert!(pruned >= cap || full.is_nan(), "{}", what());
                }
                // (a blend's rounding may dip a fraction of an ulp where it should
                // rise: above the cap, the pruned one may be that far below)
                let dip = if seed % 2 == 1 && full >= cap { (full.abs() + 1.0) * 4.0 * f32::EPSILON } else { 0.0 };
                assert!(pruned >= full - dip || full.is_nan() || pruned.is_nan(), "{}", what());
            }
        }
    }
    assert!(shorter * 10 > boxes, "a cap rarely pruned more: {shorter} of {boxes}");
}

/// A material tape pruned below a cap gives the tape's weights, bit for bit,
/// wherever the distance is below the cap (where the renderer reads them: at
/// hits), and everywhere in the box when nothing was dropped for the cap; its
/// unions' weights selects go with the sides their `min`s drop.
#[test]
fn material_tapes_pruned_below_a_cap_weigh_the_same_below_it() {
    let (mut shorter, mut boxes, mut below) = (0, 0, 0);
    for seed in 4800..5100 {
        let mut r = Pcg::new(seed);
        // a union of tagged random fields (some left untagged) and a tagged floor
        let members: Vec<Sdf> = (0..r.below(8) + 2)
            .map(|_| {
                let depth = 1 + r.below(3) as u32;
                let m = gen3(&mut r, depth, ANY);
                if r.chance(0.8) { m.tag(1 + r.below(6) as u32) } else { m }
            })
            .collect();
        // (or blended: the blend's weights mix by its factor, whatever it prunes)
        let joined =
            if seed % 2 == 0 { Sdf::union_all(members) } else { Sdf::smooth_union_all(members, r.range(0.05, 1.0)) };
        let s = joined.union(&plane(Vec3::Y, r.range(0.5, 3.0)).tag(9));
        let mt = s.compile_materials().unwrap();
        let n = mt.tape.outputs().len();
        let mut ie = IntervalEval::new(&mt.tape);
        let mut pe = PointEval::new(&mt.tape);
        let (mut full, mut pruned) = (vec![0.0; n], vec![0.0; n]);
        for _ in 0..12 {
            let (lo, hi) = random_box(&mut r);
            let (x, y, z) = intervals(lo, hi);
            let cap = if r.chance(0.1) { f32::INFINITY } else { r.range(0.0, 2.0) };
            ie.eval_below(x, y, z, cap);
            let small = mt.tape.simplify(ie.choices());
            boxes += 1;
            shorter += (small.len() < mt.tape.len()) as u32;
            let mut ps = PointEval::new(&small);
            let inside: Vec<Vec3> = (0..40).map(|_| r.in_box(lo, hi)).collect();
            for p in corners(lo, hi).chain(inside) {
                pe.eval_all(p, &mut full);
                ps.eval_all(p, &mut pruned);
                if full[0] < cap || !ie.capped() {
                    below += (full[0] < cap) as u32;
                    for k in 1..n {
                        assert!(
                            same_bits(full[k], pruned[k]),
                            "seed {seed}: weight {k} pruned {} vs full {} at {p} (distance {}, cap {cap}) for {}",
                            pruned[k],
                            full[k],
                            full[0],
                            describe(&s)
                        );
                    }
                }
            }
        }
    }
    assert!(below > 10_000, "only {below} points below the cap");
    assert!(shorter * 3 > boxes, "pruning rarely shortened a material tape: {shorter} of {boxes}");
}

#[test]
fn a_tape_of_some_outputs_computes_them_and_settled_outputs_are_constants() {
    let mt = sphere(1.0).tag(1).union(&sphere(0.5).translate(Vec3::X * 3.0).tag(2)).compile_materials().unwrap();
    assert_eq!(mt.tags, [0, 1, 2]);
    // outputs 3 and 0 (the weight of tag 2, the distance), in that order
    let sub = mt.tape.with_outputs(&[3, 0]);
    assert_eq!(sub.outputs().len(), 2);
    assert!(sub.len() <= mt.tape.len());
    let (mut pe, mut ps) = (PointEval::new(&mt.tape), PointEval::new(&sub));
    let (mut all, mut two) = (vec![0.0; 4], vec![0.0; 2]);
    let mut r = Pcg::new(77);
    for _ in 0..200 {
        let p = r.vec3(-2.0, 5.0);
        pe.eval_all(p, &mut all);
        ps.eval_all(p, &mut two);
        assert_eq!((two[0].to_bits(), two[1].to_bits()), (all[3].to_bits(), all[0].to_bits()), "at {p}");
    }
    // a box at the first sphere's surface, below a cap: every weight settles
    let mut ie = IntervalEval::new(&mt.tape);
    let c = Vec3::new(0.0, 1.0, 0.0);
    let (x, y, z) = intervals(c - 0.05, c + 0.05);
    ie.eval_below(x, y, z, 0.01);
    let t = mt.tape.simplify(ie.choices());
    assert_eq!(t.output_constant(0), None, "the distance varies");
    assert_eq!([t.output_constant(1), t.output_constant(2), t.output_constant(3)], [Some(0.0), Some(1.0), Some(0.0)]);
    // the weights-only tape of a union of two has no min to link to (of more, the
    // inner mins stay: the conditions above read them), and runs as a plain one
    assert!(mt.weights.ssa().iter().all(|op| op.op != OpCode::Select || op.imm == 0));
    assert!(mt.tape.ssa().iter().any(|op| op.op == OpCode::Select && op.imm != 0), "no linked select");
}

/// A chain of unions built a part at a time nests one union per `FLAT_UNION`
/// parts; lowered, it is the one balanced union of all of them: the same
/// distances and weights, bit for bit, as `union_all` of the parts, and a tape
/// as short (nested, 3000 dressed parts took 3000² / 512 selects).
#[test]
fn a_chain_of_unions_lowers_as_the_one_union_of_its_parts() {
    let mut r = Pcg::new(31);
    let parts: Vec<Sdf> =
        (0..3000).map(|i| sphere(r.range(0.02, 0.1)).translate(r.vec3(-2.0, 2.0)).tag(1 + i % 1500)).collect();
    let mut chain = parts[0].clone();
    for p in &parts[1..] {
        chain = chain.union(p);
    }
    assert!(chain.depth() > 10, "the chain did not nest: depth {}", chain.depth());
    let flat = Sdf::union_all(parts.clone());
    let (c, f) = (chain.compile_materials().unwrap(), flat.compile_materials().unwrap());
    assert_eq!(c.tags, f.tags);
    assert_eq!((c.tape.len(), c.weights.len()), (f.tape.len(), f.weights.len()));
    let (mut pc, mut pf) = (PointEval::new(&c.tape), PointEval::new(&f.tape));
    let n = c.tape.outputs().len();
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    for _ in 0..300 {
        let p = r.vec3(-2.2, 2.2);
        pc.eval_all(p, &mut a);
        pf.eval_all(p, &mut b);
        assert!(a.iter().zip(&b).all(|(x, y)| same_bits(*x, *y)), "at {p}");
    }
    // a nested union whose parts are rescaled stays nested: spread, its steepest
    // part would be rescaled once (×1/7) instead of twice (×3/7, then ×1/3),
    // rounded otherwise
    let stretched = |z: f32, at: Vec3| sphere(0.1).scale_xyz(Vec3::new(1.0, 1.0, z)).translate(at);
    let mut inner: Vec<Sdf> = (0..299).map(|i| stretched(3.0, Vec3::new(i as f32 * 0.5, 3.0, 0.0))).collect();
    inner.push(stretched(7.0, Vec3::ZERO));
    let inner = Sdf::union_all(inner);
    let floor = plane(Vec3::Y, 1.0);
    let mixed = inner.union(&floor);
    assert_eq!((inner.lipschitz(), mixed.lipschitz()), (3.0, 1.0));
    let t = mixed.compile().unwrap();
    let mut pe = PointEval::new(&t);
    let mut near_it = 0;
    for _ in 0..400 {
        let p = r.vec3(-0.3, 0.3);
        let steep = stretched(7.0, Vec3::ZERO).eval_reference(p);
        // (the parts of `inner` near the origin: only the steepest one)
        let want = (steep * (3.0f32 / 7.0) * (1.0f32 / 3.0)).min(floor.eval_reference(p));
        assert!(same_bits(pe.eval(p), want), "at {p}: {} against {want}", pe.eval(p));
        near_it += (steep * (1.0f32 / 7.0) != steep * (3.0f32 / 7.0) * (1.0f32 / 3.0)) as u32;
    }
    // (and spreading it would have shown)
    assert!(near_it > 20, "the two roundings agreed at {near_it} of 400 points");
}

/// A blend applied to its own result over many materials would carry every
/// material below it at every turn: refused, not compiled for minutes.
#[test]
fn materials_carried_through_too_many_blends_are_refused() {
    let mut s = sphere(1.0).tag(1);
    for g in 0..700u32 {
        let row: Vec<Sdf> =
            (0..10).map(|i| sphere(0.5).translate(Vec3::X * (g as f32 * 0.01)).tag(2 + g * 10 + i)).collect();
        s = s.smooth_union(&Sdf::union_all(row), 0.1);
    }
    assert_eq!(s.compile_materials().unwrap_err(), FieldError::TooManyWeights(MAX_WEIGHTS));
    // (the distance alone carries no weights)
    assert!(s.compile().is_ok());
    // while a union of as many dressed parts is fine
    let flat: Vec<Sdf> = (0..7000u32).map(|i| sphere(0.5).translate(Vec3::X * (i as f32 * 0.01)).tag(1 + i)).collect();
    assert!(Sdf::union_all(flat).compile_materials().is_ok());
}

#[test]
fn pruning_cuts_a_big_union_down_to_its_neighbourhood() {
    let mut r = Pcg::new(5);
    let balls: Vec<Sdf> = (0..200).map(|_| sphere(r.range(0.1, 0.3)).translate(r.vec3(-10.0, 10.0))).collect();
    let s = Sdf::union_all(balls);
    let tape = s.compile().unwrap();
    let mut ie = IntervalEval::new(&tape);
    let mut pe = PointEval::new(&tape);
    let c = Vec3::new(1.0, 2.0, 3.0);
    let (lo, hi) = (c - 0.25, c + 0.25);
    let (x, y, z) = intervals(lo, hi);
    ie.eval(x, y, z);
    let small = tape.simplify(ie.choices());
    assert!(small.len() * 10 < tape.len(), "{} of {} instructions left", small.len(), tape.len());
    let mut ps = PointEval::new(&small);
    for _ in 0..200 {
        let p = r.in_box(lo, hi);
        assert_eq!(pe.eval(p).to_bits(), ps.eval(p).to_bits());
    }
}

#[test]
fn pruning_reaches_through_a_tree_of_blends() {
    // 300 spheres blended in a balanced tree, as blobby scenes are built: a box
    // near a few of them keeps only those, and gives the tape's bits. (Bounded op
    // by op, each blend of overlapping sides lost k/4, so the tree's bounds widened
    // level by level, and a blend passed no cap down to its sides.)
    let mut r = Pcg::new(51);
    let balls: Vec<Sdf> = (0..300).map(|_| sphere(r.range(0.1, 0.3)).translate(r.vec3(-4.0, 4.0))).collect();
    let s = Sdf::smooth_union_all(balls, 0.1);
    let tape = s.compile().unwrap();
    let (mut ie, mut pe) = (IntervalEval::new(&tape), PointEval::new(&tape));
    let mut kept = 0;
    for _ in 0..20 {
        let c = r.vec3(-3.0, 3.0);
        let (lo, hi) = (c - 0.25, c + 0.25);
        let (x, y, z) = intervals(lo, hi);
        ie.eval(x, y, z);
        let small = tape.simplify(ie.choices());
        kept += small.len();
        let mut ps = PointEval::new(&small);
        for p in corners(lo, hi).chain((0..100).map(|_| r.in_box(lo, hi))) {
            assert_eq!(pe.eval(p).to_bits(), ps.eval(p).to_bits(), "at {p}");
        }
    }
    // (measured: 3.7% of the tape on average, where a hard union of the same
    // spheres keeps 2.3%; 18% of a tape nearly twice as long when bounded op by op)
    assert!(kept * 100 < 8 * 20 * tape.len(), "{} of {} instructions left on average", kept / 20, tape.len());
}

#[test]
fn a_blends_weights_settle_where_the_blend_does() {
    // 200 spheres of 200 colours blended in a tree: in a box near one of them,
    // below a cap, the material tape keeps its weights and little else (each
    // settled blend's factor is 0 or 1, and its weights fold to the side kept;
    // before, every weight stayed a mix of mixes reading every sphere's distance)
    let mut r = Pcg::new(52);
    let parts: Vec<(Vec3, f32)> = (0..200).map(|_| (r.vec3(-4.0, 4.0), r.range(0.1, 0.3))).collect();
    let balls = parts.iter().enumerate().map(|(i, &(c, radius))| sphere(radius).translate(c).tag(1 + i as u32));
    let s = Sdf::smooth_union_all(balls, 0.1);
    let mt = s.compile_materials().unwrap();
    let n = mt.tape.outputs().len();
    let (mut ie, mut pe) = (IntervalEval::new(&mt.tape), PointEval::new(&mt.tape));
    let (mut full, mut pruned) = (vec![0.0; n], vec![0.0; n]);
    let (mut kept, mut open, mut below) = (0, 0, 0);
    for _ in 0..20 {
        // (a box at a sphere's surface, where hits are)
        let (o, radius) = parts[r.below(200)];
        let c = o + r.vec3(-1.0, 1.0).normalize_or(Vec3::X) * radius;
        let (lo, hi) = (c - 0.05, c + 0.05);
        let (x, y, z) = intervals(lo, hi);
        let cap = 0.05;
        ie.eval_below(x, y, z, cap);
        let small = mt.tape.simplify(ie.choices());
        kept += small.len();
        open += (1..n).filter(|&k| small.output_constant(k).is_none()).count();
        let mut ps = PointEval::new(&small);
        for p in corners(lo, hi).chain((0..100).map(|_| r.in_box(lo, hi))) {
            pe.eval_all(p, &mut full);
            ps.eval_all(p, &mut pruned);
            if full[0] < cap {
                below += 1;
                for k in 0..n {
                    assert!(same_bits(full[k], pruned[k]), "output {k} at {p}: {} against {}", pruned[k], full[k]);
                }
            }
        }
    }
    // (measured: 4.3% of the tape kept on average, 6 weights left open in the 20
    // boxes; with the weights as `b + (a − b)·h` and no folding, 57% of a tape a
    // quarter longer)
    assert!(kept * 100 < 9 * 20 * mt.tape.len(), "{} of {} instructions left on average", kept / 20, mt.tape.len());
    assert!(open <= 12, "{open} weights left open in 20 boxes");
    assert!(below > 0, "no point below the cap");
}

#[test]
fn pruning_reaches_through_a_rescaled_part() {
    // a stretched sphere's bound is a little above 1, so the cloud of them (a
    // tagged group, one part of the outer union) is rescaled to the floor's
    // bound: a multiplication, through which the pruning pass must still see
    let mut r = Pcg::new(6);
    let stretched = |s: f32| sphere(s).scale_xyz(Vec3::new(1.0, 1.3, 1.0));
    let cloud: Vec<Sdf> = (0..300).map(|_| stretched(r.range(0.1, 0.3)).translate(r.vec3(-10.0, 10.0))).collect();
    let s = Sdf::union_all(cloud).tag(1) | plane(Vec3::Y, 0.0).tag(2);
    assert!(s.lipschitz() < Sdf::union_all([stretched(0.2), sphere(1.0)]).steepest());
    // (and a uniform scale of a union, which multiplies too)
    let scaled = s.scale(2.0);
    for (what, s, lo, hi) in [
        ("a floor beside a rescaled cloud", &s, Vec3::new(-1.0, -0.05, -1.0), Vec3::new(1.0, 0.05, 1.0)),
        ("the same, scaled", &scaled, Vec3::new(-2.0, -0.1, -2.0), Vec3::new(2.0, 0.1, 2.0)),
    ] {
        let tape = s.compile().unwrap();
        let mut ie = IntervalEval::new(&tape);
        let (x, y, z) = intervals(lo, hi);
        ie.eval(x, y, z);
        let small = tape.simplify(ie.choices());
        assert!(small.len() < 40, "{what}: {} of {} instructions left", small.len(), tape.len());
        let (mut pe, mut ps) = (PointEval::new(&tape), PointEval::new(&small));
        for _ in 0..200 {
            let p = r.in_box(lo, hi);
            assert_eq!(pe.eval(p).to_bits(), ps.eval(p).to_bits(), "{what} at {p}");
        }
    }
}

#[test]
fn an_op_that_reads_the_value_sees_the_plain_union() {
    // a squashed disc (L = 100) beside a small far sphere: the union rescales the
    // disc, but rounding, a shell, a displacement and a blend of the union read
    // the plain min, so they make the shapes they make of each part alone
    let e = sphere(1.0).scale_xyz(Vec3::new(1.0, 1.0, 0.01));
    let far = sphere(0.1).translate(Vec3::new(5.0, 0.0, 0.0));
    let u = e.union(&far);
    assert_eq!(u.lipschitz(), 1.0);
    let n = Noise::perlin(3).frequency(2.0);
    let other = box3(Vec3::splat(0.2)).translate(Vec3::new(0.0, 2.0, 0.0));
    let cases = [
        ("round", u.round(0.005), e.round(0.005).union(&far.round(0.005))),
        ("onion", u.onion(0.01), e.onion(0.01).union(&far.onion(0.01))),
        ("displace", u.displace(&n, 0.01), e.displace(&n, 0.01).union(&far.displace(&n, 0.01))),
        (
            "smooth union",
            u.smooth_union(&other, 0.3),
            e.smooth_union(&other, 0.3).union(&far.smooth_union(&other, 0.3)),
        ),
    ];
    let mut r = Pcg::new(8);
    for (what, got, want) in cases {
        // the same steepest bound as the parts' own
        assert!(got.steepest() >= 100.0 * 0.999, "{what}: steepest {}", got.steepest());
        let (tg, tw) = (got.compile().unwrap(), want.compile().unwrap());
        let (mut pg, mut pw) = (PointEval::new(&tg), PointEval::new(&tw));
        // along x, the rounded disc's surface stays at 1.005 (not 1.5)
        if what == "round" {
            assert!(pg.eval(Vec3::new(1.004, 0.0, 0.0)) < 0.0 && pg.eval(Vec3::new(1.006, 0.0, 0.0)) > 0.0, "{what}");
        }
        for _ in 0..2000 {
            let p = r.vec3(-1.5, 1.5) * Vec3::new(1.0, 1.0, 0.05);
            let (a, b) = (pg.eval(p), pw.eval(p));
            // the same side of the surface near the disc (the far parts differ only
            // where a blend reaches them)
            if b.abs() > 1e-4 && (p.x.abs() < 1.3 || what != "smooth union") {
                assert_eq!(a > 0.0, b > 0.0, "{what} at {p}: {a} against {b}");
            }
        }
    }
}

#[test]
fn the_steepest_bound_multiplies_through_an_op_above_a_rescaled_union() {
    let e80 = sphere(1.0).scale_xyz(Vec3::new(1.0, 1.0, 1.0 / 80.0));
    let floor = plane(Vec3::Y, 0.0);
    let u = e80.union(&floor);
    assert_eq!(u.lipschitz(), 1.0);
    assert!((u.steepest() - 80.0).abs() < 0.01, "{}", u.steepest());
    // a stretch of the union stretches its steep part too: 2 × 80
    let s = u.scale_xyz(Vec3::new(1.0, 2.0, 1.0));
    assert_eq!(s.lipschitz(), 2.0);
    assert!((s.steepest() - 160.0).abs() < 0.1, "{}", s.steepest());
    // and past MAX_LIPSCHITZ near a part is still an error
    let huge = sphere(1.0).scale_xyz(Vec3::new(1.0, 1.0, 1e-4)).union(&floor).scale_xyz(Vec3::new(1.0, 1.0, 1e-3));
    assert!(huge.check().is_err(), "a part with bound 1e7 passed");
}

// ---- Lipschitz bounds -----------------------------------------------------------------

/// Where the Lipschitz pairs are sampled.
#[derive(Clone, Copy, Debug)]
enum Region {
    /// A box.
    Box(Vec3, Vec3),
    /// The cylinder x² + z² ≤ r², lo ≤ y ≤ hi (twist).
    CylinderY { r: f32, lo: f32, hi: f32 },
    /// The cylinder x² + y² ≤ r², lo ≤ z ≤ hi (bend).
    CylinderZ { r: f32, lo: f32, hi: f32 },
}

impl Region {
    /// The field's bounds grown by 1, within |x| ≤ 5.
    fn around(s: &Sdf) -> Region {
        let b = s.bounds();
        let (mut lo, mut hi) = (b.min - 1.0, b.max + 1.0);
        for i in 0..3 {
            lo[i] = lo[i].max(-5.0);
            hi[i] = hi[i].min(5.0);
            if lo[i] >= hi[i] {
                (lo[i], hi[i]) = (-5.0, 5.0);
            }
        }
        Region::Box(lo, hi)
    }

    fn sample(&self, r: &mut Pcg) -> Vec3 {
        match *self {
            Region::Box(lo, hi) => r.in_box(lo, hi),
            Region::CylinderY { r: rad, lo, hi } => {
                let d = r.vec2(-1.0, 1.0) * rad;
                let p = Vec3::new(d.x, r.range(lo, hi), d.y);
                if self.contains(p) { p } else { self.sample(r) }
            }
            Region::CylinderZ { r: rad, lo, hi } => {
                let d = r.vec2(-1.0, 1.0) * rad;
                let p = Vec3::new(d.x, d.y, r.range(lo, hi));
                if self.contains(p) { p } else { self.sample(r) }
            }
        }
    }

    fn contains(&self, p: Vec3) -> bool {
        match *self {
            Region::Box(lo, hi) => p.cmpge(lo).all() && p.cmple(hi).all(),
            Region::CylinderY { r, lo, hi } => p.x * p.x + p.z * p.z <= r * r && (lo..=hi).contains(&p.y),
            Region::CylinderZ { r, lo, hi } => p.x * p.x + p.y * p.y <= r * r && (lo..=hi).contains(&p.z),
        }
    }
}

/// Check `|f(p) − f(q)| ≤ L·|p − q| + 1e-4` on random pairs in `region`.
fn check_lipschitz(what: &str, s: &Sdf, region: Region, r: &mut Pcg, pairs: usize) {
    let tape = s.compile().unwrap_or_else(|e| panic!("{what}: {e}"));
    let l = s.lipschitz();
    assert!(l.is_finite() && l > 0.0, "{what}: L = {l}");
    let mut pe = PointEval::new(&tape);
    let mut done = 0;
    while done < pairs {
        let p = region.sample(r);
        // pair lengths from 1e-3 to 3, log-uniform
        let q = p + r.dir() * 10f32.powf(r.range(-3.0, 0.5));
        if !region.contains(q) {
            continue;
        }
        done += 1;
        let (fp, fq) = (pe.eval(p), pe.eval(q));
        let dist = (p - q).length();
        let ok = (fp - fq).abs() <= l * dist + 1e-4;
        assert!(
            ok,
            "{what}: |f(p) − f(q)| = |{fp} − {fq}| = {} > L·|p − q| = {l}·{dist} = {}\n p = {p}, q = {q}, region {region:?}\n {}",
            (fp - fq).abs(),
            l * dist,
            describe(s)
        );
    }
}

fn lipschitz_primitive(table: &[Prim], variant: &str) {
    let p = table.iter().find(|p| p.variant == variant).expect("in the table");
    for seed in 0..40 {
        let mut r = Pcg::new(seed);
        let s = (p.make)(&mut r);
        check_lipschitz(&format!("{variant} (seed {seed})"), &s, Region::around(&s), &mut r, 2000);
    }
}

/// A random child whose Lipschitz bound holds everywhere.
fn child3(r: &mut Pcg) -> Sdf {
    gen3(r, 2, SAFE)
}

fn child2(r: &mut Pcg) -> Sdf {
    gen2(r, 2, SAFE)
}

/// A child symmetric about the three coordinate planes (for repetition).
fn symmetric3(r: &mut Pcg, half: f32) -> Sdf {
    let s = match r.below(5) {
        0 => sphere(r.range(0.2, 1.0) * half),
        1 => box3(r.vec3(0.2, 1.0) * half),
        2 => round_box(Vec3::splat(half * 0.8), half * r.range(0.0, 0.5)),
        3 => torus(half * 0.6, half * r.range(0.1, 0.35)),
        _ => capped_cylinder(r.range(0.2, 1.0) * half, r.range(0.2, 1.0) * half),
    };
    match r.below(4) {
        0 => s.onion(0.05),
        1 => s.round(0.05),
        _ => s,
    }
}

/// A part that is not mirror-symmetric, within the cell of size `period`
/// around the origin (on the axes that repeat).
fn off_centre3(r: &mut Pcg, period: Vec3) -> Sdf {
    let cell = 0.5 * Vec3::select(period.cmpgt(Vec3::ZERO), period, Vec3::splat(4.0)).min_element();
    // a symmetric shape of radius at most 0.5 · cell, turned and moved off centre
    symmetric3(r, 0.29 * cell).rotate(r.dir(), r.range(10.0, 80.0)).translate(r.vec3(-0.45, 0.45) * cell)
}

/// `n` polar copies of a part that is not symmetric about its sector's centre
/// line, within its sector (3D or, `d2`, 2D); also the part itself.
fn off_sector(r: &mut Pcg, n: u32, d2: bool) -> (Sdf, Sdf) {
    let half = std::f32::consts::PI / n as f32;
    let radius = r.range(1.0, 2.0);
    // the part's extent: a fraction of the sector's half width at that radius
    let e = 0.3 * radius * half.min(1.0).sin();
    let spare = half - (e / radius).asin();
    let at = r.range(-0.9, 0.9) * spare;
    let (c, s) = (radius * at.cos(), radius * at.sin());
    let part = if d2 {
        symmetric2(r, e / 1.5).rotate_z(r.range(10.0, 80.0)).translate(Vec3::new(c, s, 0.0))
    } else {
        symmetric3(r, e / 1.8).rotate(r.dir(), r.range(10.0, 80.0)).translate(Vec3::new(c, r.range(-0.5, 0.5), s))
    };
    (part.repeat_polar(n), part)
}

/// A period no less than half the part's span on each axis it repeats on (a
/// point then needs at most 4 copies, so that nested repetitions stay small;
/// below a sixth of it, 8 copies, a repetition is refused).
fn fit_period(part: &Sdf, period: Vec3) -> Vec3 {
    let b = part.bounds();
    Vec3::from_array(std::array::from_fn(|i| {
        let span = b.max[i] - b.min[i];
        if period[i] > 0.0 && span.is_finite() { period[i].max(span / 2.0 + 1e-3) } else { period[i] }
    }))
}

/// A repeated part that is not mirror-symmetric has, at every point, the
/// distance of its nearest copy: the union of copies built one by one.
#[test]
fn an_off_centre_part_repeats_as_the_union_of_its_copies() {
    for seed in 0..60 {
        let mut r = Pcg::new(9100 + seed);
        let period = r.vec3(1.0, 3.0).with_y(if r.chance(0.5) { 0.0 } else { r.range(1.0, 3.0) });
        let part = off_centre3(&mut r, period);
        let rep = part.repeat(period);
        let count = Vec3::new(r.below(3) as f32, r.below(3) as f32, r.below(3) as f32);
        let limited = part.repeat_limited(period, count);
        // the copies near the sampled points, one by one
        let ks = |c: f32, n: f32| -> Vec<f32> {
            if c > 0.0 { (-4..=4).map(|k| k as f32).filter(|k| k.abs() <= n).collect() } else { vec![0.0] }
        };
        let copies = |n: Vec3| {
            let mut all = Vec::new();
            for x in ks(period.x, n.x) {
                for y in ks(period.y, n.y) {
                    for z in ks(period.z, n.z) {
                        all.push(part.translate(Vec3::new(x, y, z) * period));
                    }
                }
            }
            Sdf::union_all(all)
        };
        let (sides, corner) = (period * 1.5, Vec3::splat(2.5));
        for (what, s, truth) in
            [("repeat", &rep, copies(Vec3::splat(9.0))), ("repeat_limited", &limited, copies(count))]
        {
            let (t, u) = (s.compile().unwrap(), truth.compile().unwrap());
            let (mut pe, mut pu) = (PointEval::new(&t), PointEval::new(&u));
            for _ in 0..400 {
                let p = r.in_box(-sides.max(corner), sides.max(corner));
                let (got, want) = (pe.eval(p), pu.eval(p));
                assert!(
                    (got - want).abs() <= 1e-4 * (1.0 + want.abs()),
                    "{what} (seed {seed}) at {p}: {got}, the copies {want}"
                );
            }
        }
    }
    for seed in 0..60 {
        let mut r = Pcg::new(9200 + seed);
        let n = 2 + r.below(11) as u32;
        let d2 = r.chance(0.5);
        let (s, part) = off_sector(&mut r, n, d2);
        let step = 360.0 / n as f32;
        let turned = |k: u32| if d2 { part.rotate_z(k as f32 * step) } else { part.rotate_y(k as f32 * step) };
        let truth = Sdf::union_all((0..n).map(turned));
        let (t, u) = (s.compile().unwrap(), truth.compile().unwrap());
        let (mut pe, mut pu) = (PointEval::new(&t), PointEval::new(&u));
        for _ in 0..400 {
            let p = r.in_box(Vec3::splat(-3.0), Vec3::splat(3.0));
            let p = if d2 { p.with_z(0.0) } else { p };
            let (got, want) = (pe.eval(p), pu.eval(p));
            assert!(
                (got - want).abs() <= 1e-4 * (1.0 + want.abs()),
                "repeat_polar({n}) (seed {seed}, 2D {d2}) at {p}: {got}, the copies {want}"
            );
        }
    }
}

/// A repetition counts its part once per copy it evaluates, so nested
/// repetitions of a part off centre (2 copies a polar one, 8 a level in 3D
/// where the levels repeat along different axes) reach the size limit in a few
/// levels instead of compiling 8^10 boxes (one repeated again along the same
/// axis is refused at once: it changes without end along it); a symmetric part
/// costs one copy a level; a limited repetition with one copy on an axis needs
/// no neighbour there.
#[test]
fn nested_repetitions_of_an_off_centre_part_are_counted_per_copy() {
    let turned = box3(Vec3::new(0.3, 0.2, 0.1)).rotate(Vec3::ONE, 30.0);
    let again = turned.repeat(Vec3::ONE).repeat(Vec3::ONE).check().unwrap_err().to_string();
    assert!(again.contains("within a bounded span along x"), "{again}");
    // (the node count or, first, the tape's ops)
    let past = |s: &Sdf| matches!(s.check(), Err(FieldError::TooLarge(_) | FieldError::TooLong(_)));
    // (each level cut to its cell and moved off centre: bounded, 8 copies or more)
    let mut s = turned.clone();
    let mut levels = 0;
    while s.check().is_ok() && levels < 12 {
        s = (s.repeat(Vec3::ONE) & box3(Vec3::splat(0.5))).translate(Vec3::splat(0.1));
        levels += 1;
    }
    assert!(past(&s), "{levels} levels: {:?}", s.check());
    assert!(levels <= 8, "{levels} levels before the limit");
    let mut s = box3(Vec3::new(0.3, 0.2, 0.1)).translate(Vec3::new(1.0, 0.0, 0.3));
    for _ in 0..30 {
        s = s.rotate_y(10.0).repeat_polar(3);
    }
    assert!(past(&s), "{:?}", s.check());
    // symmetric: one copy a level
    let mut s = box3(Vec3::splat(0.2));
    for _ in 0..30 {
        s = s.repeat(Vec3::ONE);
    }
    assert!(s.check().is_ok() && s.node_count() == 31, "{}", s.node_count());
    // two copies on z only: x repeats once (count 0), y not at all
    let l = turned.repeat_limited(Vec3::new(1.0, 0.0, 1.0), Vec3::new(0.0, 0.0, 2.0));
    assert_eq!(l.node_count(), 1 + 2 * turned.node_count());
}

fn symmetric2(r: &mut Pcg, half: f32) -> Sdf {
    if r.chance(0.5) { circle(r.range(0.2, 1.0) * half) } else { box2(r.vec2(0.2, 1.0) * half) }
}

fn around(s: Sdf) -> (Sdf, Region) {
    let region = Region::around(&s);
    (s, region)
}

/// Builds `OP_CASES` and one Lipschitz test per case.
macro_rules! op_cases {
    ($($name:ident($r:ident) => $make:expr;)*) => {
        const OP_CASES: &[(&str, fn(&mut Pcg) -> (Sdf, Region))] = &[$((stringify!($name), |$r: &mut Pcg| $make),)*];

        /// `|f(p) − f(q)| ≤ L·|p − q|` per operator, over random children.
        mod lipschitz_op {
            $(#[test] fn $name() { super::lipschitz_op(stringify!($name)); })*
        }
    };
}

op_cases! {
    union(r) => around(child3(r).union(&child3(r)));
    union_all(r) => around(Sdf::union_all([child3(r), child3(r), child3(r), child2(r).extrude(0.5)]));
    intersect(r) => around(child3(r).intersect(&child3(r)));
    subtract(r) => around(child3(r).subtract(&child3(r)));
    xor(r) => around(child3(r).xor(&child3(r)));
    // (a steep part beside a flat one: the steep one is rescaled to the flat bound)
    union_steep(r) => around(Sdf::union_all([child3(r), child3(r).scale_xyz(r.vec3(0.1, 10.0)), child2(r).extrude(0.5)]));
    intersect_steep(r) => around(child3(r).scale_xyz(r.vec3(0.1, 10.0)).intersect(&child3(r)));
    subtract_steep(r) => around(child3(r).subtract(&child3(r).scale_xyz(r.vec3(0.1, 10.0))));
    xor_steep(r) => around(child3(r).xor(&child3(r).scale_xyz(r.vec3(0.1, 10.0))));
    smooth_union(r) => around(child3(r).smooth_union(&child3(r), r.range(0.05, 1.0)));
    smooth_intersect(r) => around(child3(r).smooth_intersect(&child3(r), r.range(0.05, 1.0)));
    smooth_subtract(r) => around(child3(r).smooth_subtract(&child3(r), r.range(0.05, 1.0)));
    chamfer_union(r) => around(child3(r).chamfer_union(&child3(r), r.range(0.05, 1.0)));
    chamfer_intersect(r) => around(child3(r).chamfer_intersect(&child3(r), r.range(0.05, 1.0)));
    chamfer_subtract(r) => around(child3(r).chamfer_subtract(&child3(r), r.range(0.05, 1.0)));
    round_union(r) => around(child3(r).round_union(&child3(r), r.range(0.05, 1.0)));
    round_intersect(r) => around(child3(r).round_intersect(&child3(r), r.range(0.05, 1.0)));
    round_subtract(r) => around(child3(r).round_subtract(&child3(r), r.range(0.05, 1.0)));
    combine_2d(r) => { let (a, b) = (child2(r), child2(r)); around(random_combine(r, &a, &b)) };
    round(r) => around(child3(r).round(r.range(0.0, 0.5)));
    onion(r) => around(child3(r).onion(r.range(0.01, 0.3)));
    onion_2d(r) => around(child2(r).onion(r.range(0.01, 0.3)));
    revolve(r) => around(child2(r).revolve(r.range(-0.5, 1.5)));
    extrude(r) => around(child2(r).extrude(r.range(0.05, 1.5)));
    translate(r) => around(child3(r).translate(r.vec3(-2.0, 2.0)));
    rotate_axis_angle(r) => around(child3(r).rotate(r.dir(), r.range(-180.0, 180.0)));
    rotate_euler(r) => around(child3(r).rotate_euler(r.vec3(-180.0, 180.0)));
    rotate_2d(r) => around(child2(r).rotate_z(r.range(-180.0, 180.0)));
    scale(r) => around(child3(r).scale(r.range(0.2, 3.0)));
    scale_xyz(r) => around(child3(r).scale_xyz(r.vec3(0.3, 3.0)));
    scale_xyz_2d(r) => around(child2(r).scale_xyz(r.vec3(0.3, 3.0)));
    mirror(r) => around(child3(r).mirror(random_axes(r)));
    repeat(r) => {
        let period = Vec3::new(r.range(1.0, 3.0), if r.chance(0.5) { 0.0 } else { r.range(1.0, 3.0) }, r.range(1.0, 3.0));
        let half = 0.5 * period.max_element();
        (symmetric3(r, half).repeat(period), Region::Box(Vec3::splat(-5.0), Vec3::splat(5.0)))
    };
    repeat_2d(r) => {
        let period = Vec3::new(r.range(1.0, 3.0), r.range(1.0, 3.0), 0.0);
        (symmetric2(r, 0.5 * period.max_element()).repeat(period), Region::Box(Vec3::splat(-5.0), Vec3::splat(5.0)))
    };
    repeat_limited(r) => {
        let period = r.vec3(1.0, 3.0);
        let count = Vec3::new(r.below(4) as f32, r.below(4) as f32, r.below(4) as f32);
        around(symmetric3(r, 0.5 * period.max_element()).repeat_limited(period, count))
    };
    repeat_polar(r) => {
        // symmetric about z = 0, the sector's centre line
        let c = symmetric3(r, 0.6).translate(Vec3::new(r.range(0.0, 2.0), r.range(-1.0, 1.0), 0.0));
        around(c.repeat_polar(1 + r.below(12) as u32))
    };
    repeat_polar_2d(r) => {
        let c = symmetric2(r, 0.6).translate(Vec3::new(r.range(0.0, 2.0), 0.0, 0.0));
        around(c.repeat_polar(1 + r.below(12) as u32))
    };
    // parts off their cell's centre, or off their sector's centre line (the
    // neighbouring copy is evaluated too: without it the field jumps at the cell walls)
    repeat_off_centre(r) => {
        let period = Vec3::new(r.range(1.0, 3.0), if r.chance(0.5) { 0.0 } else { r.range(1.0, 3.0) }, r.range(1.0, 3.0));
        (off_centre3(r, period).repeat(period), Region::Box(Vec3::splat(-5.0), Vec3::splat(5.0)))
    };
    repeat_limited_off_centre(r) => {
        let period = r.vec3(1.0, 3.0);
        let count = Vec3::new(r.below(4) as f32, r.below(4) as f32, r.below(4) as f32);
        around(off_centre3(r, period).repeat_limited(period, count))
    };
    repeat_polar_off_centre(r) => { let n = 2 + r.below(11) as u32; around(off_sector(r, n, false).0) };
    repeat_polar_2d_off_centre(r) => { let n = 2 + r.below(11) as u32; around(off_sector(r, n, true).0) };
    elongate(r) => around(child3(r).elongate(r.vec3(0.0, 1.0)));
    elongate_2d(r) => around(child2(r).elongate(r.vec3(0.0, 1.0)));
    twist(r) => {
        let c = bounded(child3(r));
        let b = c.bounds();
        let s = c.twist(r.range(-2.0, 2.0));
        (s, Region::CylinderY { r: b.radius_in_plane(0, 2), lo: b.min.y - 1.0, hi: b.max.y + 1.0 })
    };
    bend(r) => {
        let c = bounded(child3(r));
        let b = c.bounds();
        let s = c.bend(r.range(-1.0, 1.0));
        (s, Region::CylinderZ { r: b.radius_in_plane(0, 1), lo: b.min.z - 1.0, hi: b.max.z + 1.0 })
    };
    displace_value(r) => around(child3(r).displace(&Noise::value(r.next_u32()).frequency(r.range(0.5, 4.0)), r.range(-0.3, 0.3)));
    displace_perlin(r) => around(child3(r).displace(&Noise::perlin(r.next_u32()).frequency(r.range(0.5, 4.0)), r.range(-0.3, 0.3)));
    displace_fbm(r) => {
        let n = Noise::perlin(r.next_u32()).frequency(r.range(0.5, 2.0)).fbm(2 + r.below(4) as u32, 2.0, 0.5);
        around(child3(r).displace(&n, r.range(-0.3, 0.3)))
    };
    displace_planar(r) => {
        let n = Noise::value(r.next_u32()).frequency(r.range(0.5, 2.0)).fbm(3, 2.0, 0.5).planar();
        around(child3(r).displace(&n, r.range(-0.3, 0.3)))
    };
    material(r) => around(child3(r).tag(1 + r.below(5) as u32));
    menger(r) => around(menger(1 + r.below(4) as u32).scale(r.range(0.5, 2.0)));
    random_composition(r) => around(random_field(r, SAFE));
}

fn lipschitz_op(name: &str) {
    let (_, make) = OP_CASES.iter().find(|(n, _)| *n == name).expect("in the table");
    for seed in 0..40 {
        let mut r = Pcg::new(seed);
        let (s, region) = make(&mut r);
        s.check().unwrap_or_else(|e| panic!("{name} (seed {seed}): {e}"));
        check_lipschitz(&format!("{name} (seed {seed})"), &s, region, &mut r, 1500);
    }
}

/// A combination's name, the combination, and the plain `min`/`max` it rescales.
type Case = (&'static str, Sdf, fn(f32, f32) -> f32);

#[test]
fn a_min_or_max_takes_its_flattest_part_s_bound_and_keeps_the_surface() {
    // the rescaled steep part keeps its sign, so the combination's surface (and
    // inside) is the one of the plain min or max of the parts
    let mut tried = 0;
    for seed in 0..40 {
        let mut r = Pcg::new(7000 + seed);
        let flat = child3(&mut r);
        let steep = child3(&mut r).scale_xyz(r.vec3(0.1, 10.0)).twist(r.range(0.5, 2.0));
        // (a random child may be steep itself)
        if steep.lipschitz() <= flat.lipschitz() {
            continue;
        }
        tried += 1;
        let cases: [Case; 3] = [
            ("union", flat.union(&steep), f32::min),
            ("intersect", flat.intersect(&steep), f32::max),
            ("subtract", steep.subtract(&flat), |a, b| a.max(-b)),
        ];
        let (tf, ts) = (flat.compile().unwrap(), steep.compile().unwrap());
        let (mut pf, mut ps) = (PointEval::new(&tf), PointEval::new(&ts));
        for (name, s, plain) in cases {
            assert_eq!(s.lipschitz(), flat.lipschitz(), "{name} (seed {seed})");
            assert_eq!(s.steepest(), flat.steepest().max(steep.steepest()), "{name} (seed {seed})");
            let t = s.compile().unwrap();
            let mut pe = PointEval::new(&t);
            let region = Region::around(&s);
            for _ in 0..500 {
                let p = region.sample(&mut r);
                let (a, b) = (pf.eval(p), ps.eval(p));
                let want = if name == "subtract" { plain(b, a) } else { plain(a, b) };
                let got = pe.eval(p);
                // the same side of the surface (values within rounding of 0 aside)
                if want.abs() > 1e-5 {
                    assert_eq!(got > 0.0, want > 0.0, "{name} (seed {seed}) at {p}: {got} against {want}");
                }
            }
        }
    }
    assert!(tried >= 30, "only {tried} seeds had a steeper part");
}

#[test]
fn op_cases_cover_every_node_kind() {
    let mut r = Pcg::new(0);
    let kinds: Vec<&str> = OP_CASES.iter().map(|(_, make)| make(&mut r).0.kind_name()).collect();
    for k in OP_KINDS.iter().copied().chain(COMBINATORS.iter().map(|(op, _)| op.name())) {
        assert!(kinds.contains(&k), "no Lipschitz case builds a {k} node");
    }
}

// ---- gradients ------------------------------------------------------------------------

const METHODS: [GradientMethod; 3] = [GradientMethod::Central, GradientMethod::Forward, GradientMethod::Tetrahedron];
const EPS: f32 = 1e-3;

/// Gradient and normal by every method at `p`, checked against `expected` (or only
/// for unit length when `None`).
fn check_gradient(what: &str, pe: &mut PointEval<'_>, p: Vec3, expected: Option<Vec3>) {
    for m in METHODS {
        let g = gradient(pe, p, m, EPS);
        let n = normal(pe, p, m, EPS);
        assert!((g.length() - 1.0).abs() < 1e-3, "{what}: |∇f| = {} by {m:?} at {p}", g.length());
        assert!((n.length() - 1.0).abs() < 1e-5, "{what}: |n| = {} by {m:?}", n.length());
        assert!((n - g.normalize()).length() < 1e-5, "{what}: normal {n} vs gradient {g}");
        if let Some(e) = expected {
            assert!((n - e).length() < 1e-3, "{what}: normal {n} by {m:?} at {p}, expected {e}");
        }
    }
}

/// A random rigid motion plus uniform scale (keeps a field exact).
fn rigid(r: &mut Pcg, s: Sdf) -> Sdf {
    s.rotate(r.dir(), r.range(-180.0, 180.0)).scale(r.range(1.0, 2.0)).translate(r.vec3(-1.0, 1.0))
}

/// Exact fields whose level sets near the surface curve with radius at least ~1,
/// within a few units of the origin: forward differences are first order (an
/// error of about ε·κ/2) and lose about ulp(|p|)/ε to rounding, so sharp edges
/// (κ = 1/distance) are left to the analytic box test below, and big shapes (a
/// torus, whose tube and hole both curve) out.
#[test]
fn gradients_are_unit_near_smooth_exact_surfaces() {
    let mut r = Pcg::new(77);
    for i in 0..75 {
        let kind = i % 5;
        let s = match kind {
            0 => sphere(r.range(1.0, 2.0)),
            1 => {
                let rad = r.range(1.0, 1.2);
                round_box(Vec3::splat(rad) + r.vec3(0.0, 1.0), rad)
            }
            2 => capsule(r.vec3(-1.0, 1.0), r.vec3(-1.0, 1.0), r.range(1.0, 1.5)),
            3 => plane(r.dir(), r.range(-1.0, 1.0)),
            _ => capped_cylinder(3.0, r.range(1.0, 2.0)),
        };
        assert!(s.is_exact(), "shape {i} ({}) should be exact", s.kind_name());
        // the cylinder's rims are edges: keep its samples to the side (|y| < 2)
        let (s, sample) = if kind == 4 {
            (s, Region::Box(Vec3::new(-4.0, -2.0, -4.0), Vec3::new(4.0, 2.0, 4.0)))
        } else {
            let moved = rigid(&mut r, s);
            let region = Region::around(&moved);
            (moved, region)
        };
        let tape = s.compile().unwrap();
        let mut pe = PointEval::new(&tape);
        let mut found = 0;
        while found < 50 {
            let p = sample.sample(&mut r);
            let d = pe.eval(p);
            // just outside, and (spheres, planes) just inside
            let inside_ok = kind == 0 || kind == 3;
            if (0.005..0.2).contains(&d) || (inside_ok && (-0.2..-0.005).contains(&d)) {
                check_gradient(&format!("shape {i} {}", describe(&s)), &mut pe, p, None);
                found += 1;
            }
        }
    }
}

#[test]
fn normals_match_analytic_sphere_box_and_plane() {
    let mut r = Pcg::new(99);
    for _ in 0..40 {
        // sphere: the normal is the direction from the centre
        // (radius ≥ 1.2: forward differences err by about ε·κ/2)
        let (c, rad) = (r.vec3(-2.0, 2.0), r.range(1.2, 2.5));
        let s = sphere(rad).translate(c);
        let tape = s.compile().unwrap();
        let mut pe = PointEval::new(&tape);
        for _ in 0..20 {
            let dir = r.dir();
            let p = c + dir * (rad + r.range(-0.15, 0.15));
            check_gradient("sphere", &mut pe, p, Some(dir));
        }

        // box, rotated: away from edges the normal is the rotated face axis
        let half = r.vec3(0.5, 1.5);
        let (axis, deg) = (r.dir(), r.range(-180.0, 180.0));
        let rot = Quat::from_axis_angle(axis, deg.to_radians());
        let s = box3(half).rotate(axis, deg).translate(c);
        let tape = s.compile().unwrap();
        let mut pe = PointEval::new(&tape);
        for _ in 0..20 {
            let (i, sign) = (r.below(3), if r.chance(0.5) { 1.0 } else { -1.0 });
            let mut local = Vec3::ZERO;
            for j in 0..3 {
                local[j] = r.range(-1.0, 1.0) * (half[j] - 0.25);
            }
            local[i] = sign * (half[i] + r.range(-0.2, 0.2));
            let mut n = Vec3::ZERO;
            n[i] = sign;
            check_gradient("box", &mut pe, c + rot * local, Some(rot * n));
        }

        // plane: the normal is n (normalized) everywhere
        let (n, h) = (r.dir() * r.range(0.5, 3.0), r.range(-2.0, 2.0));
        let tape = plane(n, h).compile().unwrap();
        let mut pe = PointEval::new(&tape);
        for _ in 0..20 {
            check_gradient("plane", &mut pe, r.vec3(-3.0, 3.0), Some(n.normalize()));
        }
    }
}

// ---- bad parameters -------------------------------------------------------------------

/// `s` must carry an error that `check`, `compile` and `compile_materials` report.
fn expect_err(what: &str, s: &Sdf) -> FieldError {
    let e = s.check().expect_err(what);
    assert_eq!(s.error(), Some(&e), "{what}");
    assert_eq!(s.compile().expect_err(what), e, "{what}");
    assert_eq!(s.compile_materials().expect_err(what), e, "{what}");
    assert!(!e.to_string().is_empty());
    // the tree walk of an invalid field does not panic either
    let _ = s.eval_reference(Vec3::ONE);
    e
}

#[test]
fn bad_primitive_parameters_are_errors() {
    for p in PRIM3.iter().chain(PRIM2) {
        let e = expect_err(p.variant, &(p.bad)());
        assert!(matches!(e, FieldError::BadParam { .. }), "{}: {e:?}", p.variant);
    }
    for f in &FRACTALS {
        let e = expect_err(f.variant, &(f.bad)());
        assert!(matches!(e, FieldError::BadParam { .. }), "{}: {e:?}", f.variant);
        assert_eq!((f.make)(&mut Pcg::new(3)).kind_name(), f.variant);
    }
    expect_err("mandelbulb power 17", &mandelbulb(17, 4));
    expect_err("mandelbulb 0 iterations", &mandelbulb(8, 0));
    expect_err("menger 0 iterations", &menger(0));
    let e = expect_err("polygon of two vertices", &polygon(vec![Vec2::ZERO, Vec2::X]));
    assert_eq!(e, FieldError::TooFewVertices(2));
}

#[test]
fn count_ranges_are_the_ones_checked_and_named() {
    // each published range: both ends accepted, one past either end refused,
    // and the message names the range (the scene language quotes it)
    let a = sphere(0.3).translate(Vec3::X);
    let n = Noise::perlin(1);
    type Make<'a> = &'a dyn Fn(u32) -> Sdf;
    let counts: [(&str, std::ops::RangeInclusive<u32>, Make); 5] = [
        // (a part within its sector at 10000 copies: one that reaches past
        // it would need too many copies a point)
        ("repeat_polar", POLAR_COPIES, &|k| sphere(1e-4).translate(Vec3::X).repeat_polar(k)),
        ("octaves", OCTAVES, &|k| a.displace(&n.clone().fbm(k, 2.0, 0.5), 0.01)),
        ("mandelbulb power", Fractal::MANDELBULB_POWER, &|k| mandelbulb(k, 4)),
        ("mandelbulb iterations", Fractal::MANDELBULB_ITERATIONS, &|k| mandelbulb(8, k)),
        ("menger", Fractal::MENGER_ITERATIONS, &menger),
    ];
    for (what, range, make) in counts {
        let (lo, hi) = (*range.start(), *range.end());
        for k in [lo, hi] {
            assert_eq!(make(k).check(), Ok(()), "{what} {k}");
        }
        for k in [lo - 1, hi + 1] {
            let e = expect_err(what, &make(k)).to_string();
            assert!(e.contains(&format!("between {lo} and {hi}, got {k}")), "{what}: {e}");
        }
    }
}

#[test]
fn bad_operator_parameters_are_errors() {
    let a = sphere(1.0);
    let b = box3(Vec3::splat(0.5));
    let flat = circle(1.0);
    let nan = f32::NAN;
    let inf = f32::INFINITY;
    let vnan = Vec3::new(0.0, nan, 0.0);

    for (op, f) in COMBINATORS {
        if op.has_radius() {
            for k in [-1.0, 0.0, nan, inf, -inf] {
                expect_err(&format!("{op:?} k = {k}"), &f(&a, &b, k));
            }
        }
        for (x, y) in [(&a, &flat), (&flat, &a)] {
            let e = expect_err(&format!("{op:?} 2D/3D"), &f(x, y, 0.5));
            assert!(matches!(e, FieldError::Dimension { .. }), "{op:?}: {e:?}");
        }
    }
    let e = expect_err("union 2D/3D", &a.union(&flat));
    assert!(matches!(e, FieldError::Dimension { .. }), "{e:?}");
    expect_err("union_all 2D/3D", &Sdf::union_all([a.clone(), b.clone(), flat.clone()]));
    expect_err("union_all of nothing", &Sdf::union_all(Vec::new()));

    let cases: Vec<(&str, Sdf)> = vec![
        ("round r < 0", a.round(-0.1)),
        ("round NaN", a.round(nan)),
        ("onion t = 0", a.onion(0.0)),
        ("onion t < 0", a.onion(-0.1)),
        ("onion NaN", flat.onion(nan)),
        ("revolve 3D", a.revolve(0.0)),
        ("revolve NaN", flat.revolve(nan)),
        ("extrude 3D", a.extrude(1.0)),
        ("extrude h = 0", flat.extrude(0.0)),
        ("extrude h < 0", flat.extrude(-1.0)),
        ("extrude inf", flat.extrude(inf)),
        ("translate NaN", a.translate(vnan)),
        ("translate inf", flat.translate(Vec3::new(inf, 0.0, 0.0))),
        ("rotate zero axis", a.rotate(Vec3::ZERO, 30.0)),
        ("rotate NaN axis", a.rotate(vnan, 30.0)),
        ("rotate NaN angle", a.rotate(Vec3::Y, nan)),
        ("rotate_x inf", a.rotate_x(inf)),
        ("rotate_euler NaN", a.rotate_euler(vnan)),
        ("rotate_quat zero", a.rotate_quat(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0))),
        ("rotate_quat NaN", a.rotate_quat(Quat::from_xyzw(nan, 0.0, 0.0, 1.0))),
        ("rotate 2D about x", flat.rotate_x(30.0)),
        ("rotate_euler 2D about y", flat.rotate_euler(Vec3::new(0.0, 10.0, 0.0))),
        ("scale 0", a.scale(0.0)),
        ("scale < 0", a.scale(-2.0)),
        ("scale NaN", a.scale(nan)),
        ("scale inf", a.scale(inf)),
        ("scale_xyz 0", a.scale_xyz(Vec3::new(1.0, 0.0, 1.0))),
        ("scale_xyz < 0", a.scale_xyz(Vec3::new(1.0, 1.0, -1.0))),
        ("scale_xyz NaN", flat.scale_xyz(vnan)),
        ("scale_xyz 2D 0", flat.scale_xyz(Vec3::new(0.0, 1.0, 1.0))),
        ("repeat < 0", a.repeat(Vec3::new(1.0, -1.0, 0.0))),
        ("repeat NaN", a.repeat(vnan)),
        ("repeat inf", a.repeat(Vec3::new(inf, 1.0, 1.0))),
        ("repeat_limited period < 0", a.repeat_limited(Vec3::new(-1.0, 1.0, 1.0), Vec3::ONE)),
        ("repeat_limited count < 0", a.repeat_limited(Vec3::ONE, Vec3::new(1.0, -1.0, 1.0))),
        ("repeat_limited count 1.5", a.repeat_limited(Vec3::ONE, Vec3::new(1.5, 1.0, 1.0))),
        ("repeat_limited count huge", a.repeat_limited(Vec3::ONE, Vec3::splat(1e9))),
        ("repeat_limited NaN", a.repeat_limited(Vec3::ONE, vnan)),
        ("repeat_polar 0", a.repeat_polar(0)),
        ("repeat_polar huge", flat.repeat_polar(1_000_000)),
        ("elongate < 0", a.elongate(Vec3::new(0.0, -0.5, 0.0))),
        ("elongate NaN", a.elongate(vnan)),
        ("twist NaN", a.twist(nan)),
        ("twist 2D", flat.twist(1.0)),
        ("bend inf", a.bend(inf)),
        ("bend 2D", flat.bend(1.0)),
        ("displace NaN amplitude", a.displace(&Noise::value(1), nan)),
        ("displace frequency 0", a.displace(&Noise::value(1).frequency(0.0), 0.1)),
        ("displace frequency NaN", a.displace(&Noise::perlin(1).frequency(nan), 0.1)),
        ("displace octaves 0", a.displace(&Noise::perlin(1).fbm(0, 2.0, 0.5), 0.1)),
        ("displace octaves 17", a.displace(&Noise::perlin(1).fbm(17, 2.0, 0.5), 0.1)),
        ("displace lacunarity 0", a.displace(&Noise::value(1).fbm(3, 0.0, 0.5), 0.1)),
        ("displace gain 2", a.displace(&Noise::value(1).fbm(3, 2.0, 2.0), 0.1)),
        ("displace gain NaN", flat.displace(&Noise::value(1).fbm(3, 2.0, nan), 0.1)),
        ("displace top octave past 1e6", a.displace(&Noise::perlin(1).frequency(10.0).fbm(16, 4.0, 0.5), 1e-9)),
        ("displace top octave overflows", a.displace(&Noise::perlin(1).frequency(1e30).fbm(16, 1e10, 0.5), 1e-9)),
        ("scale too small to invert", a.scale(1e-39)),
    ];
    for (what, s) in &cases {
        expect_err(what, s);
    }

    // twist and bend derive L from the child's extent: unbounded children are errors
    for (what, s) in [
        ("twist plane", plane(Vec3::Y, 0.0).twist(1.0)),
        ("bend plane", plane(Vec3::Y, 0.0).bend(1.0)),
        ("twist repeat", a.repeat(Vec3::new(3.0, 0.0, 0.0)).twist(0.5)),
        ("bend union with a plane", (&a | &plane(Vec3::Y, 0.0)).bend(0.5)),
    ] {
        assert_eq!(
            expect_err(what, &s),
            FieldError::Unbounded(if what.starts_with("twist") { "twist" } else { "bend" })
        );
    }

    // an error anywhere below reaches the root, through every kind of node
    let bad = sphere(-1.0);
    let e = bad.check().unwrap_err();
    let wrapped: Vec<(&str, Sdf)> = vec![
        ("union", a.union(&bad)),
        ("union_all", Sdf::union_all([a.clone(), bad.clone()])),
        ("operator |", &bad | &a),
        ("operator &", &a & &bad),
        ("operator -", &a - &bad),
        ("smooth_union", a.smooth_union(&bad, 0.3)),
        ("round_subtract", bad.round_subtract(&a, 0.3)),
        ("round", bad.round(0.1)),
        ("onion", bad.onion(0.1)),
        ("translate", bad.translate(Vec3::X)),
        ("rotate", bad.rotate_y(30.0)),
        ("scale", bad.scale(2.0)),
        ("scale_xyz", bad.scale_xyz(Vec3::ONE)),
        ("mirror", bad.mirror(Axes::XYZ)),
        ("repeat", bad.repeat(Vec3::ONE)),
        ("repeat_limited", bad.repeat_limited(Vec3::ONE, Vec3::ONE)),
        ("repeat_polar", bad.repeat_polar(5)),
        ("elongate", bad.elongate(Vec3::ONE)),
        ("twist", bad.twist(1.0)),
        ("bend", bad.bend(1.0)),
        ("displace", bad.displace(&Noise::value(1), 0.1)),
        ("material", bad.tag(3)),
    ];
    for (what, s) in &wrapped {
        assert_eq!(expect_err(what, s), e, "{what}");
    }
    let bad2 = circle(-1.0);
    let e2 = bad2.check().unwrap_err();
    for (what, s) in [("revolve", bad2.revolve(1.0)), ("extrude", bad2.extrude(1.0)), ("2D union", &bad2 | &flat)] {
        assert_eq!(expect_err(what, &s), e2, "{what}");
    }
}

#[test]
fn a_graph_that_shares_its_parts_is_bounded_by_its_uses() {
    // each step uses the last shape twice: 2^n uses of the first sphere
    let mut s = sphere(0.5);
    let mut n = 0;
    while s.check().is_ok() {
        assert!(s.node_count() <= MAX_NODES);
        s = s.smooth_union(&s.translate(Vec3::X * 0.01), 0.1);
        n += 1;
        assert!(n < 64, "the count never reached the limit");
    }
    // (the bound on its tape's ops is reached first: a node is a few ops)
    let past = |e: FieldError| matches!(e, FieldError::TooLarge(MAX_NODES) | FieldError::TooLong(MAX_TAPE_OPS));
    assert!(past(s.check().unwrap_err()), "{:?}", s.check());
    // far past the limit it stays an error (the count saturates, never wraps)
    for _ in 0..70 {
        s = s.smooth_union(&s.translate(Vec3::X * 0.01), 0.1);
    }
    assert!(past(s.compile().unwrap_err()));
    // below it, a shared graph compiles (hash-consing shares its code)
    let mut small = sphere(0.5);
    for _ in 0..10 {
        small = small.smooth_union(&small.translate(Vec3::X * 0.01), 0.1);
    }
    assert!(small.compile().is_ok());
}

#[test]
fn nesting_deeper_than_the_limit_is_an_error() {
    let mut s = sphere(1.0);
    for i in 1..MAX_DEPTH {
        s = if i % 2 == 0 { s.translate(Vec3::X * 1e-3) } else { s.smooth_union(&sphere(0.5), 0.1) };
    }
    assert_eq!(s.depth(), MAX_DEPTH);
    s.check().unwrap();
    let deep = s.translate(Vec3::Y);
    assert_eq!(expect_err("too deep", &deep), FieldError::TooDeep(MAX_DEPTH));
    assert_eq!(expect_err("too deep, wrapped", &deep.tag(2)), FieldError::TooDeep(MAX_DEPTH));
    // long unions stay shallow: one level per FLAT_UNION shapes
    let wide = (0..5000).fold(sphere(1.0), |u, i| u | sphere(0.1).translate(Vec3::X * i as f32));
    assert!(wide.depth() <= 3 + 5000 / (FLAT_UNION - 1), "depth {}", wide.depth());
    wide.check().unwrap();
}

#[test]
fn the_deepest_field_allowed_compiles_and_evaluates_on_a_small_stack() {
    // every pass over a field recurses once per level: at the deepest nesting
    // allowed, of many kinds of op, compiling (distance and materials) and the
    // reference evaluation fit a 2 MiB thread in a release build (tokio's
    // default), 16 MiB in a debug build (8 overflow), as `MAX_DEPTH` says
    let r = std::thread::Builder::new()
        .stack_size(if cfg!(debug_assertions) { 16 << 20 } else { 2 << 20 })
        .spawn(|| {
            let mut s = sphere(1.0);
            for i in 1..MAX_DEPTH {
                s = match i % 8 {
                    0 => s.rotate_y(1.0),
                    1 => s.smooth_subtract(&sphere(0.2), 0.05),
                    2 => s.scale(1.0001),
                    3 => s.round(1e-4),
                    4 => s.smooth_intersect(&sphere(50.0), 0.1),
                    5 => s.tag(1 + (i % 3) as u32),
                    6 => s.twist(1e-3),
                    _ => s.smooth_union(&sphere(0.5).translate(Vec3::X), 0.1),
                };
            }
            assert_eq!(s.depth(), MAX_DEPTH);
            let tape = s.compile().unwrap();
            let mats = s.compile_materials().unwrap();
            let p = Vec3::new(0.3, 0.2, 0.1);
            let (d, reference) = (PointEval::new(&tape).eval(p), s.eval_reference(p));
            assert!((d - reference).abs() <= 1e-4 * reference.abs().max(1.0), "{d} against {reference}");
            assert!(mats.tags.len() >= 3);
        })
        .unwrap()
        .join();
    assert!(r.is_ok(), "the deepest field failed on its small stack");
}

#[test]
fn fields_too_steep_to_march_are_errors() {
    use sdfray_field::{Noise, sphere};
    // L = ∞ or beyond MAX_LIPSCHITZ: steps of d/L would never arrive
    assert!(sphere(1.0).twist(1e30).check().is_err());
    assert!(sphere(1.0).displace(&Noise::perlin(0).frequency(1e38), 1.0).check().is_err());
    assert!(sphere(1.0).scale_xyz(glam::Vec3::new(1e7, 1.0, 1.0)).check().is_err());
    assert!(sphere(1.0).twist(2.0).check().is_ok());
    // the error names what went steep, and why such a thing does
    let rule = |s: Sdf| match s.check() {
        Err(FieldError::BadParam { shape, rule, .. }) => (shape, rule),
        other => panic!("{other:?}"),
    };
    // (an ellipsoid, however drawn out, is not: its bound keeps L = 1)
    assert_eq!(ellipsoid(Vec3::new(1.0, 1.0, 1e-7)).lipschitz(), 1.0);
    let mut blends = sphere(1.0);
    for i in 0..40 {
        blends = blends.round_union(&sphere(1.0).translate(Vec3::X * (i as f32 * 0.5)), 0.1);
    }
    let (shape, why) = rule(blends);
    assert_eq!(shape, "round_union");
    assert!(why.contains("blends nested in one another"), "{why}");
    let (shape, why) = rule(sphere(1.0).twist(1e8));
    assert_eq!(shape, "twist");
    assert!(why.contains("a smaller twist"), "{why}");
}

#[test]
fn smooth_blends_keep_tight_interval_bounds_over_wide_boxes() {
    // the blend rises with both sides, so its bound over a box is its value at the
    // sides' low and high ends: within k/4 of the plain union's however wide the
    // box (the mix form of the same polynomial lost that: a box 15 units from two
    // spheres bounded below zero), and exactly the blend of the sides' bounds
    // (the min-minus-bulge form, bounded op by op, lost k/4 wherever they overlap)
    let a = sphere(1.0).translate(Vec3::new(-1.0, 1.0, 0.0));
    let b = sphere(1.0).translate(Vec3::new(1.5, 1.0, 0.0));
    let k = 0.5;
    let smooth = a.smooth_union(&b, k).compile().unwrap();
    let hard = a.union(&b).compile().unwrap();
    let (ta, tb) = (a.compile().unwrap(), b.compile().unwrap());
    let mut r = Pcg::new(0x5eed_b1e4);
    let mut tighter = 0;
    for _ in 0..200 {
        let c = Vec3::new(r.range(-20.0, 20.0), r.range(-20.0, 20.0), r.range(-20.0, 20.0));
        let h = Vec3::splat(r.range(0.1, 8.0));
        let bx = |t: &Tape| {
            IntervalEval::new(t).eval(
                Interval::new(c.x - h.x, c.x + h.x),
                Interval::new(c.y - h.y, c.y + h.y),
                Interval::new(c.z - h.z, c.z + h.z),
            )
        };
        let (s, u) = (bx(&smooth), bx(&hard));
        assert!(s.lo >= u.lo - k / 4.0 - 1e-4, "box at {c} ± {h}: smooth {s:?}, union {u:?}");
        assert!(s.hi <= u.hi + 1e-4, "box at {c} ± {h}: smooth {s:?}, union {u:?}");
        let (ia, ib) = (bx(&ta), bx(&tb));
        let (lo, hi) = (math::smooth_min(ia.lo, ib.lo, k), math::smooth_min(ia.hi, ib.hi, k));
        let near = |x: f32, y: f32| (x - y).abs() <= 1e-5 * (1.0 + y.abs());
        assert!(near(s.lo, lo) && near(s.hi, hi), "box at {c} ± {h}: {s:?} against [{lo}, {hi}]");
        // (where the sides' bounds overlap the op-by-op form gave the union's less k/4)
        tighter += (s.lo > u.lo - k / 4.0 + 0.01) as u32;
    }
    assert!(tighter > 20, "tighter than min − k/4 in {tighter} of 200 boxes");
}

#[test]
fn one_material_over_a_cloud_needs_none_of_its_distances() {
    // a thousand-instruction cloud under one tag: its weights are constants
    let mut cloud = sphere(0.1);
    for i in 1..100 {
        cloud = cloud.union(&sphere(0.1).translate(Vec3::new(i as f32 * 0.3, 0.0, 0.0)));
    }
    let mt = cloud.tag(3).union(&plane(Vec3::Y, 0.0).tag(4)).compile_materials().unwrap();
    assert!(mt.tape.len() > 300, "{} instructions", mt.tape.len());
    // the weights still need the cloud's distance where it meets the plane's
    assert!(mt.weights.len() >= mt.tape.len() / 2, "{} of {}", mt.weights.len(), mt.tape.len());
    let lone = cloud.tag(3).compile_materials().unwrap();
    assert!(lone.weights.len() <= 4, "{} instructions for constant weights", lone.weights.len());
    let mut w = vec![0.0; lone.tags.len()];
    PointEval::new(&lone.weights).eval_all(Vec3::new(0.5, 0.2, 0.1), &mut w);
    assert_eq!(lone.tags, vec![0, 3]);
    assert_eq!(w, vec![0.0, 1.0]);
}

#[test]
fn a_box_around_a_spheres_centre_keeps_finite_bounds() {
    // x² + y² + z² reaches 0 in the box: rounding it outward must not make the
    // lower end negative, or √ of it is unbounded and nothing inside ever prunes
    let near = sphere(0.5);
    let far = sphere(0.5).translate(Vec3::new(10.0, 0.0, 0.0));
    let tape = near.union(&far).compile().unwrap();
    let mut ie = IntervalEval::new(&tape);
    let (x, y, z) = intervals(Vec3::splat(-0.25), Vec3::splat(0.25));
    let iv = ie.eval(x, y, z);
    // the box lies inside the near sphere: −0.5 at the centre, at most √3/4 − 0.5 at a corner
    assert!(iv.lo >= -0.5001 && iv.hi <= 3f32.sqrt() / 4.0 - 0.5 + 1e-4, "{iv:?}");
    assert!(iv.hi < 0.0, "{iv:?}");
    // and the far sphere can never win there
    let pruned = tape.simplify(ie.choices());
    assert!(pruned.len() < tape.len(), "{} of {} instructions", pruned.len(), tape.len());
    let mut pe = PointEval::new(&pruned);
    let mut full = PointEval::new(&tape);
    for p in corners(Vec3::splat(-0.25), Vec3::splat(0.25)) {
        assert_eq!(pe.eval(p).to_bits(), full.eval(p).to_bits());
    }
}

#[test]
fn a_union_built_one_shape_at_a_time_stays_linear_and_shallow() {
    // `s = s | shape` in a loop: each step used to copy every child so far
    let n = 20_000;
    let ball = |i: usize| sphere(0.1).translate(Vec3::new((i % 100) as f32, (i / 100) as f32, 0.0));
    let mut s = ball(0);
    for i in 1..n {
        s = s | ball(i);
    }
    assert!(s.check().is_ok());
    // a full union is not copied into the next but nested in it (copying made the
    // loop quadratic: all children so far on every step), so the depth grows by
    // one per FLAT_UNION shapes, far below MAX_DEPTH
    assert!(s.depth() > 2 && s.depth() <= 3 + n / (FLAT_UNION - 1), "depth {}", s.depth());
    // and the field is the same as one flat union's, bit for bit
    let flat = Sdf::union_all((0..n).map(ball));
    let (a, b) = (s.compile().unwrap(), flat.compile().unwrap());
    let (mut pa, mut pb) = (PointEval::new(&a), PointEval::new(&b));
    let mut r = Pcg::new(77);
    for _ in 0..200 {
        let p = r.in_box(Vec3::new(-1.0, -1.0, -1.0), Vec3::new(100.0, 200.0, 1.0));
        assert_eq!(pa.eval(p).to_bits(), pb.eval(p).to_bits(), "at {p}");
    }
}

#[test]
#[should_panic(expected = "one output slot per tape output")]
fn point_eval_all_refuses_a_buffer_shorter_than_the_outputs() {
    // as the batch evaluator does: a short buffer is a caller's bug, not a truncation
    let mats = sphere(1.0).tag(1).union(&sphere(0.5).tag(2)).compile_materials().unwrap();
    let mut out = vec![0.0; mats.tape.outputs().len() - 1];
    PointEval::new(&mats.tape).eval_all(Vec3::ZERO, &mut out);
}

/// A shape's numbers are bounded so that its distance stays a number: past
/// ±1e9, or below a size of 1e-9, construction fails with the rule; at the
/// bounds every evaluator gives finite distances at seeded points of the
/// shape's own scale (a cone 1e20 high, a heart 1e-25 wide and a sphere moved
/// to 3e38 gave NaN everywhere before).
#[test]
fn numbers_past_the_float_range_are_refused_and_those_within_it_evaluate() {
    let beyond = [
        (cone(30.0, 1e20), "cone"),
        (capped_cone(1e20, 1.0, 0.3), "capped_cone"),
        (heart(1e-25), "heart"),
        (pentagon(3e38), "pentagon"),
        (egg(3e38, 0.1), "egg"),
        (sphere(1.0).translate(Vec3::splat(3e38)), "translate"),
        (box3(Vec3::new(1.0, 2e9, 1.0)), "box3"),
        (ellipse(Vec2::new(1e-10, 1e-10)), "ellipse"),
    ];
    for (s, name) in beyond {
        match s.check() {
            Err(FieldError::BadParam { shape, rule, .. }) => {
                assert_eq!(shape, name);
                assert!(rule.contains("1e9") || rule.contains("1e-9"), "{name}: {rule}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
    // (the bound is on numbers given, not on what the checks derive from them:
    // a quad's turn is about its side squared, an fbm's top frequency a product)
    let k = 30_000.0;
    let big = quad(Vec3::new(-k, 0.0, -k), Vec3::new(k, 0.0, -k), Vec3::new(k, 0.0, k), Vec3::new(-k, 0.0, k));
    big.check().unwrap();
    match sphere(1.0).displace(&Noise::perlin(1).fbm(6, 100.0, 0.5), 0.1).check() {
        Err(FieldError::BadParam { rule, value, .. }) => {
            assert_eq!((rule, value.as_str()), ("at most 1e6 at the highest octave", "1e10"));
        }
        other => panic!("{other:?}"),
    }
    // (with a lacunarity below 1 the first octave is the highest)
    match sphere(1.0).displace(&Noise::perlin(1).fbm(2, 0.01, 1.0).frequency(1e8), 1e-3).check() {
        Err(FieldError::BadParam { rule, value, .. }) => {
            assert_eq!((rule, value.as_str()), ("at most 1e6 at the highest octave", "1e8"));
        }
        other => panic!("{other:?}"),
    }
    let mut r = Pcg::new(0x5ca1e);
    // (the smallest part of each is a tenth of its scale: 1e-9 at the small end)
    for s in [1e-8f32, 1e9] {
        let shapes = [
            sphere(s),
            box3(Vec3::new(s, 0.5 * s, 0.7 * s)),
            round_box(Vec3::splat(s), 0.1 * s),
            torus(s, 0.3 * s),
            cone(30.0, s),
            capped_cone(s, 0.5 * s, 0.2 * s),
            round_cone(0.5 * s, 0.2 * s, s),
            capsule(Vec3::ZERO, Vec3::splat(s), 0.2 * s),
            ellipsoid(Vec3::new(s, 0.5 * s, 0.8 * s)),
            octahedron(s),
            pyramid(s),
            cut_sphere(s, 0.3 * s),
            heart(s),
            pentagon(s),
            hexagon(s),
            star(s, 5, 2.0),
            egg(s, 0.3 * s),
            ellipse(Vec2::new(s, 0.5 * s)),
            moon(0.5 * s, s, 0.8 * s),
            sphere(s).translate(Vec3::new(s, -s, 0.5 * s)),
        ];
        for shape in shapes {
            shape.check().unwrap_or_else(|e| panic!("{} at scale {s:e}: {e}", describe(&shape)));
            let tape = shape.compile().unwrap();
            let mut pe = PointEval::new(&tape);
            for _ in 0..200 {
                let p = r.vec3(-3.0, 3.0) * s;
                let (v, reference) = (pe.eval(p), shape.eval_reference(p));
                assert!(v.is_finite() && reference.is_finite(), "{} at {p}: {v}, {reference}", describe(&shape));
            }
        }
    }
}

#[test]
fn a_tape_costs_its_length_and_a_noise_op_the_many_it_takes() {
    // (what culling weighs: a short tape of noise is dear per sample)
    let plain = sphere(1.0).translate(Vec3::Y) | plane(Vec3::Y, 0.0);
    let t = plain.compile().unwrap();
    assert_eq!(t.cost(), t.len());
    let octaves = 4;
    let displaced = sphere(1.0).displace(&Noise::perlin(3).fbm(octaves, 2.0, 0.5), 0.05);
    let t = displaced.compile().unwrap();
    let noise_ops = t.ssa().iter().filter(|o| matches!(o.op, OpCode::Noise(_))).count();
    assert_eq!(noise_ops, octaves as usize);
    assert_eq!(t.cost(), t.len() + noise_ops * (NOISE_COST - 1));
    assert!(t.len() < 48 && t.cost() > 48, "{} ops, cost {}", t.len(), t.cost());
}

#[test]
fn the_ops_bound_holds_every_tape_and_stops_fields_past_the_limit() {
    let mut r = Pcg::new(11);
    let ops = |s: &Sdf| s.compile().unwrap_or_else(|e| panic!("{}: {e}", describe(s))).len() - 3;
    // each primitive's bound holds its tapes, and is not loose (at most twice
    // the longest tape seen, and 8)
    for p in PRIM3.iter().chain(PRIM2).chain(FRACTALS.iter()) {
        let (mut most, mut bound) = (0, 0);
        for _ in 0..40 {
            let s = (p.make)(&mut r);
            assert!(ops(&s) <= s.ops_bound(), "{}: {} ops, bound {}", p.variant, ops(&s), s.ops_bound());
            (most, bound) = (most.max(ops(&s)), bound.max(s.ops_bound()));
        }
        assert!(bound <= 2 * most + 8, "{}: bound {bound} for at most {most} ops", p.variant);
    }
    for n in [3, 4, 7, 16, 100, 1000] {
        let v: Vec<Vec2> = (0..n).map(|i| Vec2::from_angle(i as f32 / n as f32 * std::f32::consts::TAU)).collect();
        let s = polygon(v);
        assert!(ops(&s) <= s.ops_bound() && s.ops_bound() <= 2 * ops(&s), "{n}: {} {}", ops(&s), s.ops_bound());
    }
    for it in 1..=32 {
        for s in [mandelbulb(16, it), mandelbulb(2, it), menger(it.min(8))] {
            assert!(ops(&s) <= s.ops_bound() && s.ops_bound() <= 2 * ops(&s), "{it}: {} {}", ops(&s), s.ops_bound());
        }
    }
    // the sums hold random fields of every kind of node
    for _ in 0..400 {
        let s = random_field(&mut r, ANY);
        assert!(ops(&s) <= s.ops_bound(), "{}: {} ops, bound {}", describe(&s), ops(&s), s.ops_bound());
    }
    // a union of thousands of Mandelbulbs, each one node and 1300 ops, is refused
    // (at once: nothing is compiled) where it passes the limit
    let bulb = mandelbulb(16, 32);
    let copies =
        |n: usize| Sdf::union_all((0..n).map(|i| bulb.translate(Vec3::X * (3 * i) as f32)).collect::<Vec<_>>());
    let fits = MAX_TAPE_OPS / (bulb.ops_bound() + 16);
    assert_eq!(copies(fits).error(), None);
    assert!(copies(fits).ops_bound() <= MAX_TAPE_OPS);
    let e = copies(2 * fits).compile().unwrap_err();
    assert_eq!(e, FieldError::TooLong(MAX_TAPE_OPS), "{e}");
    assert!(e.to_string().starts_with(&format!("shape compiles to more than {MAX_TAPE_OPS} tape instructions")), "{e}");
}

#[test]
fn a_turn_of_a_turned_part_is_one_turn() {
    let part = box3(Vec3::new(0.5, 0.3, 0.2)).translate(Vec3::new(0.4, 0.0, 0.1));
    let mut s = part.clone();
    for _ in 0..2045 {
        s = s.rotate_y(1.0);
    }
    let once = part.rotate_y(2045.0);
    assert_eq!(s.node_count(), once.node_count());
    // its box is the part's turned once, not grown by every turn
    let grown = (s.bounds().max - once.bounds().max).abs().max((s.bounds().min - once.bounds().min).abs());
    assert!(grown.max_element() < 1e-3, "{:?} against {:?}", s.bounds(), once.bounds());
    // turns about different axes compose in the order they were given
    let xyz = part.rotate_x(30.0).rotate_y(40.0).rotate_z(50.0);
    let q = Quat::from_rotation_z(50f32.to_radians())
        * Quat::from_rotation_y(40f32.to_radians())
        * Quat::from_rotation_x(30f32.to_radians());
    let one = part.rotate_quat(q);
    let mut r = Pcg::new(3);
    for _ in 0..500 {
        let p = r.vec3(-2.0, 2.0);
        assert!((s.eval_reference(p) - once.eval_reference(p)).abs() < 2e-3, "{p}");
        assert!((xyz.eval_reference(p) - one.eval_reference(p)).abs() < 1e-5, "{p}");
    }
}

#[test]
fn a_revolved_profile_is_bounded_by_what_the_axis_reaches() {
    // a circle wholly past the axis is never reached: empty bounds, no surface
    let gone = circle(0.25).revolve(-1.0);
    let b = gone.bounds();
    assert!(b.min.cmpgt(b.max).any(), "{b:?}");
    let mut r = Pcg::new(11);
    for _ in 0..2000 {
        let p = r.in_box(Vec3::splat(-3.0), Vec3::splat(3.0));
        assert!(gone.eval_reference(p) > 0.0, "{p}");
    }
    // grown back past the axis (round), the box holds the surface again: the
    // circle's far side, 1 from the axis, under a rounding of 1.5
    let grown = circle(1.0).translate(Vec3::new(-3.0, 10.0, 0.0)).revolve(0.0).round(2.5);
    let gb = grown.bounds();
    assert!(!gb.min.cmpgt(gb.max).any(), "{gb:?}");
    for _ in 0..4000 {
        let p = r.in_box(Vec3::new(-3.0, 5.0, -3.0), Vec3::new(3.0, 15.0, 3.0));
        if grown.eval_reference(p) <= 0.0 {
            assert!(p.cmpge(gb.min).all() && p.cmple(gb.max).all(), "{p} inside the shape, outside its bounds {gb:?}");
        }
    }
    // a ring off the axis reaches out to its profile's x + offset, and stays exact
    let ring = circle(0.25).translate(Vec3::new(1.0, 0.0, 0.0)).revolve(0.5);
    assert!((ring.bounds().max.x - 1.75).abs() < 1e-6, "{:?}", ring.bounds());
    assert_eq!(ring.exactness(), Exactness::Exact);
    // a profile with an edge on the axis is a bound too (that edge is no surface in space)
    let cylinder = box2(Vec2::splat(0.5)).translate(Vec3::new(0.5, 0.0, 0.0)).revolve(0.0);
    assert_eq!(cylinder.exactness(), Exactness::Bound);
    // a profile reaching past the axis is a bound, and a true one: never above the
    // distance to its surface, sampled (radius x − 1 for the circle's x ≥ 1)
    let cut = circle(2.0).revolve(-1.0);
    assert_eq!(cut.exactness(), Exactness::Bound);
    assert!((cut.bounds().max.x - 1.0).abs() < 1e-6, "{:?}", cut.bounds());
    let mut surface = Vec::new();
    for i in 0..=400 {
        let a = (i as f32 / 400.0 - 0.5) * 2.0 * (0.5f32).acos();
        let (x, y) = (2.0 * a.cos(), 2.0 * a.sin());
        for j in 0..64 {
            let t = j as f32 / 64.0 * std::f32::consts::TAU;
            surface.push(Vec3::new((x - 1.0) * t.cos(), y, (x - 1.0) * t.sin()));
        }
    }
    for _ in 0..300 {
        let p = r.in_box(Vec3::splat(-3.0), Vec3::splat(3.0));
        let d = cut.eval_reference(p).abs();
        let nearest = surface.iter().map(|s| s.distance(p)).fold(f32::INFINITY, f32::min);
        assert!(d <= nearest + 0.03, "at {p}: field {d}, surface {nearest} away");
    }
}

#[test]
fn onion_and_elongate_are_exact_outside_only() {
    // inside, each reads less than the distance to its surface (seeded points,
    // against the analytic distance), so neither may claim exact
    let shell = sphere(1.0).onion(1.5);
    assert_eq!(shell.exactness(), Exactness::ExactOutside);
    // (the shell fills the centre: its surface is the sphere of radius 2.5)
    let at = Vec3::new(-0.446, -0.130, -0.242);
    assert!(shell.eval_reference(at) > -2.5 + at.length() + 0.5, "{}", shell.eval_reference(at));
    let long = box3(Vec3::new(0.1, 1.0, 1.0)).elongate(Vec3::new(1.0, 0.0, 0.0));
    assert_eq!(long.exactness(), Exactness::ExactOutside);
    // outside, both are the exact distance
    let mut r = Pcg::new(5);
    for _ in 0..500 {
        let p = r.in_box(Vec3::splat(-4.0), Vec3::splat(4.0));
        let shell_true = p.length() - 2.5;
        if shell_true > 0.0 {
            assert!((shell.eval_reference(p) - shell_true).abs() < 1e-4, "{p}");
        }
        let q = p.abs() - Vec3::new(1.1, 1.0, 1.0);
        let box_true = q.max(Vec3::ZERO).length() + q.max_element().min(0.0);
        if box_true > 0.0 {
            assert!((long.eval_reference(p) - box_true).abs() < 1e-4, "{p}");
        }
    }
    // an exact part still elongates to an exact capsule's outside, and a bound stays one
    assert_eq!(sphere(0.5).twist(0.5).elongate(Vec3::X).exactness(), sphere(0.5).twist(0.5).exactness());
    // an off-centre part is no longer exact outside: it is a bound (the sphere
    // lands at x = −2, and reads 1 from x = 1.5, 3 away), which it stays
    // everywhere, seeded points against the analytic distance
    let off = sphere(0.5).translate(Vec3::new(-1.0, 0.0, 0.0)).elongate(Vec3::X);
    assert_eq!(off.exactness(), Exactness::Bound);
    assert!((off.eval_reference(Vec3::new(1.5, 0.0, 0.0)) - 1.0).abs() < 1e-5);
    for _ in 0..500 {
        let p = r.in_box(Vec3::splat(-4.0), Vec3::splat(4.0));
        let d = (p - Vec3::new(-2.0, 0.0, 0.0)).length() - 0.5;
        let f = off.eval_reference(p);
        assert!(f.abs() <= d.abs() + 1e-5 && f.signum() == d.signum(), "{p}: {f} against {d}");
    }
    // (a part symmetric across the stretched axis only keeps it)
    let half = sphere(0.5).translate(Vec3::new(0.0, 0.7, 0.0));
    assert_eq!(half.elongate(Vec3::X).exactness(), Exactness::ExactOutside);
    assert_eq!(half.elongate(Vec3::Y).exactness(), Exactness::Bound);
}

/// A repeated part moved off its cell, or wider than it, is found in every
/// cell it reaches: the repetition is the nearest of all its copies (seeded
/// parts and points, against the minimum over 61 copies, tree walk and tape).
#[test]
fn a_repeated_part_off_its_cell_or_wider_than_it_is_the_union_of_its_copies() {
    let mut r = Pcg::new(11);
    for case in 0..60 {
        // two spheres along x: not mirror-symmetric, anywhere in a few cells
        let ball =
            |r: &mut Pcg| sphere(r.range(0.05, 1.0)).translate(Vec3::new(r.range(-2.5, 2.5), r.range(-0.3, 0.3), 0.0));
        let part = ball(&mut r) | ball(&mut r);
        // (a period from a sixth of the part's span, the most a point may need, up)
        let span = part.bounds().max.x - part.bounds().min.x;
        let c = r.range(0.4, 2.0).max(span / 6.0);
        let limited = case % 2 == 1;
        let n = 3.0;
        let rep = if limited {
            part.repeat_limited(Vec3::new(c, 0.0, 0.0), Vec3::new(n, 0.0, 0.0))
        } else {
            part.repeat(Vec3::new(c, 0.0, 0.0))
        };
        rep.check().unwrap_or_else(|e| panic!("case {case}: {e}"));
        let tape = rep.compile().unwrap();
        let mut ev = PointEval::new(&tape);
        let copies: Vec<f32> =
            if limited { (-3..=3).map(|k| k as f32).collect() } else { (-30..=30).map(|k| k as f32).collect() };
        for _ in 0..300 {
            let p = r.in_box(Vec3::new(-8.0, -1.5, -1.5), Vec3::new(8.0, 1.5, 1.5));
            let want = copies.iter().map(|&k| part.eval_reference(p - Vec3::X * (k * c))).fold(f32::INFINITY, f32::min);
            for (how, got) in [("tree", rep.eval_reference(p)), ("tape", ev.eval(p))] {
                assert!((got - want).abs() < 1e-4, "case {case} ({how}), period {c}, at {p}: {got} against {want}");
            }
        }
    }
    // a part reaching over more cells than a point may evaluate is refused, by name
    let wide = sphere(5.0).translate(Vec3::new(0.1, 0.0, 0.0)).repeat(Vec3::new(1.0, 0.0, 0.0));
    let e = wide.check().expect_err("a part over 10 cells").to_string();
    assert!(
        e.contains("repeat: period must be wide enough") && e.contains("1 along x, where the part spans -4.9..5.1"),
        "{e}"
    );
    // (and one of parts that do not meet is named empty, not as spanning their gap)
    let apart = sphere(1.0).translate(Vec3::X * -40.0) & sphere(1.0).translate(Vec3::X * 40.0);
    let e = apart.round(0.1).repeat(Vec3::new(3.0, 0.0, 0.0)).check().expect_err("a gap over 27 cells").to_string();
    assert!(
        e.contains("3 along x, where the part is empty (its parts do not meet) and its field changes over -38.9..38.9"),
        "{e}"
    );
    // (a convex mirror-symmetric one is nearest in its own cell, whatever its size)
    assert!(sphere(5.0).repeat(Vec3::new(1.0, 0.0, 0.0)).check().is_ok());
}

/// A part without end along the axis it repeats on: what does not change along
/// the axis (a floor) is the same in every copy, so the cells to evaluate are
/// those of the rest (balls off their cells, on the floor or blended into it),
/// and the field is the union of the copies (seeded parts and points, tree walk
/// and tape); a part that changes without end along the axis (a tilted plane,
/// a half-space along its normal, a lattice repeated again in a limited
/// repetition) has no copies to count and is refused: two copies of a tilted
/// slab read 13.5 where a slab was 0.11 away.
#[test]
fn a_part_without_end_repeats_by_what_changes_along_the_axis() {
    let mut r = Pcg::new(31);
    for case in 0..40 {
        let ball = |r: &mut Pcg| {
            sphere(r.range(0.05, 0.4)).translate(Vec3::new(r.range(-1.5, 1.5), r.range(0.0, 0.6), r.range(-1.5, 1.5)))
        };
        let floor = plane(Vec3::Y, r.range(-0.2, 0.2));
        let balls = ball(&mut r) | ball(&mut r);
        let part = if case % 2 == 0 { floor | balls } else { balls.smooth_union(&floor, r.range(0.05, 0.3)) };
        let c = Vec3::new(r.range(0.8, 2.0), 0.0, r.range(0.8, 2.0));
        let limited = case % 4 >= 2;
        let rep = if limited { part.repeat_limited(c, Vec3::new(2.0, 0.0, 2.0)) } else { part.repeat(c) };
        rep.check().unwrap_or_else(|e| panic!("case {case}: {e}"));
        let tape = rep.compile().unwrap();
        let mut ev = PointEval::new(&tape);
        let ks: Vec<f32> =
            if limited { (-2..=2).map(|k| k as f32).collect() } else { (-12..=12).map(|k| k as f32).collect() };
        for _ in 0..200 {
            let p = r.in_box(Vec3::new(-6.0, -0.5, -6.0), Vec3::new(6.0, 1.5, 6.0));
            let want = ks
                .iter()
                .flat_map(|&i| ks.iter().map(move |&k| Vec3::new(i * c.x, 0.0, k * c.z)))
                .map(|o| part.eval_reference(p - o))
                .fold(f32::INFINITY, f32::min);
            for (how, got) in [("tree", rep.eval_reference(p)), ("tape", ev.eval(p))] {
                assert!((got - want).abs() < 1e-4, "case {case} ({how}), period {c}, at {p}: {got} against {want}");
            }
        }
    }
    // a floor with a ball, turned about the up axis (a quarter turn's rounding
    // included), and parts that do not meet, grown back into a shape by a
    // rounding (their box is empty): each the union of its copies along x
    let floor_ball = plane(Vec3::Y, 1.0) | sphere(0.5).translate(Vec3::new(0.7, 0.0, 0.0));
    let lens = (sphere(0.5).translate(Vec3::new(-3.0, 0.0, 0.0)) & sphere(0.5).translate(Vec3::new(3.0, 0.0, 0.0)))
        .translate(Vec3::new(0.4, 0.0, 0.0));
    let tube_ball = cylinder(Vec2::ZERO, 0.2).rotate_z(90.0) | sphere(0.3).translate(Vec3::Z * 0.8);
    let parts = [
        // (a tube along the axis beside a ball, not turned off it)
        tube_ball.rotate_x(30.0),
        floor_ball.rotate_y(30.0),
        floor_ball.rotate_y(90.0),
        floor_ball.rotate_y(180.0),
        lens.round(3.0),
        (plane(Vec3::Y, 20.0) | lens.clone()).round(3.0),
        // a ring on a floor, revolved (wider than its cell: its neighbours count),
        // balls on a floor about the axis, and a group of balls on a floor
        (circle(0.3).translate(Vec3::new(2.0, 0.3, 0.0)) | half_plane(Vec2::Y, 0.0)).revolve(0.0),
        (sphere(0.5).translate(Vec3::new(2.0, 0.0, 0.0)) | plane(Vec3::Y, 0.0)).repeat_polar(6),
        (plane(Vec3::Y, 0.0) | sphere(0.4)).repeat_limited(Vec3::X, Vec3::X),
    ];
    for (k, part) in parts.iter().enumerate() {
        let rep = part.repeat(Vec3::new(2.0, 0.0, 0.0));
        rep.check().unwrap_or_else(|e| panic!("part {k}: {e}"));
        for _ in 0..200 {
            let p = r.in_box(Vec3::splat(-5.0), Vec3::splat(5.0));
            let want =
                (-12..=12).map(|n| part.eval_reference(p - Vec3::X * (2.0 * n as f32))).fold(f32::INFINITY, f32::min);
            let got = rep.eval_reference(p);
            assert!((got - want).abs() < 1e-4, "part {k} at {p}: {got} against {want}");
        }
    }
    let x = Vec3::new(1.0, 0.0, 0.0);
    let refused = [
        ("repeat", plane(Vec3::new(1.0, 1.0, 0.0).normalize(), 0.0).onion(0.1).repeat(x)),
        ("repeat", cylinder(Vec2::ZERO, 0.2).rotate_z(45.0).repeat(x)),
        // (a tube along x beside a ball, turned: the tube's copies differ along x)
        (
            "repeat",
            (cylinder(Vec2::ZERO, 0.2).rotate_z(90.0) | sphere(0.3).translate(Vec3::Z * 0.8))
                .rotate_y(45.0)
                .repeat(x * 3.0),
        ),
        // (a plane tilted by a hair: a real tilt, not a quarter turn's rounding)
        ("repeat", plane(Vec3::Y, 0.0).rotate_z(0.0002).repeat(x * 2e5)),
        ("repeat_limited", plane(Vec3::Y, 1.0).repeat_limited(Vec3::new(0.0, 0.2, 0.0), Vec3::Y)),
        ("repeat_limited", sphere(0.2).repeat(x).repeat_limited(x * 0.5, x)),
    ];
    for (k, (op, rep)) in refused.iter().enumerate() {
        let e = rep.check().expect_err("a part without end").to_string();
        assert!(
            e.starts_with(&format!("{op}: part must be bounded")) && e.contains("within a bounded span along"),
            "{k}: {e}"
        );
    }
    // (along an axis it does not change on, a part without end is one copy: a
    // cylinder along y stacked in y, a floor repeated across the ground)
    assert!(cylinder(Vec2::ZERO, 0.2).repeat_limited(Vec3::Y, Vec3::splat(3.0)).check().is_ok());
    assert_eq!(plane(Vec3::Y, 0.0).repeat(Vec3::new(1.0, 0.0, 1.0)).node_count(), 2);
}

/// A fractal's estimate stays an estimate through what is built on it (a cut
/// by a box, a blend, a move): renderers trace estimates whole, unpruned.
#[test]
fn an_estimate_stays_an_estimate_through_every_op() {
    let bulb = mandelbulb(8, 8);
    for s in [
        bulb.clone() & box3(Vec3::splat(2.0)),
        bulb.clone() - sphere(0.3),
        bulb.smooth_union(&sphere(0.5), 0.2),
        bulb.onion(0.01),
        bulb.translate(Vec3::X).scale(0.5),
        bulb.clone() | sphere(1.0),
    ] {
        assert_eq!(s.exactness(), Exactness::Estimate, "{s:?}");
    }
}

/// A polar repetition of a part turned off its sector, or wider than it, is
/// the nearest of all its copies (seeded parts and points, 3D and 2D, against
/// the minimum over all n copies, tree walk and tape); a part turned off its
/// sector was lost (its copy at a right angle read 1.11 where one is 0.22 away).
#[test]
fn a_polar_part_off_its_sector_or_wider_than_it_is_the_union_of_its_copies() {
    let mut r = Pcg::new(21);
    let (mut built, mut refused) = (0, 0);
    for case in 0..120 {
        let d2 = case % 3 == 2;
        let n = 2 + r.below(40) as u32;
        let ball = |r: &mut Pcg| {
            let c = Vec2::from_angle(r.range(-3.1, 3.1)) * r.range(0.3, 2.0);
            if d2 {
                circle(r.range(0.05, 0.6)).translate(c.extend(0.0))
            } else {
                sphere(r.range(0.05, 0.6)).translate(Vec3::new(c.x, r.range(-0.3, 0.3), c.y))
            }
        };
        let part = ball(&mut r) | ball(&mut r);
        let rep = part.repeat_polar(n);
        if let Err(e) = rep.check() {
            assert!(e.to_string().contains("repeat_polar: n must be small enough"), "case {case}: {e}");
            refused += 1;
            continue;
        }
        built += 1;
        let tape = rep.compile().unwrap();
        let mut ev = PointEval::new(&tape);
        let sector = std::f32::consts::TAU / n as f32;
        for _ in 0..200 {
            let p = r.in_box(Vec3::splat(-3.0), Vec3::splat(3.0));
            let p = if d2 { p.with_z(0.0) } else { p };
            let (u, v) = if d2 { (p.x, p.y) } else { (p.x, p.z) };
            let want = (0..n)
                .map(|k| {
                    let (s, c) = (k as f32 * sector).sin_cos();
                    let (u, v) = (u * c + v * s, v * c - u * s);
                    part.eval_reference(if d2 { Vec3::new(u, v, 0.0) } else { Vec3::new(u, p.y, v) })
                })
                .fold(f32::INFINITY, f32::min);
            for (how, got) in [("tree", rep.eval_reference(p)), ("tape", ev.eval(p))] {
                assert!((got - want).abs() < 2e-4, "case {case} ({how}), n {n}, 2D {d2}, at {p}: {got} against {want}");
            }
        }
    }
    assert!(built > 60 && refused > 0, "{built} built, {refused} refused");
}

/// Symmetric parts that are not convex and reach past their cell or sector (a
/// ring beside its neighbour, a pair of balls, a shell, a ball across the
/// axis) are not taken as nearest in the point's own cell: each is the union
/// of its copies (the review's counter-examples, and seeded points around them).
#[test]
fn symmetric_parts_past_their_cell_are_the_union_of_their_copies() {
    let pair = sphere(0.2).translate(Vec3::new(1.0, 0.0, 0.0)).mirror(Axes::X);
    let linear = [
        ("a ring wider than its cell", torus(0.7, 0.1).repeat(Vec3::X), torus(0.7, 0.1), 1.0, 40),
        ("a mirrored pair", pair.repeat(Vec3::X * 1.5), pair.clone(), 1.5, 40),
        ("a shell", sphere(0.7).onion(0.05).repeat(Vec3::X), sphere(0.7).onion(0.05), 1.0, 40),
        ("a limited mirrored pair", pair.repeat_limited(Vec3::X * 1.5, Vec3::X * 2.0), pair.clone(), 1.5, 2),
    ];
    let mut r = Pcg::new(77);
    for (what, rep, part, c, n) in linear {
        rep.check().unwrap();
        let tape = rep.compile().unwrap();
        let mut ev = PointEval::new(&tape);
        let mut points = vec![Vec3::new(0.3, 0.0, 0.0), Vec3::new(0.5, 0.0, 0.0)];
        points.extend((0..400).map(|_| r.in_box(Vec3::splat(-4.0), Vec3::splat(4.0))));
        for p in points {
            let want =
                (-n..=n).map(|k| part.eval_reference(p - Vec3::X * (k as f32 * c))).fold(f32::INFINITY, f32::min);
            for (how, got) in [("tree", rep.eval_reference(p)), ("tape", ev.eval(p))] {
                assert!((got - want).abs() < 1e-4, "{what} ({how}) at {p}: {got} against {want}");
            }
        }
    }
    let polar = [
        ("a ball on −x", sphere(0.3).translate(Vec3::new(-2.0, 0.0, 0.0)), 4),
        ("a ball on −x, thirds", sphere(0.3).translate(Vec3::new(-2.0, 0.0, 0.0)), 3),
        ("a bar across the axis", box3(Vec3::new(2.0, 0.1, 0.1)), 3),
        ("a ring wider than its sector", torus(0.7, 0.1).translate(Vec3::new(1.5, 0.0, 0.0)), 12),
    ];
    for (what, part, n) in polar {
        let rep = part.repeat_polar(n);
        rep.check().unwrap();
        let tape = rep.compile().unwrap();
        let mut ev = PointEval::new(&tape);
        let sector = std::f32::consts::TAU / n as f32;
        let mut points = vec![Vec3::new(2.0, 0.0, 0.0), Vec3::new(1.649, 0.0, 0.144)];
        points.extend((0..400).map(|_| r.in_box(Vec3::splat(-3.0), Vec3::splat(3.0))));
        for p in points {
            let want = (0..n)
                .map(|k| {
                    let (s, c) = (k as f32 * sector).sin_cos();
                    part.eval_reference(Vec3::new(p.x * c + p.z * s, p.y, p.z * c - p.x * s))
                })
                .fold(f32::INFINITY, f32::min);
            for (how, got) in [("tree", rep.eval_reference(p)), ("tape", ev.eval(p))] {
                assert!((got - want).abs() < 2e-4, "{what} ({how}) at {p}: {got} against {want}");
            }
        }
    }
    // a convex symmetric part is still one copy, whatever its size; a ring is not
    assert_eq!(sphere(5.0).repeat(Vec3::X).node_count(), 2);
    assert!(torus(0.7, 0.1).repeat(Vec3::X).node_count() > 2);
    // and a symmetric part that is not convex elongates to a bound
    assert_eq!(link(1.0, 0.5, 0.1).elongate(Vec3::X).exactness(), Exactness::Bound);
}

/// A polar repetition that would need too many copies a point says why: the
/// part's box reaches the axis, or how many sectors it reaches over.
#[test]
fn a_polar_repetition_of_too_many_copies_says_why() {
    let around = capsule(Vec3::ZERO, Vec3::new(2.0, 0.0, 0.3), 0.05).repeat_polar(48);
    let e = around.check().expect_err("48 copies of a part at the axis").to_string();
    assert!(e.ends_with("got 48, where a point needs every copy (the part's box reaches the axis, or the part reaches over every sector)"), "{e}");
    let wide = sphere(0.3).translate(Vec3::X).repeat_polar(1000);
    let e = wide.check().expect_err("a part over many sectors").to_string();
    assert!(e.contains("got 1000, where a point needs the copies of"), "{e}");
}

/// Turns that come to quarter turns keep the bounds the part has: a quarter
/// turn's rounding (1.2e-7 where 0 was meant) spread a box without end along
/// one axis over every axis; a 2D shape turns about z alone, its axis within
/// 1e-4 of z taken as z. The field is the turned part's, as bounded.
#[test]
fn quarter_turns_keep_the_bounds_of_parts_without_end() {
    let near = |a: Vec3, b: Vec3| (a - b).abs().max_element() < 1e-5;
    let disk = circle(1.0).translate(Vec3::new(1.0, 0.0, 0.0));
    for (k, turned) in [
        disk.rotate_euler(Vec3::new(180.0, 180.0, 0.0)),
        disk.rotate_z(180.0),
        disk.rotate(Vec3::new(0.0, 1e-5, 1.0), 180.0),
    ]
    .iter()
    .enumerate()
    {
        let b = turned.bounds();
        assert!(near(b.min.truncate().extend(0.0), Vec3::new(-2.0, -1.0, 0.0)), "{k}: {b:?}");
        assert!(near(b.max.truncate().extend(0.0), Vec3::new(0.0, 1.0, 0.0)), "{k}: {b:?}");
        for p in [Vec3::new(-1.0, 0.0, 0.0), Vec3::new(-2.5, 0.3, 0.0), Vec3::new(0.0, 2.0, 0.0)] {
            let want = (p.truncate() - Vec2::new(-1.0, 0.0)).length() - 1.0;
            assert!((turned.eval_reference(p) - want).abs() < 1e-5, "{k} at {p}");
        }
    }
    // (a real turn of a hair is kept: its sine, and its cosine beside it; a
    // thousand of them are the turn they add up to)
    let far = sphere(1.0).translate(Vec3::new(0.0, 0.0, 1e5));
    let turned = far.rotate_x(0.05);
    let centre = Quat::from_rotation_x(0.05f32.to_radians()) * Vec3::new(0.0, 0.0, 1e5);
    assert!((turned.eval_reference(centre) + 1.0).abs() < 0.02, "{}", turned.eval_reference(centre));
    let b = turned.bounds();
    assert!(centre.cmpge(b.min).all() && centre.cmple(b.max).all(), "{centre} outside {b:?}");
    // (and one beside a real turn: its sine of 3.5e-7 is not a rounding of 0)
    let hair = far.rotate_x(30.0).rotate_z(0.00002);
    let centre = Quat::from_rotation_z(0.00002f32.to_radians())
        * Quat::from_rotation_x(30f32.to_radians())
        * Vec3::new(0.0, 0.0, 1e5);
    assert!((hair.eval_reference(centre) + 1.0).abs() < 0.02, "{}", hair.eval_reference(centre));
    let mut many = sphere(1.0).translate(Vec3::new(0.0, 1000.0, 0.0));
    for _ in 0..1000 {
        many = many.rotate_z(0.00002);
    }
    let centre = Quat::from_rotation_z(0.02f32.to_radians()) * Vec3::new(0.0, 1000.0, 0.0);
    assert!((many.eval_reference(centre) + 1.0).abs() < 0.01, "{}", many.eval_reference(centre));
    // (turns of turns, and Euler turns, whose products leave 1.2e-7 where 0
    // was meant beside real sines: a tube keeps its bounds across its axis)
    let tube = cylinder(Vec2::ZERO, 0.5);
    for (k, (turned, y)) in [
        (tube.rotate_z(90.0).rotate_x(30.0), 0.5 * (30f32.to_radians().cos() + 30f32.to_radians().sin())),
        (tube.rotate_x(90.0).rotate_y(30.0), 0.5),
        (tube.rotate_euler(Vec3::new(30.0, 0.0, 90.0)), 0.5),
    ]
    .iter()
    .enumerate()
    {
        let b = turned.bounds();
        assert!((b.max.y - y).abs() < 1e-4 && (b.min.y + y).abs() < 1e-4, "{k}: {b:?}");
    }
    for turned in [cylinder(Vec2::ZERO, 0.5).rotate_x(180.0), cylinder(Vec2::ZERO, 0.5).rotate(Vec3::X, 360.0)] {
        let b = turned.bounds();
        assert!(near(Vec3::new(b.min.x, 0.0, b.min.z), Vec3::new(-0.5, 0.0, -0.5)), "{b:?}");
        assert!(near(Vec3::new(b.max.x, 0.0, b.max.z), Vec3::new(0.5, 0.0, 0.5)), "{b:?}");
        assert!((turned.eval_reference(Vec3::new(2.0, 7.0, 0.0)) - 1.5).abs() < 1e-6);
    }
}

/// What a view is fitted to: the finite extent per axis, a ground line's
/// height beside circles whose union has no bounds, a plane's edge across its
/// normal, and nothing where nothing is finite.
#[test]
fn the_finite_span_of_a_union_with_a_ground_holds_its_shapes_and_the_ground() {
    let scene = circle(1.0).translate(Vec3::new(5.0, 5.0, 0.0)) | half_plane(Vec2::Y, -0.5);
    assert_eq!(scene.finite_span(0), Some((4.0, 6.0)));
    assert_eq!(scene.finite_span(1), Some((0.5, 6.0)));
    assert_eq!(half_plane(Vec2::new(0.0, -2.0), 3.0).finite_span(1), Some((3.0, 3.0)));
    assert_eq!(half_plane(Vec2::Y, 0.0).finite_span(0), None);
    assert_eq!(half_plane(Vec2::new(1.0, 1.0), 0.0).finite_span(0), None);
    let floor = plane(Vec3::Y, 1.0) | sphere(0.5).tag(2);
    assert_eq!(floor.finite_span(1), Some((-1.0, 0.5)));
    assert_eq!(floor.finite_span(0), Some((-0.5, 0.5)));
}

/// A rounding or shell of a part whose field underestimates outside (a
/// fractal's estimate, a bound) stays in its box: every seeded point the
/// field puts inside lies in the bounds (a triangular prism's max of planes,
/// rounded by 0.5, reached 0.44 past them; a rounded Mandelbulb's estimate
/// too; a lens of spheres that do not meet, turned, 0.69).
/// Two unit spheres that do not meet: their intersection is empty until rounded.
fn lens() -> Sdf {
    sphere(1.0) & sphere(1.0).translate(Vec3::new(3.0, 3.0, 0.0))
}

#[test]
fn a_rounded_or_shelled_part_stays_in_its_box() {
    let mut r = Pcg::new(0xb0c5);
    let parts = [
        tri_prism(Vec2::new(1.0, 1.0)).round(0.5),
        tri_prism(Vec2::new(1.0, 1.0)).onion(0.5),
        tri_prism(Vec2::new(1.0, 0.5)).rotate_x(90.0).round(0.3),
        mandelbulb(8, 4).round(0.5),
        menger(2).round(0.4),
        ellipsoid(Vec3::new(1.0, 0.3, 0.6)).round(0.5),
        sphere(0.5).smooth_union(&sphere(0.5).translate(Vec3::X), 0.4).round(0.3),
        // (parts that do not meet, turned, then rounded back into a lens)
        (sphere(1.0) & sphere(1.0).translate(Vec3::new(3.0, 3.0, 0.0))).rotate_z(45.0).round(2.0),
        (sphere(1.0) & sphere(1.0).translate(Vec3::new(3.0, 3.0, 0.0)))
            .rotate(Vec3::new(1.0, 2.0, 0.5), 70.0)
            .round(1.5),
        // (and through what lies between: a rounding, a scale, a union, a cut)
        lens().round(0.5).rotate_z(45.0).round(1.5),
        lens().round(1.2).rotate_z(45.0).round(0.8),
        lens().scale(1.0).rotate_z(45.0).round(2.0),
        (lens() | lens().translate(Vec3::Z * 0.1)).rotate_z(45.0).round(2.0),
        (lens() - sphere(0.1)).rotate_z(45.0).round(2.0),
        lens().elongate(Vec3::new(0.2, 0.0, 0.1)).rotate_z(45.0).round(2.0),
        // (a turn within a turn, a material between them; a mirror, a
        // displacement and a limited repetition between the lens and the turn)
        lens().rotate_z(10.0).tag(1).rotate_z(35.0).round(2.0),
        lens().mirror(Axes::Z).rotate(Vec3::new(1.0, 2.0, 0.5), 70.0).round(2.0),
        lens().displace(&Noise::perlin(1), 1e-4).rotate(Vec3::new(1.0, 2.0, 0.5), 70.0).round(2.0),
        lens().repeat_limited(Vec3::new(8.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0)).rotate_z(45.0).round(2.0),
        // (a stretch within, of a rounded lens: its rounding grows with the stretch)
        lens().round(0.5).scale_xyz(Vec3::new(1.0, 1.0, 1.00001)).rotate(Vec3::new(1.0, 2.0, 0.5), 70.0).round(2.0),
        lens().round(1.5).scale_xyz(Vec3::new(2.0, 0.5, 1.0)).rotate_z(30.0).round(1.0),
    ];
    for (k, s) in parts.iter().enumerate() {
        let b = s.bounds();
        let (lo, hi) = (b.min - (b.max - b.min) * 0.5, b.max + (b.max - b.min) * 0.5);
        for _ in 0..20_000 {
            let p = r.in_box(lo, hi);
            if s.eval_reference(p) <= 0.0 {
                assert!(p.cmpge(b.min).all() && p.cmple(b.max).all(), "part {k}: {p} inside, outside {b:?}");
            }
        }
    }
}

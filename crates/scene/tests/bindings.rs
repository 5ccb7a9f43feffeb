//! The language's bindings against the library and against geometry.
//!
//! `docs.rs` runs every documented example and checks the type it returns; this
//! file checks values. The bindings read their arguments by position, so a swap
//! (`k` for the other shape's radius, `smooth_intersect` wired to
//! `smooth_subtract`) would still type-check. Two kinds of check catch it:
//!
//! - each operation that has no value test elsewhere, written in the language
//!   and in Rust on `sdfray_field`, agrees at seeded points (asymmetric
//!   arguments, so a swap shows);
//! - identities that take a different path through the code: Euler angles equal
//!   the three rotations in turn, a quaternion equals its axis-angle rotation,
//!   an elongated sphere is a capsule, the egg passes through its landmarks, and
//!   `xor` is negative exactly where one of the two shapes is.

use glam::{Quat, Vec2, Vec3};
use sdfray_field::{self as f, Sdf};
use sdfray_scene::{Content, Options, load_str};

/// The field a script builds (a 3D scene's or a 2D figure's).
fn field(src: &str) -> Sdf {
    match load_str("t.rhai", src, &Options::default()).unwrap_or_else(|e| panic!("{src}: {e}")).content {
        Content::Scene(s) => s.field,
        Content::Figure(fig) => fig.field,
    }
}

/// Seeded points in the cube [-2, 2]³ (xorshift64*, fixed seed).
fn points(n: usize) -> Vec<Vec3> {
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        (s.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32 / (1u64 << 24) as f32 * 4.0 - 2.0
    };
    (0..n).map(|_| Vec3::new(next(), next(), next())).collect()
}

/// `a` and `b` agree at every seeded point, within `tol`.
fn same(what: &str, a: &Sdf, b: &Sdf, tol: f32) {
    for p in points(400) {
        let (x, y) = (a.eval_reference(p), b.eval_reference(p));
        assert!((x - y).abs() <= tol, "{what}: {x} against {y} at {p}");
    }
}

/// The operations with no value test elsewhere, in the language and in Rust.
#[test]
fn each_binding_is_the_library_call_with_its_arguments_in_order() {
    let bx = f::box3(Vec3::new(1.0, 0.6, 0.3));
    let ball = f::sphere(0.9).translate(Vec3::new(0.4, 0.2, 0.0));
    // the blends of two shapes, each with its radius
    type Blend = fn(&Sdf, &Sdf, f32) -> Sdf;
    let blends: [(&str, f32, Blend); 6] = [
        ("smooth_intersect", 0.3, Sdf::smooth_intersect),
        ("smooth_subtract", 0.3, Sdf::smooth_subtract),
        ("chamfer_intersect", 0.2, Sdf::chamfer_intersect),
        ("chamfer_subtract", 0.2, Sdf::chamfer_subtract),
        ("round_intersect", 0.2, Sdf::round_intersect),
        ("round_subtract", 0.2, Sdf::round_subtract),
    ];
    let mut cases: Vec<(String, Sdf)> = blends
        .iter()
        .map(|(op, k, f)| {
            (format!("box3([1.0, 0.6, 0.3]).{op}(sphere(0.9).translate(0.4, 0.2, 0.0), {k:?})"), f(&bx, &ball, *k))
        })
        .collect();
    let more: Vec<(&str, Sdf)> = vec![
        ("box3([1.0, 0.6, 0.3]).xor(sphere(0.9).translate(0.4, 0.2, 0.0))", bx.xor(&ball)),
        ("box3([1.0, 0.6, 0.3]).rotate_euler([30.0, 45.0, 10.0])", bx.rotate_euler(Vec3::new(30.0, 45.0, 10.0))),
        (
            "box3([1.0, 0.6, 0.3]).rotate_quat(0.1, 0.383, 0.2, 0.9)",
            bx.rotate_quat(Quat::from_xyzw(0.1, 0.383, 0.2, 0.9).normalize()),
        ),
        ("box3([1.0, 0.6, 0.3]).elongate([0.5, 0.2, 0.0])", bx.elongate(Vec3::new(0.5, 0.2, 0.0))),
        ("box3([1.5, 0.2, 0.5]).bend(0.4)", f::box3(Vec3::new(1.5, 0.2, 0.5)).bend(0.4)),
        ("egg(0.8, 0.1)", f::egg(0.8, 0.1)),
        ("capped_cone(1.0, 0.8, 0.3)", f::capped_cone(1.0, 0.8, 0.3)),
        ("round_cone(0.5, 0.2, 1.2)", f::round_cone(0.5, 0.2, 1.2)),
        ("rounded_cylinder(0.5, 0.1, 0.8)", f::rounded_cylinder(0.5, 0.1, 0.8)),
        ("cut_hollow_sphere(1.0, 0.3, 0.05)", f::cut_hollow_sphere(1.0, 0.3, 0.05)),
        ("capped_torus(120.0, 1.0, 0.2)", f::capped_torus(120.0, 1.0, 0.2)),
        ("link(0.3, 0.5, 0.12)", f::link(0.3, 0.5, 0.12)),
        ("moon(0.4, 1.0, 0.8)", f::moon(0.4, 1.0, 0.8)),
        ("uneven_capsule(0.5, 0.2, 1.2)", f::uneven_capsule(0.5, 0.2, 1.2)),
        ("trapezoid(1.0, 0.5, 0.6)", f::trapezoid(1.0, 0.5, 0.6)),
        ("parallelogram(1.0, 0.5, 0.3)", f::parallelogram(1.0, 0.5, 0.3)),
        ("ring(150.0, 1.0, 0.2)", f::ring(150.0, 1.0, 0.2)),
        (
            "oriented_box2([-1.0, 0.0], [1.0, 0.5], 0.3)",
            f::oriented_box2(Vec2::new(-1.0, 0.0), Vec2::new(1.0, 0.5), 0.3),
        ),
        (
            "sphere(0.4).repeat_limited([1.0, 0.0, 0.7], [2.0, 0.0, 1.0])",
            f::sphere(0.4).repeat_limited(Vec3::new(1.0, 0.0, 0.7), Vec3::new(2.0, 0.0, 1.0)),
        ),
    ];
    cases.extend(more.into_iter().map(|(src, rust)| (src.to_string(), rust)));
    for (src, rust) in &cases {
        same(src, &field(src), rust, 1e-6);
    }
}

#[test]
fn rotations_agree_with_each_other() {
    let b = "box3([1.0, 0.6, 0.3])";
    // Euler angles: about x, then y, then z
    same(
        "rotate_euler",
        &field(&format!("{b}.rotate_euler([30.0, 45.0, 10.0])")),
        &field(&format!("{b}.rotate_x(30.0).rotate_y(45.0).rotate_z(10.0)")),
        1e-5,
    );
    // a quaternion (normalized on use) is its axis-angle rotation
    let (s, c) = (20f32.to_radians().sin(), 20f32.to_radians().cos());
    same(
        "rotate_quat",
        &field(&format!("{b}.rotate_quat(0.0, {}, 0.0, {})", 3.0 * s, 3.0 * c)),
        &field(&format!("{b}.rotate_y(40.0)")),
        1e-5,
    );
    same("rotate", &field(&format!("{b}.rotate([0.0, 0.0, 2.0], 25.0)")), &field(&format!("{b}.rotate_z(25.0)")), 1e-5);
}

#[test]
fn an_elongated_sphere_is_a_capsule() {
    same(
        "elongate",
        &field("sphere(0.5).elongate([1.0, 0.0, 0.0])"),
        &field("capsule([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], 0.5)"),
        1e-5,
    );
}

#[test]
fn the_egg_passes_through_its_landmarks() {
    // bottom radius ra about the origin; the top cap of radius rb at √3·(ra − rb)
    let (ra, rb) = (0.8f32, 0.1f32);
    let egg = field(&format!("egg({ra}, {rb})"));
    let top = 3f32.sqrt() * (ra - rb) + rb;
    for p in [Vec2::new(0.0, -ra), Vec2::new(ra, 0.0), Vec2::new(-ra, 0.0), Vec2::new(0.0, top)] {
        let d = egg.eval_reference(p.extend(0.0));
        assert!(d.abs() < 1e-5, "egg({ra}, {rb}) at {p}: {d}");
    }
    assert!((egg.eval_reference(Vec3::ZERO) + ra).abs() < 1e-5, "the centre is ra deep");
}

#[test]
fn xor_is_inside_exactly_one_shape() {
    let (a, b) = (field("sphere(1.0)"), field("box3([0.7, 0.7, 0.7]).translate(0.8, 0.0, 0.0)"));
    let x = field("sphere(1.0).xor(box3([0.7, 0.7, 0.7]).translate(0.8, 0.0, 0.0))");
    let mut seen = [0usize; 3];
    for p in points(2000) {
        let (da, db, dx) = (a.eval_reference(p), b.eval_reference(p), x.eval_reference(p));
        if da.abs() < 1e-3 || db.abs() < 1e-3 {
            continue; // on a surface the sign is a tie
        }
        let inside = usize::from(da < 0.0) + usize::from(db < 0.0);
        seen[inside] += 1;
        assert_eq!(dx < 0.0, inside == 1, "xor at {p}: {dx} (inside {inside} of the two)");
    }
    // the seeded points reach all three regions
    assert!(seen.iter().all(|&n| n > 10), "{seen:?}");
}

//! # sdfray-field
//!
//! Signed distance fields as data: 2D and 3D primitives, CSG and smooth
//! combinations, domain transforms and noise ([`Sdf`]); a compiler from the
//! field graph to a flat, register-allocated [`Tape`]; and evaluators that run the
//! tape at one point ([`PointEval`]), over many points with SIMD ([`BatchEval`]),
//! and over boxes ([`IntervalEval`]), plus finite-difference [`gradient`]s.
//!
//! Rejected: a JIT, as Fidget has (a code generator per platform and a compile per
//! pruned tape, where this interpreter over 256-point blocks runs within 1.6× of a
//! hand-written loop on the showcase: BENCHMARKS.md), and evaluating the graph
//! itself per sample (a dispatch and a pointer chase per node, and no pruning).
//!
//! Build once, evaluate millions of times:
//!
//! ```
//! use sdfray_field::{sphere, box3, plane, BatchEval, PointEval, GradientMethod, normal};
//! use glam::Vec3;
//!
//! let ball = sphere(1.0).translate(Vec3::new(0.0, 1.0, 0.0));
//! let cube = box3(Vec3::splat(0.5)).rotate_y(45.0).translate(Vec3::new(1.5, 0.5, 0.0));
//! let scene = ball.smooth_union(&cube, 0.3) | plane(Vec3::Y, 0.0);
//! scene.check().unwrap();
//! assert!(scene.lipschitz() <= 1.0);
//!
//! let tape = scene.compile().unwrap();
//! let mut one = PointEval::new(&tape);
//! assert!((one.eval(Vec3::new(0.0, 3.0, 0.0)) - 1.0).abs() < 1e-5);
//!
//! // many points at once, structure of arrays
//! let xs = [0.0, 5.0];
//! let ys = [3.0, 2.0];
//! let zs = [0.0, 0.0];
//! let mut out = [0.0; 2];
//! BatchEval::new(&tape).eval(&xs, &ys, &zs, &mut out);
//! assert!((out[0] - 1.0).abs() < 1e-5 && (out[1] - 2.0).abs() < 1e-5);
//!
//! // the normal from the field's gradient
//! let n = normal(&mut one, Vec3::new(0.0, 2.0, 0.0), GradientMethod::Tetrahedron, 1e-3);
//! assert!((n - Vec3::Y).length() < 1e-3);
//!
//! // bad parameters are typed errors, never panics
//! assert!(sphere(-1.0).compile().is_err());
//! ```

mod aabb;
mod batch;
mod builder;
mod error;
mod fractal;
mod gradient;
mod interval;
mod lower;
pub mod math;
mod multiversion;
pub mod noise;
mod noise_field;
pub mod num;
mod point;
mod prim2;
mod prim3;
mod sdf;
mod tape;

pub use aabb::Aabb;
pub use batch::{BatchEval, LANES, SimdLevel, detected_simd_level, simd_level};
pub use error::{FieldError, INF_NOTE, MAX_PARAM, MIN_SIZE, num as readable, nums as readable_all};
pub use fractal::{Fractal, mandelbulb, menger};
pub use gradient::{GradientMethod, gradient, normal};
pub use interval::{Interval, IntervalEval};
pub use lower::{MAX_WEIGHTS, MaterialTape, smooth_min};
pub use noise::NoiseKind;
pub use noise_field::{Noise, NoiseBasis, OCTAVES};
pub use point::PointEval;
pub use prim2::*;
pub use prim3::*;
pub use sdf::{
    Axes, CombineOp, Dim, Exactness, FLAT_UNION, MAX_CELL_COPIES, MAX_DEPTH, MAX_LIPSCHITZ, MAX_NODES,
    MAX_POLAR_COPIES, MAX_TAPE_OPS, POLAR_COPIES, STEEP_PART, Sdf,
};
pub use tape::{Choice, Tape};
/// The tape's instructions, for the workspace's own passes over them (pruning,
/// register allocation, tests): not a stable interface.
#[doc(hidden)]
pub use tape::{INPUT_REGS, Instr, NOISE_COST, OpCode, SsaOp};

/// The vector types of every signature here (`Vec2`, `Vec3`, `Quat`), so that a
/// user's glam is this one's.
pub use glam;

/// The README's Rust code, compiled and run as doctests (so it cannot go stale).
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeDoctests;

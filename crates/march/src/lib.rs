//! # sdfray-march
//!
//! Ray marching over signed distance fields: the article's loop, `p ← p + d(p)·r̂`,
//! with its three stop conditions (hit below ε, miss past the maximum distance,
//! miss out of steps). Three methods ([`Method`]): the naive fixed step, sphere
//! tracing, and over-relaxed sphere tracing with its fallback. The sphere
//! tracers divide every step by the field's Lipschitz bound, so deformed fields
//! never overshoot (the fixed step, the naive baseline, ignores it).
//!
//! Rejected: one marcher for every use (the figures need every sample recorded, the
//! renderer needs lanes and no records): one rule, `RayState`, and two marchers
//! that follow it, tested against each other.
//!
//! ```
//! use sdfray_field::{sphere, PointEval};
//! use sdfray_march::{march, MarchSettings, Outcome, Ray, Sample};
//! use glam::Vec3;
//!
//! let tape = sphere(1.0).compile().unwrap();
//! let mut eval = PointEval::new(&tape);
//! let ray = Ray::new(Vec3::new(0.0, 0.0, -4.0), Vec3::Z);
//! let mut samples: Vec<Sample<Vec3>> = Vec::new();
//! let trace = march(&mut |p| eval.eval(p), 1.0, &ray, &MarchSettings::default(), &mut samples);
//! assert_eq!(trace.outcome, Outcome::Hit);
//! assert!((trace.t - 3.0).abs() < 1e-3);
//! assert_eq!(samples.len() as u32, trace.steps);
//! ```

#[macro_use]
mod lanes;
mod packet;
mod scalar;
mod settings;
mod shadow;
mod state;
mod trace;

pub use packet::{End, PacketMarcher};
pub use scalar::{Point, Ray, march};
pub use sdfray_field::{GradientMethod, gradient, normal};
pub use settings::{MAX_STEPS_LIMIT, MarchSettings, Method, SettingsError};
pub use shadow::{Pause, Penumbra, ShadowRay, ShadowSettings, ShadowState, march_shadows};
pub use state::{RayState, Step};
pub use trace::{Outcome, Recorder, Sample, Trace};

/// The vector types of every signature here ([`sdfray_field::glam`]).
pub use sdfray_field::glam;

//! # sdfray-figures
//!
//! The ray-marching article's 2D figures, as data and as SVG: a recorded 2D
//! march ([`trace`]: every sample, its distance, its safe ring, the stop
//! reason), the gradient probe ([`probe`]: four samples, the gradient, the
//! normal), the field on a grid with iso-lines ([`FieldGrid`]), and six
//! figures drawn from them ([`render`]). The library returns data and SVG
//! strings and never touches files; the CLI writes them and rasterizes with
//! resvg. Every function takes any 2D [`Sdf`](sdfray_field::Sdf) (checked once
//! as a [`Field2`]), so the figures work for any scene, not just the article's. Rejected: drawing the
//! figures in the CLI crate (the explorer could not reuse them) and raster
//! output from the library (SVG stays sharp, small and checkable element by
//! element; rasterizing is one resvg call in the binary).
//!
//! ```
//! use sdfray_figures::{Field2, FigureKind, FigureOptions, Ray2, render, trace};
//! use sdfray_field::circle;
//! use sdfray_march::{MarchSettings, Outcome};
//! use glam::Vec2;
//!
//! // the data: sphere tracing a unit circle from (-3, 0.3)
//! let field = Field2::new(&circle(1.0)).unwrap();
//! let ray = Ray2::new(Vec2::new(-3.0, 0.3), Vec2::X);
//! let t = trace(&field, &ray, &MarchSettings::default()).unwrap();
//! assert_eq!(t.outcome, Outcome::Hit);
//! assert_eq!(t.samples[0].radius, t.samples[0].distance); // the ring is d(p)
//!
//! // the figure: the article's first one, for that circle
//! let opts = FigureOptions { scene: Some(circle(1.0)), ..Default::default() };
//! let svg = render(FigureKind::Stepping, &opts).unwrap();
//! assert!(svg.starts_with("<svg") && svg.contains("class=\"ring\""));
//! ```

mod draw;
mod error;
mod field2;
mod figure;
mod grid;
mod probe;
pub mod scenes;
pub mod svg;
mod trace;

pub use draw::{FieldInfo, nice_step};
pub use error::FigureError;
pub use field2::Field2;
pub use figure::{
    FigureKind, FigureOptions, MAX_COORD, MAX_RAYS, MAX_SAMPLES, MAX_SIZE, MAX_STEPS, MIN_SIZE, MIN_VIEW,
    MIN_VIEW_SHARE, check, narrowest_view, render, render_while, shapes_extent, view_rule, widened,
};
pub use grid::{FieldGrid, Rect, simplify_loop};
pub use probe::{Probe, ProbeSample, probe, project_to_surface};
pub use trace::{
    Ray2, Trace2, TraceSample, fan, method_name, skipped_surfaces, surface_entry, touch_points, trace,
    trace_with_lipschitz,
};

/// The crates whose types this one's signatures take (a figure's `Sdf`, a
/// trace's `MarchSettings` and `Outcome`) and their vectors, so that one
/// dependency on this crate reaches them.
pub use sdfray_field::{self as field, glam};
pub use sdfray_march as march;

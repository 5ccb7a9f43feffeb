//! [`Frame`]: a rendered image with its AOVs and statistics.
//!
//! Rejected: an image crate's buffer type (a dependency in the renderer's core for
//! what is a `Vec` of linear floats per channel).

use glam::Vec3;

/// What the image shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Mode {
    /// Full shading (linear radiance, tone mapped on output).
    #[default]
    Shaded,
    /// Primary-ray depth, near bright, far dark.
    Depth,
    /// World-space normals as colour (`n·½ + ½`).
    Normals,
    /// Steps per primary ray as a heatmap, on a log scale of the step limit.
    Steps,
}

/// Counters of one render.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Primary rays traced.
    pub rays: u64,
    /// Primary rays that hit.
    pub hits: u64,
    /// Primary rays that ran out of steps before they hit or left the range
    /// (grazing rays, steep fields): misses that may hide a surface.
    pub out_of_steps: u64,
    /// Of those, the rays that ran out in the nearer [`NEAR_RANGE`] of the
    /// range: holes a surface may fill, where the rest are mostly rays grazing
    /// a floor toward the horizon.
    pub out_of_steps_near: u64,
    /// Sum of primary-ray steps.
    pub steps: u64,
    /// Most steps of one primary ray.
    pub max_steps: u32,
    /// Secondary rays (shadow and reflection).
    pub secondary_rays: u64,
    /// All field evaluations (marching, normals, AO, shadows, materials).
    pub evals: u64,
    /// Wall-clock seconds.
    pub seconds: f64,
}

/// The share of the range within which a ray that runs out of steps counts as
/// near ([`Stats::out_of_steps_near`]): on the `sphere` scene 26 of its 6 700
/// such rays (the floor's, creeping toward the horizon) ran out within it, on a
/// displaced terrain with ridges a third of them.
pub const NEAR_RANGE: f32 = 0.4;

impl Stats {
    /// Mean steps per primary ray.
    pub fn mean_steps(&self) -> f64 {
        if self.rays == 0 { 0.0 } else { self.steps as f64 / self.rays as f64 }
    }

    /// Field evaluations per pixel.
    pub fn evals_per_pixel(&self) -> f64 {
        let px = self.width as f64 * self.height as f64;
        if px == 0.0 { 0.0 } else { self.evals as f64 / px }
    }

    /// Primary rays per second, in millions.
    pub fn mrays_per_s(&self) -> f64 {
        if self.seconds <= 0.0 { 0.0 } else { self.rays as f64 / self.seconds / 1e6 }
    }

    pub(crate) fn add(&mut self, o: &Stats) {
        self.rays += o.rays;
        self.hits += o.hits;
        self.out_of_steps += o.out_of_steps;
        self.out_of_steps_near += o.out_of_steps_near;
        self.steps += o.steps;
        self.max_steps = self.max_steps.max(o.max_steps);
        self.secondary_rays += o.secondary_rays;
        self.evals += o.evals;
    }
}

/// The largest material tag the material AOV holds exactly (2^24: it is a
/// 32-bit float channel, as compositors read material ids).
pub const MAX_EXACT_TAG: u32 = 1 << 24;

/// A rendered image and its per-pixel AOVs (row-major, top row first).
#[derive(Clone, Debug)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// What `color` holds.
    pub mode: Mode,
    /// Linear radiance for [`Mode::Shaded`]; display colour for the other modes.
    pub color: Vec<Vec3>,
    /// t of the pixel-centre ray (+∞ on a miss); empty unless the render asked
    /// for AOVs (`RenderOptions::aovs`), as are the three below.
    pub depth: Vec<f32>,
    /// World-space normal at the centre ray's hit (0 on a miss).
    pub normal: Vec<Vec3>,
    /// Steps of the centre ray's primary march.
    pub steps: Vec<u32>,
    /// Dominant material tag at the centre ray's hit (−1 on a miss), as a float
    /// for the EXR channel: exact up to [`MAX_EXACT_TAG`], tags above that may
    /// round (scene scripts take no tag above it).
    pub material: Vec<f32>,
    /// Counters.
    pub stats: Stats,
}

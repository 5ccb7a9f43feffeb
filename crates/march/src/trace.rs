//! What a march reports: its [`Outcome`], a [`Trace`] summary, and the optional
//! per-sample record used by figures and debugging.
//!
//! Rejected: recording every sample always (figures need them, renders must not pay
//! for them): the recorder is a parameter, and `()` records nothing at no cost.

/// How a march ended: exactly one of the article's three stop conditions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Outcome {
    /// The safe distance fell below the hit epsilon.
    Hit,
    /// The travelled distance exceeded the maximum.
    MissMaxDistance,
    /// The step budget ran out.
    MissMaxSteps,
}

impl Outcome {
    /// Whether the ray hit a surface.
    #[inline]
    pub fn is_hit(self) -> bool {
        self == Outcome::Hit
    }

    /// A stable lowercase name (`hit`, `miss-max-distance`, `miss-max-steps`).
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Hit => "hit",
            Outcome::MissMaxDistance => "miss-max-distance",
            Outcome::MissMaxSteps => "miss-max-steps",
        }
    }
}

/// The summary of one march.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trace {
    /// How it ended.
    pub outcome: Outcome,
    /// Where along the ray the march ended: the hit's sample for a hit; for a
    /// miss, one step past the last sample (never sampled, and past
    /// `max_distance` for a ray that left it; [`Trace::distance`] is the field at
    /// the last sample).
    pub t: f32,
    /// Steps taken (samples evaluated by the marcher).
    pub steps: u32,
    /// Field evaluations spent.
    pub evals: u32,
    /// The field value at the last sample.
    pub distance: f32,
}

impl Trace {
    /// A trace that has not started (used to initialize buffers).
    pub const EMPTY: Trace =
        Trace { outcome: Outcome::MissMaxSteps, t: 0.0, steps: 0, evals: 0, distance: f32::INFINITY };
}

/// One sample of a march: where the field was evaluated and what it said.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<P> {
    /// Distance along the ray.
    pub t: f32,
    /// The sample point.
    pub point: P,
    /// The field value there (the radius of the safe ring, times L).
    pub distance: f32,
    /// The step taken from here (0 for the last sample; negative where the
    /// over-relaxed march steps back, its fallback).
    pub step: f32,
}

/// Receives every sample of a march.
pub trait Recorder<P> {
    /// Called once per sample, in order.
    fn record(&mut self, s: Sample<P>);
}

/// Records nothing (the fast path).
impl<P> Recorder<P> for () {
    #[inline(always)]
    fn record(&mut self, _: Sample<P>) {}
}

/// Keeps every sample.
impl<P> Recorder<P> for Vec<Sample<P>> {
    fn record(&mut self, s: Sample<P>) {
        self.push(s);
    }
}

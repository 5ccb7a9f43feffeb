//! [`MarchSettings`]: the knobs of a march, and the [`Method`] that chooses steps.
//!
//! The three stop conditions of the article live here: `hit_epsilon` (precision),
//! `max_distance` (bounds the work of rays that miss) and `max_steps` (protects
//! against pathological fields). One struct for all marchers instead of a
//! parameter list per function, so a setting added later reaches every caller.

/// How the marcher chooses each step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// The naive baseline: always advance by `step`, whatever the field says.
    Fixed {
        /// The step length.
        step: f32,
    },
    /// Sphere tracing (Hart 1996): advance by the safe distance `d / L`.
    Sphere,
    /// Over-relaxed sphere tracing (Keinert et al. 2014): advance by `ω·d/L`
    /// while consecutive safe spheres overlap; when they stop overlapping, step
    /// back to the last safe point and continue with plain sphere tracing, and
    /// relax again once the field grows (the ray is back in open space).
    Relaxed {
        /// The relaxation factor ω in [1, 2).
        omega: f32,
    },
}

impl Method {
    /// The relaxation factor a relaxed march takes when none is given (the
    /// scene language's and the command line's default).
    pub const DEFAULT_OMEGA: f32 = 1.6;
    /// The step length a fixed march takes when none is given.
    pub const DEFAULT_STEP: f32 = 0.05;
}

/// Settings shared by every marcher.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarchSettings {
    /// A hit when the safe distance falls below this.
    pub hit_epsilon: f32,
    /// A miss when the travelled distance exceeds this.
    pub max_distance: f32,
    /// A miss when this many steps were taken.
    pub max_steps: u32,
    /// The stepping method.
    pub method: Method,
    /// Extra safety factor on every step (1 = none; below 1 is more careful).
    pub step_scale: f32,
}

impl Default for MarchSettings {
    fn default() -> Self {
        MarchSettings {
            hit_epsilon: 1e-3,
            max_distance: 100.0,
            max_steps: 256,
            method: Method::Sphere,
            step_scale: 1.0,
        }
    }
}

/// Why settings are unusable.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SettingsError(pub String);

impl std::fmt::Display for SettingsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SettingsError {}

/// The most steps a march may take (bounds every loop over user input).
pub const MAX_STEPS_LIMIT: u32 = 1_000_000;

impl MarchSettings {
    /// Check every setting: positive finite epsilon and distance, 1 to
    /// [`MAX_STEPS_LIMIT`] steps, ω in [1, 2), a positive fixed step.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let bad = |m: String| Err(SettingsError(m));
        if !(self.hit_epsilon.is_finite() && self.hit_epsilon > 0.0) {
            return bad(format!("hit epsilon must be positive and finite, got {}", self.hit_epsilon));
        }
        if !(self.max_distance.is_finite() && self.max_distance > 0.0) {
            return bad(format!("max distance must be positive and finite, got {}", self.max_distance));
        }
        if self.max_steps == 0 || self.max_steps > MAX_STEPS_LIMIT {
            return bad(format!("max steps must be between 1 and {MAX_STEPS_LIMIT}, got {}", self.max_steps));
        }
        if !(self.step_scale.is_finite() && self.step_scale > 0.0 && self.step_scale <= 1.0) {
            return bad(format!("step scale must be in (0, 1], got {}", self.step_scale));
        }
        match self.method {
            Method::Fixed { step } if !(step.is_finite() && step > 0.0) => {
                bad(format!("fixed step must be positive and finite, got {step}"))
            }
            Method::Relaxed { omega } if !(omega.is_finite() && (1.0..2.0).contains(&omega)) => {
                bad(format!("relaxation omega must be in [1, 2), got {omega}"))
            }
            _ => Ok(()),
        }
    }
}

impl MarchSettings {
    /// These settings with `max_steps` no higher than [`MAX_STEPS_LIMIT`]: every
    /// march bounds its loop by this, whatever settings a caller built
    /// ([`MarchSettings::validate`] says what is wrong with them).
    pub(crate) fn bounded(&self) -> MarchSettings {
        MarchSettings { max_steps: self.max_steps.min(MAX_STEPS_LIMIT), ..*self }
    }
}

/// `1 / L` for the marchers' steps, for any `lipschitz` a caller passes: clamped
/// to [1e-6, [`sdfray_field::MAX_LIPSCHITZ`]], and NaN, zero or negative (no
/// bound at all) taken as 1, so that a step is never NaN, infinite or zero.
pub(crate) fn inv_lipschitz(lipschitz: f32) -> f32 {
    if lipschitz.is_nan() || lipschitz <= 0.0 { 1.0 } else { 1.0 / lipschitz.clamp(1e-6, sdfray_field::MAX_LIPSCHITZ) }
}

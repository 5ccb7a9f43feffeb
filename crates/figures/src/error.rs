//! [`FigureError`]: why a figure or a trace could not be made.
//!
//! One small enum instead of `anyhow` in the library: callers (the CLI, the
//! explorer) decide how to print it, and tests can match on the kind. Messages
//! are one lowercase line, ready for the CLI's `error: …`.

use glam::Vec2;
use sdfray_field::{Dim, FieldError};
use sdfray_march::SettingsError;
use std::fmt;

/// Why a trace, probe or figure could not be made.
#[derive(Clone, Debug, PartialEq)]
pub enum FigureError {
    /// The field has a bad parameter or does not compile.
    Field(FieldError),
    /// The figures are planar: the field must be 2D.
    NotPlanar(Dim),
    /// The march settings are unusable.
    Settings(SettingsError),
    /// A figure option is out of range (the message says which and why).
    Option(String),
    /// No view was given, and the one fitted to a custom scene's shapes (with a
    /// margin) reaches past [`MAX_COORD`](crate::MAX_COORD) of 0, or is
    /// narrower than [`MIN_VIEW`](crate::MIN_VIEW): its corners.
    FittedView(Vec2, Vec2),
    /// The caller of [`render_while`](crate::render_while) said stop.
    Stopped,
}

impl fmt::Display for FigureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FigureError::Field(e) => write!(f, "{e}"),
            FigureError::NotPlanar(d) => write!(f, "figures need a 2D field, got a {d} one"),
            FigureError::Settings(e) => write!(f, "{e}"),
            FigureError::Option(m) => f.write_str(m),
            FigureError::FittedView(lo, hi) => write!(
                f,
                "the view fitted to the shapes, {}, must {}",
                crate::figure::corners(*lo, *hi),
                crate::figure::view_rule()
            ),
            FigureError::Stopped => f.write_str("stopped before the figure was done"),
        }
    }
}

impl std::error::Error for FigureError {}

impl From<FieldError> for FigureError {
    fn from(e: FieldError) -> Self {
        FigureError::Field(e)
    }
}

impl From<SettingsError> for FigureError {
    fn from(e: SettingsError) -> Self {
        FigureError::Settings(e)
    }
}

/// An [`FigureError::Option`] from a message.
pub(crate) fn bad(msg: impl Into<String>) -> FigureError {
    FigureError::Option(msg.into())
}

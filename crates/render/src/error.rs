//! [`RenderError`]: why a scene cannot be rendered or an image not encoded.
//!
//! Rejected: `String` errors (a caller could not tell a bad size from a cancelled
//! render), and one variant per rule checked (forty variants that callers would
//! match by the part they name anyway): an invalid input names its [`Part`] and
//! says why in words.

use sdfray_field::FieldError;

/// Why rendering failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The field is invalid.
    #[error(transparent)]
    Field(#[from] FieldError),
    /// A part of the scene or of the render options is invalid.
    #[error("{reason}")]
    Invalid {
        /// Which part a check refused.
        part: Part,
        /// Why, in words (lowercase, no period).
        reason: String,
    },
    /// The image size is out of range.
    #[error("image size must be between 1x1 and {max}x{max} with at most {max_pixels} pixels, got {width}x{height}")]
    Size {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Largest side.
        max: u32,
        /// Most pixels.
        max_pixels: u64,
    },
    /// The render was cancelled.
    #[error("render cancelled")]
    Cancelled,
    /// Encoding an image failed.
    #[error("cannot encode image: {0}")]
    Encode(String),
}

/// The part of a scene, or of the render options, that a check refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Part {
    /// The field itself: a 2D field cannot be rendered in 3D.
    Field,
    /// The camera.
    Camera,
    /// The render settings.
    Settings,
    /// The light at this index of [`crate::Scene::lights`] (or the list, when
    /// it is too long: the index is then its length).
    Light(usize),
    /// The material with this tag.
    Material(u32),
    /// The [`crate::RenderOptions`].
    Options,
}

impl RenderError {
    /// An [`RenderError::Invalid`] of `part`.
    pub fn invalid(part: Part, reason: impl Into<String>) -> RenderError {
        RenderError::Invalid { part, reason: reason.into() }
    }
}

//! [`RenderError`]: why a scene cannot be rendered or an image not encoded.
//!
//! Rejected: `String` errors (a caller could not tell a bad size from a cancelled
//! render).

use sdfray_field::FieldError;

/// Why rendering failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The field is invalid.
    #[error(transparent)]
    Field(#[from] FieldError),
    /// A setting, light, material or camera is invalid.
    #[error("{0}")]
    Invalid(String),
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

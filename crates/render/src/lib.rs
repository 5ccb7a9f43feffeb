//! # sdfray-render
//!
//! The CPU renderer: the article's shader loop over a whole image. A [`Scene`]
//! (field, materials, lights, [`Camera`], [`RenderSettings`]) compiles once into
//! tapes; [`render`] marches packets of primary rays per tile on all cores and
//! shades the hits with normals from the field's gradient, Lambert and
//! Blinn-Phong lighting, soft shadows, ambient occlusion, reflections and fog.
//! Frames encode to sRGB PNG or float OpenEXR bytes (the caller writes files).
//!
//! Rejected: rendering pixel by pixel as a fragment shader does (one point per
//! evaluation, so the batch evaluator's SIMD lanes would sit idle): tiles of ray
//! packets keep hundreds of points in every call.
//!
//! ```
//! use sdfray_render::{scenes, render, RenderOptions, encode_png, display_rgb8};
//! let scene = scenes::sphere_scene().compile().unwrap();
//! let frame = render(&scene, &RenderOptions::new(32, 24), &|_, _| {}).unwrap();
//! assert!(frame.stats.hits > 0);
//! let png = encode_png(32, 24, &display_rgb8(&frame, &scene.scene().settings)).unwrap();
//! assert_eq!(&png[1..4], b"PNG");
//! ```

mod bundle;
mod camera;
pub mod color;
mod cull;
mod encode;
mod error;
mod footprint;
mod frame;
mod light;
mod lighting;
mod material;
mod pruned;
mod render;
mod scene;
pub mod scenes;
#[cfg(test)]
mod seeded;
mod settings;
mod shade;
mod specular;

pub use camera::{Camera, CameraRays, Projection};
pub use encode::{
    Aov, PngCompression, aov_exr, beauty_exr, decode_png, display_rgb8, encode_exr, encode_png, encode_png_with,
};
pub use error::{Part, RenderError};
pub use footprint::Footprint;
pub use frame::{Frame, MAX_EXACT_TAG, Mode, Stats};
pub use light::{Light, LightKind, MAX_INTENSITY, Shadows};
pub use material::{Material, NOISE_SPAN, Pattern};
pub use render::{MAX_PIXELS, MAX_SIDE, RenderOptions, check_size, render, sample_offset};
pub use scene::{Compiled, Scene};
pub use settings::{AmbientOcclusion, Fog, MAX_SPP, RenderSettings, Sky, Tonemap};

/// The vector types of every signature here ([`sdfray_field::glam`]).
pub use sdfray_field::glam;

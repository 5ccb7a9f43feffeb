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
//!
//! A scene of one's own: shapes from [`sdfray_field`] (re-exported here as
//! `field`, with `glam` and the marcher, `march`), tagged for their materials,
//! then lit, seen and rendered the same way.
//!
//! ```
//! use sdfray_render::field::{plane, sphere};
//! use sdfray_render::glam::Vec3;
//! use sdfray_render::march::Method;
//! use sdfray_render::{Camera, Light, Material, Pattern, RenderOptions, Scene, Shadows, render};
//! let ball = sphere(1.0).translate(Vec3::Y).tag(1);
//! let floor = plane(Vec3::Y, 0.0).tag(2);
//! let mut scene = Scene::new(ball.smooth_union(&floor, 0.3))
//!     .with_camera(Camera::look_at(Vec3::new(0.0, 1.5, -4.0), Vec3::new(0.0, 0.8, 0.0), 45.0))
//!     .with_lights(vec![Light { shadows: Shadows::Soft { k: 8.0 }, ..Light::sun(Vec3::new(-0.5, 0.8, -0.6)) }])
//!     .with_material(1, Material { color: Vec3::new(0.9, 0.4, 0.2), reflectivity: 0.2, ..Material::default() })
//!     .with_material(2, Material { pattern: Pattern::Checker { other: Vec3::splat(0.3), scale: 1.0 }, ..Material::default() });
//! scene.settings.march.method = Method::Relaxed { omega: Method::DEFAULT_OMEGA };
//! let frame = render(&scene.compile().unwrap(), &RenderOptions::new(32, 24), &|_, _| {}).unwrap();
//! assert!(frame.stats.hits > 0);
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
pub use frame::{Frame, MAX_EXACT_TAG, Mode, NEAR_RANGE, Stats};
pub use light::{Light, LightKind, MAX_INTENSITY, Shadows};
pub use material::{Material, NOISE_SPAN, Pattern};
pub use render::{MAX_PIXELS, MAX_SIDE, RenderOptions, TILE_SAMPLES, check_size, render, sample_offset};
pub use scene::{Compiled, Scene};
pub use settings::{AmbientOcclusion, Fog, MAX_SPP, RenderSettings, Sky, Tonemap};

/// The shapes a scene is made of, and the vector types of every signature here
/// ([`sdfray_field::glam`]).
pub use sdfray_field::{self as field, glam};
/// The marcher, whose settings a scene's carry (`RenderSettings::march`, its
/// `Method`), so that choosing one needs no dependency of its own.
pub use sdfray_march as march;

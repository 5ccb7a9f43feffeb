//! [`Camera`]: the pinned camera convention, perspective or orthographic.
//!
//! Right-handed, y up. `forward = normalize(target − eye)`,
//! `right = normalize(forward × up)`, `up' = right × forward`. For pixel
//! `(px, py)` of a `W×H` image (`py = 0` the top row) and a sub-pixel offset
//! `(jx, jy)` (½, ½ is the pixel centre):
//!
//! ```text
//! h  = tan(fov_y / 2)
//! sx = ((px + jx) / W · 2 − 1) · (W / H) · h
//! sy = (1 − (py + jy) / H · 2) · h
//! dir = normalize(forward + sx · right + sy · up')
//! ```
//!
//! The orthographic camera uses the same basis and a view height `V`: every ray
//! has `dir = forward` and starts at `eye + (sx · right + sy · up') · V / 2`, with
//! `sx`, `sy` as above without the factor `h`. Tests and external tools rely on
//! this exact mapping; do not change it.
//!
//! Rejected: a general view-projection matrix as the input (more freedom than the
//! article needs, and a convention that is not pinned is one that tools disagree
//! on: these formulas are checked pixel by pixel in `tests/analytic.rs`).

use crate::footprint::Cone;
use glam::{Vec2, Vec3};
use sdfray_march::Ray;

/// Perspective or orthographic projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Pinhole camera with a vertical field of view in degrees.
    Perspective {
        /// Vertical field of view, degrees.
        fov_y: f32,
    },
    /// Parallel rays; the image spans `view_height` world units vertically.
    Orthographic {
        /// Height of the view in world units.
        view_height: f32,
    },
}

/// A look-at camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    /// The point looked at.
    pub target: Vec3,
    /// The up hint.
    pub up: Vec3,
    /// The projection.
    pub projection: Projection,
}

impl Default for Camera {
    /// The camera of [`crate::Scene::new`]: from (0, 2, −6) at (0, 1, 0), 40° high.
    fn default() -> Self {
        Camera::look_at(Vec3::new(0.0, 2.0, -6.0), Vec3::new(0.0, 1.0, 0.0), 40.0)
    }
}

impl Camera {
    /// A perspective camera at `eye` looking at `target`, `fov_y` degrees, y up;
    /// for a view straight up or down, where y cannot be up, z is up (+z at the
    /// top of the image). Another up is `Camera { up, ..Camera::look_at(..) }`
    /// ([`validate`](Self::validate) refuses an up parallel to the view).
    pub fn look_at(eye: Vec3, target: Vec3, fov_y: f32) -> Camera {
        let vertical = (target - eye).normalize().cross(Vec3::Y).length() < 1e-6;
        let up = if vertical { Vec3::Z } else { Vec3::Y };
        Camera { eye, target, up, projection: Projection::Perspective { fov_y } }
    }

    /// An orthographic camera at `eye` looking at `target`, showing `view_height`
    /// world units from the image's bottom to its top (the up as [`look_at`](Self::look_at)'s).
    pub fn orthographic(eye: Vec3, target: Vec3, view_height: f32) -> Camera {
        Camera { projection: Projection::Orthographic { view_height }, ..Camera::look_at(eye, target, 45.0) }
    }

    /// The height the view spans at its target, in world units: an orthographic
    /// camera's view height, and for a perspective one the height its frustum has
    /// there (so that `Camera::orthographic(c.eye, c.target, c.height_at_target())`
    /// frames the target's neighbourhood as `c` does).
    pub fn height_at_target(&self) -> f32 {
        match self.projection {
            Projection::Perspective { fov_y } => {
                2.0 * (self.target - self.eye).length() * (fov_y.to_radians() * 0.5).tan()
            }
            Projection::Orthographic { view_height } => view_height,
        }
    }

    /// The vertical field of view, in degrees, that frames the target's
    /// neighbourhood as this camera does: a perspective camera's own, and for an
    /// orthographic one the angle its view height spans from the eye, so that
    /// [`Camera::height_at_target`] of the perspective camera is the view height
    /// (at most 120°, for a view much taller than the eye is far).
    pub fn fov_at_target(&self) -> f32 {
        match self.projection {
            Projection::Perspective { fov_y } => fov_y,
            Projection::Orthographic { view_height } => {
                let d = (self.target - self.eye).length();
                (2.0 * (0.5 * view_height / d).atan()).to_degrees().min(120.0)
            }
        }
    }

    /// Check that the camera defines a basis: eye ≠ target, up not parallel to the
    /// view direction, a field of view in (0, 180) or a positive view height.
    pub fn validate(&self) -> Result<(), String> {
        // (the first that is not, named with its value)
        for (name, v) in [("eye", self.eye), ("target", self.target), ("up", self.up)] {
            if !v.is_finite() {
                return Err(format!(
                    "camera: {name} must be finite, got {}",
                    sdfray_field::readable_all(&v.to_array())
                ));
            }
        }
        let f = self.target - self.eye;
        if f.length() < 1e-6 {
            return Err(format!(
                "camera: eye and target must be at least 1e-6 apart, got {} apart",
                sdfray_field::readable(f.length())
            ));
        }
        if !f.length().is_finite() {
            return Err("camera: eye and target are too far apart (their distance overflows)".into());
        }
        if self.up.length() < 1e-6 {
            return Err(format!(
                "camera: up must be a non-zero vector (a length of at least 1e-6), got {}",
                sdfray_field::readable_all(&self.up.to_array())
            ));
        }
        if f.normalize().cross(self.up.normalize()).length() < 1e-6 {
            return Err("camera: up must not be parallel to the view direction".into());
        }
        match self.projection {
            Projection::Perspective { fov_y } if !(fov_y > 0.0 && fov_y < 180.0) => {
                Err(format!("camera: fov must be between 0 and 180 degrees, got {fov_y}"))
            }
            Projection::Orthographic { view_height } if !(view_height.is_finite() && view_height > 0.0) => {
                // (an f32: a height written past 3.4e38 reads as inf)
                let hint = if view_height.is_infinite() { sdfray_field::INF_NOTE } else { "" };
                Err(format!("camera: view height must be positive and finite, got {view_height}{hint}"))
            }
            _ => Ok(()),
        }
    }

    /// The orthonormal basis `(forward, right, up')`.
    pub fn basis(&self) -> (Vec3, Vec3, Vec3) {
        let forward = (self.target - self.eye).normalize();
        let right = forward.cross(self.up).normalize();
        let up = right.cross(forward);
        (forward, right, up)
    }

    /// The ray through pixel `(px, py)` of a `width × height` image at sub-pixel
    /// offset `j` (`Vec2::splat(0.5)` is the centre).
    pub fn ray(&self, px: u32, py: u32, width: u32, height: u32, j: Vec2) -> Ray<Vec3> {
        self.rays(width, height).ray(px, py, j)
    }

    /// A generator of rays for one image size (basis computed once).
    pub fn rays(&self, width: u32, height: u32) -> CameraRays {
        let (forward, right, up) = self.basis();
        let tan_half = match self.projection {
            Projection::Perspective { fov_y } => (fov_y.to_radians() * 0.5).tan(),
            Projection::Orthographic { .. } => 1.0,
        };
        // (a zero side would divide by zero: it is taken as one pixel)
        CameraRays { forward, right, up, cam: *self, width: width.max(1), height: height.max(1), tan_half }
    }
}

/// Rays of one camera at one image size.
#[derive(Clone, Copy, Debug)]
pub struct CameraRays {
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    cam: Camera,
    width: u32,
    height: u32,
    tan_half: f32,
}

/// The least share of its pixel's width a sample's footprint takes, however
/// many samples a pixel has. Narrower footprints leave a pattern's sub-pixel
/// cells to the samples' jitter instead of the filter, and that grain grew with
/// the sample count: on a checker floor's far band, the mean difference between
/// neighbouring pixels was 0.03, 0.88 and 1.35 levels at 1, 4 and 16 samples a
/// pixel with shares of 1/√spp, and is 0.03, 0.33 and 0.14 with this floor; the
/// error against each pixel's true average moves from 0.0080, 0.0102, 0.0053 to
/// 0.0080, 0.0105, 0.0082 (a wider filter blurs a little; a share of 1 had
/// 0.16 and 0.06 levels, for errors of 0.0127 and 0.0118).
const MIN_SHARE: f32 = std::f32::consts::FRAC_1_SQRT_2;

impl CameraRays {
    /// The footprint of `ray`, one of a pixel's `spp` samples: the pixel's width
    /// (square pixels) shared among the samples as if on a `√spp × √spp` grid,
    /// but never less than [`MIN_SHARE`] of it, widening with distance for a
    /// perspective camera (by the pixel's angle
    /// where `ray` points: smaller off the image's centre, by the cosine θ to the
    /// view direction; across the direction from the centre that is exact, and
    /// along it the angle is cos² θ, so a corner pixel's cone is up to a quarter
    /// wider there than it needs, at 50° and 4:3) and not at all for an
    /// orthographic one.
    pub(crate) fn cone(&self, ray: &Ray<Vec3>, spp: u32) -> Cone {
        let share = (1.0 / (spp.max(1) as f32).sqrt()).max(MIN_SHARE);
        let h = self.height as f32;
        match self.cam.projection {
            // (2·tan(fov/2) over the rows at the centre)
            Projection::Perspective { .. } => {
                let cos = ray.dir.dot(self.forward).clamp(0.0, 1.0);
                Cone { width: 0.0, spread: 2.0 * self.tan_half / h * share * cos }
            }
            Projection::Orthographic { view_height } => Cone { width: view_height / h * share, spread: 0.0 },
        }
    }

    /// The ray through pixel `(px, py)` at sub-pixel offset `j`.
    #[inline]
    pub fn ray(&self, px: u32, py: u32, j: Vec2) -> Ray<Vec3> {
        let (w, h) = (self.width as f32, self.height as f32);
        // screen coordinates in [−aspect, aspect] × [−1, 1]
        let sx = ((px as f32 + j.x) / w * 2.0 - 1.0) * (w / h);
        let sy = 1.0 - (py as f32 + j.y) / h * 2.0;
        match self.cam.projection {
            Projection::Perspective { .. } => {
                let th = self.tan_half;
                let dir = (self.forward + sx * th * self.right + sy * th * self.up).normalize();
                Ray::new(self.cam.eye, dir)
            }
            Projection::Orthographic { view_height } => {
                let origin = self.cam.eye + (sx * self.right + sy * self.up) * (view_height * 0.5);
                Ray::new(origin, self.forward)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sample_s_cone_is_its_share_of_the_pixel() {
        // perspective: at the image's centre, the pixel's angle; off the centre,
        // narrower by the cosine
        let p = Camera::look_at(Vec3::new(0.0, 1.0, -4.0), Vec3::new(0.0, 1.0, 0.0), 40.0);
        let rays = p.rays(64, 48);
        let centre = Ray::new(p.eye, (p.target - p.eye).normalize());
        let tan_half = 20f32.to_radians().tan();
        let one = rays.cone(&centre, 1);
        assert_eq!(one.width, 0.0);
        assert!((one.spread - 2.0 * tan_half / 48.0).abs() < 1e-7, "{one:?}");
        // (two samples share it by √2; more take no less than that)
        assert!((rays.cone(&centre, 2).spread - one.spread * MIN_SHARE).abs() < 1e-7);
        assert_eq!(rays.cone(&centre, 16), rays.cone(&centre, 2));
        let corner = rays.ray(0, 0, Vec2::splat(0.5));
        let cos = corner.dir.dot(centre.dir);
        assert!(cos < 0.95 && (rays.cone(&corner, 1).spread - one.spread * cos).abs() < 1e-7);
        // orthographic: the pixel's width everywhere, not widening
        let o = Camera::orthographic(p.eye, p.target, 3.0).rays(64, 48);
        assert_eq!(o.cone(&corner, 1), Cone { width: 3.0 / 48.0, spread: 0.0 });
        assert_eq!(o.cone(&corner, 9), Cone { width: 3.0 / 48.0 * MIN_SHARE, spread: 0.0 });
    }

    #[test]
    fn a_bad_camera_is_told_what_is_wrong() {
        let base = Camera::look_at(Vec3::new(0.0, 1.0, -4.0), Vec3::ZERO, 45.0);
        assert!(base.validate().is_ok());
        let says = |c: Camera| c.validate().unwrap_err();
        assert_eq!(
            says(Camera { eye: Vec3::ZERO, ..base }),
            "camera: eye and target must be at least 1e-6 apart, got 0 apart"
        );
        assert!(says(Camera { eye: Vec3::new(0.0, 0.0, -1e20), ..base }).contains("too far apart"));
        assert_eq!(
            says(Camera { up: Vec3::splat(1e-7), ..base }),
            "camera: up must be a non-zero vector (a length of at least 1e-6), got [1e-7, 1e-7, 1e-7]"
        );
        assert!(says(Camera { up: Vec3::new(0.0, 1.0, -4.0), ..base }).contains("parallel"));
        assert_eq!(
            says(Camera { eye: Vec3::splat(f32::NAN), ..base }),
            "camera: eye must be finite, got [NaN, NaN, NaN]"
        );
        assert!(
            says(Camera { up: Vec3::new(0.0, f32::INFINITY, 0.0), ..base }).starts_with("camera: up must be finite")
        );
        let ortho = |view_height| Camera { projection: Projection::Orthographic { view_height }, ..base };
        assert_eq!(says(ortho(0.0)), "camera: view height must be positive and finite, got 0");
        assert!(says(ortho(f32::INFINITY)).ends_with(
            "got inf (numbers are 32-bit floats: beyond ±3.4e38 they read as inf, as does a division by zero)"
        ));
    }

    #[test]
    fn a_zero_sized_image_still_gives_finite_rays_and_a_top_down_view_has_z_up() {
        let base = Camera::look_at(Vec3::new(0.0, 1.0, -4.0), Vec3::ZERO, 45.0);
        for (w, h) in [(0, 0), (0, 5), (5, 0)] {
            let r = base.ray(0, 0, w, h, Vec2::splat(0.5));
            assert!(r.dir.is_finite() && (r.dir.length() - 1.0).abs() < 1e-5, "{w}x{h}: {}", r.dir);
        }
        // straight down or up: y cannot be up, so z is, with +z at the top of the image
        for eye in [Vec3::new(0.0, 5.0, 0.0), Vec3::new(0.0, -5.0, 0.0)] {
            let c = Camera::look_at(eye, Vec3::ZERO, 45.0);
            assert_eq!(c.up, Vec3::Z);
            assert!(c.validate().is_ok());
            assert!((c.ray(8, 8, 17, 17, Vec2::splat(0.5)).dir + eye.normalize()).length() < 1e-5);
            let top = c.ray(8, 0, 17, 17, Vec2::splat(0.5)).dir;
            assert!(top.z > 0.1, "{eye}: the top row looks toward {top}");
        }
        // a view off the vertical keeps y up, and an up along the view is refused
        assert_eq!(Camera::look_at(Vec3::new(0.0, 5.0, -0.01), Vec3::ZERO, 45.0).up, Vec3::Y);
        let down = Camera::look_at(Vec3::new(0.0, 5.0, 0.0), Vec3::ZERO, 45.0);
        assert!(Camera { up: Vec3::Y, ..down }.validate().unwrap_err().contains("parallel"));
    }

    #[test]
    fn a_perspective_camera_matched_to_an_orthographic_one_spans_its_view_at_the_target() {
        let o = Camera::orthographic(Vec3::new(0.0, 0.0, -3.0), Vec3::ZERO, 2.0);
        let fov_y = o.fov_at_target();
        assert!((fov_y - 2f32.atan2(6.0).to_degrees() * 2.0).abs() < 1e-4, "{fov_y}");
        let p = Camera { projection: Projection::Perspective { fov_y }, ..o };
        assert!((p.height_at_target() - 2.0).abs() < 1e-5, "{}", p.height_at_target());
        assert_eq!(p.fov_at_target(), fov_y);
        // a view far taller than the eye is far is capped at 120°, still a camera
        let wide = Camera::orthographic(Vec3::new(0.0, 0.0, -1e-3), Vec3::ZERO, 1e3);
        assert_eq!(wide.fov_at_target(), 120.0);
        let p = Camera { projection: Projection::Perspective { fov_y: wide.fov_at_target() }, ..wide };
        assert_eq!(p.validate(), Ok(()));
    }

    #[test]
    fn an_orthographic_camera_matched_to_a_perspective_one_spans_its_height_at_the_target() {
        let p = Camera::look_at(Vec3::new(0.0, 1.0, -4.0), Vec3::new(0.0, 1.0, 0.0), 40.0);
        let o = Camera::orthographic(p.eye, p.target, p.height_at_target());
        assert_eq!(o.height_at_target(), p.height_at_target());
        // the top and bottom rows of both meet the target's plane (z = 0) at the
        // same heights; the perspective pixel centres at the target's depth,
        // rows 0 and h−1 of h
        let (w, h) = (9, 101);
        let at_target = |c: &Camera, y: u32| {
            let r = c.ray(4, y, w, h, Vec2::splat(0.5));
            (r.origin + r.dir * (-r.origin.z / r.dir.z)).y
        };
        for y in [0, h - 1] {
            let (a, b) = (at_target(&p, y), at_target(&o, y));
            assert!((a - b).abs() < 1e-4, "row {y}: {a} against {b}");
        }
        assert!(Camera::default().validate().is_ok());
    }
}

//! The article's built-in 2D scenes, one per figure.
//!
//! Plain functions returning an [`Sdf`], so a scene file replaces any of them
//! without the figures noticing.
//! Rejected: hard-coding the circle formula into the stepping figure, which
//! would make it a drawing of one case instead of a figure of any field.

use glam::{Vec2, Vec3};
use sdfray_field::{Sdf, box2, circle, half_plane};

fn at(s: Sdf, x: f32, y: f32) -> Sdf {
    s.translate(Vec3::new(x, y, 0.0))
}

/// The stepping figure's circle: `d(p) = ‖p − c‖ − r`.
pub fn stepping_circle() -> Sdf {
    at(circle(0.9), 0.8, 0.0)
}

/// The ground line `y = -0.95` (inside below).
pub fn ground() -> Sdf {
    half_plane(Vec2::Y, 0.95)
}

/// The article's scene: three circles over a ground line, combined with `min`.
pub fn circles_and_ground() -> Sdf {
    Sdf::union_all([at(circle(0.42), -0.7, 0.75), at(circle(0.5), 0.55, -0.2), at(circle(0.45), 1.7, 0.95), ground()])
}

/// The normal figure's shape: a unit circle about the origin.
pub fn unit_circle() -> Sdf {
    circle(1.0)
}

/// A thin wall between two circles: fixed steps jump through it.
pub fn thin_wall() -> Sdf {
    Sdf::union_all([
        at(box2(Vec2::new(0.035, 0.8)), 0.25, 0.0),
        at(circle(0.55), 1.7, 0.15),
        at(circle(0.4), -0.8, 0.95),
    ])
}

/// A circle squashed into an ellipse by a non-uniform scale: a field that
/// overestimates distance across the ellipse, with Lipschitz bound L = 2.5.
pub fn squashed_ellipse() -> Sdf {
    at(circle(1.0).scale_xyz(Vec3::new(1.5, 0.6, 1.0)), 0.2, -0.2)
}

//! Patterns are filtered over each sample's pixel footprint: a checker floor and
//! a noise floor running to the horizon, rendered at one sample per pixel,
//! against each pixel's true average, which this file computes on its own: the
//! pattern point-sampled (`Material::albedo`) where 16 × 16 rays across the
//! pixel meet the floor, found analytically (for a view in a mirror wall, by
//! unfolding the ray through the mirror; in a mirror ball, by reflecting it off
//! the ball).
//!
//! Unfiltered, a pixel near the horizon covers many cells but takes the colour
//! of the one its centre ray hits: moiré, far from the average. Filtered, it
//! takes the cells' average over its footprint (the noise: its octaves finer
//! than the footprint left out).

use glam::{Vec2, Vec3};
use sdfray_render::{Camera, Material, Pattern, RenderOptions, Scene, render};

const W: u32 = 64;
const H: u32 = 48;
/// Rays to a side of a pixel for its true average.
const SUB: u32 = 16;
/// The mirror wall, where there is one: the plane z = `WALL`, facing −z.
const WALL: f32 = 10.0;
/// The mirror ball, where there is one: its centre and radius.
const BALL: (Vec3, f32) = (Vec3::new(0.0, 1.5, 0.0), 1.4);
/// Floor points farther than this along a ray (unfolded) are left out: the
/// renderer's range ends at 200.
const REACH: f32 = 150.0;

fn checker() -> Pattern {
    Pattern::Checker { other: Vec3::ZERO, scale: 1.0 }
}

/// Four octaves of Perlin noise, the finest a tenth of a unit across.
fn noise() -> Pattern {
    Pattern::Noise { other: Vec3::ZERO, noise: sdfray_field::Noise::perlin(3).frequency(1.25).fbm(4, 2.0, 0.6) }
}

/// A view of the floor, with or without a mirror.
#[derive(Clone, Copy)]
struct View {
    name: &'static str,
    camera: Camera,
    mirror: Mirror,
}

/// The mirror a view sees the floor in, if any.
#[derive(Clone, Copy, PartialEq)]
enum Mirror {
    None,
    /// The plane z = `WALL`.
    Wall,
    /// The sphere `BALL` (whose curvature spreads the reflection rays' cones).
    Ball,
}

/// A perspective camera looking at the floor's horizon, the same turned 45° (the
/// footprints run diagonally to the checker's axes), an orthographic one looking
/// down at a slant (its footprints stretched 11 times along the view), one
/// that sees the floor beyond in a mirror wall (the reflection rays' cones), and
/// one that sees it in a mirror ball (the cones spread by the ball's curvature).
fn views() -> [View; 5] {
    let eye = Vec3::new(0.3, 1.0, -4.0);
    [
        View {
            name: "perspective",
            camera: Camera::look_at(eye, Vec3::new(0.0, 0.6, 30.0), 50.0),
            mirror: Mirror::None,
        },
        View {
            name: "turned",
            camera: Camera::look_at(eye, eye + Vec3::new(30.0, -0.4, 30.0), 50.0),
            mirror: Mirror::None,
        },
        View {
            name: "orthographic",
            camera: Camera::orthographic(Vec3::new(0.3, 3.0, -4.0), Vec3::new(0.0, 0.0, 30.0), 4.0),
            mirror: Mirror::None,
        },
        // (4 in front of the wall: below the horizon, it shows the floor behind the
        // camera in its lower part, down to where rays meet the floor first)
        View {
            name: "mirror",
            camera: Camera::look_at(Vec3::new(0.3, 1.0, WALL - 4.0), Vec3::new(0.0, 0.8, WALL), 50.0),
            mirror: Mirror::Wall,
        },
        // (the ball fills the middle of the view; its lower half shows the floor
        // all round it, the horizon squeezed into a thin band at its equator)
        View {
            name: "ball",
            camera: Camera::look_at(Vec3::new(0.3, 1.9, -4.5), Vec3::new(0.0, 1.2, 0.0), 40.0),
            mirror: Mirror::Ball,
        },
    ]
}

/// The floor (and the wall) lit by ambient light alone, so that a pixel is its
/// albedo times a constant: red channel, at `spp` samples per pixel.
fn render_floor(pattern: Pattern, view: View, spp: u32) -> Vec<f32> {
    let mut field = sdfray_field::plane(Vec3::Y, 0.0).tag(1);
    match view.mirror {
        Mirror::None => {}
        Mirror::Wall => field = field.union(&sdfray_field::plane(-Vec3::Z, WALL).tag(2)),
        Mirror::Ball => field = field.union(&sdfray_field::sphere(BALL.1).translate(BALL.0).tag(2)),
    }
    let mut scene = Scene::new(field);
    let floor = Material { color: Vec3::ONE, specular: 0.0, diffuse: 0.0, pattern, ..Material::default() };
    // (a perfect mirror, no colour of its own: a pixel there is the floor it shows)
    let mirror = Material { color: Vec3::ZERO, specular: 0.0, diffuse: 0.0, reflectivity: 1.0, ..Material::default() };
    scene.materials = vec![(1, floor), (2, mirror)];
    scene.lights.clear();
    scene.camera = view.camera;
    scene.settings.ambient = 1.0;
    scene.settings.ao = None;
    scene.settings.fog = None;
    scene.settings.reflections = 1;
    scene.settings.spp = spp;
    scene.settings.march.max_distance = 200.0;
    scene.settings.march.max_steps = 2048;
    let c = scene.compile().unwrap();
    let frame = render(&c, &RenderOptions::new(W, H), &|_, _| {}).unwrap();
    frame.color.iter().map(|p| p.x).collect()
}

/// Where a ray meets the floor: with a mirror, only a ray that meets the
/// mirror first (the pixels seen in the mirror are the ones that test the
/// reflection rays' cones), unfolded through the wall or reflected off the
/// ball; `None` past `REACH` or never.
fn floor_point(o: Vec3, d: Vec3, mirror: Mirror) -> Option<Vec3> {
    let (o, d) = match mirror {
        Mirror::Ball => {
            // the nearer root of |o + t·d − c|² = r², and the ray reflected there
            let (c, r) = BALL;
            let b = d.dot(o - c);
            let disc = b * b - ((o - c).length_squared() - r * r);
            if disc <= 0.0 {
                return None;
            }
            let q = o + d * (-b - disc.sqrt());
            let n = (q - c) / r;
            (q, d - 2.0 * d.dot(n) * n)
        }
        _ => (o, d),
    };
    let t = -o.y / d.y;
    if !(d.y < 0.0 && t < REACH) {
        return None;
    }
    let q = o + d * t;
    match (mirror, q.z > WALL) {
        (Mirror::None | Mirror::Ball, _) => Some(q),
        // (past the wall, the ray's mirror image: z folded back about it)
        (Mirror::Wall, true) => Some(Vec3::new(q.x, q.y, 2.0 * WALL - q.z)),
        (Mirror::Wall, false) => None,
    }
}

/// Each pixel's true average of `pattern`'s albedo, `None` where some of its
/// rays leave the floor (or, in the mirror view, miss the mirror).
fn truth(pattern: &Pattern, view: View) -> Vec<Option<f32>> {
    let m = Material { color: Vec3::ONE, pattern: pattern.clone(), ..Material::default() };
    let rays = view.camera.rays(W, H);
    (0..W * H)
        .map(|i| {
            let mut sum = 0.0;
            for s in 0..SUB * SUB {
                let j = Vec2::new((s % SUB) as f32 + 0.5, (s / SUB) as f32 + 0.5) / SUB as f32;
                let r = rays.ray(i % W, i / W, j);
                sum += m.albedo(floor_point(r.origin, r.dir, view.mirror)?).x;
            }
            Some(sum / (SUB * SUB) as f32)
        })
        .collect()
}

/// [`error_at`] one sample per pixel.
fn error(pattern: &Pattern, view: View) -> (f32, usize) {
    error_at(pattern, view, 1)
}

/// The mean error of `pattern`'s floor at `spp` samples per pixel against its
/// true average, over the pixels whose rays all meet the floor, and how many
/// those are.
fn error_at(pattern: &Pattern, view: View, spp: u32) -> (f32, usize) {
    let one = render_floor(pattern.clone(), view, spp);
    // the lighting, a constant: a white floor's pixels (the sky light from straight up)
    let white = render_floor(Pattern::Solid, view, 1);
    let px: Vec<(f32, f32)> =
        one.iter().zip(&white).zip(truth(pattern, view)).filter_map(|((a, k), b)| b.map(|b| (*a, k * b))).collect();
    (px.iter().map(|(a, b)| (a - b).abs()).sum::<f32>() / px.len() as f32, px.len())
}

#[test]
fn a_checker_floor_at_one_sample_comes_near_each_pixel_s_average() {
    // (point-sampled, as before the filter, in the order of `views`: 0.047, 0.047,
    // 0.067, 0.081 and 0.061, the mirrors' also with reflection rays of no width;
    // filtered by a box: 0.0075, 0.0100, 0.0142, 0.0135 and 0.0176, the ball's
    // 0.0334 if its curvature did not spread the cones; by the tent, which does not
    // ring, 0.0080, 0.0103, 0.0173, 0.0146 and 0.0164: the truth here is the
    // pixel's box)
    for (view, bound) in views().into_iter().zip([0.015, 0.02, 0.025, 0.025, 0.025]) {
        let (err, n) = error(&checker(), view);
        assert!(n > 400, "{}: {n} pixels on the floor", view.name);
        assert!(err < bound, "{}: off by {err} on average", view.name);
    }
}

#[test]
fn a_noise_floor_at_one_sample_comes_nearer_each_pixel_s_average() {
    // (fading octaves is an approximation, not the exact average the checker's
    // filter is; point-sampled, in the order of `views`: 0.0156, 0.0161, 0.0240,
    // 0.0279 and 0.0201, the mirrors' also with reflection rays of no width;
    // faded: 0.0077, 0.0085, 0.0181, 0.0133 and 0.0104, the ball's 0.0145 if its
    // curvature did not spread the cones)
    for (view, bound) in views().into_iter().zip([0.011, 0.012, 0.021, 0.019, 0.013]) {
        let (err, _) = error(&noise(), view);
        assert!(err < bound, "{}: off by {err} on average", view.name);
    }
}

#[test]
fn more_samples_a_pixel_keep_a_pattern_near_each_pixel_s_average() {
    // (each sample filters at least 1/√2 of its pixel, which the camera's tests
    // pin: with 1/√spp the far floor's grain grew with the count, though its mean
    // error fell; this guards the other side, a footprint so wide that more
    // samples blur the pattern off its average (a share of 1 gave 0.0118 for the
    // perspective checker). At 16 samples the checker comes within 0.0082,
    // 0.0102, 0.0160, 0.0139 and 0.0158 of the average, the noise 0.0036, 0.0036,
    // 0.0046, 0.0056 and 0.0068)
    for (name, pattern) in [("checker", checker()), ("noise", noise())] {
        for view in views() {
            let (one, many) = (error_at(&pattern, view, 1).0, error_at(&pattern, view, 16).0);
            assert!(many <= one * 1.1, "{name}, {}: {many} at 16 samples, {one} at 1", view.name);
        }
    }
}

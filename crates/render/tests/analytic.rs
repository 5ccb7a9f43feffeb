//! The `sphere` standard scene against its analytic answer, pixel by pixel.
//!
//! Every pixel-centre ray is built here from the pinned camera convention of
//! DESIGN.md (written out again, not taken from `Camera::ray`) and intersected
//! exactly, in f64, with the sphere of radius 1 at (0, 1, 0) and the plane y = 0.
//! The renderer's depth AOV must give the same t (within 1e-3; +∞ on both sides
//! for a miss), its normal AOV the same normal (within 1e-3; zero on a miss), and
//! its material AOV the tag of the surface hit.
//!
//! A march stops where the field falls below ε, which along the ray is up to
//! ε / |cos θ| before the surface (θ between ray and normal), and rays that graze
//! a surface converge slowly. So the exact comparison runs with ε = 1e-5 and an
//! ample step budget; a second test checks the scene's own settings against the
//! weaker contract that those settings promise. Pixels are excluded only by the
//! explicit criteria of [`exclusion`], counted, and bounded.

use glam::{DVec3, Vec3};
use sdfray_render::{Frame, Projection, RenderOptions, Scene, render, scenes};

const W: u32 = 96;
const H: u32 = 72;
const CENTRE: DVec3 = DVec3::new(0.0, 1.0, 0.0);

/// A pixel-centre ray by DESIGN.md's camera formula, in f64.
fn pinned_ray(scene: &Scene, px: u32, py: u32, w: u32, h: u32) -> (DVec3, DVec3) {
    let cam = &scene.camera;
    let (eye, target, up) = (cam.eye.as_dvec3(), cam.target.as_dvec3(), cam.up.as_dvec3());
    let forward = (target - eye).normalize();
    let right = forward.cross(up).normalize();
    let up2 = right.cross(forward);
    let (wf, hf) = (w as f64, h as f64);
    let u = ((px as f64 + 0.5) / wf * 2.0 - 1.0) * (wf / hf);
    let v = 1.0 - (py as f64 + 0.5) / hf * 2.0;
    match cam.projection {
        Projection::Perspective { fov_y } => {
            let th = ((fov_y as f64).to_radians() * 0.5).tan();
            let (sx, sy) = (u * th, v * th);
            (eye, (forward + sx * right + sy * up2).normalize())
        }
        Projection::Orthographic { view_height } => {
            let origin = eye + (u * right + v * up2) * (view_height as f64 / 2.0);
            (origin, forward)
        }
    }
}

/// The surface a ray meets first.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Surface {
    Sphere,
    Plane,
}

/// The analytic first hit within `max_distance`: (t, surface, normal), or None.
fn intersect(o: DVec3, d: DVec3, max_distance: f64) -> Option<(f64, Surface, DVec3)> {
    let mut best: Option<(f64, Surface)> = None;
    // |o + t·d − c|² = 1
    let oc = o - CENTRE;
    let b = oc.dot(d);
    let disc = b * b - (oc.dot(oc) - 1.0);
    if disc >= 0.0 {
        let s = disc.sqrt();
        let t = if -b - s > 0.0 { -b - s } else { -b + s };
        if t > 0.0 {
            best = Some((t, Surface::Sphere));
        }
    }
    // o.y + t·d.y = 0
    if d.y < 0.0 {
        let t = -o.y / d.y;
        if t > 0.0 && best.is_none_or(|(tb, _)| t < tb) {
            best = Some((t, Surface::Plane));
        }
    }
    let (t, surface) = best?;
    if t > max_distance {
        return None;
    }
    let n = match surface {
        Surface::Sphere => (o + d * t - CENTRE).normalize(),
        Surface::Plane => DVec3::Y,
    };
    Some((t, surface, n))
}

/// Why a pixel is left out of the exact comparison, if it is. Each criterion
/// looks only at the analytic geometry, never at the rendered value:
///
/// - `graze`: the hit is at a grazing angle, |cos θ| < 0.012 (sphere silhouette
///   pixels only: every plane hit nearer than the max distance 100 from the eye's
///   height of 1.5 has |cos θ| ≥ 0.015);
/// - `near-miss`: a missing ray passes within 1e-4 of the sphere (the marcher
///   may stop on it: its field there is below the ray's numerical noise);
/// - `far`: the hit lies within 0.5 of the max distance (f32 rounding of t
///   against the range limit);
/// - `crease` (normals only): the hit lies within 5e-3 of both surfaces, where
///   the gradient stencil (step 1e-3) straddles the sphere–plane contact.
fn exclusion(o: DVec3, d: DVec3, max_distance: f64) -> Option<&'static str> {
    let oc = o - CENTRE;
    let closest = (oc - d * oc.dot(d)).length();
    match intersect(o, d, max_distance) {
        Some((t, _, n)) => {
            if n.dot(d).abs() < 0.012 {
                Some("graze")
            } else if (t - max_distance).abs() < 0.5 {
                Some("far")
            } else {
                None
            }
        }
        None => {
            if (closest - 1.0).abs() < 1e-4 && oc.dot(d) < 0.0 {
                Some("near-miss")
            } else {
                let t_plane = if d.y < 0.0 { -o.y / d.y } else { f64::INFINITY };
                if (t_plane - max_distance).abs() < 0.5 { Some("far") } else { None }
            }
        }
    }
}

fn crease(p: DVec3) -> bool {
    ((p - CENTRE).length() - 1.0).abs() < 5e-3 && p.y.abs() < 5e-3
}

fn render_aovs(scene: &Scene, w: u32, h: u32) -> Frame {
    let c = scene.compile().expect("the sphere scene compiles");
    render(&c, &RenderOptions { aovs: true, ..RenderOptions::new(w, h) }, &|_, _| {}).expect("renders")
}

/// The same without interval culling and tape pruning (one packet per tile, full tape).
fn render_aovs_unpruned(scene: &Scene, w: u32, h: u32) -> Frame {
    let c = scene.compile().expect("the sphere scene compiles");
    render(&c, &RenderOptions { aovs: true, prune: false, ..RenderOptions::new(w, h) }, &|_, _| {}).expect("renders")
}

/// The sphere scene, marched precisely enough for a 1e-3 depth comparison.
fn precise(mut scene: Scene) -> Scene {
    scene.settings.march.hit_epsilon = 1e-5;
    scene.settings.march.max_steps = 20_000;
    scene
}

/// Compare every pixel; returns (compared, excluded) and panics on a mismatch.
fn compare_exactly(scene: &Scene, f: &Frame, label: &str, expect_sky: bool) -> (usize, usize) {
    let max_d = scene.settings.march.max_distance as f64;
    let (mut compared, mut excluded, mut hits, mut spheres) = (0, 0, 0, 0);
    let mut reasons: Vec<(u32, u32, &str)> = Vec::new();
    for py in 0..f.height {
        for px in 0..f.width {
            let i = (py * f.width + px) as usize;
            let (o, d) = pinned_ray(scene, px, py, f.width, f.height);
            if let Some(why) = exclusion(o, d, max_d) {
                excluded += 1;
                reasons.push((px, py, why));
                continue;
            }
            compared += 1;
            let (depth, normal, tag) = (f.depth[i], f.normal[i], f.material[i]);
            let ctx = format!("{label}: pixel ({px}, {py}), ray {o:?} + t·{d:?}");
            assert!(f.steps[i] >= 1, "{ctx}: the steps AOV says no step was taken");
            match intersect(o, d, max_d) {
                None => {
                    assert_eq!(depth, f32::INFINITY, "{ctx}: analytic miss, rendered depth {depth}");
                    assert_eq!(normal, Vec3::ZERO, "{ctx}: a miss has a zero normal");
                    assert_eq!(tag, -1.0, "{ctx}: a miss has material −1");
                }
                Some((t, surface, n)) => {
                    hits += 1;
                    spheres += (surface == Surface::Sphere) as usize;
                    assert!(depth.is_finite(), "{ctx}: analytic hit at t = {t} on the {surface:?}, rendered a miss");
                    assert!(
                        (depth as f64 - t).abs() <= 1e-3,
                        "{ctx}: depth {depth} vs analytic {t} on the {surface:?} (off by {})",
                        depth as f64 - t
                    );
                    let want_tag = if surface == Surface::Sphere { 1.0 } else { 2.0 };
                    if crease(o + d * t) {
                        excluded += 1;
                        reasons.push((px, py, "crease"));
                        continue;
                    }
                    assert!(
                        (normal.as_dvec3() - n).length() <= 1e-3,
                        "{ctx}: normal {normal:?} vs analytic {n:?} on the {surface:?}"
                    );
                    assert_eq!(tag, want_tag, "{ctx}: material of the {surface:?}");
                }
            }
        }
    }
    eprintln!(
        "{label}: {compared} pixels compared ({hits} hits, {spheres} on the sphere), {excluded} excluded: {reasons:?}"
    );
    // the comparison has teeth: both surfaces (and the sky, in perspective) are in the picture
    let n = (f.width * f.height) as usize;
    let sky = compared - hits;
    assert!(spheres > n / 20 && hits - spheres > n / 20, "{label}: a degenerate view");
    assert!(!expect_sky || sky > n / 20, "{label}: no sky in view");
    // and the exclusions stay tiny
    assert!(excluded * 200 <= n, "{label}: {excluded} of {n} pixels excluded (more than 0.5%)");
    (compared, excluded)
}

#[test]
fn depth_and_normals_match_the_analytic_intersections() {
    let scene = precise(scenes::sphere_scene());
    // the camera the docs promise for this scene
    assert_eq!(scene.camera.eye, Vec3::new(0.0, 1.5, -4.0));
    assert_eq!(scene.camera.target, Vec3::new(0.0, 1.0, 0.0));
    assert_eq!(scene.camera.projection, Projection::Perspective { fov_y: 45.0 });
    let f = render_aovs(&scene, W, H);
    assert_eq!((f.width, f.height, f.depth.len(), f.normal.len()), (W, H, (W * H) as usize, (W * H) as usize));
    compare_exactly(&scene, &f, "perspective 96x72", true);
    // an odd size, and one wider than the tile
    let f = render_aovs(&scene, 77, 41);
    compare_exactly(&scene, &f, "perspective 77x41", true);
    // and the plain path, without culling and pruning
    let f = render_aovs_unpruned(&scene, W, H);
    compare_exactly(&scene, &f, "perspective 96x72, no pruning", true);
}

#[test]
fn orthographic_depth_and_normals_match_too() {
    let mut scene = precise(scenes::sphere_scene());
    scene.camera.projection = Projection::Orthographic { view_height: 3.0 };
    let f = render_aovs(&scene, W, H);
    compare_exactly(&scene, &f, "orthographic 96x72", false);
    let f = render_aovs_unpruned(&scene, W, H);
    compare_exactly(&scene, &f, "orthographic 96x72, no pruning", false);
}

#[test]
fn aovs_come_from_the_centre_ray_at_any_spp() {
    let scene = precise(scenes::sphere_scene());
    let one = render_aovs(&scene, W, H);
    let mut four = scene.clone();
    four.settings.spp = 4;
    let f4 = render_aovs(&four, W, H);
    assert_eq!(f4.stats.spp, 4);
    for i in 0..(W * H) as usize {
        let (a, b) = (one.depth[i], f4.depth[i]);
        assert!(a == b || (a - b).abs() <= 1e-6, "pixel {i}: depth {a} at 1 spp, {b} at 4 spp");
        assert!((one.normal[i] - f4.normal[i]).length() <= 1e-6, "pixel {i}: normal differs at 4 spp");
        assert_eq!(one.material[i], f4.material[i], "pixel {i}: material differs at 4 spp");
    }
}

#[test]
fn the_scene_settings_keep_every_hit_within_epsilon_of_the_surface() {
    // The shipped settings (ε = 1e-3, 256 steps): every rendered hit lies on the
    // surface up to ε measured in the field, i.e. 0 ≤ (t_true − t)·|cos θ| ≤ ε;
    // a ray that the analytic answer says hits may be missed only by running out
    // of steps (the steps AOV shows the whole budget), which happens to rays that
    // graze the plane near the horizon (|d.y| < 0.05) or the sphere's outline.
    let scene = scenes::sphere_scene();
    let s = scene.settings.march;
    let f = render_aovs(&scene, W, H);
    let max_d = s.max_distance as f64;
    let eps = s.hit_epsilon as f64;
    let mut out_of_steps = 0;
    for py in 0..H {
        for px in 0..W {
            let i = (py * W + px) as usize;
            let (o, d) = pinned_ray(&scene, px, py, W, H);
            let ctx = format!("pixel ({px}, {py}), ray {o:?} + t·{d:?}: depth {}, steps {}", f.depth[i], f.steps[i]);
            if exclusion(o, d, max_d).is_some() {
                continue;
            }
            match (intersect(o, d, max_d), f.depth[i].is_finite()) {
                (Some((t, _, n)), true) => {
                    let gap = (t - f.depth[i] as f64) * n.dot(d).abs();
                    assert!((-1e-4..=eps + 1e-4).contains(&gap), "{ctx}: the hit is {gap} off the surface (ε = {eps})");
                }
                (Some((_, surface, n)), false) => {
                    assert_eq!(f.steps[i], s.max_steps, "{ctx}: a miss of an analytic hit, with steps left");
                    let grazing = match surface {
                        Surface::Plane => d.y.abs() < 0.05,
                        Surface::Sphere => n.dot(d).abs() < 0.05,
                    };
                    assert!(grazing, "{ctx}: ran out of steps on a ray that does not graze the {surface:?}");
                    out_of_steps += 1;
                }
                (None, true) => panic!("{ctx}: a hit where the analytic ray misses"),
                (None, false) => {}
            }
        }
    }
    eprintln!("shipped settings: {out_of_steps} grazing rays ran out of steps");
    assert!(out_of_steps * 20 <= (W * H) as usize, "{out_of_steps} rays ran out of steps: more than 5%");
}

#[test]
fn a_steep_part_elsewhere_does_not_move_the_hits() {
    // a squashed shape behind the camera has Lipschitz bound 1000; a union takes
    // its flattest part's bound and rescales the steep part to it, so the sphere
    // and the floor are still marched, and hit, as exact fields (with the steep
    // bound for the whole union they stopped where d / 1000 < ε, far in front)
    let mut scene = precise(scenes::sphere_scene());
    let steep = sdfray_field::sphere(0.2).scale_xyz(Vec3::new(1.0, 1.0, 0.001)).translate(Vec3::new(0.0, 1.5, -40.0));
    let l = steep.lipschitz();
    assert!((l - 1000.0).abs() < 0.1, "{l}");
    scene.field = scene.field.union(&steep);
    assert_eq!((scene.field.lipschitz(), scene.field.steepest()), (1.0, l));
    let f = render_aovs(&scene, W, H);
    compare_exactly(&scene, &f, "with a steep part behind the camera", true);
    let f = render_aovs_unpruned(&scene, W, H);
    compare_exactly(&scene, &f, "with a steep part behind the camera, no pruning", true);
}

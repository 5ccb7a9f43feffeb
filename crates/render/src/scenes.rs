//! The standard scenes, built through the Rust API: used by the CLI, tests,
//! benchmarks and the docs gallery.
//!
//! | name | what it exercises |
//! |---|---|
//! | `sphere` | one sphere on a plane: the analytic reference |
//! | `showcase` | the article's scene: spheres, a box, a ground plane, smooth blends, soft shadows, AO, reflections, fog |
//! | `columns` | infinite repetition; many glancing rays toward the horizon |
//! | `twist` | a twisted box: L > 1 near it, 1 for the floor |
//! | `terrain` | fBm displacement of a ground plane |
//! | `fractal` | a Mandelbulb distance estimator |
//! | `blobs-1000` | 1000 seeded random spheres (`blobs-N`: any count from 1 to 100 000) |
//!
//! Rejected: the standard scenes as script files only (the renderer's tests and
//! benchmarks would depend on the scene language); the explorer's starter scripts
//! are the same scenes, and a test keeps them equal.

use crate::camera::Camera;
use crate::light::{Light, LightKind, Shadows};
use crate::material::{Material, Pattern};
use crate::scene::Scene;
use crate::settings::{Fog, RenderSettings, Sky};
use glam::Vec3;
use sdfray_field::{Noise, Sdf, box3, capped_cylinder, mandelbulb, plane, round_box, sphere, torus};

/// Name and one-line description of every standard scene.
pub const SCENES: [(&str, &str); 7] = [
    ("sphere", "one sphere of radius 1 on the plane y = 0: the analytic reference"),
    (
        "showcase",
        "the article's scene: spheres, a box and a ground plane with smooth blends, soft shadows, AO, reflections and fog",
    ),
    ("columns", "an infinite grid of columns: repetition and glancing rays"),
    ("twist", "a twisted box (Lipschitz bound above 1 near it) on a checker floor"),
    ("terrain", "fBm-displaced terrain under a low sun"),
    ("fractal", "a Mandelbulb distance estimator"),
    ("blobs-1000", "1000 seeded random spheres"),
];

/// The most spheres `blobs-N` takes by name.
pub const MAX_BLOBS: usize = 100_000;

/// Why [`by_name`] found no scene of that name: the names it knows.
pub fn unknown(name: &str) -> String {
    let names: Vec<&str> = SCENES.iter().map(|s| s.0).collect();
    format!("unknown scene {name:?} (expected one of: {}, or blobs-N for N from 1 to {MAX_BLOBS})", names.join(", "))
}

/// A standard scene by name (and `blobs-N` for any `N` from 1 to [`MAX_BLOBS`]).
pub fn by_name(name: &str) -> Option<Scene> {
    // (the count as written plainly: `blobs-01` or `blobs-+5` would name a scene twice)
    if let Some(n) = name.strip_prefix("blobs-") {
        let plain = !n.is_empty() && !n.starts_with('0') && n.bytes().all(|b| b.is_ascii_digit());
        let n = n.parse::<usize>().ok().filter(|n| plain && (1..=MAX_BLOBS).contains(n))?;
        return Some(blobs(n, 1));
    }
    Some(match name {
        "sphere" => sphere_scene(),
        "showcase" => showcase(),
        "columns" => columns(),
        "twist" => twist(),
        "terrain" => terrain(),
        "fractal" => fractal(),
        _ => return None,
    })
}

fn checker_floor() -> Material {
    Material {
        color: Vec3::splat(0.75),
        specular: 0.05,
        pattern: Pattern::Checker { other: Vec3::splat(0.3), scale: 1.0 },
        ..Material::default()
    }
}

/// `sphere`: radius 1 at (0, 1, 0) on y = 0; eye (0, 1.5, −4), target (0, 1, 0), 45°.
pub fn sphere_scene() -> Scene {
    let field = sphere(1.0).translate(Vec3::new(0.0, 1.0, 0.0)).tag(1) | plane(Vec3::Y, 0.0).tag(2);
    Scene::new(field)
        .with_camera(Camera::look_at(Vec3::new(0.0, 1.5, -4.0), Vec3::new(0.0, 1.0, 0.0), 45.0))
        .with_lights(vec![Light::sun(Vec3::new(-0.5, 0.8, -0.4))])
        .with_material(1, Material { color: Vec3::new(0.9, 0.35, 0.2), ..Material::default() })
        .with_material(2, checker_floor())
}

/// The `showcase` field alone (about ten primitives), for benchmarks.
pub fn showcase_field() -> Sdf {
    let ball = sphere(1.0).translate(Vec3::new(0.0, 1.0, 0.0));
    let cube = round_box(Vec3::splat(0.75), 0.12).rotate_y(30.0).translate(Vec3::new(2.1, 0.75, 0.6));
    let blob = ball.smooth_union(&cube, 0.45).tag(1);
    let small = sphere(0.45)
        .translate(Vec3::new(-1.5, 0.45, -0.9))
        .smooth_union(&sphere(0.3).translate(Vec3::new(-1.05, 0.3, -1.35)), 0.25)
        .tag(2);
    let mirror = sphere(0.8).translate(Vec3::new(-2.3, 0.8, 1.4)).tag(3);
    let ring = torus(0.6, 0.15).rotate_x(70.0).translate(Vec3::new(0.9, 0.6, -1.6)).tag(4);
    let pillar = capped_cylinder(1.2, 0.25).translate(Vec3::new(3.4, 1.2, 2.6)).tag(4);
    let ground = plane(Vec3::Y, 0.0).tag(5);
    Sdf::union_all([blob, small, mirror, ring, pillar, ground])
}

/// `showcase`: the article's scene with every effect on.
pub fn showcase() -> Scene {
    let settings = RenderSettings {
        reflections: 2,
        fog: Some(Fog { color: Vec3::new(0.62, 0.7, 0.82), density: 0.012 }),
        ambient: 0.22,
        // floor rays near the horizon close in on the plane by a factor (1 − sin θ)
        // a step and need about ln(h/ε)/sin θ steps: 330 at 100 units. With 256
        // they run out and show sky, and whether a ray runs out then depends on
        // where its march starts (a culled one starts later), so the floor must
        // reach the fog within the budget
        march: sdfray_march::MarchSettings { max_steps: 512, ..Default::default() },
        sky: Sky { zenith: Vec3::new(0.18, 0.36, 0.75), horizon: Vec3::new(0.62, 0.7, 0.82), ground: Vec3::splat(0.3) },
        ..RenderSettings::default()
    };
    Scene::new(showcase_field())
        .with_camera(Camera::look_at(Vec3::new(0.5, 2.4, -6.5), Vec3::new(0.3, 0.8, 0.3), 42.0))
        .with_lights(vec![
            Light {
                intensity: 1.6,
                color: Vec3::new(1.0, 0.93, 0.82),
                shadows: Shadows::Soft { k: 12.0 },
                ..Light::sun(Vec3::new(-0.6, 0.75, -0.35))
            },
            Light {
                kind: LightKind::Point { position: Vec3::new(3.0, 3.0, -3.0) },
                color: Vec3::new(1.0, 0.85, 0.6),
                intensity: 3.0,
                shadows: Shadows::Hard,
            },
        ])
        .with_material(1, Material { color: Vec3::new(0.85, 0.25, 0.08), specular: 0.5, ..Material::default() })
        .with_material(
            2,
            Material { color: Vec3::new(0.08, 0.3, 0.85), specular: 0.6, shininess: 64.0, ..Material::default() },
        )
        .with_material(
            3,
            Material {
                color: Vec3::splat(0.9),
                specular: 0.9,
                shininess: 128.0,
                reflectivity: 0.7,
                ..Material::default()
            },
        )
        .with_material(4, Material { color: Vec3::new(0.12, 0.6, 0.2), ..Material::default() })
        .with_material(5, Material { reflectivity: 0.15, ..checker_floor() })
        .with_settings(settings)
}

/// `columns`: an infinite grid of columns seen from low down.
pub fn columns() -> Scene {
    let column = capped_cylinder(1.5, 0.3).round(0.05).translate(Vec3::new(0.0, 1.5, 0.0));
    let field = column.repeat(Vec3::new(3.0, 0.0, 3.0)).tag(1) | plane(Vec3::Y, 0.0).tag(2);
    let settings = RenderSettings {
        fog: Some(Fog { color: Vec3::new(0.75, 0.8, 0.9), density: 0.02 }),
        march: sdfray_march::MarchSettings { max_distance: 150.0, ..Default::default() },
        ..RenderSettings::default()
    };
    Scene::new(field)
        .with_camera(Camera::look_at(Vec3::new(1.5, 1.2, -1.5), Vec3::new(8.0, 1.5, 20.0), 60.0))
        .with_lights(vec![Light::sun(Vec3::new(-0.4, 0.6, -0.5))])
        .with_material(1, Material { color: Vec3::new(0.85, 0.8, 0.7), ..Material::default() })
        .with_material(2, checker_floor())
        .with_settings(settings)
}

/// `twist`: a box twisted about y (L > 1 near it; the union with the floor takes the floor's).
pub fn twist() -> Scene {
    let bar = box3(Vec3::new(0.5, 1.5, 0.5)).twist(1.2).translate(Vec3::new(0.0, 1.5, 0.0)).tag(1);
    let field = bar | plane(Vec3::Y, 0.0).tag(2);
    Scene::new(field)
        .with_camera(Camera::look_at(Vec3::new(0.0, 2.0, -5.0), Vec3::new(0.0, 1.4, 0.0), 45.0))
        .with_lights(vec![Light::sun(Vec3::new(-0.6, 0.7, -0.4))])
        .with_material(1, Material { color: Vec3::new(0.7, 0.3, 0.85), specular: 0.5, ..Material::default() })
        .with_material(2, checker_floor())
}

/// `terrain`: a ground plane displaced by planar fBm.
pub fn terrain() -> Scene {
    let noise = Noise::perlin(11).planar().frequency(0.35).fbm(5, 2.0, 0.5);
    let field = plane(Vec3::Y, 0.0).displace(&noise, 1.2).tag(1);
    let settings = RenderSettings {
        fog: Some(Fog { color: Vec3::new(0.72, 0.78, 0.88), density: 0.012 }),
        // the fBm's bound (6.25) divides every step, so rays grazing the far ridges
        // need about 700 steps to reach them: with 512 some ran out and showed sky
        march: sdfray_march::MarchSettings { max_distance: 80.0, max_steps: 1024, ..Default::default() },
        ao: None,
        ..RenderSettings::default()
    };
    let rock = Material {
        color: Vec3::new(0.45, 0.38, 0.3),
        specular: 0.05,
        pattern: Pattern::Noise { other: Vec3::new(0.35, 0.5, 0.25), noise: Noise::value(5).frequency(1.5) },
        ..Material::default()
    };
    Scene::new(field)
        .with_camera(Camera::look_at(Vec3::new(0.0, 3.0, -8.0), Vec3::new(0.0, 0.5, 4.0), 50.0))
        .with_lights(vec![Light { shadows: Shadows::Soft { k: 8.0 }, ..Light::sun(Vec3::new(-0.7, 0.35, 0.2)) }])
        .with_material(1, rock)
        .with_settings(settings)
}

/// `fractal`: a power-8 Mandelbulb.
pub fn fractal() -> Scene {
    let field = mandelbulb(8, 8).tag(1);
    let settings = RenderSettings {
        march: sdfray_march::MarchSettings { hit_epsilon: 5e-4, max_distance: 10.0, ..Default::default() },
        sky: Sky::flat(Vec3::new(0.08, 0.09, 0.12)),
        reflections: 0,
        ..RenderSettings::default()
    };
    Scene::new(field)
        .with_camera(Camera::look_at(Vec3::new(0.0, 1.3, -2.85), Vec3::ZERO, 45.0))
        .with_lights(vec![Light { shadows: Shadows::Soft { k: 8.0 }, ..Light::sun(Vec3::new(-0.5, 0.8, -0.6)) }])
        .with_material(1, Material { color: Vec3::new(0.85, 0.7, 0.45), specular: 0.4, ..Material::default() })
        .with_settings(settings)
}

/// `blobs-N`: `n` spheres of radius 0.03–0.12 with centres uniform in
/// [−0.8, 0.8]³ (seeded), seen orthographically over [−1, 1]³ from −z; `n`
/// is taken as 1 to [`MAX_BLOBS`] (as for every `blobs` scene).
pub fn blobs(n: usize, seed: u64) -> Scene {
    let spheres: Vec<Sdf> = blob_spheres(n, seed).into_iter().map(|(c, r)| sphere(r).translate(c)).collect();
    blobs_of(Sdf::union_all(spheres).tag(1))
        .with_material(1, Material { color: Vec3::new(0.8, 0.5, 0.3), ..Material::default() })
}

/// [`blobs`] with its spheres blended (`smooth_union_all` with radius `k`, a
/// balanced tree of blends), as blobby scenes are built: for measuring what
/// culling and pruning do through blends beside hard unions.
pub fn blobs_blended(n: usize, seed: u64, k: f32) -> Scene {
    let spheres: Vec<Sdf> = blob_spheres(n, seed).into_iter().map(|(c, r)| sphere(r).translate(c)).collect();
    blobs_of(Sdf::smooth_union_all(spheres, k).tag(1))
        .with_material(1, Material { color: Vec3::new(0.8, 0.5, 0.3), ..Material::default() })
}

/// [`blobs`] with a material of its own for every sphere (coloured by where it
/// is): a scene of `n` materials, for measuring what shading many materials
/// costs beside one.
pub fn blobs_in_colours(n: usize, seed: u64) -> Scene {
    let balls = blob_spheres(n, seed);
    let spheres: Vec<Sdf> =
        balls.iter().enumerate().map(|(i, (c, r))| sphere(*r).translate(*c).tag(1 + i as u32)).collect();
    let mut scene = blobs_of(Sdf::union_all(spheres));
    scene.materials = balls
        .iter()
        .enumerate()
        .map(|(i, (c, _))| {
            let color = (*c * 0.5 + 0.5).clamp(Vec3::ZERO, Vec3::ONE) * 0.8 + 0.1;
            (1 + i as u32, Material { color, ..Material::default() })
        })
        .collect();
    scene
}

/// The centres and radii of [`blobs`]'s spheres (1 to [`MAX_BLOBS`] of them).
fn blob_spheres(n: usize, seed: u64) -> Vec<(Vec3, f32)> {
    let mut rng = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = || {
        // xorshift64*
        rng ^= rng >> 12;
        rng ^= rng << 25;
        rng ^= rng >> 27;
        (rng.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32 / (1u64 << 24) as f32
    };
    (0..n.clamp(1, MAX_BLOBS))
        .map(|_| {
            let c = Vec3::new(next(), next(), next()) * 1.6 - 0.8;
            let r = 0.03 + 0.09 * next();
            (c, r)
        })
        .collect()
}

/// The blobs' camera, light and settings around `field`.
fn blobs_of(field: Sdf) -> Scene {
    let settings = RenderSettings { ao: None, reflections: 0, ..RenderSettings::default() };
    Scene::new(field)
        .with_camera(Camera::orthographic(Vec3::new(0.0, 0.0, -2.0), Vec3::ZERO, 2.0))
        .with_lights(vec![Light::sun(Vec3::new(-0.5, 0.7, -0.6))])
        .with_settings(settings)
}

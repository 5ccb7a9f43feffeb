//! Warnings before a render and after `sdfray check`: a scene that is valid but
//! probably not what its author meant. Each is a [`Warning`] on stderr, starting
//! `warning: `, and none stops the command. A scene file's warning is placed
//! at the call that gave what it is about (the `.camera(..)`, the `.settings(..)`,
//! the `.material(..)`, the call that made a part steep, the `scene(..)`), from
//! the script's
//! [`Sites`], with the line and a caret as errors show them.
//!
//! Rejected: refusing such scenes (each can be meant: an empty shape while a
//! scene is being built, a steep twist worth its cost), and checks that sample
//! the field over the image (a render's worth of work before the render).

use glam::Vec3;
use sdfray_field::{MaterialTape, Sdf};
use sdfray_march::{MarchSettings, Method};
use sdfray_render::{Compiled, Projection, Scene};
use sdfray_scene::{Site, Sites};

/// One warning: what it is about and what it says.
#[derive(Clone, Debug, PartialEq)]
pub struct Warning {
    /// The part of the scene it is about (which places it in the scene file).
    pub about: About,
    /// What it says (lowercase, no `warning: ` in front).
    pub text: String,
}

/// The part of a scene a [`Warning`] is about.
#[derive(Clone, Debug, PartialEq)]
pub enum About {
    /// The field as a whole (empty).
    Field,
    /// A steep part of the field.
    Steep,
    /// The march settings.
    March,
    /// The hit distance against the scene's size: where the script set it,
    /// else where it made the scene.
    Scale,
    /// The camera.
    Camera,
    /// Material tags (each that the warning names, by number).
    Tags(Vec<u32>),
    /// Tags given a material that no part carries (placed at the
    /// `scene.material(tag, ..)` that gave it).
    Unused(Vec<u32>),
}

impl Warning {
    fn new(about: About, text: String) -> Warning {
        Warning { about, text }
    }

    /// Where in the scene file the script gave what this warning is about (see
    /// [`Sites`]): nothing for march settings that the script never set (the
    /// flags' or the defaults').
    pub fn site<'a>(&self, sites: &'a Sites) -> Option<&'a Site> {
        match &self.about {
            About::Field => sites.made.as_ref(),
            About::Steep => sites.steep.as_ref().or(sites.made.as_ref()),
            About::March => sites.march.as_ref(),
            About::Scale => sites.march.as_ref().or(sites.made.as_ref()),
            About::Camera => sites.camera.as_ref(),
            About::Tags(tags) => tags.iter().find_map(|t| sites.tags.get(t)),
            About::Unused(tags) => tags.iter().find_map(|t| sites.unused.get(t)),
        }
    }

    /// The warning as printed: `warning: file:line:col: text` and the line with a
    /// caret, where the scene file gave what it is about (`sites`: a scene
    /// file's), else `warning: text`.
    pub fn shown(&self, sites: Option<&Sites>) -> String {
        match sites.and_then(|s| self.site(s)) {
            Some(site) => format!("warning: {}", site.show(&self.text)),
            None => self.to_string(),
        }
    }
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "warning: {}", self.text)
    }
}

/// Past this many steps a ray is worth a warning (a plain sphere tracer closes
/// on a surface 100 units away in a dozen).
const LONG_MARCH: f64 = 4096.0;

/// A count of steps as a warning shows it: whole, in exponent form past a
/// billion.
fn readable_steps(n: f64) -> String {
    if n < 1e9 { format!("{n:.0}") } else { format!("{n:.1e}") }
}

/// What to tell the user about settings whose rays need more steps than they
/// may take, or so many that the render crawls. With step scale s, a ray
/// heading straight at a surface D away keeps 1 − s of the distance each step,
/// so it comes within ε after ln(D / ε) / −ln(1 − s) steps; the estimate takes D =
/// `max_distance` (fixed steps: `max_distance / step`).
pub fn steps(m: &MarchSettings) -> Option<Warning> {
    // (in f64: 1 − s of a tiny s is 1 in f32)
    let need = match m.method {
        Method::Fixed { step } => f64::from(m.max_distance) / f64::from(step),
        _ if m.step_scale >= 1.0 => return None,
        _ => (f64::from(m.max_distance) / f64::from(m.hit_epsilon)).ln() / -(-f64::from(m.step_scale)).ln_1p(),
    };
    let cap = f64::from(m.max_steps);
    let how = match m.method {
        Method::Fixed { step } => format!("with fixed steps of {}", sdfray_field::readable(step)),
        _ => format!("with step_scale {}", sdfray_field::readable(m.step_scale)),
    };
    let head = format!(
        "{how} a ray needs about {} steps to cover max_distance {}",
        readable_steps(need),
        sdfray_field::readable(m.max_distance)
    );
    let text = match (need > cap, need.min(cap) > LONG_MARCH) {
        (false, false) => return None,
        (true, false) => Some(format!(
            "{head}, more than max_steps {}: rays stop short of surfaces that far, as misses (raise max_steps or the step)",
            m.max_steps
        )),
        (short, true) => Some(format!(
            "{head}{}: every such ray costs {:.0} evaluations of the field, so expect a slow render (a step_scale of 0.5 to 0.9 suits most fields)",
            if short { format!(" but may take only max_steps {}", m.max_steps) } else { String::new() },
            need.min(cap)
        )),
    };
    text.map(|t| Warning::new(About::March, t))
}

/// Past this share of its primary rays running out of steps near the eye, a
/// frame is worth a warning.
const OUT_OF_STEPS: f64 = 0.01;

/// What to tell the user after a render whose primary rays ran out of steps
/// within the nearer part of the range ([`sdfray_render::NEAR_RANGE`]) more than
/// [`OUT_OF_STEPS`] of the time: they are drawn as misses, so the sky shows
/// through where a surface may be (rays that graze a surface, or cross a steep
/// part, creep; no estimate before the render sees them). Rays that run out
/// farther off are mostly a floor's, grazing it toward the horizon: not counted.
pub fn out_of_steps(stats: &sdfray_render::Stats, m: &MarchSettings) -> Option<Warning> {
    let share = stats.out_of_steps_near as f64 / stats.rays.max(1) as f64;
    (share > OUT_OF_STEPS).then(|| {
        Warning::new(About::March, format!(
            "{:.1}% of the primary rays ran out of steps (max_steps {}) within {:.0}% of max_distance and are drawn as misses, the sky showing where a surface may be: raise max_steps (and step_scale, if it is below 1); the steps view shows where",
            100.0 * share,
            m.max_steps,
            100.0 * sdfray_render::NEAR_RANGE
        ))
    })
}

/// What to tell the user about a field whose steepest part has Lipschitz bound
/// `l` ([`sdfray_field::Sdf::steepest`]). A union rescales its steep parts to its
/// flattest part's bound, so the floor beside them is marched at full speed; but
/// near the steep part every step is still divided by its bound, and a ray stops
/// as a hit where the safe distance d / L drops below ε (Hart's rule), so that
/// part creeps and stops short of its surface.
pub fn lipschitz(l: f32) -> Option<Warning> {
    (l > sdfray_field::STEEP_PART).then(|| {
        Warning::new(About::Steep, format!(
            "part of the field has Lipschitz bound {l:.0}: near it every step is divided by {l:.0} and rays stop where d / {l:.0} < ε, so expect false hits in front of it and slow renders (a non-uniform scale or a strong twist or bend makes a part steep)"
        ))
    })
}

/// Whether the field's bounding box is empty on some axis: then no point is on
/// its surface (an intersection of shapes that do not overlap).
pub fn is_empty(field: &Sdf) -> bool {
    let b = field.bounds();
    b.min.cmpgt(b.max).any()
}

/// The warning for an empty field.
fn empty(field: &Sdf) -> Option<Warning> {
    is_empty(field).then(|| {
        Warning::new(
            About::Field,
            "the shape is empty (it intersects parts that do not overlap, or revolves a profile that lies wholly past the axis), so nothing will be drawn".into(),
        )
    })
}

/// The warnings for a 2D figure's field: steep, empty, or dressed in materials
/// that its picture does not show.
pub fn field(field: &Sdf) -> Vec<Warning> {
    lipschitz(field.steepest()).into_iter().chain(empty(field)).chain(undrawn_materials(field)).collect()
}

/// The warning for a 2D field with materials: a figure draws the distance, not
/// the surface, so they show nowhere.
fn undrawn_materials(field: &Sdf) -> Option<Warning> {
    let tags: Vec<u32> = field.tags().into_iter().filter(|t| *t != 0).collect();
    (field.dim() == sdfray_field::Dim::D2 && !tags.is_empty()).then(|| {
        Warning::new(About::Tags(tags), "a 2D figure draws its distance field, so its materials show nowhere (they dress 3D shapes: extrude or revolve it into a scene)".into())
    })
}

/// The warnings for a compiled 3D scene rendered at `aspect` (width ÷ height):
/// those of [`field`], marches too long for their settings ([`steps`]), a
/// camera inside or on a shape, tags no material was given for, and materials
/// no part shows.
pub fn scene(c: &Compiled, aspect: f32) -> Vec<Warning> {
    let mut out: Vec<Warning> = lipschitz(c.scene().field.steepest()).into_iter().collect();
    out.extend(besides_steepness(c, aspect));
    out
}

/// The aspect `sdfray check` warns for: that of `render`'s default size.
pub const DEFAULT_ASPECT: f32 = 960.0 / 540.0;

/// [`scene`]'s warnings but the steep one (which the explorer shows from its own
/// number, `steepest`).
pub fn besides_steepness(c: &Compiled, aspect: f32) -> Vec<Warning> {
    let (scene, mats) = (c.scene(), c.material_tape());
    let tags = &mats.tags;
    let mut out: Vec<Warning> =
        empty(&scene.field).into_iter().chain(steps(&scene.settings.march)).chain(epsilon_resolution(scene)).collect();
    out.extend(camera_start(c, aspect));
    // tag 0 is the default material, set or not (a set of the given tags: a
    // search of the list for each of 50 000 tags was quadratic)
    let given: std::collections::HashSet<u32> = scene.materials.iter().map(|(t, _)| *t).collect();
    // (a tag no part shows is that warning's, not this one's: it renders nowhere)
    let unseen = unseen_tags(mats);
    let hidden: std::collections::HashSet<u32> = unseen.iter().copied().collect();
    let bare: Vec<u32> =
        tags.iter().copied().filter(|t| *t != 0 && !given.contains(t) && !hidden.contains(t)).collect();
    if !bare.is_empty() {
        let (s, them) = if bare.len() == 1 { ("", "it renders") } else { ("s", "they render") };
        // (the first few by number, and how many more)
        let text = format!(
            "material tag{s} {} used but never given a material (scene(..).material(tag, #{{ .. }})): {them} with the default",
            few(bare.iter().map(|t| t.to_string()), bare.len())
        );
        out.push(Warning::new(About::Tags(bare), text));
    }
    out.extend(unseen_warning(scene, &unseen));
    out
}

/// The warning for the tags a scene file gave a material (`scene.material(tag,
/// ..)`) that no part carries: the materials show nowhere (a tag mistyped, or
/// the shape that took it left out of the scene).
pub fn unused_materials(sites: &Sites) -> Option<Warning> {
    let tags: Vec<u32> = sites.unused.keys().copied().collect();
    if tags.is_empty() {
        return None;
    }
    let (s, them, show) = if tags.len() == 1 { ("", "it", "it shows") } else { ("s", "them", "they show") };
    let text = format!(
        "material tag{s} {} given a material but no shape carries {them}: {show} nowhere (a shape takes a tag with .material(tag))",
        few(tags.iter().map(|t| t.to_string()), tags.len())
    );
    Some(Warning::new(About::Unused(tags), text))
}

/// The first few of `items` and how many more.
fn few(items: impl Iterator<Item = String>, n: usize) -> String {
    const SHOWN: usize = 8;
    let mut list: Vec<String> = items.take(SHOWN).collect();
    if n > SHOWN {
        list.push(format!("and {} more", n - SHOWN));
    }
    list.join(", ")
}

/// The tags of materials that every shape given them already had one for (as
/// the material tape weighs them): a shape keeps the first it is given (a
/// union's parts keep theirs, the others take the union's), so a later
/// `.material(..)` on it is never seen. (Its weight is 0 everywhere: the
/// material tape's output for it is the constant 0.)
fn unseen_tags(mats: &MaterialTape) -> Vec<u32> {
    (mats.tags.iter().enumerate())
        .filter(|(k, t)| **t != 0 && mats.tape.output_constant(1 + k) == Some(0.0))
        .map(|(_, t)| *t)
        .collect()
}

/// The warning for the [`unseen_tags`], naming each one's colour where the scene
/// gives it a material.
fn unseen_warning(scene: &Scene, unseen: &[u32]) -> Option<Warning> {
    if unseen.is_empty() {
        return None;
    }
    let named = unseen.iter().map(|t| match scene.materials.iter().find(|(m, _)| m == t) {
        Some((_, m)) => format!("{t} (color {:.3}, {:.3}, {:.3})", m.color.x, m.color.y, m.color.z),
        None => t.to_string(),
    });
    let (s, it) = if unseen.len() == 1 { ("", "it") } else { ("s", "them") };
    let text = format!(
        "material{s} {} never seen: every shape given {it} already had a material, and a shape keeps the first it is given (`s.material(a).material(b)` is `a`; dress the parts, or the whole shape once)",
        few(named, unseen.len())
    );
    Some(Warning::new(About::Tags(unseen.to_vec()), text))
}

/// Where the camera's rays start, if that is inside a shape or on a surface:
/// then they hit where they start (the first sample is nearer a surface than
/// the hit distance, over the Lipschitz bound, as the marcher asks), and those
/// pixels are flat. A perspective camera's rays all start at the eye; an
/// orthographic one's across its image plane (of an image of `aspect`),
/// searched by [`ortho_starts`].
fn camera_start(compiled: &Compiled, aspect: f32) -> Option<Warning> {
    let scene = compiled.scene();
    let (c, eps) = (&scene.camera, scene.settings.march.hit_epsilon);
    let inv_l = 1.0 / scene.field.lipschitz().max(1e-6);
    let (p, d, share) = match c.projection {
        Projection::Perspective { .. } => (c.eye, scene.field.eval_reference(c.eye), None),
        Projection::Orthographic { view_height } => {
            let o = ortho_starts(compiled, aspect, view_height)?;
            (o.at, o.distance, Some(o))
        }
    };
    // (three decimals near the scene; past a million, as every message shows numbers)
    let shown = |v: f32| if v.abs() < 1e6 { format!("{v:.3}") } else { sdfray_field::readable(v) };
    // (a hit distance as wide as the scene puts every eye "on a surface": that is ε's doing)
    // (placed at what caused it: the camera, or for a wide ε the march settings,
    // which a flag may have set)
    let (where_, fix, about) = match d {
        d if d < 0.0 => ("inside a shape".to_string(), "out".to_string(), About::Camera),
        d if d * inv_l < eps && d > 0.1 => (
            format!("within the hit distance ε = {} of a surface", sdfray_field::readable(eps)),
            "off it or lower ε".to_string(),
            About::March,
        ),
        // (a union divides a steep part's values by its bound: far from it, its
        // field can read within ε where the part is not: that part is the cause)
        d if d * inv_l < eps
            && d > 0.0
            && scene.field.steepest() > sdfray_field::STEEP_PART
            && d * scene.field.steepest() * inv_l >= eps =>
        {
            let l = scene.field.steepest();
            (
                "within ε of a surface as the field reads it".to_string(),
                format!(
                    "off it or make the part with Lipschitz bound {l:.0} less steep: the field reads that part's distance divided by {l:.0}, and the part may be up to {} away",
                    shown(d * l * inv_l)
                ),
                About::Steep,
            )
        }
        d if d * inv_l < eps => ("on a surface".to_string(), "off it".to_string(), About::Camera),
        _ => return None,
    };
    // (a distance that three decimals round to 0 is shown as it is)
    let shown_d = |v: f32| if v != 0.0 && v.abs() < 1e-3 { format!("{v:.2e}") } else { shown(v) };
    let (x, y, z, d) = (shown(p.x), shown(p.y), shown(p.z), shown_d(d));
    let text = match share {
        None => format!(
            "the camera is {where_} (distance {d} at the eye ({x}, {y}, {z})): every ray hits where it starts, so the image is flat; move the eye {fix}"
        ),
        Some(o) => {
            let pct = 100.0 * o.pixels as f64 / o.of as f64;
            let share = match (pct, o.complete) {
                (p, true) if p < 0.1 => "under 0.1%".to_string(),
                (p, true) => format!("{p:.1}%"),
                (p, false) if p < 0.1 => "some".to_string(),
                (p, false) => format!("at least {p:.1}%"),
            };
            format!(
                "part of the orthographic view starts {where_} ({share} of it, distance {d} at ({x}, {y}, {z})): those rays hit where they start, so that part of the image is flat; move the eye {fix} or lower the view height"
            )
        }
    };
    Some(Warning::new(about, text))
}

/// What to tell the user about a hit distance ε finer than `f32` resolves where
/// the rays go: a sample's position `o + t·d` is rounded to about 2⁻²³ of its
/// size, and so is the distance there, so a ray that must come within ε of a
/// surface farther than `ε / 2⁻²³` from the origin (or from an eye that far out)
/// may never do so, and ends a miss at its step limit.
fn epsilon_resolution(scene: &Scene) -> Option<Warning> {
    let eps = scene.settings.march.hit_epsilon;
    // the scene's scale: the eye's distance from the origin, and the bounded
    // field's extent (at least 1)
    let b = scene.field.bounds();
    let extent = if b.min.is_finite() && b.max.is_finite() { b.min.abs().max(b.max.abs()).max_element() } else { 0.0 };
    let scale = scene.camera.eye.length().max(extent).max(1.0);
    // (below one unit in the last place the distance's rounding decides: on the
    // unit sphere seen from 4.3 away, ε = 3e-7 loses a tenth of the hits and 1e-7
    // two thirds, while 1e-6 loses none)
    let finest = f32::EPSILON * scale;
    (eps < finest).then(|| {
        Warning::new(About::Scale, format!(
            "the hit distance ε = {} is below what f32 resolves at this scene's scale (about {finest:.1e} at {scale:.1} from the origin): rays may never come that close to a surface and end as misses (raise it, with --epsilon or the script's `march: #{{ hit_epsilon: .. }}` setting, to {finest:.1e} at the least, {:.1e} for a margin)",
            sdfray_field::readable(eps),
            8.0 * finest,
        ))
    })
}

/// What [`ortho_starts`] found: the deepest start sampled, and the share of the view
/// whose rays start within the hit distance of a surface or inside one.
struct OrthoStarts {
    at: Vec3,
    distance: f32,
    pixels: u64,
    of: u64,
    /// Whether every square was settled within the evaluation budget.
    complete: bool,
}

/// The notional image [`ortho_starts`] searches for a view of `aspect`: its
/// shorter side [`ORTHO_SIDE`] pixels (a band of a few rows at any render size
/// is seen), its longer side at most [`ORTHO_LONGEST`].
fn ortho_image(aspect: f32) -> (u32, u32) {
    let aspect = if aspect.is_finite() && aspect > 0.0 { aspect } else { 1.0 };
    let long = |k: f32| ((ORTHO_SIDE as f32 * k).round() as u32).clamp(ORTHO_SIDE, ORTHO_LONGEST);
    if aspect >= 1.0 { (long(aspect), ORTHO_SIDE) } else { (ORTHO_SIDE, long(1.0 / aspect)) }
}

/// The pixels of an orthographic view (the notional image [`ortho_image`])
/// whose rays start within the hit distance of a surface, found by a quadtree
/// over the view, largest squares first: each square's part inside the image is
/// sampled at its centre; it is clear where that distance, over the Lipschitz
/// bound, exceeds its half-diagonal plus ε, counted whole where it stays below
/// ε over all of it, and split otherwise, down to single pixels, sampled at
/// their centres as the renderer's rays are. A level's samples run through the
/// batch evaluator together (the tree walk of `eval_reference` took 130 ms for
/// 3000 spheres over a floor; the batch, 30). Rejected: a fixed grid of 81 rays,
/// which missed a floor cutting the bottom 4% of the showcase's view.
fn ortho_starts(c: &Compiled, aspect: f32, view_height: f32) -> Option<OrthoStarts> {
    let scene = c.scene();
    let eps = scene.settings.march.hit_epsilon;
    let inv_l = 1.0 / scene.field.lipschitz().max(1e-6);
    let (w, h) = ortho_image(aspect);
    let rays = scene.camera.rays(w, h);
    // (world units per pixel: the view's height over its rows)
    let px_world = view_height / h as f32;
    let mut side = 1u32;
    while side < w.max(h) {
        side *= 2;
    }
    let mut o = OrthoStarts {
        at: Vec3::ZERO,
        distance: f32::INFINITY,
        pixels: 0,
        of: u64::from(w) * u64::from(h),
        complete: true,
    };
    let mut eval = sdfray_field::BatchEval::new(c.tape());
    let mut budget = ORTHO_EVALS as usize;
    // the squares still to settle (corner and side in pixels), a level at a time,
    // largest first (so that a budget spent is spread over the whole view), each
    // level's samples evaluated together
    let mut level = vec![(0u32, 0u32, side)];
    while !level.is_empty() {
        level.retain(|&(x0, y0, _)| x0 < w && y0 < h);
        if level.len() > budget {
            level.truncate(budget);
            o.complete = false;
        }
        budget -= level.len();
        // the centre of each square's part inside the image (a single pixel's
        // centre where that is all of it)
        let parts: Vec<(u32, u32)> = level.iter().map(|&(x0, y0, n)| (n.min(w - x0), n.min(h - y0))).collect();
        let at: Vec<Vec3> = level
            .iter()
            .zip(&parts)
            .map(|(&(x0, y0, _), &(mw, mh))| {
                let (cx, cy) = (x0 as f32 + mw as f32 * 0.5, y0 as f32 + mh as f32 * 0.5);
                rays.ray(cx as u32, cy as u32, glam::Vec2::new(cx.fract(), cy.fract())).origin
            })
            .collect();
        let (xs, ys, zs): (Vec<f32>, Vec<f32>, Vec<f32>) = at.iter().map(|p| (p.x, p.y, p.z)).collect();
        let mut ds = vec![0.0; at.len()];
        eval.eval(&xs, &ys, &zs, &mut ds);
        let mut next = Vec::new();
        for (((&(x0, y0, n), &(mw, mh)), &p), &d) in level.iter().zip(&parts).zip(&at).zip(&ds) {
            if d < o.distance {
                (o.at, o.distance) = (p, d);
            }
            // the safe distance, and how far the part reaches from its centre
            let r = d * inv_l;
            let half = 0.5 * px_world * ((mw * mw + mh * mh) as f32).sqrt();
            if r - half >= eps {
                continue;
            }
            if mw * mh == 1 {
                o.pixels += u64::from(r < eps);
                continue;
            }
            if r + half < eps {
                o.pixels += u64::from(mw) * u64::from(mh);
                continue;
            }
            let k = n / 2;
            next.extend([(x0, y0, k), (x0 + k, y0, k), (x0, y0 + k, k), (x0 + k, y0 + k, k)]);
        }
        if !o.complete {
            break;
        }
        level = next;
    }
    (o.pixels > 0).then_some(o)
}

/// The shorter side of [`ortho_image`], in pixels.
const ORTHO_SIDE: u32 = 180;

/// The longer side of [`ortho_image`] at most, in pixels: the widest image
/// renders (`MAX_SIDE` by 1); the search is bounded by its budget.
const ORTHO_LONGEST: u32 = sdfray_render::MAX_SIDE * ORTHO_SIDE;

/// The most field evaluations [`ortho_starts`] takes (each is of the whole
/// field: a square per evaluation, most settled at once).
const ORTHO_EVALS: u32 = 8192;

#[cfg(test)]
mod tests {
    use super::*;
    use sdfray_field::{box3, plane, sphere};
    use sdfray_render::{Camera, Material};

    #[test]
    fn a_plain_scene_has_no_warnings() {
        for (name, _) in sdfray_render::scenes::SCENES {
            let s = sdfray_render::scenes::by_name(name).unwrap();
            let c = s.compile().unwrap();
            assert_eq!(scene(&c, DEFAULT_ASPECT), Vec::new(), "{name}");
        }
    }

    #[test]
    fn a_frame_whose_near_rays_ran_out_of_steps_says_so() {
        // the sphere scene with a budget too small to reach the floor near the eye
        let mut s = sdfray_render::scenes::sphere_scene();
        s.settings.march.max_steps = 8;
        let c = s.compile().unwrap();
        let f = sdfray_render::render(&c, &sdfray_render::RenderOptions::new(32, 24), &|_, _| {}).unwrap();
        let w = out_of_steps(&f.stats, &s.settings.march).expect("a warning").to_string();
        assert!(w.contains("of the primary rays ran out of steps (max_steps 8) within 40% of max_distance"), "{w}");
        // with its own budget only the horizon's grazing rays run out, far off,
        // even on a small image, where they are many: no warning
        let c = sdfray_render::scenes::sphere_scene().compile().unwrap();
        let f = sdfray_render::render(&c, &sdfray_render::RenderOptions::new(24, 12), &|_, _| {}).unwrap();
        assert!(f.stats.out_of_steps * 50 > f.stats.rays, "{:?}", f.stats);
        assert_eq!(out_of_steps(&f.stats, &c.scene().settings.march), None, "{:?}", f.stats);
    }

    #[test]
    fn marches_too_long_for_their_settings_are_named() {
        let with = |f: &dyn Fn(&mut MarchSettings)| {
            let mut m = MarchSettings::default();
            f(&mut m);
            steps(&m).map(|w| w.to_string())
        };
        // plain and careful marches need a few dozen steps
        assert_eq!(with(&|_| {}), None);
        assert_eq!(with(&|m| m.step_scale = 0.5), None);
        assert_eq!(with(&|m| m.method = Method::Relaxed { omega: 1.6 }), None);
        assert_eq!(with(&|m| m.method = Method::Fixed { step: 0.5 }), None);
        // ln(1e5) / -ln(0.98) = 570 steps, past the default 256
        let w = with(&|m| m.step_scale = 0.02).unwrap();
        assert!(w.starts_with("warning: with step_scale 0.02 a ray needs about 570 steps to cover max_distance 100, more than max_steps 256: rays stop short"), "{w}");
        let w = with(&|m| m.method = Method::Fixed { step: 0.01 }).unwrap();
        assert!(w.starts_with("warning: with fixed steps of 0.01 a ray needs about 10000 steps"), "{w}");
        // enough steps allowed, but a crawl
        let w = with(&|m| (m.step_scale, m.max_steps) = (0.002, 20_000)).unwrap();
        assert!(w.contains("about 5751 steps to cover max_distance 100: every such ray costs 5751 evaluations"), "{w}");
        // a range of 1e30 over an epsilon of 1e-10: counted in f64, not inf
        let w = with(&|m| (m.max_distance, m.hit_epsilon, m.step_scale) = (1e30, 1e-10, 0.1)).unwrap();
        assert!(
            w.starts_with("warning: with step_scale 0.1 a ray needs about 874 steps to cover max_distance 1e30"),
            "{w}"
        );
        // both (the script that ran for a minute at 320x240)
        let w = with(&|m| (m.step_scale, m.max_steps) = (1e-6, 1_000_000)).unwrap();
        assert!(w.contains("but may take only max_steps 1000000: every such ray costs 1000000 evaluations"), "{w}");
    }

    /// The quadtree's share of an orthographic view that starts inside or on a
    /// shape is the count of every pixel's own start, on seeded random scenes of
    /// spheres and a tilted floor.
    #[test]
    fn the_orthographic_search_counts_what_every_pixel_would() {
        // (xorshift32: the same scenes on every run)
        let mut seed = 0x9e37_79b9u32;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed as f32 / u32::MAX as f32
        };
        let mut seen = 0;
        for case in 0..12 {
            let mut field = plane(Vec3::new(0.2 * next() - 0.1, 1.0, 0.3 * next()).normalize(), 1.5 * next());
            for _ in 0..1 + case % 4 {
                let c = Vec3::new(8.0 * next() - 4.0, 4.0 * next(), 4.0 * next() - 2.0);
                field = field | sphere(0.2 + 1.5 * next()).translate(c);
            }
            let mut s = Scene::new(field).with_camera(Camera::orthographic(
                Vec3::new(4.0 * next() - 2.0, 1.0 + 2.0 * next(), 0.0),
                Vec3::new(0.0, 1.0, 5.0),
                2.0 + 6.0 * next(),
            ));
            s.settings.march.hit_epsilon = 0.001;
            let Projection::Orthographic { view_height } = s.camera.projection else { unreachable!() };
            let aspect = 0.5 + 1.5 * next();
            let (w, h) = ortho_image(aspect);
            let rays = s.camera.rays(w, h);
            let l = s.field.lipschitz();
            let compiled = s.compile().unwrap();
            let mut pe = sdfray_field::PointEval::new(compiled.tape());
            let every = (0..w * h)
                .filter(|i| pe.eval(rays.ray(i % w, i / w, glam::Vec2::splat(0.5)).origin) / l < 0.001)
                .count() as u64;
            let found = ortho_starts(&compiled, aspect, view_height);
            let (pixels, of) = found.as_ref().map_or((0, u64::from(w * h)), |o| (o.pixels, o.of));
            assert_eq!(of, u64::from(w * h), "case {case}");
            assert!(found.as_ref().is_none_or(|o| o.complete), "case {case}: over budget");
            // (a pixel centre within rounding of a surface may go either way)
            assert!(
                pixels.abs_diff(every) <= 2,
                "case {case}: the quadtree found {pixels} pixels, every pixel {every}"
            );
            seen += usize::from(every > 0);
        }
        // (the cases hold views with such starts and views without)
        assert!((3..12).contains(&seen), "{seen} of 12 views start inside");
        // a view wholly inside, deep or not, wide or tall: every pixel, with the
        // deepest start found (the first square's centre lay outside the image,
        // and went unrecorded)
        for (radius, aspect) in [(3.0, 16.0 / 9.0), (100.0, 16.0 / 9.0), (100.0, 0.25), (1e6, 40.0)] {
            let s = Scene::new(sphere(radius)).with_camera(Camera::orthographic(
                Vec3::new(0.0, 0.0, -2.0),
                Vec3::ZERO,
                2.0,
            ));
            let o = ortho_starts(&s.compile().unwrap(), aspect, 2.0).expect("a view inside a sphere starts inside it");
            assert_eq!((o.pixels, o.complete), (o.of, true), "radius {radius}, aspect {aspect}");
            // (the first sample is the view's centre, 2 from the sphere's)
            assert!((o.distance - (2.0 - radius)).abs() <= 1e-6 * radius, "radius {radius}: {}", o.distance);
        }
    }

    #[test]
    fn each_warning_names_its_cause() {
        let ball = sphere(1.0).translate(Vec3::Y);
        let inside = Scene::new(ball.clone() | plane(Vec3::Y, 0.0)).with_camera(Camera::look_at(
            Vec3::new(0.0, 1.2, 0.0),
            Vec3::new(0.0, 1.0, 5.0),
            40.0,
        ));
        let w = warn(&inside, DEFAULT_ASPECT);
        assert!(w.len() == 1 && w[0].contains("the camera is inside a shape (distance -0.800"), "{w:?}");
        // on a surface (the eye on a column's top)
        let on =
            Scene::new(plane(Vec3::Y, 0.0)).with_camera(Camera::look_at(Vec3::ZERO, Vec3::new(0.0, 1.0, 5.0), 40.0));
        let w = warn(&on, DEFAULT_ASPECT);
        assert!(w.len() == 1 && w[0].contains("the camera is on a surface (distance 0.000 at"), "{w:?}");
        // a steep part rescaled in a union reads near from afar: named as the cause
        let twisted = box3(Vec3::ONE).twist(10000.0) | plane(Vec3::Y, 0.0);
        let w = warn(&Scene::new(twisted), DEFAULT_ASPECT);
        assert!(
            w.iter().any(|w| w.contains("the camera is within ε of a surface as the field reads it (distance 3.3")
                && w.contains("move the eye off it or make the part with Lipschitz bound 14142 less steep: the field reads that part's distance divided by 14142, and the part may be up to 4.7")),
            "{w:?}"
        );
        // an ε as wide as the scene: the eye is not on a surface, it is within ε
        let mut wide = Scene::new(ball.clone());
        wide.settings.march.hit_epsilon = 1e6;
        let w = warn(&wide, DEFAULT_ASPECT);
        assert!(w.iter().any(|w| w.contains("the camera is within the hit distance ε = 1e6 of a surface")), "{w:?}");
        assert!(w.iter().any(|w| w.contains("move the eye off it or lower ε")), "{w:?}");
        // an ε finer than f32 resolves at the scene's scale (the eye 5 out), but not
        // one a little coarser
        for (eps, warned) in [(1e-30, true), (3e-7, true), (1e-6, false)] {
            let mut fine =
                Scene::new(ball.clone()).with_camera(Camera::look_at(Vec3::new(0.0, 0.0, -5.0), Vec3::ZERO, 40.0));
            fine.settings.march.hit_epsilon = eps;
            let w = warn(&fine, DEFAULT_ASPECT);
            assert_eq!(
                w.iter().any(|w| w.contains("is below what f32 resolves at this scene's scale")),
                warned,
                "{eps}: {w:?}"
            );
        }
        // an orthographic camera's rays start across its view: the ball's
        // centre and the floor below hold some of them, a view in front of the
        // ball none
        let mut ortho = inside.clone();
        ortho.camera.projection = Projection::Orthographic { view_height: 6.0 };
        let w = warn(&ortho, DEFAULT_ASPECT);
        assert!(
            w.len() == 1 && w[0].starts_with("warning: part of the orthographic view starts inside a shape ("),
            "{w:?}"
        );
        assert!(w[0].contains(" (34.9% of it, distance -1.465 at ("), "{w:?}");
        ortho.camera = Camera::orthographic(Vec3::new(0.0, 1.0, -3.0), Vec3::new(0.0, 1.0, 0.0), 1.5);
        assert_eq!(warn(&ortho, DEFAULT_ASPECT), Vec::<String>::new());
        // an eye under the floor: all of the view
        let under = Scene::new(plane(Vec3::Y, 0.0)).with_camera(Camera::orthographic(
            Vec3::new(0.0, -10.0, -3.0),
            Vec3::new(0.0, -10.0, 0.0),
            2.0,
        ));
        let w = warn(&under, DEFAULT_ASPECT);
        assert!(w.len() == 1 && w[0].contains("starts inside a shape (100.0% of it, distance -10.000 at ("), "{w:?}");
        // the view is the image's: a post beside a portrait image is out of it
        let post = sdfray_field::box3(Vec3::new(0.1, 2.0, 1.0)).translate(Vec3::new(1.0, 1.0, -3.0));
        ortho.field = post;
        assert!(warn(&ortho, 2.0)[0].starts_with("warning: part of the orthographic view starts inside"));
        assert_eq!(warn(&ortho, 0.5), Vec::<String>::new());

        // a 2D figure's materials are drawn nowhere
        let disc = sdfray_field::circle(1.0);
        assert_eq!(field(&disc), Vec::new());
        let w = texts(field(&(disc.tag(2) | sdfray_field::circle(0.5).translate(Vec3::X))));
        assert!(
            w.len() == 1 && w[0].starts_with("warning: a 2D figure draws its distance field, so its materials"),
            "{w:?}"
        );

        let empty = ball.intersect(&sphere(1.0).translate(Vec3::new(5.0, 0.0, 0.0)));
        assert!(is_empty(&empty));
        assert!(field(&empty)[0].text.contains("the shape is empty"));
        assert!(!is_empty(&ball.subtract(&sphere(0.5))));

        let tagged = Scene::new(ball.tag(7) | plane(Vec3::Y, 0.0).tag(3).tag(3)).with_material(3, Material::default());
        let w = warn(&tagged, DEFAULT_ASPECT);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].starts_with("warning: material tag 7 used but never given a material"), "{w:?}");
        let w = warn(&Scene::new(ball.tag(7) | ball.tag(8)), DEFAULT_ASPECT);
        assert!(w[0].contains("material tags 7, 8 used") && w[0].contains("they render"), "{w:?}");

        // a second material on a shape that has one is never seen; on a union
        // it dresses the part without one
        let red = Material { color: Vec3::X, ..Material::default() };
        let twice = Scene::new(ball.tag(1).tag(2) | plane(Vec3::Y, 0.0).tag(3))
            .with_material(1, Material::default())
            .with_material(2, red.clone())
            .with_material(3, Material::default());
        let w = warn(&twice, DEFAULT_ASPECT);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].starts_with(
                "warning: material 2 (color 1.000, 0.000, 0.000) never seen: every shape given it already had"
            ),
            "{w:?}"
        );
        // (one that was never given a material either is only unseen)
        let w =
            warn(&Scene::new(ball.tag(3).tag(4) | plane(Vec3::Y, 0.0)).with_material(3, red.clone()), DEFAULT_ASPECT);
        assert!(w.len() == 1 && w[0].starts_with("warning: material 4 never seen"), "{w:?}");
        let parts = Scene::new((ball.tag(1) | plane(Vec3::Y, 0.0)).tag(2))
            .with_material(1, Material::default())
            .with_material(2, red);
        assert_eq!(warn(&parts, DEFAULT_ASPECT), Vec::<String>::new());
    }

    /// The warnings of a scene as `render` gives them.
    fn warn(s: &Scene, aspect: f32) -> Vec<String> {
        texts(scene(&s.compile().unwrap(), aspect))
    }

    fn texts(w: Vec<Warning>) -> Vec<String> {
        w.iter().map(Warning::to_string).collect()
    }
}

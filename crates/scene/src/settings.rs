//! `scene.settings(#{ .. })`: render settings from a map whose keys are the
//! fields of [`RenderSettings`] (and of `MarchSettings` under `march`).
//!
//! A map keeps scripts short (`#{ spp: 4, reflections: 2 }`) and every key not
//! given keeps its value; unknown keys are errors with the nearest valid key, so
//! a typo never silently does nothing. The key lists here drive both the parser
//! and the docs. Rejected: one setter method per setting (`.spp(4)`), which
//! doubles the function table and splits the settings docs across it.

use crate::error::{ErrorKind, Fault};
use crate::materials::{Key, color, num, past_u32, unknown_key, whole};
use crate::table::Call;
use crate::values::describe;
use rhai::Dynamic;
use sdfray_field::GradientMethod;
use sdfray_march::{MarchSettings, Method};
use sdfray_render::{AmbientOcclusion, Fog, RenderSettings, Sky, Tonemap};

/// The relaxation factor `"relaxed"` starts with (the command line's default too).
pub const DEFAULT_OMEGA: f32 = Method::DEFAULT_OMEGA;

/// The step length `"fixed"` starts with (the command line's default too).
pub const DEFAULT_STEP: f32 = Method::DEFAULT_STEP;

/// The keys of `settings(#{ .. })`.
pub const SETTINGS_KEYS: [Key; 12] = [
    Key { name: "march", accepts: "map", doc: "marching settings (see below)" },
    Key {
        name: "normals",
        accepts: "string",
        doc: "normal estimator: `\"tetrahedron\"` (or `\"tetra\"`, as the CLI's `--normals` names it; 4 evaluations), `\"forward\"` (4) or `\"central\"` (6)",
    },
    Key { name: "normal_epsilon", accepts: "float", doc: "normal estimation step" },
    Key {
        name: "ao",
        accepts: "ao / bool",
        doc: "ambient occlusion: `ao(samples, distance, strength)`, `true` (defaults) or `false` (off)",
    },
    Key { name: "reflections", accepts: "int", doc: "maximum reflection depth, 0 to 8 (0: no reflections)" },
    Key { name: "fog", accepts: "fog / bool", doc: "distance fog: `fog(color, density)` or `false` (off)" },
    Key { name: "sky", accepts: "sky / color", doc: "the background: `sky(zenith, horizon, ground)` or one colour" },
    Key { name: "ambient", accepts: "float", doc: "ambient (sky) light on surfaces" },
    Key { name: "tonemap", accepts: "string", doc: "`\"aces\"`, `\"reinhard\"` or `\"clamp\"`" },
    Key { name: "exposure", accepts: "float", doc: "exposure multiplier before tone mapping" },
    Key { name: "spp", accepts: "int", doc: "samples per pixel (stratified), 1 to 1024" },
    Key { name: "shadow_steps", accepts: "int", doc: "most steps a shadow ray takes (1 to 10000)" },
];

/// The keys of `settings(#{ march: #{ .. } })`.
pub const MARCH_KEYS: [Key; 7] = [
    Key { name: "hit_epsilon", accepts: "float", doc: "a hit when the safe distance falls below this" },
    Key { name: "max_distance", accepts: "float", doc: "a miss when the ray has travelled this far" },
    Key { name: "max_steps", accepts: "int", doc: "a miss after this many steps" },
    Key {
        name: "method",
        accepts: "string",
        doc: "`\"sphere\"` (sphere tracing), `\"relaxed\"` (over-relaxed, see `omega`) or `\"fixed\"` (see `step`)",
    },
    Key {
        name: "omega",
        accepts: "float",
        doc: "relaxation factor in [1, 2); needs `\"relaxed\"`, set in the same map or an earlier `settings`",
    },
    Key {
        name: "step",
        accepts: "float",
        doc: "step length; needs `\"fixed\"`, set in the same map or an earlier `settings`",
    },
    Key { name: "step_scale", accepts: "float", doc: "safety factor on every step, in (0, 1]" },
];

fn word(ctx: &str, key: &str, v: &Dynamic) -> Result<String, Fault> {
    v.clone().into_string().map_err(|_| Fault {
        kind: ErrorKind::Arguments,
        message: format!("{ctx}: {key} must be a string, got {}", describe(v)),
    })
}

fn one_of<T: Copy>(ctx: &str, key: &str, v: &Dynamic, options: &[(&str, T)]) -> Result<T, Fault> {
    let w = word(ctx, key, v)?;
    options.iter().find(|(n, _)| *n == w).map(|(_, t)| *t).ok_or_else(|| {
        let names: Vec<String> = options.iter().map(|(n, _)| format!("{n:?}")).collect();
        Fault {
            kind: ErrorKind::Value,
            message: format!(
                "{ctx}: {key} must be one of {}, got {w:?}{}",
                names.join(", "),
                crate::error::suggest(&w, options.iter().map(|(n, _)| *n))
            ),
        }
    })
}

fn apply_march(m: &mut MarchSettings, map: &rhai::Map, big: &mut Vec<i64>) -> Result<(), Fault> {
    let ctx = "settings.march";
    let mut method: Option<String> = None;
    let (mut omega, mut step) = (None, None);
    for (k, v) in map {
        match k.as_str() {
            "hit_epsilon" => m.hit_epsilon = num(ctx, k, v)?,
            "max_distance" => m.max_distance = num(ctx, k, v)?,
            "max_steps" => m.max_steps = whole(ctx, k, v, big)?,
            "step_scale" => m.step_scale = num(ctx, k, v)?,
            "method" => method = Some(word(ctx, k, v)?),
            "omega" => omega = Some(num(ctx, k, v)?),
            "step" => step = Some(num(ctx, k, v)?),
            other => return Err(unknown_key(ctx, other, &MARCH_KEYS)),
        }
    }
    let current = match m.method {
        Method::Sphere => "sphere",
        Method::Relaxed { .. } => "relaxed",
        Method::Fixed { .. } => "fixed",
    };
    let name = method.clone().unwrap_or_else(|| current.to_string());
    let bad = |message: String| Fault { kind: ErrorKind::Value, message };
    m.method = match name.as_str() {
        "sphere" => Method::Sphere,
        "relaxed" => Method::Relaxed {
            omega: omega.unwrap_or(match m.method {
                Method::Relaxed { omega } => omega,
                _ => DEFAULT_OMEGA,
            }),
        },
        "fixed" => Method::Fixed {
            step: step.unwrap_or(match m.method {
                Method::Fixed { step } => step,
                _ => DEFAULT_STEP,
            }),
        },
        other => {
            return Err(bad(format!(
                "{ctx}: method must be one of \"sphere\", \"relaxed\", \"fixed\", got {other:?}{}",
                crate::error::suggest(other, ["sphere", "relaxed", "fixed"])
            )));
        }
    };
    if omega.is_some() && name != "relaxed" {
        return Err(bad(format!("{ctx}: omega needs method \"relaxed\" ({})", method_note(&method, &name, "relaxed"))));
    }
    if step.is_some() && name != "fixed" {
        return Err(bad(format!("{ctx}: step needs method \"fixed\" ({})", method_note(&method, &name, "fixed"))));
    }
    Ok(())
}

/// Why a method's parameter does not apply: the map set another method, or the
/// method it carries on is another.
fn method_note(set: &Option<String>, name: &str, needs: &str) -> String {
    match set {
        Some(_) => format!("this map sets method {name:?}"),
        None => format!("the method is {name:?}: set method: \"{needs}\" in this map"),
    }
}

/// Apply a settings map to `s`, then validate the result.
pub(crate) fn apply(c: &Call, s: &mut RenderSettings, map: &rhai::Map) -> Result<(), Fault> {
    let ctx = "settings";
    // (whole numbers `u32` cannot hold, each held as its own number from `u32::MAX`
    // down: see `whole`)
    let mut big = Vec::new();
    for (k, v) in map {
        match k.as_str() {
            "march" => match v.read_lock::<rhai::Map>() {
                Some(m) => apply_march(&mut s.march, &m, &mut big)?,
                None => {
                    return Err(c.wrong(format!(
                        "march must be an object map #{{ hit_epsilon: .., .. }}, got {}",
                        describe(v)
                    )));
                }
            },
            "normals" => {
                s.normals = one_of(
                    ctx,
                    k,
                    v,
                    &[
                        ("tetrahedron", GradientMethod::Tetrahedron),
                        ("tetra", GradientMethod::Tetrahedron),
                        ("forward", GradientMethod::Forward),
                        ("central", GradientMethod::Central),
                    ],
                )?
            }
            "normal_epsilon" => s.normal_epsilon = num(ctx, k, v)?,
            "ao" => {
                s.ao = if let Some(ao) = v.read_lock::<AmbientOcclusion>() {
                    Some(*ao)
                } else if let Ok(b) = v.as_bool() {
                    b.then(AmbientOcclusion::default)
                } else if v.is_unit() {
                    None
                } else {
                    return Err(c.wrong(format!("ao must be ao(..), true or false, got {}", describe(v))));
                }
            }
            "reflections" => s.reflections = whole(ctx, k, v, &mut big)?,
            "fog" => {
                s.fog = if let Some(f) = v.read_lock::<Fog>() {
                    Some(*f)
                } else if v.as_bool() == Ok(false) || v.is_unit() {
                    None
                } else {
                    return Err(c.wrong(format!("fog must be fog(color, density) or false, got {}", describe(v))));
                }
            }
            "sky" => {
                s.sky = if let Some(sky) = v.read_lock::<Sky>() {
                    *sky
                } else if crate::values::to_vec3(v).is_some() {
                    let col = color(ctx, k, v)?;
                    // (one colour: named as the sky, not as the first of its three)
                    if !sdfray_render::color::in_range(col) {
                        return Err(c.bad(sdfray_render::color::out_of_range("sky", col)));
                    }
                    Sky::flat(col)
                } else {
                    return Err(c.wrong(format!("sky must be sky(..) or a colour, got {}", describe(v))));
                }
            }
            "ambient" => s.ambient = num(ctx, k, v)?,
            "tonemap" => {
                s.tonemap = one_of(
                    ctx,
                    k,
                    v,
                    &[("aces", Tonemap::Aces), ("reinhard", Tonemap::Reinhard), ("clamp", Tonemap::Clamp)],
                )?
            }
            "exposure" => s.exposure = num(ctx, k, v)?,
            "spp" => s.spp = whole(ctx, k, v, &mut big)?,
            "shadow_steps" => s.shadow_steps = whole(ctx, k, v, &mut big)?,
            other => return Err(unknown_key(ctx, other, &SETTINGS_KEYS)),
        }
    }
    s.validate().map_err(|m| Fault { kind: ErrorKind::Value, message: past_u32(format!("settings: {m}"), &big) })?;
    // (every whole-number setting's range ends far below `u32::MAX`; were one not
    // to, the value is still refused)
    match big.first() {
        Some(x) => Err(Fault { kind: ErrorKind::Value, message: format!("settings: {x} is out of range") }),
        None => Ok(()),
    }
}

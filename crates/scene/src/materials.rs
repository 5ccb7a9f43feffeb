//! Materials in scripts: `shape.material(#{ color: .., specular: .. })` parses the
//! map into a [`Material`], gives it a tag and registers it for the scene.
//!
//! Equal materials share one tag, so `a.material(gold)` and `b.material(gold)`
//! (or two equal maps) are one material, as in the Rust scenes; numeric tags
//! (`shape.material(7)` with `scene.material(7, ..)`) are the Rust API's and never
//! collide with allocated ones. Rejected: a `material(..)` constructor returning a
//! handle, which makes every script name each material twice and still needs the
//! map form for one-off colours.

use crate::error::{ErrorKind, Fault};
use crate::table::Call;
use crate::values::{Kind, Val, convert, describe, describe_bad};
use rhai::Dynamic;
use sdfray_render::{MAX_EXACT_TAG, Material, Pattern, Sky};

/// A key of a settings-like map, for parsing and the docs.
#[derive(Clone, Copy, Debug)]
pub struct Key {
    /// The key (the Rust field's name).
    pub name: &'static str,
    /// What it accepts, for the docs.
    pub accepts: &'static str,
    /// What it does.
    pub doc: &'static str,
}

/// The keys of a material map.
pub const MATERIAL_KEYS: [Key; 7] = [
    Key { name: "color", accepts: "color", doc: "base colour, linear RGB" },
    Key { name: "diffuse", accepts: "float", doc: "diffuse (Lambert) weight" },
    Key { name: "specular", accepts: "float", doc: "specular (Blinn-Phong) weight" },
    Key { name: "shininess", accepts: "float", doc: "Blinn-Phong exponent, 1 to 10000" },
    Key { name: "reflectivity", accepts: "float", doc: "mirror reflection weight, 0 to 1 (needs `reflections` > 0)" },
    Key {
        name: "metallic",
        accepts: "float",
        doc: "how much the reflection takes the base colour, 0 (a clear coat: glass, lacquer) to 1 (a metal: gold reflects in gold)",
    },
    Key { name: "pattern", accepts: "pattern", doc: "`checker(..)`, `noise_pattern(..)` or `\"solid\"`" },
];

/// Convert one map entry to `kind`, with a message naming the map and the key.
pub(crate) fn entry(ctx: &str, key: &str, kind: Kind, v: &Dynamic) -> Result<Val, Fault> {
    convert(kind, v).ok_or_else(|| Fault {
        kind: ErrorKind::Arguments,
        message: format!("{ctx}: {key} must be {}, got {}", kind.expected(), describe_bad(kind, v)),
    })
}

pub(crate) fn num(ctx: &str, key: &str, v: &Dynamic) -> Result<f32, Fault> {
    match entry(ctx, key, Kind::Float, v)? {
        Val::F(x) => Ok(x),
        _ => unreachable_kind(ctx),
    }
}

/// A whole-number setting. The setting's own range is checked where it is used;
/// one that `u32` cannot hold, negative or past it (or within [`HELD`] of its
/// largest), is held as a number from `u32::MAX` down, one for each such
/// setting, past every such range, and noted in `big`, so that that check
/// names the range, in the words it names every value out of it with, and
/// [`past_u32`] puts the value written back into its message.
pub(crate) fn whole(ctx: &str, key: &str, v: &Dynamic, big: &mut Vec<i64>) -> Result<u32, Fault> {
    match entry(ctx, key, Kind::Int, v)? {
        Val::I(x) if (x < 0 || x > i64::from(u32::MAX - HELD)) && big.len() < HELD as usize => {
            big.push(x);
            Ok(u32::MAX - (big.len() as u32 - 1))
        }
        Val::I(x) => u32::try_from(x)
            .map_err(|_| Fault { kind: ErrorKind::Value, message: format!("{ctx}: {key} is out of range, got {x}") }),
        _ => unreachable_kind(ctx),
    }
}

/// How many whole-number settings one map may hold out of `u32` (more than it has).
const HELD: u32 = 16;

/// A range check's message about a setting [`whole`] held, with the value
/// written in its place.
pub(crate) fn past_u32(message: String, big: &[i64]) -> String {
    for (i, x) in big.iter().enumerate() {
        let held = format!("got {}", u32::MAX - i as u32);
        if let Some(head) = message.strip_suffix(held.as_str()) {
            return format!("{head}got {x}");
        }
    }
    message
}

pub(crate) fn color(ctx: &str, key: &str, v: &Dynamic) -> Result<glam::Vec3, Fault> {
    match entry(ctx, key, Kind::Color, v)? {
        Val::V3(x) => Ok(x),
        _ => unreachable_kind(ctx),
    }
}

fn unreachable_kind<T>(ctx: &str) -> Result<T, Fault> {
    Err(Fault { kind: ErrorKind::Arguments, message: format!("{ctx}: internal error: conversion gave the wrong kind") })
}

/// An unknown key, with the nearest valid one.
pub(crate) fn unknown_key(ctx: &str, key: &str, keys: &[Key]) -> Fault {
    let names: Vec<&str> = keys.iter().map(|k| k.name).collect();
    Fault {
        kind: ErrorKind::Unknown,
        message: format!(
            "{ctx}: unknown key `{key}`{} (keys: {})",
            crate::error::suggest(key, names.iter().copied()),
            names.join(", ")
        ),
    }
}

/// Parse a material map.
fn parse_map(map: &rhai::Map) -> Result<Material, Fault> {
    let mut m = Material::default();
    let ctx = "material";
    for (k, v) in map {
        match k.as_str() {
            "color" => m.color = color(ctx, k, v)?,
            "diffuse" => m.diffuse = num(ctx, k, v)?,
            "specular" => m.specular = num(ctx, k, v)?,
            "shininess" => m.shininess = num(ctx, k, v)?,
            "reflectivity" => m.reflectivity = num(ctx, k, v)?,
            "metallic" => m.metallic = num(ctx, k, v)?,
            "pattern" => {
                m.pattern = if let Some(p) = v.read_lock::<Pattern>() {
                    p.clone()
                } else if v.clone().into_string().is_ok_and(|s| s == "solid") {
                    Pattern::Solid
                } else {
                    return Err(Fault {
                        kind: ErrorKind::Arguments,
                        message: format!(
                            "material: pattern must be checker(..), noise_pattern(..) or \"solid\", got {}",
                            describe(v)
                        ),
                    });
                }
            }
            other => return Err(unknown_key(ctx, other, &MATERIAL_KEYS)),
        }
    }
    Ok(m)
}

/// A material from a map or a colour; `takes` says what the call takes, for
/// its error (`a material map #{ color: .. } or a colour`).
pub(crate) fn material_of(c: &Call, v: &Dynamic, param: &str, takes: &str) -> Result<Material, Fault> {
    let m = if let Some(map) = v.read_lock::<rhai::Map>() {
        parse_map(&map)?
    } else if let Some(col) = crate::values::to_vec3(v) {
        Material::color(col)
    } else {
        return Err(c.wrong(format!("{param} must be {takes}, got {}", describe(v))));
    };
    m.validate().map_err(|message| Fault { kind: ErrorKind::Value, message })?;
    Ok(m)
}

/// A numeric tag as given: from 0 to [`MAX_EXACT_TAG`], so that the material
/// AOV holds it exactly.
pub(crate) fn numeric_tag(c: &Call, t: i64) -> Result<u32, Fault> {
    u32::try_from(t).ok().filter(|t| *t <= MAX_EXACT_TAG).ok_or_else(|| {
        c.bad(format!(
            "a tag must be a whole number from 0 to {MAX_EXACT_TAG} (the material AOV holds tags as floats, exact that far), got {t}"
        ))
    })
}

/// The tag for argument `i` of a `.material(..)` call: a number is used as given;
/// a map or colour is registered (equal materials share a tag).
pub(crate) fn tag_of(c: &Call, i: usize) -> Result<u32, Fault> {
    let v = c.any(i)?;
    if v.is_int() || v.is_float() {
        let t = match convert(Kind::Int, &v) {
            Some(Val::I(t)) => t,
            _ => return Err(c.wrong(format!("a numeric tag must be a whole number, got {}", describe(&v)))),
        };
        let tag = numeric_tag(c, t)?;
        c.state.materials_mark_explicit(tag).map_err(|m| c.bad(m))?;
        return Ok(tag);
    }
    let m = material_of(c, &v, "m", "a material map #{ color: .. }, a colour or a numeric tag")?;
    c.state.materials_tag_for(m).map_err(|m| c.bad(m))
}

/// Validate a pattern as a material would.
pub(crate) fn check_pattern(c: &Call, p: &Pattern) -> Result<(), Fault> {
    // (the call names itself: `checker: scale must …`, not `checker: material: checker scale …`)
    let own = |m: String| {
        let m = m.strip_prefix("material: ").unwrap_or(&m).to_string();
        c.bad(m.strip_prefix(&format!("{} ", c.name)).map(str::to_string).unwrap_or(m))
    };
    Material { pattern: p.clone(), ..Material::default() }.validate().map_err(own)
}

/// A sky's colours must be finite, non-negative and at most 1e6.
pub(crate) fn check_sky(c: &Call, s: &Sky) -> Result<(), Fault> {
    s.validate().map_err(|(name, v)| c.bad(sdfray_render::color::out_of_range(name, v)))
}

//! The values a script handles, and the checked conversions from Rhai's
//! [`Dynamic`] into the types the bindings need.
//!
//! Every bound function declares the [`Kind`] of each parameter; before the
//! function runs, each argument is converted here, so a wrong type is reported as
//! `sphere: r must be a number, got a string` at the call, and integers are
//! accepted wherever a number is expected (`sphere(1)`). Rejected: registering
//! every function once per combination of integer and float arguments (Rhai
//! dispatches on exact types), which multiplies the registrations by 2ⁿ and still
//! gives Rhai's generic "function not found" for every other mistake.

use crate::site::CallSite;
use glam::{Vec2, Vec3};
use rhai::{Dynamic, INT};
use sdfray_field::{Noise, Sdf};
use sdfray_render::{Camera, Light, Material, Pattern, Scene};
use std::any::TypeId;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// What a parameter accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A number (integers are accepted).
    Float,
    /// A whole number (floats with no fraction are accepted).
    Int,
    /// A 3D vector: `vec3(x, y, z)` or `[x, y, z]`.
    Vec3,
    /// A 2D vector: `vec2(x, y)` or `[x, y]`.
    Vec2,
    /// An offset: a 3D vector, or a 2D one for a 2D shape (the binding checks which).
    Offset,
    /// Four numbers: `[a, b, c, d]` (one number means all four).
    Vec4,
    /// A linear RGB colour: `rgb(r, g, b)` or `[r, g, b]`.
    Color,
    /// A shape.
    Shape,
    /// An array of shapes.
    Shapes,
    /// An array of 2D points.
    Points,
    /// A noise.
    Noise,
    /// A string.
    Str,
    /// An object map `#{ key: value }`.
    Map,
    /// A light.
    Light,
    /// An array of lights.
    Lights,
    /// A camera.
    Camera,
    /// A surface pattern.
    Pattern,
    /// Several kinds; the function says which (see its description).
    Any,
}

impl Kind {
    /// The kind's name in the docs.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Float => "float",
            Kind::Int => "int",
            Kind::Vec3 => "vec3",
            Kind::Vec2 => "vec2",
            Kind::Offset => "vec3 | vec2",
            Kind::Vec4 => "[a, b, c, d]",
            Kind::Color => "color",
            Kind::Shape => "shape",
            Kind::Shapes => "[shape]",
            Kind::Points => "[vec2]",
            Kind::Noise => "noise",
            Kind::Str => "string",
            Kind::Map => "map",
            Kind::Light => "light",
            Kind::Lights => "[light]",
            Kind::Camera => "camera",
            Kind::Pattern => "pattern",
            Kind::Any => "any",
        }
    }

    /// What an argument of this kind must be, for messages.
    pub fn expected(self) -> &'static str {
        match self {
            Kind::Float => "a number",
            Kind::Int => "a whole number",
            Kind::Vec3 => "a vec3 or [x, y, z]",
            Kind::Vec2 => "a vec2 or [x, y]",
            Kind::Offset => "a vec3 or [x, y, z] (or, for a 2D shape, a vec2 or [x, y])",
            Kind::Vec4 => "[a, b, c, d] or one number",
            Kind::Color => "a colour, rgb(r, g, b) or [r, g, b]",
            Kind::Shape => "a shape",
            Kind::Shapes => "an array of shapes",
            Kind::Points => "an array of 2D points",
            Kind::Noise => "a noise, such as perlin(1)",
            Kind::Str => "a string",
            Kind::Map => "an object map #{ ... }",
            Kind::Light => "a light, such as sun(dir)",
            Kind::Lights => "an array of lights",
            Kind::Camera => "a camera, such as look_at(eye, target, fov)",
            Kind::Pattern => "a pattern, such as checker(color, scale)",
            Kind::Any => "a value",
        }
    }
}

/// A default value of a parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Lit {
    /// A number.
    F(f32),
    /// A whole number.
    I(i64),
    /// A vector.
    V3([f32; 3]),
    /// A string.
    S(&'static str),
}

impl std::fmt::Display for Lit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Lit::F(v) => write!(f, "{}", fmt_num(*v)),
            Lit::I(v) => write!(f, "{v}"),
            Lit::V3(v) => write!(f, "[{}, {}, {}]", fmt_num(v[0]), fmt_num(v[1]), fmt_num(v[2])),
            Lit::S(s) => write!(f, "{s:?}"),
        }
    }
}

/// A number as a script would write it (`1.0`, `0.25`).
pub fn fmt_num(v: f32) -> String {
    let small_or_large = v != 0.0 && !(1e-4..1e7).contains(&v.abs());
    if v.is_finite() && small_or_large {
        // (`1e-30`, not thirty digits; `1e20`, not twenty-one)
        format!("{v:e}")
    } else if v.is_finite() && v == v.trunc() {
        format!("{v:.1}")
    } else {
        format!("{v}")
    }
}

/// A converted argument.
#[derive(Clone, Debug)]
pub(crate) enum Val {
    F(f32),
    I(i64),
    V3(Vec3),
    V2(Vec2),
    V4(glam::Vec4),
    Shape(Sdf),
    Shapes(Vec<Sdf>),
    Points(Vec<Vec2>),
    Noise(Noise),
    Str(String),
    Map(rhai::Map),
    Light(Light),
    Lights(Vec<Light>),
    Camera(Camera),
    Any(Dynamic),
}

impl Lit {
    pub(crate) fn to_val(self, kind: Kind) -> Val {
        match (self, kind) {
            (Lit::F(v), _) => Val::F(v),
            (Lit::I(v), Kind::Float) => Val::F(v as f32),
            (Lit::I(v), _) => Val::I(v),
            (Lit::V3(v), Kind::Vec2) => Val::V2(Vec2::new(v[0], v[1])),
            (Lit::V3(v), _) => Val::V3(Vec3::from_array(v)),
            (Lit::S(s), _) => Val::Str(s.to_string()),
        }
    }
}

/// A seeded random number generator (xorshift64*), shared between copies.
#[derive(Clone, Debug)]
pub struct Rng(pub(crate) Arc<AtomicU64>);

impl Rng {
    /// A generator seeded like the standard scenes' (`blobs`).
    pub fn new(seed: u64) -> Rng {
        Rng(Arc::new(AtomicU64::new(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)))
    }

    /// The next number in [0, 1), with 24 random bits.
    pub fn next_f32(&self) -> f32 {
        let mut x = self.0.load(Ordering::Relaxed);
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0.store(x, Ordering::Relaxed);
        (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// A scene under construction.
#[derive(Clone, Debug)]
pub(crate) struct SceneVal {
    pub scene: Scene,
    /// Whether the lights are still the defaults (the first `.light` replaces them).
    pub default_lights: bool,
    /// Where its parts were given.
    pub sites: SceneSites,
    /// The materials `scene.material(tag, ..)` set, newest first (the scene's
    /// own list stays empty until the script ends).
    pub set: SetMaterials,
}

/// Materials set by tag, as a list that shares its tail: a script method gets
/// its scene by value, so a scene that held its materials in a `Vec` copied it
/// on every call, and setting 20 000 took 3.3 s (quadratic); here a call adds
/// one link. The newest setting of a tag wins.
///
/// The list is looked at whenever it has doubled since the last look, and
/// compacted to one link per tag if most of it is overridden settings, so its
/// length stays within four times the number of tags (or 64). What a look
/// found is kept on the list's head link, so that scenes made from one saved
/// scene (`base.material(..)` again and again) share one look, and each call's
/// share of the looks stays constant.
#[derive(Clone, Debug, Default)]
pub(crate) struct SetMaterials {
    head: Option<Arc<SetLink>>,
    /// Links in the list.
    len: usize,
    /// The length at which to look again.
    check_at: usize,
}

#[derive(Debug)]
struct SetLink {
    tag: u32,
    material: Material,
    older: Option<Arc<SetLink>>,
    /// What a look at the list this link heads found.
    looked: std::sync::OnceLock<Looked>,
}

/// What a look at a list found.
#[derive(Debug)]
enum Looked {
    /// Worth keeping as it is, until this length.
    Kept { check_at: usize },
    /// Its compacted form (new links: never the list itself, so no cycle).
    Compacted(SetMaterials),
}

/// The shortest list worth compacting.
const COMPACT_FROM: usize = 64;

impl SetMaterials {
    /// With `tag` set to `material`.
    pub fn with(&self, tag: u32, material: Material) -> SetMaterials {
        let base = self.looked_at();
        let head =
            Some(Arc::new(SetLink { tag, material, older: base.head.clone(), looked: std::sync::OnceLock::new() }));
        SetMaterials { head, len: base.len + 1, check_at: base.check_at }
    }

    /// This list, or its compacted form, with when to look again: as it is
    /// below its look's length, else as its (kept) look found.
    fn looked_at(&self) -> SetMaterials {
        let check_at = self.check_at.max(COMPACT_FROM);
        let Some(head) = self.head.as_ref().filter(|_| self.len >= check_at) else {
            return SetMaterials { check_at, ..self.clone() };
        };
        let looked = head.looked.get_or_init(|| {
            let kept = self.resolved();
            if kept.len() * 2 <= self.len {
                let mut c = SetMaterials::of(kept);
                c.check_at = (2 * c.len).max(COMPACT_FROM);
                Looked::Compacted(c)
            } else {
                Looked::Kept { check_at: (2 * self.len).max(COMPACT_FROM) }
            }
        });
        match looked {
            Looked::Kept { check_at } => SetMaterials { check_at: *check_at, ..self.clone() },
            Looked::Compacted(c) => c.clone(),
        }
    }

    /// A list of `set`, oldest first.
    fn of(set: Vec<(u32, Material)>) -> SetMaterials {
        let len = set.len();
        let link = |older, (tag, material)| {
            Some(Arc::new(SetLink { tag, material, older, looked: std::sync::OnceLock::new() }))
        };
        SetMaterials { head: set.into_iter().fold(None, link), len, check_at: 0 }
    }

    /// Each tag's newest material, in the order the tags were last set (the
    /// order a `Vec` that replaced a tag's entry by pushing a new one gave).
    pub fn resolved(&self) -> Vec<(u32, Material)> {
        let mut seen = std::collections::HashSet::new();
        let mut out = Vec::new();
        let mut at = self.head.as_deref();
        while let Some(link) = at {
            if seen.insert(link.tag) {
                out.push((link.tag, link.material.clone()));
            }
            at = link.older.as_deref();
        }
        // (newest first above)
        out.reverse();
        out
    }
}

impl Drop for SetLink {
    // unlink iteratively: a long list dropped recursively would overflow the stack
    fn drop(&mut self) {
        let mut next = self.older.take();
        while let Some(link) = next {
            match Arc::try_unwrap(link) {
                Ok(mut l) => next = l.older.take(),
                Err(_) => break,
            }
        }
    }
}

/// Where a scene's parts were given, as the script runs (see [`crate::Sites`]).
#[derive(Clone, Debug)]
pub(crate) struct SceneSites {
    pub made: Option<CallSite>,
    pub camera: Option<CallSite>,
    /// The last `.settings(..)` that set `march`.
    pub march: Option<CallSite>,
}

impl SceneSites {
    /// A scene made at `at`, with nothing else given yet.
    pub fn made(at: CallSite) -> SceneSites {
        SceneSites { made: Some(at), camera: None, march: None }
    }
}

/// A 2D figure under construction.
#[derive(Clone, Debug)]
pub(crate) struct FigureVal {
    pub field: Sdf,
    pub view: Option<(Vec2, f32)>,
    /// Where the `figure(..)` call stands.
    pub made: Option<CallSite>,
    /// Where the last `.view(..)` call stands.
    pub viewed: Option<CallSite>,
}

/// The receiver of a method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Recv {
    /// A shape.
    Shape,
    /// A noise.
    Noise,
    /// A light.
    Light,
    /// A camera.
    Camera,
    /// A scene.
    Scene,
    /// A figure.
    Figure,
    /// A random number generator.
    Rng,
}

impl Recv {
    pub(crate) fn type_id(self) -> TypeId {
        match self {
            Recv::Shape => TypeId::of::<Sdf>(),
            Recv::Noise => TypeId::of::<Noise>(),
            Recv::Light => TypeId::of::<Light>(),
            Recv::Camera => TypeId::of::<Camera>(),
            Recv::Scene => TypeId::of::<SceneVal>(),
            Recv::Figure => TypeId::of::<FigureVal>(),
            Recv::Rng => TypeId::of::<Rng>(),
        }
    }

    /// The receiver's name in the docs and in messages.
    pub fn name(self) -> &'static str {
        match self {
            Recv::Shape => "shape",
            Recv::Noise => "noise",
            Recv::Light => "light",
            Recv::Camera => "camera",
            Recv::Scene => "scene",
            Recv::Figure => "figure",
            Recv::Rng => "rng",
        }
    }
}

/// A value's type, with an article, for messages (`a string`, `an array of 2`).
pub(crate) fn describe(d: &Dynamic) -> String {
    // a scalar is shown with its value (a string cut to its first 32 characters)
    if let Ok(v) = d.as_int() {
        return format!("the integer {v}");
    }
    if let Ok(v) = d.as_float() {
        return format!("the number {}", fmt_num(v));
    }
    if let Ok(s) = d.clone().into_string() {
        let cut: String = s.chars().take(32).collect();
        let more = if cut.len() < s.len() { "…" } else { "" };
        return format!("the string {cut:?}{more}");
    }
    if let Ok(v) = d.as_bool() {
        return format!("the bool {v}");
    }
    if d.is_unit() {
        return "nothing (`()`)".into();
    }
    if d.is_char() {
        return "a character".into();
    }
    if d.is_map() {
        return "an object map".into();
    }
    if d.is_fnptr() {
        return "a function pointer".into();
    }
    if let Ok(a) = d.as_array_ref() {
        return match a.len() {
            0 => "an empty array".into(),
            n => format!("an array of {n}"),
        };
    }
    // (`rgb(..)` gives a vec3 too: a value may be either, and the message says so)
    if d.is::<Vec3>() {
        return "a vec3 (a vector or a colour)".into();
    }
    // (a script's own types map from their Rust names: `Vec2` is a vec2)
    describe_type(d.type_name())
}

/// A type name (as Rhai reports it) with an article.
pub(crate) fn describe_type(name: &str) -> String {
    let short = name.rsplit("::").next().unwrap_or(name);
    // a script type by its script name, also when Rhai gives the Rust one (`Vec3`, `Sdf`)
    let script = crate::engine::TYPE_NAMES
        .iter()
        .find(|(rust, script, _)| *rust == short || *script == name || script.eq_ignore_ascii_case(short));
    if let Some((_, _, d)) = script {
        return (*d).to_string();
    }
    match short {
        "i64" | "INT" => "an integer".into(),
        "f32" | "f64" | "FLOAT" => "a number".into(),
        "&str | ImmutableString | String" | "string" | "ImmutableString" | "String" | "&str" => "a string".into(),
        "bool" => "a bool".into(),
        "()" => "nothing (`()`)".into(),
        "char" => "a character".into(),
        "map" | "Map" => "an object map".into(),
        "array" | "Array" => "an array".into(),
        "Fn" | "FnPtr" => "a function pointer".into(),
        "range" | "range=" | "Range<i64>" | "RangeInclusive<i64>" => "a range".into(),
        other if other.starts_with("Vec<") || other.contains("Dynamic>") => "an array".into(),
        other if other.starts_with(|c: char| "aeiou".contains(c)) => format!("an {other}"),
        other => format!("a {other}"),
    }
}

fn number(d: &Dynamic) -> Option<f32> {
    if let Ok(v) = d.as_float() { Some(v) } else { d.as_int().ok().map(|v| v as f32) }
}

fn whole(d: &Dynamic) -> Option<i64> {
    if let Ok(v) = d.as_int() {
        return Some(v);
    }
    let v = d.as_float().ok()?;
    (v.is_finite() && v == v.trunc() && v.abs() < 9.0e15).then_some(v as i64)
}

fn numbers<const N: usize>(d: &Dynamic) -> Option<[f32; N]> {
    let a = d.as_array_ref().ok()?;
    if a.len() != N {
        return None;
    }
    let mut out = [0.0; N];
    for (o, v) in out.iter_mut().zip(a.iter()) {
        *o = number(v)?;
    }
    Some(out)
}

pub(crate) fn to_vec3(d: &Dynamic) -> Option<Vec3> {
    if let Some(v) = d.read_lock::<Vec3>() {
        return Some(*v);
    }
    numbers::<3>(d).map(Vec3::from_array)
}

pub(crate) fn to_vec2(d: &Dynamic) -> Option<Vec2> {
    if let Some(v) = d.read_lock::<Vec2>() {
        return Some(*v);
    }
    numbers::<2>(d).map(Vec2::from_array)
}

fn cast<T: Clone + 'static>(d: &Dynamic) -> Option<T> {
    d.read_lock::<T>().map(|v| v.clone())
}

fn list<T>(d: &Dynamic, each: impl Fn(&Dynamic) -> Option<T>) -> Option<Vec<T>> {
    let a = d.as_array_ref().ok()?;
    a.iter().map(each).collect()
}

/// Convert an argument to `kind`; `None` when it has the wrong type.
pub(crate) fn convert(kind: Kind, d: &Dynamic) -> Option<Val> {
    Some(match kind {
        Kind::Float => Val::F(number(d)?),
        Kind::Int => Val::I(whole(d)?),
        Kind::Vec3 | Kind::Color => Val::V3(to_vec3(d)?),
        Kind::Vec2 => Val::V2(to_vec2(d)?),
        Kind::Offset => match to_vec3(d) {
            Some(v) => Val::V3(v),
            None => Val::V2(to_vec2(d)?),
        },
        Kind::Vec4 => Val::V4(match number(d) {
            Some(v) => glam::Vec4::splat(v),
            None => glam::Vec4::from_array(numbers::<4>(d)?),
        }),
        Kind::Shape => Val::Shape(cast::<Sdf>(d)?),
        Kind::Shapes => Val::Shapes(list(d, cast::<Sdf>)?),
        Kind::Points => Val::Points(list(d, to_vec2)?),
        Kind::Noise => Val::Noise(cast::<Noise>(d)?),
        Kind::Str => Val::Str(d.clone().into_string().ok()?),
        Kind::Map => Val::Map(d.read_lock::<rhai::Map>().map(|m| m.clone())?),
        Kind::Light => Val::Light(cast::<Light>(d)?),
        Kind::Lights => Val::Lights(list(d, cast::<Light>)?),
        Kind::Camera => Val::Camera(cast::<Camera>(d)?),
        Kind::Pattern => Val::Any(cast::<Pattern>(d).map(Dynamic::from)?),
        Kind::Any => Val::Any(d.clone()),
    })
}

/// Why an array did not convert: the first element of the wrong type.
pub(crate) fn describe_bad(kind: Kind, d: &Dynamic) -> String {
    // a float with no fraction is a whole number only this far (see `whole`)
    if kind == Kind::Int
        && let Ok(v) = d.as_float()
        && v.is_finite()
        && v == v.trunc()
    {
        return format!("the number {}, past the ±9e15 a whole number may reach", fmt_num(v));
    }
    let elem_ok = |e: &Dynamic| match kind {
        Kind::Vec3 | Kind::Color | Kind::Vec2 | Kind::Vec4 | Kind::Offset => number(e).is_some(),
        Kind::Shapes => e.is::<Sdf>(),
        Kind::Points => to_vec2(e).is_some(),
        Kind::Lights => e.is::<Light>(),
        _ => true,
    };
    if let Ok(a) = d.as_array_ref()
        && let Some((i, e)) = a.iter().enumerate().find(|(_, e)| !elem_ok(e))
    {
        return format!("{} with {} at index {i}", describe(d), describe(e));
    }
    // an array where one shape goes: most likely parts that were meant joined
    if kind == Kind::Shape
        && let Ok(a) = d.as_array_ref()
        && !a.is_empty()
        && a.iter().all(|e| e.is::<Sdf>())
    {
        return format!("{} (to make one shape of them: union_all(..), or smooth_union_all(.., k))", describe(d));
    }
    describe(d)
}

/// Wrap values for the script.
pub(crate) fn float(v: f32) -> Dynamic {
    Dynamic::from_float(v)
}

pub(crate) fn int(v: i64) -> Dynamic {
    Dynamic::from_int(v as INT)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// Settings over and over of a few tags stay a short list, with each tag's
    /// newest material; settings of many tags are all kept; scenes made from
    /// one saved scene again and again share its look.
    #[test]
    fn set_materials_stay_within_four_times_their_tags() {
        let m = |g: f32| Material::color(Vec3::new(0.5, g, 0.5));
        let mut s = SetMaterials::default();
        for i in 0..10_000u32 {
            s = s.with(i % 3, m(i as f32 / 10_000.0));
            assert!(s.len <= COMPACT_FROM, "{} links after {} settings", s.len, i + 1);
        }
        // (the last three settings: 9997 of tag 1, 9998 of tag 2, 9999 of tag 0)
        let got: Vec<(u32, f32)> = s.resolved().iter().map(|(t, m)| (*t, m.color.y)).collect();
        assert_eq!(got, vec![(1, 9997.0 / 10_000.0), (2, 9998.0 / 10_000.0), (0, 9999.0 / 10_000.0)]);
        let mut many = SetMaterials::default();
        for i in 0..1000 {
            many = many.with(i, m(0.0));
        }
        assert_eq!((many.resolved().len(), many.len), (1000, 1000));
        // a saved scene of 1000 settings of 10 tags, set again and again: each
        // new scene is one link on the one compacted list
        let mut base = SetMaterials::default();
        for i in 0..1000 {
            base = SetMaterials { check_at: usize::MAX, ..base.with(i % 10, m(0.0)) };
        }
        base.check_at = 0;
        let older = |s: &SetMaterials| s.head.as_ref().and_then(|h| h.older.clone()).unwrap();
        let (a, b) = (base.with(3, m(0.5)), base.with(4, m(0.25)));
        assert!(Arc::ptr_eq(&older(&a), &older(&b)));
        assert_eq!((a.len, b.len), (11, 11));
        assert_eq!(a.resolved().iter().find(|(t, _)| *t == 3).unwrap().1.color.y, 0.5);
        assert_eq!(b.resolved().iter().find(|(t, _)| *t == 3).unwrap().1.color.y, 0.0);
        assert_eq!(base.resolved().len(), 10);
    }
}

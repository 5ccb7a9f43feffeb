//! The binding table: every function a script can call, as data.
//!
//! Each [`Func`] names the function, its receiver (for methods: `shape.translate`),
//! its parameters with kinds and defaults, a one-line description, an example,
//! and the Rust that runs it. The engine registers every entry from this table
//! (one registration per arity that the defaults allow), the error mapper reads it
//! to suggest names and expected arguments, and `docs/scene-language.md` is
//! generated from it, so the three cannot drift. Primitives have their own table
//! in `prims.rs`: adding a primitive to the field library is one line there.
//! Rejected: `#[export_module]` plugin modules, which keep no parameter kinds or
//! defaults for messages and docs, and hand-written registration calls, which
//! drift from the docs the first time someone adds a function.

use crate::error::{ErrorKind, Fault};
use crate::materials;
use crate::site::CallSite;
use crate::state::{State, lock};
use crate::values::{FigureVal, Kind, Lit, Recv, Rng, SceneSites, SceneVal, SetMaterials, Val, float, int};
use glam::{Quat, Vec2, Vec3};
use rhai::Dynamic;
use rhai::Variant;
use sdfray_field::{Axes, Dim, Noise, Sdf};
use sdfray_render::{AmbientOcclusion, Camera, Fog, Light, Pattern, Scene, Shadows, Sky};
use std::ops::RangeInclusive;

/// The sections of the docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Group {
    /// Vectors and colours.
    Values,
    /// 3D primitives.
    Prim3,
    /// 2D primitives.
    Prim2,
    /// Fractal distance estimators.
    Fractal,
    /// Combinations of two shapes.
    Combine,
    /// Shape modifiers.
    Modify,
    /// Domain transforms.
    Domain,
    /// Questions about a shape.
    Query,
    /// Noise.
    Noise,
    /// Materials and patterns.
    Material,
    /// Lights.
    Light,
    /// Cameras.
    Camera,
    /// Settings values.
    Settings,
    /// The scene.
    Scene,
    /// 2D figures.
    Figure,
    /// Random numbers.
    Random,
}

impl Group {
    /// Every group in docs order.
    pub const ALL: [Group; 16] = [
        Group::Values,
        Group::Prim3,
        Group::Prim2,
        Group::Fractal,
        Group::Combine,
        Group::Modify,
        Group::Domain,
        Group::Query,
        Group::Noise,
        Group::Material,
        Group::Light,
        Group::Camera,
        Group::Settings,
        Group::Scene,
        Group::Figure,
        Group::Random,
    ];

    /// The section title.
    pub fn title(self) -> &'static str {
        match self {
            Group::Values => "Vectors and colours",
            Group::Prim3 => "3D primitives",
            Group::Prim2 => "2D primitives",
            Group::Fractal => "Fractals",
            Group::Combine => "Combining shapes",
            Group::Modify => "Modifiers",
            Group::Domain => "Domain transforms",
            Group::Query => "Questions about a shape",
            Group::Noise => "Noise",
            Group::Material => "Materials and patterns",
            Group::Light => "Lights",
            Group::Camera => "Cameras",
            Group::Settings => "Render settings values",
            Group::Scene => "The scene",
            Group::Figure => "2D figures",
            Group::Random => "Random numbers",
        }
    }
}

/// One parameter.
#[derive(Clone, Copy, Debug)]
pub struct Param {
    /// Its name (as in the Rust API).
    pub name: &'static str,
    /// What it accepts.
    pub kind: Kind,
    /// Its default; parameters with defaults come last.
    pub default: Option<Lit>,
}

/// The Rust side of a binding.
pub(crate) type Run = fn(&mut Call) -> Result<Dynamic, Fault>;

/// One bound function (or method, or operator).
#[derive(Clone, Copy)]
pub struct Func {
    /// The name scripts call.
    pub name: &'static str,
    /// The docs section.
    pub group: Group,
    /// For methods: the value they are called on.
    pub recv: Option<Recv>,
    /// The parameters (after the receiver).
    pub params: &'static [Param],
    /// What it returns, for the docs.
    pub returns: &'static str,
    /// One line: what it does.
    pub doc: &'static str,
    /// An example that runs.
    pub example: &'static str,
    pub(crate) run: Run,
}

impl Func {
    /// Whether the name is an operator (`|`, `&`, `-`).
    pub fn is_operator(&self) -> bool {
        !self.name.starts_with(|c: char| c.is_alphabetic() || c == '_')
    }

    /// How many parameters must be given.
    pub fn required(&self) -> usize {
        self.params.iter().take_while(|p| p.default.is_none()).count()
    }
}

impl std::fmt::Debug for Func {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&crate::error::usage(self))
    }
}

/// A required parameter.
pub(crate) const fn p(name: &'static str, kind: Kind) -> Param {
    Param { name, kind, default: None }
}

/// A parameter with a default.
pub(crate) const fn d(name: &'static str, kind: Kind, default: Lit) -> Param {
    Param { name, kind, default: Some(default) }
}

/// A free function.
pub(crate) const fn free(
    group: Group,
    name: &'static str,
    params: &'static [Param],
    returns: &'static str,
    doc: &'static str,
    example: &'static str,
    run: Run,
) -> Func {
    Func { name, group, recv: None, params, returns, doc, example, run }
}

/// A method of `recv`.
pub(crate) const fn method(
    group: Group,
    recv: Recv,
    name: &'static str,
    params: &'static [Param],
    returns: &'static str,
    doc: &'static str,
    example: &'static str,
    run: Run,
) -> Func {
    Func { name, group, recv: Some(recv), params, returns, doc, example, run }
}

/// A call in progress: the converted arguments.
pub(crate) struct Call<'a> {
    pub name: &'static str,
    pub this: Option<Dynamic>,
    pub args: Vec<Val>,
    pub state: &'a State,
    /// The file the call is in, as Rhai names it (`None`: the scene file).
    pub source: Option<&'a str>,
    /// Where in it the call stands.
    pub pos: rhai::Position,
}

impl Call<'_> {
    /// Where the call stands, to keep.
    pub fn site(&self) -> CallSite {
        CallSite { file: self.source.map(str::to_string), pos: self.pos, name: self.name }
    }
}

fn internal(name: &str, i: usize) -> Fault {
    Fault { kind: ErrorKind::Arguments, message: format!("{name}: internal error: argument {i} has the wrong kind") }
}

/// Typed accessors for the checked arguments of a call: `call.f(0)`, `call.shape(1)`, …
/// (the binding table has already checked each kind, so a mismatch is an internal error).
macro_rules! accessors {
    ($($name:ident: $var:ident -> $ty:ty,)*) => {
        impl Call<'_> {
            $(
                pub fn $name(&self, i: usize) -> Result<$ty, Fault> {
                    match self.args.get(i) {
                        Some(Val::$var(v)) => Ok(v.clone()),
                        _ => Err(internal(self.name, i)),
                    }
                }
            )*
        }
    };
}

accessors! {
    f: F -> f32,
    i: I -> i64,
    v3: V3 -> Vec3,
    v2: V2 -> Vec2,
    shape: Shape -> Sdf,
    shapes: Shapes -> Vec<Sdf>,
    noise: Noise -> Noise,
    s: Str -> String,
    map: Map -> rhai::Map,
    light: Light -> Light,
    lights: Lights -> Vec<Light>,
    camera: Camera -> Camera,
    v4: V4 -> glam::Vec4,
    points: Points -> Vec<Vec2>,
    any: Any -> Dynamic,
}

impl Call<'_> {
    /// A whole number that fits a `u32` (seeds, counts, iterations).
    pub fn u32(&self, i: usize, param: &str) -> Result<u32, Fault> {
        let v = self.i(i)?;
        // (the shape's own range, often narrower, is checked with the value)
        u32::try_from(v).map_err(|_| Fault {
            kind: ErrorKind::Value,
            message: if v < 0 {
                format!("{}: {param} must not be negative, got {v}", self.name)
            } else {
                format!("{}: {param} must be at most {}, got {v}", self.name, u32::MAX)
            },
        })
    }

    /// A whole number in `range` (counts whose range the field checks again):
    /// one message for every value outside it, those past `u32` included.
    pub fn count(&self, i: usize, param: &str, range: RangeInclusive<u32>) -> Result<u32, Fault> {
        let v = self.i(i)?;
        u32::try_from(v).ok().filter(|n| range.contains(n)).ok_or_else(|| Fault {
            kind: ErrorKind::Value,
            message: format!("{}: {param} must be between {} and {}, got {v}", self.name, range.start(), range.end()),
        })
    }

    /// Argument `i` of kind `Offset` as a 3D vector: a vec3, or for a 2D `shape`
    /// a vec2 with `z` added (0 for offsets and sizes, 1 for scales).
    pub fn offset(&self, i: usize, shape: &Sdf, z: f32) -> Result<Vec3, Fault> {
        match self.args.get(i) {
            Some(Val::V3(v)) => Ok(*v),
            Some(Val::V2(v)) if shape.dim() == Dim::D2 => Ok(v.extend(z)),
            Some(Val::V2(_)) => Err(Fault {
                kind: ErrorKind::Arguments,
                message: format!("{}: a 3D shape needs a vec3 or [x, y, z], got a 2D vector", self.name),
            }),
            _ => Err(internal(self.name, i)),
        }
    }

    fn this<T: Clone + 'static>(&self) -> Result<T, Fault> {
        self.this.as_ref().and_then(|d| d.read_lock::<T>().map(|v| v.clone())).ok_or_else(|| internal(self.name, 0))
    }

    pub fn this_shape(&self) -> Result<Sdf, Fault> {
        self.this::<Sdf>()
    }
    pub fn this_noise(&self) -> Result<Noise, Fault> {
        self.this::<Noise>()
    }
    pub fn this_light(&self) -> Result<Light, Fault> {
        self.this::<Light>()
    }
    pub fn this_camera(&self) -> Result<Camera, Fault> {
        self.this::<Camera>()
    }
    pub fn this_scene(&self) -> Result<SceneVal, Fault> {
        self.this::<SceneVal>()
    }
    pub fn this_figure(&self) -> Result<FigureVal, Fault> {
        self.this::<FigureVal>()
    }
    pub fn this_rng(&self) -> Result<Rng, Fault> {
        self.this::<Rng>()
    }

    /// A value error of this function.
    pub fn bad(&self, msg: impl Into<String>) -> Fault {
        Fault { kind: ErrorKind::Value, message: format!("{}: {}", self.name, msg.into()) }
    }

    /// An argument error of this function.
    pub fn wrong(&self, msg: impl Into<String>) -> Fault {
        Fault { kind: ErrorKind::Arguments, message: format!("{}: {}", self.name, msg.into()) }
    }
}

/// Return a value to the script.
pub(crate) fn ok<T: Variant + Clone>(v: T) -> Result<Dynamic, Fault> {
    Ok(Dynamic::from(v))
}

/// A validation message from the render crate as a value error.
fn checked<T: Variant + Clone>(v: T, r: Result<(), String>) -> Result<Dynamic, Fault> {
    r.map_err(|message| Fault { kind: ErrorKind::Value, message })?;
    ok(v)
}

/// Every binding: the primitives, then the rest.
pub fn all() -> impl Iterator<Item = &'static Func> {
    crate::prims::PRIMITIVES.iter().chain(CORE.iter())
}

use Group as G;
use Kind::{
    Any, Color, Float as F, Int, Lights as LightsK, Map, Noise as NoiseK, Offset, Shape, Shapes, Str, Vec2 as V2,
    Vec3 as V3,
};
use Recv as R;

fn combine(c: &mut Call, f: fn(&Sdf, &Sdf, f32) -> Sdf) -> Result<Dynamic, Fault> {
    let k = if c.args.len() > 1 { c.f(1)? } else { 0.0 };
    ok(f(&c.this_shape()?, &c.shape(0)?, k))
}

/// The linear colour of a web colour code, `#rrggbb` or `#rgb` (sRGB).
fn hex_color(code: &str) -> Option<Vec3> {
    let digits = code.strip_prefix('#')?;
    if !digits.chars().all(|c| c.is_ascii_hexdigit()) {
        return None;
    }
    let n = |s: &str| u8::from_str_radix(s, 16).ok().map(|v| v as f32 / 255.0);
    let (r, g, b) = match digits.len() {
        6 => (n(&digits[0..2])?, n(&digits[2..4])?, n(&digits[4..6])?),
        // (#abc is #aabbcc)
        3 => (n(&digits[0..1])? * 17.0, n(&digits[1..2])? * 17.0, n(&digits[2..3])? * 17.0),
        _ => return None,
    };
    Some(Vec3::new(r, g, b).to_array().map(sdfray_render::color::srgb_decode).into())
}

fn parse_axes(c: &Call, s: &str) -> Result<Axes, Fault> {
    let mut axes: Option<Axes> = None;
    for ch in s.chars() {
        let a = match ch.to_ascii_lowercase() {
            'x' => Axes::X,
            'y' => Axes::Y,
            'z' => Axes::Z,
            _ => return Err(c.bad(format!("axes must be letters x, y and z (like \"xz\"), got {s:?}"))),
        };
        axes = Some(axes.map_or(a, |b| b | a));
    }
    axes.ok_or_else(|| c.bad("axes must name at least one of x, y and z (like \"xz\")"))
}

#[rustfmt::skip]
static CORE: &[Func] = &[
    // ---- values ----------------------------------------------------------------------
    free(G::Values, "vec3", &[p("x", F), p("y", F), p("z", F)], "vec3", "A 3D vector; `[x, y, z]` works wherever a vector is expected.", "vec3(0.0, 1.0, 0.0)", |c| ok(Vec3::new(c.f(0)?, c.f(1)?, c.f(2)?))),
    free(G::Values, "vec2", &[p("x", F), p("y", F)], "vec2", "A 2D vector; `[x, y]` works wherever a 2D vector is expected.", "vec2(1.0, 0.5)", |c| ok(Vec2::new(c.f(0)?, c.f(1)?))),
    free(G::Values, "rgb", &[p("r", F), p("g", F), p("b", F)], "color", "A linear RGB colour: 1 is full, and a component may pass it (brighter than white, as for a light) but not go below 0; `[r, g, b]` works too. For a colour picked on screen (sRGB, as colour pickers give it) use `srgb` or `hex`.", "rgb(0.9, 0.5, 0.3)", |c| ok(Vec3::new(c.f(0)?, c.f(1)?, c.f(2)?))),
    free(G::Values, "srgb", &[p("r", F), p("g", F), p("b", F)], "color", "A colour as a colour picker shows it (sRGB, each component 0 to 1), made linear: `srgb(0.5, 0.5, 0.5)` is the mid grey of a screen, `rgb(0.214, 0.214, 0.214)`.", "srgb(0.8, 0.6, 0.2)", |c| {
        let v = [c.f(0)?, c.f(1)?, c.f(2)?];
        if let Some(x) = v.iter().find(|x| !(0.0..=1.0).contains(*x)) {
            return Err(c.bad(format!("each component must be from 0 to 1, got {}", crate::values::fmt_num(*x))));
        }
        ok(Vec3::from(v.map(sdfray_render::color::srgb_decode)))
    }),
    free(G::Values, "hex", &[p("code", Str)], "color", "A colour from its web code (`\"#rrggbb\"` or `\"#rgb\"`, sRGB), made linear.", "hex(\"#e07b39\")", |c| {
        let code = c.s(0)?;
        ok(hex_color(&code).ok_or_else(|| c.bad(format!("the code must be #rrggbb or #rgb in hexadecimal digits, got {code:?}")))?)
    }),
    free(G::Values, "length", &[p("v", V3)], "float", "The length of a vector.", "length(vec3(3.0, 4.0, 0.0))", |c| Ok(float(c.v3(0)?.length()))),
    free(G::Values, "normalize", &[p("v", V3)], "vec3", "The vector scaled to length 1.", "normalize([1.0, 1.0, 0.0])", |c| {
        let v = c.v3(0)?;
        if v.length_squared() < 1e-24 || !v.is_finite() {
            return Err(c.bad(format!(
                "v must be a finite, non-zero vector (a length of at least 1e-12), got {}",
                sdfray_field::readable_all(&v.to_array())
            )));
        }
        // (a vector whose squared length overflows is scaled down first)
        ok(if v.length_squared().is_finite() { v.normalize() } else { (v / v.abs().max_element()).normalize() })
    }),
    free(G::Values, "dot", &[p("a", V3), p("b", V3)], "float", "The dot product.", "dot(vec3(1.0, 0.0, 0.0), [0.5, 1.0, 0.0])", |c| Ok(float(c.v3(0)?.dot(c.v3(1)?)))),
    free(G::Values, "cross", &[p("a", V3), p("b", V3)], "vec3", "The cross product.", "cross(vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0))", |c| ok(c.v3(0)?.cross(c.v3(1)?))),
    // ---- combinations ----------------------------------------------------------------
    method(G::Combine, R::Shape, "|", &[p("other", Shape)], "shape", "Union (`min`): the nearer surface decides; same as `union`.", "sphere(1.0) | box3([0.5, 2.0, 0.5])", |c| combine(c, |a, b, _| a.union(b))),
    method(G::Combine, R::Shape, "&", &[p("other", Shape)], "shape", "Intersection (`max`); same as `intersect`.", "sphere(1.0) & box3([0.8, 0.8, 0.8])", |c| combine(c, |a, b, _| a.intersect(b))),
    method(G::Combine, R::Shape, "-", &[p("other", Shape)], "shape", "Subtraction: the left shape with the right one carved out; same as `subtract`.", "box3([1.0, 1.0, 1.0]) - sphere(1.2)", |c| combine(c, |a, b, _| a.subtract(b))),
    method(G::Combine, R::Shape, "union", &[p("other", Shape)], "shape", "Union, `min(a, b)`. Its Lipschitz bound is the flatter shape's: a steeper one is rescaled to it (same surface), so a twisted shape does not slow the floor beside it; but `round`, `onion`, `displace` and the smooth, chamfer and round blends of a union read its plain `min`, with the steeper bound.", "sphere(1.0).union(sphere(0.5).translate(1.0, 0.0, 0.0))", |c| combine(c, |a, b, _| a.union(b))),
    free(G::Combine, "union_all", &[p("shapes", Shapes)], "shape", "The union of many shapes at once (a flat, balanced `min`); steeper shapes are rescaled to the flattest one's Lipschitz bound, as in `union`.", "union_all([sphere(0.5), sphere(0.5).translate(1.0, 0.0, 0.0)])", |c| ok(Sdf::union_all(c.shapes(0)?))),
    free(G::Combine, "smooth_union_all", &[p("shapes", Shapes), p("k", F)], "shape", "The smooth union of many shapes with blend radius `k`: pairs blended as by `smooth_union`, in a balanced tree, so thousands of parts stay shallow (a loop of `s = s.smooth_union(part, k)` nests a level a part and stops at the depth limit). Rendering prunes it as it prunes `union_all`: a part drops out of the work where it stays more than `k` farther away than the parts it blends with up the tree (about `k` past the nearest where the others are far).", "smooth_union_all([sphere(0.5), sphere(0.4).translate(0.7, 0.0, 0.0), sphere(0.3).translate(0.0, 0.6, 0.0)], 0.2)", |c| ok(Sdf::smooth_union_all(c.shapes(0)?, c.f(1)?))),
    method(G::Combine, R::Shape, "intersect", &[p("other", Shape)], "shape", "Intersection, `max(a, b)` (the steeper shape rescaled to the flatter's Lipschitz bound, as in `union`).", "sphere(1.0).intersect(box3([0.8, 0.8, 0.8]))", |c| combine(c, |a, b, _| a.intersect(b))),
    method(G::Combine, R::Shape, "subtract", &[p("other", Shape)], "shape", "Subtraction, `max(a, -b)`: this shape with `other` carved out (the steeper shape rescaled, as in `union`).", "box3([1.0, 1.0, 1.0]).subtract(sphere(1.2))", |c| combine(c, |a, b, _| a.subtract(b))),
    method(G::Combine, R::Shape, "xor", &[p("other", Shape)], "shape", "Exclusive or: inside exactly one of the two (the steeper shape rescaled, as in `union`).", "sphere(1.0).xor(box3([0.7, 0.7, 0.7]))", |c| combine(c, |a, b, _| a.xor(b))),
    method(G::Combine, R::Shape, "smooth_union", &[p("other", Shape), p("k", F)], "shape", "Smooth union with blend radius `k` (polynomial smooth min; materials blend).", "sphere(1.0).smooth_union(sphere(0.6).translate(1.2, 0.0, 0.0), 0.4)", |c| combine(c, |a, b, k| a.smooth_union(b, k))),
    method(G::Combine, R::Shape, "smooth_intersect", &[p("other", Shape), p("k", F)], "shape", "Smooth intersection with blend radius `k`.", "sphere(1.0).smooth_intersect(box3([0.8, 0.8, 0.8]), 0.2)", |c| combine(c, |a, b, k| a.smooth_intersect(b, k))),
    method(G::Combine, R::Shape, "smooth_subtract", &[p("other", Shape), p("k", F)], "shape", "Smooth subtraction with blend radius `k`.", "box3([1.0, 1.0, 1.0]).smooth_subtract(sphere(1.2), 0.2)", |c| combine(c, |a, b, k| a.smooth_subtract(b, k))),
    method(G::Combine, R::Shape, "chamfer_union", &[p("other", Shape), p("k", F)], "shape", "Union with a 45° chamfer of size `k`.", "box3([1.0, 0.2, 1.0]).chamfer_union(box3([0.3, 1.0, 0.3]), 0.15)", |c| combine(c, |a, b, k| a.chamfer_union(b, k))),
    method(G::Combine, R::Shape, "chamfer_intersect", &[p("other", Shape), p("k", F)], "shape", "Intersection with a 45° chamfer of size `k`.", "box3([1.0, 1.0, 1.0]).chamfer_intersect(sphere(1.3), 0.1)", |c| combine(c, |a, b, k| a.chamfer_intersect(b, k))),
    method(G::Combine, R::Shape, "chamfer_subtract", &[p("other", Shape), p("k", F)], "shape", "Subtraction with a 45° chamfer of size `k`.", "box3([1.0, 1.0, 1.0]).chamfer_subtract(sphere(1.2), 0.1)", |c| combine(c, |a, b, k| a.chamfer_subtract(b, k))),
    method(G::Combine, R::Shape, "round_union", &[p("other", Shape), p("k", F)], "shape", "Union with a round fillet (a quarter circle of radius `k`).", "box3([1.0, 0.2, 1.0]).round_union(box3([0.3, 1.0, 0.3]), 0.2)", |c| combine(c, |a, b, k| a.round_union(b, k))),
    method(G::Combine, R::Shape, "round_intersect", &[p("other", Shape), p("k", F)], "shape", "Intersection with a round fillet of radius `k`.", "box3([1.0, 1.0, 1.0]).round_intersect(sphere(1.3), 0.1)", |c| combine(c, |a, b, k| a.round_intersect(b, k))),
    method(G::Combine, R::Shape, "round_subtract", &[p("other", Shape), p("k", F)], "shape", "Subtraction with a round fillet of radius `k`.", "box3([1.0, 1.0, 1.0]).round_subtract(sphere(1.2), 0.1)", |c| combine(c, |a, b, k| a.round_subtract(b, k))),
    // ---- modifiers -------------------------------------------------------------------
    method(G::Modify, R::Shape, "round", &[p("r", F)], "shape", "Rounding: offset the surface outward by `r` (`d - r`).", "box3([1.0, 0.5, 0.5]).round(0.1)", |c| ok(c.this_shape()?.round(c.f(0)?))),
    method(G::Modify, R::Shape, "onion", &[p("t", F)], "shape", "Onion: a shell of thickness `2t` around the surface (`|d| - t`).", "sphere(1.0).onion(0.05)", |c| ok(c.this_shape()?.onion(c.f(0)?))),
    method(G::Modify, R::Shape, "revolve", &[d("offset", F, Lit::F(0.0))], "shape", "Revolve a 2D shape around the y axis: its x becomes the distance from the axis minus `offset`.", "circle(0.25).revolve(1.0)", |c| ok(c.this_shape()?.revolve(c.f(0)?))),
    method(G::Modify, R::Shape, "extrude", &[p("h", F)], "shape", "Extrude a 2D shape along z to the slab `|z| <= h`.", "box2([1.0, 0.5]).extrude(0.2)", |c| ok(c.this_shape()?.extrude(c.f(0)?))),
    // ---- domain ----------------------------------------------------------------------
    method(G::Domain, R::Shape, "translate", &[p("v", Offset)], "shape", "Move by `v` (a 2D shape takes `[x, y]` too, and ignores a vec3's z).", "sphere(1.0).translate(vec3(0.0, 1.0, 0.0))", |c| {
        let s = c.this_shape()?;
        ok(s.translate(c.offset(0, &s, 0.0)?))
    }),
    method(G::Domain, R::Shape, "translate", &[p("x", F), p("y", F), p("z", F)], "shape", "Move by `(x, y, z)`.", "sphere(1.0).translate(0.0, 1.0, 0.0)", |c| ok(c.this_shape()?.translate(Vec3::new(c.f(0)?, c.f(1)?, c.f(2)?)))),
    method(G::Domain, R::Shape, "rotate", &[p("axis", V3), p("degrees", F)], "shape", "Rotate by `degrees` about `axis` (2D shapes only about z).", "box3([1.0, 0.2, 0.2]).rotate([1.0, 1.0, 0.0], 45.0)", |c| ok(c.this_shape()?.rotate(c.v3(0)?, c.f(1)?))),
    method(G::Domain, R::Shape, "rotate_x", &[p("degrees", F)], "shape", "Rotate about the x axis.", "torus(1.0, 0.2).rotate_x(90.0)", |c| ok(c.this_shape()?.rotate_x(c.f(0)?))),
    method(G::Domain, R::Shape, "rotate_y", &[p("degrees", F)], "shape", "Rotate about the y axis.", "box3([1.0, 0.5, 0.5]).rotate_y(30.0)", |c| ok(c.this_shape()?.rotate_y(c.f(0)?))),
    method(G::Domain, R::Shape, "rotate_z", &[p("degrees", F)], "shape", "Rotate about the z axis (the 2D rotation).", "box2([1.0, 0.2]).rotate_z(30.0)", |c| ok(c.this_shape()?.rotate_z(c.f(0)?))),
    method(G::Domain, R::Shape, "rotate_euler", &[p("degrees", V3)], "shape", "Rotate by Euler angles in degrees, about x, then y, then z.", "box3([1.0, 0.5, 0.2]).rotate_euler([30.0, 45.0, 0.0])", |c| ok(c.this_shape()?.rotate_euler(c.v3(0)?))),
    method(G::Domain, R::Shape, "rotate_quat", &[p("x", F), p("y", F), p("z", F), p("w", F)], "shape", "Rotate by the quaternion `(x, y, z, w)` (normalized on use).", "box3([1.0, 0.5, 0.2]).rotate_quat(0.0, 0.383, 0.0, 0.924)", |c| ok(c.this_shape()?.rotate_quat(Quat::from_xyzw(c.f(0)?, c.f(1)?, c.f(2)?, c.f(3)?)))),
    method(G::Domain, R::Shape, "scale", &[p("s", F)], "shape", "Uniform scale by `s` (exact: `s * f(p / s)`).", "sphere(1.0).scale(2.0)", |c| ok(c.this_shape()?.scale(c.f(0)?))),
    method(G::Domain, R::Shape, "scale_xyz", &[p("s", Offset)], "shape", "Non-uniform scale per axis; raises the Lipschitz bound by max(s) / min(s) (a union with flatter shapes takes their bound, see `union`).", "sphere(1.0).scale_xyz([2.0, 1.0, 1.0])", |c| {
        let s = c.this_shape()?;
        ok(s.scale_xyz(c.offset(0, &s, 1.0)?))
    }),
    method(G::Domain, R::Shape, "mirror", &[p("axes", Str)], "shape", "Mirror symmetry on the named axes (`\"x\"`, `\"xz\"`, …): the positive half is reflected onto the negative.", "sphere(0.5).translate(1.0, 0.0, 0.0).mirror(\"x\")", |c| {
        let axes = parse_axes(c, &c.s(0)?)?;
        ok(c.this_shape()?.mirror(axes))
    }),
    method(G::Domain, R::Shape, "repeat", &[p("period", Offset)], "shape", "Infinite repetition with cell size `period` per axis (0: no repetition on that axis). Best kept within its cell around the origin. A shape that is not mirror-symmetric on a repeated axis (moved off centre, turned) may be nearer in another cell than in its own, so the copies of every cell that can hold the nearest are evaluated and the field stays the nearest copy's distance: twice the cost per such axis for a shape within its cell (8× with all three, multiplying when repeats nest), more for one wider than its cell; a shape whose copies a point would need more than 8 of along an axis is refused (move an off-centre shape after repeating it, not before). A mirror-symmetric shape costs one copy if it lies within its cell or is convex (a sphere, a box, a capsule, …), whatever its size. A shape without end along a repeated axis counts by what in it changes along the axis (a floor is the same in every copy: only the shapes on it count); one that changes without end along it (a tilted plane, a half-space along its normal) is refused, unless it is mirror-symmetric across the axis.", "sphere(0.4).repeat([2.0, 0.0, 2.0])", |c| {
        let s = c.this_shape()?;
        ok(s.repeat(c.offset(0, &s, 0.0)?))
    }),
    method(G::Domain, R::Shape, "repeat_limited", &[p("period", Offset), p("count", Offset)], "shape", "Copies at `period * i` for whole `i` in `[-count, count]` per axis (each count a whole number up to 10000), about the origin: repeat first, then move the whole. As for `repeat`, best kept within its cell; one that is not mirror-symmetric costs twice or more per such axis (that has more than one copy), and one that changes without end along a repeated axis is refused, symmetric or not.", "sphere(0.4).repeat_limited([1.0, 0.0, 1.0], [2.0, 0.0, 2.0])", |c| {
        let s = c.this_shape()?;
        ok(s.repeat_limited(c.offset(0, &s, 0.0)?, c.offset(1, &s, 0.0)?))
    }),
    method(G::Domain, R::Shape, "repeat_polar", &[p("n", Int)], "shape", "`n` copies (1 to 10000) around the y axis (2D: around the origin). Best kept within its sector, ±180/n degrees about +x (as in the example). A shape that is not symmetric about the plane of the y axis and +x (turned, or moved off it along z; in 2D, about the x axis) may be nearer in another sector than in its own, so the copies of every sector that can hold the nearest are evaluated and the field stays the nearest copy's distance: twice the cost for a shape within its sector, more for one wider or turned off it, and all `n` for one around the axis; a shape that would need more than 8 copies a point (32 around the axis) is refused. A symmetric shape within its sector costs one copy.", "sphere(0.3).translate(2.0, 0.0, 0.0).repeat_polar(8)", |c| {
        let n = c.count(0, "n", sdfray_field::POLAR_COPIES)?;
        ok(c.this_shape()?.repeat_polar(n))
    }),
    method(G::Domain, R::Shape, "elongate", &[p("h", Offset)], "shape", "Stretch by inserting a slab of half-size `h` per axis at the centre.", "sphere(0.5).elongate([1.0, 0.0, 0.0])", |c| {
        let s = c.this_shape()?;
        ok(s.elongate(c.offset(0, &s, 0.0)?))
    }),
    method(G::Domain, R::Shape, "twist", &[p("k", F)], "shape", "Twist about the y axis by `k` radians per unit of height (raises the Lipschitz bound).", "box3([0.5, 1.5, 0.5]).twist(1.2)", |c| ok(c.this_shape()?.twist(c.f(0)?))),
    method(G::Domain, R::Shape, "bend", &[p("k", F)], "shape", "Bend: rotate the (x, y) plane by `k * x` radians (raises the Lipschitz bound).", "box3([1.5, 0.2, 0.5]).bend(0.4)", |c| ok(c.this_shape()?.bend(c.f(0)?))),
    method(G::Domain, R::Shape, "displace", &[p("noise", NoiseK), p("amplitude", F)], "shape", "Displace the surface by `amplitude * noise(p)` (raises the Lipschitz bound).", "sphere(1.0).displace(perlin(3).frequency(2.0), 0.1)", |c| ok(c.this_shape()?.displace(&c.noise(0)?, c.f(1)?))),
    method(G::Material, R::Shape, "material", &[p("m", Any)], "shape", "Give the shape a material: a map `#{ color: rgb(..), specular: .., .. }` (see Materials), a colour, or a numeric tag (0 to 16777216) set with `scene.material(tag, ..)`. Parts that already have a material keep it.", "sphere(1.0).material(#{ color: rgb(0.9, 0.5, 0.3), specular: 0.5 })", |c| {
        let tag = materials::tag_of(c, 0)?;
        let tagged = c.this_shape()?.tag(tag);
        c.state.tagged_at(tagged.id(), c);
        ok(tagged)
    }),
    // ---- queries ---------------------------------------------------------------------
    method(G::Query, R::Shape, "distance", &[p("p", Offset)], "float", "The field's value at point `p` (for placing things on surfaces; near a part a union rescales, the value is scaled down by the part's bound over the union's). A 2D shape takes `[x, y]` too.", "sphere(1.0).distance([0.0, 3.0, 0.0])", |c| {
        let s = c.this_shape()?;
        Ok(float(s.eval_reference(c.offset(0, &s, 0.0)?)))
    }),
    method(G::Query, R::Shape, "lipschitz", &[], "float", "The shape's Lipschitz bound L (1 for exact distances).", "box3([0.5, 1.5, 0.5]).twist(1.2).lipschitz()", |c| Ok(float(c.this_shape()?.lipschitz()))),
    method(G::Query, R::Shape, "steepest", &[], "float", "The bound as if no union rescaled its parts (at least `lipschitz()`): a union takes its flattest part's bound, but near a steeper part steps are still divided by this.", "(box3([0.5, 1.5, 0.5]).twist(1.2) | plane([0.0, 1.0, 0.0], 0.0)).steepest()", |c| Ok(float(c.this_shape()?.steepest()))),
    method(G::Query, R::Shape, "node_count", &[], "int", "The number of nodes in the shape's graph, as the `nodes` limit counts them: a part used twice counts twice, and a repeated part off its cell's centre once per copy evaluated.", "(sphere(1.0) | plane()).node_count()", |c| Ok(int(c.this_shape()?.node_count() as i64))),
    method(G::Query, R::Shape, "dim", &[], "string", "`\"2D\"` or `\"3D\"`.", "circle(1.0).dim()", |c| Ok(Dynamic::from(c.this_shape()?.dim().to_string()))),
    method(G::Query, R::Shape, "exactness", &[], "string", "`\"exact\"`, `\"exact outside\"`, `\"bound\"` or `\"estimate\"`.", "sphere(1.0).smooth_union(sphere(0.5), 0.2).exactness()", |c| Ok(Dynamic::from(c.this_shape()?.exactness().name().to_string()))),
    method(G::Query, R::Shape, "bounds_min", &[], "vec3", "The low corner of a box that holds the surface (components may be infinite: a 2D shape's z is).", "sphere(1.0).translate(0.0, 1.0, 0.0).bounds_min()", |c| ok(c.this_shape()?.bounds().min)),
    method(G::Query, R::Shape, "bounds_max", &[], "vec3", "The high corner of a box that holds the surface (components may be infinite).", "sphere(1.0).bounds_max()", |c| ok(c.this_shape()?.bounds().max)),
    // ---- noise -----------------------------------------------------------------------
    free(G::Noise, "perlin", &[d("seed", Int, Lit::I(0))], "noise", "One octave of 3D Perlin (gradient) noise at frequency 1.", "perlin(7)", |c| ok(Noise::perlin(c.u32(0, "seed")?))),
    free(G::Noise, "value_noise", &[d("seed", Int, Lit::I(0))], "noise", "One octave of 3D value noise at frequency 1 (Rust: `Noise::value`).", "value_noise(5).frequency(1.5)", |c| ok(Noise::value(c.u32(0, "seed")?))),
    method(G::Noise, R::Noise, "frequency", &[p("f", F)], "noise", "Set the base frequency (lattice cells per unit).", "perlin(1).frequency(0.35)", |c| checked_noise(c, c.this_noise()?.frequency(c.f(0)?))),
    method(G::Noise, R::Noise, "fbm", &[p("octaves", Int), d("lacunarity", F, Lit::F(2.0)), d("gain", F, Lit::F(0.5))], "noise", "Fractal sum of `octaves` octaves (1 to 16), each `lacunarity` times the frequency and `gain` times the amplitude of the last.", "perlin(11).fbm(5, 2.0, 0.5)", |c| {
        let o = c.count(0, "octaves", sdfray_field::OCTAVES)?;
        checked_noise(c, c.this_noise()?.fbm(o, c.f(1)?, c.f(2)?))
    }),
    method(G::Noise, R::Noise, "planar", &[], "noise", "Make the noise 2D over (x, z), for heightfields.", "perlin(11).planar().frequency(0.35)", |c| ok(c.this_noise()?.planar())),
    method(G::Noise, R::Noise, "sample", &[p("p", V3)], "float", "The noise's value at point `p`.", "perlin(1).sample([0.3, 0.1, 0.2])", |c| Ok(float(c.this_noise()?.eval(c.v3(0)?)))),
    // ---- materials -------------------------------------------------------------------
    free(G::Material, "checker", &[p("other", Color), d("scale", F, Lit::F(1.0))], "pattern", "A 3D checkerboard of the material's colour and `other`, cells of size `scale`, averaged over each sample's footprint on the surface (so it does not shimmer into moiré toward the horizon).", "checker(rgb(0.45, 0.45, 0.45), 1.0)", |c| {
        let pat = Pattern::Checker { other: c.v3(0)?, scale: c.f(1)? };
        materials::check_pattern(c, &pat)?;
        ok(pat)
    }),
    free(G::Material, "noise_pattern", &[p("other", Color), p("noise", NoiseK)], "pattern", "Blend from the material's colour to `other` by a noise: its mean in the middle, 2.5 standard deviations either side (or the noise's bound, if nearer) at each colour, clamped past them; the octaves finer than a sample's footprint on the surface fade out (so they do not alias far off).", "noise_pattern(rgb(0.35, 0.5, 0.25), value_noise(5).frequency(1.5))", |c| {
        let pat = Pattern::Noise { other: c.v3(0)?, noise: c.noise(1)? };
        materials::check_pattern(c, &pat)?;
        ok(pat)
    }),
    // ---- lights ----------------------------------------------------------------------
    free(G::Light, "sun", &[p("direction", V3)], "light", "A white light at infinity from `direction` (toward the light), soft shadows k = 16.", "sun(vec3(-0.5, 0.8, -0.3))", |c| {
        let l = Light::sun(c.v3(0)?);
        checked(l, l.validate())
    }),
    free(G::Light, "point_light", &[p("position", V3), d("intensity", F, Lit::F(1.0))], "light", "A white point light with inverse-square falloff and hard shadows (Rust: `Light::point`).", "point_light(vec3(3.0, 3.0, -3.0), 4.0)", |c| {
        let l = Light::point(c.v3(0)?, c.f(1)?);
        checked(l, l.validate())
    }),
    method(G::Light, R::Light, "color", &[p("c", Color)], "light", "Set the light's colour (linear RGB).", "sun([0.0, 1.0, 0.0]).color(rgb(1.0, 0.85, 0.6))", |c| {
        let l = Light { color: c.v3(0)?, ..c.this_light()? };
        checked(l, l.validate())
    }),
    method(G::Light, R::Light, "intensity", &[p("i", F)], "light", "Set the intensity multiplier.", "sun([0.0, 1.0, 0.0]).intensity(1.1)", |c| {
        let l = Light { intensity: c.f(0)?, ..c.this_light()? };
        checked(l, l.validate())
    }),
    method(G::Light, R::Light, "soft_shadows", &[d("k", F, Lit::F(16.0))], "light", "Soft shadows by Quilez's penumbra estimate; larger `k` is sharper (2 very soft, 32 nearly hard).", "sun([0.0, 1.0, 0.0]).soft_shadows(8.0)", |c| {
        let l = Light { shadows: Shadows::Soft { k: c.f(0)? }, ..c.this_light()? };
        checked(l, l.validate())
    }),
    method(G::Light, R::Light, "hard_shadows", &[], "light", "Hard shadows: any hit toward the light blocks it.", "sun([0.0, 1.0, 0.0]).hard_shadows()", |c| ok(Light { shadows: Shadows::Hard, ..c.this_light()? })),
    method(G::Light, R::Light, "no_shadows", &[], "light", "No shadow rays for this light.", "point_light([0.0, 3.0, 0.0]).no_shadows()", |c| ok(Light { shadows: Shadows::Off, ..c.this_light()? })),
    // ---- camera ----------------------------------------------------------------------
    free(G::Camera, "look_at", &[p("eye", V3), p("target", V3), d("fov", F, Lit::F(40.0))], "camera", "A perspective camera at `eye` looking at `target`, `fov` degrees vertically; y up (z up for a view straight up or down).", "look_at(vec3(0.0, 2.0, -6.0), vec3(0.0, 1.0, 0.0), 40.0)", |c| {
        let cam = Camera::look_at(c.v3(0)?, c.v3(1)?, c.f(2)?);
        checked(cam, cam.validate())
    }),
    free(G::Camera, "orthographic", &[p("eye", V3), p("target", V3), p("view_height", F)], "camera", "An orthographic camera: parallel rays, the image spans `view_height` world units vertically.", "orthographic(vec3(0.0, 0.0, -2.0), vec3(0.0, 0.0, 0.0), 2.0)", |c| {
        let cam = Camera::orthographic(c.v3(0)?, c.v3(1)?, c.f(2)?);
        checked(cam, cam.validate())
    }),
    method(G::Camera, R::Camera, "up", &[p("up", V3)], "camera", "Set the up hint (default y; z for a view straight up or down): the direction that points up in the image.", "look_at([0.0, 0.0, -5.0], [0.0, 0.0, 0.0]).up([1.0, 1.0, 0.0])", |c| {
        let cam = Camera { up: c.v3(0)?, ..c.this_camera()? };
        checked(cam, cam.validate())
    }),
    // ---- settings values -------------------------------------------------------------
    free(G::Settings, "ao", &[d("samples", Int, Lit::I(5)), d("distance", F, Lit::F(0.5)), d("strength", F, Lit::F(1.0))], "ao", "Ambient occlusion from `samples` taps (1 to 16) along the normal up to `distance`, for `settings(#{ ao: .. })`.", "ao(5, 0.5, 1.0)", |c| {
        let ao = AmbientOcclusion { samples: c.count(0, "samples", 1..=16)?, distance: c.f(1)?, strength: c.f(2)? };
        let s = sdfray_render::RenderSettings { ao: Some(ao), ..Default::default() };
        checked(ao, s.validate())
    }),
    free(G::Settings, "fog", &[p("color", Color), p("density", F)], "fog", "Exponential distance fog over surfaces: transmittance `exp(-density * t)` at a hit `t` away, for `settings(#{ fog: .. })`. The sky is not fogged: give the fog the sky's horizon colour, or far surfaces fade to a colour the horizon beside them is not.", "fog(rgb(0.7, 0.76, 0.85), 0.025)", |c| {
        let f = Fog { color: c.v3(0)?, density: c.f(1)? };
        let s = sdfray_render::RenderSettings { fog: Some(f), ..Default::default() };
        checked(f, s.validate())
    }),
    free(G::Settings, "sky", &[p("zenith", Color), p("horizon", Color), p("ground", Color)], "sky", "A vertical gradient behind the scene, for `settings(#{ sky: .. })`.", "sky(rgb(0.25, 0.45, 0.85), rgb(0.75, 0.82, 0.92), rgb(0.35, 0.35, 0.35))", |c| {
        let s = Sky { zenith: c.v3(0)?, horizon: c.v3(1)?, ground: c.v3(2)? };
        materials::check_sky(c, &s)?;
        ok(s)
    }),
    free(G::Settings, "sky", &[p("color", Color)], "sky", "A flat background colour (Rust: `Sky::flat`).", "sky(rgb(0.08, 0.09, 0.12))", |c| {
        let s = Sky::flat(c.v3(0)?);
        materials::check_sky(c, &s)?;
        ok(s)
    }),
    // ---- the scene -------------------------------------------------------------------
    free(G::Scene, "scene", &[p("shape", Shape)], "scene", "A scene of a 3D shape with the default camera, one sun and default settings; the script's last value.", "scene(sphere(1.0) | plane())", |c| {
        let field = c.shape(0)?;
        if field.dim() != Dim::D3 {
            return Err(c.wrong("needs a 3D shape, got a 2D one (extrude or revolve it, or use figure(shape))"));
        }
        ok(SceneVal {
            scene: Scene::new(field),
            default_lights: true,
            sites: SceneSites::made(c.site()),
            set: SetMaterials::default(),
        })
    }),
    method(G::Scene, R::Scene, "camera", &[p("camera", Kind::Camera)], "scene", "Set the camera.", "scene(sphere(1.0)).camera(look_at([0.0, 1.0, -4.0], [0.0, 0.0, 0.0], 45.0))", |c| {
        let mut s = c.this_scene()?;
        s.scene.camera = c.camera(0)?;
        s.sites.camera = Some(c.site());
        ok(s)
    }),
    method(G::Scene, R::Scene, "light", &[p("light", Kind::Light)], "scene", "Add a light (a scene has at most 64); the first call replaces the default sun.", "scene(sphere(1.0)).light(sun([-0.5, 0.8, -0.4]))", |c| {
        let mut s = c.this_scene()?;
        if s.default_lights {
            s.scene.lights.clear();
            s.default_lights = false;
        }
        s.scene.lights.push(c.light(0)?);
        if s.scene.lights.len() > 64 {
            return Err(c.bad("a scene has at most 64 lights"));
        }
        ok(s)
    }),
    method(G::Scene, R::Scene, "lights", &[p("lights", LightsK)], "scene", "Replace all lights (at most 64; an empty array: no lights).", "scene(sphere(1.0)).lights([sun([0.0, 1.0, 0.0]), point_light([2.0, 2.0, -2.0], 3.0)])", |c| {
        let mut s = c.this_scene()?;
        s.scene.lights = c.lights(0)?;
        s.default_lights = false;
        if s.scene.lights.len() > 64 {
            return Err(c.bad(format!("a scene has at most 64 lights, got {}", s.scene.lights.len())));
        }
        ok(s)
    }),
    method(G::Scene, R::Scene, "settings", &[p("settings", Map)], "scene", "Change render settings from a map (see Render settings); keys not given keep their values.", "scene(sphere(1.0)).settings(#{ reflections: 2, spp: 4, fog: fog(rgb(0.7, 0.76, 0.85), 0.025) })", |c| {
        let mut s = c.this_scene()?;
        let map = c.map(0)?;
        crate::settings::apply(c, &mut s.scene.settings, &map)?;
        if map.contains_key("march") {
            s.sites.march = Some(c.site());
        }
        ok(s)
    }),
    method(G::Scene, R::Scene, "material", &[p("tag", Int), p("m", Any)], "scene", "Set the material of a numeric tag (as given to `shape.material(tag)`: 0 to 16777216, which the material AOV holds exactly).", "scene(sphere(1.0).material(7)).material(7, #{ color: rgb(0.2, 0.6, 0.9) })", |c| {
        let mut s = c.this_scene()?;
        let tag = materials::numeric_tag(c, c.i(0)?)?;
        c.state.materials_mark_explicit(tag).map_err(|m| c.bad(m))?;
        // (a tag names a material here: it cannot be one)
        let m = materials::material_of(c, &c.any(1)?, "m", "a material map #{ color: .. } or a colour")?;
        lock(&c.state.given).entry(tag).or_insert_with(|| c.site());
        s.set = s.set.with(tag, m);
        ok(s)
    }),
    // ---- figures ---------------------------------------------------------------------
    free(G::Figure, "figure", &[p("shape", Shape)], "figure", "A 2D figure of a 2D shape, viewed to fit its bounds (a region that must meet the limits of `view`: for a shape far from the origin or vast, give one); the script's last value.", "figure(circle(1.0) | box2([2.0, 0.2]))", |c| {
        let field = c.shape(0)?;
        if field.dim() != Dim::D2 {
            return Err(c.wrong("needs a 2D shape, got a 3D one (use scene(shape) for 3D)"));
        }
        ok(FigureVal { field, view: None, made: Some(c.site()), viewed: None })
    }),
    method(G::Figure, R::Figure, "view", &[p("center", V2), p("height", F)], "figure", "Show the region of height `height` (world units) centred on `center`; it must lie within 1e6 of 0, the height counting twice (for a wide picture), and be at least 0.0001 high and 4e-4 of how far it reaches (narrower, an f32 has too few steps across it there).", "figure(circle(1.0)).view([0.0, 0.0], 3.0)", |c| {
        let (center, h) = (c.v2(0)?, c.f(1)?);
        if !(center.is_finite() && h.is_finite() && h > 0.0) {
            return Err(c.bad(format!("height must be positive and center finite, got {h} and {center}")));
        }
        // (where a figure's pixels still have steps of their own: the renderers'
        // limit, checked here so that the error has its place in the script; the
        // height counts twice for a wide picture)
        if !crate::showable(center, h) {
            return Err(c.bad(format!(
                "the region must lie within {:e} of 0 and be at least {} high and {:e} of how far it reaches, got height {} about [{}, {}]",
                crate::FIGURE_VIEW_REACH,
                crate::FIGURE_VIEW_MIN_HEIGHT,
                crate::FIGURE_VIEW_SHARE,
                sdfray_field::readable(h),
                sdfray_field::readable(center.x),
                sdfray_field::readable(center.y)
            )));
        }
        ok(FigureVal { view: Some((center, h)), viewed: Some(c.site()), ..c.this_figure()? })
    }),
    // ---- random ----------------------------------------------------------------------
    free(G::Random, "rng", &[d("seed", Int, Lit::I(1))], "rng", "A seeded random number generator (xorshift64*, the one `blobs` uses); copies share its state.", "rng(42)", |c| {
        let seed = c.i(0)?;
        ok(Rng::new(seed as u64))
    }),
    method(G::Random, R::Rng, "next", &[], "float", "The next number in [0, 1).", "rng(1).next()", |c| Ok(float(c.this_rng()?.next_f32()))),
    method(G::Random, R::Rng, "range", &[p("lo", F), p("hi", F)], "float", "The next number in [lo, hi).", "rng(1).range(-1.0, 1.0)", |c| {
        let (lo, hi) = (c.f(0)?, c.f(1)?);
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(c.bad(format!("lo and hi must be finite with lo at most hi, got {lo} and {hi}")));
        }
        let u = c.this_rng()?.next_f32();
        let v = lo + (hi - lo) * u;
        // (a range wider than an f32 reaches, -3e38..3e38: its width overflows, so
        // it is taken in f64, and kept inside [lo, hi) after rounding back)
        let v = if v.is_finite() { v } else { (lo as f64 + (hi as f64 - lo as f64) * u as f64) as f32 };
        Ok(float(if v >= hi && lo < hi { hi.next_down().max(lo) } else { v.max(lo) }))
    }),
];

/// `n`, checked; an error names the call (`fbm: octaves ..`), not the noise type.
fn checked_noise(c: &Call, n: Noise) -> Result<Dynamic, Fault> {
    n.validate().map_err(|e| {
        let m = e.to_string();
        let message = match m.strip_prefix("noise: ") {
            Some(rest) => format!("{}: {rest}", c.name),
            None => m,
        };
        Fault { kind: ErrorKind::Value, message }
    })?;
    ok(n)
}

//! The sandboxed Rhai engine: limits, the confined module resolver, the custom
//! types, vector arithmetic and every binding of the table.
//!
//! Rhai's core has no file, network or process access; the only way out is
//! `import`, which goes through [`Resolver`](crate::resolver::Resolver) and reaches
//! only `.rhai` files inside the scene's folder. `eval` is disabled (it would run
//! code that no diagnostic can point into), `print` and `debug` go to the caller's
//! callback (the library never touches the terminal), and undefined variables are
//! compile errors (strict mode). Rejected: `Engine::new_raw` with hand-picked
//! packages, which loses the ordinary math, string and array functions that
//! scene scripts use and are all pure.

use crate::error::{ErrorKind, Fault, fault};
use crate::limits::Limit;
use crate::resolver::Resolver;
use crate::state::State;
use crate::table::{self, Call, Func};
use crate::values::{FigureVal, Rng, SceneVal, Val, convert, describe_bad, fmt_num};
use glam::{Vec2, Vec3};
use rhai::{Dynamic, Engine, EvalAltResult, INT, NativeCallContext};
use sdfray_field::{Noise, Sdf};
use sdfray_render::{AmbientOcclusion, Camera, Fog, Light, Pattern, Sky};

/// The tokens a run's progress check stops a script with, by cause.
pub(crate) const STOP_MEMORY: &str = "memory";
pub(crate) const STOP_SECONDS: &str = "seconds";
pub(crate) const STOP_CANCELLED: &str = "cancelled";
/// The progress token of a script past its operations (counted here: Rhai's own
/// count starts again for every function an array method calls).
pub(crate) const STOP_OPERATIONS: &str = "operations";
use std::any::TypeId;
use std::sync::Arc;

// `rhai::FLOAT` is `f32` (the `f32_float` feature): script numbers are the field's numbers
const _: fn(rhai::FLOAT) -> f32 = |x| x;

/// Where `print` and `debug` output goes.
pub type PrintFn = Arc<dyn Fn(&str) + Send + Sync>;

/// Run one binding: convert the arguments, call, check the result.
fn invoke(
    func: &'static Func,
    st: &State,
    ctx: &NativeCallContext,
    args: &mut [&mut Dynamic],
) -> Result<Dynamic, Box<EvalAltResult>> {
    let pos = ctx.call_position();
    let (this, rest): (Option<Dynamic>, &[&mut Dynamic]) = match func.recv {
        Some(_) if !args.is_empty() => (Some((*args[0]).clone()), &args[1..]),
        _ => (None, &args[..]),
    };
    let mut vals = Vec::with_capacity(func.params.len());
    for (i, p) in func.params.iter().enumerate() {
        let v = match rest.get(i) {
            Some(d) => convert(p.kind, d).ok_or_else(|| {
                let got = describe_bad(p.kind, d);
                let msg = if func.is_operator() {
                    format!("`{}` needs {} on the right, got {got}", func.name, p.kind.expected())
                } else {
                    format!("{}: {} must be {}, got {got}", func.name, p.name, p.kind.expected())
                };
                fault(ErrorKind::Arguments, msg, pos)
            })?,
            None => match p.default {
                Some(l) => l.to_val(p.kind),
                None => return Err(fault(ErrorKind::Arguments, format!("{}: missing {}", func.name, p.name), pos)),
            },
        };
        vals.push(v);
    }
    let mut call = Call { name: func.name, this, args: vals, state: st, source: ctx.call_source(), pos };
    let out = (func.run)(&mut call).map_err(|f| fault(f.kind, f32_hint(f.message), pos))?;
    if let Some(s) = out.read_lock::<Sdf>() {
        if let Some(e) = s.error() {
            return Err(fault(ErrorKind::Value, f32_hint(e.to_string()), pos));
        }
        if s.node_count() > st.limits.nodes {
            return Err(fault(ErrorKind::Limit(Some(Limit::Nodes)), st.limits.exceeded(Limit::Nodes), pos));
        }
        // (where a steep part was made, for the warning about it: not a call
        // that handed back a shape it was given, as `union_all([s])` does)
        if s.steepest() > sdfray_field::STEEP_PART && !gave(&call, s.id()) {
            st.steep_at(s.id(), &call);
        }
    }
    Ok(out)
}

/// Whether a call was given the shape `id` (as its receiver or an argument).
fn gave(call: &Call, id: usize) -> bool {
    let this = call.this.as_ref().and_then(|d| d.read_lock::<Sdf>().map(|s| s.id()));
    this == Some(id)
        || call.args.iter().any(|v| match v {
            Val::Shape(s) => s.id() == id,
            Val::Shapes(list) => list.iter().any(|s| s.id() == id),
            _ => false,
        })
}

fn shape_text(s: &Sdf) -> String {
    let n = s.node_count();
    format!("shape({}, {}, {n} node{})", s.kind_name(), s.dim(), if n == 1 { "" } else { "s" })
}

fn vec3_text(v: &Vec3) -> String {
    format!("vec3({}, {}, {})", fmt_num(v.x), fmt_num(v.y), fmt_num(v.z))
}

fn vec2_text(v: &Vec2) -> String {
    format!("vec2({}, {})", fmt_num(v.x), fmt_num(v.y))
}

fn register_vectors(e: &mut Engine) {
    e.register_get_set("x", |v: &mut Vec3| v.x, |v: &mut Vec3, x: f32| v.x = x);
    e.register_get_set("y", |v: &mut Vec3| v.y, |v: &mut Vec3, x: f32| v.y = x);
    e.register_get_set("z", |v: &mut Vec3| v.z, |v: &mut Vec3, x: f32| v.z = x);
    e.register_get_set("x", |v: &mut Vec2| v.x, |v: &mut Vec2, x: f32| v.x = x);
    e.register_get_set("y", |v: &mut Vec2| v.y, |v: &mut Vec2, x: f32| v.y = x);
    // (a whole number too, as everywhere a number goes)
    e.register_set("x", |v: &mut Vec3, x: INT| v.x = x as f32);
    e.register_set("y", |v: &mut Vec3, x: INT| v.y = x as f32);
    e.register_set("z", |v: &mut Vec3, x: INT| v.z = x as f32);
    e.register_set("x", |v: &mut Vec2, x: INT| v.x = x as f32);
    e.register_set("y", |v: &mut Vec2, x: INT| v.y = x as f32);
    macro_rules! arith {
        ($t:ty) => {
            e.register_fn("+", |a: $t, b: $t| a + b);
            e.register_fn("-", |a: $t, b: $t| a - b);
            e.register_fn("*", |a: $t, b: $t| a * b);
            e.register_fn("/", |a: $t, b: $t| a / b);
            e.register_fn("-", |a: $t| -a);
            e.register_fn("==", |a: $t, b: $t| a == b);
            e.register_fn("!=", |a: $t, b: $t| a != b);
            e.register_fn("+", |a: $t, s: f32| a + s);
            e.register_fn("-", |a: $t, s: f32| a - s);
            e.register_fn("*", |a: $t, s: f32| a * s);
            e.register_fn("/", |a: $t, s: f32| a / s);
            e.register_fn("+", |s: f32, a: $t| s + a);
            e.register_fn("-", |s: f32, a: $t| s - a);
            e.register_fn("*", |s: f32, a: $t| a * s);
            e.register_fn("/", |s: f32, a: $t| s / a);
            e.register_fn("+", |a: $t, s: INT| a + s as f32);
            e.register_fn("-", |a: $t, s: INT| a - s as f32);
            e.register_fn("*", |a: $t, s: INT| a * s as f32);
            e.register_fn("/", |a: $t, s: INT| a / s as f32);
            e.register_fn("+", |s: INT, a: $t| s as f32 + a);
            e.register_fn("-", |s: INT, a: $t| s as f32 - a);
            e.register_fn("*", |s: INT, a: $t| a * s as f32);
            e.register_fn("/", |s: INT, a: $t| s as f32 / a);
        };
    }
    arith!(Vec3);
    arith!(Vec2);
    e.register_fn("to_string", |v: &mut Vec3| vec3_text(v));
    e.register_fn("to_debug", |v: &mut Vec3| vec3_text(v));
    e.register_fn("to_string", |v: &mut Vec2| vec2_text(v));
    e.register_fn("to_debug", |v: &mut Vec2| vec2_text(v));
}

/// A message that shows an infinite value gets why: script numbers are f32, so
/// a literal past its range reads as ±inf.
fn f32_hint(mut msg: String) -> String {
    // (a value shown, not a word the script wrote: `got inf`, `[1, inf, 1]`)
    let shown = ["got inf", "got -inf", "[inf", "[-inf", ", inf", ", -inf"]
        .iter()
        .any(|w| msg.match_indices(w).any(|(i, _)| !msg[i + w.len()..].starts_with(|c: char| c.is_alphanumeric())));
    // (once: a binding's own message may say it already)
    if shown && !msg.contains(sdfray_field::INF_NOTE) {
        msg.push_str(sdfray_field::INF_NOTE);
    }
    msg
}

/// The script's value types, their names in the language and how messages
/// describe them, written once for the engine (which names them in its
/// messages), for [`type_label`] and for [`TYPE_NAMES`].
macro_rules! script_types {
    ($($t:ident => $name:literal, $desc:literal),* $(,)?) => {
        fn register_type_names(e: &mut Engine) {
            $(e.register_type_with_name::<$t>($name);)*
        }

        /// The language's name of a value of one of the types registered here.
        pub(crate) fn type_label(d: &Dynamic) -> Option<&'static str> {
            $(if d.is::<$t>() {
                return Some($name);
            })*
            None
        }

        /// Each script type: its Rust name (as Rhai gives it in some messages),
        /// its name in the language, and that name with its article.
        pub(crate) const TYPE_NAMES: &[(&str, &str, &str)] = &[$((stringify!($t), $name, $desc)),*];
    };
}

script_types! {
    Sdf => "shape", "a shape",
    Noise => "noise", "a noise",
    Light => "light", "a light",
    Camera => "camera", "a camera",
    Pattern => "pattern", "a pattern",
    AmbientOcclusion => "ao", "an ao setting",
    Fog => "fog", "a fog setting",
    Sky => "sky", "a sky",
    SceneVal => "scene", "a scene",
    FigureVal => "figure", "a figure",
    Rng => "rng", "an rng",
    Vec3 => "vec3", "a vec3",
    Vec2 => "vec2", "a vec2",
    Fault => "error", "an error",
}

fn register_types(e: &mut Engine) {
    register_type_names(e);
    e.register_fn("to_string", |s: &mut Sdf| shape_text(s));
    e.register_fn("to_debug", |s: &mut Sdf| shape_text(s));
    // (printed and interpolated in the language's own words, not as Rust structs)
    macro_rules! text {
        ($t:ty, $f:expr) => {
            e.register_fn("to_string", $f);
            e.register_fn("to_debug", $f);
        };
    }
    text!(Noise, |_: &mut Noise| "noise".to_string());
    text!(Light, |l: &mut Light| light_text(l));
    text!(Camera, |c: &mut Camera| camera_text(c));
    text!(Pattern, |_: &mut Pattern| "pattern".to_string());
    text!(AmbientOcclusion, |a: &mut AmbientOcclusion| {
        format!("ao({}, {}, {})", a.samples, fmt_num(a.distance), fmt_num(a.strength))
    });
    text!(Fog, |f: &mut Fog| format!("fog({}, {})", vec3_text(&f.color), fmt_num(f.density)));
    text!(Sky, |_: &mut Sky| "sky".to_string());
    text!(Rng, |_: &mut Rng| "rng".to_string());
    text!(SceneVal, |s: &mut SceneVal| format!("scene({})", shape_text(&s.scene.field)));
    text!(FigureVal, |s: &mut FigureVal| format!("figure({})", shape_text(&s.field)));
    // an error a `catch` holds: its message (and `e.message`)
    text!(Fault, |f: &mut Fault| f.message.clone());
    e.register_get("message", |f: &mut Fault| f.message.clone());
    // a closure by what it is, not by Rhai's name for it (`anon$` and a hash)
    text!(rhai::FnPtr, |f: &mut rhai::FnPtr| fn_text(f));
}

/// A function pointer in the language's words: a closure, or the function it names.
pub(crate) fn fn_text(f: &rhai::FnPtr) -> String {
    if f.fn_name().starts_with("anon$") { "a closure".to_string() } else { format!("Fn(\"{}\")", f.fn_name()) }
}

fn light_text(l: &Light) -> String {
    use sdfray_render::{LightKind, Shadows};
    let kind = match l.kind {
        LightKind::Sun { direction } => format!("sun toward {}", vec3_text(&direction)),
        LightKind::Point { position } => format!("point light at {}", vec3_text(&position)),
    };
    let shadows = match l.shadows {
        Shadows::Off => "no shadows".to_string(),
        Shadows::Hard => "hard shadows".to_string(),
        Shadows::Soft { k } => format!("soft shadows k {}", fmt_num(k)),
    };
    format!("light({kind}, colour {}, intensity {}, {shadows})", vec3_text(&l.color), fmt_num(l.intensity))
}

fn camera_text(c: &Camera) -> String {
    use sdfray_render::Projection;
    let view = match c.projection {
        Projection::Perspective { fov_y } => format!("fov {}", fmt_num(fov_y)),
        Projection::Orthographic { view_height } => format!("orthographic, view height {}", fmt_num(view_height)),
    };
    format!("camera(eye {}, target {}, {view})", vec3_text(&c.eye), vec3_text(&c.target))
}

/// A sandboxed engine with every binding, for one run with `state`.
pub(crate) fn build(state: Arc<State>, opts: &crate::Options) -> Engine {
    let mut e = Engine::new();
    e.set_module_resolver(Resolver { state: state.clone() });
    e.disable_symbol("eval");
    // no AST optimizer: a script runs once, so folding its constants saves
    // nothing, and the optimizer takes time exponential in some nestings (each
    // `switch`'s default case is optimized twice: 24 nested ones took 7 s, before
    // any operation the limits count)
    e.set_optimization_level(rhai::OptimizationLevel::None);
    let l = &state.limits;
    e.set_max_operations(l.operations.max(1));
    // (the depths are clamped here too: the fields are public, and past the
    // bound Rhai's recursion overflows an 8 MiB stack, which aborts the process)
    let (calls, depth) = l.depths();
    e.set_max_call_levels(calls);
    e.set_max_expr_depths(depth, (depth / 2).max(1));
    e.set_max_string_size(l.string_size.max(1));
    e.set_max_array_size(l.array_size.max(1));
    e.set_max_map_size(l.map_size.max(1));
    // checked at every operation: what the script holds (Rhai bounds each
    // string, array and map, but not a map or array filled by index with big
    // values) and the caller's cancel flag; and every 64th, the clock. The token
    // says which stopped the script.
    let memory = opts.memory.clone().map(|held| {
        let (base, cap) = (held(), i64::try_from(l.memory).unwrap_or(i64::MAX).saturating_mul(1 << 20));
        move || held().saturating_sub(base) > cap
    });
    let cancel = opts.cancel.clone();
    let deadline = std::time::Instant::now().checked_add(std::time::Duration::from_secs(l.seconds.max(1)));
    // (every operation of the run, those of the functions that `map`, `filter`,
    // `sort` and the like call included: Rhai counts each of those calls from 0)
    let (counted, most) = (std::sync::atomic::AtomicU64::new(0), l.operations.max(1));
    e.on_progress(move |_| {
        let ops = counted.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if cancel.as_ref().is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed)) {
            Some(STOP_CANCELLED.into())
        } else if memory.as_ref().is_some_and(|over| over()) {
            Some(STOP_MEMORY.into())
        } else if ops > most {
            Some(STOP_OPERATIONS.into())
        } else if ops % 64 == 0 && deadline.is_some_and(|d| std::time::Instant::now() > d) {
            Some(STOP_SECONDS.into())
        } else {
            None
        }
    });
    e.set_strict_variables(true);
    e.set_fail_on_invalid_map_property(true);
    match opts.on_print.clone() {
        Some(f) => {
            let g = f.clone();
            e.on_print(move |s| f(s));
            e.on_debug(move |s, src, pos| match (src, pos.line()) {
                (Some(src), Some(line)) => g(&format!("{src}:{line}: {s}")),
                _ => g(s),
            });
        }
        None => {
            e.on_print(|_| {});
            e.on_debug(|_, _, _| {});
        }
    }
    register_types(&mut e);
    register_vectors(&mut e);
    crate::builtins::register(&mut e);
    for func in table::all() {
        for n in func.required()..=func.params.len() {
            let mut types: Vec<TypeId> = Vec::with_capacity(n + 1);
            if let Some(r) = func.recv {
                types.push(r.type_id());
            }
            types.extend(std::iter::repeat_n(TypeId::of::<Dynamic>(), n));
            let st = state.clone();
            e.register_raw_fn(func.name, types, move |ctx, args| invoke(func, &st, &ctx, args));
        }
    }
    e
}

//! Replacements for the few Rhai built-ins that a script could make panic, hang
//! or stall past every limit: `sort` and `sort_desc` (a NaN, or a comparer that
//! is not a total order, made the standard library's sort panic), `pad` with an
//! empty padding string (it looped forever), `replace` (one call could build a
//! string of gigabytes before the size limit looked), `sleep` (a scene
//! script has nothing to wait for, and a sleep is not an operation the limits
//! count), and `back_trace` (it answers differently under the debugger that a
//! second run to place an error uses).
//!
//! Registered on the engine, they take the place of the package functions of
//! the same names and types. Rejected: `Engine::new_raw` with the packages
//! picked by hand, which would drop the hundreds of ordinary functions with them
//! (see `engine.rs`), and catching the panics, which still printed them.

use crate::error::{ErrorKind, fault};
use rhai::{Array, Dynamic, Engine, EvalAltResult, FnPtr, INT, ImmutableString, NativeCallContext, Position};
use std::cmp::Ordering;

type Fallible<T> = Result<T, Box<EvalAltResult>>;

fn fail<T>(message: String) -> Fallible<T> {
    Err(fault(ErrorKind::Value, message, Position::NONE))
}

/// A value's kind in the language's words, with its article.
fn kind(v: &Dynamic) -> String {
    crate::values::describe_type(v.type_name())
}

/// Register every replacement on `e`.
pub(crate) fn register(e: &mut Engine) {
    e.register_fn("sort", |a: &mut Array| sort_plain(a, Ordering::Less));
    e.register_fn("sort_desc", |a: &mut Array| sort_plain(a, Ordering::Greater));
    for name in ["sort", "sort_by"] {
        e.register_fn(name, |ctx: NativeCallContext, a: &mut Array, f: FnPtr| sort_with(&ctx, a, &f));
    }
    // (Rhai's older form names the function as a string)
    e.register_fn("sort", |ctx: NativeCallContext, a: &mut Array, name: &str| sort_with(&ctx, a, &FnPtr::new(name)?));
    // (replacing can grow a string past every limit in one operation: "".replace("", s) and
    // "aaa".replace("a", s) are quadratic in s; the result's size is checked first)
    e.register_fn("replace", |ctx: NativeCallContext, s: &mut ImmutableString, find: &str, with: &str| {
        replace(&ctx, s, find, with)
    });
    e.register_fn("replace", |ctx: NativeCallContext, s: &mut ImmutableString, find: &str, with: char| {
        replace(&ctx, s, find, with.encode_utf8(&mut [0; 4]))
    });
    e.register_fn("replace", |ctx: NativeCallContext, s: &mut ImmutableString, find: char, with: &str| {
        replace(&ctx, s, find.encode_utf8(&mut [0; 4]), with)
    });
    e.register_fn("pad", |ctx: NativeCallContext, s: &mut ImmutableString, len: INT, padding: &str| {
        pad(&ctx, s, len, padding)
    });
    e.register_fn("sleep", |_: INT| -> Fallible<()> { Err(fault(ErrorKind::Unknown, SLEEP.into(), Position::NONE)) });
    e.register_fn("sleep", |_: rhai::FLOAT| -> Fallible<()> {
        Err(fault(ErrorKind::Unknown, SLEEP.into(), Position::NONE))
    });
    // (the interpreter's debugger, which places a limit reached inside a
    // function, brings it; it would tell the second run from the first)
    e.register_fn("back_trace", || -> Fallible<()> {
        Err(fault(ErrorKind::Unknown, BACK_TRACE.into(), Position::NONE))
    });
}

const BACK_TRACE: &str = "back_trace is not available in scene scripts (an error names the calls that led to it)";

const SLEEP: &str =
    "sleep is not available in scene scripts (a script builds a scene once; there is nothing to wait for)";

/// How two plain values compare, if they are of one sortable kind: numbers (a
/// NaN above every other number, so the order is total), strings, characters
/// and booleans.
fn plain_order(a: &Dynamic, b: &Dynamic) -> Option<Ordering> {
    if let (Ok(x), Ok(y)) = (a.as_int(), b.as_int()) {
        return Some(x.cmp(&y));
    }
    if let (Ok(x), Ok(y)) = (a.as_float(), b.as_float()) {
        return Some(match (x.is_nan(), y.is_nan()) {
            (false, false) => x.total_cmp(&y),
            (nx, ny) => nx.cmp(&ny),
        });
    }
    if let (Ok(x), Ok(y)) = (a.as_char(), b.as_char()) {
        return Some(x.cmp(&y));
    }
    if let (Ok(x), Ok(y)) = (a.as_bool(), b.as_bool()) {
        return Some(x.cmp(&y));
    }
    match (a.read_lock::<ImmutableString>(), b.read_lock::<ImmutableString>()) {
        (Some(x), Some(y)) => Some(x.as_str().cmp(y.as_str())),
        _ => None,
    }
}

/// `array.sort()` (`first` = `Less`) and `array.sort_desc()` (`Greater`).
fn sort_plain(a: &mut Array, first: Ordering) -> Fallible<()> {
    let Some(head) = a.first() else { return Ok(()) };
    if let Some(other) = a.iter().find(|v| v.type_id() != head.type_id()) {
        return fail(format!("sort: the elements must be of one kind, got {} and {}", kind(head), kind(other)));
    }
    // (Rhai sorts an array of `()` as it is)
    if head.is_unit() {
        return Ok(());
    }
    if a.len() > 1 && plain_order(head, head).is_none() {
        return fail(format!(
            "sort: elements like {} have no order (sort numbers, strings, characters or booleans, or give sort a function that compares two of them)",
            kind(head)
        ));
    }
    // (every pair is of one sortable kind now, so the order is total)
    let order = |x: &Dynamic, y: &Dynamic| {
        let o = plain_order(x, y).unwrap_or(Ordering::Equal);
        if first == Ordering::Less { o } else { o.reverse() }
    };
    a.sort_by(order);
    Ok(())
}

/// `array.sort(|a, b| ..)`: a merge sort that asks the script's function, which
/// returns a number (its sign orders the pair) or a boolean (true: `a` first).
/// It never panics, whatever the function answers, and an error the function
/// raises is the script's error.
fn sort_with(ctx: &NativeCallContext, a: &mut Array, f: &FnPtr) -> Fallible<()> {
    let before = |x: &Dynamic, y: &Dynamic| -> Fallible<bool> {
        let v = f.call_raw(ctx, None, [x.clone(), y.clone()])?;
        if let Ok(n) = v.as_int() {
            return Ok(n <= 0);
        }
        if let Ok(n) = v.as_float() {
            if n.is_nan() {
                return fail("sort: the function returned NaN, which orders nothing".into());
            }
            return Ok(n <= 0.0);
        }
        if let Ok(b) = v.as_bool() {
            return Ok(b);
        }
        fail(format!("sort: the function must return a number or true/false, got {}", kind(&v)))
    };
    // (on an error the array is left as it was)
    let mut src: Vec<Dynamic> = a.clone();
    merge_sort(&mut src, before)?;
    *a = src;
    Ok(())
}

/// Sort `src` by `before(x, y)` (whether `x` may stay before `y`): bottom-up
/// merges of runs of width 1, 2, 4, … (stable: ties keep their order).
fn merge_sort(src: &mut Vec<Dynamic>, before: impl Fn(&Dynamic, &Dynamic) -> Fallible<bool>) -> Fallible<()> {
    let n = src.len();
    let mut dst: Vec<Dynamic> = Vec::with_capacity(n);
    let mut width = 1;
    while width < n {
        dst.clear();
        let mut start = 0;
        while start < n {
            let mid = (start + width).min(n);
            let end = (start + 2 * width).min(n);
            let (mut i, mut j) = (start, mid);
            while i < mid && j < end {
                // the left element first unless the function puts it after
                // (a number 0 keeps the pair's order: the sort is stable)
                if before(&src[i], &src[j])? {
                    dst.push(src[i].clone());
                    i += 1;
                } else {
                    dst.push(src[j].clone());
                    j += 1;
                }
            }
            dst.extend_from_slice(&src[i..mid]);
            dst.extend_from_slice(&src[j..end]);
            start = end;
        }
        std::mem::swap(src, &mut dst);
        width *= 2;
    }
    Ok(())
}

/// `string.replace(find, with)`, its result's size checked against the string
/// limit before it is built.
fn replace(ctx: &NativeCallContext, s: &mut ImmutableString, find: &str, with: &str) -> Fallible<()> {
    // (an empty `find` matches before every character and at the end)
    let count = if find.is_empty() { s.chars().count() + 1 } else { s.matches(find).count() };
    let grown = s.len().saturating_add(count.saturating_mul(with.len())).saturating_sub(count * find.len());
    let max = ctx.engine().max_string_size();
    if max > 0 && grown > max {
        return Err(EvalAltResult::ErrorDataTooLarge("Length of string".into(), Position::NONE).into());
    }
    *s = s.replace(find, with).into();
    Ok(())
}

/// `string.pad(len, padding)`: pad with copies of `padding` up to `len`
/// characters; an empty padding is an error (it can never reach `len`).
fn pad(ctx: &NativeCallContext, s: &mut ImmutableString, len: INT, padding: &str) -> Fallible<()> {
    let have = s.chars().count();
    let Ok(len) = usize::try_from(len) else { return Ok(()) };
    if len <= have {
        return Ok(());
    }
    if padding.is_empty() {
        return fail("pad: the padding string must not be empty".into());
    }
    let max = ctx.engine().max_string_size();
    if max > 0 && len > max {
        return Err(EvalAltResult::ErrorDataTooLarge("Length of string".into(), Position::NONE).into());
    }
    let p = s.make_mut();
    p.extend(padding.chars().cycle().take(len - have));
    Ok(())
}

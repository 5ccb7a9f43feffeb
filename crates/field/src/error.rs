//! The typed errors of building and compiling fields.
//!
//! Builders never panic on bad parameters: an invalid parameter yields an [`Sdf`]
//! that carries a [`FieldError`] (like `reqwest`'s deferred builder errors), so
//! chains stay readable; [`Sdf::check`] and [`Sdf::compile`] report the first one.
//! Rejected: `Result` from every builder call, which turns every chain into a
//! ladder of `?` and still needs a final check for combinations.
//!
//! [`Sdf`]: crate::Sdf
//! [`Sdf::check`]: crate::Sdf::check
//! [`Sdf::compile`]: crate::Sdf::compile

use crate::sdf::Dim;

/// Why a field could not be built or compiled.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FieldError {
    /// A parameter is out of its valid range (negative radius, NaN, zero size, …).
    #[error("{shape}: {param} must be {rule}, got {value}")]
    BadParam {
        /// The primitive or operation.
        shape: &'static str,
        /// The parameter's name.
        param: &'static str,
        /// What the parameter must be.
        rule: &'static str,
        /// The value given.
        value: String,
    },
    /// A 2D shape where a 3D one is needed, or the reverse.
    #[error("{op} needs a {expected} shape, got a {got} one")]
    Dimension {
        /// The operation.
        op: &'static str,
        /// The dimension it needs.
        expected: Dim,
        /// The dimension it got.
        got: Dim,
    },
    /// An operation needs a bounded child (twist and bend derive their Lipschitz
    /// bound from the child's extent).
    #[error("{0} needs a bounded shape (it derives its Lipschitz bound from the shape's extent)")]
    Unbounded(&'static str),
    /// A polygon with too few vertices.
    #[error("polygon needs at least 3 vertices, got {0}")]
    TooFewVertices(usize),
    /// A shape nested deeper than the limit.
    #[error(
        "shape is nested deeper than {0} levels: a loop that applies an operation to its own result (s = s | part, s = s.translate(..)) nests one level a turn; join many parts with union_all (smooth_union_all to blend them), moving or dressing each before"
    )]
    TooDeep(usize),
    /// A shape with more nodes than the limit, a shared part counted once per use
    /// (a repeated one once per copy it evaluates).
    #[error(
        "shape has more than {0} nodes, counting a part once per use and a repeated part once per copy it evaluates (a fixed bound on the work of compiling it, however the scene language's nodes limit is raised)"
    )]
    TooLarge(usize),
    /// A shape whose tape would be longer than the limit.
    #[error(
        "shape compiles to more than {0} tape instructions, counting a part once per use and a repeated part once per copy it evaluates (a fractal's instructions grow with its iterations, a polygon's with its vertices): use fewer or simpler parts"
    )]
    TooLong(usize),
    /// Materials that would carry more weights through the blends above them
    /// than the limit ([`crate::MAX_WEIGHTS`]).
    #[error(
        "the shape's materials carry more than {0} weights through the combinations above them: a combination applied to its own result in a loop (s = s.smooth_union(part, k), or any other: xor, an intersection, ..) carries every material below it at every turn; combine the dressed parts side by side (union_all, or a tree of blends), or dress fewer of them"
    )]
    TooManyWeights(usize),
}

/// The largest magnitude any number of a shape may have. Past it the powers
/// inside the distance functions overflow 32-bit floats (a cone 1e20 high has
/// h² = inf; a pyramid's formula takes fourth powers, inf from 1e10), and the
/// field reads NaN where a distance should be: a black image, with no error.
/// (A test evaluates every kind of primitive at this bound.)
pub const MAX_PARAM: f32 = 1e9;

/// The smallest size a shape may have: below it the powers underflow to 0
/// and are divided by (a `heart(1e-25)` was NaN everywhere).
pub const MIN_SIZE: f32 = 1e-9;

/// The rule a number past [`MAX_PARAM`] breaks.
const WITHIN: &str = "within ±1e9 (past it 32-bit floats overflow inside the distance)";

/// Check that a value is finite, within [`MAX_PARAM`], and satisfies `ok`.
pub(crate) fn check(
    shape: &'static str,
    param: &'static str,
    rule: &'static str,
    value: f32,
    ok: impl Fn(f32) -> bool,
) -> Result<(), FieldError> {
    if value.is_finite() && value.abs() <= MAX_PARAM && ok(value) {
        Ok(())
    } else {
        // (an infinity or NaN breaks the finite part of every rule: say that one)
        let rule = match value {
            v if !v.is_finite() => "finite",
            v if v.abs() > MAX_PARAM => WITHIN,
            _ => rule,
        };
        Err(FieldError::BadParam { shape, param, rule, value: num(value) })
    }
}

/// `value > 0` (at least [`MIN_SIZE`]) and finite.
pub(crate) fn positive(shape: &'static str, param: &'static str, value: f32) -> Result<(), FieldError> {
    check(shape, param, "positive", value, |v| v > 0.0)?;
    check(shape, param, "at least 1e-9 (below it 32-bit floats underflow inside the distance)", value, |v| {
        v >= MIN_SIZE
    })
}

/// `value >= 0` and finite.
pub(crate) fn non_negative(shape: &'static str, param: &'static str, value: f32) -> Result<(), FieldError> {
    check(shape, param, "non-negative", value, |v| v >= 0.0)
}

/// What a message showing an infinite value adds: numbers are 32-bit floats, so
/// one written past their range reads as ±inf (said once, wherever the message
/// comes from).
pub const INF_NOTE: &str = " (numbers are 32-bit floats: beyond ±3.4e38 they read as inf, as does a division by zero)";

/// A number as a message shows it: in exponent form when large (`1e30`, not 31
/// digits) or tiny, as Rust prints it otherwise (`-1`, `0.25`). Every crate's
/// messages show numbers this way (`sdfray_field::readable`).
pub fn num(v: f32) -> String {
    if v.is_finite() && v != 0.0 && !(1e-4..1e6).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}

/// Numbers as `[a, b, c]`, each as [`num`] shows it (`sdfray_field::readable_all`).
pub fn nums(v: &[f32]) -> String {
    format!("[{}]", v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", "))
}

/// A rule on more than one number (`ok` says whether it holds), with the value
/// shown as the user gave it: the point, not the distance to the other one.
pub(crate) fn holds(
    shape: &'static str,
    param: &'static str,
    rule: &'static str,
    ok: bool,
    shown: impl std::fmt::Display,
) -> Result<(), FieldError> {
    if ok { Ok(()) } else { Err(FieldError::BadParam { shape, param, rule, value: shown.to_string() }) }
}

/// Finite.
pub(crate) fn finite(shape: &'static str, param: &'static str, value: f32) -> Result<(), FieldError> {
    check(shape, param, "finite", value, |_| true)
}

/// Every component finite and within [`MAX_PARAM`], and if `positive`, at
/// least [`MIN_SIZE`].
fn components(shape: &'static str, param: &'static str, v: &[f32], positive: bool) -> Result<(), FieldError> {
    let rule = if v.iter().any(|x| !x.is_finite()) {
        "finite"
    } else if v.iter().any(|x| x.abs() > MAX_PARAM) {
        WITHIN
    } else if positive && v.iter().any(|x| *x <= 0.0) {
        "positive in every component"
    } else if positive && v.iter().any(|x| *x < MIN_SIZE) {
        "at least 1e-9 in every component (below it 32-bit floats underflow inside the distance)"
    } else {
        return Ok(());
    };
    Err(FieldError::BadParam { shape, param, rule, value: nums(v) })
}

/// Every component finite (and within [`MAX_PARAM`]).
pub(crate) fn finite3(shape: &'static str, param: &'static str, v: glam::Vec3) -> Result<(), FieldError> {
    components(shape, param, &v.to_array(), false)
}

/// Every component positive (at least [`MIN_SIZE`]) and finite.
pub(crate) fn positive3(shape: &'static str, param: &'static str, v: glam::Vec3) -> Result<(), FieldError> {
    components(shape, param, &v.to_array(), true)
}

/// [`finite3`] for an operation on a shape of `dim`: a 2D shape's vectors are
/// checked and shown as `[x, y]` (the language gives their z, which it ignores).
pub(crate) fn finite_in(
    dim: crate::Dim,
    shape: &'static str,
    param: &'static str,
    v: glam::Vec3,
) -> Result<(), FieldError> {
    components(shape, param, of_dim(dim, &v), false)
}

/// [`positive3`] for an operation on a shape of `dim`, as [`finite_in`].
pub(crate) fn positive_in(
    dim: crate::Dim,
    shape: &'static str,
    param: &'static str,
    v: glam::Vec3,
) -> Result<(), FieldError> {
    components(shape, param, of_dim(dim, &v), true)
}

/// The components of `v` that a shape of `dim` uses.
fn of_dim(dim: crate::Dim, v: &glam::Vec3) -> &[f32] {
    let all: &[f32; 3] = v.as_ref();
    match dim {
        crate::Dim::D2 => &all[..2],
        crate::Dim::D3 => all,
    }
}

/// Every component positive (at least [`MIN_SIZE`]) and finite (2D).
pub(crate) fn positive2(shape: &'static str, param: &'static str, v: glam::Vec2) -> Result<(), FieldError> {
    components(shape, param, &v.to_array(), true)
}

/// Every component finite (and within [`MAX_PARAM`]) (2D).
pub(crate) fn finite2(shape: &'static str, param: &'static str, v: glam::Vec2) -> Result<(), FieldError> {
    components(shape, param, &v.to_array(), false)
}

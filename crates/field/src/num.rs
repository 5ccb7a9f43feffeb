//! The number type that every distance formula is written against.
//!
//! Each primitive, operator and domain transform is written once, generic over
//! [`Num`]. Run with `f32` it is the plain tree-walking reference evaluator; run
//! with the tape builder's value handle it records the formula as tape ops. The
//! rejected alternative was writing every formula twice (once as `f32` code, once
//! as a tape emitter): two copies drift, and the exactness tests would only cover
//! one of them.

use crate::math;
use crate::noise::{self, NoiseKind};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A scalar that distance formulas compute with: `f32`, or a symbolic tape value.
///
/// `select(c, a, b)` is the only branch: `a` where `c >= 0`, else `b`. Everything
/// else is arithmetic, so a formula is branch-free and vectorizes.
pub trait Num:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f32, Output = Self>
    + Sub<f32, Output = Self>
    + Mul<f32, Output = Self>
    + Div<f32, Output = Self>
{
    /// A constant of this type.
    fn lit(v: f32) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Square root (of a negative number: NaN for `f32`; formulas never do that).
    fn sqrt(self) -> Self;
    /// `self * self`.
    fn square(self) -> Self;
    /// Sine, in radians.
    fn sin(self) -> Self;
    /// Cosine, in radians.
    fn cos(self) -> Self;
    /// Largest integer not above `self`.
    fn floor(self) -> Self;
    /// Natural logarithm (−∞ at 0, NaN below).
    fn ln(self) -> Self;
    /// −1, 0 or +1.
    fn sign(self) -> Self;
    /// The smaller of two values.
    fn min(self, o: Self) -> Self;
    /// The larger of two values.
    fn max(self, o: Self) -> Self;
    /// `atan2(self, x)`: the angle of the point `(x, self)`.
    fn atan2(self, x: Self) -> Self;
    /// `a` where `self >= 0`, else `b`.
    fn select(self, a: Self, b: Self) -> Self;
    /// [`select`](Self::select) for a union's material: `self` is `q − p` and `m`
    /// is `min(p, q)`, so the select picks `a` where `p` is the smaller. The value
    /// is a plain select's; a tape also records the `min`, so that pruning a side
    /// of the `min` prunes the select with it (see [`crate::Tape::simplify`]).
    fn select_by_min(self, _m: Self, a: Self, b: Self) -> Self {
        self.select(a, b)
    }
    /// The polynomial smooth minimum with radius `k` > 0
    /// ([`crate::math::smooth_min`]; a tape records it as one op).
    fn smooth_min(self, b: Self, k: f32) -> Self;
    /// `self·h + b·(1 − h)`, the weights of a blend: `self` itself where `b` is the
    /// same value, and `self` or `b` exactly where `h` is 1 or 0. (A tape compares
    /// the two as expressions, `f32` as values: two expressions that come to the
    /// same value are mixed, to within an ulp of it.)
    fn weigh(self, b: Self, h: Self) -> Self;
    /// Lattice noise at a point (`z` is ignored by the 2D kinds).
    fn noise(kind: NoiseKind, seed: u32, x: Self, y: Self, z: Self) -> Self;

    /// The smaller of `self` and a constant.
    fn min_c(self, c: f32) -> Self {
        self.min(Self::lit(c))
    }
    /// The larger of `self` and a constant.
    fn max_c(self, c: f32) -> Self {
        self.max(Self::lit(c))
    }
    /// `self` clamped to `[lo, hi]`.
    fn clamp(self, lo: f32, hi: f32) -> Self {
        self.max_c(lo).min_c(hi)
    }
    /// `c - self`.
    fn rsub(self, c: f32) -> Self {
        -self + c
    }
    /// Linear interpolation from `a` (t = 0) to `b` (t = 1).
    fn mix(a: Self, b: Self, t: Self) -> Self {
        a + (b - a) * t
    }
    /// `self - y * floor(self / y)`: modulo with the sign of `y`.
    fn modulo(self, y: f32) -> Self {
        self - (self / y).floor() * y
    }
    /// Round to nearest integer (half up).
    fn round(self) -> Self {
        (self + 0.5).floor()
    }
}

impl Num for f32 {
    #[inline(always)]
    fn lit(v: f32) -> Self {
        v
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn square(self) -> Self {
        self * self
    }
    #[inline(always)]
    fn sin(self) -> Self {
        math::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        math::cos(self)
    }
    #[inline(always)]
    fn floor(self) -> Self {
        f32::floor(self)
    }
    #[inline(always)]
    fn sign(self) -> Self {
        math::sign(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        math::ln(self)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        f32::min(self, o)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        f32::max(self, o)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        math::atan2(self, x)
    }
    #[inline(always)]
    fn select(self, a: Self, b: Self) -> Self {
        if self >= 0.0 { a } else { b }
    }
    #[inline(always)]
    fn weigh(self, b: Self, h: Self) -> Self {
        if self == b { self } else { self * h + b * (1.0 - h) }
    }
    #[inline(always)]
    fn smooth_min(self, b: Self, k: f32) -> Self {
        crate::math::smooth_min(self, b, k)
    }
    #[inline(always)]
    fn noise(kind: NoiseKind, seed: u32, x: Self, y: Self, z: Self) -> Self {
        noise::eval(kind, seed, x, y, z)
    }
}

/// A 2D vector of [`Num`]s, for writing formulas.
#[derive(Clone, Copy, Debug)]
pub struct V2<T> {
    /// x component.
    pub x: T,
    /// y component.
    pub y: T,
}

/// A 3D vector of [`Num`]s, for writing formulas.
#[derive(Clone, Copy, Debug)]
pub struct V3<T> {
    /// x component.
    pub x: T,
    /// y component.
    pub y: T,
    /// z component.
    pub z: T,
}

/// Shorthand constructor for [`V2`].
#[inline(always)]
pub fn v2<T>(x: T, y: T) -> V2<T> {
    V2 { x, y }
}

/// Shorthand constructor for [`V3`].
#[inline(always)]
pub fn v3<T>(x: T, y: T, z: T) -> V3<T> {
    V3 { x, y, z }
}

impl<T: Num> V2<T> {
    /// A constant vector.
    pub fn lit(x: f32, y: f32) -> Self {
        v2(T::lit(x), T::lit(y))
    }
    /// Dot product.
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y
    }
    /// Dot product with a constant vector.
    pub fn dot_c(self, o: [f32; 2]) -> T {
        self.x * o[0] + self.y * o[1]
    }
    /// Squared length.
    pub fn length2(self) -> T {
        self.dot(self)
    }
    /// Euclidean length.
    pub fn length(self) -> T {
        self.length2().sqrt()
    }
    /// Component-wise absolute value.
    pub fn abs(self) -> Self {
        v2(self.x.abs(), self.y.abs())
    }
    /// Component-wise max with a constant.
    pub fn max_c(self, c: f32) -> Self {
        v2(self.x.max_c(c), self.y.max_c(c))
    }
    /// Subtract a constant vector.
    pub fn sub_c(self, c: [f32; 2]) -> Self {
        v2(self.x - c[0], self.y - c[1])
    }
    /// Add a constant vector.
    pub fn add_c(self, c: [f32; 2]) -> Self {
        v2(self.x + c[0], self.y + c[1])
    }
    /// Scale by a scalar.
    pub fn scale(self, s: T) -> Self {
        v2(self.x * s, self.y * s)
    }
    /// Scale by a constant.
    pub fn scale_c(self, s: f32) -> Self {
        v2(self.x * s, self.y * s)
    }
    /// Component-wise add (a method, not `std::ops::Add`, so generic formulas
    /// need no extra trait bounds).
    #[allow(clippy::should_implement_trait)]
    pub fn add(self, o: Self) -> Self {
        v2(self.x + o.x, self.y + o.y)
    }
    /// Component-wise subtract (a method, like [`add`](Self::add)).
    #[allow(clippy::should_implement_trait)]
    pub fn sub(self, o: Self) -> Self {
        v2(self.x - o.x, self.y - o.y)
    }
    /// The largest component.
    pub fn max_elem(self) -> T {
        self.x.max(self.y)
    }
    /// 2D cross product `x1·y2 − y1·x2`.
    pub fn cross(self, o: Self) -> T {
        self.x * o.y - self.y * o.x
    }
}

impl<T: Num> V3<T> {
    /// A constant vector.
    pub fn lit(x: f32, y: f32, z: f32) -> Self {
        v3(T::lit(x), T::lit(y), T::lit(z))
    }
    /// Dot product.
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Dot product with a constant vector.
    pub fn dot_c(self, o: [f32; 3]) -> T {
        self.x * o[0] + self.y * o[1] + self.z * o[2]
    }
    /// Squared length.
    pub fn length2(self) -> T {
        self.dot(self)
    }
    /// Euclidean length.
    pub fn length(self) -> T {
        self.length2().sqrt()
    }
    /// Component-wise absolute value.
    pub fn abs(self) -> Self {
        v3(self.x.abs(), self.y.abs(), self.z.abs())
    }
    /// Component-wise max with a constant.
    pub fn max_c(self, c: f32) -> Self {
        v3(self.x.max_c(c), self.y.max_c(c), self.z.max_c(c))
    }
    /// Subtract a constant vector.
    pub fn sub_c(self, c: [f32; 3]) -> Self {
        v3(self.x - c[0], self.y - c[1], self.z - c[2])
    }
    /// Add a constant vector.
    pub fn add_c(self, c: [f32; 3]) -> Self {
        v3(self.x + c[0], self.y + c[1], self.z + c[2])
    }
    /// Scale by a scalar.
    pub fn scale(self, s: T) -> Self {
        v3(self.x * s, self.y * s, self.z * s)
    }
    /// Scale by a constant.
    pub fn scale_c(self, s: f32) -> Self {
        v3(self.x * s, self.y * s, self.z * s)
    }
    /// Component-wise add (a method, not `std::ops::Add`, so generic formulas
    /// need no extra trait bounds).
    #[allow(clippy::should_implement_trait)]
    pub fn add(self, o: Self) -> Self {
        v3(self.x + o.x, self.y + o.y, self.z + o.z)
    }
    /// Component-wise subtract (a method, like [`add`](Self::add)).
    #[allow(clippy::should_implement_trait)]
    pub fn sub(self, o: Self) -> Self {
        v3(self.x - o.x, self.y - o.y, self.z - o.z)
    }
    /// The largest component.
    pub fn max_elem(self) -> T {
        self.x.max(self.y).max(self.z)
    }
    /// Cross product.
    pub fn cross(self, o: Self) -> Self {
        v3(self.y * o.z - self.z * o.y, self.z * o.x - self.x * o.z, self.x * o.y - self.y * o.x)
    }
    /// Multiply by a constant 3×3 matrix given as rows.
    pub fn mat_c(self, rows: [[f32; 3]; 3]) -> Self {
        v3(self.dot_c(rows[0]), self.dot_c(rows[1]), self.dot_c(rows[2]))
    }
    /// The x and y components.
    pub fn xy(self) -> V2<T> {
        v2(self.x, self.y)
    }
    /// The x and z components.
    pub fn xz(self) -> V2<T> {
        v2(self.x, self.z)
    }
}

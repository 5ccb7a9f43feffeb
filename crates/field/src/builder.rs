//! The SSA builder: records formulas as a deduplicated list of simple ops.
//!
//! Formulas run once with [`E`] (a `Copy` handle into a thread-local builder) and
//! every operation is hash-consed: building the same subexpression twice returns
//! the same value, so shared subgraphs (a translated point used by several
//! children, a repeated constant) cost one op. Constants fold as they are built,
//! with the same `f32` code the evaluators run. The rejected alternative, a tree of
//! `Rc` nodes deduplicated afterwards, allocates per node and needs a second pass.

use crate::noise::NoiseKind;
use crate::num::Num;
use crate::tape::{OpCode, SsaOp};
use std::cell::RefCell;
use std::collections::HashMap;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The builder state: ops in topological order and the hash-consing table.
#[derive(Default)]
pub(crate) struct Builder {
    pub ops: Vec<SsaOp>,
    index: HashMap<SsaOp, u32>,
}

thread_local! {
    static BUILDER: RefCell<Option<Builder>> = const { RefCell::new(None) };
}

/// A value in the thread's current builder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct E(pub u32);

/// Run `f` with a fresh builder whose values 0, 1, 2 are the inputs x, y, z; return
/// the builder's ops with `f`'s result.
pub(crate) fn record<R>(f: impl FnOnce(E, E, E) -> R) -> (Vec<SsaOp>, R) {
    BUILDER.with(|b| {
        let prev = b.borrow_mut().replace(Builder::default());
        assert!(prev.is_none(), "tape builders do not nest");
    });
    let x = push(SsaOp::input(0));
    let y = push(SsaOp::input(1));
    let z = push(SsaOp::input(2));
    let r = f(x, y, z);
    let b = BUILDER.with(|b| b.borrow_mut().take()).expect("builder present");
    (b.ops, r)
}

fn with<R>(f: impl FnOnce(&mut Builder) -> R) -> R {
    BUILDER.with(|b| f(b.borrow_mut().as_mut().expect("E used outside tape::record")))
}

fn push(op: SsaOp) -> E {
    with(|b| {
        if let Some(&id) = b.index.get(&op) {
            return E(id);
        }
        let id = b.ops.len() as u32;
        b.ops.push(op);
        b.index.insert(op, id);
        E(id)
    })
}

fn op_of(e: E) -> SsaOp {
    with(|b| b.ops[e.0 as usize])
}

fn const_of(e: E) -> Option<f32> {
    let op = op_of(e);
    (op.op == OpCode::Const).then(|| f32::from_bits(op.imm))
}

fn konst(v: f32) -> E {
    // canonicalize −0 and NaN payloads so hash-consing merges them
    let v = if v == 0.0 {
        0.0
    } else if v.is_nan() {
        f32::NAN
    } else {
        v
    };
    push(SsaOp { op: OpCode::Const, a: 0, b: 0, c: 0, imm: v.to_bits() })
}

fn unary(op: OpCode, a: E) -> E {
    if let Some(v) = const_of(a) {
        return konst(op.eval_unary(v));
    }
    let inner = op_of(a);
    if op == OpCode::Neg && inner.op == OpCode::Neg {
        return E(inner.a);
    }
    if op == OpCode::Abs && (inner.op == OpCode::Abs || inner.op == OpCode::Square || inner.op == OpCode::Sqrt) {
        return a;
    }
    push(SsaOp { op, a: a.0, b: 0, c: 0, imm: 0 })
}

/// A binary op with a constant right operand.
fn binary_c(op: OpCode, a: E, c: f32) -> E {
    let cop = op.with_const().expect("op has a constant form");
    if let Some(v) = const_of(a) {
        return konst(op.eval_binary(v, c));
    }
    // identities that hold for every finite input
    match (op, c) {
        (OpCode::Add | OpCode::Sub, 0.0) | (OpCode::Mul | OpCode::Div, 1.0) => return a,
        (OpCode::Mul, -1.0) => return unary(OpCode::Neg, a),
        // fields are finite wherever they are evaluated, so x·0 = 0
        (OpCode::Mul, 0.0) => return konst(0.0),
        _ => {}
    }
    push(SsaOp { op: cop, a: a.0, b: 0, c: 0, imm: c.to_bits() })
}

fn binary(op: OpCode, a: E, b: E) -> E {
    match (const_of(a), const_of(b)) {
        (Some(x), Some(y)) => konst(op.eval_binary(x, y)),
        (_, Some(y)) if op.with_const().is_some() => binary_c(op, a, y),
        (Some(x), _) => match op {
            OpCode::Add | OpCode::Mul | OpCode::Min | OpCode::Max => binary_c(op, b, x),
            OpCode::Sub if x == 0.0 => unary(OpCode::Neg, b),
            OpCode::Sub => push(SsaOp { op: OpCode::RSubC, a: b.0, b: 0, c: 0, imm: x.to_bits() }),
            OpCode::Div => push(SsaOp { op: OpCode::RDivC, a: b.0, b: 0, c: 0, imm: x.to_bits() }),
            _ => push(SsaOp { op, a: a.0, b: b.0, c: 0, imm: 0 }),
        },
        _ => {
            if a == b && matches!(op, OpCode::Min | OpCode::Max) {
                return a;
            }
            if a == b && op == OpCode::Mul {
                return unary(OpCode::Square, a);
            }
            // commutative ops: canonical operand order so a+b and b+a dedupe
            let (a, b) = if op.is_commutative() && a.0 > b.0 { (b, a) } else { (a, b) };
            push(SsaOp { op, a: a.0, b: b.0, c: 0, imm: 0 })
        }
    }
}

impl Add for E {
    type Output = E;
    fn add(self, o: E) -> E {
        binary(OpCode::Add, self, o)
    }
}
impl Sub for E {
    type Output = E;
    fn sub(self, o: E) -> E {
        binary(OpCode::Sub, self, o)
    }
}
impl Mul for E {
    type Output = E;
    fn mul(self, o: E) -> E {
        binary(OpCode::Mul, self, o)
    }
}
impl Div for E {
    type Output = E;
    fn div(self, o: E) -> E {
        binary(OpCode::Div, self, o)
    }
}
impl Neg for E {
    type Output = E;
    fn neg(self) -> E {
        unary(OpCode::Neg, self)
    }
}
impl Add<f32> for E {
    type Output = E;
    fn add(self, c: f32) -> E {
        binary_c(OpCode::Add, self, c)
    }
}
impl Sub<f32> for E {
    type Output = E;
    fn sub(self, c: f32) -> E {
        binary_c(OpCode::Sub, self, c)
    }
}
impl Mul<f32> for E {
    type Output = E;
    fn mul(self, c: f32) -> E {
        binary_c(OpCode::Mul, self, c)
    }
}
impl Div<f32> for E {
    type Output = E;
    fn div(self, c: f32) -> E {
        binary_c(OpCode::Div, self, c)
    }
}

impl Num for E {
    fn lit(v: f32) -> Self {
        konst(v)
    }
    fn abs(self) -> Self {
        unary(OpCode::Abs, self)
    }
    fn sqrt(self) -> Self {
        unary(OpCode::Sqrt, self)
    }
    fn square(self) -> Self {
        unary(OpCode::Square, self)
    }
    fn sin(self) -> Self {
        unary(OpCode::Sin, self)
    }
    fn cos(self) -> Self {
        unary(OpCode::Cos, self)
    }
    fn floor(self) -> Self {
        unary(OpCode::Floor, self)
    }
    fn sign(self) -> Self {
        unary(OpCode::Sign, self)
    }
    fn ln(self) -> Self {
        unary(OpCode::Ln, self)
    }
    fn min(self, o: Self) -> Self {
        binary(OpCode::Min, self, o)
    }
    fn max(self, o: Self) -> Self {
        binary(OpCode::Max, self, o)
    }
    fn atan2(self, x: Self) -> Self {
        binary(OpCode::Atan2, self, x)
    }
    fn select(self, a: Self, b: Self) -> Self {
        if a == b {
            return a;
        }
        if let Some(c) = const_of(self) {
            return if c >= 0.0 { a } else { b };
        }
        push(SsaOp { op: OpCode::Select, a: self.0, b: a.0, c: b.0, imm: 0 })
    }
    fn select_by_min(self, m: Self, a: Self, b: Self) -> Self {
        // linked only where the ops are what the caller says: `self` is `q − p`,
        // `m` is `min(p, q)` (its operands in either order); else a plain select
        let (c, mo) = (op_of(self), op_of(m));
        let link = if c.op == OpCode::Sub && mo.op == OpCode::Min && (mo.a, mo.b) == (c.b, c.a) {
            crate::tape::link(m.0, false)
        } else if c.op == OpCode::Sub && mo.op == OpCode::Min && (mo.a, mo.b) == (c.a, c.b) {
            crate::tape::link(m.0, true)
        } else {
            0
        };
        if a == b || link == 0 {
            return self.select(a, b);
        }
        push(SsaOp { op: OpCode::Select, a: self.0, b: a.0, c: b.0, imm: link })
    }
    fn weigh(self, b: Self, h: Self) -> Self {
        if self == b {
            return self;
        }
        self * h + b * h.rsub(1.0)
    }
    fn smooth_min(self, b: Self, k: f32) -> Self {
        if let (Some(x), Some(y)) = (const_of(self), const_of(b)) {
            return konst(crate::math::smooth_min(x, y, k));
        }
        // symmetric in its operands: canonical order, as for `min`
        let (a, b) = if self.0 > b.0 { (b, self) } else { (self, b) };
        push(SsaOp { op: OpCode::SmoothMin, a: a.0, b: b.0, c: 0, imm: k.to_bits() })
    }
    fn noise(kind: NoiseKind, seed: u32, x: Self, y: Self, z: Self) -> Self {
        let z = if kind.is_3d() { z } else { konst(0.0) };
        if let (Some(a), Some(b), Some(c)) = (const_of(x), const_of(y), const_of(z)) {
            return konst(crate::noise::eval(kind, seed, a, b, c));
        }
        push(SsaOp { op: OpCode::Noise(kind), a: x.0, b: y.0, c: z.0, imm: seed })
    }
}

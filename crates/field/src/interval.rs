//! Interval arithmetic over the tape: a box in, a bound on the field out.
//!
//! Every op maps input intervals to an interval that contains the op's value at
//! every point inside them. Containment holds for the evaluators' own `f32`
//! results, not just for real arithmetic: arithmetic ops round their ends outward
//! by one ulp (the rounded point results of every input inside then stay inside),
//! the smooth min is bounded at its sides' corners (it rises with both) with a
//! slack of a few ulps of `|value| + k`, and non-monotone ops (`sin`, `cos`,
//! `atan2`, noise) use Lipschitz or corner arguments and are widened by a few ulps.
//! While it runs, the evaluator records for each `min`/`max`/smooth min/`select`
//! which side can win; [`crate::Tape::simplify`] turns that into a shorter tape
//! for the box.
//!
//! Rejected: affine arithmetic (tighter bounds, but several times the cost per op
//! and no simple choice record).

use crate::math;
use crate::noise;
use crate::tape::{Choice, OpCode, SsaOp, Tape};

/// A closed interval `[lo, hi]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Lower bound.
    pub lo: f32,
    /// Upper bound.
    pub hi: f32,
}

impl Interval {
    /// `[lo, hi]`, for `lo ≤ hi`: the evaluators take an interval as given, so
    /// inverted ends give bounds of no use (and pruning by them is wrong).
    pub const fn new(lo: f32, hi: f32) -> Self {
        Interval { lo, hi }
    }

    /// The degenerate interval `[v, v]`.
    pub const fn point(v: f32) -> Self {
        Interval { lo: v, hi: v }
    }

    /// The whole real line.
    pub const EVERYTHING: Interval = Interval { lo: f32::NEG_INFINITY, hi: f32::INFINITY };

    /// Whether `v` lies inside.
    pub fn contains(self, v: f32) -> bool {
        self.lo <= v && v <= self.hi
    }

    /// Midpoint.
    pub fn mid(self) -> f32 {
        0.5 * (self.lo + self.hi)
    }

    /// Half the width.
    pub fn radius(self) -> f32 {
        0.5 * (self.hi - self.lo)
    }

    /// The midpoint as rounded, and the distance from it to the farther end:
    /// [`radius`](Self::radius) can fall half an ulp of the midpoint short of an
    /// end (the rounded midpoint sits off-centre), which matters far from 0.
    fn centre(self) -> (f32, f32) {
        let m = self.mid();
        (m, (self.hi - m).max(m - self.lo))
    }

    /// The smallest interval holding both.
    pub fn hull(self, o: Interval) -> Interval {
        Interval::new(self.lo.min(o.lo), self.hi.max(o.hi))
    }

    /// Round outward by one ulp: the exact result of an op on the endpoints lies
    /// within one ulp of its rounded value, so this keeps containment exact even
    /// where point evaluators round the other way (compositions far from the origin).
    /// Never across zero: rounding keeps the sign of a sum, difference, product or
    /// quotient, so an end that is not negative (not positive) bounds point results
    /// that are not either. Without that, a sum of squares reaching 0 (a box around
    /// a sphere's centre) got a negative lower end, and √ of it the whole line.
    fn out(self) -> Interval {
        let lo = if self.lo >= 0.0 { self.lo.next_down().max(0.0) } else { self.lo.next_down() };
        let hi = if self.hi <= 0.0 { self.hi.next_up().min(0.0) } else { self.hi.next_up() };
        Interval::new(lo, hi)
    }

    /// Replace NaN bounds by infinities (an unknown bound is no bound).
    fn sane(self) -> Interval {
        Interval::new(
            if self.lo.is_nan() { f32::NEG_INFINITY } else { self.lo },
            if self.hi.is_nan() { f32::INFINITY } else { self.hi },
        )
    }

    /// Widen by a few ulps plus an absolute epsilon (for approximated functions).
    fn widen(self, abs: f32) -> Interval {
        let e = |v: f32| abs + v.abs() * 4.0 * f32::EPSILON;
        Interval::new(self.lo - e(self.lo), self.hi + e(self.hi))
    }

    fn neg(self) -> Interval {
        Interval::new(-self.hi, -self.lo)
    }

    fn abs(self) -> Interval {
        if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            self.neg()
        } else {
            Interval::new(0.0, (-self.lo).max(self.hi))
        }
    }

    fn square(self) -> Interval {
        let a = self.abs();
        Interval::new((a.lo * a.lo).next_down().max(0.0), (a.hi * a.hi).next_up())
    }

    fn sqrt(self) -> Interval {
        // √ of a negative is NaN in the point evaluators: report an unbounded interval
        if self.lo < 0.0 {
            if self.hi < 0.0 {
                return Interval::new(f32::NAN, f32::NAN).sane();
            }
            return Interval::new(0.0, self.hi.sqrt()).hull(Interval::EVERYTHING);
        }
        Interval::new(self.lo.sqrt().next_down().max(0.0), self.hi.sqrt().next_up())
    }

    fn add(self, o: Interval) -> Interval {
        Interval::new(self.lo + o.lo, self.hi + o.hi).out().sane()
    }

    fn sub(self, o: Interval) -> Interval {
        Interval::new(self.lo - o.hi, self.hi - o.lo).out().sane()
    }

    fn mul(self, o: Interval) -> Interval {
        let p = [self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi];
        if p.iter().any(|v| v.is_nan()) {
            return Interval::EVERYTHING;
        }
        Interval::new(p[0].min(p[1]).min(p[2]).min(p[3]), p[0].max(p[1]).max(p[2]).max(p[3])).out()
    }

    fn div(self, o: Interval) -> Interval {
        if o.lo <= 0.0 && o.hi >= 0.0 {
            return Interval::EVERYTHING;
        }
        let p = [self.lo / o.lo, self.lo / o.hi, self.hi / o.lo, self.hi / o.hi];
        if p.iter().any(|v| v.is_nan()) {
            return Interval::EVERYTHING;
        }
        Interval::new(p[0].min(p[1]).min(p[2]).min(p[3]), p[0].max(p[1]).max(p[2]).max(p[3])).out()
    }

    /// sin/cos: the value at the midpoint ± the radius (both are 1-Lipschitz), cut to
    /// [−1, 1].
    fn lipschitz1(self, f: fn(f32) -> f32) -> Interval {
        let (m, r) = self.centre();
        if !r.is_finite() || r > 3.2 {
            return Interval::new(-1.0, 1.0).widen(1e-6);
        }
        let c = f(m);
        Interval::new((c - r).max(-1.0), (c + r).min(1.0)).widen(2e-6)
    }

    fn atan2(y: Interval, x: Interval) -> Interval {
        use std::f32::consts::PI;
        let full = Interval::new(-PI, PI).widen(1e-5);
        // a box that holds the origin or crosses the branch cut (x < 0, y = 0)
        let has_origin = x.contains(0.0) && y.contains(0.0);
        let crosses_cut = x.lo < 0.0 && y.lo < 0.0 && y.hi >= 0.0;
        if has_origin || crosses_cut || !(x.lo.is_finite() && x.hi.is_finite() && y.lo.is_finite() && y.hi.is_finite())
        {
            return full;
        }
        // the angular extremes of a box seen from outside lie at its corners
        let c = [math::atan2(y.lo, x.lo), math::atan2(y.lo, x.hi), math::atan2(y.hi, x.lo), math::atan2(y.hi, x.hi)];
        Interval::new(c[0].min(c[1]).min(c[2]).min(c[3]), c[0].max(c[1]).max(c[2]).max(c[3])).widen(2e-5)
    }

    /// The blend [`math::smooth_min`] over the box, and the side that is its value
    /// there, if one is. The blend rises with both operands (in real numbers: as
    /// rounded it dips here and there, by up to about an ulp of `|v| + k`, which
    /// the slack of 8 ε·(|v| + k) covers about 13 times over), so its values at
    /// the low and the high corners bound it exactly (the nine ops it is made of,
    /// bounded one by one, lost up to `k/4` at every blend of overlapping sides:
    /// a tree of blends went on widening to the root, and pruned nothing).
    fn smooth_min(a: Interval, b: Interval, k: f32) -> (Interval, Choice) {
        if a.lo.is_nan() || a.hi.is_nan() || b.lo.is_nan() || b.hi.is_nan() {
            // a NaN side gives the other (as a min does); never pruned
            return (Interval::new(a.lo.min(b.lo) - 0.25 * k, a.hi.min(b.hi)).out(), Choice::Both);
        }
        // (each end rounded outward by more than its ops' rounding: a few ulps of
        // the value and of k)
        let slack = |v: f32| if v.is_finite() { (v.abs() + k) * (8.0 * f32::EPSILON) } else { 0.0 };
        let (lo, hi) = (math::smooth_min(a.lo, b.lo, k), math::smooth_min(a.hi, b.hi, k));
        let v = Interval::new(lo - slack(lo), hi + slack(hi));
        // a side k below the other everywhere is the blend's value, bit for bit (the
        // bulge is 0 once |a − b| ≥ k, even as rounded: rounding is monotone)
        let c = if b.lo - a.hi > k {
            Choice::Left
        } else if a.lo - b.hi > k {
            Choice::Right
        } else {
            Choice::Both
        };
        (v, c)
    }

    fn floor(self) -> Interval {
        Interval::new(self.lo.floor(), self.hi.floor())
    }

    fn sign(self) -> Interval {
        Interval::new(math::sign(self.lo), math::sign(self.hi))
    }
}

/// Evaluates a [`Tape`] over boxes, recording branch choices. Reuse one per thread.
#[derive(Clone, Debug)]
pub struct IntervalEval<'t> {
    tape: &'t Tape,
    regs: Vec<Interval>,
    choices: Vec<Choice>,
    caps: Vec<f32>,
    exact_caps: Vec<f32>,
    capped: bool,
}

type Buffers = (Vec<Interval>, Vec<Choice>, Vec<f32>, Vec<f32>);

thread_local! {
    static POOL: std::cell::RefCell<Vec<Buffers>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl Drop for IntervalEval<'_> {
    fn drop(&mut self) {
        let b = (
            std::mem::take(&mut self.regs),
            std::mem::take(&mut self.choices),
            std::mem::take(&mut self.caps),
            std::mem::take(&mut self.exact_caps),
        );
        let _ = POOL.try_with(|p| {
            let mut p = p.borrow_mut();
            if p.len() < 16 {
                p.push(b);
            }
        });
    }
}

impl<'t> IntervalEval<'t> {
    /// An evaluator for `tape`.
    pub fn new(tape: &'t Tape) -> Self {
        // reuse buffers from this thread's pool (tile pruning makes many evaluators)
        let (mut regs, mut choices, caps, exact_caps) = POOL.with(|p| p.borrow_mut().pop()).unwrap_or_default();
        // (no need to clear what is kept: a pass writes every op's interval and
        // choice before anything reads them, and a long tape's buffers are large)
        let n = tape.ssa().len();
        regs.truncate(n);
        regs.resize(n, Interval::point(0.0));
        choices.truncate(n);
        choices.resize(n, Choice::Both);
        // (the inputs' choices are never written by a pass)
        choices.iter_mut().take(crate::tape::INPUT_REGS).for_each(|c| *c = Choice::Both);
        IntervalEval { tape, regs, choices, caps, exact_caps, capped: false }
    }

    /// The tape this evaluator runs.
    pub fn tape(&self) -> &'t Tape {
        self.tape
    }

    /// Whether the last pass dropped something only its cap allowed (see
    /// [`eval_below`](Self::eval_below)): if not, the pruned tape is exact over
    /// the whole box.
    pub fn capped(&self) -> bool {
        self.capped
    }

    /// The choices recorded by the last [`eval`](Self::eval), one per SSA op.
    pub fn choices(&self) -> &[Choice] {
        &self.choices
    }

    /// A bound on the first output over the box `x × y × z`; the choices keep the
    /// tape's values everywhere in the box.
    pub fn eval(&mut self, x: Interval, y: Interval, z: Interval) -> Interval {
        self.eval_below(x, y, z, f32::INFINITY)
    }

    /// As [`eval`](Self::eval), for a caller that needs the first output's values
    /// only below `cap` (a marcher that only asks "is a surface within ε, and how
    /// far is the nearest one that is"). The choices may also drop the members of
    /// the output's union (its tree of `min`s) that stay above `cap` in the box.
    /// The pruned tape then
    ///
    /// - equals the tape at every point of the box where either is below `cap`
    ///   (bit for bit, but for the sign of a zero: see [`Tape::simplify`]), and is
    ///   at least `cap` where the tape is;
    /// - is at least the tape everywhere (only operands of `min`s and smooth mins
    ///   are dropped; above the cap a blend's rounding may put it a few ulps below:
    ///   the blend rises with its sides in real numbers, not ulp by ulp in `f32`);
    /// - gives the tape's other outputs (a material tape's weights) wherever its
    ///   first output is below `cap` (a union's weights select is settled with its
    ///   `min`, linked when the tape is built), and everywhere in the box if nothing
    ///   was [`capped`](Self::capped);
    /// - keeps the tape's Lipschitz bound (it is a `min` of the tape's own members,
    ///   each of which the bound holds for on its own, as the field's bound is
    ///   built: a union takes its flattest part's bound and multiplies each steeper
    ///   part down to it, and the tape holds those products).
    ///
    /// A member is never dropped beside one whose bound is the whole line (which
    /// may be NaN, where the `min` would have given the dropped member).
    ///
    /// So, for `cap` above the hit threshold, sphere tracing with it inside the box
    /// never steps through a surface, and takes longer steps past the dropped
    /// members (so its samples move: a ray grazing a surface within ε may come out
    /// otherwise); a step must not leave the box, where nothing is known of them
    /// (unless [`capped`](Self::capped) says nothing was dropped for the cap).
    pub fn eval_below(&mut self, x: Interval, y: Interval, z: Interval, cap: f32) -> Interval {
        let r = &mut self.regs;
        r[0] = x;
        r[1] = y;
        r[2] = z;
        // one interval per SSA op (no register allocation needed for this pass)
        let ssa = self.tape.ssa();
        for (out, (ins, choice)) in ssa.iter().zip(self.choices.iter_mut()).enumerate().skip(crate::tape::INPUT_REGS) {
            let a = r[ins.a as usize];
            let k = Interval::point(f32::from_bits(ins.imm));
            let pick = |a: Interval, b: Interval, min: bool| -> (Interval, Choice) {
                let v = if min {
                    Interval::new(a.lo.min(b.lo), a.hi.min(b.hi))
                } else {
                    Interval::new(a.lo.max(b.lo), a.hi.max(b.hi))
                };
                // NaN-free inputs only: min/max ignore a NaN operand, so never prune then
                let c = if a.lo.is_nan() || a.hi.is_nan() || b.lo.is_nan() || b.hi.is_nan() {
                    Choice::Both
                } else if (min && a.hi < b.lo) || (!min && a.lo > b.hi) {
                    Choice::Left
                } else if (min && b.hi < a.lo) || (!min && b.lo > a.hi) {
                    Choice::Right
                } else {
                    Choice::Both
                };
                (v, c)
            };
            *choice = Choice::Both;
            let v = match ins.op {
                OpCode::Const => k,
                OpCode::Neg => a.neg(),
                OpCode::Abs => a.abs(),
                OpCode::Sqrt => a.sqrt(),
                OpCode::Square => a.square(),
                OpCode::Sin => a.lipschitz1(math::sin),
                OpCode::Cos => a.lipschitz1(math::cos),
                OpCode::Floor => a.floor(),
                OpCode::Sign => a.sign(),
                OpCode::Ln => Interval::new(math::ln(a.lo.max(0.0)), math::ln(a.hi.max(0.0))).widen(1e-6).sane(),
                OpCode::Add => a.add(r[ins.b as usize]),
                OpCode::Sub => a.sub(r[ins.b as usize]),
                OpCode::Mul => a.mul(r[ins.b as usize]),
                OpCode::Div => a.div(r[ins.b as usize]),
                OpCode::Min | OpCode::Max => {
                    let (v, c) = pick(a, r[ins.b as usize], ins.op == OpCode::Min);
                    *choice = c;
                    v
                }
                OpCode::MinC | OpCode::MaxC => {
                    let (v, c) = pick(a, k, ins.op == OpCode::MinC);
                    *choice = c;
                    v
                }
                OpCode::Atan2 => Interval::atan2(a, r[ins.b as usize]),
                OpCode::SmoothMin => {
                    let (v, c) = Interval::smooth_min(a, r[ins.b as usize], f32::from_bits(ins.imm));
                    *choice = c;
                    v
                }
                OpCode::AddC => a.add(k),
                OpCode::SubC => a.sub(k),
                OpCode::RSubC => k.sub(a),
                OpCode::MulC => a.mul(k),
                OpCode::DivC => a.div(k),
                OpCode::RDivC => k.div(a),
                OpCode::Select => {
                    let (b, c) = (r[ins.b as usize], r[ins.c as usize]);
                    if a.lo >= 0.0 {
                        *choice = Choice::Left;
                        b
                    } else if a.hi < 0.0 {
                        *choice = Choice::Right;
                        c
                    } else {
                        b.hull(c)
                    }
                }
                OpCode::Noise(kind) => {
                    // the value at the box centre ± L·(half diagonal), cut to the amplitude
                    let (b, c) = (r[ins.b as usize], r[ins.c as usize]);
                    let amp = kind.amplitude();
                    let ((ma, ra), (mb, rb), (mc, rc)) = (a.centre(), b.centre(), c.centre());
                    let half =
                        if kind.is_3d() { (ra * ra + rb * rb + rc * rc).sqrt() } else { (ra * ra + rb * rb).sqrt() };
                    if half.is_finite() && half * kind.lipschitz() < amp {
                        let v = noise::eval(kind, ins.imm, ma, mb, mc);
                        let d = half * kind.lipschitz();
                        Interval::new((v - d).max(-amp), (v + d).min(amp)).widen(1e-5)
                    } else {
                        Interval::new(-amp, amp).widen(1e-5)
                    }
                }
                OpCode::Input => unreachable!("inputs are not instructions"),
            };
            r[out] = v;
        }
        self.prune_min_trees(cap);
        self.settle_links();
        r_out(&self.regs, self.tape)
    }

    /// Settle each linked select (a union's material weights, see
    /// [`crate::tape::link`]) as its `min` was, where the select's own condition
    /// left it open: where the `min` keeps one side, the select picks that side's
    /// weights. Exact wherever the `min` is: at a point where the dropped side
    /// would be the smaller, the union is not what the output shows (an ancestor
    /// picks a smaller value, or the output is above the cap there), so its
    /// weights are not what the output's weights are made of.
    ///
    /// Not where the side kept may be NaN (its bound reaches −∞, or is NaN): a
    /// `min` hides a NaN side, and the pass may keep one beside a side it drops
    /// for an ancestor's sake, but a select would pass the NaN on to the
    /// condition above it, and so pick other weights than the whole tape's.
    fn settle_links(&mut self) {
        let ssa = self.tape.ssa();
        for &(sel, m, swapped) in &self.tape.min_tree().links {
            let (sel, m) = (sel as usize, m as usize);
            if self.choices[sel] != Choice::Both {
                continue;
            }
            let kept = match self.choices[m] {
                Choice::Left => ssa[m].a,
                Choice::Right => ssa[m].b,
                Choice::Both => continue,
            };
            let lo = self.regs[kept as usize].lo;
            if lo.is_nan() || lo == f32::NEG_INFINITY {
                continue;
            }
            self.choices[sel] = match (self.choices[m], swapped) {
                (Choice::Left, false) | (Choice::Right, true) => Choice::Left,
                _ => Choice::Right,
            };
        }
    }

    /// Strengthen the choices of `min` ops by what lies above them.
    ///
    /// The local rule keeps both sides of `min(a, b)` unless one interval lies
    /// wholly above the other. But in a tree of mins (a union of many shapes) a
    /// subtree whose lower bound exceeds the upper bound of *any* sibling on its
    /// path to the root can never decide the result either. One backward pass
    /// computes, for every op, a cap: the smallest upper bound among the
    /// siblings of the mins above it (+∞ where a non-min use intervenes, and the
    /// largest cap over all uses of a shared op). A side whose lower bound exceeds
    /// `min(cap, other side's upper bound)` is dropped: wherever it would be the
    /// smaller side, an ancestor picks a smaller value anyway. For a union of n
    /// shapes this keeps the shapes that can be nearest in the box, not only
    /// those that beat their neighbour in the tree.
    ///
    /// A multiplication by a positive constant `k` passes its cap on as `cap / k`
    /// (a union's rescaled part, a uniform scale: `k·min(a, b) = min(k·a, k·b)`).
    /// A smooth min is a `min` whose sides' caps are raised by up to its radius
    /// (see `side_cap`): a tree of blends prunes as a union does.
    ///
    /// Only the `min`s (and those scales) are visited: an op used by an output or
    /// by anything else has a cap of +∞ from the start ([`crate::tape::MinTree`], found once
    /// per tape), and every use of an op comes after it, so its cap is final when
    /// the backward walk reaches it. (Measured: the walk over every op was a
    /// third of an interval pass.)
    fn prune_min_trees(&mut self, out_cap: f32) {
        // (a NaN cap is no cap)
        let out_cap = if out_cap.is_nan() { f32::INFINITY } else { out_cap };
        self.capped = false;
        if out_cap < f32::INFINITY {
            self.walk_mins::<true>(out_cap);
        } else {
            self.walk_mins::<false>(out_cap);
        }
    }

    /// The backward walk of [`prune_min_trees`](Self::prune_min_trees); with
    /// `CAPPING` it also keeps the exact pass's caps, to tell the drops that only
    /// the caller's cap allows (a separate copy: the exact pass pays nothing).
    fn walk_mins<const CAPPING: bool>(&mut self, out_cap: f32) {
        let ssa = self.tape.ssa();
        let tree = self.tape.min_tree();
        let r = &self.regs;
        // cap[i]: above this value, op i's result cannot reach an output (or is not
        // a value the caller needs); exact[i]: the same whatever the caller needs
        let (cap, exact) = (&mut self.caps, &mut self.exact_caps);
        let init = |p: &bool| if *p { f32::INFINITY } else { f32::NEG_INFINITY };
        cap.clear();
        cap.extend(tree.plain_use.iter().map(init));
        if CAPPING {
            exact.clear();
            exact.extend(tree.plain_use.iter().map(init));
        }
        for (k, &o) in self.tape.ssa_outputs().iter().enumerate() {
            let c = if k == 0 { out_cap } else { f32::INFINITY };
            cap[o as usize] = cap[o as usize].max(c);
            if CAPPING {
                exact[o as usize] = f32::INFINITY;
            }
        }
        for &i in tree.mins.iter().rev() {
            let i = i as usize;
            let op = ssa[i];
            let ci = cap[i];
            let xi = if CAPPING { exact[i] } else { ci };
            match op.op {
                OpCode::Min | OpCode::SmoothMin => {
                    let (a, b) = (op.a as usize, op.b as usize);
                    let (ca, cb) = (side_cap(op, ci, r[b]), side_cap(op, ci, r[a]));
                    cap[a] = cap[a].max(ca);
                    cap[b] = cap[b].max(cb);
                    let (xa, xb) = if CAPPING {
                        let (xa, xb) = (side_cap(op, xi, r[b]), side_cap(op, xi, r[a]));
                        exact[a] = exact[a].max(xa);
                        exact[b] = exact[b].max(xb);
                        (xa, xb)
                    } else {
                        (ca, cb)
                    };
                    // drop a side that cannot be below the cap (NaN bounds never
                    // prune): where the caller's cap lets either go, the nearer one
                    // (the farther one's steps are longer); else as the exact pass
                    // would; else what only the cap allows, never beside a side
                    // that may be NaN (its bound is the whole line: the min would
                    // have hidden its NaN)
                    let (da, db) = (r[a].lo > ca, r[b].lo > cb);
                    let (ea, eb) = (r[a].lo > xa, r[b].lo > xb);
                    if CAPPING && da && db {
                        let drop_a = r[a].lo <= r[b].lo;
                        self.choices[i] = if drop_a { Choice::Right } else { Choice::Left };
                        self.capped |= if drop_a { !ea } else { !eb };
                    } else if ea {
                        self.choices[i] = Choice::Right;
                    } else if eb {
                        self.choices[i] = Choice::Left;
                    } else if CAPPING && da && r[b].lo > f32::NEG_INFINITY {
                        self.choices[i] = Choice::Right;
                        self.capped = true;
                    } else if CAPPING && db && r[a].lo > f32::NEG_INFINITY {
                        self.choices[i] = Choice::Left;
                        self.capped = true;
                    }
                }
                OpCode::MinC => {
                    let a = op.a as usize;
                    let k = f32::from_bits(op.imm);
                    cap[a] = cap[a].max(ci.min(k));
                    if CAPPING {
                        exact[a] = exact[a].max(xi.min(k));
                    }
                    if r[a].lo > ci.min(k) {
                        self.choices[i] = Choice::Right;
                        self.capped |= CAPPING && r[a].lo <= xi.min(k);
                    }
                }
                OpCode::MulC => {
                    // (k > 0, or it would not be listed): above cap / k the part's
                    // value times k is above the cap (rounded up: never below it)
                    let k = f32::from_bits(op.imm);
                    let up = |c: f32| if c.is_finite() { (c / k).next_up() } else { c / k };
                    cap[op.a as usize] = cap[op.a as usize].max(up(ci));
                    if CAPPING {
                        exact[op.a as usize] = exact[op.a as usize].max(up(xi));
                    }
                }
                _ => unreachable!("only mins and positive scales are listed"),
            }
        }
    }
}

/// The cap of one side of the `min` or smooth min `op`, whose own cap is `c`, where
/// `other` bounds its other side over the box: above it, the side's value cannot
/// matter (it may be replaced by anything above it too, dropped included).
///
/// For a `min`, `min(c, other.hi)`. A blend of radius `k` is the other side's value
/// wherever this side is `k` above it, and rises with both sides, so this side
/// cannot matter above the lower of
///
/// - `other.hi + k`: the blend is the other side, bit for bit;
/// - `c + δ`, where `δ = clamp(k − (other.lo − c), 0, k)`: there the blend is at
///   least `c` (its value at the corner `(c + δ, other.lo)` is, for every
///   `other.lo ≥ c`; and where the other side is below `c`, this one is `k` above
///   it). So a side under far siblings keeps its ancestors' cap unraised: the
///   raise is only for the blends that may bulge below their caps (raising it by
///   `k` at every level, a leaf deep in a tree of blends kept a cap `k` times the
///   depth above its nearest neighbour's, and most of the tree).
///
/// Rounded up (never below the exact value).
fn side_cap(op: SsaOp, c: f32, other: Interval) -> f32 {
    if op.op == OpCode::Min {
        return c.min(other.hi);
    }
    // (a NaN other side: the blend is this side there, as a min is; a NaN cap,
    // carried into a blend's sum, would read as −∞ to the caller's max, and let
    // this side's members drop)
    if other.lo.is_nan() || other.hi.is_nan() {
        return c;
    }
    let k = f32::from_bits(op.imm);
    let up = |v: f32| if v.is_finite() { v.next_up() } else { v };
    let settled = up(other.hi + k);
    let above = if c.is_finite() {
        // (the difference rounded down by at most an ulp of its operands)
        let slack = if other.lo.is_finite() { (other.lo.abs() + c.abs() + k) * (2.0 * f32::EPSILON) } else { 0.0 };
        up(c + (k - (other.lo - c) + slack).clamp(0.0, k))
    } else {
        c
    };
    settled.min(above)
}

fn r_out(regs: &[Interval], tape: &Tape) -> Interval {
    regs[tape.ssa_outputs()[0] as usize]
}

//! The tape: a flat, register-allocated program that evaluates a field.
//!
//! A [`Tape`] holds the live SSA ops of a compiled field (topological order) and the
//! same ops as register instructions. Registers 0, 1, 2 always hold x, y, z;
//! every other register is reused once its value is dead (linear scan on last
//! use), which keeps the batch evaluator's working set in L1 even for scenes of
//! thousands of primitives. An instruction's output register never equals one of
//! its inputs: the batch kernel relies on that to hand LLVM non-aliasing slices.
//!
//! Rejected: evaluating the SSA list directly (one slot per op: a 1000-sphere
//! scene would need megabytes of batch registers), and a stack machine (more
//! instructions and no way to prune a branch by rewriting one op).

use crate::math;
use crate::noise::NoiseKind;

/// The operation of one tape instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OpCode {
    /// Input variable `imm` (0 = x, 1 = y, 2 = z). Never emitted as an instruction.
    Input,
    /// The constant `imm` (f32 bits).
    Const,
    /// −a
    Neg,
    /// |a|
    Abs,
    /// √a
    Sqrt,
    /// a²
    Square,
    /// sin a
    Sin,
    /// cos a
    Cos,
    /// ⌊a⌋
    Floor,
    /// sign a
    Sign,
    /// ln a
    Ln,
    /// a + b
    Add,
    /// a − b
    Sub,
    /// a · b
    Mul,
    /// a / b
    Div,
    /// min(a, b)
    Min,
    /// max(a, b)
    Max,
    /// atan2(a, b)
    Atan2,
    /// The polynomial smooth minimum of a and b with radius `imm` (f32 bits, > 0):
    /// [`math::smooth_min`]. One op, not the nine it is made of, so that an
    /// interval pass bounds it exactly (it rises with both operands) and a union's
    /// pruning reaches through blends (a side `k` above the other drops out)
    SmoothMin,
    /// a + imm
    AddC,
    /// a − imm
    SubC,
    /// imm − a
    RSubC,
    /// a · imm
    MulC,
    /// a / imm
    DivC,
    /// imm / a
    RDivC,
    /// min(a, imm)
    MinC,
    /// max(a, imm)
    MaxC,
    /// b where a ≥ 0, else c; `imm`, where not 0, links it to the union `min`
    /// whose sides its condition compares (linked when the tape is built, by `tape::link`)
    Select,
    /// lattice noise of (a, b, c), seed `imm`
    Noise(NoiseKind),
}

/// What one noise op costs a batch evaluation, in arithmetic ops: a 3D lane
/// hashes eight lattice corners (four in 2D), five multiplies each, and blends
/// them, where an `add` is one op (measured: a 46-op tape of four noise octaves
/// evaluated at 37 ns a point against about 5 for the showcase's pruned tapes).
/// Counted as 64, one noise op alone makes a tape dear enough to cull.
pub const NOISE_COST: usize = 64;

impl OpCode {
    /// What this op costs a batch evaluation, in arithmetic ops (see
    /// [`NOISE_COST`]): 1 but for noise.
    pub fn cost(self) -> usize {
        if matches!(self, OpCode::Noise(_)) { NOISE_COST } else { 1 }
    }

    /// The form of this binary op that takes a constant right operand.
    pub fn with_const(self) -> Option<OpCode> {
        Some(match self {
            OpCode::Add => OpCode::AddC,
            OpCode::Sub => OpCode::SubC,
            OpCode::Mul => OpCode::MulC,
            OpCode::Div => OpCode::DivC,
            OpCode::Min => OpCode::MinC,
            OpCode::Max => OpCode::MaxC,
            _ => return None,
        })
    }

    pub(crate) fn is_commutative(self) -> bool {
        matches!(self, OpCode::Add | OpCode::Mul | OpCode::Min | OpCode::Max)
    }

    /// How many register operands the op reads.
    pub fn arity(self) -> usize {
        match self {
            OpCode::Input | OpCode::Const => 0,
            OpCode::Neg
            | OpCode::Abs
            | OpCode::Sqrt
            | OpCode::Square
            | OpCode::Sin
            | OpCode::Cos
            | OpCode::Floor
            | OpCode::Sign
            | OpCode::Ln
            | OpCode::AddC
            | OpCode::SubC
            | OpCode::RSubC
            | OpCode::MulC
            | OpCode::DivC
            | OpCode::RDivC
            | OpCode::MinC
            | OpCode::MaxC => 1,
            OpCode::Add
            | OpCode::Sub
            | OpCode::Mul
            | OpCode::Div
            | OpCode::Min
            | OpCode::Max
            | OpCode::Atan2
            | OpCode::SmoothMin => 2,
            OpCode::Select | OpCode::Noise(_) => 3,
        }
    }

    /// Evaluate a unary op (the builder's constant folding).
    #[inline(always)]
    pub fn eval_unary(self, a: f32) -> f32 {
        self.eval(0, a, 0.0, 0.0)
    }

    /// Evaluate a binary op, or a constant-operand op with `b` as the constant
    /// (the builder's constant folding).
    #[inline(always)]
    pub fn eval_binary(self, a: f32, b: f32) -> f32 {
        self.eval(b.to_bits(), a, b, 0.0)
    }

    /// Evaluate any instruction on its operand values (those it does not read are
    /// ignored) and its immediate: what every evaluator computes, bit for bit (the
    /// point evaluator and the simplifier's folding run this; the batch kernel
    /// restates each op as a loop over lanes, and the shared tests hold them to it).
    ///
    /// # Panics
    /// On `Input`, which is not an instruction.
    #[inline(always)]
    pub fn eval(self, imm: u32, a: f32, b: f32, c: f32) -> f32 {
        let k = f32::from_bits(imm);
        match self {
            OpCode::Const => k,
            OpCode::Neg => -a,
            OpCode::Abs => a.abs(),
            OpCode::Sqrt => a.sqrt(),
            OpCode::Square => a * a,
            OpCode::Sin => math::sin(a),
            OpCode::Cos => math::cos(a),
            OpCode::Floor => a.floor(),
            OpCode::Sign => math::sign(a),
            OpCode::Ln => math::ln(a),
            OpCode::Add => a + b,
            OpCode::Sub => a - b,
            OpCode::Mul => a * b,
            OpCode::Div => a / b,
            OpCode::Min => a.min(b),
            OpCode::Max => a.max(b),
            OpCode::Atan2 => math::atan2(a, b),
            OpCode::SmoothMin => math::smooth_min(a, b, k),
            OpCode::AddC => a + k,
            OpCode::SubC => a - k,
            OpCode::RSubC => k - a,
            OpCode::MulC => a * k,
            OpCode::DivC => a / k,
            OpCode::RDivC => k / a,
            OpCode::MinC => a.min(k),
            OpCode::MaxC => a.max(k),
            OpCode::Select => {
                if a >= 0.0 {
                    b
                } else {
                    c
                }
            }
            OpCode::Noise(kind) => crate::noise::eval(kind, imm, a, b, c),
            OpCode::Input => unreachable!("inputs are not instructions"),
        }
    }
}

/// One op in SSA form: operands are indices of earlier ops.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SsaOp {
    /// The operation.
    pub op: OpCode,
    /// First operand (an op index).
    pub a: u32,
    /// Second operand.
    pub b: u32,
    /// Third operand.
    pub c: u32,
    /// Immediate: constant bits, input index or noise seed.
    pub imm: u32,
}

impl SsaOp {
    pub(crate) fn input(i: u32) -> SsaOp {
        SsaOp { op: OpCode::Input, a: 0, b: 0, c: 0, imm: i }
    }
}

/// One register instruction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instr {
    /// The operation.
    pub op: OpCode,
    /// The register written.
    pub out: u32,
    /// First operand register.
    pub a: u32,
    /// Second operand register.
    pub b: u32,
    /// Third operand register.
    pub c: u32,
    /// Immediate: constant bits or noise seed.
    pub imm: u32,
}

impl Instr {
    /// The immediate as a float.
    #[inline(always)]
    pub fn fimm(&self) -> f32 {
        f32::from_bits(self.imm)
    }
}

/// Which operand of a `min`/`max`/smooth min/`select` can win inside a region (from interval
/// evaluation), used to prune the tape there.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Choice {
    /// Either may win: keep the op.
    #[default]
    Both,
    /// Only the first operand (`a`; for `select`, the `b` branch) can win.
    Left,
    /// Only the second operand (for `select`, the `c` branch) can win.
    Right,
}

/// A compiled field: SSA ops, and the register program that runs them (built
/// on first use: interval passes read the SSA form directly, so the many
/// intermediate tapes of tile pruning never pay for register allocation).
#[derive(Clone, Debug)]
pub struct Tape {
    ssa: Vec<SsaOp>,
    ssa_outputs: Vec<u32>,
    /// Whether an op is a constant, or a `min`/`max` with one (which pruning may
    /// make a constant): only then can simplifying fold anything.
    constants: bool,
    program: std::sync::OnceLock<Program>,
    min_tree: std::sync::OnceLock<MinTree>,
}

/// What the interval pass's min-tree pruning needs of a tape's shape, found on
/// the first interval pass (see `IntervalEval::prune_min_trees`).
#[derive(Clone, Debug)]
pub(crate) struct MinTree {
    /// Per op: used by an op that is not a `min`, a smooth min or a positive scale
    /// (its cap is +∞ whatever the box; the outputs' caps are the caller's).
    pub plain_use: Vec<bool>,
    /// The `min`, `min`-with-constant and smooth-min ops, and the multiplications by a
    /// positive constant (a cap passes through them scaled), in order.
    pub mins: Vec<u32>,
    /// The linked selects (see [`link`]): the select, its min, and whether swapped.
    pub links: Vec<(u32, u32, bool)>,
}

/// The register-allocated form of a tape.
#[derive(Clone, Debug)]
struct Program {
    instrs: Vec<Instr>,
    outputs: Vec<u32>,
    nregs: usize,
}

/// Number of registers reserved for the inputs x, y, z.
pub const INPUT_REGS: usize = 3;

/// The `imm` of a select linked to the `min` op `min` (`swapped`: the select's
/// first branch is the min's second operand), or 0 (no link) for an op id too
/// large to encode.
///
/// A union's material weights pick a side's weights by the sign of `q − p` where
/// its distance is `min(p, q)`; the link lets interval pruning settle the select
/// wherever it settles the `min`, by the caller's cap included, so that a tile's
/// weights keep only the shapes that can be its surface. Without it the
/// condition reads both sides, and neither side of any union could ever be
/// dropped from the weights. Rejected: a separate opcode (every evaluator would
/// restate the select; the link changes only what pruning may do).
pub(crate) fn link(min: u32, swapped: bool) -> u32 {
    match min.checked_add(1).and_then(|m| m.checked_mul(2)) {
        Some(m) if m < u32::MAX => m | swapped as u32,
        _ => 0,
    }
}

/// The `min` op a select's `imm` links it to, and whether it is swapped.
pub(crate) fn linked(imm: u32) -> Option<(u32, bool)> {
    (imm >= 2).then(|| ((imm >> 1) - 1, imm & 1 == 1))
}

impl Tape {
    /// Build a tape from SSA ops (topological, inputs first) and output op indices:
    /// dead ops are dropped and registers allocated.
    pub(crate) fn from_ssa(ops: &[SsaOp], outputs: &[u32]) -> Tape {
        // mark the ops the outputs depend on (ids are topological: one reverse pass)
        let mut live = vec![false; ops.len()];
        for &o in outputs {
            live[o as usize] = true;
        }
        for i in (0..ops.len()).rev() {
            if live[i] {
                let op = ops[i];
                let n = op.op.arity();
                for &arg in [op.a, op.b, op.c].iter().take(n) {
                    live[arg as usize] = true;
                }
            }
        }
        // renumber live ops; inputs keep 0, 1, 2
        let mut new_id = vec![u32::MAX; ops.len()];
        let mut ssa: Vec<SsaOp> = (0..INPUT_REGS as u32).map(SsaOp::input).collect();
        for (i, op) in ops.iter().enumerate() {
            if op.op == OpCode::Input {
                new_id[i] = op.imm;
                continue;
            }
            if !live[i] {
                continue;
            }
            let mut op = *op;
            let n = op.op.arity();
            let remap = |v: u32| new_id[v as usize];
            if n > 0 {
                op.a = remap(op.a);
            }
            if n > 1 {
                op.b = remap(op.b);
            }
            if n > 2 {
                op.c = remap(op.c);
            }
            if op.op == OpCode::Select {
                // a link survives where its min does
                op.imm = match linked(op.imm) {
                    Some((m, sw)) if live[m as usize] => link(new_id[m as usize], sw),
                    _ => 0,
                };
            }
            new_id[i] = ssa.len() as u32;
            ssa.push(op);
        }
        let ssa_outputs: Vec<u32> = outputs.iter().map(|&o| new_id[o as usize]).collect();
        let constants = has_constants(&ssa);
        Tape { ssa, ssa_outputs, constants, program: std::sync::OnceLock::new(), min_tree: std::sync::OnceLock::new() }
    }

    fn program(&self) -> &Program {
        self.program.get_or_init(|| Self::allocate(&self.ssa, &self.ssa_outputs))
    }

    /// The tape's min trees: which ops have a use that is not a `min` (or smooth
    /// min), and where those are (so an interval pass visits only them on its way
    /// back).
    pub(crate) fn min_tree(&self) -> &MinTree {
        self.min_tree.get_or_init(|| {
            let n = self.ssa.len();
            // the linked selects; and the ops read only as their conditions (a
            // union's `q − p`, which a settled select no longer reads: its reads of
            // the union's sides are not plain uses)
            let mut links = Vec::new();
            let mut uses = vec![0u32; n];
            let mut cond_uses = vec![0u32; n];
            for (i, op) in self.ssa.iter().enumerate().skip(INPUT_REGS) {
                for &arg in [op.a, op.b, op.c].iter().take(op.op.arity()) {
                    uses[arg as usize] += 1;
                }
                if op.op == OpCode::Select
                    && let Some((m, sw)) = linked(op.imm)
                {
                    links.push((i as u32, m, sw));
                    cond_uses[op.a as usize] += 1;
                }
            }
            for &o in &self.ssa_outputs {
                uses[o as usize] += 1;
            }
            let mut plain_use = vec![false; n];
            // (whether an op is listed: a min, or a scale of a listed op)
            let mut listed = vec![false; n];
            let mut mins = Vec::new();
            for (i, op) in self.ssa.iter().enumerate().skip(INPUT_REGS) {
                let k = f32::from_bits(op.imm);
                match op.op {
                    // (a blend passes caps down too, raised by its radius)
                    OpCode::Min | OpCode::MinC | OpCode::SmoothMin => {
                        mins.push(i as u32);
                        listed[i] = true;
                    }
                    // a union's part rescaled to its bound, a uniform scale of a union:
                    // `k·min(a, b) = min(k·a, k·b)`, so a cap passes through as cap / k
                    // (only over a min tree: other scales, of coordinates or noise,
                    // would only lengthen the walk)
                    OpCode::MulC if k > 0.0 && k.is_finite() && listed[op.a as usize] => {
                        mins.push(i as u32);
                        listed[i] = true;
                    }
                    // a condition read by linked selects alone
                    OpCode::Sub if cond_uses[i] > 0 && cond_uses[i] == uses[i] => {}
                    _ => {
                        for &arg in [op.a, op.b, op.c].iter().take(op.op.arity()) {
                            plain_use[arg as usize] = true;
                        }
                    }
                }
            }
            MinTree { plain_use, mins, links }
        })
    }

    /// Linear-scan register allocation over live SSA ops.
    fn allocate(ssa: &[SsaOp], ssa_outputs: &[u32]) -> Program {
        // last use of every value; outputs live to the end
        let mut last_use = vec![0usize; ssa.len()];
        for (i, op) in ssa.iter().enumerate() {
            let n = op.op.arity();
            for &arg in [op.a, op.b, op.c].iter().take(n) {
                last_use[arg as usize] = i;
            }
        }
        for &o in ssa_outputs {
            last_use[o as usize] = usize::MAX;
        }
        let mut reg_of = vec![u32::MAX; ssa.len()];
        for (i, r) in reg_of.iter_mut().enumerate().take(INPUT_REGS) {
            *r = i as u32;
        }
        let mut free: Vec<u32> = Vec::new();
        let mut nregs = INPUT_REGS;
        let mut instrs = Vec::with_capacity(ssa.len());
        for (i, op) in ssa.iter().enumerate().skip(INPUT_REGS) {
            // allocate the output before freeing the operands: out never aliases an input
            let out = free.pop().unwrap_or_else(|| {
                nregs += 1;
                (nregs - 1) as u32
            });
            reg_of[i] = out;
            let n = op.op.arity();
            let reg = |v: u32| reg_of[v as usize];
            let (a, b, c) = (
                if n > 0 { reg(op.a) } else { 0 },
                if n > 1 { reg(op.b) } else { 0 },
                if n > 2 { reg(op.c) } else { 0 },
            );
            instrs.push(Instr { op: op.op, out, a, b, c, imm: op.imm });
            // free operands whose last use is here (inputs are never freed)
            let mut args = [op.a, op.b, op.c];
            args[n..].iter_mut().for_each(|v| *v = u32::MAX);
            args.sort_unstable();
            let mut prev = u32::MAX;
            for &arg in args.iter().filter(|&&v| v != u32::MAX) {
                if arg != prev && arg as usize >= INPUT_REGS && last_use[arg as usize] == i {
                    free.push(reg_of[arg as usize]);
                }
                prev = arg;
            }
            // a value nobody reads (only possible for outputs) keeps its register
        }
        let outputs = ssa_outputs.iter().map(|&o| reg_of[o as usize]).collect();
        Program { instrs, outputs, nregs }
    }

    /// The register instructions, in order.
    #[doc(hidden)]
    pub fn instrs(&self) -> &[Instr] {
        &self.program().instrs
    }

    /// The SSA ops (inputs first), in order.
    #[doc(hidden)]
    pub fn ssa(&self) -> &[SsaOp] {
        &self.ssa
    }

    /// Number of registers the program uses (including the three inputs).
    #[doc(hidden)]
    pub fn nregs(&self) -> usize {
        self.program().nregs
    }

    /// The registers holding the outputs.
    #[doc(hidden)]
    pub fn outputs(&self) -> &[u32] {
        &self.program().outputs
    }

    /// The SSA ops holding the outputs.
    #[doc(hidden)]
    pub fn ssa_outputs(&self) -> &[u32] {
        &self.ssa_outputs
    }

    /// Number of instructions.
    pub fn len(&self) -> usize {
        self.ssa.len() - INPUT_REGS
    }

    /// What evaluating the tape costs, in arithmetic ops ([`OpCode::cost`]): its
    /// length, with each noise op counted as the many it takes.
    pub fn cost(&self) -> usize {
        self.ssa[INPUT_REGS..].iter().map(|o| o.op.cost()).sum()
    }

    /// Whether the tape has no instructions (a field that is a constant or an input).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The value of output `k` where it is a constant (as pruning leaves an output
    /// whose every choice is settled in the box, or whose ops all folded to
    /// constants), else `None`.
    ///
    /// # Panics
    /// If the tape has no output `k`.
    pub fn output_constant(&self, k: usize) -> Option<f32> {
        let op = self.ssa[self.ssa_outputs[k] as usize];
        (op.op == OpCode::Const).then(|| f32::from_bits(op.imm))
    }

    /// The tape of the outputs `keep` alone, in that order (what none of them
    /// needs is dropped): output `i` of the result is output `keep[i]` of this one.
    ///
    /// # Panics
    /// If `keep` is empty (every evaluator reads a first output), or names an
    /// output the tape does not have.
    pub fn with_outputs(&self, keep: &[usize]) -> Tape {
        assert!(!keep.is_empty(), "a tape keeps at least one output");
        let outputs: Vec<u32> = keep.iter().map(|&k| self.ssa_outputs[k]).collect();
        Tape::from_ssa(&self.ssa, &outputs)
    }

    /// A shorter tape that computes the same outputs wherever `choices` hold:
    /// every `min`/`max`/smooth min/`select` with a one-sided choice is replaced by the operand
    /// that wins (and a `select` whose branches came to be the same value by that
    /// value), an op whose operands came to be constants is folded (see `fold`:
    /// a settled blend's weights become the kept side's), and what no longer feeds
    /// an output is dropped. The values are the tape's, bit for bit, but for the
    /// sign of a zero (`x + 0` is `x`) and `x·0`, which is 0, as the builder folds
    /// them: fields are finite wherever they are evaluated.
    ///
    /// `choices` is indexed by SSA op (as filled by the interval evaluator).
    ///
    /// # Panics
    /// If `choices` does not have one entry per SSA op of this tape (choices
    /// from another tape's interval pass).
    pub fn simplify(&self, choices: &[Choice]) -> Tape {
        assert_eq!(choices.len(), self.ssa.len(), "one choice per SSA op");
        // scratch reused per thread: culling simplifies many long tapes, and fresh
        // buffers for each cost page faults
        thread_local! {
            static SCRATCH: std::cell::RefCell<Scratch> = const { std::cell::RefCell::new(Scratch::new()) };
        }
        SCRATCH.with(|cell| self.simplify_with(choices, &mut cell.borrow_mut()))
    }

    fn simplify_with(&self, choices: &[Choice], scratch: &mut Scratch) -> Tape {
        let Scratch { alias, new_id, flags, folded } = scratch;
        let ops = &self.ssa;
        let n = ops.len();
        // alias[i]: the SSA value op i is replaced by (itself unless a choice drops a
        // side); a `min`/`max` with a constant whose constant wins becomes that
        // constant, and so does an op whose operands all became constants (its
        // value, `folded[i]`, as the evaluators compute it)
        alias.clear();
        flags.clear();
        flags.resize(n, 0);
        // (each entry read is written first: only an op flagged CONST is read, and
        // flagging it writes its value; clearing a long tape's would be a memset
        // of hundreds of KiB per pruning)
        if folded.len() < n {
            folded.resize(n, 0);
        }
        // (folding is for tapes that hold constants, or may come to: a `min` or
        // `max` with one; the rest, long unions of shapes, run the plain pass:
        // `blobs-1000` depth and normals at 256×256 on one thread took 1042 M
        // instructions before folding, 1124 M with it on every tape, 1051 M so)
        if self.constants {
            forward::<true>(ops, choices, alias, flags, folded);
        } else {
            forward::<false>(ops, choices, alias, flags, folded);
        }
        // mark what the outputs still depend on (ids are topological: one reverse pass)
        for &o in &self.ssa_outputs {
            flags[alias[o as usize] as usize] |= LIVE;
        }
        let mut count = 0;
        for i in (INPUT_REGS..n).rev() {
            if flags[i] & LIVE == 0 {
                continue;
            }
            count += 1;
            if flags[i] & CONST != 0 {
                continue;
            }
            let op = ops[i];
            for &arg in [op.a, op.b, op.c].iter().take(op.op.arity()) {
                flags[alias[arg as usize] as usize] |= LIVE;
            }
        }
        // emit the live ops in order, renumbered; inputs keep 0, 1, 2
        // (only live ops and inputs are looked up, each after it is numbered: what
        // a long tape's buffer kept from before need not be cleared)
        new_id.truncate(n);
        new_id.resize(n, u32::MAX);
        let mut ssa: Vec<SsaOp> = Vec::with_capacity(INPUT_REGS + count);
        ssa.extend((0..INPUT_REGS as u32).map(SsaOp::input));
        for (i, op) in ops.iter().enumerate() {
            if op.op == OpCode::Input {
                new_id[i] = op.imm;
                continue;
            }
            if flags[i] & LIVE == 0 {
                continue;
            }
            let op = if flags[i] & CONST != 0 {
                SsaOp { op: OpCode::Const, a: 0, b: 0, c: 0, imm: folded[i] }
            } else {
                let k = op.op.arity();
                let remap = |v: u32| new_id[alias[v as usize] as usize];
                // a link survives where its min stays itself (a min replaced by a
                // side leaves a select its choice did not settle: unlinked)
                let imm = match (op.op, linked(op.imm)) {
                    (OpCode::Select, Some((m, sw))) => {
                        let m = m as usize;
                        if alias[m] == m as u32 && flags[m] & (LIVE | CONST) == LIVE { link(new_id[m], sw) } else { 0 }
                    }
                    (OpCode::Select, None) => 0,
                    _ => op.imm,
                };
                SsaOp {
                    a: if k > 0 { remap(op.a) } else { op.a },
                    b: if k > 1 { remap(op.b) } else { op.b },
                    c: if k > 2 { remap(op.c) } else { op.c },
                    imm,
                    ..*op
                }
            };
            new_id[i] = ssa.len() as u32;
            ssa.push(op);
        }
        let ssa_outputs = self.ssa_outputs.iter().map(|&o| new_id[alias[o as usize] as usize]).collect();
        // (a tape without constants keeps none: pruning only drops its ops)
        let constants = self.constants && has_constants(&ssa);
        Tape { ssa, ssa_outputs, constants, program: std::sync::OnceLock::new(), min_tree: std::sync::OnceLock::new() }
    }
}

/// Flags of an op in [`Tape::simplify`]: an output depends on it (`LIVE`), it
/// folded to a constant, its value in `Scratch::folded` (`CONST`), its value is
/// a constant, its own or what it is replaced by (`KNOWN`).
const LIVE: u8 = 1;
const CONST: u8 = 2;
const KNOWN: u8 = 4;

/// Whether `ssa` holds a constant, or a `min`/`max` with one.
fn has_constants(ssa: &[SsaOp]) -> bool {
    ssa.iter().any(|o| matches!(o.op, OpCode::Const | OpCode::MinC | OpCode::MaxC))
}

/// The forward pass of [`Tape::simplify`]: what each op is replaced by (`alias`),
/// and with `FOLD`, which ops fold to constants (`flags`, `folded`; see [`fold`]).
fn forward<const FOLD: bool>(
    ops: &[SsaOp],
    choices: &[Choice],
    alias: &mut Vec<u32>,
    flags: &mut [u8],
    folded: &mut [u32],
) {
    for (i, (op, choice)) in ops.iter().zip(choices).enumerate() {
        let a = match (op.op, *choice) {
            (OpCode::Min | OpCode::Max | OpCode::MinC | OpCode::MaxC | OpCode::SmoothMin, Choice::Left) => {
                alias[op.a as usize]
            }
            (OpCode::Min | OpCode::Max | OpCode::SmoothMin, Choice::Right) => alias[op.b as usize],
            (OpCode::MinC | OpCode::MaxC, Choice::Right) => {
                flags[i] = CONST | KNOWN;
                folded[i] = op.imm;
                i as u32
            }
            (OpCode::Select, Choice::Left) => alias[op.b as usize],
            (OpCode::Select, Choice::Right) => alias[op.c as usize],
            // both branches the same value (a weight that both sides of a union
            // lost to pruning: 0 either way)
            (OpCode::Select, Choice::Both) if alias[op.b as usize] == alias[op.c as usize] => alias[op.b as usize],
            _ => i as u32,
        };
        alias.push(a);
        // (KNOWN marks a value that is a constant: a `Const`, a folded op, or one
        // replaced by either; only an op reading one can fold)
        if FOLD && flags[i] & KNOWN == 0 {
            if op.op == OpCode::Const {
                flags[i] = KNOWN;
            } else if a != i as u32 {
                flags[i] |= flags[a as usize] & KNOWN;
            } else if i >= INPUT_REGS
                && [op.a, op.b, op.c][..op.op.arity()].iter().any(|&v| flags[v as usize] & KNOWN != 0)
            {
                fold(ops, op, i, alias, flags, folded);
            }
        }
    }
}

/// The buffers of [`Tape::simplify`], reused per thread: per op, what it is
/// replaced by, its new index, its flags, and its value where it folded.
struct Scratch {
    alias: Vec<u32>,
    new_id: Vec<u32>,
    flags: Vec<u8>,
    folded: Vec<u32>,
}

impl Scratch {
    const fn new() -> Scratch {
        Scratch { alias: Vec::new(), new_id: Vec::new(), flags: Vec::new(), folded: Vec::new() }
    }
}

/// Fold op `i` of a simplification (see [`Tape::simplify`]) where pruning made
/// its operands constants: to its value, computed as the evaluators would, or to
/// the operand it passes on (`x·1`, `x + 0`, `x − 0`, a select whose condition is
/// settled); `x·0` to 0, as the builder folds it (fields are finite wherever they
/// are evaluated). So a pruned material tape's weights settle to constants, or to
/// the side kept: a settled blend's factor is 0 or 1, and its weights mix as
/// `a·h + b·(1 − h)`, which is then `b` or `a` exactly.
fn fold(ops: &[SsaOp], op: &SsaOp, i: usize, alias: &mut [u32], flags: &mut [u8], folded: &mut [u32]) {
    let value = |v: u32| {
        if flags[v as usize] & KNOWN == 0 {
            return None;
        }
        let t = alias[v as usize] as usize;
        Some(f32::from_bits(if ops[t].op == OpCode::Const { ops[t].imm } else { folded[t] }))
    };
    let arity = op.op.arity();
    let vals = [op.a, op.b, op.c].map(value);
    if vals[..arity].iter().all(Option::is_some) {
        let [a, b, c] = vals.map(|v| v.unwrap_or(0.0));
        flags[i] = CONST | KNOWN;
        folded[i] = op.op.eval(op.imm, a, b, c).to_bits();
        return;
    }
    let pass = |v: u32| alias[v as usize];
    let to = match (op.op, vals[0], vals[1]) {
        (OpCode::Mul, Some(1.0), _) => Some(pass(op.b)),
        (OpCode::Mul, _, Some(1.0)) => Some(pass(op.a)),
        (OpCode::Add, Some(0.0), _) => Some(pass(op.b)),
        (OpCode::Add | OpCode::Sub, _, Some(0.0)) => Some(pass(op.a)),
        (OpCode::Select, Some(x), _) => Some(if x >= 0.0 { pass(op.b) } else { pass(op.c) }),
        (OpCode::Mul, Some(0.0), _) | (OpCode::Mul, _, Some(0.0)) => {
            flags[i] = CONST | KNOWN;
            folded[i] = 0f32.to_bits();
            None
        }
        _ => None,
    };
    if let Some(t) = to {
        alias[i] = t;
        flags[i] |= flags[t as usize] & KNOWN;
    }
}

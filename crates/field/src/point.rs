//! The point evaluator: one `f32` point through the tape.
//!
//! The simplest way to run a tape, used where points arrive one at a time (probes,
//! gradient stencils, 2D figure traces). A `match` per instruction over a small
//! register file; no allocation after construction.
//!
//! Rejected: the batch evaluator with one live lane (a whole block's work for one
//! point), and the tree walk (faster per point, but it cannot run a pruned tape).

use crate::tape::Tape;
use glam::Vec3;

/// Evaluates a [`Tape`] at single points. Reuse one per thread.
#[derive(Clone, Debug)]
pub struct PointEval<'t> {
    tape: &'t Tape,
    regs: Vec<f32>,
}

impl<'t> PointEval<'t> {
    /// An evaluator for `tape`.
    pub fn new(tape: &'t Tape) -> Self {
        PointEval { tape, regs: vec![0.0; tape.nregs()] }
    }

    /// The tape this evaluator runs.
    pub fn tape(&self) -> &'t Tape {
        self.tape
    }

    /// The first output at `p`.
    #[inline]
    pub fn eval(&mut self, p: Vec3) -> f32 {
        self.run(p);
        self.regs[self.tape.outputs()[0] as usize]
    }

    /// Every output at `p`, written to `out` (one slot per output; more are left
    /// alone).
    ///
    /// # Panics
    /// If `out` has fewer slots than the tape has outputs (as
    /// [`BatchEval::eval_all`](crate::BatchEval::eval_all) does).
    pub fn eval_all(&mut self, p: Vec3, out: &mut [f32]) {
        assert!(out.len() >= self.tape.outputs().len(), "one output slot per tape output");
        self.run(p);
        for (o, &r) in out.iter_mut().zip(self.tape.outputs()) {
            *o = self.regs[r as usize];
        }
    }

    fn run(&mut self, p: Vec3) {
        let r = &mut self.regs;
        r[0] = p.x;
        r[1] = p.y;
        r[2] = p.z;
        for ins in self.tape.instrs() {
            // (an operand the op does not read is register 0, x: read and ignored)
            let v = ins.op.eval(ins.imm, r[ins.a as usize], r[ins.b as usize], r[ins.c as usize]);
            r[ins.out as usize] = v;
        }
    }
}

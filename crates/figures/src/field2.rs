//! [`Field2`]: a 2D field compiled once, evaluated at plane points.
//!
//! Every figure samples one field thousands of times (the background grid, the
//! traces, the probes), so the `Sdf` graph is compiled to a tape once and run
//! by the point evaluator. Rejected: evaluating the graph directly
//! (`Sdf::eval_reference`), which walks the tree per point and would make the
//! background grid the slow part of every figure.

use crate::error::FigureError;
use glam::Vec2;
use sdfray_field::{Dim, Interval, IntervalEval, PointEval, Sdf, Tape};

/// A compiled 2D field and its Lipschitz bound.
#[derive(Clone, Debug)]
pub struct Field2 {
    sdf: Sdf,
    tape: Tape,
}

impl Field2 {
    /// Compile `sdf`, which must be a valid 2D field.
    pub fn new(sdf: &Sdf) -> Result<Field2, FigureError> {
        sdf.check()?;
        if sdf.dim() != Dim::D2 {
            return Err(FigureError::NotPlanar(sdf.dim()));
        }
        Ok(Field2 { sdf: sdf.clone(), tape: sdf.compile()? })
    }

    /// The field graph this was compiled from.
    pub fn sdf(&self) -> &Sdf {
        &self.sdf
    }

    /// The field's Lipschitz bound L (1 for exact distances).
    pub fn lipschitz(&self) -> f32 {
        self.sdf.lipschitz()
    }

    /// An evaluator: `f(p)` for plane points `p`. Reuse it for many points.
    pub fn evaluator(&self) -> impl FnMut(Vec2) -> f32 + '_ {
        let mut eval = PointEval::new(&self.tape);
        move |p: Vec2| eval.eval(p.extend(0.0))
    }

    /// The compiled tape (its first output is the field).
    pub fn tape(&self) -> &Tape {
        &self.tape
    }

    /// The field value at one point (allocates an evaluator: use
    /// [`Field2::evaluator`] for many points).
    pub fn value(&self, p: Vec2) -> f32 {
        (self.evaluator())(p)
    }
}

/// Tapes of at most this many ops are run whole: pruning them to a part of
/// the plane costs more than it saves.
pub(crate) const PRUNE_ABOVE: usize = 64;

/// `tape` pruned to the box with corners `a` and `b` (in either order) of the
/// plane (z = 0), when it is long enough to be worth it (`None`: run it
/// whole): the operands of its `min`s and `max`s that cannot win there
/// dropped, its values the same at every point of the box (those of a union
/// of thousands of shapes come from the few near it).
pub(crate) fn pruned_near(tape: &Tape, a: Vec2, b: Vec2) -> Option<Tape> {
    (tape.ssa().len() > PRUNE_ABOVE).then(|| {
        let (lo, hi) = (a.min(b), a.max(b));
        let mut ev = IntervalEval::new(tape);
        ev.eval(Interval::new(lo.x, hi.x), Interval::new(lo.y, hi.y), Interval::point(0.0));
        tape.simplify(ev.choices())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use sdfray_field::{Sdf, circle};

    /// A block's tape keeps the shapes that can be nearest in it: of 400
    /// circles 0.1 apart on a line, a box around one keeps a few of them.
    #[test]
    fn a_blocks_tape_keeps_only_the_shapes_near_it() {
        let sdf = Sdf::union_all((0..400).map(|i| circle(0.02).translate(Vec3::new(i as f32 * 0.1, 0.0, 0.0))));
        let tape = sdf.compile().unwrap();
        assert!(tape.ssa().len() > PRUNE_ABOVE, "a tape the sampler prunes");
        let near = pruned_near(&tape, Vec2::new(10.02, 0.02), Vec2::new(9.98, -0.02)).expect("a long tape is pruned");
        assert!(near.ssa().len() * 20 < tape.ssa().len(), "{} of {} ops", near.ssa().len(), tape.ssa().len());
        // a short one is run whole
        assert!(pruned_near(&circle(1.0).compile().unwrap(), Vec2::ZERO, Vec2::ONE).is_none());
    }
}

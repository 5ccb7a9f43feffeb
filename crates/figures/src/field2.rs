//! [`Field2`]: a 2D field compiled once, evaluated at plane points.
//!
//! Every figure samples one field thousands of times (the background grid, the
//! traces, the probes), so the `Sdf` graph is compiled to a tape once and run
//! by the point evaluator. Rejected: evaluating the graph directly
//! (`Sdf::eval_reference`), which walks the tree per point and would make the
//! background grid the slow part of every figure.

use crate::error::FigureError;
use glam::Vec2;
use sdfray_field::{Dim, PointEval, Sdf, Tape};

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
    pub(crate) fn tape(&self) -> &Tape {
        &self.tape
    }

    /// The field value at one point (allocates an evaluator: use
    /// [`Field2::evaluator`] for many points).
    pub fn value(&self, p: Vec2) -> f32 {
        (self.evaluator())(p)
    }
}

//! The packet marcher: many rays advanced together through the batch evaluator.
//!
//! Each round gathers the sample points of all rays still marching into
//! structure-of-arrays buffers, evaluates them in one [`BatchEval`] call, and
//! updates each ray with the shared [`RayState`] rule; finished rays drop out of
//! the active list, so later rounds only pay for the rays still going (glancing
//! rays do not hold back the rest). Rejected: marching one ray at a time through
//! the batch evaluator (a block of 64 lanes for 1 point), and fixed-width SIMD
//! packets with masks (lanes of finished rays keep costing until the packet ends).

use crate::scalar::Ray;
use crate::settings::MarchSettings;
use crate::state::{RayState, Step};
use crate::trace::Trace;
use glam::Vec3;
use sdfray_field::{BatchEval, Tape};

/// Marches packets of rays through one tape; reuse one per thread.
#[derive(Debug)]
pub struct PacketMarcher<'t> {
    eval: BatchEval<'t>,
    state: Vec<RayState>,
    active: Vec<u32>,
    xs: Vec<f32>,
    ys: Vec<f32>,
    zs: Vec<f32>,
    ds: Vec<f32>,
}

impl<'t> PacketMarcher<'t> {
    /// A marcher for `tape`.
    pub fn new(tape: &'t Tape) -> Self {
        PacketMarcher {
            eval: BatchEval::new(tape),
            state: Vec::new(),
            active: Vec::new(),
            xs: Vec::new(),
            ys: Vec::new(),
            zs: Vec::new(),
            ds: Vec::new(),
        }
    }

    /// The batch evaluator (for shading work on the same tape).
    pub fn evaluator(&mut self) -> &mut BatchEval<'t> {
        &mut self.eval
    }

    /// March every ray; `out[i]` receives ray `i`'s trace.
    ///
    /// # Panics
    /// If `out` and `rays` differ in length.
    pub fn march(&mut self, rays: &[Ray<Vec3>], lipschitz: f32, s: &MarchSettings, out: &mut [Trace]) {
        assert_eq!(rays.len(), out.len(), "one trace per ray");
        let inv_l = 1.0 / lipschitz.max(1e-6);
        self.state.clear();
        self.state.extend(rays.iter().map(|r| RayState::new(r.t_min, r.t_max, s)));
        self.active.clear();
        self.active.extend(0..rays.len() as u32);
        let mut last_d = vec![f32::INFINITY; 0];
        last_d.resize(rays.len(), f32::INFINITY);
        while !self.active.is_empty() {
            // retire rays that hit a limit; gather the sample points of the rest
            self.xs.clear();
            self.ys.clear();
            self.zs.clear();
            let mut keep = 0;
            for k in 0..self.active.len() {
                let i = self.active[k] as usize;
                let st = &self.state[i];
                if let Some(outcome) = st.limit(s) {
                    out[i] = st.finish(outcome, last_d[i]);
                    continue;
                }
                let p = rays[i].at(st.t);
                self.xs.push(p.x);
                self.ys.push(p.y);
                self.zs.push(p.z);
                self.active[keep] = i as u32;
                keep += 1;
            }
            self.active.truncate(keep);
            if keep == 0 {
                break;
            }
            // evaluate every active ray's sample in one batch
            self.ds.resize(keep, 0.0);
            self.eval.eval(&self.xs, &self.ys, &self.zs, &mut self.ds);
            // advance each ray by its safe distance; drop the ones that finished
            let mut keep2 = 0;
            for k in 0..keep {
                let i = self.active[k] as usize;
                let d = self.ds[k];
                last_d[i] = d;
                match self.state[i].advance(d, inv_l, s) {
                    Step::Advance(_) => {
                        self.active[keep2] = i as u32;
                        keep2 += 1;
                    }
                    Step::Done(outcome) => out[i] = self.state[i].finish(outcome, d),
                }
            }
            self.active.truncate(keep2);
        }
    }
}

//! Interval culling and tape pruning per screen tile: the cost of a primary ray
//! follows what is near it, not the size of the scene.
//!
//! A tile's rays, over a depth segment `[ta, tb]`, fill a frustum segment; its
//! bounding box goes through the interval evaluator. If the field is positive
//! on the whole box, no ray of the tile can meet a surface there and the
//! segment is skipped. Otherwise the interval pass has recorded which side of
//! each `min`/`max` can win inside the box, and [`Tape::simplify`] drops the
//! other: a shorter tape that is exact inside the box. Cells then split —
//! in depth when they are long, in screen space (4 ways) when they are wide —
//! with ever shorter tapes, down to leaves of a few pixels. Each ray then
//! marches only through the leaves that cover its pixel, in depth order, with
//! each leaf's pruned tape, starting at the first leaf that may hold a surface.
//! Boxes are grown by a margin that covers the normal stencil, so normals at a
//! hit are taken with the leaf's tape too.
//!
//! Rejected: one pruned tape per screen tile over the whole depth range (a long
//! frustum keeps almost every primitive, because the far end is far from
//! everything), and a world-space octree (it would need rebuilding per camera
//! and does not follow the rays).

use crate::camera::CameraRays;
use glam::{Vec2, Vec3};
use sdfray_field::{Aabb, Choice, Interval, IntervalEval, Tape};
use std::sync::Arc;

/// A leaf of the subdivision: a pixel rectangle, a depth segment, and the tape
/// that is exact inside its (margin-grown) box.
#[derive(Clone, Debug)]
pub(crate) struct Leaf {
    pub x0: u32,
    pub y0: u32,
    pub w: u32,
    pub h: u32,
    pub ta: f32,
    pub tb: f32,
    pub tape: Arc<Tape>,
}

/// Limits of the subdivision.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CullSettings {
    /// Grow every cell box by this (covers hit and normal epsilons).
    pub margin: f32,
    /// Stop splitting once a tape is this short.
    pub short_tape: usize,
    /// Smallest cell side in pixels.
    pub min_px: u32,
    /// Most cells examined per tile (bounds the work of a pathological scene).
    pub max_cells: usize,
    /// Children per axis when a cell splits.
    pub split: u32,
    /// A cell splits in depth once it is this many times deeper than wide.
    pub depth_ratio: f32,
}

/// The bounding box of the rays through pixels `[x0, x0 + w) × [y0, y0 + h)`
/// between `ta` and `tb`, and the cell's world width at `tb`.
fn cell_box(cam: &CameraRays, x0: u32, y0: u32, w: u32, h: u32, ta: f32, tb: f32, margin: f32) -> (Aabb, f32) {
    // the four corner rays of the pixel rectangle (pixel edges, so every sample is inside)
    let corners = [
        cam.ray(x0, y0, Vec2::ZERO),
        cam.ray(x0 + w - 1, y0, Vec2::new(1.0, 0.0)),
        cam.ray(x0, y0 + h - 1, Vec2::new(0.0, 1.0)),
        cam.ray(x0 + w - 1, y0 + h - 1, Vec2::ONE),
    ];
    let centre = cam.ray(x0 + w / 2, y0 + h / 2, Vec2::new(if w.is_multiple_of(2) { 0.0 } else { 0.5 }, if h.is_multiple_of(2) { 0.0 } else { 0.5 }));
    let mut lo = Vec3::INFINITY;
    let mut hi = Vec3::NEG_INFINITY;
    let mut cos_min = 1.0f32;
    for r in &corners {
        for t in [ta, tb] {
            let p = r.at(t);
            lo = lo.min(p);
            hi = hi.max(p);
        }
        cos_min = cos_min.min(r.dir.dot(centre.dir));
    }
    let pc = centre.at(tb);
    lo = lo.min(pc);
    hi = hi.max(pc);
    // points at distance t along directions inside the cone bulge past the
    // corners' hull by at most t·(1 − cos θ)
    let bulge = tb * (1.0 - cos_min).max(0.0);
    let width = corners[0].at(tb).distance(corners[3].at(tb));
    (Aabb::new(lo - Vec3::splat(bulge + margin), hi + Vec3::splat(bulge + margin)), width)
}

/// Whether any choice prunes something.
fn prunes(choices: &[Choice]) -> bool {
    choices.iter().any(|c| *c != Choice::Both)
}

/// Subdivide one tile into leaves (sorted by `ta`) that may hold surface.
pub(crate) fn leaves(
    tape: &Arc<Tape>,
    cam: &CameraRays,
    (x0, y0, w, h): (u32, u32, u32, u32),
    (t_near, t_far): (f32, f32),
    cs: &CullSettings,
) -> Vec<Leaf> {
    let mut out = Vec::new();
    let mut budget = cs.max_cells;
    let mut stack = vec![(x0, y0, w, h, t_near, t_far, tape.clone())];
    while let Some((x0, y0, w, h, ta, tb, tape)) = stack.pop() {
        let (bx, width) = cell_box(cam, x0, y0, w, h, ta, tb, cs.margin);
        // bound the field over the cell
        let mut ev = IntervalEval::new(&tape);
        let iv = ev.eval(
            Interval::new(bx.min.x, bx.max.x),
            Interval::new(bx.min.y, bx.max.y),
            Interval::new(bx.min.z, bx.max.z),
        );
        // positive everywhere: no surface in this cell, skip it
        if iv.lo > 0.0 {
            continue;
        }
        // the shorter tape that is exact inside the cell
        let tape = if prunes(ev.choices()) { Arc::new(tape.simplify(ev.choices())) } else { tape };
        budget = budget.saturating_sub(1);
        let deep = tb - ta > cs.depth_ratio * width;
        let wide = w > cs.min_px || h > cs.min_px;
        if tape.len() <= cs.short_tape || budget == 0 || (!deep && !wide) || iv.hi < 0.0 {
            out.push(Leaf { x0, y0, w, h, ta, tb, tape });
            continue;
        }
        // split wide cells k×k ways in screen space and deep ones k ways in depth,
        // aiming at cells about as deep as they are wide
        let k = cs.split.max(2);
        let kd = if deep || !wide { (((tb - ta) / width.max(1e-6)).ceil() as u32).clamp(2, k) } else { 1 };
        let kx = if wide { k.min(w.div_ceil(cs.min_px)).max(1) } else { 1 };
        let ky = if wide { k.min(h.div_ceil(cs.min_px)).max(1) } else { 1 };
        // push far segments first so near cells pop (and are emitted) first
        for d in (0..kd).rev() {
            let da = ta + (tb - ta) * d as f32 / kd as f32;
            let db = if d + 1 == kd { tb } else { ta + (tb - ta) * (d + 1) as f32 / kd as f32 };
            for j in 0..ky {
                let (cy, cy1) = (y0 + h * j / ky, y0 + h * (j + 1) / ky);
                for i in 0..kx {
                    let (cx, cx1) = (x0 + w * i / kx, x0 + w * (i + 1) / kx);
                    if cx1 > cx && cy1 > cy {
                        stack.push((cx, cy, cx1 - cx, cy1 - cy, da, db, tape.clone()));
                    }
                }
            }
        }
    }
    out.sort_by(|a, b| a.ta.total_cmp(&b.ta));
    out
}

/// The depth range over which rays of a tile can meet the field's bounding box:
/// `[0, max_distance]` cut to the box (a lower bound on entry, an upper bound on exit).
pub(crate) fn depth_range(cam: &CameraRays, tile: (u32, u32, u32, u32), bounds: &Aabb, max_distance: f32) -> (f32, f32) {
    if !bounds.is_finite() {
        return (0.0, max_distance);
    }
    let (x0, y0, w, h) = tile;
    let origins = [
        cam.ray(x0, y0, Vec2::ZERO).origin,
        cam.ray(x0 + w - 1, y0 + h - 1, Vec2::ONE).origin,
        cam.ray(x0 + w - 1, y0, Vec2::new(1.0, 0.0)).origin,
        cam.ray(x0, y0 + h - 1, Vec2::new(0.0, 1.0)).origin,
    ];
    let mut near = f32::INFINITY;
    let mut far = 0.0f32;
    for o in origins {
        // the nearest point of the box, and its farthest corner
        let q = o.clamp(bounds.min, bounds.max);
        near = near.min(o.distance(q));
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { bounds.min.x } else { bounds.max.x },
                if i & 2 == 0 { bounds.min.y } else { bounds.max.y },
                if i & 4 == 0 { bounds.min.z } else { bounds.max.z },
            );
            far = far.max(o.distance(c));
        }
    }
    // for an orthographic tile, origins between the corners can be nearer: widen by
    // the tile's own extent
    let spread = origins[0].distance(origins[1]);
    ((near - spread).max(0.0), far.min(max_distance) + spread)
}

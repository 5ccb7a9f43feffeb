//! Interval culling and tape pruning over screen cells, from the whole image
//! down to tiles and below: the cost of a primary ray follows what is near it,
//! not the size of the scene.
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
//! hit are taken with the leaf's tape too. The subdivision runs eagerly over
//! the whole image down to tile-sized cells; below that a tile judges a cell
//! only when one of its rays reaches it, so nothing behind the first surface is
//! ever bounded.
//!
//! Rejected: one pruned tape per screen tile over the whole depth range (a long
//! frustum keeps almost every primitive, because the far end is far from
//! everything), and a world-space octree (it would need rebuilding per camera
//! and does not follow the rays).

use crate::camera::CameraRays;
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use sdfray_field::{Aabb, Choice, Interval, IntervalEval, Tape};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// A cell of the subdivision handed to a tile: a pixel rectangle (inside the
/// tile), a depth segment, and a tape exact inside its (margin-grown) box. A
/// leaf is marched with that tape; an open cell is judged (and perhaps split)
/// only once a ray of the tile reaches it.
#[derive(Clone, Debug)]
pub(crate) struct Work {
    pub cell: Cell,
    pub tape: Arc<Tape>,
    /// Subdivision depth (bounds the recursion).
    pub level: u32,
    /// A leaf (march it) or open (its tape is its parent's: judge it first).
    pub leaf: bool,
}

/// Limits of the subdivision.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CullSettings {
    /// Grow every cell box by this (covers hit and normal epsilons).
    pub margin: f32,
    /// Stop splitting once a tape costs this little (`Tape::cost`).
    pub short_tape: usize,
    /// Smallest cell side in pixels.
    pub min_px: u32,
    /// Most cells judged in one render (bounds the work of a pathological scene).
    pub max_cells: usize,
    /// A cell splits in depth once it is this many times deeper than wide.
    pub depth_ratio: f32,
    /// Cells no larger than this many pixels are left to the tiles, to be judged
    /// only where a ray reaches them (the tile area).
    pub lazy_px: u32,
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
    let centre = cam.ray(
        x0 + w / 2,
        y0 + h / 2,
        Vec2::new(if w.is_multiple_of(2) { 0.0 } else { 0.5 }, if h.is_multiple_of(2) { 0.0 } else { 0.5 }),
    );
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

/// The deepest subdivision (bounds the recursion: 24 levels split a 16k image to
/// single pixels and depth by 2^24 or more).
const MAX_LEVELS: u32 = 24;

/// One cell of the subdivision: a pixel rectangle and a depth segment.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cell {
    pub x0: u32,
    pub y0: u32,
    pub w: u32,
    pub h: u32,
    pub ta: f32,
    pub tb: f32,
}

/// What the interval pass says of a cell.
pub(crate) enum Verdict {
    /// No surface in it.
    Empty,
    /// March it with this tape.
    Leaf(Arc<Tape>),
    /// Judge these children with this tape (exact in the whole cell).
    Split(Arc<Tape>, Vec<Cell>),
}

/// Bound the field over cell `c` with `tape` (exact in the cell), and decide:
/// empty, a leaf, or children to judge in turn.
pub(crate) fn judge(
    tape: &Arc<Tape>,
    cam: &CameraRays,
    c: Cell,
    cs: &CullSettings,
    budget: &AtomicUsize,
    level: u32,
) -> Verdict {
    let (bx, width) = cell_box(cam, c.x0, c.y0, c.w, c.h, c.ta, c.tb, cs.margin);
    // bound the field over the cell, and keep the shorter tape that is exact inside it
    let (iv, pruned) = {
        let mut ev = IntervalEval::new(tape);
        let iv = ev.eval(
            Interval::new(bx.min.x, bx.max.x),
            Interval::new(bx.min.y, bx.max.y),
            Interval::new(bx.min.z, bx.max.z),
        );
        // positive everywhere: no surface in this cell, skip it
        if iv.lo > 0.0 {
            return Verdict::Empty;
        }
        (iv, prunes(ev.choices()).then(|| crate::pruned::simplified(tape, ev.choices())))
    };
    let tape = pruned.unwrap_or_else(|| tape.clone());
    // spend one cell of the budget (saturating: once spent, every cell is a leaf)
    let left = budget.fetch_update(Ordering::Relaxed, Ordering::Relaxed, |b| Some(b.saturating_sub(1))).unwrap_or(0);
    let out_of_budget = left <= 1;
    let deep = c.tb - c.ta > cs.depth_ratio * width;
    let wide = c.w > cs.min_px || c.h > cs.min_px;
    // leaves: short tapes, solid cells, the budget or depth spent (a cell at the eye
    // stays "deep" however thin it gets), and bounds that are not numbers (infinite
    // bounds are normal in the upper levels and still split)
    let unbounded = iv.lo.is_nan() || iv.hi.is_nan();
    if tape.cost() <= cs.short_tape
        || out_of_budget
        || (!deep && !wide)
        || iv.hi < 0.0
        || unbounded
        || level >= MAX_LEVELS
    {
        return Verdict::Leaf(tape);
    }
    // children: deep cells split in depth only; others split 2×2 in screen space,
    // and in depth too unless already shallow, so cells stay roughly cubic
    let mut kids = Vec::with_capacity(8);
    let depth_parts = if deep {
        (((c.tb - c.ta) / (cs.depth_ratio * width.max(1e-6))).ceil() as u32).clamp(2, 16)
    } else if c.tb - c.ta > 0.5 * width {
        2
    } else {
        1
    };
    let (sx, sy) = if deep || !wide { (1, 1) } else { (2.min(c.w), 2.min(c.h)) };
    for d in 0..depth_parts {
        let ta = c.ta + (c.tb - c.ta) * d as f32 / depth_parts as f32;
        let tb = if d + 1 == depth_parts { c.tb } else { c.ta + (c.tb - c.ta) * (d + 1) as f32 / depth_parts as f32 };
        for j in 0..sy {
            let (y0, y1) = (c.y0 + c.h * j / sy, c.y0 + c.h * (j + 1) / sy);
            for i in 0..sx {
                let (x0, x1) = (c.x0 + c.w * i / sx, c.x0 + c.w * (i + 1) / sx);
                if x1 > x0 && y1 > y0 {
                    kids.push(Cell { x0, y0, w: x1 - x0, h: y1 - y0, ta, tb });
                }
            }
        }
    }
    Verdict::Split(tape, kids)
}

/// Subdivide `c` (whose tape is `tape`) down to cells no larger than a tile,
/// which are left open for the tiles to judge lazily. Large cells hand their
/// children to rayon.
fn subdivide(
    tape: Arc<Tape>,
    cam: &CameraRays,
    c: Cell,
    (cs, stop): (&CullSettings, Option<&AtomicBool>),
    budget: &AtomicUsize,
    level: u32,
) -> Vec<Work> {
    // (a cancelled render stops here too: on a long tape this pass takes seconds)
    if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
        return Vec::new();
    }
    if c.w * c.h <= cs.lazy_px {
        return vec![Work { cell: c, tape, level, leaf: false }];
    }
    match judge(&tape, cam, c, cs, budget, level) {
        Verdict::Empty => Vec::new(),
        Verdict::Leaf(tape) => vec![Work { cell: c, tape, level, leaf: true }],
        Verdict::Split(tape, kids) => {
            if c.w * c.h >= 64 * 64 {
                kids.into_par_iter()
                    .flat_map_iter(|k| subdivide(tape.clone(), cam, k, (cs, stop), budget, level + 1))
                    .collect()
            } else {
                kids.into_iter().flat_map(|k| subdivide(tape.clone(), cam, k, (cs, stop), budget, level + 1)).collect()
            }
        }
    }
}

/// Subdivide the whole image down to tile-sized cells that may hold surface,
/// and hand each tile the cells that overlap it (clipped to it), in depth order.
///
/// The subdivision starts from the whole image, not per tile: the first levels
/// run the long tape on a few big cells, and each level's cells run the shorter
/// tapes their parents pruned (per-tile roots evaluated the full tape hundreds of
/// times over, which cost more than the marching it saved). Below the tile size
/// it is lazy: a tile judges a cell only when one of its rays gets there, so the
/// cells behind the first surface are never bounded (measured on `blobs-10000`:
/// rays entered one leaf in ten of the eager subdivision). A raised `stop`
/// ends it early, with what it has (the caller drops it).
pub(crate) fn tile_work(
    tape: &Arc<Tape>,
    cam: &CameraRays,
    (width, height): (u32, u32),
    tiles: &[(u32, u32, u32, u32)],
    (t_near, t_far): (f32, f32),
    (cs, stop): (&CullSettings, Option<&AtomicBool>),
) -> Vec<Vec<Work>> {
    let budget = AtomicUsize::new(cs.max_cells);
    let leaves = if t_near <= t_far {
        let all = Cell { x0: 0, y0: 0, w: width, h: height, ta: t_near, tb: t_far };
        subdivide(tape.clone(), cam, all, (cs, stop), &budget, 0)
    } else {
        Vec::new()
    };
    let mut per_tile: Vec<Vec<Work>> = vec![Vec::new(); tiles.len()];
    let tile = tiles.first().map_or(1, |t| t.2.max(t.3)).max(1);
    let cols = width.div_ceil(tile);
    for work in leaves {
        // the tiles this cell overlaps (tiles form a regular grid of side `tile`)
        let c = work.cell;
        for ty in c.y0 / tile..=(c.y0 + c.h - 1) / tile {
            for tx in c.x0 / tile..=(c.x0 + c.w - 1) / tile {
                let k = (ty * cols + tx) as usize;
                let Some(&(x0, y0, w, h)) = tiles.get(k) else { continue };
                let (lx0, ly0) = (c.x0.max(x0), c.y0.max(y0));
                let (lx1, ly1) = ((c.x0 + c.w).min(x0 + w), (c.y0 + c.h).min(y0 + h));
                if lx1 > lx0 && ly1 > ly0 {
                    let cell = Cell { x0: lx0, y0: ly0, w: lx1 - lx0, h: ly1 - ly0, ..c };
                    per_tile[k].push(Work { cell, ..work.clone() });
                }
            }
        }
    }
    for l in &mut per_tile {
        l.sort_by(|a, b| a.cell.ta.total_cmp(&b.cell.ta));
    }
    per_tile
}

/// The depth range over which rays of a tile can meet the field's bounding box:
/// `[0, max_distance]` cut to the box (a lower bound on entry, an upper bound on exit).
pub(crate) fn depth_range(
    cam: &CameraRays,
    tile: (u32, u32, u32, u32),
    bounds: &Aabb,
    max_distance: f32,
) -> (f32, f32) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The whole image's pass hands the tiles cells that may hold surface, and
    /// none once its render is cancelled (it checks at every cell: on a long
    /// tape it runs for seconds, and a cancelled render gives its slot back).
    #[test]
    fn the_culling_pass_stops_when_its_render_is_cancelled() {
        let scene = crate::scenes::by_name("blobs-1000").unwrap();
        let tape = Arc::new(scene.field.compile().unwrap());
        let (w, h, side) = (128, 128, 32);
        let cam = scene.camera.rays(w, h);
        let tiles: Vec<(u32, u32, u32, u32)> =
            (0..h / side).flat_map(|y| (0..w / side).map(move |x| (x * side, y * side, side, side))).collect();
        let cs = CullSettings {
            margin: 1e-3,
            short_tape: 64,
            min_px: 16,
            max_cells: 1 << 20,
            depth_ratio: 2.0,
            lazy_px: side * side,
        };
        let range = depth_range(&cam, (0, 0, w, h), &scene.field.bounds(), 100.0);
        let cells = |stop: &AtomicBool| tile_work(&tape, &cam, (w, h), &tiles, range, (&cs, Some(stop))).concat();
        assert!(!cells(&AtomicBool::new(false)).is_empty());
        assert!(cells(&AtomicBool::new(true)).is_empty());
    }
}

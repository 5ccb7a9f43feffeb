//! The field on a grid, and its iso-lines by marching squares.
//!
//! A figure's background is the field sampled on a regular grid over the view.
//! Iso-lines come from marching squares (saddles split by the cell's centre
//! value) with the segments chained into closed loops: the grid is padded, in
//! thought, with a ring of "far outside" samples, so every loop closes along
//! the view's border and the set `{f ≤ c}` is one even-odd path. Painting those
//! sets from the highest level down gives filled colour bands; stroking them
//! gives the iso-distance lines. Both stay vector graphics. Rejected: an
//! embedded raster image (blurry when zoomed, needs a PNG encoder in the
//! library, and cannot be checked element by element) and one `<rect>` per cell
//! (hundreds of kilobytes per figure, with stair-stepped band edges).

use crate::field2::{Field2, pruned_near};
use glam::Vec2;
use sdfray_field::{PointEval, Tape};
use std::collections::HashMap;
use std::ops::Range;

/// An axis-aligned rectangle in the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Rect {
    /// The rectangle spanned by two corners (in any order).
    pub fn new(a: Vec2, b: Vec2) -> Rect {
        Rect { min: a.min(b), max: a.max(b) }
    }

    /// Width and height.
    pub fn size(&self) -> Vec2 {
        self.max - self.min
    }

    /// The centre.
    pub fn center(&self) -> Vec2 {
        0.5 * (self.min + self.max)
    }

    /// Whether `p` lies inside (borders included).
    pub fn contains(&self, p: Vec2) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// Grown by `m` on every side.
    pub fn expand(&self, m: f32) -> Rect {
        Rect { min: self.min - Vec2::splat(m), max: self.max + Vec2::splat(m) }
    }

    /// The smallest rectangle holding this one and `p`.
    pub fn include(&self, p: Vec2) -> Rect {
        Rect { min: self.min.min(p), max: self.max.max(p) }
    }

    /// The same centre, grown along one axis to the aspect ratio `width / height`.
    pub fn fit_aspect(&self, aspect: f32) -> Rect {
        let s = self.size();
        let c = self.center();
        let half = if s.x / s.y < aspect { Vec2::new(s.y * aspect, s.y) } else { Vec2::new(s.x, s.x / aspect) } * 0.5;
        Rect { min: c - half, max: c + half }
    }

    /// Where the ray `o + t·d` (t ≥ 0) leaves the rectangle, if `o` is inside.
    pub fn exit(&self, o: Vec2, d: Vec2) -> Option<f32> {
        if !self.contains(o) {
            return None;
        }
        let mut t = f32::INFINITY;
        for i in 0..2 {
            if d[i] > 0.0 {
                t = t.min((self.max[i] - o[i]) / d[i]);
            } else if d[i] < 0.0 {
                t = t.min((self.min[i] - o[i]) / d[i]);
            }
        }
        t.is_finite().then_some(t)
    }
}

/// Field values on a regular grid of `nx × ny` samples covering a rectangle
/// (samples on its borders included).
#[derive(Clone, Debug, PartialEq)]
pub struct FieldGrid {
    rect: Rect,
    nx: usize,
    ny: usize,
    values: Vec<f32>,
}

/// Stands for "far outside" beyond the grid's border and for non-finite values.
const FAR: f32 = f32::MAX;

/// Samples along each side of the smallest block that
/// [`FieldGrid::sample_while`] prunes the tape to.
const BLOCK: usize = 16;

impl FieldGrid {
    /// Sample `field` at `nx × ny` points over `rect`, each from 2 to
    /// [`MAX_SIZE`](crate::MAX_SIZE) (a count outside is taken as the nearest).
    /// Non-finite values, and every sample of a rectangle that is not finite
    /// (its corners or its size), read as far outside.
    pub fn sample(field: &Field2, rect: Rect, nx: usize, ny: usize) -> FieldGrid {
        Self::sample_while(field, rect, nx, ny, &|| true).expect("never stopped")
    }

    /// As [`sample`](Self::sample), asking `go_on` between blocks of samples
    /// whether to continue (`None`: it said no), for a caller that may give up
    /// on a slow field (a server whose client left).
    ///
    /// A long tape is pruned to the grid's quarters, their quarters and so on
    /// down to blocks of 16 × 16 samples: each interval pass over a block's
    /// box keeps, of every `min` and `max`, the operands that can win there, so
    /// a union of thousands of shapes costs each block the few near it, with
    /// the same values (the pruned tape equals the tape everywhere in the box).
    /// Rejected: one tape for the whole grid, whose cost grows with the scene
    /// whatever the view shows; and one pass per block from the whole tape,
    /// which costs a long tape's length per block.
    pub fn sample_while(
        field: &Field2,
        rect: Rect,
        nx: usize,
        ny: usize,
        go_on: &dyn Fn() -> bool,
    ) -> Option<FieldGrid> {
        let most = crate::MAX_SIZE as usize;
        let (nx, ny) = (nx.clamp(2, most), ny.clamp(2, most));
        let mut grid = FieldGrid { rect, nx, ny, values: vec![FAR; nx * ny] };
        // (a rectangle whose corners or size are not finite has no finite sample
        // point: far outside everywhere, without evaluating the field at each)
        if !(rect.min.is_finite() && rect.max.is_finite() && rect.size().is_finite()) {
            return Some(grid);
        }
        grid.fill(field.tape(), (0..nx, 0..ny), go_on).then_some(grid)
    }

    /// Sample the block `is × js` with `tape`, pruned to it first when long, and
    /// split into quarters while wider than a [`BLOCK`]; `false` once `go_on`
    /// says stop.
    fn fill(&mut self, tape: &Tape, (is, js): (Range<usize>, Range<usize>), go_on: &dyn Fn() -> bool) -> bool {
        if !go_on() {
            return false;
        }
        // the tape pruned to the box of the block's sample points (the points
        // grow with i and j, so its corners bound them)
        let pruned = pruned_near(tape, self.point(is.start, js.start), self.point(is.end - 1, js.end - 1));
        let tape = pruned.as_ref().unwrap_or(tape);
        if is.len() > BLOCK || js.len() > BLOCK {
            // split each long side in two, and go on into each part
            let halves = |r: Range<usize>| {
                let mid = if r.len() > BLOCK { r.start + r.len() / 2 } else { r.end };
                [r.start..mid, mid..r.end]
            };
            for j in halves(js.clone()) {
                for i in halves(is.clone()) {
                    if !i.is_empty() && !j.is_empty() && !self.fill(tape, (i, j.clone()), go_on) {
                        return false;
                    }
                }
            }
            return true;
        }
        let mut eval = PointEval::new(tape);
        for j in js {
            for i in is.clone() {
                let v = eval.eval(self.point(i, j).extend(0.0));
                self.values[j * self.nx + i] = if v.is_finite() { v } else { FAR };
            }
        }
        true
    }

    fn grid_point(rect: &Rect, nx: usize, ny: usize, i: usize, j: usize) -> Vec2 {
        let s = rect.size();
        rect.min + Vec2::new(s.x * i as f32 / (nx - 1) as f32, s.y * j as f32 / (ny - 1) as f32)
    }

    /// The rectangle covered.
    pub fn rect(&self) -> Rect {
        self.rect
    }

    /// Samples along x and y.
    pub fn dims(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// The sample point `(i, j)` (`j` grows with y).
    pub fn point(&self, i: usize, j: usize) -> Vec2 {
        Self::grid_point(&self.rect, self.nx, self.ny, i, j)
    }

    /// The value at sample `(i, j)`.
    pub fn value(&self, i: usize, j: usize) -> f32 {
        self.values[j * self.nx + i]
    }

    /// The smallest and largest finite values.
    pub fn range(&self) -> (f32, f32) {
        self.values
            .iter()
            .filter(|v| **v != FAR)
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)))
    }

    /// The value at padded index `(i, j)`, where index 0 and `n + 1` are the
    /// imagined far-outside ring.
    fn padded(&self, i: usize, j: usize) -> f32 {
        if i == 0 || j == 0 || i > self.nx || j > self.ny { FAR } else { self.value(i - 1, j - 1) }
    }

    /// The iso-line `f = level` as closed loops of points (in the plane). Loops
    /// that leave the grid close along its border, so the loops together bound
    /// `{f ≤ level}` under the even-odd rule.
    pub fn contour(&self, level: f32) -> Vec<Vec<Vec2>> {
        self.loops(level).into_iter().map(|l| l.into_iter().map(|(p, _)| p).collect()).collect()
    }

    /// The iso-line `f = level` as polylines, without the pieces that only close
    /// loops along the border (for stroking). A closed line repeats its first point.
    pub fn iso_lines(&self, level: f32) -> Vec<Vec<Vec2>> {
        let mut lines = Vec::new();
        for ring in self.loops(level) {
            let n = ring.len();
            // a segment i → i+1 lies on the border when both its ends do
            let on_border = |i: usize| ring[i].1 && ring[(i + 1) % n].1;
            let Some(cut) = (0..n).find(|&i| on_border(i)) else {
                let mut closed: Vec<Vec2> = ring.iter().map(|(p, _)| *p).collect();
                closed.push(ring[0].0);
                lines.push(closed);
                continue;
            };
            // walk once around from just after a border segment, splitting at each one
            let mut cur: Vec<Vec2> = Vec::new();
            for k in 1..=n {
                let i = (cut + k) % n;
                cur.push(ring[i].0);
                if on_border(i) {
                    if cur.len() >= 2 {
                        lines.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                }
            }
            if cur.len() >= 2 {
                lines.push(cur);
            }
        }
        lines
    }

    /// The loops at `level`, each point flagged when it lies on the grid border
    /// next to the imagined far-outside ring.
    fn loops(&self, level: f32) -> Vec<Vec<(Vec2, bool)>> {
        let below = |v: f32| v < level;
        // an edge key: (horizontal 0 / vertical 1, i, j) in padded indices
        let key = |k: u64, i: usize, j: usize| (k << 62) | ((i as u64) << 31) | j as u64;
        // step 1: one or two segments per cell, between crossed edges
        let mut segments: Vec<(u64, u64)> = Vec::new();
        let mut points: HashMap<u64, (Vec2, bool)> = HashMap::new();
        for j in 0..=self.ny {
            for i in 0..=self.nx {
                let c = [self.padded(i, j), self.padded(i + 1, j), self.padded(i + 1, j + 1), self.padded(i, j + 1)];
                let case = (0..4).fold(0u8, |m, k| m | (u8::from(below(c[k])) << k));
                if case == 0 || case == 15 {
                    continue;
                }
                // the cell's edges: bottom, right, top, left, as (key, corner a, corner b)
                let edges = [
                    (key(0, i, j), (i, j), (i + 1, j)),
                    (key(1, i + 1, j), (i + 1, j), (i + 1, j + 1)),
                    (key(0, i, j + 1), (i, j + 1), (i + 1, j + 1)),
                    (key(1, i, j), (i, j), (i, j + 1)),
                ];
                let crossed: Vec<usize> = [(0, 1), (1, 2), (3, 2), (0, 3)]
                    .iter()
                    .enumerate()
                    .filter(|(_, (a, b))| below(c[*a]) != below(c[*b]))
                    .map(|(e, _)| e)
                    .collect();
                for &e in &crossed {
                    let (k, a, b) = edges[e];
                    points.entry(k).or_insert_with(|| self.crossing(level, a, b));
                }
                if crossed.len() == 2 {
                    segments.push((edges[crossed[0]].0, edges[crossed[1]].0));
                } else {
                    // a saddle: the centre value decides which corners connect
                    let centre = c.iter().map(|&v| v as f64).sum::<f64>() / 4.0;
                    let pairs =
                        if (case == 5) == (centre < level as f64) { [(0, 1), (2, 3)] } else { [(0, 3), (1, 2)] };
                    for (a, b) in pairs {
                        segments.push((edges[a].0, edges[b].0));
                    }
                }
            }
        }
        // step 2: chain segments into loops (every crossed edge joins two segments)
        let mut at: HashMap<u64, Vec<usize>> = HashMap::new();
        for (s, &(a, b)) in segments.iter().enumerate() {
            at.entry(a).or_default().push(s);
            at.entry(b).or_default().push(s);
        }
        let mut used = vec![false; segments.len()];
        let mut loops = Vec::new();
        for first in 0..segments.len() {
            if used[first] {
                continue;
            }
            used[first] = true;
            let (start, mut cur) = segments[first];
            let mut ring = vec![points[&start]];
            while cur != start {
                ring.push(points[&cur]);
                let Some(&next) = at[&cur].iter().find(|&&s| !used[s]) else { break };
                used[next] = true;
                let (a, b) = segments[next];
                cur = if a == cur { b } else { a };
            }
            loops.push(ring);
        }
        loops
    }

    /// The crossing of `level` on the edge between padded samples `a` and `b`:
    /// linear interpolation, or the real sample itself where the other one is
    /// the far-outside ring (so that loops close exactly on the border); and
    /// whether the point lies on the border.
    fn crossing(&self, level: f32, a: (usize, usize), b: (usize, usize)) -> (Vec2, bool) {
        let (va, vb) = (self.padded(a.0, a.1), self.padded(b.0, b.1));
        // padded index n is real index n − 1 (only called on real samples)
        let real = |p: (usize, usize)| self.point(p.0 - 1, p.1 - 1);
        if va == FAR {
            return (real(b), true);
        }
        if vb == FAR {
            return (real(a), true);
        }
        let t = ((level - va) / (vb - va)).clamp(0.0, 1.0);
        // an edge along the grid's border line is part of the border too
        let along = |k: fn(&(usize, usize)) -> usize, n: usize| k(&a) == k(&b) && (k(&a) == 1 || k(&a) == n);
        let border = along(|p| p.0, self.nx) || along(|p| p.1, self.ny);
        (real(a).lerp(real(b), t), border)
    }
}

/// Douglas–Peucker simplification of a closed loop: drop points within `tol`
/// of the chord between the points kept. Keeps at least 3 points.
pub fn simplify_loop(ring: &[Vec2], tol: f32) -> Vec<Vec2> {
    if ring.len() <= 4 {
        return ring.to_vec();
    }
    // split the loop at its first point and the point farthest from it
    let far = (1..ring.len())
        .max_by(|&a, &b| ring[a].distance_squared(ring[0]).total_cmp(&ring[b].distance_squared(ring[0])));
    let far = far.unwrap_or(ring.len() / 2);
    let mut keep = vec![false; ring.len() + 1];
    keep[0] = true;
    keep[far] = true;
    keep[ring.len()] = true;
    refine(|i| ring[i % ring.len()], &mut keep, vec![(0, far), (far, ring.len())], tol);
    // (a tolerance as wide as the loop, or NaN, keeps only the two ends: a loop
    // needs a third, the point farthest from their chord)
    if keep[..ring.len()].iter().filter(|&&k| k).count() < 3 {
        let off = |i: usize| seg_distance(ring[i], ring[0], ring[far]);
        if let Some(i) = (1..ring.len()).filter(|&i| i != far).max_by(|&a, &b| off(a).total_cmp(&off(b))) {
            keep[i] = true;
        }
    }
    (0..ring.len()).filter(|&i| keep[i]).map(|i| ring[i]).collect()
}

/// The Douglas–Peucker refinement shared by open lines and loops: split each span
/// `(a, b)` at its point farthest from the chord while that is more than `tol`
/// away, marking the split points in `keep`.
pub(crate) fn refine(pt: impl Fn(usize) -> Vec2, keep: &mut [bool], mut stack: Vec<(usize, usize)>, tol: f32) {
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (pa, pb) = (pt(a), pt(b));
        let (mut worst, mut at) = (0.0f32, a);
        for i in a + 1..b {
            let d = seg_distance(pt(i), pa, pb);
            if d > worst {
                worst = d;
                at = i;
            }
        }
        if worst > tol {
            keep[at] = true;
            stack.push((a, at));
            stack.push((at, b));
        }
    }
}

fn seg_distance(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let ab = b - a;
    let h = if ab.length_squared() > 0.0 { ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + ab * h)
}

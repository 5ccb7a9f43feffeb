//! Ray bundles: interval culling and tape pruning for secondary rays.
//!
//! Shadow and reflection rays leave the cells the primary rays were culled
//! in, so a tile's secondary rays are bounded on their own. The bundle's range
//! is cut into segments that grow geometrically (`[0, s0]`, `[s0, 4·s0]`, …),
//! and the interval evaluator
//! finds the clear tail: the segments from which on the field provably cannot
//! change any ray's result (no shadow ray can darken, no reflection ray can
//! hit). Rays then march only up to that point, all in one packet, part by part
//! with tapes pruned for each (below). The search runs from the far
//! end as a binary tree, each node bounded with its parent's pruned tape, so it
//! costs a few interval passes, not one per segment; then the last segment that
//! is not clear is halved twice, to find where in it the tail starts.
//!
//! For a long tape (a scene of many shapes) a pass of the whole tape costs far
//! more than a pruned one, so the search's nodes are pruned below their caps as
//! the segments are (below, and [`BundleSettings::below`] for when that is
//! sound): the nodes out past every shape keep a few instructions, and their
//! halves cost next to nothing. A node found clear builds no tape (none reads
//! it). The root is not bounded, as for a short tape: its box spans the whole
//! range (for a sun, out to the range limit) and prunes nothing. Each segment's
//! own pass then starts from the tape of the smallest node searched that holds
//! it, and segments that no node holds get one node of their own. Measured with
//! callgrind (shaded, 256×256, one thread): `blobs-10000` 15.5 → 10.1 G
//! instructions, `blobs-1000` 2.42 → 2.08 G, `blobs-100` 360 → 337 M; a shorter
//! tape (the showcase's) is searched as before, bit for bit.
//!
//! Before the clear tail, shadow and reflection rays need the field only below a
//! cap: a reflection ray asks only whether a surface lies within ε, a shadow ray
//! also how close it passes relative to how far it has come. So every segment
//! is pruned with [`IntervalEval::eval_below`], which also drops the shapes that
//! stay above the cap there: the floor a shadow ray rises from, the spheres it
//! passes far from. Runs of segments with the same tape march as one part, and
//! no step leaves a part whose tape dropped a shape for the cap (the shape is
//! known to be far only inside the part's box), unless it is the last part (the
//! clear tail follows). Without the floor, a ray that left it no longer
//! crawls away from it in steps that grow by a constant factor.
//!
//! Exact where it matters: the pruned tape gives the field's own value at every
//! sample below the cap, so no step passes through a surface, and a value above
//! the cap could change no result. The samples past a dropped shape move (the
//! steps are longer), so a soft shadow is sampled elsewhere, a hit lands
//! elsewhere within ε, and a ray grazing a surface within ε may come out
//! otherwise: on the standard scenes at 256×256, against the exact march of
//! the same primary hits, under 0.1% of pixels move by more than 2 levels of
//! 255 and none by more than 15 (tested on every standard
//! scene within 4/255 of linear colour; a grazing reflection in the `mirrors`
//! example moves a few pixels by up to 65). Past the stop nothing a ray could
//! see changes its result.
//!
//! The same passes also find clear segments before the stop (next to the floor
//! a ray leaves, once the floor drops for the cap; between one shape a ray
//! passes and the next): a run of them is a clear part, which the rays jump
//! instead of marching. A jump moves the later samples as the caps do, and
//! takes no step of the ray's budget (callgrind, one thread, shaded showcase:
//! 1.1% fewer instructions at 256×256, 1.9% at 512×512). Not for fixed steps,
//! whose hits it would move off their grid ([`BundleSettings::jump`]).
//!
//! Rejected, measured: marching each segment with its own pruned tape, without
//! caps (the packets split into many narrow ones, and the per-round cost of a
//! narrow packet ate what the shorter tapes saved; with caps, a part is a run of
//! segments whose tape is the same), a world-space octree of pruned
//! tapes (one packet's lanes would need different tapes), and smaller bundles
//! (a tile's shadow rays in groups of 256 or 128: fewer samples, but the extra
//! interval passes cost more: callgrind, shaded showcase at 512×512, 12% and
//! 29% more instructions). For long tapes, also rejected: skipping every node
//! whose box holds the scene's bounds, which must hold a surface (a tile's
//! bundle seldom holds all of them: on the blobs it never did).

use crate::pruned;
use glam::Vec3;
use sdfray_field::{Aabb, Choice, Interval, IntervalEval, Tape};
use sdfray_march::{End, Pause};
use std::sync::Arc;

/// Where a bundle's rays may stop, and the tape to march them with until then.
#[derive(Clone, Debug)]
pub(crate) struct Cut {
    /// The range before the clear tail in consecutive parts (empty when the whole
    /// range is clear).
    pub parts: Vec<Part>,
}

/// One stretch of a bundle's range and the tape to march it with.
#[derive(Clone, Debug)]
pub(crate) struct Part {
    /// Where the part ends, as a fraction of every ray's range.
    pub end: f32,
    /// A tape exact over the part's box below the caller's cap
    /// ([`BundleSettings::below`]); `None` for a clear part, where no sample can
    /// change any ray's result: the rays jump to its end.
    pub tape: Option<Arc<Tape>>,
    /// Whether no step may cross `end`: the tape dropped shapes for the cap that are known to
    /// be far only inside the part's box, so a step past it could skip them.
    pub clamp: bool,
}

impl Part {
    /// Whether a march's last step in the part may cross its end.
    pub fn step_end(&self) -> End {
        if self.clamp { End::Clamp } else { End::Overshoot }
    }

    /// Where a shadow march through the part pauses.
    pub fn pause(&self) -> Pause {
        Pause { at: self.end, end: self.step_end() }
    }
}

impl Cut {
    /// Where the clear tail starts, as a fraction of every ray's range (1: no
    /// clear tail; 0: nothing to march).
    #[cfg(test)]
    fn stop(&self) -> f32 {
        self.parts.last().map_or(0.0, |p| p.end)
    }
}

/// How a bundle is cut.
#[derive(Clone, Copy)]
pub(crate) struct BundleSettings<'a> {
    /// Length of the first segment along the longest ray.
    pub first: f32,
    /// The cap for a segment whose rays end by `tb`: the marches need the field's
    /// values only below it (`+∞`: everywhere). Each segment before the clear tail
    /// is pruned with [`IntervalEval::eval_below`], which also drops the shapes
    /// that stay above the cap there; runs of segments with the same tape march as
    /// one part, whose steps stop at its end if it dropped one.
    ///
    /// For a long tape the search for the clear tail prunes its nodes below their
    /// caps too, so the far end's nodes keep only the shapes near them. That is
    /// sound where `below` agrees with the caller's `clear`: `below` does not
    /// decrease with `tb`, `clear` does not get stricter as `lo` grows or as `tb`
    /// shrinks, and `clear(below(tb), tb)` holds (a tape exact below the cap
    /// then proves what the whole tape proves). `cut` checks the last at every
    /// segment end and the first there too, and caps no search node where they fail.
    pub below: &'a dyn Fn(f32) -> f32,
    /// Whether the rays may jump the clear stretches before the clear tail (not
    /// for fixed steps: their samples lie on a grid and every step counts toward
    /// the budget; a jump would move their hits by up to a step).
    pub jump: bool,
}

/// The most segments in one bundle (the last one takes the rest of the range;
/// with the usual first lengths, 4^40 of them reach past any `max_distance`, and
/// with tiny ones the last segment is merely long).
const MAX_SEGMENTS: usize = 40;

/// Each segment ends this many times farther than the one before. Longer
/// segments mean fewer interval passes per bundle but looser boxes (measured
/// with callgrind, 256×256, one thread, shaded: growth 2, 3, 4 and 8 took
/// 544, 538, 534 and 544 M instructions on the showcase and 2925, 2582, 2433
/// and 2548 M on `blobs-1000`; by the clock, 512×512 on one thread, four runs
/// of each alternated, growth 2 against 4: the showcase 147–188 against 146–151
/// ms, `blobs-1000` 552–609 against 431–440 ms). With the capped search of long
/// tapes (session 13, callgrind as above, shaded): growth 2 for long tapes only
/// took 4% fewer instructions on the sunlit `blobs-1000` and `blobs-10000` but
/// 11% more with point lights and mirrors, 8 more on all three: kept at 4.
const GROWTH: f32 = 4.0;

/// How many times the last segment before the clear tail is halved to find
/// where the tail really starts (then the rays stop sooner, and the part before
/// it has a smaller box). For tapes shorter than [`PRUNE_SEARCH`] only: each
/// halving is an interval pass with the search's root, which for a long tape
/// costs more than the samples it saves (callgrind, shaded, 256×256, one
/// thread: the showcase 515 → 509 M with two, 509 M with three, `twist` 285 →
/// 275 M; `blobs-1000` 2342 → 2427 M had it been used there).
const TAIL_BISECTIONS: usize = 2;

/// Rays of a bundle: `origin + t·dir` for `t` in `[0, t_max]` (finite).
pub(crate) struct Rays<'a> {
    pub origins: &'a [Vec3],
    pub dirs: &'a [Vec3],
    pub t_max: &'a [f32],
}

/// Find the bundle's clear tail, and cut the range before it into parts with
/// `tape` pruned for each (below the cap `bs.below`); `clear(lo, tb)` says whether a field bounded below by `lo` over a segment
/// whose rays end by `tb` can change no ray's result there. `None` when the
/// rays give no finite box or a ray's range is not finite (march them whole
/// with `tape`).
///
/// Ray `i` at fraction `s` of its range is `(1 − s)·o_i + s·e_i`, with `e_i` its
/// end point, so at every `s` the bundle lies in `(1 − s)·O + s·E` for the boxes
/// `O` of the origins and `E` of the ends, and a segment `[sa, sb]` in the hull of
/// that box at both ends: one pass over the rays, then constant work per segment.
/// Rays toward a point light all end near it, so their segments shrink there.
pub(crate) fn cut(
    tape: &Arc<Tape>,
    rays: &Rays<'_>,
    bs: &BundleSettings,
    clear: &dyn Fn(f32, f32) -> bool,
) -> Option<Cut> {
    // the boxes of the origins and of the end points
    let (mut o_lo, mut o_hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
    let (mut e_lo, mut e_hi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
    let mut t_end = 0.0f32;
    for ((o, d), &tm) in rays.origins.iter().zip(rays.dirs).zip(rays.t_max) {
        if !tm.is_finite() {
            return None;
        }
        let e = *o + *d * tm.max(0.0);
        (o_lo, o_hi) = (o_lo.min(*o), o_hi.max(*o));
        (e_lo, e_hi) = (e_lo.min(e), e_hi.max(e));
        t_end = t_end.max(tm);
    }
    if rays.origins.is_empty()
        || !(t_end > 0.0 && t_end.is_finite() && bs.first > 0.0)
        || !(o_lo.is_finite() && o_hi.is_finite() && e_lo.is_finite() && e_hi.is_finite())
    {
        return None;
    }
    // segment ends as fractions: the first length, growing, the last one up to the end
    let mut ends = vec![0.0f32];
    let mut t = bs.first;
    while ends.len() < MAX_SEGMENTS && t < t_end {
        ends.push(t / t_end);
        t *= GROWTH;
    }
    ends.push(1.0);
    // the samples are computed in f32 as o + d·t: a relative margin covers their rounding
    let scale = o_lo.abs().max(o_hi.abs()).max(e_lo.abs()).max(e_hi.abs()).max_element();
    let grow = Vec3::splat(1e-5 * (1.0 + scale));
    let at = |s: f32| (o_lo * (1.0 - s) + e_lo * s, o_hi * (1.0 - s) + e_hi * s);
    // the box of every ray between the fractions `a` and `b` of its range
    let seg_box = |a: f32, b: f32| {
        let ((a_lo, a_hi), (b_lo, b_hi)) = (at(a), at(b));
        Aabb::new(a_lo.min(b_lo) - grow, a_hi.max(b_hi) + grow)
    };
    let boxes: Vec<Aabb> = ends.windows(2).map(|w| seg_box(w[0], w[1])).collect();
    let tb: Vec<f32> = ends.iter().map(|s| s * t_end).collect();
    // a long tape's search nodes are pruned below their caps too, where the caller's
    // cap and test agree as `below` promises (checked: a test that disagrees gets no caps)
    let long = tape.len() >= PRUNE_SEARCH;
    let agree = long
        && tb[1..].iter().all(|&t| clear((bs.below)(t), t))
        && tb[1..].windows(2).all(|w| (bs.below)(w[0]) <= (bs.below)(w[1]));
    let below = agree.then_some(bs.below);
    let search = Search { ends: &tb, boxes: &boxes, clear, below };
    let mut nodes = Vec::new();
    // the last segment that is not clear, searched from the far end (skipping the
    // root: it holds the origins, next to surfaces, and is seldom clear; and for a
    // long range it prunes nothing)
    let n = boxes.len();
    let (root, last) = if n == 1 {
        search.last_unclear(&mut nodes, tape, false, 0, n)
    } else {
        let right = search.last_unclear(&mut nodes, tape, false, n / 2, n).1;
        (tape.clone(), right.or_else(|| search.last_unclear(&mut nodes, tape, false, 0, n / 2).1))
    };
    // (the root is pruned, and below its cap, only as the one node)
    let root_cap = if n == 1 { below.map_or(f32::INFINITY, |b| b(tb[n])) } else { f32::INFINITY };
    let Some(last) = last else {
        return Some(Cut { parts: Vec::new() });
    };
    // the clear tail may start inside the last segment that is not clear: bisect
    // it (the part after `b` is clear; `a` is where it may not be)
    let (mut ends, mut boxes, mut tb) = (ends, boxes, tb);
    let (mut a, mut b) = (ends[last], ends[last + 1]);
    // (with caps: a root pruned below its cap proves only what that cap allows, and
    // a new end is checked as the segment ends were, for the last segment's start
    // and jump test there)
    let sound = |t: f32, end: f32| {
        below.is_none_or(|bf| clear(root_cap, t) && clear(bf(end), end) && bf(end) <= bf(tb[last + 1]))
    };
    for _ in 0..if root.len() < PRUNE_SEARCH { TAIL_BISECTIONS } else { 0 } {
        let mid = 0.5 * (a + b);
        let (lo, _) = bound(&root, &seg_box(mid, b), false, f32::INFINITY);
        if !lo.is_nan() && clear(lo, b * t_end) && sound(b * t_end, mid * t_end) {
            b = mid;
        } else {
            a = mid;
        }
    }
    if b < ends[last + 1] {
        ends[last + 1] = b;
        tb[last + 1] = b * t_end;
        boxes[last] = seg_box(ends[last], b);
    }
    // each segment's pass starts from the tape of the smallest node searched that
    // holds it (a node's box is far smaller than the whole range, which for a sun's
    // rays reaches out to the range limit)
    let mut starts: Vec<Start> = (0..=last)
        .map(|k| {
            let node = nodes.iter().filter(|nd| nd.i <= k && k < nd.j).min_by_key(|nd| nd.j - nd.i);
            node.map_or_else(
                || Start { tape: tape.clone(), capped: false, end: n },
                |nd| Start { tape: nd.tape.clone(), capped: nd.capped, end: nd.j },
            )
        })
        .collect();
    // the segments that only the whole tape holds (the search went by them inside
    // a node it could not prune) start from one node of their own
    let whole: Vec<usize> = (0..=last).filter(|&k| Arc::ptr_eq(&starts[k].tape, tape)).collect();
    if let (true, Some(&i), Some(&j)) = (long, whole.first(), whole.last()) {
        let cap = below.map_or(f32::INFINITY, |b| b(tb[j + 1]));
        let (_, pruned, capped) = prune_to(tape, &union(&boxes[i..=j]), cap);
        for &k in &whole {
            starts[k] = Start { tape: pruned.clone(), capped, end: j + 1 };
        }
    }
    let jump = bs.jump.then_some(clear);
    Some(Cut { parts: capped_parts(&starts, &boxes[..=last], (&ends, &tb), bs.below, jump) })
}

/// The segments of a bundle and the caller's clear test.
struct Search<'a> {
    ends: &'a [f32],
    boxes: &'a [Aabb],
    clear: &'a dyn Fn(f32, f32) -> bool,
    /// The caller's cap, where it agrees with `clear` (see [`BundleSettings::below`]).
    below: Option<&'a dyn Fn(f32) -> f32>,
}

/// A node of the search that was not clear: segments `i..j` and the tape pruned
/// over their box (below the cap of `j`).
struct Node {
    i: usize,
    j: usize,
    tape: Arc<Tape>,
    /// Whether a cap dropped a shape from the tape, here or in a node above (such a
    /// shape is known to be far only inside the node's box).
    capped: bool,
}

/// Where a segment's interval pass starts: a tape exact over its box below its cap.
struct Start {
    tape: Arc<Tape>,
    /// As [`Node::capped`].
    capped: bool,
    /// The segment after the last one that the tape's box holds.
    end: usize,
}

impl Search<'_> {
    /// Over segments `i..j`, bounded with `tape` (`capped`: as [`Node::capped`]):
    /// the node's pruned tape and the last segment that is not clear, if any (the
    /// right half is searched first, and the left only if the right is all clear).
    /// The nodes that are not clear are added to `nodes`.
    fn last_unclear(
        &self,
        nodes: &mut Vec<Node>,
        tape: &Arc<Tape>,
        capped: bool,
        i: usize,
        j: usize,
    ) -> (Arc<Tape>, Option<usize>) {
        let bx = union(&self.boxes[i..j]);
        // (below the node's cap: what its segments' tests and marches need)
        let prune = tape.len() >= PRUNE_SEARCH;
        let cap = self.below.filter(|_| prune).map_or(f32::INFINITY, |b| b(self.ends[j]));
        let mut ev = IntervalEval::new(tape);
        let lo = eval_box(&mut ev, &bx, cap);
        if !lo.is_nan() && (self.clear)(lo, self.ends[j]) {
            // (a clear node's tape is never used)
            return (tape.clone(), None);
        }
        let pruned = if prune { pruned_by(tape, &ev) } else { tape.clone() };
        let capped = capped || ev.capped();
        nodes.push(Node { i, j, tape: pruned.clone(), capped });
        if j - i == 1 {
            return (pruned, Some(i));
        }
        let mid = (i + j) / 2;
        if let (_, Some(k)) = self.last_unclear(nodes, &pruned, capped, mid, j) {
            return (pruned, Some(k));
        }
        let (_, k) = self.last_unclear(nodes, &pruned, capped, i, mid);
        (pruned, k)
    }
}

/// The segments `boxes` (ending at fractions `ends[1..]`, rays by `tb[1..]`), each
/// pruned below its cap from its start; a run of segments with the same tape is one
/// part, which is clamped if its tape dropped a shape for the cap, unless it is the
/// last (past it lies the clear tail, where nothing is hit and a dropped shape
/// changes nothing). With `jump`, a run of segments that it passes is a clear part:
/// nothing there can change a result, so the rays jump over it.
fn capped_parts(
    starts: &[Start],
    boxes: &[Aabb],
    (ends, tb): (&[f32], &[f32]),
    below: &dyn Fn(f32) -> f32,
    jump: Option<&dyn Fn(f32, f32) -> bool>,
) -> Vec<Part> {
    let mut parts: Vec<Part> = Vec::new();
    // the start and choices of the last marched segment, and its tape
    let mut last: Option<(&Arc<Tape>, Vec<Choice>, Arc<Tape>)> = None;
    for (j, (bx, start)) in boxes.iter().zip(starts).enumerate() {
        let mut ev = IntervalEval::new(&start.tape);
        let lo = eval_box(&mut ev, bx, below(tb[j + 1]));
        // a clear segment, jumped over (the bound is the start's: the cap changes
        // only the choices)
        if let Some(clear) = jump
            && !lo.is_nan()
            && clear(lo, tb[j + 1])
        {
            match parts.last_mut() {
                Some(p) if p.tape.is_none() => p.end = ends[j + 1],
                _ => parts.push(Part { end: ends[j + 1], tape: None, clamp: false }),
            }
            continue;
        }
        // (a tape exact over its box lets steps leave it; one whose start dropped a
        // shape for a cap, only while its start's box holds the rest up to the tail)
        let clamp = ev.capped() || (start.capped && start.end < boxes.len());
        let tape = match &last {
            // the same start and choices as the last marched segment: the same tape
            // (and, right after it, the same part)
            Some((s, choices, t)) if Arc::ptr_eq(s, &start.tape) && choices == ev.choices() => {
                if let Some(p) = parts.last_mut()
                    && p.tape.is_some()
                {
                    (p.end, p.clamp) = (ends[j + 1], p.clamp | clamp);
                    continue;
                }
                t.clone()
            }
            _ => {
                let t = pruned_by(&start.tape, &ev);
                last = Some((&start.tape, ev.choices().to_vec(), t.clone()));
                t
            }
        };
        // choices that differ only where the tape was cut anyway give the same ops
        match parts.last_mut() {
            Some(p) if p.tape.as_ref().is_some_and(|t| t.ssa() == tape.ssa()) => {
                (p.end, p.clamp) = (ends[j + 1], p.clamp | clamp)
            }
            _ => parts.push(Part { end: ends[j + 1], tape: Some(tape), clamp }),
        }
    }
    // a clear run at the end belongs to the clear tail; past the last part lies the
    // clear tail: nothing there to step through
    while parts.last().is_some_and(|p| p.tape.is_none()) {
        parts.pop();
    }
    if let Some(p) = parts.last_mut() {
        p.clamp = false;
    }
    parts
}

/// The union of boxes (at least one).
fn union(boxes: &[Aabb]) -> Aabb {
    boxes[1..].iter().fold(boxes[0], |a, b| a.union(b))
}

/// Tapes at least this long are pruned at every node of the search (shorter
/// ones only once, for the prefix: pruning costs about as much as the interval
/// pass, and the search visits several nodes).
pub(crate) const PRUNE_SEARCH: usize = 512;

/// A lower bound of `tape` over `bx`, and (if `prune`) the tape pruned to the box,
/// exact below `cap` (`+∞`: everywhere; see [`IntervalEval::eval_below`]).
pub(crate) fn bound(tape: &Arc<Tape>, bx: &Aabb, prune: bool, cap: f32) -> (f32, Arc<Tape>) {
    let mut ev = IntervalEval::new(tape);
    let lo = eval_box(&mut ev, bx, cap);
    (lo, if prune { pruned_by(tape, &ev) } else { tape.clone() })
}

/// A lower bound of `tape` over `bx`, the tape pruned to the box below `cap`, and
/// whether the cap dropped a shape ([`IntervalEval::capped`]).
fn prune_to(tape: &Arc<Tape>, bx: &Aabb, cap: f32) -> (f32, Arc<Tape>, bool) {
    let mut ev = IntervalEval::new(tape);
    let lo = eval_box(&mut ev, bx, cap);
    (lo, pruned_by(tape, &ev), ev.capped())
}

/// The lower bound of `ev`'s tape over `bx`, exact below `cap`.
fn eval_box(ev: &mut IntervalEval<'_>, bx: &Aabb, cap: f32) -> f32 {
    #[cfg(test)]
    tests::WORK.with(|w| w.set(w.get() + ev.choices().len()));
    let iv = ev.eval_below(
        Interval::new(bx.min.x, bx.max.x),
        Interval::new(bx.min.y, bx.max.y),
        Interval::new(bx.min.z, bx.max.z),
        cap,
    );
    iv.lo
}

/// `tape` simplified with the choices of `ev`'s last pass over it (itself where
/// every choice is both).
fn pruned_by(tape: &Arc<Tape>, ev: &IntervalEval<'_>) -> Arc<Tape> {
    if ev.choices().iter().any(|c| *c != Choice::Both) { pruned::simplified(tape, ev.choices()) } else { tape.clone() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;
    use sdfray_field::{BatchEval, OpCode, Sdf, plane, sphere};
    use std::cell::Cell;

    thread_local! {
        /// Instructions run by this thread's interval passes (each test runs on a thread of its own).
        pub(super) static WORK: Cell<usize> = const { Cell::new(0) };
    }

    fn spheres() -> Arc<Tape> {
        // three spheres in a row and a far one: a bundle near the first sees one
        let mut f = sphere(0.5);
        for x in [3.0, 6.0, 40.0] {
            f = f.union(&sphere(0.5).translate(Vec3::new(x, 0.0, 0.0)));
        }
        Arc::new(f.compile().unwrap())
    }

    /// Seeded rays from beside the first sphere, along +x or away from the row.
    fn fan(n: usize, dir: Vec3) -> (Vec<Vec3>, Vec<Vec3>, Vec<f32>) {
        let mut rnd = crate::seeded::uniform(0x9e37_79b9);
        let origins = (0..n).map(|_| Vec3::new(-1.0 + 0.2 * rnd(), 0.2 * rnd() - 0.1, 0.8)).collect();
        let dirs = (0..n).map(|_| (dir + Vec3::new(0.0, 0.05 * rnd(), -0.02 * rnd())).normalize()).collect();
        let t_max = (0..n).map(|_| 2.0 + 18.0 * rnd()).collect();
        (origins, dirs, t_max)
    }

    #[test]
    fn rays_leaving_the_scene_stop_early_with_a_short_tape() {
        let tape = spheres();
        // away from the row (toward −x, +z): the rays start about 0.6 from the first
        // sphere, so a test asking for 0.8 is clear only once they are past it
        let (o, d, t) = fan(64, Vec3::new(-1.0, 0.0, 1.0));
        let rays = Rays { origins: &o, dirs: &d, t_max: &t };
        let c =
            cut(&tape, &rays, &BundleSettings { first: 0.1, below: &|_| f32::INFINITY, jump: true }, &|lo, _| lo > 0.8)
                .unwrap();
        assert!(c.stop() > 0.0 && c.stop() < 0.5, "stop {}", c.stop());
        let shortest = c.parts.iter().filter_map(|p| p.tape.as_ref().map(|t| t.len())).min().unwrap();
        assert!(shortest < tape.len(), "not pruned: {shortest} of {}", tape.len());
        // along the row, every sphere is ahead: no clear tail before the last one
        let (o, d, t) = fan(64, Vec3::X);
        let rays = Rays { origins: &o, dirs: &d, t_max: &t };
        let c =
            cut(&tape, &rays, &BundleSettings { first: 0.1, below: &|_| f32::INFINITY, jump: true }, &|lo, _| lo > 0.8)
                .unwrap();
        assert!(c.stop() > 0.25, "stop {}", c.stop());
    }

    /// Densely sampled before the stop, every part's tape gives the full tape's
    /// bits, and in a clear part the field stays above `clear` (the test's bound).
    fn assert_parts_exact(tape: &Tape, c: &Cut, (o, d, t): (&[Vec3], &[Vec3], &[f32]), clear: f32) {
        let mut full = BatchEval::new(tape);
        let mut start = 0.0;
        for Part { end, tape: part, .. } in &c.parts {
            let mut pruned = part.as_deref().map(BatchEval::new);
            for i in 0..o.len() {
                for k in 0..=64 {
                    let s = start + (end - start) * k as f32 / 64.0;
                    let p = o[i] + d[i] * (s * t[i]);
                    let (mut a, mut b) = ([0.0f32], [0.0f32]);
                    full.eval(&[p.x], &[p.y], &[p.z], &mut a);
                    match &mut pruned {
                        Some(pruned) => {
                            pruned.eval(&[p.x], &[p.y], &[p.z], &mut b);
                            assert_eq!(a[0].to_bits(), b[0].to_bits(), "ray {i} at {s} (part ending at {end})");
                        }
                        None => assert!(a[0] > clear, "ray {i} at {s} (clear part ending at {end}): {}", a[0]),
                    }
                }
            }
            start = *end;
        }
    }

    #[test]
    fn the_pruned_tape_gives_the_same_distances_before_the_stop() {
        let tape = spheres();
        for dir in [Vec3::X, Vec3::new(1.0, 0.3, -0.2), Vec3::new(-1.0, 0.0, 1.0)] {
            let (o, d, t) = fan(64, dir);
            let rays = Rays { origins: &o, dirs: &d, t_max: &t };
            let c =
                cut(&tape, &rays, &BundleSettings { first: 0.25, below: &|_| f32::INFINITY, jump: true }, &|lo, _| {
                    lo > 0.3
                })
                .unwrap();
            assert_parts_exact(&tape, &c, (&o, &d, &t), 0.3);
        }
    }

    #[test]
    fn capped_parts_agree_below_the_cap_and_drop_the_floor_rays_leave() {
        // spheres above a floor, rays leaving the floor upward past them (all as
        // long, as toward a sun, so that a segment's box rises with its rays)
        let mut f = plane(Vec3::Y, 0.0);
        for x in [0.0, 3.0, 6.0, 40.0] {
            f = f.union(&sphere(0.5).translate(Vec3::new(x, 1.0, 0.0)));
        }
        // and small ones the rays pass close by, soon after they leave the floor
        // and farther up
        f = f.union(&sphere(0.2).translate(Vec3::new(0.0, 0.9, 0.8)));
        f = f.union(&sphere(0.2).translate(Vec3::new(3.4, 2.9, 0.8)));
        let tape = Arc::new(f.compile().unwrap());
        let (mut o, d, _) = fan(64, Vec3::new(1.0, 0.6, 0.0));
        let t = vec![10.0; o.len()];
        for p in &mut o {
            p.y = 0.01;
        }
        // the floor is y itself, alone or in a `min` (the spheres read y − 1)
        let floor = |t: &Tape| {
            t.ssa_outputs()[0] == 1 || t.ssa().iter().any(|op| op.op == OpCode::Min && (op.a == 1 || op.b == 1))
        };
        assert!(floor(&tape));
        let rays = Rays { origins: &o, dirs: &d, t_max: &t };
        let cap = |tb: f32| 0.001 + 0.1 * tb;
        let bs = BundleSettings { first: 0.1, below: &cap, jump: true };
        let c = cut(&tape, &rays, &bs, &|lo, tb| lo >= cap(tb)).unwrap();
        // next to the floor only the floor is near (the spheres drop exactly, so its
        // part needs no clamp); above it the floor drops for the cap, although it is
        // the nearest shape there, so no step may leave that part; the last part is
        // never clamped (the clear tail follows); between them the rays cross a clear
        // stretch, which they jump
        let p = &c.parts;
        assert!(p.len() >= 3, "{} parts", p.len());
        let tapes: Vec<&Tape> = p.iter().filter_map(|p| p.tape.as_deref()).collect();
        assert!(tapes.len() >= 3, "{} parts marched", tapes.len());
        assert!(p[0].tape.is_some(), "the first part is clear");
        assert!(p.iter().any(|p| p.tape.is_none()), "no clear part");
        assert!(tapes[0].len() < tape.len() && floor(tapes[0]) && !p[0].clamp);
        assert!(!floor(tapes[1]) && p.iter().filter(|p| p.tape.is_some()).nth(1).unwrap().clamp);
        assert!(tapes[2..].iter().all(|t| !floor(t)) && !p.last().unwrap().clamp);
        assert!(p.last().unwrap().tape.is_some(), "a clear part ends the cut");
        assert!(c.parts.windows(2).all(|w| w[0].end < w[1].end));
        assert_parts_capped(&tape, &c, (&o, &d, &t), (&cap, &cap));
    }

    /// Densely sampled, each part's tape gives the full tape's bits below the cap
    /// at the sample (at least the cap of its part's start, where it was pruned),
    /// and no less above it; in a clear part, and past the last part, the field
    /// stays at or above the clear test's bound.
    fn assert_parts_capped(
        tape: &Tape,
        c: &Cut,
        (o, d, t): (&[Vec3], &[Vec3], &[f32]),
        (cap, least): (&dyn Fn(f32) -> f32, &dyn Fn(f32) -> f32),
    ) {
        let mut full = BatchEval::new(tape);
        let mut start = 0.0;
        let tail = Part { end: 1.0, tape: None, clamp: false };
        for p in c.parts.iter().chain([&tail]) {
            let mut pruned = p.tape.as_deref().map(BatchEval::new);
            for i in 0..o.len() {
                for k in 0..=64 {
                    let s = start + (p.end - start) * k as f32 / 64.0;
                    let q = o[i] + d[i] * (s * t[i]);
                    let (mut a, mut b) = ([0.0f32], [0.0f32]);
                    full.eval(&[q.x], &[q.y], &[q.z], &mut a);
                    let Some(pruned) = &mut pruned else {
                        assert!(a[0] >= least(s * t[i]), "ray {i} at {s} (clear part ending at {}): {}", p.end, a[0]);
                        continue;
                    };
                    pruned.eval(&[q.x], &[q.y], &[q.z], &mut b);
                    if a[0] < cap(s * t[i]) {
                        assert_eq!(a[0].to_bits(), b[0].to_bits(), "ray {i} at {s} (part ending at {})", p.end);
                    } else {
                        assert!(b[0] >= a[0], "ray {i} at {s}: {} below {}", b[0], a[0]);
                    }
                }
            }
            start = p.end;
        }
    }

    #[test]
    fn a_long_tapes_search_prunes_its_nodes_below_their_caps() {
        // 600 small spheres in a cube (thousands of instructions), seen along +z
        // through a tile of 16×16 pixels, and the sun's shadow rays from what the
        // pixels see, out past the cube
        let mut rnd = crate::seeded::uniform(0x5eed_0007);
        let balls: Vec<(Vec3, f32)> =
            (0..600).map(|_| (Vec3::new(rnd(), rnd(), rnd()) * 1.6 - 0.8, 0.03 + 0.09 * rnd())).collect();
        let f = Sdf::union_all(balls.iter().map(|(c, r)| sphere(*r).translate(*c)));
        let tape = Arc::new(f.compile().unwrap());
        assert!(tape.len() >= 4000, "{} instructions", tape.len());
        let sun = Vec3::new(-0.5, 0.7, -0.6).normalize();
        let (mut o, mut d) = (Vec::new(), Vec::new());
        for k in 0..256 {
            let (x, y) = (0.2 + 0.1 * (k % 16) as f32 / 16.0, -0.3 + 0.1 * (k / 16) as f32 / 16.0);
            // the nearest sphere along the pixel's ray (z from −2 up)
            let hit = balls
                .iter()
                .filter_map(|(c, r)| {
                    let q = Vec2::new(x - c.x, y - c.y).length_squared();
                    (q < r * r).then(|| c.z - (r * r - q).sqrt())
                })
                .min_by(f32::total_cmp);
            let Some(z) = hit else { continue };
            let p = Vec3::new(x, y, z);
            let (c, _) = balls
                .iter()
                .min_by(|a, b| (a.0.distance(p) - a.1).abs().total_cmp(&(b.0.distance(p) - b.1).abs()))
                .unwrap();
            let n = (p - *c).normalize();
            if n.dot(sun) > 0.0 {
                o.push(p + n * 0.01);
                d.push(sun);
            }
        }
        assert!(o.len() >= 64, "{} rays", o.len());
        let t = vec![100.0; o.len()];
        let rays = Rays { origins: &o, dirs: &d, t_max: &t };
        // a soft shadow's test and cap (as the shader's, with a sun's k = 16)
        let least = |tb: f32| (std::f32::consts::SQRT_2 * tb * 1.001 / 16.0).max(1e-3);
        let cap = |tb: f32| least(tb) * 1.001;
        let work = |bs: &BundleSettings| {
            WORK.with(|w| w.set(0));
            let c = cut(&tape, &rays, bs, &|lo, tb| lo >= least(tb)).unwrap();
            (c, WORK.with(|w| w.get()))
        };
        let (c, fast) = work(&BundleSettings { first: 0.04, below: &cap, jump: true });
        // the same search, its nodes pruned without caps
        let (_, slow) = work(&BundleSettings { first: 0.04, below: &|_| f32::INFINITY, jump: true });
        // the far end's nodes keep only what is near them, and the near end's parts
        // start from tapes pruned near them: 5 passes of the whole tape, against 10
        assert!(fast < 6 * tape.len(), "{fast} instructions, the tape has {}", tape.len());
        assert!(fast * 3 < slow * 2, "{fast} instructions, {slow} without caps");
        // a cap the test disagrees with (the test passes nothing at it) caps no node
        let (_, low) = work(&BundleSettings { first: 0.04, below: &|tb| 0.5 * least(tb), jump: true });
        assert_eq!(low, slow, "a cap below the test's bound was used in the search");
        assert!(c.stop() > 0.0 && c.stop() < 0.1, "stop {}", c.stop());
        assert_parts_capped(&tape, &c, (&o, &d, &t), (&cap, &least));
    }

    #[test]
    fn long_tapes_are_pruned_part_by_part() {
        // a long row of spheres beside the rays' path (480 spheres, thousands of
        // instructions): the rays pass them all, so the clear tail starts late
        let mut f = sphere(0.2).translate(Vec3::new(0.0, 0.5, 0.8));
        for i in 1..480 {
            let (x, y) = ((i / 8) as f32 * 0.5, 0.5 + 0.4 * (i % 8) as f32);
            f = f.union(&sphere(0.2).translate(Vec3::new(x, y, 0.8)));
        }
        let tape = Arc::new(f.compile().unwrap());
        assert!(tape.len() >= 2000, "{} instructions", tape.len());
        let (o, d, t) = fan(64, Vec3::X);
        let rays = Rays { origins: &o, dirs: &d, t_max: &t };
        let c =
            cut(&tape, &rays, &BundleSettings { first: 0.1, below: &|_| f32::INFINITY, jump: true }, &|lo, _| lo > 0.3)
                .unwrap();
        let marched = c.parts.iter().filter(|p| p.tape.is_some()).count();
        assert!(marched >= 3, "{marched} parts marched, stop {}", c.stop());
        // the parts follow each other, each pruned for its own stretch
        assert!(c.parts.windows(2).all(|w| w[0].end < w[1].end));
        let near = c.parts.iter().find_map(|p| p.tape.as_ref()).unwrap();
        assert!(near.len() < tape.len(), "the near part is not pruned");
        assert_parts_exact(&tape, &c, (&o, &d, &t), 0.3);
    }

    #[test]
    fn the_clear_tail_really_is_clear() {
        let tape = spheres();
        let mut inside = 0;
        for dir in [Vec3::X, Vec3::new(1.0, 0.3, -0.2), Vec3::new(1.0, 0.4, 0.3)] {
            let (o, d, t) = fan(64, dir);
            let rays = Rays { origins: &o, dirs: &d, t_max: &t };
            let bs = BundleSettings { first: 0.1, below: &|_| f32::INFINITY, jump: true };
            let c = cut(&tape, &rays, &bs, &|lo, _| lo > 0.4).unwrap();
            // densely sampled, the field past the stop stays above the test's bound
            let mut full = BatchEval::new(&tape);
            for i in (0..o.len()).filter(|_| c.stop() < 1.0) {
                for k in 0..=256 {
                    let s = c.stop() + (1.0 - c.stop()) * k as f32 / 256.0;
                    let p = o[i] + d[i] * (s * t[i]);
                    let mut a = [0.0f32];
                    full.eval(&[p.x], &[p.y], &[p.z], &mut a);
                    assert!(a[0] > 0.4, "{dir}: ray {i} at {s}: {}", a[0]);
                }
            }
            // a stop strictly inside a segment was found by halving it
            let t_end = t.iter().fold(0.0f32, |m, &x| m.max(x));
            let k = (c.stop() * t_end / bs.first).log(GROWTH);
            inside += (c.stop() < 1.0 && (k - k.round()).abs() > 1e-3) as u32;
        }
        assert!(inside > 0, "no stop inside a segment");
    }

    #[test]
    fn no_rays_no_cut() {
        let tape = spheres();
        let rays = Rays { origins: &[], dirs: &[], t_max: &[] };
        assert!(
            cut(&tape, &rays, &BundleSettings { first: 0.1, below: &|_| f32::INFINITY, jump: true }, &|_, _| false)
                .is_none()
        );
    }
}

//! Lowering: the one recursive walk of the graph, generic over the number type.
//!
//! [`lower`] computes a node's distance from its children's, for any [`Num`]: with
//! `f32` it is the tree-walking reference evaluator, with the builder's handle it
//! records the tape. Material weights ride along through the [`Mats`] parameter:
//! `()` when only the distance is wanted (costs nothing), a weight per material
//! tag when shading needs to know which surface was hit and how smooth blends mix.
//!
//! Rejected: a walk per evaluator (the reference and the compiler would each
//! restate every node's formula, and could drift apart).

use crate::builder::{self, E};
use crate::error::FieldError;
use crate::num::{Num, V3, v2, v3};
use crate::sdf::{CombineOp, Dim, Node, Sdf};
use crate::tape::Tape;
use glam::Vec3;
use std::f32::consts::{FRAC_1_SQRT_2, TAU};

/// How material weights combine; `W` is the weight set carried per value.
pub(crate) trait Mats<T: Num> {
    type W: Clone;
    /// The weights of a material tag.
    fn tag(&self, tag: u32) -> Self::W;
    /// `a` where `c >= 0`, else `b`.
    fn select(&self, c: T, a: Self::W, b: Self::W) -> Self::W;
    /// [`select`](Self::select) for a union `m = min(p, q)` with `c = q − p`
    /// (see [`Num::select_by_min`]).
    fn select_min(&self, c: T, _m: T, a: Self::W, b: Self::W) -> Self::W {
        self.select(c, a, b)
    }
    /// `a·h + b·(1 − h)`.
    fn mix(&self, a: Self::W, b: Self::W, h: T) -> Self::W;
}

/// Distance only.
pub(crate) struct NoMats;

impl<T: Num> Mats<T> for NoMats {
    type W = ();
    fn tag(&self, _: u32) {}
    fn select(&self, _: T, _: (), _: ()) {}
    fn mix(&self, _: (), _: (), _: T) {}
}

/// One weight per distinct tag of the field, kept sparse: the pairs (index into
/// `tags`, weight) of the tags a value can carry, by index, every other weight 0.
///
/// Rejected: a dense weight per tag at every node. Each `tag`, `select` and `mix`
/// then costs one (hash-consed) op per tag of the whole field, most of them folding
/// to 0, so a union of n differently tagged shapes took n² ops to compile: 10 000
/// materials 3.8 s, 50 000 over a minute. Sparse, each node costs what its own
/// subtree's tags do, and the tape is the same (the dense form's extra ops all fold
/// to the constant 0).
pub(crate) struct TagMats {
    pub tags: Vec<u32>,
    /// Weights carried through blends so far, against [`MAX_WEIGHTS`]; past it
    /// the weights are dropped (the compile fails).
    spent: std::cell::Cell<usize>,
}

/// The most weights the blends of one field may carry (each a weight of a tag
/// through a union, intersection or blend above its shape). A union of n
/// dressed shapes carries about n log₂ n (66 000 dressed spheres, the most
/// [`crate::MAX_NODES`] allows, about 1.1 million). A blend applied to its own
/// result in a loop carries every tag below it at every turn (quadratic: 2000
/// smooth unions over 10 materials each took 14 s and 1.6 GB), so past this it
/// is refused instead (in about a second).
pub const MAX_WEIGHTS: usize = 2_000_000;

/// Merge two sparse weight sets by index, `f` combining the two weights of a tag
/// (0 standing in for a tag one side lacks).
fn merge<T: Num>(a: &[(u32, T)], b: &[(u32, T)], f: impl Fn(T, T) -> T) -> Vec<(u32, T)> {
    let zero = T::lit(0.0);
    let mut out = Vec::with_capacity(a.len().max(b.len()));
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        // the next tag by index, from one side or both (indices are below the tag
        // count, so `u32::MAX` marks a side that has run out)
        let ka = a.get(i).map_or(u32::MAX, |e| e.0);
        let kb = b.get(j).map_or(u32::MAX, |e| e.0);
        if ka == kb {
            out.push((ka, f(a[i].1, b[j].1)));
            (i, j) = (i + 1, j + 1);
        } else if ka < kb {
            out.push((ka, f(a[i].1, zero)));
            i += 1;
        } else {
            out.push((kb, f(zero, b[j].1)));
            j += 1;
        }
    }
    out
}

impl TagMats {
    pub(crate) fn new(tags: Vec<u32>) -> TagMats {
        TagMats { tags, spent: std::cell::Cell::new(0) }
    }

    /// Whether the blends carried more than [`MAX_WEIGHTS`] weights.
    pub(crate) fn overspent(&self) -> bool {
        self.spent.get() > MAX_WEIGHTS
    }

    /// [`merge`], counted; nothing once over the budget.
    fn merged<T: Num>(&self, a: &[(u32, T)], b: &[(u32, T)], f: impl Fn(T, T) -> T) -> Vec<(u32, T)> {
        let spent = self.spent.get().saturating_add(a.len() + b.len());
        self.spent.set(spent);
        if spent > MAX_WEIGHTS { Vec::new() } else { merge(a, b, f) }
    }

    /// The dense weights, one per tag of `tags`, of a sparse set.
    pub(crate) fn dense<T: Num>(&self, w: &[(u32, T)]) -> Vec<T> {
        let mut out: Vec<T> = (0..self.tags.len()).map(|_| T::lit(0.0)).collect();
        for (i, x) in w {
            out[*i as usize] = *x;
        }
        out
    }
}

impl<T: Num> Mats<T> for TagMats {
    type W = Vec<(u32, T)>;
    fn tag(&self, tag: u32) -> Vec<(u32, T)> {
        // (every tag of the field is in `tags`, which is sorted)
        let i = self.tags.binary_search(&tag).unwrap_or(0) as u32;
        vec![(i, T::lit(1.0))]
    }
    fn select(&self, c: T, a: Self::W, b: Self::W) -> Self::W {
        self.merged(&a, &b, |a, b| c.select(a, b))
    }
    fn select_min(&self, c: T, m: T, a: Self::W, b: Self::W) -> Self::W {
        self.merged(&a, &b, |a, b| c.select_by_min(m, a, b))
    }
    fn mix(&self, a: Self::W, b: Self::W, h: T) -> Self::W {
        // (as `a·h + b·(1 − h)`, not `b + (a − b)·h`: where a blend settles, h is
        // 0 or 1 and this is `b` or `a` bit for bit, so pruning folds it to the
        // side kept; the other form rounds `b + (a − b)` where h = 1. Equal sides,
        // as of a tag on neither, are that weight: no op reads h for them)
        self.merged(&a, &b, |a, b| a.weigh(b, h))
    }
}

/// Polynomial smooth minimum (Quilez): the value and the blend factor `h`, the
/// weight of `a` (1 where `a` dominates, 0 where `b` does).
pub fn smooth_min<T: Num>(a: T, b: T, k: f32) -> (T, T) {
    // blend weight of a: 1/2 where a = b, saturating once |a − b| ≥ k
    // (dividing by k, not multiplying by 1/k: a subnormal k would make 1/k infinite)
    let h = ((b - a) / (2.0 * k) + 0.5).clamp(0.0, 1.0);
    // the polynomial mix(b, a, h) − k·h·(1 − h), as one op of the tape (only the
    // materials read h: a distance tape drops it)
    (a.smooth_min(b, k), h)
}

/// Combine two child results.
pub(crate) fn combine<T: Num, M: Mats<T>>(
    m: &M,
    op: CombineOp,
    (a, wa): (T, M::W),
    (b, wb): (T, M::W),
    k: f32,
) -> (T, M::W) {
    match op {
        CombineOp::Intersect => (a.max(b), m.select(a - b, wa, wb)),
        CombineOp::Subtract => (a.max(-b), m.select(a + b, wa, wb)),
        CombineOp::Xor => (a.min(b).max(-a.max(b)), m.select(b.abs() - a.abs(), wa, wb)),
        CombineOp::SmoothUnion => {
            let (d, h) = smooth_min(a, b, k);
            (d, m.mix(wa, wb, h))
        }
        CombineOp::SmoothIntersect => {
            let (d, h) = smooth_min(-a, -b, k);
            (-d, m.mix(wa, wb, h))
        }
        CombineOp::SmoothSubtract => {
            let (d, h) = smooth_min(-a, b, k);
            (-d, m.mix(wa, wb, h))
        }
        CombineOp::ChamferUnion => ((a.min(b)).min((a + b - k) * FRAC_1_SQRT_2), m.select(b - a, wa, wb)),
        CombineOp::ChamferIntersect => ((a.max(b)).max((a + b + k) * FRAC_1_SQRT_2), m.select(a - b, wa, wb)),
        CombineOp::ChamferSubtract => ((a.max(-b)).max((a - b + k) * FRAC_1_SQRT_2), m.select(a + b, wa, wb)),
        CombineOp::RoundUnion => {
            let u = v2(a.rsub(k).max_c(0.0), b.rsub(k).max_c(0.0));
            (a.min(b).max_c(k) - u.length(), m.select(b - a, wa, wb))
        }
        CombineOp::RoundIntersect => {
            let u = v2((a + k).max_c(0.0), (b + k).max_c(0.0));
            (a.max(b).min_c(-k) + u.length(), m.select(a - b, wa, wb))
        }
        CombineOp::RoundSubtract => {
            let nb = -b;
            let u = v2((a + k).max_c(0.0), (nb + k).max_c(0.0));
            (a.max(nb).min_c(-k) + u.length(), m.select(a + b, wa, wb))
        }
    }
}

/// The distance (and material weights) of `s` at `p`; `w` is the material of
/// untagged shapes below this node.
pub(crate) fn lower<T: Num, M: Mats<T>>(s: &Sdf, p: V3<T>, m: &M, w: &M::W) -> (T, M::W) {
    lower_as(s, p, m, w, false)
}

/// [`lower`], with each `min`/`max` rescaling its steeper parts to its flattest
/// part's bound (see [`crate::sdf::flattest`]), or, `raw`, none of them: below an
/// op that reads the value itself, not only its sign (`round`, `onion`,
/// `displace`, the smooth, chamfer and round blends), a rescaled part would move
/// that op's surface, so what it reads is the plain `min`/`max` (with bound
/// [`Sdf::steepest`]).
fn lower_as<T: Num, M: Mats<T>>(s: &Sdf, p: V3<T>, m: &M, w: &M::W, raw: bool) -> (T, M::W) {
    // (a part marched as it is: domain ops, positive scales, tags)
    let lower = |a: &Sdf, p: V3<T>, m: &M, w: &M::W| lower_as(a, p, m, w, raw);
    // (a part whose value an op reads)
    let read = |a: &Sdf, p: V3<T>, m: &M, w: &M::W| lower_as(a, p, m, w, true);
    match s.node() {
        Node::Prim3(prim) => (prim.eval(p), w.clone()),
        Node::Prim2(prim) => (prim.eval(p.xy()), w.clone()),
        Node::Fractal(f) => (f.eval(p), w.clone()),
        // (a raw union rescales nothing)
        Node::Union(list) => {
            let l = if raw { None } else { Some(s.lipschitz()) };
            let mut parts = Vec::with_capacity(list.len());
            spread(list, l, &mut parts);
            union_balanced(&parts, l, p, m, w)
        }
        Node::Combine { op, a, b, k } if op.has_radius() => combine(m, *op, read(a, p, m, w), read(b, p, m, w), *k),
        Node::Combine { op, a, b, k } => {
            let (mut ra, mut rb) = (lower(a, p, m, w), lower(b, p, m, w));
            if !raw {
                ra.0 = rescaled(ra.0, a.lipschitz(), s.lipschitz());
                rb.0 = rescaled(rb.0, b.lipschitz(), s.lipschitz());
            }
            combine(m, *op, ra, rb, *k)
        }
        Node::Round { a, r } => {
            let (d, wa) = read(a, p, m, w);
            (d - *r, wa)
        }
        Node::Onion { a, t } => {
            let (d, wa) = read(a, p, m, w);
            (d.abs() - *t, wa)
        }
        Node::Revolve { a, offset } => {
            // the 2D x coordinate is the distance from the y axis
            let q = v3(p.xz().length() - *offset, p.y, T::lit(0.0));
            lower(a, q, m, w)
        }
        Node::Extrude { a, h } => {
            // exact extrusion: combine the 2D distance with the slab |z| ≤ h
            let (d2, wa) = lower(a, v3(p.x, p.y, T::lit(0.0)), m, w);
            let wz = p.z.abs() - *h;
            let d = d2.max(wz).min_c(0.0) + v2(d2.max_c(0.0), wz.max_c(0.0)).length();
            (d, wa)
        }
        Node::Translate { a, v } => lower(a, p.sub_c(v.to_array()), m, w),
        Node::Rotate { a, inv, .. } => lower(a, p.mat_c(*inv), m, w),
        Node::Scale { a, s } => {
            let (d, wa) = lower(a, p.scale_c(1.0 / *s), m, w);
            (d * *s, wa)
        }
        Node::ScaleXyz { a, s } => {
            let q = v3(p.x / s.x, p.y / s.y, p.z / s.z);
            let (d, wa) = lower(a, q, m, w);
            let smax = if a.dim() == Dim::D2 { s.x.max(s.y) } else { s.max_element() };
            (d * smax, wa)
        }
        Node::Mirror { a, axes } => {
            let q = v3(
                if axes.has(0) { p.x.abs() } else { p.x },
                if axes.has(1) { p.y.abs() } else { p.y },
                if axes.has(2) { p.z.abs() } else { p.z },
            );
            lower(a, q, m, w)
        }
        Node::Repeat { a, period } => {
            // fold every axis into the cell around the origin
            let c = period.to_array();
            let fold = |x: T, i: usize| if c[i] > 0.0 { x - (x / c[i]).round() * c[i] } else { x };
            let q = [fold(p.x, 0), fold(p.y, 1), fold(p.z, 2)];
            // the point in the frame of each copy that can be nearest: cell n's
            // is q − n·c, the cells by the side of its own the point is on
            let cells = crate::sdf::cell_copies(s.node());
            let at: [Vec<T>; 3] = std::array::from_fn(|i| {
                let cell =
                    |(&up, &down): (&f32, &f32)| cell_step(q[i], up * c[i], down * c[i]).map_or(q[i], |s| q[i] - s);
                cells[i].pos.iter().zip(&cells[i].neg).map(cell).collect()
            });
            nearest_copy(a, at, m, w, raw)
        }
        Node::RepeatLimited { a, period, count } => {
            let (c, n) = (period.to_array(), count.to_array());
            let x = [p.x, p.y, p.z];
            // the cell of each axis, clamped to the copies there are
            let id = |i: usize| (x[i] / c[i]).round().clamp(-n[i], n[i]);
            let q: [T; 3] = std::array::from_fn(|i| if c[i] > 0.0 { x[i] - id(i) * c[i] } else { x[i] });
            // the point in the frame of each copy that can be nearest, as for
            // `Repeat`: counted from the cell the point is in as if the copies
            // went on (past the last one, the copies that can be nearest are
            // found from there, not from the last), then held to those there are
            let cells = crate::sdf::cell_copies(s.node());
            let at: [Vec<T>; 3] = std::array::from_fn(|i| {
                let own = (x[i] / c[i]).round();
                let side = x[i] - own * c[i];
                let cell = |(&up, &down): (&f32, &f32)| {
                    cell_step(side, up, down).map_or(q[i], |s| x[i] - (own + s).clamp(-n[i], n[i]) * c[i])
                };
                cells[i].pos.iter().zip(&cells[i].neg).map(cell).collect()
            });
            nearest_copy(a, at, m, w, raw)
        }
        Node::RepeatPolar { a, n } => {
            let sector = TAU / *n as f32;
            let d2 = a.dim() == Dim::D2;
            let (u, v) = if d2 { (p.x, p.y) } else { (p.x, p.z) };
            // fold the angle into the sector centred on +x
            let ang = (v.atan2(u) + sector * 0.5).modulo(sector) - sector * 0.5;
            let r = v2(u, v).length();
            let at = |ang: T| {
                let (cu, cv) = (r * ang.cos(), r * ang.sin());
                if d2 { [cu, cv, p.z] } else { [cu, p.y, cv] }
            };
            // a part not symmetric about the sector's centre line may be nearer in
            // another sector: each copy that can be nearest, by the side of its
            // own sector the point is on (a part refused for needing too many
            // was never built)
            let sectors = crate::sdf::polar_copies(a, *n).unwrap_or_else(|_| crate::sdf::CellCopies::own());
            let copies = sectors.pos.iter().zip(&sectors.neg).map(|(&up, &down)| {
                let o = at(cell_step(ang, up * sector, down * sector).map_or(ang, |s| ang - s));
                lower(a, v3(o[0], o[1], o[2]), m, w)
            });
            union_of(m, copies)
        }
        Node::Elongate { a, h } => {
            let q = v3(p.x - p.x.clamp(-h.x, h.x), p.y - p.y.clamp(-h.y, h.y), p.z - p.z.clamp(-h.z, h.z));
            lower(a, q, m, w)
        }
        Node::Twist { a, k } => {
            // rotate (x, z) by k·y
            let ang = p.y * *k;
            let (c, s) = (ang.cos(), ang.sin());
            lower(a, v3(c * p.x - s * p.z, p.y, s * p.x + c * p.z), m, w)
        }
        Node::Bend { a, k } => {
            // rotate (x, y) by k·x
            let ang = p.x * *k;
            let (c, s) = (ang.cos(), ang.sin());
            lower(a, v3(c * p.x - s * p.y, s * p.x + c * p.y, p.z), m, w)
        }
        Node::Displace { a, noise, amp } => {
            let (d, wa) = read(a, p, m, w);
            (d + noise.eval_num(p) * *amp, wa)
        }
        Node::Tag { a, tag } => lower(a, p, m, &m.tag(*tag)),
        Node::Invalid(_) => (T::lit(f32::NAN), w.clone()),
    }
}

/// The parts of a union with bound `l` (`None`: raw), its nested plain unions
/// spread into it where that changes no value: where neither the nested union
/// nor any of its parts would be rescaled (raw: nothing is), `min` of `min`s is
/// the one `min` of all their parts, the first least part winning either way.
///
/// So a chain built in a loop (`s = s | part`, which nests one union per
/// [`crate::FLAT_UNION`] parts) is one balanced `min`: its depth is log n, not
/// n / 256. A material's weights go through every union above its part, so
/// nested, n differently dressed parts took n² / 512 selects (50 000: 40 s and
/// 3 GB to compile).
fn spread<'a>(list: &'a [Sdf], l: Option<f32>, out: &mut Vec<&'a Sdf>) {
    for part in list {
        match part.node() {
            Node::Union(inner)
                if l.is_none_or(|l| {
                    let lu = part.lipschitz();
                    lu <= l && inner.iter().all(|q| q.lipschitz() <= lu)
                }) =>
            {
                spread(inner, l, out)
            }
            _ => out.push(part),
        }
    }
}

/// A balanced `min` over `list`, each part rescaled to the bound `l` (`None`:
/// raw, nothing rescaled, see [`lower_as`]).
fn union_balanced<T: Num, M: Mats<T>>(list: &[&Sdf], l: Option<f32>, p: V3<T>, m: &M, w: &M::W) -> (T, M::W) {
    if list.len() == 1 {
        let (d, wd) = lower_as(list[0], p, m, w, l.is_none());
        return (l.map_or(d, |l| rescaled(d, list[0].lipschitz(), l)), wd);
    }
    let (left, right) = list.split_at(list.len() / 2);
    min_of(m, union_balanced(left, l, p, m, w), union_balanced(right, l, p, m, w))
}

/// The union of two values, `min(a, b)`, and the weights of the side that wins.
fn min_of<T: Num, M: Mats<T>>(m: &M, (a, wa): (T, M::W), (b, wb): (T, M::W)) -> (T, M::W) {
    let d = a.min(b);
    (d, m.select_min(b - a, d, wa, wb))
}

/// The nearest copy of a repeated part `a`: the union of its copies at every
/// combination of the coordinates in `at` (per axis, the point in the frame
/// of each copy that can be nearest: see [`crate::sdf::CellCopies`]), so the
/// union is exact where the part is. `raw` as for [`lower_as`].
fn nearest_copy<T: Num, M: Mats<T>>(a: &Sdf, at: [Vec<T>; 3], m: &M, w: &M::W, raw: bool) -> (T, M::W) {
    let [xs, ys, zs] = &at;
    let points = xs.iter().flat_map(|&x| ys.iter().flat_map(move |&y| zs.iter().map(move |&z| v3(x, y, z))));
    union_of(m, points.map(|p| lower_as(a, p, m, w, raw)))
}

/// The union, in order, of copies of a repeated part (at least one).
fn union_of<T: Num, M: Mats<T>>(m: &M, copies: impl Iterator<Item = (T, M::W)>) -> (T, M::W) {
    copies.reduce(|so_far, copy| min_of(m, so_far, copy)).expect("at least the copy in the point's own cell")
}

/// How far one copy of a repeated part is from the point's own, in the
/// coordinate the point is folded to: `up` for a point on the positive side of
/// its cell (`side` ≥ 0), `down` on the negative side; `None` for the own copy.
fn cell_step<T: Num>(side: T, up: f32, down: f32) -> Option<T> {
    match (up, down) {
        (0.0, 0.0) => None,
        (u, d) if u == d => Some(T::lit(u)),
        (u, d) => Some(side.select(T::lit(u), T::lit(d))),
    }
}

/// A part's value `d` with Lipschitz bound `from`, brought down to the bound `to`
/// of the `min`/`max` it is a part of (see [`crate::sdf::flattest`]); unchanged
/// where it is not steeper (no instruction is added).
fn rescaled<T: Num>(d: T, from: f32, to: f32) -> T {
    if from > to { d * (to / from) } else { d }
}

/// The distinct material tags of a field (always including the default, 0), sorted.
fn tags_of(s: &Sdf, out: &mut Vec<u32>) {
    if let Node::Tag { tag, .. } = s.node() {
        out.push(*tag);
    }
    for c in crate::sdf::node_children(s.node()) {
        tags_of(c, out);
    }
}

/// A tape whose outputs are the distance, then one weight per material tag.
#[derive(Clone, Debug)]
pub struct MaterialTape {
    /// The program: output 0 is the distance, output `1 + i` the weight of `tags[i]`.
    /// Shared: renders prune it per batch of hits (its unions' weights selects are
    /// linked to their `min`s, so they prune with them).
    pub tape: std::sync::Arc<Tape>,
    /// The weights alone: output `i` is the weight of `tags[i]`. What only the
    /// distance needs is dropped, so where one material covers a subtree (a cloud
    /// of spheres under one tag) its whole distance computation goes.
    pub weights: Tape,
    /// The material tags, sorted; the weights at any point sum to 1.
    pub tags: Vec<u32>,
}

impl Sdf {
    /// The distinct material tags in this field (always including 0), sorted.
    pub fn tags(&self) -> Vec<u32> {
        let mut t = vec![0];
        tags_of(self, &mut t);
        t.sort_unstable();
        t.dedup();
        t
    }

    /// Each part that gives a material tag (made by [`tag`](Self::tag)), as the
    /// tag and the part's [`id`](Self::id): depth first from the left, a part
    /// shared by several parents once. (For telling where each was made.)
    pub fn tagged_parts(&self) -> Vec<(u32, usize)> {
        fn walk(s: &Sdf, seen: &mut std::collections::HashSet<usize>, out: &mut Vec<(u32, usize)>) {
            if !seen.insert(s.id()) {
                return;
            }
            if let Node::Tag { tag, .. } = s.node() {
                out.push((*tag, s.id()));
            }
            for c in crate::sdf::node_children(s.node()) {
                walk(c, seen, out);
            }
        }
        let mut out = Vec::new();
        walk(self, &mut std::collections::HashSet::new(), &mut out);
        out
    }

    /// Compile to a tape computing the distance.
    pub fn compile(&self) -> Result<Tape, FieldError> {
        self.check()?;
        let (ops, d) = builder::record(|x, y, z| lower(self, v3(x, y, z), &NoMats, &()).0);
        Ok(Tape::from_ssa(&ops, &[d.0]))
    }

    /// Compile to a tape computing the distance and the material weights.
    pub fn compile_materials(&self) -> Result<MaterialTape, FieldError> {
        self.check()?;
        let mats = TagMats::new(self.tags());
        let (ops, (d, ws)) = builder::record(|x, y, z| {
            let base = Mats::<E>::tag(&mats, 0);
            let (d, ws) = lower(self, v3(x, y, z), &mats, &base);
            (d, mats.dense(&ws))
        });
        if mats.overspent() {
            return Err(FieldError::TooManyWeights(MAX_WEIGHTS));
        }
        let outputs: Vec<u32> = std::iter::once(d.0).chain(ws.iter().map(|e| e.0)).collect();
        let weights: Vec<u32> = ws.iter().map(|e| e.0).collect();
        Ok(MaterialTape {
            tape: std::sync::Arc::new(Tape::from_ssa(&ops, &outputs)),
            weights: Tape::from_ssa(&ops, &weights),
            tags: mats.tags,
        })
    }

    /// The distance at `p` by walking the graph (the test reference: slow, simple).
    pub fn eval_reference(&self, p: Vec3) -> f32 {
        lower(self, v3(p.x, p.y, p.z), &NoMats, &()).0
    }

    /// The distance and the material weights (per [`Sdf::tags`]) at `p`, by walking
    /// the graph.
    pub fn eval_reference_materials(&self, p: Vec3) -> (f32, Vec<f32>) {
        let mats = TagMats::new(self.tags());
        let base = Mats::<f32>::tag(&mats, 0);
        let (d, ws) = lower(self, v3(p.x, p.y, p.z), &mats, &base);
        (d, mats.dense(&ws))
    }
}

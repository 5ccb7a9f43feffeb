//! [`Sdf`]: the field graph that users build, and its metadata.
//!
//! An `Sdf` is an immutable, reference-counted node: a primitive, a combination of
//! children, a domain transform of a child, or a material tag. Each node computes
//! at construction its dimension, exactness, Lipschitz bound, bounding box and
//! depth, so every question about a field is answered without walking it. Sharing
//! an `Sdf` (cloning it) shares the node; the tape compiler deduplicates the ops.
//! Plain unions are n-ary and flatten as they are built, so `a | b | c | …` over
//! thousands of shapes stays shallow and lowers to a balanced `min` tree (which
//! interval pruning then cuts down per cell).
//!
//! Rejected: a mutable scene graph (its metadata would have to be recomputed on
//! every edit, and a shared node would share the edits), and binary unions only (a
//! chain of thousands of `|` would nest thousands deep).

use crate::aabb::Aabb;
use crate::error::{self, FieldError};
use crate::noise_field::Noise;
use crate::prim2::Prim2;
use crate::prim3::Prim3;
use glam::{Quat, Vec2, Vec3};
use std::fmt;
use std::sync::Arc;

/// The largest Lipschitz bound a field may have: steps of d/L shrink to nothing past it.
pub const MAX_LIPSCHITZ: f32 = 1e6;

/// A Lipschitz bound past which a part is worth a warning: near it every step
/// is divided by the bound, and rays stop where d / L < ε, in front of its
/// surface (see [`Sdf::steep_part`]).
pub const STEEP_PART: f32 = 100.0;

/// Deepest nesting a field may have (bounds every recursion over the graph).
///
/// Every pass over a field (compiling it, its reference evaluation) recurses
/// once per level: at this depth that takes under 2 MiB of stack in a release
/// build, and up to 16 MiB in a debug build, more than a main thread's usual
/// 8 MiB. Build and compile the deepest fields on a thread with room for them
/// (`std::thread::Builder::stack_size`), as the `sdfray` binary does.
pub const MAX_DEPTH: usize = 2048;

/// Most nodes a field may have, a shared node counted once per use: compiling
/// and the reference evaluator visit a shared node once per use, so this bounds
/// their work (at the bound, compiling takes seconds; `s.smooth_union(&s.translate(…))`
/// repeated doubles the count each time and would otherwise run for days).
pub const MAX_NODES: usize = 4_000_000;

/// Most tape ops a field may compile to, as [`Sdf::ops_bound`] counts them.
/// Nodes alone do not bound a tape: a Mandelbulb of 32 iterations is one node
/// and 1300 ops, a polygon 28 ops a vertex, so 100 000 Mandelbulbs, well under
/// the scene language's node limit, asked for 130 million ops and ran out of
/// memory compiling them. At this bound a compile takes about 6 s and 510 MB
/// (2900 of those Mandelbulbs); the largest standard scene, 10 000 spheres,
/// is 110 000 ops, and the scene language's 200 000 nodes as moved spheres
/// 1.3 million. Every node is at least a few ops, so this bound binds before
/// [`MAX_NODES`] does (at about a million nodes).
pub const MAX_TAPE_OPS: usize = 1 << 22;

/// Unions of fewer shapes than this are flattened into a union that takes them
/// (see [`Sdf::union_all`]).
pub const FLAT_UNION: usize = 256;

/// How many copies [`Sdf::repeat_polar`] may make.
pub const POLAR_COPIES: std::ops::RangeInclusive<u32> = 1..=10_000;

/// Whether a field lives in the plane (x, y) or in space.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dim {
    /// A 2D field of (x, y); z is ignored.
    D2,
    /// A 3D field of (x, y, z).
    D3,
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Dim::D2 => "2D",
            Dim::D3 => "3D",
        })
    }
}

/// How far a field's value can be trusted as a distance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Exactness {
    /// A distance estimate with no proved bound (fractals): it may overshoot a
    /// little; march it with a step scale below 1.
    Estimate,
    /// A bound: |f| never exceeds L times the true distance (safe with step f/L).
    Bound,
    /// The exact distance outside the shape, a bound inside (e.g. `min` of exact fields).
    ExactOutside,
    /// The exact signed Euclidean distance everywhere.
    Exact,
}

impl Exactness {
    /// Its name in words, as the scene language and the explorer's API give
    /// it: `"exact"`, `"exact outside"`, `"bound"` or `"estimate"`.
    pub fn name(self) -> &'static str {
        match self {
            Exactness::Exact => "exact",
            Exactness::ExactOutside => "exact outside",
            Exactness::Bound => "bound",
            Exactness::Estimate => "estimate",
        }
    }
}

/// Which axes an operation applies to (a small bit set: `Axes::X | Axes::Z`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Axes(u8);

impl Axes {
    /// The x axis.
    pub const X: Axes = Axes(1);
    /// The y axis.
    pub const Y: Axes = Axes(2);
    /// The z axis.
    pub const Z: Axes = Axes(4);
    /// All three axes.
    pub const XYZ: Axes = Axes(7);
    /// Whether axis `i` (0 = x) is in the set.
    pub fn has(self, i: usize) -> bool {
        self.0 & (1 << i) != 0
    }
    /// Whether no axis is in the set.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
}

impl std::ops::BitOr for Axes {
    type Output = Axes;
    fn bitor(self, o: Axes) -> Axes {
        Axes(self.0 | o.0)
    }
}

/// How two fields combine.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CombineOp {
    /// `max(a, b)`.
    Intersect,
    /// `max(a, −b)`.
    Subtract,
    /// `max(min(a, b), −max(a, b))`: inside exactly one.
    Xor,
    /// Polynomial smooth minimum with radius k.
    SmoothUnion,
    /// Polynomial smooth maximum with radius k.
    SmoothIntersect,
    /// Smooth `max(a, −b)` with radius k.
    SmoothSubtract,
    /// Union with a 45° chamfer of size k.
    ChamferUnion,
    /// Intersection with a 45° chamfer of size k.
    ChamferIntersect,
    /// Subtraction with a 45° chamfer of size k.
    ChamferSubtract,
    /// Union with a quarter-circle fillet of radius k.
    RoundUnion,
    /// Intersection with a quarter-circle fillet of radius k.
    RoundIntersect,
    /// Subtraction with a quarter-circle fillet of radius k.
    RoundSubtract,
}

impl CombineOp {
    /// The op's name in the API.
    pub fn name(self) -> &'static str {
        match self {
            CombineOp::Intersect => "intersect",
            CombineOp::Subtract => "subtract",
            CombineOp::Xor => "xor",
            CombineOp::SmoothUnion => "smooth_union",
            CombineOp::SmoothIntersect => "smooth_intersect",
            CombineOp::SmoothSubtract => "smooth_subtract",
            CombineOp::ChamferUnion => "chamfer_union",
            CombineOp::ChamferIntersect => "chamfer_intersect",
            CombineOp::ChamferSubtract => "chamfer_subtract",
            CombineOp::RoundUnion => "round_union",
            CombineOp::RoundIntersect => "round_intersect",
            CombineOp::RoundSubtract => "round_subtract",
        }
    }

    /// Whether the op takes a radius.
    pub fn has_radius(self) -> bool {
        !matches!(self, CombineOp::Intersect | CombineOp::Subtract | CombineOp::Xor)
    }
}

/// The node kinds of the graph.
#[derive(Clone, Debug)]
pub(crate) enum Node {
    Prim3(Prim3),
    Prim2(Prim2),
    Fractal(crate::fractal::Fractal),
    Union(Vec<Sdf>),
    Combine {
        op: CombineOp,
        a: Sdf,
        b: Sdf,
        k: f32,
    },
    Round {
        a: Sdf,
        r: f32,
    },
    Onion {
        a: Sdf,
        t: f32,
    },
    Revolve {
        a: Sdf,
        offset: f32,
    },
    Extrude {
        a: Sdf,
        h: f32,
    },
    Translate {
        a: Sdf,
        v: Vec3,
    },
    /// `inv` the matrix evaluated (rows), `turn` the turn it was made from
    /// before a quarter turn's rounding was snapped, for turns of this one.
    Rotate {
        a: Sdf,
        inv: [[f32; 3]; 3],
        turn: Quat,
    },
    Scale {
        a: Sdf,
        s: f32,
    },
    ScaleXyz {
        a: Sdf,
        s: Vec3,
    },
    Mirror {
        a: Sdf,
        axes: Axes,
    },
    Repeat {
        a: Sdf,
        period: Vec3,
    },
    RepeatLimited {
        a: Sdf,
        period: Vec3,
        count: Vec3,
    },
    RepeatPolar {
        a: Sdf,
        n: u32,
    },
    Elongate {
        a: Sdf,
        h: Vec3,
    },
    Twist {
        a: Sdf,
        k: f32,
    },
    Bend {
        a: Sdf,
        k: f32,
    },
    Displace {
        a: Sdf,
        noise: Noise,
        amp: f32,
    },
    Tag {
        a: Sdf,
        tag: u32,
    },
    Invalid(FieldError),
}

#[derive(Debug)]
pub(crate) struct SdfNode {
    pub node: Node,
    pub dim: Dim,
    pub exact: Exactness,
    pub lipschitz: f32,
    /// The bound with no `min`/`max` rescaled (see [`Sdf::steepest`]).
    pub steepest: f32,
    pub bounds: Aabb,
    pub depth: usize,
    /// Nodes the compile visits: a shared part once per use, a repeated part
    /// once per copy it evaluates (see [`copies`]).
    pub count: usize,
    /// An upper bound on the ops the compile records, counted as `count` is
    /// (see [`own_ops`]).
    pub ops: usize,
    /// Bit `i`: the field is known to be unchanged by mirroring axis `i` (see
    /// [`Sdf::mirror_symmetric`]).
    pub symmetric: u8,
    /// Where the shape changes, per axis and set of axes (see [`Varying`]).
    pub varying: Varying,
}

/// A signed distance field: a node of the field graph.
///
/// Build one from primitives ([`sphere`](crate::sphere), [`circle`](crate::circle),
/// …) with combinators and transforms; compile it with [`Sdf::compile`] to
/// evaluate it fast. Cloning is cheap (it shares the node).
///
/// ```
/// use sdfray_field::{sphere, round_box, PointEval};
/// use glam::Vec3;
/// let ball = sphere(1.0).translate(Vec3::new(0.0, 1.0, 0.0));
/// let cube = round_box(Vec3::splat(0.8), 0.1).rotate_y(30.0).translate(Vec3::new(2.2, 0.8, 0.0));
/// let shape = ball.smooth_union(&cube, 0.4);
/// let tape = shape.compile().unwrap();
/// let d = PointEval::new(&tape).eval(Vec3::new(0.0, 3.0, 0.0));
/// assert!((d - 1.0).abs() < 1e-5);
/// ```
#[derive(Clone)]
#[must_use = "a shape's methods return a new shape and leave this one as it was"]
pub struct Sdf(pub(crate) Arc<SdfNode>);

impl fmt::Debug for Sdf {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Sdf")
            .field("kind", &self.kind_name())
            .field("dim", &self.0.dim)
            .field("nodes", &self.0.count)
            .field("lipschitz", &self.0.lipschitz)
            .finish()
    }
}

/// A field too steep to march: near it a step of `d / L` would never arrive.
/// The rule says what made it steep, by the node that went past the bound.
fn too_steep(node: &Node, l: f32) -> Sdf {
    let rule = match node {
        Node::Combine { op, .. } if op.has_radius() => {
            "at most 1e6 (round, chamfer and smooth blends nested in one another multiply it by up to 1.41 a level: blend the parts side by side)"
        }
        _ => STEEP,
    };
    too_steep_as(node_name(node), rule, l)
}

/// The mirror symmetries of a node (bit `i`: axis `i`), from its children's.
fn symmetry(node: &Node, dim: Dim) -> u8 {
    let of = |s: &Sdf| s.0.symmetric;
    let bit = |i: usize, on: bool| (on as u8) << i;
    let each = |f: &dyn Fn(usize) -> bool| bit(0, f(0)) | bit(1, f(1)) | bit(2, f(2));
    match node {
        Node::Prim3(p) => each(&|i| p.mirror_symmetric(i)),
        // (a 2D field ignores z)
        Node::Prim2(p) => each(&|i| i == 2 || p.mirror_symmetric(i)),
        Node::Union(list) => list.iter().fold(7, |m, c| m & of(c)),
        Node::Combine { a, b, .. } => of(a) & of(b),
        Node::Round { a, .. }
        | Node::Onion { a, .. }
        | Node::Scale { a, .. }
        | Node::ScaleXyz { a, .. }
        | Node::Elongate { a, .. }
        | Node::Repeat { a, .. }
        | Node::RepeatLimited { a, .. }
        | Node::Tag { a, .. } => of(a),
        // (the 2D x is the distance from the y axis: x and z always)
        Node::Revolve { a, .. } => 0b101 | (of(a) & 0b010),
        Node::Extrude { a, .. } => 0b100 | (of(a) & 0b011),
        Node::Translate { a, v } => of(a) & each(&|i| v[i] == 0.0),
        // a rotation about an axis commutes with mirroring it
        Node::Rotate { a, inv, .. } => {
            of(a) & each(&|i| (0..3).all(|j| j == i || (inv[i][j] == 0.0 && inv[j][i] == 0.0)))
        }
        Node::Mirror { a, axes } => of(a) | each(&|i| axes.has(i)),
        // the copies turn about the up axis and fold about the sector's centre line
        Node::RepeatPolar { a, .. } => {
            let (up, across) = if dim == Dim::D2 { (2, 1) } else { (1, 2) };
            of(a) & (bit(up, true) | bit(across, true))
        }
        Node::Fractal(_) | Node::Twist { .. } | Node::Bend { .. } | Node::Displace { .. } | Node::Invalid(_) => 0,
    }
}

/// Where along one axis a shape changes: an interval of the axis that holds
/// every part of it that a move along the axis changes (a copy of it is moved
/// so), empty where nothing does (a floor along x, a cylinder along its axis).
/// For a bounded shape its bounds; for an unbounded one, the span of its parts
/// that are not unchanged along the axis, where that is known (a floor with
/// columns on it: the columns'), else the whole axis.
///
/// What a repetition needs it for: where a part is a union, blend or
/// intersection (a combination that grows with each of its values) of parts
/// unchanged along the axis and others, its copies differ only in those others,
/// and the copy nearest a point is that of their nearest one, so the cells
/// their span reaches are the ones to evaluate ([`CellCopies`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Span {
    pub lo: f32,
    pub hi: f32,
}

impl Span {
    /// Unchanged along the axis.
    pub const NONE: Span = Span { lo: f32::INFINITY, hi: f32::NEG_INFINITY };
    /// Changing anywhere along it (or not known).
    pub const ALL: Span = Span { lo: f32::NEG_INFINITY, hi: f32::INFINITY };

    fn is_none(self) -> bool {
        self == Span::NONE
    }

    fn is_finite(self) -> bool {
        self.lo.is_finite() && self.hi.is_finite()
    }

    fn hull(self, o: Span) -> Span {
        Span { lo: self.lo.min(o.lo), hi: self.hi.max(o.hi) }
    }

    /// The span moved, scaled or grown (none stays none).
    fn map(self, f: impl Fn(f32, f32) -> (f32, f32)) -> Span {
        if self.is_none() {
            return self;
        }
        let (a, b) = f(self.lo, self.hi);
        Span { lo: a.min(b), hi: a.max(b) }
    }
}

/// Per set of axes and per axis in it, where the shape's parts that change
/// along some axis of the set lie (their [`Span`]s): the set `{i}` gives where
/// the shape changes along `i` ([`Varying::along`]). A turned part needs the
/// others: a move along a world axis is a move along a mix of the part's axes,
/// and a part unchanged along one of them (a tube along x) is one that changes
/// along the mix, without end along x. Rejected: one span per axis, weighed
/// through the turn (a tube along x beside a ball has the ball's x span; turned,
/// the tube's copies were lost and the field read 6.87 where a tube was 2.63 away).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Varying([[Span; 3]; 7]);

impl Varying {
    /// Nothing known: changing everywhere along every axis.
    pub const ALL: Varying = Varying([[Span::ALL; 3]; 7]);

    /// The span along axis `j` of the parts that change along some axis of `set`
    /// (a bit set of axes, `j` one of them).
    fn get(&self, set: u8, j: usize) -> Span {
        self.0[set as usize - 1][j]
    }

    /// Where the shape changes along axis `i`.
    pub fn along(&self, i: usize) -> Span {
        self.get(1 << i, i)
    }

    /// Whether no part changes along any axis of `set`.
    fn unchanged(&self, set: u8) -> bool {
        axes_of(set).all(|k| self.get(set, k).is_none())
    }
}

/// The axes of a bit set of axes.
fn axes_of(set: u8) -> impl Iterator<Item = usize> {
    (0..3).filter(move |k| set >> k & 1 == 1)
}

/// A turn's matrix within this of a quarter turn's is snapped to it
/// ([`Sdf::rotate_quat`]): that rounding (a turn through its quaternion leaves
/// 1.2e-7, an ulp of 1, where 0 was meant) is not a tilt. Evaluated as it is
/// bounded.
const TILT: f32 = 5e-7;

/// A turn's matrix entries below this are 0: two roundings of 1, what a
/// product of turns leaves where 0 was meant (below [`TILT`], so that a real
/// turn of 0.00002°, a sine of 3.5e-7, is kept).
const ROUNDING_OF_ZERO: f32 = 2.5e-7;

/// The box of `s` turned by `m`, such that a rounding after the turn stays in
/// it grown by the radius. The box turned as a box does for a field exact
/// outside (its sets grow by a ball, which a turn keeps), not for one that
/// grows faster off its surface: an intersection's sets grow from where its
/// parts meet, which a turned box of that meeting no longer holds (a lens of
/// spheres that do not meet, turned 45° and rounded, reached 0.69 past it). So
/// combinations and the operations above them are turned through their parts,
/// as their own boxes are made from their parts' (`Sdf::combine`).
///
/// `m` may stretch as well as turn (a non-uniform scale within), by at most
/// `sigma`: the box holds the part mapped by `m`, and its sets mapped, grown
/// by `sigma` times their growth (so a rounding within grows the box by
/// `sigma` times its radius).
fn turned_bounds(s: &Sdf, m: glam::Mat3, sigma: f32) -> Aabb {
    // (a field exact outside, in a box that holds something, turns as its box:
    // the walk goes only as deep as parts that are not)
    let b = s.bounds();
    if s.exactness() >= Exactness::ExactOutside && !b.min.cmpgt(b.max).any() {
        return b.transform(m);
    }
    let turn = |a: &Sdf| turned_bounds(a, m, sigma);
    match s.node() {
        Node::Combine { op, a, b, k } => {
            let (ta, tb) = (turn(a), turn(b));
            match op {
                CombineOp::Intersect | CombineOp::ChamferIntersect | CombineOp::RoundIntersect => ta.intersect(&tb),
                CombineOp::SmoothIntersect => ta.intersect(&tb).expand(sigma * k),
                CombineOp::Subtract | CombineOp::ChamferSubtract | CombineOp::RoundSubtract => ta,
                CombineOp::SmoothSubtract => ta.expand(sigma * k),
                CombineOp::Xor => ta.union(&tb),
                _ => ta.union(&tb).expand(sigma * k),
            }
        }
        Node::Union(parts) => parts.iter().map(turn).reduce(|a, b| a.union(&b)).unwrap_or(s.bounds().transform(m)),
        Node::Round { a, r } => turn(a).expand(sigma * r),
        Node::Onion { a, t } => turn(a).expand(sigma * t),
        Node::Translate { a, v } => turn(a).translate(m * *v),
        Node::Scale { a, s: f } => turn(a).scale(Vec3::splat(*f)),
        Node::Tag { a, .. } => turn(a),
        // (a turn within: one turn, through its part)
        Node::Rotate { a, inv, .. } => turned_bounds(a, m * glam::Mat3::from_cols_array_2d(inv), sigma),
        // (a stretch within: the part's sets, read in its units (the field is
        // its value times the largest factor), mapped through the stretch)
        Node::ScaleXyz { a, s: f } => {
            let most = if a.dim() == Dim::D2 { f.x.max(f.y) } else { f.max_element() };
            turned_bounds(a, m * glam::Mat3::from_diagonal(*f), sigma * most)
        }
        // (the part and its mirror images, each a turn through the part)
        Node::Mirror { a, axes } => (0..8u8)
            .filter(|f| (0..3).all(|i| f >> i & 1 == 0 || axes.has(i)))
            .map(|f| {
                let flip = Vec3::from_array(std::array::from_fn(|i| if f >> i & 1 == 1 { -1.0 } else { 1.0 }));
                turned_bounds(a, m * glam::Mat3::from_diagonal(flip), sigma)
            })
            .reduce(|x, y| x.union(&y))
            .unwrap_or(s.bounds().transform(m)),
        Node::Displace { a, noise, amp } => turn(a).expand(sigma * amp.abs() * noise.amplitude()),
        // (the part grown by the copies' reach, turned)
        Node::RepeatLimited { a, period, count } => {
            let g = Aabb::centered(*period * *count).transform(m).max;
            let t = turn(a);
            Aabb::new(t.min - g, t.max + g)
        }
        // (the part grown by the box of half extents h, turned)
        Node::Elongate { a, h } => {
            let g = Aabb::centered(*h).transform(m).max;
            let t = turn(a);
            Aabb::new(t.min - g, t.max + g)
        }
        _ => s.bounds().transform(m),
    }
}

/// The [`Varying`] of `node` (with bounds `bounds`), from its children's.
fn variation(node: &Node, bounds: &Aabb) -> Varying {
    let mut out = Varying([[Span::NONE; 3]; 7]);
    for set in 1..=7u8 {
        for j in axes_of(set) {
            out.0[set as usize - 1][j] = span_of(node, bounds, set, j);
        }
    }
    out
}

/// One entry of [`variation`]: along axis `j`, the parts of `node` that change
/// along some axis of `set`.
fn span_of(node: &Node, bounds: &Aabb, set: u8, j: usize) -> Span {
    // (an empty box, of parts that do not meet, is still a span: a rounding or a
    // shell grows the parts' field back into a shape there)
    let (lo, hi) = (bounds.min[j], bounds.max[j]);
    if lo.is_finite() && hi.is_finite() {
        return Span { lo: lo.min(hi), hi: lo.max(hi) };
    }
    let of = |a: &Sdf, s: u8, k: usize| a.0.varying.get(s, k);
    let or_all = |unchanged: bool| if unchanged { Span::NONE } else { Span::ALL };
    match node {
        // a primitive without end: unchanged along the axes it does not depend on
        Node::Prim3(Prim3::Plane { n, .. }) => or_all(axes_of(set).all(|k| n[k] == 0.0)),
        Node::Prim3(Prim3::Cylinder { .. }) => or_all(set == 0b010),
        // (a 2D field ignores z)
        Node::Prim2(Prim2::HalfPlane { n, .. }) => or_all(axes_of(set).all(|k| k == 2 || n[k] == 0.0)),
        Node::Prim2(_) => or_all(set == 0b100),
        Node::Union(list) => list.iter().fold(Span::NONE, |v, c| v.hull(of(c, set, j))),
        Node::Combine { op, a, b, .. } => match op {
            // (growing with each value: the copy nearest is the nearest copy of a part)
            CombineOp::Intersect
            | CombineOp::SmoothUnion
            | CombineOp::SmoothIntersect
            | CombineOp::ChamferUnion
            | CombineOp::ChamferIntersect
            | CombineOp::RoundUnion
            | CombineOp::RoundIntersect => of(a, set, j).hull(of(b, set, j)),
            // (falling with the part cut away: only one unchanged along the axes)
            CombineOp::Subtract | CombineOp::SmoothSubtract | CombineOp::ChamferSubtract | CombineOp::RoundSubtract => {
                if b.0.varying.unchanged(set) {
                    of(a, set, j)
                } else {
                    Span::ALL
                }
            }
            CombineOp::Xor => or_all(a.0.varying.unchanged(set) && b.0.varying.unchanged(set)),
        },
        Node::Round { a, r } => of(a, set, j).map(|lo, hi| (lo - r, hi + r)),
        Node::Elongate { a, h } => of(a, set, j).map(|lo, hi| (lo - h[j], hi + h[j])),
        Node::Onion { a, .. } => or_all(a.0.varying.unchanged(set)),
        Node::Translate { a, v } => of(a, set, j).map(|lo, hi| (lo + v[j], hi + v[j])),
        Node::Scale { a, s } => of(a, set, j).map(|lo, hi| (lo * s, hi * s)),
        Node::ScaleXyz { a, s } => of(a, set, j).map(|lo, hi| (lo * s[j], hi * s[j])),
        Node::Mirror { a, axes } if axes.has(j) => of(a, set, j).map(|lo, hi| {
            let m = lo.abs().max(hi.abs());
            (-m, m)
        }),
        Node::Tag { a, .. } | Node::Mirror { a, .. } => of(a, set, j),
        // the part's point is `inv · p`: a move along world axis i moves it by
        // column i, along the part's axes k where inv[k][i] is not 0; world
        // coordinate j is the part's point weighed by column j
        Node::Rotate { a, inv, .. } => {
            // (a quarter turn's rounding was taken out when the turn was made)
            let column = |i: usize| (0..3).filter(move |&k| inv[k][i] != 0.0);
            let local = axes_of(set).flat_map(column).fold(0u8, |m, k| m | 1 << k);
            if local == 0 || a.0.varying.unchanged(local) {
                return Span::NONE;
            }
            column(j).fold(Span { lo: 0.0, hi: 0.0 }, |v, k| {
                let (w, sk) = (inv[k][j], of(a, local, k));
                if sk.is_none() || !sk.is_finite() {
                    return Span::ALL;
                }
                let (x, y) = (w * sk.lo, w * sk.hi);
                Span { lo: v.lo + x.min(y), hi: v.hi + x.max(y) }
            })
        }
        // a repetition's copies reach without end along its axes
        // (a limited one's, as far as its last copies)
        Node::Repeat { a, period } | Node::RepeatLimited { a, period, .. } => {
            let reach = match node {
                Node::RepeatLimited { count, .. } => period[j] * count[j],
                _ if period[j] > 0.0 => f32::INFINITY,
                _ => 0.0,
            };
            if a.0.varying.unchanged(set) { Span::NONE } else { of(a, set, j).map(|lo, hi| (lo - reach, hi + reach)) }
        }
        // (z bounded: its entries are the bounds'; x and y as the 2D part's, which
        // changes along z where it changes at all)
        Node::Extrude { a, .. } => of(a, if set & 0b100 != 0 { 0b111 } else { set }, j),
        // the copies turn about the up axis: across it, within the radius of the
        // part's span across (its two axes mixed); along it, as the part
        Node::RepeatPolar { a, .. } => {
            let (u, v, up) = if a.dim() == Dim::D2 { (0, 1, 2) } else { (0, 2, 1) };
            let across = (1 << u) | (1 << v);
            let local = if set & across != 0 { across } else { 0 } | (set & (1 << up));
            if a.0.varying.unchanged(local) {
                return Span::NONE;
            }
            if j == up {
                return of(a, local, up);
            }
            let (su, sv) = (of(a, local, u), of(a, local, v));
            if !(su.is_finite() && sv.is_finite()) {
                return Span::ALL;
            }
            let r = su.lo.abs().max(su.hi.abs()).hypot(sv.lo.abs().max(sv.hi.abs()));
            Span { lo: -r, hi: r }
        }
        // the profile's x is the distance from the y axis, less the offset: across
        // y, within the radius its span reaches; along y, as the profile's y
        Node::Revolve { a, offset } => {
            let local = if set & 0b101 != 0 { 0b001 } else { 0 } | if set & 0b010 != 0 { 0b010 } else { 0 };
            if a.0.varying.unchanged(local) {
                return Span::NONE;
            }
            if j == 1 {
                return of(a, local, 1);
            }
            let sx = of(a, local, 0);
            if !sx.is_finite() {
                return Span::ALL;
            }
            let r = (sx.hi + offset).abs().max((sx.lo + offset).abs());
            Span { lo: -r, hi: r }
        }
        // (the rest bend or displace the point: not known; where they are
        // bounded, the bounds above hold it)
        Node::Twist { .. }
        | Node::Bend { .. }
        | Node::Displace { .. }
        | Node::Prim3(_)
        | Node::Fractal(_)
        | Node::Invalid(_) => Span::ALL,
    }
}

/// The most copies of its part a repetition evaluates along one axis (see
/// [`Sdf::repeat`]): a part that reaches over more cells is refused.
pub const MAX_CELL_COPIES: usize = 8;

/// The most copies of its part a polar repetition evaluates where each point
/// needs all of them (a part around the axis, not symmetric about its sector's
/// centre line): more copies of one are refused.
pub const MAX_POLAR_COPIES: usize = 32;

/// Along one axis of a repetition, the cells, counted from the point's own,
/// whose copies of the part are evaluated: `pos` for a point on the positive
/// side of its cell (folded coordinate q ≥ 0), `neg` for one on the negative
/// side, of one length (the shorter padded with its last cell).
///
/// Which copies can be nearest: copy n (the part moved by n periods c) is never
/// nearer than copy n − 1 where all of it lies at least c/2 ahead of the point,
/// nor than copy n + 1 where all of it lies c/2 behind. For a part spanning
/// [lo, hi] that leaves, for 0 ≤ q ≤ c/2, the n with −1/2 − hi/c < n < 1 − lo/c
/// (for q < 0, −1 − hi/c < n < 1/2 − lo/c): {0, 1} and {0, −1} for a part
/// within its cell, other cells for one moved off the origin, more for one
/// larger than its cell. A part mirror-symmetric across the axis and within its
/// cell, or convex, is nearest in the point's own cell (see `own_cell`), so
/// `[0]`. For a part without end along the axis, all of this holds of what in
/// it changes along the axis ([`Span`]): a floor under balls is the balls.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct CellCopies {
    pub pos: Vec<f32>,
    pub neg: Vec<f32>,
}

impl CellCopies {
    /// The point's own cell only.
    pub(crate) fn own() -> CellCopies {
        CellCopies { pos: vec![0.0], neg: vec![0.0] }
    }

    /// The cells for a part spanning `lo..hi` along an axis of period `c` (see
    /// the type's docs), or the number of them, past [`MAX_CELL_COPIES`].
    fn of(lo: f32, hi: f32, c: f32) -> Result<CellCopies, usize> {
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Ok(CellCopies { pos: vec![0.0, 1.0], neg: vec![0.0, -1.0] });
        }
        CellCopies::span(lo as f64 / c as f64, hi as f64 / c as f64)
    }

    /// The cells for a part spanning `lo..hi` periods (f64 for a part far out).
    fn span(lo: f64, hi: f64) -> Result<CellCopies, usize> {
        // (the whole numbers strictly between a and b)
        let between = |a: f64, b: f64| -> Vec<f64> {
            let (first, last) = (a.floor() + 1.0, b.ceil() - 1.0);
            let n = (last - first + 1.0).clamp(0.0, 1e6) as usize;
            (0..n).map(|k| first + k as f64).collect()
        };
        let pos = between(-0.5 - hi, 1.0 - lo);
        let neg = between(-1.0 - hi, 0.5 - lo);
        let n = pos.len().max(neg.len());
        if n > MAX_CELL_COPIES {
            return Err(n);
        }
        let pad = |mut v: Vec<f64>| {
            let last = v.last().copied().unwrap_or(0.0);
            v.resize(n, last);
            v.into_iter().map(|x| x as f32).collect()
        };
        Ok(CellCopies { pos: pad(pos), neg: pad(neg) })
    }

    /// How many copies: the same for both sides.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
}

/// Per axis, the cells whose copies a repetition evaluates ([`CellCopies`]):
/// the point's own on an axis it does not repeat on (a limited one: with no
/// copy beside the first), or where its part is mirror-symmetric.
pub(crate) fn cell_copies(node: &Node) -> [CellCopies; 3] {
    let of = |a: &Sdf, period: Vec3, limited: bool, repeats: &dyn Fn(usize) -> bool| {
        std::array::from_fn(|i| {
            if !repeats(i) || own_cell(a, i, period[i], limited) {
                return CellCopies::own();
            }
            // (a part reaching too far was refused when the repetition was built)
            let v = a.0.varying.along(i);
            CellCopies::of(v.lo, v.hi, period[i]).unwrap_or_else(|_| CellCopies::own())
        })
    };
    match node {
        Node::Repeat { a, period } => of(a, *period, false, &|i| period[i] > 0.0),
        Node::RepeatLimited { a, period, count } => of(a, *period, true, &|i| period[i] > 0.0 && count[i] > 0.0),
        _ => std::array::from_fn(|_| CellCopies::own()),
    }
}

/// Whether a repeated part is always nearest in the point's own cell along axis
/// `i` (period `c`): where it does not change along the axis (every copy is the
/// same), or is mirror-symmetric across it and what changes lies within its
/// cell (mirroring about the plane halfway to copy n maps copy n onto copy 0,
/// which lies on the point's side), or is convex (the distance to a convex set
/// moved along the axis is convex in the move, and symmetric about the point's
/// own cell, so it is least there). Not for a symmetric part wider than its
/// cell that is not convex: a ring's neighbour can hold the point.
///
/// A symmetric part that changes without end along the axis (a zigzag of
/// tilted planes) is taken in its own cell by an unlimited repetition: the
/// shader's fold, continuous there and a bound of the shape it draws, for
/// there is no finite set of copies to take. A limited one refuses it
/// ([`too_many_copies`]): past its last copy the fold would cut the part.
fn own_cell(a: &Sdf, i: usize, c: f32, limited: bool) -> bool {
    let v = a.0.varying.along(i);
    if v.is_none() {
        return true;
    }
    let within = v.lo >= -0.5 * c && v.hi <= 0.5 * c;
    a.mirror_symmetric(i) && (within || a.convex() || (!v.is_finite() && !limited))
}

/// A repetition's part that reaches over more than [`MAX_CELL_COPIES`] cells
/// along an axis it repeats on: the error that names it.
fn too_many_copies(shape: &'static str, a: &Sdf, period: Vec3, repeats: impl Fn(usize) -> bool) -> Option<Sdf> {
    // (an invalid part's own error is the one told)
    if a.error().is_some() {
        return None;
    }
    let limited = shape == "repeat_limited";
    (0..3).filter(|&i| repeats(i) && !own_cell(a, i, period[i], limited)).find_map(|i| {
        let axis = ["x", "y", "z"][i];
        let v = a.0.varying.along(i);
        // a part that changes without end along the axis: no set of copies holds the nearest
        if !v.is_finite() {
            return Some(invalid(FieldError::BadParam {
                shape,
                param: "part",
                rule: "bounded along an axis it repeats on, unchanged along it (a floor along x), or for an unlimited repetition mirror-symmetric across it: the copies of a part without end, such as a tilted plane, cannot be counted",
                value: format!("a part not known to change only within a bounded span along {axis}"),
            }));
        }
        let n = CellCopies::of(v.lo, v.hi, period[i]).err()?;
        // (a part of parts that do not meet holds no surface, but its field, which
        // an outer rounding grows back, changes across the gap between them)
        let b = a.bounds();
        let what = if b.min[i] > b.max[i] { "is empty (its parts do not meet) and its field changes over" } else { "spans" };
        Some(invalid(FieldError::BadParam {
            shape,
            param: "period",
            rule: "wide enough that a point needs at most 8 copies of the part along an axis (a part off the origin: move it after repeating, not before)",
            value: format!(
                "{} along {axis}, where the part {what} {}..{}: {n} copies",
                error::num(period[i]),
                error::num(v.lo),
                error::num(v.hi)
            ),
        }))
    })
}

/// The sectors, counted from the point's own, whose copies of its part a
/// polar repetition of `n` evaluates ([`CellCopies`], in sectors of 2π/n), or
/// how many a point would need, past [`MAX_CELL_COPIES`].
///
/// As along a line: rotating a copy that lies between half a sector and half a
/// turn ahead of the point back by one sector brings it nearer (the angle
/// between the two shrinks), so the copies that can be nearest are those of
/// the sectors the part's angles reach, by the same rule with angles for
/// lengths. A part symmetric about the sector's centre line and within its
/// sector is nearest in the point's own sector (mirroring about the line
/// halfway to copy k maps copy k onto copy 0, on the point's side; not for
/// one wider than its sector, convex or not); one whose box holds the axis
/// spans every angle, and then all `n` copies are evaluated (at most
/// [`MAX_POLAR_COPIES`]).
pub(crate) fn polar_copies(a: &Sdf, n: u32) -> Result<CellCopies, usize> {
    let (u, v) = if a.dim() == Dim::D2 { (0, 1) } else { (0, 2) };
    let b = a.bounds();
    // (a symmetric part is nearest in the point's own sector where it lies
    // within it: its box off the axis, on +x, within ±180°/n)
    let half = std::f32::consts::PI / n.max(1) as f32;
    let within =
        b.min[u] > 0.0 && [b.min[v], b.max[v]].iter().all(|&w| w.is_finite() && w.atan2(b.min[u]).abs() <= half);
    if n <= 1 || (a.mirror_symmetric(v) && within) {
        return Ok(CellCopies::own());
    }
    let all = || {
        if n as usize > MAX_POLAR_COPIES {
            return Err(n as usize);
        }
        let every: Vec<f32> = (0..n).map(|k| k as f32).collect();
        Ok(CellCopies { pos: every.clone(), neg: every })
    };
    let (lo, hi) = (Vec2::new(b.min[u], b.min[v]), Vec2::new(b.max[u], b.max[v]));
    let finite = lo.is_finite() && hi.is_finite() && lo.cmple(hi).all();
    // (a box that holds or touches the axis: every angle)
    if !finite || (lo.x <= 0.0 && hi.x >= 0.0 && lo.y <= 0.0 && hi.y >= 0.0) {
        return all();
    }
    // the angles of the box's corners, about the angle of its centre (all within
    // half a turn of it: the box does not hold the axis)
    let centre = ((lo + hi) * 0.5).to_angle() as f64;
    let turn = std::f64::consts::TAU;
    let angles = [lo, hi, Vec2::new(lo.x, hi.y), Vec2::new(hi.x, lo.y)].map(|c| {
        let d = c.to_angle() as f64 - centre;
        centre + (d + 0.5 * turn).rem_euclid(turn) - 0.5 * turn
    });
    let sector = turn / n as f64;
    let first = angles.iter().copied().fold(f64::INFINITY, f64::min) / sector;
    let last = angles.iter().copied().fold(f64::NEG_INFINITY, f64::max) / sector;
    match CellCopies::span(first, last) {
        Ok(c) if c.len() < n as usize => Ok(c),
        Err(k) if k < n as usize => Err(k),
        _ => all(),
    }
}
/// The most ops a union records per part: a min, a steeper part rescaled first.
const UNION_OPS: usize = 3;

/// An upper bound on the tape ops `node` records itself, its children apart
/// (a test holds the sums to compiled tapes of random fields): a primitive's
/// formula, a transform's change of point, a combination's formula.
fn own_ops(node: &Node) -> usize {
    match node {
        Node::Prim3(p) => p.ops(),
        Node::Prim2(p) => p.ops(),
        Node::Fractal(f) => f.ops(),
        Node::Union(list) => UNION_OPS * list.len(),
        Node::Combine { .. } => 24,
        Node::Round { .. } | Node::Onion { .. } | Node::Translate { .. } | Node::Mirror { .. } | Node::Tag { .. } => 4,
        Node::Scale { .. } | Node::ScaleXyz { .. } => 6,
        Node::Rotate { .. } => 20,
        Node::Revolve { .. }
        | Node::Extrude { .. }
        | Node::Elongate { .. }
        | Node::Twist { .. }
        | Node::Bend { .. } => 16,
        // (the cell's point per axis, and the min over the copies)
        Node::Repeat { .. } | Node::RepeatLimited { .. } => {
            let cells = cell_copies(node);
            let sum = cells.iter().map(CellCopies::len).sum::<usize>();
            let product = cells.iter().map(CellCopies::len).product::<usize>();
            // (per axis its cell and each copy's coordinate; per copy a min and a weights select)
            24 + 8 * sum + 3 * product
        }
        Node::RepeatPolar { a, n } => 48 + 12 * polar_copies(a, *n).map_or(1, |c| c.len()),
        Node::Displace { noise, .. } => 8 + 8 * noise.octaves as usize,
        Node::Invalid(_) => 1,
    }
}

/// How many times a node evaluates each child: a repetition once per copy it
/// may need (the product over its axes of [`CellCopies::len`]; a polar one,
/// its sectors' from [`polar_copies`]), anything else once.
fn copies(node: &Node) -> usize {
    match node {
        Node::Repeat { .. } | Node::RepeatLimited { .. } => cell_copies(node).iter().map(CellCopies::len).product(),
        Node::RepeatPolar { a, n } => polar_copies(a, *n).map_or(1, |c| c.len()),
        _ => 1,
    }
}

/// What makes a field steep, most often.
const STEEP: &str = "at most 1e6 (a smaller twist, bend, stretch, frequency or amplitude)";

fn too_steep_as(shape: &'static str, rule: &'static str, l: f32) -> Sdf {
    invalid(FieldError::BadParam { shape, param: "Lipschitz bound", rule, value: error::num(l) })
}

pub(crate) fn invalid(e: FieldError) -> Sdf {
    Sdf(Arc::new(SdfNode {
        node: Node::Invalid(e),
        dim: Dim::D3,
        exact: Exactness::Bound,
        lipschitz: 1.0,
        steepest: 1.0,
        bounds: Aabb::EVERYTHING,
        depth: 1,
        count: 1,
        ops: 1,
        symmetric: 0,
        varying: Varying::ALL,
    }))
}

/// Wrap a parameter check: `Err` becomes an invalid node.
macro_rules! try_sdf {
    ($e:expr) => {
        if let Err(e) = $e {
            return invalid(e);
        }
    };
}

impl Sdf {
    pub(crate) fn from_node(node: Node, dim: Dim, exact: Exactness, lipschitz: f32, bounds: Aabb) -> Sdf {
        let children = node_children(&node);
        if let Some(e) = children.iter().find_map(|c| c.error()) {
            return invalid(e.clone());
        }
        // a marcher divides its steps by L: beyond this bound it would never arrive
        if !(lipschitz.is_finite() && lipschitz <= MAX_LIPSCHITZ) {
            return too_steep(&node, lipschitz);
        }
        let depth = 1 + children.iter().map(|c| c.0.depth).max().unwrap_or(0);
        if depth > MAX_DEPTH {
            return invalid(FieldError::TooDeep(MAX_DEPTH));
        }
        // (a repetition evaluates its part once per copy it may need: nested
        // repetitions of a part off centre multiply, and the limit bounds that too)
        let count = children.iter().fold(1usize, |n, c| n.saturating_add(c.0.count.saturating_mul(copies(&node))));
        if count > MAX_NODES {
            return invalid(FieldError::TooLarge(MAX_NODES));
        }
        let ops = children.iter().fold(own_ops(&node), |n, c| n.saturating_add(c.0.ops.saturating_mul(copies(&node))));
        if ops > MAX_TAPE_OPS {
            return invalid(FieldError::TooLong(MAX_TAPE_OPS));
        }
        let steepest = match (&node, children.as_slice()) {
            // a min or max of parts: the steepest part's (as the plain min or max)
            (Node::Combine { op, .. }, _) if !op.has_radius() => {
                children.iter().map(|c| c.0.steepest).fold(lipschitz, f32::max)
            }
            // an op that reads its part's value was given its unrescaled bound
            (Node::Combine { .. } | Node::Round { .. } | Node::Onion { .. } | Node::Displace { .. }, _) => lipschitz,
            // an op on one part scales its bound by a factor (or adds nothing):
            // the same factor on the part's unrescaled bound
            (_, [c]) if c.0.lipschitz > 0.0 => lipschitz * (c.0.steepest / c.0.lipschitz),
            _ => lipschitz,
        };
        if !(steepest.is_finite() && steepest <= MAX_LIPSCHITZ) {
            return too_steep(&node, steepest);
        }
        let symmetric = symmetry(&node, dim);
        let varying = variation(&node, &bounds);
        // (an estimate anywhere below is an estimate: a min or a move of a
        // fractal's value is not proved to bound its distance either)
        let exact = if children.iter().any(|c| c.0.exact == Exactness::Estimate) { Exactness::Estimate } else { exact };
        Sdf(Arc::new(SdfNode { node, dim, exact, lipschitz, steepest, bounds, depth, count, ops, symmetric, varying }))
    }

    /// A 3D primitive (validated).
    pub fn prim3(p: Prim3) -> Sdf {
        try_sdf!(p.validate());
        let (exact, l, b) = (p.exactness(), p.lipschitz(), p.bounds());
        Sdf::from_node(Node::Prim3(p), Dim::D3, exact, l, b)
    }

    /// A 2D primitive (validated).
    pub fn prim2(p: Prim2) -> Sdf {
        try_sdf!(p.validate());
        let (exact, l, b) = (p.exactness(), p.lipschitz(), p.bounds());
        Sdf::from_node(Node::Prim2(p), Dim::D2, exact, l, b)
    }

    pub(crate) fn invalid(e: FieldError) -> Sdf {
        invalid(e)
    }

    pub(crate) fn node(&self) -> &Node {
        &self.0.node
    }

    /// The first error in this field's construction, if any.
    pub fn error(&self) -> Option<&FieldError> {
        match &self.0.node {
            Node::Invalid(e) => Some(e),
            _ => None,
        }
    }

    /// `Ok` if every parameter in the field was valid, else the first error.
    pub fn check(&self) -> Result<(), FieldError> {
        self.error().map_or(Ok(()), |e| Err(e.clone()))
    }

    /// 2D or 3D.
    pub fn dim(&self) -> Dim {
        self.0.dim
    }

    /// Whether the value is an exact distance ([`Exactness`]).
    pub fn exactness(&self) -> Exactness {
        self.0.exact
    }

    /// Whether the value is the exact signed distance everywhere.
    pub fn is_exact(&self) -> bool {
        self.0.exact == Exactness::Exact
    }

    /// A Lipschitz bound L: |f(p) − f(q)| ≤ L·|p − q|. A marcher that divides its
    /// steps by L never steps through the surface.
    pub fn lipschitz(&self) -> f32 {
        self.0.lipschitz
    }

    /// Whether the field is known to be unchanged by mirroring axis `axis`
    /// (0 = x): `false` where it is not, or where that is not known (a rotation
    /// about another axis, a twist, noise). The domain repetitions fold every
    /// point into one cell; a part that is symmetric there is nearest to the
    /// point in that cell, one that is not may be nearer in the neighbouring
    /// cell, which is then evaluated too.
    pub(crate) fn mirror_symmetric(&self, axis: usize) -> bool {
        self.0.symmetric >> axis & 1 == 1
    }

    /// Whether the shape is known to be a convex set: a convex primitive, moved,
    /// turned, scaled, rounded or extruded, or an intersection of such (`false`
    /// where it is not, or not known). A convex shape symmetric across an axis
    /// is nearest, among its copies along that axis, in the point's own cell.
    pub(crate) fn convex(&self) -> bool {
        match self.node() {
            Node::Prim3(p) => p.convex(),
            Node::Prim2(p) => p.convex(),
            Node::Translate { a, .. }
            | Node::Rotate { a, .. }
            | Node::Scale { a, .. }
            | Node::ScaleXyz { a, .. }
            | Node::Round { a, .. }
            | Node::Extrude { a, .. }
            | Node::Tag { a, .. } => a.convex(),
            Node::Combine { op: CombineOp::Intersect, a, b, .. } => a.convex() && b.convex(),
            _ => false,
        }
    }

    /// The field's Lipschitz bound as if no `min` or `max` rescaled its parts:
    /// the largest factor by which steps are divided anywhere. A union (or
    /// `min`/`max` combination) takes the bound of its flattest part and rescales
    /// steeper parts to it, so that one squashed or twisted shape does not slow
    /// the floor beside it; but near the steep part rays still march in steps of
    /// `f / L` with this L, and stop where `f / L < ε`, in front of its surface.
    /// An op that reads the value itself (`round`, `onion`, `displace`, the
    /// smooth, chamfer and round blends) reads the plain `min`/`max` below it, so
    /// its shape does not depend on what else the union holds: its bound is this.
    pub fn steepest(&self) -> f32 {
        self.0.steepest
    }

    /// The part that makes this field steeper than `above` ([`steepest`](Self::steepest)):
    /// going down through the steepest part at every node, of the parts steeper
    /// than `above`, the one whose own operation (a non-uniform scale, a twist,
    /// a blend of blends) raised the bound the most (the deepest of equals);
    /// `None` if no part is that steep. (A squash to L = 101 twisted to 4043
    /// is the twist's; a translate raises nothing.)
    pub fn steep_part(&self, above: f32) -> Option<Sdf> {
        if above.is_nan() || self.steepest() <= above {
            return None;
        }
        let (mut at, mut best) = (self.clone(), None::<(f32, Sdf)>);
        loop {
            let children = node_children(at.node());
            let steeper = children.iter().max_by(|a, b| a.steepest().total_cmp(&b.steepest())).copied();
            // (what this node's own operation added to its steepest part's bound)
            let raise = at.steepest() - steeper.map_or(1.0, |c| c.steepest());
            if best.as_ref().is_none_or(|(r, _)| raise >= *r) {
                best = Some((raise, at.clone()));
            }
            match steeper.filter(|c| c.steepest() > above) {
                Some(c) => at = c.clone(),
                None => return best.map(|(_, s)| s),
            }
        }
    }

    /// A box that holds the surface (infinite for unbounded shapes).
    pub fn bounds(&self) -> Aabb {
        self.0.bounds
    }

    /// Where along axis `k` the shape's surface lies, as far as that is finite,
    /// for fitting a view to it: its bounds; for a union with parts without
    /// end (a ground line beside circles), the hull of its parts' spans, a
    /// part without end along the axis adding only the end it has, and a plane
    /// or half-plane across the axis its edge. `None` where nothing on the axis
    /// is finite. Not a bound of the shape: a view fitted to it need not hold
    /// all of a part without end. Rejected for fitting: the bounds alone,
    /// infinite with a ground line in the union, which fitted a default view
    /// and left the circles out of it.
    pub fn finite_span(&self, k: usize) -> Option<(f32, f32)> {
        let b = self.bounds();
        let (lo, hi) = (b.min[k].min(b.max[k]), b.min[k].max(b.max[k]));
        // (a plane's edge along its normal, where that is the axis)
        let edge = |n: &[f32], h: f32| {
            let l = n.iter().map(|v| v * v).sum::<f32>().sqrt();
            let along = n.iter().enumerate().all(|(i, v)| i == k || *v == 0.0) && n[k] != 0.0;
            along.then(|| -h * l / n[k]).filter(|e| e.is_finite()).map(|e| (e, e))
        };
        match (lo.is_finite(), hi.is_finite(), self.node()) {
            (true, true, _) => Some((lo, hi)),
            (_, _, Node::Union(parts)) => {
                parts.iter().filter_map(|c| c.finite_span(k)).reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
            }
            (_, _, Node::Tag { a, .. }) => a.finite_span(k),
            (true, false, _) => Some((lo, lo)),
            (false, true, _) => Some((hi, hi)),
            (_, _, Node::Prim2(Prim2::HalfPlane { n, h })) if k < 2 => edge(&n.to_array(), *h),
            (_, _, Node::Prim3(Prim3::Plane { n, h })) => edge(&n.to_array(), *h),
            _ => None,
        }
    }

    /// Number of graph nodes, as compiling visits them: a shared node once per
    /// use, a repeated part once per copy it evaluates (see [`Sdf::repeat`]).
    pub fn node_count(&self) -> usize {
        self.0.count
    }

    /// An upper bound on the length of the compiled distance tape (less the
    /// three inputs), a shared part counted once per use and a repeated part
    /// once per copy it evaluates; at most [`MAX_TAPE_OPS`].
    pub fn ops_bound(&self) -> usize {
        self.0.ops
    }

    /// Nesting depth of the graph.
    pub fn depth(&self) -> usize {
        self.0.depth
    }

    /// A short name of the node kind (`"sphere"`, `"union"`, `"translate"`, …).
    pub fn kind_name(&self) -> &'static str {
        match &self.0.node {
            Node::Prim3(p) => p.name(),
            Node::Prim2(p) => p.name(),
            Node::Fractal(f) => f.name(),
            Node::Union(_) => "union",
            Node::Combine { op, .. } => op.name(),
            Node::Round { .. } => "round",
            Node::Onion { .. } => "onion",
            Node::Revolve { .. } => "revolve",
            Node::Extrude { .. } => "extrude",
            Node::Translate { .. } => "translate",
            Node::Rotate { .. } => "rotate",
            Node::Scale { .. } => "scale",
            Node::ScaleXyz { .. } => "scale_xyz",
            Node::Mirror { .. } => "mirror",
            Node::Repeat { .. } => "repeat",
            Node::RepeatLimited { .. } => "repeat_limited",
            Node::RepeatPolar { .. } => "repeat_polar",
            Node::Elongate { .. } => "elongate",
            Node::Twist { .. } => "twist",
            Node::Bend { .. } => "bend",
            Node::Displace { .. } => "displace",
            Node::Tag { .. } => "material",
            Node::Invalid(_) => "invalid",
        }
    }

    /// The direct children of this node.
    pub fn children(&self) -> Vec<Sdf> {
        node_children(&self.0.node).into_iter().cloned().collect()
    }

    fn same_dim(op: &'static str, a: &Sdf, b: &Sdf) -> Result<Dim, FieldError> {
        if a.dim() == b.dim() {
            Ok(a.dim())
        } else {
            Err(FieldError::Dimension { op, expected: a.dim(), got: b.dim() })
        }
    }

    fn need_dim(&self, op: &'static str, d: Dim) -> Result<(), FieldError> {
        if self.dim() == d { Ok(()) } else { Err(FieldError::Dimension { op, expected: d, got: self.dim() }) }
    }

    // ---- combination -----------------------------------------------------------------

    /// Union, `min(a, b)`: the nearer surface decides. (A part steeper than the
    /// other, by Lipschitz bound, is multiplied down to the flatter one's bound
    /// first: the same surface and sign, and steps near the flatter part are not
    /// divided by the steeper bound; see [`Sdf::lipschitz`] and [`Sdf::steepest`].)
    pub fn union(&self, other: &Sdf) -> Sdf {
        Sdf::union_all([self.clone(), other.clone()])
    }

    /// The union of many shapes at once (a flat, balanced `min`).
    ///
    /// Unions among the shapes are flattened into this one, so that a chain
    /// `a | b | c | …` stays shallow; but only unions of fewer than
    /// [`FLAT_UNION`] shapes: flattening copies the children, and a chain built
    /// one shape at a time in a loop would copy all of them on every step
    /// (quadratic: 50 000 spheres took a minute). A full union becomes one child
    /// of the next, so the depth grows by one per [`FLAT_UNION`] shapes. The
    /// distance is the same either way (`min` is exact).
    pub fn union_all(shapes: impl IntoIterator<Item = Sdf>) -> Sdf {
        let mut list: Vec<Sdf> = Vec::new();
        for s in shapes {
            try_sdf!(s.check());
            match &s.0.node {
                // flatten nested plain unions so that long chains stay shallow
                Node::Union(children) if children.len() < FLAT_UNION => list.extend(children.iter().cloned()),
                _ => list.push(s),
            }
        }
        match list.len() {
            0 => invalid(FieldError::BadParam {
                shape: "union_all",
                param: "shapes",
                rule: "at least one shape",
                value: "none".into(),
            }),
            1 => list.pop().expect("one shape"),
            _ => {
                let dim = list[0].dim();
                if let Some(s) = list.iter().find(|s| s.dim() != dim) {
                    return invalid(FieldError::Dimension { op: "union", expected: dim, got: s.dim() });
                }
                let mut exact =
                    list.iter().map(|s| s.exactness()).min().expect("nonempty").min(Exactness::ExactOutside);
                // the flattest part's bound: steeper parts are rescaled to it
                let l = flattest(list.iter());
                if list.iter().any(|s| s.lipschitz() > l) {
                    exact = exact.min(Exactness::Bound);
                }
                let steepest = list.iter().map(|c| c.0.steepest).fold(l, f32::max);
                if !(steepest.is_finite() && steepest <= MAX_LIPSCHITZ) {
                    return too_steep_as("union", STEEP, steepest);
                }
                let b = list.iter().map(|s| s.bounds()).reduce(|a, b| a.union(&b)).expect("nonempty");
                // depth and count of a flat union: one level over its widest child
                let depth = 1 + list.iter().map(|c| c.0.depth).max().unwrap_or(0);
                let count = list.iter().fold(1usize, |n, c| n.saturating_add(c.0.count));
                if depth > MAX_DEPTH {
                    return invalid(FieldError::TooDeep(MAX_DEPTH));
                }
                if count > MAX_NODES {
                    return invalid(FieldError::TooLarge(MAX_NODES));
                }
                let ops = list.iter().fold(UNION_OPS * list.len(), |n, c| n.saturating_add(c.0.ops));
                if ops > MAX_TAPE_OPS {
                    return invalid(FieldError::TooLong(MAX_TAPE_OPS));
                }
                let symmetric = list.iter().fold(7, |m, c| m & c.0.symmetric);
                let node = Node::Union(list);
                let varying = variation(&node, &b);
                Sdf(Arc::new(SdfNode {
                    node,
                    dim,
                    exact,
                    lipschitz: l,
                    steepest,
                    bounds: b,
                    depth,
                    count,
                    ops,
                    symmetric,
                    varying,
                }))
            }
        }
    }

    fn combine(&self, op: CombineOp, other: &Sdf, k: f32) -> Sdf {
        // (see `flattest` for the bound of the ops without a radius)
        try_sdf!(self.check());
        try_sdf!(other.check());
        let dim = match Sdf::same_dim(op.name(), self, other) {
            Ok(d) => d,
            Err(e) => return invalid(e),
        };
        if op.has_radius() {
            try_sdf!(error::positive(op.name(), "k", k));
        }
        // (a blend reads the values: the parts' unrescaled bounds)
        let lmax = self.steepest().max(other.steepest());
        let (exact, l) = match op {
            CombineOp::ChamferUnion
            | CombineOp::ChamferIntersect
            | CombineOp::ChamferSubtract
            | CombineOp::RoundUnion
            | CombineOp::RoundIntersect
            | CombineOp::RoundSubtract => (Exactness::Bound, lmax * std::f32::consts::SQRT_2),
            // a blend's shape depends on how fast both sides change: not rescaled
            CombineOp::SmoothUnion | CombineOp::SmoothIntersect | CombineOp::SmoothSubtract => (Exactness::Bound, lmax),
            // min and max alone: the steeper side is rescaled to the flatter's bound
            CombineOp::Intersect | CombineOp::Subtract | CombineOp::Xor => {
                (Exactness::Bound, flattest([self, other].into_iter()))
            }
        };
        let (ba, bb) = (self.bounds(), other.bounds());
        let bounds = match op {
            CombineOp::Intersect | CombineOp::ChamferIntersect | CombineOp::RoundIntersect => ba.intersect(&bb),
            CombineOp::SmoothIntersect => ba.intersect(&bb).expand(k),
            CombineOp::Subtract | CombineOp::ChamferSubtract | CombineOp::RoundSubtract => ba,
            CombineOp::SmoothSubtract => ba.expand(k),
            CombineOp::Xor => ba.union(&bb),
            _ => ba.union(&bb).expand(k),
        };
        Sdf::from_node(Node::Combine { op, a: self.clone(), b: other.clone(), k }, dim, exact, l, bounds)
    }

    /// Intersection, `max(a, b)`.
    pub fn intersect(&self, other: &Sdf) -> Sdf {
        self.combine(CombineOp::Intersect, other, 0.0)
    }

    /// Subtraction, `max(a, −b)`: `self` with `other` carved out.
    pub fn subtract(&self, other: &Sdf) -> Sdf {
        self.combine(CombineOp::Subtract, other, 0.0)
    }

    /// Exclusive or: inside exactly one of the two.
    pub fn xor(&self, other: &Sdf) -> Sdf {
        self.combine(CombineOp::Xor, other, 0.0)
    }

    /// Smooth union with blend radius `k` (polynomial smooth min; materials blend).
    pub fn smooth_union(&self, other: &Sdf, k: f32) -> Sdf {
        self.combine(CombineOp::SmoothUnion, other, k)
    }

    /// The smooth union of many shapes with blend radius `k`: each pair blended
    /// as by [`Sdf::smooth_union`], in a balanced tree (depth log₂ n, where a loop
    /// of `s = s.smooth_union(part, k)` nests one level a part and runs into
    /// [`crate::MAX_DEPTH`]). The order of the shapes changes the blend a little
    /// where three or more meet, as it does for a loop. Interval pruning reaches
    /// through it as through [`Sdf::union_all`]: a part drops out where it stays
    /// more than `k` farther than the parts it blends with up the tree.
    pub fn smooth_union_all(shapes: impl IntoIterator<Item = Sdf>, k: f32) -> Sdf {
        try_sdf!(error::positive("smooth_union_all", "k", k));
        let list: Vec<Sdf> = shapes.into_iter().collect();
        if list.is_empty() {
            return invalid(FieldError::BadParam {
                shape: "smooth_union_all",
                param: "shapes",
                rule: "at least one shape",
                value: "none".into(),
            });
        }
        fn tree(list: &[Sdf], k: f32) -> Sdf {
            match list {
                [one] => one.clone(),
                _ => {
                    let (a, b) = list.split_at(list.len() / 2);
                    tree(a, k).smooth_union(&tree(b, k), k)
                }
            }
        }
        tree(&list, k)
    }

    /// Smooth intersection with blend radius `k`.
    pub fn smooth_intersect(&self, other: &Sdf, k: f32) -> Sdf {
        self.combine(CombineOp::SmoothIntersect, other, k)
    }

    /// Smooth subtraction with blend radius `k`.
    pub fn smooth_subtract(&self, other: &Sdf, k: f32) -> Sdf {
        self.combine(CombineOp::SmoothSubtract, other, k)
    }

    /// Union with a 45° chamfer of size `k`.
    pub fn chamfer_union(&self, other: &Sdf, k: f32) -> Sdf {
        self.combine(CombineOp::ChamferUnion, other, k)
    }

    /// Intersection with a 45° chamfer of size `k`.
    pub fn chamfer_intersect(&self, other: &Sdf, k: f32) -> Sdf {
        self.combine(CombineOp::ChamferIntersect, other, k)
    }

    /// Subtraction with a 45° chamfer of size `k`.
    pub fn chamfer_subtract(&self, other: &Sdf, k: f32) -> Sdf {
        self.combine(CombineOp::ChamferSubtract, other, k)
    }

    /// Union with a round fillet (a quarter circle of radius `k`).
    pub fn round_union(&self, other: &Sdf, k: f32) -> Sdf {
        self.combine(CombineOp::RoundUnion, other, k)
    }

    /// Intersection with a round fillet of radius `k`.
    pub fn round_intersect(&self, other: &Sdf, k: f32) -> Sdf {
        self.combine(CombineOp::RoundIntersect, other, k)
    }

    /// Subtraction with a round fillet of radius `k`.
    pub fn round_subtract(&self, other: &Sdf, k: f32) -> Sdf {
        self.combine(CombineOp::RoundSubtract, other, k)
    }

    // ---- shape modifiers ---------------------------------------------------------------

    /// Rounding: offset the surface outward by `r` (`d − r`).
    pub fn round(&self, r: f32) -> Sdf {
        try_sdf!(error::non_negative("round", "r", r));
        let exact = if self.is_exact() { Exactness::ExactOutside } else { self.exactness() };
        // (`d − r` reads the value: the part's unrescaled bound, see `Sdf::steepest`)
        Sdf::from_node(Node::Round { a: self.clone(), r }, self.dim(), exact, self.steepest(), self.bounds().expand(r))
    }

    /// Onion: a shell of thickness `2t` around the surface (`|d| − t`).
    pub fn onion(&self, t: f32) -> Sdf {
        try_sdf!(error::positive("onion", "t", t));
        Sdf::from_node(
            Node::Onion { a: self.clone(), t },
            self.dim(),
            // (exact off the shell, both sides, for an exact part; inside the shell
            // not where the part is thinner than 2t: `sphere(1).onion(1.5)` fills its
            // centre, which reads −0.5 where the shell's surface is 2.5 away)
            if self.is_exact() { Exactness::ExactOutside } else { Exactness::Bound },
            // (`|d| − t` reads the value: the part's unrescaled bound)
            self.steepest(),
            self.bounds().expand(t),
        )
    }

    /// Revolve a 2D shape around the y axis: the 2D x coordinate becomes the
    /// distance from the axis minus `offset`.
    pub fn revolve(&self, offset: f32) -> Sdf {
        // an invalid child's own error first (it has no real dimension or bounds)
        try_sdf!(self.check());
        try_sdf!(self.need_dim("revolve", Dim::D2));
        try_sdf!(error::finite("revolve", "offset", offset));
        let b = self.bounds();
        // the surface lies where the profile's x + offset is a radius (≥ 0): out to
        // b.max.x + offset. A profile wholly left of x = −offset is never reached:
        // the box is then empty, inverted in x and z by that much, so that growing
        // it (round, onion) by the distance to the axis makes it the true one again
        let r = b.max.x + offset;
        let bounds = Aabb::new(Vec3::new(-r, b.min.y, -r), Vec3::new(r, b.max.y, r));
        // the part of a profile left of x = −offset is never a surface, yet its
        // distance is still read: an exact profile that reaches there gives a bound
        // (exact after all where the axis mirrors it, as for a disc revolved into a
        // ball; the bounds cannot tell, and a claim of exact must hold)
        let exactness = match self.exactness() {
            // (an edge on the axis itself is a surface in the plane, not in space)
            Exactness::Exact | Exactness::ExactOutside if b.min.x <= -offset => Exactness::Bound,
            e => e,
        };
        Sdf::from_node(Node::Revolve { a: self.clone(), offset }, Dim::D3, exactness, self.lipschitz(), bounds)
    }

    /// Extrude a 2D shape along z, to the slab |z| ≤ `h` (exact for exact shapes).
    pub fn extrude(&self, h: f32) -> Sdf {
        // an invalid child's own error first (it has no real dimension or bounds)
        try_sdf!(self.check());
        try_sdf!(self.need_dim("extrude", Dim::D2));
        try_sdf!(error::positive("extrude", "h", h));
        let b = self.bounds();
        let bounds = Aabb::new(Vec3::new(b.min.x, b.min.y, -h), Vec3::new(b.max.x, b.max.y, h));
        Sdf::from_node(Node::Extrude { a: self.clone(), h }, Dim::D3, self.exactness(), self.lipschitz(), bounds)
    }

    // ---- domain transforms -------------------------------------------------------------

    /// Move by `v` (for 2D shapes z is ignored).
    pub fn translate(&self, v: Vec3) -> Sdf {
        try_sdf!(error::finite_in(self.dim(), "translate", "v", v));
        let v = if self.dim() == Dim::D2 { v.with_z(0.0) } else { v };
        Sdf::from_node(
            Node::Translate { a: self.clone(), v },
            self.dim(),
            self.exactness(),
            self.lipschitz(),
            self.bounds().translate(v),
        )
    }

    /// Rotate by a quaternion (3D shapes; 2D shapes only about z).
    pub fn rotate_quat(&self, q: Quat) -> Sdf {
        if !q.is_finite() || q.length_squared() < 1e-12 {
            return invalid(FieldError::BadParam {
                shape: "rotate",
                param: "rotation",
                rule: "a finite, non-zero rotation",
                value: format!("{q}"),
            });
        }
        let q = q.normalize();
        if self.dim() == Dim::D2 {
            let axis = q * Vec3::Z;
            if (axis - Vec3::Z).length() > 1e-4 {
                return invalid(FieldError::Dimension {
                    op: "rotate (other than about z)",
                    expected: Dim::D3,
                    got: Dim::D2,
                });
            }
        }
        let (mut turn, mut part) = (q, self.clone());
        // a turn of a turned part is one turn of the part: its box is the part's
        // turned once (each turn of a turned box's box grows it, so 2000 turns
        // of a degree made a unit sphere's box 1e15 wide), made of the turns as
        // given (a thousand turns of a hair, each snapped to none below, add up
        // to the turn they make)
        if let Node::Rotate { a, turn: inner, .. } = self.node() {
            turn = q * *inner;
            part = a.clone();
        }
        // (kept a rotation: thousands of products in f32 drift from one)
        let turn = turn.normalize();
        let inv = glam::Mat3::from_quat(turn).transpose();
        // a 2D shape turns about z alone: its nearest turn about z (an axis
        // within 1e-4 of z, or turns about x and y that add up to one about z,
        // left a tilt that spread its box, without end in z, over x and y)
        let inv = if self.dim() == Dim::D2 {
            let (c, s) = (inv.x_axis.x + inv.y_axis.y, inv.x_axis.y - inv.y_axis.x);
            let l = (c * c + s * s).sqrt();
            let (c, s) = if l > 0.0 { (c / l, s / l) } else { (1.0, 0.0) };
            glam::Mat3::from_cols(Vec3::new(c, s, 0.0), Vec3::new(-s, c, 0.0), Vec3::Z)
        } else {
            inv
        };
        // a quarter turn's rounding (1.2e-7 where 0 was meant) is not a tilt:
        // a matrix within it of a signed permutation is evaluated, as it is
        // bounded, as that permutation (left in, a floor or a tube turned 180°
        // lost the bounds it has along its other axes). Only a whole one: a
        // real turn of a hair keeps its small sine, and a cosine snapped to 1
        // beside its sine would make the matrix no turn at all.
        // Entries within two roundings of 0 are 0 in any turn (composed turns
        // leave 1.2e-7 where 0 was meant; a real sine that small moves a part
        // 1e6 out by 0.25), the ±1 of a whole quarter turn's matrix ±1 (a
        // cosine snapped to 1 beside its sine would be no turn).
        let entries = inv.to_cols_array().map(|v| if v.abs() < ROUNDING_OF_ZERO { 0.0 } else { v });
        let quarter = entries.iter().all(|v| *v == 0.0 || (v.abs() - 1.0).abs() < TILT);
        let inv = glam::Mat3::from_cols_array(&if quarter {
            entries.map(|v| if v == 0.0 { 0.0 } else { v.signum() })
        } else {
            entries
        });
        let rows = [inv.row(0).to_array(), inv.row(1).to_array(), inv.row(2).to_array()];
        let bounds = turned_bounds(&part, inv.transpose(), 1.0);
        Sdf::from_node(
            Node::Rotate { a: part.clone(), inv: rows, turn },
            self.dim(),
            part.exactness(),
            part.lipschitz(),
            bounds,
        )
    }

    /// Rotate by `degrees` about `axis`.
    pub fn rotate(&self, axis: Vec3, degrees: f32) -> Sdf {
        self.rotate_as("rotate", axis, degrees)
    }

    /// [`Sdf::rotate`], its errors naming the operation `op` (`rotate_x`, ..).
    fn rotate_as(&self, op: &'static str, axis: Vec3, degrees: f32) -> Sdf {
        try_sdf!(error::finite3(op, "axis", axis));
        try_sdf!(error::finite(op, "degrees", degrees));
        if axis.length_squared() < 1e-12 {
            return invalid(FieldError::BadParam {
                shape: op,
                param: "axis",
                rule: "non-zero (a length of at least 1e-6)",
                value: error::nums(&axis.to_array()),
            });
        }
        self.rotate_quat(Quat::from_axis_angle(axis.normalize(), degrees.to_radians()))
    }

    /// Rotate by Euler angles in degrees, applied about x, then y, then z.
    pub fn rotate_euler(&self, degrees: Vec3) -> Sdf {
        try_sdf!(error::finite3("rotate_euler", "degrees", degrees));
        let r = degrees * (std::f32::consts::PI / 180.0);
        self.rotate_quat(Quat::from_euler(glam::EulerRot::ZYX, r.z, r.y, r.x))
    }

    /// Rotate about the x axis by `degrees`.
    pub fn rotate_x(&self, degrees: f32) -> Sdf {
        self.rotate_as("rotate_x", Vec3::X, degrees)
    }

    /// Rotate about the y axis by `degrees`.
    pub fn rotate_y(&self, degrees: f32) -> Sdf {
        self.rotate_as("rotate_y", Vec3::Y, degrees)
    }

    /// Rotate about the z axis by `degrees` (the 2D rotation).
    pub fn rotate_z(&self, degrees: f32) -> Sdf {
        self.rotate_as("rotate_z", Vec3::Z, degrees)
    }

    /// Uniform scale by `s` (exact: `s·f(p/s)`).
    pub fn scale(&self, s: f32) -> Sdf {
        try_sdf!(error::positive("scale", "s", s));
        // (the evaluators divide by s: below about 3e-39, 1/s is infinite)
        try_sdf!(error::check("scale", "s", "large enough that 1/s is finite", s, |s| (1.0 / s).is_finite()));
        Sdf::from_node(
            Node::Scale { a: self.clone(), s },
            self.dim(),
            self.exactness(),
            self.lipschitz(),
            self.bounds().scale(Vec3::splat(s)),
        )
    }

    /// Non-uniform scale: `max(s)·f(p/s)`. Stretching makes the field overestimate
    /// distance in the squeezed directions, so L grows by `max(s)/min(s)`.
    pub fn scale_xyz(&self, s: Vec3) -> Sdf {
        let s = if self.dim() == Dim::D2 { s.with_z(1.0) } else { s };
        try_sdf!(error::positive_in(self.dim(), "scale_xyz", "s", s));
        let ratio = if self.dim() == Dim::D2 { s.x.max(s.y) / s.x.min(s.y) } else { s.max_element() / s.min_element() };
        Sdf::from_node(
            Node::ScaleXyz { a: self.clone(), s },
            self.dim(),
            if ratio == 1.0 { self.exactness() } else { Exactness::Bound },
            self.lipschitz() * ratio,
            self.bounds().scale(s),
        )
    }

    /// Mirror symmetry: evaluate the child at `|p|` on the given axes, so the
    /// positive half is reflected onto the negative half.
    pub fn mirror(&self, axes: Axes) -> Sdf {
        // (a 2D shape has no z to mirror: refused, as a turn off its plane is)
        if self.dim() == Dim::D2 && axes.has(2) {
            return invalid(FieldError::Dimension { op: "mirror in z", expected: Dim::D3, got: Dim::D2 });
        }
        let mut b = self.bounds();
        for i in 0..3 {
            if axes.has(i) {
                let e = b.min[i].abs().max(b.max[i].abs());
                b.min[i] = -e;
                b.max[i] = e;
            }
        }
        Sdf::from_node(Node::Mirror { a: self.clone(), axes }, self.dim(), Exactness::Bound, self.lipschitz(), b)
    }

    /// Infinite repetition with cell size `period` per axis (0 = no repetition on
    /// that axis). The field is the nearest copy's distance (a bound; the
    /// child's exact distance where that is): on an axis where the child is not
    /// known to be mirror-symmetric, the copies in the cells that can hold the
    /// nearest are evaluated (two for a child within its cell, more for one
    /// larger than its cell, at most [`MAX_CELL_COPIES`]; one moved off the
    /// origin is found in the cells it lies in), so such a child costs twice or
    /// more per such axis (and nested repetitions multiply; each copy counts
    /// against [`MAX_NODES`]). A mirror-symmetric child within its cell, or
    /// convex (a sphere, a box, …) whatever its size, is nearest in the
    /// point's own cell: one copy.
    ///
    /// A child without end along a repeated axis is counted by what in it changes
    /// along the axis (a floor is the same in every copy: balls on it count); one
    /// that changes without end along it (a tilted plane, a half-space along its
    /// normal, an unlimited repetition along the same axis) is refused unless it
    /// is mirror-symmetric across the axis, where it is taken in its own cell (the
    /// shader's fold; [`Sdf::repeat_limited`] refuses that too). Where it changes
    /// is not known through a shell, a subtraction of a part without end, a
    /// twist, a bend or a displacement of one: such a part counts as changing
    /// without end.
    pub fn repeat(&self, period: Vec3) -> Sdf {
        try_sdf!(
            error::check("repeat", "period", "non-negative in every component", period.min_element(), |v| v >= 0.0)
        );
        try_sdf!(error::finite_in(self.dim(), "repeat", "period", period));
        if period == Vec3::ZERO {
            return self.clone();
        }
        if let Some(e) = too_many_copies("repeat", self, period, |i| period[i] > 0.0) {
            return e;
        }
        let mut b = self.bounds();
        for i in 0..3 {
            if period[i] > 0.0 {
                b.min[i] = f32::NEG_INFINITY;
                b.max[i] = f32::INFINITY;
            }
        }
        Sdf::from_node(Node::Repeat { a: self.clone(), period }, self.dim(), Exactness::Bound, self.lipschitz(), b)
    }

    /// Limited repetition: copies at `period·i` for integer `i` in `[−count, count]`
    /// per axis (a period of 0 means no repetition on that axis). Exact under the
    /// rule of [`Sdf::repeat`], which also says what an off-centre child costs.
    pub fn repeat_limited(&self, period: Vec3, count: Vec3) -> Sdf {
        try_sdf!(error::finite_in(self.dim(), "repeat_limited", "period", period));
        // (a count is checked by its own range alone: 5e9 is past it, not "past ±1e9")
        try_sdf!(error::check(
            "repeat_limited",
            "period",
            "non-negative in every component",
            period.min_element(),
            |v| v >= 0.0
        ));
        // (the first component that breaks the rule is the one named)
        let whole = |v: f32| (0.0..=10_000.0).contains(&v) && v.round() == v;
        let bad = count.to_array().into_iter().find(|v| !whole(*v));
        try_sdf!(error::holds(
            "repeat_limited",
            "count",
            "non-negative whole numbers up to 10000",
            bad.is_none(),
            error::num(bad.unwrap_or(0.0))
        ));
        if let Some(e) = too_many_copies("repeat_limited", self, period, |i| period[i] > 0.0 && count[i] > 0.0) {
            return e;
        }
        let ext = period * count;
        let b = Aabb::new(self.bounds().min - ext, self.bounds().max + ext);
        Sdf::from_node(
            Node::RepeatLimited { a: self.clone(), period, count },
            self.dim(),
            Exactness::Bound,
            self.lipschitz(),
            b,
        )
    }

    /// Polar repetition: `n` copies around the y axis (for 2D shapes: around the
    /// origin of the plane). The child's copy at angle 0 lies along +x. The
    /// field is the nearest copy's distance: a child not known to be symmetric
    /// about the sector's centre (z → −z; in 2D y → −y) costs an evaluation for
    /// each sector whose copy can be nearest (two for a child within its
    /// sector, ±180°/n about +x; more for one wider or turned off it; at most
    /// 8, all `n` for one around the axis), a symmetric one within its sector
    /// a single one.
    pub fn repeat_polar(&self, n: u32) -> Sdf {
        try_sdf!(error::holds("repeat_polar", "n", "between 1 and 10000", POLAR_COPIES.contains(&n), n));
        if let Err(k) = polar_copies(self, n) {
            return invalid(FieldError::BadParam {
                shape: "repeat_polar",
                param: "n",
                rule: "small enough that a point needs at most 8 copies of the part, or 32 for one around the axis (a part not symmetric about its sector's centre line, +x: keep it within ±180°/n of it, or make it symmetric)",
                value: if k == n as usize {
                    format!(
                        "{n}, where a point needs every copy (the part's box reaches the axis, or the part reaches over every sector)"
                    )
                } else {
                    format!("{n}, where a point needs the copies of {k} sectors")
                },
            });
        }
        let b = self.bounds();
        let bounds = if self.dim() == Dim::D2 {
            let r = b.radius_in_plane(0, 1);
            Aabb::new(Vec3::new(-r, -r, b.min.z), Vec3::new(r, r, b.max.z))
        } else {
            let r = b.radius_in_plane(0, 2);
            Aabb::new(Vec3::new(-r, b.min.y, -r), Vec3::new(r, b.max.y, r))
        };
        Sdf::from_node(Node::RepeatPolar { a: self.clone(), n }, self.dim(), Exactness::Bound, self.lipschitz(), bounds)
    }

    /// Elongate: stretch the shape by inserting a slab of half-size `h` per axis at
    /// its centre (exact outside for exact shapes mirror-symmetric across each
    /// axis it stretches; a bound for others).
    pub fn elongate(&self, h: Vec3) -> Sdf {
        try_sdf!(error::finite_in(self.dim(), "elongate", "h", h));
        try_sdf!(error::check("elongate", "h", "non-negative in every component", h.min_element(), |v| v >= 0.0));
        let h = if self.dim() == Dim::D2 { h.with_z(0.0) } else { h };
        let b = Aabb::new(self.bounds().min - h, self.bounds().max + h);
        // (`f(p − clamp(p, −h, h))` is exact outside; inside, the inserted slab reads
        // the part's value at its middle: `box3([0.1, 1, 1]).elongate([1, 0, 0])` gives
        // −0.1 where the surface is 0.87 away)
        // (and `p − clamp(p, −h, h)` moves a point by at most what it moves the
        // nearest point of the result, so the value never overestimates; it is
        // exact outside only where the part's nearest point lies on the point's
        // side of each stretched axis, as for a part mirror-symmetric across it:
        // `sphere(0.5).translate(-1, 0, 0).elongate([1, 0, 0])` is a sphere at
        // x = −2, read as 1 from x = 1.5, 3 away)
        // (and convex: a ring's nearest point to the slab's middle lies off it)
        let symmetric = self.convex() && (0..3).all(|i| h[i] == 0.0 || self.mirror_symmetric(i));
        let exactness = match self.exactness() {
            Exactness::Exact | Exactness::ExactOutside if symmetric => Exactness::ExactOutside,
            Exactness::Exact | Exactness::ExactOutside => Exactness::Bound,
            e => e,
        };
        Sdf::from_node(Node::Elongate { a: self.clone(), h }, self.dim(), exactness, self.lipschitz(), b)
    }

    /// Twist about the y axis by `k` radians (not degrees, unlike the rotations)
    /// per unit of height.
    ///
    /// L: the twist map's Jacobian has norm at most `c/2 + √(1 + c²/4)` with
    /// `c = |k|·R`, where R is the child's bounding radius about the axis; inside
    /// that cylinder the bound is proved, which is where the surface lies.
    pub fn twist(&self, k: f32) -> Sdf {
        // an invalid child's own error first (it has no real dimension or bounds)
        try_sdf!(self.check());
        try_sdf!(self.need_dim("twist", Dim::D3));
        try_sdf!(error::finite("twist", "k", k));
        let b = self.bounds();
        if !b.is_finite() {
            return invalid(FieldError::Unbounded("twist"));
        }
        let r = b.radius_in_plane(0, 2);
        let l = self.lipschitz() * warp_lipschitz(k.abs() * r);
        let bounds = Aabb::new(Vec3::new(-r, b.min.y, -r), Vec3::new(r, b.max.y, r));
        Sdf::from_node(Node::Twist { a: self.clone(), k }, Dim::D3, Exactness::Bound, l, bounds)
    }

    /// Bend: rotate the (x, y) plane by `k·x` radians (not degrees, unlike the
    /// rotations; Quilez's cheap bend).
    ///
    /// L: the Jacobian is `R·(I + u·eₓᵀ)` with `|u| = |k|·|(x, y)|`; unlike twist's,
    /// the extra column can lie along x itself, so its norm is at most `1 + c` with
    /// `c = |k|·R` (attained where u ∥ x), R the child's radius in the (x, y) plane.
    pub fn bend(&self, k: f32) -> Sdf {
        // an invalid child's own error first (it has no real dimension or bounds)
        try_sdf!(self.check());
        try_sdf!(self.need_dim("bend", Dim::D3));
        try_sdf!(error::finite("bend", "k", k));
        let b = self.bounds();
        if !b.is_finite() {
            return invalid(FieldError::Unbounded("bend"));
        }
        let r = b.radius_in_plane(0, 1);
        let l = self.lipschitz() * (1.0 + k.abs() * r);
        let bounds = Aabb::new(Vec3::new(-r, -r, b.min.z), Vec3::new(r, r, b.max.z));
        Sdf::from_node(Node::Bend { a: self.clone(), k }, Dim::D3, Exactness::Bound, l, bounds)
    }

    /// Displace the surface by `amplitude · noise(p)`. L grows by
    /// `|amplitude| · L_noise`.
    pub fn displace(&self, noise: &Noise, amplitude: f32) -> Sdf {
        try_sdf!(noise.validate());
        try_sdf!(error::finite("displace", "amplitude", amplitude));
        // (`d + a·n` reads the value: the part's unrescaled bound)
        let l = self.steepest() + amplitude.abs() * noise.lipschitz();
        let b = self.bounds().expand(amplitude.abs() * noise.amplitude());
        Sdf::from_node(
            Node::Displace { a: self.clone(), noise: noise.clone(), amp: amplitude },
            self.dim(),
            Exactness::Bound,
            l,
            b,
        )
    }

    /// This node's identity: the same for clones of one shape, different for
    /// any two nodes alive at once (the address of the shared node).
    pub fn id(&self) -> usize {
        Arc::as_ptr(&self.0) as usize
    }

    /// Tag the shape with a material id (0 is the default material), which a
    /// scene dresses with a material (`Scene::with_material(tag, ..)`). Unions
    /// pick the nearest child's material; smooth blends mix materials. Parts
    /// already tagged keep their tag: the innermost tag wins, so
    /// `s.tag(1).tag(2)` is tag 1 throughout.
    pub fn tag(&self, tag: u32) -> Sdf {
        Sdf::from_node(
            Node::Tag { a: self.clone(), tag },
            self.dim(),
            self.exactness(),
            self.lipschitz(),
            self.bounds(),
        )
    }
}

/// Norm bound of the Jacobian of a twist with `c = k·R`:
/// the largest singular value of `[[1, c], [0, 1]]`, `c/2 + √(1 + c²/4)`.
fn warp_lipschitz(c: f32) -> f32 {
    c / 2.0 + (1.0 + c * c / 4.0).sqrt()
}

/// The API name of a node kind (for errors raised while building it).
fn node_name(n: &Node) -> &'static str {
    match n {
        Node::Twist { .. } => "twist",
        Node::Bend { .. } => "bend",
        Node::Displace { .. } => "displace",
        Node::ScaleXyz { .. } => "scale_xyz",
        Node::Combine { op, .. } => op.name(),
        Node::Prim3(p) => p.name(),
        Node::Prim2(p) => p.name(),
        _ => "shape",
    }
}

/// The Lipschitz bound of a `min`/`max` of `parts`: the flattest part's. Each
/// steeper part is multiplied by `flattest / L` (in [`crate::lower`]), which keeps
/// its sign (so its surface) and makes it `flattest`-Lipschitz; so a floor beside a
/// squashed shape is marched in its own full steps, not in steps cut by the
/// squash (which made rays stop where `f / L < ε`, metres in front of the floor).
/// Below an op that reads the value (`round`, `onion`, `displace`, the radius
/// blends) nothing is rescaled: see `lower_as` and [`Sdf::steepest`]. A bound of
/// 0 (no part has one today) rescales nothing: the steepest bound is kept.
pub(crate) fn flattest<'a>(parts: impl Iterator<Item = &'a Sdf>) -> f32 {
    let (lo, hi) = parts.map(|s| s.lipschitz()).fold((f32::INFINITY, 0.0f32), |(lo, hi), l| (lo.min(l), hi.max(l)));
    if lo > 0.0 { lo } else { hi }
}

pub(crate) fn node_children(n: &Node) -> Vec<&Sdf> {
    match n {
        Node::Prim3(_) | Node::Prim2(_) | Node::Fractal(_) | Node::Invalid(_) => vec![],
        Node::Union(v) => v.iter().collect(),
        Node::Combine { a, b, .. } => vec![a, b],
        Node::Round { a, .. }
        | Node::Onion { a, .. }
        | Node::Revolve { a, .. }
        | Node::Extrude { a, .. }
        | Node::Translate { a, .. }
        | Node::Rotate { a, .. }
        | Node::Scale { a, .. }
        | Node::ScaleXyz { a, .. }
        | Node::Mirror { a, .. }
        | Node::Repeat { a, .. }
        | Node::RepeatLimited { a, .. }
        | Node::RepeatPolar { a, .. }
        | Node::Elongate { a, .. }
        | Node::Twist { a, .. }
        | Node::Bend { a, .. }
        | Node::Displace { a, .. }
        | Node::Tag { a, .. } => vec![a],
    }
}

impl std::ops::BitOr for &Sdf {
    type Output = Sdf;
    fn bitor(self, o: &Sdf) -> Sdf {
        self.union(o)
    }
}
impl std::ops::BitOr for Sdf {
    type Output = Sdf;
    fn bitor(self, o: Sdf) -> Sdf {
        self.union(&o)
    }
}
impl std::ops::BitAnd for &Sdf {
    type Output = Sdf;
    fn bitand(self, o: &Sdf) -> Sdf {
        self.intersect(o)
    }
}
impl std::ops::BitAnd for Sdf {
    type Output = Sdf;
    fn bitand(self, o: Sdf) -> Sdf {
        self.intersect(&o)
    }
}
impl std::ops::Sub for &Sdf {
    type Output = Sdf;
    fn sub(self, o: &Sdf) -> Sdf {
        self.subtract(o)
    }
}
impl std::ops::Sub for Sdf {
    type Output = Sdf;
    fn sub(self, o: Sdf) -> Sdf {
        self.subtract(&o)
    }
}

#[cfg(test)]
mod symmetry_tests {
    use crate::*;
    use glam::{Vec2, Vec3, Vec4};

    /// Every mirror symmetry that `mirror_symmetric` claims holds: the field
    /// takes the same value at a point and at its mirror image, at seeded
    /// random points (the repetitions trust the claim to skip a neighbour copy).
    #[test]
    fn every_claimed_mirror_symmetry_holds() {
        let v = Vec3::new(0.7, 0.4, 0.5);
        let shapes3 = [
            sphere(0.8),
            box3(v),
            round_box(v, 0.1),
            box_frame(v, 0.05),
            torus(0.6, 0.2),
            capped_torus(50.0, 0.6, 0.1),
            link(0.3, 0.4, 0.1),
            cylinder(Vec2::new(0.3, 0.0), 0.4),
            cylinder(Vec2::ZERO, 0.4),
            capped_cylinder(0.5, 0.3),
            rounded_cylinder(0.4, 0.1, 0.5),
            cone(30.0, 1.0),
            capped_cone(0.5, 0.4, 0.2),
            round_cone(0.3, 0.1, 0.8),
            plane(Vec3::new(0.0, 1.0, 0.0), 0.2),
            plane(Vec3::new(0.6, 0.8, 0.0), 0.2),
            hex_prism(Vec2::new(0.5, 0.3)),
            tri_prism(Vec2::new(0.5, 0.3)),
            vertical_capsule(0.8, 0.2),
            solid_angle(40.0, 0.8),
            cut_sphere(0.8, 0.3),
            cut_hollow_sphere(0.8, 0.3, 0.05),
            octahedron(0.8),
            pyramid(1.2),
            ellipsoid(v),
            sphere(0.3).translate(Vec3::new(0.5, 0.0, 0.0)),
            box3(v).rotate_y(30.0),
            box3(v).rotate_x(30.0).mirror(Axes::Y),
            box3(v).translate(Vec3::new(0.0, 0.3, 0.0)).repeat(Vec3::new(2.0, 0.0, 2.0)),
            sphere(0.3).translate(Vec3::new(1.0, 0.2, 0.0)).repeat_polar(5),
            circle(0.3).translate(Vec3::new(0.6, 0.2, 0.0)).revolve(0.0),
            star(0.5, 5, 3.0).extrude(0.2),
        ];
        let shapes2 = [
            circle(0.7),
            box2(Vec2::new(0.6, 0.3)),
            rhombus(Vec2::new(0.6, 0.3)),
            hexagon(0.5),
            octagon(0.5),
            ellipse(Vec2::new(0.6, 0.3)),
            cross(Vec2::new(0.6, 0.2)),
            vesica(0.6, 0.3),
            equilateral_triangle(0.5),
            isosceles_triangle(Vec2::new(0.3, 0.7)),
            trapezoid(0.5, 0.3, 0.4),
            pentagon(0.5),
            star(0.5, 5, 3.0),
            pie(40.0, 0.7),
            arc(60.0, 0.6, 0.1),
            heart(0.8),
            egg(0.5, 0.2),
            rounded_box2(Vec2::new(0.6, 0.3), Vec4::splat(0.1)),
        ];
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut unit = move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        };
        let mut claims = 0;
        for s in shapes3.iter().chain(&shapes2) {
            s.check().unwrap();
            let tape = s.compile().unwrap();
            let mut pe = PointEval::new(&tape);
            for axis in 0..3 {
                if !s.mirror_symmetric(axis) {
                    continue;
                }
                claims += 1;
                for _ in 0..300 {
                    let p = Vec3::new(unit(), unit(), unit()) * 1.5;
                    let mut q = p;
                    q[axis] = -q[axis];
                    let (a, b) = (pe.eval(p), pe.eval(q));
                    assert!((a - b).abs() <= 1e-5 * (1.0 + a.abs()), "{s:?} on axis {axis}: {a} at {p}, {b} at {q}");
                }
            }
        }
        assert!(claims > 80, "the claims are tested ({claims})");
        // and the parts that are not symmetric say so
        assert!(!sphere(0.3).translate(Vec3::new(0.0, 0.0, 0.5)).mirror_symmetric(2));
        assert!(!box3(v).rotate_y(30.0).mirror_symmetric(0));
        assert!(!capsule(Vec3::ZERO, Vec3::X, 0.1).mirror_symmetric(0));
    }
}

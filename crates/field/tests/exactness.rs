//! Every primitive against an independent model of its shape.
//!
//! For each primitive the test builds, in f64 and without the distance formula, a
//! dense sampling of its surface (parametric: faces, arcs, surfaces of revolution,
//! tubes; a CSG piece's samples are filtered by membership) with a proved spacing
//! bound `h` (every surface point lies within `h` of a sample), and an analytic
//! membership test. On thousands of seeded random points (uniform near the shape
//! and clustered at its surface) it then checks:
//!
//! - exact fields: `t − h − tol ≤ |f(p)| ≤ t + tol`, where `t` is the distance to
//!   the nearest sample (found with a k-d tree); the true distance lies in
//!   `[t − h, t]`;
//! - bounds: `|f(p)| ≤ t + tol` (never more than the true distance), and exact-outside
//!   fields the exact check outside and the bound inside;
//! - the sign: negative exactly where the membership test says inside (away from
//!   the surface), never negative for unsigned fields;
//! - `|f(p) − f(q)| ≤ L·|p − q| + 1e-4` on random pairs;
//! - the compiled tape equals the tree-walking reference within 1e-5 relative;
//! - `bounds()` holds every sample.
//!
//! Each primitive runs on hand-picked parameters (including the regimes where a
//! formula changes branch or exactness: spindle tori, overlapping tube ends, short
//! cross arms, flat pyramids) and again on several seeded random parameter sets
//! (`random_parameters`, with coarser 3D samples). A last test builds every primitive with bad parameters (negative radius, NaN,
//! zero size, too few vertices) and expects `Err` from `check`, never a panic.
//! Everything is seeded, so every failure replays exactly.

use glam::{Vec2, Vec3, Vec4};
use sdfray_field::*;
use std::cell::Cell;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

type P = [f64; 3];
type Q = [f64; 2];

// ---- a tiny seeded RNG (xorshift64*) --------------------------------------------------

struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in [lo, hi), rounded to f32 (so a shape's model and its field agree).
    fn f(&mut self, lo: f64, hi: f64) -> f64 {
        self.range(lo, hi) as f32 as f64
    }

    /// A point of the cube [lo, hi]³, rounded to f32.
    fn pt(&mut self, lo: f64, hi: f64) -> P {
        [self.f(lo, hi), self.f(lo, hi), self.f(lo, hi)]
    }

    fn below(&mut self, n: usize) -> usize {
        (((self.next() >> 32) * n as u64) >> 32) as usize
    }

    /// A random unit vector (in the xy plane when `flat`).
    fn dir(&mut self, flat: bool) -> P {
        loop {
            let v = [self.range(-1.0, 1.0), self.range(-1.0, 1.0), if flat { 0.0 } else { self.range(-1.0, 1.0) }];
            let l = len(v);
            if (0.1..=1.0).contains(&l) {
                return scale(v, 1.0 / l);
            }
        }
    }
}

// ---- f64 vector helpers ---------------------------------------------------------------

fn add(a: P, b: P) -> P {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn scale(a: P, s: f64) -> P {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn dot(a: P, b: P) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn len(a: P) -> f64 {
    dot(a, a).sqrt()
}
fn vcross(a: P, b: P) -> P {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn norm(a: P) -> P {
    scale(a, 1.0 / len(a))
}
fn len2(a: Q) -> f64 {
    a[0].hypot(a[1])
}
fn sub2(a: Q, b: Q) -> Q {
    [a[0] - b[0], a[1] - b[1]]
}
fn p3(v: Vec3) -> P {
    [v.x as f64, v.y as f64, v.z as f64]
}
fn flat(v: Vec<Q>) -> Vec<P> {
    v.into_iter().map(|q| [q[0], q[1], 0.0]).collect()
}
/// Two unit vectors completing `d` to an orthonormal basis.
fn basis(d: P) -> (P, P) {
    let helper = if d[0].abs() < 0.6 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let u = norm(vcross(d, helper));
    (u, vcross(d, u))
}

// ---- distances to pieces (the membership tests' building blocks) ----------------------

/// Distance from `p` to the segment `a`–`b`.
fn dist_seg(p: P, a: P, b: P) -> f64 {
    let ab = sub(b, a);
    let t = (dot(sub(p, a), ab) / dot(ab, ab)).clamp(0.0, 1.0);
    len(sub(p, add(a, scale(ab, t))))
}

/// Distance from `p` (in 3D) to the arc of radius `ra` in the xy plane spanning
/// `±half` radians about +y.
fn dist_arc_xy(p: P, ra: f64, half: f64) -> f64 {
    let phi = p[0].atan2(p[1]);
    if phi.abs() <= half {
        (len2([p[0], p[1]]) - ra).hypot(p[2])
    } else {
        let e1 = [ra * half.sin(), ra * half.cos(), 0.0];
        let e2 = [-e1[0], e1[1], 0.0];
        len(sub(p, e1)).min(len(sub(p, e2)))
    }
}

/// Whether `p` is inside the polygon `v` (even-odd rule, W. R. Franklin's pnpoly).
fn in_polygon(p: Q, v: &[Q]) -> bool {
    let mut c = false;
    let mut j = v.len() - 1;
    for i in 0..v.len() {
        let (a, b) = (v[i], v[j]);
        if (a[1] > p[1]) != (b[1] > p[1]) && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0] {
            c = !c;
        }
        j = i;
    }
    c
}

/// The angle of `p` from +y, in [0, π].
fn angle_from_y(x: f64, y: f64) -> f64 {
    x.abs().atan2(y)
}

// ---- surface samplers: every point of the piece lies within `s` of a sample -----------

/// Points along a segment, spaced at most `s`.
fn seg2(out: &mut Vec<Q>, a: Q, b: Q, s: f64) {
    let n = (len2(sub2(b, a)) / s).ceil().max(1.0) as usize;
    for i in 0..=n {
        let t = i as f64 / n as f64;
        out.push([a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]);
    }
}

/// Points along the arc of radius `r` about `c` from angle `a0` to `a1` (from +x,
/// counter-clockwise), spaced at most `s`.
fn arc2(out: &mut Vec<Q>, c: Q, r: f64, a0: f64, a1: f64, s: f64) {
    let n = (r * (a1 - a0).abs() / s).ceil().max(1.0) as usize;
    for i in 0..=n {
        let a = a0 + (a1 - a0) * i as f64 / n as f64;
        out.push([c[0] + r * a.cos(), c[1] + r * a.sin()]);
    }
}

/// The closed polygon's edges.
fn poly2(out: &mut Vec<Q>, v: &[Q], s: f64) {
    for i in 0..v.len() {
        seg2(out, v[i], v[(i + 1) % v.len()], s);
    }
}

/// A triangle's points on a barycentric grid with edges at most `s`.
fn tri3(out: &mut Vec<P>, a: P, b: P, c: P, s: f64) {
    let l = len(sub(b, a)).max(len(sub(c, a))).max(len(sub(c, b)));
    let n = (l / s).ceil().max(1.0) as usize;
    for i in 0..=n {
        for j in 0..=(n - i) {
            let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
            out.push(add(a, add(scale(sub(b, a), u), scale(sub(c, a), v))));
        }
    }
}

/// The parallelogram `o + [0, 1]·u + [0, 1]·v` on a grid spaced at most `s`.
fn rect3(out: &mut Vec<P>, o: P, u: P, v: P, s: f64) {
    let (nu, nv) = ((len(u) / s).ceil().max(1.0) as usize, (len(v) / s).ceil().max(1.0) as usize);
    for i in 0..=nu {
        for j in 0..=nv {
            out.push(add(o, add(scale(u, i as f64 / nu as f64), scale(v, j as f64 / nv as f64))));
        }
    }
}

/// The six faces of the box centred at `c` with half extents `b`.
fn box_faces(out: &mut Vec<P>, c: P, b: P, s: f64) {
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        for sign in [-1.0, 1.0] {
            let mut o = c;
            o[i] += sign * b[i];
            o[j] -= b[j];
            o[k] -= b[k];
            let mut u = [0.0; 3];
            let mut v = [0.0; 3];
            u[j] = 2.0 * b[j];
            v[k] = 2.0 * b[k];
            rect3(out, o, u, v, s);
        }
    }
}

/// The surface of revolution of `profile` ((ρ, height) points spaced at most `s`)
/// about the axis through `o` along the unit `d`.
fn revolve(out: &mut Vec<P>, profile: &[Q], o: P, d: P, s: f64) {
    let (u, v) = basis(d);
    for q in profile {
        let n = (TAU * q[0] / s).ceil().max(1.0) as usize;
        for i in 0..n {
            let a = TAU * i as f64 / n as f64;
            let radial = add(scale(u, a.cos()), scale(v, a.sin()));
            out.push(add(o, add(scale(d, q[1]), scale(radial, q[0]))));
        }
    }
}

/// Revolution about the y axis.
fn revolve_y(profile: &[Q], s: f64) -> Vec<P> {
    let mut out = Vec::new();
    revolve(&mut out, profile, [0.0; 3], [0.0, 1.0, 0.0], s);
    out
}

/// The tube of radius `r` about a curve given as points with unit tangents, spaced
/// so that the tube's outer side stays within `s`.
fn tube(out: &mut Vec<P>, curve: &[(P, P)], r: f64, s: f64) {
    let n = (TAU * r / s).ceil() as usize;
    for &(c, t) in curve {
        let (u, v) = basis(t);
        for i in 0..n {
            let a = TAU * i as f64 / n as f64;
            out.push(add(c, add(scale(u, r * a.cos()), scale(v, r * a.sin()))));
        }
    }
}

/// A full sphere.
fn sphere_at(out: &mut Vec<P>, c: P, r: f64, s: f64) {
    let mut prof = Vec::new();
    arc2(&mut prof, [0.0, 0.0], r, -FRAC_PI_2, FRAC_PI_2, s);
    revolve(out, &prof, c, [0.0, 1.0, 0.0], s);
}

// ---- nearest sample: a k-d tree -------------------------------------------------------

const LEAF: usize = 8;

/// Points reordered into an implicit k-d tree: each range's middle point splits it
/// along the axis stored for that index.
struct Kd {
    pts: Vec<P>,
    axes: Vec<u8>,
}

impl Kd {
    fn new(mut pts: Vec<P>) -> Kd {
        let mut axes = vec![0u8; pts.len()];
        Self::build(&mut pts, &mut axes);
        Kd { pts, axes }
    }

    fn build(pts: &mut [P], axes: &mut [u8]) {
        if pts.len() <= LEAF {
            return;
        }
        // split at the median of the widest axis
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in pts.iter() {
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        let axis = (0..3).max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b]))).unwrap_or(0);
        let mid = pts.len() / 2;
        pts.select_nth_unstable_by(mid, |a, b| a[axis].total_cmp(&b[axis]));
        axes[mid] = axis as u8;
        let (pl, pr) = pts.split_at_mut(mid);
        let (al, ar) = axes.split_at_mut(mid);
        Self::build(pl, al);
        Self::build(&mut pr[1..], &mut ar[1..]);
    }

    /// The distance from `q` to the nearest point.
    fn nearest(&self, q: P) -> f64 {
        let mut best = f64::INFINITY;
        self.search(0, self.pts.len(), q, &mut best);
        best.sqrt()
    }

    fn search(&self, lo: usize, hi: usize, q: P, best: &mut f64) {
        if hi - lo <= LEAF {
            for p in &self.pts[lo..hi] {
                let d = sub(*p, q);
                *best = best.min(dot(d, d));
            }
            return;
        }
        let mid = lo + (hi - lo) / 2;
        let p = self.pts[mid];
        let d = sub(p, q);
        *best = best.min(dot(d, d));
        let axis = self.axes[mid] as usize;
        let diff = q[axis] - p[axis];
        let (near, far) = if diff < 0.0 { ((lo, mid), (mid + 1, hi)) } else { ((mid + 1, hi), (lo, mid)) };
        self.search(near.0, near.1, q, best);
        if diff * diff < *best {
            self.search(far.0, far.1, q, best);
        }
    }
}

// ---- the cases ------------------------------------------------------------------------

type Inside = Box<dyn Fn(P) -> bool>;

/// One primitive with its independent model.
struct Case {
    sdf: Sdf,
    /// The exactness the primitive must claim.
    expect: Exactness,
    /// Samples of the surface (z = 0 for 2D shapes).
    surface: Vec<P>,
    /// Every surface point lies within `h` of a sample.
    h: f64,
    /// Membership; `None` for unsigned fields (zero-thickness surfaces).
    inside: Option<Inside>,
    /// Where random points are drawn; `None`: the bounds, grown by 40%.
    domain: Option<(P, P)>,
    /// Extra absolute tolerance for formulas with float cancellation.
    tol: f64,
}

impl Case {
    fn new(sdf: Sdf, surface: Vec<P>, h: f64, inside: impl Fn(P) -> bool + 'static) -> Case {
        Case { sdf, expect: Exactness::Exact, surface, h, inside: Some(Box::new(inside)), domain: None, tol: 0.0 }
    }

    fn unsigned(sdf: Sdf, surface: Vec<P>, h: f64) -> Case {
        Case { sdf, expect: Exactness::Exact, surface, h, inside: None, domain: None, tol: 0.0 }
    }

    fn expect(mut self, e: Exactness) -> Case {
        self.expect = e;
        self
    }

    fn domain(mut self, lo: P, hi: P) -> Case {
        self.domain = Some((lo, hi));
        self
    }

    fn tol(mut self, t: f64) -> Case {
        self.tol = t;
        self
    }
}

thread_local! {
    /// Spacing of 3D samples (coarser for the random-parameter sweeps).
    static SPACING: Cell<f64> = const { Cell::new(0.006) };
}

fn s3() -> f64 {
    SPACING.with(|s| s.get())
}

/// Spacing of 2D samples.
const S2: f64 = 2e-4;

fn run(name: &str, case: Case, seed: u64, points: usize) {
    let Case { sdf, expect, surface, h, inside, domain, tol } = case;
    sdf.check().unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(sdf.exactness(), expect, "{name}: exactness");
    let is2d = sdf.dim() == Dim::D2;
    assert!(!surface.is_empty(), "{name}: no samples");

    // bounds() holds the sampled surface
    let b = sdf.bounds();
    let (blo, bhi) = (p3(b.min), p3(b.max));
    let size = (0..if is2d { 2 } else { 3 })
        .map(|i| (bhi[i] - blo[i]).min(4.0))
        .fold(0.0, f64::max)
        .max(if b.is_finite() || is2d { 0.0 } else { 2.0 });
    for s in &surface {
        for i in 0..if is2d { 2 } else { 3 } {
            let slack = 1e-5 * (1.0 + size);
            assert!(s[i] >= blo[i] - slack && s[i] <= bhi[i] + slack, "{name}: sample {s:?} outside bounds {b:?}");
        }
    }

    let (dlo, dhi) = domain.unwrap_or_else(|| {
        let g = 0.4 * size + 0.05;
        let mut lo = [blo[0] - g, blo[1] - g, blo[2] - g];
        let mut hi = [bhi[0] + g, bhi[1] + g, bhi[2] + g];
        if is2d {
            (lo[2], hi[2]) = (-1.0, 1.0);
        }
        (lo, hi)
    });
    let tree = Kd::new(surface.clone());
    let tape = sdf.compile().unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut pe = PointEval::new(&tape);
    let mut rng = Rng::new(seed);
    // (the float tolerance only: the sampling's `h` enters the lower bound alone)
    let tol = tol + 2e-5 * (1.0 + size);
    let spread = 0.5 * size;

    // a random point: uniform in the domain, or near a random sample
    let point = |rng: &mut Rng| -> Vec3 {
        let p = if rng.below(3) == 0 {
            [rng.range(dlo[0], dhi[0]), rng.range(dlo[1], dhi[1]), rng.range(dlo[2], dhi[2])]
        } else {
            let s = surface[rng.below(surface.len())];
            let r = rng.unit();
            let mut p = add(s, scale(rng.dir(is2d), r * r * spread));
            if is2d {
                p[2] = rng.range(-1.0, 1.0);
            }
            p
        };
        // one in four on an axis plane (x, y or z exactly 0), where the
        // formulas' symmetric cases meet: a moon's bite inside its disk read
        // 5.4 on y = 0 where the disk was 0.6 away, a point never drawn at random
        let mut p = p;
        if rng.below(4) == 0 {
            p[rng.below(if is2d { 2 } else { 3 })] = 0.0;
        }
        // inside the domain (unbounded shapes are sampled only near it)
        let p: Vec<f64> = (0..3).map(|i| p[i].clamp(dlo[i], dhi[i])).collect();
        Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)
    };

    for _ in 0..points {
        let pf = point(&mut rng);
        let d = sdf.eval_reference(pf) as f64;
        let dt = pe.eval(pf) as f64;
        assert!((d - dt).abs() <= 1e-5 * d.abs().max(1.0), "{name}: tape {dt} != reference {d} at {pf}");
        let mut p = p3(pf);
        if is2d {
            p[2] = 0.0;
        }
        let t = tree.nearest(p);
        let ins = inside.as_ref().map(|f| f(p));
        let exact_here = match expect {
            Exactness::Exact => true,
            Exactness::ExactOutside => ins != Some(true),
            _ => false,
        };
        // never beyond the true distance (which is at most t)
        assert!(d.abs() <= t + tol, "{name}: |f| = {} exceeds the distance {t} at {pf} (tol {tol})", d.abs());
        if exact_here {
            // and, for exact fields, not below it (which is at least t − h)
            assert!(d.abs() >= t - h - tol, "{name}: |f| = {} below the distance {t} at {pf} (tol {tol})", d.abs());
        }
        match ins {
            // (clear of the surface: the true distance, at least t − h, is over the float tolerance)
            Some(ins) if t > h + 2.0 * tol => {
                assert_eq!(d < 0.0, ins, "{name}: sign of {d} at {pf} (inside: {ins}, distance {t})")
            }
            None => assert!(d >= 0.0, "{name}: unsigned field negative ({d}) at {pf}"),
            _ => {}
        }
    }

    // |f(p) − f(q)| ≤ L·|p − q|
    let l = sdf.lipschitz() as f64;
    for i in 0..points / 2 {
        let pf = point(&mut rng);
        let r = size * 10f64.powf(rng.range(-3.0, 0.0));
        let off = scale(rng.dir(false), r);
        let qf = pf + Vec3::new(off[0] as f32, off[1] as f32, off[2] as f32);
        let (fp, fq) = (sdf.eval_reference(pf) as f64, sdf.eval_reference(qf) as f64);
        let dist = len(sub(p3(pf), p3(qf)));
        assert!((fp - fq).abs() <= l * dist + 1e-4, "{name}: pair {i}: |{fp} - {fq}| > {l}·{dist} at {pf}, {qf}");
    }
}

// ---- 3D cases (parameters are f32-exact f64s) -----------------------------------------

fn v3f(p: P) -> Vec3 {
    Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

fn sphere_case(r: f64) -> Case {
    let mut s = Vec::new();
    sphere_at(&mut s, [0.0; 3], r, s3());
    Case::new(sphere(r as f32), s, s3(), move |p| len(p) < r)
}

fn box3_case(b: P) -> Case {
    let mut s = Vec::new();
    box_faces(&mut s, [0.0; 3], b, s3());
    Case::new(box3(v3f(b)), s, s3(), move |p| (0..3).all(|i| p[i].abs() < b[i]))
}

/// The surface of the box `bi` grown by `r`: faces, quarter cylinders, sphere octants.
fn rounded_box_surface(bi: P, r: f64, s: f64) -> Vec<P> {
    let mut out = Vec::new();
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        // faces
        for sign in [-1.0, 1.0] {
            let mut o = [0.0; 3];
            o[i] = sign * (bi[i] + r);
            o[j] = -bi[j];
            o[k] = -bi[k];
            let mut u = [0.0; 3];
            let mut v = [0.0; 3];
            u[j] = 2.0 * bi[j];
            v[k] = 2.0 * bi[k];
            rect3(&mut out, o, u, v, s);
        }
        // edges along axis i
        let na = ((FRAC_PI_2 * r / s).ceil() as usize).max(1);
        let nl = ((2.0 * bi[i] / s).ceil() as usize).max(1);
        for sj in [-1.0, 1.0] {
            for sk in [-1.0, 1.0] {
                for a in 0..=na {
                    let ang = FRAC_PI_2 * a as f64 / na as f64;
                    for l in 0..=nl {
                        let mut p = [0.0; 3];
                        p[i] = -bi[i] + 2.0 * bi[i] * l as f64 / nl as f64;
                        p[j] = sj * (bi[j] + r * ang.cos());
                        p[k] = sk * (bi[k] + r * ang.sin());
                        out.push(p);
                    }
                }
            }
        }
    }
    // corners
    let nt = ((FRAC_PI_2 * r / s).ceil() as usize).max(1);
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                for a in 0..=nt {
                    let th = FRAC_PI_2 * a as f64 / nt as f64;
                    let np = ((FRAC_PI_2 * r * th.sin() / s).ceil() as usize).max(1);
                    for b in 0..=np {
                        let ph = FRAC_PI_2 * b as f64 / np as f64;
                        out.push([
                            sx * (bi[0] + r * th.sin() * ph.cos()),
                            sy * (bi[1] + r * th.sin() * ph.sin()),
                            sz * (bi[2] + r * th.cos()),
                        ]);
                    }
                }
            }
        }
    }
    out
}

fn round_box_case(b: P, r: f64) -> Case {
    let bi = [b[0] - r, b[1] - r, b[2] - r];
    let s = rounded_box_surface(bi, r, s3());
    Case::new(round_box(v3f(b), r as f32), s, s3(), move |p| {
        let q = [(p[0].abs() - bi[0]).max(0.0), (p[1].abs() - bi[1]).max(0.0), (p[2].abs() - bi[2]).max(0.0)];
        len(q) < r
    })
}

fn box_frame_case(b: P, e: f64) -> Case {
    let in_frame = move |p: P, m: f64| {
        (0..3).all(|i| p[i].abs() < b[i] - m) && (0..3).filter(|&i| p[i].abs() > b[i] - 2.0 * e + m).count() >= 2
    };
    let mut s = Vec::new();
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        for sj in [-1.0, 1.0] {
            for sk in [-1.0, 1.0] {
                let mut c = [0.0; 3];
                c[j] = sj * (b[j] - e);
                c[k] = sk * (b[k] - e);
                let mut h = [e; 3];
                h[i] = b[i];
                box_faces(&mut s, c, h, s3());
            }
        }
    }
    // keep the bars' faces that are not inside the frame
    s.retain(|p| !in_frame(*p, 1e-9));
    Case::new(box_frame(v3f(b), e as f32), s, s3(), move |p| in_frame(p, 0.0))
}

fn torus_case(big: f64, small: f64) -> Case {
    let mut prof = Vec::new();
    arc2(&mut prof, [big, 0.0], small, 0.0, TAU, s3());
    // the profile in the half plane ρ ≥ 0, outside the mirrored disk (a spindle torus)
    prof.retain(|q| q[0] >= 0.0 && len2(sub2(*q, [-big, 0.0])) >= small * (1.0 - 1e-9));
    let c = Case::new(torus(big as f32, small as f32), revolve_y(&prof, s3()), s3(), move |p| {
        (len2([p[0], p[2]]) - big).hypot(p[1]) < small
    });
    // a tube wider than its ring overlaps itself: exact outside only
    if small > big { c.expect(Exactness::ExactOutside) } else { c }
}

/// Whether a tube of radius `rb` about an arc of radius `ra` spanning ±`deg` stays
/// clear of itself: its round ends 2·rb apart where the arc passes a half circle.
fn tube_clear(deg: f64, ra: f64, rb: f64) -> bool {
    rb <= ra && (deg <= 90.0 || deg >= 180.0 || ra * deg.to_radians().sin() >= rb)
}

fn capped_torus_case(deg: f64, ra: f64, rb: f64) -> Case {
    let half = deg.to_radians();
    // the tube about the arc, then the end spheres, then drop what lies inside
    let step = s3() * ra / (ra + rb);
    let n = (2.0 * half * ra / step).ceil() as usize;
    let curve: Vec<(P, P)> = (0..=n)
        .map(|i| {
            let a = -half + 2.0 * half * i as f64 / n as f64;
            ([ra * a.sin(), ra * a.cos(), 0.0], [a.cos(), -a.sin(), 0.0])
        })
        .collect();
    let mut s = Vec::new();
    tube(&mut s, &curve, rb, s3());
    for sign in [-1.0, 1.0] {
        sphere_at(&mut s, [sign * ra * half.sin(), ra * half.cos(), 0.0], rb, s3());
    }
    s.retain(|p| dist_arc_xy(*p, ra, half) >= rb * (1.0 - 1e-9));
    let c = Case::new(capped_torus(deg as f32, ra as f32, rb as f32), s, s3(), move |p| dist_arc_xy(p, ra, half) < rb);
    if tube_clear(deg, ra, rb) { c } else { c.expect(Exactness::ExactOutside) }
}

fn link_case(le: f64, r1: f64, r2: f64) -> Case {
    // the centre line: two half circles and two straight sides
    let step = s3() * r1 / (r1 + r2);
    let mut curve = Vec::new();
    let n = (PI * r1 / step).ceil() as usize;
    for sign in [-1.0, 1.0] {
        for i in 0..=n {
            let a = PI * i as f64 / n as f64;
            curve.push(([r1 * a.cos(), sign * (le + r1 * a.sin()), 0.0], [-a.sin(), sign * a.cos(), 0.0]));
        }
    }
    let m = (2.0 * le / s3()).ceil() as usize;
    for sign in [-1.0, 1.0] {
        for i in 0..=m {
            curve.push(([sign * r1, -le + 2.0 * le * i as f64 / m.max(1) as f64, 0.0], [0.0, 1.0, 0.0]));
        }
    }
    let dist_curve = move |p: P| {
        let mut d = f64::INFINITY;
        for sign in [-1.0, 1.0] {
            // the half circle about (0, ±le): on it where p is beyond the centre, else its ends
            let q = sub(p, [0.0, sign * le, 0.0]);
            d = d.min(if q[1] * sign >= 0.0 {
                (len2([q[0], q[1]]) - r1).hypot(q[2])
            } else {
                len(sub(q, [r1, 0.0, 0.0])).min(len(sub(q, [-r1, 0.0, 0.0])))
            });
            d = d.min(dist_seg(p, [sign * r1, -le, 0.0], [sign * r1, le, 0.0]));
        }
        d
    };
    let mut s = Vec::new();
    tube(&mut s, &curve, r2, s3());
    s.retain(|p| dist_curve(*p) >= r2 * (1.0 - 1e-9));
    let c = Case::new(link(le as f32, r1 as f32, r2 as f32), s, s3(), move |p| dist_curve(p) < r2);
    if r2 > r1 { c.expect(Exactness::ExactOutside) } else { c }
}

fn cylinder_case(c: Q, r: f64) -> Case {
    // the nearest point has p's height, so the side within the domain's heights suffices
    let (lo, hi) = ([-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]);
    let mut prof = Vec::new();
    seg2(&mut prof, [r, lo[1] - 0.1], [r, hi[1] + 0.1], s3());
    let mut s = Vec::new();
    revolve(&mut s, &prof, [c[0], 0.0, c[1]], [0.0, 1.0, 0.0], s3());
    let sdf = cylinder(Vec2::new(c[0] as f32, c[1] as f32), r as f32);
    Case::new(sdf, s, s3(), move |p| (p[0] - c[0]).hypot(p[2] - c[1]) < r).domain(lo, hi)
}

fn capped_cylinder_case(h: f64, r: f64) -> Case {
    let mut prof = Vec::new();
    seg2(&mut prof, [0.0, -h], [r, -h], s3());
    seg2(&mut prof, [r, -h], [r, h], s3());
    seg2(&mut prof, [r, h], [0.0, h], s3());
    Case::new(capped_cylinder(h as f32, r as f32), revolve_y(&prof, s3()), s3(), move |p| {
        p[1].abs() < h && len2([p[0], p[2]]) < r
    })
}

fn capped_cylinder_between_case(pa: P, pb: P, r: f64) -> Case {
    let l = len(sub(pb, pa));
    let d = norm(sub(pb, pa));
    let mut prof = Vec::new();
    seg2(&mut prof, [0.0, 0.0], [r, 0.0], s3());
    seg2(&mut prof, [r, 0.0], [r, l], s3());
    seg2(&mut prof, [r, l], [0.0, l], s3());
    let mut s = Vec::new();
    revolve(&mut s, &prof, pa, d, s3());
    Case::new(capped_cylinder_between(v3f(pa), v3f(pb), r as f32), s, s3(), move |p| {
        let t = dot(sub(p, pa), d);
        (0.0..l).contains(&t) && len(sub(sub(p, pa), scale(d, t))) < r
    })
}

fn rounded_cylinder_case(ra: f64, rb: f64, h: f64) -> Case {
    let s = s3();
    let mut prof = Vec::new();
    seg2(&mut prof, [0.0, -h], [ra - rb, -h], s);
    arc2(&mut prof, [ra - rb, -h + rb], rb, -FRAC_PI_2, 0.0, s);
    seg2(&mut prof, [ra, -h + rb], [ra, h - rb], s);
    arc2(&mut prof, [ra - rb, h - rb], rb, 0.0, FRAC_PI_2, s);
    seg2(&mut prof, [ra - rb, h], [0.0, h], s);
    Case::new(rounded_cylinder(ra as f32, rb as f32, h as f32), revolve_y(&prof, s), s, move |p| {
        let (x, y) = (len2([p[0], p[2]]), p[1].abs());
        x < ra && y < h && !(x > ra - rb && y > h - rb && (x - (ra - rb)).hypot(y - (h - rb)) > rb)
    })
}

fn cone_case(deg: f64, h: f64) -> Case {
    let tan = deg.to_radians().tan();
    let mut prof = Vec::new();
    seg2(&mut prof, [0.0, 0.0], [h * tan, -h], s3());
    seg2(&mut prof, [h * tan, -h], [0.0, -h], s3());
    Case::new(cone(deg as f32, h as f32), revolve_y(&prof, s3()), s3(), move |p| {
        p[1] < 0.0 && p[1] > -h && len2([p[0], p[2]]) < -p[1] * tan
    })
}

fn capped_cone_case(h: f64, r1: f64, r2: f64) -> Case {
    let mut prof = Vec::new();
    seg2(&mut prof, [0.0, -h], [r1, -h], s3());
    seg2(&mut prof, [r1, -h], [r2, h], s3());
    seg2(&mut prof, [r2, h], [0.0, h], s3());
    Case::new(capped_cone(h as f32, r1 as f32, r2 as f32), revolve_y(&prof, s3()), s3(), move |p| {
        p[1].abs() < h && len2([p[0], p[2]]) < r1 + (r2 - r1) * (p[1] + h) / (2.0 * h)
    })
}

/// The outline of two disks (radius r1 at the origin, r2 at (0, h)) and their tangent
/// hull: the ρ ≥ 0 half, or the whole outline.
fn uneven_capsule_profile(r1: f64, r2: f64, h: f64, s: f64, full: bool) -> Vec<Q> {
    // the tangent line touches both circles where the normal has sine (r1 − r2)/h
    let phi = ((r1 - r2) / h).asin();
    let mut prof = Vec::new();
    arc2(&mut prof, [0.0, 0.0], r1, -FRAC_PI_2, phi, s);
    seg2(&mut prof, [r1 * phi.cos(), r1 * phi.sin()], [r2 * phi.cos(), h + r2 * phi.sin()], s);
    arc2(&mut prof, [0.0, h], r2, phi, FRAC_PI_2, s);
    if full {
        let mirror: Vec<Q> = prof.iter().map(|q| [-q[0], q[1]]).collect();
        prof.extend(mirror);
    }
    prof
}

/// Inside the hull of the disks along a segment with linearly varying radius: the
/// minimum over t of |q − c(t)| − r(t) (convex in t) by ternary search.
fn in_uneven_capsule(q: Q, r1: f64, r2: f64, h: f64) -> bool {
    let f = |t: f64| (q[0]).hypot(q[1] - t * h) - (r1 + (r2 - r1) * t);
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..100 {
        let (a, b) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if f(a) < f(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    f(0.5 * (lo + hi)).min(f(0.0)).min(f(1.0)) < 0.0
}

fn round_cone_case(r1: f64, r2: f64, h: f64) -> Case {
    let prof = uneven_capsule_profile(r1, r2, h, s3(), false);
    Case::new(round_cone(r1 as f32, r2 as f32, h as f32), revolve_y(&prof, s3()), s3(), move |p| {
        in_uneven_capsule([len2([p[0], p[2]]), p[1]], r1, r2, h)
    })
}

fn plane_case(n: P, off: f64) -> Case {
    let u = norm(n);
    // the plane's points nearest to the domain: a square about the origin's projection
    let half = 1.5 * 3f64.sqrt() + 0.1;
    let (a, b) = basis(u);
    let o = add(scale(u, -off), add(scale(a, -half), scale(b, -half)));
    let sp = 2.0 * s3();
    let mut s = Vec::new();
    rect3(&mut s, o, scale(a, 2.0 * half), scale(b, 2.0 * half), sp);
    Case::new(plane(v3f(n), off as f32), s, sp, move |p| dot(u, p) + off < 0.0).domain([-1.5; 3], [1.5; 3])
}

/// Side faces of a prism along z over the closed polygon `v`, half length `hz`.
fn prism_sides(out: &mut Vec<P>, v: &[Q], hz: f64, s: f64) {
    for i in 0..v.len() {
        let (a, b) = (v[i], v[(i + 1) % v.len()]);
        rect3(out, [a[0], a[1], -hz], [b[0] - a[0], b[1] - a[1], 0.0], [0.0, 0.0, 2.0 * hz], s);
    }
}

fn hex_prism_case(r: f64, hz: f64) -> Case {
    let big = r * 2.0 / 3f64.sqrt();
    // corners from +x, counter-clockwise (flat top)
    let v: Vec<Q> = (0..6).map(|i| PI / 3.0 * i as f64).map(|a| [big * a.cos(), big * a.sin()]).collect();
    let mut s = Vec::new();
    for i in 0..6 {
        let (a, b) = (v[i], v[(i + 1) % 6]);
        for z in [-hz, hz] {
            tri3(&mut s, [0.0, 0.0, z], [a[0], a[1], z], [b[0], b[1], z], s3());
        }
    }
    prism_sides(&mut s, &v, hz, s3());
    Case::new(hex_prism(Vec2::new(r as f32, hz as f32)), s, s3(), move |p| {
        p[2].abs() < hz && in_polygon([p[0], p[1]], &v)
    })
}

fn tri_prism_case(hx: f64, hz: f64) -> Case {
    let k = 3f64.sqrt() / 2.0;
    let v = vec![[0.0, hx], [-hx * k, -hx * 0.5], [hx * k, -hx * 0.5]];
    let mut s = Vec::new();
    for z in [-hz, hz] {
        tri3(&mut s, [v[0][0], v[0][1], z], [v[1][0], v[1][1], z], [v[2][0], v[2][1], z], s3());
    }
    prism_sides(&mut s, &v, hz, s3());
    Case::new(tri_prism(Vec2::new(hx as f32, hz as f32)), s, s3(), move |p| {
        p[2].abs() < hz && in_polygon([p[0], p[1]], &v)
    })
}

/// A round-ended tube of radius r along the segment from `o` of length `l` along `d`.
fn capsule_surface(o: P, d: P, l: f64, r: f64) -> Vec<P> {
    let mut prof = Vec::new();
    arc2(&mut prof, [0.0, 0.0], r, -FRAC_PI_2, 0.0, s3());
    seg2(&mut prof, [r, 0.0], [r, l], s3());
    arc2(&mut prof, [0.0, l], r, 0.0, FRAC_PI_2, s3());
    let mut s = Vec::new();
    revolve(&mut s, &prof, o, d, s3());
    s
}

fn capsule_case(pa: P, pb: P, r: f64) -> Case {
    let s = capsule_surface(pa, norm(sub(pb, pa)), len(sub(pb, pa)), r);
    Case::new(capsule(v3f(pa), v3f(pb), r as f32), s, s3(), move |p| dist_seg(p, pa, pb) < r)
}

fn vertical_capsule_case(h: f64, r: f64) -> Case {
    let s = capsule_surface([0.0; 3], [0.0, 1.0, 0.0], h, r);
    Case::new(vertical_capsule(h as f32, r as f32), s, s3(), move |p| dist_seg(p, [0.0; 3], [0.0, h, 0.0]) < r)
}

fn solid_angle_case(deg: f64, ra: f64) -> Case {
    let half = deg.to_radians();
    let mut prof = Vec::new();
    // from +y (angle π/2 from +ρ) down to the rim, then the cone back to the centre
    arc2(&mut prof, [0.0, 0.0], ra, FRAC_PI_2, FRAC_PI_2 - half, s3());
    seg2(&mut prof, [ra * half.sin(), ra * half.cos()], [0.0, 0.0], s3());
    Case::new(solid_angle(deg as f32, ra as f32), revolve_y(&prof, s3()), s3(), move |p| {
        len(p) < ra && angle_from_y(len2([p[0], p[2]]), p[1]) < half
    })
}

fn cut_sphere_case(r: f64, h: f64) -> Case {
    let w = (r * r - h * h).sqrt();
    let mut prof = Vec::new();
    seg2(&mut prof, [0.0, h], [w, h], s3());
    arc2(&mut prof, [0.0, 0.0], r, h.atan2(w), FRAC_PI_2, s3());
    Case::new(cut_sphere(r as f32, h as f32), revolve_y(&prof, s3()), s3(), move |p| len(p) < r && p[1] > h)
}

fn cut_hollow_sphere_case(r: f64, h: f64, t: f64) -> Case {
    // the profile is a thick arc about −y up to the rim at (w, h): offset arcs and the
    // rim's circle, minus what lies inside
    let w = (r * r - h * h).sqrt();
    let half = (-h / r).acos();
    let dist_arc = move |q: Q| dist_arc_xy([q[0], -q[1], 0.0], r, half);
    let rim = h.atan2(w);
    let mut prof = Vec::new();
    arc2(&mut prof, [0.0, 0.0], r + t, -FRAC_PI_2, rim, s3());
    if t < r {
        arc2(&mut prof, [0.0, 0.0], r - t, -FRAC_PI_2, rim, s3());
    }
    arc2(&mut prof, [w, h], t, 0.0, TAU, s3() * w / (w + t));
    prof.retain(|q| q[0] >= 0.0 && dist_arc(*q) >= t * (1.0 - 1e-9));
    let c = Case::new(cut_hollow_sphere(r as f32, h as f32, t as f32), revolve_y(&prof, s3()), s3(), move |p| {
        dist_arc([len2([p[0], p[2]]), p[1]]) < t
    });
    if tube_clear(half.to_degrees(), r, t) { c } else { c.expect(Exactness::ExactOutside) }
}

fn octahedron_case(e: f64) -> Case {
    let mut s = Vec::new();
    for sx in [-e, e] {
        for sy in [-e, e] {
            for sz in [-e, e] {
                tri3(&mut s, [sx, 0.0, 0.0], [0.0, sy, 0.0], [0.0, 0.0, sz], s3());
            }
        }
    }
    Case::new(octahedron(e as f32), s, s3(), move |p| p[0].abs() + p[1].abs() + p[2].abs() < e)
}

fn pyramid_case(h: f64) -> Case {
    let c = [[-0.5, 0.0, -0.5], [0.5, 0.0, -0.5], [0.5, 0.0, 0.5], [-0.5, 0.0, 0.5]];
    let mut s = Vec::new();
    rect3(&mut s, c[0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], s3());
    for i in 0..4 {
        tri3(&mut s, c[i], c[(i + 1) % 4], [0.0, h, 0.0], s3());
    }
    Case::new(pyramid(h as f32), s, s3(), move |p| {
        let k = 0.5 * (1.0 - p[1] / h);
        p[1] > 0.0 && p[1] < h && p[0].abs() < k && p[2].abs() < k
    })
}

fn ellipsoid_case(r: P) -> Case {
    // rings of the parametrization (rx·sinθ·cosφ, ry·cosθ, rz·sinθ·sinφ)
    let rmax = r[0].max(r[1]).max(r[2]);
    let nt = (PI * rmax / s3()).ceil() as usize;
    let mut s = Vec::new();
    for i in 0..=nt {
        let th = PI * i as f64 / nt as f64;
        let np = (TAU * r[0].max(r[2]) * th.sin() / s3()).ceil().max(1.0) as usize;
        for j in 0..np {
            let ph = TAU * j as f64 / np as f64;
            s.push([r[0] * th.sin() * ph.cos(), r[1] * th.cos(), r[2] * th.sin() * ph.sin()]);
        }
    }
    Case::new(ellipsoid(v3f(r)), s, s3(), move |p| (0..3).map(|i| (p[i] / r[i]).powi(2)).sum::<f64>() < 1.0)
        .expect(Exactness::Bound)
}

fn triangle_case(a: P, b: P, c: P) -> Case {
    let mut s = Vec::new();
    tri3(&mut s, a, b, c, s3());
    Case::unsigned(triangle(v3f(a), v3f(b), v3f(c)), s, s3())
}

fn quad_case(c: [P; 4]) -> Case {
    let mut s = Vec::new();
    tri3(&mut s, c[0], c[1], c[2], s3());
    tri3(&mut s, c[0], c[2], c[3], s3());
    Case::unsigned(quad(v3f(c[0]), v3f(c[1]), v3f(c[2]), v3f(c[3])), s, s3()).tol(1e-4)
}

/// A convex quad: corners on an ellipse at increasing angles, in a tilted plane.
fn random_quad(r: &mut Rng) -> [P; 4] {
    let (u, v0) = (r.dir(false), r.dir(false));
    let v = norm(vcross(norm(vcross(u, v0)), u));
    let (o, ea, eb) = (r.pt(-0.3, 0.3), r.range(0.3, 1.0), r.range(0.3, 1.0));
    let mut a: Vec<f64> = (0..4).map(|i| TAU * (i as f64 + r.range(0.1, 0.9)) / 4.0).collect();
    a.sort_by(f64::total_cmp);
    let pt = |t: f64| add(o, add(scale(u, ea * t.cos()), scale(v, eb * t.sin())));
    let f = |p: P| [p[0] as f32 as f64, p[1] as f32 as f64, p[2] as f32 as f64];
    [f(pt(a[0])), f(pt(a[1])), f(pt(a[2])), f(pt(a[3]))]
}

// ---- 2D cases -------------------------------------------------------------------------

fn v2f(q: Q) -> Vec2 {
    Vec2::new(q[0] as f32, q[1] as f32)
}

/// The closed polygon `v`'s edges, and the even-odd membership.
fn polygon_case_of(sdf: Sdf, v: Vec<Q>) -> Case {
    let mut s = Vec::new();
    poly2(&mut s, &v, S2);
    Case::new(sdf, flat(s), S2 / 2.0, move |p| in_polygon([p[0], p[1]], &v))
}

fn circle_case(r: f64) -> Case {
    let mut s = Vec::new();
    arc2(&mut s, [0.0, 0.0], r, 0.0, TAU, S2);
    Case::new(circle(r as f32), flat(s), S2 / 2.0, move |p| len2([p[0], p[1]]) < r)
}

fn box2_case(b: Q) -> Case {
    polygon_case_of(box2(v2f(b)), vec![[-b[0], -b[1]], [b[0], -b[1]], [b[0], b[1]], [-b[0], b[1]]])
}

/// Radii: top right, bottom right, top left, bottom left.
fn rounded_box2_case(b: Q, r: [f64; 4]) -> Case {
    let ([bx, by], [tr, br, tl, bl]) = (b, r);
    let mut s = Vec::new();
    seg2(&mut s, [-(bx - tl), by], [bx - tr, by], S2);
    seg2(&mut s, [bx, by - tr], [bx, -(by - br)], S2);
    seg2(&mut s, [bx - br, -by], [-(bx - bl), -by], S2);
    seg2(&mut s, [-bx, -(by - bl)], [-bx, by - tl], S2);
    arc2(&mut s, [bx - tr, by - tr], tr, 0.0, FRAC_PI_2, S2);
    arc2(&mut s, [-(bx - tl), by - tl], tl, FRAC_PI_2, PI, S2);
    arc2(&mut s, [-(bx - bl), -(by - bl)], bl, PI, 1.5 * PI, S2);
    arc2(&mut s, [bx - br, -(by - br)], br, 1.5 * PI, TAU, S2);
    let sdf = rounded_box2(v2f(b), Vec4::new(tr as f32, br as f32, tl as f32, bl as f32));
    Case::new(sdf, flat(s), S2 / 2.0, move |p| {
        let r = match (p[0] > 0.0, p[1] > 0.0) {
            (true, true) => tr,
            (true, false) => br,
            (false, true) => tl,
            (false, false) => bl,
        };
        let (x, y) = (p[0].abs(), p[1].abs());
        x < bx && y < by && !(x > bx - r && y > by - r && (x - (bx - r)).hypot(y - (by - r)) > r)
    })
}

fn oriented_box2_case(a: Q, b: Q, th: f64) -> Case {
    let l = len2(sub2(b, a));
    let n = [-(b[1] - a[1]) / l * th / 2.0, (b[0] - a[0]) / l * th / 2.0];
    let c = vec![
        [a[0] + n[0], a[1] + n[1]],
        [b[0] + n[0], b[1] + n[1]],
        [b[0] - n[0], b[1] - n[1]],
        [a[0] - n[0], a[1] - n[1]],
    ];
    polygon_case_of(oriented_box2(v2f(a), v2f(b), th as f32), c)
}

fn segment_case(a: Q, b: Q) -> Case {
    let mut s = Vec::new();
    seg2(&mut s, a, b, S2);
    Case::unsigned(segment(v2f(a), v2f(b)), flat(s), S2 / 2.0)
}

fn half_plane_case(n: Q, off: f64) -> Case {
    let u = [n[0] / len2(n), n[1] / len2(n)];
    let half = 1.5 * 2f64.sqrt() + 0.1;
    let (o, t) = ([-u[0] * off, -u[1] * off], [-u[1], u[0]]);
    let mut s = Vec::new();
    seg2(&mut s, [o[0] - half * t[0], o[1] - half * t[1]], [o[0] + half * t[0], o[1] + half * t[1]], S2);
    Case::new(half_plane(v2f(n), off as f32), flat(s), S2 / 2.0, move |p| u[0] * p[0] + u[1] * p[1] + off < 0.0)
        .domain([-1.5, -1.5, -1.0], [1.5, 1.5, 1.0])
}

fn triangle2_case(v: [Q; 3]) -> Case {
    polygon_case_of(triangle2(v2f(v[0]), v2f(v[1]), v2f(v[2])), v.to_vec())
}

fn equilateral_triangle_case(r: f64) -> Case {
    let k = 3f64.sqrt();
    polygon_case_of(equilateral_triangle(r as f32), vec![[-r, -r / k], [r, -r / k], [0.0, 2.0 * r / k]])
}

fn isosceles_triangle_case(q: Q) -> Case {
    polygon_case_of(isosceles_triangle(v2f(q)), vec![[0.0, 0.0], [q[0], q[1]], [-q[0], q[1]]])
}

fn rhombus_case(b: Q) -> Case {
    polygon_case_of(rhombus(v2f(b)), vec![[b[0], 0.0], [0.0, b[1]], [-b[0], 0.0], [0.0, -b[1]]])
}

fn trapezoid_case(r1: f64, r2: f64, he: f64) -> Case {
    polygon_case_of(trapezoid(r1 as f32, r2 as f32, he as f32), vec![[-r1, -he], [r1, -he], [r2, he], [-r2, he]])
}

fn parallelogram_case(wi: f64, he: f64, sk: f64) -> Case {
    let v = vec![[-wi - sk, -he], [wi - sk, -he], [wi + sk, he], [-wi + sk, he]];
    polygon_case_of(parallelogram(wi as f32, he as f32, sk as f32), v)
}

/// A regular n-gon of inradius r with a flat top edge: corners at angles (from +y)
/// ±π/n, ±3π/n, …
fn regular(n: usize, r: f64) -> Vec<Q> {
    let big = r / (PI / n as f64).cos();
    (0..n).map(|i| PI / n as f64 * (2 * i + 1) as f64).map(|a| [big * a.sin(), big * a.cos()]).collect()
}

fn pentagon_case(r: f64) -> Case {
    polygon_case_of(pentagon(r as f32), regular(5, r))
}

fn hexagon_case(r: f64) -> Case {
    polygon_case_of(hexagon(r as f32), regular(6, r))
}

fn octagon_case(r: f64) -> Case {
    polygon_case_of(octagon(r as f32), regular(8, r))
}

fn star_case(r: f64, n: u32, m: f64) -> Case {
    let (an, en) = (PI / n as f64, PI / m);
    // tips at radius r every 2π/n from +y; inner corners halfway, at r·sin(en − an)/sin(en)
    let ri = r * (en - an).sin() / en.sin();
    let v: Vec<Q> = (0..2 * n as usize)
        .map(|i| {
            let (a, rr) = (an * i as f64, if i % 2 == 0 { r } else { ri });
            [rr * a.sin(), rr * a.cos()]
        })
        .collect();
    polygon_case_of(star(r as f32, n, m as f32), v).tol(1e-4)
}

fn pie_case(deg: f64, r: f64) -> Case {
    let half = deg.to_radians();
    let mut s = Vec::new();
    arc2(&mut s, [0.0, 0.0], r, FRAC_PI_2 - half, FRAC_PI_2 + half, S2);
    seg2(&mut s, [0.0, 0.0], [r * half.sin(), r * half.cos()], S2);
    seg2(&mut s, [0.0, 0.0], [-r * half.sin(), r * half.cos()], S2);
    Case::new(pie(deg as f32, r as f32), flat(s), S2 / 2.0, move |p| {
        len2([p[0], p[1]]) < r && angle_from_y(p[0], p[1]) < half
    })
}

fn arc_case(deg: f64, ra: f64, rb: f64) -> Case {
    let half = deg.to_radians();
    let dist_arc = move |p: P| dist_arc_xy([p[0], p[1], 0.0], ra, half);
    // the two offset arcs and the end circles, then drop what lies inside
    let mut s = Vec::new();
    arc2(&mut s, [0.0, 0.0], ra + rb, FRAC_PI_2 - half, FRAC_PI_2 + half, S2);
    if rb < ra {
        arc2(&mut s, [0.0, 0.0], ra - rb, FRAC_PI_2 - half, FRAC_PI_2 + half, S2);
    }
    for sign in [-1.0, 1.0] {
        arc2(&mut s, [sign * ra * half.sin(), ra * half.cos()], rb, 0.0, TAU, S2);
    }
    let mut s = flat(s);
    s.retain(|p| dist_arc(*p) >= rb * (1.0 - 1e-9));
    let c = Case::new(arc(deg as f32, ra as f32, rb as f32), s, S2 / 2.0, move |p| dist_arc(p) < rb);
    if tube_clear(deg, ra, rb) { c } else { c.expect(Exactness::ExactOutside) }
}

fn ring_case(deg: f64, r: f64, th: f64) -> Case {
    let half = deg.to_radians();
    let (ri, ro) = (r - th / 2.0, r + th / 2.0);
    let mut s = Vec::new();
    for rr in [ri, ro] {
        arc2(&mut s, [0.0, 0.0], rr, FRAC_PI_2 - half, FRAC_PI_2 + half, S2);
    }
    // (a full ring has no ends: no cut at −y)
    let full = deg >= 180.0;
    for sign in [-1.0, 1.0].into_iter().filter(|_| !full) {
        let d = [sign * half.sin(), half.cos()];
        seg2(&mut s, [d[0] * ri, d[1] * ri], [d[0] * ro, d[1] * ro], S2);
    }
    Case::new(ring(deg as f32, r as f32, th as f32), flat(s), S2 / 2.0, move |p| {
        let l = len2([p[0], p[1]]);
        l > ri && l < ro && (full || angle_from_y(p[0], p[1]) < half)
    })
}

fn ellipse_case(a: f64, b: f64) -> Case {
    // dense in the parameter, so that the spacing along the curve stays below s
    let s = 5e-5;
    let n = (TAU * a.max(b) / s).ceil() as usize;
    let pts: Vec<Q> = (0..n).map(|i| TAU * i as f64 / n as f64).map(|t| [a * t.cos(), b * t.sin()]).collect();
    Case::new(ellipse(Vec2::new(a as f32, b as f32)), flat(pts), s / 2.0, move |p| {
        (p[0] / a).powi(2) + (p[1] / b).powi(2) < 1.0
    })
}

fn polygon_case(v: Vec<Q>) -> Case {
    let w: Vec<Vec2> = v.iter().map(|q| v2f(*q)).collect();
    polygon_case_of(polygon(w), v)
}

fn cross_case(l: f64, w: f64) -> Case {
    let v = vec![
        [w, w],
        [w, l],
        [-w, l],
        [-w, w],
        [-l, w],
        [-l, -w],
        [-w, -w],
        [-w, -l],
        [w, -l],
        [w, -w],
        [l, -w],
        [l, w],
    ];
    polygon_case_of(cross(Vec2::new(l as f32, w as f32)), v)
}

fn vesica_case(r: f64, d: f64) -> Case {
    let b = (r * r - d * d).sqrt();
    let a = b.atan2(d);
    let mut s = Vec::new();
    // the right arc belongs to the circle about (−d, 0), the left to the one about (d, 0)
    arc2(&mut s, [-d, 0.0], r, -a, a, S2);
    arc2(&mut s, [d, 0.0], r, PI - a, PI + a, S2);
    Case::new(vesica(r as f32, d as f32), flat(s), S2 / 2.0, move |p| {
        len2([p[0] + d, p[1]]) < r && len2([p[0] - d, p[1]]) < r
    })
}

fn moon_case(d: f64, ra: f64, rb: f64) -> Case {
    // ∂(A − B) = (∂A outside B) ∪ (∂B inside A)
    let (mut a, mut b) = (Vec::new(), Vec::new());
    arc2(&mut a, [0.0, 0.0], ra, 0.0, TAU, S2);
    arc2(&mut b, [d, 0.0], rb, 0.0, TAU, S2);
    a.retain(|q| len2(sub2(*q, [d, 0.0])) >= rb * (1.0 - 1e-9));
    b.retain(|q| len2(*q) <= ra * (1.0 + 1e-9));
    a.extend(b);
    Case::new(moon(d as f32, ra as f32, rb as f32), flat(a), S2 / 2.0, move |p| {
        len2([p[0], p[1]]) < ra && len2([p[0] - d, p[1]]) > rb
    })
}

fn heart_case(sc: f64) -> Case {
    let r = 2f64.sqrt() / 4.0;
    let mut s = Vec::new();
    for sign in [-1.0, 1.0] {
        // the straight side from the tip, and the lobe's half circle beyond the line x + y = 1
        seg2(&mut s, [0.0, 0.0], [sign * 0.5, 0.5], S2 / sc);
        let start = if sign > 0.0 { -PI / 4.0 } else { PI / 4.0 - PI };
        arc2(&mut s, [sign * 0.25, 0.75], r, start, start + sign * PI, S2 / sc);
    }
    let s: Vec<Q> = s.into_iter().map(|q| [q[0] * sc, q[1] * sc]).collect();
    Case::new(heart(sc as f32), flat(s), S2 / 2.0, move |p| {
        let (x, y) = (p[0].abs() / sc, p[1] / sc);
        if x + y > 1.0 { (x - 0.25).hypot(y - 0.75) < r } else { y > x }
    })
}

/// The distance from `q` to the arc of radius `r` about `c` from angle `a0` to `a1`
/// (counter-clockwise from +x, a0 ∈ [−π, π], a0 < a1 < a0 + 2π).
fn dist_arc2(q: Q, c: Q, r: f64, a0: f64, a1: f64) -> f64 {
    let a = (q[1] - c[1]).atan2(q[0] - c[0]);
    let a = if a < a0 { a + TAU } else { a };
    if a <= a1 {
        (len2(sub2(q, c)) - r).abs()
    } else {
        let e0 = [c[0] + r * a0.cos(), c[1] + r * a0.sin()];
        let e1 = [c[0] + r * a1.cos(), c[1] + r * a1.sin()];
        len2(sub2(q, e0)).min(len2(sub2(q, e1)))
    }
}

fn egg_case(ra: f64, rb: f64) -> Case {
    let r = ra - rb;
    let k = 3f64.sqrt();
    // Moss's egg, grown by rb: a half disk below, arcs of radius 2r about (∓r, 0) up to
    // the top point, and the top point's circle between them
    let mut s = Vec::new();
    arc2(&mut s, [0.0, 0.0], ra, PI, TAU, S2);
    arc2(&mut s, [-r, 0.0], 2.0 * r + rb, 0.0, PI / 3.0, S2);
    arc2(&mut s, [r, 0.0], 2.0 * r + rb, 2.0 * PI / 3.0, PI, S2);
    arc2(&mut s, [0.0, k * r], rb, PI / 3.0, 2.0 * PI / 3.0, S2);
    let in_moss = move |q: Q| {
        if q[1] <= 0.0 { len2(q) <= r } else { len2([q[0] + r, q[1]]) <= 2.0 * r && len2([q[0] - r, q[1]]) <= 2.0 * r }
    };
    let dist_moss = move |q: Q| {
        dist_arc2(q, [0.0, 0.0], r, -PI, 0.0).min(dist_arc2(q, [-r, 0.0], 2.0 * r, 0.0, PI / 3.0)).min(dist_arc2(
            q,
            [r, 0.0],
            2.0 * r,
            2.0 * PI / 3.0,
            PI,
        ))
    };
    Case::new(egg(ra as f32, rb as f32), flat(s), S2 / 2.0, move |p| {
        let q = [p[0], p[1]];
        in_moss(q) || dist_moss(q) < rb
    })
}

fn uneven_capsule_case(r1: f64, r2: f64, h: f64) -> Case {
    let prof = uneven_capsule_profile(r1, r2, h, S2, true);
    Case::new(uneven_capsule(r1 as f32, r2 as f32, h as f32), flat(prof), S2 / 2.0, move |p| {
        in_uneven_capsule([p[0], p[1]], r1, r2, h)
    })
}

// ---- one test per hand-picked case ----------------------------------------------------

macro_rules! cases {
    ($($name:ident => $case:expr;)*) => {
        $(#[test] fn $name() { run(stringify!($name), $case, line!() as u64, 3000); })*
    };
}

cases! {
    sphere_exact => sphere_case(0.9);
    box3_exact => box3_case([0.8, 0.5, 0.6]);
    round_box_exact => round_box_case([0.8, 0.5, 0.6], 0.2);
    box_frame_exact => box_frame_case([0.8, 0.6, 0.7], 0.1);
    torus_exact => torus_case(0.8, 0.25);
    torus_spindle_exact_outside => torus_case(0.3, 0.5);
    capped_torus_exact => capped_torus_case(120.0, 0.7, 0.2);
    capped_torus_overlapping_exact_outside => capped_torus_case(165.0, 0.6, 0.3);
    capped_torus_full_exact => capped_torus_case(180.0, 0.7, 0.2);
    link_exact => link_case(0.4, 0.5, 0.15);
    cylinder_exact => cylinder_case([0.2, -0.3], 0.6);
    capped_cylinder_exact => capped_cylinder_case(0.6, 0.5);
    capped_cylinder_between_exact => capped_cylinder_between_case([-0.5, -0.3, 0.2], [0.4, 0.5, -0.3], 0.3);
    rounded_cylinder_exact => rounded_cylinder_case(0.6, 0.15, 0.5);
    cone_exact => cone_case(30.0, 1.0);
    capped_cone_exact => capped_cone_case(0.5, 0.6, 0.25);
    capped_cone_apex_up_exact => capped_cone_case(0.5, 0.25, 0.0);
    round_cone_exact => round_cone_case(0.4, 0.2, 0.8);
    plane_exact => plane_case([0.6, 2.0, -0.4], 0.25);
    hex_prism_exact => hex_prism_case(0.5, 0.4);
    tri_prism_exact => tri_prism_case(0.8, 0.4);
    capsule_exact => capsule_case([-0.4, -0.3, 0.1], [0.5, 0.4, -0.2], 0.3);
    vertical_capsule_exact => vertical_capsule_case(0.8, 0.3);
    solid_angle_narrow_exact => solid_angle_case(40.0, 0.9);
    solid_angle_wide_exact => solid_angle_case(125.0, 0.9);
    cut_sphere_low_exact => cut_sphere_case(0.8, -0.3);
    cut_sphere_high_exact => cut_sphere_case(0.8, 0.35);
    cut_hollow_sphere_low_exact => cut_hollow_sphere_case(0.8, -0.3, 0.08);
    cut_hollow_sphere_high_exact => cut_hollow_sphere_case(0.8, 0.5, 0.1);
    cut_hollow_sphere_closing_exact_outside => cut_hollow_sphere_case(0.8, 0.78, 0.25);
    octahedron_exact => octahedron_case(0.9);
    pyramid_exact => pyramid_case(1.2);
    pyramid_flat_exact => pyramid_case(0.25);
    ellipsoid_bound => ellipsoid_case([0.9, 0.5, 0.6]);
    ellipsoid_elongated_bound => ellipsoid_case([1.0, 0.25, 0.5]);
    ellipsoid_long_bound => ellipsoid_case([1.5, 0.08, 0.1]);
    ellipsoid_flat_bound => ellipsoid_case([1.2, 0.03, 1.0]);
    triangle_exact => triangle_case([-0.6, -0.3, 0.2], [0.7, -0.1, -0.4], [0.1, 0.6, 0.3]);
    quad_exact => quad_case(random_quad(&mut Rng::new(7)));
    circle_exact => circle_case(0.8);
    box2_exact => box2_case([0.7, 0.4]);
    rounded_box2_exact => rounded_box2_case([0.8, 0.5], [0.1, 0.3, 0.0, 0.5]);
    oriented_box2_exact => oriented_box2_case([-0.5, -0.2], [0.6, 0.4], 0.3);
    segment_exact => segment_case([-0.6, -0.3], [0.5, 0.4]);
    half_plane_exact => half_plane_case([0.4, 1.0], -0.1);
    triangle2_exact => triangle2_case([[-0.6, -0.4], [0.7, -0.2], [0.1, 0.6]]);
    triangle2_clockwise_exact => triangle2_case([[0.1, 0.6], [0.7, -0.2], [-0.6, -0.4]]);
    equilateral_triangle_exact => equilateral_triangle_case(0.7);
    isosceles_triangle_down_exact => isosceles_triangle_case([0.4, -0.9]);
    isosceles_triangle_up_exact => isosceles_triangle_case([0.5, 0.7]);
    rhombus_exact => rhombus_case([0.7, 0.4]);
    trapezoid_exact => trapezoid_case(0.6, 0.25, 0.4);
    parallelogram_exact => parallelogram_case(0.5, 0.35, 0.2);
    parallelogram_skewed_exact => parallelogram_case(0.2, 0.3, -0.7);
    pentagon_exact => pentagon_case(0.6);
    hexagon_exact => hexagon_case(0.6);
    octagon_exact => octagon_case(0.6);
    star_exact => star_case(0.8, 5, 3.0);
    star_regular_exact => star_case(0.8, 6, 2.0);
    pie_narrow_exact => pie_case(50.0, 0.8);
    pie_wide_exact => pie_case(130.0, 0.8);
    arc_exact => arc_case(110.0, 0.6, 0.12);
    arc_overlapping_exact_outside => arc_case(170.0, 0.5, 0.2);
    arc_full_exact => arc_case(180.0, 0.5, 0.2);
    ring_narrow_exact => ring_case(60.0, 0.6, 0.2);
    ring_wide_exact => ring_case(140.0, 0.6, 0.2);
    ring_full_exact => ring_case(180.0, 0.6, 0.2);
    ellipse_exact => ellipse_case(0.9, 0.4);
    ellipse_thin_exact => ellipse_case(1.0, 0.1);
    ellipse_thinner_tall_exact => ellipse_case(0.0625, 1.25);
    ellipse_aspect_20_exact => ellipse_case(1.0, 0.05);
    ellipse_aspect_100_bound => ellipse_case(1.0, 0.01).expect(Exactness::Bound);
    ellipse_aspect_1000_bound => ellipse_case(0.002, 2.0).expect(Exactness::Bound);
    polygon_concave_exact => polygon_case(vec![
        [-0.75, -0.5], [0.125, -0.625], [0.75, 0.0], [0.25, 0.125], [0.5, 0.75], [-0.125, 0.25], [-0.625, 0.625], [-0.25, 0.0],
    ]);
    // a pentagram in star order: the even-odd rule leaves its centre outside
    polygon_pentagram_exact => polygon_case(
        (0..5).map(|i| TAU * (2 * i) as f64 / 5.0).map(|a| [(0.8 * a.sin()) as f32 as f64, (0.8 * a.cos()) as f32 as f64]).collect()
    );
    cross_exact => cross_case(0.8, 0.25);
    cross_stubby_exact => cross_case(0.5, 0.4);
    vesica_exact => vesica_case(0.9, 0.5);
    moon_exact => moon_case(0.4, 0.7, 0.5);
    // (the cases whose symmetric points the random sweeps never draw: a bite
    // wholly inside the disk, a vesica of d = 0, a full ring, a circular ellipse)
    moon_bite_inside_exact => moon_case(0.1, 1.0, 0.5);
    vesica_disk_exact => vesica_case(1.0, 0.0);
    ellipse_circle_exact => ellipse_case(0.7, 0.7);
    moon_hole_exact => moon_case(0.2, 0.8, 0.4);
    heart_exact => heart_case(1.25);
    egg_exact => egg_case(0.6, 0.1);
    uneven_capsule_exact => uneven_capsule_case(0.4, 0.2, 0.8);
}

// ---- every primitive on seeded random parameters --------------------------------------

/// `n` random instances of one primitive; 3D ones with coarser samples and fewer points.
fn sweep(name: &str, n: usize, three_d: bool, make: impl Fn(&mut Rng) -> Case) {
    let mut r = Rng::new(name.len() as u64 * 7919 + name.bytes().map(u64::from).sum::<u64>());
    if three_d {
        SPACING.with(|s| s.set(0.012));
    }
    for i in 0..n {
        run(&format!("{name} #{i}"), make(&mut r), i as u64 + 1, if three_d { 1200 } else { 2000 });
    }
}

macro_rules! sweeps {
    ($($name:ident($n:expr, $d3:expr, $r:ident) => $make:expr;)*) => {
        mod random_parameters {
            use super::*;
            $(#[test] fn $name() { sweep(stringify!($name), $n, $d3, |$r: &mut Rng| $make); })*
        }
    };
}

sweeps! {
    sphere(3, true, r) => sphere_case(r.f(0.2, 1.5));
    box3(3, true, r) => box3_case(r.pt(0.1, 1.2));
    round_box(3, true, r) => { let b = r.pt(0.2, 1.2); round_box_case(b, r.f(0.0, b[0].min(b[1]).min(b[2]))) };
    box_frame(3, true, r) => { let b = r.pt(0.3, 1.2); box_frame_case(b, r.f(0.03, 0.49) * b[0].min(b[1]).min(b[2])) };
    torus(4, true, r) => torus_case(r.f(0.3, 1.2), r.f(0.05, 0.9));
    capped_torus(5, true, r) => capped_torus_case(r.f(5.0, 180.0), r.f(0.3, 1.2), r.f(0.05, 0.5));
    link(3, true, r) => link_case(r.f(0.0, 0.8), r.f(0.2, 0.8), r.f(0.05, 0.5));
    cylinder(2, true, r) => cylinder_case([r.f(-0.5, 0.5), r.f(-0.5, 0.5)], r.f(0.1, 1.0));
    capped_cylinder(3, true, r) => capped_cylinder_case(r.f(0.1, 1.2), r.f(0.1, 1.0));
    capped_cylinder_between(3, true, r) => {
        let a = r.pt(-1.0, 1.0);
        capped_cylinder_between_case(a, add(a, scale(r.dir(false), r.f(0.2, 1.5))), r.f(0.05, 0.6))
    };
    rounded_cylinder(3, true, r) => { let (ra, h) = (r.f(0.2, 1.0), r.f(0.2, 1.0)); rounded_cylinder_case(ra, r.f(0.0, ra.min(h)), h) };
    cone(3, true, r) => cone_case(r.f(5.0, 80.0), r.f(0.3, 1.5));
    capped_cone(4, true, r) => capped_cone_case(r.f(0.1, 1.0), r.f(0.0, 1.0), r.f(0.05, 1.0));
    round_cone(4, true, r) => { let (r1, r2) = (r.f(0.05, 0.8), r.f(0.05, 0.8)); round_cone_case(r1, r2, (r1 - r2).abs() + r.f(0.05, 1.0)) };
    plane(2, true, r) => plane_case(scale(r.dir(false), r.range(0.5, 2.0)), r.f(-1.0, 1.0));
    hex_prism(3, true, r) => hex_prism_case(r.f(0.1, 1.0), r.f(0.1, 1.0));
    tri_prism(3, true, r) => tri_prism_case(r.f(0.1, 1.2), r.f(0.1, 1.0));
    capsule(3, true, r) => capsule_case(r.pt(-1.0, 1.0), r.pt(-1.0, 1.0), r.f(0.05, 0.6));
    vertical_capsule(3, true, r) => vertical_capsule_case(r.f(0.0, 1.5), r.f(0.05, 0.6));
    solid_angle(4, true, r) => solid_angle_case(r.f(5.0, 175.0), r.f(0.2, 1.5));
    cut_sphere(4, true, r) => { let rr = r.f(0.2, 1.5); cut_sphere_case(rr, r.f(-0.95, 0.95) * rr) };
    cut_hollow_sphere(4, true, r) => { let rr = r.f(0.3, 1.5); cut_hollow_sphere_case(rr, r.f(-0.95, 0.95) * rr, r.f(0.02, 0.3)) };
    octahedron(2, true, r) => octahedron_case(r.f(0.2, 1.5));
    pyramid(4, true, r) => pyramid_case(r.f(0.1, 3.0));
    ellipsoid(4, true, r) => ellipsoid_case(r.pt(0.15, 1.2));
    triangle(3, true, r) => triangle_case(r.pt(-1.0, 1.0), r.pt(-1.0, 1.0), r.pt(-1.0, 1.0));
    quad(3, true, r) => quad_case(random_quad(r));
    circle(3, false, r) => circle_case(r.f(0.1, 1.5));
    box2(4, false, r) => box2_case([r.f(0.1, 1.2), r.f(0.1, 1.2)]);
    rounded_box2(6, false, r) => {
        let b = [r.f(0.1, 1.2), r.f(0.1, 1.2)];
        let m = b[0].min(b[1]);
        rounded_box2_case(b, [r.f(0.0, m), r.f(0.0, m), r.f(0.0, m), r.f(0.0, m)])
    };
    oriented_box2(4, false, r) => {
        let a = [r.f(-1.0, 1.0), r.f(-1.0, 1.0)];
        oriented_box2_case(a, [a[0] + r.f(0.1, 1.0), a[1] + r.f(-1.0, 1.0)], r.f(0.05, 0.8))
    };
    segment(3, false, r) => segment_case([r.f(-1.0, 1.0), r.f(-1.0, 1.0)], [r.f(-1.0, 1.0), r.f(-1.0, 1.0)]);
    half_plane(3, false, r) => half_plane_case([r.f(-1.0, 1.0), r.f(0.2, 1.0)], r.f(-1.0, 1.0));
    triangle2(6, false, r) => {
        let v = loop {
            let v = [[r.f(-1.0, 1.0), r.f(-1.0, 1.0)], [r.f(-1.0, 1.0), r.f(-1.0, 1.0)], [r.f(-1.0, 1.0), r.f(-1.0, 1.0)]];
            let (e, f) = (sub2(v[1], v[0]), sub2(v[2], v[0]));
            if (e[0] * f[1] - e[1] * f[0]).abs() > 0.1 { break v; }
        };
        triangle2_case(v)
    };
    equilateral_triangle(3, false, r) => equilateral_triangle_case(r.f(0.1, 1.2));
    isosceles_triangle(6, false, r) => isosceles_triangle_case([r.f(0.1, 1.0), r.f(0.1, 1.5) * if r.unit() < 0.5 { -1.0 } else { 1.0 }]);
    rhombus(5, false, r) => rhombus_case([r.f(0.1, 1.2), r.f(0.1, 1.2)]);
    trapezoid(6, false, r) => trapezoid_case(r.f(0.0, 1.0), r.f(0.05, 1.0), r.f(0.1, 1.0));
    parallelogram(6, false, r) => parallelogram_case(r.f(0.1, 1.0), r.f(0.1, 1.0), r.f(-0.8, 0.8));
    pentagon(2, false, r) => pentagon_case(r.f(0.1, 1.2));
    hexagon(2, false, r) => hexagon_case(r.f(0.1, 1.2));
    octagon(2, false, r) => octagon_case(r.f(0.1, 1.2));
    star(6, false, r) => { let n = 3 + r.below(8) as u32; star_case(r.f(0.2, 1.2), n, r.f(2.0, n as f64)) };
    pie(5, false, r) => pie_case(r.f(5.0, 175.0), r.f(0.2, 1.2));
    arc(6, false, r) => arc_case(r.f(5.0, 180.0), r.f(0.2, 1.2), r.f(0.02, 0.5));
    ring(6, false, r) => { let rr = r.f(0.2, 1.2); ring_case(r.f(5.0, 180.0), rr, r.f(0.02, 1.9) * rr) };
    ellipse(5, false, r) => ellipse_case(r.f(0.1, 1.2), r.f(0.1, 1.2));
    polygon(6, false, r) => { let n = 3 + r.below(8); polygon_case((0..n).map(|_| [r.f(-1.0, 1.0), r.f(-1.0, 1.0)]).collect()) };
    cross(6, false, r) => { let l = r.f(0.2, 1.2); cross_case(l, r.f(0.05, 1.0) * l) };
    vesica(4, false, r) => { let rr = r.f(0.2, 1.2); vesica_case(rr, r.f(0.0, 0.95) * rr) };
    moon(6, false, r) => {
        let (ra, rb) = (r.f(0.2, 1.2), r.f(0.1, 1.2));
        moon_case(r.f((rb - ra).max(0.0) + 0.02, ra + rb - 0.02), ra, rb)
    };
    heart(2, false, r) => heart_case(r.f(0.2, 1.5));
    egg(5, false, r) => { let ra = r.f(0.2, 1.0); egg_case(ra, r.f(0.0, ra)) };
    uneven_capsule(5, false, r) => { let (r1, r2) = (r.f(0.05, 0.8), r.f(0.05, 0.8)); uneven_capsule_case(r1, r2, (r1 - r2).abs() + r.f(0.05, 1.0)) };
}

/// A capped torus of a thin tube on a wide ring keeps the torus's precision
/// (Quilez's expanded `√(|p|² + ra² − 2·ra·k)` lost it: 4× the tube's radius
/// wrong at ra = 100, rb = 0.01, and signs flipped beside it).
#[test]
fn a_thin_capped_torus_keeps_its_precision() {
    let mut r = Rng::new(31);
    for (ra, rb) in [(10.0f64, 0.001f64), (100.0, 0.01), (1.0, 0.001)] {
        let tape = capped_torus(90.0, ra as f32, rb as f32).compile().unwrap();
        let mut ev = PointEval::new(&tape);
        for _ in 0..2000 {
            // a point beside the tube, within the arc (angles from +y up to 90°)
            let (phi, u, w) = (r.f(-1.5, 1.5), r.f(-3.0, 3.0) * rb, r.f(-3.0, 3.0) * rb);
            let p = [(ra + u) * phi.sin(), (ra + u) * phi.cos(), w];
            let want = ((p[0].hypot(p[1]) - ra).powi(2) + p[2] * p[2]).sqrt() - rb;
            let got = ev.eval(Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)) as f64;
            // (the f32 rounding of the point itself: a few ulps of ra)
            assert!(
                (got - want).abs() < 8.0 * ra * f32::EPSILON as f64 + 1e-7,
                "ra {ra}, rb {rb}, at {p:?}: {got} against {want}"
            );
        }
    }
}

/// The ellipsoid's L is 1 at any aspect ratio, and its bound stays close to
/// the distance where a long or flat one is: beside it, and off its ends.
#[test]
fn a_drawn_out_ellipsoid_keeps_long_steps() {
    for r in [Vec3::splat(0.7), Vec3::new(1.0, 0.5, 1.0), Vec3::new(4.0, 0.2, 0.2), Vec3::new(3.0, 3.0, 0.01)] {
        assert_eq!(ellipsoid(r).lipschitz(), 1.0, "{r}");
    }
    let tape = ellipsoid(Vec3::new(4.0, 0.2, 0.2)).compile().unwrap();
    let mut ev = PointEval::new(&tape);
    // (the true distances: off the tip, and beside the middle, where the
    // surface is 0.2 · √(1 − (x/4)²) from the axis)
    for (p, d) in [(Vec3::new(4.5, 0.0, 0.0), 0.5), (Vec3::new(0.0, 0.7, 0.0), 0.5), (Vec3::new(0.0, 0.0, -3.2), 3.0)] {
        let f = ev.eval(p);
        assert!(f <= d * 1.0001 && f >= 0.9 * d, "f({p}) = {f}, the distance is {d}");
    }
    // (a sphere's is its exact distance)
    let tape = ellipsoid(Vec3::splat(0.7)).compile().unwrap();
    let mut ev = PointEval::new(&tape);
    for p in [Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.3, -0.2, 0.1), Vec3::new(-1.0, 1.0, 1.0)] {
        assert!((ev.eval(p) - (p.length() - 0.7)).abs() < 1e-5, "{p}");
    }
}

/// Points where 2D formulas' symmetric cases meet read their distance (each
/// read 0 or a far horn's distance there): the centre of a circular ellipse and
/// of a vesica of d = 0, the axis through a moon whose bite lies inside its
/// disk, and the bottom of a full ring.
#[test]
fn two_d_shapes_read_their_distance_on_their_axes() {
    let cases = [
        (ellipse(Vec2::splat(1.0)), Vec2::ZERO, -1.0),
        (ellipse(Vec2::splat(1.0)), Vec2::new(0.0, 0.25), -0.75),
        (vesica(1.0, 0.0), Vec2::ZERO, -1.0),
        (vesica(1.0, 0.0), Vec2::new(0.0, 0.5), -0.5),
        (moon(0.1, 1.0, 0.5), Vec2::new(-1.6, 0.0), 0.6),
        (moon(0.1, 1.0, 0.5), Vec2::new(0.7, 0.0), -0.1),
        (moon(0.1, 1.0, 0.5), Vec2::ZERO, 0.4),
        // (the bite touching the disk from inside)
        (moon(0.5, 1.0, 0.5), Vec2::new(-1.6, 0.0), 0.6),
        (moon(0.5, 1.0, 0.5), Vec2::ZERO, 0.0),
        (ring(180.0, 1.0, 0.2), Vec2::new(0.0, -1.0), -0.1),
        (ring(180.0, 1.0, 0.2), Vec2::new(0.05, -1.0), 0.00125 - 0.1),
    ];
    for (k, (s, p, d)) in cases.iter().enumerate() {
        let tape = s.compile().unwrap();
        let p = p.extend(0.0);
        for (how, f) in [("tree", s.eval_reference(p)), ("tape", PointEval::new(&tape).eval(p))] {
            assert!((f - d).abs() < 1e-5, "{k} ({how}): f({p}) = {f}, the distance is {d}");
        }
    }
}

/// A capped cylinder between two points reads its distance whatever the axis's
/// length: a short one (Quilez's division-free form squares |b − a|² twice, so
/// an axis of 1e-15 read 0 everywhere), and a long one seen from far off (where
/// that form overflowed), by the tree walk and the tape alike.
#[test]
fn a_capped_cylinder_between_is_exact_for_short_and_long_axes() {
    for (len, r) in [(1e-9f32, 1e-9f32), (1e-6, 1.0), (1e-3, 0.5), (1e6, 2.0)] {
        let c = capped_cylinder_between(Vec3::new(0.0, 1.0, 0.0), Vec3::new(len, 1.0, 0.0), r);
        let tape = c.compile().unwrap();
        let mut ev = PointEval::new(&tape);
        let mid = len * 0.5;
        // above the middle, past an end, off the rim, and far above
        for (p, d) in [
            (Vec3::new(mid, 1.0 + r + 2.0, 0.0), 2.0),
            (Vec3::new(len + 3.0, 1.0, 0.0), 3.0),
            (Vec3::new(-3.0, 1.0 + r + 4.0, 0.0), 5.0),
            (Vec3::new(mid, 1e8, 0.0), 1e8 - 1.0 - r),
        ] {
            for (how, f) in [("tree", c.eval_reference(p)), ("tape", ev.eval(p))] {
                assert!((f - d).abs() <= 1e-5 * d, "{how}: length {len}, f({p}) = {f}, the distance is {d}");
            }
        }
    }
}

// ---- bad parameters -------------------------------------------------------------------

#[test]
fn bad_parameters_are_errors_not_panics() {
    let nan = f32::NAN;
    let (v3, v2) = (Vec3::new(0.5, 0.4, 0.3), Vec2::new(0.5, 0.4));
    let bad: Vec<(&str, Sdf)> = vec![
        ("sphere", sphere(-1.0)),
        ("sphere", sphere(nan)),
        ("sphere", sphere(0.0)),
        ("box3", box3(Vec3::new(1.0, 0.0, 1.0))),
        ("box3", box3(Vec3::new(nan, 1.0, 1.0))),
        ("round_box", round_box(v3, -0.1)),
        ("round_box", round_box(v3, 0.4)),
        ("round_box", round_box(v3, nan)),
        ("box_frame", box_frame(v3, 0.0)),
        ("box_frame", box_frame(v3, 0.2)),
        ("box_frame", box_frame(Vec3::new(-1.0, 1.0, 1.0), 0.1)),
        ("torus", torus(-1.0, 0.2)),
        ("torus", torus(1.0, nan)),
        ("capped_torus", capped_torus(0.0, 1.0, 0.2)),
        ("capped_torus", capped_torus(200.0, 1.0, 0.2)),
        ("capped_torus", capped_torus(90.0, 1.0, -0.2)),
        ("capped_torus", capped_torus(nan, 1.0, 0.2)),
        ("link", link(-0.1, 0.5, 0.1)),
        ("link", link(0.1, 0.0, 0.1)),
        ("link", link(0.1, 0.5, nan)),
        ("cylinder", cylinder(Vec2::ZERO, -0.5)),
        ("cylinder", cylinder(Vec2::new(nan, 0.0), 0.5)),
        ("capped_cylinder", capped_cylinder(0.0, 0.5)),
        ("capped_cylinder", capped_cylinder(0.5, nan)),
        ("capped_cylinder_between", capped_cylinder_between(Vec3::ONE, Vec3::ONE, 0.5)),
        ("capped_cylinder_between", capped_cylinder_between(Vec3::ZERO, Vec3::X * 1e-12, 0.5)),
        ("capped_cylinder_between", capped_cylinder_between(Vec3::ZERO, Vec3::ONE, -0.5)),
        ("capped_cylinder_between", capped_cylinder_between(Vec3::splat(nan), Vec3::ONE, 0.5)),
        ("rounded_cylinder", rounded_cylinder(0.5, 0.6, 1.0)),
        ("rounded_cylinder", rounded_cylinder(0.5, -0.1, 1.0)),
        ("rounded_cylinder", rounded_cylinder(0.0, 0.0, 1.0)),
        ("rounded_cylinder", rounded_cylinder(0.5, 0.1, nan)),
        ("cone", cone(0.0, 1.0)),
        ("cone", cone(90.0, 1.0)),
        ("cone", cone(30.0, -1.0)),
        ("cone", cone(nan, 1.0)),
        ("capped_cone", capped_cone(0.0, 0.5, 0.2)),
        ("capped_cone", capped_cone(0.5, -0.5, 0.2)),
        ("capped_cone", capped_cone(0.5, 0.0, 0.0)),
        ("capped_cone", capped_cone(0.5, nan, 0.2)),
        ("round_cone", round_cone(0.5, 0.1, 0.3)),
        ("round_cone", round_cone(-0.5, 0.1, 1.0)),
        ("round_cone", round_cone(0.5, 0.1, nan)),
        ("plane", plane(Vec3::ZERO, 0.0)),
        ("plane", plane(Vec3::Y, nan)),
        ("hex_prism", hex_prism(Vec2::new(0.0, 1.0))),
        ("hex_prism", hex_prism(Vec2::new(nan, 1.0))),
        ("tri_prism", tri_prism(Vec2::new(1.0, -1.0))),
        ("capsule", capsule(Vec3::ZERO, Vec3::X, 0.0)),
        ("capsule", capsule(Vec3::splat(nan), Vec3::X, 0.5)),
        ("vertical_capsule", vertical_capsule(-1.0, 0.5)),
        ("vertical_capsule", vertical_capsule(1.0, 0.0)),
        ("solid_angle", solid_angle(0.0, 1.0)),
        ("solid_angle", solid_angle(180.0, 1.0)),
        ("solid_angle", solid_angle(45.0, -1.0)),
        ("cut_sphere", cut_sphere(1.0, 1.0)),
        ("cut_sphere", cut_sphere(-1.0, 0.0)),
        ("cut_sphere", cut_sphere(1.0, nan)),
        ("cut_hollow_sphere", cut_hollow_sphere(1.0, -1.0, 0.1)),
        ("cut_hollow_sphere", cut_hollow_sphere(1.0, 0.0, 0.0)),
        ("cut_hollow_sphere", cut_hollow_sphere(-1.0, 0.0, 0.1)),
        ("cut_hollow_sphere", cut_hollow_sphere(1.0, nan, 0.1)),
        ("octahedron", octahedron(0.0)),
        ("octahedron", octahedron(nan)),
        ("pyramid", pyramid(-1.0)),
        ("ellipsoid", ellipsoid(Vec3::new(1.0, 0.0, 1.0))),
        ("ellipsoid", ellipsoid(Vec3::new(1.0, nan, 1.0))),
        ("triangle", triangle(Vec3::ZERO, Vec3::X, Vec3::X * 2.0)),
        ("triangle", triangle(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO)),
        ("triangle", triangle(Vec3::ZERO, Vec3::X, Vec3::splat(nan))),
        ("quad", quad(Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.5), Vec3::Y)),
        ("quad", quad(Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0))),
        ("quad", quad(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, Vec3::ZERO)),
        ("quad", quad(Vec3::ZERO, Vec3::X, Vec3::ONE, Vec3::splat(nan))),
        ("circle", circle(-1.0)),
        ("circle", circle(0.0)),
        ("circle", circle(nan)),
        ("box2", box2(Vec2::new(0.0, 1.0))),
        ("rounded_box2", rounded_box2(v2, Vec4::new(0.1, -0.1, 0.1, 0.1))),
        ("rounded_box2", rounded_box2(v2, Vec4::new(0.1, 0.1, 0.5, 0.1))),
        ("rounded_box2", rounded_box2(v2, Vec4::new(0.1, 0.1, 0.1, nan))),
        ("rounded_box2", rounded_box2(Vec2::new(-1.0, 1.0), Vec4::ZERO)),
        ("oriented_box2", oriented_box2(Vec2::ONE, Vec2::ONE, 0.1)),
        ("oriented_box2", oriented_box2(Vec2::ZERO, Vec2::ONE, 0.0)),
        ("oriented_box2", oriented_box2(Vec2::ZERO, Vec2::new(nan, 1.0), 0.1)),
        ("segment", segment(Vec2::new(nan, 0.0), Vec2::ONE)),
        ("half_plane", half_plane(Vec2::ZERO, 1.0)),
        ("triangle2", triangle2(Vec2::ZERO, Vec2::X, Vec2::X * 3.0)),
        ("triangle2", triangle2(Vec2::ZERO, Vec2::X, Vec2::new(nan, 1.0))),
        ("equilateral_triangle", equilateral_triangle(-0.5)),
        ("isosceles_triangle", isosceles_triangle(Vec2::new(0.5, 0.0))),
        ("isosceles_triangle", isosceles_triangle(Vec2::new(-0.5, 1.0))),
        ("rhombus", rhombus(Vec2::new(0.5, 0.0))),
        ("trapezoid", trapezoid(0.0, 0.0, 0.5)),
        ("trapezoid", trapezoid(0.5, -0.1, 0.5)),
        ("trapezoid", trapezoid(0.5, 0.1, 0.0)),
        ("parallelogram", parallelogram(0.0, 0.5, 0.1)),
        ("parallelogram", parallelogram(0.5, 0.5, nan)),
        ("pentagon", pentagon(0.0)),
        ("hexagon", hexagon(nan)),
        ("octagon", octagon(-1.0)),
        ("star", star(1.0, 2, 2.0)),
        ("star", star(1.0, 5, 1.0)),
        ("star", star(1.0, 5, 6.0)),
        ("star", star(1.0, 5, 5.0)),
        ("star", star(-1.0, 5, 3.0)),
        ("pie", pie(0.0, 1.0)),
        ("pie", pie(180.0, 1.0)),
        ("pie", pie(45.0, nan)),
        ("arc", arc(0.0, 1.0, 0.1)),
        ("arc", arc(90.0, 1.0, 0.0)),
        ("arc", arc(90.0, -1.0, 0.1)),
        ("ring", ring(90.0, 0.5, 1.0)),
        ("ring", ring(90.0, 0.5, 0.0)),
        ("ring", ring(-10.0, 0.5, 0.1)),
        ("ellipse", ellipse(Vec2::new(1.0, 0.0))),
        ("ellipse", ellipse(Vec2::new(nan, 1.0))),
        ("polygon", polygon(vec![Vec2::ZERO, Vec2::X, Vec2::X * 2.0])),
        ("polygon", polygon(vec![Vec2::ZERO, Vec2::X, Vec2::new(nan, 1.0)])),
        ("cross", cross(Vec2::new(0.2, 0.5))),
        ("cross", cross(Vec2::new(0.5, 0.0))),
        ("vesica", vesica(1.0, 1.0)),
        ("vesica", vesica(1.0, -0.1)),
        ("vesica", vesica(0.0, 0.0)),
        ("moon", moon(0.0, 1.0, 0.5)),
        ("moon", moon(2.0, 1.0, 0.5)),
        ("moon", moon(0.2, 0.5, 1.0)),
        ("moon", moon(0.2, 1.0, nan)),
        ("heart", heart(0.0)),
        ("heart", heart(nan)),
        ("egg", egg(0.5, 0.6)),
        ("egg", egg(0.5, -0.1)),
        ("egg", egg(-0.5, 0.1)),
        ("uneven_capsule", uneven_capsule(0.5, 0.1, 0.3)),
        ("uneven_capsule", uneven_capsule(0.5, 0.0, 1.0)),
    ];
    for (name, s) in &bad {
        let e = s.check().expect_err(name);
        assert!(matches!(e, FieldError::BadParam { shape, .. } if shape == *name), "{name}: {e}");
        assert!(s.compile().is_err(), "{name} compiled");
    }
    // every primitive has at least one bad case
    let mut names: Vec<&str> = bad.iter().map(|(n, _)| *n).collect();
    names.dedup();
    assert_eq!(names.len(), 27 + 27, "{names:?}");

    // a polygon needs three vertices
    for n in 0..3 {
        let e = polygon(vec![Vec2::ONE; n]).check().expect_err("short polygon");
        assert_eq!(e, FieldError::TooFewVertices(n));
    }
    // and at most MAX_POLYGON_VERTICES (a sample visits every edge)
    let ring = |n: usize| {
        polygon((0..n).map(|i| Vec2::from_angle(i as f32 / n as f32 * std::f32::consts::TAU)).collect::<Vec<_>>())
    };
    assert!(ring(MAX_POLYGON_VERTICES).check().is_ok());
    let e = ring(MAX_POLYGON_VERTICES + 1).check().expect_err("a polygon of too many vertices").to_string();
    assert!(e.contains("polygon: vertices must be at most 65536, got 65537"), "{e}");
}

/// An ellipsoid scaled down twice, to 1e-18 of its size, is evaluated at points
/// 1e18 of its semi-axes out in its own frame: its bound there is still a
/// distance (it was 0 once p / r² squared overflowed, and rays "hit" in
/// empty space), and at most the true one, which is nearly |p| at that range.
#[test]
fn a_strongly_scaled_ellipsoid_still_bounds_far_away() {
    let e = ellipsoid(Vec3::new(1.0, 0.5, 0.3)).scale(1e-9).scale(1e-9);
    e.check().unwrap();
    let tape = e.compile().unwrap();
    let mut ev = PointEval::new(&tape);
    for p in [Vec3::new(1.0, 2.0, 3.0), Vec3::new(-4.0, 0.5, 0.0), Vec3::new(0.0, 0.0, -10.0)] {
        let d = ev.eval(p);
        assert!(d > 0.5 * p.length() && d <= p.length() * 1.0001, "d({p}) = {d}, |p| = {}", p.length());
    }
}

//! Field evaluation speed, single-threaded: evaluations per second of the point,
//! batch and tree-walk (`eval_reference`) evaluators, side by side with
//! hand-written Rust code of exactly the same field (plain glam `f32` code over
//! the same structure-of-arrays points, in a loop LLVM vectorizes, compiled for the
//! same SIMD level the batch evaluator dispatched to).
//!
//! Run: `cargo bench -p sdfray-field --bench eval`
//!
//! Method: 4096 points (48 KiB of SoA input, L1/L2 resident) reused for every pass;
//! warm-up, then the best of several timed runs of at least 25 ms each; outputs go
//! through `black_box`. The hand-written code is checked against the point
//! evaluator before it is timed.

use glam::{Mat3, Quat, Vec2, Vec3};
use sdfray_field::{
    BatchEval, LANES, PointEval, Sdf, SimdLevel, Tape, box3, capped_cylinder, capsule, plane, round_box, simd_level,
    sphere, torus,
};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Points per pass.
const N: usize = 4096;
/// Timed runs per case (the best counts).
const RUNS: usize = 9;
/// Minimum length of one timed run.
const RUN_TIME: Duration = Duration::from_millis(25);

// ---- the hand-written fields ------------------------------------------------------------

/// A field written by hand, the way one would write it without sdfray.
trait Hand {
    fn eval(&self, p: Vec3) -> f32;
}

#[inline(always)]
fn sd_box(p: Vec3, b: Vec3) -> f32 {
    let q = p.abs() - b;
    q.max(Vec3::ZERO).length() + q.max_element().min(0.0)
}

#[inline(always)]
fn smooth_min(a: f32, b: f32, k: f32) -> f32 {
    let h = (0.5 + 0.5 * (b - a) / k).clamp(0.0, 1.0);
    b + (a - b) * h - k * h * (1.0 - h)
}

struct HandSphere;

impl Hand for HandSphere {
    #[inline(always)]
    fn eval(&self, p: Vec3) -> f32 {
        p.length() - 1.0
    }
}

const BOX_HALF: Vec3 = Vec3::new(1.0, 0.7, 0.5);

struct HandBox;

impl Hand for HandBox {
    #[inline(always)]
    fn eval(&self, p: Vec3) -> f32 {
        sd_box(p, BOX_HALF)
    }
}

/// The showcase: four spheres, a rounded box, a torus, a capsule, a cylinder, a box
/// and the ground plane; the blob is a chain of smooth unions.
fn showcase() -> Sdf {
    let ball = sphere(1.0).translate(Vec3::new(0.0, 1.0, 0.0));
    let cube = round_box(Vec3::splat(0.8), 0.1).rotate_y(30.0).translate(Vec3::new(2.2, 0.8, 0.0));
    let ball2 = sphere(0.6).translate(Vec3::new(-1.8, 0.6, 0.6));
    let ball3 = sphere(0.45).translate(Vec3::new(-0.6, 2.1, -0.4));
    let ball4 = sphere(0.35).translate(Vec3::new(1.2, 2.0, 1.0));
    let ring = torus(0.7, 0.18).rotate_x(90.0).translate(Vec3::new(-2.4, 1.0, -1.4));
    let pill = capsule(Vec3::new(0.5, 0.3, -1.6), Vec3::new(2.0, 0.3, -1.2), 0.3);
    let post = capped_cylinder(0.9, 0.25).translate(Vec3::new(-0.5, 0.9, 2.0));
    let slab = box3(Vec3::new(0.6, 0.15, 0.6)).translate(Vec3::new(1.5, 0.15, 1.8));
    let blob =
        ball.smooth_union(&ball2, 0.5).smooth_union(&ball3, 0.4).smooth_union(&cube, 0.4).smooth_union(&ball4, 0.3);
    Sdf::union_all([blob, ring, pill, post, slab, plane(Vec3::Y, 0.0)])
}

/// The showcase by hand: rotations as precomputed inverse matrices (the closure's
/// captured state), the capsule's `1/|b − a|²` precomputed.
struct HandShowcase {
    cube_inv: Mat3,
    ring_inv: Mat3,
    pill_a: Vec3,
    pill_ba: Vec3,
    pill_inv_bb: f32,
}

impl HandShowcase {
    fn new() -> Self {
        let inv = |axis: Vec3, deg: f32| Mat3::from_quat(Quat::from_axis_angle(axis, deg.to_radians())).transpose();
        let (a, b) = (Vec3::new(0.5, 0.3, -1.6), Vec3::new(2.0, 0.3, -1.2));
        HandShowcase {
            cube_inv: inv(Vec3::Y, 30.0),
            ring_inv: inv(Vec3::X, 90.0),
            pill_a: a,
            pill_ba: b - a,
            pill_inv_bb: 1.0 / (b - a).length_squared(),
        }
    }
}

impl Hand for HandShowcase {
    #[inline(always)]
    fn eval(&self, p: Vec3) -> f32 {
        let ball = (p - Vec3::new(0.0, 1.0, 0.0)).length() - 1.0;
        let ball2 = (p - Vec3::new(-1.8, 0.6, 0.6)).length() - 0.6;
        let ball3 = (p - Vec3::new(-0.6, 2.1, -0.4)).length() - 0.45;
        let ball4 = (p - Vec3::new(1.2, 2.0, 1.0)).length() - 0.35;
        let cube = sd_box(self.cube_inv * (p - Vec3::new(2.2, 0.8, 0.0)), Vec3::splat(0.7)) - 0.1;
        let q = self.ring_inv * (p - Vec3::new(-2.4, 1.0, -1.4));
        let ring = Vec2::new(Vec2::new(q.x, q.z).length() - 0.7, q.y).length() - 0.18;
        let pa = p - self.pill_a;
        let h = (pa.dot(self.pill_ba) * self.pill_inv_bb).clamp(0.0, 1.0);
        let pill = (pa - self.pill_ba * h).length() - 0.3;
        let q = p - Vec3::new(-0.5, 0.9, 2.0);
        let d = Vec2::new(Vec2::new(q.x, q.z).length() - 0.25, q.y.abs() - 0.9);
        let post = d.x.max(d.y).min(0.0) + d.max(Vec2::ZERO).length();
        let slab = sd_box(p - Vec3::new(1.5, 0.15, 1.8), Vec3::new(0.6, 0.15, 0.6));
        let blob = smooth_min(smooth_min(smooth_min(smooth_min(ball, ball2, 0.5), ball3, 0.4), cube, 0.4), ball4, 0.3);
        blob.min(ring).min(pill).min(post).min(slab).min(p.y)
    }
}

/// The SoA loop, inlined into each target-feature wrapper below.
#[inline(always)]
fn soa_loop<F: Hand>(f: &F, xs: &[f32], ys: &[f32], zs: &[f32], out: &mut [f32]) {
    let n = out.len();
    let (xs, ys, zs) = (&xs[..n], &ys[..n], &zs[..n]);
    for i in 0..n {
        out[i] = f.eval(Vec3::new(xs[i], ys[i], zs[i]));
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx2,fma")]
fn hand_avx512<F: Hand>(f: &F, xs: &[f32], ys: &[f32], zs: &[f32], out: &mut [f32]) {
    soa_loop(f, xs, ys, zs, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn hand_avx2<F: Hand>(f: &F, xs: &[f32], ys: &[f32], zs: &[f32], out: &mut [f32]) {
    soa_loop(f, xs, ys, zs, out)
}

/// Run the hand-written field at the batch evaluator's SIMD level.
fn hand_run<F: Hand>(f: &F, xs: &[f32], ys: &[f32], zs: &[f32], out: &mut [f32]) {
    match simd_level() {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: simd_level() detected these features on this CPU
        SimdLevel::Avx512 => unsafe { hand_avx512(f, xs, ys, zs, out) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: as above
        SimdLevel::Avx2 => unsafe { hand_avx2(f, xs, ys, zs, out) },
        _ => soa_loop(f, xs, ys, zs, out),
    }
}

// ---- timing -------------------------------------------------------------------------------

/// One thing to time: a pass over the `N` points.
struct Case<'a> {
    pass: Box<dyn FnMut() + 'a>,
    /// Passes per timed run (calibrated so that a run takes at least `RUN_TIME`).
    reps: u64,
    /// Best seconds per pass so far.
    best: f64,
}

impl<'a> Case<'a> {
    fn new(mut pass: impl FnMut() + 'a) -> Self {
        // warm up and calibrate
        let start = Instant::now();
        let mut reps = 0u64;
        while start.elapsed() < RUN_TIME || reps < 2 {
            pass();
            reps += 1;
        }
        Case { pass: Box::new(pass), reps, best: f64::INFINITY }
    }

    fn run(&mut self) {
        let t = Instant::now();
        for _ in 0..self.reps {
            (self.pass)();
        }
        self.best = self.best.min(t.elapsed().as_secs_f64() / self.reps as f64);
    }

    /// Evaluations per second.
    fn rate(&self) -> f64 {
        N as f64 / self.best
    }
}

/// Points in the showcase's neighbourhood (above and around the ground plane).
fn points() -> [Vec<f32>; 3] {
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut next = move |lo: f32, hi: f32| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        lo + (hi - lo) * ((state >> 40) as f32 / (1u64 << 24) as f32)
    };
    let mut s = [Vec::with_capacity(N), Vec::with_capacity(N), Vec::with_capacity(N)];
    for _ in 0..N {
        s[0].push(next(-4.0, 4.0));
        s[1].push(next(-0.5, 3.5));
        s[2].push(next(-4.0, 4.0));
    }
    s
}

/// The four evaluators of one field, ready to time.
fn cases<'a, F: Hand>(
    name: &str,
    sdf: &'a Sdf,
    tape: &'a Tape,
    hand: &'a F,
    [xs, ys, zs]: &'a [Vec<f32>; 3],
) -> [Case<'a>; 4] {
    // the hand-written code must compute the same field
    let mut out = vec![0.0f32; N];
    hand_run(hand, xs, ys, zs, &mut out);
    let mut pe = PointEval::new(tape);
    for i in 0..N {
        let p = Vec3::new(xs[i], ys[i], zs[i]);
        let v = pe.eval(p);
        assert!((v - out[i]).abs() <= 1e-5 * v.abs().max(1.0), "{name}: hand {} vs tape {v} at {p}", out[i]);
    }

    let mut out_p = vec![0.0f32; N];
    let point = Case::new(move || {
        let (xs, ys, zs) = (black_box(&xs[..]), black_box(&ys[..]), black_box(&zs[..]));
        for i in 0..N {
            out_p[i] = pe.eval(Vec3::new(xs[i], ys[i], zs[i]));
        }
        black_box(&mut out_p);
    });
    let mut be = BatchEval::new(tape);
    let mut out_b = vec![0.0f32; N];
    let batch = Case::new(move || {
        be.eval(black_box(xs), black_box(ys), black_box(zs), &mut out_b);
        black_box(&mut out_b);
    });
    let mut out_r = vec![0.0f32; N];
    let reference = Case::new(move || {
        let (xs, ys, zs) = (black_box(&xs[..]), black_box(&ys[..]), black_box(&zs[..]));
        for i in 0..N {
            out_r[i] = sdf.eval_reference(Vec3::new(xs[i], ys[i], zs[i]));
        }
        black_box(&mut out_r);
    });
    let mut out_h = vec![0.0f32; N];
    let hand_case = Case::new(move || {
        hand_run(black_box(hand), black_box(xs), black_box(ys), black_box(zs), &mut out_h);
        black_box(&mut out_h);
    });
    [point, batch, reference, hand_case]
}

fn main() {
    // `cargo bench` passes `--bench`; there is one table and no filter
    let pts = points();
    let fields = [("sphere", sphere(1.0)), ("box", box3(BOX_HALF)), ("showcase", showcase())];
    let tapes: Vec<Tape> = fields.iter().map(|(_, s)| s.compile().expect("valid field")).collect();
    let showcase_hand = HandShowcase::new();
    let mut rows = [
        cases(fields[0].0, &fields[0].1, &tapes[0], &HandSphere, &pts),
        cases(fields[1].0, &fields[1].1, &tapes[1], &HandBox, &pts),
        cases(fields[2].0, &fields[2].1, &tapes[2], &showcase_hand, &pts),
    ];
    // interleaved rounds: a slow phase of the machine hits every case alike
    for _ in 0..RUNS {
        for row in rows.iter_mut() {
            for case in row.iter_mut() {
                case.run();
            }
        }
    }

    println!("sdfray-field evaluation: single-threaded, {N} points per pass, best of {RUNS} interleaved runs");
    println!("simd_level: {:?}   batch block: {LANES} lanes", simd_level());
    println!();
    println!(
        "| {:<9} | {:>6} | {:>4} | {:>11} | {:>11} | {:>11} | {:>11} | {:>11} | {:>10} |",
        "field", "instrs", "regs", "point M/s", "batch M/s", "tree M/s", "hand M/s", "batch÷point", "batch÷hand"
    );
    println!(
        "|:{:-<10}|{:->7}:|{:->5}:|{:->12}:|{:->12}:|{:->12}:|{:->12}:|{:->12}:|{:->11}:|",
        "", "", "", "", "", "", "", "", ""
    );
    for (((name, _), tape), [point, batch, reference, hand]) in fields.iter().zip(&tapes).zip(&rows) {
        println!(
            "| {:<9} | {:>6} | {:>4} | {:>11.1} | {:>11.1} | {:>11.1} | {:>11.1} | {:>10.1}× | {:>9.2}× |",
            name,
            tape.len(),
            tape.nregs(),
            point.rate() / 1e6,
            batch.rate() / 1e6,
            reference.rate() / 1e6,
            hand.rate() / 1e6,
            batch.rate() / point.rate(),
            batch.rate() / hand.rate()
        );
    }
}

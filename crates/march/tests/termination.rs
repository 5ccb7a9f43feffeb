//! The marchers' contract (issue 3), on random and constructed cases:
//!
//! - every march ends within `max_steps` samples, on random fields (spheres, boxes,
//!   tori, twisted boxes with L > 1) and random rays and settings, for all three
//!   methods, and its outcome agrees with its samples;
//! - each of the three outcomes comes from a constructed case, for every method;
//! - the fixed step, with a small step, finds the hits sphere tracing finds;
//! - the packet marcher gives the scalar marcher's traces (odd ray counts
//!   included), for every method;
//! - over-relaxation never reports a hit behind sphere tracing's first hit, and
//!   never one inside a surface (it steps back instead);
//! - every step is divided by the field's Lipschitz bound L.
//!
//! Every random input comes from the seeded PCG below, and every assertion names
//! its seed, so a failure is reproducible.

use glam::Vec3;
use sdfray_field::{
    Fractal, GradientMethod, PointEval, Sdf, Tape, box3, gradient, mandelbulb, plane, round_box, sphere, torus,
};
use sdfray_march::{End, MarchSettings, Method, Outcome, PacketMarcher, Ray, Sample, Trace, march};

/// PCG-XSH-RR 64/32 (O'Neill): a tiny seeded generator.
struct Pcg {
    state: u64,
    inc: u64,
}

impl Pcg {
    fn new(seed: u64) -> Pcg {
        let mut p = Pcg { state: 0, inc: (seed << 1) | 1 };
        p.next_u32();
        p.state = p.state.wrapping_add(0x853c_49e6_748f_ea9b ^ seed);
        p.next_u32();
        p
    }

    fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(self.inc);
        let x = (((old >> 18) ^ old) >> 27) as u32;
        x.rotate_right((old >> 59) as u32)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 / (1u32 << 24) as f32
    }

    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    fn below(&mut self, n: u32) -> u32 {
        self.next_u32() % n
    }

    fn vec3(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }

    /// A uniform random unit vector.
    fn dir(&mut self) -> Vec3 {
        loop {
            let v = self.vec3(-1.0, 1.0);
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                return v / l;
            }
        }
    }
}

/// A random field and its compiled tape.
struct Field {
    what: String,
    tape: Tape,
    l: f32,
}

fn leaf(r: &mut Pcg) -> Sdf {
    let c = r.vec3(-1.5, 1.5);
    match r.below(4) {
        0 => sphere(r.range(0.2, 0.9)).translate(c),
        1 => box3(r.vec3(0.15, 0.8)).rotate_y(r.range(0.0, 90.0)).translate(c),
        2 => round_box(r.vec3(0.2, 0.7), 0.05).rotate_x(r.range(0.0, 90.0)).translate(c),
        _ => torus(r.range(0.4, 0.8), r.range(0.1, 0.3)).rotate_z(r.range(0.0, 90.0)).translate(c),
    }
}

/// A box twisted about y: a bound with L > 1.
fn twisted(r: &mut Pcg) -> Sdf {
    let half = Vec3::new(r.range(0.2, 0.6), r.range(0.5, 1.5), r.range(0.2, 0.6));
    box3(half).twist(r.range(0.8, 2.5)).translate(r.vec3(-1.0, 1.0))
}

/// One to four primitives; with `deformed`, at least one twisted box (steepest
/// bound above 1), and half of the time the whole twisted a little more (L > 1:
/// a union alone takes its flattest part's bound, and rescales the twisted box to
/// it, so the other half marches rescaled parts at the union's bound).
fn random_field(r: &mut Pcg, deformed: bool) -> Field {
    let n = 1 + r.below(4);
    let mut parts: Vec<Sdf> = (0..n).map(|_| leaf(r)).collect();
    if deformed {
        let k = r.below(n) as usize;
        parts[k] = twisted(r);
    }
    let mut f = parts[0].clone();
    for p in &parts[1..] {
        f = if r.below(3) == 0 { f.smooth_union(p, r.range(0.05, 0.4)) } else { f | p.clone() };
    }
    if deformed && r.below(2) == 0 {
        f = f.twist(r.range(0.2, 0.8));
    }
    let what = format!("{f:?}");
    let l = f.lipschitz();
    if deformed {
        assert!(f.steepest() > 1.0, "a twisted part has L > 1, got {} for {what}", f.steepest());
    }
    let tape = f.compile().unwrap_or_else(|e| panic!("compile {what}: {e}"));
    Field { what, tape, l }
}

/// A random method: fixed step, sphere tracing or over-relaxed.
fn random_method(r: &mut Pcg, k: u32) -> Method {
    match k % 3 {
        0 => Method::Fixed { step: r.range(0.01, 0.5) },
        1 => Method::Sphere,
        _ => Method::Relaxed { omega: r.range(1.0, 1.99) },
    }
}

/// Random settings for `method`, from tiny step budgets to generous ones.
fn random_settings(r: &mut Pcg, method: Method) -> MarchSettings {
    let max_steps = match r.below(4) {
        0 => 1 + r.below(3),
        1 => 4 + r.below(60),
        _ => 64 + r.below(400),
    };
    MarchSettings {
        hit_epsilon: 10f32.powf(r.range(-4.0, -2.0)),
        max_distance: r.range(4.0, 40.0),
        max_steps,
        method,
        step_scale: if r.below(3) == 0 { r.range(0.5, 1.0) } else { 1.0 },
    }
}

/// A random ray from around the field, aimed at it half of the time; sometimes
/// with a shortened segment, sometimes one that starts past its end.
fn random_ray(r: &mut Pcg) -> Ray<Vec3> {
    let origin = r.vec3(-4.0, 4.0);
    let dir = if r.below(2) == 0 { (r.vec3(-1.0, 1.0) - origin).try_normalize().unwrap_or(Vec3::X) } else { r.dir() };
    let mut ray = Ray::new(origin, dir);
    match r.below(8) {
        0 => ray.t_min = r.range(0.0, 3.0),
        1 => ray.t_max = r.range(0.5, 12.0),
        2 => {
            ray.t_min = r.range(0.0, 3.0);
            ray.t_max = r.range(0.0, 6.0);
        }
        _ => {}
    }
    ray
}

/// March with the point evaluator, keeping every sample.
fn scalar(field: &Field, ray: &Ray<Vec3>, s: &MarchSettings) -> (Trace, Vec<Sample<Vec3>>) {
    let mut eval = PointEval::new(&field.tape);
    let mut samples = Vec::new();
    let tr = march(&mut |p| eval.eval(p), field.l, ray, s, &mut samples);
    (tr, samples)
}

/// The trace agrees with its samples and the stop conditions.
fn check_trace(tr: &Trace, samples: &[Sample<Vec3>], ray: &Ray<Vec3>, s: &MarchSettings, l: f32, ctx: &str) {
    let inv_l = 1.0 / l;
    let t_start = ray.t_min.max(0.0);
    let t_end = ray.t_max.min(s.max_distance);
    assert!(tr.steps <= s.max_steps, "{ctx}: {} steps > max {}", tr.steps, s.max_steps);
    assert_eq!(tr.evals, tr.steps, "{ctx}: one evaluation per step");
    assert_eq!(samples.len() as u32, tr.steps, "{ctx}: one sample per step");
    for (k, smp) in samples.iter().enumerate() {
        assert!(
            smp.t >= t_start - 1e-6 && smp.t <= t_end,
            "{ctx}: sample {k} at t = {} outside [{t_start}, {t_end}]",
            smp.t
        );
        assert!((smp.point - ray.at(smp.t)).length() <= 1e-5 * (1.0 + smp.t), "{ctx}: sample {k} is not on the ray");
        if k + 1 < samples.len() {
            // every sample but the last advanced the ray by its step
            let next = samples[k + 1].t;
            let tol = if matches!(s.method, Method::Relaxed { .. }) { 1e-5 * (1.0 + next.abs()) } else { 0.0 };
            assert!(
                (smp.t + smp.step - next).abs() <= tol,
                "{ctx}: sample {k}: t {} + step {} ≠ next t {next}",
                smp.t,
                smp.step
            );
            // and was not a hit
            if !(matches!(s.method, Method::Relaxed { .. }) && smp.step < 0.0) {
                assert!(
                    smp.distance * inv_l >= s.hit_epsilon,
                    "{ctx}: sample {k} (d = {}) should have been a hit",
                    smp.distance
                );
            }
        }
    }
    match tr.outcome {
        Outcome::Hit => {
            let last = samples.last().unwrap_or_else(|| panic!("{ctx}: a hit without samples"));
            assert_eq!(last.t, tr.t, "{ctx}: the hit is the last sample");
            assert_eq!(last.distance, tr.distance, "{ctx}: the hit's distance is the last sample's");
            assert!(tr.distance * inv_l < s.hit_epsilon, "{ctx}: hit with d/L = {} ≥ ε", tr.distance * inv_l);
            assert!(tr.t >= t_start && tr.t <= t_end, "{ctx}: hit at {} outside [{t_start}, {t_end}]", tr.t);
        }
        Outcome::MissMaxDistance => {
            assert!(tr.t > t_end, "{ctx}: miss-max-distance at t = {} ≤ {t_end}", tr.t);
            if let Some(last) = samples.last() {
                assert!(last.distance * inv_l >= s.hit_epsilon || last.step < 0.0, "{ctx}: the last sample was a hit");
            } else {
                assert!(t_start > t_end, "{ctx}: no samples, but the segment [{t_start}, {t_end}] is not empty");
            }
        }
        Outcome::MissMaxSteps => {
            assert_eq!(tr.steps, s.max_steps, "{ctx}: miss-max-steps before the budget ran out");
            assert!(tr.t <= t_end, "{ctx}: miss-max-steps past the max distance (that is a distance miss)");
        }
    }
}

#[test]
fn every_march_terminates_within_max_steps_for_every_method() {
    let mut seen = [[0u32; 3]; 3];
    for seed in 0..60u64 {
        let mut r = Pcg::new(seed);
        let field = random_field(&mut r, seed % 2 == 1);
        for k in 0..90u32 {
            let method = random_method(&mut r, k);
            let s = random_settings(&mut r, method);
            let ray = random_ray(&mut r);
            let (tr, samples) = scalar(&field, &ray, &s);
            let ctx = format!("seed {seed} ray {k} ({method:?}, {s:?}, {ray:?}) on {}", field.what);
            check_trace(&tr, &samples, &ray, &s, field.l, &ctx);
            let o = match tr.outcome {
                Outcome::Hit => 0,
                Outcome::MissMaxDistance => 1,
                Outcome::MissMaxSteps => 2,
            };
            seen[(k % 3) as usize][o] += 1;
        }
    }
    // the random cases reach every outcome with every method (or they test little)
    for (m, counts) in seen.iter().enumerate() {
        for (o, &n) in counts.iter().enumerate() {
            assert!(n >= 20, "method {m} reached outcome {o} only {n} times: {seen:?}");
        }
    }
}

fn methods() -> [Method; 3] {
    [Method::Fixed { step: 0.01 }, Method::Sphere, Method::Relaxed { omega: 1.6 }]
}

fn field_of(s: Sdf) -> Field {
    let what = format!("{s:?}");
    Field { tape: s.compile().unwrap(), l: s.lipschitz(), what }
}

#[test]
fn each_outcome_comes_from_a_constructed_case() {
    let ball = field_of(sphere(1.0));
    let ground = field_of(plane(Vec3::Y, 0.0));
    for method in methods() {
        let step = if let Method::Fixed { step } = method { step } else { 0.0 };
        let s = MarchSettings { method, max_steps: 1000, max_distance: 10.0, ..MarchSettings::default() };
        let eps = s.hit_epsilon;

        // straight at a unit sphere from 4 away: a hit at t = 3
        let ray = Ray::new(Vec3::new(0.0, 0.0, -4.0), Vec3::Z);
        let (tr, samples) = scalar(&ball, &ray, &s);
        check_trace(&tr, &samples, &ray, &s, 1.0, &format!("{method:?} hit"));
        assert_eq!(tr.outcome, Outcome::Hit, "{method:?}: {tr:?}");
        assert!(tr.t >= 3.0 - eps && tr.t <= 3.0 + step + 1e-4, "{method:?}: hit at {} (expected 3)", tr.t);
        if method == Method::Sphere {
            assert_eq!(tr.steps, 2, "sphere tracing reaches an exact sphere head-on in two steps");
        }

        // straight away from it: a miss past the max distance
        let ray = Ray::new(Vec3::new(0.0, 0.0, -4.0), -Vec3::Z);
        let s_far = MarchSettings { max_steps: 2000, ..s };
        let (tr, samples) = scalar(&ball, &ray, &s_far);
        check_trace(&tr, &samples, &ray, &s_far, 1.0, &format!("{method:?} miss-max-distance"));
        assert_eq!(tr.outcome, Outcome::MissMaxDistance, "{method:?}: {tr:?}");
        assert!(tr.t > 10.0);

        // parallel to the ground, one above it: the field never falls, the budget runs out
        let ray = Ray::new(Vec3::new(0.0, 1.0, 0.0), Vec3::X);
        let s_few = MarchSettings { max_steps: 5, ..s };
        let (tr, samples) = scalar(&ground, &ray, &s_few);
        check_trace(&tr, &samples, &ray, &s_few, 1.0, &format!("{method:?} miss-max-steps"));
        assert_eq!(tr.outcome, Outcome::MissMaxSteps, "{method:?}: {tr:?}");
        assert_eq!(tr.steps, 5);
        let expect = match method {
            Method::Fixed { step } => 5.0 * step,
            Method::Sphere => 5.0,
            Method::Relaxed { omega } => 5.0 * omega,
        };
        assert!((tr.t - expect).abs() < 1e-4, "{method:?}: t = {} after 5 steps, expected {expect}", tr.t);

        // a budget of one step, and a segment that starts past its end
        let ray = Ray::new(Vec3::new(0.0, 0.0, -4.0), Vec3::Z);
        let s_one = MarchSettings { max_steps: 1, ..s };
        let (tr, _) = scalar(&ball, &ray, &s_one);
        assert_eq!((tr.outcome, tr.steps), (Outcome::MissMaxSteps, 1), "{method:?}: {tr:?}");
        let empty = Ray { t_min: 5.0, t_max: 4.0, ..ray };
        let (tr, samples) = scalar(&ball, &empty, &s);
        assert_eq!((tr.outcome, tr.steps, samples.len()), (Outcome::MissMaxDistance, 0, 0), "{method:?}: {tr:?}");
        // a segment that ends before the surface
        let short = Ray { t_max: 2.5, ..ray };
        let (tr, _) = scalar(&ball, &short, &s);
        assert_eq!(tr.outcome, Outcome::MissMaxDistance, "{method:?}: {tr:?}");
        // a segment that starts later still finds the surface
        let late = Ray { t_min: 1.0, ..ray };
        let (tr, _) = scalar(&ball, &late, &s);
        assert_eq!(tr.outcome, Outcome::Hit, "{method:?}: {tr:?}");
    }
}

#[test]
fn steps_are_divided_by_the_lipschitz_bound() {
    let mut checked = 0;
    for seed in 0..40u64 {
        let mut r = Pcg::new(1000 + seed);
        let field = random_field(&mut r, true);
        for k in 0..30 {
            let scale = if k % 2 == 0 { 1.0 } else { r.range(0.5, 1.0) };
            let s = MarchSettings { max_steps: 400, max_distance: 20.0, step_scale: scale, ..MarchSettings::default() };
            let ray = random_ray(&mut r);
            let (tr, samples) = scalar(&field, &ray, &s);
            let ctx = format!("seed {seed} ray {k} (scale {scale}) on {} (L = {})", field.what, field.l);
            check_trace(&tr, &samples, &ray, &s, field.l, &ctx);
            for (i, smp) in samples.iter().enumerate().take(samples.len().saturating_sub(1)) {
                let want = smp.distance / field.l * scale;
                assert!(
                    (smp.step - want).abs() <= 1e-6 * want.abs().max(1e-3),
                    "{ctx}: sample {i}: step {} ≠ d/L·scale = {want} (d = {})",
                    smp.step,
                    smp.distance
                );
                checked += 1;
            }
            // with the bound honoured, sphere tracing from outside never lands inside
            if tr.outcome == Outcome::Hit && samples[0].distance > 0.0 {
                assert!(tr.distance >= -1e-4, "{ctx}: sphere tracing landed inside (d = {})", tr.distance);
            }
        }
    }
    assert!(checked > 10_000, "only {checked} samples checked");
    // and on a constructed case: a ray parallel to a plane steps by exactly d/L
    let ground = plane(Vec3::Y, 0.0);
    let tape = ground.compile().unwrap();
    let mut eval = PointEval::new(&tape);
    let mut samples = Vec::new();
    let s = MarchSettings { max_steps: 4, ..MarchSettings::default() };
    let ray = Ray::new(Vec3::new(0.0, 2.0, 0.0), Vec3::X);
    let tr = march(&mut |p| eval.eval(p), 4.0, &ray, &s, &mut samples);
    assert_eq!(tr.outcome, Outcome::MissMaxSteps);
    assert!(samples.iter().all(|x| x.step == 0.5), "d = 2, L = 4 gives steps of 0.5: {samples:?}");
    assert_eq!(tr.t, 2.0);
}

/// The surface normal direction of `field` at `p`, by central differences.
fn grad_dir(field: &Field, p: Vec3) -> Vec3 {
    let mut eval = PointEval::new(&field.tape);
    gradient(&mut eval, p, GradientMethod::Central, 1e-3).normalize_or_zero()
}

#[test]
fn fixed_small_steps_find_the_hits_of_sphere_tracing() {
    let h = 0.005;
    let (mut compared, mut hits, mut misses) = (0, 0, 0);
    let (mut grazing, mut near_misses) = (0, 0);
    for seed in 0..24u64 {
        let mut r = Pcg::new(2000 + seed);
        let field = random_field(&mut r, seed % 3 == 2);
        for k in 0..100 {
            let eps = 1e-4;
            let base = MarchSettings { hit_epsilon: eps, max_distance: 12.0, ..MarchSettings::default() };
            let sphere_s = MarchSettings { max_steps: 20_000, method: Method::Sphere, ..base };
            let fixed_s = MarchSettings { max_steps: 100_000, method: Method::Fixed { step: h }, ..base };
            let mut ray = random_ray(&mut r);
            (ray.t_min, ray.t_max) = (0.0, f32::INFINITY);
            let (st, ss) = scalar(&field, &ray, &sphere_s);
            let (ft, _) = scalar(&field, &ray, &fixed_s);
            let ctx = format!("seed {seed} ray {k} {ray:?} on {}: sphere {st:?}, fixed {ft:?}", field.what);
            assert_ne!(ft.outcome, Outcome::MissMaxSteps, "{ctx}: the fixed-step budget is ample");
            // Excluded, by criteria that do not look at the fixed-step result:
            // - a sphere-traced hit at a grazing angle (|cos| < 0.3 between ray and
            //   normal): the chord through the shape can be thinner than the step;
            // - a sphere-traced miss that came near the surface: between two samples
            //   d_k and d_(k+1) the field stays above d_(k+1)/2, so a miss whose
            //   samples all have d/L > 2ε provably has
            //   no sample below ε anywhere on the ray; others are near misses.
            match st.outcome {
                Outcome::Hit => {
                    let n = grad_dir(&field, ray.at(st.t));
                    if n.dot(ray.dir).abs() < 0.3 {
                        grazing += 1;
                        continue;
                    }
                    hits += 1;
                    assert_eq!(ft.outcome, Outcome::Hit, "{ctx}: sphere tracing hit, the fixed step did not");
                    assert!((ft.t - st.t).abs() <= h + 1e-3, "{ctx}: hits {} apart (step {h})", (ft.t - st.t).abs());
                }
                Outcome::MissMaxDistance => {
                    let closest = ss.iter().map(|x| x.distance / field.l).fold(f32::INFINITY, f32::min);
                    if closest <= 2.0 * eps {
                        near_misses += 1;
                        continue;
                    }
                    misses += 1;
                    assert_eq!(
                        ft.outcome,
                        Outcome::MissMaxDistance,
                        "{ctx}: sphere tracing missed, the fixed step did not"
                    );
                }
                Outcome::MissMaxSteps => {
                    grazing += 1;
                    continue;
                }
            }
            compared += 1;
        }
    }
    eprintln!(
        "fixed vs sphere: {compared} compared ({hits} hits, {misses} misses); excluded {grazing} grazing, {near_misses} near misses"
    );
    assert!(hits >= 300 && misses >= 300, "too few cases: {hits} hits, {misses} misses");
    assert!(
        grazing + near_misses <= compared / 10,
        "the exclusions must stay small: {grazing} + {near_misses} of {compared}"
    );
}

fn same_trace(a: &Trace, b: &Trace) -> bool {
    a.outcome == b.outcome
        && a.steps == b.steps
        && a.evals == b.evals
        && (a.t.to_bits() == b.t.to_bits() || (a.t - b.t).abs() <= 1e-6)
        && (a.distance.to_bits() == b.distance.to_bits() || (a.distance - b.distance).abs() <= 1e-6)
}

/// A march within the range never steps past its end, and a ray marched in such
/// pieces (each resumed where the last one stopped) finds the hit of one march:
/// the same outcome, at the same surface within ε.
#[test]
fn marches_within_their_range_stop_at_its_end() {
    let (mut hits, mut clamped) = (0, 0);
    for seed in 3100..3130u64 {
        let mut r = Pcg::new(seed);
        let field = random_field(&mut r, seed.is_multiple_of(2));
        let s = MarchSettings { max_steps: 100_000, ..MarchSettings::default() };
        let rays: Vec<Ray<Vec3>> = (0..200).map(|_| random_ray(&mut r)).collect();
        let mut whole = vec![Trace::EMPTY; rays.len()];
        let mut pm = PacketMarcher::new(&field.tape);
        pm.march(&rays, field.l, &s, &mut whole);
        // pieces ending at seeded fractions of each ray's range
        let mut cuts: Vec<f32> = (0..4).map(|_| r.range(0.0, 1.0)).collect();
        cuts.sort_by(f32::total_cmp);
        cuts.push(1.0);
        for (i, ray) in rays.iter().enumerate() {
            let (t0, t1) = (ray.t_min.max(0.0), ray.t_max.min(s.max_distance));
            if t0 > t1 {
                continue; // an empty range: nothing to march
            }
            let mut tr = Trace { t: t0, ..Trace::EMPTY };
            for &c in &cuts {
                let end = t0 + (t1 - t0) * c;
                let piece = Ray { t_min: tr.t, t_max: end, ..*ray };
                let mut out = [Trace::EMPTY];
                pm.march_resume(std::slice::from_ref(&piece), Some(&[tr.steps]), field.l, &s, &mut out, End::Clamp);
                assert!(out[0].t <= end, "seed {seed}, ray {i}: stepped to {} past {end}", out[0].t);
                if out[0].outcome != Outcome::MissMaxDistance {
                    tr = out[0];
                    break;
                }
                assert_eq!(out[0].t, end, "seed {seed}, ray {i}: a clamped miss ends at the piece's end");
                clamped += (c < 1.0) as u32;
                tr = out[0];
            }
            let want = whole[i];
            assert_eq!(tr.outcome, want.outcome, "seed {seed}, ray {i} on {}: {tr:?} vs {want:?}", field.what);
            if want.outcome == Outcome::Hit {
                hits += 1;
                let (a, b) = (ray.at(tr.t), ray.at(want.t));
                assert!(
                    a.distance(b) <= 4.0 * s.hit_epsilon * field.l.max(1.0),
                    "seed {seed}, ray {i}: hit at {a} vs {b}"
                );
            }
        }
    }
    assert!(hits > 500 && clamped > 5000, "{hits} hits, {clamped} clamped pieces");
}

#[test]
fn the_packet_marcher_gives_the_scalar_traces() {
    let mut bitwise = 0usize;
    let mut total = 0usize;
    for (n_i, &n) in [1usize, 63, 64, 65, 1000].iter().enumerate() {
        for m_i in 0..3u32 {
            let seed = 3000 + 10 * n_i as u64 + m_i as u64;
            let mut r = Pcg::new(seed);
            let field = random_field(&mut r, seed.is_multiple_of(2));
            let method = random_method(&mut r, m_i);
            let mut s = random_settings(&mut r, method);
            if r.below(2) == 0 {
                s.max_steps = 64 + r.below(200);
            }
            let rays: Vec<Ray<Vec3>> = (0..n).map(|_| random_ray(&mut r)).collect();
            let mut packet = vec![Trace::EMPTY; n];
            PacketMarcher::new(&field.tape).march(&rays, field.l, &s, &mut packet);
            for (i, ray) in rays.iter().enumerate() {
                let (want, _) = scalar(&field, ray, &s);
                let got = packet[i];
                assert!(
                    same_trace(&want, &got),
                    "seed {seed}, {n} rays, ray {i} ({method:?}, {s:?}, {ray:?}) on {}:\n scalar {want:?}\n packet {got:?}",
                    field.what
                );
                total += 1;
                bitwise += (want.t.to_bits() == got.t.to_bits()) as usize;
            }
        }
    }
    eprintln!("packet vs scalar: {total} traces, {bitwise} with bit-identical t");
    // a reused marcher gives the same traces again (no state leaks between calls)
    let mut r = Pcg::new(3999);
    let field = random_field(&mut r, true);
    let s = MarchSettings { method: Method::Relaxed { omega: 1.7 }, ..MarchSettings::default() };
    let rays: Vec<Ray<Vec3>> = (0..129).map(|_| random_ray(&mut r)).collect();
    let mut pm = PacketMarcher::new(&field.tape);
    let (mut a, mut b) = (vec![Trace::EMPTY; 129], vec![Trace::EMPTY; 129]);
    pm.march(&rays, field.l, &s, &mut a);
    pm.march(&rays[..7], field.l, &MarchSettings::default(), &mut b[..7]);
    pm.march(&rays, field.l, &s, &mut b);
    assert!(a.iter().zip(&b).all(|(x, y)| same_trace(x, y)), "a reused packet marcher changed its traces");
}

#[test]
fn over_relaxation_never_hits_behind_sphere_tracing() {
    let (mut both, mut fallbacks) = (0, 0);
    for seed in 0..40u64 {
        let mut r = Pcg::new(4000 + seed);
        let field = random_field(&mut r, seed % 2 == 1);
        for k in 0..80 {
            let eps = 10f32.powf(r.range(-4.0, -2.5));
            let base =
                MarchSettings { hit_epsilon: eps, max_distance: 20.0, max_steps: 5000, ..MarchSettings::default() };
            let omega = r.range(1.1, 1.99);
            let relaxed_s = MarchSettings { method: Method::Relaxed { omega }, ..base };
            let mut ray = random_ray(&mut r);
            (ray.t_min, ray.t_max) = (0.0, f32::INFINITY);
            let (st, _) = scalar(&field, &ray, &base);
            let (rt, rs) = scalar(&field, &ray, &relaxed_s);
            let ctx = format!(
                "seed {seed} ray {k} {ray:?}, ω = {omega}, ε = {eps} on {}: sphere {st:?}, relaxed {rt:?}",
                field.what
            );
            check_trace(&rt, &rs, &ray, &relaxed_s, field.l, &ctx);
            fallbacks += rs.iter().any(|x| x.step < 0.0) as u32;
            if rt.outcome == Outcome::Hit && rs[0].distance > 0.0 {
                // from outside, never inside a surface: a relaxed step that crossed one is taken back
                assert!(rt.distance / field.l >= -eps, "{ctx}: relaxed hit inside the surface");
            }
            if st.outcome == Outcome::Hit {
                assert_ne!(rt.outcome, Outcome::MissMaxDistance, "{ctx}: over-relaxation jumped over the surface");
                if rt.outcome == Outcome::Hit {
                    // (both stop in the zone where f / L < ε, which reaches about L·ε
                    // along a ray where the field underestimates by L)
                    let slack = eps * field.l;
                    assert!(
                        rt.t <= st.t + slack,
                        "{ctx}: relaxed hit {} behind sphere tracing's first hit",
                        rt.t - st.t
                    );
                    both += 1;
                }
            }
        }
    }
    eprintln!("relaxed vs sphere: {both} rays hit with both, {fallbacks} used the fallback");
    assert!(both >= 300, "only {both} rays hit with both methods");
    assert!(fallbacks >= 20, "only {fallbacks} rays used the fallback: the check is not exercised");
}

#[test]
fn over_relaxation_head_on_into_flat_faces_stops_at_the_surface() {
    // Head-on into a plane or a box face the field is linear through the surface,
    // so a relaxed step lands inside at exactly |d| + r_prev = step: the spheres
    // touch, they do not overlap. The march must still stop at the surface.
    let cases = [
        (plane(Vec3::Y, 0.0), Ray::new(Vec3::new(0.3, 1.0, -0.2), -Vec3::Y), 1.0),
        (box3(Vec3::splat(1.0)), Ray::new(Vec3::new(0.2, 0.1, -2.0), Vec3::Z), 1.0),
        (box3(Vec3::splat(0.5)).translate(Vec3::new(0.0, 0.0, 3.0)), Ray::new(Vec3::ZERO, Vec3::Z), 2.5),
    ];
    for (shape, ray, t_surface) in cases {
        let field = field_of(shape);
        for omega in [1.25, 1.5, 1.6, 1.9] {
            let s = MarchSettings { method: Method::Relaxed { omega }, ..MarchSettings::default() };
            let (tr, samples) = scalar(&field, &ray, &s);
            let ctx = format!("ω = {omega}, {ray:?} on {}: {tr:?}, samples {samples:?}", field.what);
            assert_eq!(tr.outcome, Outcome::Hit, "{ctx}");
            assert!(
                tr.t <= t_surface + s.hit_epsilon && tr.t >= t_surface - s.hit_epsilon,
                "{ctx}: relaxed hit at t = {} but the surface is at {t_surface}",
                tr.t
            );
            let mut packet = [Trace::EMPTY];
            PacketMarcher::new(&field.tape).march(&[ray], field.l, &s, &mut packet);
            assert!(same_trace(&tr, &packet[0]), "{ctx}: packet {:?}", packet[0]);
        }
    }
}

#[test]
fn settings_no_caller_validated_still_bound_the_march() {
    let tape = sphere(1.0).compile().unwrap();
    let ray = Ray::new(Vec3::new(0.0, 0.0, -4.0), Vec3::Z);
    // a field that is NaN everywhere and a step budget far past the limit: the
    // march still ends, at the limit
    let unbounded = MarchSettings { max_steps: u32::MAX, ..MarchSettings::default() };
    let tr = march(&mut |_p: Vec3| f32::NAN, 1.0, &ray, &unbounded, &mut ());
    assert!(tr.steps <= sdfray_march::MAX_STEPS_LIMIT, "{tr:?}");
    // a Lipschitz bound that is no bound marches as L = 1 (not 1e6 times too far)
    let s = MarchSettings::default();
    let mut eval = PointEval::new(&tape);
    for l in [f32::NAN, 0.0, -1.0] {
        let tr = march(&mut |p| eval.eval(p), l, &ray, &s, &mut ());
        assert_eq!(tr.outcome, Outcome::Hit, "L = {l}: {tr:?}");
        assert!((tr.t - 3.0).abs() < 1e-2, "L = {l}: {tr:?}");
        let mut packet = [Trace::EMPTY];
        PacketMarcher::new(&tape).march(&[ray], l, &s, &mut packet);
        assert_eq!(packet[0].outcome, Outcome::Hit, "packet, L = {l}: {:?}", packet[0]);
    }
}

#[test]
fn a_mandelbulb_is_hit_where_it_is_from_near_and_far() {
    // (its estimate overshoots far from the set, the more the farther: from the
    // default camera, 6 units out, rays stepped inside a power-8 bulb and the
    // image showed its dark inside; beyond a shell around the ball that holds
    // the set, the ball's distance caps it)
    let mut r = Pcg::new(0xb01b);
    let s = MarchSettings::default();
    for case in 0..60 {
        let (power, iterations) = (2 + r.below(15), 4 + r.below(5));
        let field = field_of(mandelbulb(power, iterations));
        // a line through the bulb's core, from any direction
        let (dir, aim) = (r.dir(), r.vec3(-0.2, 0.2));
        let near = Fractal::mandelbulb_radius(power) + 1.0;
        let hit_from = |back: f32| {
            let ray = Ray::new(aim - dir * back, dir);
            let (tr, _) = scalar(&field, &ray, &s);
            (tr.outcome, ray.origin + dir * tr.t)
        };
        let ((o_near, p_near), (o_far, p_far)) = (hit_from(near), hit_from(near + r.range(4.0, 40.0)));
        let ctx = format!("case {case}: power {power}, {iterations} iterations, dir {dir}, aim {aim}");
        assert_eq!((o_near, o_far), (Outcome::Hit, Outcome::Hit), "{ctx}");
        assert!(p_near.distance(p_far) < 0.02, "{ctx}: hit at {p_near} from near, {p_far} from far");
    }
}

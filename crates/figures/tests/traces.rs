//! The data behind the figures matches the formulas: steps, rings, stop
//! reasons, probes, iso-lines.

use glam::{Vec2, Vec3};
use sdfray_field::{GradientMethod, PointEval, Sdf, box2, circle, gradient, half_plane, sphere};
use sdfray_figures::{
    Field2, FieldGrid, FigureError, Ray2, Rect, fan, probe, project_to_surface, scenes, skipped_surfaces,
    surface_entry, trace, trace_with_lipschitz,
};
use sdfray_march::{MarchSettings, Method, Outcome, Ray, Sample, march};

fn settings() -> MarchSettings {
    MarchSettings { hit_epsilon: 1e-3, max_distance: 10.0, max_steps: 64, ..Default::default() }
}

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// Every step is the distance at the previous sample divided by L, the next
/// sample lies that far along the ray, and each ring's radius is the field
/// value there divided by L.
fn check_formulas(sdf: &Sdf, ray: Ray2) {
    let field = Field2::new(sdf).unwrap();
    let l = field.lipschitz();
    let t = trace(&field, &ray, &settings()).unwrap();
    assert!(t.steps() >= 2, "want a trace with several samples");
    assert_eq!(t.lipschitz, l);
    for (i, s) in t.samples.iter().enumerate() {
        let d = field.value(s.point);
        assert!(close(s.distance, d, 1e-6), "sample {i}: distance {} but field says {d}", s.distance);
        assert!(close(s.radius, d.max(0.0) / l, 1e-6), "sample {i}: ring {} for d/L = {}", s.radius, d / l);
        assert!(close((s.point - ray.at(s.t)).length(), 0.0, 1e-5), "sample {i} is not on the ray");
        if i + 1 < t.samples.len() {
            assert!(close(s.step, d / l, 1e-6), "sample {i}: step {} for d/L = {}", s.step, d / l);
            let next = &t.samples[i + 1];
            assert!(close(next.t, s.t + s.step, 1e-5), "sample {} is not one step on", i + 1);
        } else {
            assert_eq!(s.step, 0.0, "the hit sample takes no step");
        }
    }
}

#[test]
fn steps_are_distance_over_lipschitz_for_an_exact_field() {
    check_formulas(&scenes::stepping_circle(), Ray2::from_angle(Vec2::new(-1.4, -0.47), 34.0));
    check_formulas(&scenes::circles_and_ground(), Ray2::from_angle(Vec2::new(-2.4, 0.2), -20.0));
}

#[test]
fn steps_are_distance_over_lipschitz_for_a_stretched_field() {
    let squashed = scenes::squashed_ellipse();
    assert!((squashed.lipschitz() - 2.5).abs() < 1e-5);
    check_formulas(&squashed, Ray2::new(Vec2::new(-2.0, 1.0), Vec2::new(1.0, -0.6)));
}

#[test]
fn rings_equal_field_values_when_exact() {
    let field = Field2::new(&circle(1.0)).unwrap();
    let t = trace(&field, &Ray2::new(Vec2::new(-3.0, 0.5), Vec2::X), &settings()).unwrap();
    for s in &t.samples {
        assert_eq!(s.radius, s.distance.max(0.0));
        assert!(close(s.radius, s.point.length() - 1.0, 1e-5));
    }
}

#[test]
fn the_trace_is_the_shared_marcher() {
    // the figures' march is exactly the renderer's loop over Vec2
    let sdf = scenes::circles_and_ground();
    let field = Field2::new(&sdf).unwrap();
    let ray = Ray2::from_angle(Vec2::new(-2.4, 0.2), 10.0);
    let t = trace(&field, &ray, &settings()).unwrap();
    let tape = sdf.compile().unwrap();
    let mut eval = PointEval::new(&tape);
    let mut rec: Vec<Sample<Vec2>> = Vec::new();
    let summary =
        march(&mut |p: Vec2| eval.eval(p.extend(0.0)), 1.0, &Ray::new(t.ray.origin, t.ray.dir), &settings(), &mut rec);
    assert_eq!(summary.outcome, t.outcome);
    assert_eq!(rec.len(), t.samples.len());
    for (a, b) in rec.iter().zip(&t.samples) {
        assert_eq!((a.t, a.point, a.distance, a.step), (b.t, b.point, b.distance, b.step));
    }
}

#[test]
fn a_ray_at_the_circle_hits() {
    let field = Field2::new(&circle(1.0)).unwrap();
    let t = trace(&field, &Ray2::new(Vec2::new(-3.0, 0.2), Vec2::X), &settings()).unwrap();
    assert_eq!(t.outcome, Outcome::Hit);
    let hit = t.hit().unwrap();
    assert!((hit.length() - 1.0).abs() < 2e-3, "hit {hit} is not on the circle");
    assert!(t.samples.last().unwrap().distance < 1e-3);
    assert!(!t.ended_inside());
    assert_eq!(t.end(), hit);
}

#[test]
fn a_ray_away_from_the_circle_misses_by_distance() {
    let field = Field2::new(&circle(1.0)).unwrap();
    let s = MarchSettings { max_distance: 5.0, ..settings() };
    let t = trace(&field, &Ray2::new(Vec2::new(-3.0, 0.2), Vec2::NEG_X), &s).unwrap();
    assert_eq!(t.outcome, Outcome::MissMaxDistance);
    assert!(t.t_end > 5.0);
    assert!(t.hit().is_none());
    // the drawn ray ends at the maximum distance
    assert!((t.end() - Vec2::new(-8.0, 0.2)).length() < 1e-4);
}

#[test]
fn a_grazing_ray_runs_out_of_steps() {
    // passing just beside the circle: the distances shrink but never reach ε
    let field = Field2::new(&circle(1.0)).unwrap();
    let s = MarchSettings { max_steps: 4, ..settings() };
    let t = trace(&field, &Ray2::new(Vec2::new(-3.0, 1.01), Vec2::X), &s).unwrap();
    assert_eq!(t.outcome, Outcome::MissMaxSteps);
    assert_eq!(t.steps(), 4);
    assert!(t.samples.iter().all(|s| s.distance > 1e-3));
}

#[test]
fn fixed_steps_jump_through_a_thin_wall_and_sphere_tracing_does_not() {
    let wall = box2(Vec2::new(0.05, 1.0));
    let field = Field2::new(&wall).unwrap();
    let ray = Ray2::new(Vec2::new(-2.0, 0.0), Vec2::X);
    let fixed = MarchSettings { method: Method::Fixed { step: 0.3 }, max_distance: 4.0, ..settings() };
    let tf = trace(&field, &ray, &fixed).unwrap();
    // -2 + 0.3k never lands in [-0.05, 0.05]: through the wall and out of range
    assert_eq!(tf.outcome, Outcome::MissMaxDistance);
    assert!(tf.samples.iter().all(|s| (s.step - 0.3).abs() < 1e-6));
    let skipped = skipped_surfaces(&field, &tf);
    assert_eq!(skipped.len(), 1);
    assert!((skipped[0] - Vec2::new(-0.05, 0.0)).length() < 1e-3, "skipped at {}", skipped[0]);
    let ts = trace(&field, &ray, &settings()).unwrap();
    assert_eq!(ts.outcome, Outcome::Hit);
    assert!(skipped_surfaces(&field, &ts).is_empty());
    assert!((ts.hit().unwrap().x + 0.05).abs() < 2e-3);
}

#[test]
fn a_fixed_step_that_lands_inside_is_a_late_hit() {
    let field = Field2::new(&circle(1.0)).unwrap();
    let fixed = MarchSettings { method: Method::Fixed { step: 0.7 }, ..settings() };
    let t = trace(&field, &Ray2::new(Vec2::new(-3.0, 0.0), Vec2::X), &fixed).unwrap();
    assert_eq!(t.outcome, Outcome::Hit);
    assert!(t.ended_inside());
    let entry = surface_entry(&field, &t).unwrap();
    assert!((entry - Vec2::new(-1.0, 0.0)).length() < 1e-3);
}

#[test]
fn ignoring_lipschitz_overshoots_and_dividing_by_it_does_not() {
    let field = Field2::new(&scenes::squashed_ellipse()).unwrap();
    let ray = Ray2::new(Vec2::new(-2.0, 1.0), Vec2::new(1.0, -0.6));
    let naive = trace_with_lipschitz(&field, &ray, &settings(), 1.0).unwrap();
    assert_eq!(naive.lipschitz, 1.0);
    assert!(naive.ended_inside(), "the uncorrected step should land inside");
    let safe = trace(&field, &ray, &settings()).unwrap();
    assert_eq!(safe.outcome, Outcome::Hit);
    assert!(!safe.ended_inside());
    assert!(skipped_surfaces(&field, &safe).is_empty());
    assert!(safe.steps() > naive.steps());
}

#[test]
fn fans_spread_evenly_about_the_direction() {
    let o = Vec2::new(1.0, 2.0);
    let rays = fan(o, Vec2::new(2.0, 0.0), 5, 60.0);
    assert_eq!(rays.len(), 5);
    let angles: Vec<f32> = rays.iter().map(|r| r.dir.y.atan2(r.dir.x).to_degrees()).collect();
    for (a, want) in angles.iter().zip([-30.0, -15.0, 0.0, 15.0, 30.0]) {
        assert!((a - want).abs() < 1e-3, "angles {angles:?}");
    }
    assert!(rays.iter().all(|r| r.origin == o && (r.dir.length() - 1.0).abs() < 1e-6));
    assert_eq!(fan(o, Vec2::Y, 1, 90.0)[0].dir, Vec2::Y);
    // a full turn: every ray its own direction, evenly 90° apart
    let full = fan(o, Vec2::X, 4, 360.0);
    for (i, a) in full.iter().enumerate() {
        for b in &full[i + 1..] {
            assert!((a.dir.dot(b.dir)).abs() < 1e-5 || a.dir.dot(b.dir) < -0.99, "{full:?}");
        }
    }
    assert!(full.windows(2).all(|w| w[0].dir.dot(w[1].dir).abs() < 1e-5), "{full:?}");
    // and an odd count keeps a ray along the direction
    assert!(fan(o, Vec2::X, 9, 360.0).iter().any(|r| (r.dir - Vec2::X).length() < 1e-5));
    // any count is bounded (not 4 billion rays' memory)
    assert_eq!(fan(o, Vec2::X, u32::MAX, 60.0).len(), sdfray_figures::MAX_RAYS as usize);
}

#[test]
fn bad_inputs_are_errors() {
    assert!(matches!(Field2::new(&sphere(1.0)), Err(FigureError::NotPlanar(_))));
    assert!(Field2::new(&circle(-1.0)).is_err());
    let field = Field2::new(&circle(1.0)).unwrap();
    let zero = Ray2::new(Vec2::ZERO, Vec2::ZERO);
    assert!(matches!(trace(&field, &zero, &settings()), Err(FigureError::Option(_))));
    let bad = MarchSettings { max_steps: 0, ..settings() };
    assert!(matches!(trace(&field, &Ray2::new(Vec2::ZERO, Vec2::X), &bad), Err(FigureError::Settings(_))));
    assert!(trace_with_lipschitz(&field, &Ray2::new(Vec2::ZERO, Vec2::X), &settings(), 0.0).is_err());
    assert!(probe(&field, Vec2::ZERO, 0.0).is_err());
    assert!(probe(&field, Vec2::NAN, 0.1).is_err());
}

#[test]
fn probes_read_the_four_neighbours() {
    let sdf = scenes::circles_and_ground();
    let field = Field2::new(&sdf).unwrap();
    let p = Vec2::new(0.3, -0.1);
    let eps = 0.05;
    let pr = probe(&field, p, eps).unwrap();
    for (s, o) in [(pr.left, -Vec2::X), (pr.right, Vec2::X), (pr.below, -Vec2::Y), (pr.above, Vec2::Y)] {
        assert_eq!(s.point, p + o * eps);
        assert_eq!(s.value, field.value(s.point));
    }
    assert_eq!(pr.value, field.value(p));
    let g = Vec2::new(pr.right.value - pr.left.value, pr.above.value - pr.below.value) / (2.0 * eps);
    assert!((pr.gradient - g).length() < 1e-6);
    assert!((pr.normal.length() - 1.0).abs() < 1e-5);
    assert!((pr.normal - g.normalize()).length() < 1e-5);
    // the same as the field crate's central differences, in the plane
    let tape = sdf.compile().unwrap();
    let g3 = gradient(&mut PointEval::new(&tape), p.extend(0.0), GradientMethod::Central, eps);
    assert!((g3.truncate() - pr.gradient).length() < 1e-4, "{g3} vs {}", pr.gradient);
}

#[test]
fn the_normal_of_a_circle_is_radial() {
    let field = Field2::new(&circle(1.0).translate(Vec3::new(0.5, -0.5, 0.0))).unwrap();
    for deg in [0.0f32, 50.0, 135.0, 260.0] {
        let dir = Vec2::from_angle(deg.to_radians());
        let p = Vec2::new(0.5, -0.5) + dir;
        let pr = probe(&field, p, 1e-3).unwrap();
        assert!((pr.normal - dir).length() < 1e-3, "at {deg}°: {}", pr.normal);
        assert!(pr.value.abs() < 1e-5);
        // the right probe is farther outside than the left one exactly when n points right
        assert_eq!(pr.right.value > pr.left.value, dir.x > 0.0);
    }
}

#[test]
fn projecting_lands_on_the_surface() {
    let field = Field2::new(&scenes::circles_and_ground()).unwrap();
    for p in [Vec2::new(0.9, 0.7), Vec2::new(-2.0, -0.5), Vec2::new(0.6, -0.1)] {
        let q = project_to_surface(&field, p, 1e-3);
        assert!(field.value(q).abs() < 1e-4, "{p} → {q}: d = {}", field.value(q));
    }
    // from far out, onto the near side (a gradient a little short from the
    // rounding of a far point sent Newton's step across the circle)
    let unit = Field2::new(&circle(1.0)).unwrap();
    for x in [2.0f32, 100.0, 1000.0, 9999.0] {
        let q = project_to_surface(&unit, Vec2::new(x, 0.0), 1e-3);
        assert!((q - Vec2::X).length() < 1e-3, "from {x}: {q}");
    }
    // and off the axes, as far as a figure's coordinates go (a whole step from
    // 1e6 out landed tens of units aside: on the far side of the circle)
    for p in
        [Vec2::new(1e6, 1e6), Vec2::new(-1e6, -1e6), Vec2::new(1e6, 1.0), Vec2::new(3e5, -2e5), Vec2::new(-7.0, 5.0)]
    {
        let q = project_to_surface(&unit, p, 1e-3);
        assert!((q - p.normalize()).length() < 1e-2 && unit.value(q).abs() < 1e-5, "from {p}: {q}");
    }
    // fields steeper and flatter than a distance (a circle squashed and
    // stretched), from near and far: onto the near side, on the surface
    for (s, from, to) in [
        (Vec3::new(1.0, 10.0, 1.0), [300.0f32, 1000.0, 2000.0], Vec2::X),
        (Vec3::new(10.0, 1.0, 1.0), [15.0, 100.0, 1000.0], Vec2::X * 10.0),
    ] {
        let field = Field2::new(&circle(1.0).scale_xyz(s)).unwrap();
        for x in from {
            let q = project_to_surface(&field, Vec2::new(x, 0.0), 1e-3);
            assert!((q - to).length() < 1e-3 * to.length(), "stretch {s}, from {x}: {q}");
        }
    }
}

#[test]
fn circle_contours_are_circles() {
    let field = Field2::new(&circle(1.0)).unwrap();
    let grid = FieldGrid::sample(&field, Rect::new(Vec2::splat(-2.0), Vec2::splat(2.0)), 81, 81);
    assert_eq!(grid.dims(), (81, 81));
    // sample counts are bounded too (a product past usize, an allocation past memory)
    let most = sdfray_figures::MAX_SIZE as usize;
    let huge = FieldGrid::sample(&field, Rect::new(Vec2::splat(-2.0), Vec2::splat(2.0)), usize::MAX, 0);
    assert_eq!(huge.dims(), (most, 2));
    let (lo, hi) = grid.range();
    assert!((lo + 1.0).abs() < 1e-6 && (hi - (8f32.sqrt() - 1.0)).abs() < 1e-5);
    for level in [-0.5f32, 0.0, 0.5] {
        let loops = grid.contour(level);
        assert_eq!(loops.len(), 1, "level {level}");
        for p in &loops[0] {
            // linear interpolation on a 0.05 grid is within a small fraction of a cell
            assert!((p.length() - (1.0 + level)).abs() < 5e-3, "level {level}: {p} at {}", p.length());
        }
        let lines = grid.iso_lines(level);
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].first(), lines[0].last(), "a closed line repeats its first point");
    }
}

#[test]
fn contours_that_leave_the_view_close_along_its_border() {
    // the ground line y = 0: {f ≤ 0} is the lower half of the view
    let field = Field2::new(&half_plane(Vec2::Y, 0.0)).unwrap();
    let rect = Rect::new(Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0));
    let grid = FieldGrid::sample(&field, rect, 21, 21);
    let loops = grid.contour(0.0);
    assert_eq!(loops.len(), 1);
    let ring = &loops[0];
    assert!(ring.iter().all(|p| p.y <= 1e-5 && rect.expand(1e-5).contains(*p)));
    assert!(ring.iter().any(|p| (p.y + 1.0).abs() < 1e-5), "closes along the bottom");
    // the stroked line is only the ground itself
    let lines = grid.iso_lines(0.0);
    assert_eq!(lines.len(), 1);
    assert!(lines[0].iter().all(|p| p.y.abs() < 1e-5), "{:?}", lines[0]);
    assert!(lines[0].len() >= 2);
}

#[test]
fn saddles_keep_loops_separate() {
    // two circles touching diagonally: every loop still closes
    let sdf = Sdf::union_all([
        circle(0.5).translate(Vec3::new(-0.5, -0.5, 0.0)),
        circle(0.5).translate(Vec3::new(0.5, 0.5, 0.0)),
    ]);
    let field = Field2::new(&sdf).unwrap();
    let grid = FieldGrid::sample(&field, Rect::new(Vec2::splat(-1.5), Vec2::splat(1.5)), 31, 31);
    // the gap between them is √2 − 1 wide: its saddle is at 0.207, so levels
    // below it have a loop per circle, and the level above it one around both
    for (level, count) in [(-0.2f32, 2), (0.0, 2), (0.05, 2), (0.3, 1)] {
        let loops = grid.contour(level);
        assert_eq!(loops.len(), count, "level {level}: loops");
        for l in &loops {
            assert!(l.len() >= 8, "level {level}: a degenerate loop of {} points", l.len());
            // every point lies on the level (to the grid's linear interpolation,
            // a 0.1 cell on curves of radius 0.3 and more)
            for p in l {
                let d = field.value(*p);
                assert!((d - level).abs() < 0.01, "level {level}: a point at {p} has d = {d}");
            }
        }
    }
}

/// 300 seeded circles, cut by a box and with a hole: unions, an intersection
/// and a subtraction for an interval pass to settle, in a tape long enough to
/// be pruned.
fn many_circles() -> Sdf {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut rand = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let circles: Vec<Sdf> = (0..300)
        .map(|_| {
            let c = Vec3::new(4.0 * rand() - 2.0, 4.0 * rand() - 2.0, 0.0);
            circle(0.02 + 0.1 * rand()).translate(c)
        })
        .collect();
    Sdf::union_all(circles).intersect(&box2(Vec2::splat(1.8))).subtract(&circle(0.5))
}

/// The skipped surfaces of a long tape, found with the tape pruned to each
/// stretch between samples, are those a scan of the whole tape finds.
#[test]
fn skipped_surfaces_of_a_pruned_tape_are_the_whole_tapes() {
    let field = Field2::new(&many_circles()).unwrap();
    let fixed = MarchSettings { method: Method::Fixed { step: 0.2 }, max_distance: 6.0, max_steps: 64, ..settings() };
    let mut found = 0;
    for ray in fan(Vec2::new(-2.5, -0.3), Vec2::X, 9, 40.0) {
        let t = trace(&field, &ray, &fixed).unwrap();
        // the reference: a dense scan and a bisection with the whole tape
        let mut f = field.evaluator();
        let ends: Vec<f32> =
            t.samples.iter().map(|s| s.t).chain((!t.outcome.is_hit()).then_some(t.t_end.min(6.0))).collect();
        let mut want = Vec::new();
        for w in ends.windows(2) {
            if f(ray.at(w[0])) < 0.0 || f(ray.at(w[1])) < 0.0 {
                continue;
            }
            let mut prev = w[0];
            for k in 1..=64 {
                let at = w[0] + (w[1] - w[0]) * k as f32 / 64.0;
                if f(ray.at(at)) < 0.0 {
                    let (mut lo, mut hi) = (prev, at);
                    for _ in 0..24 {
                        let mid = 0.5 * (lo + hi);
                        if f(ray.at(mid)) < 0.0 { hi = mid } else { lo = mid }
                    }
                    want.push(ray.at(hi));
                    break;
                }
                prev = at;
            }
        }
        assert_eq!(skipped_surfaces(&field, &t), want);
        found += want.len();
    }
    assert!(found >= 3, "the fan should step over some circles, found {found}");
}

/// A field of many shapes is sampled block by block with its tape pruned to
/// each block's box: every sample is the whole tape's own value, bit for bit,
/// and a caller can stop the sampling between blocks.
#[test]
fn pruned_blocks_give_the_whole_tapes_values() {
    let sdf = many_circles();
    let field = Field2::new(&sdf).unwrap();
    let rect = Rect::new(Vec2::splat(-2.2), Vec2::splat(2.2));
    let (nx, ny) = (101, 77);
    let grid = FieldGrid::sample(&field, rect, nx, ny);
    let tape = sdf.compile().unwrap();
    let mut whole = PointEval::new(&tape);
    for j in 0..ny {
        for i in 0..nx {
            let v = whole.eval(grid.point(i, j).extend(0.0));
            assert_eq!(grid.value(i, j).to_bits(), v.to_bits(), "sample ({i}, {j}): {} against {v}", grid.value(i, j));
        }
    }
    // a rectangle too large for an f32 has no sample point: far outside
    // everywhere, at once (not a long tape evaluated at NaN points)
    let huge = FieldGrid::sample(&field, Rect { min: Vec2::splat(-3e38), max: Vec2::splat(3e38) }, 64, 64);
    assert_eq!(huge.range(), (f32::INFINITY, f32::NEG_INFINITY), "no finite sample");
    // asked between blocks: the third answer stops it
    let asked = std::cell::Cell::new(0);
    let stopped = FieldGrid::sample_while(&field, rect, nx, ny, &|| {
        asked.set(asked.get() + 1);
        asked.get() < 3
    });
    assert!(stopped.is_none());
    assert_eq!(asked.get(), 3);
}

/// A direction is a direction however long: one whose squared length
/// overflows an f32 normalizes as a short one does.
#[test]
fn a_huge_direction_normalizes() {
    let r = Ray2::new(Vec2::ZERO, Vec2::splat(1e30));
    assert!((r.dir - Vec2::splat(0.5f32.sqrt())).length() < 1e-6, "{}", r.dir);
    assert_eq!(Ray2::new(Vec2::ZERO, Vec2::ZERO).dir, Vec2::ZERO);
}

#[test]
fn a_simplified_loop_keeps_three_points_whatever_the_tolerance() {
    let ring: Vec<Vec2> = (0..9).map(|k| Vec2::from_angle(k as f32 * std::f32::consts::TAU / 9.0)).collect();
    for tol in [0.0, 0.05, 10.0, f32::INFINITY, f32::NAN] {
        let s = sdfray_figures::simplify_loop(&ring, tol);
        assert!(s.len() >= 3 && s.iter().all(|p| ring.contains(p)), "tolerance {tol}: {s:?}");
    }
    // (a tolerance finer than every point's offset keeps them all)
    assert_eq!(sdfray_figures::simplify_loop(&ring, 0.0), ring);
}

#[test]
fn a_normal_far_out_probed_with_a_small_offset_is_still_a_normal() {
    // (a floor on the gradient grown with the coordinates hid these)
    for (centre, eps) in [(20.0f32, 1e-4f32), (2000.0, 0.01), (20_000.0, 0.12), (0.0, 2e-6)] {
        let field = Field2::new(&circle(1.0).translate(Vec3::new(centre, 0.0, 0.0))).unwrap();
        let pr = sdfray_figures::probe(&field, Vec2::new(centre + 1.0, 0.0), eps).unwrap();
        let n = pr.defined_normal().unwrap_or_else(|| panic!("no normal at {centre} with ε = {eps}: {pr:?}"));
        assert!((n - Vec2::X).length() < 0.05, "{centre}, {eps}: {n}");
    }
    // and none at the centre, or on a seam between two boxes inside their union
    let field = Field2::new(&circle(1.0)).unwrap();
    assert!(sdfray_figures::probe(&field, Vec2::ZERO, 0.1).unwrap().defined_normal().is_none());
    let seam = box2(Vec2::new(1.0, 0.5)) | box2(Vec2::new(1.0, 0.5)).translate(Vec3::Y);
    let field = Field2::new(&seam).unwrap();
    let on = project_to_surface(&field, Vec2::new(0.3, 0.45), 1e-3);
    for eps in [0.12, 1e-4, 1e-5] {
        assert!(sdfray_figures::probe(&field, on, eps).unwrap().defined_normal().is_none(), "{on}, ε = {eps}");
    }
    // (but a wall of a gap narrower than the offset, and a concave corner, are
    // boundaries: their probes differ by more than the point's offset from 0)
    let gap = box2(Vec2::ONE).translate(Vec3::X * -1.0) | box2(Vec2::ONE).translate(Vec3::X * 1.05);
    let field = Field2::new(&gap).unwrap();
    let n = sdfray_figures::probe(&field, Vec2::new(0.0, 0.3), 0.12).unwrap().defined_normal();
    assert!(n.is_some_and(|n| (n - Vec2::X).length() < 1e-3), "{n:?}");
    let ell = box2(Vec2::new(1.0, 0.25)) | box2(Vec2::new(0.25, 1.0));
    let field = Field2::new(&ell).unwrap();
    let n = sdfray_figures::probe(&field, Vec2::splat(0.25), 0.12).unwrap().defined_normal();
    assert!(n.is_some_and(|n| (n - Vec2::ONE.normalize()).length() < 1e-3), "{n:?}");
    // (a shape smaller than the offset: the probes all read outside it, and
    // their difference is still a direction)
    let tiny = Field2::new(&circle(1e-4)).unwrap();
    let n = sdfray_figures::probe(&tiny, Vec2::new(1e-4, 0.0), 0.12).unwrap().defined_normal();
    assert!(n.is_some_and(|n| (n - Vec2::X).length() < 1e-3), "{n:?}");
}

//! Every figure is well-formed SVG (parsed back by usvg and roxmltree) and holds
//! the elements it promises, with the numbers the formulas give.

use glam::{Vec2, Vec3};
use roxmltree::{Document, Node};
use sdfray_field::{Sdf, box2, circle, sphere};
use sdfray_figures::svg::{palette, signed};
use sdfray_figures::{
    Field2, FigureError, FigureKind, FigureOptions, Ray2, Rect, probe, project_to_surface, render, scenes, trace,
};
use sdfray_march::MarchSettings;

fn svg_of(kind: FigureKind, opts: &FigureOptions) -> String {
    let svg = render(kind, opts).unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
    // a real SVG parser accepts it
    resvg::usvg::Tree::from_str(&svg, &resvg::usvg::Options::default())
        .unwrap_or_else(|e| panic!("{}: usvg rejects the svg: {e}", kind.name()));
    assert!(!svg.contains("NaN") && !svg.contains("inf"), "{}: non-finite numbers", kind.name());
    svg
}

fn has_class(n: &Node, class: &str) -> bool {
    n.attribute("class").is_some_and(|c| c.split_whitespace().any(|w| w == class))
}

fn all<'a>(doc: &'a Document<'a>, class: &str) -> Vec<Node<'a, 'a>> {
    doc.descendants().filter(|n| has_class(n, class)).collect()
}

fn num(n: &Node, attr: &str) -> f32 {
    n.attribute(attr).unwrap_or_else(|| panic!("no {attr} on {n:?}")).parse().unwrap()
}

fn texts(doc: &Document) -> Vec<String> {
    doc.descendants().filter(|n| n.has_tag_name("text")).filter_map(|n| n.text().map(str::to_string)).collect()
}

fn common(doc: &Document, kind: FigureKind) {
    let root = doc.root_element();
    assert!(root.has_tag_name("svg"));
    let vb: Vec<f32> = root.attribute("viewBox").expect("a viewBox").split(' ').map(|v| v.parse().unwrap()).collect();
    assert_eq!(vb.len(), 4);
    assert_eq!(vb[2], num(&root, "width"));
    assert!(doc.descendants().any(|n| n.has_tag_name("title")), "{}: no title", kind.name());
    assert_eq!(all(doc, "legend").len(), 1, "{}: one legend", kind.name());
    assert!(!all(doc, "surface").is_empty(), "{}: the zero contour", kind.name());
    assert!(!all(doc, "heading").is_empty(), "{}: a heading", kind.name());
    let legend = texts(doc).join(" ");
    for word in ["SDF value", "inside", "surface", "outside"] {
        assert!(legend.contains(word), "{}: legend lacks {word:?}", kind.name());
    }
}

fn stepping_opts() -> FigureOptions {
    FigureOptions {
        origin: Some(Vec2::new(-1.4, -0.47)),
        dir: Some(Vec2::from_angle(34f32.to_radians())),
        max_distance: Some(6.0),
        max_steps: Some(64),
        hit_epsilon: Some(1e-3),
        ..Default::default()
    }
}

#[test]
fn stepping_shows_rings_equal_to_the_field_and_steps_equal_to_the_rings() {
    let o = stepping_opts();
    let svg = svg_of(FigureKind::Stepping, &o);
    let doc = Document::parse(&svg).unwrap();
    common(&doc, FigureKind::Stepping);
    // the same march, straight from the library
    let field = Field2::new(&scenes::stepping_circle()).unwrap();
    let s = MarchSettings { hit_epsilon: 1e-3, max_distance: 6.0, max_steps: 64, ..Default::default() };
    let t = trace(&field, &Ray2::new(o.origin.unwrap(), o.dir.unwrap()), &s).unwrap();
    let samples = all(&doc, "sample");
    assert_eq!(samples.len(), t.steps());
    for (n, s) in samples.iter().zip(&t.samples) {
        assert!((num(n, "data-d") - s.distance).abs() < 1e-4);
        assert!((num(n, "data-t") - s.t).abs() < 1e-4);
    }
    // each step is the previous distance (L = 1)
    for n in &samples[..samples.len() - 1] {
        assert!((num(n, "data-step") - num(n, "data-d")).abs() < 1e-4);
    }
    // ring radii are the field values, all at one scale
    let rings = all(&doc, "ring");
    assert!(rings.len() >= 4, "{} rings", rings.len());
    let scale = num(&rings[0], "r") / num(&rings[0], "data-d");
    for r in &rings {
        let d = num(r, "data-d");
        assert!(samples.iter().any(|s| (num(s, "data-d") - d).abs() < 1e-5), "a ring without a sample");
        assert!((num(r, "r") - d * scale).abs() < 0.02, "ring r = {} for d = {d}", num(r, "r"));
    }
    assert_eq!(all(&doc, "ray").len(), 1);
    assert!(has_class(&all(&doc, "ray")[0], "hit"));
    assert_eq!(all(&doc, "end").len(), 1);
    assert_eq!(all(&doc, "origin").len(), 1);
    assert_eq!(all(&doc, "direction").len(), 1);
    assert!(!all(&doc, "touch").is_empty() && !all(&doc, "radius").is_empty());
    let want = format!("hit in {} steps", t.steps());
    assert!(texts(&doc).iter().any(|s| s.contains(&want)), "no {want:?}");
    // ring colour: the article's orange
    assert!(rings.iter().all(|r| r.attribute("stroke") == Some(palette::RING)));
}

#[test]
fn stepping_shows_a_miss() {
    let o = FigureOptions { dir: Some(Vec2::new(-1.0, 0.2)), max_distance: Some(3.0), ..stepping_opts() };
    let doc_s = svg_of(FigureKind::Stepping, &o);
    let doc = Document::parse(&doc_s).unwrap();
    let ray = &all(&doc, "ray")[0];
    assert!(has_class(ray, "miss-max-distance"));
    assert!(texts(&doc).iter().any(|t| t.contains("missed (max distance)")));
}

#[test]
fn stepping_from_inside_a_shape_says_so_not_that_it_hit() {
    // (the default scene's right circle, centre (0.8, 0), radius 0.9)
    let o = FigureOptions { origin: Some(Vec2::new(0.8, 0.0)), ..stepping_opts() };
    let doc_s = svg_of(FigureKind::Stepping, &o);
    let doc = Document::parse(&doc_s).unwrap();
    let t = texts(&doc);
    assert!(t.iter().any(|t| t.contains("Sphere tracing one ray: it starts inside the shape")), "{t:?}");
    assert!(!t.iter().any(|t| t.contains("hit in") || t.contains("landed inside")), "{t:?}");
}

#[test]
fn scene_has_a_fan_coloured_by_stop_reason() {
    let o = FigureOptions { rays: Some(7), max_steps: Some(20), ..Default::default() };
    let svg = svg_of(FigureKind::Scene, &o);
    let doc = Document::parse(&svg).unwrap();
    common(&doc, FigureKind::Scene);
    let rays = all(&doc, "ray");
    assert_eq!(rays.len(), 7);
    for r in &rays {
        let path = r.children().find(|n| has_class(n, "path")).expect("a ray path");
        let want = if has_class(r, "hit") {
            palette::HIT
        } else if has_class(r, "miss-max-distance") {
            palette::MISS_DISTANCE
        } else {
            assert!(has_class(r, "miss-max-steps"));
            palette::MISS_STEPS
        };
        assert_eq!(path.attribute("stroke"), Some(want));
        let steps: usize = r.attribute("data-steps").unwrap().parse().unwrap();
        assert_eq!(r.descendants().filter(|n| has_class(n, "sample")).count(), steps);
    }
    assert!(rays.iter().any(|r| has_class(r, "hit")));
    // the key names all three stop reasons
    let key = texts(&doc).join(" ");
    for word in ["hit (", "max distance (", "max steps ("] {
        assert!(key.contains(word), "key lacks {word:?}");
    }
    // the shared first ring is drawn once, and rings touch the nearest shape
    let rings = all(&doc, "ring");
    let firsts = rings.iter().filter(|r| (num(r, "r") - num(&rings[0], "r")).abs() < 1e-3).count();
    assert_eq!(firsts, 1);
    assert!(all(&doc, "touch").len() >= rings.len() / 2);
}

#[test]
fn the_scene_steps_by_the_minimum_of_its_primitives() {
    // the article's rule: the nearest shape decides every step
    let prims = [
        circle(0.42).translate(Vec3::new(-0.7, 0.75, 0.0)),
        circle(0.5).translate(Vec3::new(0.55, -0.2, 0.0)),
        circle(0.45).translate(Vec3::new(1.7, 0.95, 0.0)),
        scenes::ground(),
    ];
    let parts: Vec<Field2> = prims.iter().map(|p| Field2::new(p).unwrap()).collect();
    let field = Field2::new(&scenes::circles_and_ground()).unwrap();
    let s = MarchSettings { max_distance: 6.5, max_steps: 64, ..Default::default() };
    for ray in sdfray_figures::fan(Vec2::new(-2.4, 0.2), Vec2::from_angle((-5f32).to_radians()), 9, 60.0) {
        let t = trace(&field, &ray, &s).unwrap();
        for smp in &t.samples {
            let nearest = parts.iter().map(|f| f.value(smp.point)).fold(f32::INFINITY, f32::min);
            assert!((smp.radius - nearest.max(0.0)).abs() < 1e-5);
        }
    }
}

#[test]
fn normal_shows_four_probes_their_values_and_the_normal() {
    let svg = svg_of(FigureKind::Normal, &FigureOptions::default());
    let doc = Document::parse(&svg).unwrap();
    common(&doc, FigureKind::Normal);
    let probes = all(&doc, "probe");
    assert_eq!(probes.len(), 4);
    let field = Field2::new(&scenes::unit_circle()).unwrap();
    let p = project_to_surface(&field, Vec2::from_angle(50f32.to_radians()), 1e-3);
    let pr = probe(&field, p, 0.12).unwrap();
    let text = texts(&doc).join("\n");
    for (which, axis, color, s, name) in [
        ("left", "probe-x", palette::PROBE_X, pr.left, "d(p−εx)"),
        ("right", "probe-x", palette::PROBE_X, pr.right, "d(p+εx)"),
        ("below", "probe-y", palette::PROBE_Y, pr.below, "d(p−εy)"),
        ("above", "probe-y", palette::PROBE_Y, pr.above, "d(p+εy)"),
    ] {
        let n = probes.iter().find(|n| has_class(n, which)).unwrap_or_else(|| panic!("no {which} probe"));
        assert!(has_class(n, axis));
        assert_eq!(n.attribute("fill"), Some(color));
        assert!((num(n, "data-value") - s.value).abs() < 1e-4);
        // the value is printed
        let printed = format!("{name} = {}", signed(s.value, 3));
        assert!(text.contains(&printed), "missing {printed:?} in\n{text}");
    }
    let normal = all(&doc, "normal");
    assert_eq!(normal.len(), 1);
    assert!(normal[0].descendants().any(|n| n.attribute("stroke") == Some(palette::HIT)));
    assert_eq!(all(&doc, "point").len(), 1);
    assert!(text.contains(&format!(
        "n = ({}, {})",
        sdfray_figures::svg::num(pr.normal.x),
        sdfray_figures::svg::num(pr.normal.y)
    )));
}

#[test]
fn normal_draws_no_normal_where_the_gradient_vanishes() {
    // the unit circle's centre: the four probes read alike, so there is no direction
    let o = FigureOptions { scene: Some(circle(1.0)), point: Some(Vec2::ZERO), ..Default::default() };
    let svg = svg_of(FigureKind::Normal, &o);
    let doc = Document::parse(&svg).unwrap();
    assert!(all(&doc, "normal").is_empty(), "a normal arrow was drawn");
    assert!(all(&doc, "tangent").is_empty(), "a tangent was drawn");
    assert_eq!(all(&doc, "probe").len(), 4);
    let text: String = doc.descendants().filter_map(|n| n.text()).collect();
    assert!(text.contains("∇d = 0, so there is no normal here"), "{text}");
    assert!(text.contains(&format!("off the surface: d(p) = {}", signed(-1.0, 3))), "{text}");
    // where two boxes' faces meet inside their union the field is 0 and falls
    // on both sides: the point is moved onto that seam, and the rounding of its
    // two equal probes is no normal either
    let boxes = box2(Vec2::new(1.0, 0.5)) | box2(Vec2::new(1.0, 0.5)).translate(Vec3::Y);
    let o = FigureOptions { scene: Some(boxes), point: Some(Vec2::new(0.3, 0.45)), ..Default::default() };
    let doc_svg = svg_of(FigureKind::Normal, &o);
    let doc = Document::parse(&doc_svg).unwrap();
    assert!(all(&doc, "normal").is_empty(), "a normal arrow was drawn at the seam");
    let text: String = doc.descendants().filter_map(|n| n.text()).collect();
    assert!(text.contains("but ∇d = 0, a seam where shapes meet, not a boundary"), "{text}");
}

#[test]
fn field_is_a_heatmap_with_iso_lines_and_a_bold_zero_contour() {
    let svg = svg_of(FigureKind::Field, &FigureOptions::default());
    let doc = Document::parse(&svg).unwrap();
    common(&doc, FigureKind::Field);
    assert!(all(&doc, "band").len() >= 8, "colour bands");
    assert_eq!(all(&doc, "iso").len(), 1);
    let surface = &all(&doc, "surface")[0];
    assert!(num(surface, "stroke-width") > num(&all(&doc, "iso")[0], "stroke-width"));
    assert!(all(&doc, "ray").is_empty());
}

#[test]
fn fixed_vs_sphere_shows_the_jump_through_the_wall() {
    let svg = svg_of(FigureKind::FixedVsSphere, &FigureOptions::default());
    let doc = Document::parse(&svg).unwrap();
    common(&doc, FigureKind::FixedVsSphere);
    let rays = all(&doc, "ray");
    assert_eq!(rays.len(), 2);
    // fixed samples are squares, sphere samples dots
    assert!(rays[0].descendants().filter(|n| has_class(n, "sample")).all(|n| n.has_tag_name("rect")));
    assert!(rays[1].descendants().filter(|n| has_class(n, "sample")).all(|n| n.has_tag_name("circle")));
    let fixed_steps: Vec<f32> =
        rays[0].descendants().filter(|n| has_class(n, "sample")).map(|n| num(&n, "data-step")).collect();
    assert!(fixed_steps[..fixed_steps.len() - 1].iter().all(|s| (s - 0.4).abs() < 1e-5));
    assert_eq!(all(&doc, "skipped").len(), 1, "fixed steps jump over the wall once");
    let text = texts(&doc).join("\n");
    assert!(text.contains("Fixed steps of 0.4") && text.contains("Sphere tracing: hit in"));
    assert!(text.contains("stepping over 1 surface"));
}

#[test]
fn overshoot_shows_the_uncorrected_ray_landing_inside() {
    let svg = svg_of(FigureKind::Overshoot, &FigureOptions::default());
    let doc = Document::parse(&svg).unwrap();
    common(&doc, FigureKind::Overshoot);
    let rays = all(&doc, "ray");
    assert_eq!(rays.len(), 2);
    let end = |r: &Node| r.descendants().find(|n| has_class(n, "end")).unwrap().attribute("fill").map(str::to_string);
    assert_eq!(end(&rays[0]).as_deref(), Some(palette::WARN), "a hit only after landing inside");
    assert_eq!(end(&rays[1]).as_deref(), Some(palette::HIT));
    assert_eq!(all(&doc, "entry").len(), 1, "the true surface entry is marked");
    // the corrected steps are d/L: L = 2.5
    let samples: Vec<Node> = rays[1].descendants().filter(|n| has_class(n, "sample")).collect();
    for n in &samples[..samples.len() - 1] {
        assert!((num(n, "data-step") - num(n, "data-d") / 2.5).abs() < 1e-4);
    }
    let text = texts(&doc).join("\n");
    assert!(text.contains("Ignoring L = 2.5") && text.contains("1/L correction"));
}

#[test]
fn figures_are_deterministic() {
    for kind in FigureKind::ALL {
        assert_eq!(svg_of(kind, &FigureOptions::default()), svg_of(kind, &FigureOptions::default()), "{}", kind.name());
    }
}

#[test]
fn every_figure_takes_any_2d_scene_and_size() {
    let custom = Sdf::union_all([
        box2(Vec2::new(0.6, 0.3)).rotate_z(20.0).translate(Vec3::new(0.5, 0.2, 0.0)),
        circle(0.4).translate(Vec3::new(-0.8, -0.4, 0.0)),
    ]);
    for kind in FigureKind::ALL {
        let o = FigureOptions {
            scene: Some(custom.clone()),
            size: Some((640, 420)),
            origin: Some(Vec2::new(-2.0, 0.8)),
            dir: Some(Vec2::new(1.0, -0.3)),
            point: Some(Vec2::new(0.9, 0.9)),
            ..Default::default()
        };
        let svg = svg_of(kind, &o);
        let doc = Document::parse(&svg).unwrap();
        assert_eq!(doc.root_element().attribute("viewBox"), Some("0 0 640 420"));
        common(&doc, kind);
    }
    // the view can be set too
    let o = FigureOptions { view: Some(Rect::new(Vec2::splat(-1.0), Vec2::splat(1.0))), ..Default::default() };
    let zoomed = svg_of(FigureKind::Field, &o);
    common(&Document::parse(&zoomed).unwrap(), FigureKind::Field);
    assert_ne!(zoomed, svg_of(FigureKind::Field, &FigureOptions::default()), "the view changes the picture");
}

#[test]
fn a_centred_view_spans_its_height_at_any_aspect() {
    // the first ring (d = 2) has radius 2 in world units: its radius in pixels
    // gives the scale, and the plot's frame spans the view's height, 8, at it
    for size in [(640, 1000), (900, 520)] {
        let o = FigureOptions {
            scene: Some(circle(1.0)),
            origin: Some(Vec2::new(-3.0, 0.0)),
            dir: Some(Vec2::X),
            size: Some(size),
            centred_view: Some((Vec2::ZERO, 8.0)),
            ..Default::default()
        };
        let svg = svg_of(FigureKind::Stepping, &o);
        let doc = Document::parse(&svg).unwrap();
        let find = |class: &str| doc.descendants().find(|n| n.attribute("class") == Some(class)).unwrap();
        let f = |n: Node, a: &str| n.attribute(a).unwrap().parse::<f32>().unwrap();
        let (ring, frame) = (find("ring"), find("frame"));
        assert_eq!(ring.attribute("data-d"), Some("2"));
        let shown = f(frame, "height") / (f(ring, "r") / 2.0);
        assert!((shown - 8.0).abs() < 0.05, "{size:?}: the view shows {shown} high, not 8");
    }
}

#[test]
fn the_notes_say_rings_touch_only_where_they_do() {
    // a smooth union is a bound: its rings stop short, and no touch is marked
    let blend = circle(0.6).smooth_union(&circle(0.6).translate(Vec3::new(0.9, 0.0, 0.0)), 0.3);
    let svg = svg_of(FigureKind::Scene, &FigureOptions { scene: Some(blend), ..Default::default() });
    let doc = Document::parse(&svg).unwrap();
    assert!(all(&doc, "touch").is_empty());
    let text: String = doc.descendants().filter_map(|n| n.text()).collect();
    assert!(text.contains("each ring stays clear of the shapes (the field is a bound here"), "{text}");
    assert!(!text.contains("touches"), "{text}");
    // exact circles: they touch, and say so
    let svg = svg_of(FigureKind::Scene, &FigureOptions { scene: Some(circle(0.6)), ..Default::default() });
    let doc = Document::parse(&svg).unwrap();
    assert!(!all(&doc, "touch").is_empty());
    let text: String = doc.descendants().filter_map(|n| n.text()).collect();
    assert!(text.contains("each ring touches the nearest shape (white dot)"), "{text}");
}

#[test]
fn a_view_fitted_to_shapes_beside_a_ground_line_holds_them() {
    // the ground has no end along x, so the union's bounds have none: the view
    // fits the circle and the ground's height, not the default view without them
    let scene = circle(1.0).translate(Vec3::new(5.0, 5.0, 0.0)) | sdfray_field::half_plane(Vec2::Y, 0.0);
    let svg = svg_of(FigureKind::Field, &FigureOptions { scene: Some(scene), ..Default::default() });
    let doc = Document::parse(&svg).unwrap();
    let d: String = all(&doc, "surface").iter().filter_map(|n| n.attribute("d")).collect();
    // (two lines: the ground's two points across the view, and the circle's many)
    let lines: Vec<usize> = d.split('M').skip(1).map(|l| l.matches('L').count() + 1).collect();
    assert!(lines.len() == 2 && lines.contains(&2) && lines.iter().any(|&n| n > 20), "{d}");
}

#[test]
fn a_view_fitted_to_shapes_out_of_reach_is_named_as_fitted() {
    // shapes past the figures' reach, and no view: the fitted one is refused as such,
    // with its corners; a view given draws them
    let far = circle(5e5).translate(Vec3::new(9e5, 0.0, 0.0));
    let o = FigureOptions { scene: Some(far), ..Default::default() };
    match render(FigureKind::Field, &o) {
        Err(FigureError::FittedView(lo, hi)) => assert!(lo.x < 1e6 && hi.x > 1e6, "{lo} {hi}"),
        other => panic!("expected a fitted view out of reach, got {other:?}"),
    }
    let seen = FigureOptions { view: Some(Rect::new(Vec2::splat(-1e5), Vec2::splat(1e5))), ..o };
    assert!(render(FigureKind::Field, &seen).is_ok());
}

#[test]
fn bad_options_are_one_line_errors() {
    // each with the words its message must have: the option it refuses
    let bad = [
        (FigureOptions { scene: Some(sphere(1.0)), ..Default::default() }, "2D field"),
        (FigureOptions { size: Some((10, 10)), ..Default::default() }, "figure size"),
        (FigureOptions { rays: Some(0), ..Default::default() }, "rays"),
        (FigureOptions { dir: Some(Vec2::ZERO), ..Default::default() }, "dir"),
        (FigureOptions { probe_eps: Some(-1.0), ..Default::default() }, "probe"),
        (FigureOptions { max_steps: Some(0), ..Default::default() }, "max steps"),
        (FigureOptions { fixed_step: Some(0.0), ..Default::default() }, "step"),
        (FigureOptions { view: Some(Rect::new(Vec2::ZERO, Vec2::ZERO)), ..Default::default() }, "view"),
        (FigureOptions { centred_view: Some((Vec2::ZERO, -3.0)), ..Default::default() }, "view's height"),
    ];
    for (o, names) in bad {
        let e = render(FigureKind::FixedVsSphere, &o).unwrap_err().to_string();
        assert!(!e.contains('\n') && e.chars().next().unwrap().is_lowercase(), "{e:?}");
        assert!(e.contains(names), "{e:?} does not name {names:?}");
    }
    // every sample is drawn: the steps of one ray, and of a fan's rays together,
    // are bounded (a million steps took minutes and gigabytes)
    let steps = FigureOptions { max_steps: Some(400_000), ..Default::default() };
    let e = render(FigureKind::Stepping, &steps).unwrap_err().to_string();
    assert_eq!(e, "figures draw every sample: max steps must be 1 to 10000, got 400000");
    let fan = FigureOptions { rays: Some(256), max_steps: Some(1000), ..Default::default() };
    let e = render(FigureKind::Scene, &fan).unwrap_err().to_string();
    assert_eq!(e, "figures draw every sample: rays × max steps must be at most 65536, got 256 × 1000");
    assert!(render(FigureKind::Scene, &FigureOptions { rays: Some(64), max_steps: Some(1000), ..fan }).is_ok());
}

#[test]
fn kinds_have_stable_names() {
    let names: Vec<&str> = FigureKind::ALL.iter().map(|k| k.name()).collect();
    assert_eq!(names, ["stepping", "scene", "normal", "field", "fixed-vs-sphere", "overshoot"]);
    for k in FigureKind::ALL {
        assert_eq!(FigureKind::from_name(k.name()), Some(k));
        assert!(!k.about().is_empty());
    }
    assert_eq!(FigureKind::from_name("nope"), None);
}

/// A caller can stop a figure: before its traces or while its field is
/// sampled, every figure ends with `Stopped` once asked to; asked never to,
/// it is the figure `render` draws.
#[test]
fn every_figure_stops_when_its_caller_says_so() {
    use sdfray_figures::{FigureError, render_while};
    let opts = FigureOptions::default();
    for kind in FigureKind::ALL {
        for answers in [0, 1, 2] {
            let asked = std::cell::Cell::new(0);
            let r = render_while(kind, &opts, &|| {
                asked.set(asked.get() + 1);
                asked.get() <= answers
            });
            assert!(matches!(r, Err(FigureError::Stopped)), "{}: went on past {answers} yes", kind.name());
            assert_eq!(asked.get(), answers + 1, "{}", kind.name());
        }
        assert_eq!(render_while(kind, &opts, &|| true).unwrap(), render(kind, &opts).unwrap(), "{}", kind.name());
    }
}

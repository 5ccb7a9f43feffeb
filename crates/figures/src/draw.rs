//! Drawing pieces shared by the figures: the field background, the legend,
//! rings, rays, markers and arrows.
//!
//! Each piece writes plain SVG elements tagged with a `class` (`ring`, `ray`,
//! `sample`, `probe`, `legend`, …) so tests and the explorer can find them.
//! Rejected: one monolithic function per figure, which would draw the same
//! ring or legend six slightly different ways.

use crate::field2::Field2;
use crate::grid::{FieldGrid, Rect, simplify_loop};
use crate::svg::{Svg, View, field_color, fixed, num, palette, polygon_path, signed};
use crate::trace::Trace2;
use glam::Vec2;
use sdfray_field::Exactness;
use sdfray_march::Outcome;
use std::fmt::Write;

/// Pixels per background grid cell.
const CELL_PX: f32 = 3.0;

/// What the background showed: the value range and the iso-levels.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldInfo {
    /// Smallest value in view.
    pub lo: f32,
    /// Largest value in view.
    pub hi: f32,
    /// Spacing of the iso-lines.
    pub step: f32,
    /// The iso-levels drawn (multiples of `step`, 0 included when in range).
    pub levels: Vec<f32>,
}

impl FieldInfo {
    /// The colour of the band just below `level`.
    fn band_below(&self, level: f32) -> String {
        field_color(level - 0.5 * self.step, self.lo, self.hi)
    }
}

/// A "nice" spacing near `x`: 1, 2, 2.5 or 5 times a power of ten.
pub fn nice_step(x: f32) -> f32 {
    let x = x.max(1e-6);
    let p = 10f32.powf(x.log10().floor());
    let m = x / p;
    let n = if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 2.5 {
        2.5
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    };
    n * p
}

/// Points of a polyline in pixels, as path data (`M … L …`).
fn line_path(points: &[Vec2]) -> String {
    let mut d = String::new();
    for (i, p) in points.iter().enumerate() {
        let _ = write!(d, "{}{} {}", if i == 0 { "M" } else { "L" }, fixed(p.x, 1), fixed(p.y, 1));
    }
    d
}

/// A clip path for the view's pixel rectangle, named `{id}-clip`; returns the
/// `url(#…)` reference.
pub fn clip(svg: &mut Svg, view: &View, id: &str) -> String {
    let r = view.px;
    svg.open("clipPath", &[("id", format!("{id}-clip"))]);
    svg.leaf(
        "rect",
        &[("x", num(r.min.x)), ("y", num(r.min.y)), ("width", num(r.size().x)), ("height", num(r.size().y))],
    );
    svg.close("clipPath");
    format!("url(#{id}-clip)")
}

/// The field as filled colour bands, thin iso-distance lines and a bold zero
/// contour, clipped to the view. Returns the range and levels for the legend
/// (`None`: `go_on` said stop while the field was sampled).
pub fn field_background(
    svg: &mut Svg,
    view: &View,
    field: &Field2,
    id: &str,
    go_on: &dyn Fn() -> bool,
) -> Option<FieldInfo> {
    // sample the field on a grid of about CELL_PX pixels per cell
    let px = view.px.size();
    let (nx, ny) = ((px.x / CELL_PX).ceil() as usize + 1, (px.y / CELL_PX).ceil() as usize + 1);
    let grid = FieldGrid::sample_while(field, view.world, nx, ny, go_on)?;
    let (lo, hi) = grid.range();
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (0.0, 1.0) };
    // iso-levels: multiples of a nice step, about 16 over the range
    let step = nice_step((hi - lo) / 16.0);
    let levels: Vec<f32> = ((lo / step).ceil() as i64..=(hi / step).floor() as i64).map(|k| k as f32 * step).collect();
    let info = FieldInfo { lo, hi, step, levels };
    let to_px = |ring: &[Vec2]| ring.iter().map(|&p| view.p(p)).collect::<Vec<_>>();
    let url = clip(svg, view, id);
    svg.open("g", &[("id", format!("{id}-field")), ("class", "field".into()), ("clip-path", url)]);
    // bands: paint everything with the top band, then {f ≤ c} from the top level down
    let r = view.px;
    let top = info.levels.last().map_or(hi, |&c| c + 0.5 * step);
    svg.leaf(
        "rect",
        &[
            ("class", "band".into()),
            ("x", num(r.min.x)),
            ("y", num(r.min.y)),
            ("width", num(r.size().x)),
            ("height", num(r.size().y)),
            ("fill", field_color(top, lo, hi)),
        ],
    );
    for &c in info.levels.iter().rev() {
        let d: String =
            grid.contour(c).iter().map(|l| polygon_path(&simplify_loop(&to_px(l), 0.3))).collect::<Vec<_>>().join("");
        if !d.is_empty() {
            svg.leaf(
                "path",
                &[("class", "band".into()), ("d", d), ("fill", info.band_below(c)), ("fill-rule", "evenodd".into())],
            );
        }
    }
    // iso-distance lines, then the surface itself
    let lines = |c: f32| -> String {
        grid.iso_lines(c).iter().map(|l| line_path(&simplify_open(&to_px(l), 0.3))).collect::<Vec<_>>().join("")
    };
    let iso: String = info.levels.iter().filter(|&&c| c != 0.0).map(|&c| lines(c)).collect();
    if !iso.is_empty() {
        svg.leaf(
            "path",
            &[
                ("class", "iso".into()),
                ("d", iso),
                ("fill", "none".into()),
                ("stroke", "#33415c".into()),
                ("stroke-opacity", "0.25".into()),
                ("stroke-width", "0.8".into()),
            ],
        );
    }
    let zero = lines(0.0);
    if !zero.is_empty() {
        svg.leaf(
            "path",
            &[
                ("class", "surface".into()),
                ("d", zero),
                ("fill", "none".into()),
                ("stroke", palette::SURFACE.into()),
                ("stroke-width", "2".into()),
                ("stroke-linejoin", "round".into()),
            ],
        );
    }
    svg.close("g");
    Some(info)
}

/// Douglas–Peucker on an open polyline (a closed one repeats its first point).
fn simplify_open(line: &[Vec2], tol: f32) -> Vec<Vec2> {
    if line.len() < 3 {
        return line.to_vec();
    }
    if line.first() == line.last() {
        let mut s = simplify_loop(&line[..line.len() - 1], tol);
        s.push(s[0]);
        return s;
    }
    let mut keep = vec![false; line.len()];
    keep[0] = true;
    keep[line.len() - 1] = true;
    crate::grid::refine(|i| line[i], &mut keep, vec![(0, line.len() - 1)], tol);
    (0..line.len()).filter(|&i| keep[i]).map(|i| line[i]).collect()
}

/// The thin frame around a view.
pub fn frame(svg: &mut Svg, view: &View) {
    let r = view.px;
    svg.leaf(
        "rect",
        &[
            ("class", "frame".into()),
            ("x", num(r.min.x)),
            ("y", num(r.min.y)),
            ("width", num(r.size().x)),
            ("height", num(r.size().y)),
            ("fill", "none".into()),
            ("stroke", palette::MUTED.into()),
            ("stroke-width", "1".into()),
        ],
    );
}

/// The SDF colour scale: the title, then a bar from the deepest inside value
/// to the farthest outside one with the zero (the surface) marked. The inside
/// part takes a fixed 35% of the bar so its labels never collide, whatever
/// the range. `at` is the legend's top-left corner.
pub fn legend(svg: &mut Svg, at: Vec2, width: f32, info: &FieldInfo) {
    let (lo, hi) = (info.lo.min(0.0), info.hi.max(0.0));
    let title_w = 70.0;
    let (x0, w) = (at.x + title_w, (width - title_w).max(40.0));
    let split = if lo < 0.0 && hi > 0.0 {
        0.35
    } else if lo < 0.0 {
        1.0
    } else {
        0.0
    };
    let x = |v: f32| {
        if v < 0.0 { x0 + (v - lo) / (-lo) * split * w } else { x0 + split * w + v / hi.max(1e-6) * (1.0 - split) * w }
    };
    let (top, h) = (at.y + 14.0, 10.0);
    svg.open("g", &[("class", "legend".into())]);
    svg.text(
        Vec2::new(at.x, top + 9.0),
        &[("font-size", "11".into()), ("fill", palette::INK.into()), ("font-weight", "bold".into())],
        "SDF value",
    );
    // the bar: one rect per band between consecutive levels
    let mut edges = vec![lo];
    edges.extend(info.levels.iter().copied().filter(|&c| c > lo && c < hi));
    if lo < 0.0 && hi > 0.0 && !edges.contains(&0.0) {
        edges.push(0.0);
        edges.sort_by(f32::total_cmp);
    }
    edges.push(hi);
    for e in edges.windows(2) {
        svg.leaf(
            "rect",
            &[
                ("x", num(x(e[0]))),
                ("y", num(top)),
                ("width", num(x(e[1]) - x(e[0]) + 0.3)),
                ("height", num(h)),
                ("fill", field_color(0.5 * (e[0] + e[1]), info.lo, info.hi)),
            ],
        );
    }
    svg.leaf(
        "rect",
        &[
            ("x", num(x0)),
            ("y", num(top)),
            ("width", num(w)),
            ("height", num(h)),
            ("fill", "none".into()),
            ("stroke", palette::MUTED.into()),
            ("stroke-width", "0.8".into()),
        ],
    );
    let small = |svg: &mut Svg, at: Vec2, text: &str, anchor: &str, color: &str| {
        svg.text(at, &[("font-size", "10.5".into()), ("fill", color.into()), ("text-anchor", anchor.into())], text);
    };
    // the words above the bar, the values below it (two decimals, or as many
    // as a value under a hundredth needs: a tiny shape's inside is not 0.00)
    let value = |v: f32| {
        if v.abs() >= 0.01 {
            signed(v, 2)
        } else {
            format!("{}{}", if v < 0.0 { "−" } else { "+" }, crate::svg::pretty(v.abs()))
        }
    };
    if lo < 0.0 {
        small(svg, Vec2::new(x(0.5 * lo), top - 4.0), "inside", "middle", palette::MUTED);
        small(svg, Vec2::new(x0, top + h + 13.0), &value(lo), "start", palette::INK);
    }
    if hi > 0.0 {
        small(svg, Vec2::new(x(0.5 * hi), top - 4.0), "outside", "middle", palette::MUTED);
        small(svg, Vec2::new(x0 + w, top + h + 13.0), &value(hi), "end", palette::INK);
    }
    svg.leaf(
        "line",
        &[
            ("x1", num(x(0.0))),
            ("y1", num(top - 2.0)),
            ("x2", num(x(0.0))),
            ("y2", num(top + h + 2.0)),
            ("stroke", palette::SURFACE.into()),
            ("stroke-width", "2".into()),
        ],
    );
    let anchor = if split == 0.0 {
        "start"
    } else if split == 1.0 {
        "end"
    } else {
        "middle"
    };
    small(svg, Vec2::new(x(0.0), top + h + 13.0), "0 surface", anchor, palette::INK);
    svg.close("g");
}

/// A text label with a white halo, readable over the field.
pub fn label(svg: &mut Svg, at: Vec2, text: &str, size: f32, color: &str, anchor: &str) {
    svg.text(
        at,
        &[
            ("font-size", num(size)),
            ("fill", color.into()),
            ("text-anchor", anchor.into()),
            ("stroke", "#ffffff".into()),
            ("stroke-width", "3".into()),
            ("stroke-linejoin", "round".into()),
            ("paint-order", "stroke".into()),
        ],
        text,
    );
}

/// An arrow from `a` to `b` (pixels) with a filled head.
pub fn arrow(svg: &mut Svg, a: Vec2, b: Vec2, color: &str, width: f32, class: &str) {
    let d = (b - a).normalize_or_zero();
    let n = d.perp();
    let head = 6.0 + 2.5 * width;
    let base = b - d * head;
    svg.open("g", &[("class", class.into())]);
    svg.leaf(
        "line",
        &[
            ("x1", num(a.x)),
            ("y1", num(a.y)),
            ("x2", num(base.x + d.x)),
            ("y2", num(base.y + d.y)),
            ("stroke", color.into()),
            ("stroke-width", num(width)),
            ("stroke-linecap", "round".into()),
        ],
    );
    arrow_head(svg, b, d, head, color, n);
    svg.close("g");
}

fn arrow_head(svg: &mut Svg, tip: Vec2, d: Vec2, len: f32, color: &str, n: Vec2) {
    let base = tip - d * len;
    let (l, r) = (base + n * len * 0.42, base - n * len * 0.42);
    svg.leaf(
        "path",
        &[
            ("d", format!("M{} {}L{} {}L{} {}Z", num(tip.x), num(tip.y), num(l.x), num(l.y), num(r.x), num(r.y))),
            ("fill", color.into()),
        ],
    );
}

/// How to draw one trace.
#[derive(Clone, Copy, Debug)]
pub struct TraceStyle {
    /// The ray's colour.
    pub color: &'static str,
    /// Ring stroke opacity (0: no rings).
    pub ring_opacity: f32,
    /// Tint the inside of each ring.
    pub ring_fill: bool,
    /// Label the samples p₀, p₁, ….
    pub labels: bool,
    /// Draw the radius from each sample to the nearest surface point.
    pub radii: bool,
    /// Mark where each ring touches the nearest surface.
    pub touch: bool,
    /// Square sample markers (fixed steps) instead of dots.
    pub squares: bool,
}

/// The colour of a stop reason.
pub fn outcome_color(o: Outcome) -> &'static str {
    match o {
        Outcome::Hit => palette::HIT,
        Outcome::MissMaxDistance => palette::MISS_DISTANCE,
        Outcome::MissMaxSteps => palette::MISS_STEPS,
    }
}

/// Whether rings of a march with bound `lipschitz` touch the surface: only
/// where the field outside is the distance itself and the steps are not
/// divided (a blend's or a stretch's field is a bound, its rings stop short).
pub(crate) fn rings_touch(field: &Field2, lipschitz: f32) -> bool {
    field.sdf().exactness() >= Exactness::ExactOutside && lipschitz == 1.0
}

/// The safe rings of a trace (orange circles of radius `d/L` about each
/// sample), with optional radii to, and marks at, the nearest surface point.
/// Rings already in `seen` (rays of a fan share their first) are drawn once.
pub fn rings(
    svg: &mut Svg,
    view: &View,
    field: &Field2,
    trace: &Trace2,
    style: &TraceStyle,
    seen: &mut Vec<(Vec2, f32)>,
) {
    if style.ring_opacity <= 0.0 {
        return;
    }
    let exact = rings_touch(field, trace.lipschitz);
    let touches =
        if exact && (style.radii || style.touch) { crate::trace::touch_points(field, trace) } else { Vec::new() };
    svg.open("g", &[("class", "rings".into())]);
    for (i, s) in trace.samples.iter().enumerate() {
        let r = view.len(s.radius);
        if r < 0.5 {
            continue;
        }
        let c = view.p(s.point);
        if seen.iter().any(|&(q, qr)| q.distance(c) < 0.5 && (qr - r).abs() < 0.5) {
            continue;
        }
        seen.push((c, r));
        let fill = if style.ring_fill { num(0.09 * style.ring_opacity) } else { "0".into() };
        svg.leaf(
            "circle",
            &[
                ("class", "ring".into()),
                ("data-d", fixed(s.distance, 5)),
                ("cx", num(c.x)),
                ("cy", num(c.y)),
                ("r", num(r)),
                ("fill", palette::RING.into()),
                ("fill-opacity", fill),
                ("stroke", palette::RING.into()),
                ("stroke-opacity", num(style.ring_opacity)),
                ("stroke-width", if style.ring_fill { "1.6".into() } else { "1.2".into() }),
            ],
        );
        let Some(q) = touches.get(i).copied().flatten() else { continue };
        let q = view.p(q);
        if style.radii {
            svg.leaf(
                "line",
                &[
                    ("class", "radius".into()),
                    ("x1", num(c.x)),
                    ("y1", num(c.y)),
                    ("x2", num(q.x)),
                    ("y2", num(q.y)),
                    ("stroke", palette::RING.into()),
                    ("stroke-width", "1".into()),
                    ("stroke-dasharray", "3 2".into()),
                ],
            );
        }
        if style.touch {
            svg.leaf(
                "circle",
                &[
                    ("class", "touch".into()),
                    ("cx", num(q.x)),
                    ("cy", num(q.y)),
                    ("r", "2.2".into()),
                    ("fill", "#ffffff".into()),
                    ("stroke", palette::RING.into()),
                    ("stroke-width", "1.4".into()),
                ],
            );
        }
    }
    svg.close("g");
}

/// The ray of a trace: the marched path, its samples, and the end marker
/// (a dot for a hit, an arrowhead past the maximum distance, a cross when out
/// of steps).
pub fn ray(svg: &mut Svg, view: &View, trace: &Trace2, style: &TraceStyle) {
    let o = view.p(trace.ray.origin);
    let end = view.p(trace.end());
    svg.open("g", &[("class", format!("ray {}", trace.outcome.name())), ("data-steps", trace.steps().to_string())]);
    svg.leaf(
        "line",
        &[
            ("class", "path".into()),
            ("x1", num(o.x)),
            ("y1", num(o.y)),
            ("x2", num(end.x)),
            ("y2", num(end.y)),
            ("stroke", style.color.into()),
            ("stroke-width", "1.8".into()),
            ("stroke-linecap", "round".into()),
        ],
    );
    // the samples, labelled where there is room
    let mut last_label: Option<Vec2> = None;
    let side = {
        let d = view.p(trace.ray.at(1.0)) - o;
        let n = d.normalize_or_zero().perp();
        // put labels above the ray on screen
        if n.y > 0.0 { -n } else { n }
    };
    for (i, s) in trace.samples.iter().enumerate() {
        let c = view.p(s.point);
        // the sample's numbers, for tests and tooltips: t, d(p), the step taken
        let data = || -> [(&str, String); 3] {
            [("data-t", fixed(s.t, 5)), ("data-d", fixed(s.distance, 5)), ("data-step", fixed(s.step, 5))]
        };
        if style.squares {
            let mut a = vec![("class", "sample".into())];
            a.extend(data());
            a.extend([
                ("x", num(c.x - 2.8)),
                ("y", num(c.y - 2.8)),
                ("width", "5.6".into()),
                ("height", "5.6".into()),
                ("fill", style.color.into()),
                ("stroke", "#ffffff".into()),
                ("stroke-width", "0.8".into()),
            ]);
            svg.leaf("rect", &a);
        } else {
            let mut a = vec![("class", "sample".into())];
            a.extend(data());
            a.extend([
                ("cx", num(c.x)),
                ("cy", num(c.y)),
                ("r", "2.8".into()),
                ("fill", palette::INK.into()),
                ("stroke", "#ffffff".into()),
                ("stroke-width", "0.8".into()),
            ]);
            svg.leaf("circle", &a);
        }
        if style.labels && last_label.is_none_or(|l| l.distance(c) > 22.0) {
            label(svg, c + side * 12.0 + Vec2::new(0.0, 4.0), &subscript_label(i), 11.0, palette::INK, "middle");
            last_label = Some(c);
        }
    }
    // the end marker
    let dir = (view.p(trace.ray.at(1.0)) - o).normalize_or_zero();
    match trace.outcome {
        Outcome::Hit => svg.leaf(
            "circle",
            &[
                ("class", "end hit".into()),
                ("cx", num(end.x)),
                ("cy", num(end.y)),
                ("r", "5".into()),
                // a hit found only after landing inside is drawn as a warning
                ("fill", if trace.ended_inside() { palette::WARN } else { palette::HIT }.into()),
                ("stroke", "#ffffff".into()),
                ("stroke-width", "1.5".into()),
            ],
        ),
        Outcome::MissMaxDistance => {
            svg.open("g", &[("class", "end miss-max-distance".into())]);
            arrow_head(svg, end + dir * 2.0, dir, 11.0, style.color, dir.perp());
            svg.close("g");
        }
        Outcome::MissMaxSteps => {
            let k = 4.5;
            svg.leaf(
                "path",
                &[
                    ("class", "end miss-max-steps".into()),
                    (
                        "d",
                        format!(
                            "M{} {}L{} {}M{} {}L{} {}",
                            num(end.x - k),
                            num(end.y - k),
                            num(end.x + k),
                            num(end.y + k),
                            num(end.x - k),
                            num(end.y + k),
                            num(end.x + k),
                            num(end.y - k)
                        ),
                    ),
                    ("stroke", palette::MISS_STEPS.into()),
                    ("stroke-width", "2.4".into()),
                    ("stroke-linecap", "round".into()),
                ],
            );
        }
    }
    svg.close("g");
}

/// `p₀`, `p₁`, …, `p₁₂`.
pub fn subscript_label(i: usize) -> String {
    const SUB: [char; 10] = ['₀', '₁', '₂', '₃', '₄', '₅', '₆', '₇', '₈', '₉'];
    let digits: String = i.to_string().chars().map(|c| SUB[c.to_digit(10).unwrap_or(0) as usize]).collect();
    format!("p{digits}")
}

/// The ray's origin: a dot, and an arrow along the direction.
pub fn origin(svg: &mut Svg, view: &View, origin: Vec2, dirs: &[Vec2]) {
    let o = view.p(origin);
    for d in dirs {
        let tip = o + (view.p(origin + *d) - o).normalize_or_zero() * 30.0;
        arrow(svg, o, tip, palette::INK, 2.4, "direction");
    }
    svg.leaf(
        "circle",
        &[
            ("class", "origin".into()),
            ("cx", num(o.x)),
            ("cy", num(o.y)),
            ("r", "4".into()),
            ("fill", palette::INK.into()),
            ("stroke", "#ffffff".into()),
            ("stroke-width", "1.2".into()),
        ],
    );
}

/// A cross-out mark where a step jumped over a surface.
pub fn skipped_mark(svg: &mut Svg, view: &View, p: Vec2, text: &str) {
    let c = view.p(p);
    svg.open("g", &[("class", "skipped".into())]);
    svg.leaf(
        "circle",
        &[
            ("cx", num(c.x)),
            ("cy", num(c.y)),
            ("r", "6".into()),
            ("fill", "none".into()),
            ("stroke", palette::WARN.into()),
            ("stroke-width", "2".into()),
        ],
    );
    label(svg, c + Vec2::new(0.0, -11.0), text, 11.0, palette::WARN, "middle");
    svg.close("g");
}

/// A small open circle where a ray truly entered a shape.
pub fn entry_mark(svg: &mut Svg, view: &View, p: Vec2) {
    let c = view.p(p);
    svg.leaf(
        "circle",
        &[
            ("class", "entry".into()),
            ("cx", num(c.x)),
            ("cy", num(c.y)),
            ("r", "4".into()),
            ("fill", "#ffffff".into()),
            ("stroke", palette::SURFACE.into()),
            ("stroke-width", "1.6".into()),
        ],
    );
    label(svg, c + Vec2::new(-8.0, -6.0), "surface", 11.0, palette::SURFACE, "end");
}

/// A panel heading: bold text at the top-left of a pixel rectangle.
pub fn heading(svg: &mut Svg, at: Vec2, width: f32, text: &str) {
    // (smaller where it would run past its panel: a bold sans letter is about
    // 0.58 of the font size wide; never below 8 px)
    let wide = 0.58 * 13.5 * text.chars().count() as f32;
    let size = if wide > width { (13.5 * width / wide).max(8.0) } else { 13.5 };
    svg.text(
        at,
        &[
            ("class", "heading".into()),
            ("font-size", fixed(size, 1)),
            ("font-weight", "bold".into()),
            ("fill", palette::INK.into()),
        ],
        text,
    );
}

/// A line of small print.
pub fn note(svg: &mut Svg, at: Vec2, text: &str, anchor: &str) {
    svg.text(
        at,
        &[
            ("class", "note".into()),
            ("font-size", "11".into()),
            ("fill", palette::MUTED.into()),
            ("text-anchor", anchor.into()),
        ],
        text,
    );
}

/// A pixel rectangle from its top-left corner and size.
pub fn px_rect(x: f32, y: f32, w: f32, h: f32) -> Rect {
    Rect { min: Vec2::new(x, y), max: Vec2::new(x + w, y + h) }
}

//! A small SVG writer, the world-to-pixel [`View`], and the figures' palette.
//!
//! The figures are a few hundred plain elements, so a string builder with
//! escaping and fixed-precision numbers is all that is needed: the output is
//! deterministic byte for byte (the docs test regenerates the committed SVGs
//! and compares), has a `viewBox`, and uses presentation attributes rather
//! than CSS so every renderer (browsers, resvg, editors) draws the same thing.
//! Rejected: an SVG crate (a dependency for what is string formatting, and
//! less control over the exact bytes).

use crate::grid::Rect;
use glam::Vec2;
use std::fmt::Write;

/// The palette: one place for every colour, so all figures agree.
pub mod palette {
    /// The safe rings (the article's orange).
    pub const RING: &str = "#f0851d";
    /// Rays, sample points and text.
    pub const INK: &str = "#1f2933";
    /// Secondary text and guides.
    pub const MUTED: &str = "#52606d";
    /// The zero contour: the surface.
    pub const SURFACE: &str = "#111111";
    /// A ray that hit, and the normal arrow.
    pub const HIT: &str = "#2b8a3e";
    /// A ray that left the maximum distance.
    pub const MISS_DISTANCE: &str = "#1c7ed6";
    /// A ray that ran out of steps.
    pub const MISS_STEPS: &str = "#c2255c";
    /// The left/right probes.
    pub const PROBE_X: &str = "#e03131";
    /// The below/above probes.
    pub const PROBE_Y: &str = "#8a3ffc";
    /// Fixed-step samples.
    pub const FIXED: &str = "#1864ab";
    /// A surface that a step jumped over.
    pub const WARN: &str = "#e03131";
    /// Field colours: just outside the surface, far outside, just inside, deep inside.
    pub const OUT_NEAR: [u8; 3] = [0xfd, 0xf8, 0xec];
    /// Far outside.
    pub const OUT_FAR: [u8; 3] = [0x93, 0xa8, 0xbb];
    /// Just inside.
    pub const IN_NEAR: [u8; 3] = [0x9e, 0xc5, 0xe6];
    /// Deep inside.
    pub const IN_FAR: [u8; 3] = [0x2f, 0x5f, 0x8f];
}

/// The colour of field value `v` on a scale from `lo` (deepest inside) to `hi`
/// (farthest outside): blues inside, light warm grey to cool grey outside.
pub fn field_color(v: f32, lo: f32, hi: f32) -> String {
    let lerp = |a: [u8; 3], b: [u8; 3], t: f32| {
        let t = t.clamp(0.0, 1.0);
        let c = |i: usize| (a[i] as f32 + (b[i] as f32 - a[i] as f32) * t).round() as u8;
        format!("#{:02x}{:02x}{:02x}", c(0), c(1), c(2))
    };
    if v < 0.0 {
        lerp(palette::IN_NEAR, palette::IN_FAR, v / lo.min(-1e-6))
    } else {
        lerp(palette::OUT_NEAR, palette::OUT_FAR, v / hi.max(1e-6))
    }
}

/// A number with at most two decimals, trailing zeros dropped (`1.5`, `-0.25`, `3`).
pub fn num(v: f32) -> String {
    fixed(v, 2)
}

/// A setting for display: four significant digits at most, trailing zeros
/// dropped (`0.001`, `6.5`, `0.12`, `4`).
pub fn pretty(v: f32) -> String {
    if v == 0.0 || !v.is_finite() {
        return fixed(v, 0);
    }
    // (past what six decimals show, or a million, in exponent form: `1e-7`,
    // `2.5e30`, not `0` or 31 digits)
    if !(1e-4..1e6).contains(&v.abs()) {
        let s = format!("{v:.2e}");
        let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exp}");
    }
    let decimals = (3 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    fixed(v, decimals)
}

/// A number with at most `decimals` decimals (at most 12: past that an `f32`
/// has only rounding to show), trailing zeros dropped.
pub fn fixed(v: f32, decimals: usize) -> String {
    let decimals = decimals.min(12);
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" { "0".into() } else { s }
}

/// A field value for a label: always signed, `decimals` places (`+0.42`,
/// `−0.16`; at most 12).
pub fn signed(v: f32, decimals: usize) -> String {
    let decimals = decimals.min(12);
    let s = format!("{:+.decimals$}", v);
    let zero = format!("{:.decimals$}", 0.0);
    if s.trim_start_matches(['+', '-']) == zero { zero } else { s.replacen('-', "−", 1) }
}

/// Escape text for XML content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// Maps plane coordinates (y up) to figure pixels (y down), with one uniform scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The part of the plane shown (widened to the pixel rectangle's aspect).
    pub world: Rect,
    /// The pixel rectangle it is drawn in (`min` is the top-left corner).
    pub px: Rect,
    /// Pixels per plane unit.
    pub scale: f32,
}

impl View {
    /// Show `world` (grown to the aspect of `px`) in the pixel rectangle `px`.
    pub fn new(world: Rect, px: Rect) -> View {
        let s = px.size();
        let world = world.fit_aspect(s.x / s.y);
        View { world, px, scale: s.x / world.size().x }
    }

    /// A plane point in pixels.
    pub fn p(&self, w: Vec2) -> Vec2 {
        Vec2::new(
            self.px.min.x + (w.x - self.world.min.x) * self.scale,
            self.px.max.y - (w.y - self.world.min.y) * self.scale,
        )
    }

    /// A plane length in pixels.
    pub fn len(&self, l: f32) -> f32 {
        l * self.scale
    }
}

/// An SVG document being written.
pub struct Svg {
    out: String,
    depth: usize,
}

/// Attributes: name and value (escaped when written).
pub type Attrs<'a> = &'a [(&'a str, String)];

impl Svg {
    /// A document of `width × height` pixels with a `viewBox`, a title and a description.
    pub fn new(width: u32, height: u32, title: &str, desc: &str) -> Svg {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {width} {height}\" \
             font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" font-size=\"12\">"
        );
        let mut svg = Svg { out, depth: 1 };
        svg.text_el("title", &[], title);
        svg.text_el("desc", &[], desc);
        svg.leaf(
            "rect",
            &[
                ("class", "background".into()),
                ("width", "100%".into()),
                ("height", "100%".into()),
                ("fill", "#ffffff".into()),
            ],
        );
        svg
    }

    fn indent(&mut self) {
        for _ in 0..self.depth {
            self.out.push(' ');
        }
    }

    fn tag(&mut self, tag: &str, attrs: Attrs<'_>) {
        self.indent();
        self.out.push('<');
        self.out.push_str(tag);
        for (k, v) in attrs {
            let _ = write!(self.out, " {k}=\"{}\"", escape(v));
        }
    }

    /// Open `<tag …>`; close it with [`Svg::close`].
    pub fn open(&mut self, tag: &str, attrs: Attrs<'_>) {
        self.tag(tag, attrs);
        self.out.push_str(">\n");
        self.depth += 1;
    }

    /// Close the innermost open element.
    pub fn close(&mut self, tag: &str) {
        self.depth -= 1;
        self.indent();
        let _ = writeln!(self.out, "</{tag}>");
    }

    /// An empty element `<tag … />`.
    pub fn leaf(&mut self, tag: &str, attrs: Attrs<'_>) {
        self.tag(tag, attrs);
        self.out.push_str("/>\n");
    }

    /// An element holding text, `<tag …>text</tag>`.
    pub fn text_el(&mut self, tag: &str, attrs: Attrs<'_>, text: &str) {
        self.tag(tag, attrs);
        let _ = writeln!(self.out, ">{}</{tag}>", escape(text));
    }

    /// A `<text>` at pixel `at`, with extra attributes.
    pub fn text(&mut self, at: Vec2, attrs: Attrs<'_>, text: &str) {
        let mut all: Vec<(&str, String)> = vec![("x", num(at.x)), ("y", num(at.y))];
        all.extend(attrs.iter().cloned());
        self.text_el("text", &all, text);
    }

    /// The finished document.
    pub fn finish(mut self) -> String {
        self.depth = 0;
        self.out.push_str("</svg>\n");
        self.out
    }
}

/// Path data for a closed polygon in pixels (`M x y L … Z`, one decimal).
pub fn polygon_path(points: &[Vec2]) -> String {
    let mut d = String::new();
    for (i, p) in points.iter().enumerate() {
        let _ = write!(d, "{}{} {}", if i == 0 { "M" } else { "L" }, fixed(p.x, 1), fixed(p.y, 1));
    }
    d.push('Z');
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_stable() {
        assert_eq!(num(1.5), "1.5");
        assert_eq!(num(3.0), "3");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(-0.256), "-0.26");
        assert_eq!(pretty(0.001), "0.001");
        assert_eq!(pretty(6.5), "6.5");
        assert_eq!(pretty(2.5000002), "2.5");
        assert_eq!(pretty(0.0), "0");
        assert_eq!(pretty(1e-7), "1e-7");
        assert_eq!(pretty(1e30), "1e30");
        assert_eq!(pretty(-2.5e-5), "-2.5e-5");
        assert_eq!(pretty(123456.0), "123456");
        assert_eq!(signed(0.0812, 3), "+0.081");
        assert_eq!(signed(-0.16, 2), "−0.16");
        assert_eq!(signed(-0.0001, 3), "0.000");
        // (a precision past what an f32 shows is cut, not a string of 2 GB)
        assert_eq!(fixed(1.25, 1 << 31), "1.25");
        assert_eq!(signed(0.5, usize::MAX), "+0.500000000000");
    }

    #[test]
    fn text_is_escaped() {
        assert_eq!(escape("d < ε & \"x\" > 0"), "d &lt; ε &amp; &quot;x&quot; &gt; 0");
    }

    #[test]
    fn the_view_keeps_one_scale_and_flips_y() {
        let world = Rect::new(Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0));
        let px = Rect::new(Vec2::new(10.0, 20.0), Vec2::new(410.0, 220.0));
        let v = View::new(world, px);
        assert_eq!(v.scale, 100.0);
        assert_eq!(v.p(Vec2::new(0.0, 0.0)), Vec2::new(210.0, 120.0));
        assert_eq!(v.p(Vec2::new(0.0, 1.0)), Vec2::new(210.0, 20.0), "y up becomes y down");
        assert_eq!(v.len(0.5), 50.0);
    }

    #[test]
    fn the_field_colours_run_blue_inside_and_grey_outside() {
        assert_eq!(field_color(0.0, -1.0, 2.0), "#fdf8ec");
        assert_eq!(field_color(2.0, -1.0, 2.0), "#93a8bb");
        assert_eq!(field_color(-1.0, -1.0, 2.0), "#2f5f8f");
        assert_eq!(field_color(-1e-4, -1.0, 2.0), "#9ec5e6");
    }
}

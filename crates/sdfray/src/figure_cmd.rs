//! `sdfray figure`: the article's 2D figures as SVG (and PNG through resvg).
//!
//! The flags map one to one onto [`FigureOptions`]; a flag left out keeps the
//! article's default for that figure. Shapes given with `--circle`, `--box` and
//! `--ground` replace the built-in scene, as a scene file does (`--scene-file`:
//! one more source of an `Sdf`). Rasterizing lives here, not in the
//! figures library, so that only the binary depends on resvg and only the
//! binary does IO. Rejected: shelling out to an external rasterizer, which
//! the user may not have installed.

use crate::output::{check_output, write_all_atomic};
use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, ValueEnum};
use glam::{Vec2, Vec3};
use sdfray_field::{Sdf, box2, circle, half_plane, readable};
use sdfray_figures::{FigureError, FigureKind, FigureOptions, Rect, render};
use std::path::PathBuf;

/// The figures (as in the article, plus three that explain its claims).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FigureName {
    /// One ray sphere-traced towards a circle, with each sample's safe ring.
    Stepping,
    /// A fan of rays through circles and a ground line, coloured by stop reason.
    Scene,
    /// The four gradient probes around a surface point and the normal.
    Normal,
    /// Any 2D scene as a heatmap with iso-distance lines and the zero contour.
    Field,
    /// The same ray with fixed steps and with sphere tracing.
    FixedVsSphere,
    /// A field with L > 1 traced without and with the 1/L correction.
    Overshoot,
}

impl FigureName {
    fn kind(self) -> FigureKind {
        match self {
            FigureName::Stepping => FigureKind::Stepping,
            FigureName::Scene => FigureKind::Scene,
            FigureName::Normal => FigureKind::Normal,
            FigureName::Field => FigureKind::Field,
            FigureName::FixedVsSphere => FigureKind::FixedVsSphere,
            FigureName::Overshoot => FigureKind::Overshoot,
        }
    }
}

/// `sdfray figure`.
#[derive(Args, Debug)]
pub struct FigureArgs {
    /// Which figure to draw.
    #[arg(value_enum)]
    pub kind: FigureName,
    /// Output SVG file [default: KIND.svg, as `stepping.svg`].
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Also write a PNG beside the SVG (same name, .png), rasterized by resvg.
    #[arg(long)]
    pub png: bool,
    /// Image size as WIDTHxHEIGHT, from 640x400 to 4096x4096 [default: the figure's, 720x520 or 720x760].
    #[arg(long, value_name = "WxH", allow_hyphen_values = true)]
    pub size: Option<String>,
    /// A circle of radius R at (X, Y); repeat for more. Shapes replace the built-in scene.
    #[arg(long, value_name = "X,Y,R", allow_hyphen_values = true, value_parser = floats::<3>)]
    pub circle: Vec<[f32; 3]>,
    /// A box with half extents (W, H) centred at (X, Y); repeat for more.
    #[arg(long = "box", value_name = "X,Y,W,H", allow_hyphen_values = true, value_parser = floats::<4>)]
    pub boxes: Vec<[f32; 4]>,
    /// A ground line at height Y (inside below it).
    #[arg(long, value_name = "Y", allow_hyphen_values = true)]
    pub ground: Option<f32>,
    /// Stretch the scene by (SX, SY): a non-uniform scale (Lipschitz bound max/min) on top of any the scene has.
    #[arg(long, value_name = "SX,SY", allow_hyphen_values = true, value_parser = floats::<2>)]
    pub stretch: Option<[f32; 2]>,
    /// The ray origin (the figures that trace rays: all but `normal` and `field`).
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = floats::<2>)]
    pub origin: Option<[f32; 2]>,
    /// The ray direction (the centre of the fan for `scene`; all but `normal` and `field`).
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = floats::<2>, conflicts_with = "angle")]
    pub dir: Option<[f32; 2]>,
    /// The ray direction as an angle in degrees, counter-clockwise from +x (as --dir).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true, value_parser = crate::cli::finite_f64)]
    pub angle: Option<f64>,
    /// Number of rays in the fan (`scene`).
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = crate::cli::count::<u32>)]
    pub rays: Option<u32>,
    /// Spread of the fan in degrees (`scene`).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub spread: Option<f32>,
    /// Hit threshold: a hit when the safe distance falls below E (as --origin) [default: 0.001].
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    pub epsilon: Option<f32>,
    /// Step limit: a miss after N steps (as --origin) [default: 64].
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = crate::cli::count::<u32>)]
    pub max_steps: Option<u32>,
    /// Range limit: a miss after travelling D (as --origin).
    #[arg(long, value_name = "D", allow_negative_numbers = true)]
    pub max_distance: Option<f32>,
    /// Step length of the fixed-step marcher (`fixed-vs-sphere`) [default: 0.4].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub fixed_step: Option<f32>,
    /// Offset ε of the gradient probes (`normal`) [default: 0.12].
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    pub probe_eps: Option<f32>,
    /// The probed point (`normal`), moved onto the nearest surface.
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true, value_parser = floats::<2>)]
    pub point: Option<[f32; 2]>,
    /// The part of the plane shown [default: the figure's, or fitted to the shapes given].
    #[arg(long, value_name = "X0,Y0,X1,Y1", allow_hyphen_values = true, value_parser = floats::<4>)]
    pub view: Option<[f32; 4]>,
    /// Draw the 2D scene of a scene file (.rhai) instead of the built-in one.
    #[arg(long, value_name = "FILE")]
    pub scene_file: Option<std::path::PathBuf>,
    /// Raise a limit of the scene file's script: NAME=N (see `sdfray check --help`).
    #[arg(long = "limit", value_name = "NAME=N")]
    pub limit: Vec<String>,
}

/// Parse `N` comma-separated numbers.
fn floats<const N: usize>(s: &str) -> Result<[f32; N], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let err = || format!("expected {N} comma-separated numbers, got {s:?}");
    if parts.len() != N {
        return Err(err());
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = crate::cli::finite(p).map_err(|e| format!("{e}, in {s:?}"))?;
    }
    Ok(out)
}

/// The scene from the shape flags, if any were given.
fn scene_from_flags(a: &FigureArgs) -> Option<Sdf> {
    let at = |s: Sdf, x: f32, y: f32| s.translate(Vec3::new(x, y, 0.0));
    let mut shapes: Vec<Sdf> = a.circle.iter().map(|&[x, y, r]| at(circle(r), x, y)).collect();
    shapes.extend(a.boxes.iter().map(|&[x, y, w, h]| at(box2(Vec2::new(w, h)), x, y)));
    shapes.extend(a.ground.map(|y| half_plane(Vec2::Y, -y)));
    (!shapes.is_empty()).then(|| Sdf::union_all(shapes))
}

/// The shape flags' numbers, checked by the rules the field checks its shapes
/// by (sizes) and the figures draw by (places, within their coordinates), so
/// that a bad one is named by its flag (not as the `half_plane` or `translate`
/// it becomes).
fn check_shape_flags(a: &FigureArgs) -> Result<()> {
    use sdfray_field::{MAX_PARAM, MIN_SIZE, readable as r};
    use sdfray_figures::MAX_COORD;
    let coord = |v: f32| v.is_finite() && v.abs() <= MAX_COORD;
    let size = |v: f32| (MIN_SIZE..=MAX_PARAM).contains(&v);
    let places = format!("within ±{}", r(MAX_COORD));
    let sizes = format!("from {} to {}", r(MIN_SIZE), r(MAX_PARAM));
    for &[x, y, radius] in &a.circle {
        if !(coord(x) && coord(y) && size(radius)) {
            bail!("--circle X,Y,R needs X and Y {places} and R {sizes}, got {},{},{}", r(x), r(y), r(radius));
        }
    }
    for &[x, y, w, h] in &a.boxes {
        if !(coord(x) && coord(y) && size(w) && size(h)) {
            bail!("--box X,Y,W,H needs X and Y {places} and W and H {sizes}, got {},{},{},{}", r(x), r(y), r(w), r(h));
        }
    }
    if let Some(y) = a.ground.filter(|y| !coord(*y)) {
        bail!("--ground must be a finite height {places}, got {}", r(y));
    }
    if let Some([sx, sy]) = a.stretch.filter(|[sx, sy]| !(size(*sx) && size(*sy))) {
        bail!("--stretch factors must be {sizes}, got {},{}", r(sx), r(sy));
    }
    Ok(())
}

/// The library's options from the flags; the files a scene file's script read
/// go to `inputs` (never overwritten).
pub fn options(a: &FigureArgs, inputs: &mut Vec<std::path::PathBuf>) -> Result<FigureOptions> {
    let kind = a.kind.kind();
    check_shape_flags(a)?;
    let mut scene = scene_from_flags(a);
    // a 2D scene file: its field, and its view unless --view says otherwise
    let mut file_view = None;
    if a.scene_file.is_none() && !a.limit.is_empty() {
        bail!("--limit needs --scene-file (it bounds the script)");
    }
    if let Some(path) = &a.scene_file {
        if scene.is_some() {
            bail!("give --scene-file or shape flags (--circle, --box, --ground), not both");
        }
        let loaded = crate::scene_cmd::load(path, &a.limit, inputs)?;
        // (a shape no view can fit is the script's error, at its place, as for
        // `render` and `check`; a --view given decides for itself)
        if a.view.is_none()
            && let sdfray_scene::Content::Figure(f) = &loaded.content
            && let Some(why) = f.fit_problem()
        {
            return Err(loaded.error_at_end(why).into());
        }
        let sdfray_scene::Content::Figure(fig) = loaded.content else {
            bail!("{}: this script builds a 3D scene; a figure needs a 2D shape", path.display());
        };
        file_view = fig.view.map(|v| (v.center, v.height));
        scene = Some(fig.field);
    }
    if let Some([sx, sy]) = a.stretch {
        let base = scene.take().unwrap_or_else(|| kind.default_scene());
        let stretched = base.scale_xyz(Vec3::new(sx, sy, 1.0));
        // (the scene's own stretch and this one together: their bound)
        if stretched.check().is_err() {
            bail!(
                "--stretch {},{} makes the field's Lipschitz bound over {} (the larger factor over the smaller, times the scene's own {}, must stay within it)",
                readable(sx),
                readable(sy),
                readable(sdfray_field::MAX_LIPSCHITZ),
                readable(base.lipschitz())
            );
        }
        scene = Some(stretched);
    }
    // (the figure's own rule on its size, in the library)
    let size = a.size.as_deref().map(crate::cli::parse_dims).transpose()?;
    if let Some([x0, y0, x1, y1]) = a.view
        && !(x1 > x0 && y1 > y0)
    {
        bail!("--view must be X0,Y0,X1,Y1 with X1 above X0 and Y1 above Y0, got {x0},{y0},{x1},{y1}");
    }
    let v2 = |p: [f32; 2]| Vec2::new(p[0], p[1]);
    let dir = match (a.dir, a.angle) {
        (Some(d), _) => Some(v2(d)),
        // (whole turns taken off first, in f64: the angle as given, at any size)
        (None, Some(deg)) => Some(Vec2::from_angle((deg % 360.0).to_radians() as f32)),
        (None, None) => None,
    };
    Ok(FigureOptions {
        scene,
        view: a.view.map(|[x0, y0, x1, y1]| Rect::new(Vec2::new(x0, y0), Vec2::new(x1, y1))),
        centred_view: file_view,
        size,
        origin: a.origin.map(v2),
        dir,
        rays: a.rays,
        spread: a.spread,
        hit_epsilon: a.epsilon,
        max_steps: a.max_steps,
        max_distance: a.max_distance,
        fixed_step: a.fixed_step,
        probe_eps: a.probe_eps,
        point: a.point.map(v2),
    })
}

/// The flag whose value the figure refuses with `error`: the options are checked
/// with the flags added one at a time, in the order of `sdfray figure --help`,
/// and the first whose addition brings that very error is it (for a rule on two
/// flags, rays × max steps, the later of them; `None` where the scene fails
/// alone). Only on the way to an error: each check builds the field again.
fn at_fault(kind: FigureKind, all: &FigureOptions, error: &FigureError) -> Option<&'static str> {
    let mut o = FigureOptions { scene: all.scene.clone(), centred_view: all.centred_view, ..FigureOptions::default() };
    sdfray_figures::check(kind, &o).ok()?;
    type Add<'a> = &'a dyn Fn(&mut FigureOptions);
    let steps: [(&'static str, Add); 12] = [
        ("--size", &|o| o.size = all.size),
        ("--view", &|o| o.view = all.view),
        ("--origin", &|o| o.origin = all.origin),
        ("--dir", &|o| o.dir = all.dir),
        ("--rays", &|o| o.rays = all.rays),
        ("--spread", &|o| o.spread = all.spread),
        ("--epsilon", &|o| o.hit_epsilon = all.hit_epsilon),
        ("--max-steps", &|o| o.max_steps = all.max_steps),
        ("--max-distance", &|o| o.max_distance = all.max_distance),
        ("--fixed-step", &|o| o.fixed_step = all.fixed_step),
        ("--probe-eps", &|o| o.probe_eps = all.probe_eps),
        ("--point", &|o| o.point = all.point),
    ];
    for (flag, add) in steps {
        add(&mut o);
        if sdfray_figures::check(kind, &o).as_ref().err() == Some(error) {
            return Some(flag);
        }
    }
    None
}

/// Rasterize an SVG document to PNG bytes with resvg (system fonts for the labels).
pub fn rasterize(svg: &str) -> Result<Vec<u8>> {
    let mut opt = resvg::usvg::Options::default();
    opt.fontdb_mut().load_system_fonts();
    let tree = resvg::usvg::Tree::from_str(svg, &opt).context("cannot parse the figure's svg")?;
    let size = tree.size().to_int_size();
    let mut pixmap =
        resvg::tiny_skia::Pixmap::new(size.width(), size.height()).context("cannot allocate the png image")?;
    resvg::render(&tree, resvg::tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().context("cannot encode the png image")
}

/// The most samples a figure may draw (each is a ring and a dot in the SVG).
const MAX_FIGURE_STEPS: u32 = sdfray_figures::MAX_STEPS;

/// Run `sdfray figure`.
pub fn run(a: &FigureArgs) -> Result<()> {
    if let Some(n) = a.max_steps.filter(|n| !(1..=MAX_FIGURE_STEPS).contains(n)) {
        bail!("figures draw every sample: --max-steps must be between 1 and {MAX_FIGURE_STEPS}, got {n}");
    }
    // figures are SVG (with --png, a PNG beside it), named after the figure unless told
    let output = a.output.clone().unwrap_or_else(|| PathBuf::from(format!("{}.svg", a.kind.kind().name())));
    if crate::output::output_extension(&output, &["svg"])? != "svg" {
        bail!(
            "a figure is written as SVG: the output must end in .svg (add --png for a PNG beside it), got {}",
            output.display()
        );
    }
    let png_path = output.with_extension("png");
    // the scene file and what it imports are inputs: never written over (checked
    // again as they are written, once the script has named its imports)
    let mut inputs: Vec<std::path::PathBuf> = a.scene_file.iter().cloned().collect();
    check_output(&output, &inputs)?;
    if a.png {
        check_output(&png_path, &inputs)?;
    }
    let opts = options(a, &mut inputs)?;
    // a flag this figure does not read is an error, not silently nothing
    let unread: Vec<&str> = opts
        .unread(a.kind.kind())
        .into_iter()
        .map(|o| match o {
            "dir" if a.dir.is_none() => "--angle",
            "dir" => "--dir",
            "hit_epsilon" => "--epsilon",
            "max_steps" => "--max-steps",
            "max_distance" => "--max-distance",
            "fixed_step" => "--fixed-step",
            "probe_eps" => "--probe-eps",
            "origin" => "--origin",
            "rays" => "--rays",
            "spread" => "--spread",
            "point" => "--point",
            other => other,
        })
        .collect();
    if !unread.is_empty() {
        let verb = if unread.len() == 1 { "is" } else { "are" };
        bail!(
            "{} {verb} not read by the {} figure (see sdfray figure --help for which flags each figure reads)",
            unread.join(", "),
            a.kind.kind().name()
        );
    }
    let svg = render(a.kind.kind(), &opts).map_err(|e| match (&e, a.stretch) {
        // (the stretch may be what moved the shapes out of reach)
        (FigureError::FittedView(..), Some([sx, sy])) => anyhow!(
            "{e} (--stretch {},{} stretches the shapes, and the view fitted to them): give one with --view X0,Y0,X1,Y1",
            readable(sx),
            readable(sy)
        ),
        (FigureError::FittedView(..), None) => anyhow!("{e}: give one with --view X0,Y0,X1,Y1"),
        (FigureError::Option(_) | FigureError::Settings(_), _) => match at_fault(a.kind.kind(), &opts, &e) {
            Some(flag) => anyhow!("{}: {e}", if flag == "--dir" && a.dir.is_none() { "--angle" } else { flag }),
            None => e.into(),
        },
        _ => e.into(),
    })?;
    // rasterize first, then write both files together
    let mut files = vec![(output, svg.clone().into_bytes())];
    if a.png {
        files.push((png_path, rasterize(&svg)?));
    }
    write_all_atomic(&files, &inputs)
}

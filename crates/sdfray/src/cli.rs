//! The command-line interface: every subcommand and flag, documented for `--help`.
//!
//! Rejected: clap's builder API (the derive keeps each flag's type, default and
//! help text in one place).

use crate::figure_cmd::FigureArgs;
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Render and explore signed distance fields by sphere tracing.
#[derive(Parser, Debug)]
#[command(
    name = "sdfray",
    version,
    about,
    long_about = None,
    after_help = "With no command, sdfray renders the built-in showcase to ./showcase.png at 960x540 \
                  (the same as `sdfray render`), replacing a showcase.png already there."
)]
pub struct Cli {
    /// What to do (default: render the showcase to showcase.png).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a scene to an image (default: the built-in showcase).
    Render(Box<RenderArgs>),
    /// List the built-in standard scenes.
    Scenes,
    /// Time every standard scene with each marcher and print the ratios in one table.
    Bench(BenchArgs),
    /// Draw one of the article's 2D figures as SVG (and PNG with --png).
    Figure(FigureArgs),
    /// Validate a scene file: parse, build and check it, and print a one-line summary.
    Check(crate::scene_cmd::CheckArgs),
    /// The distance, gradient and nearest material of a scene file at a point.
    Probe(crate::scene_cmd::ProbeArgs),
    /// Serve the explorer on 127.0.0.1: the article's figures live in a browser, and a live 3D preview.
    Serve(crate::serve::ServeArgs),
}

/// The marching method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MarchKind {
    /// Sphere tracing: step by the safe distance d/L.
    Sphere,
    /// The naive fixed step (see --fixed-step).
    Fixed,
    /// Over-relaxed sphere tracing with fallback (see --relaxation).
    Relaxed,
}

/// The normal estimator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum NormalsKind {
    /// Central differences, 6 evaluations.
    Central,
    /// Forward differences, 4 evaluations.
    Forward,
    /// Tetrahedron technique, 4 evaluations (also `tetrahedron`, as scene files name it).
    #[value(alias = "tetrahedron")]
    Tetra,
}

/// What the image shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum, Default)]
pub enum ModeKind {
    /// Full shading.
    #[default]
    Shaded,
    /// Primary-ray depth.
    Depth,
    /// Surface normals as colour.
    Normals,
    /// Steps per primary ray as a heatmap, on a log scale of the step limit.
    Steps,
}

/// The camera projection.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CameraKind {
    /// A perspective camera: the scene's own, or for an orthographic scene one with the same eye and target that frames the target as its view does.
    Perspective,
    /// An orthographic camera with the same eye and target (see --view-height).
    Ortho,
}

/// On or off.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Toggle {
    /// Enabled.
    On,
    /// Disabled.
    Off,
}

/// How statistics are printed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum StatsFormat {
    /// One human-readable line on stderr.
    Text,
    /// One JSON object on stdout.
    Json,
}

/// `sdfray render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// A scene file (.rhai) to render instead of a built-in scene (see docs/scene-language.md).
    #[arg(value_name = "SCENE.rhai")]
    pub file: Option<PathBuf>,
    /// Re-render whenever the scene file (or a file it imports) changes; a broken edit keeps the last image.
    #[arg(long)]
    pub watch: bool,
    /// Set a scene script limit (to raise it, mostly): NAME=N (operations, call_levels, expr_depth, string_size, array_size, map_size, nodes, memory, seconds).
    #[arg(long = "limit", value_name = "NAME=N")]
    pub limit: Vec<String>,
    /// A built-in standard scene (see `sdfray scenes`; `blobs-N` takes any count up to 100000).
    #[arg(long, value_name = "NAME")]
    pub scene: Option<String>,
    /// Output image: .png (8-bit sRGB) or .exr (32-bit float linear) [default: SCENE.png].
    #[arg(short, long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Image size as WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", allow_hyphen_values = true, default_value = "960x540")]
    pub size: String,
    /// Samples per pixel (stratified) [default: the scene's].
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = count::<u32>)]
    pub spp: Option<u32>,
    /// Also write AOVs as OpenEXR beside the image: depth, normal, steps, material (comma-separated).
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub aov: Vec<String>,
    /// Marching method [default: the scene's, normally sphere].
    #[arg(long, value_enum)]
    pub march: Option<MarchKind>,
    /// Relaxation factor ω for --march relaxed, in [1, 2) [default: the scene's if it marches relaxed, else 1.6].
    #[arg(long, value_name = "W", allow_negative_numbers = true, value_parser = finite)]
    pub relaxation: Option<f32>,
    /// Step length for --march fixed [default: the scene's if it marches fixed, else 0.05].
    #[arg(long, value_name = "S", allow_negative_numbers = true, value_parser = finite)]
    pub fixed_step: Option<f32>,
    /// Hit threshold: a hit when the safe distance falls below E.
    #[arg(long, value_name = "E", allow_negative_numbers = true, value_parser = finite)]
    pub epsilon: Option<f32>,
    /// Step limit: a miss after N steps.
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = count::<u32>)]
    pub max_steps: Option<u32>,
    /// Range limit: a miss after travelling D.
    #[arg(long, value_name = "D", allow_negative_numbers = true, value_parser = finite)]
    pub max_distance: Option<f32>,
    /// Normal estimator.
    #[arg(long, value_enum)]
    pub normals: Option<NormalsKind>,
    /// Worker threads [default: all cores].
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = count::<usize>)]
    pub threads: Option<usize>,
    /// What the image shows; depth, normals and steps trace primary rays only.
    #[arg(long, value_enum, default_value_t = ModeKind::Shaded)]
    pub mode: ModeKind,
    /// Camera projection [default: the scene's].
    #[arg(long, value_enum)]
    pub camera: Option<CameraKind>,
    /// View height in world units of an orthographic camera (--camera ortho, or the scene's own) [default: the scene's, or for --camera ortho the perspective view's at the target].
    #[arg(long, value_name = "V", allow_negative_numbers = true, value_parser = finite)]
    pub view_height: Option<f32>,
    /// Interval culling and tape pruning of primary, shadow and reflection rays (nearly the same image, less work).
    #[arg(long, value_enum, default_value_t = Toggle::On)]
    pub prune: Toggle,
    /// Print statistics: `--stats` (text on stderr) or `--stats json` (JSON on stdout).
    #[arg(long, num_args = 0..=1, default_missing_value = "text", value_name = "text|json", value_parser = stats_format)]
    pub stats: Option<StatsFormat>,
}

/// `sdfray bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Image size per scene as WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", allow_hyphen_values = true, default_value = "256x256")]
    pub size: String,
    /// Only these scenes (comma-separated) [default: all standard scenes].
    #[arg(long, value_delimiter = ',')]
    pub scenes: Vec<String>,
    /// Repetitions per measurement (the fastest counts, after one untimed run), 1 to 1000.
    #[arg(long, default_value_t = 3, allow_negative_numbers = true, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub repeat: u32,
    /// Worker threads [default: all cores].
    #[arg(long, value_name = "N", allow_negative_numbers = true, value_parser = count::<usize>)]
    pub threads: Option<usize>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Interval culling and tape pruning in the scene table.
    #[arg(long, value_enum, default_value_t = Toggle::On)]
    pub prune: Toggle,
    /// Run the culling suite instead: blobs-N (10 to 10000 spheres) pruned and
    /// unpruned, blobs-1000 blended likewise, showcase evaluations per ray, where the showcase's shaded time
    /// goes (its effects added one at a time), shaded ÷ primary time.
    #[arg(long, conflicts_with_all = ["primary", "scenes", "prune"])]
    pub cull: bool,
    /// Run the primary-ray suite instead: `sphere` in depth mode, packets on all
    /// threads, on one thread, and one ray at a time through the point evaluator.
    #[arg(long, conflicts_with_all = ["scenes", "prune", "plot"])]
    pub primary: bool,
    /// With --cull: also write the time-against-count plot as SVG.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

/// Parse a count (a whole number), saying so plainly when it is negative (clap's
/// own message for `-1` would be "unexpected argument").
pub fn count<T: std::str::FromStr>(s: &str) -> Result<T, String> {
    let t = s.trim();
    if t.strip_prefix('-').is_some_and(|n| n.parse::<f64>().is_ok()) {
        return Err("must not be negative".into());
    }
    t.parse::<T>().map_err(|_| {
        let d = t.strip_prefix('+').unwrap_or(t);
        let digits = !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit());
        if digits { "is too large".into() } else { "must be a whole number".into() }
    })
}

/// Parse `--stats`'s optional format. The word after a bare `--stats` is taken as
/// its value, so a scene file there gets its own hint.
fn stats_format(s: &str) -> Result<StatsFormat, String> {
    match s {
        "text" => Ok(StatsFormat::Text),
        "json" => Ok(StatsFormat::Json),
        _ if s.ends_with(".rhai") || std::path::Path::new(s).exists() => {
            Err(format!("the format is text or json; for the scene {s:?}, put it before --stats or write --stats=text"))
        }
        _ => Err("the format is text or json".into()),
    }
}

/// Parse `WIDTHxHEIGHT`.
pub fn parse_size(s: &str) -> anyhow::Result<(u32, u32)> {
    let (w, h) = parse_dims(s)?;
    // (a side of 0 worded as a negative one is)
    for (v, what) in [(w, "width"), (h, "height")] {
        if v == 0 {
            anyhow::bail!("--size: the {what} must be a positive number of pixels, got 0");
        }
    }
    sdfray_render::check_size(w, h).map_err(|e| anyhow::anyhow!("--size: {e}"))?;
    Ok((w, h))
}

/// A finite number (a flag's value parser: 1e39, which reads as inf in `f32`,
/// is named as the user wrote it, not as the `inf` it would become).
pub fn finite(p: &str) -> Result<f32, String> {
    let v = p.trim().parse::<f32>().map_err(|_| format!("expected a number, got {p:?}"))?;
    match v {
        v if v.is_nan() => Err(format!("{p} is not a number")),
        v if v.is_infinite() => Err(format!("{p} is not a finite number (the largest is about 3.4e38)")),
        v => Ok(v),
    }
}

/// A finite number read to `f64`: for an angle in degrees, reduced mod 360
/// before it is rounded to `f32` (as `f32`, 36000034 reads 36000032).
pub fn finite_f64(p: &str) -> Result<f64, String> {
    let v = p.trim().parse::<f64>().map_err(|_| format!("expected a number, got {p:?}"))?;
    if v.is_finite() { Ok(v) } else { Err(format!("{p} is not a finite number")) }
}

/// `WIDTHxHEIGHT` as two numbers, with no rule on their size (the caller's).
pub fn parse_dims(s: &str) -> anyhow::Result<(u32, u32)> {
    let bad = || anyhow::anyhow!("--size must look like 640x480, got {s:?}");
    // (`--size` takes values that start with `-`, so that `-5x10` is named as a
    // negative width: a flag in its place means the size was left out)
    if s.strip_prefix('-').is_some_and(|f| f.trim_start_matches('-').starts_with(|c: char| c.is_ascii_alphabetic())) {
        anyhow::bail!("--size must look like 640x480, got the flag {s:?}: give the size right after --size")
    }
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    // a number that does not fit is named as such, not as a bad format
    let side = |v: &str, what: &str| -> anyhow::Result<u32> {
        let v = v.trim();
        let digits = v.strip_prefix('-').unwrap_or(v);
        match v.parse::<u32>() {
            Ok(n) => Ok(n),
            Err(_) if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) => Err(bad()),
            Err(_) if v.starts_with('-') => {
                anyhow::bail!("--size: the {what} must be a positive number of pixels, got {v}")
            }
            Err(_) => anyhow::bail!("--size: the {what} {v} is too large"),
        }
    };
    Ok((side(w, "width")?, side(h, "height")?))
}

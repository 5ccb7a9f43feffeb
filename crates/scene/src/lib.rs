//! # sdfray-scene
//!
//! The scene language: a [Rhai](https://rhai.rs) script builds a scene with the
//! field library's names (`sphere(1.0).translate(0, 1, 0) | plane()`), runs once,
//! and returns a scene, a shape or a 2D figure. Every diagnostic is a
//! [`SceneError`] that prints as `file:line:col: message` with the offending line
//! and a caret; scripts run sandboxed under [`Limits`], and `import` reaches only
//! `.rhai` files in the scene's folder. The `memory` limit needs a probe of the
//! memory held ([`Options::memory`]; the `sdfray` binary's counting allocator is
//! one): without one, only the size limits of single values bound memory.
//!
//! Rejected: a declarative format such as TOML or JSON (no loops, functions or
//! variables for procedural scenes), and a language of our own (a parser, an
//! interpreter and their diagnostics to write and keep, where Rhai is small and
//! sandboxes well).
//!
//! ```
//! use sdfray_scene::{load_str, Content, Options};
//! let src = r#"
//!     let ball = sphere(1).translate(0, 1, 0).material(#{ color: rgb(0.9, 0.5, 0.3) });
//!     scene(ball | plane())
//!         .camera(look_at(vec3(0, 2, -6), [0, 1, 0], 40))
//!         .light(sun([-0.5, 0.8, -0.3]).soft_shadows(16))
//! "#;
//! let loaded = load_str("demo.rhai", src, &Options::default()).unwrap();
//! let Content::Scene(scene) = &loaded.content else { panic!("a 3D scene") };
//! assert_eq!(scene.materials.len(), 1);
//!
//! let err = load_str("bad.rhai", "let s = sphere(-1.0);\ns", &Options::default()).unwrap_err();
//! assert_eq!((err.line, err.col), (1, 9));
//! assert_eq!(err.message, "sphere: r must be positive, got -1");
//! assert_eq!(err.to_string(), "bad.rhai:1:9: sphere: r must be positive, got -1\n 1 | let s = sphere(-1.0);\n   |         ^");
//! ```
//!
//! From a scene file to a PNG: load, compile once, render, encode. The crate
//! re-exports the renderer ([`render`]) and the field library ([`field`]), so
//! this one dependency is enough:
//!
//! ```
//! use sdfray_scene::render::{RenderOptions, display_rgb8, encode_png, render};
//! use sdfray_scene::{Options, load_3d};
//! # let dir = std::env::temp_dir().join(format!("sdfray-doc-{}", std::process::id()));
//! # std::fs::create_dir_all(&dir).unwrap();
//! # let path = dir.join("ball.rhai");
//! std::fs::write(&path, "scene(sphere(1.0).translate(0, 1, 0) | plane())").unwrap();
//! let scene = load_3d(&path, &Options::default()).unwrap();
//! let compiled = scene.compile().unwrap();
//! // (the closure hears of progress: tiles done, of all tiles)
//! let frame = render(&compiled, &RenderOptions::new(64, 48), &|_done, _all| {}).unwrap();
//! let png = encode_png(64, 48, &display_rgb8(&frame, &compiled.scene().settings)).unwrap();
//! std::fs::write(dir.join("ball.png"), &png).unwrap();
//! # std::fs::remove_dir_all(&dir).unwrap();
//! ```
//!
//! The library reads the scene file and its imports (read-only, confined to the
//! scene's folder) and nothing else; it never writes and never prints: `print`
//! goes to [`Options::on_print`].

mod builtins;
mod engine;
mod error;
mod limits;
mod locate;
mod materials;
mod prims;
mod resolver;
mod settings;
mod site;
mod state;
mod table;
mod values;

pub mod docs;

pub use engine::PrintFn;
pub use error::{Called, ErrorKind, SceneError, tidy};
pub use limits::{Limit, Limits, MAX_DEPTH_LIMIT, MAX_STACK_KIB, MAX_VALUE_STACK_KIB};
pub use materials::{Key, MATERIAL_KEYS};
pub use settings::{MARCH_KEYS, SETTINGS_KEYS};
pub use site::{Site, Sites};
pub use table::{Func, Group, Param, all as functions};
pub use values::{Kind, Lit, Recv, Rng};

/// The crates whose types a script builds (shapes, scenes) and their vectors, so
/// that one dependency on this crate reaches them all.
pub use sdfray_field::{self as field, glam};
pub use sdfray_render::{self as render, march};

use error::ErrCtx;
use glam::Vec2;
use rhai::Dynamic;
use sdfray_field::{Dim, Sdf};
use sdfray_render::Scene;
use state::{Folder, ScriptFn, State, lock};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use values::{FigureVal, SceneVal, describe};

/// How to run a script.
#[derive(Clone, Default)]
pub struct Options {
    /// The resource limits.
    pub limits: Limits,
    /// Where `print` and `debug` output goes (dropped when `None`).
    pub on_print: Option<PrintFn>,
    /// The bytes the calling thread holds now (allocated less freed), for the
    /// [`Limits::memory`] limit; `None`: memory is not bounded. It is called on
    /// the thread the script runs on (a thread of its own, where the probe's
    /// baseline is taken too), so a counting global allocator with a per-thread
    /// count (as the `sdfray` binary has) measures exactly what the script holds.
    pub memory: Option<MemoryProbe>,
    /// Raised, the run stops with [`ErrorKind::Cancelled`] at its next
    /// operation (the explorer's superseded renders).
    pub cancel: Option<Arc<std::sync::atomic::AtomicBool>>,
}

/// How many bytes the calling thread holds now: see [`Options::memory`].
pub type MemoryProbe = Arc<dyn Fn() -> i64 + Send + Sync>;

impl std::fmt::Debug for Options {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Options")
            .field("limits", &self.limits)
            .field("on_print", &self.on_print.is_some())
            .field("memory", &self.memory.is_some())
            .field("cancel", &self.cancel)
            .finish()
    }
}

/// The region a 2D figure shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// The centre, in world units.
    pub center: Vec2,
    /// The height shown, in world units.
    pub height: f32,
}

/// A 2D figure: a 2D field and the region to show.
#[derive(Clone, Debug)]
pub struct Figure {
    /// The field (2D).
    pub field: Sdf,
    /// The region set by `figure(..).view(..)`; `None` to fit the shape.
    pub view: Option<View>,
}

impl Figure {
    /// The region to show in an image of aspect `width / height`: the script's
    /// view, or the shape's extent with a margin ([`Sdf::finite_span`]: a
    /// ground line beside circles fits both; a 4-unit view about the origin on
    /// an axis where nothing is finite), at least as high as a view may be
    /// there (a small shape far out is drawn small, not refused).
    pub fn fit(&self, aspect: f32) -> View {
        if let Some(v) = self.view {
            return v;
        }
        let span = |k: usize| self.field.finite_span(k);
        if span(0).is_none() && span(1).is_none() {
            return View { center: Vec2::ZERO, height: 4.0 };
        }
        let (x0, x1) = span(0).unwrap_or((-2.0, 2.0));
        let (y0, y1) = span(1).unwrap_or((-2.0, 2.0));
        let (lo, hi) = (Vec2::new(x0, y0), Vec2::new(x1, y1));
        let (size, center) = (hi - lo, (lo + hi) * 0.5);
        let height = (size.y.max(size.x / aspect.max(1e-3)) * 1.25).max(1e-3);
        // (the view's reach grows with it: the height counts twice, as `showable`
        // checks; a view out of reach already is told as it is)
        if center.abs().max_element() + height > FIGURE_VIEW_REACH {
            return View { center, height };
        }
        let least = FIGURE_VIEW_MIN_HEIGHT
            .max(FIGURE_VIEW_SHARE * center.abs().max_element() / (1.0 - FIGURE_VIEW_SHARE))
            * 1.0001;
        View { center, height: height.max(least) }
    }

    /// Why the view fitted to the shape (where the script gives none) is one no
    /// figure can show, if it is: checked as `view(..)` checks a given one (the
    /// height counting twice, for a wide picture), for the renderers that fit one.
    /// (A probe needs no view, and `sdfray figure --view` gives its own.)
    pub fn fit_problem(&self) -> Option<String> {
        if self.view.is_some() {
            return None;
        }
        let v = self.fit(1.0);
        (!showable(v.center, v.height)).then(|| {
            format!(
                "the view fitted to the shape is {} high about [{}, {}], and a figure's region must lie within {:e} of 0 and be at least {} high and {:e} of how far it reaches: give one with figure(..).view(center, height)",
                sdfray_field::readable(v.height),
                sdfray_field::readable(v.center.x),
                sdfray_field::readable(v.center.y),
                FIGURE_VIEW_REACH,
                FIGURE_VIEW_MIN_HEIGHT,
                FIGURE_VIEW_SHARE,
            )
        })
    }
}

/// Whether a figure's region of height `h` about `center` is one its renderers
/// can show: within [`FIGURE_VIEW_REACH`] of 0, the height counting twice (for a
/// wide picture), and at least [`FIGURE_VIEW_MIN_HEIGHT`] high.
pub(crate) fn showable(center: Vec2, h: f32) -> bool {
    let reach = center.abs().max_element() + h;
    reach <= FIGURE_VIEW_REACH && h >= FIGURE_VIEW_MIN_HEIGHT.max(FIGURE_VIEW_SHARE * reach)
}

/// What a script built.
#[derive(Clone, Debug)]
pub enum Content {
    /// A 3D scene, ready to compile and render.
    Scene(Box<Scene>),
    /// A 2D figure.
    Figure(Figure),
}

/// A loaded script: what it built, and the files it read.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The scene or figure.
    pub content: Content,
    /// The scene file and every file it imported, in reading order (for `--watch`).
    pub files: Vec<PathBuf>,
    /// Where the script gave the parts of what it built (for warnings about them).
    pub sites: Sites,
    /// Where the script ends (its last statement), for what is wrong with the
    /// whole of what it built.
    end: SceneError,
}

impl Loaded {
    /// An error of what the script built as a whole, placed where it ends.
    pub fn error_at_end(&self, message: impl Into<String>) -> SceneError {
        SceneError { message: message.into(), ..self.end.clone() }
    }

    /// The field (3D for scenes, 2D for figures).
    pub fn field(&self) -> &Sdf {
        match &self.content {
            Content::Scene(s) => &s.field,
            Content::Figure(f) => &f.field,
        }
    }

    /// The scene, if the script built a 3D one.
    pub fn scene(&self) -> Option<&Scene> {
        match &self.content {
            Content::Scene(s) => Some(s),
            Content::Figure(_) => None,
        }
    }

    /// The figure, if the script built a 2D one.
    pub fn figure(&self) -> Option<&Figure> {
        match &self.content {
            Content::Figure(f) => Some(f),
            Content::Scene(_) => None,
        }
    }
}

/// Load a scene file with the default options.
pub fn load(path: impl AsRef<Path>) -> Result<Loaded, SceneError> {
    load_with(path, &Options::default())
}

/// Load a 2D scene file (for `sdfray figure`): an error if it builds a 3D scene.
pub fn load_2d(path: impl AsRef<Path>, opts: &Options) -> Result<Figure, SceneError> {
    let wrong = "this script builds a 3D scene; a figure needs a 2D shape";
    load_one(path.as_ref(), opts, wrong, |c| match c {
        Content::Figure(f) => Some(f),
        Content::Scene(_) => None,
    })
}

/// Load a 3D scene file (to compile and [`render`](sdfray_render::render)): an
/// error if it builds a 2D figure.
pub fn load_3d(path: impl AsRef<Path>, opts: &Options) -> Result<Scene, SceneError> {
    let wrong = "this script builds a 2D figure; a render needs a 3D scene (extrude or revolve the shape)";
    load_one(path.as_ref(), opts, wrong, |c| match c {
        Content::Scene(s) => Some(*s),
        Content::Figure(_) => None,
    })
}

/// Load a file and take one kind of content from it (`wrong`: the error otherwise).
fn load_one<T>(
    path: &Path,
    opts: &Options,
    wrong: &str,
    take: impl FnOnce(Content) -> Option<T>,
) -> Result<T, SceneError> {
    let loaded = load_with(path, opts)?;
    // (placed where the script ends, as every error of what it built as a whole is)
    let at_end = SceneError { kind: ErrorKind::Arguments, files: loaded.files.clone(), ..loaded.error_at_end(wrong) };
    take(loaded.content).ok_or(at_end)
}

/// The most bytes a scene file (or an imported one) may have.
pub const MAX_SCRIPT_BYTES: u64 = 16 * 1024 * 1024;

/// Read a script: a regular file of at most [`MAX_SCRIPT_BYTES`] (so that
/// `/dev/zero`, a named pipe or a huge file is an error, not a hang). The path
/// is checked before it is opened, because opening a pipe blocks until a writer
/// comes; and the open file again, in case the path changed in between.
pub(crate) fn read_script(path: &Path) -> std::io::Result<String> {
    use std::io::Read;
    if !std::fs::metadata(path)?.is_file() {
        return Err(std::io::Error::other("not a regular file"));
    }
    let f = std::fs::File::open(path)?;
    let meta = f.metadata()?;
    if !meta.is_file() {
        return Err(std::io::Error::other("not a regular file"));
    }
    if meta.len() > MAX_SCRIPT_BYTES {
        return Err(std::io::Error::other(format!("larger than {} MiB", MAX_SCRIPT_BYTES >> 20)));
    }
    let mut bytes = Vec::new();
    f.take(MAX_SCRIPT_BYTES + 1).read_to_end(&mut bytes)?;
    let mut text = utf8_text(bytes).map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e))?;
    if text.len() as u64 > MAX_SCRIPT_BYTES {
        return Err(std::io::Error::other(format!("larger than {} MiB", MAX_SCRIPT_BYTES >> 20)));
    }
    // a byte-order mark (some editors write one) is not part of the script
    if let Some(rest) = text.strip_prefix('\u{feff}') {
        text = rest.to_string();
    }
    // a lone carriage return (an old Mac line end, a doubled CRLF) ends a line,
    // as editors show it and as the engine counts it in a comment (outside one
    // it took it for a space: the lines it named were not the ones shown)
    if text.contains('\r') {
        let mut chars = text.chars().peekable();
        let mut plain = String::with_capacity(text.len());
        while let Some(c) = chars.next() {
            plain.push(if c == '\r' && chars.peek() != Some(&'\n') { '\n' } else { c });
        }
        text = plain;
    }
    Ok(text)
}

/// A script file's bytes as text, or why they are not UTF-8: the first bad
/// byte, with its line and column (and a hint for UTF-16).
pub fn utf8_text(bytes: Vec<u8>) -> Result<String, String> {
    String::from_utf8(bytes).map_err(|e| {
        let (bytes, valid) = (e.as_bytes(), e.utf8_error().valid_up_to());
        let before = String::from_utf8_lossy(&bytes[..valid]);
        let line = before.matches('\n').count() + 1;
        let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        let hint = match bytes {
            [0xff, 0xfe, ..] | [0xfe, 0xff, ..] => "it is UTF-16: save it as UTF-8",
            _ => "save it as UTF-8",
        };
        format!("not UTF-8 text: the byte 0x{:02x} at line {line}, column {col} ({hint})", bytes[valid])
    })
}

/// Load a scene file.
pub fn load_with(path: impl AsRef<Path>, opts: &Options) -> Result<Loaded, SceneError> {
    let path = path.as_ref();
    let text = read_script(path).map_err(|e| unreadable(path, &e))?;
    load_str_at(path, &text, opts)
}

/// Run `source` as the scene file at `path` (its text as edited, which may
/// differ from the file on disk): diagnostics name `path`, and imports
/// resolve beside it, as [`load_with`] would (the explorer's edited file).
pub fn load_str_at(path: impl AsRef<Path>, source: &str, opts: &Options) -> Result<Loaded, SceneError> {
    let path = path.as_ref();
    // (the text came with the call: the file may be gone for a moment, in a save
    // that replaces it, and only its folder must exist)
    let canonical = path
        .canonicalize()
        .or_else(|e| match (path.parent(), path.file_name()) {
            (Some(dir), Some(name)) => {
                let dir = if dir.as_os_str().is_empty() { Path::new(".") } else { dir };
                dir.canonicalize().map(|d| d.join(name))
            }
            _ => Err(e),
        })
        .map_err(|e| unreadable(path, &e))?;
    let folder = Folder {
        canonical: canonical.parent().map(Path::to_path_buf).unwrap_or_default(),
        shown: path.parent().map(Path::to_path_buf).unwrap_or_default(),
    };
    run(&path.display().to_string(), Some((path.to_path_buf(), canonical)), source, Some(folder), opts)
}

/// The error of a scene file that cannot be read.
fn unreadable(path: &Path, e: &std::io::Error) -> SceneError {
    let shown = path.display().to_string();
    let mut err = SceneError::new(&shown, ErrorKind::Io, format!("cannot read: {}", error::tidy(&e.to_string())));
    err.files = vec![path.to_path_buf()];
    err
}

/// Run a script given as a string, named `name` in diagnostics (it cannot `import`).
pub fn load_str(name: &str, source: &str, opts: &Options) -> Result<Loaded, SceneError> {
    run(name, None, source, None, opts)
}

/// Run a snippet and name the type of its value (`"shape"`, `"f32"`, …): the
/// docs test runs every example through this.
#[doc(hidden)]
pub fn run_snippet(source: &str) -> Result<String, SceneError> {
    let state = Arc::new(State::new(Limits::default(), None));
    state.add_source("snippet".into(), PathBuf::new(), source.to_string());
    let engine = engine::build(state.clone(), &Options::default());
    let ast = compile(&engine, &state, "snippet", source)?;
    let v = engine.eval_ast::<Dynamic>(&ast).map_err(|e| errors(&state, "snippet").eval(&e))?;
    Ok(engine.map_type_name(v.type_name()).to_string())
}

/// Record the functions `file` defines (`imported`: not the scene itself), for
/// the messages about calls to them.
pub(crate) fn record_fns(st: &State, ast: &rhai::AST, imported: bool, file: &str) {
    // a closure that captures variables is made as `curry(Fn(closure), captured..)`
    // and takes them as its first parameters: how many, by the closure's name
    let mut captured = std::collections::HashMap::new();
    ast.walk(&mut |path: &[rhai::ASTNode]| {
        if let Some(rhai::ASTNode::Expr(rhai::Expr::FnCall(call, _))) = path.last()
            && call.name == "curry"
            && let Some(rhai::Expr::DynamicConstant(f, _)) = call.args.first()
            && let Some(f) = f.read_lock::<rhai::FnPtr>()
        {
            captured.insert(f.fn_name().to_string(), call.args.len() - 1);
        }
        true
    });
    let mut fns = lock(&st.script_fns);
    for f in ast.iter_functions() {
        fns.push(ScriptFn {
            name: f.name.to_string(),
            captured: captured.get(f.name).copied().unwrap_or(0).min(f.params.len()),
            params: f.params.iter().map(|p| p.to_string()).collect(),
            imported,
            file: file.to_string(),
            public: f.access != rhai::FnAccess::Private,
        });
    }
}

/// The error mapper for a run (a snapshot of what the run read so far).
struct Errors {
    main: String,
    sources: Vec<(String, String)>,
    script_fns: Vec<ScriptFn>,
    limits: Limits,
    files: Vec<PathBuf>,
}

impl Errors {
    fn ctx(&self) -> ErrCtx<'_> {
        ErrCtx {
            main: &self.main,
            sources: &self.sources,
            script_fns: &self.script_fns,
            limits: &self.limits,
            files: &self.files,
        }
    }

    fn eval(&self, e: &rhai::EvalAltResult) -> SceneError {
        self.ctx().eval(e)
    }
}

fn errors(st: &State, main: &str) -> Errors {
    Errors {
        main: main.to_string(),
        sources: lock(&st.sources).clone(),
        script_fns: lock(&st.script_fns).clone(),
        limits: st.limits.clone(),
        files: lock(&st.files).clone(),
    }
}

/// How far from 0 a figure's `view(center, height)` may reach (its centre plus
/// its height), as the figure renderers allow (`sdfray_figures::MAX_COORD`).
pub const FIGURE_VIEW_REACH: f32 = 1e6;

/// The least height of a figure's view.
pub const FIGURE_VIEW_MIN_HEIGHT: f32 = 1e-4;

/// The least height of a figure's view against how far it reaches from 0, as
/// the figure renderers allow (`sdfray_figures::MIN_VIEW_SHARE`: narrower, an
/// `f32` has too few steps across it there).
pub const FIGURE_VIEW_SHARE: f32 = 4e-4;

/// The most lines a script may have, and characters a line may have: Rhai
/// counts positions in 16 bits, so past these its errors would point at the
/// wrong place (line 65 535 for every later line).
pub const MAX_LINES: usize = 65_535;

/// See [`MAX_LINES`].
pub const MAX_LINE_CHARS: usize = 65_535;

/// The most names a script may declare with `let` and `const`. Rhai's parser
/// looks each name up among all the names declared before it, so parsing takes
/// time quadratic in how many differ, before any limit counts: 60 000 took 23 s,
/// this many about 1.5 s. (The words are read wherever they stand, comments and
/// strings too: a bound this far above real scripts needs no parser. A name
/// declared again counts once: it is found at once.)
pub const MAX_DECLARATIONS: usize = 16_384;

/// Where a script first goes past [`MAX_LINES`], [`MAX_LINE_CHARS`] or
/// [`MAX_DECLARATIONS`]: its line and column, and why.
pub(crate) fn too_long(text: &str) -> Option<(usize, usize, String)> {
    let (mut declared, mut naming) = (std::collections::HashSet::new(), false);
    for (i, line) in text.lines().enumerate() {
        if i >= MAX_LINES {
            return Some((i + 1, 1, format!("a script may have at most {MAX_LINES} lines")));
        }
        for (at, word) in words(line) {
            // (the word after `let` or `const` is the name it declares)
            if naming && declared.insert(word) && declared.len() > MAX_DECLARATIONS {
                let col = line[..at].chars().count() + 1;
                let msg = format!(
                    "a script may declare at most {MAX_DECLARATIONS} names (let and const): build many shapes in a loop, into an array"
                );
                return Some((i + 1, col, msg));
            }
            naming = word == "let" || word == "const";
        }
        // (bytes first: a line is never more characters than bytes)
        if line.len() > MAX_LINE_CHARS && line.chars().count() > MAX_LINE_CHARS {
            let msg = format!("a line may have at most {MAX_LINE_CHARS} characters");
            return Some((i + 1, MAX_LINE_CHARS + 1, msg));
        }
    }
    None
}

/// The words of `line` (runs of letters, digits and `_`) with their byte offsets.
fn words(line: &str) -> impl Iterator<Item = (usize, &str)> {
    let word = |c: char| c.is_alphanumeric() || c == '_';
    line.char_indices().filter(move |&(i, c)| word(c) && !line[..i].chars().next_back().is_some_and(word)).map(
        move |(i, _)| {
            let end = line[i..].find(|c: char| !word(c)).map_or(line.len(), |n| i + n);
            (i, &line[i..end])
        },
    )
}

fn compile(engine: &rhai::Engine, st: &State, name: &str, source: &str) -> Result<rhai::AST, SceneError> {
    if let Some((line, col, message)) = too_long(source) {
        let files = lock(&st.files).clone();
        return Err(SceneError {
            line,
            col,
            source_line: None,
            files,
            ..SceneError::new(name, ErrorKind::Limit(None), message)
        });
    }
    if let Some((e, pos)) = error::open_comment(source) {
        return Err(errors(st, name).ctx().parse(name, &e, pos));
    }
    let mut ast = engine.compile(source).map_err(|e| errors(st, name).ctx().parse(name, &e.0, e.1))?;
    ast.set_source(name.to_string());
    record_fns(st, &ast, false, name);
    Ok(ast)
}

/// The stack a script runs on besides what its recursion may take
/// ([`Limits::stack_kib`], [`Limits::value_stack_kib`]): parsing, the
/// bindings, and building shapes.
const SCRIPT_STACK: u64 = 16 << 20;

/// Run a script on a thread of its own, with a stack sized for its depth limits,
/// so that they hold whatever thread the caller is on (a stack overflow aborts
/// the process, past any `catch_unwind`); limits whose recursion would not fit
/// [`limits::MAX_STACK_KIB`] are refused, and so are size limits whose deepest
/// value the system cannot reserve a stack for. Rejected: asking callers for a big stack
/// (tokio's blocking threads have 2 MiB, and the failure is an abort), and one
/// stack for every run (the deepest limits need over a hundred times the default's).
fn run(
    name: &str,
    paths: Option<(PathBuf, PathBuf)>,
    source: &str,
    folder: Option<Folder>,
    opts: &Options,
) -> Result<Loaded, SceneError> {
    opts.limits.check_depths().map_err(|m| SceneError::new(name, ErrorKind::Limit(None), m))?;
    // (a reservation of address space, not memory: only what is used is touched)
    let kib = opts.limits.stack_kib().saturating_add(opts.limits.value_stack_kib());
    let stack = usize::try_from(SCRIPT_STACK.saturating_add(kib.saturating_mul(1 << 10))).unwrap_or(usize::MAX);
    // (the thread owns what it runs, so that a parse that outlasts the limits,
    // which no operation count reaches, can be left behind: see below)
    let (tx, rx) = std::sync::mpsc::channel();
    let (owned_name, owned_source, owned_opts) = (name.to_string(), source.to_string(), opts.clone());
    let worker = std::thread::Builder::new().name("sdfray-script".into()).stack_size(stack).spawn(move || {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            run_here(&owned_name, paths, &owned_source, folder, &owned_opts)
        }));
        let _ = tx.send(r);
    });
    if let Err(e) = worker {
        return Err(SceneError::new(
            name,
            ErrorKind::Limit(None),
            format!(
                "cannot start the script's thread with a stack of {} MiB (the limits size it: array_size and map_size bound how deep a value nests, and nested values are walked recursively): {e}",
                stack >> 20
            ),
        ));
    }
    // wait for the run; the script stops itself at the `seconds` limit or the
    // cancel flag, at its next operation. Parsing counts no operations: a parse
    // still going a few seconds past the limit (or when cancelled) is left to
    // finish on its own, and the caller gets the limit's error now
    let grace = std::time::Duration::from_secs(opts.limits.seconds.max(1).saturating_add(PARSE_GRACE_SECONDS));
    let deadline = std::time::Instant::now().checked_add(grace);
    loop {
        let cancelled = opts.cancel.as_ref().is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed));
        match rx.recv_timeout(std::time::Duration::from_millis(if cancelled { 1000 } else { 50 })) {
            Ok(Ok(result)) => return result,
            Ok(Err(_)) | Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                return Err(SceneError::new(name, ErrorKind::Runtime, "internal error while running the script"));
            }
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                if cancelled {
                    return Err(SceneError::new(name, ErrorKind::Cancelled, "the script was cancelled"));
                }
                if deadline.is_some_and(|d| std::time::Instant::now() > d) {
                    return Err(SceneError::new(
                        name,
                        ErrorKind::Limit(Some(Limit::Seconds)),
                        opts.limits.exceeded(Limit::Seconds),
                    ));
                }
            }
        }
    }
}

/// How long past the `seconds` limit a run is waited for before it is left
/// behind (its own check stops it at the limit, with the place it reached,
/// unless it is still parsing).
const PARSE_GRACE_SECONDS: u64 = 5;

fn run_here(
    name: &str,
    paths: Option<(PathBuf, PathBuf)>,
    source: &str,
    folder: Option<Folder>,
    opts: &Options,
) -> Result<Loaded, SceneError> {
    let started = std::time::Instant::now();
    let state = Arc::new(fresh_state(name, &paths, source, folder.clone(), opts.limits.clone()));
    let engine = engine::build(state.clone(), opts);
    let ast = compile(&engine, &state, name, source)?;
    // the engine never panics on bad input as far as we know; if it does, a
    // diagnostic is still better than a backtrace
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| engine.eval_ast::<Dynamic>(&ast)));
    let value = match result {
        Ok(Ok(v)) => v,
        Ok(Err(e)) => {
            let first = errors(&state, name).eval(&e);
            // a limit reached inside a function (Rhai places it at the outermost
            // call): run again to find where
            let placed_at_call = locate::at_call(&first, &lock(&state.script_fns), |n| locate::native(&engine, n));
            let again = (locate::moved(&e) && placed_at_call && !locate::import_in_call(&first))
                .then(|| locate::budget(started.elapsed(), opts.limits.seconds))
                .flatten()
                .and_then(|seconds| rerun(name, &paths, source, folder, opts, seconds, &e, &first));
            return Err(again.unwrap_or(first));
        }
        Err(_) => {
            let mut e = SceneError::new(name, ErrorKind::Runtime, "internal error while running the script");
            e.files = lock(&state.files).clone();
            return Err(e);
        }
    };
    let files = lock(&state.files).clone();
    let pos = ast.statements().last().map(statement_start).unwrap_or(rhai::Position::NONE);
    let errs = errors(&state, name);
    let at_end = |message| errs.ctx().at(name, pos, ErrorKind::Arguments, message);
    let content = finish(&state, &value).map_err(at_end)?;
    let end = at_end(String::new());
    let sites = sites(&state, &errs, &value, &content, end.site());
    Ok(Loaded { content, files, sites, end })
}

/// A run's state before the script starts: its file (or its text) on the
/// sources and the import stack.
fn fresh_state(
    name: &str,
    paths: &Option<(PathBuf, PathBuf)>,
    source: &str,
    folder: Option<Folder>,
    limits: Limits,
) -> State {
    let state = State::new(limits, folder);
    match paths {
        Some((given, canonical)) => {
            state.add_source(name.to_string(), given.clone(), source.to_string());
            lock(&state.import_stack).push((canonical.clone(), name.to_string(), 1));
        }
        None => lock(&state.sources).push((name.to_string(), source.to_string())),
    }
    state
}

/// The error of a second run of a script whose first stopped with `first`
/// (a limit's error that Rhai moved out of the function it happened in), under
/// the debugger, within `seconds` and printing nothing: the same error, placed
/// where it happened, with the calls that led there (and the imports of
/// `first_error`, the first run's); `None` when this run went another way or
/// stopped outside any function.
fn rerun(
    name: &str,
    paths: &Option<(PathBuf, PathBuf)>,
    source: &str,
    folder: Option<Folder>,
    opts: &Options,
    seconds: u64,
    first: &rhai::EvalAltResult,
    first_error: &SceneError,
) -> Option<SceneError> {
    let opts = Options { limits: Limits { seconds, ..opts.limits.clone() }, on_print: None, ..opts.clone() };
    let trace = Arc::new(std::sync::Mutex::new(locate::Trace::default()));
    let mut state = fresh_state(name, paths, source, folder, opts.limits.clone());
    state.trace = Some(trace.clone());
    let state = Arc::new(state);
    let engine = engine::build(state.clone(), &opts);
    let ast = compile(&engine, &state, name, source).ok()?;
    let run =
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| locate::run_traced(engine, &ast, trace.clone())));
    let e = run.ok()?.err()?;
    let stopped = lock(&trace).stopped.take()?;
    (locate::same(&e, first) && !stopped.frames.is_empty())
        .then(|| errors(&state, name).ctx().stopped(locate::limit(&e), &stopped, first_error))
}

/// Where a statement starts: for an expression or an assignment, its leftmost
/// operand (Rhai places `a | b` and `a = b` at the operator, `a.b(..)` at the
/// method).
pub(crate) fn statement_start(s: &rhai::Stmt) -> rhai::Position {
    match s {
        rhai::Stmt::Expr(e) => expr_start(e),
        rhai::Stmt::Assignment(x) => expr_start(&x.1.lhs),
        s => s.position(),
    }
}

/// Where an expression starts: its leftmost operand (see [`statement_start`]).
pub(crate) fn expr_start(e: &rhai::Expr) -> rhai::Position {
    match e {
        rhai::Expr::FnCall(f, _) if f.op_token.is_some() && f.args.len() == 2 => expr_start(&f.args[0]),
        rhai::Expr::Dot(x, ..) | rhai::Expr::Index(x, ..) => expr_start(&x.lhs),
        rhai::Expr::And(x, ..) | rhai::Expr::Or(x, ..) | rhai::Expr::Coalesce(x, ..) => expr_start(&x[0]),
        e => e.start_position(),
    }
}

/// Where the script gave the parts of what it built (`end`: where it ends, the
/// site of a bare shape).
fn sites(st: &State, errs: &Errors, v: &Dynamic, content: &Content, end: Site) -> Sites {
    // (each file's lines split once: a scene of 40 000 tagged parts places each)
    let lines: Vec<Vec<&str>> = errs.sources.iter().map(|(_, t)| t.lines().collect()).collect();
    let site = |c: &site::CallSite| {
        let (line, col) = site::line_col(c.pos);
        // the file Rhai names, if the call's name stands there; else the one it
        // does stand in, the scene file first (Rhai names the caller's file for a
        // closure written in one file and called from a function of another)
        let named = c.file.as_deref().unwrap_or(&errs.main);
        let index = |name: &str| errs.sources.iter().position(|(n, _)| n == name);
        let stands = (index(named).into_iter().chain(index(&errs.main)).chain(0..errs.sources.len())).find(|&i| {
            line.checked_sub(1).and_then(|k| lines[i].get(k)).is_some_and(|l| site::names_at(l, col, c.name))
        });
        match stands.or(index(named)) {
            Some(i) => {
                Site { file: errs.sources[i].0.clone(), line, col, source_line: site::source_line(&lines[i], line) }
            }
            None => Site { file: named.to_string(), line, col, source_line: None },
        }
    };
    let mut out = Sites { made: Some(end), ..Sites::default() };
    if let Some(s) = v.read_lock::<SceneVal>() {
        out.made = s.sites.made.as_ref().map(site).or(out.made);
        out.march = s.sites.march.as_ref().map(site);
        out.camera = s.sites.camera.as_ref().map(site);
    }
    if let Some(f) = v.read_lock::<FigureVal>() {
        out.made = f.made.as_ref().map(site).or(out.made);
        // (a figure's view is its camera)
        out.camera = f.viewed.as_ref().map(site);
    }
    // (the default camera is the scene's: a bare shape's too)
    out.camera = out.camera.or(out.made.clone());
    // the parts of the built field that carry a tag (not those of shapes left out
    // of it), each where its `.material(..)` made it
    let made = lock(&st.tagged);
    let field = match content {
        Content::Scene(s) => &s.field,
        Content::Figure(f) => &f.field,
    };
    let steep = field.steep_part(sdfray_field::STEEP_PART).and_then(|p| lock(&st.steep).get(&p.id()).cloned());
    out.steep = steep.as_ref().map(site);
    for (tag, id) in field.tagged_parts() {
        if let (std::collections::btree_map::Entry::Vacant(e), Some(c)) = (out.tags.entry(tag), made.get(&id)) {
            e.insert(site(c));
        }
    }
    // the tags the scene gave a material that no part carries (`finish` drops them)
    if let Some(s) = v.read_lock::<SceneVal>() {
        let used: std::collections::HashSet<u32> = field.tags().into_iter().collect();
        let given = lock(&st.given);
        for (tag, _) in s.set.resolved() {
            if let (false, Some(c)) = (used.contains(&tag), given.get(&tag)) {
                out.unused.insert(tag, site(c));
            }
        }
    }
    out
}

/// Turn the script's value into a scene or figure.
fn finish(st: &State, v: &Dynamic) -> Result<Content, String> {
    let with_materials = |mut scene: Scene| {
        // the maps the scene's shapes carry (not those of values the script left
        // out of it), where the scene sets none already (sets of tags: a search of
        // the list for each of 50 000 allocated materials took minutes); and of
        // the tags `scene.material` set, those its shapes carry (a material for a
        // tag no part has shows nowhere, and counted in `check`'s summary)
        let used: std::collections::HashSet<u32> = scene.field.tags().into_iter().collect();
        scene.materials.retain(|(t, _)| used.contains(t));
        let set: std::collections::HashSet<u32> = scene.materials.iter().map(|(t, _)| *t).collect();
        for (tag, m) in &lock(&st.materials).allocated {
            if used.contains(tag) && !set.contains(tag) {
                scene.materials.push((*tag, m.clone()));
            }
        }
        scene
    };
    if let Some(s) = v.read_lock::<SceneVal>() {
        let scene = Scene { materials: s.set.resolved(), ..s.scene.clone() };
        return Ok(Content::Scene(Box::new(with_materials(scene))));
    }
    if let Some(f) = v.read_lock::<FigureVal>() {
        let view = f.view.map(|(center, height)| View { center, height });
        return Ok(Content::Figure(Figure { field: f.field.clone(), view }));
    }
    if let Some(s) = v.read_lock::<Sdf>() {
        return match s.dim() {
            Dim::D3 => Ok(Content::Scene(Box::new(with_materials(Scene::new(s.clone()))))),
            Dim::D2 => Ok(Content::Figure(Figure { field: s.clone(), view: None })),
        };
    }
    Err(format!("the script must end with a shape, a scene or a figure, got {}", describe(v)))
}

//! What the binary carries for the explorer: the page (HTML, JavaScript, CSS,
//! icon), embedded at compile time, and the starter scripts of the 3D and
//! scene panels.
//!
//! Everything is `include_str!`ed so the explorer works offline and from any
//! working directory, and a page can never be out of step with its server.
//! The page is plain modern JavaScript with no build step and no CDN.
//! Rejected: serving files from a directory at run time (a path the server
//! would read, and a page that goes missing when the binary is copied), and a
//! bundler (a second toolchain for a few hundred lines of script).

/// Longest scene script accepted (in a request or as the served file).
pub const MAX_SCRIPT: usize = 200 * 1024;

/// The page.
pub const INDEX_HTML: &str = include_str!("../../assets/index.html");
/// Its script.
pub const APP_JS: &str = include_str!("../../assets/app.js");
/// Its style sheet.
pub const STYLE_CSS: &str = include_str!("../../assets/style.css");
/// Its icon: an orange safe ring around a sample on a ray.
pub const FAVICON_SVG: &str = include_str!("../../assets/favicon.svg");

/// The standard scenes written in the scene language: starting points for
/// the 3D editor (each matches `sdfray_render::scenes::by_name`).
pub const STARTERS: [(&str, &str); 7] = [
    ("showcase", include_str!("../../assets/scenes/showcase.rhai")),
    ("sphere", include_str!("../../assets/scenes/sphere.rhai")),
    ("columns", include_str!("../../assets/scenes/columns.rhai")),
    ("twist", include_str!("../../assets/scenes/twist.rhai")),
    ("terrain", include_str!("../../assets/scenes/terrain.rhai")),
    ("fractal", include_str!("../../assets/scenes/fractal.rhai")),
    ("blobs-1000", include_str!("../../assets/scenes/blobs-1000.rhai")),
];

/// The scene panel's starting script: the article's circles and ground line.
pub const SCENE_2D: &str = include_str!("../../assets/scenes/circles-2d.rhai");

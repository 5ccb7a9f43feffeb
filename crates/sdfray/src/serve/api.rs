//! The explorer's wire format: every request and response body as a serde
//! type, the limits every request is checked against, and [`ApiError`], the
//! one-line JSON error that every failure becomes.
//!
//! Request bodies are read and parsed here ([`JsonBody`]) rather than by axum's
//! `Json` extractor, so that every rejection (a wrong content type, a body over
//! the limit, malformed JSON, an unknown field, a value out of range) answers
//! with the same `{"error": "…"}` shape and a status chosen here. Rejected:
//! axum's built-in rejections, whose bodies are plain text in several
//! wordings, and `#[serde(untagged)]` enums for the scene sources, whose only
//! error is "data did not match any variant".

use axum::body::Body;
use axum::extract::{FromRequest, Request};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use sdfray_scene::{ErrorKind, SceneError};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value, json};
use std::time::Duration;

// ---- limits -----------------------------------------------------------------------------

/// Largest request body, in bytes.
pub const MAX_BODY: usize = 256 * 1024;
/// Most shapes (circles and boxes) in a structured 2D scene.
pub const MAX_SHAPES: usize = 64;
/// Largest coordinate, radius or extent accepted in a 2D request.
pub const MAX_COORD: f32 = 1.0e4;
/// The farthest centre of a 2D script's `figure(..).view(..)`: half the range, so
/// that the view, widened to the page's aspect, stays within [`MAX_COORD`].
pub const MAX_VIEW_CENTRE: f32 = MAX_COORD / 2.0;
/// The greatest height of a 2D script's view (widened up to 4:1, it stays within
/// [`MAX_COORD`] of its centre's range).
pub const MAX_VIEW_HEIGHT: f32 = MAX_COORD / 8.0;
/// Most steps of one 2D trace.
pub const MAX_TRACE_STEPS: u32 = 1000;
/// Most rays in one trace request (the figures' fan limit).
pub const MAX_RAYS: u32 = sdfray_figures::MAX_RAYS;
/// Most samples one trace request may record: rays × max steps.
pub const MAX_TRACE_SAMPLES: u64 = 65_536;
/// Most points in one value request.
pub const MAX_VALUE_POINTS: usize = 1024;
/// Largest side of a field background, in pixels.
pub const MAX_FIELD_SIDE: u32 = 4096;
/// Most grid samples of one field background.
pub const MAX_FIELD_SAMPLES: usize = 250_000;
/// Largest side of a rendered image.
pub const MAX_RENDER_SIDE: u32 = 2048;
/// Largest side of a figure (the CLI draws them up to 4096).
pub const MAX_FIGURE_SIDE: u32 = 2048;
/// Most pixels of a rendered image (1920 × 1080).
pub const MAX_RENDER_PIXELS: u64 = 1920 * 1080;
/// Most samples per pixel of a render.
pub const MAX_RENDER_SPP: u32 = 16;
/// Renders that may run at once (a newer render on the same channel cancels the older).
pub const MAX_CONCURRENT_RENDERS: usize = 2;
/// 2D requests (traces, fields, values, probes, figures) that may run at once,
/// each until it ends or its client leaves; others wait.
pub const MAX_CONCURRENT_2D: usize = 8;
/// How long a render waits for a free slot before it is refused.
pub const RENDER_QUEUE_SECONDS: u64 = 10;
/// Longest render channel name.
pub const MAX_CHANNEL_LEN: usize = 64;
/// Longest wait of `GET /api/source?wait=…`, in seconds.
pub const LONG_POLL_SECONDS: u64 = 25;
/// Seconds a client may take to send a request's head, and a kept-alive
/// connection may sit idle before its next one; and seconds a body may take to
/// arrive once its head has. Past them the connection is closed (a body cut
/// off gets a 408 first).
pub const IDLE_SECONDS: u64 = 30;
/// The most tape instructions each compiled-scene cache holds, all its
/// entries together (2D and 3D: about 300 to 450 MB).
pub const CACHE_INSTRUCTIONS: usize = 2_000_000;
/// The bytes of a response each connection keeps in the kernel's send buffer
/// (which Linux doubles): see `listen` in the serve module.
pub const SEND_BUFFER: u32 = 128 * 1024;
/// Connections served at once: past them the next waits in the listener's
/// backlog (costing the server no file or memory) until one closes.
pub const MAX_CONNECTIONS: usize = 256;

// ---- errors -----------------------------------------------------------------------------

/// A failed request: a status and a one-line reason, sent as
/// `{"error": "…", …}` with optional extra fields (a scene error's line and column).
#[derive(Debug)]
pub struct ApiError {
    /// The HTTP status.
    pub status: StatusCode,
    /// The reason, one line.
    pub message: String,
    /// Extra fields of the body.
    pub extra: Map<String, Value>,
}

impl ApiError {
    /// An error with a status and a reason (newlines folded into spaces).
    pub fn new(status: StatusCode, message: impl Into<String>) -> ApiError {
        let message: String = message.into();
        let one_line =
            message.split(['\n', '\r']).map(str::trim).filter(|s| !s.is_empty()).collect::<Vec<_>>().join(" ");
        ApiError { status, message: one_line, extra: Map::new() }
    }

    /// 400: the request is not what the API accepts (syntax, types, unknown fields).
    pub fn bad(message: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::BAD_REQUEST, message)
    }

    /// 422: well-formed, but a value is out of range or the scene fails.
    pub fn invalid(message: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, message)
    }

    /// 422 for a script over [`super::assets::MAX_SCRIPT`] bytes (every endpoint
    /// that runs one checks it first).
    pub fn check_script(script: &str) -> Result<(), ApiError> {
        let max = super::assets::MAX_SCRIPT;
        if script.len() > max {
            return Err(ApiError::invalid(format!("the script is over the limit of {max} bytes")));
        }
        Ok(())
    }

    /// 422 for a scene script that fails, with its place.
    pub fn scene(e: &SceneError) -> ApiError {
        let mut err = ApiError::invalid(if e.line > 0 {
            format!("{}: {}", e.location(), e.message)
        } else {
            format!("{}: {}", e.file, e.message)
        });
        err.extra.insert("file".into(), json!(e.file));
        err.extra.insert("line".into(), json!(e.line));
        err.extra.insert("col".into(), json!(e.col));
        err.extra.insert("message".into(), json!(e.message));
        let kind = match e.kind {
            ErrorKind::Io => "io",
            ErrorKind::Syntax => "syntax",
            ErrorKind::Unknown => "unknown",
            ErrorKind::Arguments => "arguments",
            ErrorKind::Value => "value",
            ErrorKind::Limit(_) => "limit",
            ErrorKind::Import => "import",
            ErrorKind::Runtime => "runtime",
            ErrorKind::Cancelled => "cancelled",
        };
        err.extra.insert("kind".into(), json!(kind));
        if let ErrorKind::Limit(Some(l)) = e.kind {
            err.extra.insert("limit".into(), json!(l.name()));
        }
        if let Some(src) = &e.source_line {
            err.extra.insert("source_line".into(), json!(src));
        }
        if !e.trail.is_empty() {
            err.extra.insert("trail".into(), json!(e.trail.iter().map(|c| c.to_string()).collect::<Vec<_>>()));
        }
        // an error in a file the script imports: its line is not the editor's,
        // but the script's call or import that led there is
        let own = |f: &str| f == super::script_name();
        if !own(&e.file) {
            err.extra.insert("imported".into(), json!(true));
            if let Some(c) = e.trail.iter().rev().find(|c| own(&c.file)) {
                err.extra.insert("script_line".into(), json!(c.line));
            }
        }
        err
    }

    /// Add an extra field to the body.
    pub fn with(mut self, key: &str, value: Value) -> ApiError {
        self.extra.insert(key.into(), value);
        self
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let mut body = Map::new();
        body.insert("error".into(), Value::String(self.message));
        body.extend(self.extra);
        let mut r = (self.status, Value::Object(body).to_string()).into_response();
        r.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static("application/json"));
        r
    }
}

/// Check a condition, or fail with 422.
pub fn ensure(ok: bool, message: impl FnOnce() -> String) -> Result<(), ApiError> {
    if ok { Ok(()) } else { Err(ApiError::invalid(message())) }
}

/// A finite number within ±[`MAX_COORD`].
pub fn coord(name: &str, v: f32) -> Result<f32, ApiError> {
    ensure(v.is_finite() && v.abs() <= MAX_COORD, || {
        format!("{name} must be a finite number within ±{MAX_COORD}, got {v}")
    })?;
    Ok(v)
}

/// A point whose coordinates pass [`coord`].
pub fn point(name: &str, p: [f32; 2]) -> Result<glam::Vec2, ApiError> {
    Ok(glam::Vec2::new(coord(name, p[0])?, coord(name, p[1])?))
}

// ---- the body extractor -----------------------------------------------------------------

/// A JSON request body of type `T`: `Content-Type: application/json`, at most
/// [`MAX_BODY`] bytes, parsed strictly (unknown fields are errors).
pub struct JsonBody<T>(pub T);

impl<S: Send + Sync, T: DeserializeOwned> FromRequest<S> for JsonBody<T> {
    type Rejection = ApiError;

    async fn from_request(req: Request, _state: &S) -> Result<Self, Self::Rejection> {
        let ct = req.headers().get(header::CONTENT_TYPE).and_then(|v| v.to_str().ok()).unwrap_or("");
        let mime = ct.split(';').next().unwrap_or("").trim();
        if !mime.eq_ignore_ascii_case("application/json") {
            return Err(ApiError::new(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                format!("the request body must be JSON with content-type application/json, got {:?}", ct),
            ));
        }
        // a compressed body would otherwise be read as malformed JSON (every
        // coding of every Content-Encoding header, as a list may name several)
        for value in req.headers().get_all(header::CONTENT_ENCODING) {
            let codings = value.to_str().unwrap_or("?");
            // (an empty element of a list counts for nothing)
            let mut coded = codings.split(',').map(str::trim).filter(|c| !c.is_empty());
            if let Some(enc) = coded.find(|c| !c.eq_ignore_ascii_case("identity")) {
                return Err(ApiError::new(
                    StatusCode::UNSUPPORTED_MEDIA_TYPE,
                    format!("request bodies must not be compressed, got content-encoding {enc:?}"),
                ));
            }
        }
        let too_large = || {
            ApiError::new(
                StatusCode::PAYLOAD_TOO_LARGE,
                format!("the request body is over the limit of {MAX_BODY} bytes"),
            )
        };
        let declared =
            req.headers().get(header::CONTENT_LENGTH).and_then(|v| v.to_str().ok()).and_then(|v| v.parse::<u64>().ok());
        if declared.is_some_and(|n| n > MAX_BODY as u64) {
            return Err(too_large());
        }
        // (a body that never ends holds no slot for long)
        let seconds = crate::serve::idle_seconds();
        let read = tokio::time::timeout(Duration::from_secs(seconds), axum::body::to_bytes(req.into_body(), MAX_BODY));
        let Ok(bytes) = read.await else {
            return Err(ApiError::new(
                StatusCode::REQUEST_TIMEOUT,
                format!("the request body did not arrive within {seconds} s"),
            ));
        };
        parse_json(&bytes.map_err(|_| too_large())?).map(JsonBody)
    }
}

/// Parse a JSON body, mapping serde's errors onto one-line 400s, and a number
/// too large for the `f32` it becomes onto a 422 that names it (serde would turn
/// `1e308` into infinity, and the message would then say "got inf"). A key given
/// twice in one object is malformed: which of the two counts would be a guess.
pub fn parse_json<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    use serde_json::error::Category;
    let map = |e: serde_json::Error| match e.classify() {
        Category::Syntax | Category::Eof | Category::Io => ApiError::bad(format!("malformed JSON: {e}")),
        Category::Data => ApiError::bad(format!("bad request: {e}")),
    };
    let UniqueKeys(value) = serde_json::from_slice(bytes).map_err(map)?;
    // (serde would take an array for a request's fields, in their order)
    if !value.is_object() {
        return Err(ApiError::bad(format!("the request body must be a JSON object, got {}", json_kind(&value))));
    }
    if let Some((path, n)) = too_large_for_f32(&value, &mut String::new()) {
        return Err(ApiError::invalid(format!(
            "numbers must be at most {:e} in size (32-bit floats), got {n} at {path}",
            f32::MAX
        )));
    }
    // (a field's error names the field, in the words of the API: `rays: a whole
    // number from 0 …, got -3`, not serde's `expected u32`)
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let inner = data_words(&e.into_inner().to_string());
        match path.as_str() {
            "" | "." => ApiError::bad(format!("bad request: {inner}")),
            _ => ApiError::bad(format!("bad request: {path}: {inner}")),
        }
    })
}

/// Serde's names of Rust types in a message, in the API's words.
fn data_words(msg: &str) -> String {
    msg.replace("expected u32", "expected a whole number from 0 to 4294967295")
        .replace("expected u64", "expected a whole number from 0")
        .replace("expected usize", "expected a whole number from 0")
        .replace("expected f32", "expected a number")
        .replace("expected a boolean", "expected true or false")
}

/// What a JSON value is, for messages.
fn json_kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// A JSON value whose objects each name a key once (serde_json's own `Value`
/// keeps the last of two).
struct UniqueKeys(Value);

impl<'de> Deserialize<'de> for UniqueKeys {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(UniqueKeysVisitor).map(UniqueKeys)
    }
}

/// Builds a [`Value`] like serde_json's own visitor, refusing repeated keys.
struct UniqueKeysVisitor;

impl<'de> serde::de::Visitor<'de> for UniqueKeysVisitor {
    type Value = Value;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_f64<E>(self, v: f64) -> Result<Value, E> {
        // JSON numbers are finite, so this is always a number
        Ok(serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number))
    }
    fn visit_str<E>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_owned()))
    }
    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }
    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_none<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut items = Vec::new();
        while let Some(UniqueKeys(v)) = seq.next_element()? {
            items.push(v);
        }
        Ok(Value::Array(items))
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut fields = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            let UniqueKeys(v) = map.next_value()?;
            if fields.contains_key(&key) {
                return Err(serde::de::Error::custom(format_args!("the key {key:?} appears twice in one object")));
            }
            fields.insert(key, v);
        }
        Ok(Value::Object(fields))
    }
}

/// The first number in `v` (depth first) whose size no `f32` reaches, and where.
fn too_large_for_f32(v: &serde_json::Value, path: &mut String) -> Option<(String, serde_json::Number)> {
    use serde_json::Value;
    match v {
        Value::Number(n) => n.as_f64().filter(|x| x.abs() > f32::MAX as f64).map(|_| (path.clone(), n.clone())),
        Value::Array(items) => items.iter().enumerate().find_map(|(i, item)| within(path, &format!("[{i}]"), item)),
        Value::Object(fields) => fields.iter().find_map(|(k, item)| {
            let step = if path.is_empty() { k.clone() } else { format!(".{k}") };
            within(path, &step, item)
        }),
        _ => None,
    }
}

/// [`too_large_for_f32`] of `item`, at `path` followed by `step`.
fn within(path: &mut String, step: &str, item: &serde_json::Value) -> Option<(String, serde_json::Number)> {
    let len = path.len();
    path.push_str(step);
    let found = too_large_for_f32(item, path);
    path.truncate(len);
    found
}

/// A JSON response with `Cache-Control: no-store`.
pub fn json_response<T: Serialize>(value: &T) -> Response {
    match serde_json::to_string(value) {
        Ok(body) => {
            let mut r = Response::new(Body::from(body));
            r.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static("application/json"));
            r
        }
        Err(e) => {
            ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, format!("cannot encode the response: {e}")).into_response()
        }
    }
}

// ---- 2D requests ------------------------------------------------------------------------

/// A 2D scene: exactly one of a built-in figure scene, a scene script, or
/// shapes (circles, boxes and a ground line, combined with `min`).
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlaneScene {
    /// A built-in scene of the figures: `stepping-circle`, `circles-and-ground`,
    /// `unit-circle`, `thin-wall`, `squashed-ellipse`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub builtin: Option<String>,
    /// A scene script that ends with a 2D shape or figure.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub script: Option<String>,
    /// Circles.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub circles: Vec<CircleSpec>,
    /// Axis-aligned boxes, optionally rounded.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub boxes: Vec<BoxSpec>,
    /// A ground line at this height (inside below it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground: Option<f32>,
}

/// A circle.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    /// Its centre.
    pub center: [f32; 2],
    /// Its radius (positive).
    pub radius: f32,
}

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Its centre.
    pub center: [f32; 2],
    /// Half its width and height (positive).
    pub half: [f32; 2],
    /// Corner radius (0: sharp corners).
    #[serde(default)]
    pub round: f32,
}

/// A rectangle of the plane.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RectSpec {
    /// Lower-left corner.
    pub min: [f32; 2],
    /// Upper-right corner.
    pub max: [f32; 2],
}

/// The marching method's name.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum MethodName {
    /// Sphere tracing.
    #[default]
    Sphere,
    /// Fixed steps of `step`.
    Fixed,
    /// Over-relaxed sphere tracing with factor `omega`.
    Relaxed,
}

/// March settings of a 2D trace; every field is optional.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MarchSpec {
    /// `sphere` (default), `fixed` or `relaxed`.
    #[serde(default)]
    pub method: MethodName,
    /// The fixed step (default 0.4).
    pub step: Option<f32>,
    /// The relaxation factor ω in [1, 2) (default 1.6).
    pub omega: Option<f32>,
    /// Hit threshold ε (default 0.001).
    pub epsilon: Option<f32>,
    /// Step limit (default 64).
    pub max_steps: Option<u32>,
    /// Range limit (default 6.5).
    pub max_distance: Option<f32>,
}

/// `POST /api/trace`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TraceRequest {
    /// The scene.
    pub scene: PlaneScene,
    /// The rays' origin.
    pub origin: [f32; 2],
    /// The ray direction (the fan's centre); or give `angle`.
    pub dir: Option<[f32; 2]>,
    /// The direction in degrees counter-clockwise from +x.
    pub angle: Option<f32>,
    /// Rays in the fan (default 1).
    pub rays: Option<u32>,
    /// The fan's spread in degrees (default 0).
    pub spread: Option<f32>,
    /// March settings.
    #[serde(default)]
    pub march: MarchSpec,
}

/// One sample of a trace.
#[derive(Clone, Debug, Serialize)]
pub struct SampleOut {
    /// Distance along the ray.
    pub t: f32,
    /// The sample point.
    pub p: [f32; 2],
    /// The field value `d(p)`.
    pub d: f32,
    /// The safe ring's radius `max(d, 0) / L`.
    pub r: f32,
    /// The step taken from here.
    pub step: f32,
    /// Where the ring touches the nearest surface (exact fields only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub touch: Option<[f32; 2]>,
}

/// One traced ray.
#[derive(Clone, Debug, Serialize)]
pub struct TraceOut {
    /// The origin.
    pub origin: [f32; 2],
    /// The unit direction r̂.
    pub dir: [f32; 2],
    /// `hit`, `miss-max-distance` or `miss-max-steps`.
    pub outcome: &'static str,
    /// Samples evaluated.
    pub steps: usize,
    /// Where the march stopped along the ray.
    pub t_end: f32,
    /// Where the drawn ray ends.
    pub end: [f32; 2],
    /// Whether the last sample is inside a shape.
    pub ended_inside: bool,
    /// Every sample in order.
    pub samples: Vec<SampleOut>,
    /// Surfaces stepped over between samples (fixed steps, ignored L).
    pub skipped: Vec<[f32; 2]>,
}

/// How many rays ended each way.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Counts {
    /// Hits.
    pub hit: usize,
    /// Misses past the maximum distance.
    #[serde(rename = "miss-max-distance")]
    pub miss_max_distance: usize,
    /// Misses out of steps.
    #[serde(rename = "miss-max-steps")]
    pub miss_max_steps: usize,
}

/// The answer to `POST /api/trace`.
#[derive(Clone, Debug, Serialize)]
pub struct TraceResponse {
    /// The field's Lipschitz bound (steps are d/L).
    pub lipschitz: f32,
    /// `exact`, `exact outside`, `bound` or `estimate` ([`sdfray_field::Exactness::name`]).
    pub exactness: &'static str,
    /// The method's description ("sphere tracing", "fixed steps of 0.4").
    pub method: String,
    /// Hit threshold, step limit and range limit actually used.
    pub epsilon: f32,
    /// The step limit.
    pub max_steps: u32,
    /// The range limit.
    pub max_distance: f32,
    /// The rays.
    pub traces: Vec<TraceOut>,
    /// Stop reasons counted.
    pub counts: Counts,
    /// Server time spent, milliseconds.
    pub ms: f64,
    /// The script's own `figure(..).view(center, height)`, as a square of that
    /// height (a panel widens it to its aspect); absent without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub view: Option<RectSpec>,
}

/// `POST /api/field`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldRequest {
    /// The scene.
    pub scene: PlaneScene,
    /// The region shown (default: the script's view, or fitted to the scene).
    pub view: Option<RectSpec>,
    /// The drawing's size in pixels (the view is widened to its aspect).
    pub size: [u32; 2],
    /// Pixels per grid cell (default 4, 1 to 32).
    pub cell: Option<f32>,
}

/// One filled band: the set `{d ≤ level}` (even-odd), painted from the top level down.
#[derive(Clone, Debug, Serialize)]
pub struct BandOut {
    /// The level.
    pub level: f32,
    /// The fill colour of the band just below the level.
    pub color: String,
    /// SVG path data in plane coordinates (y up).
    pub d: String,
}

/// One piece of the legend's colour bar.
#[derive(Clone, Debug, Serialize)]
pub struct LegendOut {
    /// From this value.
    pub from: f32,
    /// To this value.
    pub to: f32,
    /// Its colour.
    pub color: String,
}

/// The answer to `POST /api/field`.
#[derive(Clone, Debug, Serialize)]
pub struct FieldResponse {
    /// The region drawn (the request's, widened to the size's aspect).
    pub view: RectSpec,
    /// Pixels per plane unit.
    pub scale: f32,
    /// Smallest value in view.
    pub lo: f32,
    /// Largest value in view.
    pub hi: f32,
    /// Spacing of the iso-lines.
    pub step: f32,
    /// The iso-levels.
    pub levels: Vec<f32>,
    /// The colour under every band (values above the top level).
    pub background: String,
    /// The bands, highest level first.
    pub bands: Vec<BandOut>,
    /// Iso-distance lines (every level but 0), path data.
    pub iso: String,
    /// The surface `d = 0`, path data.
    pub surface: String,
    /// The legend's colour bar from the deepest inside to the farthest outside value.
    pub legend: Vec<LegendOut>,
    /// The field's Lipschitz bound.
    pub lipschitz: f32,
    /// Its exactness.
    pub exactness: &'static str,
    /// Server time spent, milliseconds.
    pub ms: f64,
}

/// `POST /api/value`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValueRequest {
    /// The scene.
    pub scene: PlaneScene,
    /// Where to read the field (1 to [`MAX_VALUE_POINTS`]).
    pub points: Vec<[f32; 2]>,
}

/// The answer to `POST /api/value`.
#[derive(Clone, Debug, Serialize)]
pub struct ValueResponse {
    /// `d(p)` at each point.
    pub values: Vec<f32>,
}

/// `POST /api/probe`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeRequest {
    /// The scene.
    pub scene: PlaneScene,
    /// The probed point.
    pub point: [f32; 2],
    /// The probe offset ε (default 0.12, up to 10).
    pub eps: Option<f32>,
    /// Move the point onto the surface first (default true).
    pub snap: Option<bool>,
}

/// One probe sample.
#[derive(Clone, Debug, Serialize)]
pub struct ProbeSampleOut {
    /// Where.
    pub p: [f32; 2],
    /// The field value there.
    pub d: f32,
}

/// The answer to `POST /api/probe`.
#[derive(Clone, Debug, Serialize)]
pub struct ProbeResponse {
    /// The probed point (on the surface when snapped).
    pub point: [f32; 2],
    /// `d` at the point.
    pub value: f32,
    /// The offset ε.
    pub eps: f32,
    /// `p − εx`.
    pub left: ProbeSampleOut,
    /// `p + εx`.
    pub right: ProbeSampleOut,
    /// `p − εy`.
    pub below: ProbeSampleOut,
    /// `p + εy`.
    pub above: ProbeSampleOut,
    /// `((r − l) / 2ε, (a − b) / 2ε)`.
    pub gradient: [f32; 2],
    /// `|∇d|` (1 for an exact field).
    pub gradient_length: f32,
    /// The normalized gradient; `null` where the gradient vanishes (the centre of
    /// a circle: no direction is nearer the surface than another).
    pub normal: Option<[f32; 2]>,
    /// The same estimate with ε = 10⁻⁴, for comparison (`null` as `normal` is).
    pub reference_normal: Option<[f32; 2]>,
    /// The angle between the two normals, degrees (`null` without both).
    pub error_degrees: Option<f32>,
}

/// `POST /api/figure`: any figure of `sdfray figure`, as SVG.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FigureRequest {
    /// `stepping`, `scene`, `normal`, `field`, `fixed-vs-sphere` or `overshoot`.
    pub kind: String,
    /// The scene (default: the figure's).
    pub scene: Option<PlaneScene>,
    /// The region shown.
    pub view: Option<RectSpec>,
    /// Size in pixels.
    pub size: Option<[u32; 2]>,
    /// Ray origin.
    pub origin: Option<[f32; 2]>,
    /// Ray direction.
    pub dir: Option<[f32; 2]>,
    /// Ray direction as an angle in degrees, counter-clockwise from +x (or `dir`).
    pub angle: Option<f32>,
    /// Rays in the fan.
    pub rays: Option<u32>,
    /// Fan spread, degrees.
    pub spread: Option<f32>,
    /// March settings (the method is the figure's own).
    pub march: Option<MarchSpec>,
    /// Probe offset.
    pub probe_eps: Option<f32>,
    /// Probed point.
    pub point: Option<[f32; 2]>,
}

// ---- 3D requests ------------------------------------------------------------------------

/// What a render shows.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ModeName {
    /// Full shading.
    #[default]
    Shaded,
    /// Normals as colour.
    Normals,
    /// Depth.
    Depth,
    /// Steps per ray as a heatmap, on a log scale of the step limit.
    Steps,
}

/// A camera override: the scene's projection is kept unless `fov` or
/// `view_height` is given.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Eye position.
    pub eye: [f32; 3],
    /// The point looked at.
    pub target: [f32; 3],
    /// Up hint (default +y).
    pub up: Option<[f32; 3]>,
    /// Vertical field of view in degrees (perspective).
    pub fov: Option<f32>,
    /// View height in world units (orthographic).
    pub view_height: Option<f32>,
}

/// `POST /api/render`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderRequest {
    /// A scene script (3D); or give `scene`.
    pub script: Option<String>,
    /// A standard scene by name.
    pub scene: Option<String>,
    /// Override the scene's camera.
    pub camera: Option<CameraSpec>,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// What the image shows (default shaded).
    #[serde(default)]
    pub mode: ModeName,
    /// Samples per pixel (default: the scene's, capped at [`MAX_RENDER_SPP`]).
    pub spp: Option<u32>,
    /// A newer render on the same channel cancels this one (default `"default"`).
    pub channel: Option<String>,
    /// A quick frame (the page's first, low-resolution one): 1 spp.
    #[serde(default)]
    pub preview: bool,
}

/// Statistics of a render, sent as the `X-Sdfray-Stats` header.
#[derive(Clone, Debug, Serialize)]
pub struct RenderStats {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Primary rays.
    pub rays: u64,
    /// Primary rays that hit.
    pub hits: u64,
    /// Primary rays that ran out of steps (drawn as misses).
    pub out_of_steps: u64,
    /// Mean steps per primary ray.
    pub mean_steps: f64,
    /// Most steps of one ray.
    pub max_steps: u32,
    /// Field evaluations per pixel.
    pub evals_per_pixel: f64,
    /// Milliseconds rendering.
    pub render_ms: f64,
    /// Milliseconds in all (script, compile, render, encode).
    pub total_ms: f64,
    /// Whether the compiled scene came from the cache.
    pub cached: bool,
    /// Whether it was a quick frame.
    pub preview: bool,
    /// The scene's own camera (for "reset view").
    pub scene_camera: CameraSpec,
    /// The march's step limit: the top of the steps view's colour scale.
    pub march_max_steps: u32,
    /// The march's range: the far end of the depth view's grey scale.
    pub max_distance: f32,
    /// The field's Lipschitz bound.
    pub lipschitz: f32,
    /// The largest Lipschitz bound of any part of the field.
    pub steepest: f32,
    /// What `sdfray render` would warn about besides a steep part (shown from
    /// `steepest`): an empty shape, a camera inside or on a shape, a tag without a
    /// material; each a line starting `warning: `.
    pub warnings: Vec<String>,
    /// The line of the script each of the `warnings` is about (the call that
    /// gave it, as `sdfray render` places it), or 0 where it has none (a
    /// standard scene, march settings never set, a camera the view changed).
    pub warning_lines: Vec<usize>,
    /// The line of the script that made a part steeper than 100 (`steepest`),
    /// or 0.
    pub steep_line: usize,
}

/// `PUT /api/source`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SaveRequest {
    /// The new text of the served file.
    pub text: String,
    /// The version the edit started from (409 if the file changed since).
    pub version: u64,
}

/// The served file, as `GET /api/source` returns it.
#[derive(Clone, Debug, Serialize)]
pub struct SourceResponse {
    /// Its file name.
    pub name: String,
    /// Bumped on every change (on disk or saved).
    pub version: u64,
    /// Bumped when a file that scripts imported changes on disk.
    pub imports: u64,
    /// Its text (absent if it cannot be read).
    pub text: Option<String>,
    /// Why it cannot be read.
    pub error: Option<String>,
}

//! The HTTP surface: the route table, the handlers (thin: parse, hand the
//! work to a blocking thread, answer), the embedded page, and the guard that
//! keeps other web sites out.
//!
//! A local server is reachable from any page the user has open, so every
//! request passes [`guard`]: its `Host` must name this server (which defeats
//! DNS rebinding) and a cross-site `Origin` is refused; request bodies must
//! be `application/json`, which a cross-site form cannot send without a CORS
//! preflight that this server never grants. No route takes a path: the only
//! file it touches is the served scene. Rejected: `tower-http`'s CORS and
//! static-file services (the first answers a question this server must not be
//! asked, the second serves a directory where four embedded files suffice).

use super::AppState;
use super::api::*;
use super::assets;
use super::plane;
use super::render::Cancel;
use axum::Router;
use axum::body::Body;
use axum::extract::{RawQuery, Request, State};
use axum::http::{HeaderValue, Method, StatusCode, Uri, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use serde_json::json;
use std::sync::Arc;
use std::time::Duration;

type St = State<Arc<AppState>>;

/// The explorer's routes.
pub fn router(state: Arc<AppState>) -> Router {
    Router::new()
        .route("/", get(index))
        .route("/index.html", get(index))
        .route("/app.js", get(|| async { asset("text/javascript; charset=utf-8", assets::APP_JS) }))
        .route("/style.css", get(|| async { asset("text/css; charset=utf-8", assets::STYLE_CSS) }))
        .route("/favicon.svg", get(|| async { asset("image/svg+xml", assets::FAVICON_SVG) }))
        .route("/api/info", get(info))
        .route("/api/scenes", get(scenes))
        .route("/api/trace", post(trace))
        .route("/api/field", post(field))
        .route("/api/value", post(value))
        .route("/api/probe", post(probe))
        .route("/api/figure", post(figure))
        .route("/api/render", post(render))
        .route("/api/source", get(source_get).put(source_put))
        .fallback(not_found)
        .method_not_allowed_fallback(method_not_allowed)
        .layer(middleware::from_fn_with_state(state.clone(), guard))
        .with_state(state)
}

// ---- the guard --------------------------------------------------------------------------

/// Refuse requests whose `Host` is not this server or whose `Origin` is
/// another site; mark every answer `nosniff` and API answers `no-store`.
async fn guard(State(s): St, req: Request, next: Next) -> Response {
    // (one Host, as HTTP/1.1 asks: with two, which one a proxy read is not known)
    let mut hosts = req.headers().get_all(header::HOST).iter();
    let host = match (hosts.next(), hosts.next()) {
        (None, _) => return ApiError::bad("the request has no Host header").into_response(),
        (Some(_), Some(_)) => return ApiError::bad("the request has more than one Host header").into_response(),
        (Some(h), None) => match h.to_str() {
            Ok(h) => h.to_ascii_lowercase(),
            Err(_) => return ApiError::bad("the request's Host header is not ASCII text").into_response(),
        },
    };
    if let Some(allowed) = &s.hosts
        && !allowed.contains(&host)
    {
        return ApiError::new(StatusCode::FORBIDDEN, format!("host {host:?} is not this server (use {})", allowed[0]))
            .into_response();
    }
    if let Some(origin) = req.headers().get(header::ORIGIN) {
        let ok = origin.to_str().is_ok_and(|o| o.eq_ignore_ascii_case(&format!("http://{host}")));
        if !ok {
            return ApiError::new(StatusCode::FORBIDDEN, "cross-origin requests are not allowed").into_response();
        }
    }
    let api = req.uri().path().starts_with("/api/");
    let mut r = next.run(req).await;
    let h = r.headers_mut();
    h.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
    if api {
        h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    }
    r
}

async fn not_found(method: Method, uri: Uri) -> ApiError {
    ApiError::new(StatusCode::NOT_FOUND, format!("no such endpoint: {method} {}", uri.path()))
}

async fn method_not_allowed(method: Method, uri: Uri) -> ApiError {
    ApiError::new(StatusCode::METHOD_NOT_ALLOWED, format!("{method} is not allowed on {}", uri.path()))
}

// ---- the page ---------------------------------------------------------------------------

const CSP: &str = "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; \
                   connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

fn asset(content_type: &'static str, body: &'static str) -> Response {
    let mut r = Response::new(Body::from(body));
    let h = r.headers_mut();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type));
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    r
}

async fn index() -> Response {
    let mut r = asset("text/html; charset=utf-8", assets::INDEX_HTML);
    r.headers_mut().insert(header::CONTENT_SECURITY_POLICY, HeaderValue::from_static(CSP));
    r
}

// ---- info -------------------------------------------------------------------------------

/// Whether a script that does not run yet is probably a 2D figure: it calls
/// `figure(`, or 2D primitives and no 3D ones (nor `extrude` or `revolve`).
fn looks_like_a_figure(text: &str) -> bool {
    use sdfray_scene::Group;
    let calls = |group: Group| {
        sdfray_scene::functions()
            .filter(move |f| f.group == group && f.recv.is_none())
            .any(|f| text.contains(&format!("{}(", f.name)))
    };
    let lifted = text.contains("extrude(") || text.contains("revolve(");
    text.contains("figure(") || (calls(Group::Prim2) && !calls(Group::Prim3) && !lifted)
}

async fn info(State(s): St) -> Response {
    let served = match &s.served {
        Some(f) => {
            let snap = f.snapshot();
            // what the file builds decides which panel opens it
            let text = snap.text.clone();
            let (kind, likely) = tokio::task::spawn_blocking(move || match text {
                None => ("unreadable", "scene"),
                Some(t) => match super::load_script(&t, &super::script_options()) {
                    Ok((l, _)) if l.figure().is_some() => ("figure", "figure"),
                    Ok(_) => ("scene", "scene"),
                    // broken: the panel is guessed from the functions it calls
                    Err(_) => ("error", if looks_like_a_figure(&t) { "figure" } else { "scene" }),
                },
            })
            .await
            .unwrap_or(("error", "scene"));
            json!({ "name": f.name(), "version": snap.version, "kind": kind, "likely": likely })
        }
        None => serde_json::Value::Null,
    };
    let scenes: Vec<_> = sdfray_render::scenes::SCENES.iter().map(|(n, a)| json!({ "name": n, "about": a })).collect();
    let figures: Vec<_> =
        sdfray_figures::FigureKind::ALL.iter().map(|k| json!({ "name": k.name(), "about": k.about() })).collect();
    let builtins: Vec<_> = plane::BUILTINS.iter().map(|(n, _)| *n).collect();
    json_response(&json!({
        "version": env!("CARGO_PKG_VERSION"),
        "served": served,
        "start_scene": s.start_scene,
        "scenes": scenes,
        "figures": figures,
        "builtins_2d": builtins,
        "renders_running": s.renderer.running(),
        "scripts_running_2d": s.plane.scripts_running(),
        "work_running_2d": s.plane_work_running(),
        "limits": {
            "body_bytes": MAX_BODY,
            "script_bytes": assets::MAX_SCRIPT,
            "shapes": MAX_SHAPES,
            "rays": MAX_RAYS,
            "trace_steps": MAX_TRACE_STEPS,
            "trace_samples": MAX_TRACE_SAMPLES,
            "value_points": MAX_VALUE_POINTS,
            "field_side": MAX_FIELD_SIDE,
            "field_samples": MAX_FIELD_SAMPLES,
            "render_side": MAX_RENDER_SIDE,
            "render_pixels": MAX_RENDER_PIXELS,
            "render_spp": MAX_RENDER_SPP,
            "channel_chars": MAX_CHANNEL_LEN,
            "concurrent_renders": MAX_CONCURRENT_RENDERS,
            "concurrent_2d_scripts": plane::MAX_CONCURRENT_SCRIPTS,
            "concurrent_2d_requests": MAX_CONCURRENT_2D,
        },
    }))
}

async fn scenes() -> Response {
    let list: Vec<_> = assets::STARTERS
        .iter()
        .map(|(name, script)| {
            let about = sdfray_render::scenes::SCENES.iter().find(|(n, _)| n == name).map_or("", |(_, a)| a);
            json!({ "name": name, "about": about, "script": script })
        })
        .collect();
    json_response(&json!({ "scenes": list, "scene_2d": assets::SCENE_2D }))
}

// ---- 2D ---------------------------------------------------------------------------------

impl AppState {
    /// Run 2D work on a blocking thread, a bounded number at once. The work
    /// holds its slot until it ends, and is told to stop (`go_on` turns false)
    /// once the request is dropped, as when its client leaves: a slow field
    /// neither piles up nor runs on for no one.
    async fn plane_work<T: Send + 'static>(
        self: &Arc<Self>,
        work: impl FnOnce(&AppState, &dyn Fn() -> bool) -> Result<T, ApiError> + Send + 'static,
    ) -> Result<T, ApiError> {
        let slot = self
            .plane_slots
            .clone()
            .acquire_owned()
            .await
            .map_err(|_| ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "the server is shutting down"))?;
        let cancel = Cancel::default();
        let _left = CancelOnDrop(cancel.clone());
        let st = self.clone();
        tokio::task::spawn_blocking(move || {
            let _slot = slot;
            work(&st, &|| !cancel.is_cancelled())
        })
        .await
        .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, format!("the request failed: {e}")))?
    }

    /// How many 2D requests hold a slot now.
    fn plane_work_running(&self) -> usize {
        MAX_CONCURRENT_2D.saturating_sub(self.plane_slots.available_permits())
    }
}

/// Raises its flag when dropped: with the request's future, when the client leaves.
struct CancelOnDrop(Cancel);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.cancel();
    }
}

async fn trace(State(s): St, JsonBody(req): JsonBody<TraceRequest>) -> Result<Response, ApiError> {
    let out = s.plane_work(move |st, go_on| plane::traces(&*st.plane.get(&req.scene)?, &req, go_on)).await?;
    Ok(json_response(&out))
}

async fn field(State(s): St, JsonBody(req): JsonBody<FieldRequest>) -> Result<Response, ApiError> {
    let out = s.plane_work(move |st, go_on| plane::field(&*st.plane.get(&req.scene)?, &req, go_on)).await?;
    Ok(json_response(&out))
}

async fn value(State(s): St, JsonBody(req): JsonBody<ValueRequest>) -> Result<Response, ApiError> {
    let out = s.plane_work(move |st, _| plane::values(&*st.plane.get(&req.scene)?, &req)).await?;
    Ok(json_response(&out))
}

async fn probe(State(s): St, JsonBody(req): JsonBody<ProbeRequest>) -> Result<Response, ApiError> {
    let out = s.plane_work(move |st, _| plane::probe_at(&*st.plane.get(&req.scene)?, &req)).await?;
    Ok(json_response(&out))
}

async fn figure(State(s): St, JsonBody(req): JsonBody<FigureRequest>) -> Result<Response, ApiError> {
    let svg = s.plane_work(move |st, go_on| plane::figure(&st.plane, &req, go_on)).await?;
    let mut r = Response::new(Body::from(svg));
    r.headers_mut().insert(header::CONTENT_TYPE, HeaderValue::from_static("image/svg+xml"));
    Ok(r)
}

// ---- 3D ---------------------------------------------------------------------------------

async fn render(State(s): St, JsonBody(req): JsonBody<RenderRequest>) -> Result<Response, ApiError> {
    let out = s.renderer.render(req).await?;
    let stats = serde_json::to_string(&out.stats)
        .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, format!("cannot encode the stats: {e}")))?;
    // (a header is visible ASCII: a warning's `ε` goes as `\u03b5`, which is JSON
    // still; dropped, the page would have no stats at all)
    let v = HeaderValue::from_str(&ascii_json(&stats))
        .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, format!("cannot send the stats: {e}")))?;
    let mut r = Response::new(Body::from(out.png));
    let h = r.headers_mut();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static("image/png"));
    h.insert("x-sdfray-stats", v);
    Ok(r)
}

/// JSON text with every character past ASCII's printable ones (and DEL) written
/// as `\uXXXX` escapes (UTF-16 units): the same JSON, fit for a header. Such
/// characters occur only inside strings, where the escapes mean them.
fn ascii_json(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    for c in json.chars() {
        if (c as u32) < 0x7f {
            out.push(c);
        } else {
            for unit in c.encode_utf16(&mut [0; 2]) {
                out.push_str(&format!("\\u{unit:04x}"));
            }
        }
    }
    out
}

// ---- the served file --------------------------------------------------------------------

fn served(s: &AppState) -> Result<&Arc<super::source::Served>, ApiError> {
    s.served.as_ref().ok_or_else(|| {
        ApiError::new(
            StatusCode::NOT_FOUND,
            "no scene file is served (start the explorer with `sdfray serve FILE.rhai`)",
        )
    })
}

async fn source_get(State(s): St, RawQuery(q): RawQuery) -> Result<Response, ApiError> {
    let f = served(&s)?;
    let (mut wait, mut imports) = (None, None);
    for pair in q.as_deref().unwrap_or("").split('&').filter(|p| !p.is_empty()) {
        let count = |v: &str, what: &str, kind: &str| {
            v.parse::<u64>().map_err(|_| ApiError::bad(format!("{what} must be {kind}, got {v:?}")))
        };
        match pair.split_once('=') {
            Some(("wait", _)) if wait.is_some() => return Err(ApiError::bad("wait is given twice")),
            Some(("imports", _)) if imports.is_some() => return Err(ApiError::bad("imports is given twice")),
            Some(("wait", v)) => wait = Some(count(v, "wait", "a version number")?),
            Some(("imports", v)) => imports = Some(count(v, "imports", "a whole number")?),
            _ => {
                return Err(ApiError::bad(format!(
                    "unknown query parameter {pair:?} (only wait=VERSION and imports=COUNT)"
                )));
            }
        }
    }
    let snap = match (wait, imports) {
        (Some(seen), _) => f.wait_change(seen, imports, Duration::from_secs(LONG_POLL_SECONDS), s.stop.clone()).await,
        (None, Some(_)) => return Err(ApiError::bad("imports=COUNT goes with wait=VERSION")),
        (None, None) => f.snapshot(),
    };
    Ok(json_response(&f.response(&snap)))
}

async fn source_put(State(s): St, JsonBody(req): JsonBody<SaveRequest>) -> Result<Response, ApiError> {
    let f = served(&s)?.clone();
    let snap = f.save(req.text, req.version).await?;
    Ok(json_response(&f.response(&snap)))
}

#[cfg(test)]
mod tests {
    #[test]
    fn json_past_ascii_is_escaped_and_means_the_same() {
        let text = serde_json::json!({ "w": "ε = 1e6, 😀 and \u{7f}" }).to_string();
        let ascii = super::ascii_json(&text);
        assert!(ascii.bytes().all(|b| (0x20..0x7f).contains(&b)), "{ascii}");
        assert!(ascii.contains("\\u03b5") && ascii.contains("\\ud83d\\ude00"), "{ascii}");
        let back: serde_json::Value = serde_json::from_str(&ascii).unwrap();
        assert_eq!(back.to_string(), text);
    }
}

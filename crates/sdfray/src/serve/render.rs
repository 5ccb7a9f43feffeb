//! The 3D panel's renders: a compiled-scene cache, a bounded number of
//! renders at once, and cancellation of superseded renders.
//!
//! Every render belongs to a *channel* (one per browser tab). A new render on
//! a channel raises the cancel flag of the one before it, which the renderer
//! checks between tiles, so dragging the camera never builds a queue: the
//! stale frame stops within a tile and answers 409. Renders run on a blocking
//! thread that hands the tiles to rayon; the async executor only waits. At
//! most [`MAX_CONCURRENT_RENDERS`] run at once, each slot with its own rayon
//! pool: in one shared pool, a cancelled render's remaining tiles (no-ops,
//! but still jobs) would wait behind the other render's tiles, and its slot
//! would stay taken until that render ended. Others wait for a slot (and
//! can still be superseded while waiting) or get 503 after
//! [`RENDER_QUEUE_SECONDS`] (by default). A client that disconnects cancels
//! its render too (the request's guard raises the flag when axum drops the
//! handler). A *preview* frame, the page's quick low-resolution one, is 1 spp.
//! It used to skip interval pruning, whose set-up pass then cost more than it
//! saved at its size; since lazy culling it saves: the showcase at 320×180
//! renders in 28–32 ms pruned against 44–47 ms not (at 160×90 pruning is a
//! little slower, 11–17 against 10–12 ms; the page's quick frame is a third of
//! the canvas, up to about 435×245).
//! Rejected: a single worker thread with a queue (a superseded frame
//! would still be rendered before the fresh one) and rendering on the
//! executor (one frame would stall every other request).

use super::api::*;
use axum::http::StatusCode;
use glam::Vec3;
use sdfray_render::{
    Camera, Compiled, Mode, PngCompression, Projection, RenderError, RenderOptions, display_rgb8, encode_png_with,
    render,
};
use sdfray_scene::Sites;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::{Notify, Semaphore};

/// The answer to a render a newer one on its channel replaced.
fn superseded() -> ApiError {
    ApiError::new(StatusCode::CONFLICT, "render superseded by a newer one on the same channel")
}

/// A cancel flag that async code can wait on.
#[derive(Clone, Default)]
pub struct Cancel {
    flag: Arc<AtomicBool>,
    notify: Arc<Notify>,
}

impl Cancel {
    /// Raise the flag.
    pub fn cancel(&self) {
        self.flag.store(true, Ordering::SeqCst);
        self.notify.notify_waiters();
    }

    /// Whether it was raised.
    pub fn is_cancelled(&self) -> bool {
        self.flag.load(Ordering::SeqCst)
    }

    /// Resolves once the flag is raised.
    pub async fn cancelled(&self) {
        loop {
            // a Notified future sees notify_waiters from its creation on
            let n = self.notify.notified();
            if self.is_cancelled() {
                return;
            }
            n.await;
        }
    }
}

/// A request's scene compiled, with where its script gave each part (none for
/// a standard scene), for its warnings' lines.
struct Built {
    compiled: Compiled,
    sites: Sites,
}

/// Compiled scenes, most recently used first, keyed by source (and valid while
/// the files it imported stay as they were).
type CompiledCache = Vec<(String, Arc<Built>, super::Imports)>;

/// The render service shared by all requests.
pub struct Renderer {
    slots: Arc<Semaphore>,
    /// One rayon pool per slot, free ones here (a held permit guarantees one).
    pools: Arc<Mutex<Vec<rayon::ThreadPool>>>,
    channels: Mutex<HashMap<String, (u64, Cancel)>>,
    next_id: AtomicU64,
    cache: Mutex<CompiledCache>,
    queue_timeout: Duration,
}

const CACHE_ENTRIES: usize = 8;

/// A finished render: PNG bytes and statistics.
pub struct Rendered {
    /// The image.
    pub png: Vec<u8>,
    /// Its statistics.
    pub stats: RenderStats,
}

/// Removes the channel entry (if still ours) and cancels the render when the
/// request ends, however it ends.
struct JobGuard<'a> {
    renderer: &'a Renderer,
    channel: String,
    id: u64,
    cancel: Cancel,
}

impl Drop for JobGuard<'_> {
    fn drop(&mut self) {
        self.cancel.cancel();
        let mut ch = self.renderer.channels.lock().unwrap_or_else(|p| p.into_inner());
        if ch.get(&self.channel).is_some_and(|(id, _)| *id == self.id) {
            ch.remove(&self.channel);
        }
    }
}

/// Puts a slot's rayon pool back on drop.
struct PoolGuard {
    pool: Option<rayon::ThreadPool>,
    home: Arc<Mutex<Vec<rayon::ThreadPool>>>,
}

impl PoolGuard {
    fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        self.pool.as_ref().expect("held until drop").install(f)
    }
}

impl Drop for PoolGuard {
    fn drop(&mut self) {
        if let Some(p) = self.pool.take() {
            self.home.lock().unwrap_or_else(|p| p.into_inner()).push(p);
        }
    }
}

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
}

/// The wire form of a camera.
pub fn camera_spec(c: &Camera) -> CameraSpec {
    let (fov, view_height) = match c.projection {
        Projection::Perspective { fov_y } => (Some(fov_y), None),
        Projection::Orthographic { view_height } => (None, Some(view_height)),
    };
    CameraSpec { eye: c.eye.to_array(), target: c.target.to_array(), up: Some(c.up.to_array()), fov, view_height }
}

/// The scene's camera with the request's override applied and checked.
fn apply_camera(scene: &Camera, spec: &CameraSpec) -> Result<Camera, ApiError> {
    let finite = |v: [f32; 3]| v.iter().all(|x| x.is_finite() && x.abs() <= 1e6);
    ensure(finite(spec.eye) && finite(spec.target) && spec.up.is_none_or(finite), || {
        "camera eye, target and up must be finite numbers within ±1000000".into()
    })?;
    let projection = match (spec.fov, spec.view_height, scene.projection) {
        (Some(_), Some(_), _) => return Err(ApiError::invalid("camera: give fov or view_height, not both")),
        (Some(fov_y), None, _) => Projection::Perspective { fov_y },
        (None, Some(view_height), _) => Projection::Orthographic { view_height },
        (None, None, p) => p,
    };
    // (without an up, look_at's: y, or z for a view straight up or down)
    let (eye, target) = (v3(spec.eye), v3(spec.target));
    let up = spec.up.map_or(Camera::look_at(eye, target, 45.0).up, v3);
    let cam = Camera { eye, target, up, projection };
    cam.validate().map_err(ApiError::invalid)?;
    Ok(cam)
}

impl Renderer {
    /// How many renders hold a slot now (the rest wait, or are refused).
    pub fn running(&self) -> usize {
        MAX_CONCURRENT_RENDERS.saturating_sub(self.slots.available_permits())
    }

    /// How long a render waits for a slot before it is refused.
    pub fn queue_timeout(&self) -> Duration {
        self.queue_timeout
    }

    /// A renderer with [`MAX_CONCURRENT_RENDERS`] slots; a render waits at
    /// most `queue_timeout` for one.
    pub fn new(queue_timeout: Duration) -> anyhow::Result<Renderer> {
        let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
        let pools = (0..MAX_CONCURRENT_RENDERS)
            .map(|i| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .thread_name(move |t| format!("sdfray-render-{i}-{t}"))
                    .build()
                    .map_err(|e| anyhow::anyhow!("cannot start the render threads: {e}"))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        Ok(Renderer {
            slots: Arc::new(Semaphore::new(MAX_CONCURRENT_RENDERS)),
            pools: Arc::new(Mutex::new(pools)),
            channels: Mutex::new(HashMap::new()),
            next_id: AtomicU64::new(1),
            cache: Mutex::new(Vec::new()),
            queue_timeout,
        })
    }

    /// The request's scene compiled, with its sites (from the cache, or run and
    /// compiled now: a raised `cancel` stops the script).
    fn compiled(&self, req: &RenderRequest, cancel: &Arc<AtomicBool>) -> Result<(Arc<Built>, bool), ApiError> {
        let key = match (&req.script, &req.scene) {
            (Some(s), None) => format!("script:{s}"),
            (None, Some(n)) => format!("scene:{n}"),
            (Some(_), Some(_)) => {
                return Err(ApiError::invalid(
                    "give a scene script (script) or a standard scene name (scene), not both",
                ));
            }
            (None, None) => {
                return Err(ApiError::invalid("give a scene script (script) or a standard scene name (scene)"));
            }
        };
        {
            let mut c = self.cache.lock().unwrap_or_else(|p| p.into_inner());
            if let Some(i) = c.iter().position(|(k, _, _)| *k == key) {
                let e = c.remove(i);
                // (an imported file changed: compile again)
                if e.2.current() {
                    let hit = e.1.clone();
                    c.insert(0, e);
                    return Ok((hit, true));
                }
            }
        }
        let mut imports = super::Imports::default();
        let (scene, sites) = match (&req.script, &req.scene) {
            (Some(src), _) => {
                let opts = sdfray_scene::Options { cancel: Some(cancel.clone()), ..super::script_options() };
                let (loaded, read) = super::load_script(src, &opts).map_err(|e| match e.kind {
                    sdfray_scene::ErrorKind::Cancelled => superseded(),
                    _ => ApiError::scene(&e),
                })?;
                imports = read;
                match loaded.content {
                    sdfray_scene::Content::Scene(s) => (*s, loaded.sites),
                    sdfray_scene::Content::Figure(_) => {
                        return Err(ApiError::invalid(
                            "this script builds a 2D figure; the 3D panel needs a 3D shape or scene (extrude or revolve a 2D shape)",
                        ));
                    }
                }
            }
            (None, Some(name)) => {
                let scene = sdfray_render::scenes::by_name(name)
                    .ok_or_else(|| ApiError::invalid(sdfray_render::scenes::unknown(name)))?;
                (scene, Sites::default())
            }
            (None, None) => unreachable!("checked above"),
        };
        let compiled = scene.compile().map_err(|e| ApiError::invalid(format!("{}: {e}", super::script_name())))?;
        let built = Arc::new(Built { compiled, sites });
        let mut c = self.cache.lock().unwrap_or_else(|p| p.into_inner());
        // (a request for the same script may have built it meanwhile, from other files)
        c.retain(|(k, _, _)| *k != key);
        c.insert(0, (key, built.clone(), imports));
        super::trim_cache(&mut c, CACHE_ENTRIES, |(_, b, _)| b.compiled.tape().len());
        Ok((built, false))
    }

    /// Render a request: wait for a slot, render on a blocking thread, encode PNG.
    pub async fn render(self: &Arc<Self>, req: RenderRequest) -> Result<Rendered, ApiError> {
        let start = Instant::now();
        // check everything that needs no scene first
        let (w, h) = (req.width, req.height);
        ensure(
            (1..=MAX_RENDER_SIDE).contains(&w)
                && (1..=MAX_RENDER_SIDE).contains(&h)
                && w as u64 * h as u64 <= MAX_RENDER_PIXELS,
            || {
                format!(
                    "render size must be 1 to {MAX_RENDER_SIDE} pixels a side and at most {MAX_RENDER_PIXELS} pixels, got {w}x{h}"
                )
            },
        )?;
        if let Some(spp) = req.spp {
            ensure((1..=MAX_RENDER_SPP).contains(&spp), || {
                format!("spp must be from 1 to {MAX_RENDER_SPP}, got {spp}")
            })?;
        }
        let channel = req.channel.clone().unwrap_or_else(|| "default".into());
        ensure(
            !channel.is_empty() && channel.len() <= MAX_CHANNEL_LEN && channel.chars().all(|c| c.is_ascii_graphic()),
            || format!("channel must be 1 to {MAX_CHANNEL_LEN} printable ASCII characters"),
        )?;
        if let Some(s) = &req.script {
            ApiError::check_script(s)?;
        }
        // supersede the channel's previous render
        let id = self.next_id.fetch_add(1, Ordering::Relaxed);
        let cancel = Cancel::default();
        {
            let mut ch = self.channels.lock().unwrap_or_else(|p| p.into_inner());
            if let Some((_, old)) = ch.insert(channel.clone(), (id, cancel.clone())) {
                old.cancel();
            }
        }
        let _guard = JobGuard { renderer: self, channel, id, cancel: cancel.clone() };
        // wait for a slot, unless superseded first
        let permit = tokio::select! {
            p = self.slots.clone().acquire_owned() => p.map_err(|_| ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "the server is shutting down"))?,
            _ = cancel.cancelled() => return Err(superseded()),
            _ = tokio::time::sleep(self.queue_timeout) => {
                return Err(ApiError::new(StatusCode::SERVICE_UNAVAILABLE, format!(
                    "all {MAX_CONCURRENT_RENDERS} render slots stayed busy for {} s; try again",
                    self.queue_timeout.as_secs_f32()
                )));
            }
        };
        let this = self.clone();
        let flag = cancel.flag.clone();
        let job = tokio::task::spawn_blocking(move || -> Result<Rendered, ApiError> {
            let _permit = permit;
            // this slot's pool, returned when the render ends however it ends
            let pool = this.pools.lock().unwrap_or_else(|p| p.into_inner()).pop().expect("a pool per permit");
            let pool = PoolGuard { pool: Some(pool), home: this.pools.clone() };
            let (built, cached) = this.compiled(&req, &flag)?;
            let base = &built.compiled;
            let scene_camera = camera_spec(&base.scene().camera);
            let camera = match &req.camera {
                Some(spec) => apply_camera(&base.scene().camera, spec)?,
                None => base.scene().camera,
            };
            let spp =
                if req.preview { 1 } else { req.spp.unwrap_or(base.scene().settings.spp).clamp(1, MAX_RENDER_SPP) };
            let owned;
            let compiled: &Compiled = if camera != base.scene().camera || spp != base.scene().settings.spp {
                let mut c = base.clone();
                *c.camera_mut() = camera;
                c.settings_mut().spp = spp;
                owned = c;
                &owned
            } else {
                base
            };
            if flag.load(Ordering::SeqCst) {
                return Err(superseded());
            }
            let mode = match req.mode {
                ModeName::Shaded => Mode::Shaded,
                ModeName::Normals => Mode::Normals,
                ModeName::Depth => Mode::Depth,
                ModeName::Steps => Mode::Steps,
            };
            let opts = RenderOptions { mode, cancel: Some(flag), ..RenderOptions::new(w, h) };
            let frame = pool.install(|| render(compiled, &opts, &|_, _| {})).map_err(|e| match e {
                RenderError::Cancelled => superseded(),
                other => ApiError::invalid(other.to_string()),
            })?;
            // (a frame is shown once: encoded fast, not small; its display pass on
            // the slot's pool, as its render was)
            let rgb = pool.install(|| display_rgb8(&frame, &compiled.scene().settings));
            let png = encode_png_with(w, h, &rgb, PngCompression::Fast)
                .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?;
            let s = frame.stats;
            // each warning's line in the script (a camera's only while the
            // frame is seen through the script's own camera)
            let own_camera = camera == base.scene().camera;
            let mut warnings = crate::warnings::besides_steepness(compiled, w as f32 / h as f32);
            warnings.extend(crate::warnings::unused_materials(&built.sites));
            // (and what the frame showed: rays that ran out of steps near the eye)
            warnings.extend(crate::warnings::out_of_steps(&frame.stats, &compiled.scene().settings.march));
            let warning_lines = (warnings.iter())
                .map(|w| match w.about {
                    crate::warnings::About::Camera if !own_camera => 0,
                    _ => w.site(&built.sites).map_or(0, |s| s.line),
                })
                .collect();
            let stats = RenderStats {
                width: w,
                height: h,
                spp: s.spp,
                rays: s.rays,
                hits: s.hits,
                out_of_steps: s.out_of_steps,
                mean_steps: s.mean_steps(),
                max_steps: s.max_steps,
                evals_per_pixel: s.evals_per_pixel(),
                render_ms: s.seconds * 1e3,
                total_ms: start.elapsed().as_secs_f64() * 1e3,
                cached,
                preview: req.preview,
                scene_camera,
                march_max_steps: compiled.scene().settings.march.max_steps,
                max_distance: compiled.scene().settings.march.max_distance,
                lipschitz: compiled.lipschitz(),
                steepest: compiled.scene().field.steepest(),
                warnings: warnings.iter().map(|w| w.to_string()).collect(),
                warning_lines,
                // (a site only where the field has a steep part)
                steep_line: built.sites.steep.as_ref().map_or(0, |s| s.line),
            };
            Ok(Rendered { png, stats })
        });
        match job.await {
            Ok(r) => r,
            Err(e) => Err(ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, format!("the render failed: {e}"))),
        }
    }
}

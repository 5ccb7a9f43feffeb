//! `sdfray serve`: the explorer, a local web app with the article's three
//! figures as live, draggable panels and a live 3D preview of a scene script.
//!
//! The binary serves an embedded page ([`assets`]) and a JSON API
//! ([`routes`], documented in `docs/explorer.md`) on 127.0.0.1 only, unless
//! `--host` says otherwise (with a warning). The 2D panels are drawn from the
//! library's own traces and probes ([`plane`]); renders run on blocking
//! threads over rayon with cancellation of superseded frames ([`render`]);
//! the served scene file is watched and saved atomically ([`source`]). The
//! server is axum's router on a multi-threaded tokio runtime, its connections
//! served here one by one through hyper (for the timeouts and the cap on
//! connections that `axum::serve` does not set), and shut down gracefully on
//! Ctrl-C or SIGTERM. Rejected: a hand-rolled HTTP server
//! on `std::net` (HTTP parsing, keep-alive and back-pressure are exactly what
//! a maintained stack gets right) and a WebSocket protocol (request/response
//! with per-channel cancellation covers dragging without a second protocol).

mod api;
mod assets;
mod plane;
mod render;
mod routes;
mod source;
mod timed_io;

use anyhow::{Context, Result, bail};
use clap::Args;
use std::io::Write;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::Path;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::{Semaphore, watch};

/// `sdfray serve`.
#[derive(Args, Debug)]
pub struct ServeArgs {
    /// A scene file (.rhai) to edit live: it is watched for changes and edits are saved back to it
    /// (a new one is started with a small scene).
    /// Or the name of a standard scene (see `sdfray scenes`) to start the 3D panel with.
    #[arg(value_name = "SCENE")]
    pub scene: Option<String>,
    /// The port to listen on (0 picks a free one).
    #[arg(long, short, value_name = "P", default_value_t = 7878)]
    pub port: u16,
    /// Listen on this address instead of 127.0.0.1. Anyone who can reach it can use the
    /// explorer and save over the served file.
    #[arg(long, value_name = "ADDR")]
    pub host: Option<IpAddr>,
    /// Seconds a render or a 2D script may wait for a free slot before it is refused (for tests).
    #[arg(long, hide = true, value_name = "S", default_value_t = api::RENDER_QUEUE_SECONDS)]
    pub queue_timeout: u64,
    /// Seconds a connection may idle or send a request's head or body in (for tests).
    #[arg(long, hide = true, value_name = "S", default_value_t = api::IDLE_SECONDS,
          value_parser = clap::value_parser!(u64).range(1..=3600))]
    pub idle_timeout: u64,
    /// Raise a limit of every script the explorer runs: NAME=N (see `sdfray check --help`).
    #[arg(long = "limit", value_name = "NAME=N")]
    pub limit: Vec<String>,
}

/// The limits every script runs under, from `--limit` (set once, at start).
static LIMITS: std::sync::OnceLock<sdfray_scene::Limits> = std::sync::OnceLock::new();

/// The options every script the explorer runs is loaded with (`print` dropped:
/// nothing would read it).
pub(crate) fn script_options() -> sdfray_scene::Options {
    sdfray_scene::Options {
        limits: LIMITS.get().cloned().unwrap_or_default(),
        memory: Some(crate::counting::probe()),
        ..sdfray_scene::Options::default()
    }
}

/// Seconds a connection may idle, or take over a request's head or body (set
/// once, at start: [`api::IDLE_SECONDS`] unless a test says otherwise).
static IDLE: std::sync::OnceLock<u64> = std::sync::OnceLock::new();

/// Seconds a connection may idle, or take over a request's head or body.
pub(crate) fn idle_seconds() -> u64 {
    IDLE.get().copied().unwrap_or(api::IDLE_SECONDS)
}

/// The served file's path as given, if a file is served (set once, at start).
static SERVED: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();

/// Run a script the page sent. With no file served it is named `scene.rhai`
/// and cannot `import` (the explorer reads no file but the served one); while
/// a file is served, a script is that file's text as edited in the page (a
/// starter scene put in its editor is an unsaved change of it), so it runs as
/// it would from the file: named by it, importing from beside it. What it
/// imported comes back with it, for the caches.
pub(crate) fn load_script(
    src: &str,
    opts: &sdfray_scene::Options,
) -> Result<(sdfray_scene::Loaded, Imports), sdfray_scene::SceneError> {
    load_served(src, opts).map_err(crate::scene_cmd::flagged)
}

fn load_served(
    src: &str,
    opts: &sdfray_scene::Options,
) -> Result<(sdfray_scene::Loaded, Imports), sdfray_scene::SceneError> {
    match SERVED.get() {
        Some(path) => {
            let started = std::time::SystemTime::now();
            let run = sdfray_scene::load_str_at(path, src, opts).map(|l| {
                let imports = Imports::of(&l.files, path, started);
                (l, imports)
            });
            // (the page is told when one changes: of a failed run, every file it
            // read and an import it missed, which creating is a change of, as
            // for `render --watch`)
            match &run {
                Ok((_, imports)) => source::note_imports(imports),
                Err(e) => source::note_imports(&Imports::of(&e.files, path, started)),
            }
            run
        }
        None => sdfray_scene::load_str(&script_name(), src, opts).map(|l| (l, Imports::default())),
    }
}

/// The files a script imported, with their stamps when it ran: what was built
/// from the script is stale once one of them changes (its text alone is not
/// the whole of its input).
#[derive(Clone, Debug, Default)]
pub(crate) struct Imports(Vec<(std::path::PathBuf, crate::stamp::Stamp)>);

impl Imports {
    /// The files of a run that started at `started`, but the script's own (whose
    /// text came with the request). A file changed since a second before the
    /// run began may have changed while the run read it (and file clocks can
    /// be coarser than the system's): it gets no stamp, so the next request
    /// builds again, rather than keep what an older version made.
    fn of(files: &[std::path::PathBuf], script: &Path, started: std::time::SystemTime) -> Imports {
        let since = started.checked_sub(Duration::from_secs(1)).unwrap_or(started);
        let settled = |s: crate::stamp::Stamp| s.filter(|(_, modified, ..)| *modified < since);
        Imports(
            files.iter().filter(|f| f.as_path() != script).map(|f| (f.clone(), settled(crate::stamp::of(f)))).collect(),
        )
    }

    /// Whether every file is as it was.
    pub(crate) fn current(&self) -> bool {
        self.0.iter().all(|(f, s)| crate::stamp::of(f) == *s)
    }
}

/// Keep the newest of a cache's `entries` (newest first) that fit `most` and,
/// together, [`api::CACHE_INSTRUCTIONS`] of tape (`size` gives an entry's):
/// what a field holds grows with its tape, a few hundred bytes an instruction,
/// so a count alone would let a few huge scenes hold gigabytes. The newest is
/// kept whatever its size (it is in use).
pub(crate) fn trim_cache<T>(entries: &mut Vec<T>, most: usize, size: impl Fn(&T) -> usize) {
    let mut total = 0usize;
    let keep = entries
        .iter()
        .take(most)
        .position(|e| {
            total = total.saturating_add(size(e));
            total > api::CACHE_INSTRUCTIONS
        })
        .map_or(most.min(entries.len()), |i| i.max(1));
    entries.truncate(keep);
}

/// The name a script's diagnostics go by: the served file's, or `scene.rhai`.
pub(crate) fn script_name() -> String {
    SERVED.get().map_or_else(|| "scene.rhai".to_string(), |p| p.display().to_string())
}

/// What every request shares.
pub struct AppState {
    plane: plane::PlaneCache,
    /// Slots for 2D requests ([`api::MAX_CONCURRENT_2D`]).
    plane_slots: Arc<Semaphore>,
    renderer: Arc<render::Renderer>,
    served: Option<Arc<source::Served>>,
    start_scene: Option<String>,
    /// The `Host` values accepted (`None`: any, when bound to a non-loopback address).
    hosts: Option<Vec<String>>,
    stop: watch::Receiver<bool>,
}

/// Run the explorer until Ctrl-C or SIGTERM.
pub fn run(args: &ServeArgs) -> Result<()> {
    let mut limits = sdfray_scene::Limits::default();
    limits.apply_all(&args.limit).map_err(anyhow::Error::msg)?;
    let _ = LIMITS.set(limits);
    let _ = IDLE.set(args.idle_timeout);
    let (served, start_scene) = match &args.scene {
        None => (None, None),
        Some(s) if Path::new(s).exists() => (Some(Arc::new(source::Served::open(Path::new(s))?)), None),
        Some(s) if sdfray_render::scenes::by_name(s).is_some() => (None, Some(s.clone())),
        // a new scene file: start it with a small scene to edit
        Some(s) if s.ends_with(".rhai") => {
            source::create_starter(Path::new(s))?;
            errln!("{s}: a new scene file, started with a sphere on a floor");
            (Some(Arc::new(source::Served::open(Path::new(s))?)), None)
        }
        Some(s) => bail!("{s}: no such scene file or standard scene (see `sdfray scenes`)"),
    };
    // (diagnostics name the file as it was given, as `render` names it; the
    // scene crate resolves its imports from the canonical folder)
    if let (Some(_), Some(s)) = (&served, &args.scene) {
        let _ = SERVED.set(std::path::PathBuf::from(s));
    }
    let ip = args.host.unwrap_or(IpAddr::V4(Ipv4Addr::LOCALHOST));
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        // (a script's field is compiled on the blocking threads: as deep as a
        // command's, see `STACK`)
        .thread_stack_size(crate::STACK)
        .thread_name("sdfray-serve")
        .build()
        .context("cannot start the async runtime")?;
    let renderer = Arc::new(render::Renderer::new(Duration::from_secs(args.queue_timeout))?);
    let served = runtime.block_on(serve(ip, args.port, args.host.is_some(), served, start_scene, renderer));
    // work a client gave up on may still run on the blocking threads (it stops
    // at its next check of the cancel flag, but a 2D script runs to its limits):
    // dropping the runtime would wait for it, so it gets a moment (a save takes
    // milliseconds), then the process ends without it; a save cut off leaves
    // the scene as it was and no temporary file behind
    runtime.shutdown_timeout(Duration::from_millis(200));
    if served.is_ok() {
        let _held = crate::output::remove_pending();
        std::process::exit(0);
    }
    served
}

async fn serve(
    ip: IpAddr,
    port: u16,
    explicit_host: bool,
    served: Option<Arc<source::Served>>,
    start_scene: Option<String>,
    renderer: Arc<render::Renderer>,
) -> Result<()> {
    let addr = SocketAddr::new(ip, port);
    let listener = listen(addr).with_context(|| {
        format!("cannot listen on {addr} (is another explorer running there? --port 0 picks a free port)")
    })?;
    let local = listener.local_addr().context("cannot read the listening address")?;
    let port = local.port();
    let with_port = |ip: IpAddr| match ip {
        IpAddr::V6(v6) => format!("[{v6}]:{port}"),
        v4 => format!("{v4}:{port}"),
    };
    let shown = with_port(local.ip());
    // on every address: the URL to open here is still the loopback one
    let url = match local.ip() {
        IpAddr::V4(v4) if v4.is_unspecified() => with_port(IpAddr::V4(Ipv4Addr::LOCALHOST)),
        IpAddr::V6(v6) if v6.is_unspecified() => with_port(IpAddr::V6(std::net::Ipv6Addr::LOCALHOST)),
        _ => shown.clone(),
    };
    let hosts = ip.is_loopback().then(|| {
        let mut h = vec![shown.clone()];
        for other in [format!("localhost:{port}"), format!("127.0.0.1:{port}"), format!("[::1]:{port}")] {
            if !h.contains(&other) {
                h.push(other);
            }
        }
        h
    });
    if explicit_host && !ip.is_loopback() {
        let what = match &served {
            Some(f) => format!(", save over {} and run the .rhai files of its folder", f.path().display()),
            None => String::new(),
        };
        errln!(
            "warning: listening on {ip}, not only on this machine: anyone who can reach {shown} can use the explorer{what}"
        );
    }
    let (stop_tx, stop) = watch::channel(false);
    if let Some(f) = &served {
        tokio::spawn(f.clone().watch(stop.clone()));
    }
    let state = Arc::new(AppState {
        plane: plane::PlaneCache::new(renderer.queue_timeout()),
        plane_slots: Arc::new(Semaphore::new(api::MAX_CONCURRENT_2D)),
        renderer,
        served: served.clone(),
        start_scene,
        hosts,
        stop,
    });
    let app = routes::router(state.clone());
    {
        let mut out = std::io::stdout().lock();
        writeln!(out, "sdfray explorer: http://{url}/")?;
        match (&served, &state.start_scene) {
            (Some(f), _) => {
                writeln!(out, "editing {} (reloaded when it changes; edits are saved to it)", f.path().display())?
            }
            (None, Some(name)) => writeln!(
                out,
                "the 3D panel opens on the standard scene {name} (to edit a scene file, start with `sdfray serve FILE.rhai`)"
            )?,
            (None, None) => writeln!(out, "no scene file: start with `sdfray serve FILE.rhai` to edit one")?,
        }
        writeln!(out, "press Ctrl-C to stop")?;
        out.flush()?;
    }
    tokio::spawn(async move {
        stop_signal().await;
        let _ = stop_tx.send(true);
        // long polls end at once; anything else gets a moment to finish
        tokio::spawn(async {
            tokio::time::sleep(Duration::from_secs(3)).await;
            let _held = crate::output::remove_pending();
            std::process::exit(0);
        });
    });
    accept_until_stopped(listener, app, state.stop.clone()).await;
    Ok(())
}

/// A listener on `addr` whose connections keep at most [`api::SEND_BUFFER`]
/// bytes of a response in the kernel (each accepted socket takes the
/// listener's size): a writer blocked on a full buffer may go on once about
/// half of it has drained, so with the kernel's own sizing (up to 4 MiB) a
/// client reading 16 KB a second let no write through for minutes, and was cut
/// off as one that does not read ([`timed_io`]). With this size the rule is a
/// rate: a client must take about 128 KiB each idle time.
fn listen(addr: SocketAddr) -> std::io::Result<tokio::net::TcpListener> {
    let socket = match addr {
        SocketAddr::V4(_) => tokio::net::TcpSocket::new_v4()?,
        SocketAddr::V6(_) => tokio::net::TcpSocket::new_v6()?,
    };
    // (as `TcpListener::bind` does: a restarted explorer takes its port back at once)
    #[cfg(unix)]
    socket.set_reuseaddr(true)?;
    socket.set_send_buffer_size(api::SEND_BUFFER)?;
    socket.bind(addr)?;
    socket.listen(1024)
}

/// Serve each connection on its own task until `stop`, then wait for those
/// open to finish. This is `axum::serve` with what it does not set: a
/// connection that sends no complete request head for [`idle_seconds`]
/// (a client that sends a few bytes and stalls, or a kept-alive one left
/// idle), or takes none of a response for as long ([`timed_io`]: one that
/// never reads), is closed, and at most [`api::MAX_CONNECTIONS`] are open at
/// once, so stalled clients cannot take every file the process may open, nor
/// hold every place for long.
/// (HTTP/1 only: the page is served over plain HTTP, which browsers speak as
/// HTTP/1.1.)
async fn accept_until_stopped(listener: tokio::net::TcpListener, app: axum::Router, mut stop: watch::Receiver<bool>) {
    let slots = Arc::new(Semaphore::new(api::MAX_CONNECTIONS));
    let idle = Duration::from_secs(idle_seconds());
    loop {
        // a slot first: past the cap the next connection waits in the backlog
        let slot = tokio::select! {
            slot = slots.clone().acquire_owned() => slot,
            _ = stopped(&mut stop) => break,
        };
        let Ok(slot) = slot else { break };
        let stream = tokio::select! {
            accepted = listener.accept() => accepted,
            _ = stopped(&mut stop) => break,
        };
        let stream = match stream {
            Ok((stream, _)) => stream,
            // (a client that left before it was accepted; or out of files:
            // wait for some to close)
            Err(e) => {
                use std::io::ErrorKind as K;
                if !matches!(e.kind(), K::ConnectionAborted | K::ConnectionRefused | K::ConnectionReset) {
                    tokio::time::sleep(Duration::from_secs(1)).await;
                }
                continue;
            }
        };
        let service = hyper_util::service::TowerToHyperService::new(app.clone());
        let mut stop = stop.clone();
        tokio::spawn(async move {
            let mut http = hyper::server::conn::http1::Builder::new();
            // (not `half_close`: a client whose side closes is taken as gone, and its
            // work stops; a browser that gives up on a fetch closes it so, and none
            // half-closes to wait for an answer)
            http.timer(hyper_util::rt::TokioTimer::new()).header_read_timeout(idle);
            let io = timed_io::TimedIo::new(stream, idle);
            let conn = http.serve_connection(hyper_util::rt::TokioIo::new(io), service);
            tokio::pin!(conn);
            tokio::select! {
                _ = conn.as_mut() => {}
                // (an idle connection closes at once, a busy one after its response)
                _ = stopped(&mut stop) => {
                    conn.as_mut().graceful_shutdown();
                    let _ = conn.await;
                }
            }
            drop(slot);
        });
    }
    // every slot back: every connection closed
    let _ = slots.acquire_many(api::MAX_CONNECTIONS as u32).await;
}

/// Once `stop` says so.
async fn stopped(stop: &mut watch::Receiver<bool>) {
    let _ = stop.wait_for(|s| *s).await;
}

/// Ctrl-C, or SIGTERM on Unix.
async fn stop_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {}
        _ = term => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cache_keeps_what_fits_its_count_and_its_instructions() {
        let trimmed = |sizes: &[usize], most: usize| {
            let mut e = sizes.to_vec();
            trim_cache(&mut e, most, |s| *s);
            e
        };
        let big = api::CACHE_INSTRUCTIONS;
        // small entries: the count decides
        assert_eq!(trimmed(&[10, 20, 30], 2), [10, 20]);
        assert_eq!(trimmed(&[10, 20], 8), [10, 20]);
        // the instructions, all together
        assert_eq!(trimmed(&[big / 2, big / 2, 1, 1], 8), [big / 2, big / 2]);
        // the newest stays, however large
        assert_eq!(trimmed(&[big * 3, 1], 8), [big * 3]);
        assert_eq!(trimmed(&[], 8), Vec::<usize>::new());
    }
}

//! The served scene file: read it, notice when it changes on disk, and save
//! edits back to it atomically. It is the only file the explorer writes; the
//! files that scripts import from beside it are watched too (only stat'ed: the
//! scripts read them), and a change of one bumps a count of its own, not the
//! file's version, so that the page runs its script again while a save from it
//! is still based on the file it edits. Rejected for those: a list replaced by
//! each run (a run that read no import, another panel's, dropped what the image
//! on show came from), and bumping the version (a save would be refused as if
//! the file had changed).
//!
//! The file's path is fixed when the server starts (canonicalized, so a
//! symlink is followed once and the rename lands on the real file); no request
//! names a path, and a link put at the path later is neither read through nor
//! written through (a save replaces it). A poller compares the file's length, modification time and
//! content every [`POLL`]; each change bumps a version (which starts at the
//! clock's milliseconds, so that no version repeats across restarts) that browsers wait on
//! with a long poll (`GET /api/source?wait=N`). A save names the version it
//! was edited from and is refused (409) if the file changed since, so an edit
//! never silently overwrites a change made in another editor; a save of the
//! text the file holds already writes nothing and keeps the version. Rejected: the
//! `notify` crate (a dependency with per-platform behaviour for what is one
//! stat call per poll on one file; editors that save by rename-and-replace
//! need extra handling there) and server-sent events (a second streaming
//! mechanism where one long poll per tab suffices).

use super::api::{ApiError, SourceResponse};
use crate::output::write_atomic;
use crate::stamp::Stamp;
use axum::http::StatusCode;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;
use tokio::sync::watch;

/// How often the file is checked for changes.
pub const POLL: Duration = Duration::from_millis(250);

/// What the file holds now.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Bumped on every change.
    pub version: u64,
    /// Bumped when a file that scripts imported changes (see [`note_imports`]):
    /// what the page shows is stale, though the served file is not (so a save
    /// from the page is still based on its version).
    pub imports: u64,
    /// The text, if it could be read.
    pub text: Option<String>,
    /// Why it could not.
    pub error: Option<String>,
}

/// The served file.
pub struct Served {
    path: PathBuf,
    name: String,
    tx: watch::Sender<Snapshot>,
    stamp: Mutex<Stamp>,
    /// Held while polling and while saving.
    io: Mutex<()>,
}

/// The files that scripts run while a file is served have imported (the served
/// file aside), with their stamps as the poller last saw them. One list for the
/// process, as there is one served file ([`super::load_script`] notes every run).
static IMPORTED: Mutex<Vec<(PathBuf, Stamp)>> = Mutex::new(Vec::new());

/// The most files [`IMPORTED`] holds (those noted longest ago go first).
const MAX_WATCHED: usize = 256;

/// Note the files a run of a script read (imports, and an import it missed,
/// whose creation is a change; the served file aside), with their stamps as the
/// run left them ([`super::Imports::of`]): the poller
/// tells the page when one of them changes, so that it runs its script again.
///
/// The list only grows (up to [`MAX_WATCHED`]): the page's panels, its tabs, a
/// run that failed before it reached an import, a cancelled one and a cached
/// scene that ran nothing all leave the files that the image on show came from
/// watched (a list replaced by each run lost them, and with them the redraw).
/// A change of a file no script reads any more costs one needless redraw.
///
/// A file noted before keeps the stamp the poller saw, so a change made while
/// this run read it is still told of. A new one takes the run's stamp, which is
/// none if it changed since a second before the run began (it may have changed
/// as the run read it): the poller then tells of it once.
pub(crate) fn note_imports(imports: &super::Imports) {
    let mut watched = IMPORTED.lock().unwrap_or_else(|p| p.into_inner());
    for (f, stamp) in &imports.0 {
        // (a file noted again moves to the back, its stamp kept: what every run
        // reads is the last to go)
        let stamp = match watched.iter().position(|(g, _)| g == f) {
            Some(at) => watched.remove(at).1,
            None => *stamp,
        };
        watched.push((f.clone(), stamp));
    }
    let extra = watched.len().saturating_sub(MAX_WATCHED);
    watched.drain(..extra);
}

/// Whether a noted import changed since the poller last looked (its stamps
/// then become the current ones).
fn imports_changed() -> bool {
    let mut watched = IMPORTED.lock().unwrap_or_else(|p| p.into_inner());
    let mut changed = false;
    for (f, seen) in watched.iter_mut() {
        let now = crate::stamp::of(f);
        if now != *seen {
            *seen = now;
            changed = true;
        }
    }
    changed
}

/// Largest served file.
pub const MAX_FILE: u64 = super::assets::MAX_SCRIPT as u64;

/// What a look at the served file found.
enum Reading {
    /// Its text (or why there is none) and its stamp.
    Done(Option<String>, Option<String>, Stamp),
    /// It changed while it was read: nothing to tell, look again.
    Changed,
}

/// The served file's text (or why there is none) and its stamp. A link put
/// at the path is not followed: the explorer reads only the file it started
/// with (and a save replaces the link).
fn read(path: &Path) -> Reading {
    let done = |text, error: Option<String>, stamp| Reading::Done(text, error, stamp);
    use std::io::Read;
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) => return done(None, Some(format!("cannot read the scene file: {}", tidy_io(&e))), None),
    };
    let stamp = Some(crate::stamp::of_meta(&meta));
    if meta.file_type().is_symlink() {
        let why =
            "the scene file was replaced by a link, which the explorer does not follow (a save replaces the link)";
        return done(None, Some(why.into()), stamp);
    }
    // (opening a FIFO would block the watcher, and with it every save, for good)
    if !meta.is_file() {
        return done(None, Some("cannot read the scene file: not a regular file".into()), stamp);
    }
    if meta.len() > MAX_FILE {
        return done(None, Some(format!("the scene file is over the limit of {MAX_FILE} bytes")), stamp);
    }
    let mut bytes = Vec::new();
    let opened = std::fs::File::open(path).and_then(|f| {
        // (the file opened is the one looked at: not a link swapped in between)
        let same = f.metadata().is_ok_and(|m| Some(crate::stamp::of_meta(&m)) == stamp);
        f.take(MAX_FILE + 1).read_to_end(&mut bytes).map(|_| same)
    });
    match opened {
        Ok(true) if bytes.len() as u64 > MAX_FILE => {
            done(None, Some(format!("the scene file is over the limit of {MAX_FILE} bytes")), stamp)
        }
        Ok(true) => match sdfray_scene::utf8_text(bytes) {
            Ok(text) => done(Some(text), None, stamp),
            Err(why) => done(None, Some(format!("cannot read the scene file: {why}")), stamp),
        },
        Ok(false) => Reading::Changed,
        Err(e) => done(None, Some(format!("cannot read the scene file: {}", tidy_io(&e))), stamp),
    }
}

/// A system error's text in the messages' style ("no such file or directory").
fn tidy_io(e: &std::io::Error) -> String {
    sdfray_scene::tidy(&e.to_string())
}

/// [`read`], looking again while the file changes under it (a few times: a
/// file rewritten without pause is reported as such).
fn read_settled(path: &Path) -> (Option<String>, Option<String>, Stamp) {
    for _ in 0..4 {
        if let Reading::Done(text, error, stamp) = read(path) {
            return (text, error, stamp);
        }
    }
    (None, Some("the scene file kept changing while it was read".into()), None)
}

/// The scene a new file served is started with: the standard `sphere` scene's
/// script (the 3D editor's starter of that name), under a line saying so.
const STARTER: &str = concat!(
    "// a new scene: edit it here or in the explorer (Save writes it back);\n",
    "// the language is described in docs/scene-language.md\n\n",
    include_str!("../../assets/scenes/sphere.rhai")
);

/// Write [`STARTER`] to `path`, which must not exist: written beside it first,
/// then linked into place, which fails rather than replace a file that appeared
/// meanwhile (a rename would replace it). Where the file system has no hard
/// links (FAT, some network mounts), the file is created exclusively and
/// written in one call instead. A file that appeared meanwhile is left as it is,
/// and served.
pub fn create_starter(path: &Path) -> anyhow::Result<()> {
    use std::io::{ErrorKind, Write as _};
    let dir = crate::output::dir_of(path);
    if !dir.is_dir() {
        let why = if dir.exists() { "is not a directory" } else { "does not exist" };
        anyhow::bail!("{}: no such scene file, and {} {why} to start one in", path.display(), dir.display());
    }
    // (a link to nothing, or a loop of links, is no new file to start)
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        let to = std::fs::read_link(path).map(|t| format!(" to {}", t.display())).unwrap_or_default();
        anyhow::bail!(
            "{}: a link{to} that leads to no file (the explorer starts no scene file through a link)",
            path.display()
        );
    }
    let cannot = |e: std::io::Error| anyhow::Error::new(e).context(format!("cannot create {}", path.display()));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let temp = dir.join(format!(".{name}.sdfray-new-{}", std::process::id()));
    std::fs::write(&temp, STARTER).map_err(cannot)?;
    let linked = std::fs::hard_link(&temp, path);
    let _ = std::fs::remove_file(&temp);
    match linked {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == ErrorKind::AlreadyExists => Ok(()),
        // (no hard links here: one exclusive create, never over another file)
        Err(_) => match std::fs::OpenOptions::new().write(true).create_new(true).open(path) {
            Ok(mut f) => f.write_all(STARTER.as_bytes()).and_then(|()| f.sync_all()).map_err(cannot),
            Err(e) if e.kind() == ErrorKind::AlreadyExists => Ok(()),
            Err(e) => Err(cannot(e)),
        },
    }
}

impl Served {
    /// Serve `path`, which must be an existing `.rhai` file.
    pub fn open(path: &Path) -> anyhow::Result<Served> {
        // (worded as `render` words it)
        let canonical =
            path.canonicalize().map_err(|e| anyhow::anyhow!("{}: cannot read: {}", path.display(), tidy_io(&e)))?;
        if !canonical.is_file() {
            anyhow::bail!("{}: cannot read: not a regular file", path.display());
        }
        if canonical.extension().and_then(|e| e.to_str()) != Some("rhai") {
            anyhow::bail!("the explorer serves scene scripts (.rhai) only, got {}", path.display());
        }
        let name =
            canonical.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "scene.rhai".into());
        let (text, error, stamp) = read_settled(&canonical);
        if let Some(e) = &error {
            anyhow::bail!("{}: {e}", path.display());
        }
        let (tx, _) = watch::channel(Snapshot { version: first_version(), imports: 0, text, error: None });
        Ok(Served { path: canonical, name, tx, stamp: Mutex::new(stamp), io: Mutex::new(()) })
    }

    /// The file's name (no directories: the page shows it).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The canonical path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The current contents.
    pub fn snapshot(&self) -> Snapshot {
        self.tx.borrow().clone()
    }

    /// The wire form of a snapshot.
    pub fn response(&self, s: &Snapshot) -> SourceResponse {
        SourceResponse {
            name: self.name.clone(),
            version: s.version,
            imports: s.imports,
            text: s.text.clone(),
            error: s.error.clone(),
        }
    }

    /// Wait until the version differs from `seen`, or the imports' count from
    /// `imports` (where given), at most `limit` (or until `stop`).
    pub async fn wait_change(
        &self,
        seen: u64,
        imports: Option<u64>,
        limit: Duration,
        mut stop: watch::Receiver<bool>,
    ) -> Snapshot {
        let mut rx = self.tx.subscribe();
        let changed = rx.wait_for(|s| s.version != seen || imports.is_some_and(|i| s.imports != i));
        tokio::select! {
            r = tokio::time::timeout(limit, changed) => {
                if let Ok(Ok(s)) = r { return s.clone(); }
            }
            _ = stop.wait_for(|s| *s) => {}
        }
        self.snapshot()
    }

    /// Check the file once; bump the version if its contents changed, and the
    /// imports' count if a noted import did.
    pub fn poll(&self) {
        let _io = self.io.lock().unwrap_or_else(|p| p.into_inner());
        self.poll_locked();
        if imports_changed() {
            self.tx.send_modify(|s| s.imports += 1);
        }
    }

    /// [`Served::poll`], with the IO lock held; false if the file was changing
    /// as it was read (and so is not known now).
    fn poll_locked(&self) -> bool {
        // (the path itself, a link not followed, as `read` looks at it)
        let now = std::fs::symlink_metadata(&self.path).ok().map(|m| crate::stamp::of_meta(&m));
        let mut stamp = self.stamp.lock().unwrap_or_else(|p| p.into_inner());
        if now.is_some() && now == *stamp {
            return true;
        }
        // (the stamp of what was read; a file that changed while it was read is
        // not told of: no stamp, so the next poll reads it again)
        let (text, error, read) = match read(&self.path) {
            Reading::Done(text, error, read) => (text, error, read),
            Reading::Changed => {
                *stamp = None;
                return false;
            }
        };
        *stamp = read;
        drop(stamp);
        self.tx.send_if_modified(|s| {
            if s.text == text && s.error == error {
                return false;
            }
            s.version += 1;
            s.text = text;
            s.error = error;
            true
        });
        true
    }

    /// Poll the file until `stop` is raised.
    pub async fn watch(self: std::sync::Arc<Self>, mut stop: watch::Receiver<bool>) {
        let mut tick = tokio::time::interval(POLL);
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        loop {
            tokio::select! {
                _ = tick.tick() => {}
                _ = stop.wait_for(|s| *s) => return,
            }
            let this = self.clone();
            // stat and read off the executor
            let _ = tokio::task::spawn_blocking(move || this.poll()).await;
        }
    }

    /// Save `text` over the file if it is still at `version`; returns the new state.
    pub async fn save(self: &std::sync::Arc<Self>, text: String, version: u64) -> Result<Snapshot, ApiError> {
        if text.len() as u64 > MAX_FILE {
            return Err(ApiError::invalid(format!("the text is over the limit of {MAX_FILE} bytes")));
        }
        let this = self.clone();
        tokio::task::spawn_blocking(move || this.save_blocking(text, version))
            .await
            .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, format!("cannot save: {e}")))?
    }

    /// The save, under the IO lock: the poller cannot see the file between
    /// the version check, the write and the new snapshot.
    fn save_blocking(&self, text: String, version: u64) -> Result<Snapshot, ApiError> {
        let _io = self.io.lock().unwrap_or_else(|p| p.into_inner());
        // pick up a change on disk that the poller has not seen yet
        // (a file being written as the save looks is someone else's edit under way)
        let settled = self.poll_locked();
        let current = self.snapshot();
        if !settled {
            return Err(ApiError::new(
                StatusCode::CONFLICT,
                format!("{} is being changed on disk: reload it once the change is done", self.name),
            )
            .with("version", current.version.into()));
        }
        // the text the file holds already: nothing to write and no conflict, and
        // the version stays, so other tabs' versions stay current
        if current.text.as_deref() == Some(text.as_str()) {
            return Ok(current);
        }
        // a file that is there but cannot be read as a script (not UTF-8, too
        // large, unreadable) is not written over: its contents would be lost. A
        // missing file is written back, and a link put in its place is replaced
        // (its target untouched)
        let present = std::fs::symlink_metadata(&self.path).is_ok_and(|m| !m.file_type().is_symlink());
        if current.text.is_none() && present {
            return Err(ApiError::new(
                StatusCode::CONFLICT,
                format!(
                    "{} is there but cannot be read ({}): it is not saved over",
                    self.name,
                    current.error.as_deref().unwrap_or("unreadable")
                ),
            )
            .with("version", current.version.into()));
        }
        if current.version != version {
            return Err(ApiError::new(
                StatusCode::CONFLICT,
                format!(
                    "{} changed since version {version} (now version {}): reload it first",
                    self.name, current.version
                ),
            )
            .with("version", current.version.into()));
        }
        let failed = |e: anyhow::Error| {
            ApiError::new(
                StatusCode::INTERNAL_SERVER_ERROR,
                format!("cannot save {}: {}", self.name, crate::with_causes(&e)),
            )
        };
        write_atomic(&self.path, text.as_bytes(), &[]).map_err(failed)?;
        let written = std::fs::metadata(&self.path).map(|m| crate::stamp::of_meta(&m)).map_err(|e| failed(e.into()))?;
        *self.stamp.lock().unwrap_or_else(|p| p.into_inner()) = Some(written);
        let mut out = None;
        self.tx.send_modify(|s| {
            s.version += 1;
            s.text = Some(text);
            s.error = None;
            out = Some(s.clone());
        });
        Ok(out.expect("send_modify ran"))
    }
}

/// The version a server starts its file at: the milliseconds since 1970, so
/// that a page left open across a restart holds a version the new server has
/// never had (one from 1 on would match the old numbers, and a save from the
/// page would pass over what changed on disk meanwhile). Safe as a JSON number
/// (below 2^53) for thousands of years of changes.
fn first_version() -> u64 {
    let ms = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_millis());
    u64::try_from(ms).unwrap_or(1).max(1)
}

//! Writing files safely: atomically (temporary files in the same directory,
//! then renames), never into a missing directory, never over an input.
//!
//! A render that writes several files (the image and its AOVs) writes every
//! temporary file first and renames only when all of them were written, so a
//! failure part-way leaves every existing output as it was. A rename can fail
//! too (an output another user owns, in a sticky folder): each file about to be
//! replaced is kept under a second name first (a hard link where it is ours, at
//! no cost; a copy otherwise), another user's files are renamed first, while
//! nothing is replaced yet, and a failed rename puts back those already
//! replaced ([`place_all`]); an old file that cannot be put back stays as
//! `NAME.old`, out of reach of the sweep below. Rejected: writing and renaming file by file (a
//! failed AOV write would leave a new image beside old AOVs), and copies as
//! every backup (an image's bytes again, for the rare failure).
//!
//! A temporary file is created exclusively (`O_CREAT | O_EXCL`: never through a
//! link or over a file someone planted, in a shared directory such as /tmp) under
//! a short name with a random part, so any output name the file system accepts
//! can be written. Rejected: a name built from the output's (`.NAME.PID.tmp`: a
//! predictable name, and 11 bytes longer than the longest output name allowed).
//!
//! An output that is a symbolic link is replaced by the new file; the file it
//! led to is untouched. Rejected: writing through the link (a link planted in a
//! shared directory, or put where the explorer's scene was, would aim the write
//! at any file of the user's).
//!
//! The temporary files not yet renamed are listed, so that a stop signal
//! (ctrl-c, SIGTERM, SIGHUP) removes them before the process exits
//! ([`remove_pending`]); a stop that comes during the renames waits for them,
//! so the outputs stay all old or all new. A process killed outright (SIGKILL,
//! a power cut) leaves its temporaries behind: the next write to the same
//! folder removes those of processes that are gone and that are over an hour
//! old ([`sweep_stale`], on Linux: whether a process is gone is read from
//! `/proc`). Rejected: removing any that are gone (a process of another PID
//! namespace, in a container sharing the folder, looks gone and may be
//! writing them). The hour is the file's modification or status change time,
//! whichever is later (a backup, a new link to an old file, is young), so a writer
//! suspended for an hour on a folder whose clock is skewed by an hour, or
//! whose processes `/proc` hides (`hidepid`), could lose its temporary: the
//! write then fails, and nothing else is touched.

use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The temporary files created and not yet renamed or removed.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn pending() -> MutexGuard<'static, Vec<PathBuf>> {
    PENDING.lock().unwrap_or_else(|p| p.into_inner())
}

/// Remove every temporary file not yet renamed (for a stop signal). The list
/// stays locked while the guard lives, so no new one is created before the
/// process exits.
pub fn remove_pending() -> MutexGuard<'static, Vec<PathBuf>> {
    let mut list = pending();
    for t in list.drain(..) {
        let _ = std::fs::remove_file(t);
    }
    list
}

/// The longest file name (one path component) the common file systems take
/// (Linux's `NAME_MAX`; ext4, XFS, Btrfs, APFS, NTFS).
const MAX_NAME_BYTES: usize = 255;

/// The directory a file will be written to.
pub(crate) fn dir_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Check, before any work, that `path` can be an output: its directory exists
/// and takes a new file, and it is not one of `inputs`.
pub fn check_output(path: &Path, inputs: &[PathBuf]) -> Result<()> {
    check_target(path, inputs)?;
    // a folder that takes no new file (read-only, another user's) is found now,
    // by a temporary made and removed, not at the write after the work (under
    // the list's lock: a stop cannot leave it behind)
    let _list = pending();
    let (f, tmp) = create_temp(&dir_of(path)).with_context(|| format!("cannot write {}", path.display()))?;
    drop(f);
    let _ = std::fs::remove_file(tmp);
    Ok(())
}

/// [`check_output`] but for the folder's taking a new file: what a write checks
/// again just before it makes its own temporaries (which find that themselves).
fn check_target(path: &Path, inputs: &[PathBuf]) -> Result<()> {
    let dir = dir_of(path);
    if !dir.is_dir() {
        if dir.exists() {
            bail!("the output's folder is not a directory: {}", dir.display());
        }
        bail!("output directory does not exist: {}", dir.display());
    }
    // (`a.png/` names a directory to the system: the rename would fail at the end)
    let raw = path.as_os_str().as_encoded_bytes();
    let Some(name) = path.file_name().filter(|_| !(raw.ends_with(b"/") || raw.ends_with(b"/.") || raw == b".")) else {
        bail!("output path has no file name: {}", path.display());
    };
    // (found at the rename otherwise, after the other outputs were renamed)
    if name.len() > MAX_NAME_BYTES {
        bail!(
            "output file name is {} bytes long, over the {MAX_NAME_BYTES} a file system takes: {}",
            name.len(),
            path.display()
        );
    }
    // (a link to a directory is no directory here: the rename replaces the link)
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.is_dir()) {
        bail!("output is a directory: {}", path.display());
    }
    if let Ok(target) = path.canonicalize() {
        for i in inputs {
            if i.canonicalize().is_ok_and(|c| c == target) {
                // (named as given, and what it leads to where that is another name)
                if path == i.as_path() {
                    bail!("refusing to overwrite the input file {}", i.display());
                }
                bail!(
                    "refusing to overwrite the input file {}: the output {} is that file",
                    i.display(),
                    path.display()
                );
            }
        }
    }
    Ok(())
}

/// Write one file atomically. Refuses to write over any of `inputs`.
pub fn write_atomic(path: &Path, bytes: &[u8], inputs: &[PathBuf]) -> Result<()> {
    write_all_atomic(&[(path.to_path_buf(), bytes.to_vec())], inputs)
}

/// Write several files all-or-nothing as far as the file system allows: every
/// temporary file is written and synced first; only then are they renamed.
pub fn write_all_atomic(files: &[(PathBuf, Vec<u8>)], inputs: &[PathBuf]) -> Result<()> {
    for (path, _) in files {
        check_target(path, inputs)?;
    }

    let mut temps: Vec<PathBuf> = Vec::new();
    let cleanup = |temps: &[PathBuf]| {
        for t in temps {
            let _ = std::fs::remove_file(t);
        }
    };
    // (once renamed or removed, a temporary file is no longer pending)
    let settled = |temps: &[PathBuf]| pending().retain(|p| !temps.contains(p));
    // write every temporary file beside its target
    for (path, bytes) in files {
        let written = (|| -> Result<()> {
            // (created and listed under the list's lock: a stop cannot fall between)
            let (mut f, tmp) = {
                let mut list = pending();
                let (f, tmp) =
                    create_temp(&dir_of(path)).with_context(|| format!("cannot write {}", path.display()))?;
                list.push(tmp.clone());
                (f, tmp)
            };
            temps.push(tmp);
            f.write_all(bytes).with_context(|| format!("cannot write {}", path.display()))?;
            f.sync_all().ok();
            // a file written over keeps its read, write and execute bits, as an
            // editor's save would (not setuid or setgid: those are not ours to copy;
            // set once written, so a read-only mode cannot stop the write; the
            // file itself, not through a link: a link being replaced lends nothing)
            #[cfg(unix)]
            if let Some(meta) = std::fs::symlink_metadata(path).ok().filter(|m| m.is_file()) {
                use std::os::unix::fs::PermissionsExt;
                f.set_permissions(std::fs::Permissions::from_mode(meta.permissions().mode() & 0o777)).ok();
            }
            Ok(())
        })();
        if let Err(e) = written {
            cleanup(&temps);
            settled(&temps);
            return Err(e);
        }
    }
    // then rename them all into place, under the list's lock: a stop waits for
    // the renames, so it never leaves a new image beside old AOVs
    let mut list = pending();
    list.retain(|p| !temps.contains(p));
    let targets: Vec<&Path> = files.iter().map(|(p, _)| p.as_path()).collect();
    if let Err(f) = place_all(&temps, &targets, &|from, to| std::fs::rename(from, to)) {
        cleanup(&temps);
        let left = f.left();
        return Err(f.error).with_context(|| format!("cannot write {}{left}", targets[f.at].display()));
    }
    drop(list);
    let mut dirs: Vec<PathBuf> = files.iter().map(|(p, _)| dir_of(p)).collect();
    dirs.sort();
    dirs.dedup();
    for d in dirs {
        sweep_stale(&d, std::time::Duration::from_secs(STALE_SECONDS));
    }
    Ok(())
}

/// How old a dead process's temporary file must be to be removed.
const STALE_SECONDS: u64 = 3600;

/// The most entries of a folder looked at for stale temporaries (a write to a
/// huge folder stays cheap).
const SWEEP_ENTRIES: usize = 10_000;

/// Remove the temporary files in `dir` that processes now gone left behind
/// and that are older than `age` (Linux only: whether a process is gone is
/// read from `/proc`). Errors are ignored: a file of another user's, or one
/// that went meanwhile, stays as it is.
fn sweep_stale(dir: &Path, age: std::time::Duration) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.take(SWEEP_ENTRIES).flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(temp_pid) else { continue };
        if pid == std::process::id() || Path::new(&format!("/proc/{pid}")).exists() {
            continue;
        }
        // (a plain file, not through a link, old enough: by the later of its
        // modification and status change, so that a backup, a hard link to an old
        // file made a moment ago, is young)
        let old = entry
            .metadata()
            .ok()
            .filter(|m| m.is_file())
            .and_then(|m| last_change(&m))
            .is_some_and(|t| t.elapsed().is_ok_and(|e| e >= age));
        if old {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// When a file last changed: its modification time, or its status change time
/// where that is later (a new link to it, on Unix).
fn last_change(m: &std::fs::Metadata) -> Option<std::time::SystemTime> {
    let modified = m.modified().ok()?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let secs = u64::try_from(m.ctime()).ok()?;
        let ctime = std::time::UNIX_EPOCH + std::time::Duration::new(secs, m.ctime_nsec().clamp(0, 999_999_999) as u32);
        Some(modified.max(ctime))
    }
    #[cfg(not(unix))]
    Some(modified)
}

/// A temporary file's name: `.sdfray-PID-RANDOM.tmp`, the random part 16 hex
/// digits ([`temp_pid`] reads the process back).
fn temp_name(pid: u32, random: u64) -> String {
    format!(".sdfray-{pid}-{random:016x}.tmp")
}

/// The process id in a temporary file's name (as [`temp_name`] makes it), or
/// `None` for any other name.
fn temp_pid(name: &str) -> Option<u32> {
    let (pid, rest) = name.strip_prefix(".sdfray-")?.strip_suffix(".tmp")?.split_once('-')?;
    let hex = rest.len() == 16 && rest.bytes().all(|b| b.is_ascii_hexdigit());
    (hex && !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit())).then(|| pid.parse().ok()).flatten()
}

/// The most names tried for one temporary file (each taken one means someone
/// else is creating files of this form in the directory).
const TEMP_TRIES: usize = 16;

/// Temporary names for this process, each with a fresh random part (std seeds
/// each thread's hash keys from the OS once and steps them for every
/// `RandomState`: unpredictable names, and an exclusive create refuses a taken
/// one anyway).
fn temp_names() -> impl Iterator<Item = String> {
    use std::hash::{BuildHasher, Hasher};
    std::iter::repeat_with(|| {
        let r = std::collections::hash_map::RandomState::new().build_hasher().finish();
        temp_name(std::process::id(), r)
    })
}

/// A new, empty temporary file in `dir`, created exclusively, and its path.
fn create_temp(dir: &Path) -> std::io::Result<(std::fs::File, PathBuf)> {
    create_first_free(dir, temp_names())
}

/// Rename each of `temps` onto its target, all or none. Each file about to be
/// replaced is kept under a second name first, so that a rename that fails
/// part-way puts back the ones done: a hard link where the file is ours (the
/// old file itself, at no cost), else a copy (another user's file, a file
/// system without hard links). Another user's files go first: in a shared
/// folder their renames are the ones that fail, best while nothing is replaced.
fn place_all(
    temps: &[PathBuf],
    targets: &[&Path],
    rename: &dyn Fn(&Path, &Path) -> std::io::Result<()>,
) -> Result<(), Failed> {
    let existed: Vec<bool> = targets.iter().map(|p| std::fs::symlink_metadata(p).is_ok()).collect();
    let ours: Vec<bool> = targets.iter().zip(temps).map(|(p, t)| same_owner(p, t)).collect();
    let backups: Vec<Option<PathBuf>> = (0..targets.len())
        .map(|k| {
            if !existed[k] {
                return None;
            }
            ours[k].then(|| link_backup(targets[k])).flatten().or_else(|| copy_backup(targets[k]))
        })
        .collect();
    let mut order: Vec<usize> = (0..targets.len()).collect();
    order.sort_by_key(|&k| !existed[k] || ours[k]);
    let mut failed = None;
    for (n, &k) in order.iter().enumerate() {
        if let Err(error) = rename(&temps[k], targets[k]) {
            let mut f = Failed { at: k, error, kept: Vec::new(), lost: Vec::new() };
            // undo the renames done: each old file back, each new one that replaced nothing removed
            for &j in order[..n].iter().rev() {
                match &backups[j] {
                    Some(b) => {
                        if rename(b, targets[j]).is_err() {
                            f.kept.push((targets[j].to_path_buf(), lasting(b, targets[j])));
                        }
                    }
                    None if !existed[j] => drop(std::fs::remove_file(targets[j])),
                    None => f.lost.push(targets[j].to_path_buf()),
                }
            }
            failed = Some(f);
            break;
        }
    }
    // (a backup put back is gone already; one that could not be is the old file's
    // only name, and stays)
    let kept: Vec<&PathBuf> = failed.iter().flat_map(|f| f.kept.iter().map(|(_, b)| b)).collect();
    for b in backups.iter().flatten().filter(|b| !kept.contains(b)) {
        let _ = std::fs::remove_file(b);
    }
    failed.map_or(Ok(()), Err)
}

/// A name for the backup `b` of `target` that the sweep of stale temporaries
/// passes over (`NAME.old`, else `NAME.old2` … where taken), once it is the old
/// file's only copy: made by a hard link, which never replaces a file, and the
/// temporary name removed. `b` itself where no such name can be made.
fn lasting(b: &Path, target: &Path) -> PathBuf {
    let Some(file) = target.file_name().map(|f| f.to_string_lossy().into_owned()) else { return b.to_path_buf() };
    // (a name too long for `.old` loses its end: at most 248 bytes, at a character)
    let mut cut = file.len().min(248);
    while !file.is_char_boundary(cut) {
        cut -= 1;
    }
    let file = &file[..cut];
    let names = std::iter::once(format!("{file}.old")).chain((2..).map(|k| format!("{file}.old{k}")));
    match first_free(&dir_of(target), names, &|n| std::fs::hard_link(b, n)) {
        Ok(((), kept)) => {
            let _ = std::fs::remove_file(b);
            kept
        }
        Err(_) => b.to_path_buf(),
    }
}

/// Why [`place_all`] stopped: the target (by index) whose rename failed, and the
/// files it replaced but could not put back (each old file kept under another
/// name, or not kept at all).
#[derive(Debug)]
struct Failed {
    at: usize,
    error: std::io::Error,
    kept: Vec<(PathBuf, PathBuf)>,
    lost: Vec<PathBuf>,
}

impl Failed {
    /// What else the failure left, for its message (empty where all was put back).
    fn left(&self) -> String {
        let kept = self.kept.iter().map(|(t, b)| {
            format!("; {} was replaced and could not be put back: its old file is {}", t.display(), b.display())
        });
        let lost = self.lost.iter().map(|t| format!("; {} was replaced (its old file could not be kept)", t.display()));
        kept.chain(lost).collect()
    }
}

/// Whether the file (or link) at `path` has the owner of `ours`, a file this
/// process made (always, where owners are not told).
fn same_owner(path: &Path, ours: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::symlink_metadata(path), std::fs::symlink_metadata(ours)) {
            (Ok(a), Ok(b)) => a.uid() == b.uid(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (path, ours);
        true
    }
}

/// A temporary's name in `dir` that `make` creates (it fails with
/// `AlreadyExists` on a taken one, and the next name is tried), if any.
fn make_beside(dir: &Path, make: &dyn Fn(&Path) -> std::io::Result<()>) -> Option<PathBuf> {
    first_free(dir, temp_names(), make).ok().map(|((), p)| p)
}

/// A second name for the file (or link) at `path`, beside it: a hard link,
/// where the file system allows one. Only for a file of ours: in a sticky
/// folder such as /tmp, a link to another user's file could not be removed
/// again. Under a temporary's name, so that one a process killed meanwhile
/// leaves is swept ([`sweep_stale`], by the link's own time, not the file's).
fn link_backup(path: &Path) -> Option<PathBuf> {
    make_beside(&dir_of(path), &|b| std::fs::hard_link(path, b))
}

/// A copy of the file (or link) at `path`, beside it, where a hard link cannot
/// be had; its read, write and execute bits kept.
fn copy_backup(path: &Path) -> Option<PathBuf> {
    let meta = std::fs::symlink_metadata(path).ok()?;
    let dir = dir_of(path);
    #[cfg(unix)]
    if meta.file_type().is_symlink() {
        let to = std::fs::read_link(path).ok()?;
        return make_beside(&dir, &|b| std::os::unix::fs::symlink(&to, b));
    }
    if !meta.is_file() {
        return None;
    }
    let (mut f, b) = create_temp(&dir).ok()?;
    let copied = std::fs::File::open(path).and_then(|mut from| std::io::copy(&mut from, &mut f)).is_ok();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        f.set_permissions(std::fs::Permissions::from_mode(meta.permissions().mode() & 0o777)).ok();
    }
    if !copied {
        let _ = std::fs::remove_file(&b);
        return None;
    }
    Some(b)
}

/// The first of `names` in `dir` that can be created exclusively (a name that
/// exists, as a file or a link, is passed over), up to [`TEMP_TRIES`] of them.
fn create_first_free(dir: &Path, names: impl Iterator<Item = String>) -> std::io::Result<(std::fs::File, PathBuf)> {
    first_free(dir, names, &|tmp| std::fs::OpenOptions::new().write(true).create_new(true).open(tmp))
}

/// The first of `names` in `dir` that `make` creates (one it refuses as taken,
/// `AlreadyExists`, is passed over), up to [`TEMP_TRIES`] of them: what it made
/// and the path.
fn first_free<T>(
    dir: &Path,
    names: impl Iterator<Item = String>,
    make: &dyn Fn(&Path) -> std::io::Result<T>,
) -> std::io::Result<(T, PathBuf)> {
    let mut last = None;
    for name in names.take(TEMP_TRIES) {
        let tmp = dir.join(name);
        match make(&tmp) {
            Ok(made) => return Ok((made, tmp)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| std::io::Error::other("no free temporary name")))
}

/// The lowercase extension of output `out` (empty for none), refusing a name
/// that is only an extension among `exts` (`.png` alone is a hidden file's
/// name with no extension: meant as `NAME.png`).
pub fn output_extension(out: &Path, exts: &[&str]) -> Result<String> {
    // (a directory is told as one, not by the extension it lacks)
    if std::fs::symlink_metadata(out).is_ok_and(|m| m.is_dir()) {
        bail!("output is a directory: {}", out.display());
    }
    let ext = out.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    let file = out.file_name().map(|n| n.to_string_lossy().to_ascii_lowercase());
    if ext.is_empty() && file.is_some_and(|f| exts.iter().any(|e| f.strip_prefix('.') == Some(*e))) {
        bail!("output needs a name before its extension, got {}", out.display());
    }
    Ok(ext)
}

/// `dir/stem.suffix` for a sibling file of `path` (`out/a.png` + `depth.exr` →
/// `out/a.depth.exr`).
pub fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let stem = path.file_stem().unwrap_or("image".as_ref());
    path.with_file_name(named(stem, suffix))
}

/// The line an interactive `render` ends with (in the place of its progress
/// bar): what it wrote, at what size, in how long. Not printed to a pipe or a
/// file, which get the files only (and `--stats` if asked).
pub fn wrote_line(files: &[&Path], (width, height): (u32, u32), seconds: f64) -> String {
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    format!("wrote {} ({width}x{height} in {seconds:.2} s)", names.join(", "))
}

/// Print [`wrote_line`] where stderr is a terminal.
pub fn tell_wrote(files: &[&Path], size: (u32, u32), seconds: f64) {
    use std::io::IsTerminal as _;
    if std::io::stderr().is_terminal() {
        errln!("{}", wrote_line(files, size, seconds));
    }
}

/// `name.suffix` as a path, byte for byte (`a.b` + `png` → `a.b.png`, where
/// `with_extension` would give `a.png`; a name that is not UTF-8 stays so).
pub fn named(name: &std::ffi::OsStr, suffix: &str) -> PathBuf {
    let mut s = name.to_os_string();
    s.push(".");
    s.push(suffix);
    PathBuf::from(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wrote_line_names_every_file_the_size_and_the_time() {
        let (a, b) = (Path::new("showcase.png"), Path::new("out/showcase.depth.exr"));
        assert_eq!(wrote_line(&[a], (960, 540), 0.314), "wrote showcase.png (960x540 in 0.31 s)");
        assert_eq!(wrote_line(&[a, b], (16, 9), 2.0), "wrote showcase.png, out/showcase.depth.exr (16x9 in 2.00 s)");
    }

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("sdfray-output-{}-{tag}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_dead_process_s_old_temporaries_are_swept_and_nothing_else() {
        let d = scratch("stale");
        // (no process has an id past the kernel's most, 2^22)
        let dead = d.join(".sdfray-4000000000-0123456789abcdef.tmp");
        let ours = d.join(format!(".sdfray-{}-0123456789abcdef.tmp", std::process::id()));
        let init = d.join(".sdfray-1-0123456789abcdef.tmp");
        let others =
            ["a.tmp", ".sdfray-4000000000-xyz.tmp", ".sdfray--0123456789abcdef.tmp", "sdfray-9-0123456789abcdef.tmp"];
        for f in [&dead, &ours, &init].into_iter().cloned().chain(others.iter().map(|n| d.join(n))) {
            std::fs::write(f, b"x").unwrap();
        }
        // too young: kept
        sweep_stale(&d, std::time::Duration::from_secs(3600));
        assert!(dead.exists());
        sweep_stale(&d, std::time::Duration::ZERO);
        assert!(!dead.exists());
        // a live process's (ours, init's) and other names stay
        assert!(ours.exists() && init.exists());
        assert!(others.iter().all(|n| d.join(n).exists()));
        assert_eq!(temp_pid(".sdfray-12-0123456789abcdef.tmp"), Some(12));
        assert_eq!(temp_pid(&temp_name(77, 5)), Some(77));
        assert_eq!(temp_pid(".sdfray-12-0123456789abcdeg.tmp"), None);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_planted_link_or_file_is_passed_over_never_written_through() {
        let d = scratch("planted");
        std::fs::write(d.join("victim"), b"precious").unwrap();
        std::os::unix::fs::symlink(d.join("victim"), d.join("a.tmp")).unwrap();
        std::fs::write(d.join("b.tmp"), b"someone else's").unwrap();
        let names = ["a.tmp", "b.tmp", "c.tmp"].map(String::from);
        let (mut f, tmp) = create_first_free(&d, names.into_iter()).unwrap();
        assert_eq!(tmp, d.join("c.tmp"));
        f.write_all(b"ours").unwrap();
        assert_eq!(std::fs::read(d.join("victim")).unwrap(), b"precious");
        assert_eq!(std::fs::read(d.join("b.tmp")).unwrap(), b"someone else's");
        // every name taken: an error, after a bounded number of tries
        let taken = std::iter::repeat_n(String::from("b.tmp"), 1000);
        assert_eq!(create_first_free(&d, taken).unwrap_err().kind(), std::io::ErrorKind::AlreadyExists);
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// Three temporaries in `d`, holding `new 0`, `new 1` and `new 2`.
    fn new_temps(d: &Path) -> Vec<PathBuf> {
        (0..3)
            .map(|k| {
                let (mut f, t) = create_temp(d).unwrap();
                f.write_all(format!("new {k}").as_bytes()).unwrap();
                t
            })
            .collect()
    }

    #[test]
    fn a_rename_that_fails_part_way_puts_back_the_files_it_replaced() {
        let d = scratch("rollback");
        let (a, b, c) = (d.join("a.png"), d.join("a.depth.exr"), d.join("a.normal.exr"));
        std::fs::write(&a, b"old a").unwrap();
        std::fs::write(&b, b"old b").unwrap();
        let temps = new_temps(&d);
        let targets = [a.as_path(), b.as_path(), c.as_path()];
        // the third rename fails: the first two are undone (the third target is new)
        let calls = std::cell::Cell::new(0);
        let failing = |from: &Path, to: &Path| {
            calls.set(calls.get() + 1);
            if calls.get() == 3 { Err(std::io::Error::other("refused")) } else { std::fs::rename(from, to) }
        };
        let f = place_all(&temps, &targets, &failing).unwrap_err();
        assert_eq!((f.at, f.left()), (2, String::new()));
        assert_eq!(std::fs::read(&a).unwrap(), b"old a");
        assert_eq!(std::fs::read(&b).unwrap(), b"old b");
        assert!(!c.exists());
        // and only the temporary left unrenamed is there besides them (no backup)
        let mut names: Vec<String> =
            std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        assert_eq!(names.len(), 3, "{names:?}");
        assert!(names.iter().filter(|n| n.starts_with(".sdfray-")).count() == 1, "{names:?}");
        // a put-back that fails too keeps the old file under its backup's name, and says so
        let temps = new_temps(&d);
        calls.set(0);
        let twice = |from: &Path, to: &Path| {
            calls.set(calls.get() + 1);
            if [3, 4].contains(&calls.get()) {
                Err(std::io::Error::other("refused"))
            } else {
                std::fs::rename(from, to)
            }
        };
        let f = place_all(&temps, &targets, &twice).unwrap_err();
        // (the put-backs run in reverse: the depth file's failed, the image's worked)
        assert_eq!(f.kept.len(), 1, "{}", f.left());
        let (target, backup) = &f.kept[0];
        assert_eq!(target, &b);
        assert_eq!(std::fs::read(backup).unwrap(), b"old b");
        // (under a name of its own, which no sweep of stale temporaries takes)
        assert_eq!(backup, &d.join("a.depth.exr.old"));
        sweep_stale(&d, std::time::Duration::ZERO);
        assert!(backup.exists());
        assert_eq!(std::fs::read(&a).unwrap(), b"old a");
        assert!(f.left().contains("could not be put back: its old file is"), "{}", f.left());
        for t in temps.iter().chain([backup]) {
            let _ = std::fs::remove_file(t);
        }
        std::fs::write(&b, b"old b").unwrap();
        // all succeeding: every target new, no backup left
        let temps = new_temps(&d);
        place_all(&temps, &targets, &|from, to| std::fs::rename(from, to)).unwrap();
        assert_eq!(std::fs::read(&c).unwrap(), b"new 2");
        let left = std::fs::read_dir(&d).unwrap().filter(|e| {
            let n = e.as_ref().unwrap().file_name();
            n.to_string_lossy().starts_with(".sdfray-")
        });
        assert_eq!(left.count(), 1, "only the failed run's temporary");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn temporary_names_are_short() {
        let d = scratch("names");
        let (_, a) = create_temp(&d).unwrap();
        assert!(a.file_name().unwrap().len() <= 40, "{}", a.display());
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_file_written_over_keeps_its_permissions() {
        use std::os::unix::fs::PermissionsExt;
        let d = scratch("perms");
        let p = d.join("scene.rhai");
        std::fs::write(&p, b"old").unwrap();
        // read-only and setgid: the write still goes through, the mode bits follow,
        // the setgid bit does not
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o2440)).unwrap();
        write_atomic(&p, b"new", &[]).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
        assert_eq!(std::fs::metadata(&p).unwrap().permissions().mode() & 0o7777, 0o440);
        std::fs::remove_dir_all(&d).unwrap();
    }
}

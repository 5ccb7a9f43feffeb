//! Writing files safely: atomically (temporary files in the same directory,
//! then renames), never into a missing directory, never over an input.
//!
//! A render that writes several files (the image and its AOVs) writes every
//! temporary file first and renames only when all of them were written, so a
//! failure part-way leaves every existing output as it was. Rejected: writing
//! and renaming file by file (a failed AOV write would leave a new image beside
//! old AOVs).

use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The directory a file will be written to.
fn dir_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Check, before any work, that `path` can be an output: its directory exists
/// and it is not one of `inputs`.
pub fn check_output(path: &Path, inputs: &[PathBuf]) -> Result<()> {
    let dir = dir_of(path);
    if !dir.is_dir() {
        bail!("output directory does not exist: {}", dir.display());
    }
    if path.file_name().is_none() {
        bail!("output path has no file name: {}", path.display());
    }
    if path.is_dir() {
        bail!("output is a directory: {}", path.display());
    }
    if let Ok(target) = path.canonicalize() {
        for i in inputs {
            if i.canonicalize().is_ok_and(|c| c == target) {
                bail!("refusing to overwrite the input file {}", i.display());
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
        check_output(path, inputs)?;
    }
    let mut temps: Vec<PathBuf> = Vec::new();
    let cleanup = |temps: &[PathBuf]| {
        for t in temps {
            let _ = std::fs::remove_file(t);
        }
    };
    // write every temporary file beside its target
    for (path, bytes) in files {
        let name = path.file_name().context("output path has no file name")?.to_string_lossy().into_owned();
        let tmp = dir_of(path).join(format!(".{name}.{}.tmp", std::process::id()));
        let written = (|| -> Result<()> {
            // (named by the output: the temporary file is ours, not the user's)
            let mut f = std::fs::File::create(&tmp).with_context(|| format!("cannot write {}", path.display()))?;
            temps.push(tmp.clone());
            f.write_all(bytes).with_context(|| format!("cannot write {}", path.display()))?;
            f.sync_all().ok();
            Ok(())
        })();
        if let Err(e) = written {
            cleanup(&temps);
            return Err(e);
        }
    }
    // then rename them all into place
    for (tmp, (path, _)) in temps.iter().zip(files) {
        if let Err(e) = std::fs::rename(tmp, path) {
            cleanup(&temps);
            return Err(e).with_context(|| format!("cannot write {}", path.display()));
        }
    }
    Ok(())
}

/// `dir/stem.suffix` for a sibling file of `path` (`out/a.png` + `depth.exr` →
/// `out/a.depth.exr`).
pub fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "image".into());
    path.with_file_name(format!("{stem}.{suffix}"))
}

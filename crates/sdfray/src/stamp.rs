//! [`Stamp`]: what a file looks like from outside, to notice that it changed
//! without reading it: its size, modification time, status-change time and
//! inode. `render --watch` and the explorer's served file poll it.
//!
//! Rejected: size and modification time alone (a tool that restores the
//! modification time, `touch -r`, `cp -p` or tar, or a coarse clock, hides an
//! edit; the status-change time cannot be set back, and a rename-over save gets
//! a new inode), and reading the whole file on every poll (a render's inputs
//! may be many).

use std::path::Path;
use std::time::SystemTime;

/// A file's stamp; `None` when it cannot be read (missing, say).
pub type Stamp = Option<(u64, SystemTime, i64, i64, u64)>;

/// The stamp of `file` now.
pub fn of(file: &Path) -> Stamp {
    let m = std::fs::metadata(file).ok()?;
    Some(of_meta(&m))
}

/// The stamp in `m`.
pub fn of_meta(m: &std::fs::Metadata) -> (u64, SystemTime, i64, i64, u64) {
    let modified = m.modified().unwrap_or(SystemTime::UNIX_EPOCH);
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        (m.len(), modified, m.ctime(), m.ctime_nsec(), m.ino())
    }
    #[cfg(not(unix))]
    {
        (m.len(), modified, 0, 0, 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_edit_that_keeps_the_size_and_the_modification_time_still_changes_the_stamp() {
        let dir = std::env::temp_dir().join(format!("sdfray-stamp-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("a.rhai");
        std::fs::write(&f, "sphere(1.0)").unwrap();
        let before = of(&f);
        let mtime = std::fs::metadata(&f).unwrap().modified().unwrap();
        // (the status-change clock moves on, whatever the modification time says)
        std::thread::sleep(std::time::Duration::from_millis(20));
        std::fs::write(&f, "sphere(0.9)").unwrap();
        std::fs::File::options().write(true).open(&f).unwrap().set_modified(mtime).unwrap();
        assert_eq!(std::fs::metadata(&f).unwrap().modified().unwrap(), mtime);
        assert_ne!(of(&f), before);
        assert_eq!(of(&dir.join("missing")), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

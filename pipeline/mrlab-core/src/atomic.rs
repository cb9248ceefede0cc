use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::{CoreError, Result};

/// A file that becomes visible under its final name only when [`AtomicFile::commit`] succeeds.
///
/// Data are written to `<dir>/.<name>.<pid>.tmp` in the destination directory (same file system,
/// so the final `rename` is atomic). If the value is dropped without `commit` (an error occurred
/// part-way), the temporary file is removed and any previous file at the destination is left
/// untouched.
///
/// ```
/// # let dir = std::env::temp_dir().join(format!("mrlab-doc-{}", std::process::id()));
/// # std::fs::create_dir_all(&dir).unwrap();
/// use std::io::Write as _;
/// let dest = dir.join("out.txt");
/// let mut f = mrlab_core::AtomicFile::create(&dest).unwrap();
/// f.writer().write_all(b"hello").unwrap();
/// f.commit().unwrap();
/// assert_eq!(std::fs::read(&dest).unwrap(), b"hello");
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
#[derive(Debug)]
pub struct AtomicFile {
    dest: PathBuf,
    tmp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing a new file that will replace `dest` on [`commit`](Self::commit).
    ///
    /// # Errors
    /// Fails when the destination directory cannot be created or the temporary file opened.
    pub fn create(dest: impl AsRef<Path>) -> Result<Self> {
        let dest = dest.as_ref().to_path_buf();
        let tmp = temp_path(&dest)?;
        let file = File::create(&tmp).map_err(|e| CoreError::io("creating", &tmp, e))?;
        Ok(Self { dest, tmp, writer: Some(BufWriter::with_capacity(1 << 20, file)) })
    }

    /// The buffered writer for the temporary file.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        // Invariant: `writer` is only taken by `commit`, which consumes `self`.
        self.writer.as_mut().unwrap_or_else(|| unreachable!("writer taken before commit"))
    }

    /// The final destination path.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// Flushes, syncs and renames the temporary file onto the destination.
    ///
    /// # Errors
    /// Fails when flushing or renaming fails; the temporary file is then removed.
    pub fn commit(mut self) -> Result<PathBuf> {
        let done = self.finish();
        if done.is_err() {
            // the writer is gone, so Drop would not clean up: a failed rename leaves nothing behind
            let _ = std::fs::remove_file(&self.tmp);
        }
        done
    }

    fn finish(&mut self) -> Result<PathBuf> {
        let Some(mut w) = self.writer.take() else {
            return Err(CoreError::io("committing", &self.dest, std::io::Error::other("already committed")));
        };
        w.flush().map_err(|e| CoreError::io("writing", &self.tmp, e))?;
        let file = w.into_inner().map_err(|e| CoreError::io("writing", &self.tmp, e.into_error()))?;
        file.sync_all().map_err(|e| CoreError::io("syncing", &self.tmp, e))?;
        drop(file);
        std::fs::rename(&self.tmp, &self.dest).map_err(|e| CoreError::io("renaming", &self.tmp, e))?;
        Ok(self.dest.clone())
    }
}

/// The temporary path beside `dest` that an atomic write of `dest` uses (`<dir>/.<name>.<pid>.tmp`),
/// after checking that `dest` can be a file: its directory is created, a destination that is a
/// directory (or is written with a trailing `/`) is refused before anything is created, and
/// temporaries of the same destination left by earlier processes that no longer run (killed
/// runs) are removed.
///
/// # Errors
/// [`CoreError::OutputPath`] when `dest` names a directory; an I/O error when its directory
/// cannot be created.
pub fn temp_path(dest: &Path) -> Result<PathBuf> {
    let text = dest.as_os_str().to_string_lossy();
    if text.is_empty() || text.ends_with(std::path::MAIN_SEPARATOR) || text.ends_with('/') || dest.is_dir() {
        return Err(CoreError::OutputPath {
            path: dest.to_path_buf(),
            message: "expected a file path, found a directory".into(),
        });
    }
    let Some(name) = dest.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Err(CoreError::OutputPath {
            path: dest.to_path_buf(),
            message: "expected a file path with a file name".into(),
        });
    };
    let dir = match dest.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if dir.exists() && !dir.is_dir() {
        return Err(CoreError::OutputPath {
            path: dest.to_path_buf(),
            message: format!("{} is a file, not a directory", dir.display()),
        });
    }
    std::fs::create_dir_all(&dir).map_err(|e| CoreError::io("creating directory", &dir, e))?;
    remove_stale(&dir, &name);
    Ok(dir.join(format!(".{name}.{}.tmp", std::process::id())))
}

/// Removes `<dir>/.<name>.<pid>.tmp` files whose process is gone (Linux: no `/proc/<pid>`;
/// elsewhere: older than a day). Only temporaries of this destination are touched.
fn remove_stale(dir: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let prefix = format!(".{name}.");
    let me = std::process::id();
    let proc_fs = Path::new("/proc/self").exists();
    for e in entries.flatten() {
        let file = e.file_name();
        let Some(pid) = file
            .to_str()
            .and_then(|f| f.strip_prefix(&prefix))
            .and_then(|r| r.strip_suffix(".tmp"))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        let gone = if proc_fs {
            pid != me && !Path::new(&format!("/proc/{pid}")).exists()
        } else {
            e.metadata()
                .ok()
                .and_then(|m| m.modified().ok())
                .and_then(|t| t.elapsed().ok())
                .is_some_and(|age| age.as_secs() > 86_400)
        };
        if gone && e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `bytes` to `dest` atomically (temporary file + rename).
///
/// # Errors
/// Fails on any I/O error; `dest` is then unchanged.
pub fn write_atomic(dest: impl AsRef<Path>, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(dest)?;
    let tmp = f.tmp.clone();
    f.writer().write_all(bytes).map_err(|e| CoreError::io("writing", tmp, e))?;
    f.commit().map(|_| ())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dropped_file_leaves_no_trace_and_keeps_old_content() {
        let dir = std::env::temp_dir().join(format!("mrlab-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let dest = dir.join("x.bin");
        write_atomic(&dest, b"old").unwrap();
        {
            let mut f = AtomicFile::create(&dest).unwrap();
            f.writer().write_all(b"partial").unwrap();
            // dropped: simulated failure
        }
        assert_eq!(std::fs::read(&dest).unwrap(), b"old");
        let leftovers: Vec<_> = std::fs::read_dir(&dir).unwrap().filter_map(|e| e.ok()).collect();
        assert_eq!(leftovers.len(), 1, "only the committed file remains");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_directory_destination_is_refused_before_anything_is_created() {
        let dir = std::env::temp_dir().join(format!("mrlab-atomic-dir-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for dest in [dir.join("sub/"), dir.clone(), PathBuf::from(format!("{}/", dir.join("new").display()))] {
            let e = write_atomic(&dest, b"x").expect_err("a directory is not a file");
            assert!(matches!(e, CoreError::OutputPath { .. }) && e.is_bad_input(), "{e}");
            assert!(e.to_string().contains("expected a file path, found a directory"), "{e}");
        }
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().filter_map(|e| e.ok()).map(|e| e.file_name()).collect();
        assert!(left.is_empty(), "nothing created: {left:?}");
        // a parent that is a file
        std::fs::write(dir.join("f"), b"").unwrap();
        let e = write_atomic(dir.join("f/x.csv"), b"x").expect_err("parent is a file");
        assert!(e.is_bad_input() && e.to_string().contains("is a file, not a directory"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn stale_temporaries_of_dead_processes_are_removed_others_kept() {
        let dir = std::env::temp_dir().join(format!("mrlab-atomic-stale-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // pid 4294967295 exceeds every kernel's pid_max: that process cannot be running
        let stale = dir.join(".x.csv.4294967295.tmp");
        let other = dir.join(".y.csv.4294967295.tmp");
        let user = dir.join(".x.csv.notes.tmp");
        for p in [&stale, &other, &user] {
            std::fs::write(p, b"partial").unwrap();
        }
        if Path::new("/proc/self").exists() {
            write_atomic(dir.join("x.csv"), b"1").unwrap();
            assert!(!stale.exists(), "a dead run's temporary of this destination is removed");
            assert!(other.exists(), "another destination's temporary is not ours to remove");
            assert!(user.exists(), "a file that is not of the temporary's shape is kept");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

//! The real external datasets of `../shared/data`, for tests.
//!
//! A user's clone has no `../shared`: tests that need it print `SKIP ...` and pass. In CI that
//! would hide a renamed or missing dataset, so `.ci/run` sets `MRLAB_REQUIRE_SHARED=1`, which
//! turns every such skip into a failure naming the missing path.

use std::path::{Path, PathBuf};

/// Environment variable that turns skips into failures.
pub const REQUIRE_ENV: &str = "MRLAB_REQUIRE_SHARED";

/// Environment variable naming a file every skipped test appends a line to (`make test` sets it
/// and says how many tests skipped, since the test harness hides a passing test's notices).
pub const SKIP_LOG_ENV: &str = "MRLAB_SKIP_LOG";

/// Reports a skipped test: a `SKIP test: why` notice on stderr (shown with `--nocapture`) and,
/// when [`SKIP_LOG_ENV`] names a file, a `test<TAB>why` line appended to it.
pub fn skip(test: &str, why: &str) {
    eprintln!("SKIP {test}: {why}");
    if let Some(log) = std::env::var_os(SKIP_LOG_ENV).filter(|v| !v.is_empty())
        && let Err(e) = append_skip(Path::new(&log), test, why)
    {
        eprintln!("SKIP {test}: could not record the skip in {}: {e}", Path::new(&log).display());
    }
}

/// Appends `test<TAB>why` to `log` in one write (O_APPEND keeps the lines of parallel tests whole).
///
/// # Errors
/// The file cannot be opened for appending or written.
pub fn append_skip(log: &Path, test: &str, why: &str) -> std::io::Result<()> {
    use std::io::Write as _;
    let line = format!("{test}\t{}\n", why.replace(['\t', '\n'], " "));
    std::fs::OpenOptions::new().create(true).append(true).open(log)?.write_all(line.as_bytes())
}

/// `../shared/data` seen from the repository root.
pub fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data")
}

/// True when skips must fail (`MRLAB_REQUIRE_SHARED` set to anything but `0` or empty).
pub fn required() -> bool {
    std::env::var(REQUIRE_ENV).is_ok_and(|v| !v.is_empty() && v != "0")
}

/// `../shared/data/<rel>` when it exists. Otherwise prints a skip notice for `test` and returns
/// `None`, or, with `MRLAB_REQUIRE_SHARED=1`, panics naming the missing path (tests only).
pub fn path(rel: &str, test: &str) -> Option<PathBuf> {
    let p = dir().join(rel);
    if p.exists() {
        return Some(p);
    }
    if required() {
        panic!(
            "{test}: {} is missing and {REQUIRE_ENV} is set (CI must not skip tests that need the shared data)",
            p.display()
        );
    }
    skip(test, &format!("../shared/data/{rel} is not present (a user's clone has no external datasets)"));
    None
}

#[cfg(test)]
mod tests {
    #[test]
    fn each_skip_is_one_whole_line_of_the_log() {
        let log = std::env::temp_dir().join(format!("mrlab-skip-log-{}.txt", std::process::id()));
        let _ = std::fs::remove_file(&log);
        std::thread::scope(|s| {
            for k in 0..8 {
                let log = &log;
                s.spawn(move || super::append_skip(log, &format!("t{k}"), "no\tdata\nhere").unwrap());
            }
        });
        let text = std::fs::read_to_string(&log).unwrap();
        let _ = std::fs::remove_file(&log);
        let mut lines: Vec<&str> = text.lines().collect();
        lines.sort_unstable();
        let want: Vec<String> = (0..8).map(|k| format!("t{k}\tno data here")).collect();
        assert_eq!(lines, want);
    }
}

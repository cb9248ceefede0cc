//! Helpers for the end-to-end tests: locating the `mrlab` binary, the repository, the shared
//! external data, and temporary directories.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository root.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().map(Path::to_path_buf).unwrap_or_default()
}

/// `../shared/data` when present (a user's clone has none); with `MRLAB_REQUIRE_SHARED=1` (CI) a
/// missing folder is a failure, not a skip.
pub fn shared_data() -> Option<PathBuf> {
    let p = repo_root().join("../shared/data");
    if p.is_dir() {
        return Some(p);
    }
    assert!(
        !std::env::var("MRLAB_REQUIRE_SHARED").is_ok_and(|v| !v.is_empty() && v != "0"),
        "{} is missing and MRLAB_REQUIRE_SHARED is set (CI must not skip)",
        p.display()
    );
    None
}

/// `../shared/data/<rel>` when present; a skip notice otherwise, a failure in CI.
pub fn shared_file(rel: &str, test: &str) -> Option<PathBuf> {
    let p = repo_root().join("../shared/data").join(rel);
    if p.exists() {
        return Some(p);
    }
    assert!(
        !std::env::var("MRLAB_REQUIRE_SHARED").is_ok_and(|v| !v.is_empty() && v != "0"),
        "{test}: {} is missing and MRLAB_REQUIRE_SHARED is set (CI must not skip)",
        p.display()
    );
    mrlab_refdata::shared::skip(
        test,
        &format!("../shared/data/{rel} is not present (a user's clone has no external datasets)"),
    );
    None
}

/// The `mrlab` binary: `$MRLAB_BIN`, else the one next to the test executable's `deps/` dir.
pub fn mrlab_bin() -> PathBuf {
    if let Ok(p) = std::env::var("MRLAB_BIN") {
        return PathBuf::from(p);
    }
    let exe = std::env::current_exe().unwrap_or_default();
    let dir = exe.parent().and_then(Path::parent).map(Path::to_path_buf).unwrap_or_default();
    let bin = dir.join(format!("mrlab{}", std::env::consts::EXE_SUFFIX));
    assert!(
        bin.exists(),
        "mrlab binary not found at {} (build it first: cargo build --release -p mrlab, or set MRLAB_BIN)",
        bin.display()
    );
    bin
}

/// Runs `mrlab` with arguments from the repository root.
pub fn mrlab(args: &[&str]) -> Output {
    Command::new(mrlab_bin())
        .args(args)
        .current_dir(repo_root())
        .output()
        .unwrap_or_else(|e| panic!("running mrlab: {e}"))
}

/// A fresh temporary directory, removed on drop.
pub struct TempDir(pub PathBuf);

impl TempDir {
    /// Creates `$TMPDIR/mrlab-e2e-<name>-<pid>`.
    pub fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("mrlab-e2e-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap_or_else(|e| panic!("creating {}: {e}", p.display()));
        Self(p)
    }
    /// The path.
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Prints a skip notice (shows with `--nocapture`) and returns true when the shared data are absent.
pub fn skip_without_shared(test: &str) -> bool {
    if shared_data().is_none() {
        mrlab_refdata::shared::skip(test, "../shared/data is not present (a user's clone has no external datasets)");
        return true;
    }
    false
}

/// Lists every file under `dir`, recursively.
pub fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(files_under(&p));
            } else {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// statsmodels 0.15 OLS of the quadratic model on `tests/corpus/good/ccd_three_blocks.csv`
/// (treatment-coded blocks, printed by `tests/corpus/good/ccd_three_blocks.py`): name, estimate
/// and standard error of every coefficient; 6 residual degrees of freedom.
pub const CCD_THREE_BLOCKS_STATSMODELS: [(&str, f64, f64); 8] = [
    ("Intercept", 80.4751343641, 0.4462746352),
    ("Block[2]", 0.75, 0.6652535524),
    ("Block[3]", 0.6244004673, 0.4933571151),
    ("A", 1.1075672427, 0.2352204089),
    ("B", 0.6734266874, 0.2352204089),
    ("AB", 0.8, 0.4704052981),
    ("A²", -1.8877212153, 0.2467327481),
    ("B²", -1.3125475129, 0.2467327481),
];

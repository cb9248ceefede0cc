//! The real external datasets of `../shared/data`, for tests.
//!
//! A user's clone has no `../shared`: tests that need it print `SKIP ...` and pass. In CI that
//! would hide a renamed or missing dataset, so `.ci/run` sets `MRLAB_REQUIRE_SHARED=1`, which
//! turns every such skip into a failure naming the missing path.

use std::path::{Path, PathBuf};

/// Environment variable that turns skips into failures.
pub const REQUIRE_ENV: &str = "MRLAB_REQUIRE_SHARED";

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
    eprintln!("SKIP {test}: ../shared/data/{rel} is not present (a user's clone has no external datasets)");
    None
}

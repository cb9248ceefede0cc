//! Integration tests of the ingest stage (one test binary, topic modules).
#![allow(clippy::unwrap_used)] // tests may unwrap: a panic is the failure report

mod anton_paar;
mod daq_stream;
mod fixtures;
mod hardening;
mod no_panic;
mod parquet_roundtrip;
mod real_files;
mod sidecars;
mod synth;

use std::path::{Path, PathBuf};

/// Repository root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `../shared/data`, or `None` with a skip notice.
pub fn shared(test: &str) -> Option<PathBuf> {
    mrlab_refdata::shared::path("", test)
}

/// A temp dir unique to a test.
pub fn tmp(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("mrlab-ingest-it-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    std::fs::create_dir_all(&p).expect("tmp dir");
    p
}

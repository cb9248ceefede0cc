//! Chapter reproductions: determinism and the reproduced numbers against the published tables
//! and analytic values.
#![allow(clippy::unwrap_used)] // tests may unwrap: a panic is the failure report

mod ch4;
mod ch6;
mod ch7;
mod ch8;

use std::path::{Path, PathBuf};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn tmp(name: &str) -> PathBuf {
    let p = std::env::temp_dir().join(format!("mrlab-repro-it-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&p);
    std::fs::create_dir_all(&p).unwrap();
    p
}

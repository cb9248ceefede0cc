//! Selection manifests: `mrlab datasets select DIR --where EXPR --manifest FILE` writes the
//! tests an expression selects from an ingest output directory; every fitting command takes the
//! manifest as its input, so a selection is made once and reused.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::index::{DatasetIndex, IndexEntry};
use crate::select::{Filter, Subject};
use crate::{IngestError, Result};

/// The `format` tag a manifest carries.
pub const MANIFEST_FORMAT: &str = "mrlab-selection";

/// One selected test.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ManifestEntry {
    /// Test id.
    pub id: String,
    /// Parquet file, relative to the ingest directory.
    pub file: String,
    /// SHA-256 of the test's source file when it was selected.
    pub source_sha256: String,
}

/// A saved selection.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// Always [`MANIFEST_FORMAT`].
    pub format: String,
    /// The ingest output directory, as given when selecting (a relative path is relative to
    /// the manifest's folder once saved).
    pub dir: PathBuf,
    /// The selection expression (none: every test).
    #[serde(rename = "where")]
    pub filter: Option<String>,
    /// Selected tests, sorted by id.
    pub tests: Vec<ManifestEntry>,
}

/// Selects the entries of an index that a filter accepts (all when none), sorted by id.
pub fn select<'a>(index: &'a DatasetIndex, filter: Option<&Filter>) -> Vec<&'a IndexEntry> {
    let mut v: Vec<&IndexEntry> = index
        .tests
        .iter()
        .filter(|e| filter.is_none_or(|f| f.matches(&Subject { id: &e.id, kind: e.kind, conditions: &e.conditions })))
        .collect();
    v.sort_by(|a, b| a.id.cmp(&b.id));
    v
}

impl Manifest {
    /// The selection of `filter` over the ingest directory `dir`.
    ///
    /// # Errors
    /// A missing or malformed `index.json`.
    pub fn build(dir: &Path, filter: Option<&Filter>) -> Result<Self> {
        let index = load_index(dir)?;
        let tests = select(&index, filter)
            .into_iter()
            .map(|e| ManifestEntry { id: e.id.clone(), file: e.file.clone(), source_sha256: e.source_sha256.clone() })
            .collect();
        Ok(Self {
            format: MANIFEST_FORMAT.into(),
            dir: dir.to_path_buf(),
            filter: filter.map(|f| f.text().to_owned()),
            tests,
        })
    }

    /// True when `path` looks like a manifest (a `.json` file whose `format` is ours).
    pub fn sniff(path: &Path) -> bool {
        path.extension().is_some_and(|e| e == "json")
            && std::fs::read(path)
                .ok()
                .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
                .is_some_and(|v| v["format"] == MANIFEST_FORMAT)
    }

    /// Reads a manifest.
    ///
    /// # Errors
    /// Unreadable file, malformed JSON (with line and column), or another format.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| IngestError::io("reading", path, e))?;
        let m: Self = serde_json::from_slice(&bytes).map_err(|e| IngestError::Parse {
            file: path.to_path_buf(),
            line: e.line(),
            column: e.column(),
            expected: "a selection manifest written by `mrlab datasets select --manifest`".into(),
            found: e.to_string(),
        })?;
        if m.format != MANIFEST_FORMAT {
            return Err(IngestError::Parse {
                file: path.to_path_buf(),
                line: 1,
                column: 1,
                expected: format!("format \"{MANIFEST_FORMAT}\""),
                found: format!("\"{}\"", m.format),
            });
        }
        Ok(m)
    }

    /// Writes the manifest (atomically); a relative `dir` is rewritten relative to the
    /// manifest's folder when both are relative to the working directory.
    ///
    /// # Errors
    /// I/O failures.
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut m = self.clone();
        if let (Ok(dir), Some(parent)) = (std::path::absolute(&self.dir), path.parent()) {
            let parent = std::path::absolute(if parent.as_os_str().is_empty() { Path::new(".") } else { parent })
                .unwrap_or_default();
            m.dir = relative_to(&dir, &parent).unwrap_or(dir);
        }
        let text = serde_json::to_string_pretty(&m)
            .map_err(|e| IngestError::Settings(format!("serialising the manifest: {e}")))?;
        Ok(mrlab_core::write_atomic(path, format!("{text}\n").as_bytes())?)
    }

    /// The Parquet files of the selection, checked against the directory's current index: a
    /// test that was removed, or re-ingested from a changed source, makes the manifest stale.
    ///
    /// # Errors
    /// [`IngestError::Settings`] naming the stale test.
    pub fn files(&self, manifest_path: &Path) -> Result<Vec<PathBuf>> {
        let dir = if self.dir.is_absolute() {
            self.dir.clone()
        } else {
            manifest_path.parent().unwrap_or(Path::new(".")).join(&self.dir)
        };
        let index = load_index(&dir)?;
        self.tests
            .iter()
            .map(|t| match index.tests.iter().find(|e| e.id == t.id) {
                Some(e) if e.source_sha256 == t.source_sha256 => Ok(dir.join(&e.file)),
                Some(_) => Err(IngestError::Settings(format!(
                    "{}: test '{}' was re-ingested from a changed source since the selection was made; select again",
                    manifest_path.display(),
                    t.id
                ))),
                None => Err(IngestError::Settings(format!(
                    "{}: test '{}' is no longer in {}; select again",
                    manifest_path.display(),
                    t.id,
                    dir.display()
                ))),
            })
            .collect()
    }
}

fn load_index(dir: &Path) -> Result<DatasetIndex> {
    if !dir.join(DatasetIndex::FILE).is_file() {
        return Err(IngestError::Settings(format!(
            "{}: no {} (an `mrlab ingest --out` directory was expected)",
            dir.display(),
            DatasetIndex::FILE
        )));
    }
    DatasetIndex::load(dir)
}

/// `target` relative to `base` (both absolute), when they share a root.
fn relative_to(target: &Path, base: &Path) -> Option<PathBuf> {
    let t: Vec<_> = target.components().collect();
    let b: Vec<_> = base.components().collect();
    let common = t.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 {
        return None;
    }
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &t[common..] {
        out.push(c);
    }
    Some(if out.as_os_str().is_empty() { PathBuf::from(".") } else { out })
}

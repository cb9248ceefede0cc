use std::path::{Path, PathBuf};

use mrlab_core::RunInfo;
use mrlab_core::catalog::Catalog;
use mrlab_core::results::DatasetRef;

use crate::{ReproError, Result};

/// Where a reproduction reads and writes.
#[derive(Debug, Clone)]
pub struct Context {
    /// Repository root.
    pub root: PathBuf,
    /// `datasets/`.
    pub datasets_dir: PathBuf,
    /// The dataset catalog.
    pub catalog: Catalog,
    /// Output directory (`reports/`).
    pub out_dir: PathBuf,
    /// Working directory for intermediate files (ingested Parquet), e.g. `build/`.
    pub work_dir: PathBuf,
    /// Version info for provenance.
    pub run: RunInfo,
}

impl Context {
    /// A context rooted at `root` (the repository), writing to `out_dir`.
    ///
    /// # Errors
    /// The catalog is missing or invalid.
    pub fn new(root: &Path, out_dir: &Path, work_dir: &Path) -> Result<Self> {
        let datasets_dir = root.join("datasets");
        let catalog = Catalog::load(&datasets_dir.join("catalog.toml"))?;
        Ok(Self {
            root: root.to_path_buf(),
            datasets_dir,
            catalog,
            out_dir: out_dir.to_path_buf(),
            work_dir: work_dir.to_path_buf(),
            run: RunInfo::detect(root),
        })
    }

    /// Path of a catalogued dataset.
    ///
    /// # Errors
    /// Unknown id.
    pub fn path(&self, id: &str) -> Result<PathBuf> {
        Ok(self.catalog.path_of(id)?)
    }

    /// Provenance reference (path relative to the repository root and sha256) of a dataset file.
    ///
    /// # Errors
    /// Unknown id or unreadable file.
    pub fn dataset_ref(&self, id: &str) -> Result<DatasetRef> {
        let p = self.path(id)?;
        self.file_ref(id, &p)
    }

    /// Provenance reference of any file.
    ///
    /// # Errors
    /// Unreadable file.
    pub fn file_ref(&self, id: &str, p: &Path) -> Result<DatasetRef> {
        let sha256 = mrlab_core::sha256_file(p)?;
        let rel = pathdiff(p, &self.root);
        Ok(DatasetRef { id: id.to_owned(), path: rel, sha256 })
    }

    /// True when the real external datasets (`../shared/data`) are present.
    pub fn has_external(&self, id: &str) -> bool {
        self.catalog.get(id).is_some_and(|d| !self.catalog.files(d).is_empty())
    }

    /// Error for a dataset that should exist.
    pub fn missing(&self, id: &str, message: impl Into<String>) -> ReproError {
        ReproError::Dataset { id: id.to_owned(), message: message.into() }
    }
}

/// `p` relative to `base` when below it (or a sibling such as `../shared`), else as given.
fn pathdiff(p: &Path, base: &Path) -> String {
    let norm = |x: &Path| -> Vec<String> {
        let mut v: Vec<String> = Vec::new();
        for c in x.components() {
            match c {
                std::path::Component::ParentDir => {
                    v.pop();
                }
                std::path::Component::CurDir => {}
                other => v.push(other.as_os_str().to_string_lossy().into_owned()),
            }
        }
        v
    };
    let (pa, ba) = (norm(p), norm(base));
    let common = pa.iter().zip(&ba).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return p.display().to_string();
    }
    let mut parts: Vec<String> = std::iter::repeat_n("..".to_owned(), ba.len() - common).collect();
    parts.extend(pa[common..].iter().cloned());
    parts.join("/")
}

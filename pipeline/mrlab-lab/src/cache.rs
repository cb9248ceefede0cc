//! Units of work cached by the sha256 of their sources and the settings fingerprint.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::results::Reuse;
use crate::{LabError, Result};

/// The cache folder of one output folder.
pub(crate) struct Cache {
    dir: PathBuf,
    /// A baseline's cache folder, read when an entry is not in `dir` (and then copied into it).
    seed: Option<PathBuf>,
    fingerprint: String,
    used: BTreeSet<String>,
    computed: usize,
    reused: BTreeMap<String, usize>,
}

impl Cache {
    pub(crate) fn open(dir: &Path, fingerprint: &str) -> Result<Self> {
        std::fs::create_dir_all(dir).map_err(|e| LabError::Io {
            op: "creating",
            path: dir.to_path_buf(),
            source: e,
        })?;
        Ok(Self {
            dir: dir.to_path_buf(),
            seed: None,
            fingerprint: fingerprint.to_owned(),
            used: BTreeSet::new(),
            computed: 0,
            reused: BTreeMap::new(),
        })
    }

    /// Entries missing here are looked up in `seed` (a baseline's cache folder; never written),
    /// checked as any entry is, and copied here, so that a run into a new folder reuses last
    /// week's work and the new folder still holds everything it used.
    pub(crate) fn seeded_from(mut self, seed: &Path) -> Self {
        let same =
            std::fs::canonicalize(seed).ok().zip(std::fs::canonicalize(&self.dir).ok()).is_some_and(|(a, b)| a == b);
        if seed.is_dir() && !same {
            self.seed = Some(seed.to_path_buf());
        }
        self
    }

    /// The bytes of entry `f`: this folder's, else the seed's (copied here when it parses).
    fn read<T: DeserializeOwned>(&self, f: &str, ok: impl Fn(&T) -> bool) -> Option<T> {
        let parse = |b: &[u8]| serde_json::from_slice::<T>(b).ok().filter(|v| ok(v));
        if let Some(v) = std::fs::read(self.dir.join(f)).ok().and_then(|b| parse(&b)) {
            return Some(v);
        }
        let seed = self.seed.as_ref()?;
        let bytes = std::fs::read(seed.join(f)).ok()?;
        let v = parse(&bytes)?;
        // a copy that cannot be written is only a lost reuse next time
        let _ = mrlab_core::write_atomic(self.dir.join(f), &bytes);
        Some(v)
    }

    fn file(&self, key: &str) -> String {
        format!("{}.json", &mrlab_core::sha256_hex(format!("{}|{key}", self.fingerprint).as_bytes())[..32])
    }

    /// The cached value of `key`, counted as reused work of `stage`.
    pub(crate) fn get<T: DeserializeOwned>(&mut self, stage: &str, key: &str) -> Option<T> {
        self.get_checked(stage, key, |_| true)
    }

    /// The cached value of `key` when it passes `ok` (an entry that fails is a miss, recomputed
    /// and overwritten), counted as reused work of `stage`.
    pub(crate) fn get_checked<T: DeserializeOwned>(
        &mut self,
        stage: &str,
        key: &str,
        ok: impl Fn(&T) -> bool,
    ) -> Option<T> {
        let f = self.file(key);
        let v = self.read(&f, ok)?;
        self.used.insert(f);
        *self.reused.entry(stage.to_owned()).or_default() += 1;
        Some(v)
    }

    /// Stores a computed value.
    pub(crate) fn put<T: Serialize>(&mut self, key: &str, v: &T) -> Result<()> {
        let f = self.file(key);
        let text = serde_json::to_vec(v).map_err(|e| LabError::Settings(format!("serialising a cache entry: {e}")))?;
        mrlab_core::write_atomic(self.dir.join(&f), &text)?;
        self.used.insert(f);
        self.computed += 1;
        Ok(())
    }

    /// A value kept across changes of the inputs (the last global fit of a model, the start of
    /// the next one), not counted as reuse.
    pub(crate) fn latest<T: DeserializeOwned>(&mut self, name: &str) -> Option<T> {
        let f = format!("latest-{name}.json");
        let v = self.read(&f, |_: &T| true);
        self.used.insert(f);
        v
    }

    pub(crate) fn set_latest<T: Serialize>(&mut self, name: &str, v: &T) -> Result<()> {
        let f = format!("latest-{name}.json");
        let text = serde_json::to_vec(v).map_err(|e| LabError::Settings(format!("serialising a cache entry: {e}")))?;
        mrlab_core::write_atomic(self.dir.join(&f), &text)?;
        self.used.insert(f);
        Ok(())
    }

    pub(crate) fn reuse(&self) -> Reuse {
        Reuse {
            computed: self.computed,
            reused: self.reused.values().sum(),
            reused_by_stage: self.reused.iter().map(|(k, v)| (k.clone(), *v)).collect(),
        }
    }

    /// Removes the entries this run did not touch (sources that are gone, older settings).
    pub(crate) fn prune(&self) -> Result<()> {
        let rd = std::fs::read_dir(&self.dir).map_err(|e| LabError::Io {
            op: "listing",
            path: self.dir.clone(),
            source: e,
        })?;
        for e in rd.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.ends_with(".json") && !self.used.contains(&name) {
                let _ = std::fs::remove_file(e.path());
            }
        }
        Ok(())
    }
}

//! The lab run: from a folder of instrument files to re-fitted models and a report.
//!
//! `run` finds every instrument file under the input folder (recursively, sidecars beside
//! them), ingests it into Parquet, groups the tests by kind and runs what applies to each:
//! flow-curve models ranked by AICc and global fits per sample, yield-stress laws of current
//! sweeps, rig analysis with Ceq(I) laws, and the damper model zoo per test and globally (with
//! cross-validation). It writes `report.html`, `results.json`, the Parquet tables and the saved
//! damper models under the output folder, and nothing outside it.
//!
//! A file that cannot be read does not stop the run: it is listed with its location and reason
//! (`strict` makes it an error). Units of work are cached by the sha256 of their source and the
//! settings, so a re-run with one new file recomputes only what depends on it; a global damper
//! model whose training set changed is refined from the previous run's parameters instead of
//! searched again.

mod analyze;
mod cache;
mod compare;
mod doe;
mod error;
mod report;
pub mod results;

use std::path::{Path, PathBuf};

use mrlab_core::Progress;
use mrlab_damper::identify::IdentifySettings;
use mrlab_damper::model::ModelKind;
use mrlab_damper::rig::GroupKey;
use mrlab_ingest::{DatasetIndex, ParsedFile};

pub use analyze::conditions_text;
pub use doe::LAB_TOML;
pub use error::{LabError, Result};
pub use results::LabResults;

/// Folder names inside the output folder.
pub const TABLES_DIR: &str = "tables";
/// Saved damper models.
pub const MODELS_DIR: &str = "models";
/// The cache of units of work.
pub const CACHE_DIR: &str = "cache";

/// Part of every cache key: bump it when a fit, a filter or a cached result type changes, so an
/// output folder written by an older build recomputes instead of reusing stale units (the crate
/// version alone does not change between development builds).
const CACHE_SCHEMA: u32 = 2;

/// Extensions that are documentation or settings, never data.
const IGNORED_EXT: [&str; 9] = ["toml", "md", "pdf", "png", "jpg", "jpeg", "json", "html", "rrd"];

/// What a lab run does.
#[derive(Debug, Clone)]
pub struct LabSettings {
    /// Folder of instrument files (searched recursively).
    pub input_dir: PathBuf,
    /// Output folder.
    pub out_dir: PathBuf,
    /// An earlier run's output folder to compare with.
    pub baseline: Option<PathBuf>,
    /// Fail on the first file that cannot be read instead of skipping it.
    pub strict: bool,
    /// Damper models fitted per rig test.
    pub damper_per_test: Vec<ModelKind>,
    /// Damper models fitted globally (each must also be fitted per test: the global fit starts
    /// from the per-test fits).
    pub damper_global: Vec<ModelKind>,
    /// Global models that are cross-validated.
    pub cross_validated: Vec<ModelKind>,
    /// How cross-validation groups the tests.
    pub cv_key: GroupKey,
    /// Identification settings.
    pub identify: IdentifySettings,
    /// Preprocessing of every rig record before it is analysed and fitted (raw and zero-mean
    /// records end up on the same footing; the report says what each record got).
    pub preprocess: mrlab_damper::Preprocess,
    /// Where a file's sidecar is found when none is beside it (its folder's, the dataset
    /// catalog's).
    pub sidecars: mrlab_ingest::SidecarDefaults,
}

impl LabSettings {
    /// The default analysis of `input_dir` into `out_dir`: per test Bingham, tanh, polynomial,
    /// Bouc-Wen and Spencer; globally tanh and polynomial (cross-validated by amplitude and
    /// frequency) and Spencer (saved for the vehicle simulations).
    pub fn new(input_dir: PathBuf, out_dir: PathBuf) -> Self {
        Self {
            input_dir,
            out_dir,
            baseline: None,
            strict: false,
            damper_per_test: vec![
                ModelKind::Bingham,
                ModelKind::Tanh,
                ModelKind::Polynomial,
                ModelKind::BoucWen,
                ModelKind::Spencer,
            ],
            damper_global: vec![ModelKind::Tanh, ModelKind::Polynomial, ModelKind::Spencer],
            cross_validated: vec![ModelKind::Tanh, ModelKind::Polynomial],
            cv_key: GroupKey::Condition,
            identify: IdentifySettings::default(),
            preprocess: mrlab_damper::Preprocess::default(),
            sidecars: mrlab_ingest::SidecarDefaults::default(),
        }
    }

    /// Checks the settings and folders.
    ///
    /// # Errors
    /// [`LabError::Settings`] naming what is wrong.
    pub fn check(&self) -> Result<()> {
        if !self.input_dir.is_dir() {
            return Err(LabError::Settings(format!(
                "{}: not a folder (expected a folder of instrument files)",
                self.input_dir.display()
            )));
        }
        if let Some(b) = &self.baseline
            && !b.join("results.json").is_file()
        {
            return Err(LabError::Settings(format!(
                "--baseline {}: no results.json (expected the output folder of an earlier `mrlab lab` run)",
                b.display()
            )));
        }
        // the damper stages fit together as the study requires (one check, the study's)
        self.study().check().map_err(|e| LabError::Settings(e.to_string()))?;
        // canonical paths (symlinks and `..` resolved); an output folder that does not exist yet
        // is resolved through its nearest existing parent
        let inp = std::fs::canonicalize(&self.input_dir)
            .unwrap_or_else(|_| std::path::absolute(&self.input_dir).unwrap_or_else(|_| self.input_dir.clone()));
        let out = canonical_future(&self.out_dir);
        if inp == out || inp.starts_with(&out) {
            return Err(LabError::Settings(format!(
                "--out {} contains the input folder: pick an output folder outside it",
                self.out_dir.display()
            )));
        }
        if out.starts_with(&inp) {
            return Err(LabError::Settings(format!(
                "--out {} lies inside the input folder {}: a later run would read its own outputs as instrument files; \
                    pick an output folder outside it",
                self.out_dir.display(),
                self.input_dir.display()
            )));
        }
        Ok(())
    }

    /// The damper study this lab run asks for.
    pub fn study(&self) -> mrlab_damper::study::StudySettings {
        mrlab_damper::study::StudySettings {
            identify: self.identify.clone(),
            per_test: self.damper_per_test.clone(),
            global: self.damper_global.clone(),
            cross_validated: self.cross_validated.clone(),
            cv: vec![self.cv_key],
            svr: None,
            min_global_records: 2,
            strict: false,
            progress_prefix: "lab: ".into(),
        }
    }

    /// A stable fingerprint of everything that changes a fitted result of a given unit of work
    /// (mrlab version, identification settings, cross-validation grouping, preprocessing). Which models run is
    /// not part of it: each cache key names its model, so adding a model reuses the others.
    pub fn fingerprint(&self) -> String {
        let text = format!(
            "mrlab {} | cache {CACHE_SCHEMA} | cv by {:?} | {:?} | preprocess {:?}",
            env!("CARGO_PKG_VERSION"),
            self.cv_key,
            self.identify,
            self.preprocess
        );
        mrlab_core::sha256_hex(text.as_bytes())[..16].to_owned()
    }
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct LabOutcome {
    /// The results (also in `results.json`).
    pub results: LabResults,
    /// `report.html`.
    pub report: PathBuf,
    /// `results.json`.
    pub results_file: PathBuf,
}

/// The canonical form of a path that may not exist yet: its nearest existing ancestor
/// canonicalised, the rest appended.
fn canonical_future(p: &Path) -> PathBuf {
    let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let mut base = abs.as_path();
    let mut rest = Vec::new();
    loop {
        if let Ok(c) = std::fs::canonicalize(base) {
            return rest.iter().rev().fold(c, |acc: PathBuf, part| acc.join(part));
        }
        match (base.parent(), base.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                base = parent;
            }
            _ => return abs,
        }
    }
}

/// Files under `dir`, recursively, in a stable order, without hidden files and without the
/// output folder (when it lies inside). A folder reached again through a symbolic link (a loop,
/// or the same folder twice) is not walked again: the link is listed among the ignored files.
/// Returns (data candidates, ignored files).
fn discover(dir: &Path, out_dir: &Path) -> Result<(Vec<PathBuf>, Vec<PathBuf>)> {
    let out_abs = canonical_future(out_dir);
    let mut data = Vec::new();
    let mut ignored = Vec::new();
    let mut seen: std::collections::BTreeSet<PathBuf> = std::fs::canonicalize(dir).into_iter().collect();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(&d)
            .map_err(|e| LabError::Io { op: "listing", path: d.clone(), source: e })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        entries.sort();
        for p in entries.into_iter().rev() {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            if name.starts_with('.') {
                continue;
            }
            if p.is_dir() {
                let Ok(canon) = std::fs::canonicalize(&p) else {
                    ignored.push(p);
                    continue;
                };
                if canon == out_abs {
                    continue;
                }
                if !seen.insert(canon) {
                    // a symbolic link back to a folder already walked (a loop: `ln -s . a/self`)
                    ignored.push(p);
                    continue;
                }
                stack.push(p);
            } else if p.is_file() {
                let ext = p.extension().map(|e| e.to_string_lossy().to_lowercase()).unwrap_or_default();
                if IGNORED_EXT.contains(&ext.as_str()) || name.starts_with("LICENSE") || name.starts_with("README") {
                    ignored.push(p);
                } else {
                    data.push(p);
                }
            }
        }
    }
    data.sort();
    ignored.sort();
    Ok((data, ignored))
}

/// `p` relative to `base`, with `/` separators.
fn rel(p: &Path, base: &Path) -> String {
    p.strip_prefix(base)
        .unwrap_or(p)
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}

/// Runs the lab analysis.
///
/// # Errors
/// Bad settings; with `strict`, the first unreadable file; I/O failures on the output folder.
pub fn run(s: &LabSettings, progress: &mut dyn Progress) -> Result<LabOutcome> {
    s.check()?;
    let studies = doe::read(&s.input_dir)?;
    let (candidates, ignored) = discover(&s.input_dir, &s.out_dir)?;
    if candidates.is_empty() {
        return Err(LabError::Settings(format!(
            "{}: no instrument files found (searched recursively; sidecars and documentation are not data)",
            s.input_dir.display()
        )));
    }
    // --- ingest every file; one that cannot be read is listed, not fatal
    progress.start("lab: reading files", Some(candidates.len() as u64));
    let mut parsed: Vec<ParsedFile> = Vec::new();
    let mut skipped = Vec::new();
    let mut sidecar_digests: Vec<String> = Vec::new();
    for p in &candidates {
        let sidecar = s.sidecars.read_for(p);
        // a sidecar changes what a file's bytes mean: the cache keys of a run depend on every
        // sidecar applied (an edited sidecar recomputes, it never reuses a stale fit)
        if let Ok(Some(sc)) = &sidecar {
            let text = serde_json::to_string(sc).unwrap_or_default();
            // the distinct sidecars, not per file: a new file read with a known sidecar reuses
            sidecar_digests.push(mrlab_core::sha256_hex(text.as_bytes()));
        }
        match sidecar.and_then(|sc| mrlab_ingest::parse_file(p, None, sc.as_ref(), None)) {
            Ok(mut f) if !f.tests.is_empty() => {
                // the source is recorded relative to the input folder: outputs do not depend
                // on where the folder lives
                f.path = PathBuf::from(rel(p, &s.input_dir));
                parsed.push(f);
            }
            Ok(_) => skipped
                .push(results::Skipped { path: rel(p, &s.input_dir), reason: "no tests found in the file".into() }),
            Err(e) => {
                if s.strict {
                    return Err(LabError::Strict(format!("{e} (--strict: no file may be skipped)")));
                }
                // the reason names the file as the report does (relative to the input folder)
                let r = rel(p, &s.input_dir);
                skipped.push(results::Skipped { reason: e.to_string().replace(&p.display().to_string(), &r), path: r });
            }
        }
        progress.advance(1);
    }
    progress.finish();
    std::fs::create_dir_all(&s.out_dir).map_err(|e| LabError::Io {
        op: "creating",
        path: s.out_dir.clone(),
        source: e,
    })?;
    let tables = s.out_dir.join(TABLES_DIR);
    std::fs::create_dir_all(&tables).map_err(|e| LabError::Io { op: "creating", path: tables.clone(), source: e })?;
    let entries = mrlab_ingest::write_parsed(&mut parsed, &tables, 3, 1 << 20, progress)?;
    let mut index = DatasetIndex::default();
    index.upsert(entries);
    index.save(&tables)?;
    // Parquet files of sources no longer present
    if let Ok(rd) = std::fs::read_dir(&tables) {
        for e in rd.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.ends_with(".parquet") && !index.tests.iter().any(|t| t.file == name) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    sidecar_digests.sort();
    sidecar_digests.dedup();
    let fingerprint = if sidecar_digests.is_empty() {
        s.fingerprint()
    } else {
        let text = format!("{} | sidecars {}", s.fingerprint(), sidecar_digests.join(" "));
        mrlab_core::sha256_hex(text.as_bytes())[..16].to_owned()
    };
    let mut cache = cache::Cache::open(&s.out_dir.join(CACHE_DIR), &fingerprint)?;
    // a baseline seeds the cache: a run into a new folder reuses its unchanged units
    if let Some(b) = &s.baseline {
        cache = cache.seeded_from(&b.join(CACHE_DIR));
    }
    let mut res = analyze::analyze(s, &parsed, &mut cache, progress)?;
    res.settings_fingerprint = fingerprint;
    // DOE run tables named in lab.toml
    for d in &studies {
        match doe::study(&s.input_dir, d) {
            Ok(st) => {
                for t in res.tests.iter_mut().filter(|t| t.source == d.file) {
                    t.analysis = format!("response-surface study of {} ({} model, lab.toml)", d.response, d.model);
                }
                res.doe.push(st);
            }
            Err(e) => res.warnings.push(format!("{} [[doe]] {}: {e}", doe::LAB_TOML, d.file)),
        }
    }
    res.skipped = skipped;
    res.ignored = ignored.iter().map(|p| rel(p, &s.input_dir)).collect();
    res.reuse = cache.reuse();
    if let Some(b) = &s.baseline {
        let old = load_results(&b.join("results.json"))?;
        res.comparison = Some(compare::compare(&old, &res, &b.display().to_string()));
    }
    cache.prune()?;
    let results_file = s.out_dir.join("results.json");
    let text =
        serde_json::to_string_pretty(&res).map_err(|e| LabError::Settings(format!("serialising the results: {e}")))?;
    mrlab_core::write_atomic(&results_file, format!("{text}\n").as_bytes())?;
    let mut page = report::page(&res, s)?;
    for (rel, png) in page.export_figures("figures")? {
        mrlab_core::write_atomic(s.out_dir.join(rel), &png)?;
    }
    let report_path = s.out_dir.join("report.html");
    mrlab_core::write_atomic(&report_path, page.render().as_bytes())?;
    Ok(LabOutcome { results: res, report: report_path, results_file })
}

/// Reads an earlier run's `results.json`.
///
/// # Errors
/// Unreadable or malformed file (with line and column), or another schema version.
pub fn load_results(path: &Path) -> Result<LabResults> {
    let bytes = std::fs::read(path).map_err(|e| LabError::Io { op: "reading", path: path.to_path_buf(), source: e })?;
    let r: LabResults = serde_json::from_slice(&bytes).map_err(|e| {
        LabError::Settings(format!(
            "{}:{}:{}: not the results.json of a `mrlab lab` run: {e}",
            path.display(),
            e.line(),
            e.column()
        ))
    })?;
    if r.format_version != results::FORMAT_VERSION {
        return Err(LabError::Settings(format!(
            "{}: results format {} (this mrlab reads {})",
            path.display(),
            r.format_version,
            results::FORMAT_VERSION
        )));
    }
    Ok(r)
}

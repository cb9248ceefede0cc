//! What a lab run found and fitted, as written to `results.json` (and read back as a baseline).
//!
//! Values that do not exist (an interval at a bound, a criterion with too few points) are
//! `null`, never NaN.

use serde::{Deserialize, Serialize};

/// Schema version of `results.json`.
pub const FORMAT_VERSION: u32 = 1;

/// A finite value or nothing.
pub fn opt(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// One parameter estimate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Name.
    pub name: String,
    /// SI unit.
    pub unit: String,
    /// Value.
    pub value: f64,
    /// Standard error.
    pub std_error: Option<f64>,
    /// 95 % interval, low end.
    pub lo: Option<f64>,
    /// 95 % interval, high end.
    pub hi: Option<f64>,
}

/// One model fitted to one unit of data (a flow curve, a sweep, a rig test, a group).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelResult {
    /// Model name.
    pub model: String,
    /// Parameters.
    pub params: Vec<Estimate>,
    /// Points used.
    pub n: usize,
    /// Root-mean-square error (in the data's unit).
    pub rmse: Option<f64>,
    /// Coefficient of determination.
    pub r2: Option<f64>,
    /// Corrected Akaike criterion.
    pub aicc: Option<f64>,
    /// Akaike weight within the ranking.
    pub weight: Option<f64>,
    /// Normalised RMSE (damper models: RMSE / max|F|).
    pub nrmse: Option<f64>,
}

/// One warning of a fit.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
pub struct FitWarning {
    /// The test (or `global: N tests` for a model over several).
    pub test: String,
    /// The fit (`damper spencer per test`, `flow curve herschel-bulkley`).
    pub fit: String,
    /// The warning.
    pub warning: String,
}

/// A flow curve (shear stress against shear rate) and its models, best first by AICc.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlowCurve {
    /// Test id.
    pub test: String,
    /// Condition key (matches the same conditions across runs).
    pub key: String,
    /// Source file, relative to the input folder.
    pub source: String,
    /// Sample (or the source file when none is named).
    pub group: String,
    /// Magnetic field [A/m] or level code.
    pub field: Option<f64>,
    /// Temperature [K].
    pub temperature_k: Option<f64>,
    /// Points with positive stress.
    pub points: usize,
    /// Models, best first.
    pub fits: Vec<ModelResult>,
    /// Models that failed, with the reason.
    pub failed: Vec<String>,
    /// Measured points (rate [1/s], stress [Pa]) for the plots.
    pub data: Vec<(f64, f64)>,
    /// The best model at 40 log-spaced rates over the data.
    pub best_curve: Vec<(f64, f64)>,
}

/// Global flow-curve fit of one group: shared parameters, a yield stress per curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlowGlobal {
    /// Group (sample).
    pub group: String,
    /// Model.
    pub model: String,
    /// Shared parameters.
    pub shared: Vec<Estimate>,
    /// Yield stress per curve: (test, field, estimate).
    pub yield_stress: Vec<(String, Option<f64>, Estimate)>,
    /// AICc over all points.
    pub aicc: Option<f64>,
    /// RMSE over all points [Pa].
    pub rmse: Option<f64>,
}

/// A current sweep (shear stress against current) and its yield-stress laws.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurrentSweep {
    /// Test id.
    pub test: String,
    /// Condition key.
    pub key: String,
    /// Source file.
    pub source: String,
    /// Laws, best first by AICc.
    pub fits: Vec<ModelResult>,
    /// Measured points (current [A], stress [Pa]).
    pub data: Vec<(f64, f64)>,
}

/// A damper-rig test: cycle metrics and, per model, the per-test fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigTest {
    /// Test id.
    pub test: String,
    /// Condition key.
    pub key: String,
    /// Source file.
    pub source: String,
    /// Constant command (current [A] or voltage [V]); none for a command series.
    pub command: Option<f64>,
    /// Command unit.
    pub command_unit: String,
    /// Fitted excitation frequency [Hz] (sinusoid tests).
    pub frequency_hz: Option<f64>,
    /// Fitted displacement amplitude [m].
    pub amplitude_m: Option<f64>,
    /// Steady cycles used / found.
    pub cycles: (usize, usize),
    /// Cycle metrics: (name, mean, sd).
    pub metrics: Vec<(String, f64, f64)>,
    /// Per-test model fits, in the order of the settings.
    pub models: Vec<ModelResult>,
    /// Why the test has no cycle metrics (a random-excitation record), if so.
    pub note: Option<String>,
    /// What preprocessing removed from the record before it was analysed and fitted.
    #[serde(default)]
    pub preprocessing: String,
}

/// A law of Ceq against the command for one amplitude and frequency.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CeqLaws {
    /// Group label (amplitude and frequency).
    pub group: String,
    /// Points (command, Ceq [N·s/m], sd).
    pub points: Vec<(f64, f64, f64)>,
    /// Laws, best first.
    pub fits: Vec<ModelResult>,
    /// Best law at 30 points over the command range.
    pub best_curve: Vec<(f64, f64)>,
}

/// A global (command-dependent) damper model over all rig tests.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DamperGlobal {
    /// Model name.
    pub model: String,
    /// Tests it was trained on.
    pub training: Vec<String>,
    /// Parameters.
    pub fit: ModelResult,
    /// NRMSE per training test, predicted by the saved model over the window `damper predict`
    /// uses.
    pub per_test_nrmse: Vec<(String, f64)>,
    /// Cross-validation folds: (held-out group, median NRMSE on it).
    pub cross_validation: Vec<(String, f64)>,
    /// Saved model file, relative to the output folder (usable by `damper predict` and
    /// `simulate --damper-model`).
    pub model_file: String,
    /// How it was obtained: "search" (candidate search + local fit), "refined" (local fit from
    /// the previous run's parameters), "reused" (unchanged inputs).
    pub how: String,
}

/// One ANOVA row: source, SS, df, MS, F, p.
pub type AnovaLine = (String, f64, f64, Option<f64>, Option<f64>, Option<f64>);

/// A response-surface study of a DOE run table named in `lab.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DoeStudy {
    /// Run table, relative to the input folder.
    pub file: String,
    /// Key across runs.
    pub key: String,
    /// Response.
    pub response: String,
    /// Factor letters and names (`A = x1`).
    pub factors: Vec<String>,
    /// How each factor was coded.
    pub coding: Vec<String>,
    /// Coefficients (as parameters), R², standard deviation as `rmse`.
    pub fit: ModelResult,
    /// p-value of each coefficient.
    pub p_values: Vec<(String, f64)>,
    /// Adjusted R².
    pub adj_r2: Option<f64>,
    /// Predicted R² (PRESS).
    pub pred_r2: Option<f64>,
    /// Residual degrees of freedom.
    pub df_resid: usize,
    /// ANOVA rows (source, SS, df, MS, F, p), partial sums of squares.
    pub anova: Vec<AnovaLine>,
}

/// A file that could not be read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Skipped {
    /// Path relative to the input folder.
    pub path: String,
    /// The reason, with file:line:column where the parser gave one.
    pub reason: String,
}

/// One input file that was read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputFile {
    /// Path relative to the input folder.
    pub path: String,
    /// SHA-256 of its bytes.
    pub sha256: String,
    /// Format.
    pub format: String,
    /// Tests found.
    pub tests: usize,
    /// Parser warnings.
    pub warnings: Vec<String>,
}

/// A test found, with what the lab run did with it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoundTest {
    /// Test id.
    pub id: String,
    /// Kind.
    pub kind: String,
    /// Source file.
    pub source: String,
    /// Rows.
    pub rows: usize,
    /// Conditions (SI), as text.
    pub conditions: String,
    /// What was run on it.
    pub analysis: String,
}

/// Work done and reused.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Reuse {
    /// Units of work computed in this run.
    pub computed: usize,
    /// Units taken from the cache (same source sha256 and settings).
    pub reused: usize,
    /// Reused units by stage.
    pub reused_by_stage: Vec<(String, usize)>,
}

/// A parameter that moved between the baseline and this run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamChange {
    /// What was fitted (stage and condition key).
    pub unit: String,
    /// Model.
    pub model: String,
    /// Parameter.
    pub param: String,
    /// Unit of the parameter.
    pub param_unit: String,
    /// Baseline value.
    pub old: f64,
    /// This run's value.
    pub new: f64,
    /// Difference in combined standard errors (none without errors).
    pub z: Option<f64>,
    /// "changed beyond its uncertainty", "within its uncertainty", or "no interval".
    pub verdict: String,
}

/// The comparison with a baseline run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// Baseline folder as given.
    pub baseline: String,
    /// Tests (condition keys) new in this run.
    pub added: Vec<String>,
    /// Tests of the baseline not in this run.
    pub removed: Vec<String>,
    /// Parameters of the same model on the same conditions.
    pub params: Vec<ParamChange>,
    /// Rankings whose best model changed: (unit, baseline best, new best).
    pub rankings: Vec<(String, String, String)>,
}

/// Everything a lab run writes to `results.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LabResults {
    /// [`FORMAT_VERSION`].
    pub format_version: u32,
    /// mrlab version.
    pub mrlab_version: String,
    /// Fingerprint of the analysis settings (part of every cache key).
    pub settings_fingerprint: String,
    /// Files read.
    pub files: Vec<InputFile>,
    /// Files skipped.
    pub skipped: Vec<Skipped>,
    /// Documentation and sidecar files not treated as data.
    pub ignored: Vec<String>,
    /// Tests found.
    pub tests: Vec<FoundTest>,
    /// Flow curves.
    pub flow_curves: Vec<FlowCurve>,
    /// Global flow-curve fits (best model per group by AICc).
    pub flow_global: Vec<FlowGlobal>,
    /// Current sweeps.
    pub current_sweeps: Vec<CurrentSweep>,
    /// Rig tests.
    pub rig_tests: Vec<RigTest>,
    /// Ceq laws.
    pub ceq_laws: Vec<CeqLaws>,
    /// Global damper models.
    pub damper_global: Vec<DamperGlobal>,
    /// DOE studies named in `lab.toml`.
    pub doe: Vec<DoeStudy>,
    /// Warnings.
    pub warnings: Vec<String>,
    /// What the fits warned about (estimates at bounds, intervals of zero width or none,
    /// unphysical signs, held-out groups the model does not carry to), by test.
    #[serde(default)]
    pub fit_warnings: Vec<FitWarning>,
    /// Work computed and reused.
    pub reuse: Reuse,
    /// Comparison with the baseline.
    pub comparison: Option<Comparison>,
}

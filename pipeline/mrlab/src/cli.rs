//! Command-line definitions (clap types only; no logic).

use std::path::PathBuf;
use std::sync::LazyLock;

use clap::{Args, Parser, Subcommand, ValueEnum};
use mrlab_core::Choice;
use mrlab_damper::Preprocess;
use mrlab_damper::identify::IdentifySettings;
use mrlab_damper::identify::ParamRanges;
use mrlab_damper::model::{CommandLaw, ModelKind, ParamLaw};
use mrlab_damper::rig::GroupKey;
use mrlab_doe::anova::SsType;
use mrlab_doe::design::{Alpha, DesignKind};
use mrlab_doe::model::ModelSpec;
use mrlab_doe::study::Coding;
use mrlab_doe::transform::Transform;
use mrlab_fit::rheology::{FlowModel, Residuals};
use mrlab_vehicle::comfort::Weighting;
use mrlab_vehicle::control::ControllerKind;
use mrlab_vehicle::quarter::{Integrator, TyreContact};
use mrlab_vehicle::road::RoadClass;
use mrlab_vehicle::thesis::{DamperKind, DamperMode};

/// The value parser of a library's [`Choice`] type: `--help` and the error for an unknown name
/// list the type's own names (with their one-line help), so they are written once, in the library.
#[derive(Clone, Copy)]
pub struct ChoiceParser<T>(std::marker::PhantomData<T>);

/// [`ChoiceParser`] for `T`.
pub fn choice<T: Choice>() -> ChoiceParser<T> {
    ChoiceParser(std::marker::PhantomData)
}

impl<T: Choice> clap::builder::TypedValueParser for ChoiceParser<T> {
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<T, clap::Error> {
        use clap::error::{ContextKind, ContextValue, ErrorKind};
        let s = value.to_string_lossy();
        T::from_name(&s).ok_or_else(|| {
            let mut e = clap::Error::new(ErrorKind::InvalidValue).with_cmd(cmd);
            let arg = arg.map_or_else(|| "...".to_owned(), |a| a.to_string());
            e.insert(ContextKind::InvalidArg, ContextValue::String(arg));
            if let Some(c) = T::suggest(&s) {
                e.insert(ContextKind::SuggestedValue, ContextValue::String(c.name().to_owned()));
            }
            e.insert(ContextKind::InvalidValue, ContextValue::String(s.into_owned()));
            e.insert(
                ContextKind::ValidValue,
                ContextValue::Strings(T::ALL.iter().map(|c| c.name().to_owned()).collect()),
            );
            e
        })
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = clap::builder::PossibleValue> + '_>> {
        Some(Box::new(T::ALL.iter().map(|c| possible_value(*c))))
    }
}

/// A value as `--help` lists it: its name, hidden aliases and its line of help.
fn possible_value<T: Choice>(c: T) -> clap::builder::PossibleValue {
    let p = clap::builder::PossibleValue::new(c.name()).aliases(c.aliases().iter().copied());
    if c.about().is_empty() { p } else { p.help(c.about()) }
}

/// A value of a [`Choice`] type, or `all` of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OneOrAll<T> {
    /// One value.
    One(T),
    /// Every value of [`Choice::ALL`].
    All,
}

impl<T: Choice> OneOrAll<T> {
    /// The values named, in [`Choice::ALL`]'s order for `all`, without repeats.
    pub fn resolve(list: &[Self]) -> Vec<T> {
        if list.contains(&Self::All) {
            return T::ALL.to_vec();
        }
        let mut out = Vec::new();
        for v in list {
            if let Self::One(t) = v
                && !out.contains(t)
            {
                out.push(*t);
            }
        }
        out
    }
}

impl<T: Choice> std::fmt::Display for OneOrAll<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::One(t) => f.write_str(t.name()),
            Self::All => f.write_str("all"),
        }
    }
}

/// [`ChoiceParser`] that also takes `all`.
#[derive(Clone, Copy)]
pub struct OneOrAllParser<T>(std::marker::PhantomData<T>);

/// [`OneOrAllParser`] for `T`.
pub fn one_or_all<T: Choice>() -> OneOrAllParser<T> {
    OneOrAllParser(std::marker::PhantomData)
}

impl<T: Choice> clap::builder::TypedValueParser for OneOrAllParser<T> {
    type Value = OneOrAll<T>;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<OneOrAll<T>, clap::Error> {
        if value.to_string_lossy().trim().eq_ignore_ascii_case("all") {
            return Ok(OneOrAll::All);
        }
        choice::<T>().parse_ref(cmd, arg, value).map(OneOrAll::One).map_err(|mut e| {
            use clap::error::{ContextKind, ContextValue};
            let mut valid: Vec<String> = T::ALL.iter().map(|c| c.name().to_owned()).collect();
            valid.push("all".into());
            e.insert(ContextKind::ValidValue, ContextValue::Strings(valid));
            e
        })
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = clap::builder::PossibleValue> + '_>> {
        let all = clap::builder::PossibleValue::new("all").help("every one of them");
        Some(Box::new(T::ALL.iter().map(|c| possible_value(*c)).chain(std::iter::once(all))))
    }
}

/// Defaults taken from the libraries' own (`Default`, `LabSettings::new`), never restated here.
static IDENTIFY: LazyLock<IdentifySettings> = LazyLock::new(IdentifySettings::default);
/// Appendix B's PSO, with the seed `mrlab optimize` uses unless told.
static PSO: LazyLock<mrlab_optim::pso::PsoSettings> = LazyLock::new(|| mrlab_optim::pso::PsoSettings::appendix_b(2026));
static LAB: LazyLock<mrlab_lab::LabSettings> =
    LazyLock::new(|| mrlab_lab::LabSettings::new(PathBuf::new(), PathBuf::new()));
static SIMULATE: LazyLock<mrlab_vehicle::thesis::InLoopDamper> =
    LazyLock::new(mrlab_vehicle::thesis::InLoopDamper::default);

fn model_list(models: &[ModelKind]) -> String {
    models.iter().map(|m| m.name()).collect::<Vec<_>>().join(",")
}
static LAB_PER_TEST: LazyLock<String> = LazyLock::new(|| model_list(&LAB.damper_per_test));
static LAB_GLOBAL: LazyLock<String> = LazyLock::new(|| model_list(&LAB.damper_global));
static LAB_CV: LazyLock<String> = LazyLock::new(|| model_list(&LAB.cross_validated));

/// mrlab: reproduce the MR fluid / MR damper / semi-active suspension thesis and re-run its
/// analyses on new lab data.
#[derive(Debug, Parser)]
#[command(name = "mrlab", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// Machine-readable JSON on stdout instead of text.
    #[arg(long, global = true)]
    pub json: bool,
    /// No progress bars or warnings on stderr.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// The dataset catalog whose sidecars apply to the files of the datasets it ships (the
    /// channel scaling of a raw DAQ export, the filter a source applied) when a file has no
    /// sidecar of its own (a copy elsewhere is recognised by its bytes). Default:
    /// datasets/catalog.toml under the current folder, else in the checkout that holds the binary,
    /// when present; `none` for no catalog.
    #[arg(long, global = true, value_name = "FILE")]
    pub catalog: Option<PathBuf>,
    #[command(subcommand)]
    pub command: Command,
}

// parsed once per process: the size difference between variants costs nothing
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Read rheometer and damper-rig files into Parquet (one file per test) plus index.json.
    #[command(after_help = "Examples:\n  mrlab ingest ../shared/data/saberi-mr-flowcurves/flowcurves.csv --out \
            build/ingest/saberi\n  mrlab ingest ../shared/data/quiroz-mr-damper/raw/ME5mm3Hz.txt --sidecar \
            datasets/rig/ME5mm3Hz.toml --out build/ingest/rig\n  mrlab ingest raw.txt --channel \
            CHANNEL0=displacement:mm:10 --channel CHANNEL1=force:N:980.665 --levels current=0,0.5,1 --out out/")]
    Ingest(IngestArgs),
    /// Fit rheological models: flow curves (Bingham, Herschel-Bulkley, Casson, bi-viscous) or yield stress vs current.
    #[command(
        subcommand,
        after_help = "Examples:\n  mrlab fit rheology --model all --input \
            ../shared/data/saberi-mr-flowcurves/flowcurves.csv --json\n  mrlab fit yield-current --input \
            datasets/reconstructed/cs_25pct_0p25mm.txt"
    )]
    Fit(FitCommand),
    /// Design of experiments: generate, inspect, fit response surfaces, ANOVA.
    #[command(
        subcommand,
        after_help = "Examples:\n  mrlab doe design --type ccd --factors A:-:0:1,B:-:0:1 --json\n  mrlab doe inspect \
            --input datasets/thesis/table_4_7_doe_fluid.csv --factors gap_mm,particle_pct,current_a"
    )]
    Doe(DoeCommand),
    /// Least-squares regression on any CSV with a term specification.
    #[command(after_help = "Examples:\n  mrlab regress --input datasets/thesis/table_4_7_doe_fluid.csv --response \
            shear_stress_pa --terms \"gap_mm*current_a + particle_pct^2\"\n  mrlab regress --input data.csv --response \
            y --terms \"poly(x,3) + log(t)\" --no-intercept --json")]
    Regress(RegressArgs),
    /// Optimise a fitted model (or the thesis's Table 4.6 functions) with PSO or multi-objective PSO.
    #[command(
        subcommand,
        after_help = "Examples:\n  mrlab optimize pso --objective thesis-shear --maximize --json\n  mrlab optimize \
            mopso --objective thesis-shear --objective thesis-force --maximize"
    )]
    Optimize(OptimizeCommand),
    /// Generate reconstructed instrument files from published fits (labelled as such).
    #[command(after_help = "Examples:\n  mrlab synth rheometer --out datasets/reconstructed\n  mrlab synth rig --out \
            datasets/reconstructed/rig --seed 5")]
    Synth(SynthArgs),
    /// Damper-rig records: per-cycle analysis (peak forces, energy, Ceq, dynamic stiffness, dynamic range).
    #[command(
        subcommand,
        after_help = "Examples:\n  mrlab rig analyze --input ../shared/data/quiroz-mr-damper/preprocessed --where \
            'frequency_hz == 1'\n  mrlab rig analyze --input build/ingest/rig --out build/rig-analysis --json"
    )]
    Rig(RigCommand),
    /// Fitted damper models: predictions and metrics on any record.
    #[command(
        subcommand,
        after_help = "Examples:\n  mrlab damper predict --model spencer.json --input \
            ../shared/data/quiroz-mr-damper/preprocessed/5mm3Hz0x5A.txt"
    )]
    Damper(DamperCommand),
    /// Regenerate chapter reports (HTML, PNG, results JSON) and the index scoreboard.
    #[command(
        after_help = "Examples:\n  mrlab report index --out reports\n  mrlab report ch4 --out reports\n  mrlab report \
            ch8 --out reports            # also writes reports/ch8.rrd\n  mrlab report all --out /tmp/r --no-rrd"
    )]
    Report(ReportArgs),
    /// Random (ISO 8608) road profiles.
    #[command(
        subcommand,
        after_help = "Examples:\n  mrlab road generate --class D --speed 20 --length 500 --seed 1 --out road.csv\n  \
            mrlab road generate --class B --length 200 --tracks=0,0.575,-0.575 --rho 2 --json"
    )]
    Road(RoadCommand),
    /// ISO 2631-1 weighted comfort metrics of an acceleration record (CSV: time, acceleration).
    #[command(
        after_help = "Examples:\n  mrlab comfort --input seat.csv --weighting wk\n  mrlab comfort --input log.csv \
            --column az --weighting wk --json"
    )]
    Comfort(ComfortArgs),
    /// Vehicle simulations (quarter car, three-wheeler), single runs or Monte Carlo sweeps.
    #[command(
        subcommand,
        after_help = "Examples:\n  mrlab simulate quarter-car --controller fuzzy --class D --speed 20 --rrd run.rrd\n  \
            mrlab simulate quarter-car --controller all --realisations 100 --shard 1/4 --out part1.json\n  mrlab \
            simulate merge part1.json part2.json part3.json part4.json --json"
    )]
    Simulate(SimulateCommand),
    /// Open a rerun recording (.rrd) in the rerun viewer.
    #[command(after_help = "Examples:\n  mrlab view reports/ch8.rrd")]
    View(ViewArgs),
    /// Re-fit everything in a folder of instrument files: ingest, flow-curve and yield laws, rig analysis, damper models per test and global, one report.
    #[command(after_help = "Examples:\n  mrlab lab lab-data/2026-12-15 --out lab-out/2026-12-15\n  mrlab lab \
            lab-data/2026-12-22 --out lab-out/2026-12-22 --baseline lab-out/2026-12-15\n  mrlab lab lab-data --out \
            lab-out --strict --json\n\nExit codes: 0 every file was read; 3 the run completed but some files were \
            skipped (listed in the report); 2 bad input (with --strict, the first unreadable file); 1 anything else.")]
    Lab(LabArgs),
    /// MR fluid flow in the damper gap (chapter 7): quasi-steady shear, flow and mixed-mode dampers under x = X cos ωt.
    #[command(
        subcommand,
        after_help = "Examples:\n  mrlab flow simulate --damper mixed --current 0.4 --frequency 2\n  mrlab flow \
            simulate --damper flow --current 0.1 --frequency 3 --amplitude-mm 5 --json\n  mrlab flow simulate --damper \
            my-damper.toml --current 0.3 --frequency 1.5 --out trace.csv"
    )]
    Flow(FlowCommand),
    /// Magnetostatics of the damper piston (2-D axisymmetric FEM, non-linear B-H): flux density in the gap, flux, leakage, inductance, field map.
    #[command(
        subcommand,
        after_help = "Examples:\n  mrlab magnetics solve --geometry thesis-ch7 --current 0.1,0.3,0.5\n  mrlab \
            magnetics solve --geometry datasets/params/ch7/piston.toml --current 0.4 --map field.png --json"
    )]
    Magnetics(MagneticsCommand),
    /// Merge the shard files of one sweep (per-test damper fits, magnetostatic design points) into one file, and optionally a CSV table.
    #[command(
        after_help = "Examples:\n  mrlab fit damper --model spencer --input recs/ --shard 1/4 --out part-1.json   (one \
            per job)\n  mrlab merge part-*.json --out fits.json --csv fits.csv\n  mrlab merge part-1.json part-3.json \
            --out some.json --allow-partial\n\nThe parts must come from the same sweep (same kind, inputs, settings \
            and shard count); a missing or repeated shard is an error (exit 2)."
    )]
    Merge(ShardMergeArgs),
    /// Ingested tests: list them with their conditions, select by condition (and save the selection for other commands).
    #[command(
        subcommand,
        after_help = "Examples:\n  mrlab datasets list build/ingest/rig\n  mrlab datasets select build/ingest/rig \
            --where 'current_a >= 0.5 && frequency_hz == 2' --manifest sel.json\n  mrlab fit damper --input sel.json \
            --model spencer"
    )]
    Datasets(DatasetsCommand),
}

#[derive(Debug, Args)]
pub struct ShardMergeArgs {
    /// Shard files written with --shard/--out.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The merged file (JSON).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the records' scalar results as a CSV table (one row per unit of work).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Merge an incomplete set of shards.
    #[arg(long)]
    pub allow_partial: bool,
}

#[derive(Debug, Args)]
pub struct LabArgs {
    /// Folder of instrument files (searched recursively; sidecars `NAME.toml` or `NAME.ext.toml` beside the files).
    pub input: PathBuf,
    /// Output folder (report.html, results.json, tables/, models/, cache/); nothing is written outside it.
    #[arg(long)]
    pub out: PathBuf,
    /// Output folder of an earlier run to compare with (parameters with their uncertainty, tests added and removed, rankings).
    #[arg(long)]
    pub baseline: Option<PathBuf>,
    /// Fail on the first file that cannot be read (default: skip it and list it in the report, exit 3).
    #[arg(long)]
    pub strict: bool,
    /// Damper models fitted per rig test (comma separated, `all` or `none`; see `mrlab fit damper --help`).
    #[arg(long, value_delimiter = ',', default_value = LAB_PER_TEST.as_str())]
    pub damper_models: Vec<String>,
    /// Damper models fitted globally over all rig tests (each also among --damper-models).
    #[arg(long, value_delimiter = ',', default_value = LAB_GLOBAL.as_str())]
    pub global_models: Vec<String>,
    /// Global models that are cross-validated (`none` for none).
    #[arg(long, value_delimiter = ',', default_value = LAB_CV.as_str())]
    pub cv_models: Vec<String>,
    /// Cross-validation groups: the records held out together.
    #[arg(long, value_parser = choice::<GroupKey>(), default_value_t = LAB.cv_key)]
    pub cv: GroupKey,
}

#[derive(Debug, Subcommand)]
pub enum DatasetsCommand {
    /// List the tests of an ingest output directory with their conditions and row counts.
    #[command(
        after_help = "Examples:\n  mrlab datasets list build/ingest/rig\n  mrlab datasets list reports/lab/tables \
            --where 'kind == \"flow_curve\" && field >= 400' --json"
    )]
    List(DatasetsArgs),
    /// Select tests by condition; print them, or save the selection as a manifest other commands take as --input.
    #[command(
        after_help = "Examples:\n  mrlab datasets select build/ingest/rig --where 'current_a >= 0.5 && frequency_hz == \
            2' --manifest sel.json\n  mrlab rig analyze --input sel.json\n  mrlab fit damper --input sel.json --model \
            spencer --mode global"
    )]
    Select(DatasetsSelectArgs),
}

#[derive(Debug, Args)]
pub struct DatasetsArgs {
    /// An `mrlab ingest --out` (or `mrlab lab --out DIR/tables`) directory.
    pub dir: PathBuf,
    /// Select tests by condition, e.g. 'current_a >= 0.5 && frequency_hz == 2', 'sample == "MRF-35"', 'kind == "flow_curve"'.
    #[arg(long = "where", value_name = "EXPR")]
    pub filter: Option<String>,
}

#[derive(Debug, Args)]
pub struct DatasetsSelectArgs {
    #[command(flatten)]
    pub common: DatasetsArgs,
    /// Write the selection here (JSON manifest; fitting commands accept it as --input).
    #[arg(long)]
    pub manifest: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum RigCommand {
    /// Analyse sinusoid rig tests cycle by cycle (thesis section 5.2.1).
    #[command(
        after_help = "Examples:\n  mrlab rig analyze --input ../shared/data/quiroz-mr-damper/preprocessed\n  mrlab rig \
            analyze --input build/ingest/rig --where 'current_a >= 0.5 && frequency_hz == 1' --out build/rig\n  mrlab \
            rig analyze --input datasets/reconstructed/rig --smooth 20 --json"
    )]
    Analyze(RigAnalyzeArgs),
}

/// Inputs and selection shared by the damper commands.
#[derive(Debug, Args)]
pub struct RigInputs {
    /// Rig records: instrument files (sidecars beside them), ingested Parquet files, or `mrlab
    /// ingest --out` directories; a plain folder of instrument files is read file by file.
    #[arg(long = "input", required = true, num_args = 1..)]
    pub inputs: Vec<PathBuf>,
    /// Select tests by condition, e.g. 'current_a >= 0.5 && frequency_hz == 2' (fields:
    /// current_a, frequency_hz, amplitude_mm, amplitude_m, id, sample, ...).
    #[arg(long = "where", value_name = "EXPR")]
    pub filter: Option<String>,
}

#[derive(Debug, Args)]
pub struct RigAnalyzeArgs {
    #[command(flatten)]
    pub inputs: RigInputs,
    /// Write cycles.parquet (one row per cycle), tests.parquet (per test, joined with the
    /// off-state test for the dynamic range) and analysis.json into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Zero-phase Savitzky-Golay smoothing of force and displacement, cut-off at this multiple
    /// of the excitation frequency (0: none).
    #[arg(value_parser = non_negative_f64, long, value_name = "FACTOR", default_value_t = mrlab_damper::analysis::DEFAULT_SMOOTHING)]
    pub smooth: f64,
    /// Complete cycles dropped at the start of each record.
    #[arg(long, default_value_t = 1)]
    pub transient_cycles: usize,
    /// Keep the mean force (static gas force, load-cell zero) instead of removing it.
    #[arg(long)]
    pub keep_force_offset: bool,
}

#[derive(Debug, Subcommand)]
pub enum DamperCommand {
    /// Predict records with a saved model and report NRMSE, R², energy and peak-force errors.
    #[command(after_help = "Examples:\n  mrlab damper predict --model spencer.json --input \
            ../shared/data/quiroz-mr-damper/preprocessed --where 'amplitude_mm == 25'")]
    Predict(DamperPredictArgs),
}

#[derive(Debug, Args)]
pub struct DamperPredictArgs {
    /// A model saved by `mrlab fit damper --save`.
    #[arg(long)]
    pub model: PathBuf,
    #[command(flatten)]
    pub inputs: RigInputs,
    /// Write the predicted force beside the measured one (CSV: test, sample, time, displacement,
    /// velocity, command, measured and predicted force, whether the sample is scored).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The low-pass filter the records already carry from their source (as at `fit damper`).
    /// Without it, a model whose training records carried a filter applies it to every record.
    #[arg(long, value_name = "FILTER", value_parser = parse_low_pass)]
    pub source_filter: Option<mrlab_damper::LowPass>,
}

#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum FitModeArg {
    /// One model per test.
    PerTest,
    /// One command-dependent model over all tests.
    Global,
}

#[derive(Debug, Args)]
pub struct FitDamperArgs {
    /// Models (comma separated or `all`): bingham, bouc-wen, spencer, dahl, lugre, tanh,
    /// polynomial, svr (data-driven).
    #[arg(long, value_delimiter = ',', default_value = "spencer")]
    pub model: Vec<String>,
    #[command(flatten)]
    pub inputs: RigInputs,
    /// Per test, or one global model whose force parameters depend on the command.
    #[arg(long, value_enum, default_value_t = FitModeArg::PerTest)]
    pub mode: FitModeArg,
    /// Command law of the dependent parameters in a global model.
    #[arg(long, value_parser = choice::<CommandLaw>(), default_value_t = IDENTIFY.law)]
    pub law: CommandLaw,
    /// Command law of one parameter in a global model, over --law: --law's laws, `constant` or
    /// `exponential` (a·exp(λ·u)), e.g. --param-law A=exponential --param-law k0=constant.
    #[arg(long = "param-law", value_name = "NAME=LAW", value_parser = parse_param_law)]
    pub param_law: Vec<(String, ParamLaw)>,
    /// Hold a parameter fixed, e.g. --fix n=2 --fix A=300 (SI units).
    #[arg(long = "fix", value_name = "NAME=VALUE", value_parser = parse_fix)]
    pub fix: Vec<(String, f64)>,
    /// Parameter ranges.
    #[arg(long, value_parser = choice::<ParamRanges>(), default_value_t = IDENTIFY.ranges)]
    pub ranges: ParamRanges,
    /// Cross-validate the global model holding out whole groups.
    #[arg(long, value_name = "KEY", value_parser = choice::<GroupKey>())]
    pub cv: Option<GroupKey>,
    /// No rig inertia term m_e·a in global models.
    #[arg(long)]
    pub no_rig_mass: bool,
    /// Steady cycles per test in the local fit.
    #[arg(long, default_value_t = IDENTIFY.max_cycles)]
    pub cycles: usize,
    /// Seed of the global search.
    #[arg(long, default_value_t = IDENTIFY.seed)]
    pub seed: u64,
    /// Spencer's command filter du/dt = −η (u − command): `none` (the command as recorded), a
    /// value in 1/s, or `fit` (needs a record whose command varies in time).
    #[arg(long, value_name = "none|fit|1/s", default_value_t = IDENTIFY.eta, value_parser = parse_eta)]
    pub eta: mrlab_damper::identify::Eta,
    /// Iterations of the global search (PSO).
    #[arg(long, value_name = "N", default_value_t = IDENTIFY.iterations)]
    pub search_iterations: usize,
    /// Particles of the global search (0: 10 + 3 per free parameter).
    #[arg(long, value_name = "N", default_value_t = IDENTIFY.particles)]
    pub particles: usize,
    /// Iteration limit of the local least-squares fit (Levenberg-Marquardt).
    #[arg(long, value_name = "N", default_value_t = IDENTIFY.lm_max_iter)]
    pub lm_max_iter: usize,
    /// Save the fitted model (one model; one test, or --mode global) as JSON.
    #[arg(long)]
    pub save: Option<PathBuf>,
    /// Fit only shard i/n of the (model, test) pairs (per-test mode; `slurm`: from
    /// SLURM_ARRAY_TASK_ID/MIN/COUNT); needs --out. `mrlab merge` joins the parts.
    #[arg(long, value_name = "i/n|slurm")]
    pub shard: Option<String>,
    /// Write the per-test fits as a shard file (JSON) for `mrlab merge`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Preprocessing of every record before fitting (raw DAQ records then fit like filtered
    /// zero-mean files). A saved model records it; `damper predict` applies the same.
    #[arg(long, value_parser = choice::<Preprocess>(), default_value_t = Preprocess::default())]
    pub preprocess: Preprocess,
    /// The low-pass filter the records already carry from their source, e.g. the Quiroz files'
    /// moving average: `--source-filter moving-average:34ms`. Nothing is filtered; a saved model
    /// records it and `damper predict` applies it to records that do not carry it (a raw DAQ
    /// record), so that they reach the model as its training records did.
    #[arg(long, value_name = "FILTER", value_parser = parse_low_pass, conflicts_with = "low_pass")]
    pub source_filter: Option<mrlab_damper::LowPass>,
    /// Low-pass every record before its offsets are removed (`moving-average:WINDOW`, the window
    /// in s or ms); a saved model records it and `damper predict` applies the same.
    #[arg(long, value_name = "FILTER", value_parser = parse_low_pass)]
    pub low_pass: Option<mrlab_damper::LowPass>,
}

/// Every floating-point option: a finite number (NaN and infinities flowed into results).
fn finite_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("expected a number, found '{s}'"))?;
    if v.is_finite() { Ok(v) } else { Err(format!("expected a finite number, found {v}")) }
}

/// A finite floating-point option that cannot be negative (a cut-off factor, a coherence decay).
fn non_negative_f64(s: &str) -> Result<f64, String> {
    let v = finite_f64(s)?;
    if v >= 0.0 { Ok(v) } else { Err(format!("expected a number of at least 0, found {v}")) }
}

/// A floating-point option whose open end is infinity (an upper limit): anything but NaN.
fn non_nan_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("expected a number, found '{s}'"))?;
    if v.is_nan() { Err("expected a number or inf, found NaN".into()) } else { Ok(v) }
}

fn parse_eta(s: &str) -> Result<mrlab_damper::identify::Eta, String> {
    mrlab_damper::identify::Eta::parse(s)
}

fn parse_low_pass(s: &str) -> Result<mrlab_damper::LowPass, String> {
    mrlab_damper::LowPass::parse(s)
}

/// `NAME=LAW` of `--param-law`.
fn parse_param_law(s: &str) -> Result<(String, ParamLaw), String> {
    let (n, v) = s.split_once('=').ok_or_else(|| "expected NAME=LAW, e.g. A=exponential".to_owned())?;
    let law = ParamLaw::from_name(v).ok_or_else(|| {
        let hint = ParamLaw::suggest(v).map_or_else(String::new, |l| format!(" (did you mean '{l}'?)"));
        format!("'{}' is not a law: expected {}{hint}", v.trim(), ParamLaw::expected())
    })?;
    Ok((n.trim().to_owned(), law))
}

/// `NAME=VALUE` of `--fix` (a finite value in SI units).
fn parse_fix(s: &str) -> Result<(String, f64), String> {
    let (n, v) = s.split_once('=').ok_or_else(|| "expected NAME=VALUE, e.g. n=2".to_owned())?;
    let v: f64 = v.trim().parse().map_err(|_| format!("'{}' is not a number", v.trim()))?;
    if !v.is_finite() {
        return Err(format!("expected a finite value, found {v}"));
    }
    Ok((n.trim().to_owned(), v))
}

#[derive(Debug, Subcommand)]
pub enum RoadCommand {
    /// Generate an ISO 8608 road: harmonic superposition in space (any number of correlated
    /// tracks) or the eq. 8.4 filtered white noise in time at a given speed.
    #[command(
        after_help = "Examples:\n  mrlab road generate --class D --speed 20 --length 500 --seed 1 --out road.csv\n  \
            mrlab road generate --class C --model eq84 --speed 25 --length 1000 --json"
    )]
    Generate(RoadGenerateArgs),
}

#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum RoadModelArg {
    /// Harmonic superposition in space (0.011-8 cycles/m).
    Harmonic,
    /// Eq. 8.4 filtered white noise in time (needs --speed).
    Eq84,
}

#[derive(Debug, Args)]
pub struct RoadGenerateArgs {
    /// ISO 8608 class.
    #[arg(long, value_parser = choice::<RoadClass>())]
    pub class: RoadClass,
    /// Vehicle speed [m/s] (eq84: sets the time step's distance; harmonic: reported only).
    #[arg(value_parser = finite_f64, long, default_value_t = 20.0)]
    pub speed: f64,
    /// Profile length [m].
    #[arg(value_parser = finite_f64, long, allow_negative_numbers = true)]
    pub length: f64,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Road model.
    #[arg(long, value_enum, default_value_t = RoadModelArg::Harmonic)]
    pub model: RoadModelArg,
    /// Sample spacing [m] (harmonic).
    #[arg(value_parser = finite_f64, long, default_value_t = 0.05)]
    pub dx: f64,
    /// Time step [s] (eq84).
    #[arg(value_parser = finite_f64, long, default_value_t = 0.001)]
    pub dt: f64,
    /// Lateral track positions [m], comma separated (harmonic).
    #[arg(value_parser = finite_f64, long, value_delimiter = ',', allow_hyphen_values = true, default_value = "0")]
    pub tracks: Vec<f64>,
    /// Coherence parameter ρ ≥ 0 of exp(−ρ n Δy) between tracks (0: identical tracks).
    #[arg(value_parser = non_negative_f64, long, default_value_t = 2.0)]
    pub rho: f64,
    /// Write the profile as CSV (distance, one height column per track).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct ComfortArgs {
    /// CSV with a header: time column first (s or ms), then acceleration columns (m/s² or g).
    #[arg(long)]
    pub input: PathBuf,
    /// Acceleration column (default: the second column).
    #[arg(long)]
    pub column: Option<String>,
    /// ISO 2631-1 weighting.
    #[arg(long, value_parser = choice::<Weighting>(), default_value_t = Weighting::Wk)]
    pub weighting: Weighting,
}

#[derive(Debug, Subcommand)]
pub enum SimulateCommand {
    /// Two-DOF quarter car (Table 8.5).
    #[command(
        after_help = "Examples:\n  mrlab simulate quarter-car --controller fuzzy --class D --speed 20 --duration 30\n  \
            mrlab simulate quarter-car --controller passive --road-csv road.csv --speed 10 --rrd qc.rrd\n  mrlab \
            simulate quarter-car --controller all --realisations 200 --shard 2/8 --out part2.json"
    )]
    QuarterCar(SimulateArgs),
    /// Six-DOF three-wheeler (Table 8.6).
    #[command(after_help = "Examples:\n  mrlab simulate three-wheeler --controller fuzzy --class B --speed 15 --rrd \
            tw.rrd\n  mrlab simulate three-wheeler --controller passive,fuzzy --realisations 20 --json")]
    ThreeWheeler(SimulateArgs),
    /// Merge shard results of one sweep and summarise them.
    #[command(after_help = "Examples:\n  mrlab simulate merge part*.json --out sweep.json")]
    Merge(MergeArgs),
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Controllers (comma separated, or `all`).
    #[arg(long, value_delimiter = ',', default_value = "fuzzy", value_parser = one_or_all::<ControllerKind>())]
    pub controller: Vec<OneOrAll<ControllerKind>>,
    /// ISO 8608 road classes (random roads; comma separated).
    #[arg(long, value_delimiter = ',', default_value = "D", value_parser = choice::<RoadClass>())]
    pub class: Vec<RoadClass>,
    /// Speed [m/s] (comma separated for sweeps).
    #[arg(value_parser = finite_f64, long, value_delimiter = ',', default_value = "20")]
    pub speed: Vec<f64>,
    /// Simulated time per run [s].
    #[arg(value_parser = finite_f64, long, default_value_t = 30.0)]
    pub duration: f64,
    /// Warm-up left out of the metrics [s].
    #[arg(value_parser = finite_f64, long, default_value_t = 2.0)]
    pub warmup: f64,
    /// Time step and control interval [s].
    #[arg(value_parser = finite_f64, long, default_value_t = 0.001)]
    pub dt: f64,
    /// First road seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Road realisations per (class, speed): more than 1 runs a Monte Carlo sweep.
    #[arg(long, default_value_t = 1)]
    pub realisations: usize,
    /// Most runs (classes × speeds × realisations) a sweep may list; each process holds the
    /// sweep's job list (about 64 bytes a run), so raise it only on a machine with the memory
    /// (1e9 runs: about 64 GB).
    #[arg(long, default_value_t = crate::commands::vehicle::DEFAULT_MAX_RUNS, value_parser = finite_f64)]
    pub max_runs: f64,
    /// Run only shard i of n of the sweep (1-based), e.g. 2/8; `slurm` takes i and n from the
    /// Slurm job array (SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN, SLURM_ARRAY_TASK_COUNT).
    #[arg(long)]
    pub shard: Option<String>,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Measured road instead of a random one: CSV profile (distance, height columns).
    #[arg(long)]
    pub road_csv: Option<PathBuf>,
    /// Measured road from an OpenCRG file (tracks at the vehicle's wheel positions).
    #[arg(long)]
    pub road_crg: Option<PathBuf>,
    /// In-loop damper: how eq. 8.2's force becomes a damper.
    #[arg(long, value_parser = choice::<DamperKind>(), default_value_t = SIMULATE.kind)]
    pub damper: DamperKind,
    /// A damper model fitted on rig records (`mrlab fit damper --save`), used instead of
    /// --damper; the command spans its training range.
    #[arg(long, value_name = "MODEL.json")]
    pub damper_model: Option<PathBuf>,
    /// Damper mode of Table 8.1.
    #[arg(long, value_parser = choice::<DamperMode>(), default_value_t = SIMULATE.mode)]
    pub damper_mode: DamperMode,
    /// Stroke frequency at which eq. 8.2 gives the peak force (bingham, viscous) [Hz].
    #[arg(value_parser = finite_f64, long, default_value_t = SIMULATE.stroke_frequency_hz)]
    pub stroke_frequency: f64,
    /// Off-state viscous damping of the tanh-viscous damper [N·s/m].
    #[arg(value_parser = finite_f64, long, default_value_t = SIMULATE.viscous_n_s_m)]
    pub viscous: f64,
    /// Maximum coil current [A].
    #[arg(value_parser = finite_f64, long, default_value_t = SIMULATE.i_max_a)]
    pub i_max: f64,
    /// Coil time constant [s].
    #[arg(value_parser = finite_f64, long, default_value_t = SIMULATE.tau_s)]
    pub tau: f64,
    /// Integrator.
    #[arg(long, value_parser = choice::<Integrator>(), default_value_t = Integrator::Rk4)]
    pub integrator: Integrator,
    /// Tyre contact.
    #[arg(long, value_parser = choice::<TyreContact>(), default_value_t = TyreContact::default())]
    pub tyre: TyreContact,
    /// Stream traces to this rerun recording (single runs).
    #[arg(long)]
    pub rrd: Option<PathBuf>,
    /// Also stream every run live to a running rerun viewer as it is computed (default URL
    /// rerun+http://127.0.0.1:9876/proxy, the viewer's default); needs --rrd.
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = mrlab_trace::DEFAULT_VIEWER_URL)]
    pub connect: Option<String>,
    /// Start a rerun viewer (the `rerun` executable on PATH) and stream to it live; needs --rrd.
    #[arg(long, conflicts_with = "connect")]
    pub spawn: bool,
    /// Write sweep results (JSON, mergeable) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Shard result files written by `simulate ... --shard i/n --out FILE`.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Write the merged result here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Accept a set of shards that does not cover the whole sweep (otherwise an error).
    #[arg(long)]
    pub allow_partial: bool,
}

#[derive(Debug, Args)]
pub struct ViewArgs {
    /// The recording.
    pub file: PathBuf,
}

#[derive(Debug, Args)]
pub struct IngestArgs {
    /// Input files (format detected from content).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Force the input format.
    #[arg(long, value_parser = choice::<mrlab_ingest::Format>())]
    pub format: Option<mrlab_ingest::Format>,
    /// Sidecar TOML with channel scaling, level labels and conditions (default: FILE.toml next to each input).
    #[arg(long)]
    pub sidecar: Option<PathBuf>,
    /// DAQ channel scaling NAME=QUANTITY:UNIT:SCALE[:OFFSET], e.g. CHANNEL1=force:N:980.665 (repeatable).
    #[arg(long = "channel", value_name = "SPEC")]
    pub channels: Vec<String>,
    /// Split a multi-level rig record at its rests: BY=L1,L2,... with BY one of current|frequency|amplitude.
    #[arg(long, value_name = "SPEC")]
    pub levels: Option<String>,
    /// Condition valid for the whole file, NAME=VALUE (frequency_hz, amplitude_mm, current_a, gap_mm, sample).
    #[arg(long = "condition", value_name = "NAME=VALUE")]
    pub conditions: Vec<String>,
    /// Sampling rate of a rig record with a time column [Hz]: rebuilds t = t0 + i / rate (a
    /// time column printed with fewer digits than its step; a rounded uniform clock is rebuilt
    /// without it, with a warning).
    #[arg(long, value_name = "HZ", value_parser = finite_f64)]
    pub rate: Option<f64>,
    /// The low-pass filter the rig records already carry from their source
    /// (`moving-average:34ms`; a sidecar's `source_filter`): kept with each record, so that a
    /// damper model trained on them applies it to records that do not carry it.
    #[arg(long, value_name = "FILTER")]
    pub source_filter: Option<String>,
    /// Split generic CSV files by these columns (comma separated) instead of automatic detection.
    #[arg(long, value_delimiter = ',')]
    pub group_by: Option<Vec<String>>,
    /// Zstd compression level (1-22).
    #[arg(long, default_value_t = 3)]
    pub zstd_level: i32,
}

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// What to build: index, ch4 ... ch8, or all.
    pub target: String,
    /// Output directory.
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
    /// Working directory for intermediate files.
    #[arg(long, default_value = "build")]
    pub work: PathBuf,
    /// Repository root (where datasets/ lives).
    #[arg(long, default_value = ".")]
    pub root: PathBuf,
    /// Do not write the rerun recording of chapter 8 (OUT/ch8.rrd).
    #[arg(long)]
    pub no_rrd: bool,
}

#[derive(Debug, Args)]
pub struct SynthArgs {
    /// What to generate: `rheometer` (RheoCompass current sweeps from thesis Table 4.5) or
    /// `rig` (chapter-5 damper-rig records from a model calibrated to section 5.4).
    pub what: String,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Base seed (file k uses seed + k).
    #[arg(long, default_value_t = 4501)]
    pub seed: u64,
    /// Table 4.5 CSV.
    #[arg(long, default_value = "datasets/thesis/table_4_5_tau_polynomials.csv")]
    pub table: PathBuf,
    /// `rig`: calibrate without the physical constraints (the yield force may then fall as the
    /// current rises).
    #[arg(long)]
    pub unconstrained: bool,
}

#[derive(Debug, Subcommand)]
pub enum FitCommand {
    /// Fit flow-curve models to every flow curve of an input (Parquet from ingest, an ingest directory, or any instrument file).
    #[command(after_help = "Examples:\n  mrlab fit rheology --model all --input \
            ../shared/data/saberi-mr-flowcurves/flowcurves.csv\n  mrlab fit rheology --model herschel-bulkley --input \
            build/ingest/saberi --rate-min 0.1 --global --json")]
    Rheology(FitRheologyArgs),
    /// Fit yield stress against current (polynomials and saturating laws, ranked by AICc) for every current sweep of an input.
    #[command(after_help = "Examples:\n  mrlab fit yield-current --input datasets/reconstructed/cs_35pct_0p25mm.txt")]
    YieldCurrent(FitYieldArgs),
    /// Fit damper models (Bingham, Bouc-Wen, Spencer, Dahl, LuGre, tanh, polynomial, SVR) to rig records: global search then least squares.
    #[command(after_help = "Examples:\n  mrlab fit damper --model spencer --input \
            ../shared/data/quiroz-mr-damper/preprocessed/10mm1Hz0x5A.txt --save spencer.json\n  mrlab fit damper \
            --model all --input ../shared/data/quiroz-mr-damper/preprocessed --where 'frequency_hz == 1'\n  mrlab fit \
            damper --model bouc-wen --mode global --cv condition --input ../shared/data/quiroz-mr-damper/preprocessed \
            --save bw.json")]
    Damper(Box<FitDamperArgs>),
}

#[derive(Debug, Args)]
pub struct FitRheologyArgs {
    /// Model to fit (`all` fits the four and ranks them by AICc).
    #[arg(long, value_parser = one_or_all::<FlowModel>(), default_value = "all")]
    pub model: OneOrAll<FlowModel>,
    /// Input: a .parquet test, an ingest output directory (index.json), a selection manifest
    /// (`mrlab datasets select --manifest`), or an instrument file.
    #[arg(long)]
    pub input: PathBuf,
    /// Residual definition.
    #[arg(long, value_parser = choice::<Residuals>(), default_value_t = Residuals::Relative)]
    pub residuals: Residuals,
    /// Lowest shear rate used [1/s].
    #[arg(value_parser = finite_f64, long, default_value_t = 0.0)]
    pub rate_min: f64,
    /// Highest shear rate used [1/s].
    #[arg(value_parser = non_nan_f64, long, default_value_t = f64::INFINITY)]
    pub rate_max: f64,
    /// Also fit all curves of each sample together (shared viscous parameters, one yield stress per level).
    #[arg(long)]
    pub global: bool,
    /// Select tests by condition, e.g. 'sample == "MRF-35" && field >= 100000' (see `mrlab datasets list`).
    #[arg(long = "where", value_name = "EXPR")]
    pub filter: Option<String>,
    /// Which tests are fitted: those classified as flow curves at ingest, or `any` test that
    /// holds shear rate and shear stress (a flow curve ingest classified otherwise).
    #[arg(long, value_enum, default_value = "flow-curve")]
    pub kind: FlowKindArg,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FlowKindArg {
    FlowCurve,
    Any,
}

#[derive(Debug, Args)]
pub struct FitYieldArgs {
    /// Input: a .parquet test, an ingest output directory, a selection manifest, or an instrument file.
    #[arg(long)]
    pub input: PathBuf,
    /// Select tests by condition, e.g. 'gap_mm == 0.5'.
    #[arg(long = "where", value_name = "EXPR")]
    pub filter: Option<String>,
}

#[derive(Debug, Subcommand)]
pub enum DoeCommand {
    /// Generate a design as a run table (actual and coded units).
    #[command(after_help = "Examples:\n  mrlab doe design --type ccd --alpha rotatable --factors \
            gap:mm:0.25:1,P:%:25:35,C:A:0.5:2 --center 3,3\n  mrlab doe design --type fractional --factors \
            A:-:0:1,B:-:0:1,C:-:0:1,D:-:0:1 --generators D=ABC --out design.csv")]
    Design(DoeDesignArgs),
    /// Report the structure a run table actually has (levels, type, alpha, centre points, orthogonality, VIFs).
    #[command(after_help = "Examples:\n  mrlab doe inspect --input datasets/thesis/table_4_7_doe_fluid.csv --factors \
            gap_mm,particle_pct,current_a")]
    Inspect(DoeInspectArgs),
    /// Fit a response-surface model (coefficients, intervals, VIFs, fit statistics, Box-Cox, diagnostics).
    #[command(after_help = "Examples:\n  mrlab doe fit --input datasets/thesis/table_4_7_doe_fluid.csv --factors \
            gap_mm,particle_pct,current_a --response shear_stress_pa --model quadratic --coding actual\n  mrlab doe \
            fit ... --transform log10 --json > model.json")]
    Fit(DoeFitArgs),
    /// ANOVA of a response-surface model (sequential or partial SS, lack of fit, R², pred R², adequate precision).
    #[command(after_help = "Examples:\n  mrlab doe anova --input datasets/thesis/table_4_7_doe_fluid.csv --factors \
            gap_mm,particle_pct,current_a --response shear_stress_pa --transform log10 --coding 0.25:1,25:35,0.5:2 \
            --ss-type partial")]
    Anova(DoeFitArgs),
}

#[derive(Debug, Args)]
pub struct DoeDesignArgs {
    /// Design type.
    #[arg(long = "type", value_parser = choice::<DesignKind>())]
    pub kind: DesignKind,
    /// Factors NAME:UNIT:LOW:HIGH, comma separated.
    #[arg(long, value_delimiter = ',')]
    pub factors: Vec<String>,
    /// CCD alpha: rotatable, spherical, orthogonal, face-centred, practical, or a number.
    #[arg(long, default_value = "rotatable")]
    pub alpha: Alpha,
    /// Centre points (CCD: cube,axial; Box-Behnken: one number).
    #[arg(long, value_delimiter = ',', default_value = "3,3")]
    pub center: Vec<usize>,
    /// Fractional generators such as D=ABC (comma separated).
    #[arg(long, value_delimiter = ',')]
    pub generators: Vec<String>,
    /// Put the CCD cube and axial portions in two blocks.
    #[arg(long)]
    pub blocks: bool,
    /// Write the run table to this CSV.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct DoeInspectArgs {
    /// Run table CSV.
    #[arg(long)]
    pub input: PathBuf,
    /// Factor columns, comma separated.
    #[arg(long, value_delimiter = ',')]
    pub factors: Vec<String>,
}

#[derive(Debug, Args)]
pub struct DoeFitArgs {
    /// Run table CSV.
    #[arg(long)]
    pub input: PathBuf,
    /// Factor columns, comma separated.
    #[arg(long, value_delimiter = ',')]
    pub factors: Vec<String>,
    /// Response column.
    #[arg(long)]
    pub response: String,
    /// Polynomial model.
    #[arg(long, value_parser = choice::<ModelSpec>(), default_value_t = ModelSpec::Quadratic)]
    pub model: ModelSpec,
    /// Response transform: none, log10, ln, sqrt, inverse, power:L, boxcox:L.
    #[arg(long, default_value = "none")]
    pub transform: Transform,
    /// Factor coding: `data` (min..max of each factor to -1..1), `actual` (uncoded), or LO:HI,LO:HI,...
    #[arg(long, default_value = "data")]
    pub coding: Coding,
    /// Block column (optional).
    #[arg(long)]
    pub block: Option<String>,
    /// Sum-of-squares type for ANOVA.
    #[arg(long, value_parser = choice::<SsType>(), default_value_t = SsType::Partial)]
    pub ss_type: SsType,
    /// Backward elimination: drop terms with partial p above this (hierarchy kept).
    #[arg(value_parser = finite_f64, long)]
    pub eliminate: Option<f64>,
}

#[derive(Debug, Args)]
pub struct RegressArgs {
    /// Input CSV.
    #[arg(long)]
    pub input: PathBuf,
    /// Response column.
    #[arg(long)]
    pub response: String,
    /// Terms: `x + x^2 + a*b + a:b + log(c) + sqrt(d) + poly(t,3)`.
    #[arg(long)]
    pub terms: String,
    /// Fit without intercept.
    #[arg(long)]
    pub no_intercept: bool,
    /// Response transform: none, log10, ln, sqrt, inverse, power:L, boxcox:L.
    #[arg(long, default_value = "none")]
    pub transform: Transform,
}

#[derive(Debug, Subcommand)]
pub enum OptimizeCommand {
    /// Single-objective PSO (Appendix B semantics), verified on a grid.
    #[command(
        after_help = "Examples:\n  mrlab optimize pso --objective thesis-shear --maximize\n  mrlab optimize pso \
            --model model.json --bounds 0.25:1,25:35,0.5:2 --maximize --seed 7 --json"
    )]
    Pso(PsoArgs),
    /// Multi-objective PSO over two objectives (Pareto archive, knee and compromise).
    #[command(
        after_help = "Examples:\n  mrlab optimize mopso --objective thesis-shear --objective thesis-force --maximize"
    )]
    Mopso(MopsoArgs),
    /// NSGA-II on a benchmark problem with a known front (ZDT1-3): the front, its hypervolume and the exact one.
    #[command(
        after_help = "Examples:\n  mrlab optimize nsga2 --problem zdt1 --evaluations 25000 --seed 1\n  mrlab optimize \
            nsga2 --problem zdt3 --evaluations 10000 --population 60 --json"
    )]
    Nsga2(Nsga2Args),
}

#[derive(Debug, Args)]
pub struct Nsga2Args {
    /// Benchmark problem.
    #[arg(long, value_parser = choice::<mrlab_refdata::functions::Zdt>())]
    pub problem: mrlab_refdata::functions::Zdt,
    /// Decision variables (ZDT: 30 in the original suite).
    #[arg(long, default_value_t = 30)]
    pub variables: usize,
    /// Function evaluations (population × (generations + 1)).
    #[arg(long, default_value_t = 25_000)]
    pub evaluations: usize,
    /// Population size (even, at least 4).
    #[arg(long, default_value_t = 100)]
    pub population: usize,
    /// RNG seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write the offline Pareto set as CSV (x..., f1, f2).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct PsoArgs {
    /// Built-in objective (thesis-shear, thesis-force: Table 4.6 functions of h [mm], P [%], C [A]).
    #[arg(long)]
    pub objective: Option<String>,
    /// Fitted model JSON written by `mrlab doe fit --json` or `mrlab regress --json`.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Bounds LO:HI per variable (default for built-ins: Table 4.4).
    #[arg(long, value_delimiter = ',')]
    pub bounds: Vec<String>,
    /// Maximise instead of minimise.
    #[arg(long)]
    pub maximize: bool,
    /// Particles.
    #[arg(long, default_value_t = PSO.particles)]
    pub particles: usize,
    /// Iterations.
    #[arg(long, default_value_t = PSO.iterations)]
    pub iterations: usize,
    /// Inertia w.
    #[arg(value_parser = finite_f64, long, default_value_t = PSO.w)]
    pub w: f64,
    /// Inertia damping per iteration.
    #[arg(value_parser = finite_f64, long, default_value_t = PSO.w_damp)]
    pub w_damp: f64,
    /// Cognitive coefficient c1.
    #[arg(value_parser = finite_f64, long, default_value_t = PSO.c1)]
    pub c1: f64,
    /// Social coefficient c2.
    #[arg(value_parser = finite_f64, long, default_value_t = PSO.c2)]
    pub c2: f64,
    /// Velocity clamp as a fraction of each range (none by default, as Appendix B).
    #[arg(value_parser = finite_f64, long)]
    pub velocity_clamp: Option<f64>,
    /// RNG seed.
    #[arg(long, default_value_t = PSO.seed)]
    pub seed: u64,
}

#[derive(Debug, Args)]
pub struct MopsoArgs {
    /// Two objectives: built-in names or model JSON paths (repeat the flag).
    #[arg(long, required = true, num_args = 1)]
    pub objective: Vec<String>,
    /// Bounds LO:HI per variable (default for built-ins: Table 4.4).
    #[arg(long, value_delimiter = ',')]
    pub bounds: Vec<String>,
    /// Maximise both objectives.
    #[arg(long)]
    pub maximize: bool,
    /// Iterations.
    #[arg(long, default_value_t = 500)]
    pub iterations: usize,
    /// RNG seed.
    #[arg(long, default_value_t = 2026)]
    pub seed: u64,
    /// Write the front as CSV.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum FlowCommand {
    /// Simulate a damper: force against time and displacement, energy per cycle, C_eq, chamber pressures, warnings.
    #[command(
        after_help = "The damper is one of the thesis's three (Table 7.1: shear, flow, mixed) or a TOML file in the \
            format of datasets/params/ch7/mixed.toml.\n\nExamples:\n  mrlab flow simulate --damper mixed --current 0.4 \
            --frequency 3\n  mrlab flow simulate --damper shear --current 0.2 --frequency 1 --law bi-viscous --json\n  \
            mrlab flow simulate --damper mixed --current 0.4 --frequency 2 --field-from \
            datasets/params/ch7/piston.toml"
    )]
    Simulate(FlowSimulateArgs),
}

#[derive(Debug, Args)]
pub struct FlowSimulateArgs {
    /// shear, flow, mixed (the thesis's Table 7.1 dampers) or a damper TOML file.
    #[arg(long)]
    pub damper: String,
    /// Coil current [A].
    #[arg(value_parser = finite_f64, long, allow_negative_numbers = true)]
    pub current: f64,
    /// Excitation frequency [Hz].
    #[arg(value_parser = finite_f64, long, allow_negative_numbers = true)]
    pub frequency: f64,
    /// Amplitude X of x = X cos ωt [mm].
    #[arg(value_parser = finite_f64, long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub amplitude_mm: f64,
    /// Cycles to simulate.
    #[arg(long, default_value_t = 5)]
    pub cycles: usize,
    /// Samples per cycle.
    #[arg(long, default_value_t = 400)]
    pub steps: usize,
    /// Replace the fluid law.
    #[arg(long, value_parser = choice::<mrlab_flow::fluid::LawKind>())]
    pub law: Option<mrlab_flow::fluid::LawKind>,
    /// Herschel-Bulkley flow index n (with --law herschel-bulkley).
    #[arg(value_parser = finite_f64, long)]
    pub flow_index: Option<f64>,
    /// Bi-viscous pre-yield / plastic viscosity ratio (with --law bi-viscous).
    #[arg(value_parser = finite_f64, long)]
    pub pre_yield_ratio: Option<f64>,
    /// Write the time series (t, x, v, F, pressures, force parts) as CSV.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Take the gap's flux density from the magnetostatic solver instead of the damper file's
    /// B(I) table: `thesis-ch7` or a piston geometry TOML (as for `mrlab magnetics solve`). The
    /// field is the mean over the poles, and the active length becomes the two poles.
    #[arg(long, value_name = "GEOMETRY")]
    pub field_from: Option<String>,
}

#[derive(Debug, Subcommand)]
pub enum MagneticsCommand {
    /// Solve the piston's field at one or more currents.
    #[command(
        after_help = "The geometry is `thesis-ch7` (Table 7.1: 300 turns, SAE 1018 piston, MRF-132DG, steel cylinder \
            of μr 2000) or a TOML file in the format of datasets/params/ch7/piston.toml.\n\nExamples:\n  mrlab \
            magnetics solve --geometry thesis-ch7 --current 0.1,0.2,0.3,0.4,0.5 --json\n  mrlab magnetics solve \
            --geometry piston.toml --current 0.5 --h-mm 0.125 --map b.png\n  mrlab magnetics solve --geometry \
            thesis-ch7 --current 0.4 --h-mm 0.2 --order 2"
    )]
    Solve(MagneticsSolveArgs),
    /// Solve every point of a design (a DOE run table) on a piston: one solve per row, shardable for a job array.
    #[command(
        after_help = "The design is a CSV whose columns name what each run changes, any of: turns, coil_length_mm, \
            coil_depth_mm, gap_mm, flange_mm (the coil window, flanges and gap, as Piston::with_coil: piston radius \
            kept, bore widened by the gap), and current_a (required). Other columns are carried into the \
            output.\n\nExamples:\n  mrlab magnetics sweep --geometry datasets/params/ch6/model3.toml --design runs.csv \
            --out field.json --csv field.csv\n  mrlab magnetics sweep --geometry piston.toml --design runs.csv --shard \
            slurm --out part-$SLURM_ARRAY_TASK_ID.json\n  mrlab merge part-*.json --out field.json --csv field.csv"
    )]
    Sweep(MagneticsSweepArgs),
    /// Write a material's B-H curve as a dense table (CSV: B [T], H [A/m]) sampled from mrlab's monotone interpolant, for another FEM code or a geometry's `{ bh_csv = ... }`.
    #[command(
        after_help = "The material is sae1018 (FEMM's 1018 steel), mrf132dg (Carlson's law at 32 % iron) or a B-H \
            table CSV (checked: B and H increasing, B ≥ μ0 H).\n\nExamples:\n  mrlab magnetics bh-table --material \
            sae1018 --b-max 3.0 --points 3000 --out sae1018_dense.csv\n  mrlab magnetics bh-table --material \
            my_steel.csv --b-max 2.5 --out check.csv"
    )]
    BhTable(MagneticsBhTableArgs),
}

#[derive(Debug, Args)]
pub struct MagneticsBhTableArgs {
    /// sae1018, mrf132dg, or a B-H table CSV.
    #[arg(long)]
    pub material: String,
    /// Largest flux density of the table [T].
    #[arg(value_parser = finite_f64, long, default_value_t = 2.5)]
    pub b_max: f64,
    /// Number of intervals (the table has points + 1 rows, from B = 0).
    #[arg(long, default_value_t = 2500)]
    pub points: usize,
    /// The CSV to write.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
pub struct MagneticsSweepArgs {
    /// `thesis-ch7` or a piston geometry TOML file.
    #[arg(long)]
    pub geometry: String,
    /// The design: a CSV with a header (see above).
    #[arg(long)]
    pub design: PathBuf,
    /// Largest element size in the device as a fraction of each run's gap (default 0.5, at most 0.3 mm).
    #[arg(value_parser = finite_f64, long, default_value_t = 0.5)]
    pub mesh_gap_fraction: f64,
    /// Largest element size in the device [mm].
    #[arg(value_parser = finite_f64, long, default_value_t = 0.3)]
    pub mesh_max_mm: f64,
    /// Element order: 1 (3-node triangles) or 2 (6-node triangles).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=2))]
    pub order: u8,
    /// Solve only shard i/n of the runs (`slurm`: from SLURM_ARRAY_TASK_ID/MIN/COUNT).
    #[arg(long, value_name = "i/n|slurm")]
    pub shard: Option<String>,
    /// The shard file (JSON) for `mrlab merge`; without --shard, the whole design.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the results as CSV (a complete design only: shards are merged first).
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct MagneticsSolveArgs {
    /// `thesis-ch7` or a piston geometry TOML file.
    #[arg(long)]
    pub geometry: String,
    /// Coil current(s) [A], comma separated.
    #[arg(value_parser = finite_f64, long, value_delimiter = ',', allow_negative_numbers = true, required = true)]
    pub current: Vec<f64>,
    /// Largest element size in the device [mm] (default: a fifth of the gap, at most 0.4 mm).
    #[arg(value_parser = finite_f64, long)]
    pub h_mm: Option<f64>,
    /// Element order: 1 (3-node triangles) or 2 (6-node triangles, third-order accurate ψ).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=2))]
    pub order: u8,
    /// Write a map of |B| at the last current (PNG).
    #[arg(long)]
    pub map: Option<PathBuf>,
}

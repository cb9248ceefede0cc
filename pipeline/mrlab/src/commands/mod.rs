//! One module per subcommand; each resolves its arguments into library settings.

mod damper;
mod doe;
mod fit;
mod flow;
mod ingest;
mod lab;
mod magnetics;
mod merge;
mod optimize;
mod regress;
mod report;
mod synth;
pub(crate) mod vehicle;

use crate::cli::{Cli, Command};
use crate::output::Failure;
use crate::progress::Bars;

/// Global options every command sees.
pub struct Global {
    pub json: bool,
    pub progress: Bars,
    /// Where the sidecar of a file without one is found (its folder's, the catalog's).
    pub sidecars: mrlab_ingest::SidecarDefaults,
}

/// The catalog's sidecars: `--catalog FILE` (an error when it cannot be read), `--catalog none`,
/// or datasets/catalog.toml under the current folder, else in the checkout that holds the binary,
/// else in the checkout it was built from, when present (a warning when it cannot be read: a command on a user's own files does not
/// depend on it).
fn sidecars(catalog: Option<&std::path::Path>, quiet: bool) -> Result<mrlab_ingest::SidecarDefaults, Failure> {
    use mrlab_core::catalog::Catalog;
    match catalog {
        Some(p) if p.as_os_str() == "none" => Ok(mrlab_ingest::SidecarDefaults::default()),
        Some(p) => Catalog::load(p)
            .map(mrlab_ingest::SidecarDefaults::from_catalog)
            .map_err(|e| Failure::bad_input(crate::output::BadInput(format!("--catalog {}: {e}", p.display())))),
        None => {
            // the current folder's, else the checkout the binary was built in (target/release/mrlab)
            let here = std::path::PathBuf::from("datasets/catalog.toml");
            let beside_exe = std::env::current_exe()
                .ok()
                .and_then(|e| e.ancestors().skip(1).map(|a| a.join("datasets/catalog.toml")).find(|p| p.is_file()));
            // a binary built into a target folder outside its checkout (CARGO_TARGET_DIR)
            let built_from = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/catalog.toml");
            let Some(p) =
                Some(here).filter(|p| p.is_file()).or(beside_exe).or(Some(built_from).filter(|p| p.is_file()))
            else {
                return Ok(mrlab_ingest::SidecarDefaults::default());
            };
            let p = p.as_path();
            Ok(match Catalog::load(p) {
                Ok(c) => mrlab_ingest::SidecarDefaults::from_catalog(c),
                Err(e) => {
                    if !quiet {
                        eprintln!("warning: {e}: its datasets' sidecars are not used (--catalog FILE or none)");
                    }
                    mrlab_ingest::SidecarDefaults::default()
                }
            })
        }
    }
}

pub fn run(cli: Cli) -> Result<(), Failure> {
    let sidecars = sidecars(cli.catalog.as_deref(), cli.quiet)?;
    let mut g = Global { json: cli.json, progress: Bars::new(cli.quiet), sidecars };
    match cli.command {
        Command::Ingest(a) => ingest::run(a, &mut g),
        Command::Report(a) => report::run(a, &mut g),
        Command::Synth(a) => synth::run(a, &mut g),
        Command::Fit(crate::cli::FitCommand::Damper(a)) => damper::fit(*a, &mut g),
        Command::Fit(c) => fit::run(c, &mut g),
        Command::Rig(crate::cli::RigCommand::Analyze(a)) => damper::analyze(a, &mut g),
        Command::Damper(crate::cli::DamperCommand::Predict(a)) => damper::predict(a, &mut g),
        Command::Doe(c) => doe::run(c, &mut g),
        Command::Regress(a) => regress::run(a, &mut g),
        Command::Optimize(c) => optimize::run(c, &mut g),
        Command::Road(c) => vehicle::road(c, &mut g),
        Command::Comfort(a) => vehicle::comfort(a, &mut g),
        Command::Simulate(c) => vehicle::simulate(c, &mut g),
        Command::View(a) => vehicle::view(a, &mut g),
        Command::Lab(a) => lab::lab(a, &mut g),
        Command::Datasets(c) => lab::datasets(c, &mut g),
        Command::Flow(crate::cli::FlowCommand::Simulate(a)) => flow::simulate(a, &mut g),
        Command::Magnetics(crate::cli::MagneticsCommand::Solve(a)) => magnetics::solve(a, &mut g),
        Command::Magnetics(crate::cli::MagneticsCommand::Sweep(a)) => magnetics::sweep(a, &mut g),
        Command::Magnetics(crate::cli::MagneticsCommand::BhTable(a)) => magnetics::bh_table(a, &mut g),
        Command::Merge(a) => merge::run(a, &mut g),
    }
}

/// A piston geometry named on the command line: `thesis-ch7` or a TOML file (`flag` names the
/// option in the error).
pub(crate) fn piston_arg(flag: &str, name: &str) -> Result<mrlab_magnetics::piston::Piston, Failure> {
    if name == "thesis-ch7" {
        return Ok(mrlab_magnetics::piston::Piston::thesis_ch7());
    }
    let p = std::path::Path::new(name);
    if !p.exists() {
        return Err(Failure::bad_input(crate::output::BadInput(format!(
            "{flag} {name}: neither thesis-ch7 nor an existing geometry TOML file"
        ))));
    }
    Ok(mrlab_magnetics::piston::read(p).map_err(anyhow::Error::from)?)
}

/// The shard a `--shard` option names (`i/n`, or `slurm` from the job-array variables), the
/// whole sweep without one.
pub(crate) fn shard_arg(spec: Option<&str>) -> Result<mrlab_core::Shard, Failure> {
    match spec {
        Some(s) => Ok(mrlab_core::Shard::resolve(s, &|n| std::env::var(n).ok()).map_err(anyhow::Error::from)?),
        None => Ok(mrlab_core::Shard::ALL),
    }
}

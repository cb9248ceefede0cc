//! # mrlab-core
//!
//! Brief overview: the small shared vocabulary every mrlab stage uses.
//!
//! * [`units`] parses unit strings found in instrument exports (`[Pa]`, `mPa·s`, `kA/m`, ...) into a
//!   conversion to SI base units; every stage works in SI internally.
//! * [`AtomicFile`] / [`write_atomic`] write outputs through a temporary file that is renamed on
//!   success, so a failing stage never leaves a partial or corrupted output behind.
//! * [`sha256_file`] / [`sha256_hex`] give the content hashes used in provenance.
//! * [`Observe`] / [`IterState`] / [`Cost`] / [`MultiCost`] are the one vocabulary of every fitter
//!   and optimiser (a global search and a local fit of the same problem report to the same
//!   observer; the multi-objective ones search a [`MultiCost`]).
//! * [`Progress`] is the observer trait stages use to report progress and warnings; the binary
//!   implements it with progress bars, tests use [`NullProgress`].
//! * [`results`] holds the machine-readable "published vs reproduced" schema shared by the chapter
//!   reproductions, the HTML reports and the scoreboard.
//! * [`catalog`] reads and validates `datasets/catalog.toml`.
//! * [`shard`] splits a sweep into shards for a job array and merges them back.
//! * [`par::par_map`] runs independent items on every core, in order, panics as errors.
//! * [`table::CsvTable`] reads a CSV table as printed (the thesis tables).
//! * [`trace::TraceSet`] / [`trace::TraceObserver`]: simulation traces as plain columns and the
//!   observer simulators stream them to (the rerun writer in `mrlab-trace` is one).
//! * [`Choice`]: an option picked by name from a fixed set (a command law, a road class), owned by
//!   the library that uses it; the binary lists its names in `--help` and in its errors.
//! * [`RunInfo`] captures mrlab version and git commit for provenance footers.

mod atomic;
pub mod catalog;
mod choice;
mod error;
pub mod filter;
mod hash;
mod observer;
pub mod par;
mod provenance;
pub mod results;
pub mod shard;
pub mod table;
pub mod trace;
pub mod units;

pub use atomic::{AtomicFile, temp_path, write_atomic};
pub use choice::Choice;
pub use error::{CoreError, Result};
pub use hash::{sha256_file, sha256_hex};
pub use observer::{Cost, CostHistory, IterState, MultiCost, NullProgress, Observe, Progress, Warning, WarningLog};
pub use provenance::RunInfo;
pub use shard::Shard;

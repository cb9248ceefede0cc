//! Integration tests of the DOE stage against NIST StRD certified values, the R rsm results on
//! the ChemReact CCD, and design properties.
#![allow(clippy::unwrap_used)] // tests may unwrap: a panic is the failure report

mod designs;
mod nist_anova;
mod nist_linear;
mod no_panic;
mod options;
mod rsm_chemreact;

use std::path::PathBuf;

/// `../shared/data/<rel>` or `None` with a skip notice (a failure in CI).
pub fn shared(rel: &str) -> Option<PathBuf> {
    mrlab_refdata::shared::path(rel, "mrlab-doe")
}

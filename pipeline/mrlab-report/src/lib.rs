//! # mrlab-report
//!
//! Brief overview: the self-contained, notebook-style HTML reports.
//!
//! * [`Page`] is one chapter page: sections of [`Block`]s (paragraphs of [`Inline`] text,
//!   equations, [`Table`]s, figures, "published vs reproduced" tables) and a provenance footer.
//!   Every string is HTML-escaped when rendered; raw markup can only come from `&'static str`
//!   literals in mrlab's own code, never from input files.
//! * [`plot`] renders PNG figures with plotters and an embedded DejaVu Sans font (no system
//!   fonts needed), returned as bytes that pages embed as `data:` URIs.
//! * [`scoreboard`] builds `index.html` from `published_claims.csv` and the chapters'
//!   `results/chN.json` files.
//!
//! Pages make no network requests: CSS is inline, images are embedded.

mod error;
mod html;
pub mod plot;
pub mod scoreboard;

pub use error::{ReportError, Result};
pub use html::{
    Block, Cell, Inline, Page, Section, Table, claims_table, escape, fmt_num, fmt_sig, t, verdict_cell, verdict_legend,
};

//! # mrlab-repro
//!
//! Brief overview: the chapter reproductions. Each chapter module reads its inputs from the
//! dataset catalog, runs the stage libraries (`mrlab-fit`, `mrlab-doe`, `mrlab-optim`,
//! `mrlab-vehicle`), compares every reproduced number with the published one, and returns a
//! [`ChapterOutput`]: the HTML [`Page`](mrlab_report::Page) and the machine-readable
//! [`ChapterResults`]. [`write_chapter`] stores both atomically; [`write_index`] builds the
//! scoreboard from whatever chapter results exist.

mod ch4;
mod ch5;
mod ch6;
mod ch7;
mod ch8;
mod chapter;
mod context;
mod error;

use std::collections::BTreeMap;

pub use context::Context;
pub use error::{ReproError, Result};
use mrlab_core::results::{ChapterResults, read_claims};
use mrlab_report::Page;

/// A built chapter.
#[derive(Debug, Clone)]
pub struct ChapterOutput {
    /// The HTML page.
    pub page: Page,
    /// The compared numbers.
    pub results: ChapterResults,
    /// Extra files to write next to the page (relative path, bytes).
    pub extra_files: Vec<(String, Vec<u8>)>,
}

/// Chapters this version can build.
pub const BUILT_CHAPTERS: [u32; 5] = [4, 5, 6, 7, 8];

/// Where chapter 5 saves the global Spencer model of the real Quiroz et al. damper (relative
/// to the reports directory); chapter 8 runs it in the vehicle (`datasets/params/ch8.toml`).
pub const QUIROZ_MODEL: &str = "models/quiroz_spencer_global.json";

/// Builds one chapter.
///
/// # Errors
/// [`ReproError::UnknownChapter`] for a chapter that is not built yet, or any stage error.
pub fn build_chapter(ctx: &Context, chapter: u32, progress: &mut dyn mrlab_core::Progress) -> Result<ChapterOutput> {
    build_chapter_with_traces(ctx, chapter, progress, &mut mrlab_core::trace::NullTrace)
}

/// Builds one chapter, streaming simulation traces (chapter 8) to `traces`.
///
/// # Errors
/// As [`build_chapter`].
pub fn build_chapter_with_traces(
    ctx: &Context,
    chapter: u32,
    progress: &mut dyn mrlab_core::Progress,
    traces: &mut dyn mrlab_core::trace::TraceObserver,
) -> Result<ChapterOutput> {
    match chapter {
        4 => ch4::build(ctx, progress),
        5 => ch5::build(ctx, progress),
        6 => ch6::build(ctx, progress),
        7 => ch7::build(ctx, progress),
        8 => ch8::build(ctx, progress, traces),
        _ => Err(ReproError::UnknownChapter { chapter, built: BUILT_CHAPTERS.to_vec() }),
    }
}

/// The claims of `published_claims.csv` for one chapter.
///
/// # Errors
/// Unreadable claims file.
pub fn chapter_claims(ctx: &Context, chapter: u32) -> Result<Vec<mrlab_core::results::Claim>> {
    let all = mrlab_core::results::read_claims(&ctx.datasets_dir.join("thesis/published_claims.csv"))?;
    Ok(all.into_iter().filter(|c| c.chapter == chapter).collect())
}

/// Writes `chN.html`, `results/chN.json` and extra files into `ctx.out_dir`, each atomically.
///
/// # Errors
/// I/O failures.
pub fn write_chapter(ctx: &Context, chapter: u32, out: &ChapterOutput) -> Result<()> {
    for (rel, bytes) in &out.extra_files {
        mrlab_core::write_atomic(ctx.out_dir.join(rel), bytes)?;
    }
    mrlab_core::write_atomic(
        ctx.out_dir.join("results").join(format!("ch{chapter}.json")),
        out.results.to_json().as_bytes(),
    )?;
    // every figure also as a PNG file a user can take into a paper; captions name the file
    // (the chapter's folder is emptied first, so a renamed figure leaves no stale file)
    let _ = std::fs::remove_dir_all(ctx.out_dir.join(format!("figures/ch{chapter}")));
    let mut page = out.page.clone();
    for (rel, png) in page.export_figures(&format!("figures/ch{chapter}"))? {
        mrlab_core::write_atomic(ctx.out_dir.join(rel), &png)?;
    }
    mrlab_core::write_atomic(ctx.out_dir.join(format!("ch{chapter}.html")), page.render().as_bytes())?;
    Ok(())
}

/// Builds `index.html` from `published_claims.csv` and every `results/chN.json` present.
///
/// # Errors
/// Unreadable claims or results files.
pub fn write_index(ctx: &Context) -> Result<()> {
    let claims_path = ctx.datasets_dir.join("thesis/published_claims.csv");
    let claims = read_claims(&claims_path)?;
    let mut chapters = BTreeMap::new();
    for n in 4..=8u32 {
        let p = ctx.out_dir.join("results").join(format!("ch{n}.json"));
        if p.exists() {
            chapters.insert(n, ChapterResults::read(&p)?);
        }
    }
    let datasets = vec![ctx.dataset_ref("thesis.published_claims")?];
    let page = mrlab_report::scoreboard::index_page(&claims, &chapters, datasets, ctx.run.clone());
    mrlab_core::write_atomic(ctx.out_dir.join("index.html"), page.render().as_bytes())?;
    Ok(())
}

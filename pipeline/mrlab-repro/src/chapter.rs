//! State shared by a chapter's sections while it is built.

use mrlab_core::results::{Agreement, ChapterResults, Claim, DatasetRef, ResultRow};
use mrlab_report::{Block, Inline, Page, Section, claims_table};

use crate::{ChapterOutput, Context, Result};

/// Everything the chapter's sections add up.
pub(crate) struct Chapter<'a> {
    pub number: u32,
    pub ctx: &'a Context,
    pub claims: Vec<Claim>,
    pub rows: Vec<ResultRow>,
    pub sections: Vec<Section>,
    pub datasets: Vec<DatasetRef>,
    pub params: Vec<(String, String)>,
    pub warnings: Vec<String>,
    /// Key findings (computed sentences) listed in the overview.
    pub findings: Vec<String>,
}

impl<'a> Chapter<'a> {
    pub fn new(ctx: &'a Context, number: u32, claims: Vec<Claim>) -> Self {
        Self {
            number,
            ctx,
            claims,
            rows: Vec::new(),
            sections: Vec::new(),
            datasets: Vec::new(),
            params: Vec::new(),
            warnings: Vec::new(),
            findings: Vec::new(),
        }
    }

    pub fn claim(&self, id: &str) -> Claim {
        self.claims.iter().find(|c| c.id == id).cloned().unwrap_or_else(|| Claim {
            id: id.into(),
            chapter: self.number,
            section: String::new(),
            quantity: id.into(),
            value: String::new(),
            unit: String::new(),
            condition: String::new(),
        })
    }

    /// Adds a judged claim row.
    pub fn claim_row(&mut self, id: &str, reproduced: f64, tol: f64, reason: impl Into<String>, anchor: &str) {
        let c = self.claim(id);
        self.rows.push(ResultRow::for_claim(&c, reproduced, tol, reason, &format!("ch{}.html#{anchor}", self.number)));
    }

    /// Adds a judged claim row whose match is the given kind of agreement.
    pub fn claim_row_as(
        &mut self,
        agreement: Agreement,
        id: &str,
        reproduced: f64,
        tol: f64,
        reason: impl Into<String>,
        anchor: &str,
    ) {
        let c = self.claim(id);
        self.rows.push(ResultRow::for_claim_as(
            agreement,
            &c,
            reproduced,
            tol,
            reason,
            &format!("ch{}.html#{anchor}", self.number),
        ));
    }

    /// Adds a table-cell row whose match is the given kind of agreement.
    #[allow(clippy::too_many_arguments)]
    pub fn cell_as(
        &mut self,
        agreement: Agreement,
        id: &str,
        section: &str,
        quantity: &str,
        unit: &str,
        condition: &str,
        published: &str,
        reproduced: f64,
        tol: f64,
        reason: impl Into<String>,
        anchor: &str,
    ) {
        self.rows.push(ResultRow::judged_as(
            agreement,
            id,
            self.number,
            section,
            quantity,
            unit,
            condition,
            published,
            reproduced,
            tol,
            reason,
            &format!("ch{}.html#{anchor}", self.number),
        ));
    }

    /// The files of a catalogued dataset (a folder with a pattern), each recorded for the
    /// provenance footer as `id/file name`.
    pub fn dataset_files(&mut self, id: &str) -> Result<Vec<std::path::PathBuf>> {
        let entry = self.ctx.catalog.get(id).ok_or_else(|| self.ctx.missing(id, "not in the catalog"))?.clone();
        let files = self.ctx.catalog.files(&entry);
        for f in &files {
            let name = f.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let rid = format!("{id}/{name}");
            if !self.datasets.iter().any(|d| d.id == rid) {
                self.datasets.push(self.ctx.file_ref(&rid, f)?);
            }
        }
        Ok(files)
    }

    /// Attaches the 95 % interval of the reproduced value to the last row (re-judged: a row
    /// whose interval straddles the tolerance becomes inconclusive).
    pub fn with_interval(&mut self, lo: f64, hi: f64) {
        if let Some(r) = self.rows.pop() {
            self.rows.push(r.with_interval(lo, hi));
        }
    }

    /// Overrides the verdict of the last row (a multi-objective point judged as a point).
    pub fn set_last_verdict(&mut self, v: mrlab_core::results::Verdict, reason_suffix: &str) {
        if let Some(r) = self.rows.last_mut() {
            r.verdict = v;
            r.reason.push_str(reason_suffix);
        }
    }

    /// Adds a claim that cannot be computed.
    pub fn claim_not_reproducible(&mut self, id: &str, reason: impl Into<String>, anchor: &str) {
        let c = self.claim(id);
        self.rows.push(ResultRow::not_reproducible(&c, reason, &format!("ch{}.html#{anchor}", self.number)));
    }

    /// Adds a table-cell row.
    #[allow(clippy::too_many_arguments)]
    pub fn cell(
        &mut self,
        id: &str,
        section: &str,
        quantity: &str,
        unit: &str,
        condition: &str,
        published: &str,
        reproduced: f64,
        tol: f64,
        reason: impl Into<String>,
        anchor: &str,
    ) {
        self.rows.push(ResultRow::judged(
            id,
            self.number,
            section,
            quantity,
            unit,
            condition,
            published,
            reproduced,
            tol,
            reason,
            &format!("ch{}.html#{anchor}", self.number),
        ));
    }

    pub fn dataset(&mut self, id: &str) -> Result<std::path::PathBuf> {
        let p = self.ctx.path(id)?;
        if !self.datasets.iter().any(|d| d.id == id) {
            self.datasets.push(self.ctx.dataset_ref(id)?);
        }
        Ok(p)
    }

    pub fn param(&mut self, k: &str, v: impl Into<String>) {
        self.params.push((k.into(), v.into()));
    }

    /// Assembles the page: overview with the claims table first, then the sections, all
    /// compared cells and warnings.
    pub fn finish(
        mut self,
        results_title: &str,
        page_title: &str,
        subtitle: &str,
        intro: &str,
        cells_intro: &str,
    ) -> ChapterOutput {
        // order: claims first (in published_claims order), then table cells
        let order: Vec<String> = self.claims.iter().map(|c| c.id.clone()).collect();
        let mut claim_rows: Vec<ResultRow> = Vec::new();
        for id in &order {
            if let Some(r) = self.rows.iter().find(|r| &r.id == id) {
                claim_rows.push(r.clone());
            }
        }
        let cells: Vec<ResultRow> = self.rows.iter().filter(|r| !order.contains(&r.id)).cloned().collect();
        let mut rows = claim_rows.clone();
        rows.extend(cells.clone());
        // overview section first
        let tc = mrlab_core::results::Tally::of(&claim_rows);
        let tt = mrlab_core::results::Tally::of(&cells);
        let mut overview = Section::new("overview", "Overview: what reproduces");
        overview.rich(vec![Inline::Text(intro.into())]);
        overview.rich(vec![Inline::Strong(format!(
            "{} headline claims: {}. {} table cells compared: {}.",
            claim_rows.len(),
            tc.summary(),
            cells.len(),
            tt.summary()
        ))]);
        overview.para("What the verdicts mean (a match is one of three different statements):");
        overview.push(mrlab_report::verdict_legend());
        overview.para("Key findings (each computed below, with the analysis that supports it):");
        overview.push(Block::List(self.findings.iter().map(|f| vec![Inline::Text(f.clone())]).collect()));
        overview.table(claims_table(
            &format!("Published vs reproduced: headline claims of chapter {}", self.number),
            &claim_rows,
        ));
        let mut sections = vec![overview];
        sections.append(&mut self.sections);
        let mut cells_sec = Section::new("all-cells", "All compared table cells");
        cells_sec.para(format!("{cells_intro} Ids are stable (results/ch{}.json).", self.number));
        cells_sec.table(claims_table("Table cells", &cells));
        sections.push(cells_sec);
        if !self.warnings.is_empty() {
            let mut w = Section::new("warnings", "Warnings");
            w.push(Block::List(self.warnings.iter().map(|s| vec![Inline::Text(s.clone())]).collect()));
            sections.push(w);
        }
        self.params.sort();
        self.datasets.sort_by(|a, b| a.id.cmp(&b.id));
        let results = ChapterResults {
            chapter: self.number,
            title: results_title.into(),
            rows,
            datasets: self.datasets.clone(),
            parameters: self.params.clone(),
            run: self.ctx.run.clone(),
        };
        let page = Page {
            title: page_title.into(),
            subtitle: subtitle.into(),
            sections,
            datasets: self.datasets,
            parameters: self.params,
            run: self.ctx.run.clone(),
        };
        ChapterOutput { page, results, extra_files: Vec::new() }
    }
}

/// `f` over `items` on every core ([`mrlab_core::par::par_map`]: one item at a time, design
/// points differ in cost); results in item order, so the output does not depend on the thread
/// count; the first error in item order is returned.
///
/// # Errors
/// The first item whose `f` failed, or a worker that panicked.
pub(crate) fn par_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> Result<R> + Sync) -> Result<Vec<R>> {
    mrlab_core::par::par_map(items.len(), |i| f(&items[i]), &mut mrlab_core::NullProgress)?.into_iter().collect()
}

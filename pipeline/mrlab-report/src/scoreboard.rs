//! The index page: a scoreboard of every published headline number.

use std::collections::BTreeMap;

use mrlab_core::RunInfo;
use mrlab_core::results::{ChapterResults, Claim, DatasetRef, ResultRow, Tally, Verdict};

use crate::html::{Block, Cell, Inline, Page, Section, Table, fmt_sig, verdict_cell, verdict_legend, with_unit};

/// Chapter titles of the thesis, for the index.
pub const CHAPTER_TITLES: [(u32, &str); 5] = [
    (4, "MR fluid rheology, design of experiments and PSO"),
    (5, "Fabrication and characterisation of a monotube MR damper"),
    (6, "Magnetostatic optimisation of the MR damper"),
    (7, "Coupled magnetostatic and CFD analysis of damper modes"),
    (8, "Semi-active vehicle suspension"),
];

/// Joins the claims with the chapters' results: each claim gets the chapter's row with the
/// same id, or a "not yet reproduced" row when the chapter has not been built (or did not
/// report the claim, which is flagged as such).
pub fn scoreboard_rows(claims: &[Claim], chapters: &BTreeMap<u32, ChapterResults>) -> Vec<ResultRow> {
    claims
        .iter()
        .map(|c| match chapters.get(&c.chapter) {
            Some(ch) => ch.rows.iter().find(|r| r.id == c.id).cloned().unwrap_or_else(|| ResultRow {
                verdict: Verdict::NotYetReproduced,
                ..ResultRow::not_reproducible(
                    c,
                    format!("chapter {} results do not contain this claim", c.chapter),
                    &format!("ch{}.html", c.chapter),
                )
            }),
            None => ResultRow {
                verdict: Verdict::NotYetReproduced,
                ..ResultRow::not_reproducible(c, format!("chapter {} is not built yet", c.chapter), "")
            },
        })
        .collect()
}

/// Builds `index.html`.
pub fn index_page(
    claims: &[Claim],
    chapters: &BTreeMap<u32, ChapterResults>,
    datasets: Vec<DatasetRef>,
    run: RunInfo,
) -> Page {
    let rows = scoreboard_rows(claims, chapters);
    let mut intro = Section::new("overview", "Overview");
    intro.rich(vec![
        Inline::Text(
            "mrlab reproduces, end to end, a PhD thesis on magnetorheological (MR) fluids, MR dampers and \
            semi-active vehicle suspension, and re-runs the same analysis on new lab data. This page compares every \
            headline number the thesis states ("
                .into(),
        ),
        Inline::Code("published_claims.csv".into()),
        Inline::Text(
            ") with what the pipeline computes. A match within tolerance is one of three different \
            statements, counted separately below: an independent reproduction, the thesis agreeing with itself, or a \
            self-check of mrlab. Verdicts:"
                .into(),
        ),
    ]);
    intro.push(verdict_legend());
    let tally = Tally::of(&rows);
    intro.rich(vec![Inline::Strong(format!("{} claims: {}.", rows.len(), tally.summary()))]);
    let mut header = vec!["chapter", "title", "report", "claims"];
    header.extend(Verdict::ALL.iter().map(|v| v.label()));
    header.push("table cells compared");
    let mut chap = Table::new("Chapters (claims per verdict)", &header);
    for (n, title) in CHAPTER_TITLES {
        let mine: Vec<&ResultRow> = rows.iter().filter(|r| r.chapter == n).collect();
        let t = Tally::of(mine.iter().copied());
        let built = chapters.get(&n);
        let cells = built.map_or(0, |c| c.rows.iter().filter(|r| !claims.iter().any(|cl| cl.id == r.id)).count());
        let mut row = vec![
            Cell::int(n as usize),
            Cell::text(title),
            Cell::text(if built.is_some() { format!("ch{n}.html") } else { "not built yet".into() }),
            Cell::int(mine.len()),
        ];
        for v in Verdict::ALL {
            let (class, _) = verdict_cell(v);
            row.push(if t.get(v) == 0 { Cell::class("0", "muted") } else { Cell::class(t.get(v).to_string(), class) });
        }
        row.push(Cell::int(cells));
        chap.row(row);
    }
    intro.table(chap);
    let mut links = Vec::new();
    for (n, title) in CHAPTER_TITLES {
        if chapters.contains_key(&n) {
            links.push(vec![Inline::Link { href: format!("ch{n}.html"), text: format!("Chapter {n}: {title}") }]);
        }
    }
    if !links.is_empty() {
        intro.push(Block::List(links));
    }
    let mut board = Section::new("scoreboard", "Scoreboard: published vs reproduced");
    let mut t = Table::new(
        "Every row of published_claims.csv",
        &["id", "ch.", "section", "quantity", "condition", "published", "reproduced", "deviation", "verdict", "reason"],
    );
    t.id = Some("scoreboard-table".into());
    for r in &rows {
        let (cl, label) = verdict_cell(r.verdict);
        t.row(vec![
            Cell::text(&r.id),
            Cell::int(r.chapter as usize),
            Cell::text(&r.section),
            Cell::text(&r.quantity),
            Cell::text(&r.condition),
            Cell::class(with_unit(&r.published_text, &r.unit), "num"),
            r.reproduced
                .map_or_else(|| Cell::class("–", "muted"), |v| Cell::class(with_unit(&fmt_sig(v, 4), &r.unit), "num")),
            r.deviation_rel
                .map_or_else(|| Cell::class("–", "muted"), |d| Cell::class(format!("{:+.1} %", d * 100.0), "num")),
            Cell::class(label, cl),
            if r.link.is_empty() { Cell::long(&r.reason) } else { Cell::long(&r.reason).with_link("details", &r.link) },
        ]);
    }
    board.table(t);
    // links to the chapter sections, one per claim with a link
    let linked: Vec<Vec<Inline>> = rows
        .iter()
        .filter(|r| !r.link.is_empty())
        .map(|r| vec![Inline::Link { href: r.link.clone(), text: format!("{}: {}", r.id, r.quantity) }])
        .collect();
    if !linked.is_empty() {
        board.para("Where each number is derived:");
        board.push(Block::List(linked));
    }
    Page {
        title: "mrlab: thesis reproduction scoreboard".into(),
        subtitle: "MR fluids, MR dampers and semi-active suspension: published vs reproduced".into(),
        sections: vec![intro, board],
        datasets,
        parameters: Vec::new(),
        run,
    }
}

//! HTML page model and rendering.

use std::fmt::Write as _;

use base64::Engine as _;
use mrlab_core::RunInfo;
use mrlab_core::results::{DatasetRef, ResultRow, Verdict};

/// Escapes text for HTML element content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// Formats a number with `sig` significant digits, switching to exponent form outside
/// 1e-4..1e7. Used everywhere numbers are shown so tables are stable and readable.
pub fn fmt_sig(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return if v.is_nan() {
            "–".to_owned()
        } else if v > 0.0 {
            "∞".to_owned()
        } else {
            "−∞".to_owned()
        };
    }
    if v == 0.0 {
        return "0".to_owned();
    }
    let mag = v.abs().log10().floor() as i32;
    if !(-4..7).contains(&mag) {
        return format!("{:.*e}", sig.saturating_sub(1), v);
    }
    let decimals = (sig as i32 - 1 - mag).max(0) as usize;
    format!("{v:.decimals$}")
}

/// [`fmt_sig`] with 5 significant digits.
pub fn fmt_num(v: f64) -> String {
    fmt_sig(v, 5)
}

/// A run of inline text. All variants holding `String` are escaped when rendered.
#[derive(Debug, Clone, PartialEq)]
pub enum Inline {
    /// Plain text.
    Text(String),
    /// Emphasised text.
    Em(String),
    /// Bold text.
    Strong(String),
    /// Monospace text (identifiers, file names).
    Code(String),
    /// Subscript.
    Sub(String),
    /// Superscript.
    Sup(String),
    /// A link to an anchor or a relative page.
    Link {
        /// Target (`#pso`, `ch4.html#pso`).
        href: String,
        /// Link text.
        text: String,
    },
}

/// Shorthand for `Inline::Text`.
pub fn t(s: impl Into<String>) -> Inline {
    Inline::Text(s.into())
}

/// One table cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Text content (escaped).
    pub text: String,
    /// Optional CSS class (`num`, `good`, `bad`, `warn`).
    pub class: Option<&'static str>,
    /// Full value shown on hover when the text is an abbreviation (hashes).
    pub title: Option<String>,
    /// A relative link appended to the text: (link text, href).
    pub link: Option<(String, String)>,
    /// Long text folded into a `<details>` element after its first words.
    pub fold: bool,
}

impl Cell {
    /// A text cell.
    pub fn text(s: impl Into<String>) -> Self {
        Self { text: s.into(), class: None, title: None, link: None, fold: false }
    }
    /// A right-aligned numeric cell with 5 significant digits.
    pub fn num(v: f64) -> Self {
        Self { text: fmt_num(v), class: Some("num"), title: None, link: None, fold: false }
    }
    /// A right-aligned integer cell.
    pub fn int(v: usize) -> Self {
        Self { text: v.to_string(), class: Some("num"), title: None, link: None, fold: false }
    }
    /// A numeric cell with `sig` significant digits.
    pub fn sig(v: f64, sig: usize) -> Self {
        Self { text: fmt_sig(v, sig), class: Some("num"), title: None, link: None, fold: false }
    }
    /// A SHA-256 (or any long identifier) abbreviated to its first 12 characters, the full value
    /// in the cell's title (hover, copy from the page source) so tables stay narrow.
    pub fn hash(full: &str) -> Self {
        let short: String = full.chars().take(12).collect();
        let text = if short.len() < full.len() { format!("{short}…") } else { short };
        Self { text, class: Some("hash"), title: Some(full.to_owned()), link: None, fold: false }
    }
    /// Long explanatory text: beyond about 110 characters it folds into a `<details>` element
    /// (the first words stay visible), so the column does not crowd out the numbers.
    pub fn long(s: impl Into<String>) -> Self {
        Self { fold: true, ..Self::text(s) }
    }
    /// Appends a relative link (`ch4.html#row`) after the text.
    pub fn with_link(mut self, text: impl Into<String>, href: impl Into<String>) -> Self {
        self.link = Some((text.into(), href.into()));
        self
    }
    /// A cell with a CSS class.
    pub fn class(s: impl Into<String>, class: &'static str) -> Self {
        Self { text: s.into(), class: Some(class), title: None, link: None, fold: false }
    }
}

impl From<&str> for Cell {
    fn from(s: &str) -> Self {
        Self::text(s)
    }
}
impl From<String> for Cell {
    fn from(s: String) -> Self {
        Self::text(s)
    }
}
impl From<f64> for Cell {
    fn from(v: f64) -> Self {
        Self::num(v)
    }
}

/// A table with a header row and an optional caption.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Caption shown above the table.
    pub caption: String,
    /// Header cells.
    pub header: Vec<String>,
    /// Body rows.
    pub rows: Vec<Vec<Cell>>,
    /// Optional anchor id.
    pub id: Option<String>,
}

impl Table {
    /// A table with caption and header.
    pub fn new(caption: impl Into<String>, header: &[&str]) -> Self {
        Self {
            caption: caption.into(),
            header: header.iter().map(|s| (*s).to_owned()).collect(),
            rows: Vec::new(),
            id: None,
        }
    }
    /// Appends a row.
    pub fn row(&mut self, cells: Vec<Cell>) -> &mut Self {
        self.rows.push(cells);
        self
    }
}

/// A content block of a section.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A paragraph.
    Para(Vec<Inline>),
    /// A bulleted list, one item per entry.
    List(Vec<Vec<Inline>>),
    /// A display equation written out in Unicode (`τ = τ_y + η_p γ̇`), with an optional number.
    Equation {
        /// The equation text.
        text: String,
        /// Label such as `(4.6)`.
        label: String,
    },
    /// A table.
    Table(Table),
    /// A PNG figure embedded as a data URI.
    Figure {
        /// PNG bytes (screen size).
        png: Vec<u8>,
        /// The plot behind it, for the print PNG and SVG files of [`Page::export_figures`].
        source: Option<Box<crate::plot::Plot>>,
        /// Caption.
        caption: String,
        /// Anchor id.
        id: String,
    },
    /// Preformatted text (listings, command lines).
    Pre(String),
    /// A note box (deviations, warnings).
    Note(Vec<Inline>),
    /// Static markup from mrlab's own source (never from input data).
    Raw(&'static str),
}

/// A section with an anchor.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Anchor id (`pso`).
    pub id: String,
    /// Heading text.
    pub title: String,
    /// Content.
    pub blocks: Vec<Block>,
}

impl Section {
    /// An empty section.
    pub fn new(id: &str, title: impl Into<String>) -> Self {
        Self { id: id.to_owned(), title: title.into(), blocks: Vec::new() }
    }
    /// Appends a paragraph of plain text.
    pub fn para(&mut self, s: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Para(vec![Inline::Text(s.into())]));
        self
    }
    /// Appends a paragraph of inline pieces.
    pub fn rich(&mut self, pieces: Vec<Inline>) -> &mut Self {
        self.blocks.push(Block::Para(pieces));
        self
    }
    /// Appends an equation.
    pub fn equation(&mut self, text: impl Into<String>, label: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Equation { text: text.into(), label: label.into() });
        self
    }
    /// Appends a note box.
    pub fn note(&mut self, s: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Note(vec![Inline::Text(s.into())]));
        self
    }
    /// Appends a table.
    pub fn table(&mut self, t: Table) -> &mut Self {
        self.blocks.push(Block::Table(t));
        self
    }
    /// Appends a figure: a rendered plot ([`XyPlot::render`](crate::plot::XyPlot::render)) or
    /// PNG bytes.
    pub fn figure(&mut self, id: &str, fig: impl Into<crate::plot::Figure>, caption: impl Into<String>) -> &mut Self {
        let fig = fig.into();
        self.blocks.push(Block::Figure {
            png: fig.png,
            source: fig.source,
            caption: caption.into(),
            id: id.to_owned(),
        });
        self
    }
    /// Appends any block.
    pub fn push(&mut self, b: Block) -> &mut Self {
        self.blocks.push(b);
        self
    }
}

/// A complete report page.
#[derive(Debug, Clone, PartialEq)]
pub struct Page {
    /// Title (also `<title>`).
    pub title: String,
    /// Subtitle line.
    pub subtitle: String,
    /// Sections in order; a table of contents is generated from them.
    pub sections: Vec<Section>,
    /// Datasets for the provenance footer.
    pub datasets: Vec<DatasetRef>,
    /// Parameters for the provenance footer.
    pub parameters: Vec<(String, String)>,
    /// Version info.
    pub run: RunInfo,
}

const CSS: &str = r#"
:root{--fg:#1d232a;--muted:#5b6670;--line:#d8dee4;--accent:#0b5fa5;--good:#1a7f37;--bad:#b42318;--warn:#9a6700;--bg2:#f6f8fa}
*{box-sizing:border-box}body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;color:var(--fg);margin:0;line-height:1.5}
main{max-width:1100px;margin:0 auto;padding:24px 28px 64px}header h1{margin:0 0 4px;font-size:1.8rem}header p{margin:0;color:var(--muted)}
nav.toc{background:var(--bg2);border:1px solid var(--line);border-radius:6px;padding:10px 16px;margin:18px 0}nav.toc ol{margin:4px 0;padding-left:22px}
a{color:var(--accent)}h2{border-bottom:1px solid var(--line);padding-bottom:4px;margin-top:40px}
table{border-collapse:collapse;margin:10px 0 18px;font-size:.9rem;max-width:100%}
caption{caption-side:top;text-align:left;font-weight:600;padding:4px 0;color:var(--muted)}
th,td{border:1px solid var(--line);padding:4px 8px;vertical-align:top;overflow-wrap:normal}th{background:var(--bg2);text-align:left;font-size:.85em}
td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap;overflow-wrap:normal}td.hash{font-family:ui-monospace,"DejaVu Sans Mono",monospace;font-size:.8rem;white-space:nowrap}
@media (max-width:1000px){th,td{overflow-wrap:anywhere}}
@media (min-width:1200px){main{max-width:1400px}main p,main ul,main ol,main figure,main .eq,main nav.toc{max-width:1044px}}
@media (max-width:900px){main{padding:16px 12px 48px}table{font-size:.78rem}th,td{padding:3px 4px}td.num{white-space:normal}}
td.good,span.good{color:var(--good);font-weight:600}td.bad,span.bad{color:var(--bad);font-weight:600}td.warn,span.warn{color:var(--warn);font-weight:600}td.muted{color:var(--muted)}
td.consistent,span.consistent{color:#3b5b92;font-weight:600}td.verified,span.verified{color:#5a5f66;font-weight:600}td.inconclusive,span.inconclusive{color:#8a4f9e;font-weight:600}
td.good,td.bad,td.warn,td.consistent,td.verified,td.inconclusive,td.muted{overflow-wrap:normal}details summary{cursor:pointer}
.eq{font-family:"DejaVu Serif",Georgia,serif;font-size:1.05rem;background:var(--bg2);border-left:3px solid var(--accent);padding:8px 14px;margin:10px 0;display:flex;justify-content:space-between;gap:16px;overflow-x:auto}
.eq .lab{color:var(--muted)}figure{margin:14px 0}figure img{max-width:100%;border:1px solid var(--line)}figcaption{color:var(--muted);font-size:.9rem}
.note{background:#fff8e6;border:1px solid #f0d9a0;border-radius:6px;padding:8px 14px;margin:12px 0}
pre{background:var(--bg2);border:1px solid var(--line);padding:10px;overflow-x:auto;font-size:.85rem}code{font-size:.9em;background:var(--bg2);padding:0 3px;border-radius:3px}
footer{margin-top:48px;border-top:1px solid var(--line);padding-top:12px;color:var(--muted);font-size:.85rem}footer table{font-size:.8rem}
.tally span{margin-right:14px}
"#;

fn render_inline(out: &mut String, pieces: &[Inline]) {
    for p in pieces {
        let _ = match p {
            Inline::Text(s) => write!(out, "{}", escape(s)),
            Inline::Em(s) => write!(out, "<em>{}</em>", escape(s)),
            Inline::Strong(s) => write!(out, "<strong>{}</strong>", escape(s)),
            Inline::Code(s) => write!(out, "<code>{}</code>", escape(s)),
            Inline::Sub(s) => write!(out, "<sub>{}</sub>", escape(s)),
            Inline::Sup(s) => write!(out, "<sup>{}</sup>", escape(s)),
            Inline::Link { href, text } => {
                // only relative links: anchors and sibling pages (no network fetches)
                let safe = !href.contains(':') && !href.starts_with("//");
                if safe {
                    write!(out, "<a href=\"{}\">{}</a>", escape(href), escape(text))
                } else {
                    write!(out, "{}", escape(text))
                }
            }
        };
    }
}

/// Where a long text folds: the last word boundary before 110 characters (none when the text is
/// shorter than 140 characters: folding it would save nothing).
fn fold_point(text: &str) -> Option<usize> {
    if text.chars().count() < 140 {
        return None;
    }
    let limit = text.char_indices().nth(110).map_or(text.len(), |(i, _)| i);
    text[..limit].rfind(' ').filter(|&k| k > 40)
}

/// A number that rounds to zero is printed without a sign: `-0.0 %` and `+0.0 %` become `0.0 %`.
fn unsigned_zero(text: &str) -> std::borrow::Cow<'_, str> {
    let rest = text.strip_prefix('-').or_else(|| text.strip_prefix('−')).or_else(|| text.strip_prefix('+'));
    if let Some(r) = rest {
        let num_end = r.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(r.len());
        let (num, tail) = r.split_at(num_end);
        let zero = !num.is_empty() && num.starts_with('0') && num.chars().all(|c| c == '0' || c == '.');
        if zero && (tail.is_empty() || tail.starts_with(' ')) {
            return std::borrow::Cow::Owned(format!("{num}{tail}"));
        }
    }
    std::borrow::Cow::Borrowed(text)
}

fn render_table(out: &mut String, t: &Table) {
    match &t.id {
        Some(id) => {
            let _ = write!(out, "<table id=\"{}\">", escape(id));
        }
        None => out.push_str("<table>"),
    }
    if !t.caption.is_empty() {
        let _ = write!(out, "<caption>{}</caption>", escape(&t.caption));
    }
    out.push_str("<thead><tr>");
    for h in &t.header {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out.push_str("</tr></thead><tbody>");
    for r in &t.rows {
        out.push_str("<tr>");
        for c in r {
            out.push_str("<td");
            if let Some(cl) = c.class {
                let _ = write!(out, " class=\"{cl}\"");
            }
            if let Some(t) = &c.title {
                let _ = write!(out, " title=\"{}\"", escape(t));
            }
            out.push('>');
            let text = unsigned_zero(&c.text);
            match fold_point(&text).filter(|_| c.fold) {
                Some(k) => {
                    let _ = write!(
                        out,
                        "<details><summary>{} …</summary>{}</details>",
                        escape(&text[..k]),
                        escape(text[k..].trim_start())
                    );
                }
                None => out.push_str(&escape(&text)),
            }
            if let Some((text, href)) = &c.link {
                // relative links only (anchors and sibling pages): no network fetches
                if !href.contains(':') && !href.starts_with("//") {
                    let _ = write!(out, " <a href=\"{}\">{}</a>", escape(href), escape(text));
                }
            }
            out.push_str("</td>");
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table>\n");
}

impl Page {
    /// Every figure as files under `dir` (relative to the page, e.g. `figures/ch4`), named by
    /// its anchor id: a PNG at print resolution (300 dpi) and an SVG for a figure drawn by
    /// [`plot`](crate::plot), the screen PNG otherwise; each caption then names its files.
    /// Returns (relative path, bytes) in page order for the caller to write.
    ///
    /// # Errors
    /// [`ReportError::Plot`](crate::ReportError::Plot) when a print copy cannot be drawn.
    pub fn export_figures(&mut self, dir: &str) -> crate::Result<Vec<(String, Vec<u8>)>> {
        // the print copies are the expensive part: drawn on every core
        let mut jobs: Vec<(&mut String, String, Option<&crate::plot::Plot>, &[u8])> = Vec::new();
        for s in &mut self.sections {
            for b in &mut s.blocks {
                if let Block::Figure { png, source, caption, id } = b {
                    let name: String = id
                        .chars()
                        .map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.' { c } else { '_' })
                        .collect();
                    jobs.push((caption, format!("{dir}/{name}"), source.as_deref(), png.as_slice()));
                }
            }
        }
        let threads = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get).clamp(1, 8);
        let chunk = jobs.len().div_ceil(threads).max(1);
        type Files = Vec<(String, Vec<u8>)>;
        let rendered: Vec<crate::Result<Files>> = std::thread::scope(|sc| {
            let handles: Vec<_> = jobs
                .chunks(chunk)
                .map(|part| {
                    sc.spawn(move || -> crate::Result<Vec<Files>> {
                        part.iter()
                            .map(|(_, stem, source, png)| match source {
                                Some(p) => Ok(vec![
                                    (format!("{stem}.png"), p.print_png()?),
                                    (format!("{stem}.svg"), p.svg()?.into_bytes()),
                                ]),
                                None => Ok(vec![(format!("{stem}.png"), png.to_vec())]),
                            })
                            .collect()
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| match h.join() {
                    Ok(Ok(v)) => v.into_iter().map(Ok).collect::<Vec<_>>(),
                    Ok(Err(e)) => vec![Err(e)],
                    Err(_) => vec![Err(crate::ReportError::Plot {
                        figure: dir.to_owned(),
                        message: "a figure thread panicked".into(),
                    })],
                })
                .collect()
        });
        let mut out = Vec::new();
        for ((caption, _, _, _), files) in jobs.into_iter().zip(rendered) {
            let files = files?;
            let names: Vec<String> = files
                .iter()
                .map(|(rel, _)| {
                    if rel.ends_with(".png") && files.len() > 1 {
                        format!("{rel} ({} dpi)", crate::plot::PRINT_DPI)
                    } else {
                        rel.clone()
                    }
                })
                .collect();
            caption.push_str(&format!(" [File{}: {}]", if names.len() > 1 { "s" } else { "" }, names.join(", ")));
            out.extend(files);
        }
        Ok(out)
    }

    /// Renders the page as a complete HTML document (deterministic).
    pub fn render(&self) -> String {
        let mut o = String::with_capacity(1 << 20);
        let _ = write!(
            o,
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width,initial-scale=1\">\
<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; style-src 'unsafe-inline'\">\
<title>{}</title><style>{CSS}</style></head><body><main>\n<header><h1>{}</h1><p>{}</p></header>\n",
            escape(&self.title),
            escape(&self.title),
            escape(&self.subtitle)
        );
        if self.sections.len() > 1 {
            o.push_str("<nav class=\"toc\"><strong>Contents</strong><ol>");
            for s in &self.sections {
                let _ = write!(o, "<li><a href=\"#{}\">{}</a></li>", escape(&s.id), escape(&s.title));
            }
            o.push_str("</ol></nav>\n");
        }
        for s in &self.sections {
            let _ = writeln!(o, "<section id=\"{}\"><h2>{}</h2>", escape(&s.id), escape(&s.title));
            for b in &s.blocks {
                match b {
                    Block::Para(p) => {
                        o.push_str("<p>");
                        render_inline(&mut o, p);
                        o.push_str("</p>\n");
                    }
                    Block::List(items) => {
                        o.push_str("<ul>");
                        for it in items {
                            o.push_str("<li>");
                            render_inline(&mut o, it);
                            o.push_str("</li>");
                        }
                        o.push_str("</ul>\n");
                    }
                    Block::Equation { text, label } => {
                        let _ = writeln!(
                            o,
                            "<div class=\"eq\"><span>{}</span><span class=\"lab\">{}</span></div>",
                            escape(text),
                            escape(label)
                        );
                    }
                    Block::Table(t) => render_table(&mut o, t),
                    Block::Figure { png, caption, id, .. } => {
                        let b64 = base64::engine::general_purpose::STANDARD.encode(png);
                        let _ = writeln!(
                            o,
                            "<figure id=\"{}\"><img alt=\"{}\" \
                                src=\"data:image/png;base64,{b64}\"><figcaption>{}</figcaption></figure>",
                            escape(id),
                            escape(caption),
                            escape(caption)
                        );
                    }
                    Block::Pre(s) => {
                        let _ = writeln!(o, "<pre>{}</pre>", escape(s));
                    }
                    Block::Note(p) => {
                        o.push_str("<div class=\"note\">");
                        render_inline(&mut o, p);
                        o.push_str("</div>\n");
                    }
                    Block::Raw(s) => o.push_str(s),
                }
            }
            o.push_str("</section>\n");
        }
        self.render_footer(&mut o);
        o.push_str("</main></body></html>\n");
        o
    }

    fn render_footer(&self, o: &mut String) {
        o.push_str("<footer id=\"provenance\"><h3>Provenance</h3>");
        let _ = write!(
            o,
            "<p>mrlab {} · git commit <code>{}</code></p>",
            escape(&self.run.mrlab_version),
            escape(&self.run.git_commit)
        );
        if !self.datasets.is_empty() {
            let mut t =
                Table::new("Datasets used (full sha256 on hover, and in results/chN.json)", &["id", "file", "sha256"]);
            for d in &self.datasets {
                t.row(vec![Cell::text(&d.id), Cell::text(&d.path), Cell::hash(&d.sha256)]);
            }
            render_table(o, &t);
        }
        if !self.parameters.is_empty() {
            let mut t = Table::new("Parameters", &["parameter", "value"]);
            for (k, v) in &self.parameters {
                t.row(vec![Cell::text(k), Cell::text(v)]);
            }
            render_table(o, &t);
        }
        o.push_str("</footer>\n");
    }
}

/// The "published vs reproduced" table for a list of rows.
pub fn claims_table(caption: &str, rows: &[ResultRow]) -> Table {
    let mut t = Table::new(
        caption,
        &["id", "quantity", "condition", "published", "reproduced", "deviation", "verdict", "how / why"],
    );
    for r in rows {
        let (vclass, vtext) = verdict_cell(r.verdict);
        t.row(vec![
            Cell::text(&r.id),
            Cell::text(&r.quantity),
            Cell::text(&r.condition),
            Cell::class(with_unit(&r.published_text, &r.unit), "num"),
            r.reproduced
                .map_or_else(|| Cell::class("–", "muted"), |v| Cell::class(with_unit(&fmt_sig(v, 4), &r.unit), "num")),
            r.deviation_rel
                .map_or_else(|| Cell::class("–", "muted"), |d| Cell::class(format!("{:+.1} %", d * 100.0), "num")),
            Cell::class(vtext, vclass),
            Cell::long(&r.reason),
        ]);
    }
    t
}

/// A list explaining every verdict class (legends of the chapter pages and the index).
pub fn verdict_legend() -> Block {
    Block::List(
        Verdict::ALL
            .iter()
            .map(|v| vec![Inline::Strong(v.label().to_owned()), Inline::Text(format!(": {}", v.meaning()))])
            .collect(),
    )
}

/// `value unit`, without a unit for dimensionless quantities (`-`, `1`, empty).
pub(crate) fn with_unit(value: &str, unit: &str) -> String {
    match unit.trim() {
        "" | "-" | "1" => value.to_owned(),
        // a unit with a scale factor (`10⁻⁶ m³`): `16 × 10⁻⁶ m³`
        u if u.starts_with(|c: char| c.is_ascii_digit()) => format!("{value} × {u}"),
        u => format!("{value} {u}"),
    }
}

/// CSS class and label for a verdict.
pub fn verdict_cell(v: Verdict) -> (&'static str, &'static str) {
    match v {
        Verdict::Reproduced => ("good", v.label()),
        Verdict::Consistent => ("consistent", v.label()),
        Verdict::Verified => ("verified", v.label()),
        Verdict::Deviates => ("warn", v.label()),
        Verdict::Inconclusive => ("inconclusive", v.label()),
        Verdict::NotReproducible => ("bad", v.label()),
        Verdict::NotYetReproduced => ("muted", v.label()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_everything_from_data() {
        let mut s = Section::new("a", "<script>");
        s.para("x < y & \"z\"");
        let mut tab = Table::new("c", &["<b>"]);
        tab.row(vec![Cell::text("<img src=x onerror=alert(1)>")]);
        s.table(tab);
        s.rich(vec![Inline::Link { href: "https://evil.example/".into(), text: "t".into() }]);
        let p = Page {
            title: "T".into(),
            subtitle: String::new(),
            sections: vec![s],
            datasets: vec![],
            parameters: vec![],
            run: RunInfo { mrlab_version: "0".into(), git_commit: "x".into() },
        };
        let html = p.render();
        assert!(!html.contains("<script>") && !html.contains("<img src=x") && !html.contains("<b>"));
        assert!(html.contains("x &lt; y &amp; &quot;z&quot;"));
        assert!(!html.contains("https://evil.example"), "absolute links are not rendered as links");
    }

    #[test]
    fn significant_digits() {
        assert_eq!(fmt_sig(3482.4213, 5), "3482.4");
        assert_eq!(fmt_sig(0.0123456, 3), "0.0123");
        assert_eq!(fmt_sig(1.5e-7, 3), "1.50e-7");
        assert_eq!(fmt_sig(-25266.15, 4), "-25266");
    }
}

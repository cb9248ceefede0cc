//! Figures rendered with plotters and the embedded DejaVu Sans font.
//!
//! [`XyPlot`] covers line, scatter, band (confidence interval) and dashed series on linear or
//! logarithmic axes; [`Heatmap`] draws a filled-contour response surface with isolines. Both
//! render to PNG bytes that a [`Page`](crate::Page) embeds (screen size), and [`Figure`] keeps
//! the plot so that the page can also write it as a print-resolution PNG ([`PRINT_SCALE`] times
//! the screen size, every length scaled, 300 dpi in the file) and as SVG. Rendering is
//! deterministic: the same inputs give the same bytes.

use std::sync::Once;

use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::{ReportError, Result};

static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn ensure_font() {
    REGISTER.call_once(|| {
        // The font is compiled into the binary; registration cannot fail for a valid TTF, and
        // a test renders text to prove it.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Font sizes in pixels. Every size is even: plotters' ab_glyph backend places each glyph at
/// `trunc(size / 2 + glyph top)`, and with an odd size the half pixel truncates towards zero,
/// down for tall glyphs and up for short ones, so a decimal point or a minus sign sat one pixel
/// above the digits' baseline (`0·5`). A test renders "0.5" and checks the baselines.
const TICK_PX: u32 = 14;
const AXIS_PX: u32 = 16;

/// The print copy of a figure is this many times the screen size in each direction, with every
/// length (fonts, strokes, markers, margins) scaled alike: an 800 x 500 figure becomes
/// 2400 x 1500 pixels, 8 x 5 inches at 300 dpi. An integer keeps the font sizes even.
pub const PRINT_SCALE: u32 = 3;

/// The resolution the print PNG records.
pub const PRINT_DPI: u32 = 300;

/// Pixels per metre written into the print PNG (300 dpi).
const PRINT_PX_PER_M: u32 = 11_811;

/// The font families an SVG copy asks for: the embedded font's, then near equivalents (SVG text
/// stays text, so a reader can edit it; the viewer supplies the glyphs).
const SVG_FONTS: &str = "DejaVu Sans, Verdana, Arial, sans-serif";

/// A rendered figure: the screen PNG a page embeds, and the plot it came from (for the print
/// PNG and SVG files written beside the page).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Screen-size PNG bytes.
    pub png: Vec<u8>,
    /// The plot, when the figure was drawn by this module (a PNG from elsewhere has none).
    pub source: Option<Box<Plot>>,
}

/// A plot that can be drawn again at another scale or as SVG.
#[derive(Debug, Clone, PartialEq)]
pub enum Plot {
    /// An x-y chart.
    Xy(XyPlot),
    /// A filled-contour map.
    Heatmap(Heatmap),
}

impl From<Vec<u8>> for Figure {
    fn from(png: Vec<u8>) -> Self {
        Self { png, source: None }
    }
}

impl Plot {
    /// The print-resolution PNG ([`PRINT_SCALE`], 300 dpi).
    ///
    /// # Errors
    /// [`ReportError::Plot`] when the backend fails.
    pub fn print_png(&self) -> Result<Vec<u8>> {
        match self {
            Self::Xy(p) => p.png_at(PRINT_SCALE),
            Self::Heatmap(h) => h.png_at(PRINT_SCALE),
        }
    }

    /// The SVG document (screen size in user units; text as text).
    ///
    /// # Errors
    /// [`ReportError::Plot`] when the backend fails.
    pub fn svg(&self) -> Result<String> {
        match self {
            Self::Xy(p) => p.svg(),
            Self::Heatmap(h) => h.svg(),
        }
    }
}

/// Draws a figure of screen size `size` at `k` times that size into PNG bytes (a print copy,
/// `k` > 1, records 300 dpi).
fn raster(
    size: (u32, u32),
    k: u32,
    title: &str,
    paint: impl Fn(&DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>, u32) -> Result<()>,
) -> Result<Vec<u8>> {
    ensure_font();
    let k = k.max(1);
    let (w, h) = (size.0 * k, size.1 * k);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        paint(&root, k)?;
    }
    encode_png(&buf, w, h, title, k > 1)
}

/// Draws a figure into an SVG document. plotters' SVG backend names the registered family
/// (`sans-serif`); the embedded font's family is named first so that a viewer with DejaVu Sans
/// shows what the PNG shows.
fn vector(
    size: (u32, u32),
    paint: impl Fn(&DrawingArea<SVGBackend<'_>, plotters::coord::Shift>) -> Result<()>,
) -> Result<String> {
    ensure_font();
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
        paint(&root)?;
    }
    Ok(out.replace("font-family=\"sans-serif\"", &format!("font-family=\"{SVG_FONTS}\"")))
}

/// Palette (colour-blind friendly, Okabe-Ito).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(0, 0, 0),
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Solid line.
    Line,
    /// Dashed line.
    Dashed,
    /// Circles.
    Points,
    /// Line with circles.
    LinePoints,
}

/// The (low, high) fence of an axis beyond which points are clipped.
type Fence = (f64, f64);

/// A value rounded to 3 significant digits for an outlier's label.
fn fmt_value(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let m = 10f64.powi(2 - v.abs().log10().floor() as i32);
    (v * m).round() / m
}

/// A corner of the plotting area (where the legend goes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corner {
    /// Upper left.
    UpperLeft,
    /// Upper right.
    UpperRight,
    /// Lower left.
    LowerLeft,
    /// Lower right.
    LowerRight,
}

/// A data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry (empty: no legend entry).
    pub name: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Style.
    pub style: Style,
    /// Palette index.
    pub color: usize,
}

/// A shaded band between `lo` and `hi` (e.g. a 95 % confidence band).
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Legend entry.
    pub name: String,
    /// (x, lo, hi).
    pub points: Vec<(f64, f64, f64)>,
    /// Palette index.
    pub color: usize,
}

/// A 2-D chart of series.
#[derive(Debug, Clone, PartialEq)]
pub struct XyPlot {
    /// Title drawn above the chart.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// Series.
    pub series: Vec<Series>,
    /// Bands (drawn below the series).
    pub bands: Vec<Band>,
    /// Horizontal reference lines (y value, palette index).
    pub hlines: Vec<(f64, usize)>,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Size in pixels.
    pub size: (u32, u32),
    /// Fixed x range (otherwise from the data).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range (otherwise from the data).
    pub y_range: Option<(f64, f64)>,
    /// Fit linear axes to the bulk of the data: points beyond 3 interquartile ranges from the
    /// quartiles are left out of the range and drawn at the axis edge as triangles labelled
    /// with their value (one outlier no longer squeezes the rest into a sliver).
    pub clip_outliers: bool,
}

/// Axis tick text with at most 4 significant digits (log axes produce values such as
/// 9.9999999e-5 for 1e-4).
/// A tick label on a linear axis spanning `span`: a tick within rounding error of zero is `0`
/// (the tick generator's `-1.11e-16`); a log axis passes a span of 0.
fn tick_label_on(v: f64, span: f64) -> String {
    if span > 0.0 && v.abs() <= span * 1e-9 {
        return "0".into();
    }
    tick_label(v)
}

fn tick_label(v: f64) -> String {
    // a typographic minus (U+2212), not a hyphen
    tick_label_ascii(v).replace('-', "−")
}

fn tick_label_ascii(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let s = format!("{:.*}", (3 - a.log10().floor() as i32).clamp(0, 6) as usize, v);
        let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_owned() } else { s };
        return s;
    }
    let e = a.log10().floor() as i32;
    let m = v / 10f64.powi(e);
    let m = (m * 1000.0).round() / 1000.0;
    if (m.abs() - 10.0).abs() < 1e-9 {
        format!("{}e{}", m.signum(), e + 1)
    } else {
        format!("{}e{e}", format!("{m:.3}").trim_end_matches('0').trim_end_matches('.'))
    }
}

impl XyPlot {
    /// An empty 800x500 linear plot.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            bands: Vec::new(),
            hlines: Vec::new(),
            log_x: false,
            log_y: false,
            size: (800, 500),
            x_range: None,
            y_range: None,
            clip_outliers: false,
        }
    }

    /// The fences of [`XyPlot::clip_outliers`] per linear axis: (x fence, y fence), each
    /// `None` when the axis is logarithmic, clipping is off or the data are too few.
    fn fences(&self) -> (Option<Fence>, Option<Fence>) {
        if !self.clip_outliers {
            return (None, None);
        }
        let fence = |mut v: Vec<f64>| -> Option<Fence> {
            v.retain(|x| x.is_finite());
            if v.len() < 8 {
                return None;
            }
            v.sort_by(f64::total_cmp);
            let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
            let (q1, q3) = (q(0.25), q(0.75));
            let iqr = q3 - q1;
            if iqr <= 0.0 {
                return None;
            }
            let (lo, hi) = (q1 - 3.0 * iqr, q3 + 3.0 * iqr);
            // only when something lies outside
            (v[0] < lo || v[v.len() - 1] > hi).then_some((lo, hi))
        };
        let xs: Vec<f64> = self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)).collect();
        let ys: Vec<f64> = self.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).collect();
        (if self.log_x { None } else { fence(xs) }, if self.log_y { None } else { fence(ys) })
    }

    /// Points outside the fences: (series colour, x, y).
    fn clipped(&self) -> Vec<(usize, f64, f64)> {
        let (fx, fy) = self.fences();
        let out = |v: f64, f: Option<(f64, f64)>| f.is_some_and(|(lo, hi)| v < lo || v > hi);
        self.series
            .iter()
            .flat_map(|s| {
                s.points.iter().filter(move |p| out(p.0, fx) || out(p.1, fy)).map(move |p| (s.color, p.0, p.1))
            })
            .collect()
    }

    /// Adds a series.
    pub fn add(&mut self, name: impl Into<String>, points: Vec<(f64, f64)>, style: Style, color: usize) -> &mut Self {
        self.series.push(Series { name: name.into(), points, style, color });
        self
    }

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let keep_x = |x: f64| x.is_finite() && (!self.log_x || x > 0.0);
        let keep_y = |y: f64| y.is_finite() && (!self.log_y || y > 0.0);
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        let (fx, fy) = self.fences();
        let inside = |v: f64, f: Option<(f64, f64)>| f.is_none_or(|(lo, hi)| v >= lo && v <= hi);
        for s in &self.series {
            for &(x, y) in &s.points {
                if keep_x(x) && keep_y(y) && inside(x, fx) && inside(y, fy) {
                    xs.push(x);
                    ys.push(y);
                }
            }
        }
        for b in &self.bands {
            for &(x, lo, hi) in &b.points {
                if keep_x(x) {
                    xs.push(x);
                    ys.extend([lo, hi].into_iter().filter(|v| keep_y(*v)));
                }
            }
        }
        ys.extend(self.hlines.iter().map(|h| h.0).filter(|v| keep_y(*v)));
        let span = |v: &[f64], log: bool| -> (f64, f64) {
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if !lo.is_finite() || !hi.is_finite() {
                return if log { (0.1, 10.0) } else { (0.0, 1.0) };
            }
            if log {
                let (a, b) = (lo.log10(), hi.log10());
                let pad = ((b - a) * 0.05).max(0.05);
                (10f64.powf(a - pad), 10f64.powf(b + pad))
            } else {
                let pad = if hi > lo { (hi - lo) * 0.05 } else { hi.abs().max(1.0) * 0.1 };
                (lo - pad, hi + pad)
            }
        };
        (self.x_range.unwrap_or_else(|| span(&xs, self.log_x)), self.y_range.unwrap_or_else(|| span(&ys, self.log_y)))
    }

    /// The legend's size as a fraction of the plotting area (width, height), estimated from the
    /// longest label at the legend font (DejaVu Sans averages about 0.55 em per character).
    fn legend_fraction(&self) -> (f64, f64) {
        let names: Vec<&str> = self
            .series
            .iter()
            .map(|s| s.name.as_str())
            .chain(self.bands.iter().map(|b| b.name.as_str()))
            .filter(|n| !n.is_empty())
            .collect();
        if names.is_empty() {
            return (0.0, 0.0);
        }
        let chars = names.iter().map(|n| n.chars().count()).max().unwrap_or(0) as f64;
        let (w, h) = (f64::from(self.size.0), f64::from(self.size.1));
        let (area_w, area_h) = (w - 72.0 - 24.0, h - 42.0 - 24.0 - 30.0);
        let lw = (chars * f64::from(TICK_PX) * 0.58 + 50.0) / area_w;
        let lh = (names.len() as f64 * (f64::from(TICK_PX) + 6.0) + 16.0) / area_h;
        (lw.min(1.0), lh.min(0.9))
    }

    /// The corner where the legend hides the fewest data (points and line segments, counted
    /// in the legend's box); when every corner holds data the y axis grows upwards by the
    /// legend's height so that the upper left corner is empty. Returns the corner and the
    /// (possibly raised) top of the y range.
    pub fn legend_corner(&self, xr: (f64, f64), yr: (f64, f64)) -> (Corner, f64) {
        let (lw, lh) = self.legend_fraction();
        if lw == 0.0 {
            return (Corner::UpperLeft, yr.1);
        }
        let fx = |x: f64| {
            if self.log_x { (x.ln() - xr.0.ln()) / (xr.1.ln() - xr.0.ln()) } else { (x - xr.0) / (xr.1 - xr.0) }
        };
        let fy = |y: f64| {
            if self.log_y { (y.ln() - yr.0.ln()) / (yr.1.ln() - yr.0.ln()) } else { (y - yr.0) / (yr.1 - yr.0) }
        };
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for s in &self.series {
            let f: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter(|(x, y)| {
                    x.is_finite() && y.is_finite() && (!self.log_x || *x > 0.0) && (!self.log_y || *y > 0.0)
                })
                .map(|&(x, y)| (fx(x), fy(y)))
                .collect();
            pts.extend(&f);
            if s.style != Style::Points {
                for w in f.windows(2) {
                    for k in 1..8 {
                        let t = f64::from(k) / 8.0;
                        pts.push((w[0].0 + t * (w[1].0 - w[0].0), w[0].1 + t * (w[1].1 - w[0].1)));
                    }
                }
            }
        }
        // a small margin around the box (plotters draws it 5 px in from the corner)
        let (bw, bh) = (lw + 0.02, lh + 0.03);
        let count = |c: Corner| {
            let (xa, xb) = match c {
                Corner::UpperLeft | Corner::LowerLeft => (0.0, bw),
                _ => (1.0 - bw, 1.0),
            };
            let (ya, yb) = match c {
                Corner::UpperLeft | Corner::UpperRight => (1.0 - bh, 1.0),
                _ => (0.0, bh),
            };
            pts.iter().filter(|p| p.0 >= xa && p.0 <= xb && p.1 >= ya && p.1 <= yb).count()
        };
        let order = [Corner::UpperLeft, Corner::UpperRight, Corner::LowerRight, Corner::LowerLeft];
        let best = order.iter().copied().min_by_key(|&c| count(c)).unwrap_or(Corner::UpperLeft);
        if count(best) == 0 || self.y_range.is_some() {
            return (best, yr.1);
        }
        // no empty corner: make room above the data
        let top = if self.log_y {
            (yr.0.ln() + (yr.1.ln() - yr.0.ln()) / (1.0 - bh)).exp()
        } else {
            yr.0 + (yr.1 - yr.0) / (1.0 - bh)
        };
        (Corner::UpperLeft, top)
    }

    /// Renders to PNG bytes (screen size).
    ///
    /// # Errors
    /// [`ReportError::Plot`] when the backend fails.
    pub fn png(&self) -> Result<Vec<u8>> {
        self.png_at(1)
    }

    /// Renders the screen PNG and keeps the plot for the print and SVG copies.
    ///
    /// # Errors
    /// [`ReportError::Plot`] when the backend fails.
    pub fn render(&self) -> Result<Figure> {
        Ok(Figure { png: self.png()?, source: Some(Box::new(Plot::Xy(self.clone()))) })
    }

    /// Renders to PNG bytes at `k` times the size, every length scaled.
    ///
    /// # Errors
    /// [`ReportError::Plot`] when the backend fails.
    pub fn png_at(&self, k: u32) -> Result<Vec<u8>> {
        raster(self.size, k, &self.title, |root, k| self.paint(root, k))
    }

    /// Renders to an SVG document (screen size).
    ///
    /// # Errors
    /// [`ReportError::Plot`] when the backend fails.
    pub fn svg(&self) -> Result<String> {
        vector(self.size, |root| self.paint(root, 1))
    }

    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>, k: u32) -> Result<()> {
        let ((x0, x1), (y0, y1)) = self.ranges();
        let (corner, y1) = self.legend_corner((x0, x1), (y0, y1));
        let pos = match corner {
            Corner::UpperLeft => SeriesLabelPosition::UpperLeft,
            Corner::UpperRight => SeriesLabelPosition::UpperRight,
            Corner::LowerLeft => SeriesLabelPosition::LowerLeft,
            Corner::LowerRight => SeriesLabelPosition::LowerRight,
        };
        let r = match (self.log_x, self.log_y) {
            (false, false) => self.draw(root, x0..x1, y0..y1, (x1 - x0, y1 - y0), pos, k),
            (true, false) => self.draw(root, (x0..x1).log_scale(), y0..y1, (0.0, y1 - y0), pos, k),
            (false, true) => self.draw(root, x0..x1, (y0..y1).log_scale(), (x1 - x0, 0.0), pos, k),
            (true, true) => self.draw(root, (x0..x1).log_scale(), (y0..y1).log_scale(), (0.0, 0.0), pos, k),
        };
        r.map_err(|e| ReportError::Plot { figure: self.title.clone(), message: e })?;
        root.present().map_err(|e| ReportError::Plot { figure: self.title.clone(), message: e.to_string() })
    }

    #[allow(clippy::too_many_arguments)] // the two ranges and their spans, the legend, the scale
    fn draw<DB, XR, YR>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
        xr: XR,
        yr: YR,
        spans: (f64, f64),
        legend_pos: SeriesLabelPosition,
        k: u32,
    ) -> std::result::Result<(), String>
    where
        DB: DrawingBackend,
        XR: AsRangedCoord<Value = f64>,
        YR: AsRangedCoord<Value = f64>,
        XR::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
        YR::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        let ki = i32::try_from(k).unwrap_or(1);
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20 * k))
            .margin(12 * k)
            .x_label_area_size(42 * k)
            .y_label_area_size(72 * k)
            .build_cartesian_2d(xr, yr)
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(("sans-serif", TICK_PX * k))
            .axis_desc_style(("sans-serif", AXIS_PX * k))
            .light_line_style(RGBColor(235, 235, 235).stroke_width(k.div_ceil(2)))
            .bold_line_style(BLACK.mix(0.2).stroke_width(k))
            .axis_style(BLACK.stroke_width(k))
            .x_label_formatter(&|v| tick_label_on(*v, spans.0))
            .y_label_formatter(&|v| tick_label_on(*v, spans.1))
            .draw()
            .map_err(|x| e(&x))?;
        let mut any_legend = false;
        for b in &self.bands {
            let c = PALETTE[b.color % PALETTE.len()];
            let mut poly: Vec<(f64, f64)> = b.points.iter().map(|p| (p.0, p.2)).collect();
            poly.extend(b.points.iter().rev().map(|p| (p.0, p.1)));
            let s = chart.draw_series(std::iter::once(Polygon::new(poly, c.mix(0.18).filled()))).map_err(|x| e(&x))?;
            if !b.name.is_empty() {
                any_legend = true;
                s.label(b.name.as_str()).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5 * ki), (x + 18 * ki, y + 5 * ki)], c.mix(0.3).filled())
                });
            }
        }
        for &(y, ci) in &self.hlines {
            let c = PALETTE[ci % PALETTE.len()];
            let (xa, xb) = self.ranges().0;
            chart
                .draw_series(DashedLineSeries::new(vec![(xa, y), (xb, y)], 6 * k, 4 * k, c.stroke_width(k)))
                .map_err(|x| e(&x))?;
        }
        for s in &self.series {
            let c = PALETTE[s.color % PALETTE.len()];
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| {
                    x.is_finite() && y.is_finite() && (!self.log_x || *x > 0.0) && (!self.log_y || *y > 0.0)
                })
                .collect();
            if s.style == Style::LinePoints {
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3 * k, c.filled()))).map_err(|x| e(&x))?;
            }
            let anno = match s.style {
                Style::Line | Style::LinePoints => {
                    chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2 * k))).map_err(|x| e(&x))?
                }
                Style::Dashed => chart
                    .draw_series(DashedLineSeries::new(pts.clone(), 8 * k, 5 * k, c.stroke_width(2 * k)))
                    .map_err(|x| e(&x))?,
                Style::Points => {
                    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3 * k, c.filled()))).map_err(|x| e(&x))?
                }
            };
            if !s.name.is_empty() {
                any_legend = true;
                // the legend's sample is drawn as the series is: solid, dashed, circles, or both
                let a = anno.label(s.name.as_str());
                match s.style {
                    Style::Line => {
                        a.legend(move |(x, y)| Rectangle::new([(x, y - ki), (x + 18 * ki, y + ki)], c.filled()));
                    }
                    Style::Dashed => {
                        a.legend(move |(x, y)| {
                            EmptyElement::at((x, y))
                                + Rectangle::new([(0, -ki), (6 * ki, ki)], c.filled())
                                + Rectangle::new([(12 * ki, -ki), (18 * ki, ki)], c.filled())
                        });
                    }
                    Style::Points => {
                        a.legend(move |(x, y)| Circle::new((x + 9 * ki, y), 3 * k, c.filled()));
                    }
                    Style::LinePoints => {
                        a.legend(move |(x, y)| {
                            EmptyElement::at((x, y))
                                + Rectangle::new([(0, -ki), (18 * ki, ki)], c.filled())
                                + Circle::new((9 * ki, 0), 3 * k, c.filled())
                        });
                    }
                }
            }
        }
        // points beyond the fitted axes: a triangle at the edge, labelled with the value
        let clipped = self.clipped();
        if !clipped.is_empty() {
            let (xr, yr) = (chart.x_range(), chart.y_range());
            for (ci, x, y) in clipped {
                let c = PALETTE[ci % PALETTE.len()];
                let (cx, cy) = (x.clamp(xr.start, xr.end), y.clamp(yr.start, yr.end));
                let label = format!(
                    "{} ({}, {})",
                    if y < yr.start {
                        "↓"
                    } else if y > yr.end {
                        "↑"
                    } else if x < xr.start {
                        "←"
                    } else {
                        "→"
                    },
                    tick_label(fmt_value(x)),
                    tick_label(fmt_value(y))
                );
                let dx = if cx > xr.start + 0.6 * (xr.end - xr.start) { -150 * ki } else { 10 * ki };
                let dy = if cy < yr.start + 0.5 * (yr.end - yr.start) { -22 * ki } else { 6 * ki };
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at((cx, cy))
                            + TriangleMarker::new((0, 0), 7 * k, c.filled())
                            + Text::new(label, (dx, dy), ("sans-serif", TICK_PX * k).into_font().color(&BLACK)),
                    ))
                    .map_err(|x| e(&x))?;
            }
        }
        if any_legend {
            chart
                .configure_series_labels()
                .position(legend_pos)
                .margin(10 * k)
                .legend_area_size(30 * k)
                .label_font(("sans-serif", TICK_PX * k))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(200, 200, 200).stroke_width(k))
                .draw()
                .map_err(|x| e(&x))?;
        }
        Ok(())
    }
}

/// A filled-contour map of `z(x, y)` on a regular grid with isolines and a colour scale.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// Title.
    pub title: String,
    /// X label.
    pub x_label: String,
    /// Y label.
    pub y_label: String,
    /// Label of z (colour bar).
    pub z_label: String,
    /// Grid x coordinates (ascending).
    pub xs: Vec<f64>,
    /// Grid y coordinates (ascending).
    pub ys: Vec<f64>,
    /// `z[j][i]` at (`xs[i]`, `ys[j]`).
    pub z: Vec<Vec<f64>>,
    /// Points to overlay (design points).
    pub overlay: Vec<(f64, f64)>,
    /// Number of isolines.
    pub levels: usize,
}

impl Heatmap {
    /// A |B| map of an axisymmetric device (r, z in m; |B| in T, `b_t[j][i]` at `(r[i], z[j])`)
    /// with mm axes: the one figure `mrlab magnetics solve --map` and chapter 7 both draw.
    pub fn field_map(title: &str, r_m: &[f64], z_m: &[f64], b_t: Vec<Vec<f64>>) -> Self {
        Self {
            title: title.into(),
            x_label: "r [mm]".into(),
            y_label: "z [mm]".into(),
            z_label: "|B| [T]".into(),
            xs: r_m.iter().map(|v| v * 1e3).collect(),
            ys: z_m.iter().map(|v| v * 1e3).collect(),
            z: b_t,
            overlay: Vec::new(),
            levels: 10,
        }
    }
}

fn viridis(t: f64) -> RGBColor {
    // 5-stop approximation of viridis
    const S: [(f64, f64, f64); 5] =
        [(68.0, 1.0, 84.0), (59.0, 82.0, 139.0), (33.0, 145.0, 140.0), (94.0, 201.0, 98.0), (253.0, 231.0, 37.0)];
    let t = t.clamp(0.0, 1.0) * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let (a, b) = (S[i], S[i + 1]);
    let lerp = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

impl Heatmap {
    /// Screen size in pixels.
    const SIZE: (u32, u32) = (800, 560);

    /// Renders to PNG bytes (800x560).
    ///
    /// # Errors
    /// [`ReportError::Plot`] when the backend fails or the grid is inconsistent.
    pub fn png(&self) -> Result<Vec<u8>> {
        self.png_at(1)
    }

    /// Renders the screen PNG and keeps the map for the print and SVG copies.
    ///
    /// # Errors
    /// [`ReportError::Plot`] when the backend fails or the grid is inconsistent.
    pub fn render(&self) -> Result<Figure> {
        Ok(Figure { png: self.png()?, source: Some(Box::new(Plot::Heatmap(self.clone()))) })
    }

    /// Renders to PNG bytes at `k` times the size, every length scaled.
    ///
    /// # Errors
    /// [`ReportError::Plot`] when the backend fails or the grid is inconsistent.
    pub fn png_at(&self, k: u32) -> Result<Vec<u8>> {
        raster(Self::SIZE, k, &self.title, |root, k| self.paint(root, k))
    }

    /// Renders to an SVG document (screen size).
    ///
    /// # Errors
    /// [`ReportError::Plot`] when the backend fails or the grid is inconsistent.
    pub fn svg(&self) -> Result<String> {
        vector(Self::SIZE, |root| self.paint(root, 1))
    }

    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>, k: u32) -> Result<()> {
        let fail = |m: String| ReportError::Plot { figure: self.title.clone(), message: m };
        let (nx, ny) = (self.xs.len(), self.ys.len());
        if nx < 2 || ny < 2 || self.z.len() != ny || self.z.iter().any(|r| r.len() != nx) {
            return Err(fail("grid dimensions do not match".into()));
        }
        let zmin = self.z.iter().flatten().copied().filter(|v| v.is_finite()).fold(f64::INFINITY, f64::min);
        let zmax = self.z.iter().flatten().copied().filter(|v| v.is_finite()).fold(f64::NEG_INFINITY, f64::max);
        let zspan = if zmax > zmin { zmax - zmin } else { 1.0 };
        let (main, bar) = root.split_horizontally(700 * k);
        let e = |x: &dyn std::fmt::Display| fail(x.to_string());
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, ("sans-serif", 18 * k))
            .margin(12 * k)
            .x_label_area_size(42 * k)
            .y_label_area_size(64 * k)
            .build_cartesian_2d(self.xs[0]..self.xs[nx - 1], self.ys[0]..self.ys[ny - 1])
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(("sans-serif", TICK_PX * k))
            .axis_desc_style(("sans-serif", AXIS_PX * k))
            .axis_style(BLACK.stroke_width(k))
            .draw()
            .map_err(|x| e(&x))?;
        // cells centred on grid nodes
        let mut cells = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let xa = if i == 0 { self.xs[0] } else { 0.5 * (self.xs[i - 1] + self.xs[i]) };
                let xb = if i + 1 == nx { self.xs[nx - 1] } else { 0.5 * (self.xs[i] + self.xs[i + 1]) };
                let ya = if j == 0 { self.ys[0] } else { 0.5 * (self.ys[j - 1] + self.ys[j]) };
                let yb = if j + 1 == ny { self.ys[ny - 1] } else { 0.5 * (self.ys[j] + self.ys[j + 1]) };
                let c = viridis((self.z[j][i] - zmin) / zspan);
                cells.push(Rectangle::new([(xa, ya), (xb, yb)], c.filled()));
            }
        }
        chart.draw_series(cells).map_err(|x| e(&x))?;
        // isolines by marching squares
        let levels = self.levels.max(1);
        for lv in 1..=levels {
            let lev = zmin + zspan * lv as f64 / (levels + 1) as f64;
            let segs = marching_squares(&self.xs, &self.ys, &self.z, lev);
            chart
                .draw_series(segs.into_iter().map(|s| PathElement::new(vec![s.0, s.1], WHITE.mix(0.8).stroke_width(k))))
                .map_err(|x| e(&x))?;
        }
        chart.draw_series(self.overlay.iter().map(|&p| Circle::new(p, 4 * k, RED.filled()))).map_err(|x| e(&x))?;
        // colour bar
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(40 * k)
            .margin_bottom(54 * k)
            .margin_right(8 * k)
            .y_label_area_size(56 * k)
            .build_cartesian_2d(0.0..1.0, zmin..zmin + zspan)
            .map_err(|x| e(&x))?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(self.z_label.as_str())
            .label_style(("sans-serif", 12 * k))
            .axis_desc_style(("sans-serif", TICK_PX * k))
            .axis_style(BLACK.stroke_width(k))
            .draw()
            .map_err(|x| e(&x))?;
        let steps = 64;
        cb.draw_series((0..steps).map(|s| {
            let a = zmin + zspan * s as f64 / steps as f64;
            let b = zmin + zspan * (s + 1) as f64 / steps as f64;
            Rectangle::new([(0.0, a), (1.0, b)], viridis((s as f64 + 0.5) / steps as f64).filled())
        }))
        .map_err(|x| e(&x))?;
        root.present().map_err(|x| e(&x))
    }
}

type Seg = ((f64, f64), (f64, f64));

fn marching_squares(xs: &[f64], ys: &[f64], z: &[Vec<f64>], lev: f64) -> Vec<Seg> {
    let mut out = Vec::new();
    let interp = |p: (f64, f64), q: (f64, f64), zp: f64, zq: f64| {
        let t = if (zq - zp).abs() < 1e-300 { 0.5 } else { (lev - zp) / (zq - zp) };
        (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1))
    };
    for j in 0..ys.len() - 1 {
        for i in 0..xs.len() - 1 {
            let c = [(xs[i], ys[j]), (xs[i + 1], ys[j]), (xs[i + 1], ys[j + 1]), (xs[i], ys[j + 1])];
            let v = [z[j][i], z[j][i + 1], z[j + 1][i + 1], z[j + 1][i]];
            if v.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let mut pts = Vec::with_capacity(4);
            for k in 0..4 {
                let (a, b) = (k, (k + 1) % 4);
                if (v[a] < lev) != (v[b] < lev) {
                    pts.push(interp(c[a], c[b], v[a], v[b]));
                }
            }
            if pts.len() == 2 {
                out.push((pts[0], pts[1]));
            } else if pts.len() == 4 {
                out.push((pts[0], pts[1]));
                out.push((pts[2], pts[3]));
            }
        }
    }
    out
}

/// PNG bytes; a print copy records 300 dpi (so a paper imports it at its intended size).
fn encode_png(rgb: &[u8], w: u32, h: u32, title: &str, print: bool) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        if print {
            enc.set_pixel_dims(Some(png::PixelDimensions {
                xppu: PRINT_PX_PER_M,
                yppu: PRINT_PX_PER_M,
                unit: png::Unit::Meter,
            }));
        }
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Balanced);
        let mut wr =
            enc.write_header().map_err(|e| ReportError::Plot { figure: title.to_owned(), message: e.to_string() })?;
        wr.write_image_data(rgb).map_err(|e| ReportError::Plot { figure: title.to_owned(), message: e.to_string() })?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_text_with_embedded_font_and_is_deterministic() {
        let mut p = XyPlot::new("Flow curve τ(γ̇)", "shear rate [1/s]", "shear stress [Pa]");
        p.add("data", (1..20).map(|i| (i as f64, (i as f64).sqrt())).collect(), Style::Points, 0);
        p.add("fit", (1..20).map(|i| (i as f64, (i as f64).sqrt())).collect(), Style::Line, 1);
        p.log_x = true;
        let a = p.png().expect("render");
        let b = p.png().expect("render");
        assert_eq!(a, b, "same input, same bytes");
        assert_eq!(&a[1..4], b"PNG");
        // decode and check that text pixels (dark grey anti-aliased) exist in the caption area
        let dec = png::Decoder::new(std::io::Cursor::new(&a));
        let mut r = dec.read_info().expect("png");
        let mut img = vec![0; r.output_buffer_size().expect("size")];
        r.next_frame(&mut img).expect("frame");
        let caption_dark = img[..800 * 3 * 30].chunks(3).filter(|p| p[0] < 100 && p[1] < 100 && p[2] < 100).count();
        assert!(caption_dark > 50, "caption text was drawn ({caption_dark} dark pixels)");
    }

    /// The lowest row with ink of `text` drawn at `px` pixels.
    fn bottom_row(text: &str, px: u32) -> usize {
        ensure_font();
        let (w, h) = (200u32, 160u32);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.draw_text(text, &("sans-serif", px).into_font().color(&BLACK), (10, 20)).expect("text");
            root.present().expect("present");
        }
        (0..h as usize).rev().find(|&y| (0..w as usize).any(|x| buf[(y * w as usize + x) * 3] < 128)).expect("ink")
    }

    #[test]
    fn a_decimal_point_sits_on_the_baseline() {
        // the bottom of '.' is the baseline; '1' (no overshoot in DejaVu Sans) ends there too
        for px in [TICK_PX, AXIS_PX, 12, 18, 20] {
            assert_eq!(bottom_row(".", px), bottom_row("1", px), "at {px} px");
        }
        // the odd size the figures used before shows the defect this guards against
        assert_ne!(
            bottom_row(".", 13),
            bottom_row("1", 13),
            "13 px no longer misplaces the point: the guard may be dropped"
        );
    }

    #[test]
    fn the_legend_goes_where_it_hides_nothing() {
        // data rising from lower left to upper right: the empty corners are upper left and
        // lower right; the legend takes the first
        let mut p = XyPlot::new("t", "x", "y");
        p.add("rising", (0..50).map(|i| (f64::from(i), f64::from(i))).collect(), Style::Line, 0);
        let (xr, yr) = p.ranges();
        assert_eq!(p.legend_corner(xr, yr).0, Corner::UpperLeft);
        // a peak in the upper left (the eq. 4.6 comparison's small-gap peaks): another corner
        let mut q = XyPlot::new("t", "x", "y");
        q.add("peak", (0..50).map(|i| (f64::from(i), 100.0 * (-f64::from(i) / 5.0).exp())).collect(), Style::Line, 0);
        let (xr, yr) = q.ranges();
        let (c, top) = q.legend_corner(xr, yr);
        assert_eq!(c, Corner::UpperRight, "the decaying curve leaves the upper right empty");
        assert_eq!(top, yr.1);
        // a box filled everywhere: the axis grows so that the legend sits above the data
        let mut f = XyPlot::new("t", "x", "y");
        f.add("noise", (0..400).map(|i| (f64::from(i % 20), f64::from((i * 7919) % 97))).collect(), Style::Points, 0);
        let (xr, yr) = f.ranges();
        let (c, top) = f.legend_corner(xr, yr);
        assert_eq!(c, Corner::UpperLeft);
        assert!(top > yr.1, "the y range grows to make room");
    }

    #[test]
    fn one_outlier_does_not_squeeze_the_rest() {
        // 80 residuals within ±3 and one at −38 (the ch4 diagnostics): the axis fits the bulk,
        // the outlier is listed as clipped
        let mut p = XyPlot::new("t", "run", "residual");
        let mut pts: Vec<(f64, f64)> = (0..80).map(|i| (f64::from(i), 3.0 * ((f64::from(i) * 0.7).sin()))).collect();
        pts.push((80.0, -38.0));
        p.add("r", pts, Style::Points, 0);
        p.hlines.push((3.5, 1));
        p.clip_outliers = true;
        let (_, (y0, y1)) = p.ranges();
        assert!(y0 > -5.0 && y1 < 5.0, "y range {y0}..{y1} fits the bulk and the ±3.5 limits");
        assert_eq!(p.clipped(), vec![(0, 80.0, -38.0)]);
        assert!(p.png().is_ok());
        p.clip_outliers = false;
        assert!(p.ranges().1.0 < -38.0, "without clipping the outlier sets the range");
    }

    #[test]
    fn print_copy_scales_every_length_and_records_300_dpi() {
        let mut p = XyPlot::new("Damping force −0.5 to 0.5", "velocity [m/s]", "force [N]");
        p.add(
            "fit",
            (0..50).map(|i| (f64::from(i) * 0.02 - 0.5, (f64::from(i) * 0.3).sin())).collect(),
            Style::Dashed,
            1,
        );
        p.add(
            "data",
            (0..50).map(|i| (f64::from(i) * 0.02 - 0.5, (f64::from(i) * 0.3).cos())).collect(),
            Style::Points,
            0,
        );
        let fig = p.render().expect("render");
        assert_eq!(fig.png, p.png().expect("png"), "the page embeds the screen PNG");
        let source = fig.source.expect("plot kept for the print copies");
        let print = source.print_png().expect("print");
        assert_eq!(print, source.print_png().expect("print"), "deterministic");
        let dec = png::Decoder::new(std::io::Cursor::new(&print));
        let r = dec.read_info().expect("png");
        let info = r.info();
        assert_eq!((info.width, info.height), (800 * PRINT_SCALE, 500 * PRINT_SCALE));
        let dims = info.pixel_dims.expect("pHYs chunk");
        assert_eq!(dims.unit, png::Unit::Meter);
        // 300 dpi = 11 811 px/m (300 / 0.0254 = 11 811.02)
        assert_eq!(dims.xppu, 11_811);
        assert!((f64::from(dims.xppu) * 0.0254 - f64::from(PRINT_DPI)).abs() < 0.01);
        // the ink scales with the lengths: a 3x copy carries about 9x the dark pixels of the
        // screen copy (strokes, markers and glyphs all 3x in both directions), not 3x (lines
        // drawn one pixel wide at the larger size)
        let dark = |bytes: &[u8]| {
            let mut r = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().expect("png");
            let mut img = vec![0; r.output_buffer_size().expect("size")];
            r.next_frame(&mut img).expect("frame");
            img.chunks(3).filter(|c| c.iter().map(|&v| u32::from(v)).sum::<u32>() < 3 * 160).count() as f64
        };
        let ratio = dark(&print) / dark(&fig.png);
        assert!((6.5..11.0).contains(&ratio), "ink ratio {ratio}");
        // fonts stay even at the print scale (the decimal point on the baseline)
        for px in [TICK_PX, AXIS_PX, 12, 18, 20] {
            assert_eq!(px * PRINT_SCALE % 2, 0);
            assert_eq!(
                bottom_row(".", px * PRINT_SCALE),
                bottom_row("1", px * PRINT_SCALE),
                "at {} px",
                px * PRINT_SCALE
            );
        }
    }

    #[test]
    fn svg_copy_keeps_text_as_text_and_escapes_it() {
        let mut p = XyPlot::new("τ_y < 5 kPa & rising", "field [kA/m]", "stress [Pa]");
        p.add("a <b>", vec![(0.0, -1.0), (1.0, 2.0)], Style::Line, 0);
        let svg = p.svg().expect("svg");
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{}", &svg[..80]);
        assert!(svg.contains("τ_y &lt; 5 kPa &amp; rising"), "title escaped as text");
        assert!(svg.contains("a &lt;b&gt;"), "legend escaped");
        assert!(!svg.contains("<b>"));
        assert!(svg.contains("field [kA/m]") && svg.contains("−1"), "axis text and typographic minus");
        assert!(svg.contains(SVG_FONTS) && !svg.contains("font-family=\"sans-serif\""));
        assert_eq!(svg, p.svg().expect("svg"), "deterministic");
        let hm = Heatmap {
            title: "z".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            z_label: "z".into(),
            xs: vec![0.0, 1.0, 2.0],
            ys: vec![0.0, 1.0],
            z: vec![vec![0.0, 1.0, 2.0], vec![1.0, 2.0, 3.0]],
            overlay: vec![],
            levels: 2,
        };
        let svg = hm.svg().expect("svg");
        assert!(svg.matches("<rect").count() >= 6 + 64, "six cells and the colour bar");
        let png = hm.png_at(PRINT_SCALE).expect("png");
        let r = png::Decoder::new(std::io::Cursor::new(&png)).read_info().expect("png");
        assert_eq!((r.info().width, r.info().height), (800 * PRINT_SCALE, 560 * PRINT_SCALE));
    }

    #[test]
    fn marching_squares_finds_circle() {
        let xs: Vec<f64> = (0..41).map(|i| -1.0 + i as f64 * 0.05).collect();
        let z: Vec<Vec<f64>> = xs.iter().map(|y| xs.iter().map(|x| x * x + y * y).collect()).collect();
        let segs = marching_squares(&xs, &xs, &z, 0.25);
        assert!(!segs.is_empty());
        for (a, b) in segs {
            for p in [a, b] {
                let r = (p.0 * p.0 + p.1 * p.1).sqrt();
                assert!((r - 0.5).abs() < 0.01, "isoline point at radius {r}");
            }
        }
    }
}

#[cfg(test)]
mod tick_tests {
    use super::{tick_label, tick_label_on};

    #[test]
    fn ticks_are_rounded() {
        assert_eq!(tick_label(9.9999999e-5), "1e−4");
        assert_eq!(tick_label(1e-7), "1e−7");
        assert_eq!(tick_label(2.5e-6), "2.5e−6");
        assert_eq!(tick_label(0.1), "0.1");
        assert_eq!(tick_label(0.0099999), "0.01");
        assert_eq!(tick_label(1500.0), "1500");
        assert_eq!(tick_label(-0.25), "−0.25");
        assert_eq!(tick_label(-2.5e-6), "−2.5e−6");
        assert_eq!(tick_label(35.0), "35");
    }

    #[test]
    fn a_zero_tick_reads_zero() {
        // the ch8 force-velocity axis: a tick generated at -1.11e-16 on a span of 0.6 m/s
        assert_eq!(tick_label_on(-1.11e-16, 0.6), "0");
        assert_eq!(tick_label_on(0.2, 0.6), "0.2");
        // a log axis (span 0) keeps tiny values
        assert_eq!(tick_label_on(1e-16, 0.0), "1e−16");
    }
}

//! The benches' PNG figures, on `plotters` (bitmap backend): line plots with a title, axis
//! titles and tick labels in a bundled font (DejaVu Sans, subset, `bench/assets`), a legend,
//! linear or log10 x, fixed or padded ranges, dashed labelled reference lines and an
//! equal-aspect mode for trajectories; [`ecdf`] for empirical CDFs. No system font, C
//! library or display is needed.
//!
//! Bad input (no series, an empty series, a non-finite point, x <= 0 on a log axis, a bad
//! range, an image too small) is a [`PlotError`], never a panic.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;

/// DejaVu Sans, subset to Latin, Greek and a few symbols (licence beside it).
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans-subset.ttf");
const FAMILY: &str = "sans-serif";

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Nothing to draw.
    #[error("no series to plot")]
    NoSeries,
    /// A series without points.
    #[error("series {series} has no points")]
    EmptySeries {
        /// Its index.
        series: usize,
    },
    /// A NaN or infinite coordinate.
    #[error("series {series} point {index} is not finite")]
    NonFinitePoint {
        /// The series' index.
        series: usize,
        /// The point's index.
        index: usize,
    },
    /// x <= 0 on a log axis.
    #[error("series {series} point {index}: x = {x} cannot be shown on a log axis")]
    NonPositiveOnLogAxis {
        /// The series' index.
        series: usize,
        /// The point's index.
        index: usize,
        /// Its x.
        x: f64,
    },
    /// A parameter out of its domain.
    #[error("{name}: {reason}")]
    InvalidParameter {
        /// The parameter.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// An empirical CDF of no samples.
    #[error("no samples")]
    NoSamples,
    /// A NaN or infinite sample.
    #[error("sample {index} is not finite")]
    NonFiniteSample {
        /// Its index.
        index: usize,
    },
    /// plotters' drawing or the PNG encoding failed.
    #[error("drawing {path}: {reason}")]
    Draw {
        /// The file (empty when drawing to memory).
        path: PathBuf,
        /// The backend's error.
        reason: String,
    },
}

/// One polyline.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Points in data units, drawn in order.
    pub points: Vec<(f64, f64)>,
    /// RGB colour.
    pub colour: [u8; 3],
    /// Line width in pixels (1-6).
    pub width: u32,
    /// Legend label (none: not in the legend).
    pub label: Option<String>,
}

impl Series {
    /// A series without a label.
    pub fn new(points: Vec<(f64, f64)>, colour: [u8; 3], width: u32) -> Self {
        Self {
            points,
            colour,
            width,
            label: None,
        }
    }

    /// The same with a legend label.
    pub fn labelled(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }
}

/// A dashed horizontal line across the plot, labelled at its right end.
#[derive(Debug, Clone, PartialEq)]
pub struct RefLine {
    /// Its height in data units.
    pub y: f64,
    /// Its label.
    pub label: String,
    /// RGB colour.
    pub colour: [u8; 3],
}

/// The x axis' scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Base-10 logarithmic (every x must be > 0).
    Log10,
}

/// Where the legend goes (inside the plot area).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Legend {
    /// Upper left corner.
    UpperLeft,
    /// Upper right corner.
    UpperRight,
    /// Lower left corner.
    LowerLeft,
    /// Lower right corner.
    LowerRight,
}

/// A figure: series, axes, title, legend, size.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The series, drawn in order (later on top).
    pub series: Vec<Series>,
    /// Title above the plot.
    pub title: String,
    /// x axis title (with its unit).
    pub x_label: String,
    /// y axis title (with its unit).
    pub y_label: String,
    /// x scale.
    pub x_scale: Scale,
    /// Fixed x range (else the data's, padded by 5 %).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range (else the data's, padded by 5 %).
    pub y_range: Option<(f64, f64)>,
    /// Dashed reference lines.
    pub ref_lines: Vec<RefLine>,
    /// Legend corner.
    pub legend: Legend,
    /// Image width (px).
    pub width: u32,
    /// Image height (px).
    pub height: u32,
    /// One metre (unit) the same length on both axes (trajectories; linear x only).
    pub equal_aspect: bool,
}

impl Figure {
    /// A 900 x 560 figure of `series`, linear axes, no titles.
    pub fn new(series: Vec<Series>) -> Self {
        Self {
            series,
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            x_scale: Scale::Linear,
            x_range: None,
            y_range: None,
            ref_lines: vec![],
            legend: Legend::UpperRight,
            width: 900,
            height: 560,
            equal_aspect: false,
        }
    }

    /// Draws the figure into a PNG file.
    pub fn save(&self, path: &Path) -> Result<(), PlotError> {
        let buf = self.render()?;
        let err = |reason: String| PlotError::Draw {
            path: path.to_path_buf(),
            reason,
        };
        let img = image::RgbImage::from_raw(self.width, self.height, buf)
            .ok_or_else(|| err("the buffer does not match the image size".into()))?;
        img.save(path).map_err(|e| err(e.to_string()))
    }

    /// Draws the figure into an RGB buffer (`width * height * 3` bytes, row-major).
    pub fn render(&self) -> Result<Vec<u8>, PlotError> {
        self.check()?;
        register_font();
        let (x_range, y_range) = self.ranges()?;
        let mut buf = vec![0u8; self.width as usize * self.height as usize * 3];
        let err = |e: &dyn std::fmt::Display| PlotError::Draw {
            path: PathBuf::new(),
            reason: e.to_string(),
        };
        {
            let root =
                BitMapBackend::with_buffer(&mut buf, (self.width, self.height)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| err(&e))?;
            let mut builder = ChartBuilder::on(&root);
            builder
                .margin(12)
                .x_label_area_size(X_AREA)
                .y_label_area_size(Y_AREA);
            if !self.title.is_empty() {
                builder.caption(&self.title, (FAMILY, 20));
            }
            let (x0, x1) = x_range;
            let y = y_range.0..y_range.1;
            match self.x_scale {
                Scale::Linear => {
                    let chart = builder.build_cartesian_2d(x0..x1, y).map_err(|e| err(&e))?;
                    self.draw_chart(chart).map_err(|e| err(&e))?;
                }
                Scale::Log10 => {
                    let chart = builder
                        .build_cartesian_2d((x0..x1).log_scale(), y)
                        .map_err(|e| err(&e))?;
                    self.draw_chart(chart).map_err(|e| err(&e))?;
                }
            }
            root.present().map_err(|e| err(&e))?;
        }
        Ok(buf)
    }

    fn draw_chart<'a, DB, X>(
        &self,
        mut chart: ChartContext<'a, DB, Cartesian2d<X, RangedCoordf64>>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
    where
        DB: DrawingBackend + 'a,
        X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let mut mesh = chart.configure_mesh();
        mesh.light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(200, 200, 200))
            .label_style((FAMILY, 14))
            .axis_desc_style((FAMILY, 15));
        if !self.x_label.is_empty() {
            mesh.x_desc(&self.x_label);
        }
        if !self.y_label.is_empty() {
            mesh.y_desc(&self.y_label);
        }
        mesh.x_label_formatter(&|x| tick_label(*x))
            .y_label_formatter(&|y| tick_label(*y))
            .draw()?;
        let (x_lo, x_hi) = {
            let r = chart.x_range();
            (r.start, r.end)
        };
        for line in &self.ref_lines {
            let colour = rgb(line.colour);
            chart.draw_series(DashedLineSeries::new(
                vec![(x_lo, line.y), (x_hi, line.y)],
                8,
                6,
                colour.stroke_width(1),
            ))?;
            let style = (FAMILY, 13)
                .into_font()
                .color(&colour)
                .pos(Pos::new(HPos::Right, VPos::Bottom));
            chart.draw_series(std::iter::once(Text::new(
                line.label.clone(),
                (x_hi, line.y),
                style,
            )))?;
        }
        let mut labelled = false;
        for s in &self.series {
            let colour = rgb(s.colour);
            let style = colour.stroke_width(s.width);
            let drawn = chart.draw_series(LineSeries::new(s.points.iter().copied(), style))?;
            if let Some(label) = &s.label {
                labelled = true;
                drawn.label(label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(3))
                });
            }
        }
        if labelled {
            chart
                .configure_series_labels()
                .position(match self.legend {
                    Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
                    Legend::UpperRight => SeriesLabelPosition::UpperRight,
                    Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
                    Legend::LowerRight => SeriesLabelPosition::LowerRight,
                })
                .label_font((FAMILY, 14))
                .background_style(WHITE.mix(0.9))
                .border_style(RGBColor(160, 160, 160))
                .draw()?;
        }
        Ok(())
    }

    fn check(&self) -> Result<(), PlotError> {
        let bad = |name: &str, reason: &str| PlotError::InvalidParameter {
            name: name.to_string(),
            reason: reason.to_string(),
        };
        if self.width < 200 || self.height < 150 || self.width > 8000 || self.height > 8000 {
            return Err(bad(
                "width x height",
                "must be within 200 x 150 .. 8000 x 8000 px",
            ));
        }
        if self.series.is_empty() {
            return Err(PlotError::NoSeries);
        }
        if self.equal_aspect && self.x_scale == Scale::Log10 {
            return Err(bad("equal_aspect", "needs a linear x axis"));
        }
        for (i, s) in self.series.iter().enumerate() {
            if s.points.is_empty() {
                return Err(PlotError::EmptySeries { series: i });
            }
            if !(1..=6).contains(&s.width) {
                return Err(bad(&format!("series[{i}].width"), "must be 1..=6 px"));
            }
            for (k, &(x, y)) in s.points.iter().enumerate() {
                if !x.is_finite() || !y.is_finite() {
                    return Err(PlotError::NonFinitePoint {
                        series: i,
                        index: k,
                    });
                }
                if self.x_scale == Scale::Log10 && x <= 0.0 {
                    return Err(PlotError::NonPositiveOnLogAxis {
                        series: i,
                        index: k,
                        x,
                    });
                }
            }
        }
        for (name, r) in [("x_range", self.x_range), ("y_range", self.y_range)] {
            if let Some((lo, hi)) = r {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(bad(name, "must be finite with lo < hi"));
                }
            }
        }
        if let (Scale::Log10, Some((lo, _))) = (self.x_scale, self.x_range) {
            if lo <= 0.0 {
                return Err(bad("x_range", "must be > 0 on a log axis"));
            }
        }
        for (i, l) in self.ref_lines.iter().enumerate() {
            if !l.y.is_finite() {
                return Err(bad(&format!("ref_lines[{i}].y"), "must be finite"));
            }
        }
        Ok(())
    }

    /// The axes' ranges: fixed, else the data's padded by 5 % of the span (on a log axis, of
    /// the span in decades); equal aspect widens one axis to the plot area's shape.
    fn ranges(&self) -> Result<(Span, Span), PlotError> {
        let pts = || self.series.iter().flat_map(|s| s.points.iter());
        let bounds = |f: &dyn Fn(&(f64, f64)) -> f64| {
            pts()
                .map(f)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                })
        };
        let log = self.x_scale == Scale::Log10;
        let mut x = match self.x_range {
            Some(r) => r,
            None if log => {
                let (lo, hi) = bounds(&|p| p.0.log10());
                let (lo, hi) = padded(lo, hi);
                (10f64.powf(lo), 10f64.powf(hi))
            }
            None => {
                let (lo, hi) = bounds(&|p| p.0);
                padded(lo, hi)
            }
        };
        let mut y = self.y_range.unwrap_or_else(|| {
            let (lo, hi) = bounds(&|p| p.1);
            padded(lo, hi)
        });
        if self.equal_aspect {
            // Pixels of the plot area per unit on each axis made equal by widening one span.
            let caption = if self.title.is_empty() { 0 } else { 30 };
            let w = f64::from(self.width.saturating_sub(24 + Y_AREA));
            let h = f64::from(self.height.saturating_sub(24 + X_AREA + caption));
            let (sx, sy) = (x.1 - x.0, y.1 - y.0);
            if sx / w > sy / h {
                let grow = (sx / w * h - sy) / 2.0;
                y = (y.0 - grow, y.1 + grow);
            } else {
                let grow = (sy / h * w - sx) / 2.0;
                x = (x.0 - grow, x.1 + grow);
            }
        }
        for (name, (lo, hi)) in [("x", x), ("y", y)] {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(PlotError::InvalidParameter {
                    name: format!("{name} range"),
                    reason: format!("the data span {lo}..{hi} cannot be drawn"),
                });
            }
        }
        Ok((x, y))
    }
}

/// An axis' range (lo, hi).
type Span = (f64, f64);

/// Pixels for the x axis' labels and title, and for the y axis'.
const X_AREA: u32 = 50;
const Y_AREA: u32 = 70;

/// The data span padded by 5 % each side; a zero span widened by 10 % of the value (1 at 0).
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = if hi - lo > 0.0 {
        (lo, hi)
    } else {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - d, hi + d)
    };
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// A tick label: plain from 0.01 to 100000, else as `2e-3`; no trailing zeros.
fn tick_label(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if !(0.01..100_000.0).contains(&a) {
        let s = format!("{v:.0e}");
        s.replace("e0", "")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".into()
        } else {
            s.to_string()
        }
    }
}

fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // A bundled, valid font: refusal would be a build defect (a test draws text).
        if plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_err() {
            eprintln!("plot: the bundled font did not load; text will be missing");
        }
    });
}

/// The empirical CDF `F(x) = #{samples <= x} / n` as a step polyline: for each distinct
/// value `v` (ascending) the points `(v, F(v-))` and `(v, F(v))`, from `(min, 0)` to
/// `(max, 1)`.
pub fn ecdf(samples: &[f64]) -> Result<Vec<(f64, f64)>, PlotError> {
    if samples.is_empty() {
        return Err(PlotError::NoSamples);
    }
    if let Some(index) = samples.iter().position(|v| !v.is_finite()) {
        return Err(PlotError::NonFiniteSample { index });
    }
    let mut v = samples.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    let mut out = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j < v.len() && v[j] == v[i] {
            j += 1;
        }
        out.push((v[i], i as f64 / n));
        out.push((v[i], j as f64 / n));
        i = j;
    }
    Ok(out)
}

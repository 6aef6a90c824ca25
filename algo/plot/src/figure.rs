//! Line plots: several series with a legend (colour swatch + label), optional title and
//! axis titles, linear or log10 x axis, dashed horizontal reference lines, fixed or
//! automatic ranges. Lines are clipped to the plot area.

use std::path::Path;

use image::RgbImage;

use crate::axis::{linear_ticks, log_ticks, Tick};
use crate::canvas::Rect;
use crate::draw::draw;
use crate::error::{invalid, PlotError};
use crate::font::{text_height, text_width};

/// One polyline of a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Points in data units, drawn in order.
    pub points: Vec<(f64, f64)>,
    /// RGB colour.
    pub color: [u8; 3],
    /// Line thickness (pixels, 1-4).
    pub thickness: u32,
    /// Legend label; empty = not in the legend.
    pub label: String,
}

impl Series {
    /// An unlabelled series.
    pub fn new(points: Vec<(f64, f64)>, color: [u8; 3], thickness: u32) -> Self {
        Series {
            points,
            color,
            thickness,
            label: String::new(),
        }
    }

    /// The same series with a legend label.
    pub fn labelled(mut self, label: impl Into<String>) -> Self {
        self.label = label.into();
        self
    }
}

/// Image size and aspect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotStyle {
    /// Image width (pixels).
    pub width: u32,
    /// Image height (pixels).
    pub height: u32,
    /// Same scale on both axes (for trajectories; linear x only).
    pub equal_aspect: bool,
}

impl Default for PlotStyle {
    /// 900 x 600 pixels (fits a screen and a paper column at 150 dpi), free aspect.
    fn default() -> Self {
        PlotStyle {
            width: 900,
            height: 600,
            equal_aspect: false,
        }
    }
}

/// How the x axis maps data to pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    /// Proportional to x.
    #[default]
    Linear,
    /// Proportional to log10(x); every x must be > 0.
    Log10,
}

/// Where the legend box goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPlace {
    /// Right of the plot area, outside it (never hides data).
    #[default]
    Right,
    /// Inside the plot area, top-left corner.
    TopLeft,
    /// Inside the plot area, top-right corner.
    TopRight,
    /// Inside the plot area, bottom-left corner.
    BottomLeft,
    /// Inside the plot area, bottom-right corner.
    BottomRight,
}

/// A dashed horizontal line across the plot area, labelled at its right end.
#[derive(Debug, Clone, PartialEq)]
pub struct RefLine {
    /// Height (data units).
    pub y: f64,
    /// Label (may be empty).
    pub label: String,
    /// RGB colour.
    pub color: [u8; 3],
}

/// A complete plot: series plus annotations. Build with [`Figure::new`] and struct update.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The polylines, drawn in order (later ones on top).
    pub series: Vec<Series>,
    /// Size and aspect.
    pub style: PlotStyle,
    /// Title above the plot (may be empty).
    pub title: String,
    /// x-axis title under the tick labels (may be empty).
    pub x_label: String,
    /// y-axis title, written upwards left of the tick labels (may be empty).
    pub y_label: String,
    /// x-axis scale.
    pub x_scale: Scale,
    /// Fixed x range (data units); `None` = data bounds padded by 5 %.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range (data units); `None` = data bounds padded by 5 %.
    pub y_range: Option<(f64, f64)>,
    /// Horizontal reference lines.
    pub ref_lines: Vec<RefLine>,
    /// Legend position (a legend is drawn when any series has a label).
    pub legend: LegendPlace,
}

impl Figure {
    /// `series` in `style`, no annotations, automatic ranges, linear axes.
    pub fn new(series: Vec<Series>, style: PlotStyle) -> Self {
        Figure {
            series,
            style,
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            x_scale: Scale::Linear,
            x_range: None,
            y_range: None,
            ref_lines: vec![],
            legend: LegendPlace::Right,
        }
    }

    /// Renders the figure to an RGB image.
    pub fn render(&self) -> Result<RgbImage, PlotError> {
        let layout = self.layout()?;
        Ok(draw(self, &layout))
    }

    /// Renders the figure and writes it as a PNG to `path`.
    pub fn save(&self, path: &Path) -> Result<(), PlotError> {
        self.render()?
            .save(path)
            .map_err(|source| PlotError::Write {
                path: path.to_path_buf(),
                source,
            })
    }

    fn log_x(&self) -> bool {
        self.x_scale == Scale::Log10
    }

    /// Checks everything, then sizes the margins and axes.
    fn layout(&self) -> Result<Layout, PlotError> {
        self.validate()?;
        let log = self.log_x();
        let tx = |x: f64| if log { x.log10() } else { x };
        let mut b = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for p in self.series.iter().flat_map(|s| s.points.iter()) {
            let x = tx(p.0);
            b = (b.0.min(x), b.1.max(x), b.2.min(p.1), b.3.max(p.1));
        }
        let (x0, x1) = match self.x_range {
            Some((lo, hi)) => (tx(lo), tx(hi)),
            None => pad(b.0, b.1),
        };
        let (y0, y1) = match self.y_range {
            Some(r) => r,
            None => pad(b.2, b.3),
        };
        if !((x1 - x0).is_finite() && (y1 - y0).is_finite()) {
            return Err(invalid(
                "series",
                "the data range overflows f64 (values near +-1e308)",
            ));
        }
        let legend = self.legend_size();
        let (w, h) = (self.style.width, self.style.height);
        let mut lay = Layout {
            plot: Rect {
                left: 0.0,
                top: 0.0,
                right: 0.0,
                bottom: 0.0,
            },
            x: (x0, x1),
            y: (y0, y1),
            log_x: log,
            x_ticks: vec![],
            y_ticks: vec![],
            legend,
        };
        // Margins depend on the y labels, an equal aspect on the margins: iterate.
        for _ in 0..3 {
            lay.y_ticks = linear_ticks(lay.y.0, lay.y.1, 6.0);
            let label_w = lay
                .y_ticks
                .iter()
                .filter_map(|t| t.label.as_deref())
                .map(|s| text_width(s, TEXT))
                .max()
                .unwrap_or(0);
            let y_title = if self.y_label.is_empty() {
                0
            } else {
                text_height(TEXT) + 8
            };
            let left = MARGIN.max(label_w + 16 + y_title);
            let right = match (legend, self.legend) {
                (Some((lw, _)), LegendPlace::Right) => lw + 24,
                _ => MARGIN,
            };
            let bottom = MARGIN + if self.x_label.is_empty() { 0 } else { 14 };
            let (min_w, min_h) = (left + right + 40, MARGIN + bottom + 40);
            if w < min_w || h < min_h {
                return Err(PlotError::InvalidSize {
                    width: w,
                    height: h,
                    min_width: min_w,
                    min_height: min_h,
                });
            }
            lay.plot = Rect {
                left: left as f64,
                top: MARGIN as f64,
                right: (w - right) as f64,
                bottom: (h - bottom) as f64,
            };
            if self.style.equal_aspect {
                let (pw, ph) = (
                    lay.plot.right - lay.plot.left,
                    lay.plot.bottom - lay.plot.top,
                );
                let scale = ((x1 - x0) / pw).max((y1 - y0) / ph);
                let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
                lay.x = (cx - scale * pw / 2.0, cx + scale * pw / 2.0);
                lay.y = (cy - scale * ph / 2.0, cy + scale * ph / 2.0);
            }
        }
        lay.y_ticks = linear_ticks(lay.y.0, lay.y.1, 6.0);
        lay.x_ticks = if log {
            log_ticks(lay.x.0, lay.x.1)
        } else {
            linear_ticks(lay.x.0, lay.x.1, 8.0)
        };
        Ok(lay)
    }

    fn validate(&self) -> Result<(), PlotError> {
        let s = self.style;
        if s.width == 0 || s.height == 0 {
            return Err(PlotError::InvalidSize {
                width: s.width,
                height: s.height,
                min_width: 2 * MARGIN + 40,
                min_height: 2 * MARGIN + 40,
            });
        }
        if self.series.is_empty() {
            return Err(PlotError::NoSeries);
        }
        let log = self.log_x();
        for (i, sr) in self.series.iter().enumerate() {
            if sr.points.is_empty() {
                return Err(PlotError::EmptySeries { series: i });
            }
            if let Some(index) = sr
                .points
                .iter()
                .position(|p| !p.0.is_finite() || !p.1.is_finite())
            {
                return Err(PlotError::NonFinitePoint { series: i, index });
            }
            if log {
                if let Some(index) = sr.points.iter().position(|p| p.0 <= 0.0) {
                    let x = sr.points[index].0;
                    return Err(PlotError::NonPositiveOnLogAxis {
                        series: i,
                        index,
                        x,
                    });
                }
            }
            if !(1..=4).contains(&sr.thickness) {
                return Err(invalid(
                    format!("series[{i}].thickness"),
                    format!("must be 1-4 pixels, got {}", sr.thickness),
                ));
            }
        }
        for (name, r) in [("x_range", self.x_range), ("y_range", self.y_range)] {
            if let Some((lo, hi)) = r {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(invalid(
                        name,
                        format!("needs finite lo < hi, got {lo}, {hi}"),
                    ));
                }
                if name == "x_range" && log && lo <= 0.0 {
                    return Err(invalid(name, format!("log axis needs lo > 0, got {lo}")));
                }
            }
        }
        if log && s.equal_aspect {
            return Err(invalid("style.equal_aspect", "needs a linear x axis"));
        }
        if let Some(i) = self.ref_lines.iter().position(|r| !r.y.is_finite()) {
            return Err(invalid(format!("ref_lines[{i}].y"), "is not finite"));
        }
        Ok(())
    }

    /// (width, height) of the legend box, `None` when no series has a label.
    fn legend_size(&self) -> Option<(u32, u32)> {
        let labels: Vec<&str> = self.labelled().map(|s| s.label.as_str()).collect();
        let widest = labels.iter().map(|l| text_width(l, TEXT)).max()?;
        Some((
            2 * LEGEND_PAD + SWATCH_W + 6 + widest,
            2 * LEGEND_PAD + labels.len() as u32 * LEGEND_ROW - 4,
        ))
    }

    /// The series with a legend label.
    pub(crate) fn labelled(&self) -> impl Iterator<Item = &Series> {
        self.series.iter().filter(|s| !s.label.is_empty())
    }
}

/// Renders `series` to an RGB image (no legend unless a series has a label).
pub fn render(series: &[Series], style: PlotStyle) -> Result<RgbImage, PlotError> {
    Figure::new(series.to_vec(), style).render()
}

/// Renders `series` and writes the PNG to `path`.
pub fn line_plot(series: &[Series], style: PlotStyle, path: &Path) -> Result<(), PlotError> {
    Figure::new(series.to_vec(), style).save(path)
}

/// Smallest margin on each side (pixels): room for tick labels.
pub(crate) const MARGIN: u32 = 40;
/// Font scale of all text (a 3x5 glyph becomes 6x10 pixels).
pub(crate) const TEXT: u32 = 2;
pub(crate) const LEGEND_PAD: u32 = 6;
pub(crate) const LEGEND_ROW: u32 = 16;
pub(crate) const SWATCH_W: u32 = 18;
pub(crate) const GRID: [u8; 3] = [225, 225, 225];
pub(crate) const MINOR: [u8; 3] = [242, 242, 242];
pub(crate) const AXIS: [u8; 3] = [120, 120, 120];
pub(crate) const INK: [u8; 3] = [60, 60, 60];
pub(crate) const WHITE: [u8; 3] = [255, 255, 255];

/// Data bounds padded by 5 % (a degenerate span is widened first).
fn pad(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = if hi - lo <= 1e-12 * lo.abs().max(hi.abs()).max(1.0) {
        let d = if lo.abs() > 0.0 { 0.1 * lo.abs() } else { 1.0 };
        (lo - d, hi + d)
    } else {
        (lo, hi)
    };
    let span = hi - lo;
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// Where everything goes, in pixels and axis units.
pub(crate) struct Layout {
    pub plot: Rect,
    /// x range in axis units (log10 of the data on a log axis).
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub log_x: bool,
    pub x_ticks: Vec<Tick>,
    pub y_ticks: Vec<Tick>,
    /// Legend box (width, height), `None` without labels.
    pub legend: Option<(u32, u32)>,
}

impl Layout {
    /// Pixel of an axis-unit x.
    pub fn px(&self, x: f64) -> f64 {
        self.plot.left + (x - self.x.0) / (self.x.1 - self.x.0) * (self.plot.right - self.plot.left)
    }

    /// Pixel of a data y.
    pub fn py(&self, y: f64) -> f64 {
        self.plot.top
            + (1.0 - (y - self.y.0) / (self.y.1 - self.y.0)) * (self.plot.bottom - self.plot.top)
    }

    /// Pixel of a data point.
    pub fn to_px(&self, p: (f64, f64)) -> (f64, f64) {
        let x = if self.log_x { p.0.log10() } else { p.0 };
        (self.px(x), self.py(p.1))
    }
}

#[cfg(test)]
#[path = "figure_tests.rs"]
mod tests;

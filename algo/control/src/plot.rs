//! Minimal PNG line plots that need no system fonts: lines are drawn on an RGB buffer
//! (the `image` crate only encodes), grid lines at 1-2-5 steps, tick labels in a built-in
//! 3x5 pixel digit font. Written for the bench; enough for trajectories and traces.

use std::path::Path;

use image::{Rgb, RgbImage};

use crate::error::ControlError;

/// One polyline of a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Points in data units.
    pub points: Vec<(f64, f64)>,
    /// RGB colour.
    pub color: [u8; 3],
    /// Line thickness (pixels, 1-4).
    pub thickness: u32,
}

/// Plot layout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotStyle {
    /// Image width (pixels).
    pub width: u32,
    /// Image height (pixels).
    pub height: u32,
    /// Same scale on both axes (for trajectories).
    pub equal_aspect: bool,
}

impl Default for PlotStyle {
    /// 900 x 600 pixels, free aspect.
    fn default() -> Self {
        PlotStyle {
            width: 900,
            height: 600,
            equal_aspect: false,
        }
    }
}

/// 3x5 glyphs for "0123456789-.", one row per u8 (3 low bits, MSB = left).
const GLYPHS: [[u8; 5]; 12] = [
    [7, 5, 5, 5, 7],
    [2, 6, 2, 2, 7],
    [7, 1, 7, 4, 7],
    [7, 1, 7, 1, 7],
    [5, 5, 7, 1, 1],
    [7, 4, 7, 1, 7],
    [7, 4, 7, 5, 7],
    [7, 1, 1, 1, 1],
    [7, 5, 7, 5, 7],
    [7, 5, 7, 1, 7],
    [0, 0, 7, 0, 0],
    [0, 0, 0, 0, 2],
];

const MARGIN: u32 = 40;
const SCALE: u32 = 2;

struct Canvas {
    img: RgbImage,
}

impl Canvas {
    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as u32) < self.img.width() && (y as u32) < self.img.height() {
            self.img.put_pixel(x as u32, y as u32, Rgb(c));
        }
    }

    fn line(&mut self, a: (f64, f64), b: (f64, f64), c: [u8; 3], thickness: u32) {
        let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil().max(1.0) as usize;
        let t = thickness.clamp(1, 4) as i64;
        for i in 0..=steps {
            let f = i as f64 / steps as f64;
            let x = (a.0 + f * (b.0 - a.0)).round() as i64;
            let y = (a.1 + f * (b.1 - a.1)).round() as i64;
            for dx in 0..t {
                for dy in 0..t {
                    self.put(x + dx - t / 2, y + dy - t / 2, c);
                }
            }
        }
    }

    fn text(&mut self, x: i64, y: i64, s: &str, c: [u8; 3]) {
        let mut cx = x;
        for ch in s.chars() {
            let g = match ch {
                '0'..='9' => Some(ch as usize - '0' as usize),
                '-' => Some(10),
                '.' => Some(11),
                _ => None,
            };
            if let Some(g) = g {
                for (row, bits) in GLYPHS[g].iter().enumerate() {
                    for col in 0..3 {
                        if bits & (4 >> col) != 0 {
                            for sx in 0..SCALE as i64 {
                                for sy in 0..SCALE as i64 {
                                    self.put(
                                        cx + col * SCALE as i64 + sx,
                                        y + row as i64 * SCALE as i64 + sy,
                                        c,
                                    );
                                }
                            }
                        }
                    }
                }
            }
            cx += 4 * SCALE as i64;
        }
    }
}

/// A 1-2-5 step giving about `target` intervals over `span`.
fn nice_step(span: f64, target: f64) -> f64 {
    let raw = (span / target).max(1e-12);
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

fn label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".into()
    } else {
        s
    }
}

/// Data bounds of all series, padded by 5 %.
fn bounds(series: &[Series]) -> (f64, f64, f64, f64) {
    let mut b = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in series.iter().flat_map(|s| s.points.iter()) {
        if p.0.is_finite() && p.1.is_finite() {
            b = (b.0.min(p.0), b.1.max(p.0), b.2.min(p.1), b.3.max(p.1));
        }
    }
    if !b.0.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |lo: f64, hi: f64| {
        let span = (hi - lo).max(1e-9);
        (lo - 0.05 * span, hi + 0.05 * span)
    };
    let (x0, x1) = pad(b.0, b.1);
    let (y0, y1) = pad(b.2, b.3);
    (x0, x1, y0, y1)
}

/// Renders `series` to a PNG at `path`.
pub fn line_plot(series: &[Series], style: PlotStyle, path: &Path) -> Result<(), ControlError> {
    let img = render(series, style);
    img.save(path)
        .map_err(|e| ControlError::Plot(format!("{}: {e}", path.display())))
}

/// Renders `series` to an RGB image.
pub fn render(series: &[Series], style: PlotStyle) -> RgbImage {
    let (w, h) = (
        style.width.max(2 * MARGIN + 10),
        style.height.max(2 * MARGIN + 10),
    );
    let mut canvas = Canvas {
        img: RgbImage::from_pixel(w, h, Rgb([255, 255, 255])),
    };
    let (mut x0, mut x1, mut y0, mut y1) = bounds(series);
    let (pw, ph) = ((w - 2 * MARGIN) as f64, (h - 2 * MARGIN) as f64);
    if style.equal_aspect {
        let scale = ((x1 - x0) / pw).max((y1 - y0) / ph);
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        x0 = cx - scale * pw / 2.0;
        x1 = cx + scale * pw / 2.0;
        y0 = cy - scale * ph / 2.0;
        y1 = cy + scale * ph / 2.0;
    }
    let to_px = |p: (f64, f64)| {
        (
            MARGIN as f64 + (p.0 - x0) / (x1 - x0) * pw,
            MARGIN as f64 + (1.0 - (p.1 - y0) / (y1 - y0)) * ph,
        )
    };
    let grid = [225, 225, 225];
    let axis = [120, 120, 120];
    let ink = [60, 60, 60];
    let (sx, sy) = (nice_step(x1 - x0, 8.0), nice_step(y1 - y0, 6.0));
    let mut gx = (x0 / sx).ceil() * sx;
    while gx <= x1 {
        let (px, _) = to_px((gx, y0));
        let c = if gx.abs() < sx * 1e-6 { axis } else { grid };
        canvas.line((px, MARGIN as f64), (px, (h - MARGIN) as f64), c, 1);
        canvas.text(px as i64 - 6, (h - MARGIN + 8) as i64, &label(gx, sx), ink);
        gx += sx;
    }
    let mut gy = (y0 / sy).ceil() * sy;
    while gy <= y1 {
        let (_, py) = to_px((x0, gy));
        let c = if gy.abs() < sy * 1e-6 { axis } else { grid };
        canvas.line((MARGIN as f64, py), ((w - MARGIN) as f64, py), c, 1);
        canvas.text(2, py as i64 - 5, &label(gy, sy), ink);
        gy += sy;
    }
    let (l, r, t, b) = (
        MARGIN as f64,
        (w - MARGIN) as f64,
        MARGIN as f64,
        (h - MARGIN) as f64,
    );
    for (a, c) in [
        ((l, t), (r, t)),
        ((r, t), (r, b)),
        ((r, b), (l, b)),
        ((l, b), (l, t)),
    ] {
        canvas.line(a, c, ink, 1);
    }
    for s in series {
        for pair in s.points.windows(2) {
            if pair.iter().all(|p| p.0.is_finite() && p.1.is_finite()) {
                canvas.line(to_px(pair[0]), to_px(pair[1]), s.color, s.thickness);
            }
        }
    }
    canvas.img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_lines_in_their_colour_inside_the_frame() {
        let s = Series {
            points: vec![(0.0, 0.0), (1.0, 1.0)],
            color: [255, 0, 0],
            thickness: 2,
        };
        let img = render(&[s], PlotStyle::default());
        let red = img.pixels().filter(|p| p.0 == [255, 0, 0]).count();
        assert!(red > 500, "{red}");
        // Nothing red in the margins.
        for (x, y, p) in img.enumerate_pixels() {
            if p.0 == [255, 0, 0] {
                assert!((MARGIN - 2..=900 - MARGIN + 2).contains(&x) && y >= MARGIN - 2);
            }
        }
        assert_eq!(nice_step(10.0, 5.0), 2.0);
        assert_eq!(nice_step(0.7, 7.0), 0.1);
        assert_eq!(label(-0.0001, 0.1), "0");
        assert_eq!(label(2.5, 0.5), "2.5");
    }
}

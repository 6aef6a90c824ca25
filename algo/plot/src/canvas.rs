//! Drawing primitives on an RGB buffer: clipped pixels, thick lines, dashed lines, filled
//! rectangles, and text in the built-in font (horizontal or rotated a quarter turn).

use image::{Rgb, RgbImage};

use crate::font;

/// A pixel rectangle, edges inclusive (`left <= right`, `top <= bottom`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rect {
    pub left: f64,
    pub top: f64,
    pub right: f64,
    pub bottom: f64,
}

/// An image being drawn.
pub(crate) struct Canvas {
    pub img: RgbImage,
}

impl Canvas {
    /// A white canvas.
    pub fn new(width: u32, height: u32) -> Self {
        Canvas {
            img: RgbImage::from_pixel(width, height, Rgb([255, 255, 255])),
        }
    }

    /// Sets one pixel; outside the image is ignored.
    pub fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as u32) < self.img.width() && (y as u32) < self.img.height() {
            self.img.put_pixel(x as u32, y as u32, Rgb(c));
        }
    }

    /// A straight line `thickness` pixels wide (square pen centred on the line).
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), c: [u8; 3], thickness: u32) {
        self.dashed(a, b, c, thickness, None);
    }

    /// A line drawn only where `dash = Some((on, off))` (pixels) is on; `None` is solid.
    pub fn dashed(
        &mut self,
        a: (f64, f64),
        b: (f64, f64),
        c: [u8; 3],
        thickness: u32,
        dash: Option<(usize, usize)>,
    ) {
        let steps = (b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil().max(1.0) as usize;
        let t = thickness.max(1) as i64;
        for i in 0..=steps {
            if let Some((on, off)) = dash {
                if i % (on + off) >= on {
                    continue;
                }
            }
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

    /// The part of segment `a`-`b` inside `r` (Liang-Barsky), then drawn.
    pub fn clipped_line(&mut self, a: (f64, f64), b: (f64, f64), r: Rect, c: [u8; 3], t: u32) {
        if let Some((p, q)) = clip(a, b, r) {
            self.line(p, q, c, t);
        }
    }

    /// A filled rectangle with corners `(x0, y0)` and `(x1, y1)` (inclusive).
    pub fn fill(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: [u8; 3]) {
        for y in y0.min(y1)..=y0.max(y1) {
            for x in x0.min(x1)..=x0.max(x1) {
                self.put(x, y, c);
            }
        }
    }

    /// Text with its top-left corner at `(x, y)`, each font pixel `scale` pixels wide.
    pub fn text(&mut self, x: i64, y: i64, s: &str, c: [u8; 3], scale: u32) {
        let k = scale.max(1) as i64;
        let mut dots = vec![];
        font::for_each_dot(s, |dx, dy| dots.push((dx as i64, dy as i64)));
        for (dx, dy) in dots {
            self.fill(
                x + dx * k,
                y + dy * k,
                x + dx * k + k - 1,
                y + dy * k + k - 1,
                c,
            );
        }
    }

    /// Text rotated a quarter turn counter-clockwise (reads bottom to top): the glyphs'
    /// top edge is column `x`, and the first character starts at row `y_bottom`.
    pub fn text_up(&mut self, x: i64, y_bottom: i64, s: &str, c: [u8; 3], scale: u32) {
        let k = scale.max(1) as i64;
        let mut dots = vec![];
        font::for_each_dot(s, |dx, dy| dots.push((dx as i64, dy as i64)));
        for (dx, dy) in dots {
            // Unrotated (dx, dy) -> rotated: column = dy, row = -dx.
            let (px, py) = (x + dy * k, y_bottom - dx * k - (k - 1));
            self.fill(px, py, px + k - 1, py + k - 1, c);
        }
    }
}

/// Liang-Barsky clipping of segment `a`-`b` to `r`; `None` when nothing is inside.
pub(crate) fn clip(a: (f64, f64), b: (f64, f64), r: Rect) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - r.left),
        (dx, r.right - a.0),
        (-dy, a.1 - r.top),
        (dy, r.bottom - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: Rect = Rect {
        left: 0.0,
        top: 0.0,
        right: 10.0,
        bottom: 10.0,
    };

    #[test]
    fn clipping_known_answers() {
        assert_eq!(
            clip((2.0, 2.0), (8.0, 8.0), R),
            Some(((2.0, 2.0), (8.0, 8.0)))
        );
        assert_eq!(
            clip((-5.0, 5.0), (15.0, 5.0), R),
            Some(((0.0, 5.0), (10.0, 5.0)))
        );
        assert_eq!(clip((-5.0, -1.0), (15.0, -1.0), R), None);
        assert_eq!(clip((11.0, 0.0), (20.0, 9.0), R), None);
        let (p, q) = clip((-10.0, 0.0), (10.0, 20.0), R).unwrap();
        assert!(
            (p.0 - 0.0).abs() < 1e-12 && (p.1 - 10.0).abs() < 1e-12,
            "{p:?}"
        );
        assert!(
            (q.0 - 0.0).abs() < 1e-12 && (q.1 - 10.0).abs() < 1e-12,
            "{q:?}"
        );
    }

    #[test]
    fn text_up_is_the_rotated_text() {
        let mut flat = Canvas::new(40, 40);
        flat.text(5, 5, "F1", [0, 0, 0], 2);
        let mut up = Canvas::new(40, 40);
        up.text_up(5, 34, "F1", [0, 0, 0], 2);
        // Rotating the flat drawing a quarter turn counter-clockwise about its origin gives
        // the upward one: flat (x, y) -> up (5 + (y - 5), 34 - (x - 5)).
        let dark = |c: &Canvas| c.img.pixels().filter(|p| p.0 == [0, 0, 0]).count();
        assert_eq!(dark(&flat), dark(&up));
        for (x, y, p) in flat.img.enumerate_pixels() {
            if p.0 == [0, 0, 0] {
                let (ux, uy) = (5 + (y as i64 - 5), 34 - (x as i64 - 5));
                assert_eq!(up.img.get_pixel(ux as u32, uy as u32).0, [0, 0, 0]);
            }
        }
    }
}

//! Rendering a laid-out [`Figure`]: grid and tick labels, dashed reference lines, the
//! clipped series, the frame, the legend and the titles, in that order.

use image::RgbImage;

use crate::canvas::Canvas;
use crate::figure::{
    Figure, Layout, LegendPlace, RefLine, AXIS, GRID, INK, LEGEND_PAD, LEGEND_ROW, MARGIN, MINOR,
    SWATCH_W, TEXT, WHITE,
};
use crate::font::{text_height, text_width};

/// Draws `fig` at the positions of `lay` (already validated).
pub(crate) fn draw(fig: &Figure, lay: &Layout) -> RgbImage {
    let (w, h) = (fig.style.width, fig.style.height);
    let mut c = Canvas::new(w, h);
    let r = lay.plot;
    let th = text_height(TEXT) as i64;
    for t in &lay.x_ticks {
        let x = lay.px(t.at);
        let col = if t.zero {
            AXIS
        } else if t.label.is_some() {
            GRID
        } else {
            MINOR
        };
        c.line((x, r.top), (x, r.bottom), col, 1);
        if let Some(l) = &t.label {
            let lw = text_width(l, TEXT) as i64;
            c.text(x as i64 - lw / 2, r.bottom as i64 + 8, l, INK, TEXT);
        }
    }
    for t in &lay.y_ticks {
        let y = lay.py(t.at);
        c.line(
            (r.left, y),
            (r.right, y),
            if t.zero { AXIS } else { GRID },
            1,
        );
        if let Some(l) = &t.label {
            let lw = text_width(l, TEXT) as i64;
            c.text(r.left as i64 - 8 - lw, y as i64 - 5, l, INK, TEXT);
        }
    }
    let visible_refs: Vec<&RefLine> = fig
        .ref_lines
        .iter()
        .filter(|l| l.y >= lay.y.0 && l.y <= lay.y.1)
        .collect();
    for l in &visible_refs {
        let y = lay.py(l.y).round();
        c.dashed((r.left, y), (r.right, y), l.color, 1, Some((6, 4)));
    }
    for s in &fig.series {
        if s.points.len() == 1 {
            let p = lay.to_px(s.points[0]);
            c.clipped_line(p, p, r, s.color, s.thickness);
        }
        for pair in s.points.windows(2) {
            c.clipped_line(
                lay.to_px(pair[0]),
                lay.to_px(pair[1]),
                r,
                s.color,
                s.thickness,
            );
        }
    }
    for l in visible_refs.iter().filter(|l| !l.label.is_empty()) {
        let y = lay.py(l.y).round() as i64;
        let lw = text_width(&l.label, TEXT) as i64;
        let x = r.right as i64 - 4 - lw;
        c.fill(x - 2, y - th - 3, x + lw + 1, y - 2, WHITE);
        c.text(x, y - th - 1, &l.label, l.color, TEXT);
    }
    for (a, b) in [
        ((r.left, r.top), (r.right, r.top)),
        ((r.right, r.top), (r.right, r.bottom)),
        ((r.right, r.bottom), (r.left, r.bottom)),
        ((r.left, r.bottom), (r.left, r.top)),
    ] {
        c.line(a, b, INK, 1);
    }
    if let Some((lw, lh)) = lay.legend {
        let (lw, lh) = (lw as i64, lh as i64);
        let inset = 8;
        let (x0, y0) = match fig.legend {
            LegendPlace::Right => (r.right as i64 + 16, r.top as i64),
            LegendPlace::TopLeft => (r.left as i64 + inset, r.top as i64 + inset),
            LegendPlace::TopRight => (r.right as i64 - inset - lw, r.top as i64 + inset),
            LegendPlace::BottomLeft => (r.left as i64 + inset, r.bottom as i64 - inset - lh),
            LegendPlace::BottomRight => (r.right as i64 - inset - lw, r.bottom as i64 - inset - lh),
        };
        c.fill(x0, y0, x0 + lw, y0 + lh, WHITE);
        for (a, b) in [
            ((x0, y0), (x0 + lw, y0)),
            ((x0 + lw, y0), (x0 + lw, y0 + lh)),
            ((x0 + lw, y0 + lh), (x0, y0 + lh)),
            ((x0, y0 + lh), (x0, y0)),
        ] {
            c.line((a.0 as f64, a.1 as f64), (b.0 as f64, b.1 as f64), AXIS, 1);
        }
        for (k, s) in fig.labelled().enumerate() {
            let y = y0 + LEGEND_PAD as i64 + k as i64 * LEGEND_ROW as i64;
            let sx = x0 + LEGEND_PAD as i64;
            c.fill(sx, y + 1, sx + SWATCH_W as i64 - 1, y + 8, s.color);
            c.text(sx + SWATCH_W as i64 + 6, y, &s.label, INK, TEXT);
        }
    }
    if !fig.title.is_empty() {
        let tw = text_width(&fig.title, TEXT) as i64;
        c.text(
            (w as i64 - tw) / 2,
            (MARGIN as i64 - th) / 2,
            &fig.title,
            INK,
            TEXT,
        );
    }
    if !fig.x_label.is_empty() {
        let tw = text_width(&fig.x_label, TEXT) as i64;
        let cx = ((r.left + r.right) / 2.0) as i64;
        c.text(cx - tw / 2, r.bottom as i64 + 28, &fig.x_label, INK, TEXT);
    }
    if !fig.y_label.is_empty() {
        let tw = text_width(&fig.y_label, TEXT) as i64;
        let cy = ((r.top + r.bottom) / 2.0) as i64;
        c.text_up(6, cy + tw / 2, &fig.y_label, INK, TEXT);
    }
    c.img
}

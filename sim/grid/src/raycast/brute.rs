//! Brute-force reference for tests: the entry parameter of the ray into every blocking cell
//! (slab method on half-open squares), minimised.

use super::dda::{clean_range, metres, ray_axes_dir, Axis};
use crate::Grid;

/// The t interval (cell units) during which the ray is inside cell `i` of an axis.
fn slab(a: &Axis, i: i64) -> (f64, f64) {
    if a.step == 0 {
        return if i == a.start {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (f64::INFINITY, f64::NEG_INFINITY)
        };
    }
    let lo = (i as f64 - a.origin) * a.inv;
    let hi = ((i + 1) as f64 - a.origin) * a.inv;
    if a.step > 0 {
        (lo, hi)
    } else {
        (hi, lo)
    }
}

/// Same contract as [`super::cast_dda_cell`], by testing every blocking cell of the grid and
/// of the ring of out-of-grid cells around it.
pub fn cast_brute(
    grid: &Grid,
    x: f64,
    y: f64,
    theta: f64,
    max_range: f64,
) -> (f64, Option<(i64, i64)>) {
    let (s, c) = theta.sin_cos();
    cast_brute_dir(grid, x, y, c, s, max_range)
}

/// [`cast_brute`] for a unit direction vector (same contract as `cast_dda_dir_cell`).
pub fn cast_brute_dir(
    grid: &Grid,
    x: f64,
    y: f64,
    dx: f64,
    dy: f64,
    max_range: f64,
) -> (f64, Option<(i64, i64)>) {
    let Some((ax, ay)) = ray_axes_dir(grid, x, y, dx, dy) else {
        return (0.0, None);
    };
    let max_range = clean_range(max_range);
    if grid.blocks(ax.start, ay.start) {
        return (0.0, Some((ax.start, ay.start)));
    }
    let (w, h) = (grid.width() as i64, grid.height() as i64);
    let mut best: Option<(f64, (i64, i64))> = None;
    for iy in -1..=h {
        let (ylo, yhi) = slab(&ay, iy);
        for ix in -1..=w {
            if !grid.blocks(ix, iy) {
                continue;
            }
            let (xlo, xhi) = slab(&ax, ix);
            let enter = xlo.max(ylo).max(0.0);
            let exit = xhi.min(yhi);
            if enter < exit && best.is_none_or(|(b, _)| enter < b) {
                best = Some((enter, (ix, iy)));
            }
        }
    }
    match best {
        Some((t, cell)) if t * grid.resolution() <= max_range => {
            (metres(t, grid.resolution()), Some(cell))
        }
        _ => (max_range, None),
    }
}

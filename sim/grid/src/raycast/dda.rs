//! The reference caster: a plain Amanatides-Woo traversal.
//!
//! # Conventions (shared by every caster in this module)
//!
//! The ray is worked in *cell units*: `u = (x - origin_x) / resolution`,
//! `v = (y - origin_y) / resolution` (the same expressions as [`Grid::cell_of`], so the start
//! cell is `(floor(u), floor(v))`), direction `(dx, dy)`: a unit vector given by the caller
//! ([`cast_dda_dir`]), or `(cos theta, sin theta)` from `theta.sin_cos()` ([`cast_dda`], which
//! is exactly [`cast_dda_dir`] on that vector). The parameter `t` is the distance along the ray
//! in cells; the returned distance is `t * resolution` metres.
//!
//! A direction vector is accepted when `|dx^2 + dy^2 - 1| <= UNIT_TOLERANCE` (1e-9): any
//! rotation or normalisation in f64 gives that. Others (zero, non-finite, or far from unit
//! length, which would make `t` something other than a distance) are treated like non-finite
//! input: distance 0, no cell.
//!
//! The ray crosses the grid line `k` of an axis at `t = (k - u) * (1 / cos theta)` (resp.
//! `v`, `sin theta`); every caster evaluates exactly this expression, so their results are
//! bit-identical. Cells are half-open (`[k, k + 1)`); a direction component that is exactly
//! zero never crosses a line of that axis. When a ray crosses an x line and a y line at the
//! same `t` (through a corner) it steps diagonally: the two side cells, which it only
//! touches in a point, are not entered.
//!
//! The distance is that of the first entry into a blocking cell ([`Grid::blocks`]: occupied,
//! unknown, or outside the grid), 0 if the start cell blocks, and `max_range` if no blocking
//! cell is entered at a distance `<= max_range`. Non-finite inputs give 0.

use crate::Grid;

/// `floor(x)` as an integer, without a libm call (baseline x86-64 has no SSE4.1 `roundsd`).
/// Saturates for huge |x| like `as`; NaN gives 0.
#[inline(always)]
pub(crate) fn floor_i64(x: f64) -> i64 {
    let i = x as i64;
    // Saturating: below -2^63 `i` is already i64::MIN.
    i.saturating_sub(((i as f64) > x) as i64)
}

/// The traversal state of one axis of a ray.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Axis {
    /// Ray start (cell units).
    pub origin: f64,
    /// `1 / dir`.
    pub inv: f64,
    /// +1, -1, or 0 (the component is exactly 0).
    pub step: i64,
    /// The start cell, `floor(origin)`.
    pub start: i64,
}

impl Axis {
    #[inline(always)]
    pub fn new(origin: f64, dir: f64) -> Axis {
        let step = if dir > 0.0 {
            1
        } else if dir < 0.0 {
            -1
        } else {
            0
        };
        Axis {
            origin,
            inv: 1.0 / dir,
            step,
            start: floor_i64(origin),
        }
    }

    /// The grid line through which the ray leaves cell `cell` (as f64).
    #[inline(always)]
    pub fn exit_line(&self, cell: i64) -> f64 {
        if self.step > 0 {
            (cell + 1) as f64
        } else {
            cell as f64
        }
    }

    /// `t` at which the ray leaves cell `cell` of this axis (`+inf` for a zero component).
    #[inline(always)]
    pub fn exit_t(&self, cell: i64) -> f64 {
        if self.step == 0 {
            f64::INFINITY
        } else {
            (self.exit_line(cell) - self.origin) * self.inv
        }
    }
}

/// Largest accepted `|dx^2 + dy^2 - 1|` of a direction vector (see the module docs). The fast
/// caster's jump margin (1e-6 cells) covers the length error this allows (< 1e-9 relative).
pub const UNIT_TOLERANCE: f64 = 1e-9;

/// Whether `(dx, dy)` is an accepted direction vector (false for NaN and infinities).
#[inline(always)]
pub(crate) fn is_unit(dx: f64, dy: f64) -> bool {
    ((dx * dx + dy * dy) - 1.0).abs() <= UNIT_TOLERANCE
}

/// The two axes of a ray in cell units for a unit direction `(dx, dy)`, or `None` for
/// non-finite input or a direction that is not unit length.
#[inline(always)]
pub(crate) fn ray_axes_dir(grid: &Grid, x: f64, y: f64, dx: f64, dy: f64) -> Option<(Axis, Axis)> {
    if !(x.is_finite() && y.is_finite() && is_unit(dx, dy)) {
        return None;
    }
    let (ox, oy) = grid.origin();
    let res = grid.resolution();
    Some((Axis::new((x - ox) / res, dx), Axis::new((y - oy) / res, dy)))
}

/// Clamps a user range to a usable one (NaN and negative give 0).
#[inline(always)]
pub(crate) fn clean_range(max_range: f64) -> f64 {
    if max_range > 0.0 {
        max_range
    } else {
        0.0
    }
}

/// Metres from a non-negative (possibly -0) cell-unit parameter.
#[inline(always)]
pub(crate) fn metres(t: f64, res: f64) -> f64 {
    if t > 0.0 {
        t * res
    } else {
        0.0
    }
}

/// One reference traversal step: moves (ix, iy) into the next cell along the ray (both
/// axes at once through an exact corner) and refreshes the exit parameters; returns the
/// parameter `t` (cells) at which the new cell is entered. The fast caster uses this same
/// step near obstacles, which is what makes its hits identical to [`cast_dda`]'s.
#[inline(always)]
pub(crate) fn step_cell(
    ax: &Axis,
    ay: &Axis,
    ix: &mut i64,
    iy: &mut i64,
    tx: &mut f64,
    ty: &mut f64,
) -> f64 {
    let t = tx.min(*ty);
    if *tx < *ty {
        *ix += ax.step;
        *tx = ax.exit_t(*ix);
    } else if *ty < *tx {
        *iy += ay.step;
        *ty = ay.exit_t(*iy);
    } else {
        *ix += ax.step;
        *iy += ay.step;
        *tx = ax.exit_t(*ix);
        *ty = ay.exit_t(*iy);
    }
    t
}

/// Distance (m) from (x, y) along heading `theta` (rad, from +x towards +y) to the first
/// blocking cell, at most `max_range` (m). See the module docs for the conventions.
pub fn cast_dda(grid: &Grid, x: f64, y: f64, theta: f64, max_range: f64) -> f64 {
    cast_dda_cell(grid, x, y, theta, max_range).0
}

/// [`cast_dda`], also returning the blocking cell entered (`(ix, iy)`, possibly outside the
/// grid), or `None` when the range ends first (or the input is not finite).
pub fn cast_dda_cell(
    grid: &Grid,
    x: f64,
    y: f64,
    theta: f64,
    max_range: f64,
) -> (f64, Option<(i64, i64)>) {
    // A non-finite theta gives a NaN vector, which is rejected like any bad direction.
    let (s, c) = theta.sin_cos();
    cast_dda_dir_cell(grid, x, y, c, s, max_range)
}

/// Distance (m) from (x, y) along the unit direction `(dx, dy)` to the first blocking cell,
/// at most `max_range` (m); 0 for non-finite input or a non-unit direction.
pub fn cast_dda_dir(grid: &Grid, x: f64, y: f64, dx: f64, dy: f64, max_range: f64) -> f64 {
    cast_dda_dir_cell(grid, x, y, dx, dy, max_range).0
}

/// [`cast_dda_dir`], also returning the blocking cell entered, as [`cast_dda_cell`].
pub fn cast_dda_dir_cell(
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
    let res = grid.resolution();
    let (mut ix, mut iy) = (ax.start, ay.start);
    if grid.blocks(ix, iy) {
        return (0.0, Some((ix, iy)));
    }
    let mut tx = ax.exit_t(ix);
    let mut ty = ay.exit_t(iy);
    loop {
        if tx.min(ty) * res > max_range {
            return (max_range, None);
        }
        let t = step_cell(&ax, &ay, &mut ix, &mut iy, &mut tx, &mut ty);
        if grid.blocks(ix, iy) {
            return (metres(t, res), Some((ix, iy)));
        }
    }
}

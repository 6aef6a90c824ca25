//! The fast caster: safe jumps through open space, exact DDA near obstacles.
//!
//! # Structure
//!
//! [`RayCaster`] keeps the grid padded by one ring of blocking cells (the out-of-grid world
//! next to the border), as one byte plane per direction sector (`8 * N_SUB` sectors, see
//! [`super::sector`]): 0 for a blocking cell, `1 + j` for a free cell with a *safe jump* of
//! `j` cells (0..=254) for headings in that sector. `j` is the larger of two bounds that each
//! hold for every start point in the cell: the directional bound of [`super::sector`], and
//! the isotropic `floor(E - sqrt 2)`, where `E` is the exact Euclidean distance (in cells)
//! from the cell's centre to the nearest blocking cell's centre (Felzenszwalb-Huttenlocher
//! transform over the padded grid, border ring included). The isotropic one is proved here:
//!
//! # Why a jump never skips a blocking cell
//!
//! Let `p` be any point of the (closed) square of cell `c`, `q` any point of the closed
//! square of a blocking cell `b`. Both squares have half-diagonal `sqrt(2)/2`, so
//! `|p - q| >= |centre(c) - centre(b)| - sqrt 2 >= E - sqrt 2 >= j`. To enter `b` a ray from
//! `p` must reach a point of `b`'s square, so it travels at least `j`: every point of the
//! segment `[p, p + (j - MARGIN) d]` is at least `MARGIN` from every blocking square. A ray
//! that leaves the grid first crosses the border ring, whose cells are blocking sites of the
//! transform, so leaving is covered too.
//!
//! The jump starts from the float parameter `t` of the traversal and goes to `t + j - MARGIN`.
//! The cell is recovered with [`Axis::cell_at`], which is exact with respect to the line
//! crossing parameters the reference [`cast_dda`](super::cast_dda) compares, so the fast
//! caster is then in exactly the state the reference is in at that parameter (the reference
//! recomputes every crossing parameter from the cell index, never by accumulation). The
//! float traversal is within ~1e-12 cells of the exact ray, far below `MARGIN` = 1e-6
//! cells, so the reference enters no blocking cell inside a jump either. Near obstacles
//! (`j < JUMP_MIN`) the caster runs the reference's own stepping, so the hit cell and the
//! distance (the same expression, `t * resolution`) are bit-identical to the reference's.

use super::dda::{clean_range, metres, step_cell, Axis};
use super::sector::{orientation, sector_tables};
use crate::Grid;

/// Slack subtracted from every jump (cells); covers float error of the traversal.
const MARGIN: f64 = 1e-6;
/// Smallest safe jump (cells) taken; below it the caster steps cell by cell.
const JUMP_MIN: u8 = 5;
/// Slope slices per octant (sectors = 8 x this).
const N_SUB: usize = 1;

/// A fast exact ray caster for one grid and one maximum range. Gives the same hit cell and
/// distance as [`cast_dda`](super::cast_dda) (see the module docs).
#[derive(Debug, Clone)]
pub struct RayCaster {
    /// One plane of padded cells per direction sector: 0 blocks, else 1 + safe jump
    /// (cells) for headings in that sector.
    planes: Vec<u8>,
    /// Cells per plane.
    np: usize,
    /// Padded width (grid width + 2).
    pw: usize,
    width: i64,
    height: i64,
    origin: (f64, f64),
    resolution: f64,
    max_range: f64,
}

/// Squared Euclidean distance transform of 1D samples `f` (0 at sites, +inf elsewhere) into
/// `d` (Felzenszwalb and Huttenlocher 2012). `v`, `z` are scratch of length n and n + 1.
fn edt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let Some(first) = f.iter().position(|x| x.is_finite()) else {
        d.iter_mut().for_each(|x| *x = f64::INFINITY);
        return;
    };
    // Lower envelope of the parabolas rooted at the finite samples.
    let mut k = 0usize;
    v[0] = first;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in first + 1..f.len() {
        if !f[q].is_finite() {
            continue;
        }
        let qf = q as f64;
        let mut s;
        loop {
            let pf = v[k] as f64;
            s = ((f[q] + qf * qf) - (f[v[k]] + pf * pf)) / (2.0 * (qf - pf));
            if s <= z[k] {
                k -= 1; // z[0] = -inf, so k stays >= 0
            } else {
                break;
            }
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    let mut k = 0usize;
    for (q, dq) in d.iter_mut().enumerate() {
        let qf = q as f64;
        while z[k + 1] < qf {
            k += 1;
        }
        let p = v[k] as f64;
        *dq = (qf - p) * (qf - p) + f[v[k]];
    }
}

/// Exact squared Euclidean distance (cells) from each cell centre of a `w` x `h` row-major
/// mask to the nearest `true` cell (`+inf` if none).
pub(crate) fn squared_edt(mask: &[bool], w: usize, h: usize) -> Vec<f64> {
    let mut g = vec![0.0; w * h];
    let n = w.max(h);
    let (mut f, mut d) = (vec![0.0; n], vec![0.0; n]);
    let (mut v, mut z) = (vec![0usize; n], vec![0.0; n + 1]);
    // Columns.
    for x in 0..w {
        for y in 0..h {
            f[y] = if mask[y * w + x] { 0.0 } else { f64::INFINITY };
        }
        edt_1d(&f[..h], &mut d[..h], &mut v, &mut z);
        for y in 0..h {
            g[y * w + x] = d[y];
        }
    }
    // Rows.
    for y in 0..h {
        f[..w].copy_from_slice(&g[y * w..(y + 1) * w]);
        edt_1d(&f[..w], &mut d[..w], &mut v, &mut z);
        g[y * w..(y + 1) * w].copy_from_slice(&d[..w]);
    }
    g
}

impl RayCaster {
    /// Builds the caster for `grid`, casting at most `max_range` metres (NaN or negative
    /// give 0). O(cells x log(range)) per sector; about 0.2-0.5 s for 400 x 400 cells.
    pub fn new(grid: &Grid, max_range: f64) -> RayCaster {
        let (w, h) = (grid.width(), grid.height());
        let (pw, ph) = (w + 2, h + 2);
        let mut mask = vec![true; pw * ph];
        for iy in 0..h {
            for ix in 0..w {
                mask[(iy + 1) * pw + ix + 1] = grid.cells()[iy * w + ix].blocks();
            }
        }
        let d2 = squared_edt(&mask, pw, ph);
        let np = pw * ph;
        let mut planes = sector_tables(&mask, pw, ph, N_SUB, 254);
        for plane in planes.chunks_mut(np) {
            for ((p, &b), &e2) in plane.iter_mut().zip(&mask).zip(&d2) {
                if b {
                    *p = 0;
                } else {
                    // Isotropic bound (see the module docs), whichever is longer.
                    let j = (e2.sqrt() - std::f64::consts::SQRT_2)
                        .floor()
                        .clamp(0.0, 254.0) as u8;
                    *p = 1 + j.max(*p);
                }
            }
        }
        RayCaster {
            planes,
            np,
            pw,
            width: w as i64,
            height: h as i64,
            origin: grid.origin(),
            resolution: grid.resolution(),
            max_range: clean_range(max_range),
        }
    }

    /// The maximum range (m).
    pub fn max_range(&self) -> f64 {
        self.max_range
    }

    /// Bytes used by the acceleration structure.
    pub fn memory_bytes(&self) -> usize {
        self.planes.len()
    }

    /// Padded index of grid cell (ix, iy), which must lie in the grid or its border ring.
    #[inline(always)]
    fn idx(&self, ix: i64, iy: i64) -> usize {
        ((iy + 1) as usize) * self.pw + (ix + 1) as usize
    }

    /// Distance (m) from (x, y) along `theta` (rad) to the first blocking cell, at most the
    /// caster's max range; equal to [`cast_dda`](super::cast_dda).
    #[inline]
    pub fn cast(&self, x: f64, y: f64, theta: f64) -> f64 {
        self.cast_cell(x, y, theta).0
    }

    /// [`RayCaster::cast`], also returning the blocking cell entered (as
    /// [`cast_dda_cell`](super::cast_dda_cell)).
    pub fn cast_cell(&self, x: f64, y: f64, theta: f64) -> (f64, Option<(i64, i64)>) {
        let res = self.resolution;
        let (ox, oy) = self.origin;
        if !(x.is_finite() && y.is_finite() && theta.is_finite()) {
            return (0.0, None);
        }
        let (s, c) = theta.sin_cos();
        let ax = Axis::new((x - ox) / res, c);
        let ay = Axis::new((y - oy) / res, s);
        let (o, m) = orientation(c, s);
        #[allow(clippy::unnecessary_min_or_max)] // N_SUB may be 1
        let sub = ((m * N_SUB as f64) as usize).min(N_SUB - 1);
        let plane = &self.planes[(o * N_SUB + sub) * self.np..(o * N_SUB + sub + 1) * self.np];
        self.trace(plane, ax, ay)
    }

    /// Casts `out.len()` beams from (x, y) at headings `theta0 + i * angle_increment` (rad),
    /// writing distances (m) into `out` (a laser scan).
    pub fn cast_fan(&self, x: f64, y: f64, theta0: f64, angle_increment: f64, out: &mut [f32]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.cast(x, y, theta0 + i as f64 * angle_increment) as f32;
        }
    }

    /// [`RayCaster::cast_fan`] with f64 output.
    pub fn cast_fan_f64(&self, x: f64, y: f64, theta0: f64, angle_increment: f64, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.cast(x, y, theta0 + i as f64 * angle_increment);
        }
    }

    #[inline(always)]
    fn trace(&self, cells: &[u8], ax: Axis, ay: Axis) -> (f64, Option<(i64, i64)>) {
        let res = self.resolution;
        let max_range = self.max_range;
        let (mut ix, mut iy) = (ax.start, ay.start);
        if ix < 0 || iy < 0 || ix >= self.width || iy >= self.height {
            return (0.0, Some((ix, iy)));
        }
        let mut v = cells[self.idx(ix, iy)];
        if v == 0 {
            return (0.0, Some((ix, iy)));
        }
        // The ray point at parameter `t` lies in (the closed square of) cell (ix, iy).
        let mut t = 0.0f64;
        loop {
            if v > JUMP_MIN {
                t += (v - 1) as f64 - MARGIN;
                if t * res > max_range {
                    return (max_range, None);
                }
                ix = ax.cell_at(t);
                iy = ay.cell_at(t);
                v = cells[self.idx(ix, iy)];
                debug_assert!(v != 0, "a safe jump landed in a blocking cell");
                continue;
            }
            // Reference stepping until a hit, the range end, or open space again.
            let mut tx = ax.exit_t(ix);
            let mut ty = ay.exit_t(iy);
            loop {
                if tx.min(ty) * res > max_range {
                    return (max_range, None);
                }
                let tn = step_cell(&ax, &ay, &mut ix, &mut iy, &mut tx, &mut ty);
                v = cells[self.idx(ix, iy)];
                if v == 0 {
                    return (metres(tn, res), Some((ix, iy)));
                }
                if v > JUMP_MIN {
                    t = tn;
                    break;
                }
            }
        }
    }
}

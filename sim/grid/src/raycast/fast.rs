//! The fast caster: safe jumps through open space, exact DDA near obstacles.
//!
//! # Structure
//!
//! [`RayCaster`] keeps the grid padded by one ring of blocking cells (the out-of-grid world
//! next to the border), as one byte plane per direction sector (`8 * sectors_per_octant`
//! sectors, see [`super::sector`], or a single plane with only the isotropic bound when
//! `sectors_per_octant` is 0): 0 for a blocking cell, `1 + j` for a free cell with a
//! *safe jump* of `j` cells (0..=254) for headings in that sector. `j` is the larger of two
//! bounds that each hold for every start point in the cell: the directional bound of
//! [`super::sector`], and the isotropic `floor(E - sqrt 2)`, where `E` is the exact Euclidean
//! distance (in cells) from the cell's centre to the nearest blocking cell's centre
//! (Felzenszwalb-Huttenlocher transform over the padded grid, border ring included). The
//! isotropic one is proved here:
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
//! The cell is recovered with `Walk::cell_at`, which is exact with respect to the line
//! crossing parameters the reference [`cast_dda_dir`](super::cast_dda_dir) compares (a float
//! estimate, then moved while the crossing parameters say it is wrong), so the
//! fast caster is then in exactly the state the reference is in at that parameter (the
//! reference recomputes every crossing parameter from the cell index, never by accumulation).
//! The float traversal is within ~1e-12 cells of the exact ray, and an accepted direction
//! vector has length within 1e-9 of 1 (so `j` units of `t` are at most `j (1 + 1e-9)` cells,
//! `<= j + 2.6e-7` for `j <= 254`), both far below `MARGIN` = 1e-6 cells, so the reference
//! enters no blocking cell inside a jump either. Near obstacles (`j < jump_min`) the caster
//! runs the reference's own stepping (the same comparisons and the same crossing expressions,
//! evaluated without branches), so the hit cell and the distance (the same expression,
//! `t * resolution`) are bit-identical to the reference's on the same direction vector.

use super::dda::{clean_range, floor_i64, is_unit, metres};
use super::edt::squared_edt;
use super::kernel::Kernel;
use super::sector::{orientation, sector_tables};
use crate::Grid;
use std::hint::select_unpredictable;

/// Slack subtracted from every jump (cells); covers float error of the traversal.
pub(super) const MARGIN: f64 = 1e-6;

/// Why a [`RayCaster`] cannot be built, or rays not be added to a [`super::RayBatch`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RayCastError {
    /// A configuration parameter is out of its range.
    #[error("ray caster config: {parameter} {reason}")]
    Config {
        /// The parameter's name.
        parameter: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// Columns of rays of different lengths.
    #[error("ray columns of different lengths: x {x}, y {y}, theta {theta}")]
    Lengths {
        /// Length of the x column.
        x: usize,
        /// Length of the y column.
        y: usize,
        /// Length of the heading column.
        theta: usize,
    },
}

/// Tuning of the per-ray fast caster's acceleration tables. Neither parameter changes any
/// result (every setting is exact); they trade build time and memory against speed. The
/// lane kernels of batch and fan casts keep their own table (16 sectors, 4-bit codes, one byte per cell and
/// orientation) and takes every jump of a cell or more, whatever the configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayCasterConfig {
    /// Direction slices per octant (sectors = 8 x this; 0 = isotropic bound only, one
    /// plane). Default 1: 8 planes of one byte per padded cell (1.0 MB for the 400 x 320
    /// office world), which stay in a 2 MB L2 cache. More sectors give longer jumps (1.2
    /// jumps and 2.9 steps a ray at 32 against 2.9 and 5.0 at 1 on the office map) but the
    /// tables outgrow the cache and random rays get slower (measured: 40 MB at 32 is about
    /// 2x slower, and fans too: 5.7e6 against 9.7e6 beams/s in one run). 0..=64.
    pub sectors_per_octant: usize,
    /// Smallest safe jump taken (cells); below it the caster steps cell by cell. Default 2: a
    /// jump costs about two steps (table load, two float-to-cell conversions). 1..=254.
    pub jump_min: u8,
}

impl Default for RayCasterConfig {
    fn default() -> Self {
        RayCasterConfig {
            sectors_per_octant: 1,
            jump_min: 2,
        }
    }
}

impl RayCasterConfig {
    /// Checks the ranges documented on the fields.
    pub fn validate(&self) -> Result<(), RayCastError> {
        if self.sectors_per_octant > 64 {
            return Err(RayCastError::Config {
                parameter: "sectors_per_octant",
                reason: format!("must be in 0..=64, got {}", self.sectors_per_octant),
            });
        }
        if !(1..=254).contains(&self.jump_min) {
            return Err(RayCastError::Config {
                parameter: "jump_min",
                reason: format!("must be in 1..=254, got {}", self.jump_min),
            });
        }
        Ok(())
    }
}

/// A fast exact ray caster for one grid and one maximum range. Gives the same hit cell and
/// distance as [`cast_dda_dir`](super::cast_dda_dir) on the same direction vector, and as
/// [`cast_dda`](super::cast_dda) on the same heading (see the module docs).
#[derive(Debug, Clone)]
pub struct RayCaster {
    /// One plane of padded cells per direction sector: 0 blocks, else 1 + safe jump
    /// (cells) for headings in that sector; then [`PLANE_PAD`] zero bytes, so that the
    /// vector kernel's 4-byte gathers at any cell stay inside the buffer.
    pub(super) planes: Vec<u8>,
    /// Cells per plane.
    pub(super) np: usize,
    /// Padded width (grid width + 2).
    pub(super) pw: usize,
    /// Direction slices per octant.
    pub(super) n_sub: usize,
    /// Jumps shorter than this (cells) are not taken.
    pub(super) jump_min: u8,
    pub(super) width: i64,
    pub(super) height: i64,
    pub(super) origin: (f64, f64),
    pub(super) resolution: f64,
    pub(super) max_range: f64,
    /// The kernel batch and fan casts run on (see [`RayCaster::set_kernel`]).
    pub(super) kernel: Kernel,
    /// The lane kernels' table (16, 8 or 1 sectors, 4-bit codes; `super::table::pack_table`).
    pub(super) vplanes: Vec<u8>,
    /// Direction slices per octant of `vplanes` (0: isotropic only).
    pub(super) vsub: usize,
}

/// The lane kernels' directional sector bounds (before the isotropic bound) and their
/// slices per octant (`super::table::vector_sub`).
fn vector_table(mask: &[bool], pw: usize, ph: usize) -> (Vec<u8>, usize) {
    let sub = super::table::vector_sub(pw * ph);
    let jumps = if sub == 0 {
        vec![0; pw * ph]
    } else {
        sector_tables(mask, pw, ph, sub, 254)
    };
    (jumps, sub)
}

/// The kernel table (see `RayCaster::vplanes`): each sector's bound raised to the isotropic
/// one, packed to 4-bit codes.
fn pack_vector_table(mut jumps: Vec<u8>, iso: &[u8], mask: &[bool], np: usize) -> Vec<u8> {
    for plane in jumps.chunks_mut(np) {
        for (p, &j) in plane.iter_mut().zip(iso) {
            *p = j.max(*p);
        }
    }
    super::table::pack_table(&jumps, mask, np)
}

/// Sector bounds for half as many slices per octant from those of `fine` (planes of `np`):
/// slice `i` is the union of fine slices `2i` and `2i + 1`, so the smaller of their bounds
/// holds for it (and is never below its own bound).
fn coarser(fine: &[u8], np: usize) -> Vec<u8> {
    fine.chunks(2 * np)
        .flat_map(|pair| {
            let (a, b) = pair.split_at(np);
            a.iter().zip(b).map(|(&x, &y)| x.min(y)).collect::<Vec<_>>()
        })
        .collect()
}

/// Bytes after the last plane (see `RayCaster::planes`).
const PLANE_PAD: usize = 3;

impl RayCaster {
    /// Builds the caster for `grid` with the default [`RayCasterConfig`], casting at most
    /// `max_range` metres (NaN or negative give 0). About 0.2-0.3 s for 400 x 400 cells
    /// (build time grows linearly with the number of sectors).
    pub fn new(grid: &Grid, max_range: f64) -> RayCaster {
        Self::build(grid, max_range, RayCasterConfig::default())
    }

    /// [`RayCaster::new`] with an explicit configuration (checked by
    /// [`RayCasterConfig::validate`]).
    pub fn with_config(
        grid: &Grid,
        max_range: f64,
        config: &RayCasterConfig,
    ) -> Result<RayCaster, RayCastError> {
        config.validate()?;
        Ok(Self::build(grid, max_range, *config))
    }

    fn build(grid: &Grid, max_range: f64, config: RayCasterConfig) -> RayCaster {
        let (w, h) = (grid.width(), grid.height());
        let (pw, ph) = (w + 2, h + 2);
        let mut mask = vec![true; pw * ph];
        for iy in 0..h {
            for ix in 0..w {
                mask[(iy + 1) * pw + ix + 1] = grid.cells()[iy * w + ix].blocks();
            }
        }
        let d2 = squared_edt(&mask, pw, ph);
        let iso: Vec<u8> = d2
            .iter()
            .map(|&e2| {
                // Isotropic bound (see the module docs).
                (e2.sqrt() - std::f64::consts::SQRT_2)
                    .floor()
                    .clamp(0.0, 254.0) as u8
            })
            .collect();
        let np = pw * ph;
        let n_sub = config.sectors_per_octant;
        // The lane kernels' sector bounds; the per-ray tables reuse them
        // when their slices are the same or twice as coarse (the default), instead of a
        // second pass over the grid.
        let (vjumps, vsub) = vector_table(&mask, pw, ph);
        let mut planes = match vsub {
            // No sectors: one plane of isotropic bounds only.
            _ if n_sub == 0 => vec![0; np],
            vs if vs == n_sub => vjumps.clone(),
            vs if vs == 2 * n_sub => coarser(&vjumps, np),
            _ => sector_tables(&mask, pw, ph, n_sub, 254),
        };
        for plane in planes.chunks_mut(np) {
            for ((p, &b), &j) in plane.iter_mut().zip(&mask).zip(&iso) {
                *p = if b { 0 } else { 1 + j.max(*p) };
            }
        }
        planes.extend_from_slice(&[0; PLANE_PAD]);
        let vplanes = pack_vector_table(vjumps, &iso, &mask, np);
        RayCaster {
            planes,
            np,
            pw,
            n_sub,
            jump_min: config.jump_min,
            width: w as i64,
            height: h as i64,
            origin: grid.origin(),
            resolution: grid.resolution(),
            max_range: clean_range(max_range),
            kernel: Kernel::best(),
            vplanes,
            vsub,
        }
    }

    /// The maximum range (m).
    pub fn max_range(&self) -> f64 {
        self.max_range
    }

    /// Bytes used by the acceleration structures (the per-ray tables and the lane kernels').
    pub fn memory_bytes(&self) -> usize {
        self.planes.len() + self.vplanes.len()
    }

    /// Bytes of the per-ray caster's tables.
    pub fn per_ray_table_bytes(&self) -> usize {
        self.planes.len()
    }

    /// Bytes of the lane kernels' table.
    pub fn kernel_table_bytes(&self) -> usize {
        self.vplanes.len()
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
    #[inline]
    pub fn cast_cell(&self, x: f64, y: f64, theta: f64) -> (f64, Option<(i64, i64)>) {
        let (s, c) = theta.sin_cos();
        self.cast_dir_cell(x, y, c, s)
    }

    /// Distance (m) from (x, y) along the unit direction `(dx, dy)` to the first blocking
    /// cell, at most the caster's max range; equal to [`cast_dda_dir`](super::cast_dda_dir)
    /// (0 for non-finite input or a non-unit direction).
    #[inline]
    pub fn cast_dir(&self, x: f64, y: f64, dx: f64, dy: f64) -> f64 {
        self.cast_dir_cell(x, y, dx, dy).0
    }

    /// [`RayCaster::cast_dir`], also returning the blocking cell entered (as
    /// [`cast_dda_dir_cell`](super::cast_dda_dir_cell)).
    #[inline]
    pub fn cast_dir_cell(&self, x: f64, y: f64, dx: f64, dy: f64) -> (f64, Option<(i64, i64)>) {
        if !(x.is_finite() && y.is_finite()) {
            return (0.0, None);
        }
        let (u, v) = self.cell_units(x, y);
        self.trace_from(u, v, dx, dy)
    }

    /// Start point in cell units (the reference's expressions).
    #[inline(always)]
    pub(crate) fn cell_units(&self, x: f64, y: f64) -> (f64, f64) {
        let (ox, oy) = self.origin;
        ((x - ox) / self.resolution, (y - oy) / self.resolution)
    }

    /// Casts from the finite start `(u, v)` (cell units) along `(dx, dy)`.
    #[inline(always)]
    pub(crate) fn trace_from(&self, u: f64, v: f64, dx: f64, dy: f64) -> (f64, Option<(i64, i64)>) {
        if !is_unit(dx, dy) {
            return (0.0, None);
        }
        let ax = Walk::new(u, dx);
        let ay = Walk::new(v, dy);
        // Sector choice. The slope is |minor| * |1 / major| (within 2 ulp of the quotient,
        // far inside the tables' 1e-9 slope slack).
        let (o, swap) = orientation(dx, dy);
        let m = select_unpredictable(swap, dx.abs() * ay.inv, dy.abs() * ax.inv).abs();
        let p = if self.n_sub == 0 {
            0
        } else {
            o * self.n_sub + ((m * self.n_sub as f64) as usize).min(self.n_sub - 1)
        };
        self.trace(&self.planes[p * self.np..(p + 1) * self.np], ax, ay)
    }

    #[inline(always)]
    fn trace(&self, plane: &[u8], ax: Walk, ay: Walk) -> (f64, Option<(i64, i64)>) {
        let res = self.resolution;
        let max_range = self.max_range;
        let jump_min = self.jump_min;
        let (mut ix, mut iy) = (ax.start, ay.start);
        if ix < 0 || iy < 0 || ix >= self.width || iy >= self.height {
            return (0.0, Some((ix, iy)));
        }
        let mut k = self.idx(ix, iy);
        let mut cell = plane[k];
        if cell == 0 {
            return (0.0, Some((ix, iy)));
        }
        let dkx = ax.step as isize;
        let dky = ay.step as isize * self.pw as isize;
        // The ray point at parameter `t` lies in (the closed square of) cell (ix, iy).
        let mut t = 0.0f64;
        loop {
            if cell > jump_min {
                // t > 0 from here on (a jump is at least 1 - MARGIN).
                t += (cell - 1) as f64 - MARGIN;
                if t * res > max_range {
                    return (max_range, None);
                }
                ix = ax.cell_at(t);
                iy = ay.cell_at(t);
                k = self.idx(ix, iy);
                cell = plane[k];
                debug_assert!(cell != 0, "a safe jump landed in a blocking cell");
                continue;
            }
            // Reference stepping until a hit, the range end, or open space again.
            let mut tx = ax.exit_t(ix);
            let mut ty = ay.exit_t(iy);
            loop {
                let tn = tx.min(ty);
                if tn * res > max_range {
                    return (max_range, None);
                }
                // Both axes through an exact corner, as the reference. Which axis steps is
                // data-dependent and unpredictable: conditional moves, not branches.
                let bx = tx <= ty;
                let by = ty <= tx;
                ix = select_unpredictable(bx, ix + ax.step, ix);
                iy = select_unpredictable(by, iy + ay.step, iy);
                k = select_unpredictable(bx, k.wrapping_add_signed(dkx), k);
                k = select_unpredictable(by, k.wrapping_add_signed(dky), k);
                // Unchanged axes recompute their own, identical, parameter.
                tx = ax.exit_t(ix);
                ty = ay.exit_t(iy);
                cell = plane[k];
                if cell == 0 {
                    return (metres(tn, res), Some((ix, iy)));
                }
                if cell > jump_min {
                    t = tn;
                    break;
                }
            }
        }
    }
}

/// One axis of a ray as the fast caster walks it: the reference's crossing parameters,
/// `((cell + off) - origin) * (1 / d)` (`off` = 1 going up), without branches. A zero
/// component gets `lo = -inf` and `inv = +inf`, so its crossing parameter is always `+inf`
/// (never NaN), which is what the reference's `Axis::exit_t` returns for it.
#[derive(Debug, Clone, Copy)]
struct Walk {
    /// Ray start (cell units).
    origin: f64,
    /// Direction component.
    dir: f64,
    /// +1, -1 or 0.
    step: i64,
    /// The start cell.
    start: i64,
    /// 1 if `step > 0`, else 0: the exit line of cell `c` is `c + off`.
    off: i64,
    /// `origin`, or -inf for a zero component.
    lo: f64,
    /// `1 / dir`, or +inf for a zero component.
    inv: f64,
}

impl Walk {
    #[inline(always)]
    fn new(origin: f64, dir: f64) -> Walk {
        let step = (dir > 0.0) as i64 - (dir < 0.0) as i64;
        let (lo, inv) = if step == 0 {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (origin, 1.0 / dir)
        };
        Walk {
            origin,
            dir,
            step,
            start: floor_i64(origin),
            off: (step > 0) as i64,
            lo,
            inv,
        }
    }

    /// `t` at which the ray leaves cell `cell` of this axis (bit-identical to the reference).
    #[inline(always)]
    fn exit_t(&self, cell: i64) -> f64 {
        ((cell + self.off) as f64 - self.lo) * self.inv
    }

    /// The cell the reference traversal is in at parameter `t > 0`: the one whose entry
    /// crossing is `<= t` and whose exit crossing is `> t`. A float estimate, then moved while
    /// the crossing parameters disagree (the start cell's entry crossing is `<= 0 < t`, so
    /// the second loop never moves behind it; the estimate is within ~1e-13 of the truth, so
    /// each loop runs at most once in practice).
    #[inline(always)]
    fn cell_at(&self, t: f64) -> i64 {
        if self.step == 0 {
            return self.start;
        }
        let mut e = floor_i64(self.origin + t * self.dir);
        while self.exit_t(e) <= t {
            e += self.step;
        }
        while self.exit_t(e - self.step) > t {
            e -= self.step;
        }
        e
    }
}

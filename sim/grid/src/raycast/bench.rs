//! Single-threaded benchmarks of the reference DDA caster against [`RayCaster`], reusable by
//! binaries: random single rays (by angle and by direction vector) and laser fans.

use super::{
    cast_dda, cast_dda_cell, cast_dda_dir, cast_dda_dir_cell, fan_directions, Kernel, RayBatch,
    RayCaster, RayCasterConfig,
};
use crate::Grid;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Instant;

/// A ray query: start (m, map frame), heading (rad) and its unit direction
/// `(dx, dy) = (cos theta, sin theta)`, computed once when the query is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    /// Start x (m).
    pub x: f64,
    /// Start y (m).
    pub y: f64,
    /// Heading (rad).
    pub theta: f64,
    /// `cos theta`.
    pub dx: f64,
    /// `sin theta`.
    pub dy: f64,
}

/// `n` queries uniform over the free cells' area, headings uniform in [-pi, pi)
/// (seeded ChaCha8). Empty if the grid has no free cell.
pub fn random_free_queries(grid: &Grid, n: usize, seed: u64) -> Vec<Query> {
    let free: Vec<usize> = grid
        .cells()
        .iter()
        .enumerate()
        .filter(|(_, c)| !c.blocks())
        .map(|(i, _)| i)
        .collect();
    if free.is_empty() {
        return Vec::new();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (ox, oy) = grid.origin();
    let res = grid.resolution();
    (0..n)
        .map(|_| {
            let i = free[rng.random_range(0..free.len())];
            let (ix, iy) = (i % grid.width(), i / grid.width());
            let theta = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            let (dy, dx) = theta.sin_cos();
            Query {
                x: ox + (ix as f64 + rng.random::<f64>()) * res,
                y: oy + (iy as f64 + rng.random::<f64>()) * res,
                theta,
                dx,
                dy,
            }
        })
        .collect()
}

/// Timing rounds per caster in the benchmarks (the best round counts).
pub const ROUNDS: usize = 7;

/// What [`bench_grid`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchFigures {
    /// Rays cast by each caster.
    pub rays: usize,
    /// Reference rays per second by direction vector ([`cast_dda_dir`], one thread).
    pub dda_dir_rays_per_s: f64,
    /// [`RayCaster::cast_dir`] rays per second (one thread).
    pub fast_dir_rays_per_s: f64,
    /// `fast_dir_rays_per_s / dda_dir_rays_per_s`: per-ray fast caster against the DDA.
    pub dir_ratio: f64,
    /// [`RayCaster::cast_batch`] rays per second (the same direction vectors, one batch, one
    /// thread; on the best kernel, [`BenchFigures::kernel`]).
    pub batch_rays_per_s: f64,
    /// `batch_rays_per_s / dda_dir_rays_per_s`: the figure.
    pub batch_ratio: f64,
    /// Rays per second of [`RayCaster::cast_headings`] (the batch by heading: directions
    /// made by the kernel as rays enter it, eight headings a vector).
    pub batch_ang_rays_per_s: f64,
    /// `batch_ang_rays_per_s / dda_rays_per_s`: the batch by heading against the DDA by
    /// heading (libm `sin_cos` per ray), both computing their directions.
    pub batch_ang_ratio: f64,
    /// Nanoseconds per heading of libm's `sin_cos` over the queries' headings (one thread).
    pub libm_sin_cos_ns: f64,
    /// Nanoseconds per heading of [`trig::directions`](super::trig::directions) over them.
    pub directions_ns: f64,
    /// The kernel the batch ran on (the best this CPU runs).
    pub kernel: Kernel,
    /// Reference rays per second by angle ([`cast_dda`], includes `sin_cos`).
    pub dda_rays_per_s: f64,
    /// [`RayCaster::cast`] rays per second (by angle, includes `sin_cos`).
    pub fast_rays_per_s: f64,
    /// `fast_rays_per_s / dda_rays_per_s`.
    pub ratio: f64,
    /// Rays whose hit cell differs or whose distances differ by more than 1e-9 m (angle,
    /// direction and batch APIs together; the batch by heading against the DDA on the same
    /// [`trig::sin_cos`](super::trig::sin_cos) directions).
    pub mismatches: usize,
    /// Rays whose distances are not bit-identical (informative; expected 0).
    pub inexact: usize,
    /// Mean returned range (m).
    pub mean_range: f64,
    /// [`RayCaster::new`] time (s).
    pub build_s: f64,
    /// Acceleration structure size (bytes).
    pub memory_bytes: usize,
    /// The per-ray caster's tables (bytes).
    pub per_ray_table_bytes: usize,
    /// The lane kernels' table (bytes).
    pub kernel_table_bytes: usize,
    /// Every kernel this CPU runs (in `Kernel::ALL`'s order), on the same batch in the same rounds.
    pub kernels: Vec<KernelFigures>,
    /// Threads of the all-core figure ([`BenchFigures::all_cores_rays_per_s`]).
    pub threads: usize,
    /// The batch on the best kernel, split in `threads` equal parts cast on as many threads
    /// (rays/s, wall time).
    pub all_cores_rays_per_s: f64,
    /// `all_cores_rays_per_s / dda_dir_rays_per_s` (the DDA on one core).
    pub all_cores_ratio: f64,
}

/// One kernel's batch figures in [`bench_grid`].
#[derive(Debug, Clone, PartialEq)]
pub struct KernelFigures {
    /// The kernel.
    pub kernel: Kernel,
    /// [`RayCaster::cast_batch`] rays per second on it (one thread).
    pub rays_per_s: f64,
    /// `rays_per_s / dda_dir_rays_per_s`.
    pub ratio: f64,
    /// Rays whose distance bits or cell differ from the DDA's on the same vector.
    pub mismatches: usize,
}

/// Threads to use for all-core figures: what the machine offers (at least 1).
pub fn all_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Time (s) of one run of `f`, which fills `out` afresh.
fn timed(out: &mut Vec<f64>, f: impl FnOnce(&mut Vec<f64>)) -> f64 {
    out.clear();
    let t0 = Instant::now();
    f(out);
    t0.elapsed().as_secs_f64()
}

/// Times both casters over `queries` at `max_range` (m) with the default configuration and
/// compares every ray.
pub fn bench_grid(grid: &Grid, queries: &[Query], max_range: f64) -> BenchFigures {
    bench_grid_with(grid, queries, max_range, &RayCasterConfig::default())
}

/// [`bench_grid`] with a caster configuration (an invalid one falls back to the default).
pub fn bench_grid_with(
    grid: &Grid,
    queries: &[Query],
    max_range: f64,
    config: &RayCasterConfig,
) -> BenchFigures {
    let t0 = Instant::now();
    let caster = RayCaster::with_config(grid, max_range, config)
        .unwrap_or_else(|_| RayCaster::new(grid, max_range));
    let build_s = t0.elapsed().as_secs_f64();

    // The casters take turns, each API ROUNDS times, and the best round counts: a burst of
    // load from other processes on a shared machine then hits every figure alike.
    let (mut dda, mut fast, mut dda_dir, mut fast_dir) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut t_dda, mut t_fast, mut t_dda_dir, mut t_fast_dir, mut t_batch, mut t_batch_ang) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::INFINITY,
        f64::INFINITY,
        f64::INFINITY,
        f64::INFINITY,
    );
    let mut batch_ang = vec![0.0; queries.len()];
    let xs: Vec<f64> = queries.iter().map(|q| q.x).collect();
    let ys: Vec<f64> = queries.iter().map(|q| q.y).collect();
    let thetas: Vec<f64> = queries.iter().map(|q| q.theta).collect();
    let (mut hdx, mut hdy, mut sines) = (
        vec![0.0; queries.len()],
        vec![0.0; queries.len()],
        Vec::new(),
    );
    let (mut t_libm, mut t_trig) = (f64::INFINITY, f64::INFINITY);
    let mut batch_rays = RayBatch::with_capacity(queries.len());
    for q in queries {
        batch_rays.push(q.x, q.y, q.dx, q.dy);
    }
    let mut batch = vec![0.0; queries.len()];
    let kernels = Kernel::available();
    let casters: Vec<RayCaster> = kernels
        .iter()
        .map(|&k| {
            let mut c = caster.clone();
            c.set_kernel(k).expect("available");
            c
        })
        .collect();
    let mut t_kernels = vec![f64::INFINITY; kernels.len()];
    let threads = all_cores();
    let parts: Vec<RayBatch> = queries
        .chunks(queries.len().div_ceil(threads).max(1))
        .map(|qs| {
            let mut b = RayBatch::with_capacity(qs.len());
            for q in qs {
                b.push(q.x, q.y, q.dx, q.dy);
            }
            b
        })
        .collect();
    let mut part_out: Vec<Vec<f64>> = parts.iter().map(|b| vec![0.0; b.len()]).collect();
    let mut t_all = f64::INFINITY;
    for _ in 0..ROUNDS {
        for (c, t) in casters.iter().zip(t_kernels.iter_mut()) {
            *t = t.min(timed(&mut Vec::new(), |_| {
                c.cast_batch(black_box(&batch_rays), &mut batch)
            }));
        }
        t_all = t_all.min(timed(&mut Vec::new(), |_| {
            std::thread::scope(|sc| {
                for (b, o) in parts.iter().zip(part_out.iter_mut()) {
                    let c = &caster;
                    sc.spawn(move || c.cast_batch(black_box(b), o));
                }
            })
        }));
        t_batch = t_batch.min(timed(&mut Vec::new(), |_| {
            caster.cast_batch(black_box(&batch_rays), &mut batch)
        }));
        t_batch_ang = t_batch_ang.min(timed(&mut Vec::new(), |_| {
            caster
                .cast_headings(&xs, &ys, black_box(&thetas), &mut batch_ang)
                .expect("columns of one length")
        }));
        t_libm = t_libm.min(timed(&mut sines, |o| {
            o.extend(black_box(&thetas).iter().map(|t| {
                let (s, c) = t.sin_cos();
                s + c
            }))
        }));
        t_trig = t_trig.min(timed(&mut Vec::new(), |_| {
            super::trig::directions(black_box(&thetas), &mut hdx, &mut hdy)
        }));
        t_dda_dir = t_dda_dir.min(timed(&mut dda_dir, |o| {
            o.extend(
                queries
                    .iter()
                    .map(|q| cast_dda_dir(grid, black_box(q.x), q.y, q.dx, q.dy, max_range)),
            )
        }));
        t_fast_dir = t_fast_dir.min(timed(&mut fast_dir, |o| {
            o.extend(
                queries
                    .iter()
                    .map(|q| caster.cast_dir(black_box(q.x), q.y, q.dx, q.dy)),
            )
        }));
        t_dda = t_dda.min(timed(&mut dda, |o| {
            o.extend(
                queries
                    .iter()
                    .map(|q| cast_dda(grid, black_box(q.x), q.y, q.theta, max_range)),
            )
        }));
        t_fast = t_fast.min(timed(&mut fast, |o| {
            o.extend(
                queries
                    .iter()
                    .map(|q| caster.cast(black_box(q.x), q.y, q.theta)),
            )
        }));
    }

    let mut batch_cells = vec![None; queries.len()];
    let mut batch_d = vec![0.0; queries.len()];
    caster.cast_batch_cells(&batch_rays, &mut batch_d, &mut batch_cells);
    let mut mismatches = 0;
    let mut inexact = 0;
    for (i, q) in queries.iter().enumerate() {
        let (dr, cr) = cast_dda_cell(grid, q.x, q.y, q.theta, max_range);
        let (df, cf) = caster.cast_cell(q.x, q.y, q.theta);
        let (drd, crd) = cast_dda_dir_cell(grid, q.x, q.y, q.dx, q.dy, max_range);
        let (dfd, cfd) = caster.cast_dir_cell(q.x, q.y, q.dx, q.dy);
        let (hs, hc) = super::trig::sin_cos(q.theta);
        let dh = cast_dda_dir(grid, q.x, q.y, hc, hs, max_range);
        if cr != cf
            || crd != cfd
            || crd != batch_cells[i]
            || (drd - batch_d[i]).abs() > 1e-9
            || (dr - df).abs() > 1e-9
            || (drd - dfd).abs() > 1e-9
            || (dda[i] - fast[i]).abs() > 1e-9
            || (dda_dir[i] - fast_dir[i]).abs() > 1e-9
        {
            mismatches += 1;
        }
        if dda[i].to_bits() != fast[i].to_bits()
            || dda_dir[i].to_bits() != fast_dir[i].to_bits()
            || dda_dir[i].to_bits() != batch[i].to_bits()
            || dh.to_bits() != batch_ang[i].to_bits()
            || drd.to_bits() != batch_d[i].to_bits()
        {
            inexact += 1;
        }
    }
    let kernel_figures = casters
        .iter()
        .zip(&t_kernels)
        .map(|(c, &t)| {
            let mut d = vec![0.0; queries.len()];
            let mut cells = vec![None; queries.len()];
            c.cast_batch_cells(&batch_rays, &mut d, &mut cells);
            let mut only = vec![0.0; queries.len()];
            c.cast_batch(&batch_rays, &mut only);
            let mismatches = queries
                .iter()
                .enumerate()
                .filter(|&(i, q)| {
                    let (want, cell) = cast_dda_dir_cell(grid, q.x, q.y, q.dx, q.dy, max_range);
                    want.to_bits() != d[i].to_bits()
                        || want.to_bits() != only[i].to_bits()
                        || cell != cells[i]
                })
                .count();
            KernelFigures {
                kernel: c.kernel(),
                rays_per_s: queries.len() as f64 / t,
                ratio: t_dda_dir / t,
                mismatches,
            }
        })
        .collect();
    let all_ok = part_out
        .iter()
        .flatten()
        .zip(&batch)
        .all(|(a, b)| a.to_bits() == b.to_bits());
    let rays = queries.len();
    let per_s = |t: f64| rays as f64 / t;
    if !all_ok {
        mismatches += 1;
    }
    BenchFigures {
        rays,
        dda_dir_rays_per_s: per_s(t_dda_dir),
        fast_dir_rays_per_s: per_s(t_fast_dir),
        dir_ratio: t_dda_dir / t_fast_dir,
        batch_rays_per_s: per_s(t_batch),
        batch_ratio: t_dda_dir / t_batch,
        batch_ang_rays_per_s: per_s(t_batch_ang),
        batch_ang_ratio: t_dda / t_batch_ang,
        libm_sin_cos_ns: t_libm * 1e9 / rays.max(1) as f64,
        directions_ns: t_trig * 1e9 / rays.max(1) as f64,
        kernel: caster.kernel(),
        dda_rays_per_s: per_s(t_dda),
        fast_rays_per_s: per_s(t_fast),
        ratio: t_dda / t_fast,
        mismatches,
        inexact,
        mean_range: dda.iter().sum::<f64>() / rays.max(1) as f64,
        build_s,
        memory_bytes: caster.memory_bytes(),
        per_ray_table_bytes: caster.per_ray_table_bytes(),
        kernel_table_bytes: caster.kernel_table_bytes(),
        kernels: kernel_figures,
        threads,
        all_cores_rays_per_s: per_s(t_all),
        all_cores_ratio: t_dda_dir / t_all,
    }
}

/// What [`bench_fans`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct FanFigures {
    /// Beams cast by each side.
    pub beams: usize,
    /// Reference: [`fan_directions`] then [`cast_dda_dir`] per beam (beams/s, one thread).
    pub dda_beams_per_s: f64,
    /// [`RayCaster::cast_fan_f64`] beams/s (one thread, directions included).
    pub fast_beams_per_s: f64,
    /// `fast_beams_per_s / dda_beams_per_s`.
    pub ratio: f64,
    /// Beams whose distance is not bit-identical to the reference's.
    pub mismatches: usize,
}

/// Times fans of `beams` beams spaced `inc` (rad) from each query's start, first beam at its
/// heading, on `caster` against the DDA reference on the same direction vectors.
pub fn bench_fans(
    grid: &Grid,
    caster: &RayCaster,
    queries: &[Query],
    beams: usize,
    inc: f64,
) -> FanFigures {
    let range = caster.max_range();
    let mut dirs = vec![[0.0; 2]; beams];
    let mut buf = vec![0.0; beams];
    let (mut dda, mut fast) = (Vec::new(), Vec::new());
    let (mut t_dda, mut t_fast) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..ROUNDS {
        t_dda = t_dda.min(timed(&mut dda, |o| {
            for q in queries {
                fan_directions(black_box(q.theta), inc, &mut dirs);
                o.extend(
                    dirs.iter()
                        .map(|&[dx, dy]| cast_dda_dir(grid, q.x, q.y, dx, dy, range)),
                );
            }
        }));
        t_fast = t_fast.min(timed(&mut fast, |o| {
            for q in queries {
                caster.cast_fan_f64(q.x, q.y, black_box(q.theta), inc, &mut buf);
                o.extend_from_slice(&buf);
            }
        }));
    }
    let mismatches = dda
        .iter()
        .zip(&fast)
        .filter(|(a, b)| a.to_bits() != b.to_bits())
        .count();
    let n = dda.len();
    FanFigures {
        beams: n,
        dda_beams_per_s: n as f64 / t_dda,
        fast_beams_per_s: n as f64 / t_fast,
        ratio: t_dda / t_fast,
        mismatches,
    }
}

//! A single-threaded benchmark of [`cast_dda`] against [`RayCaster`], reusable by binaries.

use super::{cast_dda, cast_dda_cell, RayCaster};
use crate::Grid;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Instant;

/// A ray query: start (m, map frame) and heading (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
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
            Query {
                x: ox + (ix as f64 + rng.random::<f64>()) * res,
                y: oy + (iy as f64 + rng.random::<f64>()) * res,
                theta: rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            }
        })
        .collect()
}

/// Timing rounds per caster in [`bench_grid`] (the best round counts).
pub const ROUNDS: usize = 3;

/// What [`bench_grid`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchFigures {
    /// Rays cast by each caster.
    pub rays: usize,
    /// Reference DDA rays per second (one thread).
    pub dda_rays_per_s: f64,
    /// [`RayCaster`] rays per second (one thread).
    pub fast_rays_per_s: f64,
    /// `fast_rays_per_s / dda_rays_per_s`.
    pub ratio: f64,
    /// Rays whose hit cell differs or whose distances differ by more than 1e-9 m.
    pub mismatches: usize,
    /// Rays whose distances are not bit-identical (informative; expected 0).
    pub inexact: usize,
    /// Mean returned range (m).
    pub mean_range: f64,
    /// [`RayCaster::new`] time (s).
    pub build_s: f64,
    /// Acceleration structure size (bytes).
    pub memory_bytes: usize,
}

/// Times both casters over `queries` at `max_range` (m) and compares every ray.
pub fn bench_grid(grid: &Grid, queries: &[Query], max_range: f64) -> BenchFigures {
    let t0 = Instant::now();
    let caster = RayCaster::new(grid, max_range);
    let build_s = t0.elapsed().as_secs_f64();

    // Alternate the casters over ROUNDS rounds and keep each one's best time: the figures
    // come from one run, and a burst of load from other processes hits both alike.
    let mut dda = Vec::with_capacity(queries.len());
    let mut fast = Vec::with_capacity(queries.len());
    let (mut dda_s, mut fast_s) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..ROUNDS {
        dda.clear();
        let t0 = Instant::now();
        for q in queries {
            dda.push(cast_dda(grid, black_box(q.x), q.y, q.theta, max_range));
        }
        dda_s = dda_s.min(t0.elapsed().as_secs_f64());
        fast.clear();
        let t0 = Instant::now();
        for q in queries {
            fast.push(caster.cast(black_box(q.x), q.y, q.theta));
        }
        fast_s = fast_s.min(t0.elapsed().as_secs_f64());
    }

    let mut mismatches = 0;
    let mut inexact = 0;
    for (i, q) in queries.iter().enumerate() {
        let (dr, cr) = cast_dda_cell(grid, q.x, q.y, q.theta, max_range);
        let (df, cf) = caster.cast_cell(q.x, q.y, q.theta);
        if cr != cf || (dr - df).abs() > 1e-9 || (dda[i] - fast[i]).abs() > 1e-9 {
            mismatches += 1;
        }
        if dda[i].to_bits() != fast[i].to_bits() {
            inexact += 1;
        }
    }
    let rays = queries.len();
    let mean_range = dda.iter().sum::<f64>() / rays.max(1) as f64;
    let dda_rays_per_s = rays as f64 / dda_s;
    let fast_rays_per_s = rays as f64 / fast_s;
    BenchFigures {
        rays,
        dda_rays_per_s,
        fast_rays_per_s,
        ratio: fast_rays_per_s / dda_rays_per_s,
        mismatches,
        inexact,
        mean_range,
        build_s,
        memory_bytes: caster.memory_bytes(),
    }
}

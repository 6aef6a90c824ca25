//! Deterministic synthetic worlds for tests and benchmarks (seeded ChaCha8).

use crate::{Cell, Grid};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn filled_rect(g: &mut Grid, x0: i64, y0: i64, x1: i64, y1: i64, c: Cell) {
    for iy in y0..y1 {
        for ix in x0..x1 {
            g.set(ix, iy, c);
        }
    }
}

/// Blocks a border of `t` cells around the grid.
fn border(g: &mut Grid, t: i64) {
    let (w, h) = (g.width() as i64, g.height() as i64);
    filled_rect(g, 0, 0, w, t, Cell::Occupied);
    filled_rect(g, 0, h - t, w, h, Cell::Occupied);
    filled_rect(g, 0, 0, t, h, Cell::Occupied);
    filled_rect(g, w - t, 0, w, h, Cell::Occupied);
}

/// An office floor of `size_m` x `size_m` metres at `res` m/cell: a central corridor, rooms
/// of 3-6 m on both sides with 0.9 m doors, 10 cm walls, desks and cabinets.
pub fn office(size_m: f64, res: f64, seed: u64) -> Grid {
    let n = (size_m / res).round() as i64;
    let mut g = Grid::free(n as usize, n as usize, res, (0.0, 0.0)).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let c = |m: f64| (m / res).round() as i64;
    let wall = c(0.1).max(1);
    border(&mut g, wall);
    // Horizontal corridor in the middle, 1.8 m wide.
    let (cy0, cy1) = (n / 2 - c(0.9), n / 2 + c(0.9));
    filled_rect(&mut g, 0, cy0 - wall, n, cy0, Cell::Occupied);
    filled_rect(&mut g, 0, cy1, n, cy1 + wall, Cell::Occupied);
    for (y0, y1, door_y) in [(wall, cy0 - wall, cy0 - wall), (cy1 + wall, n - wall, cy1)] {
        let mut x = wall;
        while x < n - wall {
            let room = c(rng.random_range(3.0..6.0)).min(n - wall - x);
            let x1 = x + room;
            if x1 < n - wall {
                filled_rect(&mut g, x1, y0, x1 + wall, y1, Cell::Occupied);
            }
            // Door into the corridor.
            let d0 = x + c(rng.random_range(0.3..(room as f64 * res - 1.2).max(0.31)));
            filled_rect(
                &mut g,
                d0,
                door_y - wall,
                d0 + c(0.9),
                door_y + wall,
                Cell::Free,
            );
            // Furniture: desks (1.4 x 0.7 m) and cabinets (0.4 x 0.4 m).
            for _ in 0..rng.random_range(1..4) {
                let (fw, fh) = if rng.random_bool(0.6) {
                    (c(1.4), c(0.7))
                } else {
                    (c(0.4), c(0.4))
                };
                let fx = rng.random_range(x + wall + 2..(x1 - fw - 2).max(x + wall + 3));
                let fy = rng.random_range(y0 + 2..(y1 - fh - 2).max(y0 + 3));
                filled_rect(&mut g, fx, fy, fx + fw, fy + fh, Cell::Occupied);
            }
            x = x1 + wall;
        }
    }
    g
}

/// A cluttered cave of `size_m` x `size_m` metres: cellular-automaton rock at 20 cm scale,
/// sprinkled with 1-3 cell debris.
pub fn cave(size_m: f64, res: f64, seed: u64) -> Grid {
    let n = (size_m / res).round() as i64;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let k = ((0.2 / res).round() as i64).max(1);
    let m = (n + k - 1) / k;
    let mut rock: Vec<bool> = (0..m * m).map(|_| rng.random_bool(0.42)).collect();
    for _ in 0..5 {
        let mut next = rock.clone();
        for y in 0..m {
            for x in 0..m {
                let mut cnt = 0;
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (xx, yy) = (x + dx, y + dy);
                        if xx < 0 || yy < 0 || xx >= m || yy >= m || rock[(yy * m + xx) as usize] {
                            cnt += 1;
                        }
                    }
                }
                next[(y * m + x) as usize] = cnt >= 5;
            }
        }
        rock = next;
    }
    let mut g = Grid::free(n as usize, n as usize, res, (0.0, 0.0)).unwrap();
    for iy in 0..n {
        for ix in 0..n {
            if rock[((iy / k) * m + ix / k) as usize] {
                g.set(ix, iy, Cell::Occupied);
            } else if rng.random_bool(0.004) {
                let s = rng.random_range(1..4);
                filled_rect(&mut g, ix, iy, ix + s, iy + s, Cell::Occupied);
            }
        }
    }
    g
}

/// An open arena of `size_m` x `size_m` metres: walls and a few round pillars and boxes.
pub fn arena(size_m: f64, res: f64, seed: u64) -> Grid {
    let n = (size_m / res).round() as i64;
    let mut g = Grid::free(n as usize, n as usize, res, (0.0, 0.0)).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    border(&mut g, (0.1 / res).round().max(1.0) as i64);
    for _ in 0..8 {
        let (cx, cy) = (
            rng.random_range(0.15..0.85) * n as f64,
            rng.random_range(0.15..0.85) * n as f64,
        );
        let r = rng.random_range(0.2..0.6) / res;
        for iy in (cy - r) as i64..=(cy + r) as i64 {
            for ix in (cx - r) as i64..=(cx + r) as i64 {
                if (ix as f64 + 0.5 - cx).hypot(iy as f64 + 0.5 - cy) <= r {
                    g.set(ix, iy, Cell::Occupied);
                }
            }
        }
    }
    for _ in 0..4 {
        let (x0, y0) = (
            rng.random_range(n / 6..5 * n / 6),
            rng.random_range(n / 6..5 * n / 6),
        );
        let (w, h) = (rng.random_range(4..20), rng.random_range(4..20));
        filled_rect(&mut g, x0, y0, x0 + w, y0 + h, Cell::Occupied);
    }
    g
}

/// A `w` x `h` grid whose cells block independently with probability `p` (tests).
pub fn noise(w: usize, h: usize, res: f64, origin: (f64, f64), p: f64, seed: u64) -> Grid {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cells = (0..w * h)
        .map(|_| {
            if rng.random_bool(p) {
                if rng.random_bool(0.5) {
                    Cell::Occupied
                } else {
                    Cell::Unknown
                }
            } else {
                Cell::Free
            }
        })
        .collect();
    Grid::new(w, h, res, origin, cells).unwrap()
}

//! The embedded default worlds, generated deterministically in code at 5 cm cells (no
//! files, no global randomness: the cave uses a fixed-seed ChaCha8 generator).

use std::f64::consts::{FRAC_PI_2, PI};

use multibot_grid::{Cell, Grid};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{components, dilate, free_mask, Landmark, Mask, World, WorldError, SPAWN_CLEARANCE};

/// Cell side of the embedded worlds (m).
pub const EMBEDDED_RESOLUTION: f64 = 0.05;

const NAMES: &[&str] = &["office", "cave", "lab", "arena"];

/// Seed of the cave's cellular automaton.
const CAVE_SEED: u64 = 0x0CA7_E5EE_D000_0001;

impl World {
    /// The names accepted by [`World::embedded`].
    pub fn embedded_names() -> &'static [&'static str] {
        NAMES
    }

    /// An embedded world, generated in code (the same world on every call), all at 5 cm
    /// cells ([`EMBEDDED_RESOLUTION`]):
    ///
    /// - `"office"`: 20 m x 16 m, origin (0, 0). 15 cm outer walls, 10 cm inner walls; an
    ///   east-west corridor (free y in [7.1, 8.9] m), four rooms south of it and four north
    ///   (one reached through another), 0.9 m doors, furniture blocks; 12 landmarks `L1`..`L12`
    ///   20 cm off wall faces.
    /// - `"cave"`: 16 m x 16 m, origin (0, 0). A smoothed cellular automaton from a fixed
    ///   seed, opened so that every free cell lies within 0.25 m of a point with 0.25 m
    ///   clearance and all of them form one 4-connected component; landmarks near the walls.
    /// - `"lab"`: 5 m x 5 m, origin (0, 0), grid covering [0, 5] x [0, 5] m with 10 cm walls
    ///   inside it (free interior [0.1, 4.9] x [0.1, 4.9] m); 8 landmarks `L1`..`L8` 15 cm off
    ///   the walls (corners and wall middles).
    /// - `"arena"`: 8 m x 6 m, origin (-4, -3) so the field's centre is (0, 0); 10 cm walls
    ///   inside the grid (free [-3.9, 3.9] x [-2.9, 2.9] m), no obstacles or landmarks.
    ///
    /// Each has spawn poses with [`SPAWN_CLEARANCE`] clearance.
    pub fn embedded(name: &str) -> Result<World, WorldError> {
        match name {
            "office" => Ok(office()),
            "cave" => Ok(cave()),
            "lab" => Ok(lab()),
            "arena" => Ok(arena()),
            _ => Err(WorldError::UnknownWorld {
                name: name.to_string(),
                known: NAMES,
            }),
        }
    }
}

/// Draws on a grid in map-frame metres; rectangle edges snap to cell boundaries.
struct Canvas {
    grid: Grid,
}

impl Canvas {
    /// A free grid of `w` x `h` metres with its lower-left corner at `origin`.
    fn new(w: f64, h: f64, origin: (f64, f64)) -> Canvas {
        let cells = |m: f64| (m / EMBEDDED_RESOLUTION).round() as usize;
        let grid = Grid::free(cells(w), cells(h), EMBEDDED_RESOLUTION, origin)
            .expect("valid constant grid");
        Canvas { grid }
    }

    fn index(&self, x: f64, origin: f64) -> i64 {
        ((x - origin) / EMBEDDED_RESOLUTION).round() as i64
    }

    /// Sets the cells of [x0, x1] x [y0, y1] (m).
    fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: Cell) {
        let (ox, oy) = self.grid.origin();
        let (ix0, ix1) = (self.index(x0, ox), self.index(x1, ox));
        let (iy0, iy1) = (self.index(y0, oy), self.index(y1, oy));
        for iy in iy0..iy1 {
            for ix in ix0..ix1 {
                self.grid.set(ix, iy, c);
            }
        }
    }

    /// Occupied blocks of [x0, x1] x [y0, y1] (m).
    fn wall(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) {
        self.rect(x0, y0, x1, y1, Cell::Occupied);
    }

    /// A door: frees [x0, x1] x [y0, y1] (m).
    fn door(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) {
        self.rect(x0, y0, x1, y1, Cell::Free);
    }

    /// Walls of `t` metres along the grid's four edges, inside it.
    fn border(&mut self, t: f64) {
        let (ox, oy) = self.grid.origin();
        let w = self.grid.width() as f64 * EMBEDDED_RESOLUTION;
        let h = self.grid.height() as f64 * EMBEDDED_RESOLUTION;
        self.wall(ox, oy, ox + w, oy + t);
        self.wall(ox, oy + h - t, ox + w, oy + h);
        self.wall(ox, oy, ox + t, oy + h);
        self.wall(ox + w - t, oy, ox + w, oy + h);
    }
}

fn landmarks(points: &[(f64, f64)]) -> Vec<Landmark> {
    points
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| Landmark::new(format!("L{}", i + 1), x, y))
        .collect()
}

fn office() -> World {
    let mut c = Canvas::new(20.0, 16.0, (0.0, 0.0));
    c.border(0.15);
    // Corridor walls (free corridor y in [7.1, 8.9]).
    c.wall(0.0, 7.0, 20.0, 7.1);
    c.wall(0.0, 8.9, 20.0, 9.0);
    // South rooms.
    for x in [5.0, 10.0, 15.0] {
        c.wall(x, 0.0, x + 0.1, 7.1);
    }
    // North rooms; the north-east one is split in two.
    for x in [6.6, 13.3] {
        c.wall(x, 8.9, x + 0.1, 16.0);
    }
    c.wall(13.4, 12.5, 20.0, 12.6);
    // Doors, 0.9 m.
    for x in [2.0, 7.0, 12.2, 17.0] {
        c.door(x, 7.0, x + 0.9, 7.1);
    }
    for x in [3.0, 9.5, 16.0] {
        c.door(x, 8.9, x + 0.9, 9.0);
    }
    c.door(10.0, 2.0, 10.1, 2.9); // between the middle south rooms
    c.door(15.5, 12.5, 16.4, 12.6); // into the north-east inner room
                                    // Furniture: desks, tables, cabinets, a pillar, a printer.
    let furniture = [
        (1.0, 1.5, 2.6, 2.3),
        (1.0, 4.0, 2.6, 4.8),
        (4.5, 0.8, 5.0, 2.0),
        (6.3, 3.0, 8.8, 4.2),
        (11.0, 4.5, 12.6, 5.3),
        (13.0, 1.0, 14.6, 1.8),
        (10.8, 0.15, 12.0, 0.6),
        (16.0, 2.0, 17.6, 2.8),
        (17.5, 4.8, 17.9, 5.2),
        (0.6, 15.3, 2.6, 15.85),
        (3.0, 11.5, 4.2, 12.7),
        (8.0, 11.0, 9.6, 11.8),
        (10.5, 13.0, 12.1, 13.8),
        (6.7, 14.0, 7.2, 15.5),
        (15.0, 10.5, 16.6, 11.3),
        (15.5, 13.8, 17.5, 14.8),
        (19.3, 7.1, 19.85, 7.7),
    ];
    for (x0, y0, x1, y1) in furniture {
        c.wall(x0, y0, x1, y1);
    }
    let mut w = World::new("office", c.grid);
    w.landmarks = landmarks(&[
        (0.35, 5.5),
        (3.5, 0.35),
        (9.8, 5.5),
        (14.0, 0.35),
        (19.65, 5.0),
        (5.0, 8.7),
        (14.0, 7.3),
        (0.35, 12.0),
        (10.0, 15.65),
        (19.65, 10.5),
        (18.5, 15.65),
        (0.35, 8.0),
    ]);
    w.spawn_poses = vec![
        (1.5, 8.0, 0.0),
        (3.0, 8.0, 0.0),
        (4.5, 8.0, 0.0),
        (6.0, 8.0, 0.0),
        (17.0, 8.0, PI),
        (18.5, 8.0, PI),
        (7.5, 1.5, FRAC_PI_2),
        (10.0, 10.0, 0.0),
    ];
    w
}

fn lab() -> World {
    let mut c = Canvas::new(5.0, 5.0, (0.0, 0.0));
    c.border(0.1);
    let mut w = World::new("lab", c.grid);
    let (a, m, b) = (0.25, 2.5, 4.75);
    w.landmarks = landmarks(&[
        (a, a),
        (m, a),
        (b, a),
        (b, m),
        (b, b),
        (m, b),
        (a, b),
        (a, m),
    ]);
    w.spawn_poses = vec![
        (1.0, 1.0, 0.0),
        (4.0, 1.0, FRAC_PI_2),
        (4.0, 4.0, PI),
        (1.0, 4.0, -FRAC_PI_2),
        (2.5, 2.5, 0.0),
    ];
    w
}

fn arena() -> World {
    let mut c = Canvas::new(8.0, 6.0, (-4.0, -3.0));
    c.border(0.1);
    let mut w = World::new("arena", c.grid);
    w.spawn_poses = vec![
        (-3.0, 0.0, 0.0),
        (3.0, 0.0, PI),
        (-3.0, 1.5, 0.0),
        (3.0, -1.5, PI),
        (-3.0, -1.5, 0.0),
        (3.0, 1.5, PI),
        (0.0, 2.0, -FRAC_PI_2),
        (0.0, -2.0, FRAC_PI_2),
    ];
    w
}

/// Cave: a cellular automaton on 25 cm cells, upsampled bilinearly to 5 cm cells, then
/// opened by a 0.25 m disc keeping the largest component of disc centres.
fn cave() -> World {
    const SIZE: f64 = 16.0;
    const COARSE: usize = 64; // 0.25 m cells
    let mut rng = ChaCha8Rng::seed_from_u64(CAVE_SEED);
    let n = COARSE;
    let mut wall: Vec<bool> = (0..n * n)
        .map(|i| {
            let (x, y) = (i % n, i / n);
            let edge = x == 0 || y == 0 || x == n - 1 || y == n - 1;
            let r = rng.random_bool(0.45);
            edge || r
        })
        .collect();
    for _ in 0..5 {
        let prev = wall.clone();
        for y in 0..n as i64 {
            for x in 0..n as i64 {
                let mut count = 0;
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (nx, ny) = (x + dx, y + dy);
                        let off = nx < 0 || ny < 0 || nx >= n as i64 || ny >= n as i64;
                        if off || prev[ny as usize * n + nx as usize] {
                            count += 1;
                        }
                    }
                }
                wall[y as usize * n + x as usize] = count >= 5;
            }
        }
    }
    let mut c = Canvas::new(SIZE, SIZE, (0.0, 0.0));
    let (fw, fh) = (c.grid.width(), c.grid.height());
    let scale = SIZE / COARSE as f64;
    let coarse = |x: i64, y: i64| {
        let (x, y) = (
            x.clamp(0, n as i64 - 1) as usize,
            y.clamp(0, n as i64 - 1) as usize,
        );
        if wall[y * n + x] {
            1.0
        } else {
            0.0
        }
    };
    for iy in 0..fh as i64 {
        for ix in 0..fw as i64 {
            let (x, y) = c.grid.center_of(ix, iy);
            // Coarse coordinates relative to coarse cell centres.
            let (u, v) = (x / scale - 0.5, y / scale - 0.5);
            let (u0, v0) = (u.floor(), v.floor());
            let (fu, fv) = (u - u0, v - v0);
            let (u0, v0) = (u0 as i64, v0 as i64);
            let val = (1.0 - fu) * (1.0 - fv) * coarse(u0, v0)
                + fu * (1.0 - fv) * coarse(u0 + 1, v0)
                + (1.0 - fu) * fv * coarse(u0, v0 + 1)
                + fu * fv * coarse(u0 + 1, v0 + 1);
            if val > 0.5 {
                c.grid.set(ix, iy, Cell::Occupied);
            }
        }
    }
    c.border(0.15);
    let mut grid = c.grid;
    open_largest(&mut grid, 5);
    let mut w = World::new("cave", grid);
    let blocked: Mask = free_mask(&w.grid).iter().map(|f| !f).collect();
    let (gw, gh) = (w.grid.width(), w.grid.height());
    let near = dilate(&blocked, gw, gh, 6);
    let too_close = dilate(&blocked, gw, gh, 3);
    let lm_ok: Mask = (0..blocked.len())
        .map(|i| near[i] && !too_close[i])
        .collect();
    let mut targets = Vec::new();
    for j in 0..3 {
        for i in 0..4 {
            targets.push((2.0 + 4.0 * i as f64, 2.5 + 5.5 * j as f64));
        }
    }
    let lms = pick_near(&w.grid, &lm_ok, &targets, 1.5);
    w.landmarks = landmarks(&lms);
    let roomy = dilate(&blocked, gw, gh, 8);
    let spawn_ok: Mask = (0..blocked.len()).map(|i| !roomy[i]).collect();
    let spawn_targets = [
        (8.0, 8.0),
        (4.0, 4.0),
        (12.0, 4.0),
        (12.0, 12.0),
        (4.0, 12.0),
        (8.0, 2.0),
        (8.0, 14.0),
    ];
    let spawns = pick_near(
        &w.grid,
        &spawn_ok,
        &spawn_targets,
        2.0 * SPAWN_CLEARANCE + 0.4,
    );
    w.spawn_poses = spawns
        .into_iter()
        .filter(|&(x, y)| !w.grid.disc_collides(x, y, SPAWN_CLEARANCE))
        .map(|(x, y)| (x, y, 0.0))
        .collect();
    w
}

/// Keeps only the free cells within `r` cells of a point with clearance `r` (centre
/// distances) belonging to the largest 4-connected set of such points; the rest becomes
/// occupied. The result's free cells are 4-connected.
fn open_largest(grid: &mut Grid, r: i64) {
    let (w, h) = (grid.width(), grid.height());
    let blocked: Mask = free_mask(grid).iter().map(|f| !f).collect();
    let unsafe_ = dilate(&blocked, w, h, r);
    let centres: Mask = unsafe_.iter().map(|u| !u).collect();
    let (label, sizes) = components(&centres, w, h);
    let keep: Mask = match sizes
        .iter()
        .enumerate()
        .max_by_key(|&(i, s)| (*s, std::cmp::Reverse(i)))
    {
        Some((best, _)) => label.iter().map(|&l| l == best).collect(),
        None => vec![false; w * h],
    };
    let free = dilate(&keep, w, h, r);
    for iy in 0..h {
        for ix in 0..w {
            if !free[iy * w + ix] {
                grid.set(ix as i64, iy as i64, Cell::Occupied);
            }
        }
    }
}

/// For each target (m), the centre of the nearest cell allowed by `ok` that is at least
/// `min_sep` (m) from the points already picked; targets with none are skipped.
fn pick_near(grid: &Grid, ok: &[bool], targets: &[(f64, f64)], min_sep: f64) -> Vec<(f64, f64)> {
    let mut picked: Vec<(f64, f64)> = Vec::new();
    for &(tx, ty) in targets {
        let mut best: Option<(f64, (f64, f64))> = None;
        for (i, _) in ok.iter().enumerate().filter(|(_, &o)| o) {
            let p = grid.center_of((i % grid.width()) as i64, (i / grid.width()) as i64);
            if picked
                .iter()
                .any(|q| (p.0 - q.0).hypot(p.1 - q.1) < min_sep)
            {
                continue;
            }
            let d = (p.0 - tx).hypot(p.1 - ty);
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, p));
            }
        }
        if let Some((_, p)) = best {
            picked.push(p);
        }
    }
    picked
}

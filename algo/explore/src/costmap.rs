//! The obstacle-inflated planning grid and the complete 8-connected planners on it: A*
//! (one goal) and Dijkstra (distances to every cell, for choosing and reaching goals).
//!
//! Rules: a cell is passable when it is free and no occupied cell lies within
//! `inflation_radius`. **Unknown cells are blocked** (a plan only crosses known free space;
//! frontier goals are free cells, so this loses no goal). Exception: cells within
//! `start_free_radius` of the robot that are not occupied are passable, since the robot's
//! own footprint is often unknown (the laser's blind 90 degrees) or inside the inflation.
//! Steps cost their length, times `1 + near_wall_penalty` within `penalty_band` of the
//! inflation (keeps plans off the walls; costs never fall below the length, so the
//! Euclidean heuristic stays admissible).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::error::{check, Result};
use crate::grid::{CellState, CellThresholds, ProbabilityGrid, NEIGHBOURS8};

/// Settings of the planning grid.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CostmapConfig {
    /// Clearance from occupied cells (m); 0.25 (the simulator robot's 0.18 m radius plus
    /// 7 cm for the follower's tracking error).
    pub inflation_radius: f64,
    /// Width of the costly band outside the inflation (m); 0.25.
    pub penalty_band: f64,
    /// Extra relative cost in the band; 2.0 (a step there costs 3x its length).
    pub near_wall_penalty: f64,
    /// Non-occupied cells within this distance of the robot are passable (m); 0.3.
    pub start_free_radius: f64,
}

impl Default for CostmapConfig {
    fn default() -> Self {
        CostmapConfig {
            inflation_radius: 0.25,
            penalty_band: 0.25,
            near_wall_penalty: 2.0,
            start_free_radius: 0.3,
        }
    }
}

impl CostmapConfig {
    /// Rejects negative or non-finite values, naming the field.
    pub fn validate(&self) -> Result<()> {
        for (v, name) in [
            (self.inflation_radius, "inflation_radius"),
            (self.penalty_band, "penalty_band"),
            (self.near_wall_penalty, "near_wall_penalty"),
            (self.start_free_radius, "start_free_radius"),
        ] {
            check(v.is_finite() && v >= 0.0, name, || {
                format!("must be finite and >= 0, got {v}")
            })?;
        }
        Ok(())
    }
}

/// Passability and step-cost factor per cell.
#[derive(Debug, Clone)]
pub struct Costmap {
    width: usize,
    height: usize,
    passable: Vec<bool>,
    factor: Vec<f64>,
}

impl Costmap {
    /// Builds the planning grid of `grid` for a robot at cell `robot` (see the module rules).
    pub fn build(
        grid: &ProbabilityGrid,
        thresholds: &CellThresholds,
        config: &CostmapConfig,
        robot: (i64, i64),
    ) -> Costmap {
        let (w, h) = (grid.width(), grid.height());
        let res = grid.resolution();
        // Squared distance (cells^2) to the nearest occupied cell, stamped up to the band.
        let reach = ((config.inflation_radius + config.penalty_band) / res).ceil() as i64;
        let mut d2 = vec![i64::MAX; w * h];
        let mut occupied = vec![false; w * h];
        for iy in 0..h as i64 {
            for ix in 0..w as i64 {
                if grid.state(ix, iy, thresholds) != CellState::Occupied {
                    continue;
                }
                occupied[grid.index(ix, iy)] = true;
                for dy in -reach..=reach {
                    for dx in -reach..=reach {
                        let (x, y) = (ix + dx, iy + dy);
                        if grid.contains(x, y) {
                            let k = grid.index(x, y);
                            d2[k] = d2[k].min(dx * dx + dy * dy);
                        }
                    }
                }
            }
        }
        let infl = config.inflation_radius / res;
        let band = (config.inflation_radius + config.penalty_band) / res;
        let start_r2 = (config.start_free_radius / res).powi(2);
        let mut passable = vec![false; w * h];
        let mut factor = vec![1.0; w * h];
        for iy in 0..h as i64 {
            for ix in 0..w as i64 {
                let k = grid.index(ix, iy);
                let d = (d2[k] as f64).sqrt();
                let near_start =
                    (((ix - robot.0).pow(2) + (iy - robot.1).pow(2)) as f64) <= start_r2;
                let free = grid.state(ix, iy, thresholds) == CellState::Free;
                passable[k] = (free && d > infl) || (near_start && !occupied[k]);
                if d <= band {
                    factor[k] = 1.0 + config.near_wall_penalty;
                }
            }
        }
        Costmap {
            width: w,
            height: h,
            passable,
            factor,
        }
    }

    /// A costmap from an explicit passability mask (row-major; cost factor 1), for tests.
    pub fn from_mask(width: usize, height: usize, passable: Vec<bool>) -> Option<Costmap> {
        (passable.len() == width * height && width > 0 && height > 0).then(|| Costmap {
            width,
            height,
            factor: vec![1.0; passable.len()],
            passable,
        })
    }

    /// Width (cells).
    pub fn width(&self) -> usize {
        self.width
    }
    /// Height (cells).
    pub fn height(&self) -> usize {
        self.height
    }
    /// Whether (ix, iy) is inside and passable.
    pub fn passable(&self, ix: i64, iy: i64) -> bool {
        ix >= 0
            && iy >= 0
            && ix < self.width as i64
            && iy < self.height as i64
            && self.passable[iy as usize * self.width + ix as usize]
    }

    /// Whether (ix, iy) is passable and outside the penalty band (clear of walls by
    /// `inflation_radius + penalty_band`: not in a doorway or a narrow passage).
    pub fn clear_of_walls(&self, ix: i64, iy: i64) -> bool {
        self.passable(ix, iy) && self.factor[self.idx((ix, iy))] == 1.0
    }

    fn idx(&self, c: (i64, i64)) -> usize {
        c.1 as usize * self.width + c.0 as usize
    }

    fn step_cost(&self, to: (i64, i64), diagonal: bool) -> f64 {
        let len = if diagonal {
            std::f64::consts::SQRT_2
        } else {
            1.0
        };
        len * self.factor[self.idx(to)]
    }

    /// Best-first search from `start` (which must be passable), 8-connected, ordering the
    /// open set by cost + `h(cell)`; stops when `goal` is closed. Returns the costs, the
    /// parents and whether the goal was reached. A* with the Euclidean heuristic, Dijkstra
    /// with `h = 0` and no goal.
    fn search(
        &self,
        start: (i64, i64),
        goal: Option<(i64, i64)>,
        h: impl Fn((i64, i64)) -> f64,
    ) -> (Vec<f64>, Vec<usize>, bool) {
        let n = self.width * self.height;
        let mut cost = vec![f64::INFINITY; n];
        let mut parent = vec![usize::MAX; n];
        let mut closed = vec![false; n];
        let mut open = BinaryHeap::new();
        cost[self.idx(start)] = 0.0;
        open.push((Reverse(key(h(start))), start));
        while let Some((_, c)) = open.pop() {
            let ci = self.idx(c);
            if closed[ci] {
                continue;
            }
            closed[ci] = true;
            if Some(c) == goal {
                return (cost, parent, true);
            }
            for (dx, dy) in NEIGHBOURS8 {
                let nb = (c.0 + dx, c.1 + dy);
                if !self.passable(nb.0, nb.1) {
                    continue;
                }
                let ni = self.idx(nb);
                let nc = cost[ci] + self.step_cost(nb, dx != 0 && dy != 0);
                if nc < cost[ni] {
                    cost[ni] = nc;
                    parent[ni] = ci;
                    open.push((Reverse(key(nc + h(nb))), nb));
                }
            }
        }
        (cost, parent, false)
    }

    /// A* from `start` to `goal` (cells), 8-connected; the cell path including both ends,
    /// `Some` exactly when a passable path exists (the start cell itself must be passable).
    pub fn astar(&self, start: (i64, i64), goal: (i64, i64)) -> Option<Vec<(i64, i64)>> {
        if !self.passable(start.0, start.1) || !self.passable(goal.0, goal.1) {
            return None;
        }
        let hfun = |c: (i64, i64)| (((c.0 - goal.0).pow(2) + (c.1 - goal.1).pow(2)) as f64).sqrt();
        let (_, parent, found) = self.search(start, Some(goal), hfun);
        found.then(|| self.unwind(&parent, self.idx(goal)))
    }

    /// The passable cell nearest to `cell` (Euclidean, ties to the lowest row then column)
    /// within `radius` cells, `cell` itself first; `None` if there is none.
    pub fn nearest_passable(&self, cell: (i64, i64), radius: i64) -> Option<(i64, i64)> {
        let mut best: Option<((i64, i64), i64)> = None;
        for dy in -radius..=radius {
            for dx in -radius..=radius {
                let d2 = dx * dx + dy * dy;
                let c = (cell.0 + dx, cell.1 + dy);
                if d2 <= radius * radius
                    && self.passable(c.0, c.1)
                    && best.is_none_or(|(_, b)| d2 < b)
                {
                    best = Some((c, d2));
                }
            }
        }
        best.map(|(c, _)| c)
    }

    /// Dijkstra from `start`: cost to every cell (cells; infinity if unreachable) and parents.
    pub fn dijkstra(&self, start: (i64, i64)) -> DistanceField {
        let n = self.width * self.height;
        let (cost, parent) = if self.passable(start.0, start.1) {
            let (cost, parent, _) = self.search(start, None, |_| 0.0);
            (cost, parent)
        } else {
            (vec![f64::INFINITY; n], vec![usize::MAX; n])
        };
        DistanceField {
            width: self.width,
            cost,
            parent,
        }
    }

    fn unwind(&self, parent: &[usize], mut k: usize) -> Vec<(i64, i64)> {
        let mut out = vec![];
        while k != usize::MAX {
            out.push(((k % self.width) as i64, (k / self.width) as i64));
            k = parent[k];
        }
        out.reverse();
        out
    }
}

/// Costs and parents of a Dijkstra search.
#[derive(Debug, Clone)]
pub struct DistanceField {
    width: usize,
    cost: Vec<f64>,
    parent: Vec<usize>,
}

impl DistanceField {
    /// Cost to reach (ix, iy) (cells, weighted), infinity if unreachable or outside.
    pub fn cost(&self, ix: i64, iy: i64) -> f64 {
        let h = self.cost.len() / self.width;
        if ix < 0 || iy < 0 || ix >= self.width as i64 || iy >= h as i64 {
            return f64::INFINITY;
        }
        self.cost[iy as usize * self.width + ix as usize]
    }
    /// Whether (ix, iy) is reachable.
    pub fn reachable(&self, ix: i64, iy: i64) -> bool {
        self.cost(ix, iy).is_finite()
    }
    /// The cell path from the start to (ix, iy), if reachable.
    pub fn path_to(&self, ix: i64, iy: i64) -> Option<Vec<(i64, i64)>> {
        if !self.reachable(ix, iy) {
            return None;
        }
        let mut k = iy as usize * self.width + ix as usize;
        let mut out = vec![];
        while k != usize::MAX {
            out.push(((k % self.width) as i64, (k / self.width) as i64));
            k = self.parent[k];
        }
        out.reverse();
        Some(out)
    }
}

/// A totally ordered heap key for finite non-negative costs (micro-cell resolution).
fn key(v: f64) -> u64 {
    (v * 1e6) as u64
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::collections::VecDeque;

    fn bfs(mask: &[bool], w: usize, h: usize, s: (i64, i64), g: (i64, i64)) -> bool {
        let ok = |c: (i64, i64)| {
            c.0 >= 0
                && c.1 >= 0
                && c.0 < w as i64
                && c.1 < h as i64
                && mask[c.1 as usize * w + c.0 as usize]
        };
        if !ok(s) || !ok(g) {
            return false;
        }
        let mut seen = vec![false; w * h];
        let mut q = VecDeque::from([s]);
        seen[s.1 as usize * w + s.0 as usize] = true;
        while let Some(c) = q.pop_front() {
            if c == g {
                return true;
            }
            for (dx, dy) in NEIGHBOURS8 {
                let n = (c.0 + dx, c.1 + dy);
                if ok(n) && !seen[n.1 as usize * w + n.0 as usize] {
                    seen[n.1 as usize * w + n.0 as usize] = true;
                    q.push_back(n);
                }
            }
        }
        false
    }

    #[test]
    fn the_nearest_passable_cell_known_answers() {
        // 5 x 3, passable only at (4, 0) and (1, 2).
        let mut mask = vec![false; 15];
        mask[4] = true;
        mask[2 * 5 + 1] = true;
        let cm = Costmap::from_mask(5, 3, mask).unwrap();
        assert_eq!(cm.nearest_passable((4, 0), 0), Some((4, 0)));
        assert_eq!(cm.nearest_passable((1, 1), 1), Some((1, 2)));
        // A diagonal neighbour is sqrt(2) away: outside a radius of 1, inside one of 2.
        assert_eq!(cm.nearest_passable((3, 1), 1), None);
        assert_eq!(cm.nearest_passable((3, 1), 2), Some((4, 0)));
        assert_eq!(cm.nearest_passable((2, 0), 1), None);
        assert_eq!(
            cm.nearest_passable((2, 0), 2),
            Some((4, 0)),
            "2 cells, before (1, 2) at 2.24"
        );
        assert_eq!(cm.nearest_passable((-9, -9), 3), None);
    }

    #[test]
    fn astar_finds_a_path_exactly_when_bfs_does() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut found, mut missing) = (0, 0);
        for trial in 0..300 {
            let (w, h) = (rng.random_range(3..25), rng.random_range(3..25));
            let density = [0.2, 0.35, 0.45, 0.55][trial % 4];
            let mask: Vec<bool> = (0..w * h).map(|_| rng.random::<f64>() > density).collect();
            let cm = Costmap::from_mask(w, h, mask.clone()).unwrap();
            let s = (rng.random_range(0..w as i64), rng.random_range(0..h as i64));
            let g = (rng.random_range(0..w as i64), rng.random_range(0..h as i64));
            let reference = bfs(&mask, w, h, s, g);
            let path = cm.astar(s, g);
            assert_eq!(path.is_some(), reference, "trial {trial}");
            let field = cm.dijkstra(s);
            assert_eq!(
                field.reachable(g.0, g.1),
                reference,
                "dijkstra trial {trial}"
            );
            if let Some(p) = path {
                found += 1;
                assert_eq!(p[0], s);
                assert_eq!(*p.last().unwrap(), g);
                for c in &p {
                    assert!(cm.passable(c.0, c.1));
                }
                for win in p.windows(2) {
                    let (dx, dy) = (win[1].0 - win[0].0, win[1].1 - win[0].1);
                    assert!(dx.abs() <= 1 && dy.abs() <= 1 && (dx, dy) != (0, 0));
                }
                // Optimal: A* cost equals Dijkstra's.
                let len: f64 = p
                    .windows(2)
                    .map(|w| {
                        if w[0].0 != w[1].0 && w[0].1 != w[1].1 {
                            2f64.sqrt()
                        } else {
                            1.0
                        }
                    })
                    .sum();
                assert!((len - field.cost(g.0, g.1)).abs() < 1e-6);
            } else {
                missing += 1;
            }
        }
        assert!(
            found > 50 && missing > 50,
            "both cases covered: {found} {missing}"
        );
    }

    #[test]
    fn unknown_blocks_and_inflation_keeps_clear() {
        // 20 x 10 free grid, wall column at x = 10 with a gap at y = 5..; unknown right half.
        let mut p = vec![0.1; 200];
        for iy in 0..10 {
            p[iy * 20 + 10] = 0.9;
        }
        let grid = ProbabilityGrid::new(20, 10, 0.1, (0.0, 0.0), p).unwrap();
        let cfg = CostmapConfig {
            inflation_radius: 0.15,
            penalty_band: 0.0,
            near_wall_penalty: 0.0,
            start_free_radius: 0.0,
        };
        let cm = Costmap::build(&grid, &CellThresholds::default(), &cfg, (2, 2));
        assert!(!cm.passable(9, 5) && !cm.passable(11, 5) && !cm.passable(10, 5));
        assert!(cm.passable(8, 5) && cm.passable(12, 5));
        assert!(cm.astar((2, 2), (15, 2)).is_none());
        let grid2 = ProbabilityGrid::unknown(20, 10, 0.1, (0.0, 0.0)).unwrap();
        let cm2 = Costmap::build(&grid2, &CellThresholds::default(), &cfg, (2, 2));
        // All unknown: only the robot's own cell is passable.
        assert!(cm2.passable(2, 2));
        assert!(!cm2.passable(3, 2) && !cm2.passable(10, 5));
    }
}

//! Frontier cells and frontier regions (Yamauchi; the paper's Sec. IV-A).
//!
//! A frontier cell is **free**, has an **unknown** 8-neighbour and **no occupied**
//! 8-neighbour (cells outside the grid count as unknown). Regions are the 8-connected
//! components of frontier cells with at least `min_cluster_cells` cells. A region's goal is
//! the reachable cell (of a [`DistanceField`]) nearest the region's mean, searched within
//! `goal_search_radius` of the mean, preferring cells clear of walls (outside the planning
//! costmap's penalty band, so never a doorway or a narrow passage, where a robot standing
//! at its goal would block its teammates); failing that, the region's nearest reachable
//! cell.

use crate::costmap::DistanceField;
use crate::error::{check, positive, Result};
use crate::grid::{CellState, CellThresholds, ProbabilityGrid, NEIGHBOURS8};

/// Settings of frontier extraction.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FrontierConfig {
    /// Smallest region kept (cells); 6 (30 cm at 5 cm cells: narrower gaps are usually
    /// noise or too narrow for the robot).
    pub min_cluster_cells: usize,
    /// Radius around a region's mean searched for a reachable goal cell (m); 1.5.
    pub goal_search_radius: f64,
}

impl Default for FrontierConfig {
    fn default() -> Self {
        FrontierConfig {
            min_cluster_cells: 6,
            goal_search_radius: 1.5,
        }
    }
}

impl FrontierConfig {
    /// Rejects a zero cluster size or a non-positive radius.
    pub fn validate(&self) -> Result<()> {
        check(self.min_cluster_cells >= 1, "min_cluster_cells", || {
            "must be at least 1".into()
        })?;
        positive("goal_search_radius", self.goal_search_radius)?;
        Ok(())
    }
}

/// A frontier region.
#[derive(Debug, Clone, PartialEq)]
pub struct FrontierRegion {
    /// Its cells.
    pub cells: Vec<(i64, i64)>,
    /// Mean of the cell centres (m).
    pub mean: (f64, f64),
}

/// Whether (ix, iy) is a frontier cell.
pub fn is_frontier(grid: &ProbabilityGrid, t: &CellThresholds, ix: i64, iy: i64) -> bool {
    if grid.state(ix, iy, t) != CellState::Free {
        return false;
    }
    let mut unknown = false;
    for (dx, dy) in NEIGHBOURS8 {
        match grid.state(ix + dx, iy + dy, t) {
            CellState::Occupied => return false,
            CellState::Unknown => unknown = true,
            CellState::Free => {}
        }
    }
    unknown
}

/// All frontier cells, row-major order.
pub fn frontier_cells(grid: &ProbabilityGrid, t: &CellThresholds) -> Vec<(i64, i64)> {
    let mut out = vec![];
    for iy in 0..grid.height() as i64 {
        for ix in 0..grid.width() as i64 {
            if is_frontier(grid, t, ix, iy) {
                out.push((ix, iy));
            }
        }
    }
    out
}

/// Frontier regions (8-connected components of at least `min_cells` cells), in order of
/// their first cell (row-major).
pub fn frontier_regions(
    grid: &ProbabilityGrid,
    t: &CellThresholds,
    min_cells: usize,
) -> Vec<FrontierRegion> {
    let cells = frontier_cells(grid, t);
    let mut mark = vec![false; grid.width() * grid.height()];
    for &(x, y) in &cells {
        mark[grid.index(x, y)] = true;
    }
    let mut out = vec![];
    for &c in &cells {
        if !mark[grid.index(c.0, c.1)] {
            continue;
        }
        mark[grid.index(c.0, c.1)] = false;
        let mut stack = vec![c];
        let mut region = vec![];
        while let Some(p) = stack.pop() {
            region.push(p);
            for (dx, dy) in NEIGHBOURS8 {
                let n = (p.0 + dx, p.1 + dy);
                if grid.contains(n.0, n.1) && mark[grid.index(n.0, n.1)] {
                    mark[grid.index(n.0, n.1)] = false;
                    stack.push(n);
                }
            }
        }
        if region.len() >= min_cells {
            region.sort_unstable_by_key(|&(x, y)| (y, x));
            let k = region.len() as f64;
            let (sx, sy) = region.iter().fold((0.0, 0.0), |a, &(x, y)| {
                let (cx, cy) = grid.center_of(x, y);
                (a.0 + cx, a.1 + cy)
            });
            out.push(FrontierRegion {
                cells: region,
                mean: (sx / k, sy / k),
            });
        }
    }
    out
}

/// The goal cell of a region: the reachable cell nearest its mean within `radius` (m),
/// among those `clear` accepts if there is one (cells clear of walls), else the region's
/// reachable cell nearest the mean; `None` if neither exists.
pub fn region_goal(
    grid: &ProbabilityGrid,
    region: &FrontierRegion,
    reach: &DistanceField,
    radius: f64,
    clear: &dyn Fn(i64, i64) -> bool,
) -> Option<(i64, i64)> {
    let (mx, my) = region.mean;
    let c = grid.cell_of(mx, my);
    let r = (radius / grid.resolution()).ceil() as i64;
    let consider = |x: i64, y: i64, best: &mut Option<((i64, i64), f64)>| {
        if !reach.reachable(x, y) {
            return;
        }
        let (cx, cy) = grid.center_of(x, y);
        let d = (cx - mx).hypot(cy - my);
        if best.is_none_or(|b| d < b.1) {
            *best = Some(((x, y), d));
        }
    };
    let (mut best, mut best_clear) = (None, None);
    for y in c.1 - r..=c.1 + r {
        for x in c.0 - r..=c.0 + r {
            consider(x, y, &mut best);
            if clear(x, y) {
                consider(x, y, &mut best_clear);
            }
        }
    }
    for b in [best_clear, best] {
        if b.is_some_and(|b| b.1 <= radius) {
            return b.map(|b| b.0);
        }
    }
    let mut fallback = None;
    for &(x, y) in &region.cells {
        consider(x, y, &mut fallback);
    }
    fallback.map(|b| b.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Builds a grid from rows (top row first): '.' free, '#' occupied, '?' unknown.
    pub(crate) fn grid_of(rows: &[&str]) -> ProbabilityGrid {
        let h = rows.len();
        let w = rows[0].len();
        let mut p = vec![0.5; w * h];
        for (r, row) in rows.iter().enumerate() {
            let iy = h - 1 - r;
            for (ix, ch) in row.chars().enumerate() {
                p[iy * w + ix] = match ch {
                    '.' => 0.1,
                    '#' => 0.9,
                    _ => 0.5,
                };
            }
        }
        ProbabilityGrid::new(w, h, 1.0, (0.0, 0.0), p).unwrap()
    }

    #[test]
    fn frontier_cells_known_answer() {
        let g = grid_of(&[
            "??????", //
            "?....?", //
            "?.##.?", //
            "?....?", //
        ]);
        let t = CellThresholds::default();
        let cells = frontier_cells(&g, &t);
        // Every free cell touches the 2x1 wall at (2,1),(3,1) (directly or diagonally),
        // so none is a frontier although all touch unknown.
        assert!(cells.is_empty(), "{cells:?}");

        let g = grid_of(&[
            "???????", //
            "?.....?", //
            "?.....?", //
            "?..#..?", //
            "???????", //
        ]);
        let cells = frontier_cells(&g, &t);
        // Free: x 1..=5, y 1..=3 minus (3,1). Interior cells (2..=4, 2) do not touch unknown.
        // Touching the wall (3,1): (2,1),(4,1),(2,2),(3,2),(4,2).
        let mut expected = vec![];
        for y in 1..=3i64 {
            for x in 1..=5i64 {
                let border = x == 1 || x == 5 || y == 1 || y == 3;
                let near_wall = (x - 3).abs() <= 1 && (y - 1).abs() <= 1;
                if border && !near_wall && (x, y) != (3, 1) {
                    expected.push((x, y));
                }
            }
        }
        assert_eq!(cells, expected);
        let regions = frontier_regions(&g, &t, 1);
        // (1,1) and (5,1) connect upwards; all border cells form one ring minus the wall
        // gap at the bottom -> one region.
        assert_eq!(regions.len(), 1);
        assert_eq!(regions[0].cells.len(), expected.len());
        let mean_x: f64 =
            expected.iter().map(|c| c.0 as f64 + 0.5).sum::<f64>() / expected.len() as f64;
        assert!((regions[0].mean.0 - mean_x).abs() < 1e-12);
        assert!(frontier_regions(&g, &t, 11).is_empty());
    }

    #[test]
    fn two_regions_and_min_size() {
        let g = grid_of(&[
            "##########", //
            "?........?", //
            "?........?", //
            "?........?", //
            "##########", //
        ]);
        let t = CellThresholds::default();
        let regions = frontier_regions(&g, &t, 1);
        // Left and right columns x=1 and x=8, middle row only (y=2): rows 1 and 3 touch the
        // walls.
        assert_eq!(regions.len(), 2);
        assert_eq!(regions[0].cells, vec![(1, 2)]);
        assert_eq!(regions[1].cells, vec![(8, 2)]);
        assert!(frontier_regions(&g, &t, 2).is_empty());
    }

    #[test]
    fn a_region_goal_is_never_in_a_doorway() {
        use crate::costmap::{Costmap, CostmapConfig};
        // 4 m x 2 m at 0.1 m: free, a wall at x = 2.0 with a 0.8 m door (y 0.6..1.4).
        let (w, h, res) = (40usize, 20usize, 0.1);
        let mut p = vec![0.1; w * h];
        for iy in 0..h {
            let y = (iy as f64 + 0.5) * res;
            if !(0.6..1.4).contains(&y) {
                p[iy * w + 20] = 0.9;
            }
        }
        let g = ProbabilityGrid::new(w, h, res, (0.0, 0.0), p).unwrap();
        let t = CellThresholds::default();
        let cm = Costmap::build(&g, &t, &CostmapConfig::default(), (5, 10));
        let field = cm.dijkstra((5, 10));
        // A frontier region whose mean lies in the door.
        let region = FrontierRegion {
            cells: vec![(20, 10)],
            mean: (2.05, 1.05),
        };
        let clear = |x, y| cm.clear_of_walls(x, y);
        let goal = region_goal(&g, &region, &field, 1.5, &clear).unwrap();
        let (gx, gy) = g.center_of(goal.0, goal.1);
        // Not in the door: at least inflation + band (0.5 m) from the wall's cells.
        let wall_dist = (0..h)
            .filter(|&iy| g.state(20, iy as i64, &t) == crate::grid::CellState::Occupied)
            .map(|iy| {
                let (cx, cy) = g.center_of(20, iy as i64);
                (cx - gx).abs().max(0.0).hypot(cy - gy)
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            wall_dist > 0.5,
            "goal ({gx:.2}, {gy:.2}) {wall_dist:.2} m from the wall"
        );
        assert!((gx - 2.05).hypot(gy - 1.05) <= 1.5);
        // Without the preference the nearest reachable cell is taken (in the door).
        let anywhere = region_goal(&g, &region, &field, 1.5, &|_, _| false).unwrap();
        let (ax, _) = g.center_of(anywhere.0, anywhere.1);
        assert!((ax - 2.05).abs() < 0.2, "{ax}");
    }
}

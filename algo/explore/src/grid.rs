//! The planner's view of the map: a probability grid (p = P(occupied)) classified into
//! free / occupied / unknown by two thresholds.

use multibot_core::GridGeometry;
use multibot_slam::OccupancyGrid;

use crate::error::{check, ExploreError, Result};

/// Thresholds that classify a cell's occupancy probability.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CellThresholds {
    /// p at or below which a cell is free; 0.35 (two free passes of multibot-slam's
    /// inverse sensor model, l = -0.8, give p = 0.31; one pass, p = 0.40, is not enough).
    pub free_below: f64,
    /// p at or above which a cell is occupied; 0.65 (the map_server occupied threshold;
    /// one hit, p = 0.70, is enough, as walls are seen few times at range).
    pub occupied_above: f64,
}

impl Default for CellThresholds {
    fn default() -> Self {
        CellThresholds {
            free_below: 0.35,
            occupied_above: 0.65,
        }
    }
}

impl CellThresholds {
    /// Rejects thresholds outside (0, 1) or not ordered `free_below < occupied_above`.
    pub fn validate(&self) -> Result<()> {
        check(
            self.free_below > 0.0 && self.free_below < 1.0,
            "free_below",
            || format!("must be in (0, 1), got {}", self.free_below),
        )?;
        check(
            self.occupied_above > self.free_below && self.occupied_above < 1.0,
            "occupied_above",
            || {
                format!(
                    "must be in (free_below, 1), got {} (free_below {})",
                    self.occupied_above, self.free_below
                )
            },
        )?;
        Ok(())
    }
}

/// State of a cell under [`CellThresholds`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CellState {
    /// p <= free_below.
    Free,
    /// p >= occupied_above.
    Occupied,
    /// In between (never seen: p = 0.5).
    Unknown,
}

/// A row-major probability grid (row 0 at the bottom, as `nav_msgs/OccupancyGrid`).
#[derive(Debug, Clone, PartialEq)]
pub struct ProbabilityGrid {
    geometry: GridGeometry,
    p: Vec<f64>,
}

impl ProbabilityGrid {
    /// A grid from probabilities; errors on a size mismatch, an empty grid, a bad resolution
    /// or origin, or a value that is NaN or outside [0, 1].
    pub fn new(
        width: usize,
        height: usize,
        resolution: f64,
        origin: (f64, f64),
        p: Vec<f64>,
    ) -> Result<Self> {
        let geometry = GridGeometry::new(width, height, resolution, origin)?;
        if p.len() != width * height {
            return Err(ExploreError::BadSize {
                what: "probabilities",
                expected: width * height,
                got: p.len(),
            });
        }
        if p.iter().any(|v| !(0.0..=1.0).contains(v)) {
            return Err(ExploreError::NotFinite {
                what: "probabilities",
            });
        }
        Ok(ProbabilityGrid { geometry, p })
    }

    /// An all-unknown grid (p = 0.5).
    pub fn unknown(
        width: usize,
        height: usize,
        resolution: f64,
        origin: (f64, f64),
    ) -> Result<Self> {
        Self::new(width, height, resolution, origin, vec![0.5; width * height])
    }

    /// The probabilities of a multibot-slam occupancy grid.
    pub fn from_occupancy(grid: &OccupancyGrid) -> Result<Self> {
        Self::new(
            grid.width(),
            grid.height(),
            grid.resolution(),
            grid.origin(),
            grid.probabilities(),
        )
    }

    /// Grid width (cells).
    pub fn width(&self) -> usize {
        self.geometry.width()
    }
    /// Grid height (cells).
    pub fn height(&self) -> usize {
        self.geometry.height()
    }
    /// Cell side (m).
    pub fn resolution(&self) -> f64 {
        self.geometry.resolution()
    }
    /// Map coordinates of the lower-left corner of cell (0, 0) (m).
    pub fn origin(&self) -> (f64, f64) {
        self.geometry.origin()
    }
    /// Size, resolution and origin, with the cell/world conversions.
    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }
    /// All probabilities, row-major.
    pub fn probabilities(&self) -> &[f64] {
        &self.p
    }
    /// Whether (ix, iy) lies in the grid.
    pub fn contains(&self, ix: i64, iy: i64) -> bool {
        self.geometry.contains(ix, iy)
    }
    /// Row-major index of an in-grid cell.
    pub fn index(&self, ix: i64, iy: i64) -> usize {
        self.geometry.index(ix, iy)
    }
    /// The cell of an index.
    pub fn cell(&self, index: usize) -> (i64, i64) {
        self.geometry.cell(index)
    }
    /// P(occupied) of (ix, iy); 0.5 outside the grid.
    pub fn probability(&self, ix: i64, iy: i64) -> f64 {
        if self.contains(ix, iy) {
            self.p[self.index(ix, iy)]
        } else {
            0.5
        }
    }
    /// Sets P(occupied) of an in-grid cell (ignored outside; value clamped to [0, 1], NaN
    /// ignored).
    pub fn set(&mut self, ix: i64, iy: i64, p: f64) {
        if self.contains(ix, iy) && !p.is_nan() {
            let i = self.index(ix, iy);
            self.p[i] = p.clamp(0.0, 1.0);
        }
    }
    /// The cell containing map point (x, y) (may lie outside).
    pub fn cell_of(&self, x: f64, y: f64) -> (i64, i64) {
        self.geometry.cell_of(x, y)
    }
    /// The centre of cell (ix, iy) (m).
    pub fn center_of(&self, ix: i64, iy: i64) -> (f64, f64) {
        self.geometry.center_of(ix, iy)
    }
    /// The state of (ix, iy) (unknown outside the grid).
    pub fn state(&self, ix: i64, iy: i64, t: &CellThresholds) -> CellState {
        let p = self.probability(ix, iy);
        if p <= t.free_below {
            CellState::Free
        } else if p >= t.occupied_above {
            CellState::Occupied
        } else {
            CellState::Unknown
        }
    }
    /// Counts of (free, occupied, unknown) cells.
    pub fn counts(&self, t: &CellThresholds) -> (usize, usize, usize) {
        let (mut f, mut o) = (0, 0);
        for &p in &self.p {
            if p <= t.free_below {
                f += 1;
            } else if p >= t.occupied_above {
                o += 1;
            }
        }
        (f, o, self.p.len() - f - o)
    }

    /// The explored share seen from `start` (a cell): of the cells reachable from it
    /// through non-occupied cells (4-connected, inside the grid), the fraction that is
    /// known free. 1 when the robot's surroundings are closed by mapped walls and fully
    /// seen; small while unknown space is open to it. 0 if `start` is outside or occupied.
    pub fn explored_share(&self, t: &CellThresholds, start: (i64, i64)) -> f64 {
        if !self.contains(start.0, start.1)
            || self.state(start.0, start.1, t) == CellState::Occupied
        {
            return 0.0;
        }
        let mut seen = vec![false; self.p.len()];
        let mut stack = vec![start];
        seen[self.index(start.0, start.1)] = true;
        let (mut reached, mut free) = (0usize, 0usize);
        while let Some((x, y)) = stack.pop() {
            reached += 1;
            if self.state(x, y, t) == CellState::Free {
                free += 1;
            }
            for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let (nx, ny) = (x + dx, y + dy);
                if !self.contains(nx, ny) {
                    continue;
                }
                let i = self.index(nx, ny);
                if !seen[i] && self.p[i] < t.occupied_above {
                    seen[i] = true;
                    stack.push((nx, ny));
                }
            }
        }
        free as f64 / reached as f64
    }
}

/// The 8 neighbour offsets.
pub(crate) const NEIGHBOURS8: [(i64, i64); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

#[cfg(test)]
mod tests {
    use super::*;

    /// A 10 x 10 room (walls on the border) whose interior is free for x < `known_to`.
    fn room(known_to: i64) -> ProbabilityGrid {
        let mut g = ProbabilityGrid::unknown(10, 10, 0.1, (0.0, 0.0)).unwrap();
        for y in 0..10 {
            for x in 0..10 {
                let border = x == 0 || y == 0 || x == 9 || y == 9;
                if border {
                    g.set(x, y, 0.9);
                } else if x < known_to {
                    g.set(x, y, 0.1);
                }
            }
        }
        g
    }

    #[test]
    fn explored_share_counts_known_free_among_the_reachable_cells() {
        let t = CellThresholds::default();
        assert_eq!(room(9).explored_share(&t, (4, 4)), 1.0);
        // Interior 8 x 8: columns 1..=4 known (4 of 8).
        assert!((room(5).explored_share(&t, (2, 2)) - 0.5).abs() < 1e-12);
        // A gap in the wall opens the unknown outside... which is outside the grid here:
        // the share only counts cells of the grid.
        let mut g = room(5);
        g.set(0, 4, 0.1);
        assert!((g.explored_share(&t, (2, 2)) - 33.0 / 65.0).abs() < 1e-12);
        // Outside or in a wall: 0.
        assert_eq!(room(9).explored_share(&t, (0, 0)), 0.0);
        assert_eq!(room(9).explored_share(&t, (20, 3)), 0.0);
    }
}

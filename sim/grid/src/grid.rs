//! A 2D occupancy grid in the map_server / `nav_msgs/OccupancyGrid` layout: row-major,
//! row 0 at the bottom (smallest y), cell (0, 0)'s lower-left corner at `origin`, square
//! cells of `resolution` metres. The world frame is the ROS `map` frame.

use multibot_core::GridGeometry;

/// State of one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Cell {
    /// Traversable.
    Free = 0,
    /// An obstacle: blocks robots and laser beams.
    Occupied = 1,
    /// Not known (map_server "unknown"). The simulator treats it as an obstacle (a
    /// ground-truth world has no unknown space: anything not surveyed is not entered).
    Unknown = 2,
}

impl Cell {
    /// Whether the cell blocks motion and beams.
    #[inline]
    pub fn blocks(self) -> bool {
        self != Cell::Free
    }
}

/// Why a grid cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// Zero width or height, or a cell count that does not match.
    #[error("grid size {width} x {height} does not match {cells} cells (or is empty)")]
    Size {
        width: usize,
        height: usize,
        cells: usize,
    },
    /// Non-positive or non-finite resolution.
    #[error("grid resolution must be a positive number of metres, got {0}")]
    Resolution(f64),
    /// Non-finite origin.
    #[error("grid origin must be finite, got ({0}, {1})")]
    Origin(f64, f64),
}

/// An occupancy grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    geometry: GridGeometry,
    cells: Vec<Cell>,
}

impl Grid {
    /// A grid from row-major cells (row 0 at the bottom).
    pub fn new(
        width: usize,
        height: usize,
        resolution: f64,
        origin: (f64, f64),
        cells: Vec<Cell>,
    ) -> Result<Grid, GridError> {
        if width == 0 || height == 0 || width.checked_mul(height) != Some(cells.len()) {
            return Err(GridError::Size {
                width,
                height,
                cells: cells.len(),
            });
        }
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(GridError::Resolution(resolution));
        }
        if !(origin.0.is_finite() && origin.1.is_finite()) {
            return Err(GridError::Origin(origin.0, origin.1));
        }
        let geometry =
            GridGeometry::new(width, height, resolution, origin).map_err(|_| GridError::Size {
                width,
                height,
                cells: cells.len(),
            })?;
        Ok(Grid { geometry, cells })
    }

    /// An all-free grid.
    pub fn free(
        width: usize,
        height: usize,
        resolution: f64,
        origin: (f64, f64),
    ) -> Result<Grid, GridError> {
        Grid::new(
            width,
            height,
            resolution,
            origin,
            vec![Cell::Free; width.saturating_mul(height)],
        )
    }

    /// Size, resolution and origin, with the cell/world conversions.
    #[inline]
    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }
    /// Cells per row.
    #[inline]
    pub fn width(&self) -> usize {
        self.geometry.width()
    }
    /// Rows.
    #[inline]
    pub fn height(&self) -> usize {
        self.geometry.height()
    }
    /// Cell side (m).
    #[inline]
    pub fn resolution(&self) -> f64 {
        self.geometry.resolution()
    }
    /// World position of cell (0, 0)'s lower-left corner (m).
    #[inline]
    pub fn origin(&self) -> (f64, f64) {
        self.geometry.origin()
    }
    /// All cells, row-major from the bottom row.
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    /// The cell at column `ix`, row `iy`; `None` outside the grid.
    #[inline]
    pub fn get(&self, ix: i64, iy: i64) -> Option<Cell> {
        self.geometry.checked_index(ix, iy).map(|i| self.cells[i])
    }

    /// Sets a cell (ignored outside the grid).
    pub fn set(&mut self, ix: i64, iy: i64, c: Cell) {
        if let Some(i) = self.geometry.checked_index(ix, iy) {
            self.cells[i] = c;
        }
    }

    /// Whether the cell blocks; cells outside the grid block (the world is closed).
    #[inline]
    pub fn blocks(&self, ix: i64, iy: i64) -> bool {
        self.get(ix, iy).is_none_or(Cell::blocks)
    }

    /// The cell containing world point (x, y) (may lie outside the grid).
    #[inline]
    pub fn cell_of(&self, x: f64, y: f64) -> (i64, i64) {
        self.geometry.cell_of(x, y)
    }

    /// World position of a cell's centre.
    #[inline]
    pub fn center_of(&self, ix: i64, iy: i64) -> (f64, f64) {
        self.geometry.center_of(ix, iy)
    }

    /// Whether world point (x, y) is in a blocking cell (or outside the grid).
    pub fn blocks_at(&self, x: f64, y: f64) -> bool {
        let (ix, iy) = self.cell_of(x, y);
        self.blocks(ix, iy)
    }

    /// Whether a disc of `radius` at (x, y) touches any blocking cell (or leaves the grid).
    pub fn disc_collides(&self, x: f64, y: f64, radius: f64) -> bool {
        let r = radius.max(0.0);
        let (x0, y0) = self.cell_of(x - r, y - r);
        let (x1, y1) = self.cell_of(x + r, y + r);
        for iy in y0..=y1 {
            for ix in x0..=x1 {
                if !self.blocks(ix, iy) {
                    continue;
                }
                // Distance from the disc centre to the cell's square.
                let (cx0, cy0) = self.geometry.corner_of(ix, iy);
                let res = self.geometry.resolution();
                let dx = (cx0 - x).max(0.0).max(x - (cx0 + res));
                let dy = (cy0 - y).max(0.0).max(y - (cy0 + res));
                if dx * dx + dy * dy < r * r {
                    return true;
                }
            }
        }
        false
    }

    /// Share of cells that block.
    pub fn blocked_share(&self) -> f64 {
        self.cells.iter().filter(|c| c.blocks()).count() as f64 / self.cells.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn construction_is_checked() {
        assert!(Grid::free(0, 3, 0.05, (0.0, 0.0)).is_err());
        assert!(Grid::new(2, 2, 0.05, (0.0, 0.0), vec![Cell::Free; 3]).is_err());
        assert!(Grid::free(2, 2, -1.0, (0.0, 0.0)).is_err());
        assert!(Grid::free(2, 2, 0.05, (f64::NAN, 0.0)).is_err());
    }

    #[test]
    fn coordinates_follow_map_server() {
        let mut g = Grid::free(10, 5, 0.5, (-1.0, 2.0)).unwrap();
        assert_eq!(g.cell_of(-1.0, 2.0), (0, 0));
        assert_eq!(g.cell_of(-0.01, 2.49), (1, 0));
        assert_eq!(g.cell_of(-1.01, 2.0), (-1, 0));
        assert_eq!(g.center_of(0, 0), (-0.75, 2.25));
        g.set(3, 4, Cell::Occupied);
        assert_eq!(g.get(3, 4), Some(Cell::Occupied));
        assert_eq!(g.cells()[4 * 10 + 3], Cell::Occupied);
        assert!(g.blocks(-1, 0) && g.blocks(10, 0) && !g.blocks(0, 0));
        assert!(g.blocks_at(0.75, 4.25));
    }

    #[test]
    fn disc_collision_touches_cell_squares() {
        let mut g = Grid::free(20, 20, 0.1, (0.0, 0.0)).unwrap();
        g.set(10, 10, Cell::Occupied); // square [1.0, 1.1] x [1.0, 1.1]
        assert!(!g.disc_collides(0.75, 1.05, 0.2)); // 0.25 from the square
        assert!(g.disc_collides(0.85, 1.05, 0.2)); // 0.15 from it
        assert!(!g.disc_collides(0.85, 0.85, 0.2)); // corner distance 0.212
        assert!(g.disc_collides(0.1, 0.5, 0.15)); // leaves the grid
    }
}

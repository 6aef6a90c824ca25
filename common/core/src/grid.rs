//! Grid geometry in the map_server / `nav_msgs/OccupancyGrid` layout: row-major, row 0 at
//! the bottom (smallest y), cell (0, 0)'s lower-left corner at `origin`, square cells of
//! `resolution` metres. The simulator's world, the SLAM map and the explorer's grid all
//! hold one of these, so their cell/world conversions are the same code.

use crate::check::{self, Invalid};

/// Size, resolution and origin of a grid, and its cell/world conversions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridGeometry {
    width: usize,
    height: usize,
    resolution: f64,
    origin: (f64, f64),
}

impl GridGeometry {
    /// A geometry of `width` x `height` cells; errors on an empty grid, a resolution that is
    /// not finite and > 0, or a non-finite origin.
    pub fn new(
        width: usize,
        height: usize,
        resolution: f64,
        origin: (f64, f64),
    ) -> Result<GridGeometry, Invalid> {
        check::require(width > 0 && height > 0, "width", || {
            format!("grid must be non-empty, got {width} x {height}")
        })?;
        check::require(width.checked_mul(height).is_some(), "width", || {
            format!("grid of {width} x {height} cells is too large")
        })?;
        check::positive("resolution", resolution)?;
        check::require(
            origin.0.is_finite() && origin.1.is_finite(),
            "origin",
            || format!("must be finite, got ({}, {})", origin.0, origin.1),
        )?;
        Ok(GridGeometry {
            width,
            height,
            resolution,
            origin,
        })
    }

    /// Cells per row.
    #[inline]
    pub fn width(&self) -> usize {
        self.width
    }
    /// Rows.
    #[inline]
    pub fn height(&self) -> usize {
        self.height
    }
    /// Number of cells.
    #[inline]
    pub fn len(&self) -> usize {
        self.width * self.height
    }
    /// Always false: a geometry has at least one cell.
    #[inline]
    pub fn is_empty(&self) -> bool {
        false
    }
    /// Cell side (m).
    #[inline]
    pub fn resolution(&self) -> f64 {
        self.resolution
    }
    /// World position of cell (0, 0)'s lower-left corner (m).
    #[inline]
    pub fn origin(&self) -> (f64, f64) {
        self.origin
    }
    /// Whether (ix, iy) lies in the grid.
    #[inline]
    pub fn contains(&self, ix: i64, iy: i64) -> bool {
        ix >= 0 && iy >= 0 && ix < self.width as i64 && iy < self.height as i64
    }
    /// Row-major index of an in-grid cell (callers check [`GridGeometry::contains`]).
    #[inline]
    pub fn index(&self, ix: i64, iy: i64) -> usize {
        iy as usize * self.width + ix as usize
    }
    /// Row-major index of (ix, iy); `None` outside the grid.
    #[inline]
    pub fn checked_index(&self, ix: i64, iy: i64) -> Option<usize> {
        self.contains(ix, iy).then(|| self.index(ix, iy))
    }
    /// The cell of a row-major index.
    #[inline]
    pub fn cell(&self, index: usize) -> (i64, i64) {
        ((index % self.width) as i64, (index / self.width) as i64)
    }
    /// The cell containing world point (x, y) (may lie outside the grid).
    #[inline]
    pub fn cell_of(&self, x: f64, y: f64) -> (i64, i64) {
        (
            ((x - self.origin.0) / self.resolution).floor() as i64,
            ((y - self.origin.1) / self.resolution).floor() as i64,
        )
    }
    /// World position of a cell's centre.
    #[inline]
    pub fn center_of(&self, ix: i64, iy: i64) -> (f64, f64) {
        (
            self.origin.0 + (ix as f64 + 0.5) * self.resolution,
            self.origin.1 + (iy as f64 + 0.5) * self.resolution,
        )
    }
    /// World position of a cell's lower-left corner.
    #[inline]
    pub fn corner_of(&self, ix: i64, iy: i64) -> (f64, f64) {
        (
            self.origin.0 + ix as f64 * self.resolution,
            self.origin.1 + iy as f64 * self.resolution,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_and_points_round_trip_and_bad_geometries_are_refused() {
        let g = GridGeometry::new(4, 3, 0.5, (-1.0, 2.0)).unwrap();
        assert_eq!(g.len(), 12);
        assert_eq!(g.cell_of(-1.0, 2.0), (0, 0));
        assert_eq!(g.cell_of(-1.01, 2.0), (-1, 0));
        assert_eq!(g.cell_of(0.74, 3.49), (3, 2));
        assert_eq!(g.center_of(3, 2), (0.75, 3.25));
        assert_eq!(g.corner_of(1, 1), (-0.5, 2.5));
        for i in 0..g.len() {
            let (ix, iy) = g.cell(i);
            assert!(g.contains(ix, iy));
            assert_eq!(g.checked_index(ix, iy), Some(i));
            let (x, y) = g.center_of(ix, iy);
            assert_eq!(g.cell_of(x, y), (ix, iy));
        }
        assert_eq!(g.checked_index(4, 0), None);
        assert_eq!(g.checked_index(0, -1), None);
        assert_eq!(
            GridGeometry::new(0, 3, 0.5, (0.0, 0.0)).unwrap_err().name,
            "width"
        );
        assert_eq!(
            GridGeometry::new(2, 2, 0.0, (0.0, 0.0)).unwrap_err().name,
            "resolution"
        );
        assert_eq!(
            GridGeometry::new(2, 2, 0.1, (f64::NAN, 0.0))
                .unwrap_err()
                .name,
            "origin"
        );
        assert!(GridGeometry::new(usize::MAX, 2, 0.1, (0.0, 0.0)).is_err());
    }
}

//! The sensor model for predicting what a plan will see: a planar laser (270 degrees,
//! `range` metres, `beams` rays) cast through the current map. A ray passes free and
//! unknown cells (hallucinated measurements see as far as the map allows) and stops at the
//! first occupied cell (included) or the grid's edge.
//!
//! Written here rather than taken from multibot-grid's ray caster because it walks the
//! planner's probability grid with a three-state stop rule and reports every cell crossed
//! (multibot-grid's casters return ranges on the ground-truth grid).

use crate::error::{check, positive, Result};
use crate::grid::{CellState, CellThresholds, ProbabilityGrid};

/// The predicted sensor.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorModel {
    /// Maximum range (m); 10 (the spec's laser).
    pub range: f64,
    /// Field of view (rad), centred on the heading; 270 degrees (the spec's laser).
    pub fov: f64,
    /// Rays cast per pose; 121 (every 2.25 degrees: ~1/9 of the real 1080 beams, enough to
    /// rank plans at a fraction of the cost).
    pub beams: usize,
}

impl Default for SensorModel {
    fn default() -> Self {
        SensorModel {
            range: 10.0,
            fov: 270f64.to_radians(),
            beams: 121,
        }
    }
}

impl SensorModel {
    /// Rejects non-positive range or field of view, or fewer than 2 beams.
    pub fn validate(&self) -> Result<()> {
        positive("range", self.range)?;
        check(
            self.fov.is_finite() && self.fov > 0.0 && self.fov <= std::f64::consts::TAU,
            "fov",
            || format!("must be in (0, 2 pi], got {}", self.fov),
        )?;
        check(self.beams >= 2, "beams", || {
            format!("must be at least 2, got {}", self.beams)
        })?;
        Ok(())
    }

    /// Calls `visit(index)` for each cell crossed by the rays from (x, y, heading); a cell may
    /// be visited by several rays.
    pub fn cast(
        &self,
        grid: &ProbabilityGrid,
        t: &CellThresholds,
        pose: (f64, f64, f64),
        mut visit: impl FnMut(usize),
    ) {
        let res = grid.resolution();
        let (ox, oy) = grid.origin();
        // Ray start in cell units.
        let sx = (pose.0 - ox) / res;
        let sy = (pose.1 - oy) / res;
        let max_t = self.range / res;
        for b in 0..self.beams {
            let a = pose.2 - self.fov / 2.0 + self.fov * b as f64 / (self.beams - 1) as f64;
            let (dy, dx) = a.sin_cos();
            for (ix, iy) in multibot_slam::CellWalk::new(sx, sy, dx, dy, max_t) {
                if !grid.contains(ix, iy) {
                    break;
                }
                visit(grid.index(ix, iy));
                if grid.state(ix, iy, t) == CellState::Occupied {
                    break;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_stop_at_walls_and_range() {
        // 40 x 40 free grid at 0.1 m with a wall column at ix = 30.
        let mut g = ProbabilityGrid::new(40, 40, 0.1, (0.0, 0.0), vec![0.1; 1600]).unwrap();
        for iy in 0..40 {
            g.set(30, iy, 0.9);
        }
        let t = CellThresholds::default();
        let s = SensorModel {
            range: 2.0,
            fov: 0.01,
            beams: 2,
        };
        let mut seen = vec![];
        s.cast(&g, &t, (1.05, 2.05, 0.0), |i| seen.push(g.cell(i)));
        // Straight along +x from cell 10: cells 10..=30 at most range 2 m = 20 cells.
        let max_x = seen.iter().map(|c| c.0).max().unwrap();
        assert!((29..=31).contains(&max_x), "{max_x}");
        let s = SensorModel { range: 5.0, ..s };
        let mut seen = vec![];
        s.cast(&g, &t, (1.05, 2.05, 0.0), |i| seen.push(g.cell(i)));
        assert_eq!(
            seen.iter().map(|c| c.0).max().unwrap(),
            30,
            "stops at the wall"
        );
        // Backwards (heading pi) reaches the grid edge at ix = 0.
        let mut seen = vec![];
        s.cast(&g, &t, (1.05, 2.05, std::f64::consts::PI), |i| {
            seen.push(g.cell(i))
        });
        assert_eq!(seen.iter().map(|c| c.0).min().unwrap(), 0);
    }

    #[test]
    fn field_of_view_excludes_the_back() {
        let g = ProbabilityGrid::new(41, 41, 0.1, (0.0, 0.0), vec![0.1; 41 * 41]).unwrap();
        let t = CellThresholds::default();
        let s = SensorModel {
            range: 1.5,
            ..Default::default()
        };
        let mut behind = 0;
        let mut total = 0;
        s.cast(&g, &t, (2.05, 2.05, 0.0), |i| {
            let (x, y) = g.cell(i);
            total += 1;
            // Directly behind, within the blind 90 degree cone (beyond the start cell).
            if x < 20 - 2 && (y - 20).abs() < (20 - x) / 2 {
                behind += 1;
            }
        });
        assert!(total > 100);
        assert_eq!(behind, 0);
    }
}

//! The cells a ray crosses, in order (Amanatides-Woo traversal), for the occupancy update
//! here and the exploration planner's sensor model.

/// Iterator over the cells `(ix, iy)` crossed by the ray from `(fx, fy)` (cell units) along
/// `(dx, dy)` (a unit vector): first the start cell, then one cell per grid-line crossing
/// at a distance `t <= limit` (cells along the ray); it ends at the first crossing beyond.
#[derive(Debug, Clone)]
pub struct CellWalk {
    ix: i64,
    iy: i64,
    step_x: i64,
    step_y: i64,
    t_dx: f64,
    t_dy: f64,
    t_x: f64,
    t_y: f64,
    limit: f64,
    started: bool,
    done: bool,
}

impl CellWalk {
    /// The walk from `(fx, fy)` (cell units) along `(dx, dy)`, up to `limit` cells.
    pub fn new(fx: f64, fy: f64, dx: f64, dy: f64, limit: f64) -> CellWalk {
        let (ix, iy) = (fx.floor() as i64, fy.floor() as i64);
        let inv = |d: f64| {
            if d != 0.0 {
                (1.0 / d).abs()
            } else {
                f64::INFINITY
            }
        };
        let (t_dx, t_dy) = (inv(dx), inv(dy));
        let first = |d: f64, f: f64, i: i64, t_d: f64| {
            if d > 0.0 {
                (i as f64 + 1.0 - f) * t_d
            } else if d < 0.0 {
                (f - i as f64) * t_d
            } else {
                f64::INFINITY
            }
        };
        CellWalk {
            ix,
            iy,
            step_x: if dx > 0.0 { 1 } else { -1 },
            step_y: if dy > 0.0 { 1 } else { -1 },
            t_dx,
            t_dy,
            t_x: first(dx, fx, ix, t_dx),
            t_y: first(dy, fy, iy, t_dy),
            limit,
            started: false,
            done: false,
        }
    }
}

impl Iterator for CellWalk {
    type Item = (i64, i64);

    fn next(&mut self) -> Option<(i64, i64)> {
        if self.done {
            return None;
        }
        if !self.started {
            self.started = true;
            return Some((self.ix, self.iy));
        }
        if self.t_x < self.t_y {
            if self.t_x > self.limit {
                self.done = true;
                return None;
            }
            self.t_x += self.t_dx;
            self.ix += self.step_x;
        } else {
            if self.t_y > self.limit {
                self.done = true;
                return None;
            }
            self.t_y += self.t_dy;
            self.iy += self.step_y;
        }
        Some((self.ix, self.iy))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walks_along_axes_and_diagonals() {
        let cells: Vec<_> = CellWalk::new(0.5, 0.5, 1.0, 0.0, 3.0).collect();
        // Crossings at t = 0.5, 1.5, 2.5 are taken; the one at 3.5 > limit is not.
        assert_eq!(cells, vec![(0, 0), (1, 0), (2, 0), (3, 0)]);
        let d = std::f64::consts::FRAC_1_SQRT_2;
        let cells: Vec<_> = CellWalk::new(0.5, 0.2, -d, d, 1.2).collect();
        assert_eq!(cells, vec![(0, 0), (-1, 0), (-1, 1)]);
        // Consecutive cells are 4-neighbours.
        let cells: Vec<_> = CellWalk::new(3.3, 7.9, 0.6f64.cos(), 0.6f64.sin(), 20.0).collect();
        for w in cells.windows(2) {
            assert_eq!((w[1].0 - w[0].0).abs() + (w[1].1 - w[0].1).abs(), 1);
        }
    }
}

//! A rolling local costmap around the robot (Nav2's local costmap, smaller): a square
//! window, world-aligned, that follows the robot in whole cells. Three sources:
//!
//! * the **obstacle layer**, from the robot's own laser: each beam clears the cells it
//!   crosses (up to `raytrace_max_range`) and marks its end cell occupied when it returned
//!   within `obstacle_max_range`. Marks persist (the laser sees 270 degrees; what went out
//!   of view stays) until a later beam crosses them: moving obstacles leave no ghosts;
//! * the **static layer**, the global (team) map's occupied cells, used only where the
//!   laser has not seen the cell (the laser is newer than any map);
//! * the **teammate layer**: discs at the teammates' current poses (radius plus margin),
//!   replaced on every update (never persisted).
//!
//! After an update, [`LocalCostmap::clearance`] is the exact Euclidean distance (m) from a
//! point to the nearest occupied cell's centre (Felzenszwalb-Huttenlocher distance
//! transform), which the planner and the recoveries read as their obstacle cost.

use serde::{Deserialize, Serialize};

use crate::error::{invalid, positive, ControlError};

/// Local costmap parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LocalCostmapConfig {
    /// Side of the square window (m); 4.0 (Nav2: 3 m; ours holds a 2 s horizon at 0.4
    /// m/s plus the robot radius on every side with room to spare).
    pub size: f64,
    /// Cell side (m); 0.05 (Nav2's).
    pub resolution: f64,
    /// Beams that end within this range mark their end cell (m); 2.5 (Nav2's).
    pub obstacle_max_range: f64,
    /// Beams clear the cells they cross up to this range (m); 3.0 (Nav2's).
    pub raytrace_max_range: f64,
    /// Teammate discs: their radius plus this margin (m); 0.05.
    pub teammate_margin: f64,
}

impl Default for LocalCostmapConfig {
    fn default() -> Self {
        LocalCostmapConfig {
            size: 4.0,
            resolution: 0.05,
            obstacle_max_range: 2.5,
            raytrace_max_range: 3.0,
            teammate_margin: 0.05,
        }
    }
}

impl LocalCostmapConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("size", self.size)?;
        positive("resolution", self.resolution)?;
        positive("obstacle_max_range", self.obstacle_max_range)?;
        positive("raytrace_max_range", self.raytrace_max_range)?;
        crate::error::non_negative("teammate_margin", self.teammate_margin)?;
        if self.size / self.resolution < 8.0 || self.size / self.resolution > 2000.0 {
            return Err(invalid(
                "size",
                format!(
                    "must hold 8 to 2000 cells of `resolution` per side, got {:.0}",
                    self.size / self.resolution
                ),
            ));
        }
        Ok(())
    }
}

/// A global occupancy map as the static layer sees it: row-major, `true` = occupied.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StaticMap {
    /// Cells per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Cell side (m).
    pub resolution: f64,
    /// World position of cell (0, 0)'s lower-left corner (m).
    pub origin: (f64, f64),
    /// `width * height` cells, row-major from the origin: occupied or not.
    pub occupied: Vec<bool>,
}

impl StaticMap {
    /// Checks sizes and values.
    pub fn validate(&self) -> Result<(), ControlError> {
        if self.width == 0 || self.height == 0 || self.occupied.len() != self.width * self.height {
            return Err(invalid(
                "map",
                format!(
                    "{} x {} cells but {} values",
                    self.width,
                    self.height,
                    self.occupied.len()
                ),
            ));
        }
        positive("map.resolution", self.resolution)?;
        if !(self.origin.0.is_finite() && self.origin.1.is_finite()) {
            return Err(invalid("map.origin", "must be finite"));
        }
        Ok(())
    }

    /// Whether the cell holding world point `(x, y)` is occupied (`false` outside).
    pub fn occupied_at(&self, x: f64, y: f64) -> bool {
        let i = ((x - self.origin.0) / self.resolution).floor();
        let j = ((y - self.origin.1) / self.resolution).floor();
        if i < 0.0 || j < 0.0 || i >= self.width as f64 || j >= self.height as f64 {
            return false;
        }
        self.occupied[j as usize * self.width + i as usize]
    }
}

/// Obstacle-layer cell states.
const UNKNOWN: i8 = -1;
const FREE: i8 = 0;
const OCCUPIED: i8 = 1;

/// One laser scan in the map frame: the sensor's origin and heading, the beams' angles.
#[derive(Debug, Clone, Copy)]
pub struct ScanPose {
    /// Sensor position (m, map frame).
    pub x: f64,
    /// Sensor position (m, map frame).
    pub y: f64,
    /// Sensor heading (rad, map frame).
    pub yaw: f64,
}

/// The rolling local costmap (see the module docs).
#[derive(Debug, Clone)]
pub struct LocalCostmap {
    cfg: LocalCostmapConfig,
    /// Cells per side.
    n: usize,
    /// World cell index of the window's cell (0, 0).
    origin: (i64, i64),
    laser: Vec<i8>,
    /// Combined occupancy (laser, static where the laser has not seen, teammates).
    occupied: Vec<bool>,
    /// Distance (m) from each cell centre to the nearest occupied cell centre.
    dist: Vec<f64>,
    any_obstacle: bool,
}

impl LocalCostmap {
    /// An empty window centred at the world origin.
    pub fn new(cfg: LocalCostmapConfig) -> Result<LocalCostmap, ControlError> {
        cfg.validate()?;
        let n = (cfg.size / cfg.resolution).round() as usize;
        Ok(LocalCostmap {
            n,
            origin: (-(n as i64) / 2, -(n as i64) / 2),
            laser: vec![UNKNOWN; n * n],
            occupied: vec![false; n * n],
            dist: vec![f64::INFINITY; n * n],
            any_obstacle: false,
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &LocalCostmapConfig {
        &self.cfg
    }

    /// Cells per side.
    pub fn cells(&self) -> usize {
        self.n
    }

    /// Forgets every laser observation (e.g. after a pose jump).
    pub fn clear(&mut self) {
        self.laser.fill(UNKNOWN);
        self.occupied.fill(false);
        self.dist.fill(f64::INFINITY);
        self.any_obstacle = false;
    }

    fn world_cell(&self, x: f64, y: f64) -> (i64, i64) {
        let r = self.cfg.resolution;
        ((x / r).floor() as i64, (y / r).floor() as i64)
    }

    fn local(&self, c: (i64, i64)) -> Option<usize> {
        let (i, j) = (c.0 - self.origin.0, c.1 - self.origin.1);
        let n = self.n as i64;
        (i >= 0 && j >= 0 && i < n && j < n).then(|| (j * n + i) as usize)
    }

    /// World position of the centre of the window's cell index `k`.
    fn centre(&self, k: usize) -> (f64, f64) {
        let r = self.cfg.resolution;
        let (i, j) = ((k % self.n) as i64, (k / self.n) as i64);
        (
            (self.origin.0 + i) as f64 * r + r / 2.0,
            (self.origin.1 + j) as f64 * r + r / 2.0,
        )
    }

    /// Moves the window so that `(x, y)` (m) is at its centre; the laser layer keeps what
    /// stays inside, cells that enter are unknown.
    pub fn recentre(&mut self, x: f64, y: f64) {
        if !(x.is_finite() && y.is_finite()) {
            return;
        }
        let c = self.world_cell(x, y);
        let half = self.n as i64 / 2;
        let new_origin = (c.0 - half, c.1 - half);
        if new_origin == self.origin {
            return;
        }
        let (dx, dy) = (new_origin.0 - self.origin.0, new_origin.1 - self.origin.1);
        let n = self.n as i64;
        let mut next = vec![UNKNOWN; self.n * self.n];
        if dx.abs() < n && dy.abs() < n {
            for j in 0..n {
                let oj = j + dy;
                if !(0..n).contains(&oj) {
                    continue;
                }
                for i in 0..n {
                    let oi = i + dx;
                    if (0..n).contains(&oi) {
                        next[(j * n + i) as usize] = self.laser[(oj * n + oi) as usize];
                    }
                }
            }
        }
        self.laser = next;
        self.origin = new_origin;
    }

    /// Integrates one scan: `ranges[k]` at angle `angle_min + k * angle_increment` in the
    /// sensor frame at `pose`. Non-finite or out-of-`[range_min, range_max]` returns clear
    /// up to the raytrace range (no return: nothing there) or are skipped (NaN, below the
    /// minimum). Returns the number of beams used.
    pub fn add_scan(
        &mut self,
        pose: ScanPose,
        angle_min: f64,
        angle_increment: f64,
        ranges: &[f32],
        range_min: f64,
        range_max: f64,
    ) -> usize {
        if !(pose.x.is_finite()
            && pose.y.is_finite()
            && pose.yaw.is_finite()
            && angle_min.is_finite()
            && angle_increment.is_finite())
        {
            return 0;
        }
        let mut used = 0;
        for (k, &r) in ranges.iter().enumerate() {
            let r = r as f64;
            let hit = r.is_finite() && r >= range_min && r <= range_max;
            let no_return = r.is_infinite() && r > 0.0 || (r.is_finite() && r > range_max);
            if !hit && !no_return {
                continue;
            }
            used += 1;
            let a = pose.yaw + angle_min + k as f64 * angle_increment;
            let (s, c) = a.sin_cos();
            let clear_to = if hit {
                r.min(self.cfg.raytrace_max_range)
            } else {
                self.cfg.raytrace_max_range
            };
            self.trace((pose.x, pose.y), (c, s), clear_to, hit && r <= clear_to);
            if hit && r <= self.cfg.obstacle_max_range {
                let end = self.world_cell(pose.x + r * c, pose.y + r * s);
                if let Some(idx) = self.local(end) {
                    self.laser[idx] = OCCUPIED;
                }
            }
        }
        used
    }

    /// Clears the cells from `from` along unit `dir` for `len` m (the end cell too unless
    /// `stop_before_end`: the beam's own hit cell is marked, not cleared).
    fn trace(&mut self, from: (f64, f64), dir: (f64, f64), len: f64, stop_before_end: bool) {
        let r = self.cfg.resolution;
        let (mut cx, mut cy) = self.world_cell(from.0, from.1);
        let end = self.world_cell(from.0 + dir.0 * len, from.1 + dir.1 * len);
        let step_x: i64 = if dir.0 > 0.0 { 1 } else { -1 };
        let step_y: i64 = if dir.1 > 0.0 { 1 } else { -1 };
        let next_boundary = |c: i64, step: i64| (c + i64::from(step > 0)) as f64 * r;
        let mut t_max_x = if dir.0 != 0.0 {
            (next_boundary(cx, step_x) - from.0) / dir.0
        } else {
            f64::INFINITY
        };
        let mut t_max_y = if dir.1 != 0.0 {
            (next_boundary(cy, step_y) - from.1) / dir.1
        } else {
            f64::INFINITY
        };
        let dt_x = if dir.0 != 0.0 {
            r / dir.0.abs()
        } else {
            f64::INFINITY
        };
        let dt_y = if dir.1 != 0.0 {
            r / dir.1.abs()
        } else {
            f64::INFINITY
        };
        let max_steps = 4 * self.n;
        for _ in 0..max_steps {
            let at_end = (cx, cy) == end;
            if at_end && stop_before_end {
                break;
            }
            match self.local((cx, cy)) {
                Some(idx) => self.laser[idx] = FREE,
                None => break,
            }
            if at_end {
                break;
            }
            let t = t_max_x.min(t_max_y);
            if t > len {
                break;
            }
            if t_max_x < t_max_y {
                cx += step_x;
                t_max_x += dt_x;
            } else {
                cy += step_y;
                t_max_y += dt_y;
            }
        }
    }

    /// Combines the layers (static map where the laser has not seen; teammate discs
    /// `(x, y, radius)`, the margin added) and recomputes the distance field. The robot's
    /// own `footprint` `(x, y, radius)`, if given, is cleared in every layer (Nav2's
    /// footprint clearing): the laser never sees under the robot, and a teammate's map
    /// holds the robot's own body wherever it stood in that teammate's view.
    pub fn update(
        &mut self,
        map: Option<&StaticMap>,
        teammates: &[(f64, f64, f64)],
        footprint: Option<(f64, f64, f64)>,
    ) {
        let n = self.n;
        if let Some((fx, fy, fr)) = footprint {
            if fx.is_finite() && fy.is_finite() && fr.is_finite() && fr > 0.0 {
                for k in self.disc_cells(fx, fy, fr) {
                    self.laser[k] = FREE;
                }
            }
        }
        for k in 0..n * n {
            let occ = match self.laser[k] {
                OCCUPIED => true,
                FREE => false,
                _ => match map {
                    Some(m) => {
                        let (x, y) = self.centre(k);
                        m.occupied_at(x, y)
                    }
                    None => false,
                },
            };
            self.occupied[k] = occ;
        }
        for &(tx, ty, tr) in teammates {
            if !(tx.is_finite() && ty.is_finite() && tr.is_finite() && tr >= 0.0) {
                continue;
            }
            for k in self.disc_cells(tx, ty, tr + self.cfg.teammate_margin) {
                self.occupied[k] = true;
            }
        }
        self.any_obstacle = self.occupied.iter().any(|&o| o);
        self.distance_transform();
    }

    /// Window cells whose centre lies within `rad` of `(x, y)`.
    fn disc_cells(&self, x: f64, y: f64, rad: f64) -> Vec<usize> {
        let r = self.cfg.resolution;
        let (ci, cj) = self.world_cell(x, y);
        let span = (rad / r).ceil() as i64 + 1;
        let mut out = vec![];
        for dj in -span..=span {
            for di in -span..=span {
                if let Some(k) = self.local((ci + di, cj + dj)) {
                    let (cx, cy) = self.centre(k);
                    if (cx - x).hypot(cy - y) <= rad {
                        out.push(k);
                    }
                }
            }
        }
        out
    }

    /// Exact squared-Euclidean distance transform ([`squared_distance_transform`]), stored
    /// in metres.
    fn distance_transform(&mut self) {
        if !self.any_obstacle {
            self.dist.fill(f64::INFINITY);
            return;
        }
        let g = squared_distance_transform(&self.occupied, self.n, self.n);
        let r = self.cfg.resolution;
        for (d, g) in self.dist.iter_mut().zip(&g) {
            *d = g.sqrt() * r;
        }
    }

    /// Distance (m) from world point `(x, y)` to the nearest occupied cell's centre, at the
    /// resolution of the window (the value of the cell holding the point); infinite when
    /// the window holds no obstacle; outside the window, the distance to the window's edge
    /// plus the edge cell's value (a lower bound is not needed there: trajectories stay
    /// inside).
    pub fn clearance(&self, x: f64, y: f64) -> f64 {
        if !(x.is_finite() && y.is_finite()) {
            return 0.0;
        }
        let c = self.world_cell(x, y);
        match self.local(c) {
            Some(k) => self.dist[k],
            None => {
                let n = self.n as i64;
                let ci = (c.0 - self.origin.0).clamp(0, n - 1);
                let cj = (c.1 - self.origin.1).clamp(0, n - 1);
                let k = (cj * n + ci) as usize;
                let (ex, ey) = self.centre(k);
                self.dist[k] - (x - ex).hypot(y - ey)
            }
        }
    }

    /// Whether the cell holding `(x, y)` is occupied (any layer); `false` outside.
    pub fn occupied(&self, x: f64, y: f64) -> bool {
        self.local(self.world_cell(x, y))
            .is_some_and(|k| self.occupied[k])
    }

    /// Whether the laser layer holds `(x, y)` as occupied / free / unknown (`None`
    /// outside the window): `Some(Some(true))` occupied, `Some(Some(false))` free,
    /// `Some(None)` never seen.
    pub fn laser_state(&self, x: f64, y: f64) -> Option<Option<bool>> {
        let k = self.local(self.world_cell(x, y))?;
        Some(match self.laser[k] {
            OCCUPIED => Some(true),
            FREE => Some(false),
            _ => None,
        })
    }

    /// Occupied cells of the combined map, as world cell centres (for visualisation).
    pub fn occupied_cells(&self) -> Vec<(f64, f64)> {
        (0..self.n * self.n)
            .filter(|&k| self.occupied[k])
            .map(|k| self.centre(k))
            .collect()
    }

    /// World position of the window's lower-left corner (m).
    pub fn window_origin(&self) -> (f64, f64) {
        let r = self.cfg.resolution;
        (self.origin.0 as f64 * r, self.origin.1 as f64 * r)
    }

    /// The combined occupancy, row-major from [`LocalCostmap::window_origin`].
    pub fn occupancy(&self) -> &[bool] {
        &self.occupied
    }
}

/// The squared distance (in cells) from every cell centre of a `width` x `height` grid
/// (row-major) to the nearest `occupied` cell centre, exactly
/// ([`multibot_grid::squared_edt`], Felzenszwalb and Huttenlocher 2012); [`NO_OBSTACLE`]
/// where there is none.
pub(crate) fn squared_distance_transform(
    occupied: &[bool],
    width: usize,
    height: usize,
) -> Vec<f64> {
    let mut g = multibot_grid::squared_edt(occupied, width, height);
    for d in &mut g {
        *d = d.min(NO_OBSTACLE);
    }
    g
}

/// [`squared_distance_transform`]'s "no obstacle" value: finite, so that callers can add
/// and compare it.
pub(crate) const NO_OBSTACLE: f64 = 1e20;

#[cfg(test)]
mod tests {
    use super::*;

    fn cm() -> LocalCostmap {
        LocalCostmap::new(LocalCostmapConfig::default()).unwrap()
    }

    /// One beam from the origin along +x reading `r` (m).
    fn beam(c: &mut LocalCostmap, r: f32) {
        c.add_scan(
            ScanPose {
                x: 0.0,
                y: 0.0,
                yaw: 0.0,
            },
            0.0,
            0.0,
            &[r],
            0.05,
            10.0,
        );
    }

    /// A free 5 m x 5 m static map centred on the origin.
    fn free_map() -> StaticMap {
        StaticMap {
            width: 100,
            height: 100,
            resolution: 0.05,
            origin: (-2.5, -2.5),
            occupied: vec![false; 10000],
        }
    }

    #[test]
    fn a_beam_marks_its_end_and_clears_its_way() {
        let mut c = cm();
        c.recentre(0.0, 0.0);
        // One beam along +x hitting at 1.0 m.
        beam(&mut c, 1.0);
        c.update(None, &[], None);
        assert!(c.occupied(1.01, 0.01));
        assert_eq!(c.laser_state(0.5, 0.01), Some(Some(false)));
        assert_eq!(c.laser_state(0.5, 0.5), Some(None), "off the beam: unknown");
        // Known answer: the clearance at the sensor is the distance to the hit cell's centre.
        let d = c.clearance(0.025, 0.025);
        assert!((d - 1.0).abs() < 1e-9, "{d}");
        assert!((c.clearance(1.025, 0.525) - 0.5).abs() < 1e-9);
        // A later beam through the cell clears it (a moving obstacle leaves no ghost).
        beam(&mut c, 1.83);
        c.update(None, &[], None);
        assert!(!c.occupied(1.01, 0.01));
        assert!(c.occupied(1.81, 0.01));
        // No return: clears to the raytrace range, marks nothing.
        beam(&mut c, f32::INFINITY);
        c.update(None, &[], None);
        assert!(!c.occupied(1.81, 0.01));
        assert!(c.clearance(0.0, 0.0).is_infinite());
    }

    #[test]
    fn far_returns_clear_but_do_not_mark_and_nan_is_skipped() {
        let mut c = cm();
        // 2.8 m: beyond obstacle_max_range (2.5), within the window? The window is 4 m
        // (+-2 m): the end is outside, cleared up to the edge, nothing marked.
        let used = c.add_scan(
            ScanPose {
                x: 0.0,
                y: 0.0,
                yaw: 0.0,
            },
            0.0,
            0.1,
            &[2.8, f32::NAN, 0.01],
            0.05,
            10.0,
        );
        assert_eq!(used, 1, "NaN and below-minimum returns are skipped");
        c.update(None, &[], None);
        assert!(c.occupancy().iter().all(|&o| !o));
        assert_eq!(c.laser_state(1.9, 0.01), Some(Some(false)));
    }

    #[test]
    fn the_window_rolls_with_the_robot_and_keeps_world_fixed_marks() {
        let mut c = cm();
        beam(&mut c, 1.5);
        c.recentre(1.0, 0.0);
        c.update(None, &[], None);
        assert!(
            c.occupied(1.51, 0.01),
            "the mark stays at its world position"
        );
        assert_eq!(
            c.laser_state(2.9, 0.01),
            Some(None),
            "entered cells are unknown"
        );
        c.recentre(10.0, 0.0);
        c.update(None, &[], None);
        assert!(!c.occupied(1.51, 0.01));
        assert!(c.occupancy().iter().all(|&o| !o));
    }

    #[test]
    fn static_map_fills_only_what_the_laser_has_not_seen_and_teammates_are_discs() {
        let mut c = cm();
        let mut m = free_map();
        // Map wall at x in [1.0, 1.05), all y.
        for j in 0..100 {
            m.occupied[j * 100 + 70] = true;
        }
        m.validate().unwrap();
        c.update(Some(&m), &[], None);
        assert!(c.occupied(1.01, 0.51));
        // The laser saw free space through the wall at y ~ 0: it wins there.
        beam(&mut c, f32::INFINITY);
        c.update(Some(&m), &[], None);
        assert!(!c.occupied(1.01, 0.01));
        assert!(c.occupied(1.01, 0.51));
        // A teammate disc of 0.18 m + 0.05 m margin at (-1, -1).
        c.update(None, &[(-1.0, -1.0, 0.18)], None);
        assert!(c.occupied(-1.0, -1.0));
        assert!(c.occupied(-1.2, -1.0));
        assert!(!c.occupied(-1.3, -1.0));
        // Clearance from the disc's centre region: about the distance minus the radius.
        let d = c.clearance(0.0, -1.0);
        assert!((d - 0.775).abs() < 0.06, "{d}");
        // Non-finite teammates are ignored.
        c.update(None, &[(f64::NAN, 0.0, 0.18)], None);
        assert!(c.occupancy().iter().all(|&o| !o));
        assert!(StaticMap {
            occupied: vec![],
            ..m.clone()
        }
        .validate()
        .is_err());
    }

    #[test]
    fn the_robots_own_footprint_is_cleared_in_every_layer() {
        let mut c = cm();
        // A teammate's map holds this robot's body at (0, 0) (a ghost under the robot).
        let mut m = free_map();
        for j in 47..53 {
            for i in 47..53 {
                m.occupied[j * 100 + i] = true;
            }
        }
        c.update(Some(&m), &[], None);
        assert!(c.occupied(0.01, 0.01));
        c.update(Some(&m), &[], Some((0.0, 0.0, 0.2)));
        assert!(!c.occupied(0.01, 0.01));
        assert!(
            c.occupancy().iter().all(|&o| !o),
            "the whole ghost was under the footprint"
        );
        // Once cleared it stays free while in the window (the laser layer knows it now).
        c.update(Some(&m), &[], None);
        assert!(!c.occupied(0.01, 0.01));
    }

    #[test]
    fn distance_transform_is_exact_against_brute_force() {
        let mut c = LocalCostmap::new(LocalCostmapConfig {
            size: 1.0,
            ..Default::default()
        })
        .unwrap();
        let n = c.cells();
        // Pseudo-random obstacles, fixed pattern.
        let mut s = 12345u64;
        let mut occ = vec![false; n * n];
        for o in occ.iter_mut() {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *o = (s >> 60) == 0;
        }
        c.occupied.copy_from_slice(&occ);
        c.any_obstacle = occ.iter().any(|&o| o);
        c.distance_transform();
        for k in 0..n * n {
            let (x, y) = ((k % n) as f64, (k / n) as f64);
            let best = (0..n * n)
                .filter(|&q| occ[q])
                .map(|q| ((q % n) as f64 - x).hypot((q / n) as f64 - y))
                .fold(f64::INFINITY, f64::min);
            assert!((c.dist[k] - best * 0.05).abs() < 1e-9, "cell {k}");
        }
        assert!(LocalCostmapConfig {
            size: 0.1,
            ..Default::default()
        }
        .validate()
        .is_err());
    }
}

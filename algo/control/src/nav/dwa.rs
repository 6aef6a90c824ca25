//! The local planner: a dynamic-window sampler (DWB's scheme) over (v, w) commands.
//!
//! Each update samples forward speeds and yaw rates reachable from the previous command
//! within the acceleration limits over `window` seconds (and within the speed and turn
//! limits), rolls each out as a constant arc for `horizon` seconds at `step`, drops the
//! arcs that come closer than `robot_radius + min_clearance` to an obstacle of the local
//! costmap, and scores the rest with DWB's critics (lower is better):
//!
//! * `goal`: the navigation-function distance from the arc's end to the carrot (the point
//!   `lookahead` ahead on the global path): Dijkstra over the local costmap from the
//!   carrot, through cells that keep the hard clearance, so that an obstacle between the
//!   robot and the carrot is driven round instead of stopped at (Brock and Khatib's global
//!   dynamic window); when the carrot is the plan's end, the closest the arc gets to it;
//! * `path`: distance from the arc's end to the global path;
//! * `heading`: the angle between the end heading and the navigation function's descent
//!   there (the bearing to the carrot where the field does not reach);
//! * `obstacle`: `(inflation - clearance) / inflation` summed over the arc's points that
//!   are within `inflation` of an obstacle (a soft band outside the hard limit);
//! * `speed`: `(max_speed - v) / max_speed` (prefer progress).
//!
//! The path critic switches itself off when the path ahead is blocked (as MPPI's path
//! alignment does above its occupancy ratio), so the robot may leave the path to get round
//! an obstacle. Turning in place (`v = 0`) is always among the samples.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use serde::{Deserialize, Serialize};

use super::costmap::LocalCostmap;
use crate::error::{invalid, non_negative, positive, ControlError};
use crate::types::{wrap_angle, Pose2};

/// Local planner parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LocalPlannerConfig {
    /// Robot radius (m); 0.18 (the simulator's robots). Not a parameter of its own: the
    /// navigator sets it from [`super::NavigatorConfig::robot_radius`].
    #[serde(skip)]
    pub robot_radius: f64,
    /// Hard clearance beyond the radius (m), to obstacle cell centres: arcs closer are
    /// never taken; 0.06 (more than the safety layer's stop margin plus half a cell).
    pub min_clearance: f64,
    /// Soft band beyond the radius where the obstacle critic costs (m); 0.25.
    pub inflation: f64,
    /// Speed limits (m/s): forward 0.4 (the follower's cruise), and the slowest forward
    /// sample other than 0, 0.05.
    pub max_speed: f64,
    /// Slowest non-zero forward sample (m/s).
    pub min_speed: f64,
    /// Yaw-rate limit (rad/s); 1.5.
    pub max_yaw_rate: f64,
    /// Acceleration limits (m/s^2, rad/s^2); 0.8 and 3.0 (the torque loops reach them).
    pub max_accel: f64,
    /// Yaw acceleration limit (rad/s^2).
    pub max_yaw_accel: f64,
    /// Beyond this angle between the heading and the way to the carrot, turn in place
    /// (rad); 1.2 (the follower's).
    pub rotate_in_place_angle: f64,
    /// The dynamic window: what the limits allow within this time (s); 0.4.
    pub window: f64,
    /// Rollout horizon (s); 2.0 (0.8 m at cruise: well inside half the 4 m window).
    pub horizon: f64,
    /// Rollout step (s); 0.1.
    pub step: f64,
    /// Samples of v and of w (>= 2 each); 7 and 15.
    pub v_samples: usize,
    /// Samples of w.
    pub w_samples: usize,
    /// Critic weights.
    pub goal_weight: f64,
    /// Path-distance critic weight.
    pub path_weight: f64,
    /// Heading critic weight.
    pub heading_weight: f64,
    /// Obstacle critic weight.
    pub obstacle_weight: f64,
    /// Speed critic weight.
    pub speed_weight: f64,
}

impl Default for LocalPlannerConfig {
    fn default() -> Self {
        LocalPlannerConfig {
            robot_radius: 0.18,
            min_clearance: 0.06,
            inflation: 0.25,
            max_speed: 0.4,
            min_speed: 0.05,
            max_yaw_rate: 1.5,
            max_accel: 0.8,
            max_yaw_accel: 3.0,
            rotate_in_place_angle: 1.2,
            window: 0.4,
            horizon: 2.0,
            step: 0.1,
            v_samples: 7,
            w_samples: 15,
            goal_weight: 2.0,
            path_weight: 1.0,
            heading_weight: 0.2,
            obstacle_weight: 0.3,
            speed_weight: 0.5,
        }
    }
}

impl LocalPlannerConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("robot_radius", self.robot_radius)?;
        non_negative("min_clearance", self.min_clearance)?;
        positive("inflation", self.inflation)?;
        positive("max_speed", self.max_speed)?;
        non_negative("min_speed", self.min_speed)?;
        if self.min_speed > self.max_speed {
            return Err(invalid("min_speed", "must be <= max_speed"));
        }
        positive("max_yaw_rate", self.max_yaw_rate)?;
        positive("max_accel", self.max_accel)?;
        positive("max_yaw_accel", self.max_yaw_accel)?;
        positive("rotate_in_place_angle", self.rotate_in_place_angle)?;
        positive("window", self.window)?;
        positive("horizon", self.horizon)?;
        positive("step", self.step)?;
        if self.step > self.horizon {
            return Err(invalid("step", "must be <= horizon"));
        }
        if !(2..=101).contains(&self.v_samples) {
            return Err(invalid("v_samples", "must be in [2, 101]"));
        }
        if !(2..=201).contains(&self.w_samples) {
            return Err(invalid("w_samples", "must be in [2, 201]"));
        }
        for (n, w) in [
            ("goal_weight", self.goal_weight),
            ("path_weight", self.path_weight),
            ("heading_weight", self.heading_weight),
            ("obstacle_weight", self.obstacle_weight),
            ("speed_weight", self.speed_weight),
        ] {
            non_negative(n, w)?;
        }
        Ok(())
    }
}

/// A scored rollout.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Forward speed (m/s).
    pub v: f64,
    /// Yaw rate (rad/s).
    pub w: f64,
    /// The arc's poses, one per step (map frame).
    pub poses: Vec<Pose2>,
    /// Total cost (lower is better).
    pub cost: f64,
    /// Smallest clearance along the arc (m, to obstacle cell centres).
    pub clearance: f64,
}

/// What the planner concluded.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanOutcome {
    /// The best admissible arc.
    Drive(Trajectory),
    /// Every sampled arc (turning in place included) comes too close: stop.
    Blocked,
}

/// Rolls `(v, w)` out from `pose` for `horizon` s at `step` (exact arcs).
pub fn rollout(pose: Pose2, v: f64, w: f64, horizon: f64, step: f64) -> Vec<Pose2> {
    let n = (horizon / step).round().max(1.0) as usize;
    (1..=n)
        .map(|k| {
            let t = k as f64 * step;
            let th = pose.theta + w * t;
            let (x, y) = if w.abs() < 1e-9 {
                (
                    pose.x + v * t * pose.theta.cos(),
                    pose.y + v * t * pose.theta.sin(),
                )
            } else {
                (
                    pose.x + v / w * (th.sin() - pose.theta.sin()),
                    pose.y - v / w * (th.cos() - pose.theta.cos()),
                )
            };
            Pose2 { x, y, theta: th }
        })
        .collect()
}

/// Distance from `p` to the polyline `path` (infinite when empty).
pub fn distance_to_path(p: (f64, f64), path: &[(f64, f64)]) -> f64 {
    match path.len() {
        0 => f64::INFINITY,
        1 => (p.0 - path[0].0).hypot(p.1 - path[0].1),
        _ => path
            .windows(2)
            .map(|s| {
                let (a, b) = (s[0], s[1]);
                let (dx, dy) = (b.0 - a.0, b.1 - a.1);
                let l2 = dx * dx + dy * dy;
                let t = if l2 > 0.0 {
                    (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
            })
            .fold(f64::INFINITY, f64::min),
    }
}

/// One planning request.
#[derive(Debug, Clone, Copy)]
pub struct PlanRequest<'a> {
    /// The robot's pose.
    pub pose: Pose2,
    /// The previous command (v, w): the dynamic window's centre.
    pub previous: (f64, f64),
    /// The point to drive to (on the global path, `lookahead` ahead).
    pub carrot: (f64, f64),
    /// The global path from the robot's projection on.
    pub path_ahead: &'a [(f64, f64)],
    /// The path ahead is blocked: the path critic is off.
    pub path_blocked: bool,
    /// The carrot is the plan's end (the goal critic takes the closest approach).
    pub carrot_is_goal: bool,
    /// Cap on v (m/s).
    pub speed_limit: f64,
}

/// The dynamic-window local planner.
#[derive(Debug, Clone)]
pub struct LocalPlanner {
    cfg: LocalPlannerConfig,
}

impl LocalPlanner {
    /// A planner with a validated configuration.
    pub fn new(cfg: LocalPlannerConfig) -> Result<LocalPlanner, ControlError> {
        cfg.validate()?;
        Ok(LocalPlanner { cfg })
    }

    /// The configuration.
    pub fn config(&self) -> &LocalPlannerConfig {
        &self.cfg
    }

    /// Whether a robot at `(x, y)` keeps the hard clearance on `costmap`.
    pub fn admissible(&self, costmap: &LocalCostmap, x: f64, y: f64) -> bool {
        costmap.clearance(x, y) >= self.cfg.robot_radius + self.cfg.min_clearance
    }

    /// The best arc for `req` on `costmap`.
    pub fn plan(&self, req: &PlanRequest, costmap: &LocalCostmap) -> PlanOutcome {
        let PlanRequest {
            pose,
            previous,
            carrot,
            path_ahead,
            path_blocked,
            carrot_is_goal,
            speed_limit,
        } = *req;
        let c = &self.cfg;
        let vmax = c.max_speed.min(speed_limit.max(0.0));
        let (v0, w0) = (
            if previous.0.is_finite() {
                previous.0
            } else {
                0.0
            },
            if previous.1.is_finite() {
                previous.1
            } else {
                0.0
            },
        );
        let v_lo = (v0 - c.max_accel * c.window).max(0.0).min(vmax);
        let v_hi = (v0 + c.max_accel * c.window).min(vmax).max(0.0);
        let w_lo = (w0 - c.max_yaw_accel * c.window).max(-c.max_yaw_rate);
        let w_hi = (w0 + c.max_yaw_accel * c.window).min(c.max_yaw_rate);
        let ws: Vec<f64> = (0..c.w_samples)
            .map(|k| w_lo + (w_hi - w_lo) * k as f64 / (c.w_samples - 1) as f64)
            .chain([0.0])
            .collect();
        let hard = c.robot_radius + c.min_clearance;
        let soft = c.robot_radius + c.inflation;
        let field = NavField::build(costmap, carrot, hard, soft, c.inflation);
        let bearing_to = |p: &Pose2| {
            field
                .descent(p.x, p.y)
                .unwrap_or_else(|| (carrot.1 - p.y).atan2(carrot.0 - p.x))
        };
        // Facing away from where the field leads: turn in place first (Nav2's rotation
        // shim), instead of looping round on an arc.
        let turn_first = wrap_angle(bearing_to(&pose) - pose.theta).abs() > c.rotate_in_place_angle;
        let mut vs: Vec<f64> = if turn_first {
            vec![]
        } else {
            (0..c.v_samples)
                .map(|k| v_lo + (v_hi - v_lo) * k as f64 / (c.v_samples - 1) as f64)
                .filter(|&v| v == 0.0 || v >= c.min_speed.min(vmax))
                .collect()
        };
        if !vs.contains(&0.0) {
            vs.push(0.0);
        }
        let start_clear = costmap.clearance(pose.x, pose.y);
        let mut best: Option<Trajectory> = None;
        for &v in &vs {
            for &w in &ws {
                // Turning in place (v = 0) needs no rollout: a disc robot sweeps nothing.
                let poses = rollout(pose, v, w, c.horizon, c.step);
                let mut clearance = start_clear;
                let mut obstacle = 0.0;
                let mut ok = true;
                for p in &poses {
                    let d = costmap.clearance(p.x, p.y);
                    clearance = clearance.min(d);
                    // An arc may start inside the hard band (after a push) if it leaves it.
                    if d < hard && !(v == 0.0 || d > start_clear) {
                        ok = false;
                        break;
                    }
                    if d < soft {
                        obstacle += (soft - d) / c.inflation;
                    }
                }
                if !ok {
                    continue;
                }
                let end = *poses.last().expect("horizon >= step");
                let goal = if carrot_is_goal {
                    poses
                        .iter()
                        .map(|p| (p.x - carrot.0).hypot(p.y - carrot.1))
                        .fold(f64::INFINITY, f64::min)
                } else {
                    field
                        .distance(end.x, end.y)
                        .unwrap_or_else(|| (end.x - carrot.0).hypot(end.y - carrot.1) + 2.0)
                };
                let path = if path_blocked {
                    0.0
                } else {
                    distance_to_path((end.x, end.y), path_ahead).min(2.0)
                };
                let heading = wrap_angle(bearing_to(&end) - end.theta).abs();
                let cost = c.goal_weight * goal
                    + c.path_weight * path
                    + c.heading_weight * heading
                    + c.obstacle_weight * obstacle
                    + c.speed_weight * (c.max_speed - v) / c.max_speed;
                if best.as_ref().is_none_or(|b| cost < b.cost) {
                    best = Some(Trajectory {
                        v,
                        w,
                        poses,
                        cost,
                        clearance,
                    });
                }
            }
        }
        match best {
            Some(t) => PlanOutcome::Drive(t),
            None => PlanOutcome::Blocked,
        }
    }
}

/// The navigation function of one plan: path distance (m) from every local-costmap cell
/// to the carrot, through cells that keep the hard clearance (cells in the soft band cost
/// up to twice their length).
struct NavField {
    origin: (f64, f64),
    res: f64,
    n: usize,
    dist: Vec<f64>,
}

impl NavField {
    fn build(
        costmap: &LocalCostmap,
        carrot: (f64, f64),
        hard: f64,
        soft: f64,
        band: f64,
    ) -> NavField {
        let n = costmap.cells();
        let res = costmap.config().resolution;
        let origin = costmap.window_origin();
        let mut f = NavField {
            origin,
            res,
            n,
            dist: vec![f64::INFINITY; n * n],
        };
        let centre = |k: usize| {
            (
                origin.0 + ((k % n) as f64 + 0.5) * res,
                origin.1 + ((k / n) as f64 + 0.5) * res,
            )
        };
        // Cell weights: impassable below the hard clearance, dearer in the soft band.
        let weight: Vec<f64> = (0..n * n)
            .map(|k| {
                let (x, y) = centre(k);
                let d = costmap.clearance(x, y);
                if d < hard {
                    f64::INFINITY
                } else if d < soft {
                    1.0 + (soft - d) / band
                } else {
                    1.0
                }
            })
            .collect();
        // The carrot's cell, or the passable cell nearest to it within 0.5 m (a carrot on
        // an obstacle: the plan goes through something the map did not know).
        let Some(start) = f.cell(carrot.0, carrot.1).and_then(|c| {
            if weight[c].is_finite() {
                return Some(c);
            }
            let (ci, cj) = ((c % n) as i64, (c / n) as i64);
            let r = (0.5 / res).ceil() as i64;
            let mut best: Option<(i64, usize)> = None;
            for dj in -r..=r {
                for di in -r..=r {
                    let (i, j) = (ci + di, cj + dj);
                    if i < 0 || j < 0 || i >= n as i64 || j >= n as i64 {
                        continue;
                    }
                    let k = (j as usize) * n + i as usize;
                    let d2 = di * di + dj * dj;
                    if weight[k].is_finite() && best.is_none_or(|b| d2 < b.0) {
                        best = Some((d2, k));
                    }
                }
            }
            best.map(|b| b.1)
        }) else {
            return f;
        };
        let mut heap = BinaryHeap::new();
        f.dist[start] = 0.0;
        heap.push(Reverse((Ord64(0.0), start)));
        const STEPS: [(i64, i64, f64); 8] = [
            (1, 0, 1.0),
            (-1, 0, 1.0),
            (0, 1, 1.0),
            (0, -1, 1.0),
            (1, 1, std::f64::consts::SQRT_2),
            (1, -1, std::f64::consts::SQRT_2),
            (-1, 1, std::f64::consts::SQRT_2),
            (-1, -1, std::f64::consts::SQRT_2),
        ];
        while let Some(Reverse((Ord64(d), k))) = heap.pop() {
            if d > f.dist[k] {
                continue;
            }
            let (i, j) = ((k % n) as i64, (k / n) as i64);
            for (di, dj, len) in STEPS {
                let (a, b) = (i + di, j + dj);
                if a < 0 || b < 0 || a >= n as i64 || b >= n as i64 {
                    continue;
                }
                let q = b as usize * n + a as usize;
                let w = weight[q];
                if !w.is_finite() {
                    continue;
                }
                let nd = d + len * res * w;
                if nd < f.dist[q] {
                    f.dist[q] = nd;
                    heap.push(Reverse((Ord64(nd), q)));
                }
            }
        }
        f
    }

    fn cell(&self, x: f64, y: f64) -> Option<usize> {
        let i = ((x - self.origin.0) / self.res).floor();
        let j = ((y - self.origin.1) / self.res).floor();
        (i >= 0.0 && j >= 0.0 && i < self.n as f64 && j < self.n as f64)
            .then(|| j as usize * self.n + i as usize)
    }

    /// Path distance from `(x, y)` to the carrot (m), if the field reaches it.
    fn distance(&self, x: f64, y: f64) -> Option<f64> {
        self.cell(x, y)
            .map(|k| self.dist[k])
            .filter(|d| d.is_finite())
    }

    /// The bearing of steepest descent at `(x, y)` (towards the carrot along the field).
    fn descent(&self, x: f64, y: f64) -> Option<f64> {
        let k = self.cell(x, y)?;
        let here = self.dist[k];
        if !here.is_finite() || here == 0.0 {
            return None;
        }
        let (i, j) = ((k % self.n) as i64, (k / self.n) as i64);
        let mut best = (here, None);
        for dj in -2i64..=2 {
            for di in -2i64..=2 {
                let (a, b) = (i + di, j + dj);
                if (di == 0 && dj == 0)
                    || a < 0
                    || b < 0
                    || a >= self.n as i64
                    || b >= self.n as i64
                {
                    continue;
                }
                let d = self.dist[b as usize * self.n + a as usize];
                // Per metre moved, so that farther cells compare fairly.
                let gain = (here - d) / ((di * di + dj * dj) as f64).sqrt();
                if d.is_finite() && gain > 0.0 && best.1.is_none_or(|(g, _)| gain > g) {
                    best = (d, Some((gain, (dj as f64).atan2(di as f64))));
                }
            }
        }
        best.1.map(|(_, a)| a)
    }
}

/// A total order on the (finite, non-negative) distances in the heap.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ord64(f64);
impl Eq for Ord64 {}
impl PartialOrd for Ord64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Ord64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav::costmap::{LocalCostmapConfig, ScanPose};

    fn empty_map() -> LocalCostmap {
        let mut c = LocalCostmap::new(LocalCostmapConfig::default()).unwrap();
        c.update(None, &[], None);
        c
    }

    /// A costmap with a wall of laser hits across x = `x` for |y| <= `half`.
    fn wall(x: f64, half: f64) -> LocalCostmap {
        let mut c = LocalCostmap::new(LocalCostmapConfig::default()).unwrap();
        let n = 200;
        let angles: Vec<f64> = (0..n)
            .map(|k| -1.2 + 2.4 * k as f64 / (n - 1) as f64)
            .collect();
        let ranges: Vec<f32> = angles
            .iter()
            .map(|a| {
                let y = x * a.tan();
                if y.abs() <= half {
                    (x / a.cos()) as f32
                } else {
                    f32::INFINITY
                }
            })
            .collect();
        for (a, r) in angles.iter().zip(&ranges) {
            c.add_scan(
                ScanPose {
                    x: 0.0,
                    y: 0.0,
                    yaw: *a,
                },
                0.0,
                0.0,
                &[*r],
                0.05,
                10.0,
            );
        }
        c.update(None, &[], None);
        c
    }

    fn pose(x: f64, y: f64, yaw: f64) -> Pose2 {
        Pose2 { x, y, theta: yaw }
    }

    /// One plan along `path` (the carrot not the goal).
    #[allow(clippy::too_many_arguments)]
    fn drive(
        lp: &LocalPlanner,
        m: &LocalCostmap,
        pose: Pose2,
        previous: (f64, f64),
        carrot: (f64, f64),
        path: &[(f64, f64)],
        path_blocked: bool,
        speed_limit: f64,
    ) -> PlanOutcome {
        let req = PlanRequest {
            pose,
            previous,
            carrot,
            path_ahead: path,
            path_blocked,
            carrot_is_goal: false,
            speed_limit,
        };
        lp.plan(&req, m)
    }

    #[test]
    fn rollout_is_an_exact_arc() {
        let p = rollout(
            pose(0.0, 0.0, 0.0),
            0.5,
            0.5,
            std::f64::consts::PI * 4.0,
            std::f64::consts::PI / 100.0,
        );
        let end = p.last().unwrap();
        // A full circle of radius 1 returns to the start.
        assert!(end.x.abs() < 1e-6 && end.y.abs() < 1e-6, "{end:?}");
        let q = rollout(
            pose(1.0, 2.0, std::f64::consts::FRAC_PI_2),
            0.3,
            0.0,
            1.0,
            0.1,
        );
        let e = q.last().unwrap();
        assert!((e.x - 1.0).abs() < 1e-12 && (e.y - 2.3).abs() < 1e-12);
    }

    #[test]
    fn open_space_drives_along_the_path_at_the_limits() {
        let lp = LocalPlanner::new(LocalPlannerConfig::default()).unwrap();
        let m = empty_map();
        let path = vec![(0.0, 0.0), (3.0, 0.0)];
        let out = drive(
            &lp,
            &m,
            pose(0.0, 0.0, 0.0),
            (0.4, 0.0),
            (1.0, 0.0),
            &path,
            false,
            1.0,
        );
        let PlanOutcome::Drive(t) = out else {
            panic!("blocked")
        };
        assert!((t.v - 0.4).abs() < 1e-12, "cruise: {t:?}");
        assert!(t.w.abs() < 0.25, "straight: {}", t.w);
        // Acceleration limit: from rest the window reaches 0.8 * 0.4 = 0.32 m/s at most.
        let PlanOutcome::Drive(t) = drive(
            &lp,
            &m,
            pose(0.0, 0.0, 0.0),
            (0.0, 0.0),
            (1.0, 0.0),
            &path,
            false,
            1.0,
        ) else {
            panic!()
        };
        assert!(t.v <= 0.32 + 1e-12 && t.v > 0.2, "{}", t.v);
        // The speed limit caps it.
        let PlanOutcome::Drive(t) = drive(
            &lp,
            &m,
            pose(0.0, 0.0, 0.0),
            (0.4, 0.0),
            (1.0, 0.0),
            &path,
            false,
            0.1,
        ) else {
            panic!()
        };
        assert!(t.v <= 0.1 + 1e-12);
        // A carrot behind: turn (in place or nearly), never beyond the yaw-rate limit.
        let PlanOutcome::Drive(t) = drive(
            &lp,
            &m,
            pose(0.0, 0.0, 0.0),
            (0.0, 0.0),
            (-1.0, 0.1),
            &path,
            true,
            1.0,
        ) else {
            panic!()
        };
        assert!(t.w > 0.5 && t.w <= 1.5 + 1e-12, "{t:?}");
        assert_eq!(t.v, 0.0, "turns in place first");
    }

    #[test]
    fn an_obstacle_on_the_path_is_avoided_and_a_wall_stops() {
        let lp = LocalPlanner::new(LocalPlannerConfig::default()).unwrap();
        // A 0.4 m wide block 0.8 m ahead, on the path.
        let m = wall(0.8, 0.2);
        let path = vec![(0.0, 0.0), (3.0, 0.0)];
        let PlanOutcome::Drive(t) = drive(
            &lp,
            &m,
            pose(0.0, 0.0, 0.0),
            (0.3, 0.0),
            (1.0, 0.0),
            &path,
            true,
            1.0,
        ) else {
            panic!("blocked")
        };
        let hard = 0.18 + 0.06;
        assert!(t.poses.iter().all(|p| m.clearance(p.x, p.y) >= hard));
        assert!(t.w.abs() > 0.1, "it turns away: {t:?}");
        // A wall across everything close ahead: only slow arcs or turning remain; never an arc
        // into the wall.
        let m = wall(0.45, 3.0);
        match drive(
            &lp,
            &m,
            pose(0.0, 0.0, 0.0),
            (0.3, 0.0),
            (1.0, 0.0),
            &path,
            false,
            1.0,
        ) {
            PlanOutcome::Drive(t) => {
                assert!(t
                    .poses
                    .iter()
                    .all(|p| m.clearance(p.x, p.y) >= hard || t.v == 0.0));
            }
            PlanOutcome::Blocked => {}
        }
    }

    #[test]
    fn bad_parameters_are_refused() {
        for cfg in [
            LocalPlannerConfig {
                v_samples: 1,
                ..Default::default()
            },
            LocalPlannerConfig {
                min_speed: 1.0,
                ..Default::default()
            },
            LocalPlannerConfig {
                horizon: f64::NAN,
                ..Default::default()
            },
        ] {
            assert!(LocalPlanner::new(cfg).is_err());
        }
    }
}

//! The global planner behind `goal_pose` (Nav2's planner server with NavFn/Smac 2D reduced to
//! what a user's goal needs): A* over the static map's cells, 8-connected, through the cells
//! whose clearance (distance from the cell's centre to the nearest occupied cell, less half a
//! cell) is at least the robot's radius, each step costing its length times
//! `1 + cost_weight * (1 - clearance / inflation_radius)` within `inflation_radius` of a wall
//! (Nav2's inflation layer: the plan keeps to the middle of a corridor where it can). Unknown
//! cells count as free, as Nav2's `allow_unknown` does, so that goals in unexplored space
//! are reachable. A start too close to a wall (a robot parked against it) may leave through
//! cells within two radii of it; a goal in or next to an obstacle goes to the nearest free
//! cell within `goal_tolerance`. The path runs from the start to the goal at about
//! `spacing`, its ends the exact start and goal (or the tolerated goal cell).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use serde::{Deserialize, Serialize};

use super::costmap::{squared_distance_transform, StaticMap, NO_OBSTACLE};
use crate::error::{invalid, positive, ControlError};

/// Global planner parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GlobalPlannerConfig {
    /// Clearance below which a wall adds to a step's cost (m).
    pub inflation_radius: f64,
    /// Extra cost, per metre of step, right at the robot's radius from a wall.
    pub cost_weight: f64,
    /// How far from a goal in an obstacle the plan may end instead (m).
    pub goal_tolerance: f64,
    /// Spacing of the path's points (m).
    pub spacing: f64,
}

impl Default for GlobalPlannerConfig {
    fn default() -> Self {
        GlobalPlannerConfig {
            inflation_radius: 0.55,
            cost_weight: 3.0,
            goal_tolerance: 0.5,
            spacing: 0.2,
        }
    }
}

impl GlobalPlannerConfig {
    /// Checks every value.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("inflation_radius", self.inflation_radius)?;
        positive("spacing", self.spacing)?;
        if !(self.cost_weight.is_finite() && self.cost_weight >= 0.0) {
            return Err(invalid("cost_weight", "must be >= 0"));
        }
        if !(self.goal_tolerance.is_finite() && self.goal_tolerance >= 0.0) {
            return Err(invalid("goal_tolerance", "must be >= 0 m"));
        }
        Ok(())
    }
}

/// Why no plan.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GlobalPlanError {
    /// Start or goal not finite, or outside the map.
    #[error("{what} ({x:.2}, {y:.2}) is outside the map")]
    OutsideMap {
        /// "start" or "goal".
        what: &'static str,
        /// Position (m).
        x: f64,
        /// Position (m).
        y: f64,
    },
    /// No free cell within the tolerance of the goal.
    #[error("the goal is in an obstacle (no free cell within {tolerance} m)")]
    GoalBlocked {
        /// The tolerance (m).
        tolerance: f64,
    },
    /// The start is inside an obstacle.
    #[error("the start is inside an obstacle")]
    StartBlocked,
    /// The goal cannot be reached through free space.
    #[error("no path from the start to the goal")]
    NoPath,
}

/// Clearance of every cell (m): its centre's distance to the nearest occupied cell centre
/// less half a cell (0 for occupied cells; infinite with no obstacle), from the local
/// costmap's exact distance transform.
pub fn clearance(map: &StaticMap) -> Vec<f64> {
    let r = map.resolution;
    squared_distance_transform(&map.occupied, map.width, map.height)
        .into_iter()
        .map(|d2| {
            if d2 >= NO_OBSTACLE {
                f64::INFINITY
            } else {
                (d2.sqrt() * r - 0.5 * r).max(0.0)
            }
        })
        .collect()
}

/// A plan from `start` to `goal` for a robot of `radius` (see the module docs).
pub fn plan(
    cfg: &GlobalPlannerConfig,
    map: &StaticMap,
    radius: f64,
    start: (f64, f64),
    goal: (f64, f64),
) -> Result<Vec<(f64, f64)>, GlobalPlanError> {
    let (w, h) = (map.width as i64, map.height as i64);
    let r = map.resolution;
    let cell = |p: (f64, f64)| -> Option<(i64, i64)> {
        if !(p.0.is_finite() && p.1.is_finite()) {
            return None;
        }
        let i = ((p.0 - map.origin.0) / r).floor();
        let j = ((p.1 - map.origin.1) / r).floor();
        (i >= 0.0 && j >= 0.0 && i < w as f64 && j < h as f64).then_some((i as i64, j as i64))
    };
    let centre = |c: (i64, i64)| {
        (
            map.origin.0 + (c.0 as f64 + 0.5) * r,
            map.origin.1 + (c.1 as f64 + 0.5) * r,
        )
    };
    let s = cell(start).ok_or(GlobalPlanError::OutsideMap {
        what: "start",
        x: start.0,
        y: start.1,
    })?;
    let g = cell(goal).ok_or(GlobalPlanError::OutsideMap {
        what: "goal",
        x: goal.0,
        y: goal.1,
    })?;
    let clear = clearance(map);
    let idx = |c: (i64, i64)| (c.1 * w + c.0) as usize;
    if map.occupied[idx(s)] {
        return Err(GlobalPlanError::StartBlocked);
    }
    let near_start = |c: (i64, i64)| {
        let (a, b) = (centre(c), start);
        (a.0 - b.0).hypot(a.1 - b.1) <= 2.0 * radius
    };
    let passable = |c: (i64, i64)| {
        c.0 >= 0
            && c.1 >= 0
            && c.0 < w
            && c.1 < h
            && !map.occupied[idx(c)]
            && (clear[idx(c)] >= radius || near_start(c))
    };
    // The goal cell, or the nearest passable one within the tolerance.
    let goal_cell = if passable(g) && clear[idx(g)] >= radius {
        g
    } else {
        let n = (cfg.goal_tolerance / r).ceil() as i64;
        let mut best: Option<((i64, i64), f64)> = None;
        for dj in -n..=n {
            for di in -n..=n {
                let c = (g.0 + di, g.1 + dj);
                let d = ((di * di + dj * dj) as f64).sqrt() * r;
                if d <= cfg.goal_tolerance
                    && passable(c)
                    && clear[idx(c)] >= radius
                    && best.is_none_or(|(_, b)| d < b)
                {
                    best = Some((c, d));
                }
            }
        }
        best.ok_or(GlobalPlanError::GoalBlocked {
            tolerance: cfg.goal_tolerance,
        })?
        .0
    };
    let step_cost = |c: (i64, i64), len: f64| {
        let cl = clear[idx(c)];
        let near = if cl < cfg.inflation_radius {
            1.0 - (cl / cfg.inflation_radius)
        } else {
            0.0
        };
        len * (1.0 + cfg.cost_weight * near)
    };
    let octile = |c: (i64, i64)| {
        let (dx, dy) = ((c.0 - goal_cell.0).abs(), (c.1 - goal_cell.1).abs());
        let (a, b) = (dx.max(dy) as f64, dx.min(dy) as f64);
        (a - b + b * std::f64::consts::SQRT_2) * r
    };
    // A* in micrometres (integer keys: a total order).
    let key = |v: f64| (v * 1e6).round() as u64;
    let n = (w * h) as usize;
    let mut dist = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    let mut done = vec![false; n];
    let mut heap = BinaryHeap::new();
    dist[idx(s)] = 0.0;
    heap.push(Reverse((key(octile(s)), s.0, s.1)));
    let mut reached = false;
    while let Some(Reverse((_, i, j))) = heap.pop() {
        let c = (i, j);
        let k = idx(c);
        if done[k] {
            continue;
        }
        done[k] = true;
        if c == goal_cell {
            reached = true;
            break;
        }
        for (di, dj) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ] {
            let nb = (i + di, j + dj);
            if !passable(nb) {
                continue;
            }
            // No corner cutting: a diagonal step needs both side cells passable.
            if di != 0 && dj != 0 && !(passable((i + di, j)) && passable((i, j + dj))) {
                continue;
            }
            let len = if di != 0 && dj != 0 {
                std::f64::consts::SQRT_2 * r
            } else {
                r
            };
            let nd = dist[k] + step_cost(nb, len);
            let kb = idx(nb);
            if nd < dist[kb] {
                dist[kb] = nd;
                prev[kb] = k;
                heap.push(Reverse((key(nd + octile(nb)), nb.0, nb.1)));
            }
        }
    }
    if !reached {
        return Err(GlobalPlanError::NoPath);
    }
    let mut cells = Vec::new();
    let mut k = idx(goal_cell);
    while k != usize::MAX {
        cells.push(centre(((k as i64) % w, (k as i64) / w)));
        k = prev[k];
    }
    cells.reverse();
    // The exact ends, and points about `spacing` apart between them.
    let end = if goal_cell == g {
        goal
    } else {
        centre(goal_cell)
    };
    let mut path = vec![start];
    let mut since = 0.0;
    for win in cells.windows(2) {
        since += (win[1].0 - win[0].0).hypot(win[1].1 - win[0].1);
        if since >= cfg.spacing {
            path.push(win[1]);
            since = 0.0;
        }
    }
    let last = *path.last().expect("has the start");
    if (last.0 - end.0).hypot(last.1 - end.1) < 0.5 * cfg.spacing && path.len() > 1 {
        path.pop();
    }
    path.push(end);
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `w` x `h` m map of 0.05 m cells with walls round it and the given boxes
    /// `[x0, y0, x1, y1]` occupied.
    fn map(w: f64, h: f64, boxes: &[[f64; 4]]) -> StaticMap {
        let r = 0.05;
        let (nw, nh) = ((w / r).round() as usize, (h / r).round() as usize);
        let mut occupied = vec![false; nw * nh];
        for j in 0..nh {
            for i in 0..nw {
                let (x, y) = ((i as f64 + 0.5) * r, (j as f64 + 0.5) * r);
                let edge = i == 0 || j == 0 || i == nw - 1 || j == nh - 1;
                let inside = boxes
                    .iter()
                    .any(|b| x >= b[0] && x <= b[2] && y >= b[1] && y <= b[3]);
                occupied[j * nw + i] = edge || inside;
            }
        }
        StaticMap {
            width: nw,
            height: nh,
            resolution: r,
            origin: (0.0, 0.0),
            occupied,
        }
    }

    fn length(p: &[(f64, f64)]) -> f64 {
        p.windows(2)
            .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
            .sum()
    }

    #[test]
    fn the_distance_transform_is_exact() {
        let m = map(2.0, 1.0, &[]);
        let c = clearance(&m);
        // Against brute force over every occupied cell.
        let occ: Vec<(f64, f64)> = (0..m.occupied.len())
            .filter(|&k| m.occupied[k])
            .map(|k| ((k % m.width) as f64, (k / m.width) as f64))
            .collect();
        for k in (0..m.occupied.len()).step_by(7) {
            let (x, y) = ((k % m.width) as f64, (k / m.width) as f64);
            let d = occ
                .iter()
                .map(|o| (o.0 - x).hypot(o.1 - y))
                .fold(f64::INFINITY, f64::min);
            let want = (d * 0.05 - 0.025).max(0.0);
            assert!((c[k] - want).abs() < 1e-9, "cell {k}: {} vs {want}", c[k]);
        }
        // An empty map: infinite clearance.
        let mut free = m.clone();
        free.occupied.iter_mut().for_each(|o| *o = false);
        assert!(clearance(&free).iter().all(|v| v.is_infinite()));
    }

    #[test]
    fn a_plan_goes_round_a_wall_through_the_gap_and_keeps_its_clearance() {
        // 10 x 6 m; a wall at x = 5 from the floor to y = 4.5: the way is over its top.
        let m = map(10.0, 6.0, &[[4.9, 0.0, 5.1, 4.5]]);
        let cfg = GlobalPlannerConfig::default();
        let p = plan(&cfg, &m, 0.2, (2.0, 1.0), (8.0, 1.0)).unwrap();
        assert_eq!(p[0], (2.0, 1.0));
        assert_eq!(*p.last().unwrap(), (8.0, 1.0));
        assert!(p.iter().any(|q| q.1 > 4.5), "over the wall's top");
        let c = clearance(&m);
        for q in &p[1..p.len() - 1] {
            let k = (q.1 / 0.05) as usize * m.width + (q.0 / 0.05) as usize;
            assert!(c[k] >= 0.2, "clearance at {q:?}: {}", c[k]);
        }
        // Near the shortest way round (about 2 * hypot(3, 3.5) plus the top): within 15 %.
        let shortest = 2.0 * (3.0f64).hypot(3.5 + 0.3) + 0.2;
        let len = length(&p);
        assert!(
            len > shortest * 0.95 && len < shortest * 1.15,
            "{len} vs {shortest}"
        );
        // Spacing about 0.2 m.
        assert!(p
            .windows(2)
            .all(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) < 0.3));
    }

    #[test]
    fn a_corridor_is_followed_down_its_middle() {
        // A 1.2 m corridor (y 2.4..3.6) between two blocks, 10 m long.
        let m = map(10.0, 6.0, &[[1.0, 0.0, 9.0, 2.4], [1.0, 3.6, 9.0, 6.0]]);
        let p = plan(
            &GlobalPlannerConfig::default(),
            &m,
            0.2,
            (0.5, 3.3),
            (9.5, 2.7),
        )
        .unwrap();
        // (The shortest way is a diagonal 0.2 m off the middle at x = 2 and x = 8; the
        // inflation cost draws it in.)
        for q in p.iter().filter(|q| q.0 > 2.0 && q.0 < 8.0) {
            assert!((q.1 - 3.0).abs() < 0.1, "{q:?} off the middle");
        }
    }

    #[test]
    fn unreachable_blocked_and_outside_goals_are_errors() {
        let cfg = GlobalPlannerConfig::default();
        // A closed room round the goal.
        let m = map(
            10.0,
            6.0,
            &[
                [6.0, 2.0, 8.0, 2.1],
                [6.0, 4.0, 8.0, 4.1],
                [6.0, 2.0, 6.1, 4.1],
                [7.9, 2.0, 8.0, 4.1],
            ],
        );
        assert_eq!(
            plan(&cfg, &m, 0.2, (2.0, 1.0), (7.0, 3.0)),
            Err(GlobalPlanError::NoPath)
        );
        // Inside a wall, more than the tolerance from free space: refused; within it: the
        // nearest free cell.
        let thick = map(10.0, 6.0, &[[4.0, 0.0, 6.0, 4.0]]);
        assert!(matches!(
            plan(&cfg, &thick, 0.2, (2.0, 1.0), (5.0, 2.0)),
            Err(GlobalPlanError::GoalBlocked { .. })
        ));
        let p = plan(&cfg, &thick, 0.2, (2.0, 1.0), (5.0, 4.05)).unwrap();
        let end = *p.last().unwrap();
        assert!(
            end.1 > 4.0 + 0.2 && (end.0 - 5.0).hypot(end.1 - 4.05) <= 0.25,
            "{end:?}"
        );
        assert!(matches!(
            plan(&cfg, &m, 0.2, (2.0, 1.0), (12.0, 3.0)),
            Err(GlobalPlanError::OutsideMap { what: "goal", .. })
        ));
        assert!(matches!(
            plan(&cfg, &m, 0.2, (f64::NAN, 1.0), (3.0, 3.0)),
            Err(GlobalPlanError::OutsideMap { what: "start", .. })
        ));
        assert_eq!(
            plan(&cfg, &thick, 0.2, (5.0, 2.0), (2.0, 1.0)),
            Err(GlobalPlanError::StartBlocked)
        );
    }

    #[test]
    fn a_robot_parked_against_a_wall_gets_out() {
        let m = map(6.0, 4.0, &[]);
        // 0.1 m from the south wall (clearance below the radius).
        let p = plan(
            &GlobalPlannerConfig::default(),
            &m,
            0.2,
            (3.0, 0.15),
            (3.0, 3.0),
        )
        .unwrap();
        assert_eq!(*p.last().unwrap(), (3.0, 3.0));
        assert!(length(&p) < 3.2);
    }

    #[test]
    fn bad_parameters_are_refused() {
        let ok = GlobalPlannerConfig::default();
        assert!(ok.validate().is_ok());
        for bad in [
            GlobalPlannerConfig {
                spacing: 0.0,
                ..ok.clone()
            },
            GlobalPlannerConfig {
                cost_weight: f64::NAN,
                ..ok.clone()
            },
            GlobalPlannerConfig {
                goal_tolerance: -1.0,
                ..ok.clone()
            },
        ] {
            assert!(bad.validate().is_err());
        }
    }
}

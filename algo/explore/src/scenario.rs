//! In-process exploration runs (tests and the bench): the simulator (multibot-sim) drives a
//! differential-drive robot, multibot-slam maps it, the [`Planner`](crate::Planner) chooses actions and a
//! pure-pursuit follower on the SLAM estimate executes them.
//!
//! Loop, every 0.05 s of sim time (scans every 0.1 s): odometry and scans into the SLAM;
//! each new key scan is inserted into a fixed-bounds map at its node pose (the map is
//! re-rendered from all optimised poses after a loop closure). A planning cycle runs when
//! the goal is reached (0.3 m), every `replan_period`, or when the path becomes blocked.
//! No progress (0.2 m closer to the goal) for 6 s is a failure: within `early_failure`
//! seconds of the action's start the next-best candidate of the same plan is taken (the
//! failed goal blacklisted), later a fresh cycle runs.

use multibot_sim::drive::Twist2;
use multibot_sim::sim::{RobotConfig, Sim};
use multibot_sim::World;
use multibot_slam::se2::{pose, wrap_angle};
use multibot_slam::{MapConfig, OccupancyGrid, Slam, SlamConfig};
use nalgebra::DMatrix;

use crate::entropy::Optimality;
use crate::error::{ExploreError, Result};
use crate::executive::{Executive, ExecutiveConfig};
use crate::grid::{CellState, CellThresholds, ProbabilityGrid};
use crate::planner::{NodeEstimate, PlannerConfig, RobotEstimate, Status};
use crate::utility::Utility;

/// Minimum sim seconds between full map re-renders after loop closures.
const RERENDER_PERIOD: f64 = 15.0;

/// One exploration run's settings.
#[derive(Debug, Clone)]
pub struct ExploreScenario {
    /// The world (ground truth).
    pub world: World,
    /// Start pose (x, y, yaw).
    pub start: (f64, f64, f64),
    /// Utility.
    pub utility: Utility,
    /// Sim-time budget (s).
    pub duration: f64,
    /// Simulation seed.
    pub seed: u64,
    /// Top speed (m/s); 0.4 (the spec's).
    pub max_speed: f64,
    /// Sim seconds between planning cycles while an action runs.
    pub replan_period: f64,
    /// Seconds after an action's start within which a failure takes the next-best action.
    pub early_failure: f64,
}

impl ExploreScenario {
    /// Defaults: 0.4 m/s, replanning every 8 s, early failure within 10 s.
    pub fn new(
        world: World,
        start: (f64, f64, f64),
        utility: Utility,
        duration: f64,
        seed: u64,
    ) -> Self {
        ExploreScenario {
            world,
            start,
            utility,
            duration,
            seed,
            max_speed: 0.4,
            replan_period: 8.0,
            early_failure: 10.0,
        }
    }
}

/// Map accuracy against ground truth (fractions).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Accuracy {
    /// Ground-truth free cells mapped free / all ground-truth free cells.
    pub free: f64,
    /// Wall-surface cells (blocked with a free 4-neighbour) mapped occupied (in the cell or
    /// an 8-neighbour: one cell of tolerance) / all of them.
    pub occupied: f64,
    /// Balanced accuracy `(free + occupied) / 2` (eq. 17).
    pub balanced: f64,
}

/// What a run recorded.
#[derive(Debug, Clone, Default)]
pub struct RunRecord {
    /// Current-pose uncertainty (D-opt of the 3x3 covariance) at every scan.
    pub pose_uncertainty: Vec<f64>,
    /// Running mean of the current-pose uncertainty (the pose-history uncertainty).
    pub history_uncertainty: Vec<f64>,
    /// (sim time, free accuracy = explored share) at each planning cycle.
    pub explored: Vec<(f64, f64)>,
    /// Final accuracy.
    pub accuracy: Accuracy,
    /// Planning cycles run.
    pub cycles: usize,
    /// Wall seconds spent in planning cycles (by the caller's clock).
    pub planning_seconds: f64,
    /// Distance driven (m).
    pub distance: f64,
    /// Loop closures accepted by the SLAM.
    pub closures: usize,
    /// Actions abandoned (failures).
    pub failures: usize,
    /// The last planner status.
    pub final_status: Option<Status>,
    /// The predicted sigma of every candidate of every planning cycle (Renyi utilities).
    pub candidate_sigmas: Vec<f64>,
    /// The alpha of each planning cycle's best candidate (Renyi utilities).
    pub chosen_alphas: Vec<f64>,
}

/// Accuracy of `map` against the world's ground truth.
pub fn accuracy(world: &World, map: &ProbabilityGrid, t: &CellThresholds) -> Accuracy {
    let g = &world.grid;
    let (mut free, mut free_ok, mut occ, mut occ_ok) = (0usize, 0usize, 0usize, 0usize);
    for iy in 0..g.height() as i64 {
        for ix in 0..g.width() as i64 {
            let (x, y) = g.center_of(ix, iy);
            let c = map.cell_of(x, y);
            let state = map.state(c.0, c.1, t);
            if !g.blocks(ix, iy) {
                free += 1;
                free_ok += (state == CellState::Free) as usize;
            } else if [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|&(dx, dy)| {
                let (nx, ny) = (ix + dx, iy + dy);
                g.get(nx, ny).is_some() && !g.blocks(nx, ny)
            }) {
                occ += 1;
                // One cell of tolerance: beam ends on a wall face fall on either side of it.
                let hit = (-1..=1).any(|dy| {
                    (-1..=1).any(|dx| map.state(c.0 + dx, c.1 + dy, t) == CellState::Occupied)
                });
                occ_ok += hit as usize;
            }
        }
    }
    let f = free_ok as f64 / free.max(1) as f64;
    let o = occ_ok as f64 / occ.max(1) as f64;
    Accuracy {
        free: f,
        occupied: o,
        balanced: 0.5 * (f + o),
    }
}

/// Runs one exploration; `clock` returns wall seconds (for the planning-time figure only).
pub fn run(
    scenario: &ExploreScenario,
    planner_config: &PlannerConfig,
    clock: &dyn Fn() -> f64,
) -> Result<RunRecord> {
    let sim_err = |e: &dyn std::fmt::Display| ExploreError::Sim(e.to_string());
    let world = scenario.world.clone();
    let robot = RobotConfig::new("r", scenario.start);
    let laser = robot
        .laser
        .ok_or_else(|| ExploreError::Sim("no laser".into()))?;
    let slam_config = SlamConfig {
        base_from_laser: pose(laser.mount_x, 0.0, 0.0),
        initial_pose: pose(scenario.start.0, scenario.start.1, scenario.start.2),
        ..Default::default()
    };
    let base_from_laser = slam_config.base_from_laser;
    let mut slam = Slam::new(slam_config)?;
    let mut sim = Sim::new(world.clone(), vec![robot], scenario.seed).map_err(|e| sim_err(&e))?;
    let mut pc = *planner_config;
    pc.utility = scenario.utility;
    let map_cfg = MapConfig::default();
    let (ox, oy) = world.grid.origin();
    let margin = 1.0;
    let res = map_cfg.resolution;
    let mw =
        (world.grid.width() as f64 * world.grid.resolution() / res + 2.0 * margin / res) as usize;
    let mh =
        (world.grid.height() as f64 * world.grid.resolution() / res + 2.0 * margin / res) as usize;
    let blank = OccupancyGrid::new(mw, mh, res, (ox - margin, oy - margin))?;
    let mut map = blank.clone();
    let mut inserted = 0usize;
    let mut dirty = false;

    let mut rec = RunRecord::default();
    let dt = 0.05;
    let steps = (scenario.duration / dt).round() as usize;
    let mut ranges = Vec::new();
    let exec_cfg = ExecutiveConfig {
        replan_period: scenario.replan_period,
        early_failure: scenario.early_failure,
        ..ExecutiveConfig::default()
    };
    let mut exec = Executive::new(pc, exec_cfg)?;
    let mut followed = 0u64;
    let mut target = 0usize;
    let mut estimate = pose(scenario.start.0, scenario.start.1, scenario.start.2);
    let mut hist_sum = 0.0;
    let mut last_true = sim.robots()[0].pose;
    let mut last_render = f64::NEG_INFINITY;
    for step in 1..=steps {
        let t = step as f64 * dt;
        // Follow the current action on the estimate.
        let cmd = match exec.action() {
            Some(a) if !a.path.is_empty() => {
                if a.version != followed {
                    followed = a.version;
                    target = 0;
                }
                let path = &a.path;
                let p = estimate;
                let (px, py) = (p.translation.x, p.translation.y);
                while target + 1 < path.len()
                    && (path[target].0 - px).hypot(path[target].1 - py) < 0.5
                {
                    target += 1;
                }
                let (tx, ty) = path[target];
                let err = wrap_angle((ty - py).atan2(tx - px) - p.rotation.angle());
                let v = if err.abs() > 0.8 {
                    0.0
                } else {
                    scenario.max_speed * (1.0 - err.abs() / 0.8).max(0.2)
                };
                Twist2 {
                    v,
                    w: (2.0 * err).clamp(-1.2, 1.2),
                }
            }
            _ => Twist2 { v: 0.0, w: 0.5 },
        };
        let _ = sim.set_command(0, cmd);
        sim.step(dt);
        let r = &sim.robots()[0];
        rec.distance += (r.pose.translation.vector - last_true.translation.vector).norm();
        last_true = r.pose;
        slam.add_odometry(sim.time(), r.odometry.pose())?;
        if step % 2 != 0 {
            continue;
        }
        sim.scan(0, &mut ranges);
        let rep = slam.add_scan(
            sim.time(),
            &ranges,
            laser.angle_min(),
            laser.angle_increment(),
            laser.max_range,
        )?;
        if rep.closure.is_some() {
            rec.closures += 1;
            dirty = true;
        }
        let Some(est) = slam.pose()? else { continue };
        estimate = est.map_from_base;
        let u = Optimality::D
            .sigma(&DMatrix::from_column_slice(3, 3, est.covariance.as_slice()))
            .unwrap_or(0.0);
        rec.pose_uncertainty.push(u);
        hist_sum += u;
        rec.history_uncertainty
            .push(hist_sum / rec.pose_uncertainty.len() as f64);
        let pos = (estimate.translation.x, estimate.translation.y);
        exec.on_position(t, pos);
        let cycle_due = exec.cycle_due(t);
        if !(cycle_due || rep.node.is_some()) {
            continue;
        }
        // Map update: incremental; after loop closures a full re-render from the optimised
        // poses, at a planning cycle and at most every `RERENDER_PERIOD` (a re-render costs
        // all key scans again; between them the map is at most that stale).
        if dirty && cycle_due && t - last_render >= RERENDER_PERIOD {
            map = blank.clone();
            inserted = 0;
            dirty = false;
            last_render = t;
        }
        let scans = slam.key_scans();
        let poses = slam.graph().poses();
        while inserted < scans.len().min(poses.len()) {
            let s = &scans[inserted];
            map.insert(
                &s.ranges,
                &s.geometry,
                &(poses[inserted] * base_from_laser),
                &map_cfg,
            );
            inserted += 1;
        }
        if !cycle_due {
            // Only check whether the current path became blocked.
            let grid = ProbabilityGrid::from_occupancy(&map)?;
            exec.check_path(&grid, t, pos);
            if !exec.cycle_due(t) {
                continue;
            }
        }
        // Planning cycle.
        let t0 = clock();
        let grid = ProbabilityGrid::from_occupancy(&map)?;
        let graph = slam.graph_mut();
        let ids: Vec<usize> = (0..graph.len()).collect();
        let covs = if exec.planner().config().utility.needs_prediction() {
            graph.marginals(&ids)?
        } else {
            vec![nalgebra::Matrix3::identity(); ids.len()]
        };
        let nodes: Vec<NodeEstimate> = graph
            .poses()
            .iter()
            .zip(covs)
            .map(|(p, c)| NodeEstimate {
                pose: *p,
                covariance: c,
            })
            .collect();
        let robot = RobotEstimate {
            pose: estimate,
            covariance: est.covariance,
        };
        let plan = exec.cycle(t, &grid, &robot, &nodes, &[], &[])?;
        let status = plan.status;
        rec.candidate_sigmas
            .extend(plan.candidates.iter().filter_map(|c| c.sigma));
        if let Some(a) = plan.best().and_then(|c| c.alpha) {
            rec.chosen_alphas.push(a);
        }
        rec.planning_seconds += clock() - t0;
        rec.final_status = Some(status);
        rec.explored
            .push((t, accuracy(&world, &grid, &pc.thresholds).free));
    }
    rec.cycles = exec.cycles();
    rec.failures = exec.failures();
    // Final map from all optimised poses.
    let mut final_map = blank;
    let scans = slam.key_scans();
    for (s, p) in scans.iter().zip(slam.graph().poses()) {
        final_map.insert(&s.ranges, &s.geometry, &(p * base_from_laser), &map_cfg);
    }
    let grid = ProbabilityGrid::from_occupancy(&final_map)?;
    rec.accuracy = accuracy(&world, &grid, &pc.thresholds);
    Ok(rec)
}

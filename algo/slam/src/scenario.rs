//! In-process scenarios for tests and the bench: the simulator drives a robot along
//! waypoints (A* on the ground-truth grid inflated by a clearance, pure pursuit on the TRUE
//! pose, so runs with different SLAM settings drive the same path), scans and odometry feed
//! a [`Slam`], and the trajectories are compared with the truth.

use std::collections::BinaryHeap;

use multibot_sim::drive::Twist2;
use multibot_sim::grid::Grid;
use multibot_sim::odometry::OdometryNoise;
use multibot_sim::sim::{RobotConfig, Sim};
use multibot_sim::World;

use crate::error::{Result, SlamError};
use crate::se2::{pose, wrap_angle, Se2};
use crate::slam::{Slam, SlamConfig};

/// A scripted run.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Embedded world name (`office`, `cave`, ...).
    pub world: String,
    /// Start pose (x, y, yaw).
    pub start: (f64, f64, f64),
    /// Waypoints (m) visited in order.
    pub waypoints: Vec<(f64, f64)>,
    /// Simulation step (s); scans every `scan_every` steps.
    pub dt: f64,
    /// Steps between scans.
    pub scan_every: usize,
    /// Simulator seed.
    pub seed: u64,
    /// Clearance kept from walls by the path planner (m).
    pub clearance: f64,
    /// The robot's odometry noise (the spec's by default).
    pub odometry: OdometryNoise,
}

impl Scenario {
    /// A loop in the office: along the corridor, through two south rooms and back.
    pub fn office_loop(seed: u64) -> Scenario {
        Scenario {
            world: "office".into(),
            start: (3.0, 8.0, 0.0),
            waypoints: vec![
                (7.45, 8.0),
                (7.45, 6.0),
                (9.4, 5.0),
                (9.4, 2.45),
                (10.7, 2.45),
                (13.3, 3.0),
                (13.3, 6.0),
                (12.65, 8.0),
                (7.45, 8.0),
                (3.0, 8.0),
            ],
            dt: 0.05,
            scan_every: 2,
            seed,
            clearance: 0.35,
            odometry: OdometryNoise::default(),
        }
    }

    /// A loop through the cave's spawn points.
    pub fn cave_loop(seed: u64) -> Scenario {
        let w = World::embedded("cave").expect("embedded world");
        let s = w.spawn_poses.clone();
        let mut waypoints: Vec<(f64, f64)> = s.iter().skip(1).take(4).map(|p| (p.0, p.1)).collect();
        waypoints.push((s[0].0, s[0].1));
        Scenario {
            world: "cave".into(),
            start: s[0],
            waypoints,
            dt: 0.05,
            scan_every: 2,
            seed,
            clearance: 0.3,
            odometry: OdometryNoise::default(),
        }
    }
}

/// Trajectories of a run, at the SLAM's nodes.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// True poses at the nodes.
    pub truth: Vec<Se2>,
    /// SLAM estimates (after the run).
    pub slam: Vec<Se2>,
    /// Raw odometry in the map frame (start pose times odometry).
    pub odometry: Vec<Se2>,
    /// Scans fed.
    pub scans: usize,
    /// Loop closures accepted.
    pub closures: usize,
    /// Candidates rejected.
    pub rejected: usize,
    /// Seconds of wall time spent in `Slam::add_scan` (measured by the caller's clock).
    pub slam_seconds: f64,
    /// Distance driven (m).
    pub distance: f64,
    /// The SLAM at the end.
    pub final_slam: Slam,
    /// Nodes the SLAM had when it was killed ([`run_restarted`]); None otherwise.
    pub nodes_at_restart: Option<usize>,
}

/// Runs a scenario; `clock` returns wall seconds (passed in: the library reads no time).
pub fn run(scenario: &Scenario, config: SlamConfig, clock: &dyn Fn() -> f64) -> Result<RunResult> {
    run_inner(scenario, config, clock, None)
}

/// Runs a scenario whose SLAM is killed at simulated time `kill_at` (s) and restarted
/// `downtime` s later from the state it had (`Slam::to_state` / `Slam::from_state`), the
/// robot driving on meanwhile: what a crashed and respawned SLAM node goes through.
pub fn run_restarted(
    scenario: &Scenario,
    config: SlamConfig,
    clock: &dyn Fn() -> f64,
    kill_at: f64,
    downtime: f64,
) -> Result<RunResult> {
    run_inner(scenario, config, clock, Some((kill_at, downtime)))
}

fn run_inner(
    scenario: &Scenario,
    mut config: SlamConfig,
    clock: &dyn Fn() -> f64,
    restart: Option<(f64, f64)>,
) -> Result<RunResult> {
    let world = World::embedded(&scenario.world).map_err(|e| SlamError::BadScan(e.to_string()))?;
    let grid = world.grid.clone();
    let mut robot = RobotConfig::new("r", scenario.start);
    robot.odometry = scenario.odometry;
    let laser = robot.laser.expect("default robot has a laser");
    config.base_from_laser = pose(laser.mount_x, 0.0, 0.0);
    config.initial_pose = pose(scenario.start.0, scenario.start.1, scenario.start.2);
    let mut slam = Slam::new(config)?;
    let mut sim = Sim::new(world, vec![robot], scenario.seed)
        .map_err(|e| SlamError::BadScan(e.to_string()))?;
    let mut path = Vec::new();
    let mut from = (scenario.start.0, scenario.start.1);
    for &w in &scenario.waypoints {
        let leg = astar(&grid, from, w, scenario.clearance)
            .ok_or_else(|| SlamError::BadScan(format!("no path {from:?} -> {w:?}")))?;
        path.extend(leg);
        from = w;
    }
    let start = config.initial_pose;
    let (mut truth, mut odometry) = (Vec::new(), Vec::new());
    let mut ranges = Vec::new();
    let (mut scans, mut closures, mut rejected, mut secs) = (0, 0, 0, 0.0);
    let mut target = 0usize;
    let mut step = 0usize;
    let mut distance = 0.0;
    let mut last = sim.robots()[0].pose;
    let (mut nodes_at_restart, mut saved) = (None, None::<Vec<u8>>);
    while target < path.len() && step < 200_000 {
        let p = sim.robots()[0].pose;
        // Pure pursuit towards the first path point 0.5 m ahead.
        while target + 1 < path.len()
            && ((path[target].0 - p.translation.x).hypot(path[target].1 - p.translation.y)) < 0.5
        {
            target += 1;
        }
        let (tx, ty) = path[target];
        let (dx, dy) = (tx - p.translation.x, ty - p.translation.y);
        if target + 1 == path.len() && dx.hypot(dy) < 0.1 {
            break;
        }
        let err = wrap_angle(dy.atan2(dx) - p.rotation.angle());
        let v = if err.abs() > 0.8 {
            0.0
        } else {
            0.4 * (1.0 - err.abs() / 0.8).max(0.2)
        };
        let _ = sim.set_command(
            0,
            Twist2 {
                v,
                w: (2.0 * err).clamp(-1.2, 1.2),
            },
        );
        sim.step(scenario.dt);
        step += 1;
        let r = &sim.robots()[0];
        distance += (r.pose.translation.vector - last.translation.vector).norm();
        last = r.pose;
        let t = sim.time();
        if let Some((kill_at, downtime)) = restart {
            if t >= kill_at && nodes_at_restart.is_none() {
                nodes_at_restart = Some(slam.graph().len());
                saved = Some(slam.to_state());
            }
            if let Some(state) = saved.as_ref() {
                if t < kill_at + downtime {
                    continue; // the node is down: nothing reaches it
                }
                slam = Slam::from_state(config, state, "restart")?;
                saved = None;
            }
        }
        slam.add_odometry(t, r.odometry.pose())?;
        if step.is_multiple_of(scenario.scan_every) {
            sim.scan(0, &mut ranges);
            let t0 = clock();
            let rep = slam.add_scan(
                t,
                &ranges,
                laser.angle_min(),
                laser.angle_increment(),
                laser.max_range,
            )?;
            secs += clock() - t0;
            scans += 1;
            rejected += rep.rejected.len();
            if rep.closure.is_some() {
                closures += 1;
            }
            if rep.node.is_some() {
                let r = &sim.robots()[0];
                truth.push(r.pose);
                odometry.push(start * r.odometry.pose());
            }
        }
    }
    Ok(RunResult {
        slam: slam.graph().poses().to_vec(),
        truth,
        odometry,
        scans,
        closures,
        rejected,
        slam_seconds: secs,
        distance,
        final_slam: slam,
        nodes_at_restart,
    })
}

/// Mean relative translation error per metre: for each node, the node `d` metres further
/// along the true path, error of the estimated relative translation over the distance.
pub fn relative_error_per_metre(estimate: &[Se2], truth: &[Se2], d: f64) -> f64 {
    let mut along = vec![0.0];
    for w in truth.windows(2) {
        along.push(
            along.last().unwrap() + (w[1].translation.vector - w[0].translation.vector).norm(),
        );
    }
    let (mut sum, mut n) = (0.0, 0);
    for i in 0..truth.len() {
        let Some(j) = (i..truth.len()).find(|&j| along[j] - along[i] >= d) else {
            break;
        };
        let te = truth[i].inverse() * truth[j];
        let ee = estimate[i].inverse() * estimate[j];
        sum += (te.translation.vector - ee.translation.vector).norm() / (along[j] - along[i]);
        n += 1;
    }
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}

/// 8-connected A* on `grid` with cells within `clearance` of a blocking cell forbidden;
/// the path as cell centres (m).
pub fn astar(
    grid: &Grid,
    from: (f64, f64),
    to: (f64, f64),
    clearance: f64,
) -> Option<Vec<(f64, f64)>> {
    let (w, h) = (grid.width() as i64, grid.height() as i64);
    let ok = |ix: i64, iy: i64| {
        let (x, y) = grid.center_of(ix, iy);
        !grid.disc_collides(x, y, clearance)
    };
    let s = grid.cell_of(from.0, from.1);
    let g = grid.cell_of(to.0, to.1);
    let idx = |c: (i64, i64)| (c.1 * w + c.0) as usize;
    let mut cost = vec![f64::INFINITY; (w * h) as usize];
    let mut parent = vec![usize::MAX; (w * h) as usize];
    let mut open = BinaryHeap::new();
    let hfun = |c: (i64, i64)| (((c.0 - g.0).pow(2) + (c.1 - g.1).pow(2)) as f64).sqrt();
    cost[idx(s)] = 0.0;
    open.push((std::cmp::Reverse(ordered(hfun(s))), s));
    while let Some((_, c)) = open.pop() {
        if c == g {
            let mut out = vec![];
            let mut k = idx(g);
            while k != usize::MAX {
                out.push(grid.center_of(k as i64 % w, k as i64 / w));
                k = parent[k];
            }
            out.reverse();
            return Some(out);
        }
        for (dx, dy) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ] {
            let n = (c.0 + dx, c.1 + dy);
            if n.0 < 0 || n.1 < 0 || n.0 >= w || n.1 >= h || !ok(n.0, n.1) {
                continue;
            }
            let nc = cost[idx(c)] + if dx != 0 && dy != 0 { 2f64.sqrt() } else { 1.0 };
            if nc < cost[idx(n)] {
                cost[idx(n)] = nc;
                parent[idx(n)] = idx(c);
                open.push((std::cmp::Reverse(ordered(nc + hfun(n))), n));
            }
        }
    }
    None
}

/// A totally ordered key for the heap (costs are finite and non-negative).
fn ordered(v: f64) -> u64 {
    (v * 1e6) as u64
}

//! A team of navigators on the simulator, in process (kinematic robots driven by their
//! navigators' `(v, w)`, true poses, 10 Hz laser scans, statuses exchanged every step):
//! the known-situation tests (a door taken head-on, a junction, a parked teammate, a
//! robot against a wall) and the navigation bench run on it, with the same code the
//! controller node runs.

use multibot_sim::drive::Twist2;
use multibot_sim::grid::{Cell, Grid};
use multibot_sim::sim::{Obstacle, RobotConfig, Sim};
use multibot_sim::World;

use super::costmap::ScanPose;
use super::navigator::{NavInput, NavOutput, NavStats, Navigator, NavigatorConfig};
use super::safety::scan_points;
use super::team::{NavState, Teammate};
use crate::types::Pose2;

/// One robot of a harness run.
#[derive(Debug, Clone)]
pub struct HarnessRobot {
    /// Name.
    pub name: String,
    /// Start pose (x, y, yaw).
    pub start: (f64, f64, f64),
    /// Its plan; `None`: parked (no navigator: it stands, seen only by the lasers).
    pub path: Option<Vec<(f64, f64)>>,
}

/// What one robot did.
#[derive(Debug, Clone)]
pub struct RobotOutcome {
    /// Name.
    pub name: String,
    /// When it arrived at its plan's end (s), if it did.
    pub arrived_at: Option<f64>,
    /// Steps in contact with a wall / another robot.
    pub wall_contacts: u64,
    /// Steps in contact with another robot.
    pub robot_contacts: u64,
    /// The navigator's counters at the end.
    pub stats: NavStats,
    /// Final pose.
    pub pose: Pose2,
    /// The navigator's last state (`None` for a parked robot).
    pub state: Option<NavState>,
    /// Log lines (time, text).
    pub events: Vec<(f64, String)>,
}

/// A whole run.
#[derive(Debug, Clone)]
pub struct TeamOutcome {
    /// Per robot, in the given order.
    pub robots: Vec<RobotOutcome>,
    /// Smallest centre-to-centre distance between two robots minus their radii (m).
    pub min_separation: f64,
    /// Simulated time (s).
    pub duration: f64,
}

impl TeamOutcome {
    /// Contacts of every kind, all robots.
    pub fn contacts(&self) -> u64 {
        self.robots
            .iter()
            .map(|r| r.wall_contacts + r.robot_contacts)
            .sum()
    }
}

/// A closed world of `w` x `h` m at 5 cm with walls on the border and in `blocks`
/// (`[x0, y0, x1, y1]` rectangles, m).
pub fn box_world(name: &str, w: f64, h: f64, blocks: &[[f64; 4]]) -> World {
    let r = 0.05;
    let (nx, ny) = ((w / r).round() as usize, (h / r).round() as usize);
    let mut g = Grid::free(nx, ny, r, (0.0, 0.0)).expect("valid grid");
    for j in 0..ny as i64 {
        for i in 0..nx as i64 {
            let (x, y) = ((i as f64 + 0.5) * r, (j as f64 + 0.5) * r);
            let border = i < 2 || j < 2 || i >= nx as i64 - 2 || j >= ny as i64 - 2;
            let inside = blocks
                .iter()
                .any(|b| x >= b[0] && x <= b[2] && y >= b[1] && y <= b[3]);
            if border || inside {
                g.set(i, j, Cell::Occupied);
            }
        }
    }
    World::new(name, g)
}

/// Waypoints every 0.2 m along the polyline through `pts`.
pub fn polyline(pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = pts.first().copied().into_iter().collect::<Vec<_>>();
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let n = ((b.0 - a.0).hypot(b.1 - a.1) / 0.2).ceil().max(1.0) as usize;
        for k in 1..=n {
            let f = k as f64 / n as f64;
            out.push((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)));
        }
    }
    out
}

/// The junction of the navigation tests: a plus of 1.2 m corridors centred at (5, 5) in a
/// 10 x 10 m room. robot1 starts at (`west`, 5) heading east for the east end (9, 5);
/// robot2 at (`east`, 5) heading west, through the centre to the north end (5, 9); robot3
/// at (5, `south`) heading north, through the centre to the west end (1, 5). 120 s at most.
pub fn junction(
    west: f64,
    east: f64,
    south: f64,
    cfg: &NavigatorConfig,
    seed: u64,
) -> Result<TeamOutcome, String> {
    use std::f64::consts::{FRAC_PI_2, PI};
    let blocks = [
        [0.0, 0.0, 4.4, 4.4],
        [5.6, 0.0, 10.0, 4.4],
        [0.0, 5.6, 4.4, 10.0],
        [5.6, 5.6, 10.0, 10.0],
    ];
    let robot = |name: &str, start: (f64, f64, f64), pts: &[(f64, f64)]| HarnessRobot {
        name: name.into(),
        start,
        path: Some(polyline(pts)),
    };
    run_team(
        box_world("junction", 10.0, 10.0, &blocks),
        &[
            robot("robot1", (west, 5.0, 0.0), &[(west, 5.0), (9.0, 5.0)]),
            robot(
                "robot2",
                (east, 5.0, PI),
                &[(east, 5.0), (5.0, 5.0), (5.0, 9.0)],
            ),
            robot(
                "robot3",
                (5.0, south, FRAC_PI_2),
                &[(5.0, south), (5.0, 5.0), (1.0, 5.0)],
            ),
        ],
        cfg,
        120.0,
        seed,
    )
}

/// Runs the team for at most `duration` s (ends early once every navigating robot has
/// arrived), stepping at 20 Hz.
pub fn run_team(
    world: World,
    robots: &[HarnessRobot],
    cfg: &NavigatorConfig,
    duration: f64,
    seed: u64,
) -> Result<TeamOutcome, String> {
    let configs: Vec<RobotConfig> = robots
        .iter()
        .map(|r| {
            let mut c = RobotConfig::new(&r.name, r.start);
            c.bearings = None;
            c
        })
        .collect();
    let mut sim = Sim::new(world, configs, seed).map_err(|e| e.to_string())?;
    let mut navs: Vec<Option<Navigator>> = Vec::new();
    for r in robots {
        match &r.path {
            Some(p) => {
                let mut n = Navigator::new(&r.name, cfg.clone()).map_err(|e| e.to_string())?;
                n.set_path(p, 0.0).map_err(|e| e.to_string())?;
                navs.push(Some(n));
            }
            None => navs.push(None),
        }
    }
    let n = robots.len();
    let dt = 0.05;
    let mut outcomes: Vec<RobotOutcome> = robots
        .iter()
        .map(|r| RobotOutcome {
            name: r.name.clone(),
            arrived_at: None,
            wall_contacts: 0,
            robot_contacts: 0,
            stats: NavStats::default(),
            pose: Pose2 {
                x: r.start.0,
                y: r.start.1,
                theta: r.start.2,
            },
            state: None,
            events: vec![],
        })
        .collect();
    let mut last: Vec<Option<NavOutput>> = vec![None; n];
    let mut points: Vec<Vec<(f64, f64)>> = vec![vec![]; n];
    let mut ranges = Vec::new();
    let mut min_sep = f64::INFINITY;
    let steps = (duration / dt).round() as usize;
    let mut t = 0.0;
    for k in 0..steps {
        t = k as f64 * dt;
        let poses: Vec<Pose2> = sim
            .robots()
            .iter()
            .map(|r| Pose2 {
                x: r.pose.translation.x,
                y: r.pose.translation.y,
                theta: r.pose.rotation.angle(),
            })
            .collect();
        for i in 0..n {
            for j in i + 1..n {
                let d = (poses[i].x - poses[j].x).hypot(poses[i].y - poses[j].y)
                    - sim.robots()[i].config.radius
                    - sim.robots()[j].config.radius;
                min_sep = min_sep.min(d);
            }
        }
        // Scans at 10 Hz into each navigator's costmap.
        if k % 2 == 0 {
            for i in 0..n {
                let Some(nav) = navs[i].as_mut() else {
                    continue;
                };
                sim.scan(i, &mut ranges);
                let l = sim.robots()[i].config.laser.expect("fitted");
                let p = poses[i];
                let sp = ScanPose {
                    x: p.x + l.mount_x * p.theta.cos(),
                    y: p.y + l.mount_x * p.theta.sin(),
                    yaw: p.theta,
                };
                nav.costmap_mut().add_scan(
                    sp,
                    l.angle_min(),
                    l.angle_increment(),
                    &ranges,
                    l.min_range,
                    l.max_range,
                );
                points[i] = scan_points(
                    &ranges,
                    l.angle_min(),
                    l.angle_increment(),
                    l.mount_x,
                    l.max_range,
                );
            }
        }
        // Statuses of this step (from the previous outputs).
        let statuses: Vec<Option<Teammate>> = (0..n)
            .map(|i| {
                let nav = navs[i].as_ref()?;
                let o = last[i].as_ref();
                Some(Teammate {
                    name: robots[i].name.clone(),
                    stamp: t,
                    x: poses[i].x,
                    y: poses[i].y,
                    yaw: poses[i].theta,
                    radius: sim.robots()[i].config.radius,
                    speed: o.map(|o| o.v).unwrap_or(0.0),
                    priority: nav.priority(),
                    state: o.map(|o| o.state).unwrap_or(NavState::Idle),
                    other: o.map(|o| o.other.clone()).unwrap_or_default(),
                    path_ahead: nav.path_ahead(),
                })
            })
            .collect();
        let mut all_done = true;
        for i in 0..n {
            let Some(nav) = navs[i].as_mut() else {
                continue;
            };
            let mates: Vec<Teammate> = statuses
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .filter_map(|(_, s)| s.clone())
                .collect();
            let out = nav.step(NavInput {
                t,
                pose: poses[i],
                scan_points: &points[i],
                teammates: &mates,
            });
            if let Some(e) = &out.event {
                outcomes[i].events.push((t, e.clone()));
            }
            if out.state == NavState::Arrived {
                outcomes[i].arrived_at.get_or_insert(t);
            } else {
                all_done = false;
            }
            let _ = sim.set_command(i, Twist2 { v: out.v, w: out.w });
            last[i] = Some(out);
        }
        if all_done {
            break;
        }
        for c in sim.step(dt) {
            match c.with {
                Obstacle::Wall => outcomes[c.robot].wall_contacts += 1,
                Obstacle::Robot(_) => outcomes[c.robot].robot_contacts += 1,
            }
        }
    }
    for (i, o) in outcomes.iter_mut().enumerate() {
        let r = &sim.robots()[i];
        o.pose = Pose2 {
            x: r.pose.translation.x,
            y: r.pose.translation.y,
            theta: r.pose.rotation.angle(),
        };
        if let Some(nav) = &navs[i] {
            o.stats = *nav.stats();
            o.state = last[i].as_ref().map(|l| l.state);
        }
    }
    Ok(TeamOutcome {
        robots: outcomes,
        min_separation: min_sep,
        duration: t,
    })
}

//! `multibot_explorer`: one robot's exploration planner (`multibot-explore`). Subscribes
//! `map` (nav_msgs/OccupancyGrid, latched), `slam/pose` (geometry_msgs/PoseWithCovarianceStamped)
//! and `slam/pose_graph` (multibot_msgs/PoseGraph, for the predicted covariance), and the
//! teammates' `goal`s and poses (`team_pose_topic`, dividing the frontier between the
//! robots); publishes `plan` (nav_msgs/Path, latched; empty = stop), `goal`
//! (geometry_msgs/PoseStamped), `frontiers` (visualization_msgs/MarkerArray) and
//! `exploration/status` (multibot_msgs/ExplorationStatus: state, reason, candidates with
//! their utilities, sigma, alpha, explored share).
//!
//! Time is message time (the pose stamps); planning cycles follow the library's
//! [`Executive`]. When nothing is left to explore it publishes an empty plan (the controller
//! stops) and says so in the status; a later map with new frontiers resumes exploration.

mod config;
mod convert;

use std::collections::BTreeMap;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use multibot_explore::frontier::frontier_regions;
use multibot_explore::{
    Executive, NodeEstimate, PlanResult, ProbabilityGrid, Progress, RobotEstimate, Status,
};
use multibot_msgs::builtin_interfaces::Time;
use multibot_msgs::geometry_msgs::{PoseStamped, PoseWithCovarianceStamped};
use multibot_msgs::multibot_msgs::{ExplorationStatus, PoseGraph};
use multibot_msgs::nav_msgs::{OccupancyGrid, Path};
use multibot_msgs::std_msgs::Header;
use multibot_msgs::visualization_msgs::MarkerArray;
use multibot_ros::PublishOrWarn;
use multibot_ros::{qos, Clock, RosNode, StampGate, Warnings};
use ros2_client::Publisher;

use config::{Config, GoalPriority};

/// A status is republished at least this often (wall time), so late subscribers and
/// dashboards see the state even when nothing happens.
const STATUS_PERIOD: Duration = Duration::from_secs(1);

/// A new goal farther than this from the last one is logged (m): frontier goals creep as the
/// map grows, and every periodic cycle republishes.
const GOAL_LOG_DISTANCE: f64 = 0.5;

struct Node {
    cfg: Config,
    /// This robot's name (the namespace's last part): the fixed order between teammates.
    name: String,
    exec: Executive,
    grid: Option<ProbabilityGrid>,
    /// A map arrived since the current path was last checked.
    grid_fresh: bool,
    nodes: Vec<NodeEstimate>,
    robot: Option<(f64, RobotEstimate)>,
    last_t: f64,
    teammates: BTreeMap<String, (f64, f64)>,
    /// The teammates' latest positions (stamp s, (x, y) m).
    team_poses: BTreeMap<String, (f64, (f64, f64))>,
    plan_pub: Publisher<Path>,
    goal_pub: Publisher<PoseStamped>,
    frontiers_pub: Publisher<MarkerArray>,
    status_pub: Publisher<ExplorationStatus>,
    /// The goal last published (logged when it moves by more than `GOAL_LOG_DISTANCE`).
    last_goal: Option<(f64, f64)>,
    /// Version of the action last published (0: none yet).
    published: u64,
    /// Whether the last published plan was the empty (stop) one.
    stopped: bool,
    status: ExplorationStatus,
    status_sent: Instant,
    stamp: Time,
    warnings: Warnings,
    clock: Clock,
    /// Pose stamps (`multibot_ros::stamps`): exploration restarts only when the clock
    /// went back, never on one message.
    pose_stamps: StampGate,
}

impl Node {
    fn header(&self) -> Header {
        Header::new(self.stamp.clone(), self.cfg.map_frame.clone())
    }

    fn frame_ok(&mut self, frame: &str, what: &str) -> bool {
        if frame == self.cfg.map_frame {
            return true;
        }
        self.warnings.warn(
            what,
            format!(
                "{what} in frame '{frame}' ignored: expected '{}'",
                self.cfg.map_frame
            ),
        );
        false
    }

    fn on_map(&mut self, m: OccupancyGrid) {
        if !self.frame_ok(&m.header.frame_id, "map") {
            return;
        }
        match convert::grid(&m) {
            Ok(g) => {
                self.grid = Some(g);
                self.grid_fresh = true;
            }
            Err(e) => {
                self.warnings.warn("map", format!("map ignored: {e}"));
                self.set_status(ExplorationStatus::STATE_ERROR, format!("map refused: {e}"));
            }
        }
    }

    fn on_graph(&mut self, m: PoseGraph) {
        if !self.frame_ok(&m.header.frame_id, "pose_graph") {
            return;
        }
        let (nodes, bad) = convert::graph_nodes(&m);
        if bad > 0 {
            self.warnings.warn(
                "pose_graph",
                format!("{bad} pose-graph nodes with a NaN pose or a bad covariance ignored"),
            );
        }
        self.nodes = nodes;
    }

    fn on_teammate_goal(&mut self, robot: String, m: PoseStamped) {
        let (x, y) = (m.pose.position.x, m.pose.position.y);
        if !(x.is_finite() && y.is_finite()) || m.header.frame_id != self.cfg.map_frame {
            self.warnings.warn(
                "team",
                format!("{robot}'s goal ignored (non-finite or not in the map frame)"),
            );
            return;
        }
        if self
            .exec
            .on_teammate_goal((x, y), robot.as_str() < self.name.as_str())
        {
            log::info!("{robot} heads for ({x:.2}, {y:.2}), near my goal: replanning");
        }
        self.teammates.insert(robot, (x, y));
    }

    fn on_teammate_pose(&mut self, robot: String, m: PoseWithCovarianceStamped) {
        let p = &m.pose.pose.position;
        let t = m.header.stamp.as_secs_f64();
        if !(p.x.is_finite() && p.y.is_finite() && t.is_finite()) {
            self.warnings.warn(
                &format!("team pose nan {robot}"),
                format!("{robot}'s pose ignored: non-finite position or stamp"),
            );
            return;
        }
        if m.header.frame_id != self.cfg.map_frame {
            self.warnings.warn(
                &format!("team pose frame {robot}"),
                format!(
                    "{robot}'s pose ignored: in frame '{}', not '{}'",
                    m.header.frame_id, self.cfg.map_frame
                ),
            );
            return;
        }
        self.team_poses.insert(robot, (t, (p.x, p.y)));
    }

    /// The teammates' positions recent at `t` (a stale one is warned about and left out).
    fn team_positions(&mut self, t: f64) -> Vec<(f64, f64)> {
        let mut out = vec![];
        for (robot, &(stamp, pos)) in &self.team_poses {
            let age = t - stamp;
            if age.abs() <= self.cfg.team_pose_timeout {
                out.push(pos);
            } else {
                self.warnings.warn(
                    &format!("team pose age {robot}"),
                    format!(
                        "{robot}'s pose is {age:.1} s from mine (over team_pose_timeout {:.1} s): \
                         its region is not left to it",
                        self.cfg.team_pose_timeout
                    ),
                );
            }
        }
        out
    }

    fn on_pose(&mut self, m: PoseWithCovarianceStamped) {
        if !self.frame_ok(&m.header.frame_id, "slam/pose") {
            return;
        }
        let t = m.header.stamp.as_secs_f64();
        if !self
            .pose_stamps
            .admit(t, self.clock.reading(), "pose", &mut self.warnings)
        {
            return;
        }
        let robot = match convert::robot(&m.pose) {
            Ok(r) => r,
            Err(e) => {
                self.warnings.warn("pose", format!("pose ignored: {e}"));
                return;
            }
        };
        if t < self.last_t - 1.0 {
            log::warn!(
                "time went back {:.1} s (a simulator or SLAM restart?): exploration restarted",
                self.last_t - t
            );
            self.exec.reset(false);
            self.grid = None;
            self.nodes.clear();
            self.team_poses.clear();
            self.published = 0;
        }
        self.last_t = t;
        self.stamp = m.header.stamp.clone();
        self.robot = Some((t, robot));
        self.step(t);
    }

    /// Progress, replanning and planning cycles at time `t` (the newest pose's).
    fn step(&mut self, t: f64) {
        let Some((_, robot)) = self.robot else { return };
        let pos = (robot.pose.translation.x, robot.pose.translation.y);
        if self.grid.is_none() {
            self.set_status(
                ExplorationStatus::STATE_WAITING_FOR_MAP,
                "waiting for the map".into(),
            );
            return;
        }
        match self.exec.on_position(t, pos) {
            Progress::NextBest => {
                log::info!(
                    "no progress: taking the next-best candidate (t {t:.1}, at ({:.2}, {:.2}))",
                    pos.0,
                    pos.1
                );
                self.publish_action();
            }
            Progress::Failed => log::info!("no progress: goal blacklisted, replanning"),
            Progress::Reached | Progress::Running => {}
        }
        if !self.exec.cycle_due(t) && self.grid_fresh {
            self.grid_fresh = false;
            let grid = self.grid.as_ref().expect("checked above");
            if self.exec.check_path(grid, t, pos) && self.exec.action().is_some() {
                log::info!("path blocked: replanned to the same goal");
                self.publish_action();
            }
        }
        if self.exec.cycle_due(t) {
            self.cycle(t, &robot);
        }
    }

    fn cycle(&mut self, t: f64, robot: &RobotEstimate) {
        let grid = self.grid.take().expect("cycle needs a map");
        let teammates = planned_around(&self.teammates, &self.name, self.cfg.goal_priority);
        let positions = self.team_positions(t);
        let started = Instant::now();
        let result = tokio::task::block_in_place(|| {
            self.exec
                .cycle(t, &grid, robot, &self.nodes, &teammates, &positions)
                .cloned()
        });
        let took = started.elapsed().as_secs_f64();
        log::debug!(
            "cycle at t {t:.1} from ({:.2}, {:.2})",
            robot.pose.translation.x,
            robot.pose.translation.y
        );
        self.grid_fresh = false;
        match result {
            Ok(r) => {
                self.report(&grid, robot, &r, took);
                self.publish_frontiers(&grid, &r);
                self.publish_action();
            }
            Err(e) => {
                self.warnings
                    .warn("plan", format!("planning cycle failed: {e}"));
                self.set_status(
                    ExplorationStatus::STATE_ERROR,
                    format!("planning failed: {e}"),
                );
            }
        }
        self.grid = Some(grid);
    }

    /// Publishes the current action as `plan` + `goal`, or the empty plan (stop) if none.
    fn publish_action(&mut self) {
        match self.exec.action() {
            Some(a) if a.version != self.published => {
                self.published = a.version;
                self.stopped = false;
                let moved = self
                    .last_goal
                    .is_none_or(|g| (g.0 - a.goal.0).hypot(g.1 - a.goal.1) > GOAL_LOG_DISTANCE);
                if moved {
                    let c = self
                        .exec
                        .last_plan()
                        .and_then(|p| p.candidates.get(a.candidate));
                    log::info!(
                        "new goal ({:.2}, {:.2}){}",
                        a.goal.0,
                        a.goal.1,
                        c.map(|c| format!(
                            ", {:.1} m away, utility {:.3}, candidate {} of {}, {}",
                            c.length,
                            c.utility,
                            a.candidate + 1,
                            self.exec.last_plan().map_or(0, |p| p.candidates.len()),
                            match c.nearer_teammates {
                                0 => "my region".to_string(),
                                n => format!("{n} teammates nearer"),
                            }
                        ))
                        .unwrap_or_default()
                            + if self.exec.kept() {
                                " (back to a goal left lately: kept until it ends)"
                            } else {
                                ""
                            }
                    );
                }
                self.last_goal = Some(a.goal);
                let header = self.header();
                // The plan first: the controller ignores a goal equal to its plan's end.
                self.plan_pub.publish_or_warn(
                    "plan",
                    convert::path(header.clone(), &a.path, self.cfg.plan_spacing),
                );
                self.goal_pub
                    .publish_or_warn("goal", convert::goal(header, &a.path, a.goal));
            }
            None if !self.stopped => {
                self.stopped = true;
                self.last_goal = None;
                self.published = 0;
                self.plan_pub.publish_or_warn(
                    "plan",
                    Path {
                        header: self.header(),
                        poses: vec![],
                    },
                );
            }
            _ => {}
        }
    }

    fn report(&mut self, grid: &ProbabilityGrid, robot: &RobotEstimate, r: &PlanResult, took: f64) {
        let t = self.exec.planner().config().thresholds;
        let cell = grid.cell_of(robot.pose.translation.x, robot.pose.translation.y);
        let share = grid.explored_share(&t, cell);
        let (state, message) = match r.status {
            Status::Exploring => {
                let b = &r.candidates[0];
                (
                    ExplorationStatus::STATE_EXPLORING,
                    format!(
                        "goal ({:.2}, {:.2}), {:.1} m away, of {} candidates in {} regions{} ({:.0} ms)",
                        b.goal.0,
                        b.goal.1,
                        b.length,
                        r.candidates.len(),
                        r.regions,
                        match b.nearer_teammates {
                            0 => String::new(),
                            n => format!(" (mine are done: {n} teammates are nearer to it)"),
                        },
                        took * 1e3
                    ),
                )
            }
            Status::Done => (
                ExplorationStatus::STATE_DONE,
                format!("exploration complete: no frontier left (explored share {share:.2})"),
            ),
            Status::NoReachableFrontier => (
                ExplorationStatus::STATE_NO_REACHABLE_FRONTIER,
                format!(
                    "{} frontier regions, none reachable or all blacklisted ({} blacklisted goals)",
                    r.regions,
                    self.exec.planner().blacklist().len()
                ),
            ),
            Status::RobotInObstacle => (
                ExplorationStatus::STATE_ERROR,
                "the robot's cell is occupied on the map: not planning".into(),
            ),
            Status::RobotOutsideMap => (
                ExplorationStatus::STATE_ERROR,
                "the robot is outside the map: not planning".into(),
            ),
            Status::EmptyMap => (
                ExplorationStatus::STATE_WAITING_FOR_MAP,
                "the map has no free cell (empty or all unknown)".into(),
            ),
        };
        if state != self.status.state || state != ExplorationStatus::STATE_EXPLORING {
            if state == ExplorationStatus::STATE_EXPLORING || state == ExplorationStatus::STATE_DONE
            {
                log::info!("{message}");
            } else {
                self.warnings.warn("status", &message);
            }
        }
        self.status = ExplorationStatus {
            header: self.header(),
            state,
            message,
            utility: self.cfg.utility_label(),
            explored_share: share,
            candidates: r.candidates.iter().map(convert::candidate).collect(),
            selected: if r.candidates.is_empty() { -1 } else { 0 },
        };
        self.send_status();
    }

    /// A state without a planning cycle (waiting, errors): candidates cleared.
    fn set_status(&mut self, state: u8, message: String) {
        let changed = state != self.status.state || message != self.status.message;
        self.status.header = self.header();
        self.status.state = state;
        self.status.message = message;
        self.status.utility = self.cfg.utility_label();
        self.status.candidates.clear();
        self.status.selected = -1;
        if changed {
            self.send_status();
        }
    }

    fn send_status(&mut self) {
        self.status_sent = Instant::now();
        self.status_pub
            .publish_or_warn("exploration/status", self.status.clone());
    }

    fn tick(&mut self) {
        if self.status_sent.elapsed() >= STATUS_PERIOD {
            if self.robot.is_none() {
                let what = if self.grid.is_none() {
                    "waiting for the map and slam/pose"
                } else {
                    "waiting for slam/pose"
                };
                self.set_status(ExplorationStatus::STATE_WAITING_FOR_MAP, what.into());
            }
            self.send_status();
        }
    }

    fn publish_frontiers(&mut self, grid: &ProbabilityGrid, r: &PlanResult) {
        let pc = self.exec.planner().config();
        let regions = frontier_regions(grid, &pc.thresholds, pc.frontier.min_cluster_cells);
        let markers = convert::frontier_markers(self.header(), grid, &regions, &r.candidates);
        self.frontiers_pub
            .publish_or_warn("frontiers", MarkerArray { markers });
    }
}

/// The teammates' goals a cycle plans around (`goal_priority`): every teammate's (`all`), or
/// only those of teammates earlier in the team's order, by name (`above`).
fn planned_around(
    goals: &BTreeMap<String, (f64, f64)>,
    me: &str,
    priority: GoalPriority,
) -> Vec<(f64, f64)> {
    goals
        .iter()
        .filter(|(name, _)| priority == GoalPriority::All || name.as_str() < me)
        .map(|(_, &g)| g)
        .collect()
}

async fn run(mut ros: RosNode<Config>) -> anyhow::Result<()> {
    let cfg = ros.config();
    let mut map = ros.subscription::<OccupancyGrid>("map", qos::latched())?;
    let mut pose = ros.subscription::<PoseWithCovarianceStamped>("slam/pose", qos::reliable(10))?;
    let mut graph = ros.subscription::<PoseGraph>("slam/pose_graph", qos::latched())?;
    let mut rx = ros.subscribe_each::<PoseStamped>(
        &cfg.team,
        |robot| format!("/{robot}/goal"),
        qos::reliable(10),
    )?;
    let mut team_pose = ros.subscribe_each::<PoseWithCovarianceStamped>(
        &cfg.team,
        |robot| format!("/{robot}/{}", cfg.team_pose_topic),
        qos::reliable(10),
    )?;
    let name = ros.robot_name();
    let mut node = Node {
        name,
        exec: Executive::new(cfg.planner(), cfg.executive())?,
        grid: None,
        grid_fresh: false,
        nodes: vec![],
        robot: None,
        last_t: f64::NEG_INFINITY,
        teammates: BTreeMap::new(),
        team_poses: BTreeMap::new(),
        plan_pub: ros.publisher("plan", qos::latched())?,
        goal_pub: ros.publisher("goal", qos::reliable(10))?,
        frontiers_pub: ros.publisher("frontiers", qos::reliable(1))?,
        status_pub: ros.publisher("exploration/status", qos::reliable(10))?,
        published: 0,
        last_goal: None,
        stopped: false,
        status: ExplorationStatus {
            state: ExplorationStatus::STATE_WAITING_FOR_MAP,
            selected: -1,
            ..Default::default()
        },
        status_sent: Instant::now() - STATUS_PERIOD,
        stamp: Time::default(),
        warnings: Warnings::default(),
        clock: ros.clock(),
        pose_stamps: StampGate::default(),
        cfg,
    };
    log::info!(
        "exploring with the {} utility; team: {:?}",
        node.cfg.utility_label(),
        node.cfg.team
    );
    let mut tick = tokio::time::interval(Duration::from_millis(250));
    loop {
        tokio::select! {
            m = map.recv() => node.on_map(m),
            m = graph.recv() => node.on_graph(m),
            m = pose.recv() => node.on_pose(m),
            Some((r, m)) = rx.recv() => node.on_teammate_goal(r, *m),
            Some((r, m)) = team_pose.recv() => node.on_teammate_pose(r, *m),
            _ = tick.tick() => node.tick(),
        }
    }
}

fn main() -> ExitCode {
    multibot_ros::run("explorer", |node: RosNode<Config>| run(node))
}

#[cfg(test)]
mod goal_priority_tests {
    use super::*;

    #[test]
    fn above_plans_around_the_goals_of_earlier_robots_only() {
        let goals: BTreeMap<String, (f64, f64)> = [("robot1", (1.0, 0.0)), ("robot3", (3.0, 0.0))]
            .into_iter()
            .map(|(n, g)| (n.to_string(), g))
            .collect();
        assert_eq!(
            planned_around(&goals, "robot2", GoalPriority::All),
            vec![(1.0, 0.0), (3.0, 0.0)]
        );
        assert_eq!(
            planned_around(&goals, "robot2", GoalPriority::Above),
            vec![(1.0, 0.0)]
        );
        assert_eq!(
            planned_around(&goals, "robot4", GoalPriority::Above).len(),
            2
        );
        assert!(planned_around(&goals, "robot0", GoalPriority::Above).is_empty());
    }
}

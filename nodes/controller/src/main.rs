//! `multibot_controller`: one robot's motion control. A pure-pursuit follower turns `plan`
//! (nav_msgs/Path) or `goal` (geometry_msgs/PoseStamped) into speed and azimuth references;
//! in `dynamic` mode the SFSMNN (or SMC, PID) velocity and azimuth loops turn them into
//! `wheel_effort` `[right, left]` (N m), and `cmd_vel` is accepted as a teleop reference
//! through the same loops; in `kinematic` mode the references go out as `cmd_vel`.
//! Feedback: `odom` (speed, yaw rate; and the pose unless `pose_topic` names another).
//! Publishes `tracking_error` (std_msgs/Float64MultiArray, labelled). Stale feedback or
//! teleop, NaN and pose jumps stop or hold the robot with a warning; an empty `plan` is a
//! stop; a `goal` equal to the current plan's end is that plan's goal (ignored).
//! `goal_pose` (geometry_msgs/PoseStamped, as RViz and Foxglove send it; `/goal_pose` for a
//! robot without a namespace) is planned on the map of `map_topic` (A*, `global_planner`)
//! and followed through the navigation layer.
//!
//! With `local_planner:=dwa` (the default) the plan goes through the team navigation
//! layer (`multibot_control::nav`): a rolling local costmap from `scan` (and `map_topic`,
//! and the teammates of `team` from their `nav/status`), a dynamic-window planner, the
//! safety layer on the raw laser, recoveries and the right of way between teammates; its
//! `(v, w)` goes through the same torque loops (or out as `cmd_vel`). It publishes
//! `nav/status` (multibot_msgs/NavigationStatus), `local_plan` (nav_msgs/Path, the chosen
//! arc) and `local_costmap` (nav_msgs/OccupancyGrid, 2 Hz).

mod config;
mod nav;

/// Kinematic mode, turning in place: yaw rate per radian of azimuth error (1/s).
const TURN_GAIN: f64 = 2.0;

use std::process::ExitCode;
use std::time::{Duration, Instant};

use multibot_control::{
    Feedback, FollowStatus, MotionReference, PathFollower, Pose2, TeleopReference, WheelTorqueLoop,
};
use multibot_msgs::builtin_interfaces::Time;
use multibot_msgs::geometry_msgs::{
    Pose, PoseStamped, PoseWithCovarianceStamped, Twist, TwistStamped, Vector3,
};
use multibot_msgs::multibot_msgs::NavigationStatus;
use multibot_msgs::nav_msgs::{OccupancyGrid, Odometry, Path};
use multibot_msgs::sensor_msgs::LaserScan;
use multibot_msgs::std_msgs::{Float64MultiArray, Header, MultiArrayDimension, MultiArrayLayout};
use multibot_ros::PublishOrWarn;
use multibot_ros::{qos, Clock, RosNode, StampGate, Warnings};
use nalgebra::Isometry2;
use ros2_client::Publisher;

use config::{Config, Mode, PoseType};
use nav::{NavGlue, NavPublishers};

/// Labels of the `tracking_error` entries.
const ERROR_LABELS: [&str; 7] = [
    "cross_track_m",
    "azimuth_error_rad",
    "velocity_error_mps",
    "velocity_s",
    "azimuth_s",
    "effort_right_nm",
    "effort_left_nm",
];

fn pose2(p: &Pose) -> Pose2 {
    let iso: Isometry2<f64> = p.into();
    Pose2 {
        x: iso.translation.x,
        y: iso.translation.y,
        theta: iso.rotation.angle(),
    }
}

struct Node {
    cfg: Config,
    loops: WheelTorqueLoop,
    follower: PathFollower,
    teleop: TeleopReference,
    /// Latest teleop command (v, w) and its stamp (s).
    teleop_cmd: Option<(f64, f64, f64)>,
    /// Latest pose (stamp s, pose, frame).
    pose: Option<(f64, Pose2, String)>,
    /// Time (s) of the previous control update.
    last_update: Option<f64>,
    /// Latest odometry stamp (s, message time) and its wall-clock arrival.
    last_odom: Option<(f64, Instant)>,
    /// The robot was stopped for stale feedback (zero effort sent once).
    stopped: bool,
    cross_track: f64,
    effort: Option<Publisher<Float64MultiArray>>,
    cmd_vel: Option<Publisher<TwistStamped>>,
    errors: Publisher<Float64MultiArray>,
    warnings: Warnings,
    /// The navigation layer (`local_planner: dwa`).
    nav: Option<NavGlue>,
    /// The navigation layer's (v, w) through the torque loops.
    nav_reference: TeleopReference,
    /// Its last command (for `cmd_vel` in kinematic mode).
    nav_cmd: Option<(f64, f64)>,
    /// Latest message time seen (s).
    now: f64,
    clock: Clock,
    /// Odometry stamps (`multibot_ros::stamps`): the loops restart only when the clock
    /// went back, never on one message.
    odom_stamps: StampGate,
}

impl Node {
    fn frame_ok(&mut self, frame: &str, what: &str) -> bool {
        let pose_frame = self.pose.as_ref().map(|p| p.2.clone()).unwrap_or_default();
        if frame.is_empty() || pose_frame.is_empty() || frame == pose_frame {
            return true;
        }
        self.warnings.warn(
            "frame",
            format!(
                "{what} in frame '{frame}' refused: the pose ('{}') is in '{pose_frame}'",
                self.cfg.pose_topic
            ),
        );
        false
    }

    fn on_plan(&mut self, m: Path) {
        if !self.frame_ok(&m.header.frame_id, "plan") {
            return;
        }
        let pts: Vec<(f64, f64)> = m
            .poses
            .iter()
            .map(|p| (p.pose.position.x, p.pose.position.y))
            .collect();
        if pts.is_empty() {
            // An empty plan is a stop (a planner with nothing left to do, a cancel).
            self.follower.clear();
            if let Some(n) = &mut self.nav {
                n.nav.clear_path();
            }
            self.teleop_cmd = None;
            log::info!("empty plan: stopping");
            return;
        }
        if let Some(n) = &mut self.nav {
            match n.nav.set_path(&pts, self.now) {
                Ok(()) => {
                    self.teleop_cmd = None;
                    log::info!(
                        "following a path of {} points (navigation layer)",
                        pts.len()
                    );
                }
                Err(e) => {
                    n.nav.clear_path();
                    self.warnings
                        .warn("plan", format!("plan refused ({e}): stopping"));
                }
            }
            return;
        }
        match self.follower.set_path(&pts) {
            Ok(()) => {
                self.teleop_cmd = None;
                log::info!("following a path of {} points", pts.len());
            }
            Err(e) => {
                self.follower.clear();
                self.warnings
                    .warn("plan", format!("plan refused ({e}): stopping"));
            }
        }
    }

    fn on_goal(&mut self, m: PoseStamped) {
        if !self.frame_ok(&m.header.frame_id, "goal") {
            return;
        }
        let g = (m.pose.position.x, m.pose.position.y);
        // A planner publishes its goal beside its plan: the plan's own end is not a new
        // goal (driving straight to it would cut through walls).
        let current = match &self.nav {
            Some(n) => n.nav.follower().path().to_vec(),
            None => self.follower.path().to_vec(),
        };
        if let Some(end) = current.last() {
            if current.len() > 1 && (end.0 - g.0).hypot(end.1 - g.1) < 1e-3 {
                return;
            }
        }
        if let Some(n) = &mut self.nav {
            match n.nav.set_path(&[g], self.now) {
                Ok(()) => self.teleop_cmd = None,
                Err(e) => {
                    n.nav.clear_path();
                    self.warnings
                        .warn("goal", format!("goal refused ({e}): stopping"));
                }
            }
            return;
        }
        match self.follower.set_goal(g) {
            Ok(()) => self.teleop_cmd = None,
            Err(e) => {
                self.follower.clear();
                self.warnings
                    .warn("goal", format!("goal refused ({e}): stopping"));
            }
        }
    }

    /// A user's goal (RViz's or Foxglove's "2D Goal Pose", `ros2 topic pub`): planned on the
    /// map (`map_topic`) by the global planner and followed through the navigation layer;
    /// without a map, or without the navigation layer, driven to in a straight line as a
    /// `goal`. The goal's heading is not taken (arrival is a position).
    fn on_goal_pose(&mut self, m: PoseStamped) {
        if !self.frame_ok(&m.header.frame_id, "goal_pose") {
            return;
        }
        let g = (m.pose.position.x, m.pose.position.y);
        let planned = match (&self.nav, &self.pose) {
            (Some(n), Some((_, p, _))) => n.nav.map().map(|map| {
                multibot_control::nav::global::plan(
                    &self.cfg.global_planner,
                    map,
                    self.cfg.robot_radius,
                    (p.x, p.y),
                    g,
                )
            }),
            _ => None,
        };
        match planned {
            Some(Ok(path)) => {
                let len: f64 = path
                    .windows(2)
                    .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
                    .sum();
                let n = self.nav.as_mut().expect("planned with it");
                match n.nav.set_path(&path, self.now) {
                    Ok(()) => {
                        self.teleop_cmd = None;
                        log::info!(
                            "goal_pose ({:.2}, {:.2}): planned {len:.1} m on the map, {} points",
                            g.0,
                            g.1,
                            path.len()
                        );
                    }
                    Err(e) => {
                        n.nav.clear_path();
                        self.warnings
                            .warn("goal_pose", format!("goal_pose refused ({e}): stopping"));
                    }
                }
            }
            Some(Err(e)) => self.warnings.warn(
                "goal_pose",
                format!(
                    "goal_pose ({:.2}, {:.2}) not planned: {e}; the robot keeps what it was doing",
                    g.0, g.1
                ),
            ),
            None => {
                self.warnings.warn(
                    "goal_pose: straight",
                    if self.nav.is_none() {
                        "goal_pose without the navigation layer (local_planner): driven to in a straight line"
                    } else {
                        "goal_pose before a map (map_topic) or a pose: driven to in a straight line"
                    },
                );
                self.on_goal(m);
            }
        }
    }

    fn on_cmd_vel(&mut self, m: TwistStamped) {
        // Stamped in the feedback's time (message time), whatever the node clock is.
        let now = self.last_odom.map(|(t, _)| t).unwrap_or(0.0);
        let (v, w) = (m.twist.linear.x, m.twist.angular.z);
        if !(v.is_finite() && w.is_finite()) {
            self.teleop_cmd = None;
            self.warnings
                .warn("cmd_vel", "non-finite cmd_vel reference: stopping");
            return;
        }
        if self.teleop_cmd.is_none() {
            self.teleop.reset();
        }
        self.follower.clear();
        if let Some(n) = &mut self.nav {
            n.nav.clear_path();
        }
        self.teleop_cmd = Some((v, w, now));
    }

    fn on_pose(&mut self, t: f64, p: Pose2, frame: &str) {
        if multibot_control::check_pose(&p).is_err() {
            self.warnings.warn("pose", "non-finite pose ignored");
            return;
        }
        if let Some((_, last, _)) = &self.pose {
            let jump = ((p.x - last.x).powi(2) + (p.y - last.y).powi(2)).sqrt();
            if jump > self.cfg.pose_jump {
                self.warnings.warn(
                    "jump",
                    format!("pose jumped {jump:.2} m: holding, loops restarted"),
                );
                self.loops.reset();
                self.last_update = None;
                self.pose = Some((t, p, frame.to_string()));
                if let Some(n) = &mut self.nav {
                    n.reset();
                    n.on_pose(t, p, frame, self.cfg.pose_topic == "odom");
                }
                self.send_stop();
                return;
            }
        }
        self.pose = Some((t, p, frame.to_string()));
        let same = self.cfg.pose_topic == "odom";
        if let Some(n) = &mut self.nav {
            n.on_pose(t, p, frame, same);
        }
    }

    fn on_scan(&mut self, m: LaserScan) {
        let Some((_, p, _)) = self.pose.clone() else {
            return;
        };
        if let Some(n) = &mut self.nav {
            let now = n.current(p);
            n.on_scan(&m, now, &mut self.warnings);
        }
    }

    fn on_map(&mut self, m: OccupancyGrid) {
        if !self.frame_ok(&m.header.frame_id, "map") {
            return;
        }
        if let Some(n) = &mut self.nav {
            n.on_map(&m, &mut self.warnings);
        }
    }

    fn on_status(&mut self, robot: &str, m: NavigationStatus) {
        if let Some(n) = &mut self.nav {
            n.on_status(robot, &m, self.now, &mut self.warnings);
        }
    }

    /// Whether a plan is being followed (by the navigation layer or the follower).
    fn moving(&self) -> bool {
        match &self.nav {
            Some(n) => n.nav.follower().status() == FollowStatus::Following,
            None => self.follower.status() == FollowStatus::Following,
        }
    }

    fn on_odom(&mut self, m: Odometry) {
        let t = m.header.stamp.as_secs_f64();
        if !self
            .odom_stamps
            .admit(t, self.clock.reading(), "odometry", &mut self.warnings)
        {
            return;
        }
        if self.last_odom.is_some_and(|(last, _)| t < last - 1.0) {
            // A simulator reset or restart: nothing from before it holds (a teleop
            // reference stamped then would otherwise look fresh until time caught up).
            self.warnings.warn(
                "time back",
                "odometry time went back (a simulator reset?): loops restarted",
            );
            self.teleop_cmd = None;
            self.last_update = None;
            self.loops.reset();
            if let Some(n) = &mut self.nav {
                n.reset();
            }
        }
        if t.is_finite() {
            self.now = t;
            if let Some(n) = &mut self.nav {
                n.on_odom(t, pose2(&m.pose.pose));
            }
        }
        if self.cfg.pose_topic == "odom" {
            self.on_pose(t, pose2(&m.pose.pose), &m.header.frame_id.clone());
        }
        let (v, w) = (m.twist.twist.linear.x, m.twist.twist.angular.z);
        if !(v.is_finite() && w.is_finite() && t.is_finite()) {
            self.warnings.warn("odom", "non-finite odometry ignored");
            return;
        }
        self.last_odom = Some((t, Instant::now()));
        self.control(t, v, w);
    }

    fn control(&mut self, t: f64, v: f64, w: f64) {
        let Some((pose_t, pose, _)) = self.pose.clone() else {
            return;
        };
        if t - pose_t > self.cfg.feedback_timeout {
            self.warnings.warn(
                "stale pose",
                format!(
                    "pose '{}' is {:.2} s old: stopped",
                    self.cfg.pose_topic,
                    t - pose_t
                ),
            );
            self.send_stop();
            self.last_update = None;
            return;
        }
        let dt = match self.last_update {
            Some(last) if t > last && t - last <= self.cfg.feedback_timeout => t - last,
            _ => {
                // First sample, a clock jump or a long gap: restart the loops.
                self.last_update = Some(t);
                self.loops.reset();
                return;
            }
        };
        self.last_update = Some(t);
        let feedback = Feedback {
            v,
            yaw_rate: w,
            azimuth: pose.theta,
        };
        let reference = match self.teleop_cmd {
            Some((tv, tw, stamp)) if t - stamp <= self.cfg.reference_timeout => {
                self.cross_track = 0.0;
                self.teleop.update(tv, tw, pose.theta, dt)
            }
            stale => {
                if stale.is_some() {
                    self.teleop_cmd = None;
                    self.warnings
                        .warn("teleop", "cmd_vel reference stale: stopping");
                }
                self.nav_cmd = None;
                // The navigation layer steps even when idle: its status keeps going out
                // (teammates and tools see an idle robot too) and its costmap stays current.
                let nav_out = self.nav.as_mut().map(|n| {
                    let now = n.current(pose);
                    let following = n.nav.follower().status() != FollowStatus::Idle;
                    let out = n.step(t, now, &mut self.warnings);
                    let cross = multibot_control::nav::dwa::distance_to_path(
                        (now.x, now.y),
                        n.nav.follower().path(),
                    );
                    (following, out, cross)
                });
                match nav_out {
                    Some((true, out, cross)) => {
                        self.cross_track = if cross.is_finite() { cross } else { 0.0 };
                        self.nav_cmd = Some((out.v, out.w));
                        self.nav_reference.update(out.v, out.w, pose.theta, dt)
                    }
                    _ => {
                        self.nav_reference.reset();
                        self.follower.update(&pose).map(|o| {
                            self.cross_track = o.cross_track;
                            o.reference
                        })
                    }
                }
            }
        };
        let reference: MotionReference = match reference {
            Ok(r) => r,
            Err(e) => {
                self.warnings
                    .warn("reference", format!("no reference ({e}): stopping"));
                self.send_stop();
                return;
            }
        };
        self.stopped = false;
        let idle = self.teleop_cmd.is_none() && !self.moving();
        let stamp = Time::from_secs_f64(t);
        if let Some(p) = &self.cmd_vel {
            let (v, w) = if idle {
                (0.0, 0.0)
            } else if let Some(cmd) = self.nav_cmd {
                cmd
            } else if reference.v == 0.0 {
                // Turning in place towards the path: the follower's yaw rate is v * kappa = 0
                // there, so the azimuth error sets the rate (the dynamic mode's azimuth loop
                // does this on its own).
                let err = multibot_control::wrap_angle(reference.azimuth - pose.theta);
                let w_max = self.cfg.follower.max_yaw_rate;
                (0.0, (TURN_GAIN * err).clamp(-w_max, w_max))
            } else {
                (reference.v, reference.yaw_rate)
            };
            p.publish_or_warn("cmd_vel", twist(stamp.clone(), v, w));
            self.publish_errors(stamp, [0.0, 0.0]);
            return;
        }
        match self.loops.update(&reference, &feedback, dt) {
            Ok(e) => {
                let u = e.as_array();
                if let Some(p) = &self.effort {
                    p.publish_or_warn("wheel_effort", effort_msg(u));
                }
                self.publish_errors(stamp, u);
            }
            Err(e) => self
                .warnings
                .warn("loops", format!("control step skipped: {e}")),
        }
    }

    fn publish_errors(&self, stamp: Time, u: [f64; 2]) {
        let s = self.loops.signals();
        let data = vec![
            self.cross_track,
            s.azimuth_error,
            s.velocity_error,
            s.velocity_s,
            s.azimuth_s,
            u[0],
            u[1],
        ];
        let _ = stamp; // Float64MultiArray has no header; the entries are per control step.
        let layout = MultiArrayLayout {
            dim: ERROR_LABELS
                .iter()
                .map(|l| MultiArrayDimension {
                    label: l.to_string(),
                    size: 1,
                    stride: 1,
                })
                .collect(),
            data_offset: 0,
        };
        self.errors
            .publish_or_warn("tracking_error", Float64MultiArray { layout, data });
    }

    /// Zero effort (or zero velocity), once per stop.
    fn send_stop(&mut self) {
        if self.stopped {
            return;
        }
        self.stopped = true;
        if let Some(p) = &self.effort {
            p.publish_or_warn("wheel_effort", effort_msg([0.0, 0.0]));
        }
        if let Some(p) = &self.cmd_vel {
            p.publish_or_warn("cmd_vel", twist(Time::default(), 0.0, 0.0));
        }
    }

    /// Watchdog: stop when odometry stopped arriving (wall clock: a stopped or paused
    /// simulator also stops its clock).
    fn watchdog(&mut self) {
        if let Some((_, arrived)) = self.last_odom {
            let silent = arrived.elapsed().as_secs_f64();
            if silent > self.cfg.feedback_timeout && !self.stopped {
                log::warn!("no odometry for {silent:.2} s: stopped");
                self.send_stop();
                self.last_update = None;
            }
        }
    }
}

fn effort_msg(u: [f64; 2]) -> Float64MultiArray {
    Float64MultiArray {
        layout: MultiArrayLayout::default(),
        data: u.to_vec(),
    }
}

fn twist(stamp: Time, v: f64, w: f64) -> TwistStamped {
    TwistStamped {
        header: Header::new(stamp, ""),
        twist: Twist {
            linear: Vector3 {
                x: v,
                y: 0.0,
                z: 0.0,
            },
            angular: Vector3 {
                x: 0.0,
                y: 0.0,
                z: w,
            },
        },
    }
}

async fn run(mut ros: RosNode<Config>) -> anyhow::Result<()> {
    let cfg = ros.config();
    let dynamic = cfg.mode == Mode::Dynamic;
    let mut odom = ros.subscription::<Odometry>("odom", qos::reliable(10))?;
    let mut plan = ros.subscription::<Path>("plan", qos::latched())?;
    let mut goal = ros.subscription::<PoseStamped>("goal", qos::reliable(10))?;
    let mut goal_pose = ros.subscription::<PoseStamped>("goal_pose", qos::reliable(10))?;
    let mut teleop = if dynamic {
        Some(ros.subscription::<TwistStamped>("cmd_vel", qos::reliable(10))?)
    } else {
        None
    };
    let separate_pose = cfg.pose_topic != "odom";
    let mut pose_odom = if separate_pose && cfg.pose_type == PoseType::Odometry {
        Some(ros.subscription::<Odometry>(&cfg.pose_topic, qos::reliable(10))?)
    } else {
        None
    };
    let mut pose_cov = if separate_pose && cfg.pose_type == PoseType::PoseWithCovariance {
        Some(ros.subscription::<PoseWithCovarianceStamped>(&cfg.pose_topic, qos::reliable(10))?)
    } else {
        None
    };
    let nav_on = cfg.dwa();
    let mut scan = if nav_on {
        Some(ros.subscription::<LaserScan>("scan", qos::best_effort(2))?)
    } else {
        None
    };
    let mut map = if nav_on && !cfg.map_topic.is_empty() {
        Some(ros.subscription::<OccupancyGrid>(&cfg.map_topic, qos::latched())?)
    } else {
        None
    };
    let team = if nav_on { cfg.team.clone() } else { vec![] };
    let mut statuses = ros.subscribe_each::<NavigationStatus>(
        &team,
        |robot| format!("/{robot}/nav/status"),
        qos::reliable(10),
    )?;
    let nav = if nav_on {
        let navigator = multibot_control::nav::Navigator::new(&ros.robot_name(), cfg.navigator())?;
        Some(NavGlue::new(
            navigator,
            cfg.laser_offset_x,
            NavPublishers {
                status: ros.publisher("nav/status", qos::reliable(10))?,
                local_plan: ros.publisher("local_plan", qos::reliable(1))?,
                costmap: ros.publisher("local_costmap", qos::reliable(1))?,
            },
        ))
    } else {
        None
    };
    let mut node = Node {
        nav,
        nav_reference: TeleopReference::new(cfg.follower.max_yaw_rate.max(0.5))?,
        nav_cmd: None,
        now: 0.0,
        clock: ros.clock(),
        odom_stamps: StampGate::default(),
        loops: WheelTorqueLoop::new(cfg.loops())?,
        follower: PathFollower::new(cfg.follower.clone())?,
        teleop: TeleopReference::new(cfg.follower.max_yaw_rate.max(0.5))?,
        teleop_cmd: None,
        pose: None,
        last_update: None,
        last_odom: None,
        stopped: false,
        cross_track: 0.0,
        effort: if dynamic {
            Some(ros.publisher("wheel_effort", qos::reliable(10))?)
        } else {
            None
        },
        cmd_vel: if dynamic {
            None
        } else {
            Some(ros.publisher("cmd_vel", qos::reliable(10))?)
        },
        errors: ros.publisher("tracking_error", qos::reliable(10))?,
        warnings: Warnings::default(),
        cfg: cfg.clone(),
    };
    log::info!(
        "{} control, {} mode, pose from '{}', {}",
        node.cfg.controller.name(),
        node.cfg.mode,
        node.cfg.pose_topic,
        if nav_on {
            format!("navigation layer (dwa; team {:?})", node.cfg.team)
        } else {
            "pure pursuit".to_string()
        }
    );
    let mut watchdog = tokio::time::interval(Duration::from_millis(100));
    // Optional subscriptions as futures that never complete when absent.
    async fn next<M: multibot_msgs::RosMessage>(s: &mut Option<multibot_ros::Subscriber<M>>) -> M {
        match s {
            Some(s) => s.recv().await,
            None => std::future::pending().await,
        }
    }
    loop {
        tokio::select! {
            m = odom.recv() => node.on_odom(m),
            m = plan.recv() => node.on_plan(m),
            m = goal.recv() => node.on_goal(m),
            m = goal_pose.recv() => node.on_goal_pose(m),
            m = next(&mut teleop) => node.on_cmd_vel(m),
            m = next(&mut pose_odom) => node.on_pose(m.header.stamp.as_secs_f64(), pose2(&m.pose.pose), &m.header.frame_id),
            m = next(&mut pose_cov) => node.on_pose(m.header.stamp.as_secs_f64(), pose2(&m.pose.pose), &m.header.frame_id),
            m = next(&mut scan) => node.on_scan(m),
            m = next(&mut map) => node.on_map(m),
            Some((r, m)) = statuses.recv() => node.on_status(&r, *m),
            _ = watchdog.tick() => node.watchdog(),
        }
    }
}

fn main() -> ExitCode {
    multibot_ros::run("controller", |node: RosNode<Config>| run(node))
}

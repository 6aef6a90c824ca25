//! The controller node's navigation glue: scans into the local costmap, the team map as
//! its static layer, teammates' `nav/status` (checked: frame, finiteness, age), the pose
//! kept current between pose messages by odometry, and `nav/status`, `local_plan`,
//! `local_costmap` out. The algorithm is `multibot_control::nav::Navigator`.

use std::collections::{BTreeMap, VecDeque};

use multibot_control::nav::{
    safety::scan_points, NavInput, NavOutput, NavState, Navigator, ScanPose, StaticMap, Teammate,
};
use multibot_control::Pose2;
use multibot_msgs::builtin_interfaces::Time;
use multibot_msgs::geometry_msgs::{Point, Pose, PoseStamped};
use multibot_msgs::multibot_msgs::NavigationStatus;
use multibot_msgs::nav_msgs::{MapMetaData, OccupancyGrid, Path};
use multibot_msgs::sensor_msgs::LaserScan;
use multibot_msgs::std_msgs::Header;
use multibot_ros::PublishOrWarn;
use multibot_ros::Warnings;
use nalgebra::Isometry2;
use ros2_client::Publisher;

/// Occupancy values at or above this are obstacles in the static layer (map_server's
/// `occupied_thresh` 0.65).
const OCCUPIED: i8 = 65;
/// `nav/status` and `local_plan` period (s of message time).
const STATUS_PERIOD: f64 = 0.05;
/// `local_costmap` period (s of message time): 2 Hz, Nav2's publish rate.
const COSTMAP_PERIOD: f64 = 0.5;

fn iso(p: Pose2) -> Isometry2<f64> {
    Isometry2::new(nalgebra::Vector2::new(p.x, p.y), p.theta)
}

fn pose2(i: &Isometry2<f64>) -> Pose2 {
    Pose2 {
        x: i.translation.x,
        y: i.translation.y,
        theta: i.rotation.angle(),
    }
}

/// Publishers of the navigation layer.
pub struct NavPublishers {
    pub status: Publisher<NavigationStatus>,
    pub local_plan: Publisher<Path>,
    pub costmap: Publisher<OccupancyGrid>,
}

/// The glue (see the module docs).
pub struct NavGlue {
    pub nav: Navigator,
    laser_offset_x: f64,
    teammates: BTreeMap<String, Teammate>,
    /// Frame of each teammate's status (checked against the pose's at use).
    frames: BTreeMap<String, String>,
    scan_points: Vec<(f64, f64)>,
    /// Recent odometry poses (stamp, pose in the odom frame).
    odom: VecDeque<(f64, Pose2)>,
    /// map_from_odom from the latest pose message (identity when the pose is odometry's).
    correction: Option<Isometry2<f64>>,
    frame: String,
    last_status: f64,
    last_costmap: f64,
    last_event: String,
    pubs: NavPublishers,
}

impl NavGlue {
    pub fn new(nav: Navigator, laser_offset_x: f64, pubs: NavPublishers) -> NavGlue {
        NavGlue {
            nav,
            laser_offset_x,
            teammates: BTreeMap::new(),
            frames: BTreeMap::new(),
            scan_points: vec![],
            odom: VecDeque::new(),
            correction: None,
            frame: String::new(),
            last_status: f64::NEG_INFINITY,
            last_costmap: f64::NEG_INFINITY,
            last_event: String::new(),
            pubs,
        }
    }

    /// Time went back or the pose jumped: forget what depends on the old time line.
    pub fn reset(&mut self) {
        self.nav.reset();
        self.odom.clear();
        self.correction = None;
        self.last_status = f64::NEG_INFINITY;
        self.last_costmap = f64::NEG_INFINITY;
    }

    /// An odometry pose (odom frame) at `t`.
    pub fn on_odom(&mut self, t: f64, p: Pose2) {
        if multibot_control::check_pose(&p).is_err() || !t.is_finite() {
            return;
        }
        if self.odom.back().is_some_and(|(last, _)| t < *last) {
            self.odom.clear();
        }
        self.odom.push_back((t, p));
        while self.odom.front().is_some_and(|(first, _)| t - first > 2.0) {
            self.odom.pop_front();
        }
    }

    /// The odometry pose nearest to `t` (within 0.2 s).
    fn odom_at(&self, t: f64) -> Option<Pose2> {
        self.odom
            .iter()
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
            .filter(|(s, _)| (s - t).abs() <= 0.2)
            .map(|(_, p)| *p)
    }

    /// A map-frame pose at `t` (from the pose topic): the map -> odom correction.
    pub fn on_pose(&mut self, t: f64, p: Pose2, frame: &str, same_as_odom: bool) {
        self.frame = frame.to_string();
        if same_as_odom {
            self.correction = Some(Isometry2::identity());
            return;
        }
        if let Some(o) = self.odom_at(t) {
            self.correction = Some(iso(p) * iso(o).inverse());
        }
    }

    /// The current map-frame pose: the newest odometry through the correction, else the
    /// last pose message's.
    pub fn current(&self, fallback: Pose2) -> Pose2 {
        match (self.correction, self.odom.back()) {
            (Some(c), Some((_, o))) => pose2(&(c * iso(*o))),
            _ => fallback,
        }
    }

    /// A scan: into the costmap at the current pose (the laser `laser_offset_x` ahead of
    /// the base), and its near returns for the safety layer.
    pub fn on_scan(&mut self, m: &LaserScan, pose: Pose2, warnings: &mut Warnings) {
        let (amin, inc) = (m.angle_min as f64, m.angle_increment as f64);
        if !(amin.is_finite() && inc.is_finite() && (m.range_max as f64).is_finite())
            || m.ranges.is_empty()
        {
            warnings.warn(
                "scan",
                "scan with a non-finite angle or range limit, or no beams: ignored",
            );
            return;
        }
        let expected =
            ((m.angle_max - m.angle_min) / m.angle_increment.max(1e-9)).round() as i64 + 1;
        if inc > 0.0 && (expected - m.ranges.len() as i64).abs() > 1 {
            warnings.warn(
                "scan",
                format!(
                    "scan has {} ranges but its angles say {expected}: ignored",
                    m.ranges.len()
                ),
            );
            return;
        }
        let off = self.laser_offset_x;
        let sp = ScanPose {
            x: pose.x + off * pose.theta.cos(),
            y: pose.y + off * pose.theta.sin(),
            yaw: pose.theta,
        };
        self.nav.costmap_mut().add_scan(
            sp,
            amin,
            inc,
            &m.ranges,
            m.range_min as f64,
            m.range_max as f64,
        );
        self.scan_points = scan_points(&m.ranges, amin, inc, off, m.range_max as f64);
    }

    /// The team map as the static layer.
    pub fn on_map(&mut self, m: &OccupancyGrid, warnings: &mut Warnings) {
        let info = &m.info;
        let q = &info.origin.orientation;
        let rotated = q.z.abs() > 1e-6 || q.x.abs() > 1e-6 || q.y.abs() > 1e-6;
        let map = StaticMap {
            width: info.width as usize,
            height: info.height as usize,
            resolution: info.resolution as f64,
            origin: (info.origin.position.x, info.origin.position.y),
            occupied: m.data.iter().map(|&v| v >= OCCUPIED).collect(),
        };
        if rotated {
            warnings.warn(
                "map",
                "map with a rotated origin ignored (static layer unchanged)",
            );
            return;
        }
        match map.validate() {
            Ok(()) => self.nav.set_map(Some(map)),
            Err(e) => warnings.warn("map", format!("map ignored: {e}")),
        }
    }

    /// A teammate's `nav/status` at my time `now`: kept only if valid, in my pose's frame
    /// and not older than `stale_after` (nor from the future), so that a bad message never
    /// replaces a good one; its age is checked again at use (a teammate that went silent).
    pub fn on_status(
        &mut self,
        robot: &str,
        m: &NavigationStatus,
        now: f64,
        warnings: &mut Warnings,
    ) {
        let Some(state) = NavState::from_code(m.state) else {
            warnings.warn(
                &format!("team {robot}"),
                format!(
                    "{robot}'s nav/status has an unknown state {}: ignored",
                    m.state
                ),
            );
            return;
        };
        let p: Isometry2<f64> = (&m.pose).into();
        let t = Teammate {
            name: robot.to_string(),
            stamp: m.header.stamp.as_secs_f64(),
            x: m.pose.position.x,
            y: m.pose.position.y,
            yaw: p.rotation.angle(),
            radius: m.radius,
            speed: m.speed,
            priority: m.priority,
            state,
            other: m.other.clone(),
            path_ahead: m.path_ahead.iter().map(|q| (q.x, q.y)).collect(),
        };
        if let Some(why) = t.invalid() {
            warnings.warn(
                &format!("team {robot}"),
                format!("{robot}'s nav/status ignored: {why}"),
            );
            return;
        }
        if m.robot != robot && !m.robot.is_empty() {
            warnings.warn(
                &format!("team name {robot}"),
                format!("{robot}'s nav/status names '{}': taken as {robot}", m.robot),
            );
        }
        let frame = m.header.frame_id.as_str();
        if !self.frame.is_empty() && frame != self.frame {
            warnings.warn(
                &format!("team frame {robot}"),
                format!(
                    "{robot}'s nav/status is in frame '{frame}', not '{}': ignored",
                    self.frame
                ),
            );
            return;
        }
        let stale = self.nav.config().team.stale_after;
        let age = now - t.stamp;
        if now > 0.0 && !(-stale..=stale).contains(&age) {
            warnings.warn(
                &format!("team age {robot}"),
                format!("{robot}'s nav/status is {age:.1} s old: ignored"),
            );
            return;
        }
        self.frames.insert(robot.to_string(), frame.to_string());
        self.teammates.insert(robot.to_string(), t);
    }

    /// The teammates fit for use at `t`: in my pose's frame, not older than `stale_after`
    /// nor from the future; the others are warned about (rate-limited) and left out.
    fn fresh(&self, t: f64, warnings: &mut Warnings) -> Vec<Teammate> {
        let stale = self.nav.config().team.stale_after;
        let mut out = vec![];
        for (name, m) in &self.teammates {
            let frame = self.frames.get(name).map(String::as_str).unwrap_or("");
            if !self.frame.is_empty() && frame != self.frame {
                warnings.warn(
                    &format!("team frame {name}"),
                    format!(
                        "{name}'s nav/status is in frame '{frame}', not '{}': ignored",
                        self.frame
                    ),
                );
                continue;
            }
            let age = t - m.stamp;
            if age > stale || age < -stale {
                warnings.warn(
                    &format!("team age {name}"),
                    format!("{name}'s nav/status is {age:.1} s old: ignored"),
                );
                continue;
            }
            out.push(m.clone());
        }
        out
    }

    /// One navigation step at `t` from `pose` (map frame): the command, and the status
    /// published when due.
    pub fn step(&mut self, t: f64, pose: Pose2, warnings: &mut Warnings) -> NavOutput {
        let mates = self.fresh(t, warnings);
        let out = self.nav.step(NavInput {
            t,
            pose,
            scan_points: &self.scan_points,
            teammates: &mates,
        });
        if let Some(e) = &out.event {
            log::info!("{e}");
            self.last_event = e.clone();
        }
        if t - self.last_status >= STATUS_PERIOD || out.event.is_some() || t < self.last_status {
            self.last_status = t;
            self.publish_status(t, pose, &out);
        }
        if t - self.last_costmap >= COSTMAP_PERIOD || t < self.last_costmap {
            self.last_costmap = t;
            self.publish_costmap(t);
        }
        out
    }

    fn header(&self, t: f64) -> Header {
        Header::new(Time::from_secs_f64(t), self.frame.clone())
    }

    fn publish_status(&mut self, t: f64, pose: Pose2, out: &NavOutput) {
        let s = self.nav.stats();
        let pt = |x: f64, y: f64| Point { x, y, z: 0.0 };
        let msg = NavigationStatus {
            header: self.header(t),
            robot: self.nav.name().to_string(),
            state: out.state.code(),
            other: out.other.clone(),
            message: self.last_event.clone(),
            pose: Pose::from(&iso(pose)),
            radius: self.nav.config().robot_radius,
            speed: out.v,
            yaw_rate: out.w,
            priority: self.nav.priority(),
            path_ahead: self.nav.path_ahead().iter().map(|p| pt(p.0, p.1)).collect(),
            trajectory: out.trajectory.iter().map(|p| pt(p.x, p.y)).collect(),
            recoveries: s.recoveries,
            yields: s.yields,
            safety_stops: s.safety_stops,
            distance: s.distance,
            stalled: s.stalled,
            longest_stall: s.longest_stall,
        };
        self.pubs.status.publish_or_warn("nav/status", msg);
        let poses = out
            .trajectory
            .iter()
            .map(|p| PoseStamped {
                header: self.header(t),
                pose: Pose::from(&iso(*p)),
            })
            .collect();
        self.pubs.local_plan.publish_or_warn(
            "local_plan",
            Path {
                header: self.header(t),
                poses,
            },
        );
    }

    fn publish_costmap(&mut self, t: f64) {
        let c = self.nav.costmap();
        let n = c.cells();
        let origin = c.window_origin();
        let data = c
            .occupancy()
            .iter()
            .map(|&o| if o { 100 } else { 0 })
            .collect();
        self.pubs.costmap.publish_or_warn(
            "local_costmap",
            OccupancyGrid {
                header: self.header(t),
                info: MapMetaData {
                    map_load_time: Time::from_secs_f64(t),
                    resolution: c.config().resolution as f32,
                    width: n as u32,
                    height: n as u32,
                    origin: Pose::from(&Isometry2::new(
                        nalgebra::Vector2::new(origin.0, origin.1),
                        0.0,
                    )),
                },
                data,
            },
        );
    }
}

//! `multibot_localizer`: one robot's position from landmark bearings and odometry, by
//! recursive total least squares and by a Kalman filter side by side (`multibot-localizer`).
//!
//! Subscribes `odom` (nav_msgs/Odometry) and `landmarks` (multibot_msgs/LandmarkBearings);
//! publishes `rtls/pose` and `kf/pose` (geometry_msgs/PoseWithCovarianceStamped, map frame)
//! after every camera frame and at `publish_rate` in message time between them, and
//! `map -> <odom frame>` on /tf from the estimator named by `tf_authority`. `initialpose`
//! (geometry_msgs/PoseWithCovarianceStamped, map frame: RViz's and Foxglove's "2D Pose
//! Estimate", relative as in Nav2) restarts both estimators at the given pose.

mod config;

use std::collections::HashMap;
use std::process::ExitCode;

use multibot_localizer::{Bearing, Estimate, Localizer, Method};
use multibot_msgs::builtin_interfaces::Time;
use multibot_msgs::geometry_msgs::{PoseWithCovariance, PoseWithCovarianceStamped};
use multibot_msgs::multibot_msgs::LandmarkBearings;
use multibot_msgs::nav_msgs::Odometry;
use multibot_msgs::std_msgs::Header;
use multibot_ros::tf::transform_stamped;
use multibot_ros::PublishOrWarn;
use multibot_ros::{qos, Clock, RosNode, StampGate, Warnings};
use nalgebra::{Isometry2, Vector2};
use ros2_client::Publisher;

use config::{Config, TfAuthority};

struct Node {
    cfg: Config,
    loc: Localizer,
    landmarks: HashMap<String, Vector2<f64>>,
    rtls: Publisher<PoseWithCovarianceStamped>,
    kf: Publisher<PoseWithCovarianceStamped>,
    tf: multibot_ros::tf::TfBroadcaster,
    odom_frame: String,
    last_odom: Option<Time>,
    last_publish: f64,
    stale_warned: bool,
    warnings: Warnings,
    clock: Clock,
    /// Odometry stamps (any older stamp restarts the estimators: none is taken without
    /// evidence, see `multibot_ros::stamps`).
    odom_stamps: StampGate,
}

impl Node {
    fn configure(&mut self, cfg: Config) -> anyhow::Result<()> {
        self.loc = Localizer::new(cfg.localizer())?;
        self.landmarks = cfg
            .landmark_ids
            .iter()
            .zip(cfg.landmark_x.iter().zip(&cfg.landmark_y))
            .map(|(id, (x, y))| (id.clone(), Vector2::new(*x, *y)))
            .collect();
        self.cfg = cfg;
        Ok(())
    }

    fn on_odom(&mut self, m: Odometry) {
        let t = m.header.stamp.as_secs_f64();
        if !multibot_ros::frame_ok(
            &m.header.frame_id,
            &self.odom_frame,
            "odometry",
            &mut self.warnings,
        ) {
            return;
        }
        if !self
            .odom_stamps
            .admit(t, self.clock.reading(), "odometry", &mut self.warnings)
        {
            return;
        }
        let pose: Isometry2<f64> = (&m.pose.pose).into();
        match self.loc.on_odometry(t, pose) {
            Ok(true) => self.warnings.warn(
                "reset",
                "odometry time went back (a reset?): estimates restarted",
            ),
            Ok(false) => {}
            Err(e) => {
                self.warnings.warn("odom", format!("odometry ignored: {e}"));
                return;
            }
        }
        self.last_odom = Some(m.header.stamp);
        if let Some((fix, _)) = self.loc.last_fix() {
            if t - fix > self.cfg.stale_timeout && !self.stale_warned {
                log::warn!(
                    "no usable landmark bearing for {:.1} s: the covariance grows with the odometry drift",
                    t - fix
                );
                self.stale_warned = true;
            }
        }
        if t - self.last_publish >= 1.0 / self.cfg.publish_rate - 1e-9 || t < self.last_publish {
            self.publish();
        }
    }

    fn on_bearings(&mut self, m: LandmarkBearings) {
        let mut unknown = Vec::new();
        // One bearing per landmark and frame: a camera sees a landmark once, and a frame
        // repeating one (a corrupted or replayed message: thousands of rows from one
        // landmark) would outweigh every real frame in the least squares.
        let mut seen = std::collections::HashSet::new();
        let mut duplicates = 0usize;
        let bearings: Vec<Bearing> = m
            .bearings
            .iter()
            .filter_map(|b| {
                // (Non-finite ones go on to be reported as such by the library.)
                if b.bearing.is_finite() && !seen.insert(b.id.as_str()) {
                    duplicates += 1;
                    return None;
                }
                let landmark = if self.landmarks.is_empty() {
                    Vector2::new(b.map_position.x, b.map_position.y)
                } else if let Some(p) = self.landmarks.get(&b.id) {
                    *p
                } else {
                    unknown.push(b.id.clone());
                    return None;
                };
                // A uniform error of half-width k has standard deviation k / sqrt 3.
                let stddev = if b.noise_model
                    == multibot_msgs::multibot_msgs::LandmarkBearing::NOISE_UNIFORM
                {
                    b.bearing_error / 3f64.sqrt()
                } else {
                    b.bearing_error
                };
                Some(Bearing {
                    landmark,
                    bearing: b.bearing,
                    stddev: if stddev.is_finite() && stddev >= 0.0 {
                        stddev
                    } else {
                        0.0
                    },
                })
            })
            .collect();
        if duplicates > 0 {
            self.warnings.warn(
                "duplicates",
                format!("{duplicates} repeated bearings to one landmark in a frame skipped"),
            );
        }
        if !unknown.is_empty() {
            self.warnings.warn(
                "unknown",
                format!(
                    "bearings to unknown landmarks skipped: {}",
                    unknown.join(", ")
                ),
            );
        }
        let t = m.header.stamp.as_secs_f64();
        match self.loc.on_bearings(t, &bearings) {
            Ok(r) => {
                if !r.skipped.is_empty() {
                    // At most a few reasons: a frame of thousands of bad bearings must not
                    // make a line of hundreds of kilobytes.
                    let more = r.skipped.len().saturating_sub(5);
                    self.warnings.warn(
                        "skipped",
                        format!(
                            "bearings skipped: {}{}",
                            r.skipped[..r.skipped.len().min(5)].join("; "),
                            if more > 0 {
                                format!("; and {more} more")
                            } else {
                                String::new()
                            }
                        ),
                    );
                }
                if r.used > 0 {
                    self.stale_warned = false;
                    self.publish();
                }
            }
            Err(e) => {
                let key = match e {
                    multibot_localizer::Error::NoOdometry => "frame: no odometry",
                    multibot_localizer::Error::OutsideHistory { .. } => "frame: outside",
                    _ => "frame",
                };
                self.warnings
                    .warn(key, format!("landmark frame ignored: {e}"))
            }
        }
    }

    /// A pose given from outside (RViz's or Foxglove's "2D Pose Estimate" on the robot's
    /// `initialpose`, as Nav2's AMCL takes it): both estimators restart there
    /// ([`Localizer::set_pose`]) and the estimates go out at once. A pose in another frame
    /// than `map_frame`, NaN, a covariance with a negative diagonal or a quaternion that is
    /// no rotation is refused with a warning and changes nothing.
    fn on_initial_pose(&mut self, m: PoseWithCovarianceStamped) {
        if m.header.frame_id != self.cfg.map_frame {
            self.warnings.warn(
                "initialpose frame",
                format!(
                    "initialpose in frame '{}' ignored: it must be in '{}'",
                    m.header.frame_id, self.cfg.map_frame
                ),
            );
            return;
        }
        let q = &m.pose.pose.orientation;
        let norm = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
        if norm.is_nan() || (norm - 1.0).abs() >= 0.1 {
            self.warnings.warn(
                "initialpose",
                format!(
                    "initialpose ignored: its orientation quaternion has norm {norm:.3}, not 1"
                ),
            );
            return;
        }
        let pose: Isometry2<f64> = (&m.pose.pose).into();
        let cov = multibot_msgs::convert::planar_covariance(&m.pose.covariance);
        let t = m.header.stamp.as_secs_f64();
        match self.loc.set_pose(t, pose, cov) {
            Ok(()) => {
                log::info!(
                    "initialpose ({:.2}, {:.2}, {:.2} rad): estimates restarted there",
                    pose.translation.x,
                    pose.translation.y,
                    pose.rotation.angle()
                );
                self.stale_warned = false;
                self.publish();
            }
            Err(e) => self
                .warnings
                .warn("initialpose", format!("initialpose ignored: {e}")),
        }
    }

    fn publish(&mut self) {
        let Some(stamp) = self.last_odom.clone() else {
            return;
        };
        self.last_publish = stamp.as_secs_f64();
        let header = Header::new(stamp.clone(), self.cfg.map_frame.clone());
        let msg = |e: &Estimate| PoseWithCovarianceStamped {
            header: header.clone(),
            pose: PoseWithCovariance::planar(&e.map_from_base, &e.covariance),
        };
        let rtls = self.loc.estimate(Method::Rtls);
        let kf = self.loc.estimate(Method::Kf);
        if let Some(e) = &rtls {
            self.rtls.publish_or_warn("rtls/pose", msg(e));
        }
        if let Some(e) = &kf {
            self.kf.publish_or_warn("kf/pose", msg(e));
        }
        let authority = match self.cfg.tf_authority {
            TfAuthority::Rtls => rtls.as_ref(),
            TfAuthority::Kf => kf.as_ref(),
            TfAuthority::None => None,
        };
        if let Some(e) = authority.filter(|e| !e.degenerate || e.rows > 0) {
            self.tf.send(vec![transform_stamped(
                stamp,
                &self.cfg.map_frame,
                &self.odom_frame,
                &e.map_from_odom,
            )]);
        }
    }
}

async fn run(mut ros: RosNode<Config>) -> anyhow::Result<()> {
    let cfg = ros.config();
    let mut odom = ros.subscription::<Odometry>("odom", qos::reliable(50))?;
    let mut frames = ros.subscription::<LandmarkBearings>("landmarks", qos::reliable(10))?;
    let mut initial =
        ros.subscription::<PoseWithCovarianceStamped>("initialpose", qos::reliable(10))?;
    let rtls = ros.publisher::<PoseWithCovarianceStamped>("rtls/pose", qos::reliable(10))?;
    let kf = ros.publisher::<PoseWithCovarianceStamped>("kf/pose", qos::reliable(10))?;
    let tf = ros.tf_broadcaster()?;
    let robot = ros.namespace().trim_matches('/').to_string();
    let mut node = Node {
        loc: Localizer::new(cfg.localizer())?,
        landmarks: HashMap::new(),
        cfg: cfg.clone(),
        rtls,
        kf,
        tf,
        odom_frame: if robot.is_empty() {
            "odom".into()
        } else {
            format!("{robot}/odom")
        },
        last_odom: None,
        last_publish: f64::NEG_INFINITY,
        stale_warned: false,
        warnings: Warnings::default(),
        clock: ros.clock(),
        // No older stamp is let through without evidence: the estimators restart on any.
        odom_stamps: StampGate::new(2.0, 0.0),
    };
    node.configure(cfg)?;
    let mut updates = ros.config_updates();
    log::info!(
        "localizing from {} and {}; tf authority: {}",
        ros.namespace(),
        if node.landmarks.is_empty() {
            "the landmark positions in each message".to_string()
        } else {
            format!("{} known landmarks", node.landmarks.len())
        },
        node.cfg.tf_authority
    );
    loop {
        tokio::select! {
            m = odom.recv() => node.on_odom(m),
            m = frames.recv() => node.on_bearings(m),
            m = initial.recv() => node.on_initial_pose(m),
            Ok(()) = updates.changed() => {
                let cfg = updates.borrow_and_update().clone();
                match node.configure(cfg) {
                    Ok(()) => log::info!("parameters changed: estimates restarted"),
                    Err(e) => log::warn!("parameters refused by the estimator: {e:#}"),
                }
            }
        }
    }
}

fn main() -> ExitCode {
    multibot_ros::run("localizer", |node: RosNode<Config>| run(node))
}

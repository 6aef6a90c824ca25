//! `multibot_coop_pf`: cooperative localization of the whole team in one node. For every
//! low-level robot `L` (parameter `low_level`) a PDPSO-PF (or PSO-PF, PF) fuses `/L/odom`
//! with the relative range/bearing observations `/H/relative` of every high-level robot `H`
//! (parameter `high_level`), using `H`'s own pose estimate (`/H/<high_level_pose_topic>`,
//! with its covariance). Publishes `/L/coop/pose` (geometry_msgs/PoseWithCovarianceStamped,
//! map frame), `/L/coop/particles` (geometry_msgs/PoseArray, best-effort) and, with
//! `tf_authority`, `map -> L/odom`. Changing `low_level`/`high_level` at run time adds and
//! removes robots.

mod config;

use std::collections::{BTreeMap, BTreeSet};
use std::process::ExitCode;
use std::time::Duration;

use multibot_coop_pf::{
    CoopPfError, Measurement, Outcome, Pose2, PoseEstimate, RelativeObservation, Team,
};
use multibot_core::Sequencer;
use multibot_msgs::builtin_interfaces::Time;
use multibot_msgs::geometry_msgs::{
    Pose, PoseArray, PoseWithCovariance, PoseWithCovarianceStamped,
};
use multibot_msgs::multibot_msgs::RelativeObservations;
use multibot_msgs::nav_msgs::Odometry;
use multibot_msgs::std_msgs::Header;
use multibot_ros::tf::{transform_stamped, TfBroadcaster};
use multibot_ros::PublishOrWarn;
use multibot_ros::{qos, Clock, RosNode, StampGate, Warnings};
use nalgebra::{Isometry2, Matrix3, Vector2};
use rand::SeedableRng;
use ros2_client::Publisher;
use tokio::sync::mpsc;
use tokio::task::JoinHandle;

use config::Config;

/// A message from one robot's topic.
enum Event {
    Odom(String, Box<Odometry>),
    Pose(String, Box<PoseWithCovarianceStamped>),
    Relative(String, Box<RelativeObservations>),
}

/// One low-level robot's outputs.
struct LowIo {
    pose: Publisher<PoseWithCovarianceStamped>,
    particles: Publisher<PoseArray>,
    last_particles: f64,
    odom_frame: String,
    last_odom: Option<Isometry2<f64>>,
    tasks: Vec<JoinHandle<()>>,
}

struct Node {
    cfg: Config,
    team: Team,
    low: BTreeMap<String, LowIo>,
    high: BTreeMap<String, Vec<JoinHandle<()>>>,
    tf: TfBroadcaster,
    events: mpsc::UnboundedSender<Event>,
    warnings: Warnings,
    /// Stamp checks per robot and input (`multibot_ros::stamps`): a single message stamped
    /// 0 or far ahead is dropped; a robot's filter restarts only when the clock went back.
    stamps: BTreeMap<(String, &'static str), StampGate>,
    clock: Clock,
}

fn pose2(p: &Pose) -> (Isometry2<f64>, Pose2) {
    let iso: Isometry2<f64> = p.into();
    let pose = Pose2::new(iso.translation.x, iso.translation.y, iso.rotation.angle());
    (iso, pose)
}

fn iso(p: &Pose2) -> Isometry2<f64> {
    Isometry2::new(Vector2::new(p.x, p.y), p.theta)
}

/// A robot's stamps going back by more than this (s) mean its input restarted (a simulator
/// reset or restart, or a bogus stamp from the future before): its filter starts over instead
/// of refusing everything older than the latest stamp for ever. The sequencer uses the same
/// bound.
const TIME_BACK: f64 = 1.0;

/// Whether `e` refuses a stamp that went back by more than [`TIME_BACK`].
fn went_back(e: &CoopPfError) -> bool {
    matches!(e, CoopPfError::StaleStamp { stamp, latest, .. } if *stamp < *latest - TIME_BACK)
}

/// Forwards every message of `sub` into the event channel.
fn forward<M: multibot_msgs::RosMessage + 'static>(
    mut sub: multibot_ros::Subscriber<M>,
    robot: String,
    tx: mpsc::UnboundedSender<Event>,
    wrap: fn(String, Box<M>) -> Event,
) -> JoinHandle<()> {
    tokio::spawn(async move {
        loop {
            let m = sub.recv().await;
            if tx.send(wrap(robot.clone(), Box::new(m))).is_err() {
                return;
            }
        }
    })
}

impl Drop for Node {
    /// Stops the forwarding tasks with the node: their subscriptions must go before the
    /// DDS participant does (RustDDS logs an error for every reader left behind).
    fn drop(&mut self) {
        for t in self
            .low
            .values()
            .flat_map(|io| &io.tasks)
            .chain(self.high.values().flatten())
        {
            t.abort();
        }
    }
}

impl Node {
    /// The prior of the `i`-th low-level robot (`initial_x/y/yaw`), if given.
    fn prior(&self, i: usize) -> Option<PoseEstimate> {
        let (&x, &y) = (self.cfg.initial_x.get(i)?, self.cfg.initial_y.get(i)?);
        let yaw = self.cfg.initial_yaw.get(i).copied().unwrap_or(0.0);
        let (sxy, syaw) = (self.cfg.initial_stddev_xy, self.cfg.initial_stddev_yaw);
        Some(PoseEstimate {
            mean: Pose2::new(x, y, yaw),
            covariance: Matrix3::from_diagonal(&nalgebra::Vector3::new(
                sxy * sxy,
                sxy * sxy,
                syaw * syaw,
            )),
        })
    }

    /// Starts robot `r`'s filter (low-level, from its prior) or pose (high-level) over:
    /// its time went back.
    fn restart(&mut self, r: &str, what: &str) {
        let low = self.cfg.low_level.iter().position(|l| l == r);
        let _ = self.team.remove(r);
        let added = match low {
            Some(i) => {
                let prior = self.prior(i);
                if let Some(io) = self.low.get_mut(r) {
                    io.last_odom = None;
                    io.last_particles = f64::NEG_INFINITY;
                }
                self.team.add_low_level(r, prior)
            }
            None => self.team.add_high_level(r),
        };
        match added {
            Ok(()) => self.warnings.warn(
                &format!("restart {r}"),
                format!("{r}: {what} time went back (a simulator reset?): restarted"),
            ),
            Err(e) => log::error!("{r}: restart failed: {e}"),
        }
    }

    /// Brings the endpoints and filters in line with `low_level` / `high_level`.
    fn sync_robots(&mut self, ros: &mut RosNode<Config>) -> anyhow::Result<()> {
        let want_low: BTreeSet<String> = self.cfg.low_level.iter().cloned().collect();
        let want_high: BTreeSet<String> = self.cfg.high_level.iter().cloned().collect();
        for gone in self
            .low
            .keys()
            .filter(|r| !want_low.contains(*r))
            .cloned()
            .collect::<Vec<_>>()
        {
            if let Some(io) = self.low.remove(&gone) {
                io.tasks.iter().for_each(|t| t.abort());
            }
            let _ = self.team.remove(&gone);
            log::info!("{gone} left the team");
        }
        for gone in self
            .high
            .keys()
            .filter(|r| !want_high.contains(*r))
            .cloned()
            .collect::<Vec<_>>()
        {
            if let Some(tasks) = self.high.remove(&gone) {
                tasks.iter().for_each(|t| t.abort());
            }
            let _ = self.team.remove(&gone);
            log::info!("{gone} left the team");
        }
        for (i, r) in self.cfg.low_level.clone().iter().enumerate() {
            if self.low.contains_key(r) {
                continue;
            }
            let prior = self.prior(i);
            self.team.add_low_level(r, prior)?;
            let odom = ros.subscription::<Odometry>(&format!("/{r}/odom"), qos::reliable(50))?;
            let tasks = vec![forward(odom, r.clone(), self.events.clone(), Event::Odom)];
            self.low.insert(
                r.clone(),
                LowIo {
                    pose: ros.publisher(&format!("/{r}/coop/pose"), qos::reliable(10))?,
                    particles: ros
                        .publisher(&format!("/{r}/coop/particles"), qos::best_effort(1))?,
                    last_particles: f64::NEG_INFINITY,
                    odom_frame: format!("{r}/odom"),
                    last_odom: None,
                    tasks,
                },
            );
            log::info!(
                "{r} joined as low-level ({})",
                if prior.is_some() {
                    "with a prior"
                } else {
                    "no prior: starts from the first observation"
                }
            );
        }
        for h in self.cfg.high_level.clone() {
            if self.high.contains_key(&h) {
                continue;
            }
            self.team.add_high_level(&h)?;
            let topic = self
                .cfg
                .high_level_pose_topic
                .trim_start_matches('/')
                .to_string();
            let pose = ros.subscription::<PoseWithCovarianceStamped>(
                &format!("/{h}/{topic}"),
                qos::reliable(10),
            )?;
            let rel = ros.subscription::<RelativeObservations>(
                &format!("/{h}/relative"),
                qos::reliable(10),
            )?;
            let tasks = vec![
                forward(pose, h.clone(), self.events.clone(), Event::Pose),
                forward(rel, h.clone(), self.events.clone(), Event::Relative),
            ];
            self.high.insert(h.clone(), tasks);
            log::info!("{h} joined as high-level");
        }
        Ok(())
    }

    /// Whether event `e` stamped `t` may go on (dropped ones are warned about).
    fn admit(&mut self, e: &Event, t: f64) -> bool {
        let (robot, what) = match e {
            Event::Odom(r, _) => (r, "odometry"),
            Event::Pose(r, _) => (r, "pose"),
            Event::Relative(r, _) => (r, "observations"),
        };
        let now = self.clock.reading();
        let gate = self.stamps.entry((robot.clone(), what)).or_default();
        gate.admit(t, now, &format!("{robot}: {what}"), &mut self.warnings)
    }

    fn stamp(e: &Event) -> f64 {
        match e {
            Event::Odom(_, m) => m.header.stamp.as_secs_f64(),
            Event::Pose(_, m) => m.header.stamp.as_secs_f64(),
            Event::Relative(_, m) => m.header.stamp.as_secs_f64(),
        }
    }

    fn handle(&mut self, e: Event) {
        match e {
            Event::Odom(r, m) => self.on_odom(&r, *m),
            Event::Pose(h, m) => {
                let t = m.header.stamp.as_secs_f64();
                let (_, mean) = pose2(&m.pose.pose);
                let covariance = multibot_msgs::convert::planar_covariance(&m.pose.covariance);
                let estimate = PoseEstimate { mean, covariance };
                let mut r = self.team.high_level_pose(&h, t, estimate);
                if r.as_ref().is_err_and(went_back) {
                    self.restart(&h, "pose");
                    r = self.team.high_level_pose(&h, t, estimate);
                }
                if let Err(e) = r {
                    self.warnings.warn(
                        &format!("pose {h}"),
                        format!("{h}: pose estimate ignored: {e}"),
                    );
                }
            }
            Event::Relative(h, m) => self.on_relative(&h, *m),
        }
    }

    fn on_odom(&mut self, r: &str, m: Odometry) {
        let t = m.header.stamp.as_secs_f64();
        if let Some(io) = self.low.get(r) {
            let what = format!("{r}: odometry");
            if !multibot_ros::frame_ok(
                &m.header.frame_id,
                &io.odom_frame,
                &what,
                &mut self.warnings,
            ) {
                return;
            }
        }
        let (odom_iso, pose) = pose2(&m.pose.pose);
        let mut result = self.team.odometry(r, t, pose);
        if result.as_ref().is_err_and(went_back) {
            self.restart(r, "odometry");
            result = self.team.odometry(r, t, pose);
        }
        if let Err(e) = result {
            self.warnings
                .warn(&format!("odom {r}"), format!("{r}: odometry ignored: {e}"));
            return;
        }
        let Some(io) = self.low.get_mut(r) else {
            return;
        };
        io.last_odom = Some(odom_iso);
        self.publish(r, &m.header.stamp);
    }

    fn on_relative(&mut self, h: &str, m: RelativeObservations) {
        let t = m.header.stamp.as_secs_f64();
        for o in &m.observations {
            if self.cfg.high_level.contains(&o.target) {
                continue; // high-level robots localize themselves
            }
            if !self.low.contains_key(&o.target) {
                self.warnings.warn(
                    &format!("unknown {}", o.target),
                    format!(
                        "{h}: observation of '{}', not a robot of the team, ignored",
                        o.target
                    ),
                );
                continue;
            }
            let obs = RelativeObservation {
                observer: if o.observer.is_empty() {
                    h.to_string()
                } else {
                    o.observer.clone()
                },
                target: o.target.clone(),
                stamp: t,
                measurement: Measurement {
                    range: o.range,
                    bearing: o.bearing,
                    range_stddev: o.range_stddev,
                    bearing_stddev: o.bearing_stddev,
                },
            };
            match self.team.observe(&obs) {
                Ok(u) => match u.report.outcome {
                    Outcome::Initialised => log::info!("{}: filter initialised from {h}'s observation", u.robot),
                    Outcome::Reinitialised => log::warn!(
                        "{}: the filter had diverged (fit {:.2e}): re-initialised from {h}'s observation",
                        u.robot,
                        u.report.fit
                    ),
                    Outcome::Updated => {}
                },
                Err(e) => self.warnings.warn(
                    &format!("obs {h} {}", o.target),
                    format!("{h} -> {}: observation ignored: {e}", o.target),
                ),
            }
            let stamp = m.header.stamp.clone();
            self.publish(&o.target, &stamp);
        }
    }

    fn publish(&mut self, r: &str, stamp: &Time) {
        let Ok(Some(e)) = self.team.estimate(r) else {
            return;
        };
        let Some(io) = self.low.get_mut(r) else {
            return;
        };
        let header = Header::new(stamp.clone(), self.cfg.map_frame.clone());
        let map_from_base = iso(&e.mean);
        io.pose.publish_or_warn(
            "coop/pose",
            PoseWithCovarianceStamped {
                header: header.clone(),
                pose: PoseWithCovariance::planar(&map_from_base, &e.covariance),
            },
        );
        let t = stamp.as_secs_f64();
        if t - io.last_particles >= 1.0 / self.cfg.particles_rate || t < io.last_particles {
            io.last_particles = t;
            if let Ok(f) = self.team.filter(r) {
                let poses = f.particles().iter().map(|p| Pose::from(&iso(p))).collect();
                io.particles.publish_or_warn(
                    "coop/particles",
                    PoseArray {
                        header: header.clone(),
                        poses,
                    },
                );
            }
        }
        if self.cfg.tf_authority {
            if let Some(odom_from_base) = io.last_odom {
                let map_from_odom = map_from_base * odom_from_base.inverse();
                self.tf.send(vec![transform_stamped(
                    stamp.clone(),
                    &self.cfg.map_frame,
                    &io.odom_frame,
                    &map_from_odom,
                )]);
            }
        }
    }
}

async fn run(mut ros: RosNode<Config>) -> anyhow::Result<()> {
    let cfg = ros.config();
    let (tx, mut rx) = mpsc::unbounded_channel();
    let rng = rand_chacha::ChaCha8Rng::seed_from_u64(cfg.seed as u64);
    let mut node = Node {
        team: Team::new(cfg.team(), rng)?,
        low: BTreeMap::new(),
        high: BTreeMap::new(),
        tf: ros.tf_broadcaster()?,
        events: tx,
        warnings: Warnings::default(),
        stamps: BTreeMap::new(),
        clock: ros.clock(),
        cfg: cfg.clone(),
    };
    node.sync_robots(&mut ros)?;
    log::info!(
        "{} with {} particles: low-level {:?}, high-level {:?}",
        node.cfg.algorithm.name(),
        node.cfg.particles,
        node.cfg.low_level,
        node.cfg.high_level
    );
    let mut updates = ros.config_updates();
    let mut sequencer = Sequencer::new(node.cfg.sequencer_delay);
    let mut expiry = tokio::time::interval(Duration::from_millis(100));
    loop {
        tokio::select! {
            _ = expiry.tick() => {
                for e in sequencer.expire(std::time::Instant::now(), Duration::from_millis(500)) {
                    node.handle(e);
                }
            }
            Some(e) = rx.recv() => {
                let t = Node::stamp(&e);
                if !node.admit(&e, t) {
                    continue;
                }
                for e in sequencer.push(t, e, std::time::Instant::now()) {
                    node.handle(e);
                }
            }
            Ok(()) = updates.changed() => {
                let new = updates.borrow_and_update().clone();
                let filters_changed = new.algorithm != node.cfg.algorithm || new.particles != node.cfg.particles;
                node.cfg = new;
                if filters_changed {
                    log::warn!("algorithm or particle count changed: takes effect for robots that join from now on");
                }
                if let Err(e) = node.sync_robots(&mut ros) {
                    log::warn!("team change failed: {e:#}");
                }
            }
        }
    }
}

fn main() -> ExitCode {
    multibot_ros::run("coop_pf", |node: RosNode<Config>| run(node))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stale(stamp: f64, latest: f64) -> CoopPfError {
        CoopPfError::StaleStamp {
            what: "odometry of 'robot2'".into(),
            stamp,
            latest,
        }
    }

    #[test]
    fn time_going_back_by_more_than_a_second_is_a_restart() {
        assert!(went_back(&stale(0.0, 8.0)));
        assert!(went_back(&stale(100.0, 2_147_483_647.0)));
        assert!(!went_back(&stale(7.5, 8.0))); // late, not a restart
        assert!(!went_back(&CoopPfError::UnknownRobot("robot9".into())));
    }
}

//! `multibot_sim`: the simulator node. One process simulates the whole team and speaks ROS 2
//! as the robots' drivers would (Stage's per-robot layout): for each robot `N` in the
//! `robots` parameter, `/N/scan`, `/N/odom`, `/N/ground_truth`, `/N/joint_states`,
//! `/N/landmarks`, `/N/relative` (high-level robots), subscriptions `/N/cmd_vel` (kinematic)
//! or `/N/wheel_effort` (dynamic); tf `N/odom -> N/base_link` and the static
//! `N/base_link -> N/laser`; `/clock`; `/sim/world` (latched ground-truth map); services
//! `/sim/reset`, `/sim/teleport`, `/sim/pause`, `/sim/step` and the standard
//! `simulation_interfaces` ones ([`standard`]); `/sim/collisions`.

mod config;
mod contacts;
mod convert;
mod pacing;
mod standard;

use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::Context;
use multibot_game::{Game, GameConfig, Outcome, Role};
use multibot_msgs::builtin_interfaces::Time;
use multibot_msgs::geometry_msgs::PoseStamped;
use multibot_msgs::geometry_msgs::{Twist, TwistStamped};
use multibot_msgs::multibot_msgs::{
    Collision, GameState, LandmarkBearings, NavigationStatus, RelativeObservations, Reset, Step,
    Teleport,
};
use multibot_msgs::nav_msgs::{OccupancyGrid, Odometry};
use multibot_msgs::rosgraph_msgs::Clock;
use multibot_msgs::sensor_msgs::{JointState, LaserScan};
use multibot_msgs::std_msgs::Float64MultiArray;
use multibot_msgs::std_srvs::{SetBool, SetBoolResponse};
use multibot_ros::tf::transform_stamped;
use multibot_ros::{qos, RosNode, Subscriber, Warnings};
use multibot_ros::{PublishOrWarn, RespondOrWarn};
use multibot_sim::drive::Twist2;
use multibot_sim::dynamics::WheelParams;
use multibot_sim::odometry::OdometryNoise;
use multibot_sim::sensors::{AngleNoise, BearingSensor, RelativeSensor};
use multibot_sim::sim::{DriveMode, LaserConfig, RobotConfig, Sim};
use multibot_sim::World;
use nalgebra::{Isometry2, Vector2};
use ros2_client::Publisher;

use config::Config;
use contacts::Contacts;
use multibot_sim::sim::Obstacle;
use pacing::{Pace, Pacer};

/// Endpoints of one robot.
struct RobotIo {
    /// The robot's name (namespace).
    name: String,
    cmd_stamped: Option<Subscriber<TwistStamped>>,
    cmd_plain: Option<Subscriber<Twist>>,
    effort: Option<Subscriber<Float64MultiArray>>,
    scan: Publisher<LaserScan>,
    odom: Publisher<Odometry>,
    truth: Publisher<Odometry>,
    joints: Publisher<JointState>,
    landmarks: Publisher<LandmarkBearings>,
    relative: Option<Publisher<RelativeObservations>>,
    /// The robot's navigation status, read for pacing (`max_lag` > 0).
    nav_status: Option<Subscriber<NavigationStatus>>,
}

/// Longest wall-clock hold for one lagging robot (`max_lag`).
const MAX_HOLD: Duration = Duration::from_millis(500);
/// Wall-clock period of the pacing summary in the log.
const PACING_LOG_PERIOD: Duration = Duration::from_secs(10);

fn load_world(cfg: &Config) -> anyhow::Result<World> {
    if cfg.world_file.is_empty() {
        World::embedded(&cfg.world).with_context(|| format!("parameter 'world': '{}'", cfg.world))
    } else {
        World::load_map_server(std::path::Path::new(&cfg.world_file))
            .with_context(|| format!("parameter 'world_file': {}", cfg.world_file))
    }
}

fn robot_configs(cfg: &Config, world: &World) -> anyhow::Result<Vec<RobotConfig>> {
    let mut rng =
        <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(cfg.seed as u64 ^ 0x5eed);
    cfg.robots
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let start = if cfg.robot_x.is_empty() {
                *world.spawn_poses.get(i).with_context(|| {
                    format!(
                        "world '{}' has {} spawn poses for {} robots: give robot_x/robot_y",
                        world.name,
                        world.spawn_poses.len(),
                        cfg.robots.len()
                    )
                })?
            } else {
                (
                    cfg.robot_x[i],
                    cfg.robot_y[i],
                    cfg.robot_yaw.get(i).copied().unwrap_or(0.0),
                )
            };
            let mut r = RobotConfig::new(name, start);
            r.odometry = OdometryNoise {
                translation_stddev_per_m: cfg.odom_translation_stddev_per_m,
                rotation_stddev_per_45deg: cfg.odom_rotation_stddev_per_45deg.to_radians(),
            };
            r.laser = Some(LaserConfig {
                beams: cfg.laser_beams as usize,
                fov: cfg.laser_fov_deg.to_radians(),
                max_range: cfg.laser_range,
                noise_stddev: cfg.laser_noise_stddev,
                ..LaserConfig::default()
            });
            let err = cfg.bearing_error_deg.to_radians();
            r.bearings = Some(BearingSensor {
                axis: cfg.bearing_axis_deg.to_radians(),
                fov: cfg.bearing_fov_deg.to_radians(),
                max_range: cfg.bearing_range,
                noise: if cfg.bearing_noise == config::BearingNoise::Gaussian {
                    AngleNoise::Gaussian { stddev: err }
                } else {
                    AngleNoise::Uniform { half_width: err }
                },
                timing_jitter: cfg.bearing_timing_jitter,
            });
            if cfg.robot_drive.get(i).is_some_and(|d| d == "dynamic") {
                r.drive = DriveMode::Dynamic(
                    WheelParams::default().randomized(cfg.randomize_wheels, &mut rng),
                );
            }
            if cfg.high_level.get(i).copied().unwrap_or(false) {
                r.relative = Some(RelativeSensor {
                    max_range: cfg.relative_range,
                    range_stddev: cfg.relative_range_stddev,
                    bearing_stddev: cfg.relative_bearing_stddev_deg.to_radians(),
                    ..RelativeSensor::default()
                });
            }
            Ok(r)
        })
        .collect()
}

/// True when every matched reliable subscription of `p` acknowledged all samples.
fn acked<M: serde::Serialize>(p: &Publisher<M>, max_wait: Duration) -> bool {
    p.wait_for_acknowledgments(max_wait).unwrap_or(true)
}

fn every(rate: f64, step: f64) -> u64 {
    ((1.0 / rate) / step).round().max(1.0) as u64
}

/// The game arena and its endpoints.
struct Arena {
    game: Game,
    state: Publisher<GameState>,
    attacker_goal: Subscriber<PoseStamped>,
    defender_goal: Subscriber<PoseStamped>,
}

struct Node {
    cfg: Config,
    sim: Sim,
    io: Vec<RobotIo>,
    clock: Publisher<Clock>,
    tf: multibot_ros::tf::TfBroadcaster,
    paused: bool,
    /// Reset and paused by `set_simulation_state` STATE_STOPPED, until played or stepped.
    stopped: bool,
    tick: u64,
    scan_buf: Vec<f32>,
    /// Rate-limited per kind and robot: a flood of one bad input must not hide the others.
    warnings: Warnings,
    /// Sim time of each robot's last accepted command while it may still be moving
    /// (`command_timeout`).
    last_command: Vec<Option<f64>>,
    arena: Option<Arena>,
    contacts: Contacts,
    collisions: Publisher<Collision>,
    /// `max_lag` pacing, when on.
    pacer: Option<Pacer>,
    /// Kept alive for the endpoints' sake, and declared last so that it is dropped last:
    /// fields drop in declaration order, and every endpoint dropped after the participant
    /// makes RustDDS log an error.
    _ros: RosNode<Config>,
}

impl Node {
    fn warn(&mut self, key: &str, msg: String) {
        self.warnings.warn(key, msg);
    }

    /// `simulation_interfaces/SimulationState`'s value for where the simulation is.
    fn run_state(&self) -> u8 {
        use multibot_msgs::simulation_interfaces::SimulationState as S;
        if self.stopped {
            S::STATE_STOPPED
        } else if self.paused {
            S::STATE_PAUSED
        } else {
            S::STATE_PLAYING
        }
    }

    /// Advances the (paused) simulation by `steps`, refused beyond `max_steps_per_request`
    /// (the node steps them all before anything else); `service` names the request.
    fn step_paused(&mut self, service: &str, steps: u64) -> Result<(), String> {
        let most = self.cfg.max_steps_per_request;
        if steps > most.max(0) as u64 {
            self.warn(
                service,
                format!("{service}: {steps} steps refused (max_steps_per_request = {most})"),
            );
            return Err(format!(
                "{steps} steps refused: at most max_steps_per_request = {most} per request"
            ));
        }
        self.stopped &= steps == 0; // stepped away from the start
        self.read_commands();
        for _ in 0..steps {
            self.step_once();
        }
        Ok(())
    }

    /// The whole world back to its start (time included), contacts and pacing forgotten.
    fn reset_world(&mut self) -> Result<(), multibot_sim::sim::SimError> {
        self.sim.reset_world()?;
        self.contacts.clear();
        if let Some(p) = self.pacer.as_mut() {
            p.reset();
        }
        Ok(())
    }

    fn read_commands(&mut self) {
        for i in 0..self.io.len() {
            // Every message is checked (a bad one is reported even if a good one follows
            // within the same step); the latest good one wins.
            let mut all = Vec::new();
            if let Some(s) = self.io[i].cmd_stamped.as_mut() {
                while let Some(m) = s.try_recv() {
                    all.push(m.twist);
                }
            }
            if let Some(s) = self.io[i].cmd_plain.as_mut() {
                while let Some(m) = s.try_recv() {
                    all.push(m);
                }
            }
            let mut cmd = None;
            for t in all {
                if [t.linear.x, t.angular.z].iter().all(|v| v.is_finite()) {
                    cmd = Some(t);
                } else {
                    let name = self.sim.robots()[i].config.name.clone();
                    self.warn(
                        &format!("cmd_vel {i}"),
                        format!("{name}: cmd_vel ignored: non-finite velocity command"),
                    );
                }
            }
            if let Some(t) = cmd {
                self.last_command[i] = Some(self.sim.time());
                if let Err(e) = self.sim.set_command(
                    i,
                    Twist2 {
                        v: t.linear.x,
                        w: t.angular.z,
                    },
                ) {
                    self.warn(&format!("cmd_vel {i}"), format!("cmd_vel ignored: {e}"));
                }
            }
            let mut effort = None;
            if let Some(s) = self.io[i].effort.as_mut() {
                while let Some(m) = s.try_recv() {
                    effort = Some(m.data);
                }
            }
            if let Some(e) = effort {
                self.last_command[i] = Some(self.sim.time());
                let r = if e.len() == 2 {
                    self.sim
                        .set_effort(i, [e[0], e[1]])
                        .map_err(|e| e.to_string())
                } else {
                    Err(format!(
                        "wheel_effort needs [right, left], got {} values",
                        e.len()
                    ))
                };
                if let Err(e) = r {
                    self.warn(
                        &format!("wheel_effort {i}"),
                        format!("wheel_effort ignored: {e}"),
                    );
                }
            }
            self.watchdog(i);
        }
    }

    /// `max_lag`: reads the navigation statuses and decides whether the next step waits.
    fn pace(&mut self) -> Pace {
        let Some(p) = self.pacer.as_mut() else {
            return Pace::Go;
        };
        for (i, io) in self.io.iter_mut().enumerate() {
            if let Some(s) = io.nav_status.as_mut() {
                while let Some(m) = s.try_recv() {
                    p.report(i, m.header.stamp.as_secs_f64());
                }
            }
        }
        let pace = p.decide(self.sim.time(), Instant::now());
        if let Pace::GaveUp(behind) = &pace {
            for &(i, lag) in behind {
                let name = self.io[i].name.clone();
                self.warn(
                    &format!("pacing {i}"),
                    format!(
                        "{name}: navigation status {lag:.2} s behind and silent for {} s of wall \
                         time: not waited for until it moves",
                        MAX_HOLD.as_secs_f64()
                    ),
                );
            }
        }
        pace
    }

    /// `command_timeout`: stops robot `i` when its commands stopped coming.
    fn watchdog(&mut self, i: usize) {
        let timeout = self.cfg.command_timeout;
        let now = self.sim.time();
        let Some(last) = self.last_command[i] else {
            return;
        };
        // (Time going back, a reset, restarts the count.)
        if timeout <= 0.0 || (now - last <= timeout && now >= last) {
            return;
        }
        self.last_command[i] = None;
        let r = if self.io[i].effort.is_some() {
            self.sim.set_effort(i, [0.0, 0.0])
        } else {
            self.sim.set_command(i, Twist2 { v: 0.0, w: 0.0 })
        };
        let name = self.io[i].name.clone();
        match r {
            Ok(()) => log::warn!("{name}: no command for {timeout} s: stopped"),
            Err(e) => log::error!("{name}: stopping failed: {e}"),
        }
    }

    fn step_game(&mut self) {
        let Some(a) = self.arena.as_mut() else { return };
        let mut bad = Vec::new();
        for (role, sub) in [
            (Role::Attacker, &mut a.attacker_goal),
            (Role::Defender, &mut a.defender_goal),
        ] {
            while let Some(g) = sub.try_recv() {
                if let Err(e) = a
                    .game
                    .command(role, Vector2::new(g.pose.position.x, g.pose.position.y))
                {
                    bad.push(format!("{role:?} goal ignored: {e}"));
                }
            }
        }
        let (trial_before, time_before) = (a.game.trial, a.game.trial_time);
        let r = a.game.step(self.cfg.step);
        let g = &a.game;
        let p = |v: Vector2<f64>| multibot_msgs::geometry_msgs::Point {
            x: v.x,
            y: v.y,
            z: 0.0,
        };
        let v = |v: Vector2<f64>| multibot_msgs::geometry_msgs::Vector3 {
            x: v.x,
            y: v.y,
            z: 0.0,
        };
        let msg = GameState {
            header: multibot_msgs::std_msgs::Header::new(
                Time::from_secs_f64(self.sim.time() + self.cfg.step),
                "map",
            ),
            // On the step that ends a trial: that trial's number and final time (the
            // positions are already those of the next trial's start).
            trial: if r.outcome == Outcome::Running {
                g.trial
            } else {
                trial_before
            },
            trial_time: if r.outcome == Outcome::Running {
                g.trial_time
            } else {
                time_before + self.cfg.step
            },
            goal_center: p(g.config().goal_center),
            goal_radius: g.config().goal_radius,
            attacker_position: p(g.attacker.position),
            attacker_velocity: v(g.attacker.velocity),
            defender_position: p(g.defender.position),
            defender_velocity: v(g.defender.velocity),
            outcome: r.outcome as u8,
            attacker_reward: r.rewards.0,
            defender_reward: r.rewards.1,
        };
        a.state.publish_or_warn("/game/state", msg);
        for b in bad {
            self.warn("goal", b);
        }
    }

    fn step_once(&mut self) {
        self.step_game();
        let collisions = self.sim.step(self.cfg.step);
        self.report_collisions(&collisions);
        self.tick += 1;
        self.publish();
        if self.cfg.real_time_factor == 0.0 {
            self.lockstep_wait();
        }
    }

    /// Publishes contact onsets (and reminders while they last) on `/sim/collisions`.
    fn report_collisions(&mut self, collisions: &[multibot_sim::sim::Collision]) {
        let t = self.sim.time();
        for r in self.contacts.update(t, collisions) {
            let robot = &self.sim.robots()[r.robot];
            let name = robot.config.name.clone();
            let (obstacle, other) = match r.with {
                Obstacle::Wall => (Collision::OBSTACLE_WALL, String::new()),
                Obstacle::Robot(j) => (
                    Collision::OBSTACLE_ROBOT,
                    self.sim.robots()[j].config.name.clone(),
                ),
            };
            let p = robot.pose.translation.vector;
            let msg = Collision {
                header: multibot_msgs::std_msgs::Header::new(Time::from_secs_f64(t), "map"),
                robot: name.clone(),
                obstacle,
                other_robot: other.clone(),
                position: multibot_msgs::geometry_msgs::Point {
                    x: p.x,
                    y: p.y,
                    z: 0.0,
                },
                duration: r.duration,
            };
            self.collisions.publish_or_warn("/sim/collisions", msg);
            if r.duration == 0.0 {
                let what = if other.is_empty() {
                    "a wall".into()
                } else {
                    other
                };
                self.warn(
                    &format!("collision {name}"),
                    format!("{name}: collision with {what}; stopped"),
                );
            }
        }
    }

    /// Lock-step: waits until every matched reliable subscription has acknowledged what
    /// this step published, within `lockstep_timeout` in all.
    fn lockstep_wait(&mut self) {
        let deadline = Instant::now() + Duration::from_secs_f64(self.cfg.lockstep_timeout);
        let mut late = Vec::new();
        {
            let mut wait = |topic: &str, ok: &dyn Fn(Duration) -> bool| {
                let left = deadline.saturating_duration_since(Instant::now());
                if !ok(left) {
                    late.push(topic.to_string());
                }
            };
            tokio::task::block_in_place(|| {
                for io in &self.io {
                    let n = &io.name;
                    wait(&format!("/{n}/odom"), &|d| acked(&io.odom, d));
                    wait(&format!("/{n}/ground_truth"), &|d| acked(&io.truth, d));
                    wait(&format!("/{n}/joint_states"), &|d| acked(&io.joints, d));
                    wait(&format!("/{n}/scan"), &|d| acked(&io.scan, d));
                    wait(&format!("/{n}/landmarks"), &|d| acked(&io.landmarks, d));
                    if let Some(p) = &io.relative {
                        wait(&format!("/{n}/relative"), &|d| acked(p, d));
                    }
                }
                wait("/tf", &|d| acked(self.tf.publisher(), d));
                wait("/sim/collisions", &|d| acked(&self.collisions, d));
                if let Some(a) = &self.arena {
                    wait("/game/state", &|d| acked(&a.state, d));
                }
            });
        }
        if !late.is_empty() {
            self.warn(
                "lockstep",
                format!(
                    "lock-step: no acknowledgement within lockstep_timeout = {} s on {}; going on",
                    self.cfg.lockstep_timeout,
                    late.join(", ")
                ),
            );
        }
    }

    fn publish(&mut self) {
        let t = Time::from_secs_f64(self.sim.time());
        self.clock
            .publish_or_warn("/clock", Clock { clock: t.clone() });
        let k = self.tick;
        let step = self.cfg.step;
        let odom_due = k.is_multiple_of(every(self.cfg.odom_rate, step));
        let laser_due = k.is_multiple_of(every(self.cfg.laser_rate, step));
        let lm_due = k.is_multiple_of(every(self.cfg.landmark_rate, step));
        let rel_due = k.is_multiple_of(every(self.cfg.relative_rate, step));
        let mut transforms = Vec::new();
        if laser_due {
            // Every robot's fan at once (in parallel); the scans below use them.
            self.sim.prepare_scans();
        }
        for i in 0..self.io.len() {
            let r = &self.sim.robots()[i];
            let name = r.config.name.clone();
            if odom_due {
                let (odom, truth, joints) = convert::odometry_messages(r, &t);
                transforms.push(transform_stamped(
                    t.clone(),
                    &format!("{name}/odom"),
                    &format!("{name}/base_link"),
                    r.odometry.pose(),
                ));
                let io = &self.io[i];
                io.odom.publish_or_warn("odom", odom);
                io.truth.publish_or_warn("ground_truth", truth);
                io.joints.publish_or_warn("joint_states", joints);
            }
            if let (true, Some(laser)) = (laser_due, r.config.laser) {
                let mut buf = std::mem::take(&mut self.scan_buf);
                self.sim.scan(i, &mut buf);
                let msg = convert::scan_message(&laser, &name, &t, &buf, self.cfg.laser_rate);
                self.scan_buf = buf;
                self.io[i].scan.publish_or_warn("scan", msg);
            }
            if let (true, Some(sensor)) = (lm_due, self.sim.robots()[i].config.bearings) {
                let (bearings, jitter) = self.sim.bearings(i);
                let msg =
                    convert::bearings_message(&self.sim, &sensor, &name, &t, jitter, &bearings);
                self.io[i].landmarks.publish_or_warn("landmarks", msg);
            }
            if rel_due {
                if let Some(p) = &self.io[i].relative {
                    let obs = self.sim.relative(i);
                    let sensor = self.sim.robots()[i]
                        .config
                        .relative
                        .expect("high-level robot");
                    p.publish_or_warn(
                        "relative",
                        convert::relative_message(&self.sim, &sensor, i, &t, &obs),
                    );
                }
            }
        }
        if !transforms.is_empty() {
            self.tf.send(transforms);
        }
    }
}

async fn run(mut ros: RosNode<Config>) -> anyhow::Result<()> {
    let cfg = ros.config();
    let world = load_world(&cfg)?;
    let robots = robot_configs(&cfg, &world)?;
    let mut sim = Sim::new(world, robots, cfg.seed as u64).context("robots")?;
    sim.set_threads(cfg.threads as usize);
    let latched = ros.publisher::<OccupancyGrid>("/sim/world", qos::latched())?;
    latched
        .publish(convert::grid_message(sim.world(), &Time::default()))
        .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let mut statics = ros.static_tf_broadcaster()?;
    let mut io = Vec::new();
    let mut mounts = Vec::new();
    for r in sim.robots() {
        let n = &r.config.name;
        let kinematic = matches!(r.config.drive, DriveMode::Kinematic(_));
        io.push(RobotIo {
            name: n.clone(),
            cmd_stamped: (kinematic && cfg.cmd_vel_stamped)
                .then(|| ros.subscription(&format!("/{n}/cmd_vel"), qos::reliable(10)))
                .transpose()?,
            cmd_plain: (kinematic && !cfg.cmd_vel_stamped)
                .then(|| ros.subscription(&format!("/{n}/cmd_vel"), qos::reliable(10)))
                .transpose()?,
            effort: (!kinematic)
                .then(|| ros.subscription(&format!("/{n}/wheel_effort"), qos::reliable(10)))
                .transpose()?,
            scan: ros.publisher(&format!("/{n}/scan"), qos::scan_publisher())?,
            odom: ros.publisher(&format!("/{n}/odom"), qos::reliable(10))?,
            truth: ros.publisher(&format!("/{n}/ground_truth"), qos::reliable(10))?,
            joints: ros.publisher(&format!("/{n}/joint_states"), qos::reliable(10))?,
            landmarks: ros.publisher(&format!("/{n}/landmarks"), qos::reliable(10))?,
            relative: r
                .config
                .relative
                .map(|_| ros.publisher(&format!("/{n}/relative"), qos::reliable(10)))
                .transpose()?,
            nav_status: (cfg.max_lag > 0.0)
                .then(|| ros.subscription(&format!("/{n}/nav/status"), qos::reliable(10)))
                .transpose()?,
        });
        if let Some(l) = r.config.laser {
            mounts.push(transform_stamped(
                Time::default(),
                &format!("{n}/base_link"),
                &format!("{n}/laser"),
                &Isometry2::new(Vector2::new(l.mount_x, 0.0), 0.0),
            ));
        }
    }
    statics.send(mounts);
    let reset = ros.service::<Reset>("/sim/reset")?;
    let teleport = ros.service::<Teleport>("/sim/teleport")?;
    let pause = ros.service::<SetBool>("/sim/pause")?;
    let step_srv = ros.service::<Step>("/sim/step")?;
    let mut standard = standard::Standard::new(&mut ros)?;
    let clock = ros.publisher::<Clock>("/clock", qos::clock())?;
    let tf = ros.tf_broadcaster()?;
    log::info!(
        "world '{}' ({} x {} cells at {} m), {} robots, real-time factor {}, ray casting on \
         the {} kernel, {} threads",
        sim.world().name,
        sim.world().grid.width(),
        sim.world().grid.height(),
        sim.world().grid.resolution(),
        sim.robots().len(),
        cfg.real_time_factor,
        multibot_sim::grid::Kernel::best(),
        sim.threads()
    );
    let arena = if cfg.game {
        let (ox, oy) = sim.world().grid.origin();
        let res = sim.world().grid.resolution();
        let center = Vector2::new(
            ox + res * sim.world().grid.width() as f64 / 2.0,
            oy + res * sim.world().grid.height() as f64 / 2.0,
        );
        let gc = GameConfig {
            goal_center: center,
            trial_duration: cfg.game_trial_duration,
            ..GameConfig::default()
        };
        let rng =
            <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(cfg.seed as u64 ^ 0x6a3e);
        Some(Arena {
            game: Game::new(gc, rng),
            state: ros.publisher("/game/state", qos::reliable(10))?,
            attacker_goal: ros.subscription("/attacker/goal", qos::reliable(10))?,
            defender_goal: ros.subscription("/defender/goal", qos::reliable(10))?,
        })
    } else {
        None
    };
    let collisions = ros.publisher("/sim/collisions", qos::reliable(10))?;
    let robots_n = sim.robots().len();
    let mut node = Node {
        contacts: Contacts::new(sim.robots().len(), 1.0, 0.5),
        pacer: (cfg.max_lag > 0.0).then(|| Pacer::new(robots_n, cfg.max_lag, MAX_HOLD)),
        collisions,
        arena,
        _ros: ros,
        paused: cfg.paused,
        stopped: false,
        cfg,
        sim,
        io,
        clock,
        tf,
        tick: 0,
        scan_buf: Vec::new(),
        warnings: Warnings::default(),
        last_command: vec![None; robots_n],
    };
    node.publish();
    let mut wall_start = Instant::now();
    let mut sim_start = node.sim.time();
    let (mut last_pacing_log, mut logged_held) = (Instant::now(), Duration::ZERO);
    loop {
        // Services first: they may pause, step, reset or move robots.
        while let Ok(Some((id, req))) = reset.receive_request() {
            let r = if req.robot.is_empty() {
                node.reset_world()
            } else {
                node.sim
                    .index(&req.robot)
                    .and_then(|i| node.sim.reset_robot(i))
            };
            let resp = convert::reset_response(r);
            if resp.success {
                node.contacts.clear();
            }
            if resp.success && req.robot.is_empty() {
                (wall_start, sim_start) = (Instant::now(), node.sim.time());
            }
            reset.respond_or_warn("/sim/reset", id, resp);
        }
        if standard.serve(&mut node).retime {
            (wall_start, sim_start) = (Instant::now(), node.sim.time());
        }
        while let Ok(Some((id, req))) = teleport.receive_request() {
            let r = node
                .sim
                .index(&req.robot)
                .and_then(|i| node.sim.teleport(i, (req.x, req.y, req.yaw)));
            if r.is_ok() {
                node.contacts.clear();
            }
            teleport.respond_or_warn("/sim/teleport", id, convert::teleport_response(r));
        }
        while let Ok(Some((id, req))) = pause.receive_request() {
            node.paused = req.data;
            node.stopped &= req.data;
            (wall_start, sim_start) = (Instant::now(), node.sim.time());
            let message = if req.data { "paused" } else { "running" }.to_string();
            pause.respond_or_warn(
                "/sim/pause",
                id,
                SetBoolResponse {
                    success: true,
                    message,
                },
            );
        }
        while let Ok(Some((id, req))) = step_srv.receive_request() {
            let too_many = i64::from(req.steps) > node.cfg.max_steps_per_request;
            let r = if node.paused || too_many {
                node.step_paused("/sim/step", u64::from(req.steps))
                    .map(|()| format!("advanced {} steps", req.steps))
            } else {
                Err("not paused: call /sim/pause first".into())
            };
            let resp = match r {
                Ok(msg) => convert::step_response(true, msg, node.sim.time()),
                Err(why) => convert::step_response(false, why, node.sim.time()),
            };
            step_srv.respond_or_warn("/sim/step", id, resp);
        }
        if node.paused {
            tokio::time::sleep(Duration::from_millis(2)).await;
            continue;
        }
        match node.pace() {
            Pace::Go => {}
            Pace::Wait => {
                tokio::time::sleep(Duration::from_millis(1)).await;
                continue;
            }
            Pace::Resumed | Pace::GaveUp(_) => {
                (wall_start, sim_start) = (Instant::now(), node.sim.time());
            }
        }
        if let Some(p) = node.pacer.as_ref() {
            if last_pacing_log.elapsed() >= PACING_LOG_PERIOD {
                let held = p.held - logged_held;
                if !held.is_zero() {
                    log::info!(
                        "pacing: held {:.1} s of the last {:.0} s of wall time for lagging \
                         robots ({} holds in all, worst {:.2} s behind)",
                        held.as_secs_f64(),
                        last_pacing_log.elapsed().as_secs_f64(),
                        p.holds,
                        p.worst_lag
                    );
                }
                (last_pacing_log, logged_held) = (Instant::now(), p.held);
            }
        }
        node.read_commands();
        node.step_once();
        if node.cfg.real_time_factor > 0.0 {
            let due = wall_start
                + Duration::from_secs_f64(
                    (node.sim.time() - sim_start) / node.cfg.real_time_factor,
                );
            tokio::time::sleep_until(due.into()).await;
        } else {
            tokio::task::yield_now().await;
        }
    }
}

fn main() -> ExitCode {
    multibot_ros::run("sim", |node: RosNode<Config>| run(node))
}

//! The simulation: a world, any number of differential-drive robots (kinematic or dynamic),
//! their sensors, advanced in fixed steps. Pure and seeded: the same configuration, seed
//! and inputs give the same run; time is the simulation's own (`time()`), advanced by `step`.

use nalgebra::{Isometry2, Point2, Vector2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::drive::{integrate, limit_velocity, DriveLimits, Twist2};
use crate::dynamics::{self, WheelParams, WheelState};
use crate::grid::{fan_directions, RayCaster};
use crate::odometry::{Odometry, OdometryNoise};
use crate::sensors::{Bearing, BearingSensor, RelativeObservation, RelativeSensor};
use crate::workers::Workers;
use crate::world::World;
use std::sync::Arc;

/// How a robot is driven.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DriveMode {
    /// Velocity commands (`cmd_vel`) with speed and acceleration limits.
    Kinematic(DriveLimits),
    /// Wheel torques (`wheel_effort`) through the two-wheel model.
    Dynamic(WheelParams),
}

/// A 2D laser scanner (defaults: the spec's 270 degrees, 1080 beams, 10 m, 1 cm noise).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaserConfig {
    /// Field of view (rad), centred on the laser's x axis.
    pub fov: f64,
    /// Number of beams.
    pub beams: usize,
    /// Maximum range (m); beams with no return read +inf (REP-117).
    pub max_range: f64,
    /// Minimum range (m).
    pub min_range: f64,
    /// Gaussian range noise standard deviation (m).
    pub noise_stddev: f64,
    /// Mount: laser position in the base frame (m), facing forward.
    pub mount_x: f64,
}

impl Default for LaserConfig {
    fn default() -> Self {
        LaserConfig {
            fov: 270f64.to_radians(),
            beams: 1080,
            max_range: 10.0,
            min_range: 0.05,
            noise_stddev: 0.01,
            mount_x: 0.1,
        }
    }
}

impl LaserConfig {
    /// Angle of the first beam (rad, laser frame).
    pub fn angle_min(&self) -> f64 {
        -self.fov / 2.0
    }
    /// Angle between beams (rad).
    pub fn angle_increment(&self) -> f64 {
        if self.beams > 1 {
            self.fov / (self.beams - 1) as f64
        } else {
            0.0
        }
    }
}

/// One robot's configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotConfig {
    /// Name (namespace), e.g. `robot1`.
    pub name: String,
    /// Start pose (x, y in m, yaw in rad; map frame).
    pub start: (f64, f64, f64),
    /// Footprint radius (m); 0.18.
    pub radius: f64,
    /// Drive model.
    pub drive: DriveMode,
    /// Odometry noise.
    pub odometry: OdometryNoise,
    /// Laser, if fitted.
    pub laser: Option<LaserConfig>,
    /// Landmark bearing camera, if fitted.
    pub bearings: Option<BearingSensor>,
    /// Range-and-bearing sensor for the other robots: fitted on high-level robots only.
    pub relative: Option<RelativeSensor>,
}

impl RobotConfig {
    /// A kinematic robot with every sensor but the relative one, at `start`.
    pub fn new(name: &str, start: (f64, f64, f64)) -> Self {
        RobotConfig {
            name: name.to_string(),
            start,
            radius: 0.18,
            drive: DriveMode::Kinematic(DriveLimits::default()),
            odometry: OdometryNoise::default(),
            laser: Some(LaserConfig::default()),
            bearings: Some(BearingSensor::default()),
            relative: None,
        }
    }
}

/// Why the simulation refused a configuration or a request.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A parameter is out of range.
    #[error("robot '{robot}': {reason}")]
    BadRobot { robot: String, reason: String },
    /// Two robots share a name.
    #[error("two robots are named '{0}'")]
    DuplicateName(String),
    /// A pose that is inside a wall or another robot.
    #[error("robot '{robot}': pose ({x:.2}, {y:.2}) is {what}")]
    Blocked {
        robot: String,
        x: f64,
        y: f64,
        what: String,
    },
    /// No robot of that name.
    #[error("no robot named '{0}'")]
    UnknownRobot(String),
    /// A non-finite command or pose.
    #[error("robot '{robot}': non-finite {what}")]
    NotFinite { robot: String, what: String },
    /// A command for the other drive mode.
    #[error("robot '{robot}': {reason}")]
    WrongMode { robot: String, reason: String },
}

/// What blocked a robot during a step.
#[derive(Debug, Clone, PartialEq)]
pub enum Obstacle {
    Wall,
    Robot(usize),
}

/// A collision during a step: the robot did not move.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    pub robot: usize,
    pub with: Obstacle,
}

/// A simulated robot.
#[derive(Debug, Clone)]
pub struct Robot {
    pub config: RobotConfig,
    /// True pose (`map_from_base`).
    pub pose: Isometry2<f64>,
    /// True body velocity.
    pub twist: Twist2,
    /// Commanded velocity (kinematic mode).
    pub command: Twist2,
    /// Commanded wheel torques [right, left] (dynamic mode).
    pub effort: [f64; 2],
    /// Wheel angles and speeds.
    pub wheels: WheelState,
    /// Noisy wheel odometry.
    pub odometry: Odometry,
    /// Collisions so far.
    pub collisions: u64,
}

fn iso(p: (f64, f64, f64)) -> Isometry2<f64> {
    Isometry2::new(Vector2::new(p.0, p.1), p.2)
}

/// The simulation.
pub struct Sim {
    world: World,
    caster: Arc<RayCaster>,
    robots: Vec<Robot>,
    time: f64,
    rng: ChaCha8Rng,
    /// Fine step of the dynamic model (s); 1 ms.
    pub dynamics_step: f64,
    /// Threads for per-robot sensor work ([`Sim::set_threads`]).
    threads: usize,
    /// Changes whenever a pose may have changed (steps, teleports, resets, new robots).
    version: u64,
    /// Noise-free laser ranges of [`Sim::prepare_scans`], per robot, for `version`.
    prepared: Prepared,
    /// `threads - 1` parked helpers, started at the first parallel tick.
    workers: Option<Workers>,
}

/// Noise-free scans computed ahead, for one state of the simulation.
#[derive(Default)]
struct Prepared {
    version: Option<u64>,
    /// Per robot (empty for robots without a laser or already used).
    ranges: Vec<Vec<f64>>,
    /// Whether `ranges[i]` is ready for use.
    ready: Vec<bool>,
}

/// Beams per work item when scans are cast on several threads.
const SCAN_BLOCK: usize = 270;

/// One robot's laser fan for a scan: start, beam directions, the other robots' discs.
struct Fan {
    origin: Point2<f64>,
    dirs: Vec<[f64; 2]>,
    /// Every other robot's disc and the beams that may meet it.
    others: Vec<Other>,
    max_range: f64,
}

/// Another robot as a laser fan sees it.
struct Other {
    centre: Vector2<f64>,
    radius: f64,
    /// Beam index ranges (inclusive) that may meet the disc: a conservative window around
    /// its bearing (every other beam misses it, so testing only these changes no range).
    windows: [(i64, i64); 2],
}

impl Other {
    /// The disc of centre `c` and radius `rad` seen from `origin` by beams at headings
    /// `theta0 + i inc`, `i < beams`.
    fn new(
        origin: Point2<f64>,
        c: Vector2<f64>,
        rad: f64,
        theta0: f64,
        inc: f64,
        beams: usize,
    ) -> Other {
        let all = [(0, beams as i64 - 1), (1, 0)];
        let oc = c - origin.coords;
        let dist = oc.norm();
        let windows = if !(inc > 0.0 && dist > rad * (1.0 + 1e-9) + 1e-9) {
            // One beam, or the fan starts inside (or on) the disc: test every beam.
            all
        } else {
            // Beams within the disc's half-angle of its bearing, widened by two beams and
            // 1e-6 rad: beam directions are within a few ulp of their headings, and a beam
            // that far outside the tangent misses the disc by far more than the test's
            // rounding (it is only skipped where the exact test would say no, too).
            let half = (rad / dist).min(1.0).asin() + 1e-6 + 2.0 * inc;
            let bearing = oc.y.atan2(oc.x);
            let tau = std::f64::consts::TAU;
            let a = (bearing - half - theta0).rem_euclid(tau);
            let b = a + 2.0 * half;
            let range = |lo: f64, hi: f64| ((lo / inc).floor() as i64, (hi / inc).ceil() as i64);
            if 2.0 * half >= tau {
                all
            } else {
                [range(a, b), range(a - tau, b - tau)]
            }
        };
        Other {
            centre: c,
            radius: rad,
            windows,
        }
    }
}

impl Fan {
    /// Robot `i`'s fan, `None` without a laser.
    fn of(robots: &[Robot], i: usize) -> Option<Fan> {
        let r = &robots[i];
        let l = r.config.laser?;
        let origin = r.pose * Point2::new(l.mount_x, 0.0);
        let yaw = r.pose.rotation.angle();
        // Beam directions once per scan, by rotation (within ~1 ulp of sin_cos of each beam
        // angle; see multibot_grid::fan_directions), shared by the grid cast and the
        // robot-disc test below; a beam's direction depends only on its index.
        let theta0 = yaw + l.angle_min();
        let inc = l.angle_increment();
        let mut dirs = vec![[0.0; 2]; l.beams];
        fan_directions(theta0, inc, &mut dirs);
        let others = robots
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, o)| {
                Other::new(
                    origin,
                    o.pose.translation.vector,
                    o.config.radius,
                    theta0,
                    inc,
                    l.beams,
                )
            })
            .collect();
        Some(Fan {
            origin,
            dirs,
            others,
            max_range: l.max_range,
        })
    }

    /// Noise-free ranges (m) of beams `first..first + out.len()` of the fan (`dirs` are
    /// theirs) into `out`: the grid's (as f32, as the scan carries it), then the nearest other
    /// robot's disc, capped at the maximum range.
    fn cast(&self, caster: &RayCaster, first: usize, dirs: &[[f64; 2]], out: &mut [f64]) {
        let mut grid = [0f32; SCAN_BLOCK];
        for (k, (d, o)) in dirs
            .chunks(SCAN_BLOCK)
            .zip(out.chunks_mut(SCAN_BLOCK))
            .enumerate()
        {
            let g = &mut grid[..d.len()];
            caster.cast_fan_dirs(self.origin.x, self.origin.y, d, g);
            for (o, &range) in o.iter_mut().zip(g.iter()) {
                *o = (range as f64).min(self.max_range);
            }
            let start = (first + k * SCAN_BLOCK) as i64;
            let end = start + d.len() as i64 - 1;
            for other in &self.others {
                let oc = self.origin.coords - other.centre;
                let c = oc.norm_squared() - other.radius * other.radius;
                for &(lo, hi) in &other.windows {
                    for i in lo.max(start)..=hi.min(end) {
                        let j = (i - start) as usize;
                        // Ray-disc entry: |o + t dir - c| = rad.
                        let [dx, dy] = d[j];
                        let b = oc.dot(&Vector2::new(dx, dy));
                        let disc = b * b - c;
                        if disc >= 0.0 {
                            let t = -b - disc.sqrt();
                            if t >= 0.0 && t < o[j] {
                                o[j] = t;
                            }
                        }
                    }
                }
            }
        }
    }
}

/// All cores of the machine (at least 1).
fn all_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

impl Sim {
    /// A simulation of `robots` in `world`, seeded.
    pub fn new(world: World, robots: Vec<RobotConfig>, seed: u64) -> Result<Sim, SimError> {
        let max_range = robots
            .iter()
            .filter_map(|r| r.laser.map(|l| l.max_range))
            .chain(
                robots
                    .iter()
                    .filter_map(|r| r.bearings.map(|b| b.max_range)),
            )
            .chain(
                robots
                    .iter()
                    .filter_map(|r| r.relative.map(|b| b.max_range)),
            )
            .fold(10.0f64, f64::max);
        let caster = Arc::new(RayCaster::new(&world.grid, max_range));
        let mut sim = Sim {
            world,
            caster,
            robots: Vec::new(),
            time: 0.0,
            rng: ChaCha8Rng::seed_from_u64(seed),
            dynamics_step: 0.001,
            threads: all_cores(),
            version: 0,
            prepared: Prepared::default(),
            workers: None,
        };
        for cfg in robots {
            sim.add_robot(cfg)?;
        }
        Ok(sim)
    }

    /// Adds a robot (checked: valid parameters, a unique name, a free start pose).
    pub fn add_robot(&mut self, cfg: RobotConfig) -> Result<usize, SimError> {
        let bad = |reason: String| SimError::BadRobot {
            robot: cfg.name.clone(),
            reason,
        };
        if self.robots.iter().any(|r| r.config.name == cfg.name) {
            return Err(SimError::DuplicateName(cfg.name));
        }
        if !(cfg.radius.is_finite() && cfg.radius > 0.0) {
            return Err(bad(format!("radius must be > 0, got {}", cfg.radius)));
        }
        match &cfg.drive {
            DriveMode::Kinematic(l) => l.validate().map_err(bad)?,
            DriveMode::Dynamic(p) => p.validate().map_err(bad)?,
        }
        cfg.odometry.validate().map_err(bad)?;
        if let Some(l) = &cfg.laser {
            if l.beams == 0
                || !(l.max_range > l.min_range && l.min_range >= 0.0)
                || !(l.fov > 0.0 && l.fov <= std::f64::consts::TAU)
                || l.noise_stddev < 0.0
            {
                return Err(bad("laser: needs beams >= 1, 0 <= min_range < max_range, 0 < fov <= 2 pi, noise >= 0".into()));
            }
        }
        let pose = iso(cfg.start);
        self.check_free(&cfg.name, &pose, cfg.radius, None)?;
        self.version += 1;
        self.robots.push(Robot {
            odometry: Odometry::new(cfg.odometry),
            config: cfg,
            pose,
            twist: Twist2::default(),
            command: Twist2::default(),
            effort: [0.0; 2],
            wheels: WheelState::default(),
            collisions: 0,
        });
        Ok(self.robots.len() - 1)
    }

    fn check_free(
        &self,
        name: &str,
        pose: &Isometry2<f64>,
        radius: f64,
        skip: Option<usize>,
    ) -> Result<(), SimError> {
        let (x, y) = (pose.translation.x, pose.translation.y);
        if !(x.is_finite() && y.is_finite() && pose.rotation.angle().is_finite()) {
            return Err(SimError::NotFinite {
                robot: name.into(),
                what: "pose".into(),
            });
        }
        if self.world.grid.disc_collides(x, y, radius) {
            return Err(SimError::Blocked {
                robot: name.into(),
                x,
                y,
                what: "inside a wall or outside the map".into(),
            });
        }
        if let Some((j, other)) = self.robot_overlap(Vector2::new(x, y), radius, skip) {
            return Err(SimError::Blocked {
                robot: name.into(),
                x,
                y,
                what: format!("overlapping robot '{}' (#{j})", other),
            });
        }
        Ok(())
    }

    fn robot_overlap(
        &self,
        p: Vector2<f64>,
        radius: f64,
        skip: Option<usize>,
    ) -> Option<(usize, String)> {
        self.robots.iter().enumerate().find_map(|(j, o)| {
            let overlap = Some(j) != skip
                && (o.pose.translation.vector - p).norm() < radius + o.config.radius;
            overlap.then(|| (j, o.config.name.clone()))
        })
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }
    /// The robots.
    pub fn robots(&self) -> &[Robot] {
        &self.robots
    }
    /// Simulation time (s).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Index of the robot named `name`.
    pub fn index(&self, name: &str) -> Result<usize, SimError> {
        self.robots
            .iter()
            .position(|r| r.config.name == name)
            .ok_or_else(|| SimError::UnknownRobot(name.into()))
    }

    /// Sets a kinematic robot's velocity command (non-finite commands are refused).
    pub fn set_command(&mut self, i: usize, cmd: Twist2) -> Result<(), SimError> {
        let r = &mut self.robots[i];
        if !cmd.is_finite() {
            return Err(SimError::NotFinite {
                robot: r.config.name.clone(),
                what: "velocity command".into(),
            });
        }
        if !matches!(r.config.drive, DriveMode::Kinematic(_)) {
            return Err(SimError::WrongMode {
                robot: r.config.name.clone(),
                reason: "is in dynamic mode: send wheel_effort".into(),
            });
        }
        r.command = cmd;
        Ok(())
    }

    /// Sets a dynamic robot's wheel torques [right, left] (N m; non-finite refused).
    pub fn set_effort(&mut self, i: usize, effort: [f64; 2]) -> Result<(), SimError> {
        let r = &mut self.robots[i];
        if !effort.iter().all(|e| e.is_finite()) {
            return Err(SimError::NotFinite {
                robot: r.config.name.clone(),
                what: "wheel effort".into(),
            });
        }
        if !matches!(r.config.drive, DriveMode::Dynamic(_)) {
            return Err(SimError::WrongMode {
                robot: r.config.name.clone(),
                reason: "is in kinematic mode: send cmd_vel".into(),
            });
        }
        r.effort = effort;
        Ok(())
    }

    /// Advances by `dt` seconds. Robots move in index order; a robot whose next pose would
    /// touch a wall or another robot stays where it is, stops, and the collision is returned.
    pub fn step(&mut self, dt: f64) -> Vec<Collision> {
        let mut collisions = Vec::new();
        for i in 0..self.robots.len() {
            let r = &self.robots[i];
            let before = r.pose;
            let (next, twist, wheels) = match r.config.drive {
                DriveMode::Kinematic(limits) => {
                    let tw = limit_velocity(r.twist, r.command, &limits, dt);
                    // Wheel angles follow the body twist (0.12 m half track, 0.035 m wheels,
                    // the dynamic model's defaults) for joint_states.
                    let p = WheelParams::default();
                    let mut w = r.wheels;
                    w.speed_right = (tw.v + tw.w * p.half_track) / p.wheel_radius;
                    w.speed_left = (tw.v - tw.w * p.half_track) / p.wheel_radius;
                    w.angle_right += w.speed_right * dt;
                    w.angle_left += w.speed_left * dt;
                    (integrate(&before, tw, dt), tw, w)
                }
                DriveMode::Dynamic(p) => {
                    let mut w = r.wheels;
                    let mut pose = before;
                    let n = (dt / self.dynamics_step).ceil().max(1.0) as usize;
                    for _ in 0..n {
                        pose = dynamics::step(&p, &mut w, &pose, r.effort, dt / n as f64);
                    }
                    (pose, w.twist(&p), w)
                }
            };
            let radius = r.config.radius;
            let hit =
                if self
                    .world
                    .grid
                    .disc_collides(next.translation.x, next.translation.y, radius)
                {
                    Some(Obstacle::Wall)
                } else {
                    self.robot_overlap(next.translation.vector, radius, Some(i))
                        .map(|(j, _)| Obstacle::Robot(j))
                };
            let r = &mut self.robots[i];
            match hit {
                Some(with) => {
                    r.twist = Twist2::default();
                    r.wheels.speed_right = 0.0;
                    r.wheels.speed_left = 0.0;
                    r.collisions += 1;
                    collisions.push(Collision { robot: i, with });
                }
                None => {
                    r.pose = next;
                    r.twist = twist;
                    r.wheels = wheels;
                    r.odometry.step(&before, &next, &mut self.rng);
                }
            }
        }
        self.time += dt;
        self.version += 1;
        collisions
    }

    /// Threads used for per-robot sensor work (the laser fans of [`Sim::prepare_scans`]).
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Sets the threads for per-robot sensor work; 0 = all cores (the default). Results do
    /// not depend on it: every robot's scan is computed alone, and the noise is drawn in
    /// robot order afterwards.
    pub fn set_threads(&mut self, threads: usize) {
        self.threads = if threads == 0 { all_cores() } else { threads };
    }

    /// Casts every laser robot's fan for the current state at once, on [`Sim::threads`]
    /// threads (robots split in contiguous groups). The next [`Sim::scan`] of each robot, until
    /// the state changes, uses it; scans are then exactly what they would have been without
    /// this call (the random noise is still drawn inside `scan`, in call order).
    pub fn prepare_scans(&mut self) {
        let n = self.robots.len();
        let p = &mut self.prepared;
        p.ranges.resize_with(n, Vec::new);
        p.ready.clear();
        p.ready.resize(n, false);
        p.version = Some(self.version);
        // Per robot, serially: the fan's start, directions and the other robots' discs.
        let fans: Vec<Option<Fan>> = (0..n).map(|i| Fan::of(&self.robots, i)).collect();
        // Then the beams in blocks of SCAN_BLOCK, each block alone (a beam's range does not
        // depend on the others), taken from a shared counter by `threads` threads.
        let mut items: Vec<(usize, usize, usize)> = Vec::new(); // (robot, first beam, beams)
        for (i, fan) in fans.iter().enumerate() {
            let Some(fan) = fan else { continue };
            let out = &mut p.ranges[i];
            out.clear();
            out.resize(fan.dirs.len(), 0.0);
            for first in (0..fan.dirs.len()).step_by(SCAN_BLOCK) {
                items.push((i, first, SCAN_BLOCK.min(fan.dirs.len() - first)));
            }
        }
        let threads = self.threads.clamp(1, items.len().max(1));
        if threads == 1 {
            for &(i, first, len) in &items {
                let fan = fans[i].as_ref().expect("laser robot");
                let d = &fan.dirs[first..first + len];
                fan.cast(&self.caster, first, d, &mut p.ranges[i][first..first + len]);
            }
        } else {
            use std::sync::atomic::{AtomicUsize, Ordering};
            if self.workers.as_ref().map(|w| w.len()) != Some(threads - 1) {
                self.workers = Some(Workers::new(threads - 1));
            }
            let fans = Arc::new(fans);
            let items = Arc::new(items);
            let next = Arc::new(AtomicUsize::new(0));
            let (tx, rx) = std::sync::mpsc::channel::<(usize, Vec<f64>)>();
            let job = {
                let (fans, items, caster) = (fans.clone(), items.clone(), self.caster.clone());
                Arc::new(move || loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&(i, first, len)) = items.get(k) else {
                        break;
                    };
                    let fan = fans[i].as_ref().expect("laser robot");
                    let mut out = vec![0.0; len];
                    fan.cast(&caster, first, &fan.dirs[first..first + len], &mut out);
                    if tx.send((k, out)).is_err() {
                        break;
                    }
                })
            };
            self.workers.as_ref().expect("started above").run(job);
            // Every block's ranges, from whichever thread cast it (a worker that died
            // leaves its blocks to be cast here).
            let mut done = vec![false; items.len()];
            let mut left = items.len();
            while left > 0 {
                let Ok((k, out)) = rx.recv_timeout(std::time::Duration::from_secs(10)) else {
                    break;
                };
                let (i, first, len) = items[k];
                p.ranges[i][first..first + len].copy_from_slice(&out);
                done[k] = true;
                left -= 1;
            }
            for (k, &(i, first, len)) in items.iter().enumerate() {
                if !done[k] {
                    let fan = fans[i].as_ref().expect("laser robot");
                    let d = &fan.dirs[first..first + len];
                    fan.cast(&self.caster, first, d, &mut p.ranges[i][first..first + len]);
                }
            }
            for (i, f) in fans.iter().enumerate() {
                p.ready[i] = f.is_some();
            }
            return;
        }
        for (i, f) in fans.iter().enumerate() {
            p.ready[i] = f.is_some();
        }
    }

    /// [`Sim::prepare_scans`], then every robot's [`Sim::scan`] into `out[i]` (empty for
    /// robots without a laser).
    pub fn scan_all(&mut self, out: &mut Vec<Vec<f32>>) {
        self.prepare_scans();
        out.resize_with(self.robots.len(), Vec::new);
        for (i, o) in out.iter_mut().enumerate() {
            self.scan(i, o);
        }
    }

    /// Noise-free ranges (m) of robot `i`'s laser, walls and other robots, capped at the
    /// maximum range, into `out` (empty without a laser).
    fn clean_scan(caster: &RayCaster, robots: &[Robot], i: usize, out: &mut Vec<f64>) {
        out.clear();
        if let Some(fan) = Fan::of(robots, i) {
            out.resize(fan.dirs.len(), 0.0);
            fan.cast(caster, 0, &fan.dirs, out);
        }
    }

    /// A laser scan of robot `i` (ranges in m, +inf for no return), into `out`; the fan
    /// of [`Sim::prepare_scans`] when one is ready for the current state.
    pub fn scan(&mut self, i: usize, out: &mut Vec<f32>) {
        out.clear();
        let Some(l) = self.robots[i].config.laser else {
            return;
        };
        let p = &mut self.prepared;
        let mut clean = std::mem::take(p.ranges.get_mut(i).unwrap_or(&mut Vec::new()));
        if !(p.version == Some(self.version) && p.ready.get(i) == Some(&true)) {
            Self::clean_scan(&self.caster, &self.robots, i, &mut clean);
        }
        if let Some(r) = p.ready.get_mut(i) {
            *r = false;
        }
        out.extend(clean.iter().map(|&d| {
            if d >= l.max_range {
                f32::INFINITY
            } else {
                let n: f64 = StandardNormal.sample(&mut self.rng);
                let r = (d + l.noise_stddev * n).max(l.min_range);
                // A hit just inside the range that the noise pushes past it reads as no
                // return, as one beyond it does: a LaserScan range above range_max is invalid
                // (REP 117).
                if r > l.max_range {
                    f32::INFINITY
                } else {
                    r as f32
                }
            }
        }));
        if let Some(slot) = self.prepared.ranges.get_mut(i) {
            *slot = clean;
        }
    }

    fn line_of_sight(caster: &RayCaster, a: Point2<f64>, b: Point2<f64>) -> bool {
        let d = b - a;
        let dist = d.norm();
        // Landmarks sit in free cells near walls: visible if nothing blocks before them.
        caster.cast(a.x, a.y, d.y.atan2(d.x)) >= dist.min(caster.max_range()) - 1e-9
    }

    /// Landmark bearings of robot `i` and the error of the reported time (s).
    pub fn bearings(&mut self, i: usize) -> (Vec<Bearing>, f64) {
        let r = &self.robots[i];
        let Some(sensor) = r.config.bearings else {
            return (Vec::new(), 0.0);
        };
        let lms: Vec<Point2<f64>> = self
            .world
            .landmarks
            .iter()
            .map(|l| Point2::new(l.x, l.y))
            .collect();
        let caster = &self.caster;
        sensor.measure(
            &r.pose,
            &lms,
            |a, b| Self::line_of_sight(caster, a, b),
            &mut self.rng,
        )
    }

    /// Range and bearing of every other robot seen by robot `i` (high-level robots only).
    pub fn relative(&mut self, i: usize) -> Vec<RelativeObservation> {
        let r = &self.robots[i];
        let Some(sensor) = r.config.relative else {
            return Vec::new();
        };
        let targets: Vec<Point2<f64>> = self
            .robots
            .iter()
            .map(|o| Point2::from(o.pose.translation.vector))
            .collect();
        let caster = &self.caster;
        sensor.measure(
            &r.pose,
            &targets,
            |a, b| Self::line_of_sight(caster, a, b),
            &mut self.rng,
        )
    }

    /// Moves robot `i` to a pose (refused inside walls or other robots); it stops.
    pub fn teleport(&mut self, i: usize, pose: (f64, f64, f64)) -> Result<(), SimError> {
        let p = iso(pose);
        let name = self.robots[i].config.name.clone();
        self.check_free(&name, &p, self.robots[i].config.radius, Some(i))?;
        self.version += 1;
        let r = &mut self.robots[i];
        r.pose = p;
        r.twist = Twist2::default();
        r.command = Twist2::default();
        r.effort = [0.0; 2];
        r.wheels.speed_right = 0.0;
        r.wheels.speed_left = 0.0;
        Ok(())
    }

    /// Puts robot `i` back at its start pose with fresh odometry.
    pub fn reset_robot(&mut self, i: usize) -> Result<(), SimError> {
        let start = self.robots[i].config.start;
        self.teleport(i, start)?;
        let r = &mut self.robots[i];
        r.odometry.reset();
        r.wheels = WheelState::default();
        r.collisions = 0;
        Ok(())
    }

    /// Resets every robot and the clock.
    pub fn reset_world(&mut self) -> Result<(), SimError> {
        // Park everyone at their starts (in two passes, so swaps do not collide).
        self.version += 1;
        for r in &mut self.robots {
            r.pose = iso(r.config.start);
        }
        for i in 0..self.robots.len() {
            self.reset_robot(i)?;
        }
        self.time = 0.0;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lab() -> World {
        World::embedded("lab").unwrap()
    }

    #[test]
    fn facing_a_wall_reads_its_distance() {
        // The lab's interior is [0.1, 4.9]^2: at x = 2, facing +x, the laser (0.1 m ahead)
        // sees the wall 2.8 m away.
        let mut cfg = RobotConfig::new("r", (2.0, 2.5, 0.0));
        cfg.laser = Some(LaserConfig {
            noise_stddev: 0.0,
            ..Default::default()
        });
        let mut sim = Sim::new(lab(), vec![cfg], 1).unwrap();
        let mut scan = Vec::new();
        sim.scan(0, &mut scan);
        assert_eq!(scan.len(), 1080);
        let mid = scan[540].min(scan[539]);
        assert!((mid as f64 - 2.8).abs() < 0.051, "{mid}");
        // With noise, the mean over many scans is still right and the spread is 1 cm.
        let mut noisy = Sim::new(lab(), vec![RobotConfig::new("r", (2.0, 2.5, 0.0))], 2).unwrap();
        let reads: Vec<f64> = (0..400)
            .map(|_| {
                noisy.scan(0, &mut scan);
                scan[540] as f64
            })
            .collect();
        let mean = reads.iter().sum::<f64>() / reads.len() as f64;
        let sd =
            (reads.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / reads.len() as f64).sqrt();
        assert!(
            (mean - mid as f64).abs() < 0.003 && (sd - 0.01).abs() < 0.002,
            "mean {mean} sd {sd}"
        );
    }

    #[test]
    fn a_velocity_command_moves_the_robot_and_odometry_follows() {
        let mut sim = Sim::new(lab(), vec![RobotConfig::new("r", (1.0, 2.5, 0.0))], 3).unwrap();
        sim.set_command(0, Twist2 { v: 0.4, w: 0.0 }).unwrap();
        for _ in 0..500 {
            assert!(sim.step(0.01).is_empty());
        }
        let r = &sim.robots()[0];
        // 5 s at 0.4 m/s after a 0.4 s ramp: 1.92 m.
        assert!(
            (r.pose.translation.x - 2.92).abs() < 0.01,
            "{}",
            r.pose.translation.x
        );
        assert!((r.odometry.pose().translation.x - 1.92).abs() < 0.2);
        assert!(sim
            .set_command(
                0,
                Twist2 {
                    v: f64::NAN,
                    w: 0.0
                }
            )
            .is_err());
        assert!(sim.set_effort(0, [0.1, 0.1]).is_err()); // kinematic robot
    }

    #[test]
    fn collisions_stop_motion_and_are_reported() {
        let robots = vec![
            RobotConfig::new("a", (4.0, 2.5, 0.0)),
            RobotConfig::new("b", (1.0, 1.0, 0.0)),
        ];
        let mut sim = Sim::new(lab(), robots, 4).unwrap();
        sim.set_command(0, Twist2 { v: 0.4, w: 0.0 }).unwrap();
        let mut hits = Vec::new();
        for _ in 0..600 {
            hits.extend(sim.step(0.01));
        }
        assert!(hits
            .iter()
            .any(|c| c.robot == 0 && c.with == Obstacle::Wall));
        let x = sim.robots()[0].pose.translation.x;
        assert!(x <= 4.9 - 0.18 + 1e-9 && x > 4.5, "{x}");
        // Robot against robot.
        let robots = vec![
            RobotConfig::new("a", (1.0, 2.5, 0.0)),
            RobotConfig::new("b", (2.0, 2.5, 0.0)),
        ];
        let mut sim = Sim::new(lab(), robots, 4).unwrap();
        sim.set_command(0, Twist2 { v: 0.4, w: 0.0 }).unwrap();
        let mut hits = Vec::new();
        for _ in 0..400 {
            hits.extend(sim.step(0.01));
        }
        assert!(hits.iter().any(|c| c.with == Obstacle::Robot(1)));
        let gap = (sim.robots()[0].pose.translation.vector
            - sim.robots()[1].pose.translation.vector)
            .norm();
        assert!(gap >= 0.36 - 1e-9, "{gap}");
    }

    #[test]
    fn teleport_and_spawn_are_checked() {
        let robots = vec![
            RobotConfig::new("a", (1.0, 2.5, 0.0)),
            RobotConfig::new("b", (3.0, 2.5, 0.0)),
        ];
        let mut sim = Sim::new(lab(), robots, 5).unwrap();
        assert!(matches!(
            sim.teleport(0, (0.05, 2.5, 0.0)),
            Err(SimError::Blocked { .. })
        ));
        assert!(matches!(
            sim.teleport(0, (3.1, 2.5, 0.0)),
            Err(SimError::Blocked { .. })
        ));
        assert!(matches!(
            sim.teleport(0, (f64::NAN, 2.5, 0.0)),
            Err(SimError::NotFinite { .. })
        ));
        sim.teleport(0, (2.0, 4.0, 1.0)).unwrap();
        assert_eq!(sim.robots()[0].pose.translation.y, 4.0);
        assert!(matches!(sim.index("zz"), Err(SimError::UnknownRobot(_))));
        assert!(matches!(
            Sim::new(lab(), vec![RobotConfig::new("x", (0.0, 0.0, 0.0))], 1),
            Err(SimError::Blocked { .. })
        ));
        let dup = vec![
            RobotConfig::new("x", (1.0, 1.0, 0.0)),
            RobotConfig::new("x", (3.0, 3.0, 0.0)),
        ];
        assert!(matches!(
            Sim::new(lab(), dup, 1),
            Err(SimError::DuplicateName(_))
        ));
        sim.reset_world().unwrap();
        assert_eq!(sim.robots()[0].pose.translation.x, 1.0);
    }

    #[test]
    fn other_robots_show_in_scans_and_relative_observations() {
        let mut a = RobotConfig::new("a", (1.0, 2.5, 0.0));
        a.laser = Some(LaserConfig {
            noise_stddev: 0.0,
            ..Default::default()
        });
        a.relative = Some(RelativeSensor {
            range_stddev: 0.0,
            bearing_stddev: 0.0,
            ..Default::default()
        });
        let mut sim = Sim::new(lab(), vec![a, RobotConfig::new("b", (3.0, 2.5, 0.0))], 6).unwrap();
        let mut scan = Vec::new();
        sim.scan(0, &mut scan);
        // Laser at x = 1.1; robot b's disc starts at 3.0 - 0.18 = 2.82.
        assert!(
            (scan[540].min(scan[539]) as f64 - 1.72).abs() < 0.01,
            "{}",
            scan[540]
        );
        let rel = sim.relative(0);
        assert_eq!(rel.len(), 1);
        assert!((rel[0].range - 2.0).abs() < 1e-9 && rel[0].bearing.abs() < 1e-9);
        let (b, _) = sim.bearings(0);
        assert!(!b.is_empty(), "the lab's landmarks are visible from inside");
    }

    #[test]
    fn same_seed_same_run() {
        let run = |seed| {
            let mut robots = vec![
                RobotConfig::new("a", (1.0, 1.0, 0.3)),
                RobotConfig::new("b", (3.5, 3.5, 2.0)),
            ];
            robots[1].drive = DriveMode::Dynamic(WheelParams::default());
            let mut sim = Sim::new(lab(), robots, seed).unwrap();
            sim.set_command(0, Twist2 { v: 0.3, w: 0.4 }).unwrap();
            sim.set_effort(1, [0.05, 0.04]).unwrap();
            let mut scan = Vec::new();
            let mut digest = Vec::new();
            for k in 0..300 {
                sim.step(0.01);
                if k % 10 == 0 {
                    sim.scan(0, &mut scan);
                    digest.extend(scan.iter().step_by(97).copied());
                }
            }
            let r = &sim.robots()[1];
            (digest, *sim.robots()[0].odometry.pose(), r.pose, r.wheels)
        };
        assert_eq!(run(8), run(8));
        assert_ne!(run(8).0, run(9).0);
    }

    /// Six robots driving in the office, scanned every 10 steps in one of three ways; the
    /// bits of every range of every scan, and the final poses.
    fn office_run(how: &str, threads: usize) -> (Vec<u32>, Vec<(f64, f64)>) {
        let world = World::embedded("office").unwrap();
        let robots: Vec<RobotConfig> = world
            .spawn_poses
            .iter()
            .take(6)
            .enumerate()
            .map(|(i, p)| {
                let mut r = RobotConfig::new(&format!("r{i}"), *p);
                if i == 4 {
                    // One robot without a laser among them.
                    r.laser = None;
                }
                r
            })
            .collect();
        let mut sim = Sim::new(world, robots, 21).unwrap();
        sim.set_threads(threads);
        for i in 0..6 {
            sim.set_command(
                i,
                Twist2 {
                    v: 0.4,
                    w: 0.2 - 0.07 * i as f64,
                },
            )
            .unwrap();
        }
        let mut bits = Vec::new();
        let mut scans = Vec::new();
        let mut one = Vec::new();
        for k in 0..200 {
            sim.step(0.01);
            if k == 100 {
                // A prepared set that goes stale: a teleport moves a robot after it.
                sim.prepare_scans();
                sim.teleport(
                    2,
                    (
                        sim.robots()[2].config.start.0,
                        sim.robots()[2].config.start.1,
                        1.0,
                    ),
                )
                .unwrap();
            }
            if k % 10 != 0 {
                continue;
            }
            if how == "all" {
                sim.scan_all(&mut scans);
            } else {
                if how == "prepared" {
                    sim.prepare_scans();
                }
                scans.clear();
                for i in 0..6 {
                    sim.scan(i, &mut one);
                    scans.push(one.clone());
                    // A second scan of the same state draws new noise on the same fan.
                    if i == 0 {
                        sim.scan(i, &mut one);
                        scans.push(one.clone());
                    }
                }
            }
            for s in &scans {
                bits.extend(s.iter().map(|r| r.to_bits()));
            }
            bits.push(u32::MAX);
        }
        let poses = sim
            .robots()
            .iter()
            .map(|r| (r.pose.translation.x, r.pose.translation.y))
            .collect();
        (bits, poses)
    }

    #[test]
    fn scans_do_not_depend_on_threads_or_preparation() {
        let plain = office_run("plain", 1);
        assert!(plain.0.len() > 20 * 5 * 1080, "scans were taken");
        for threads in [1, 2, 3, 7] {
            assert_eq!(office_run("prepared", threads), plain, "{threads} threads");
        }
        // scan_all takes one scan a robot (no second scan of r0): compare with that.
        let all = office_run("all", 2);
        assert_eq!(all, office_run("all", 1));
        assert_ne!(all.0, plain.0);
        let mut sim = Sim::new(lab(), vec![RobotConfig::new("r", (2.0, 2.5, 0.0))], 1).unwrap();
        sim.set_threads(0);
        assert!(sim.threads() >= 1);
        sim.set_threads(5);
        assert_eq!(sim.threads(), 5);
    }

    #[test]
    fn noisy_ranges_never_leave_the_laser_limits() {
        // Walls of the lab about the 2.5 m range away and a 0.3 m noise: readings the noise
        // pushes past max_range are no return (+inf), never a finite value above it.
        let mut cfg = RobotConfig::new("r", (2.0, 2.5, 0.0));
        cfg.laser = Some(LaserConfig {
            max_range: 2.5,
            noise_stddev: 0.3,
            ..Default::default()
        });
        let mut sim = Sim::new(lab(), vec![cfg], 3).unwrap();
        let (mut out, mut finite, mut none) = (Vec::new(), 0, 0);
        for _ in 0..20 {
            sim.scan(0, &mut out);
            for &r in &out {
                if r.is_finite() {
                    assert!((0.05..=2.5).contains(&r), "{r}");
                    finite += 1;
                } else {
                    none += 1;
                }
            }
        }
        assert!(
            finite > 1000 && none > 1000,
            "{finite} finite, {none} no return"
        );
    }

    #[test]
    fn disc_windows_skip_only_beams_that_miss() {
        // The fan's per-robot beam windows against testing every beam of every disc, bit
        // for bit: robots near and far, touching, overlapping the laser, behind it, at every
        // yaw and across the fan's wrap-around, narrow and full fans.
        use rand::Rng;
        let world = World::embedded("lab").unwrap();
        let caster = RayCaster::new(&world.grid, 10.0);
        let mut rng = ChaCha8Rng::seed_from_u64(77);
        for case in 0..400 {
            let fov = [std::f64::consts::TAU, 4.71238898, 1.0, 0.05][case % 4];
            let beams = [1080, 360, 7, 2][case % 4];
            let laser = LaserConfig {
                fov,
                beams,
                ..Default::default()
            };
            let pose = |rng: &mut ChaCha8Rng| {
                (
                    rng.random_range(0.5..4.5),
                    rng.random_range(0.5..4.5),
                    rng.random_range(-4.0..4.0),
                )
            };
            let mut robots = Vec::new();
            let p0 = pose(&mut rng);
            let mut r0 = RobotConfig::new("r0", p0);
            r0.laser = Some(laser);
            robots.push(r0);
            for k in 1..6 {
                // Some robots right at the laser (closer than their radius), some touching.
                let p = match k {
                    1 => (p0.0 + 0.05, p0.1, 0.0),
                    2 => (p0.0 + 0.1 + 0.2 * p0.2.cos(), p0.1 + 0.2 * p0.2.sin(), 0.0),
                    _ => pose(&mut rng),
                };
                robots.push(RobotConfig::new(&format!("r{k}"), p));
            }
            // Build robots directly (overlaps are allowed here: only the scan maths counts).
            let robots: Vec<Robot> = robots
                .into_iter()
                .map(|cfg| Robot {
                    odometry: Odometry::new(cfg.odometry),
                    pose: iso(cfg.start),
                    config: cfg,
                    twist: Twist2::default(),
                    command: Twist2::default(),
                    effort: [0.0; 2],
                    wheels: WheelState::default(),
                    collisions: 0,
                })
                .collect();
            let fan = Fan::of(&robots, 0).unwrap();
            let mut got = vec![0.0; beams];
            fan.cast(&caster, 0, &fan.dirs, &mut got);
            let mut grid = vec![0f32; beams];
            caster.cast_fan_dirs(fan.origin.x, fan.origin.y, &fan.dirs, &mut grid);
            for (b, &[dx, dy]) in fan.dirs.iter().enumerate() {
                let dir = Vector2::new(dx, dy);
                let mut d = (grid[b] as f64).min(laser.max_range);
                for o in &robots[1..] {
                    let oc = fan.origin.coords - o.pose.translation.vector;
                    let bb = oc.dot(&dir);
                    let disc = bb * bb - (oc.norm_squared() - o.config.radius * o.config.radius);
                    if disc >= 0.0 {
                        let t = -bb - disc.sqrt();
                        if t >= 0.0 && t < d {
                            d = t;
                        }
                    }
                }
                assert_eq!(got[b].to_bits(), d.to_bits(), "case {case} beam {b}");
            }
        }
    }
}

//! The adversarial game arena (spec `learning-grawolf.md`): a circle (the goal) in the middle
//! of the field; the attacker tries to reach it, the defender to prevent it. Reaching the
//! circle ends the trial with +1 for the attacker and -1 for the defender; otherwise the
//! trial ends after `trial_duration` with no reward. Robots are holonomic small-size robots
//! driven by navigation target points (the learners' actions) through a 100 ms actuation
//! latency; a point controller with speed and acceleration limits stands in for the paper's
//! motion control.
//!
//! Two arenas. [`GameConfig::default`] is the paper's protocol: each robot's navigation
//! steers round the other, as the paper's robots do (the learners' actions are "target
//! points for the obstacle avoidance module"; see [`avoid`]), and the robot model and goal
//! size, which the paper does not give, are chosen so that trials last what its Figures 2-3
//! show (2.7 to 7.2 s; random against random about 3 s). [`GameConfig::open`] is the arena
//! this crate had first: no avoidance (robots that meet shove each other), 2 m/s, 3 m/s^2, a
//! 0.5 m circle; there the attacker scores in about 1.4 s whatever either side does, and
//! every learning effect sits in the second decimal.
//!
//! Reset (spec: "attacker 1 m from the circle, defender half-way between"): the attacker is
//! placed `attacker_distance` from the circle's edge, at a random angle about its centre
//! (seeded); the defender at the midpoint between the attacker and the nearest point of the
//! circle.

use std::collections::VecDeque;

use nalgebra::Vector2;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Game parameters. Defaults: the paper's setting where it gives it (10 s trials, attacker
/// 1 m from the circle, 100 ms latency, small-size robots); where it does not, values chosen
/// from a small grid for the length of random-against-random trials only (algo/learning
/// README, "The arena").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GameConfig {
    /// Goal circle centre (m, map frame).
    pub goal_center: Vector2<f64>,
    /// Goal circle radius (m); 0.25 m (not in the paper; `open()`: 0.5 m).
    pub goal_radius: f64,
    /// Trial time limit (s); 10 s in the paper.
    pub trial_duration: f64,
    /// Attacker's start distance from the circle's edge (m); 1 m in the paper.
    pub attacker_distance: f64,
    /// Speed limit of both robots (m/s); 1.5 m/s (not in the paper; `open()`: 2 m/s).
    pub max_speed: f64,
    /// Acceleration limit (m/s^2); 2 m/s^2 (not in the paper; `open()`: 3 m/s^2).
    pub max_acceleration: f64,
    /// Actuation latency (s): a target takes effect this long after it is given; 0.1 s.
    pub latency: f64,
    /// Robot radius (m); 0.09 m (180 mm diameter).
    pub robot_radius: f64,
    /// Obstacle avoidance below the learners: each robot drives round the other ([`avoid`])
    /// instead of straight at its target. On (`open()`: off).
    pub avoidance: bool,
    /// Clearance the avoidance keeps between the robots' edges (m), beyond contact; 0.2 m
    /// (not in the paper).
    pub avoidance_margin: f64,
}

impl Default for GameConfig {
    fn default() -> Self {
        GameConfig {
            goal_center: Vector2::new(4.0, 3.0),
            goal_radius: 0.25,
            trial_duration: 10.0,
            attacker_distance: 1.0,
            max_speed: 1.5,
            max_acceleration: 2.0,
            latency: 0.1,
            robot_radius: 0.09,
            avoidance: true,
            avoidance_margin: 0.2,
        }
    }
}

impl GameConfig {
    /// The open arena (the crate's first): no obstacle avoidance, 2 m/s, 3 m/s^2, a 0.5 m
    /// circle. The attacker scores in about 1.4 s against any defender.
    pub fn open() -> Self {
        GameConfig {
            goal_radius: 0.5,
            max_speed: 2.0,
            max_acceleration: 3.0,
            avoidance: false,
            ..GameConfig::default()
        }
    }

    /// The distance between centres the avoidance keeps (m).
    pub fn avoidance_radius(&self) -> f64 {
        2.0 * self.robot_radius + self.avoidance_margin
    }

    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<(), String> {
        let finite = |name: &str, x: f64| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(format!("game.{name} must be finite, got {x}"))
            }
        };
        finite("goal_center.x", self.goal_center.x)?;
        finite("goal_center.y", self.goal_center.y)?;
        for (name, x) in [
            ("goal_radius", self.goal_radius),
            ("trial_duration", self.trial_duration),
            ("attacker_distance", self.attacker_distance),
            ("max_speed", self.max_speed),
            ("max_acceleration", self.max_acceleration),
            ("robot_radius", self.robot_radius),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(format!("game.{name} must be finite and > 0, got {x}"));
            }
        }
        for (name, x) in [
            ("latency", self.latency),
            ("avoidance_margin", self.avoidance_margin),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(format!("game.{name} must be finite and >= 0, got {x}"));
            }
        }
        Ok(())
    }
}

/// The target a robot at `position` drives to when it heads for `target` around a disc
/// obstacle of radius `radius` centred at `obstacle` (the other robot, inflated): the target
/// itself when the straight segment keeps clear of the disc, or when the target lies inside
/// it (contact is then resolved physically); otherwise a point as far away as the target
/// along the tangent from `position` to the disc on the target's side (the shortest way
/// round a disc follows that tangent, and keeping the distance keeps the point controller
/// from braking for the detour). A robot already inside the disc slides: the component of its
/// heading towards the obstacle is removed.
pub fn avoid(
    position: Vector2<f64>,
    target: Vector2<f64>,
    obstacle: Vector2<f64>,
    radius: f64,
) -> Vector2<f64> {
    let to_t = target - position;
    let dist_t = to_t.norm();
    if dist_t < 1e-9 || (target - obstacle).norm() <= radius {
        return target;
    }
    let rel = obstacle - position;
    let d_o = rel.norm();
    if d_o < 1e-12 {
        return target;
    }
    if d_o <= radius {
        let n = -rel / d_o;
        let along = to_t.dot(&n);
        if along >= 0.0 {
            return target;
        }
        let slide = to_t - n * along;
        let dir = if slide.norm() > 1e-9 {
            slide / slide.norm()
        } else {
            Vector2::new(-n.y, n.x)
        };
        return position + dir * dist_t;
    }
    let u = to_t / dist_t;
    let s = rel.dot(&u);
    if s <= 0.0 || s >= dist_t || (rel - u * s).norm() >= radius {
        // Behind, beyond the target (the target is outside the disc), or clear to the side.
        return target;
    }
    let beta = (radius / d_o).asin();
    // The target's side of the line to the obstacle (left when exactly behind it).
    let side = if rel.x * to_t.y - rel.y * to_t.x >= 0.0 {
        1.0
    } else {
        -1.0
    };
    let (sin, cos) = (side * beta).sin_cos();
    let r = rel / d_o;
    let dir = Vector2::new(cos * r.x - sin * r.y, sin * r.x + cos * r.y);
    position + dir * dist_t
}

/// How a trial ended (values as in `multibot_msgs/GameState`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Still running.
    Running = 0,
    /// The attacker reached the circle.
    AttackerScored = 1,
    /// Time ran out.
    Timeout = 2,
}

/// Which robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    Attacker,
    Defender,
}

/// One holonomic robot: position, velocity, the target it drives to, and targets in flight.
#[derive(Debug, Clone)]
pub struct GameRobot {
    /// Position (m).
    pub position: Vector2<f64>,
    /// Velocity (m/s).
    pub velocity: Vector2<f64>,
    /// The target being executed.
    pub target: Vector2<f64>,
    pending: VecDeque<(f64, Vector2<f64>)>,
}

impl GameRobot {
    fn at(p: Vector2<f64>) -> Self {
        GameRobot {
            position: p,
            velocity: Vector2::zeros(),
            target: p,
            pending: VecDeque::new(),
        }
    }

    fn drive(&mut self, cfg: &GameConfig, dt: f64, other: Vector2<f64>) {
        let target = if cfg.avoidance {
            avoid(self.position, self.target, other, cfg.avoidance_radius())
        } else {
            self.target
        };
        point_controller_step(
            &mut self.position,
            &mut self.velocity,
            target,
            cfg.max_speed,
            cfg.max_acceleration,
            dt,
        );
    }
}

/// One step of `dt` of the game's point controller, the one law the arena moves its robots
/// by and the learners predict their own motion with: the velocity towards `target` that
/// brakes in time to stop there (`min(max_speed, sqrt(2 a d), d / dt)`), reached within the
/// acceleration limit `max_acceleration * dt`; then the position moves by it.
pub fn point_controller_step(
    position: &mut Vector2<f64>,
    velocity: &mut Vector2<f64>,
    target: Vector2<f64>,
    max_speed: f64,
    max_acceleration: f64,
    dt: f64,
) {
    let to = target - *position;
    let dist = to.norm();
    let desired = if dist < 1e-9 {
        Vector2::zeros()
    } else {
        to / dist
            * max_speed
                .min((2.0 * max_acceleration * dist).sqrt())
                .min(dist / dt)
    };
    let dv = desired - *velocity;
    let max_dv = max_acceleration * dt;
    *velocity += if dv.norm() > max_dv {
        dv * (max_dv / dv.norm())
    } else {
        dv
    };
    *position += *velocity * dt;
}

/// Result of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepResult {
    /// The outcome of the trial this step ended, or `Running`.
    pub outcome: Outcome,
    /// Reward of this step: attacker, defender.
    pub rewards: (f64, f64),
}

/// The arena state.
#[derive(Debug, Clone)]
pub struct Game {
    cfg: GameConfig,
    rng: ChaCha8Rng,
    /// Trial counter, from 0.
    pub trial: u32,
    /// Time since the trial started (s).
    pub trial_time: f64,
    /// Simulation time (s).
    pub time: f64,
    /// The attacker.
    pub attacker: GameRobot,
    /// The defender.
    pub defender: GameRobot,
    /// Outcome of the last finished trial.
    pub last_outcome: Outcome,
}

impl Game {
    /// A game whose first trial starts at time 0.
    pub fn new(cfg: GameConfig, rng: ChaCha8Rng) -> Self {
        let mut g = Game {
            cfg,
            rng,
            trial: 0,
            trial_time: 0.0,
            time: 0.0,
            attacker: GameRobot::at(Vector2::zeros()),
            defender: GameRobot::at(Vector2::zeros()),
            last_outcome: Outcome::Running,
        };
        g.reset_positions();
        g
    }

    /// The configuration.
    pub fn config(&self) -> &GameConfig {
        &self.cfg
    }

    fn reset_positions(&mut self) {
        let c = &self.cfg;
        let angle: f64 = self
            .rng
            .random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let dir = Vector2::new(angle.cos(), angle.sin());
        let attacker = c.goal_center + dir * (c.goal_radius + c.attacker_distance);
        let edge = c.goal_center + dir * c.goal_radius;
        self.attacker = GameRobot::at(attacker);
        self.defender = GameRobot::at((attacker + edge) / 2.0);
        self.trial_time = 0.0;
    }

    /// Gives a robot a new navigation target; it takes effect after the latency.
    /// Non-finite targets are refused.
    pub fn command(&mut self, role: Role, target: Vector2<f64>) -> Result<(), String> {
        if !(target.x.is_finite() && target.y.is_finite()) {
            return Err(format!("non-finite target ({}, {})", target.x, target.y));
        }
        let due = self.time + self.cfg.latency;
        let r = match role {
            Role::Attacker => &mut self.attacker,
            Role::Defender => &mut self.defender,
        };
        r.pending.push_back((due, target));
        Ok(())
    }

    /// Advances the game by `dt` seconds. A finished trial is reset at once (a new trial
    /// starts with the next step), and its outcome and rewards are returned.
    pub fn step(&mut self, dt: f64) -> StepResult {
        self.time += dt;
        self.trial_time += dt;
        let now = self.time + 1e-12;
        // Both robots plan from where the other was at the start of the step.
        let others = [self.defender.position, self.attacker.position];
        for (r, other) in [&mut self.attacker, &mut self.defender]
            .into_iter()
            .zip(others)
        {
            while r.pending.front().is_some_and(|(due, _)| *due <= now) {
                r.target = r.pending.pop_front().expect("front exists").1;
            }
            r.drive(&self.cfg, dt, other);
        }
        // Robots do not overlap: separate them along the contact normal.
        let d = self.attacker.position - self.defender.position;
        let min = 2.0 * self.cfg.robot_radius;
        if d.norm() < min {
            let n = if d.norm() > 1e-12 {
                d / d.norm()
            } else {
                Vector2::new(1.0, 0.0)
            };
            let push = (min - d.norm()) / 2.0;
            self.attacker.position += n * push;
            self.defender.position -= n * push;
            for (r, s) in [(&mut self.attacker, 1.0), (&mut self.defender, -1.0)] {
                let approaching = r.velocity.dot(&n) * s;
                if approaching < 0.0 {
                    r.velocity -= n * (approaching * s);
                }
            }
        }
        let scored = (self.attacker.position - self.cfg.goal_center).norm() <= self.cfg.goal_radius;
        let outcome = if scored {
            Outcome::AttackerScored
        } else if self.trial_time >= self.cfg.trial_duration - 1e-9 {
            Outcome::Timeout
        } else {
            Outcome::Running
        };
        if outcome == Outcome::Running {
            return StepResult {
                outcome,
                rewards: (0.0, 0.0),
            };
        }
        self.last_outcome = outcome;
        self.trial += 1;
        self.reset_positions();
        let rewards = if outcome == Outcome::AttackerScored {
            (1.0, -1.0)
        } else {
            (0.0, 0.0)
        };
        StepResult { outcome, rewards }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn game(seed: u64) -> Game {
        Game::new(GameConfig::default(), ChaCha8Rng::seed_from_u64(seed))
    }

    #[test]
    fn reset_places_the_robots_as_the_paper_says() {
        let g = game(3);
        let c = g.config();
        let da = (g.attacker.position - c.goal_center).norm();
        assert!((da - (c.goal_radius + c.attacker_distance)).abs() < 1e-12);
        let dd = (g.defender.position - c.goal_center).norm();
        assert!((dd - (c.goal_radius + c.attacker_distance / 2.0)).abs() < 1e-12);
        // on the same ray
        let a = (g.attacker.position - c.goal_center).normalize();
        let d = (g.defender.position - c.goal_center).normalize();
        assert!((a - d).norm() < 1e-12);
    }

    #[test]
    fn idle_trial_times_out_after_ten_seconds_without_reward() {
        let mut g = game(1);
        let mut steps = 0;
        loop {
            steps += 1;
            let r = g.step(0.01);
            if r.outcome != Outcome::Running {
                assert_eq!(r.outcome, Outcome::Timeout);
                assert_eq!(r.rewards, (0.0, 0.0));
                break;
            }
        }
        assert_eq!(steps, 1000);
        assert_eq!(g.trial, 1);
        assert_eq!(g.trial_time, 0.0);
    }

    #[test]
    fn unopposed_attacker_scores_and_rewards_are_zero_sum() {
        let mut g = game(2);
        // Defender moves out of the way, attacker drives to the centre.
        let away = g.config().goal_center + Vector2::new(3.0, 3.0);
        g.command(Role::Defender, away).unwrap();
        g.command(Role::Attacker, g.config().goal_center).unwrap();
        let mut t = 0.0;
        let r = loop {
            let r = g.step(0.01);
            t += 0.01;
            if r.outcome != Outcome::Running {
                break r;
            }
        };
        assert_eq!(r.outcome, Outcome::AttackerScored);
        assert_eq!(r.rewards, (1.0, -1.0));
        assert!(t < 2.0, "took {t} s for 1 m");
    }

    #[test]
    fn commands_wait_for_the_latency() {
        let mut g = game(4);
        let start = g.attacker.position;
        g.command(Role::Attacker, start + Vector2::new(1.0, 0.0))
            .unwrap();
        for _ in 0..9 {
            g.step(0.01);
        }
        assert_eq!(g.attacker.position, start, "moved before 100 ms");
        g.step(0.01);
        g.step(0.01);
        assert!(g.attacker.position.x > start.x);
        assert!(g
            .command(Role::Attacker, Vector2::new(f64::NAN, 0.0))
            .is_err());
    }

    #[test]
    fn robots_never_overlap_and_runs_repeat() {
        let run = |seed| {
            let mut g = game(seed);
            let (a, d) = (g.attacker.position, g.defender.position);
            g.command(Role::Attacker, d).unwrap();
            g.command(Role::Defender, a).unwrap();
            for _ in 0..300 {
                g.step(0.01);
                let gap = (g.attacker.position - g.defender.position).norm();
                assert!(gap >= 2.0 * g.config().robot_radius - 1e-9, "overlap {gap}");
            }
            (g.attacker.position, g.defender.position, g.trial)
        };
        assert_eq!(run(9), run(9));
    }

    #[test]
    fn avoidance_follows_the_tangent_round_a_disc_in_the_way() {
        let p = Vector2::new(0.0, 0.0);
        let t = Vector2::new(2.0, 0.0);
        let r = 0.3;
        // Clear: the target itself (beside, behind, beyond the target).
        for o in [
            Vector2::new(1.0, 0.5),
            Vector2::new(-1.0, 0.0),
            Vector2::new(2.5, 0.0),
        ] {
            assert_eq!(avoid(p, t, o, r), t);
        }
        // A target inside the disc is driven to (contact is physical).
        assert_eq!(avoid(p, t, Vector2::new(1.9, 0.1), r), t);
        // In the way, slightly below the line: pass above, along the tangent, at the target's
        // distance.
        let o = Vector2::new(1.0, -0.1);
        let w = avoid(p, t, o, r);
        assert!(((w - p).norm() - 2.0).abs() < 1e-12);
        assert!(w.y > 0.0);
        let u = (w - p) / (w - p).norm();
        let miss = ((o - p) - u * (o - p).dot(&u)).norm();
        assert!((miss - r).abs() < 1e-12, "tangent misses by {miss}");
        // Inside the disc: the heading loses its component towards the obstacle.
        let o = Vector2::new(0.2, 0.0);
        let w = avoid(p, t, o, r);
        assert!((w - p).dot(&(o - p)) <= 1e-12);
        assert!(((w - p).norm() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn with_avoidance_the_attacker_drives_round_a_still_defender_without_it_is_stopped() {
        for cfg in [GameConfig::open(), GameConfig::default()] {
            let mut g = Game::new(cfg, ChaCha8Rng::seed_from_u64(6));
            // The defender stands on the straight line to the centre.
            g.command(Role::Attacker, cfg.goal_center).unwrap();
            let mut closest = f64::INFINITY;
            let mut t = 0.0;
            let r = loop {
                let r = g.step(0.01);
                t += 0.01;
                if r.outcome != Outcome::Running {
                    break r;
                }
                closest = closest.min((g.attacker.position - g.defender.position).norm());
            };
            if cfg.avoidance {
                assert_eq!(r.outcome, Outcome::AttackerScored);
                assert!(
                    closest >= cfg.avoidance_radius() - 0.02,
                    "came {closest} m close"
                );
                assert!(t < 3.0, "took {t} s");
            } else {
                // Straight into it: contact head on, and a robot that holds its place
                // stops the other for good (contact only removes the approaching velocity).
                assert_eq!(r.outcome, Outcome::Timeout);
                assert!(
                    closest <= 2.0 * cfg.robot_radius + 1e-9,
                    "kept {closest} m away"
                );
            }
        }
    }

    #[test]
    fn configs_are_validated() {
        assert!(GameConfig::default().validate().is_ok());
        assert!(GameConfig::open().validate().is_ok());
        let bad = GameConfig {
            avoidance_margin: -0.1,
            ..GameConfig::default()
        };
        assert!(bad.validate().unwrap_err().contains("avoidance_margin"));
        let bad = GameConfig {
            max_speed: f64::NAN,
            ..GameConfig::default()
        };
        assert!(bad.validate().unwrap_err().contains("max_speed"));
    }
}

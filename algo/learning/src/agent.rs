//! One robot's learning agent: when to decide, what it sees, which point it drives to.
//!
//! Every frame the caller passes the trial time and the observed states of both robots
//! (global vision: positions and velocities, no delay of their own). On a decision tick
//! (every `decision_period` from the trial start) the agent
//! 1. predicts its *own* state through the actuation latency, driving a copy of the
//!    point controller ([`MotionModel`]) through its own commands not yet executed; the
//!    opponent is taken as observed (its commands are unknown, so it is effectively one
//!    latency old: the paper's partial observability);
//! 2. builds the task state in the frame of the attacker as it sees it (its own predicted
//!    position if it is the attacker, the observed one if it is the defender), and the
//!    tile-coded features of all seven actions;
//! 3. skips the tick if the features equal those of its last decision (the transition
//!    simply lasts longer: semi-MDP);
//! 4. samples an action from its brain, learns from the transition just completed
//!    (Sarsa update, then the WoLF actor step at the new state) and returns the navigation
//!    target (the action point, or for the defender the midpoint between the attacker and
//!    the point), which takes effect one latency later.
//!
//! At the end of a trial [`Agent::end_trial`] applies the terminal update with the reward
//! discounted over the last transition, and clears the trial state.

use std::collections::VecDeque;

use multibot_game::{avoid, point_controller_step, GameConfig, Role};
use nalgebra::Vector2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{check_positive, LearningError, Result};
use crate::grawolf::GraWoLF;
use crate::policy::{gibbs_into, sample, FeatureSet};
use crate::state::{defender_target, RobotState, StateLimits, TaskFrame};
use crate::tiles::{TileCoder, NUM_ACTIONS};

/// Agent parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AgentConfig {
    /// Decision period (s); 0.1 s (every 3 frames at 30 Hz) as in the paper.
    pub decision_period: f64,
    /// Action line length in units of the attacker's distance from the centre; 3 as in the
    /// paper.
    pub line_factor: f64,
    /// State clamp for distances (m); 6 m: beyond any reachable position in a 10 s trial
    /// that starts 1.5 m from the centre and still within the tile coder's resolution.
    pub max_distance: f64,
    /// State clamp for velocity components (m/s); 4 m/s, twice the robots' speed limit.
    pub max_speed: f64,
    /// Predict the own state through the latency from the own pending commands; true as
    /// in the paper (false: use the observed own state).
    pub predict_own_state: bool,
}

impl Default for AgentConfig {
    fn default() -> Self {
        AgentConfig {
            decision_period: 0.1,
            line_factor: 3.0,
            max_distance: 6.0,
            max_speed: 4.0,
            predict_own_state: true,
        }
    }
}

impl AgentConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        check_positive("agent.decision_period", self.decision_period)?;
        check_positive("agent.line_factor", self.line_factor)?;
        check_positive("agent.max_distance", self.max_distance)?;
        check_positive("agent.max_speed", self.max_speed)?;
        Ok(())
    }
}

/// The agent's model of its own motion control: the game's point controller (speed and
/// acceleration limits, braking to stop at the target), its obstacle avoidance round the
/// opponent (if the arena has it) and its actuation latency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionModel {
    /// Goal circle centre (m, map frame).
    pub goal_center: Vector2<f64>,
    /// Actuation latency (s).
    pub latency: f64,
    /// Speed limit (m/s).
    pub max_speed: f64,
    /// Acceleration limit (m/s^2).
    pub max_acceleration: f64,
    /// Controller step used for the prediction (s): the frame period.
    pub dt: f64,
    /// The arena's avoidance radius (distance between centres kept, m), `None` without
    /// avoidance.
    pub avoidance: Option<f64>,
}

impl MotionModel {
    /// The model matching a game configuration, predicting with step `dt`.
    pub fn from_game(cfg: &GameConfig, dt: f64) -> Self {
        MotionModel {
            goal_center: cfg.goal_center,
            latency: cfg.latency,
            max_speed: cfg.max_speed,
            max_acceleration: cfg.max_acceleration,
            dt,
            avoidance: cfg.avoidance.then(|| cfg.avoidance_radius()),
        }
    }

    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        if !self.goal_center.iter().all(|x| x.is_finite()) {
            return Err(LearningError::NonFinite {
                what: "motion.goal_center",
            });
        }
        if !(self.latency.is_finite() && self.latency >= 0.0) {
            return Err(crate::error::invalid(
                "motion.latency",
                format!("must be finite and >= 0, got {}", self.latency),
            ));
        }
        check_positive("motion.max_speed", self.max_speed)?;
        check_positive("motion.max_acceleration", self.max_acceleration)?;
        check_positive("motion.dt", self.dt)?;
        if let Some(r) = self.avoidance {
            check_positive("motion.avoidance", r)?;
        }
        Ok(())
    }

    /// One controller step: the arena's own law (`multibot_game::avoid` round the opponent
    /// at `opponent`, then `multibot_game::point_controller_step`).
    fn drive(
        &self,
        p: &mut Vector2<f64>,
        v: &mut Vector2<f64>,
        target: Vector2<f64>,
        opponent: Vector2<f64>,
    ) {
        let target = match self.avoidance {
            Some(r) => avoid(*p, target, opponent, r),
            None => target,
        };
        point_controller_step(p, v, target, self.max_speed, self.max_acceleration, self.dt);
    }
}

/// What chooses the actions.
#[derive(Debug, Clone)]
pub enum Brain {
    /// Uniformly random actions (the paper's starting policy).
    Random,
    /// A frozen learned policy: samples from `pi_theta`, never updates.
    Fixed(Box<GraWoLF>),
    /// A GraWoLF learner that updates on every decision.
    Learning(Box<GraWoLF>),
}

impl Brain {
    /// Short name.
    pub fn name(&self) -> &'static str {
        match self {
            Brain::Random => "random",
            Brain::Fixed(_) => "fixed",
            Brain::Learning(_) => "learning",
        }
    }

    /// The learner, if any.
    pub fn learner(&self) -> Option<&GraWoLF> {
        match self {
            Brain::Random => None,
            Brain::Fixed(l) | Brain::Learning(l) => Some(l),
        }
    }

    /// A frozen copy (learning becomes fixed).
    pub fn frozen(&self) -> Brain {
        match self {
            Brain::Random => Brain::Random,
            Brain::Fixed(l) | Brain::Learning(l) => Brain::Fixed(l.clone()),
        }
    }
}

/// Counters of an agent.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AgentStats {
    /// Decisions taken.
    pub decisions: u64,
    /// Ticks skipped because the features had not changed.
    pub unchanged_ticks: u64,
    /// Sum over decisions of the probability of the most probable action.
    pub max_probability_sum: f64,
}

impl AgentStats {
    /// Mean probability of the most probable action over the decisions.
    pub fn mean_max_probability(&self) -> f64 {
        if self.decisions == 0 {
            0.0
        } else {
            self.max_probability_sum / self.decisions as f64
        }
    }
}

#[derive(Debug, Clone)]
struct LastDecision {
    features: FeatureSet,
    chosen: Vec<u32>,
    time: f64,
}

/// One robot's agent (see the module documentation).
#[derive(Debug, Clone)]
pub struct Agent {
    role: Role,
    cfg: AgentConfig,
    motion: MotionModel,
    coder: TileCoder,
    brain: Brain,
    rng: ChaCha8Rng,
    stats: AgentStats,
    next_tick: f64,
    last: Option<LastDecision>,
    pending: VecDeque<(f64, Vector2<f64>)>,
    executing: Option<Vector2<f64>>,
    probs: Vec<f64>,
}

impl Agent {
    /// An agent; configurations are validated and a learner's table must match the coder.
    pub fn new(
        role: Role,
        cfg: AgentConfig,
        motion: MotionModel,
        coder: TileCoder,
        brain: Brain,
        rng: ChaCha8Rng,
    ) -> Result<Self> {
        cfg.validate()?;
        motion.validate()?;
        if let Some(l) = brain.learner() {
            if l.table_size() != coder.table_size() {
                return Err(LearningError::SizeMismatch {
                    what: "learner table vs tile coder",
                    expected: coder.table_size(),
                    got: l.table_size(),
                });
            }
        }
        Ok(Agent {
            role,
            cfg,
            motion,
            coder,
            brain,
            rng,
            stats: AgentStats::default(),
            next_tick: 0.0,
            last: None,
            pending: VecDeque::new(),
            executing: None,
            probs: Vec::with_capacity(NUM_ACTIONS),
        })
    }

    /// A deterministic generator for an agent: `seed`, stream `stream`.
    pub fn rng_for(seed: u64, stream: u64) -> ChaCha8Rng {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        r.set_stream(stream);
        r
    }

    /// The role.
    pub fn role(&self) -> Role {
        self.role
    }

    /// The configuration.
    pub fn config(&self) -> &AgentConfig {
        &self.cfg
    }

    /// The motion model.
    pub fn motion(&self) -> &MotionModel {
        &self.motion
    }

    /// Moves the goal circle (the state is relative to it, so a policy plays in any arena
    /// placement): the live arena's centre comes from `/game/state`, which need not be where
    /// the policy was trained. Refuses a non-finite centre.
    pub fn set_goal_center(&mut self, center: Vector2<f64>) -> Result<()> {
        if !center.iter().all(|x| x.is_finite()) {
            return Err(LearningError::NonFinite {
                what: "goal_center",
            });
        }
        self.motion.goal_center = center;
        Ok(())
    }

    /// The tile coder.
    pub fn coder(&self) -> &TileCoder {
        &self.coder
    }

    /// The brain.
    pub fn brain(&self) -> &Brain {
        &self.brain
    }

    /// Replaces the brain (between trials); the learner's table must match the coder.
    pub fn set_brain(&mut self, brain: Brain) -> Result<()> {
        if let Some(l) = brain.learner() {
            if l.table_size() != self.coder.table_size() {
                return Err(LearningError::SizeMismatch {
                    what: "learner table vs tile coder",
                    expected: self.coder.table_size(),
                    got: l.table_size(),
                });
            }
        }
        self.brain = brain;
        Ok(())
    }

    /// The random generator (its state is part of a checkpoint).
    pub fn rng(&self) -> &ChaCha8Rng {
        &self.rng
    }

    /// Action probabilities of the last decision (empty before the first).
    pub fn last_policy(&self) -> &[f64] {
        &self.probs
    }

    /// Statistics.
    pub fn stats(&self) -> AgentStats {
        self.stats
    }

    /// Resets the statistics.
    pub fn reset_stats(&mut self) {
        self.stats = AgentStats::default();
    }

    /// Forgets the current trial (commands, last decision) without learning from it.
    pub fn reset_trial(&mut self) {
        self.next_tick = 0.0;
        self.last = None;
        self.pending.clear();
        self.executing = None;
        if let Brain::Learning(l) = &mut self.brain {
            l.end_episode();
        }
    }

    fn own_and_opponent<'a>(
        &self,
        attacker: &'a RobotState,
        defender: &'a RobotState,
    ) -> (&'a RobotState, &'a RobotState) {
        match self.role {
            Role::Attacker => (attacker, defender),
            Role::Defender => (defender, attacker),
        }
    }

    /// The own state one latency ahead, through the own commands not yet executed; in an
    /// arena with avoidance, round the `opponent` as observed (its own motion through the
    /// latency is unknown, so it is held where it was seen).
    pub fn predict_own(&self, now: f64, own: &RobotState, opponent: &RobotState) -> RobotState {
        let m = &self.motion;
        let mut p = own.position;
        let mut v = own.velocity;
        let mut target = self.executing.unwrap_or(own.position);
        let steps = (m.latency / m.dt).round() as usize;
        let mut pending = self.pending.iter().peekable();
        for k in 1..=steps {
            let t = now + k as f64 * m.dt + 1e-12;
            while let Some((_, tg)) = pending.next_if(|(due, _)| *due <= t) {
                target = *tg;
            }
            m.drive(&mut p, &mut v, target, opponent.position);
        }
        RobotState {
            position: p,
            velocity: v,
        }
    }

    /// Call every frame with the trial time (s since the trial start) and the observed
    /// robots; returns a new navigation target on a decision, `None` otherwise.
    pub fn act(
        &mut self,
        trial_time: f64,
        attacker: &RobotState,
        defender: &RobotState,
    ) -> Result<Option<Vector2<f64>>> {
        if !(trial_time.is_finite() && trial_time >= 0.0) {
            return Err(LearningError::NonFinite { what: "trial time" });
        }
        attacker.check("attacker state")?;
        defender.check("defender state")?;
        let (own_observed, opponent) = self.own_and_opponent(attacker, defender);
        let (own_observed, opponent) = (*own_observed, *opponent);
        if self.executing.is_none() {
            self.executing = Some(own_observed.position);
        }
        while let Some(&(due, tg)) = self.pending.front() {
            if due > trial_time + 1e-12 {
                break;
            }
            self.executing = Some(tg);
            self.pending.pop_front();
        }
        if trial_time + 1e-9 < self.next_tick {
            return Ok(None);
        }
        while self.next_tick <= trial_time + 1e-9 {
            self.next_tick += self.cfg.decision_period;
        }
        let own = if self.cfg.predict_own_state {
            self.predict_own(trial_time, &own_observed, &opponent)
        } else {
            own_observed
        };
        let (att, def) = match self.role {
            Role::Attacker => (own, *defender),
            Role::Defender => (*attacker, own),
        };
        let frame = TaskFrame::new(self.motion.goal_center, att.position)?;
        let limits = StateLimits {
            max_distance: self.cfg.max_distance,
            max_speed: self.cfg.max_speed,
        };
        let state = frame.state(&att, &def, &limits);
        let features = self.coder.encode_all(&state);
        if self.last.as_ref().is_some_and(|l| l.features == features) {
            self.stats.unchanged_ticks += 1;
            return Ok(None);
        }
        let action = match &self.brain {
            Brain::Random => {
                self.probs.clear();
                self.probs.resize(NUM_ACTIONS, 1.0 / NUM_ACTIONS as f64);
                sample(&self.probs, &mut self.rng)
            }
            Brain::Fixed(l) | Brain::Learning(l) => {
                gibbs_into(l.theta(), &features, &mut self.probs);
                let a = sample(&self.probs, &mut self.rng);
                self.stats.max_probability_sum += self.probs.iter().cloned().fold(0.0, f64::max);
                a
            }
        };
        if let Brain::Learning(l) = &mut self.brain {
            if let Some(last) = &self.last {
                let next_q = l.q_of(features.action(action))?;
                l.critic_update(&last.chosen, 0.0, trial_time - last.time, Some(next_q))?;
            }
            l.actor_update(&features, trial_time)?;
        }
        self.stats.decisions += 1;
        let point = frame.action_point(action, self.cfg.line_factor)?;
        let target = match self.role {
            Role::Attacker => point,
            Role::Defender => defender_target(att.position, point),
        };
        self.pending
            .push_back((trial_time + self.motion.latency, target));
        self.last = Some(LastDecision {
            chosen: features.action(action).to_vec(),
            features,
            time: trial_time,
        });
        Ok(Some(target))
    }

    /// Ends the trial at `trial_time` with this robot's `reward`: the terminal Sarsa update
    /// (reward discounted by `gamma^(trial_time - last decision)`), then the trial state is
    /// cleared.
    pub fn end_trial(&mut self, trial_time: f64, reward: f64) -> Result<()> {
        if !(trial_time.is_finite() && reward.is_finite()) {
            return Err(LearningError::NonFinite {
                what: "end time or reward",
            });
        }
        if let (Brain::Learning(l), Some(last)) = (&mut self.brain, &self.last) {
            let dt = (trial_time - last.time).max(0.0);
            let r = l.config().gamma.powf(dt) * reward;
            l.critic_update(&last.chosen, r, dt, None)?;
        }
        self.reset_trial();
        Ok(())
    }
}

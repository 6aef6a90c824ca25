//! In-process training and evaluation against `multibot_game::Game`.
//!
//! A [`Session`] holds the two agents and a trial counter. Trial `n` is played in a fresh
//! `Game` seeded from `(seed, n)` (the start angle about the circle is drawn from it), so a
//! session's future depends only on its configuration, the trial counter, the learners
//! and the agents' generators: exactly what a checkpoint stores. Frames advance the game by
//! `frame_dt`; both agents see the same frame, then the game steps.

use multibot_game::{Game, GameConfig, Outcome, Role};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::agent::{Agent, AgentConfig, Brain, MotionModel};
use crate::error::{check_positive, invalid, LearningError, Result};
use crate::grawolf::{GraWoLF, GraWoLFConfig};
use crate::state::RobotState;
use crate::tiles::{TileCoder, TileConfig};

/// Stream of the attacker's generator.
pub const ATTACKER_STREAM: u64 = 1;
/// Stream of the defender's generator.
pub const DEFENDER_STREAM: u64 = 2;
/// Trial `n`'s game generator uses stream `TRIAL_STREAM_BASE + n`.
pub const TRIAL_STREAM_BASE: u64 = 1 << 32;

/// Everything a session is built from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SessionConfig {
    /// The arena (defaults: the paper's task, see `multibot_game`).
    pub game: GameConfig,
    /// Frame period (s); 1/30 s, the paper's 30 Hz vision (3 frames per decision).
    pub frame_dt: f64,
    /// Agent parameters (both agents).
    pub agent: AgentConfig,
    /// Tile coding (both agents).
    pub tiles: TileConfig,
    /// Learner parameters for new learners.
    pub learner: GraWoLFConfig,
    /// Seed of every generator of the session.
    pub seed: u64,
}

impl Default for SessionConfig {
    fn default() -> Self {
        SessionConfig {
            game: GameConfig::default(),
            frame_dt: 1.0 / 30.0,
            agent: AgentConfig::default(),
            tiles: TileConfig::default(),
            learner: GraWoLFConfig::default(),
            seed: 1,
        }
    }
}

impl SessionConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        check_positive("session.frame_dt", self.frame_dt)?;
        if self.frame_dt > self.agent.decision_period + 1e-12 {
            return Err(invalid(
                "session.frame_dt",
                format!(
                    "must not exceed agent.decision_period ({}), got {}",
                    self.agent.decision_period, self.frame_dt
                ),
            ));
        }
        self.game
            .validate()
            .map_err(|m| invalid("session.game", m))?;
        self.motion().validate()?;
        self.agent.validate()?;
        self.tiles.validate()?;
        self.learner.validate()
    }

    /// The agents' motion model for this game and frame period.
    pub fn motion(&self) -> MotionModel {
        MotionModel::from_game(&self.game, self.frame_dt)
    }

    /// A fresh (all-zero) learner for this configuration.
    pub fn new_learner(&self) -> Result<GraWoLF> {
        GraWoLF::new(self.learner, 1usize << self.tiles.table_bits)
    }
}

/// Totals over a run of trials.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunStats {
    /// Trials played.
    pub trials: u64,
    /// Trials the attacker won.
    pub scored: u64,
    /// Sum over trials of the attacker's discounted reward `gamma^T [scored]`.
    pub attacker_return_sum: f64,
    /// Sum of the trials' durations (s).
    pub duration_sum: f64,
}

impl RunStats {
    /// The attacker's expected discounted reward (mean over trials).
    pub fn expected_attacker_reward(&self) -> f64 {
        if self.trials == 0 {
            0.0
        } else {
            self.attacker_return_sum / self.trials as f64
        }
    }

    /// Share of trials the attacker won.
    pub fn score_rate(&self) -> f64 {
        if self.trials == 0 {
            0.0
        } else {
            self.scored as f64 / self.trials as f64
        }
    }

    fn add(&mut self, o: &RunStats) {
        self.trials += o.trials;
        self.scored += o.scored;
        self.attacker_return_sum += o.attacker_return_sum;
        self.duration_sum += o.duration_sum;
    }
}

/// Progress report of [`Session::run`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// The session's trial counter after the last trial.
    pub trial: u64,
    /// Trials done in this run.
    pub done: u64,
    /// Trials this run will do.
    pub total: u64,
    /// Totals since the previous report.
    pub recent: RunStats,
}

/// Two agents playing trials of the game.
#[derive(Debug, Clone)]
pub struct Session {
    pub(crate) cfg: SessionConfig,
    pub(crate) trial: u64,
    pub(crate) attacker: Agent,
    pub(crate) defender: Agent,
}

impl Session {
    /// A session at trial 0 with the given brains; generators seeded from `cfg.seed`.
    pub fn new(cfg: SessionConfig, attacker: Brain, defender: Brain) -> Result<Self> {
        cfg.validate()?;
        let coder = TileCoder::new(cfg.tiles)?;
        let make = |role, brain, stream| {
            Agent::new(
                role,
                cfg.agent,
                cfg.motion(),
                coder.clone(),
                brain,
                Agent::rng_for(cfg.seed, stream),
            )
        };
        Ok(Session {
            cfg,
            trial: 0,
            attacker: make(Role::Attacker, attacker, ATTACKER_STREAM)?,
            defender: make(Role::Defender, defender, DEFENDER_STREAM)?,
        })
    }

    /// Self-play: both sides fresh GraWoLF learners with `cfg.learner`.
    pub fn self_play(cfg: SessionConfig) -> Result<Self> {
        let a = Brain::Learning(Box::new(cfg.new_learner()?));
        let d = Brain::Learning(Box::new(cfg.new_learner()?));
        Session::new(cfg, a, d)
    }

    /// Rebuilds a session from its parts (checkpoint loading).
    pub(crate) fn from_parts(
        cfg: SessionConfig,
        trial: u64,
        attacker: (Brain, ChaCha8Rng),
        defender: (Brain, ChaCha8Rng),
    ) -> Result<Self> {
        let mut s = Session::new(cfg, Brain::Random, Brain::Random)?;
        s.trial = trial;
        let coder = TileCoder::new(cfg.tiles)?;
        s.attacker = Agent::new(
            Role::Attacker,
            cfg.agent,
            cfg.motion(),
            coder.clone(),
            attacker.0,
            attacker.1,
        )?;
        s.defender = Agent::new(
            Role::Defender,
            cfg.agent,
            cfg.motion(),
            coder,
            defender.0,
            defender.1,
        )?;
        Ok(s)
    }

    /// The configuration.
    pub fn config(&self) -> &SessionConfig {
        &self.cfg
    }

    /// Trials played so far.
    pub fn trial(&self) -> u64 {
        self.trial
    }

    /// The attacker agent.
    pub fn attacker(&self) -> &Agent {
        &self.attacker
    }

    /// The defender agent.
    pub fn defender(&self) -> &Agent {
        &self.defender
    }

    /// The agent of `role`.
    pub fn agent(&self, role: Role) -> &Agent {
        match role {
            Role::Attacker => &self.attacker,
            Role::Defender => &self.defender,
        }
    }

    /// The agent of `role`, mutable (e.g. to swap a brain between runs).
    pub fn agent_mut(&mut self, role: Role) -> &mut Agent {
        match role {
            Role::Attacker => &mut self.attacker,
            Role::Defender => &mut self.defender,
        }
    }

    /// The game generator of trial `n`.
    fn trial_rng(&self, n: u64) -> ChaCha8Rng {
        let mut r = ChaCha8Rng::seed_from_u64(self.cfg.seed);
        r.set_stream(TRIAL_STREAM_BASE.wrapping_add(n));
        r
    }

    /// Plays one trial to its end (goal or timeout); returns its totals.
    pub fn run_trial(&mut self) -> Result<RunStats> {
        let mut game = Game::new(self.cfg.game, self.trial_rng(self.trial));
        let dt = self.cfg.frame_dt;
        loop {
            let t = game.trial_time;
            let a = RobotState {
                position: game.attacker.position,
                velocity: game.attacker.velocity,
            };
            let d = RobotState {
                position: game.defender.position,
                velocity: game.defender.velocity,
            };
            if let Some(target) = self.attacker.act(t, &a, &d)? {
                game.command(Role::Attacker, target)
                    .map_err(LearningError::Game)?;
            }
            if let Some(target) = self.defender.act(t, &a, &d)? {
                game.command(Role::Defender, target)
                    .map_err(LearningError::Game)?;
            }
            let r = game.step(dt);
            if r.outcome != Outcome::Running {
                let end = t + dt;
                self.attacker.end_trial(end, r.rewards.0)?;
                self.defender.end_trial(end, r.rewards.1)?;
                self.trial += 1;
                let scored = r.outcome == Outcome::AttackerScored;
                return Ok(RunStats {
                    trials: 1,
                    scored: scored as u64,
                    attacker_return_sum: self.cfg.learner.gamma.powf(end) * r.rewards.0,
                    duration_sum: end,
                });
            }
        }
    }

    /// Plays `trials` trials, calling `progress` every `every` trials (0: never).
    pub fn run(
        &mut self,
        trials: u64,
        every: u64,
        progress: &mut dyn FnMut(&Progress),
    ) -> Result<RunStats> {
        let mut total = RunStats::default();
        let mut recent = RunStats::default();
        for done in 1..=trials {
            let s = self.run_trial()?;
            total.add(&s);
            recent.add(&s);
            if every > 0 && (done % every == 0 || done == trials) {
                progress(&Progress {
                    trial: self.trial,
                    done,
                    total: trials,
                    recent,
                });
                recent = RunStats::default();
            }
        }
        Ok(total)
    }

    /// Plays `trials` trials without progress reports.
    pub fn run_quiet(&mut self, trials: u64) -> Result<RunStats> {
        self.run(trials, 0, &mut |_| {})
    }
}

/// Result of [`evaluate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// Totals over the evaluation trials.
    pub stats: RunStats,
    /// The attacker's mean probability of its most probable action (0 for random).
    pub attacker_max_probability: f64,
    /// The defender's mean probability of its most probable action (0 for random).
    pub defender_max_probability: f64,
}

/// Plays `trials` trials between frozen copies of two brains (learning brains are frozen)
/// and returns the attacker's expected discounted reward and the policies' stochasticity.
pub fn evaluate(
    cfg: &SessionConfig,
    attacker: &Brain,
    defender: &Brain,
    trials: u64,
) -> Result<Evaluation> {
    let mut s = Session::new(*cfg, attacker.frozen(), defender.frozen())?;
    let stats = s.run_quiet(trials)?;
    Ok(Evaluation {
        stats,
        attacker_max_probability: s.attacker.stats().mean_max_probability(),
        defender_max_probability: s.defender.stats().mean_max_probability(),
    })
}

/// Littman's challenger: fixes `fixed` in `fixed_role`, trains a fresh GraWoLF challenger
/// (with `cfg.learner`) against it for `train_trials`, then evaluates the frozen challenger
/// against the fixed policy over `eval_trials` (with seed `cfg.seed + 1`). Returns the
/// evaluation: the attacker's expected reward is the fixed policy's worst case.
pub fn challenge(
    cfg: &SessionConfig,
    fixed: &Brain,
    fixed_role: Role,
    train_trials: u64,
    eval_trials: u64,
) -> Result<Evaluation> {
    let challenger = Brain::Learning(Box::new(cfg.new_learner()?));
    let (a, d) = match fixed_role {
        Role::Attacker => (fixed.frozen(), challenger),
        Role::Defender => (challenger, fixed.frozen()),
    };
    let mut s = Session::new(*cfg, a, d)?;
    s.run_quiet(train_trials)?;
    let eval_cfg = SessionConfig {
        seed: cfg.seed.wrapping_add(1),
        ..*cfg
    };
    evaluate(
        &eval_cfg,
        s.attacker.brain(),
        s.defender.brain(),
        eval_trials,
    )
}

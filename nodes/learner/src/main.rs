//! `multibot_learner`: a GraWoLF attacker or defender (parameter `role`) playing the
//! simulator's game arena live. It observes `/game/state`, decides every 0.1 s with the
//! policy from `policy_file` (a `learning_train` checkpoint; missing or corrupt is a
//! start-up error, never a silent random policy), commands its robot on `/attacker/goal` or
//! `/defender/goal` (geometry_msgs/PoseStamped, map frame) and publishes `/game/stats`
//! (multibot_msgs/LearningStats) after every trial. With `learn:=true` it keeps learning
//! from the live trials and saves its checkpoint (`checkpoint_file`) every
//! `checkpoint_every` trials and at shutdown.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use multibot_game::Role;
use multibot_learning::state::RobotState;
use multibot_learning::{Agent, Brain, Session, TileCoder};
use multibot_msgs::geometry_msgs::{Point, Pose, PoseStamped, Quaternion};
use multibot_msgs::multibot_msgs::{GameState, LearningStats};
use multibot_msgs::std_msgs::Header;
use multibot_ros::PublishOrWarn;
use multibot_ros::{qos, require, Invalid, NodeConfig, RosNode, Warnings};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Learner node configuration.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// `attacker` or `defender`.
    pub role: String,
    /// The checkpoint to play (written by `learning_train`). Required.
    pub policy_file: String,
    /// Keep learning from the live trials (GraWoLF updates) instead of playing frozen.
    pub learn: bool,
    /// Where learning saves its checkpoint; empty: `<policy_file stem>.live.<ext>` beside it
    /// (the trained input is never overwritten). With `learn`, an existing checkpoint is
    /// resumed from, so a restarted learner keeps what it learned live (a damaged one is
    /// moved aside as `.damaged` and `policy_file` used).
    pub checkpoint_file: String,
    /// Checkpoint period while learning (trials).
    pub checkpoint_every: i64,
    /// Seed of the action sampling.
    pub seed: i64,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            role: "attacker".into(),
            policy_file: String::new(),
            learn: false,
            checkpoint_file: String::new(),
            checkpoint_every: 20,
            seed: 1,
        }
    }
}

include!(concat!(env!("OUT_DIR"), "/param_docs.rs"));

impl NodeConfig for Config {
    fn param_docs() -> &'static [(&'static str, &'static str)] {
        PARAM_DOCS
    }
    fn validate(&self) -> Result<(), Invalid> {
        require(
            self.role == "attacker" || self.role == "defender",
            "role",
            "must be attacker or defender",
        )?;
        require(
            !self.policy_file.is_empty(),
            "policy_file",
            "a checkpoint from learning_train is required (no silent random policy)",
        )?;
        require(
            self.checkpoint_every >= 1,
            "checkpoint_every",
            "must be >= 1",
        )
    }
}

struct Learner {
    role: Role,
    name: String,
    session: Session,
    agent: Agent,
    learn: bool,
    checkpoint: PathBuf,
    checkpoint_every: u64,
    trials: u64,
    reward_sum: f64,
    /// Trials learned since the last checkpoint.
    unsaved: u64,
}

impl Drop for Learner {
    /// Nothing learned is lost: the node's body is dropped on SIGINT/SIGTERM (and on
    /// errors), and this saves what the last checkpoint does not hold.
    fn drop(&mut self) {
        if self.learn && self.unsaved > 0 {
            match self.save() {
                Ok(()) => log::info!(
                    "checkpoint saved to {} after {} live trials",
                    self.checkpoint.display(),
                    self.trials
                ),
                Err(e) => log::error!("{e:#}"),
            }
        }
    }
}

impl Learner {
    /// The checkpoint's session with this agent's brain in its role (the other untouched).
    fn save(&mut self) -> anyhow::Result<()> {
        let cfg = *self.session.config();
        let other = match self.role {
            Role::Attacker => self.session.agent(Role::Defender).brain().clone(),
            Role::Defender => self.session.agent(Role::Attacker).brain().clone(),
        };
        let mine = self.agent.brain().clone();
        let (a, d) = match self.role {
            Role::Attacker => (mine, other),
            Role::Defender => (other, mine),
        };
        let s = Session::new(cfg, a, d)?;
        s.save(&self.checkpoint)
            .with_context(|| format!("saving {}", self.checkpoint.display()))?;
        self.unsaved = 0;
        Ok(())
    }

    fn stats(&self, header: Header) -> LearningStats {
        let l = self.agent.brain().learner();
        let counters = l.map(|l| l.counters());
        let cfg = l.map(|l| *l.config());
        LearningStats {
            header,
            agent: self.name.clone(),
            role: if self.role == Role::Attacker {
                "attacker"
            } else {
                "defender"
            }
            .into(),
            learner: if self.learn {
                cfg.map(|c| format!("{:?}", c.rate_mode).to_lowercase())
                    .unwrap_or_else(|| "random".into())
            } else {
                self.agent.brain().name().into()
            },
            trials: self.trials as u32,
            updates: counters.map(|c| c.actor_updates).unwrap_or(0),
            winning_share: l.map(|l| l.winning_share()).unwrap_or(0.0),
            mean_discounted_reward: self.reward_sum / self.trials.max(1) as f64,
            most_probable_action_share: self.agent.stats().mean_max_probability(),
            policy: self.agent.last_policy().to_vec(),
            delta_w: cfg.map(|c| c.win_rate).unwrap_or(0.0),
            delta_l: cfg.map(|c| c.lose_rate).unwrap_or(0.0),
        }
    }
}

/// Longest trial time (s) a game state may claim. The agent catches up on its decision ticks
/// one period at a time: a bogus trial time of 1e18 s would hang it for ever (0.1 s steps no
/// longer change a float that large); the simulator's trials last seconds to minutes.
const MAX_TRIAL_TIME: f64 = 1e4;

/// Why a game state cannot be used, if it cannot (a kind, for rate-limiting, and the reason):
/// unknown outcome, a trial time that is not in [0, MAX_TRIAL_TIME] s, non-finite rewards
/// (positions are checked by the agent).
fn unusable(m: &GameState) -> Option<(&'static str, String)> {
    if m.outcome > GameState::OUTCOME_TIMEOUT {
        return Some(("outcome", format!("unknown outcome {}", m.outcome)));
    }
    if !(m.trial_time.is_finite() && (0.0..=MAX_TRIAL_TIME).contains(&m.trial_time)) {
        let why = format!(
            "trial time {} s is not in [0, {MAX_TRIAL_TIME}] s",
            m.trial_time
        );
        return Some(("time", why));
    }
    if !(m.attacker_reward.is_finite() && m.defender_reward.is_finite()) {
        return Some(("reward", "non-finite reward".into()));
    }
    None
}

fn state(p: &Point, v: &multibot_msgs::geometry_msgs::Vector3) -> RobotState {
    RobotState {
        position: Vector2::new(p.x, p.y),
        velocity: Vector2::new(v.x, v.y),
    }
}

/// `checkpoint_file`, or by default `<policy stem>.live.<ext>` beside `policy_file`.
fn checkpoint_path(cfg: &Config) -> PathBuf {
    if !cfg.checkpoint_file.is_empty() {
        return PathBuf::from(&cfg.checkpoint_file);
    }
    let policy = PathBuf::from(&cfg.policy_file);
    let stem = policy
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "policy".into());
    let name = match policy.extension() {
        Some(ext) => format!("{stem}.live.{}", ext.to_string_lossy()),
        None => format!("{stem}.live"),
    };
    policy.with_file_name(name)
}

async fn run(mut ros: RosNode<Config>) -> anyhow::Result<()> {
    // (The loop below only ends with an error; SIGINT/SIGTERM drop it: see `Drop for Learner`.)
    let cfg = ros.config();
    let role = if cfg.role == "attacker" {
        Role::Attacker
    } else {
        Role::Defender
    };
    let checkpoint = checkpoint_path(&cfg);
    let mut path = PathBuf::from(&cfg.policy_file);
    if cfg.learn && checkpoint.exists() {
        match Session::load(&checkpoint) {
            Ok(_) => {
                log::info!(
                    "resuming live learning from its checkpoint {}",
                    checkpoint.display()
                );
                path = checkpoint.clone();
            }
            Err(e) => {
                let aside = checkpoint.with_extension("damaged");
                let moved = std::fs::rename(&checkpoint, &aside);
                log::error!(
                    "checkpoint {} cannot be read ({e:#}); {}; starting from {}",
                    checkpoint.display(),
                    match moved {
                        Ok(()) => format!("moved to {}", aside.display()),
                        Err(m) => format!("moving it aside failed too ({m})"),
                    },
                    path.display()
                );
            }
        }
    }
    let session = Session::load(&path)
        .with_context(|| format!("parameter 'policy_file': {}", path.display()))?;
    let brain = session.agent(role).brain().clone();
    if brain.learner().is_none() {
        anyhow::bail!(
            "parameter 'policy_file': {} holds no learned {} policy",
            path.display(),
            cfg.role
        );
    }
    let brain = if cfg.learn {
        match brain {
            Brain::Fixed(l) | Brain::Learning(l) => Brain::Learning(l),
            Brain::Random => unreachable!("checked above"),
        }
    } else {
        brain.frozen()
    };
    let scfg = *session.config();
    let agent = Agent::new(
        role,
        scfg.agent,
        scfg.motion(),
        TileCoder::new(scfg.tiles)?,
        brain,
        Agent::rng_for(cfg.seed as u64, 7),
    )?;
    let mut state_sub = ros.subscription::<GameState>("/game/state", qos::reliable(100))?;
    let goal = ros.publisher::<PoseStamped>(
        if role == Role::Attacker {
            "/attacker/goal"
        } else {
            "/defender/goal"
        },
        qos::reliable(10),
    )?;
    let stats = ros.publisher::<LearningStats>("/game/stats", qos::reliable(10))?;
    let mut me = Learner {
        role,
        name: ros.fully_qualified_name().to_string(),
        session,
        agent,
        learn: cfg.learn,
        checkpoint,
        checkpoint_every: cfg.checkpoint_every as u64,
        trials: 0,
        reward_sum: 0.0,
        unsaved: 0,
    };
    log::info!(
        "{} playing {} from {}{}",
        cfg.role,
        me.agent.brain().name(),
        path.display(),
        if cfg.learn {
            format!(", learning (checkpoint {})", me.checkpoint.display())
        } else {
            String::new()
        }
    );
    let mut warnings = Warnings::default();
    // Said once: a live arena with another goal circle than the policy's training arena.
    let mut arena_warned = false;
    // The trial and trial time of the last state used (None after a trial end).
    let mut current: Option<(u32, f64)> = None;
    loop {
        let m = state_sub.recv().await;
        if let Some((kind, why)) = unusable(&m) {
            warnings.warn(kind, format!("game state ignored: {why}"));
            continue;
        }
        // A new trial (or an arena reset) without an end we saw: start the trial afresh,
        // or the agent would wait for the old trial's next decision time.
        if current.is_some_and(|(trial, t)| trial != m.trial || m.trial_time + 1e-9 < t) {
            me.agent.reset_trial();
        }
        current = Some((m.trial, m.trial_time));
        // The arena's goal circle is where /game/state says, not where the policy was
        // trained: the state is relative to it, so the policy plays in any placement.
        let goal_center = Vector2::new(m.goal_center.x, m.goal_center.y);
        if (goal_center - me.agent.motion().goal_center).norm() > 1e-9 {
            match me.agent.set_goal_center(goal_center) {
                Ok(()) => log::info!(
                    "goal circle at ({:.2}, {:.2}) (from /game/state)",
                    goal_center.x,
                    goal_center.y
                ),
                Err(e) => {
                    warnings.warn("goal", format!("game state ignored: {e}"));
                    continue;
                }
            }
        }
        let trained = me.session.config().game.goal_radius;
        if !arena_warned && (m.goal_radius - trained).abs() > 1e-6 {
            arena_warned = true;
            log::warn!(
                "the live goal circle is {:.2} m, the policy was trained with {:.2} m: its values \
                 and its own-motion prediction are for another arena (train in this one with \
                 learning_train)",
                m.goal_radius,
                trained
            );
        }
        let attacker = state(&m.attacker_position, &m.attacker_velocity);
        let defender = state(&m.defender_position, &m.defender_velocity);
        if m.outcome != GameState::OUTCOME_RUNNING {
            let reward = if role == Role::Attacker {
                m.attacker_reward
            } else {
                m.defender_reward
            };
            current = None;
            if let Err(e) = me.agent.end_trial(m.trial_time, reward) {
                warnings.warn("end", format!("trial end ignored: {e}"));
                me.agent.reset_trial();
                continue;
            }
            me.trials += 1;
            // This agent's discounted reward of the trial (+-1 at the end, gamma^T).
            let gamma = me.session.config().learner.gamma;
            me.reward_sum += gamma.powf(m.trial_time) * reward;
            if me.learn {
                me.unsaved += 1;
            }
            stats.publish_or_warn("/game/stats", me.stats(m.header.clone()));
            if me.learn && me.trials.is_multiple_of(me.checkpoint_every) {
                if let Err(e) = me.save() {
                    log::warn!("{e:#}");
                }
            }
            continue;
        }
        match me.agent.act(m.trial_time, &attacker, &defender) {
            Ok(Some(target)) => {
                goal.publish_or_warn(
                    "goal",
                    PoseStamped {
                        header: Header::new(m.header.stamp.clone(), "map"),
                        pose: Pose {
                            position: Point {
                                x: target.x,
                                y: target.y,
                                z: 0.0,
                            },
                            orientation: Quaternion {
                                x: 0.0,
                                y: 0.0,
                                z: 0.0,
                                w: 1.0,
                            },
                        },
                    },
                );
            }
            Ok(None) => {}
            Err(e) => warnings.warn("state", format!("game state ignored: {e}")),
        }
    }
}

fn main() -> ExitCode {
    multibot_ros::run("learner", |node: RosNode<Config>| run(node))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn running(t: f64) -> GameState {
        GameState {
            trial_time: t,
            ..GameState::default()
        }
    }

    #[test]
    fn bogus_game_states_are_unusable() {
        assert_eq!(unusable(&running(2.5)), None);
        // A trial time the agent would never catch up with, negative, or not a number.
        for t in [1e18, 1e9, -1.0, f64::NAN, f64::INFINITY] {
            assert!(unusable(&running(t)).is_some(), "{t}");
        }
        let mut m = running(1.0);
        m.outcome = 9;
        assert!(unusable(&m).unwrap().1.contains("outcome 9"));
        m.outcome = GameState::OUTCOME_ATTACKER_SCORED;
        m.attacker_reward = f64::NAN;
        assert!(unusable(&m).is_some());
        m.attacker_reward = 1.0;
        assert_eq!(unusable(&m), None);
    }

    #[test]
    fn the_checkpoint_never_defaults_to_the_trained_input() {
        let cfg = |policy: &str, checkpoint: &str| Config {
            policy_file: policy.into(),
            checkpoint_file: checkpoint.into(),
            ..Config::default()
        };
        assert_eq!(
            checkpoint_path(&cfg("/runs/policy.mbgw", "")),
            PathBuf::from("/runs/policy.live.mbgw")
        );
        assert_eq!(
            checkpoint_path(&cfg("trained", "")),
            PathBuf::from("trained.live")
        );
        assert_eq!(
            checkpoint_path(&cfg("/runs/policy.mbgw", "/tmp/mine.mbgw")),
            PathBuf::from("/tmp/mine.mbgw")
        );
    }
}

// `params/defaults.yaml` is what the code says, and no parameter lacks a description.
multibot_ros::defaults_file_test!(Config, "multibot_learner", "/**/learner");

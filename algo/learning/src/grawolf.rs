//! GraWoLF: a Gibbs-policy actor trained by on-line policy gradient on the advantage of a
//! gradient-descent Sarsa(lambda) critic, with the WoLF ("win or learn fast") rate.
//!
//! Rules (per decision; `n` = active features per action, rates are divided by `n` so they
//! mean "per tile-coded value" and do not change with the number of tilings):
//! - critic, transition `(s, a)` --t seconds--> `(s', a')` with reward `r` (discounted to
//!   the transition's start), `g = gamma^t`:
//!   `e <- e + phi_sa; w <- w + (alpha_k / n) (r + g Q_w(s',a') - Q_w(s,a)) e; e <- lambda g e`
//!   (accumulating traces; the decay by `lambda g` belongs to the transition just made, so
//!   the next update sees it: the backward view of the semi-MDP lambda-return; the paper's
//!   Eq. 4 writes the same with the decay before the add, identical for equal durations).
//!   Terminal transitions use `Q(s',a') = 0`; traces are cleared between trials.
//!   Trace entries below `trace_cutoff` are dropped (sparse trace, deterministic order).
//! - advantage `f(s,a) = Q_w(s,a) - sum_b pi(s,b) Q_w(s,b)`;
//! - actor at the visited state `s`, `t` seconds after the trial start:
//!   `theta <- theta + gamma^t (delta_k / n) sum_a phi_sa pi(s,a) f(s,a)`;
//! - average parameters: every feature active in `s` (any action) moves `theta_bar` toward
//!   `theta` by `1 / c_i`, `c_i` its visit count (WoLF-PHC's per-state average policy, with
//!   feature visits in place of state visits; in a one-state matrix game this is exactly the
//!   time average of `theta`); done before the winning test;
//! - WoLF: winning iff `sum_a pi_theta(s,a) Q_w(s,a) > sum_a pi_theta_bar(s,a) Q_w(s,a)`;
//!   `delta_k = win_rate` when winning else `lose_rate` ([`RateMode::Wolf`]), always
//!   `win_rate` ([`RateMode::Slow`]) or always `lose_rate` ([`RateMode::Fast`]);
//! - decays: `alpha_k = critic_rate D_c / (D_c + k_c)`, `delta_k = rate D_a / (D_a + k_a)`
//!   with `k_c`, `k_a` the update counts (`D = inf` keeps a rate fixed).

use serde::{Deserialize, Serialize};

use crate::error::{check_positive, check_range, invalid, LearningError, Result};
use crate::policy::{gibbs_into, score, FeatureSet};
use crate::trace::Trace;

/// Which actor rate to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum RateMode {
    /// WoLF: `win_rate` when winning, `lose_rate` when losing.
    Wolf,
    /// Always `win_rate` (the paper's "Slow").
    Slow,
    /// Always `lose_rate` (the paper's "Fast").
    Fast,
}

impl RateMode {
    /// Short name ("WoLF", "Slow", "Fast").
    pub fn name(self) -> &'static str {
        match self {
            RateMode::Wolf => "WoLF",
            RateMode::Slow => "Slow",
            RateMode::Fast => "Fast",
        }
    }
}

/// GraWoLF parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GraWoLFConfig {
    /// Discount per second of delay; 0.8 as in the paper (semi-MDP: `gamma^t`, t in s).
    pub gamma: f64,
    /// Sarsa(lambda) trace parameter; 0.9 (traces span about 1 s at 10 decisions/s;
    /// the paper does not give its value).
    pub lambda: f64,
    /// Critic rate `alpha_0` per tile-coded value (divided by the active features); 0.3
    /// (trials are short, about 13 decisions per agent; 0.1 learned visibly slower in the
    /// bench's 4000 trials).
    pub critic_rate: f64,
    /// Critic decay constant `D_c` (updates); 200000: at about 13 decisions per trial the
    /// rate falls to about 80% over the paper's 4000 trials and halves after about 15000
    /// (slow, because both sides keep changing). `f64::INFINITY` keeps it fixed.
    pub critic_decay: f64,
    /// Actor rate when winning, `delta_w` per tile-coded value; 1.0 (advantages are of
    /// order 0.01 to 0.1, so a logit moves by about 0.01 per visit; chosen with the bench
    /// among 0.1, 0.5, 1 and 2).
    pub win_rate: f64,
    /// Actor rate when losing, `delta_l`; 4.0 (4 x `delta_w`; WoLF needs `delta_w <
    /// delta_l`; WoLF-PHC uses ratios of 2 to 4).
    pub lose_rate: f64,
    /// Actor decay constant `D_a` (updates); 200000 (as the critic's).
    pub actor_decay: f64,
    /// Winning/losing rate rule; WoLF.
    pub rate_mode: RateMode,
    /// Trace entries below this magnitude are dropped; 1e-4 (a factor lambda gamma^0.1 =
    /// 0.88 per decision reaches it after about 70 decisions, 7 s).
    pub trace_cutoff: f64,
}

impl Default for GraWoLFConfig {
    fn default() -> Self {
        GraWoLFConfig {
            gamma: 0.8,
            lambda: 0.9,
            critic_rate: 0.3,
            critic_decay: 200_000.0,
            win_rate: 1.0,
            lose_rate: 4.0,
            actor_decay: 200_000.0,
            rate_mode: RateMode::Wolf,
            trace_cutoff: 1e-4,
        }
    }
}

impl GraWoLFConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        if !(self.gamma.is_finite() && self.gamma > 0.0 && self.gamma <= 1.0) {
            return Err(invalid(
                "learner.gamma",
                format!("must lie in (0, 1], got {}", self.gamma),
            ));
        }
        check_range("learner.lambda", self.lambda, 0.0, 1.0)?;
        check_positive("learner.critic_rate", self.critic_rate)?;
        check_positive("learner.win_rate", self.win_rate)?;
        check_positive("learner.lose_rate", self.lose_rate)?;
        for (name, d) in [
            ("learner.critic_decay", self.critic_decay),
            ("learner.actor_decay", self.actor_decay),
        ] {
            if d.is_nan() || d <= 0.0 {
                return Err(invalid(name, format!("must be > 0 (or inf), got {d}")));
            }
        }
        if self.rate_mode == RateMode::Wolf && self.win_rate >= self.lose_rate {
            return Err(invalid(
                "learner.win_rate",
                format!(
                    "WoLF needs win_rate < lose_rate, got {} >= {}",
                    self.win_rate, self.lose_rate
                ),
            ));
        }
        check_range("learner.trace_cutoff", self.trace_cutoff, 0.0, 1.0)?;
        Ok(())
    }
}

/// Counters of a learner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LearnerCounters {
    /// Critic (Sarsa) updates so far.
    pub critic_updates: u64,
    /// Actor (policy) updates so far.
    pub actor_updates: u64,
    /// Actor updates whose WoLF test said "winning".
    pub winning_updates: u64,
}

/// One GraWoLF learner: policy parameters, their average, critic weights, trace, counters.
#[derive(Debug, Clone)]
pub struct GraWoLF {
    cfg: GraWoLFConfig,
    theta: Vec<f64>,
    theta_bar: Vec<f64>,
    visits: Vec<u32>,
    w: Vec<f64>,
    trace: Trace,
    counters: LearnerCounters,
    pi: Vec<f64>,
    pi_bar: Vec<f64>,
    q: Vec<f64>,
    unique: Vec<u32>,
}

/// The result of one actor step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActorStep {
    /// Whether the WoLF test said "winning".
    pub winning: bool,
    /// The rate used (before division by the active features).
    pub rate: f64,
}

impl GraWoLF {
    /// A learner with all vectors zero (the uniform random policy, Q = 0) over a table of
    /// `table_size` features.
    pub fn new(cfg: GraWoLFConfig, table_size: usize) -> Result<Self> {
        cfg.validate()?;
        if table_size == 0 || table_size > (u32::MAX as usize) {
            return Err(invalid(
                "learner.table_size",
                format!("must lie in 1..2^32, got {table_size}"),
            ));
        }
        Ok(GraWoLF {
            cfg,
            theta: vec![0.0; table_size],
            theta_bar: vec![0.0; table_size],
            visits: vec![0; table_size],
            w: vec![0.0; table_size],
            trace: Trace::new(table_size),
            counters: LearnerCounters::default(),
            pi: Vec::new(),
            pi_bar: Vec::new(),
            q: Vec::new(),
            unique: Vec::new(),
        })
    }

    /// Rebuilds a learner from saved parts (a checkpoint); sizes must agree.
    pub fn from_parts(
        cfg: GraWoLFConfig,
        theta: Vec<f64>,
        theta_bar: Vec<f64>,
        visits: Vec<u32>,
        w: Vec<f64>,
        counters: LearnerCounters,
    ) -> Result<Self> {
        let mut l = GraWoLF::new(cfg, theta.len())?;
        for (what, len) in [
            ("theta_bar", theta_bar.len()),
            ("visits", visits.len()),
            ("w", w.len()),
        ] {
            if len != theta.len() {
                return Err(LearningError::SizeMismatch {
                    what,
                    expected: theta.len(),
                    got: len,
                });
            }
        }
        if theta
            .iter()
            .chain(&theta_bar)
            .chain(&w)
            .any(|x| !x.is_finite())
        {
            return Err(LearningError::NonFinite {
                what: "learner vectors",
            });
        }
        l.theta = theta;
        l.theta_bar = theta_bar;
        l.visits = visits;
        l.w = w;
        l.counters = counters;
        Ok(l)
    }

    /// The configuration.
    pub fn config(&self) -> &GraWoLFConfig {
        &self.cfg
    }

    /// Changes the rate mode (e.g. to train WoLF, Slow and Fast from one configuration).
    pub fn set_rate_mode(&mut self, mode: RateMode) {
        self.cfg.rate_mode = mode;
    }

    /// Number of features.
    pub fn table_size(&self) -> usize {
        self.theta.len()
    }

    /// Policy parameters `theta`.
    pub fn theta(&self) -> &[f64] {
        &self.theta
    }

    /// Average policy parameters `theta_bar`.
    pub fn theta_bar(&self) -> &[f64] {
        &self.theta_bar
    }

    /// Visit counts behind `theta_bar`.
    pub fn visits(&self) -> &[u32] {
        &self.visits
    }

    /// Critic weights `w`.
    pub fn w(&self) -> &[f64] {
        &self.w
    }

    /// Counters.
    pub fn counters(&self) -> LearnerCounters {
        self.counters
    }

    /// Share of actor updates that used the winning test's "winning" (0 when none).
    pub fn winning_share(&self) -> f64 {
        if self.counters.actor_updates == 0 {
            0.0
        } else {
            self.counters.winning_updates as f64 / self.counters.actor_updates as f64
        }
    }

    /// Features with a non-zero critic weight (table occupancy).
    pub fn used_features(&self) -> usize {
        self.w.iter().filter(|x| **x != 0.0).count()
    }

    fn check(&self, features: &FeatureSet) -> Result<()> {
        if features.min_table_size() > self.theta.len() {
            return Err(LearningError::SizeMismatch {
                what: "feature index range",
                expected: self.theta.len(),
                got: features.min_table_size(),
            });
        }
        Ok(())
    }

    /// The current policy `pi_theta(s, .)`.
    pub fn policy(&self, features: &FeatureSet) -> Result<Vec<f64>> {
        self.check(features)?;
        let mut p = Vec::new();
        gibbs_into(&self.theta, features, &mut p);
        Ok(p)
    }

    /// The average policy `pi_theta_bar(s, .)`.
    pub fn average_policy(&self, features: &FeatureSet) -> Result<Vec<f64>> {
        self.check(features)?;
        let mut p = Vec::new();
        gibbs_into(&self.theta_bar, features, &mut p);
        Ok(p)
    }

    /// `Q_w(s, a)` for every action.
    pub fn q_values(&self, features: &FeatureSet) -> Result<Vec<f64>> {
        self.check(features)?;
        Ok((0..features.actions())
            .map(|a| score(&self.w, features, a))
            .collect())
    }

    /// `Q_w` of one action's feature list.
    pub fn q_of(&self, active: &[u32]) -> Result<f64> {
        if let Some(&bad) = active.iter().find(|&&i| i as usize >= self.w.len()) {
            return Err(LearningError::SizeMismatch {
                what: "feature index range",
                expected: self.w.len(),
                got: bad as usize + 1,
            });
        }
        Ok(active.iter().map(|&i| self.w[i as usize]).sum())
    }

    fn decayed(rate: f64, decay: f64, k: u64) -> f64 {
        if decay.is_infinite() {
            rate
        } else {
            rate * decay / (decay + k as f64)
        }
    }

    /// One Sarsa(lambda) update for the transition from the pair with features `active`
    /// (`Q_w(s,a)`) after `duration` seconds with `reward` (already discounted to the
    /// transition's start), to a pair of value `next_q` (`None`: terminal). Returns the
    /// TD error. `next_q` must be computed with the weights before this update.
    pub fn critic_update(
        &mut self,
        active: &[u32],
        reward: f64,
        duration: f64,
        next_q: Option<f64>,
    ) -> Result<f64> {
        if !reward.is_finite() {
            return Err(LearningError::NonFinite { what: "reward" });
        }
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(LearningError::NonFinite {
                what: "transition duration",
            });
        }
        if next_q.is_some_and(|q| !q.is_finite()) {
            return Err(LearningError::NonFinite { what: "next Q" });
        }
        if active.is_empty() {
            return Err(LearningError::SizeMismatch {
                what: "active features",
                expected: 1,
                got: 0,
            });
        }
        let q = self.q_of(active)?;
        let g = self.cfg.gamma.powf(duration);
        let td = reward + g * next_q.unwrap_or(0.0) - q;
        for &i in active {
            self.trace.add(i, 1.0);
        }
        let alpha = Self::decayed(
            self.cfg.critic_rate,
            self.cfg.critic_decay,
            self.counters.critic_updates,
        ) / active.len() as f64;
        let step = alpha * td;
        for (&i, &e) in self.trace.entries() {
            self.w[i as usize] += step * e;
        }
        self.trace.decay(self.cfg.lambda * g, self.cfg.trace_cutoff);
        self.counters.critic_updates += 1;
        Ok(td)
    }

    /// Clears the eligibility trace (call at the end of every trial).
    pub fn end_episode(&mut self) {
        self.trace.clear();
    }

    /// Number of live trace entries.
    pub fn trace_len(&self) -> usize {
        self.trace.len()
    }

    /// One WoLF policy-gradient step at the visited state `features`, `since_start` seconds
    /// after the trial started (the `gamma^t` weight of the on-line rule).
    pub fn actor_update(&mut self, features: &FeatureSet, since_start: f64) -> Result<ActorStep> {
        self.check(features)?;
        if !(since_start.is_finite() && since_start >= 0.0) {
            return Err(LearningError::NonFinite {
                what: "time since trial start",
            });
        }
        // Average parameters over visits of the features of s.
        self.unique.clear();
        self.unique.extend_from_slice(features.indices());
        self.unique.sort_unstable();
        self.unique.dedup();
        for &i in &self.unique {
            let i = i as usize;
            self.visits[i] = self.visits[i].saturating_add(1);
            self.theta_bar[i] += (self.theta[i] - self.theta_bar[i]) / self.visits[i] as f64;
        }
        gibbs_into(&self.theta, features, &mut self.pi);
        gibbs_into(&self.theta_bar, features, &mut self.pi_bar);
        self.q.clear();
        self.q
            .extend((0..features.actions()).map(|a| score(&self.w, features, a)));
        let v: f64 = self.pi.iter().zip(&self.q).map(|(p, q)| p * q).sum();
        let v_bar: f64 = self.pi_bar.iter().zip(&self.q).map(|(p, q)| p * q).sum();
        let winning = v > v_bar;
        let base = match (self.cfg.rate_mode, winning) {
            (RateMode::Slow, _) | (RateMode::Wolf, true) => self.cfg.win_rate,
            (RateMode::Fast, _) | (RateMode::Wolf, false) => self.cfg.lose_rate,
        };
        let rate = Self::decayed(base, self.cfg.actor_decay, self.counters.actor_updates);
        let scale = self.cfg.gamma.powf(since_start) * rate / features.per_action() as f64;
        for a in 0..features.actions() {
            let coef = scale * self.pi[a] * (self.q[a] - v);
            if coef != 0.0 {
                for &i in features.action(a) {
                    self.theta[i as usize] += coef;
                }
            }
        }
        self.counters.actor_updates += 1;
        if winning {
            self.counters.winning_updates += 1;
        }
        Ok(ActorStep { winning, rate })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_errors_name_the_parameter() {
        let c = GraWoLFConfig {
            win_rate: 5.0,
            ..GraWoLFConfig::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("win_rate"));
        let c = GraWoLFConfig {
            lambda: f64::NAN,
            ..GraWoLFConfig::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("lambda"));
    }

    #[test]
    fn actor_moves_toward_the_better_action_and_counts_wolf_tests() {
        let mut l = GraWoLF::new(GraWoLFConfig::default(), 2).unwrap();
        let fs = FeatureSet::new(2, 1, vec![0, 1]).unwrap();
        l.w = vec![1.0, 0.0];
        let s = l.actor_update(&fs, 0.0).unwrap();
        // theta = theta_bar = 0 at first: equal values, not winning.
        assert!(!s.winning);
        assert!(l.theta[0] > 0.0 && l.theta[1] < 0.0);
        // The average lags behind theta: now winning.
        let s = l.actor_update(&fs, 0.0).unwrap();
        assert!(s.winning);
        assert_eq!(l.counters().winning_updates, 1);
        assert_eq!(l.counters().actor_updates, 2);
        assert!((l.winning_share() - 0.5).abs() < 1e-12);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let mut l = GraWoLF::new(GraWoLFConfig::default(), 4).unwrap();
        assert!(l.critic_update(&[1], f64::NAN, 0.1, None).is_err());
        assert!(l.critic_update(&[9], 0.0, 0.1, None).is_err());
        assert!(l.critic_update(&[1], 0.0, -1.0, None).is_err());
        let fs = FeatureSet::new(2, 1, vec![0, 7]).unwrap();
        assert!(l.actor_update(&fs, 0.0).is_err());
        assert!(l.policy(&fs).is_err());
    }
}

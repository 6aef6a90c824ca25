//! Particle swarm optimisation moves on a particle set (PSO-PF, and the inner step of
//! PDPSO-PF): `v <- w v + c1 r1 (p_i - x) + c2 r2 (p_g - x)`, `x <- x + v`, personal bests
//! `p_i` and the swarm best `p_g` by the fitness `f = exp(-e^T S^-1 e / c3)`.
//!
//! Choices where the paper leaves freedom:
//! - Only the coordinates the observation informs are moved: (x, y) when the filter's robot
//!   was seen by another (its heading does not enter the measurement, so swarm moves in
//!   heading would follow an arbitrary best particle and destroy the heading spread), all
//!   three when the filter's robot saw another one.
//! - `r1`, `r2` are drawn per coordinate; each velocity component is clamped to
//!   `max_step_xy` / `max_step_theta` (w = 0.7 with c1 + c2 = 3.5 is outside the
//!   convergent region of PSO, so unclamped swarms can oscillate with growing amplitude).
//! - After the iterations each particle sits at its personal best (fitness never worse
//!   than where it started).

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{CoopPfError, Result};
use crate::observation::{Geometry, Observation};
use crate::pose::{wrap_angle, Pose2};

/// How particle weights are computed after swarm moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PsoWeighting {
    /// Importance weights of the moved set: `w_i ∝ w_i^- p(z | x_i) p̂(x_i) / q̂(x_i)`,
    /// `p̂` a Gaussian fitted to the predicted (prior) cloud, `q̂` one fitted to the moved
    /// cloud. With no moves `p̂ = q̂` and this is the plain PF update; with moves it
    /// removes (to a Gaussian approximation) the bias of treating moved particles as prior
    /// samples.
    PriorCorrected,
    /// The paper's eq. 18: `w_i ∝ w_i^- p(z | x_i)` at the moved positions, as if they were
    /// still samples of the prior (over-confident: the likelihood is counted twice).
    Likelihood,
}

/// PSO parameters (paper values where it gives them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PsoConfig {
    /// Inertia `w`; 0.7 (paper).
    pub inertia: f64,
    /// Cognitive factor `c1`; 1.5 (paper).
    pub cognitive: f64,
    /// Social factor `c2`; 2.0 (paper).
    pub social: f64,
    /// Fitness temperature `c3` in `exp(-e^T S^-1 e / c3)`; 2.0, so that the fitness equals
    /// the Gaussian likelihood up to its normalising constant.
    pub c3: f64,
    /// Iteration limit per observation; 10 (the paper gives none; the swarm has mostly
    /// settled after 10 moves of a clamped step).
    pub max_iterations: usize,
    /// Stop when the best fitness reaches this; 0.6: with `c3 = 2` that is a particle
    /// within about one standard deviation of the measurement (`e^T S^-1 e <= 1.02`), so
    /// the swarm works only while the cloud misses the measurement (when impoverishment
    /// hurts) and leaves a well-placed cloud to the Bayesian update. (Tried in the bench:
    /// 0.9 and 0.99 move well-placed clouds toward each noisy measurement and lose
    /// accuracy in steady state.)
    pub stop_fitness: f64,
    /// Velocity clamp on x and y (m per iteration); 0.1 m, twice the default range noise.
    pub max_step_xy: f64,
    /// Velocity clamp on heading (rad per iteration); 0.1 rad.
    pub max_step_theta: f64,
    /// Weights after the moves; `PriorCorrected`.
    pub weighting: PsoWeighting,
}

impl Default for PsoConfig {
    fn default() -> Self {
        PsoConfig {
            inertia: 0.7,
            cognitive: 1.5,
            social: 2.0,
            c3: 2.0,
            max_iterations: 10,
            stop_fitness: 0.6,
            max_step_xy: 0.1,
            max_step_theta: 0.1,
            weighting: PsoWeighting::PriorCorrected,
        }
    }
}

impl PsoConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        let bad = |parameter, reason: String| Err(CoopPfError::BadParameter { parameter, reason });
        for (p, v) in [
            ("inertia", self.inertia),
            ("cognitive", self.cognitive),
            ("social", self.social),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(p, format!("must be finite and >= 0, got {v}"));
            }
        }
        for (p, v) in [
            ("c3", self.c3),
            ("max_step_xy", self.max_step_xy),
            ("max_step_theta", self.max_step_theta),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(p, format!("must be finite and > 0, got {v}"));
            }
        }
        if self.stop_fitness.is_nan() || self.stop_fitness <= 0.0 {
            return bad(
                "stop_fitness",
                format!("must be > 0, got {}", self.stop_fitness),
            );
        }
        Ok(())
    }
}

/// One swarm member: a particle with velocity, personal best and the weight it carried in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Member {
    /// Current position.
    pub pos: Pose2,
    /// Velocity (x, y, theta per iteration).
    pub vel: [f64; 3],
    /// Personal best position.
    pub best: Pose2,
    /// Fitness at the personal best.
    pub best_fitness: f64,
    /// Current fitness.
    pub fitness: f64,
    /// Weight carried in from the prior (unnormalised).
    pub prior_weight: f64,
}

impl Member {
    /// A member at rest at `pos`.
    pub fn new(pos: Pose2, prior_weight: f64, obs: &Observation, c3: f64) -> Member {
        let f = obs.fitness(&pos, c3);
        Member {
            pos,
            vel: [0.0; 3],
            best: pos,
            best_fitness: f,
            fitness: f,
            prior_weight,
        }
    }
}

/// Whether swarm moves change the heading for this observation.
pub fn moves_heading(obs: &Observation) -> bool {
    matches!(obs.geometry, Geometry::Saw(_))
}

/// Index and fitness of the best personal best in `members` (`None` if empty).
pub fn swarm_best(members: &[Member]) -> Option<(usize, f64)> {
    members
        .iter()
        .enumerate()
        .map(|(i, m)| (i, m.best_fitness))
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// One PSO move of every member toward its personal best and `leader`, then fitness and
/// personal-best update.
pub fn step<R: Rng + ?Sized>(
    members: &mut [Member],
    leader: &Pose2,
    cfg: &PsoConfig,
    obs: &Observation,
    rng: &mut R,
) {
    let heading = moves_heading(obs);
    for m in members.iter_mut() {
        let pos = [m.pos.x, m.pos.y, m.pos.theta];
        let pb = [m.best.x, m.best.y, m.best.theta];
        let gb = [leader.x, leader.y, leader.theta];
        let dims = if heading { 3 } else { 2 };
        for d in 0..dims {
            let (to_p, to_g) = if d == 2 {
                (wrap_angle(pb[d] - pos[d]), wrap_angle(gb[d] - pos[d]))
            } else {
                (pb[d] - pos[d], gb[d] - pos[d])
            };
            let (r1, r2): (f64, f64) = (rng.random(), rng.random());
            let lim = if d == 2 {
                cfg.max_step_theta
            } else {
                cfg.max_step_xy
            };
            let v = cfg.inertia * m.vel[d] + cfg.cognitive * r1 * to_p + cfg.social * r2 * to_g;
            m.vel[d] = v.clamp(-lim, lim);
        }
        m.pos.x += m.vel[0];
        m.pos.y += m.vel[1];
        if heading {
            m.pos.theta = wrap_angle(m.pos.theta + m.vel[2]);
        }
        m.fitness = obs.fitness(&m.pos, cfg.c3);
        if m.fitness >= m.best_fitness {
            m.best = m.pos;
            m.best_fitness = m.fitness;
        }
    }
}

/// Runs single-swarm PSO until the best fitness reaches `stop_fitness` or the iteration
/// limit; returns the number of iterations done. Members end at their personal bests.
pub fn run<R: Rng + ?Sized>(
    members: &mut [Member],
    cfg: &PsoConfig,
    obs: &Observation,
    rng: &mut R,
) -> usize {
    let mut iterations = 0;
    while iterations < cfg.max_iterations {
        let Some((g, f)) = swarm_best(members) else {
            break;
        };
        if f >= cfg.stop_fitness {
            break;
        }
        let leader = members[g].best;
        step(members, &leader, cfg, obs, rng);
        iterations += 1;
    }
    settle(members);
    iterations
}

/// Puts every member at its personal best.
pub fn settle(members: &mut [Member]) {
    for m in members.iter_mut() {
        m.pos = m.best;
        m.fitness = m.best_fitness;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observation::Measurement;
    use crate::pose::PoseEstimate;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn obs() -> Observation {
        Observation {
            measurement: Measurement {
                range: 2.0,
                bearing: 0.0,
                range_stddev: 0.05,
                bearing_stddev: 0.02,
            },
            geometry: Geometry::SeenBy(PoseEstimate::with_stddevs(Pose2::default(), 0.0, 0.0, 0.0)),
        }
    }

    #[test]
    fn swarm_moves_toward_the_measurement_and_keeps_headings() {
        let o = obs();
        let cfg = PsoConfig {
            max_iterations: 30,
            ..Default::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut members: Vec<Member> = (0..50)
            .map(|i| {
                let a = i as f64 * 0.37;
                let p = Pose2::new(2.0 + 0.4 * a.cos(), 0.4 * a.sin(), a.sin());
                Member::new(p, 1.0, &o, cfg.c3)
            })
            .collect();
        let before: f64 = members.iter().map(|m| m.fitness).sum();
        let headings: Vec<f64> = members.iter().map(|m| m.pos.theta).collect();
        let it = run(&mut members, &cfg, &o, &mut rng);
        assert!(it >= 1);
        let after: f64 = members.iter().map(|m| m.fitness).sum();
        assert!(after > 2.0 * before, "{before} -> {after}");
        let best = swarm_best(&members).unwrap().1;
        assert!(best >= 0.6 || it == 30, "{best} after {it}");
        for (m, h) in members.iter().zip(headings) {
            assert_eq!(
                m.pos.theta, h,
                "heading must not move for a SeenBy observation"
            );
            assert!(m.best_fitness >= m.fitness - 1e-15);
        }
    }

    #[test]
    fn config_validation_names_the_parameter() {
        let e = PsoConfig {
            c3: 0.0,
            ..Default::default()
        }
        .validate()
        .unwrap_err();
        assert!(e.to_string().contains("c3"), "{e}");
        assert!(PsoConfig::default().validate().is_ok());
    }
}

//! PDPSO: several sub-swarms whose sizes follow Lotka-Volterra competition (the paper's
//! population-density step), PSO within each swarm, a global best across swarms.
//!
//! Rules chosen where the paper leaves freedom (all parameters of [`PdpsoConfig`]):
//! - The predicted particles are dealt at random into `swarms` swarms of equal size.
//! - Growth rate `r_j = growth_rate` for every swarm; carrying capacity
//!   `K_j = (N / n)(1 + a (n - 1))` (or `capacity`), so that with equally fit swarms the
//!   competition equilibrium is the starting split `N / n` and nothing changes.
//! - Competition `a_ji = competition * F_i / F_j`, `F` a swarm's mean fitness: a fitter
//!   swarm crowds a weaker one out, so fitter swarms grow and weaker ones shrink.
//! - Each iteration: `dN_j = ceil±(r_j N_j (K_j - N_j - sum a_ji N_i) / K_j)` (one Euler
//!   step, dt = 1, rounded away from zero: the paper's "at least one particle"), sizes clamped to `[min_swarm_size, max_swarm_size]`; growth adds
//!   particles drawn from a Gaussian fitted to the predicted cloud (the importance density,
//!   paper step (a)), at rest, carrying the mean prior weight; decline deletes the members
//!   with the lowest personal-best fitness. Then one PSO step per swarm toward its own best;
//!   stop when the global best reaches `stop_fitness` or after `max_iterations`.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{CoopPfError, Result};
use crate::observation::Observation;
use crate::population::lotka_volterra_increments;
use crate::pose::PoseEstimate;
use crate::pso::{self, Member, PsoConfig};

/// Population-dynamics parameters of PDPSO-PF.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PdpsoConfig {
    /// Number of sub-swarms `n`; 4 (the paper gives none: 25 particles each at N = 100).
    pub swarms: usize,
    /// Growth rate `r_j` (per iteration); 0.5: a swarm far below capacity grows by half
    /// per iteration.
    pub growth_rate: f64,
    /// Base competition coefficient `a`; 0.5 (< 1: equally fit swarms coexist).
    pub competition: f64,
    /// Carrying capacity `K_j` (particles); `None` derives `(N / n)(1 + a (n - 1))`.
    pub capacity: Option<f64>,
    /// Smallest swarm (particles); 5: a swarm keeps enough members to explore.
    pub min_swarm_size: usize,
    /// Largest swarm (particles); 60: bounds the cost (at most 4 x 60 = 240 fitness
    /// evaluations per iteration at the defaults).
    pub max_swarm_size: usize,
    /// The population-density step (c); true. False keeps the starting split for every
    /// iteration (a multi-swarm PSO: the ablation of the paper's mechanism, all else equal).
    pub population_dynamics: bool,
}

impl Default for PdpsoConfig {
    fn default() -> Self {
        PdpsoConfig {
            swarms: 4,
            growth_rate: 0.5,
            competition: 0.5,
            capacity: None,
            min_swarm_size: 5,
            max_swarm_size: 60,
            population_dynamics: true,
        }
    }
}

impl PdpsoConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        let bad = |parameter, reason: String| Err(CoopPfError::BadParameter { parameter, reason });
        if self.swarms == 0 {
            return bad("swarms", "must be >= 1".into());
        }
        if !(self.growth_rate.is_finite() && self.growth_rate > 0.0 && self.growth_rate <= 2.0) {
            return bad(
                "growth_rate",
                format!("must be in (0, 2] (Euler-stable), got {}", self.growth_rate),
            );
        }
        if !(self.competition.is_finite() && self.competition >= 0.0) {
            return bad(
                "competition",
                format!("must be >= 0, got {}", self.competition),
            );
        }
        if let Some(k) = self.capacity {
            if !(k.is_finite() && k >= 1.0) {
                return bad("capacity", format!("must be >= 1, got {k}"));
            }
        }
        if self.min_swarm_size == 0 || self.min_swarm_size > self.max_swarm_size {
            return bad(
                "min_swarm_size",
                format!(
                    "must be >= 1 and <= max_swarm_size ({}), got {}",
                    self.max_swarm_size, self.min_swarm_size
                ),
            );
        }
        Ok(())
    }
}

/// What one PDPSO run did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PdpsoReport {
    /// Iterations done.
    pub iterations: usize,
    /// Swarm sizes at the start and after each iteration's population step.
    pub sizes: Vec<Vec<usize>>,
    /// Best fitness over all swarms at the end.
    pub best_fitness: f64,
    /// Fitness evaluations (initial members, new members, one per member per PSO step).
    pub evaluations: usize,
}

/// Rounds a size increment away from zero (the paper: a growing swarm gains at least one
/// particle, a declining one loses at least one); below 1e-9 in magnitude it is zero.
fn away_from_zero(d: f64) -> f64 {
    if d.abs() < 1e-9 {
        0.0
    } else if d > 0.0 {
        d.ceil()
    } else {
        d.floor()
    }
}

/// The population step: swarm sizes after one Euler step (rounded away from zero) of the competition
/// equations with `a_ji = competition * F_i / F_j` (`F` the swarms' mean fitness, floored
/// at 1e-12), clamped to the configured bounds.
pub fn next_sizes(
    sizes: &[usize],
    mean_fitness: &[f64],
    capacity: f64,
    cfg: &PdpsoConfig,
) -> Vec<usize> {
    let n = sizes.len();
    let fit: Vec<f64> = mean_fitness.iter().map(|f| f.max(1e-12)).collect();
    let comp: Vec<Vec<f64>> = (0..n)
        .map(|j| (0..n).map(|i| cfg.competition * fit[i] / fit[j]).collect())
        .collect();
    let real: Vec<f64> = sizes.iter().map(|&s| s as f64).collect();
    let dn = lotka_volterra_increments(
        &real,
        &vec![cfg.growth_rate; n],
        &vec![capacity; n],
        &comp,
        1.0,
    );
    real.iter()
        .zip(dn)
        .map(|(s, d)| {
            (s + away_from_zero(d)).clamp(cfg.min_swarm_size as f64, cfg.max_swarm_size as f64)
                as usize
        })
        .collect()
}

/// Runs PDPSO on `members` (the predicted particles, with their prior weights), which are
/// replaced by the union of the final swarms, each at its personal best. `prior` is the
/// Gaussian fitted to the predicted cloud (source of new particles); `nominal` the filter's
/// particle count `N`.
#[allow(clippy::too_many_arguments)]
pub fn run<R: Rng + ?Sized>(
    members: &mut Vec<Member>,
    prior: &PoseEstimate,
    nominal: usize,
    cfg: &PdpsoConfig,
    pso_cfg: &PsoConfig,
    obs: &Observation,
    rng: &mut R,
) -> PdpsoReport {
    let n = cfg.swarms.min(members.len().max(1));
    // Deal at random into n swarms (a Fisher-Yates shuffle, then round-robin).
    for i in (1..members.len()).rev() {
        let j = rng.random_range(0..=i);
        members.swap(i, j);
    }
    let mut swarms: Vec<Vec<Member>> = vec![Vec::new(); n];
    for (i, m) in members.drain(..).enumerate() {
        swarms[i % n].push(m);
    }
    let a = cfg.competition;
    let k = cfg
        .capacity
        .unwrap_or((nominal as f64 / n as f64) * (1.0 + a * (n as f64 - 1.0)))
        .max(1.0);
    let mean_weight = 1.0 / nominal.max(1) as f64;
    let mut report = PdpsoReport {
        sizes: vec![swarms.iter().map(Vec::len).collect()],
        evaluations: swarms.iter().map(Vec::len).sum(),
        ..Default::default()
    };
    let global_best = |s: &[Vec<Member>]| {
        s.iter()
            .filter_map(|w| pso::swarm_best(w).map(|(i, f)| (w[i].best, f)))
            .max_by(|x, y| x.1.total_cmp(&y.1))
    };
    while report.iterations < pso_cfg.max_iterations {
        match global_best(&swarms) {
            Some((_, f)) if f < pso_cfg.stop_fitness => {}
            _ => break,
        }
        // (c) population step (skipped by the ablation: the starting split stays).
        if cfg.population_dynamics {
            let sizes: Vec<usize> = swarms.iter().map(Vec::len).collect();
            let fit: Vec<f64> = swarms
                .iter()
                .map(|s| s.iter().map(|m| m.fitness).sum::<f64>() / s.len().max(1) as f64)
                .collect();
            let targets = next_sizes(&sizes, &fit, k, cfg);
            for (s, target) in swarms.iter_mut().zip(targets) {
                if target > s.len() {
                    report.evaluations += target - s.len();
                    for _ in s.len()..target {
                        let p = prior.sample(rng);
                        s.push(Member::new(p, mean_weight, obs, pso_cfg.c3));
                    }
                } else if target < s.len() {
                    s.sort_by(|x, y| y.best_fitness.total_cmp(&x.best_fitness));
                    s.truncate(target);
                }
            }
        }
        report.sizes.push(swarms.iter().map(Vec::len).collect());
        // (d) PSO within each swarm toward its own best.
        for s in swarms.iter_mut() {
            if let Some((g, _)) = pso::swarm_best(s) {
                let leader = s[g].best;
                pso::step(s, &leader, pso_cfg, obs, rng);
                report.evaluations += s.len();
            }
        }
        report.iterations += 1;
    }
    report.best_fitness = global_best(&swarms).map_or(0.0, |(_, f)| f);
    for mut s in swarms {
        pso::settle(&mut s);
        members.extend(s);
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observation::{Geometry, Measurement};
    use crate::pose::Pose2;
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

    fn cloud(n: usize, o: &Observation, rng: &mut ChaCha8Rng) -> (Vec<Member>, PoseEstimate) {
        let prior = PoseEstimate::with_stddevs(Pose2::new(2.3, 0.2, 0.0), 0.3, 0.3, 0.2);
        let m = (0..n)
            .map(|_| Member::new(prior.sample(rng), 1.0 / n as f64, o, 2.0))
            .collect();
        (m, prior)
    }

    #[test]
    fn swarm_sizes_stay_within_bounds() {
        let o = obs();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let cfg = PdpsoConfig {
            min_swarm_size: 8,
            max_swarm_size: 40,
            ..Default::default()
        };
        let pso_cfg = PsoConfig {
            max_iterations: 25,
            stop_fitness: 2.0, // never reached: run every iteration
            ..Default::default()
        };
        for _ in 0..20 {
            let (mut m, prior) = cloud(100, &o, &mut rng);
            let r = run(&mut m, &prior, 100, &cfg, &pso_cfg, &o, &mut rng);
            assert_eq!(r.iterations, 25);
            for sizes in &r.sizes[1..] {
                assert!(sizes.iter().all(|&s| (8..=40).contains(&s)), "{sizes:?}");
            }
            assert_eq!(m.len(), r.sizes.last().unwrap().iter().sum::<usize>());
            assert!(m
                .iter()
                .all(|x| x.pos.is_finite() && x.fitness == x.best_fitness));
        }
    }

    #[test]
    fn one_swarm_grows_logistically_to_its_capacity() {
        let o = obs();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let cfg = PdpsoConfig {
            swarms: 1,
            capacity: Some(40.0),
            min_swarm_size: 1,
            max_swarm_size: 100,
            ..Default::default()
        };
        let pso_cfg = PsoConfig {
            max_iterations: 30,
            stop_fitness: 2.0,
            ..Default::default()
        };
        let (mut m, prior) = cloud(10, &o, &mut rng);
        let r = run(&mut m, &prior, 10, &cfg, &pso_cfg, &o, &mut rng);
        let sizes: Vec<usize> = r.sizes.iter().map(|s| s[0]).collect();
        // Monotone growth 10 -> 40 (Euler logistic with r = 0.5, increments rounded up), then
        // it stays.
        assert!(sizes.windows(2).all(|w| w[1] >= w[0]), "{sizes:?}");
        assert_eq!(*sizes.last().unwrap(), 40, "{sizes:?}");
        assert_eq!(sizes[1], 14); // 10 + ceil(0.5 * 10 * 30 / 40) = 10 + ceil(3.75)
    }

    #[test]
    fn without_the_population_step_the_split_stays_and_the_swarms_still_move() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let o = obs();
        let cfg = PdpsoConfig {
            population_dynamics: false,
            ..Default::default()
        };
        let pso_cfg = PsoConfig {
            max_iterations: 8,
            stop_fitness: 2.0,
            ..Default::default()
        };
        let (mut m, prior) = cloud(40, &o, &mut rng);
        let before: f64 = m.iter().map(|x| x.fitness).sum();
        let r = run(&mut m, &prior, 40, &cfg, &pso_cfg, &o, &mut rng);
        assert_eq!(r.iterations, 8);
        assert!(r.sizes.iter().all(|s| s == &vec![10; 4]), "{:?}", r.sizes);
        // One evaluation per particle at the start and per particle and iteration.
        assert_eq!(r.evaluations, 40 * 9);
        assert_eq!(m.len(), 40);
        let after: f64 = m.iter().map(|x| x.fitness).sum();
        assert!(
            after > before,
            "swarms settle at personal bests: {before} -> {after}"
        );
        // With the step on, the same start changes the split.
        let (mut m2, prior2) = cloud(40, &o, &mut ChaCha8Rng::seed_from_u64(3));
        let on = run(
            &mut m2,
            &prior2,
            40,
            &PdpsoConfig::default(),
            &pso_cfg,
            &o,
            &mut rng,
        );
        assert!(on.sizes.iter().any(|s| s != &vec![10; 4]), "{:?}", on.sizes);
    }

    #[test]
    fn fitter_swarms_grow_at_the_expense_of_weaker_ones() {
        let cfg = PdpsoConfig::default();
        // Equal fitness at the derived capacity: the split is an equilibrium.
        let k = 25.0 * (1.0 + 0.5 * 3.0);
        assert_eq!(next_sizes(&[25; 4], &[0.3; 4], k, &cfg), vec![25; 4]);
        // Known answer, two swarms, K = 30, a = 0.5, r = 0.5, F = (0.8, 0.2):
        // a_01 = 0.5 * 0.2 / 0.8 = 0.125, a_10 = 2.0.
        // dN_0 = 0.5 * 20 * (30 - 20 - 0.125 * 20) / 30 = 2.5 -> 3 (away from zero).
        // dN_1 = 0.5 * 20 * (30 - 20 - 2.0 * 20) / 30 = -10.
        let two = PdpsoConfig { swarms: 2, ..cfg };
        assert_eq!(next_sizes(&[20, 20], &[0.8, 0.2], 30.0, &two), vec![23, 10]);
        // Bounds hold even for a hopeless swarm.
        assert_eq!(next_sizes(&[20, 20], &[1.0, 0.0], 30.0, &two), vec![24, 5]);
    }
}

//! The particle filter of one low-level robot: odometry prediction, relative-observation
//! update (plain PF, PSO-PF or PDPSO-PF), ESS-triggered systematic resampling, divergence
//! detection with re-initialisation on the observation's ring.

use nalgebra::Vector3;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{check_finite, CoopPfError, Result};
use crate::motion::MotionNoise;
use crate::observation::Observation;
use crate::pdpso::{self, PdpsoConfig};
use crate::pose::{weighted_estimate, Gaussian3, Pose2, PoseEstimate};
use crate::pso::{self, Member, PsoConfig, PsoWeighting};
use crate::resample::{effective_sample_size, normalise_log_weights, systematic};

/// Which filter runs the observation update. Serialized by its short name (`pf`, `pso`,
/// `pdpso`: the coop_pf node's `algorithm` parameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Algorithm {
    /// Sampling-importance-resampling particle filter.
    #[serde(rename = "pf")]
    Pf,
    /// PSO moves before weighting.
    #[serde(rename = "pso")]
    PsoPf,
    /// Population-density multi-swarm PSO before weighting (the paper's method).
    #[serde(rename = "pdpso")]
    PdpsoPf,
}

impl Algorithm {
    /// Short display name ("PF", "PSO-PF", "PDPSO-PF").
    pub fn name(&self) -> &'static str {
        match self {
            Algorithm::Pf => "PF",
            Algorithm::PsoPf => "PSO-PF",
            Algorithm::PdpsoPf => "PDPSO-PF",
        }
    }
}

/// Divergence detection and recovery.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DivergenceConfig {
    /// An update is a miss when `sum_i w_i exp(-m_i / 2)` (the observation's likelihood
    /// under the predicted cloud relative to a perfect fit, `m_i` the squared Mahalanobis
    /// distance) is below this; 1e-4: a consistent filter gives about 0.5, a cloud 40 times
    /// wider than the measurement noise still about 1e-3, while every particle beyond
    /// 4.3 sigma gives less.
    pub min_fit: f64,
    /// Consecutive misses that trigger re-initialisation; 3 (one outlier is not enough).
    pub misses: usize,
    /// Scale of the range/bearing noise when sampling the ring; 2.0 (a wider ring makes
    /// the fresh cloud cover the truth despite the other robot's error).
    pub ring_spread: f64,
}

impl Default for DivergenceConfig {
    fn default() -> Self {
        DivergenceConfig {
            min_fit: 1e-4,
            misses: 3,
            ring_spread: 2.0,
        }
    }
}

/// Parameters of one robot's filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FilterConfig {
    /// Update algorithm; `PdpsoPf` (the paper's method).
    pub algorithm: Algorithm,
    /// Particle count `N`; 100 (paper).
    pub particles: usize,
    /// Odometry noise model.
    pub motion: MotionNoise,
    /// Resample when the effective sample size falls below this fraction of `N`; 0.5
    /// (the usual choice: resampling only when weights are uneven limits impoverishment).
    pub resample_ess_fraction: f64,
    /// Regularisation after resampling (a regularised PF, Musso et al. 2001): each copy is
    /// moved by `N(0, (s h)^2 Sigma)`, `Sigma` the weighted cloud's covariance before
    /// resampling, `h = (4 / (N (d + 2)))^(1 / (d + 4))` the Gaussian kernel's optimal
    /// bandwidth (d = 3), `s` this scale; 0 disables it. 0.5 (h ~ 0.25 at N = 100, +6 %
    /// variance per resampling): without it a robot standing still keeps resampling the
    /// same few poses and the cloud shrinks around a wrong one (sample impoverishment).
    pub regularisation: f64,
    /// Swarm moves (PSO-PF, and the inner step of PDPSO-PF).
    pub pso: PsoConfig,
    /// Population dynamics (PDPSO-PF).
    pub pdpso: PdpsoConfig,
    /// Divergence detection.
    pub divergence: DivergenceConfig,
    /// Variance floor added to the Gaussians fitted for the prior-corrected weights
    /// (m^2 on x and y); 1e-4 = (1 cm)^2: a collapsed cloud still has a density.
    pub density_floor_xy: f64,
    /// Same for the heading (rad^2); 3e-4 = (1 degree)^2.
    pub density_floor_theta: f64,
}

impl Default for FilterConfig {
    fn default() -> Self {
        FilterConfig {
            algorithm: Algorithm::PdpsoPf,
            particles: 100,
            motion: MotionNoise::default(),
            resample_ess_fraction: 0.5,
            regularisation: 0.5,
            pso: PsoConfig::default(),
            pdpso: PdpsoConfig::default(),
            divergence: DivergenceConfig::default(),
            density_floor_xy: 1e-4,
            density_floor_theta: 1f64.to_radians().powi(2),
        }
    }
}

impl FilterConfig {
    /// A default config running `algorithm` with `particles` particles.
    pub fn with(algorithm: Algorithm, particles: usize) -> Self {
        FilterConfig {
            algorithm,
            particles,
            ..Default::default()
        }
    }

    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        let bad = |parameter, reason: String| Err(CoopPfError::BadParameter { parameter, reason });
        if self.particles < 2 {
            return bad("particles", format!("must be >= 2, got {}", self.particles));
        }
        if !(self.resample_ess_fraction >= 0.0 && self.resample_ess_fraction <= 1.0) {
            return bad(
                "resample_ess_fraction",
                format!("must be in [0, 1], got {}", self.resample_ess_fraction),
            );
        }
        if !(self.regularisation.is_finite() && self.regularisation >= 0.0) {
            return bad(
                "regularisation",
                format!("must be >= 0, got {}", self.regularisation),
            );
        }
        let d = &self.divergence;
        if !(d.min_fit.is_finite() && (0.0..1.0).contains(&d.min_fit)) {
            return bad(
                "divergence.min_fit",
                format!("must be in [0, 1), got {}", d.min_fit),
            );
        }
        if d.misses == 0 {
            return bad("divergence.misses", "must be >= 1".into());
        }
        if !(d.ring_spread.is_finite() && d.ring_spread > 0.0) {
            return bad(
                "divergence.ring_spread",
                format!("must be > 0, got {}", d.ring_spread),
            );
        }
        for (p, v) in [
            ("density_floor_xy", self.density_floor_xy),
            ("density_floor_theta", self.density_floor_theta),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(p, format!("must be > 0, got {v}"));
            }
        }
        self.motion.validate()?;
        self.pso.validate()?;
        self.pdpso.validate()
    }
}

/// What an observation update did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Outcome {
    /// Normal update.
    Updated,
    /// The filter had no particles: initialised on the observation's ring.
    Initialised,
    /// Divergence detected: re-initialised on the observation's ring.
    Reinitialised,
}

/// Report of one observation update.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct UpdateReport {
    /// What happened.
    pub outcome: Outcome,
    /// `sum_i w_i exp(-m_i / 2)` under the predicted cloud (1 = perfect fit).
    pub fit: f64,
    /// Consecutive misses so far (0 after a good update or a re-initialisation).
    pub misses: usize,
    /// Effective sample size after weighting (before any resampling).
    pub ess: f64,
    /// Whether the particles were resampled.
    pub resampled: bool,
    /// Swarm iterations done (0 for the plain PF).
    pub iterations: usize,
    /// Fitness evaluations done by the swarm (0 for the plain PF): the cost measure.
    pub evaluations: usize,
}

/// One low-level robot's particle filter (map frame).
#[derive(Debug, Clone)]
pub struct ParticleFilter {
    config: FilterConfig,
    particles: Vec<Pose2>,
    weights: Vec<f64>,
    misses: usize,
}

impl ParticleFilter {
    /// An uninitialised filter (no particles until [`init_gaussian`](Self::init_gaussian)
    /// or a first observation).
    pub fn new(config: FilterConfig) -> Result<Self> {
        config.validate()?;
        Ok(ParticleFilter {
            config,
            particles: Vec::new(),
            weights: Vec::new(),
            misses: 0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &FilterConfig {
        &self.config
    }

    /// Whether the filter has particles.
    pub fn is_initialised(&self) -> bool {
        !self.particles.is_empty()
    }

    /// The particles (map frame).
    pub fn particles(&self) -> &[Pose2] {
        &self.particles
    }

    /// The normalised weights.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Effective sample size of the current weights (0 when uninitialised).
    pub fn ess(&self) -> f64 {
        effective_sample_size(&self.weights)
    }

    /// Weighted mean (circular heading) and covariance; `None` when uninitialised.
    pub fn estimate(&self) -> Option<PoseEstimate> {
        weighted_estimate(&self.particles, &self.weights)
    }

    /// Draws `N` particles from a Gaussian prior, equal weights.
    pub fn init_gaussian<R: Rng + ?Sized>(
        &mut self,
        prior: &PoseEstimate,
        rng: &mut R,
    ) -> Result<()> {
        prior.validate("prior")?;
        let g = *prior;
        self.particles = (0..self.config.particles).map(|_| g.sample(rng)).collect();
        self.reset_weights();
        Ok(())
    }

    /// Draws `N` particles on the ring of poses the observation implies, equal weights.
    pub fn init_ring<R: Rng + ?Sized>(&mut self, obs: &Observation, rng: &mut R) -> Result<()> {
        obs.validate()?;
        let spread = self.config.divergence.ring_spread;
        self.particles = (0..self.config.particles)
            .map(|_| obs.sample_ring(spread, rng))
            .collect();
        self.reset_weights();
        Ok(())
    }

    fn reset_weights(&mut self) {
        let n = self.particles.len();
        self.weights = vec![1.0 / n as f64; n];
        self.misses = 0;
    }

    /// Moves every particle by the body-frame odometry `increment` (`odom_before^-1 *
    /// odom_after`) with motion noise. A no-op when uninitialised.
    pub fn predict<R: Rng + ?Sized>(&mut self, increment: &Pose2, rng: &mut R) -> Result<()> {
        check_finite(
            "odometry increment",
            &[increment.x, increment.y, increment.theta],
        )?;
        let motion = self.config.motion;
        for p in &mut self.particles {
            *p = motion.sample(p, increment, rng);
        }
        Ok(())
    }

    /// Incorporates one relative observation. Initialises on its ring when uninitialised;
    /// re-initialises there after `divergence.misses` consecutive misses.
    pub fn update<R: Rng + ?Sized>(
        &mut self,
        obs: &Observation,
        rng: &mut R,
    ) -> Result<UpdateReport> {
        obs.validate()?;
        let mut report = UpdateReport {
            outcome: Outcome::Updated,
            fit: 0.0,
            misses: 0,
            ess: 0.0,
            resampled: false,
            iterations: 0,
            evaluations: 0,
        };
        if !self.is_initialised() {
            self.init_ring(obs, rng)?;
            report.outcome = Outcome::Initialised;
            report.ess = self.ess();
            return Ok(report);
        }
        let n = self.particles.len();
        let mahal: Vec<f64> = self
            .particles
            .iter()
            .map(|p| obs.mahalanobis2(p).0)
            .collect();
        let fit: f64 = self
            .weights
            .iter()
            .zip(&mahal)
            .map(|(w, m)| w * (-0.5 * m).exp())
            .sum();
        report.fit = fit;
        if fit < self.config.divergence.min_fit || !fit.is_finite() {
            self.misses += 1;
        } else {
            self.misses = 0;
        }
        if self.misses >= self.config.divergence.misses {
            self.init_ring(obs, rng)?;
            report.outcome = Outcome::Reinitialised;
            report.ess = self.ess();
            return Ok(report);
        }
        report.misses = self.misses;
        let log_w: Vec<f64> = match self.config.algorithm {
            Algorithm::Pf => self
                .particles
                .iter()
                .zip(&self.weights)
                .map(|(p, w)| w.ln() + obs.log_likelihood(p))
                .collect(),
            Algorithm::PsoPf | Algorithm::PdpsoPf => self.swarm_update(obs, &mut report, rng),
        };
        let mut w = Vec::with_capacity(log_w.len());
        if normalise_log_weights(&log_w, &mut w).is_none() {
            // No particle explains the observation at all: keep the prior weights (a
            // miss has been counted; recovery comes from re-initialisation).
            w = vec![1.0 / self.particles.len() as f64; self.particles.len()];
        }
        self.weights = w;
        report.ess = self.ess();
        let count_changed = self.particles.len() != n;
        if count_changed || report.ess < self.config.resample_ess_fraction * n as f64 {
            let spread = weighted_estimate(&self.particles, &self.weights);
            let idx = systematic(&self.weights, self.config.particles, rng);
            self.particles = idx.iter().map(|&i| self.particles[i]).collect();
            if let (Some(mut kernel), true) = (spread, self.config.regularisation > 0.0) {
                let big_n = self.config.particles as f64;
                let h = self.config.regularisation * (4.0 / (big_n * 5.0)).powf(1.0 / 7.0);
                kernel.covariance *= h * h;
                for p in &mut self.particles {
                    kernel.mean = Pose2::default();
                    let d = kernel.sample(rng);
                    *p = Pose2::new(
                        p.x + d.x,
                        p.y + d.y,
                        crate::pose::wrap_angle(p.theta + d.theta),
                    );
                }
            }
            self.weights = vec![1.0 / self.config.particles as f64; self.config.particles];
            report.resampled = true;
        }
        Ok(report)
    }

    /// Swarm moves, then log-weights of the moved set (see [`PsoWeighting`]).
    fn swarm_update<R: Rng + ?Sized>(
        &mut self,
        obs: &Observation,
        report: &mut UpdateReport,
        rng: &mut R,
    ) -> Vec<f64> {
        let cfg = &self.config;
        let floor = Vector3::new(
            cfg.density_floor_xy,
            cfg.density_floor_xy,
            cfg.density_floor_theta,
        );
        let prior_est = weighted_estimate(&self.particles, &self.weights)
            .unwrap_or_else(|| PoseEstimate::with_stddevs(Pose2::default(), 1.0, 1.0, 1.0));
        let mut members: Vec<Member> = self
            .particles
            .iter()
            .zip(&self.weights)
            .map(|(p, w)| Member::new(*p, *w, obs, cfg.pso.c3))
            .collect();
        match cfg.algorithm {
            Algorithm::PdpsoPf => {
                let mut prior_sample = prior_est;
                prior_sample.covariance += nalgebra::Matrix3::from_diagonal(&floor);
                let r = pdpso::run(
                    &mut members,
                    &prior_sample,
                    cfg.particles,
                    &cfg.pdpso,
                    &cfg.pso,
                    obs,
                    rng,
                );
                report.iterations = r.iterations;
                report.evaluations = r.evaluations;
            }
            _ => {
                report.iterations = pso::run(&mut members, &cfg.pso, obs, rng);
                report.evaluations = self.particles.len() * (report.iterations + 1);
            }
        }
        self.particles = members.iter().map(|m| m.pos).collect();
        let prior_w: Vec<f64> = members.iter().map(|m| m.prior_weight).collect();
        let correction = match cfg.pso.weighting {
            PsoWeighting::Likelihood => None,
            PsoWeighting::PriorCorrected => {
                let moved = weighted_estimate(&self.particles, &prior_w);
                let p = Gaussian3::new(&prior_est, floor);
                let q = moved.and_then(|m| Gaussian3::new(&m, floor));
                p.zip(q)
            }
        };
        members
            .iter()
            .map(|m| {
                let mut l = m.prior_weight.ln() + obs.log_likelihood(&m.pos);
                if let Some((p, q)) = &correction {
                    l += p.log_density(&m.pos) - q.log_density(&m.pos);
                }
                l
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observation::{Geometry, Measurement};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn seen_by(observer: Pose2, target: Pose2, noise: (f64, f64)) -> Observation {
        let (r, b) = crate::observation::range_bearing(&observer, target.x, target.y);
        Observation {
            measurement: Measurement {
                range: r,
                bearing: b,
                range_stddev: noise.0,
                bearing_stddev: noise.1,
            },
            geometry: Geometry::SeenBy(PoseEstimate::with_stddevs(observer, 0.01, 0.01, 0.005)),
        }
    }

    #[test]
    fn weights_stay_finite_and_normalised() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for alg in [Algorithm::Pf, Algorithm::PsoPf, Algorithm::PdpsoPf] {
            let mut f = ParticleFilter::new(FilterConfig::with(alg, 60)).unwrap();
            let prior = PoseEstimate::with_stddevs(Pose2::new(2.0, 2.0, 0.0), 0.5, 0.5, 0.5);
            f.init_gaussian(&prior, &mut rng).unwrap();
            for k in 0..60 {
                let inc = Pose2::new(
                    rng.random_range(-0.1..0.2),
                    0.0,
                    rng.random_range(-0.3..0.3),
                );
                f.predict(&inc, &mut rng).unwrap();
                // Observations of varying quality, some wildly off.
                let t = Pose2::new(rng.random_range(0.5..4.5), rng.random_range(0.5..4.5), 0.0);
                let noise = (rng.random_range(0.01..0.3), rng.random_range(0.01..0.2));
                let r = f
                    .update(&seen_by(Pose2::new(0.5, 0.5, k as f64), t, noise), &mut rng)
                    .unwrap();
                let sum: f64 = f.weights().iter().sum();
                assert!((sum - 1.0).abs() < 1e-9, "{alg:?} step {k}: sum {sum}");
                assert!(f.weights().iter().all(|w| w.is_finite() && *w >= 0.0));
                assert_eq!(f.particles().len(), 60, "{alg:?}");
                assert!(f.particles().iter().all(Pose2::is_finite));
                assert!(r.ess >= 1.0 - 1e-9 && r.ess <= 60.0 + 1e-9);
            }
        }
    }

    #[test]
    fn no_swarm_moves_reduce_to_the_plain_pf() {
        // With zero iterations, prior-corrected weights equal the PF's (p̂ = q̂).
        let mut cfg = FilterConfig::with(Algorithm::PsoPf, 50);
        cfg.pso.max_iterations = 0;
        cfg.resample_ess_fraction = 0.0;
        let mut pf_cfg = cfg;
        pf_cfg.algorithm = Algorithm::Pf;
        let prior = PoseEstimate::with_stddevs(Pose2::new(2.0, 0.0, 0.0), 0.3, 0.3, 0.3);
        let (mut a, mut b) = (
            ParticleFilter::new(cfg).unwrap(),
            ParticleFilter::new(pf_cfg).unwrap(),
        );
        a.init_gaussian(&prior, &mut ChaCha8Rng::seed_from_u64(3))
            .unwrap();
        b.init_gaussian(&prior, &mut ChaCha8Rng::seed_from_u64(3))
            .unwrap();
        let obs = seen_by(Pose2::default(), Pose2::new(2.1, 0.1, 0.0), (0.05, 0.03));
        a.update(&obs, &mut ChaCha8Rng::seed_from_u64(4)).unwrap();
        b.update(&obs, &mut ChaCha8Rng::seed_from_u64(4)).unwrap();
        for (x, y) in a.weights().iter().zip(b.weights()) {
            assert!((x - y).abs() < 1e-12);
        }
    }

    #[test]
    fn config_errors_name_the_parameter() {
        let mut c = FilterConfig::default();
        c.pdpso.min_swarm_size = 100;
        let e = ParticleFilter::new(c).unwrap_err();
        assert!(e.to_string().contains("min_swarm_size"), "{e}");
        let c = FilterConfig {
            particles: 1,
            ..Default::default()
        };
        assert!(ParticleFilter::new(c)
            .unwrap_err()
            .to_string()
            .contains("particles"));
    }
}

//! The paper's three experiments, Kalman filter beside RTLS on the same measurements.
//!
//! 1. [`experiment1`]: one landmark at (0, 0), start (-460, -455), velocity 20 along +x, one
//!    bearing per unit of time; rows `[gamma_s, -cot(alpha_i)]`, `b_i = -i v`, unknowns
//!    `(x / gamma_s, y)`, `gamma_s = 100`; six error groups (uniform angle error ±2° / ±4°
//!    times normal time error s = 0, 0.05, 0.1).
//! 2. [`experiment2`]: camera at 90° to the heading, `tan(beta_i) = (x + t_i v) / y`, five
//!    images 12 s apart, nominal velocity 20 mm/s but true mean velocity 21.4..22.5 mm/s that
//!    also varies during the run (the paper's lab runs, simulated).
//! 3. [`experiment3`]: two landmarks, no compass, unknowns `(x, y, l, m)`, two rows per step,
//!    the same six error groups.
//!
//! Every trial draws its noise from a seeded `ChaCha8Rng` (one stream per experiment and
//! group), so a run is reproducible from its seed. The Kalman filter starts at 0 with
//! covariance `diag(sigma0^2)` (in the scaled unknowns where a column is scaled) and a
//! measurement variance `R` tuned per group as the mean squared equation residual at the
//! true state over [`ExperimentOptions::tune_runs`] separately seeded runs (an ideally
//! tuned constant R); RTLS needs no initial estimate. Reported: the mean (and median)
//! distance of the estimated start from the true start after each measurement.

mod report;
mod scenarios;

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{invalid, RtlsError};
use multibot_core::stats::MeanCi;

use crate::kalman::KalmanFilter;
use crate::rtls::{Rtls, RtlsConfig};

pub use report::format_experiment;
pub use scenarios::{CameraRuns, OneLandmark, TwoLandmarks};

/// One error setting: uniform angle error in `[-angle_error_deg, angle_error_deg]` degrees
/// and normal time error of standard deviation `time_std` (time units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorGroup {
    /// Half-width of the uniform angle error, degrees.
    pub angle_error_deg: f64,
    /// Standard deviation of the normal error in the measurement times (time units).
    pub time_std: f64,
}

impl ErrorGroup {
    /// Short label, e.g. `2°/s=0.05`.
    pub fn label(&self) -> String {
        format!("{}°/s={}", self.angle_error_deg, self.time_std)
    }
}

/// The paper's six error groups (experiments 1 and 3).
pub const PAPER_GROUPS: [ErrorGroup; 6] = [
    ErrorGroup {
        angle_error_deg: 2.0,
        time_std: 0.0,
    },
    ErrorGroup {
        angle_error_deg: 2.0,
        time_std: 0.05,
    },
    ErrorGroup {
        angle_error_deg: 2.0,
        time_std: 0.1,
    },
    ErrorGroup {
        angle_error_deg: 4.0,
        time_std: 0.0,
    },
    ErrorGroup {
        angle_error_deg: 4.0,
        time_std: 0.05,
    },
    ErrorGroup {
        angle_error_deg: 4.0,
        time_std: 0.1,
    },
];

/// Options shared by the experiments.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExperimentOptions {
    /// Seeded trials per group. Default `1000`: the standard error of a mean deviation is
    /// then ~3% of its spread, so the tables are stable to about two digits (the paper
    /// used 10 and 19 trials).
    pub trials: usize,
    /// Seed of all random streams. Default `1`.
    pub seed: u64,
    /// Kalman filter initial standard deviation of each start coordinate (units of the
    /// experiment: 1/20 of a velocity step in 1 and 3, mm in 2). Default `1000.0`: a vague
    /// prior of the order of the landmark distance (647 in 1 and 3, 2-3 m in 2); the paper
    /// does not state its value.
    pub kf_initial_std: f64,
    /// Runs used to tune the Kalman filter's measurement variance `R`. Default `200`.
    pub tune_runs: usize,
    /// A filter has "converged" from the first measurement after which its mean deviation
    /// stays below this fraction of the mean true start distance. Default `0.1`.
    pub settle_fraction: f64,
    /// The RTLS configuration (default: the paper's zero tolerance 0).
    pub rtls: RtlsConfig,
}

impl Default for ExperimentOptions {
    fn default() -> Self {
        Self {
            trials: 1000,
            seed: 1,
            kf_initial_std: 1000.0,
            tune_runs: 200,
            settle_fraction: 0.1,
            rtls: RtlsConfig::default(),
        }
    }
}

impl ExperimentOptions {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<(), RtlsError> {
        if self.trials == 0 {
            return Err(invalid("trials", "must be at least 1"));
        }
        if !(self.kf_initial_std.is_finite() && self.kf_initial_std > 0.0) {
            return Err(invalid(
                "kf_initial_std",
                format!("must be finite and > 0, got {}", self.kf_initial_std),
            ));
        }
        if self.tune_runs == 0 {
            return Err(invalid("tune_runs", "must be at least 1"));
        }
        if !(self.settle_fraction > 0.0 && self.settle_fraction.is_finite()) {
            return Err(invalid(
                "settle_fraction",
                format!("must be finite and > 0, got {}", self.settle_fraction),
            ));
        }
        self.rtls.validate()
    }
}

/// Results of one error group.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupResult {
    /// Human-readable label of the group.
    pub label: String,
    /// The error setting.
    pub group: ErrorGroup,
    /// Mean deviation of the Kalman estimate after each measurement.
    pub kf_mean: Vec<f64>,
    /// Mean deviation of the RTLS estimate after each measurement.
    pub rtls_mean: Vec<f64>,
    /// Median deviation of the Kalman estimate after each measurement.
    pub kf_median: Vec<f64>,
    /// Median deviation of the RTLS estimate after each measurement.
    pub rtls_median: Vec<f64>,
    /// Measurements at which RTLS had no solution (counted as the origin estimate).
    pub rtls_failures: usize,
    /// The tuned Kalman measurement standard deviation `sqrt(R)`.
    pub kf_measurement_std: f64,
    /// KF's minus RTLS's deviation after the last measurement, paired per trial: mean and
    /// 95 % interval over the trials (positive: RTLS ends closer).
    pub final_kf_minus_rtls: MeanCi,
}

/// Results of one experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperimentResult {
    /// Title.
    pub name: String,
    /// Trials per group run here.
    pub trials: usize,
    /// Trials (or runs) in the paper.
    pub paper_trials: usize,
    /// What the paper reports for this experiment.
    pub paper_claim: String,
    /// Mean distance of the true start from the origin.
    pub mean_start_distance: f64,
    /// Deviation below which a filter counts as converged.
    pub settle_threshold: f64,
    /// One entry per error group.
    pub groups: Vec<GroupResult>,
}

/// How the two filters compare over the groups of one experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Comparison {
    /// Number of groups.
    pub groups: usize,
    /// Groups where RTLS converged (settled below the threshold) at an earlier measurement.
    pub rtls_faster: usize,
    /// Groups where RTLS's mean deviation after the last measurement is smaller.
    pub rtls_closer: usize,
    /// Groups where it is smaller and the paired 95 % interval excludes zero.
    pub rtls_significantly_closer: usize,
    /// Groups where KF's is smaller and the interval excludes zero.
    pub kf_significantly_closer: usize,
}

/// First measurement (1-based) from which every later mean deviation is at most
/// `threshold`; `None` if the last one is above it.
pub fn settle_index(mean: &[f64], threshold: f64) -> Option<usize> {
    let mut idx = None;
    for (k, &d) in mean.iter().enumerate().rev() {
        if d <= threshold {
            idx = Some(k + 1);
        } else {
            break;
        }
    }
    idx
}

impl ExperimentResult {
    /// Counts the groups where RTLS converged faster and ended closer.
    pub fn comparison(&self) -> Comparison {
        let mut c = Comparison {
            groups: self.groups.len(),
            rtls_faster: 0,
            rtls_closer: 0,
            rtls_significantly_closer: 0,
            kf_significantly_closer: 0,
        };
        for g in &self.groups {
            let kf = settle_index(&g.kf_mean, self.settle_threshold).unwrap_or(usize::MAX);
            let rtls = settle_index(&g.rtls_mean, self.settle_threshold).unwrap_or(usize::MAX);
            if rtls < kf {
                c.rtls_faster += 1;
            }
            if g.rtls_mean.last() < g.kf_mean.last() {
                c.rtls_closer += 1;
            }
            if g.final_kf_minus_rtls.excludes_zero() {
                if g.final_kf_minus_rtls.mean > 0.0 {
                    c.rtls_significantly_closer += 1;
                } else {
                    c.kf_significantly_closer += 1;
                }
            }
        }
        c
    }
}

/// One simulated run: the rows of each measurement step and the truth.
#[derive(Debug, Clone)]
pub struct Trial {
    /// Rows `(a, b)` of each step (one or two rows per step).
    pub steps: Vec<Vec<(Vec<f64>, f64)>>,
    /// True value of the unknowns.
    pub true_state: DVector<f64>,
    /// True start position (x, y).
    pub true_start: [f64; 2],
}

/// A simulated measurement scenario.
pub trait Scenario {
    /// Number of unknowns.
    fn unknowns(&self) -> usize;
    /// Simulates one run with the given errors.
    fn simulate(&self, group: &ErrorGroup, rng: &mut ChaCha8Rng) -> Trial;
    /// The start position (x, y) encoded by a value of the unknowns.
    fn start_of(&self, state: &DVector<f64>) -> [f64; 2];
    /// Per-unknown scale: the Kalman prior std of unknown i is `kf_initial_std / scale[i]`.
    fn unknown_scales(&self) -> Vec<f64>;
}

/// Runs `options.trials` seeded trials of `scenario` for one group.
pub fn run_group(
    scenario: &dyn Scenario,
    group: &ErrorGroup,
    label: String,
    options: &ExperimentOptions,
    stream: u64,
) -> Result<GroupResult, RtlsError> {
    options.validate()?;
    let n = scenario.unknowns();
    // Tune R on separately seeded runs.
    let mut tune_rng = ChaCha8Rng::seed_from_u64(options.seed);
    tune_rng.set_stream(stream + (1 << 32));
    let (mut sum, mut count) = (0.0, 0usize);
    for _ in 0..options.tune_runs {
        let trial = scenario.simulate(group, &mut tune_rng);
        for (a, b) in trial.steps.iter().flatten() {
            let r = a
                .iter()
                .zip(trial.true_state.iter())
                .map(|(u, v)| u * v)
                .sum::<f64>()
                - b;
            sum += r * r;
            count += 1;
        }
    }
    let r_var = (sum / count.max(1) as f64).max(1e-12);
    let p0 = DMatrix::from_diagonal(&DVector::from_iterator(
        n,
        scenario
            .unknown_scales()
            .iter()
            .map(|s| (options.kf_initial_std / s).powi(2)),
    ));
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    rng.set_stream(stream);
    let mut kf_dev: Vec<Vec<f64>> = Vec::new();
    let mut rtls_dev: Vec<Vec<f64>> = Vec::new();
    let mut failures = 0;
    let zeros = DVector::zeros(n);
    for _ in 0..options.trials {
        let trial = scenario.simulate(group, &mut rng);
        if kf_dev.is_empty() {
            kf_dev = vec![Vec::with_capacity(options.trials); trial.steps.len()];
            rtls_dev = kf_dev.clone();
        }
        let mut kf = KalmanFilter::new(zeros.clone(), p0.clone(), DMatrix::zeros(n, n), r_var)?;
        let mut rtls = Rtls::new(n, options.rtls)?;
        for (k, step) in trial.steps.iter().enumerate() {
            for (a, b) in step {
                kf.update(a, *b)?;
                rtls.push(a, *b)?;
            }
            let x_rtls = match rtls.solution() {
                Ok(s) => s.x,
                Err(_) => {
                    failures += 1;
                    zeros.clone()
                }
            };
            let dist = |state: &DVector<f64>| {
                let s = scenario.start_of(state);
                (s[0] - trial.true_start[0]).hypot(s[1] - trial.true_start[1])
            };
            kf_dev[k].push(dist(kf.state()));
            rtls_dev[k].push(dist(&x_rtls));
        }
    }
    let last = kf_dev.len().saturating_sub(1);
    let final_kf_minus_rtls = MeanCi::paired(
        kf_dev.get(last).map_or(&[][..], |v| &v[..]),
        rtls_dev.get(last).map_or(&[][..], |v| &v[..]),
    )
    .ok_or_else(|| invalid("trials", "a deviation was NaN"))?;
    Ok(GroupResult {
        final_kf_minus_rtls,
        label,
        group: *group,
        kf_mean: kf_dev.iter().map(|d| mean(d)).collect(),
        rtls_mean: rtls_dev.iter().map(|d| mean(d)).collect(),
        kf_median: kf_dev.iter_mut().map(|d| median(d)).collect(),
        rtls_median: rtls_dev.iter_mut().map(|d| median(d)).collect(),
        rtls_failures: failures,
        kf_measurement_std: r_var.sqrt(),
    })
}

/// Runs a scenario over a list of groups and packs the result.
fn run_experiment(
    id: u64,
    name: &str,
    paper_trials: usize,
    paper_claim: &str,
    scenario: &dyn Scenario,
    groups: &[(ErrorGroup, String)],
    options: &ExperimentOptions,
) -> Result<ExperimentResult, RtlsError> {
    options.validate()?;
    // Mean true start distance, from the same streams as the tuning runs.
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    rng.set_stream(id * 1000 + 999);
    let runs = 200;
    let mean_start_distance = (0..runs)
        .map(|_| {
            let t = scenario.simulate(&groups[0].0, &mut rng);
            t.true_start[0].hypot(t.true_start[1])
        })
        .sum::<f64>()
        / runs as f64;
    let results = groups
        .iter()
        .enumerate()
        .map(|(i, (g, label))| run_group(scenario, g, label.clone(), options, id * 1000 + i as u64))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(ExperimentResult {
        name: name.to_string(),
        trials: options.trials,
        paper_trials,
        paper_claim: paper_claim.to_string(),
        mean_start_distance,
        settle_threshold: options.settle_fraction * mean_start_distance,
        groups: results,
    })
}

fn paper_groups() -> Vec<(ErrorGroup, String)> {
    PAPER_GROUPS.iter().map(|g| (*g, g.label())).collect()
}

/// Experiment 1: one landmark, six error groups, 15 measurements.
pub fn experiment1(options: &ExperimentOptions) -> Result<ExperimentResult, RtlsError> {
    run_experiment(
        1,
        "Experiment 1: one landmark, start (-460, -455), v = 20, gamma_s = 100",
        10,
        "RTLS converged faster in 6/6 groups, closer after 15 measurements in 5/6",
        &OneLandmark::paper(),
        &paper_groups(),
        options,
    )
}

/// Experiment 2: camera at 90°, five images 12 s apart, unmodelled velocity 21.4..22.5 mm/s.
pub fn experiment2(options: &ExperimentOptions) -> Result<ExperimentResult, RtlsError> {
    let scenario = CameraRuns::paper();
    let group = scenario.error_group();
    run_experiment(
        2,
        "Experiment 2: camera at 90 deg, 5 images 12 s apart, true velocity 21.4..22.5 mm/s (nominal 20)",
        4,
        "4 lab runs: RTLS converged faster and to more accuracy than the Kalman filter",
        &scenario,
        &[(group, "lab-run model".to_string())],
        options,
    )
}

/// Experiment 3: two landmarks, unknowns (x, y, l, m), six error groups, 15 steps.
pub fn experiment3(options: &ExperimentOptions) -> Result<ExperimentResult, RtlsError> {
    let scenario = TwoLandmarks::paper();
    run_experiment(
        3,
        &format!(
            "Experiment 3: two landmarks (0, 0) and (l, m) = ({}, {}), unknowns (x, y, l, m)",
            scenario.landmark2[0], scenario.landmark2[1]
        ),
        19,
        "RTLS recovers quickly from its early jump; where it is worse than the KF, both are useless",
        &scenario,
        &paper_groups(),
        options,
    )
}

fn mean(d: &[f64]) -> f64 {
    d.iter().sum::<f64>() / d.len().max(1) as f64
}

fn median(d: &mut [f64]) -> f64 {
    if d.is_empty() {
        return f64::NAN;
    }
    d.sort_by(|a, b| a.total_cmp(b));
    let m = d.len() / 2;
    if d.len() % 2 == 1 {
        d[m]
    } else {
        0.5 * (d[m - 1] + d[m])
    }
}

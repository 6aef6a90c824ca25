//! Action utilities: nearest frontier, Shannon (SH, eq. 9) and the proposed Shannon-Renyi
//! utility (eq. 11) with sigma by A-, D- or E-optimality, from the full plan covariance or
//! per-node marginals.

use crate::entropy::{alpha_from_sigma, renyi_gain, shannon, Optimality};
use crate::grid::{CellThresholds, ProbabilityGrid};
use crate::predict::Prediction;
use crate::sensor::SensorModel;

/// Which covariance gives sigma.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum CovarianceMode {
    /// The joint covariance of all plan nodes: one alpha for the whole action.
    Full,
    /// Each node's marginal: each cell uses the alpha of the last node that saw it.
    PerNode,
}

/// The utility used to rank candidate actions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Utility {
    /// Yamauchi: the frontier with the shortest path (utility = minus the path length, m).
    NearestFrontier,
    /// SH: sum of the Shannon entropy of the cells seen along the plan (bits).
    Shannon,
    /// Proposed: sum of `H(m) - H_alpha(m)` over the cells seen, `alpha = 1 + 1/sigma`.
    Renyi {
        /// How sigma is taken from the covariance.
        criterion: Optimality,
        /// Which covariance.
        mode: CovarianceMode,
    },
}

impl Utility {
    /// A short label (`NF`, `SH`, `A-opt`, `D-opt`, `E-opt`; per-node modes get `/node`).
    pub fn label(&self) -> String {
        match self {
            Utility::NearestFrontier => "NF".into(),
            Utility::Shannon => "SH".into(),
            Utility::Renyi { criterion, mode } => {
                let c = match criterion {
                    Optimality::A => "A-opt",
                    Optimality::D => "D-opt",
                    Optimality::E => "E-opt",
                };
                match mode {
                    CovarianceMode::Full => c.to_string(),
                    CovarianceMode::PerNode => format!("{c}/node"),
                }
            }
        }
    }

    /// Whether it needs the predicted covariance.
    pub fn needs_prediction(&self) -> bool {
        matches!(self, Utility::Renyi { .. })
    }
}

/// What one action's evaluation gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// The utility (higher is better).
    pub utility: f64,
    /// The Shannon sum over the cells seen (bits), for every utility.
    pub shannon: f64,
    /// Cells seen along the plan.
    pub cells_seen: usize,
    /// sigma (full mode: of the joint; per-node mode: of the last node).
    pub sigma: Option<f64>,
    /// alpha from sigma.
    pub alpha: Option<f64>,
}

/// Scratch space reused between evaluations (one stamp per cell).
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    last_node: Vec<u32>,
    touched: Vec<usize>,
    /// Cells a teammate's target will reveal (Burgard et al.'s discounting): they add no
    /// information to our candidates. Empty: none.
    claimed: Vec<bool>,
}

impl Scratch {
    /// Marks the cells `sensor` sees all round (360 degrees) from each of `targets` on
    /// `grid` as claimed; an empty list clears the claims.
    pub fn claim(
        &mut self,
        grid: &ProbabilityGrid,
        thresholds: &CellThresholds,
        sensor: &SensorModel,
        targets: &[(f64, f64)],
    ) {
        self.claimed.clear();
        if targets.is_empty() {
            return;
        }
        self.claimed = vec![false; grid.width() * grid.height()];
        let all_round = SensorModel {
            fov: std::f64::consts::TAU,
            beams: sensor.beams.max(2) * 4 / 3,
            ..*sensor
        };
        for &(x, y) in targets {
            if !(x.is_finite() && y.is_finite()) {
                continue;
            }
            let claimed = &mut self.claimed;
            all_round.cast(grid, thresholds, (x, y, 0.0), |i| claimed[i] = true);
        }
    }

    /// Cells currently claimed.
    pub fn claimed_cells(&self) -> usize {
        self.claimed.iter().filter(|&&c| c).count()
    }
}

/// Evaluates one action: cells seen by `sensor` from each pose of `prediction` (the plan
/// nodes), scored by `utility`. `unknown_prior` replaces p = 0.5 in the Renyi term only
/// (see the crate README: with exactly 0.5, eq. 11 is zero for every alpha).
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    utility: &Utility,
    grid: &ProbabilityGrid,
    thresholds: &CellThresholds,
    sensor: &SensorModel,
    prediction: &Prediction,
    path_length: f64,
    unknown_prior: f64,
    scratch: &mut Scratch,
) -> Evaluation {
    let n = grid.width() * grid.height();
    if scratch.last_node.len() != n {
        scratch.last_node = vec![0; n];
        scratch.touched.clear();
    }
    if scratch.claimed.len() != n {
        // Claims made on a grid of another size do not apply.
        scratch.claimed.clear();
    }
    for (k, p) in prediction.poses.iter().enumerate() {
        let pose = (p.translation.x, p.translation.y, p.rotation.angle());
        let stamp = k as u32 + 1;
        let Scratch {
            last_node,
            touched,
            claimed,
        } = scratch;
        sensor.cast(grid, thresholds, pose, |i| {
            if claimed.get(i).copied().unwrap_or(false) {
                return;
            }
            if last_node[i] == 0 {
                touched.push(i);
            }
            last_node[i] = stamp;
        });
    }
    let probs = grid.probabilities();
    let renyi_p = |p: f64| {
        if (p - 0.5).abs() < 1e-9 {
            unknown_prior
        } else {
            p
        }
    };
    // Runs of equal p (unknown space) are common along rays: cache the last value.
    let mut sh = 0.0;
    let mut last = (f64::NAN, 0.0);
    for &i in &scratch.touched {
        let p = probs[i];
        if p != last.0 {
            last = (p, shannon(p));
        }
        sh += last.1;
    }
    let (utility_value, sigma, alpha) = match utility {
        Utility::NearestFrontier => (-path_length, None, None),
        Utility::Shannon => (sh, None, None),
        Utility::Renyi { criterion, mode } => match mode {
            CovarianceMode::Full => {
                let sigma = criterion.sigma(&prediction.joint).unwrap_or(f64::INFINITY);
                let alpha = alpha_from_sigma(sigma);
                let mut last = (f64::NAN, 0.0);
                let mut u = 0.0;
                for &i in &scratch.touched {
                    let p = probs[i];
                    if p != last.0 {
                        last = (p, renyi_gain(renyi_p(p), alpha));
                    }
                    u += last.1;
                }
                (u, Some(sigma), Some(alpha))
            }
            CovarianceMode::PerNode => {
                let alphas: Vec<f64> = prediction
                    .marginals
                    .iter()
                    .map(|m| {
                        let d = nalgebra::DMatrix::from_column_slice(3, 3, m.as_slice());
                        alpha_from_sigma(criterion.sigma(&d).unwrap_or(f64::INFINITY))
                    })
                    .collect();
                let mut last = (f64::NAN, usize::MAX, 0.0);
                let mut u = 0.0;
                for &i in &scratch.touched {
                    let (p, k) = (probs[i], scratch.last_node[i] as usize - 1);
                    if p != last.0 || k != last.1 {
                        last = (p, k, renyi_gain(renyi_p(p), alphas[k]));
                    }
                    u += last.2;
                }
                let a = alphas.last().copied();
                let s = a.map(|a| {
                    if a.is_infinite() {
                        0.0
                    } else {
                        1.0 / (a - 1.0)
                    }
                });
                (u, s, a)
            }
        },
    };
    let cells_seen = scratch.touched.len();
    for &i in &scratch.touched {
        scratch.last_node[i] = 0;
    }
    scratch.touched.clear();
    Evaluation {
        utility: utility_value,
        shannon: sh,
        cells_seen,
        sigma,
        alpha,
    }
}

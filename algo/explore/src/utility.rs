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

/// How the criterion's sigma enters `alpha = 1 + 1/sigma` (eq. 13).
///
/// The paper uses sigma as the criterion gives it. In our units (m^2 and rad^2) that sigma is
/// about 1e-3 to 1e-2, so alpha is 100 to 1000, where the Renyi gain of a cell barely moves
/// (0.129 to 0.122 bits for a never-seen cell): the two other modes measure what that
/// dependence on sigma is worth (the explore bench's `--ablations`).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SigmaMode {
    /// The paper's: the predicted sigma, unscaled.
    #[default]
    Predicted,
    /// Ablation: every plan gets this sigma, whatever its predicted covariance (the
    /// uncertainty mechanism off; alpha is one constant, everything else equal).
    Fixed(f64),
    /// Ours, not the paper's: sigma divided by this reference, so a plan as uncertain as the
    /// reference gets alpha = 2, twice as uncertain 1.5, half 3 (where the gain is
    /// sensitive to alpha).
    Normalised(f64),
}

impl SigmaMode {
    /// The sigma that gives alpha for a predicted `sigma`.
    pub fn apply(self, sigma: f64) -> f64 {
        match self {
            SigmaMode::Predicted => sigma,
            SigmaMode::Fixed(s) => s,
            SigmaMode::Normalised(r) => sigma / r,
        }
    }

    /// A fixed sigma or a reference must be finite and positive.
    pub fn validate(self) -> crate::error::Result<()> {
        match self {
            SigmaMode::Predicted => Ok(()),
            SigmaMode::Fixed(v) => Ok(crate::error::positive("sigma_mode.fixed", v)?),
            SigmaMode::Normalised(v) => Ok(crate::error::positive("sigma_mode.normalised", v)?),
        }
    }

    /// A short label: `predicted`, `fixed 1.2e-3`, `normalised by 1.2e-3`.
    pub fn label(self) -> String {
        match self {
            SigmaMode::Predicted => "predicted".into(),
            SigmaMode::Fixed(v) => format!("fixed {v:.2e}"),
            SigmaMode::Normalised(v) => format!("normalised by {v:.2e}"),
        }
    }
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

impl std::str::FromStr for Optimality {
    type Err = String;
    /// `a`, `d` or `e` (either case).
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "a" | "A" => Ok(Optimality::A),
            "d" | "D" => Ok(Optimality::D),
            "e" | "E" => Ok(Optimality::E),
            _ => Err(format!("'{s}' is not a criterion: must be a, d or e")),
        }
    }
}

impl std::fmt::Display for Optimality {
    /// The parameter name: `a`, `d` or `e`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Optimality::A => "a",
            Optimality::D => "d",
            Optimality::E => "e",
        })
    }
}

impl std::str::FromStr for CovarianceMode {
    type Err = String;
    /// `full` or `per_node`.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "full" => Ok(CovarianceMode::Full),
            "per_node" => Ok(CovarianceMode::PerNode),
            _ => Err(format!(
                "'{s}' is not a covariance mode: must be full or per_node"
            )),
        }
    }
}

impl std::fmt::Display for CovarianceMode {
    /// The parameter name: `full` or `per_node`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            CovarianceMode::Full => "full",
            CovarianceMode::PerNode => "per_node",
        })
    }
}

impl Utility {
    /// The utility names a configuration may give: `shannon_renyi` (the paper's proposed
    /// utility; `renyi` is accepted for it), `shannon` (SH) and `nearest` (nearest frontier).
    pub const NAMES: [&'static str; 3] = ["shannon_renyi", "shannon", "nearest"];

    /// The utility a name gives (one of [`Utility::NAMES`], or `renyi`), with the criterion
    /// and covariance mode that `shannon_renyi` uses.
    pub fn from_name(
        name: &str,
        criterion: Optimality,
        mode: CovarianceMode,
    ) -> Result<Utility, String> {
        match name {
            "shannon_renyi" | "renyi" => Ok(Utility::Renyi { criterion, mode }),
            "shannon" => Ok(Utility::Shannon),
            "nearest" => Ok(Utility::NearestFrontier),
            _ => Err(format!(
                "'{name}' is not a utility: must be {}",
                Utility::NAMES.join(", ")
            )),
        }
    }

    /// The configuration name of this utility ([`Utility::from_name`]'s inverse).
    pub fn name(&self) -> &'static str {
        match self {
            Utility::Renyi { .. } => "shannon_renyi",
            Utility::Shannon => "shannon",
            Utility::NearestFrontier => "nearest",
        }
    }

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
    /// The predicted sigma (full mode: of the joint; per-node mode: of the last node),
    /// before [`SigmaMode`].
    pub sigma: Option<f64>,
    /// alpha from sigma through [`SigmaMode`].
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
/// (see the crate README: with exactly 0.5, eq. 11 is zero for every alpha); `sigma_mode`
/// turns the predicted sigma into the one that gives alpha.
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    utility: &Utility,
    grid: &ProbabilityGrid,
    thresholds: &CellThresholds,
    sensor: &SensorModel,
    prediction: &Prediction,
    path_length: f64,
    unknown_prior: f64,
    sigma_mode: SigmaMode,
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
                let alpha = alpha_from_sigma(sigma_mode.apply(sigma));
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
                let sigmas: Vec<f64> = prediction
                    .marginals
                    .iter()
                    .map(|m| {
                        let d = nalgebra::DMatrix::from_column_slice(3, 3, m.as_slice());
                        criterion.sigma(&d).unwrap_or(f64::INFINITY)
                    })
                    .collect();
                let alphas: Vec<f64> = sigmas
                    .iter()
                    .map(|&s| alpha_from_sigma(sigma_mode.apply(s)))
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
                (u, sigmas.last().copied(), alphas.last().copied())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_once_and_round_trip() {
        for u in [
            Utility::Shannon,
            Utility::NearestFrontier,
            Utility::Renyi {
                criterion: Optimality::D,
                mode: CovarianceMode::PerNode,
            },
        ] {
            let (c, m) = match u {
                Utility::Renyi { criterion, mode } => (criterion, mode),
                _ => (Optimality::A, CovarianceMode::Full),
            };
            assert_eq!(Utility::from_name(u.name(), c, m), Ok(u));
        }
        for o in [Optimality::A, Optimality::D, Optimality::E] {
            assert_eq!(o.to_string().parse::<Optimality>(), Ok(o));
            assert_eq!(o.to_string().to_uppercase().parse::<Optimality>(), Ok(o));
        }
        for m in [CovarianceMode::Full, CovarianceMode::PerNode] {
            assert_eq!(m.to_string().parse::<CovarianceMode>(), Ok(m));
        }
        let renyi = Utility::from_name("renyi", Optimality::A, CovarianceMode::Full).unwrap();
        assert_eq!(renyi.name(), "shannon_renyi");
        let e = Utility::from_name("bogus", Optimality::A, CovarianceMode::Full).unwrap_err();
        assert!(e.contains("shannon_renyi, shannon, nearest"), "{e}");
        assert!("x".parse::<Optimality>().is_err() && "diag".parse::<CovarianceMode>().is_err());
    }

    /// One plan node at (2, 2) with covariance `s I` on a 4 m x 4 m grid of unknown cells
    /// with a band of seen free-ish cells (p = 0.3).
    fn evaluate_at(s: f64, mode: CovarianceMode, sigma_mode: SigmaMode) -> Evaluation {
        let (w, h, res) = (40, 40, 0.1);
        let p: Vec<f64> = (0..w * h)
            .map(|k| if (k / w) % 4 == 0 { 0.3 } else { 0.5 })
            .collect();
        let grid = ProbabilityGrid::new(w, h, res, (0.0, 0.0), p).unwrap();
        let prediction = Prediction {
            poses: vec![multibot_slam::se2::pose(2.0, 2.0, 0.0)],
            marginals: vec![nalgebra::Matrix3::identity() * s],
            joint: nalgebra::DMatrix::identity(3, 3) * s,
            closures: 0,
        };
        evaluate(
            &Utility::Renyi {
                criterion: Optimality::A,
                mode,
            },
            &grid,
            &CellThresholds::default(),
            &SensorModel::default(),
            &prediction,
            1.0,
            0.45,
            sigma_mode,
            &mut Scratch::default(),
        )
    }

    #[test]
    fn sigma_modes_predicted_fixed_and_normalised() {
        for mode in [CovarianceMode::Full, CovarianceMode::PerNode] {
            // Predicted (the paper's): alpha = 1 + 1/sigma, the gain falls as sigma grows.
            let (lo, hi) = (
                evaluate_at(1e-3, mode, SigmaMode::Predicted),
                evaluate_at(1e-2, mode, SigmaMode::Predicted),
            );
            assert!((lo.alpha.unwrap() - 1001.0).abs() < 1e-6, "{lo:?}");
            assert!((hi.alpha.unwrap() - 101.0).abs() < 1e-6, "{hi:?}");
            assert!(lo.utility > hi.utility && lo.cells_seen == hi.cells_seen);
            // ... but by little at these alphas (the issue the other modes measure).
            assert!(
                lo.utility < 1.1 * hi.utility,
                "{} {}",
                lo.utility,
                hi.utility
            );
            // Fixed: one alpha whatever the covariance; sigma still reports the prediction.
            let (a, b) = (
                evaluate_at(1e-3, mode, SigmaMode::Fixed(0.5)),
                evaluate_at(1e-2, mode, SigmaMode::Fixed(0.5)),
            );
            assert_eq!(a.alpha, Some(3.0));
            assert_eq!(a.utility, b.utility);
            assert!((a.sigma.unwrap() - 1e-3).abs() < 1e-15);
            assert!((b.sigma.unwrap() - 1e-2).abs() < 1e-15);
            // Normalised: alpha 2 at the reference, 3 at half, 1.5 at twice; the gain now
            // moves by far more than under Predicted.
            let n = |s| evaluate_at(s, mode, SigmaMode::Normalised(4e-3));
            assert!((n(4e-3).alpha.unwrap() - 2.0).abs() < 1e-12);
            assert!((n(2e-3).alpha.unwrap() - 3.0).abs() < 1e-12);
            assert!((n(8e-3).alpha.unwrap() - 1.5).abs() < 1e-12);
            assert!(n(2e-3).utility > 1.3 * n(8e-3).utility);
        }
    }

    #[test]
    fn a_bad_fixed_sigma_or_reference_is_named() {
        assert!(SigmaMode::Predicted.validate().is_ok());
        assert!(SigmaMode::Normalised(1e-3).validate().is_ok());
        for (m, name) in [
            (SigmaMode::Fixed(0.0), "sigma_mode.fixed"),
            (SigmaMode::Fixed(f64::NAN), "sigma_mode.fixed"),
            (SigmaMode::Normalised(-1.0), "sigma_mode.normalised"),
            (
                SigmaMode::Normalised(f64::INFINITY),
                "sigma_mode.normalised",
            ),
        ] {
            let e = m.validate().unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
            let pc = crate::PlannerConfig {
                sigma_mode: m,
                ..Default::default()
            };
            assert!(pc.validate().is_err());
        }
    }
}

//! Sparse nonlinear least squares on a [`PoseGraph`]: Levenberg-Marquardt (or plain
//! Gauss-Newton) on the normal equations `(H + lambda D) dx = -b`, `H = sum J^T W J`,
//! assembled as 3x3 blocks in a sparse upper triangle and solved by sparse Cholesky.
//!
//! Robust kernels act by iteratively reweighted least squares on edges marked robust
//! (loop closures by default); the cost minimised is `sum rho(chi2_e) + sum chi2_prior`
//! with `chi2_e = e^T Omega e`:
//! - Huber (delta on sqrt(chi2)): `rho = chi2` if `sqrt(chi2) <= delta`, else
//!   `2 delta sqrt(chi2) - delta^2`; weight `min(1, delta / sqrt(chi2))`.
//! - Dynamic covariance scaling (Agarwal et al. 2013): `s = min(1, 2 phi / (phi + chi2))`,
//!   `rho = s^2 chi2 + phi (s - 1)^2`, weight `s^2`. An edge far from agreeing with the rest
//!   gets `s -> 0` and stops pulling; DCS is the default (phi = 1).

use nalgebra::{Matrix3, Vector3};

use crate::error::{check, positive, Result, SlamError};
use crate::graph::PoseGraph;
use crate::se2::{relative_error, to_vector, wrap_angle};
use crate::sparse::Pattern;

/// Robust kernel for edges marked robust.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RobustKernel {
    /// Plain least squares.
    None,
    /// Huber with threshold `delta` on the Mahalanobis distance `sqrt(chi2)`.
    Huber {
        /// Threshold (unitless, in standard deviations).
        delta: f64,
    },
    /// Dynamic covariance scaling with parameter `phi` (on `chi2`).
    Dcs {
        /// Parameter (unitless, chi2 units).
        phi: f64,
    },
}

impl RobustKernel {
    /// `(rho(chi2), weight)`.
    pub fn apply(&self, chi2: f64) -> (f64, f64) {
        match *self {
            RobustKernel::None => (chi2, 1.0),
            RobustKernel::Huber { delta } => {
                let r = chi2.sqrt();
                if r <= delta {
                    (chi2, 1.0)
                } else {
                    (2.0 * delta * r - delta * delta, delta / r)
                }
            }
            RobustKernel::Dcs { phi } => {
                let s = (2.0 * phi / (phi + chi2)).min(1.0);
                (s * s * chi2 + phi * (s - 1.0).powi(2), s * s)
            }
        }
    }
}

/// Optimiser settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizerConfig {
    /// Iteration limit; 30 (a converged warm start stops after one or two).
    pub max_iterations: usize,
    /// Stop when the relative cost decrease of an iteration is below this; 1e-6.
    pub relative_tolerance: f64,
    /// Levenberg-Marquardt damping (true) or plain Gauss-Newton (false); true, which
    /// survives poor initial guesses (long odometry chains).
    pub levenberg_marquardt: bool,
    /// Initial damping (scales diag(H)); 1e-6: nearly Gauss-Newton when the start is good.
    pub initial_lambda: f64,
    /// Kernel for robust edges; DCS with phi = 1.
    pub kernel: RobustKernel,
    /// Powell's dogleg (a trust region between the Gauss-Newton and the steepest-descent
    /// steps) instead of Levenberg-Marquardt damping; false. `levenberg_marquardt` is then
    /// not used.
    pub dogleg: bool,
    /// Dogleg: the first trust radius (max-norm of the step over x, y in m and theta in
    /// rad); 1.
    pub initial_trust_radius: f64,
}

impl Default for OptimizerConfig {
    fn default() -> Self {
        OptimizerConfig {
            max_iterations: 30,
            relative_tolerance: 1e-6,
            levenberg_marquardt: true,
            initial_lambda: 1e-6,
            kernel: RobustKernel::Dcs { phi: 1.0 },
            dogleg: false,
            initial_trust_radius: 1.0,
        }
    }
}

impl OptimizerConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        check(self.max_iterations > 0, "max_iterations", || {
            "must be >= 1".into()
        })?;
        check(
            self.relative_tolerance.is_finite() && self.relative_tolerance >= 0.0,
            "relative_tolerance",
            || format!("must be >= 0, got {}", self.relative_tolerance),
        )?;
        positive("initial_lambda", self.initial_lambda)?;
        positive("initial_trust_radius", self.initial_trust_radius)?;
        match self.kernel {
            RobustKernel::None => Ok(()),
            RobustKernel::Huber { delta } => Ok(positive("kernel.delta", delta)?),
            RobustKernel::Dcs { phi } => Ok(positive("kernel.phi", phi)?),
        }
    }
}

/// What an optimisation did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizeReport {
    /// Iterations run (accepted or not).
    pub iterations: usize,
    /// Robust cost before.
    pub initial_cost: f64,
    /// Robust cost after.
    pub final_cost: f64,
    /// Whether the tolerance was reached (rather than the iteration limit).
    pub converged: bool,
    /// Why it stopped.
    pub stop: StopReason,
}

/// Why an optimisation stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// Every node is fixed (or the gauge node): nothing to solve.
    NothingToSolve,
    /// An accepted step decreased the cost by less than `relative_tolerance` of it.
    RelativeDecrease,
    /// An accepted step moved no variable by more than 1e-12.
    SmallStep,
    /// No step decreases the cost any more (LM damping above 1e12, or the dogleg's trust
    /// radius below 1e-12): at a minimum to working precision.
    NoDescent,
    /// `max_iterations` ran out first.
    IterationLimit,
}

impl StopReason {
    /// In words, for reports.
    pub fn describe(&self) -> &'static str {
        match self {
            StopReason::NothingToSolve => "nothing to solve",
            StopReason::RelativeDecrease => "converged (relative decrease below tolerance)",
            StopReason::SmallStep => "converged (step below 1e-12)",
            StopReason::NoDescent => "converged (no step decreases the cost)",
            StopReason::IterationLimit => "stopped at the iteration limit",
        }
    }
}

impl PoseGraph {
    /// The sparsity pattern for the current structure (cached).
    pub(crate) fn pattern(&mut self) -> Result<Pattern> {
        if let Some((v, p)) = &self.pattern {
            if *v == self.structure_version {
                return Ok(p.clone());
            }
        }
        let index = self.variables();
        let npose = self.first_point_slot(&index);
        let nvars = npose + self.points.len();
        let mut entries = Vec::with_capacity(6 * nvars + 9 * self.edges.len());
        for k in 0..nvars {
            for c in 0..3 {
                for r in 0..=c {
                    entries.push((3 * k + r, 3 * k + c));
                }
            }
        }
        for e in &self.edges {
            let (a, b) = (index[e.from], index[e.to]);
            if a == usize::MAX || b == usize::MAX {
                continue;
            }
            let (lo, hi) = (a.min(b), a.max(b));
            for c in 0..3 {
                for r in 0..3 {
                    entries.push((3 * lo + r, 3 * hi + c));
                }
            }
        }
        for pe in &self.point_edges {
            let a = index[pe.pose];
            if a == usize::MAX {
                continue;
            }
            let b = npose + pe.point;
            for c in 0..3 {
                for r in 0..3 {
                    entries.push((3 * a + r, 3 * b + c));
                }
            }
        }
        let p = Pattern::new(3 * nvars, &entries)?;
        self.pattern = Some((self.structure_version, p.clone()));
        Ok(p)
    }

    /// The robust cost at the current estimate with `kernel`, and each edge's weight.
    pub(crate) fn cost(&self, kernel: RobustKernel) -> (f64, Vec<f64>) {
        let mut total = 0.0;
        let mut weights = Vec::with_capacity(self.edges.len());
        for e in &self.edges {
            let (err, _, _) =
                relative_error(&self.poses[e.from], &self.poses[e.to], &e.measurement);
            let chi2 = err.dot(&(e.information * err));
            let (rho, w) = if e.robust {
                kernel.apply(chi2)
            } else {
                (chi2, 1.0)
            };
            total += rho;
            weights.push(w);
        }
        for pe in &self.point_edges {
            let (err, _, _) = point_error(&self.poses[pe.pose], &self.points[pe.point], pe);
            total += err.dot(&(pe.information * err));
        }
        for p in &self.priors {
            let err = prior_error(&self.poses[p.node], &p.mean);
            total += err.dot(&(p.information * err));
        }
        (total, weights)
    }

    /// Values of `H + lambda diag(H)` in pattern order, the gradient `b`, using the edge
    /// weights stored in `self.weights`.
    pub(crate) fn linearize(
        &self,
        index: &[usize],
        lambda: f64,
    ) -> Result<(Vec<f64>, Vec<f64>, usize)> {
        let npose = self.first_point_slot(index);
        let nvars = npose + self.points.len();
        let mut diag = vec![Matrix3::<f64>::zeros(); nvars];
        let mut b = vec![0.0; 3 * nvars];
        let mut off = Vec::with_capacity(9 * self.edges.len());
        for (k, e) in self.edges.iter().enumerate() {
            let (err, ja, jb) =
                relative_error(&self.poses[e.from], &self.poses[e.to], &e.measurement);
            let w = self.weights.get(k).copied().unwrap_or(1.0);
            let om = e.information * w;
            let (ia, ib) = (index[e.from], index[e.to]);
            if ia != usize::MAX {
                diag[ia] += ja.transpose() * om * ja;
                add3(&mut b, ia, &(ja.transpose() * om * err));
            }
            if ib != usize::MAX {
                diag[ib] += jb.transpose() * om * jb;
                add3(&mut b, ib, &(jb.transpose() * om * err));
            }
            if ia != usize::MAX && ib != usize::MAX {
                // Block (lo, hi) of the upper triangle.
                let h = if ia < ib {
                    ja.transpose() * om * jb
                } else {
                    jb.transpose() * om * ja
                };
                for c in 0..3 {
                    for r in 0..3 {
                        off.push(h[(r, c)]);
                    }
                }
            }
        }
        let mut off_points = Vec::with_capacity(9 * self.point_edges.len());
        for pe in &self.point_edges {
            let (err, jp, jl) = point_error(&self.poses[pe.pose], &self.points[pe.point], pe);
            let om = pe.information;
            let ia = index[pe.pose];
            let slot = npose + pe.point;
            if ia != usize::MAX {
                diag[ia] += jp.transpose() * om * jp;
                add3(&mut b, ia, &(jp.transpose() * om * err));
                let h = jp.transpose() * om * jl;
                for c in 0..3 {
                    for r in 0..3 {
                        off_points.push(h[(r, c)]);
                    }
                }
            }
            diag[slot] += jl.transpose() * om * jl;
            add3(&mut b, slot, &(jl.transpose() * om * err));
        }
        for d in diag.iter_mut().skip(npose) {
            d[(2, 2)] += 1.0; // a landmark slot's unused third entry
        }
        for p in &self.priors {
            let i = index[p.node];
            if i == usize::MAX {
                continue;
            }
            let err = prior_error(&self.poses[p.node], &p.mean);
            diag[i] += p.information;
            add3(&mut b, i, &(p.information * err));
        }
        let mut values = Vec::with_capacity(6 * nvars + off.len());
        for (k, d) in diag.iter().enumerate() {
            for c in 0..3 {
                for r in 0..=c {
                    let mut v = d[(r, c)];
                    if r == c {
                        if v <= 0.0 {
                            return Err(SlamError::Singular(if k >= npose {
                                format!("landmark {} is never observed", k - npose)
                            } else {
                                format!(
                                    "variable {} of node {} is unconstrained",
                                    c,
                                    index.iter().position(|&i| i == k).unwrap_or(0)
                                )
                            }));
                        }
                        v *= 1.0 + lambda;
                    }
                    values.push(v);
                }
            }
        }
        values.extend(off);
        values.extend(off_points);
        Ok((values, b, nvars))
    }

    /// Minimises the (robust) cost from the current estimate, in place.
    pub fn optimize(&mut self, config: &OptimizerConfig) -> Result<OptimizeReport> {
        config.validate()?;
        let index = self.variables();
        let (mut cost, w) = self.cost(config.kernel);
        let initial_cost = cost;
        self.weights = w;
        let mut lambda = if config.levenberg_marquardt {
            config.initial_lambda
        } else {
            0.0
        };
        let mut report = OptimizeReport {
            iterations: 0,
            initial_cost,
            final_cost: cost,
            converged: false,
            stop: StopReason::IterationLimit,
        };
        if index.iter().all(|&i| i == usize::MAX) && self.points.is_empty() {
            report.converged = true;
            report.stop = StopReason::NothingToSolve;
            return Ok(report);
        }
        let pattern = self.pattern()?;
        if config.dogleg {
            return self.dogleg(config, &index, &pattern, report);
        }
        while report.iterations < config.max_iterations {
            report.iterations += 1;
            let (values, mut b, _) = self.linearize(&index, lambda)?;
            let factor = pattern.factorize(&values)?;
            factor.solve(&mut b);
            let saved = self.poses.clone();
            let saved_points = self.points.clone();
            let step = self.apply_step(&index, &b, -1.0);
            let (new_cost, new_w) = self.cost(config.kernel);
            if !new_cost.is_finite() {
                return Err(SlamError::NotFinite {
                    what: "cost after a step".into(),
                });
            }
            if new_cost <= cost || !config.levenberg_marquardt {
                let decrease = cost - new_cost;
                cost = new_cost;
                self.weights = new_w;
                lambda = (lambda / 10.0).max(if config.levenberg_marquardt {
                    1e-12
                } else {
                    0.0
                });
                if let Some(stop) = converged(config, decrease, cost, step) {
                    report.converged = true;
                    report.stop = stop;
                    break;
                }
            } else {
                self.poses = saved;
                self.points = saved_points;
                lambda *= 10.0;
                if lambda > 1e12 {
                    report.converged = true; // no descent possible: at a minimum
                    report.stop = StopReason::NoDescent;
                    break;
                }
            }
        }
        report.final_cost = cost;
        self.estimate_version += 1;
        Ok(report)
    }

    /// Powell's dogleg on `F = cost / 2` (Madsen, Nielsen and Tingleff, "Methods for
    /// non-linear least squares problems", 2004, section 3.3): the Gauss-Newton step
    /// `h_gn = -H^-1 g` when it lies inside the trust radius; else the steepest-descent
    /// step to the Cauchy point `h_sd = -(g^T g / g^T H g) g`, cut at the radius when it
    /// reaches it; else the point of the segment from `h_sd` to `h_gn` on the radius.
    /// The gain ratio `rho` (actual over predicted decrease, `-(g^T h + h^T H h / 2)`)
    /// accepts the step (`rho > 0`) and resizes the radius: at least 3 |h| when
    /// `rho > 0.75`, halved when `rho < 0.25`.
    fn dogleg(
        &mut self,
        config: &OptimizerConfig,
        index: &[usize],
        pattern: &Pattern,
        mut report: OptimizeReport,
    ) -> Result<OptimizeReport> {
        let mut cost = report.initial_cost;
        let mut radius = config.initial_trust_radius;
        let max_norm = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        while report.iterations < config.max_iterations {
            report.iterations += 1;
            let (values, g, _) = self.linearize(index, 0.0)?;
            let factor = pattern.factorize(&values)?;
            let mut h_gn = g.clone();
            factor.solve(&mut h_gn);
            h_gn.iter_mut().for_each(|v| *v = -*v);
            let gg: f64 = g.iter().map(|v| v * v).sum();
            let ghg = self.quadratic_form(index, &g);
            let h = if max_norm(&h_gn) <= radius {
                h_gn
            } else {
                let alpha = if ghg > 0.0 { gg / ghg } else { 0.0 };
                let h_sd: Vec<f64> = g.iter().map(|v| -alpha * v).collect();
                let sd_norm = max_norm(&h_sd);
                if sd_norm >= radius || sd_norm == 0.0 {
                    let gmax = max_norm(&g).max(1e-300);
                    g.iter().map(|v| -radius / gmax * v).collect()
                } else {
                    // Largest beta in [0, 1] with |h_sd + beta (h_gn - h_sd)|_inf <= radius.
                    let mut beta = 1.0f64;
                    for (a, b) in h_sd.iter().zip(&h_gn) {
                        let d = b - a;
                        if d.abs() > 1e-300 {
                            let lim = if d > 0.0 {
                                (radius - a) / d
                            } else {
                                (-radius - a) / d
                            };
                            beta = beta.min(lim.max(0.0));
                        }
                    }
                    h_sd.iter()
                        .zip(&h_gn)
                        .map(|(a, b)| a + beta * (b - a))
                        .collect()
                }
            };
            let predicted = -(g.iter().zip(&h).map(|(a, b)| a * b).sum::<f64>()
                + 0.5 * self.quadratic_form(index, &h));
            let saved = self.poses.clone();
            let saved_points = self.points.clone();
            let step = self.apply_step(index, &h, 1.0);
            let (new_cost, new_w) = self.cost(config.kernel);
            if !new_cost.is_finite() {
                self.poses = saved;
                self.points = saved_points;
                return Err(SlamError::NotFinite {
                    what: "cost after a step".into(),
                });
            }
            let actual = 0.5 * (cost - new_cost);
            let rho = if predicted > 0.0 {
                actual / predicted
            } else {
                -1.0
            };
            if rho > 0.0 {
                let decrease = cost - new_cost;
                cost = new_cost;
                self.weights = new_w;
                if let Some(stop) = converged(config, decrease, cost, step) {
                    report.converged = true;
                    report.stop = stop;
                    break;
                }
            } else {
                self.poses = saved;
                self.points = saved_points;
            }
            if rho > 0.75 {
                radius = radius.max(3.0 * step);
            } else if rho < 0.25 {
                radius *= 0.5;
                if radius < 1e-12 {
                    report.converged = true;
                    report.stop = StopReason::NoDescent;
                    break;
                }
            }
        }
        report.final_cost = cost;
        self.estimate_version += 1;
        Ok(report)
    }

    /// Moves every variable by `scale` times its entries of `d` (nodes additively on
    /// (x, y, theta), the heading wrapped; landmarks on (x, y)); returns the largest move.
    fn apply_step(&mut self, index: &[usize], d: &[f64], scale: f64) -> f64 {
        let mut step = 0.0f64;
        for (node, &k) in index.iter().enumerate() {
            if k == usize::MAX {
                continue;
            }
            let dv = Vector3::new(d[3 * k], d[3 * k + 1], d[3 * k + 2]) * scale;
            step = step.max(dv.amax());
            let v = to_vector(&self.poses[node]) + dv;
            self.poses[node] = crate::se2::pose(v.x, v.y, wrap_angle(v.z));
        }
        let first = self.first_point_slot(index);
        for (p, xy) in self.points.iter_mut().enumerate() {
            let k = first + p;
            let dv = nalgebra::Vector2::new(d[3 * k], d[3 * k + 1]) * scale;
            step = step.max(dv.amax());
            *xy += dv;
        }
        step
    }

    /// `v^T H v` for the Gauss-Newton `H` (with the stored robust weights), from the edges'
    /// Jacobians: `sum w (J_a v_a + J_b v_b)^T Omega (J_a v_a + J_b v_b)` plus the priors.
    fn quadratic_form(&self, index: &[usize], v: &[f64]) -> f64 {
        let at = |k: usize| {
            if k == usize::MAX {
                Vector3::zeros()
            } else {
                Vector3::new(v[3 * k], v[3 * k + 1], v[3 * k + 2])
            }
        };
        let mut total = 0.0;
        for (k, e) in self.edges.iter().enumerate() {
            let (_, ja, jb) =
                relative_error(&self.poses[e.from], &self.poses[e.to], &e.measurement);
            let w = self.weights.get(k).copied().unwrap_or(1.0);
            let jv = ja * at(index[e.from]) + jb * at(index[e.to]);
            total += w * jv.dot(&(e.information * jv));
        }
        let npose = self.first_point_slot(index);
        for pe in &self.point_edges {
            let (_, jp, jl) = point_error(&self.poses[pe.pose], &self.points[pe.point], pe);
            let jv = jp * at(index[pe.pose]) + jl * at(npose + pe.point);
            total += jv.dot(&(pe.information * jv));
        }
        for p in &self.priors {
            let x = at(index[p.node]);
            total += x.dot(&(p.information * x));
        }
        total
    }

    /// The (x, y, theta) error of every edge at the current estimate (for diagnostics).
    pub fn edge_errors(&self) -> Vec<Vector3<f64>> {
        self.edges
            .iter()
            .map(|e| relative_error(&self.poses[e.from], &self.poses[e.to], &e.measurement).0)
            .collect()
    }

    /// The total cost `sum rho(chi2)` at the current estimate under `kernel`.
    pub fn total_cost(&self, kernel: RobustKernel) -> f64 {
        self.cost(kernel).0
    }
}

/// After an accepted step (the cost decreased by `decrease` to `cost`, no variable moved
/// more than `step`): why to stop, if the step says the optimisation has converged.
fn converged(config: &OptimizerConfig, decrease: f64, cost: f64, step: f64) -> Option<StopReason> {
    if step < 1e-12 {
        Some(StopReason::SmallStep)
    } else if decrease <= config.relative_tolerance * cost.max(1e-300) {
        Some(StopReason::RelativeDecrease)
    } else {
        None
    }
}

/// A landmark observation's error `R(theta)^T (l - t) - z` at node pose `(t, theta)` and
/// landmark `l`, with its Jacobians: 2 x 3 in the node's (x, y, theta) and 2 x 3 in the
/// landmark's slot (x, y, unused).
pub(crate) fn point_error(
    node: &crate::se2::Se2,
    l: &nalgebra::Vector2<f64>,
    pe: &crate::graph::PointEdge,
) -> (
    nalgebra::Vector2<f64>,
    nalgebra::Matrix2x3<f64>,
    nalgebra::Matrix2x3<f64>,
) {
    let v = to_vector(node);
    let (s, c) = v.z.sin_cos();
    let d = nalgebra::Vector2::new(l.x - v.x, l.y - v.y);
    let local = nalgebra::Vector2::new(c * d.x + s * d.y, -s * d.x + c * d.y);
    let err = local - pe.measurement;
    // d/dtheta of R^T d: (-s dx + c dy, -c dx - s dy).
    let jp = nalgebra::Matrix2x3::new(-c, -s, -s * d.x + c * d.y, s, -c, -c * d.x - s * d.y);
    let jl = nalgebra::Matrix2x3::new(c, s, 0.0, -s, c, 0.0);
    (err, jp, jl)
}

/// Error of a prior: (x, y) difference and wrapped heading difference, in map coordinates.
fn prior_error(x: &crate::se2::Se2, mean: &crate::se2::Se2) -> Vector3<f64> {
    let d = to_vector(x) - to_vector(mean);
    Vector3::new(d.x, d.y, wrap_angle(d.z))
}

fn add3(b: &mut [f64], k: usize, v: &Vector3<f64>) {
    b[3 * k] += v.x;
    b[3 * k + 1] += v.y;
    b[3 * k + 2] += v.z;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::PointEdge;

    #[test]
    fn landmark_jacobians_match_finite_differences() {
        let pe = PointEdge {
            pose: 0,
            point: 0,
            measurement: nalgebra::Vector2::new(0.7, -0.4),
            information: nalgebra::Matrix2::identity(),
        };
        let node = crate::se2::pose(1.2, -0.5, 2.9);
        let l = nalgebra::Vector2::new(-0.3, 2.2);
        let (e0, jp, jl) = point_error(&node, &l, &pe);
        let h = 1e-7;
        for c in 0..3 {
            let mut v = to_vector(&node);
            v[c] += h;
            let (e, _, _) = point_error(&crate::se2::pose(v.x, v.y, v.z), &l, &pe);
            let fd = (e - e0) / h;
            for r in 0..2 {
                assert!((fd[r] - jp[(r, c)]).abs() < 1e-6, "pose ({r}, {c})");
            }
        }
        for c in 0..2 {
            let mut m = l;
            m[c] += h;
            let (e, _, _) = point_error(&node, &m, &pe);
            let fd = (e - e0) / h;
            for r in 0..2 {
                assert!((fd[r] - jl[(r, c)]).abs() < 1e-6, "point ({r}, {c})");
            }
        }
        assert_eq!(jl.column(2).norm(), 0.0);
    }
}

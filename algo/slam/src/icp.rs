//! Point-to-line ICP (Censi's PLICP cost, Gauss-Newton steps) between a scan and a
//! reference cloud (a previous scan or a local submap), with an optional Gaussian prior on
//! the pose (wheel odometry), Huber-weighted residuals and a shrinking correspondence gate.
//!
//! Nearest neighbours come from a uniform bucket grid over the reference (cells of
//! `grid_cell` metres, searched in rings until the ring is farther than the best match);
//! reference normals from the principal axis of the points within `normal_radius`.
//!
//! The covariance is `sigma^2 (J^T J)^-1 * covariance_inflation` with `J` the residual
//! Jacobian of the inliers and `sigma^2` their residual variance (floored): walls give
//! information only across themselves, so in a corridor the along-corridor variance is
//! huge and [`MatchResult::degeneracy`] is near 0. The inflation accounts for the
//! correlated (not independent) errors of neighbouring beams.

use nalgebra::{Matrix2, Matrix3, Point2, SymmetricEigen, Vector2, Vector3};

use crate::error::{check, positive, Result, SlamError};
use crate::se2::{pose, to_vector, wrap_angle, Se2};

/// ICP settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpConfig {
    /// Gauss-Newton iteration limit; 40.
    pub max_iterations: usize,
    /// Initial correspondence gate (m); 0.5: covers the odometry error over a node spacing
    /// and the drift before a loop closure.
    pub max_correspondence: f64,
    /// Final correspondence gate (m); 0.1 (10 sigma of the 1 cm laser noise plus sampling).
    pub min_correspondence: f64,
    /// Huber threshold on point-to-line residuals (m); 0.03.
    pub huber: f64,
    /// Radius for reference normals (m); 0.15.
    pub normal_radius: f64,
    /// Bucket-grid cell (m); 0.1.
    pub grid_cell: f64,
    /// Residual below which a point counts as an inlier (m); 0.05.
    pub inlier_distance: f64,
    /// Floor of the residual standard deviation (m); 0.01 (the laser noise).
    pub sigma_floor: f64,
    /// Covariance inflation for correlated beam errors; 25.
    pub covariance_inflation: f64,
    /// Fewest matched points for a result; 30.
    pub min_points: usize,
    /// Stop when the step is below this (m or rad); 1e-6.
    pub step_tolerance: f64,
}

impl Default for IcpConfig {
    fn default() -> Self {
        IcpConfig {
            max_iterations: 40,
            max_correspondence: 0.5,
            min_correspondence: 0.1,
            huber: 0.03,
            normal_radius: 0.15,
            grid_cell: 0.1,
            inlier_distance: 0.05,
            sigma_floor: 0.01,
            covariance_inflation: 25.0,
            min_points: 30,
            step_tolerance: 1e-6,
        }
    }
}

impl IcpConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        check(self.max_iterations > 0, "max_iterations", || {
            "must be >= 1".into()
        })?;
        positive("max_correspondence", self.max_correspondence)?;
        positive("min_correspondence", self.min_correspondence)?;
        check(
            self.min_correspondence <= self.max_correspondence,
            "min_correspondence",
            || "must be <= max_correspondence".into(),
        )?;
        positive("huber", self.huber)?;
        positive("normal_radius", self.normal_radius)?;
        positive("grid_cell", self.grid_cell)?;
        positive("inlier_distance", self.inlier_distance)?;
        positive("sigma_floor", self.sigma_floor)?;
        positive("covariance_inflation", self.covariance_inflation)?;
        check(self.min_points >= 3, "min_points", || "must be >= 3".into())?;
        positive("step_tolerance", self.step_tolerance)?;
        Ok(())
    }
}

/// A reference cloud with normals and a neighbour grid.
#[derive(Debug, Clone)]
pub struct Reference {
    points: Vec<Point2<f64>>,
    normals: Vec<Vector2<f64>>,
    origin: Point2<f64>,
    cell: f64,
    width: usize,
    height: usize,
    /// CSR buckets: points of cell c are `order[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    order: Vec<u32>,
}

impl Reference {
    /// Builds a reference from points (their frame is the reference frame). Points without
    /// a line-like neighbourhood are dropped.
    pub fn new(points: &[Point2<f64>], config: &IcpConfig) -> Result<Reference> {
        config.validate()?;
        let raw = Self::bucket(points.to_vec(), Vec::new(), config.grid_cell)?;
        let mut kept = Vec::new();
        let mut normals = Vec::new();
        let r2 = config.normal_radius.powi(2);
        let mut nb = Vec::new();
        for p in points {
            nb.clear();
            raw.for_each_near(p, config.normal_radius, |q| {
                if (q - p).norm_squared() <= r2 {
                    nb.push(q);
                }
            });
            if nb.len() < 3 {
                continue;
            }
            let mean = nb.iter().fold(Vector2::zeros(), |a, q| a + q.coords) / nb.len() as f64;
            let cov = nb.iter().fold(Matrix2::zeros(), |a, q| {
                let d = q.coords - mean;
                a + d * d.transpose()
            });
            let eig = SymmetricEigen::new(cov);
            let (small, large) = if eig.eigenvalues[0] < eig.eigenvalues[1] {
                (0, 1)
            } else {
                (1, 0)
            };
            // Line-like: the cross spread is small against the along spread.
            if eig.eigenvalues[small] > 0.1 * eig.eigenvalues[large] {
                continue;
            }
            kept.push(*p);
            normals.push(eig.eigenvectors.column(small).into_owned());
        }
        Self::bucket(kept, normals, config.grid_cell)
    }

    fn bucket(
        points: Vec<Point2<f64>>,
        normals: Vec<Vector2<f64>>,
        cell: f64,
    ) -> Result<Reference> {
        if points.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
            return Err(SlamError::NotFinite {
                what: "reference point".into(),
            });
        }
        let (mut lo, mut hi) = (Point2::new(0.0, 0.0), Point2::new(0.0, 0.0));
        if let Some(f) = points.first() {
            lo = *f;
            hi = *f;
        }
        for p in &points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let width = ((hi.x - lo.x) / cell).floor() as usize + 1;
        let height = ((hi.y - lo.y) / cell).floor() as usize + 1;
        if width.saturating_mul(height) > 50_000_000 {
            return Err(SlamError::BadScan(
                "reference cloud spans too large an area".into(),
            ));
        }
        let idx = |p: &Point2<f64>| {
            let ix = ((p.x - lo.x) / cell).floor() as usize;
            let iy = ((p.y - lo.y) / cell).floor() as usize;
            iy.min(height - 1) * width + ix.min(width - 1)
        };
        let mut count = vec![0u32; width * height + 1];
        for p in &points {
            count[idx(p) + 1] += 1;
        }
        for c in 1..count.len() {
            count[c] += count[c - 1];
        }
        let mut fill = count.clone();
        let mut order = vec![0u32; points.len()];
        for (k, p) in points.iter().enumerate() {
            let c = idx(p);
            order[fill[c] as usize] = k as u32;
            fill[c] += 1;
        }
        Ok(Reference {
            points,
            normals,
            origin: lo,
            cell,
            width,
            height,
            start: count,
            order,
        })
    }

    /// Number of usable reference points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are no usable points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    fn for_each_near(&self, p: &Point2<f64>, radius: f64, mut f: impl FnMut(Point2<f64>)) {
        let span = (radius / self.cell).ceil() as i64;
        let cx = ((p.x - self.origin.x) / self.cell).floor() as i64;
        let cy = ((p.y - self.origin.y) / self.cell).floor() as i64;
        for iy in (cy - span).max(0)..=(cy + span).min(self.height as i64 - 1) {
            for ix in (cx - span).max(0)..=(cx + span).min(self.width as i64 - 1) {
                let c = iy as usize * self.width + ix as usize;
                for &k in &self.order[self.start[c] as usize..self.start[c + 1] as usize] {
                    f(self.points[k as usize]);
                }
            }
        }
    }

    /// The nearest reference point within `radius`: (index, squared distance).
    pub fn nearest(&self, p: &Point2<f64>, radius: f64) -> Option<(usize, f64)> {
        let cx = ((p.x - self.origin.x) / self.cell).floor() as i64;
        let cy = ((p.y - self.origin.y) / self.cell).floor() as i64;
        let span = (radius / self.cell).ceil() as i64;
        let mut best: Option<(usize, f64)> = None;
        let mut best_d2 = radius * radius;
        for ring in 0..=span {
            // Cells of this ring are at least (ring - 1) cells away.
            let near = ((ring - 1).max(0) as f64 * self.cell).powi(2);
            if near > best_d2 {
                break;
            }
            for iy in (cy - ring)..=(cy + ring) {
                if iy < 0 || iy >= self.height as i64 {
                    continue;
                }
                let edge_row = iy == cy - ring || iy == cy + ring;
                let mut ix = cx - ring;
                while ix <= cx + ring {
                    if ix >= 0 && ix < self.width as i64 {
                        let c = iy as usize * self.width + ix as usize;
                        for &k in &self.order[self.start[c] as usize..self.start[c + 1] as usize] {
                            let d2 = (self.points[k as usize] - p).norm_squared();
                            if d2 <= best_d2 {
                                best_d2 = d2;
                                best = Some((k as usize, d2));
                            }
                        }
                    }
                    ix += if edge_row || ring == 0 { 1 } else { 2 * ring };
                }
            }
        }
        best
    }
}

/// The outcome of a match.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchResult {
    /// The scan's pose in the reference frame (`reference_from_scan`).
    pub reference_from_scan: Se2,
    /// Covariance of the match alone (without the prior), (x, y, theta) in the reference frame.
    pub covariance: Matrix3<f64>,
    /// Information of the match alone (inverse of `covariance`, possibly near singular).
    pub information: Matrix3<f64>,
    /// Share of scan points with a correspondence within `inlier_distance`.
    pub inlier_ratio: f64,
    /// RMS point-to-line residual of the inliers (m).
    pub rms: f64,
    /// Smallest over largest eigenvalue of the translation information (0 = a corridor).
    pub degeneracy: f64,
    /// Smallest eigenvalue of the translation information (1/m^2).
    pub min_translation_information: f64,
    /// Iterations run.
    pub iterations: usize,
}

/// Aligns `scan` (points in the scan frame) to `reference`, starting at `initial`
/// (`reference_from_scan`); `prior` = (mean, information) of the pose, e.g. wheel odometry.
pub fn match_scan(
    reference: &Reference,
    scan: &[Point2<f64>],
    initial: &Se2,
    prior: Option<(&Se2, &Matrix3<f64>)>,
    config: &IcpConfig,
) -> Result<MatchResult> {
    config.validate()?;
    if scan.len() < config.min_points || reference.len() < config.min_points {
        return Err(SlamError::BadScan(format!(
            "too few points to match ({} scan, {} reference, need {})",
            scan.len(),
            reference.len(),
            config.min_points
        )));
    }
    let mut x = to_vector(initial);
    let mut gate = config.max_correspondence;
    let mut iterations = 0;
    let mut settled = 0;
    for it in 0..config.max_iterations {
        iterations = it + 1;
        let (h, g, n, _, _) = accumulate(reference, scan, &x, gate, config, true);
        if n < config.min_points {
            return Err(SlamError::BadScan(format!(
                "only {n} correspondences within {gate} m"
            )));
        }
        // Residual weights 1 / (sigma^2 inflation), commensurate with the prior's information.
        let scale = 1.0 / (config.sigma_floor.powi(2) * config.covariance_inflation);
        let (mut h, mut g) = (h * scale, g * scale);
        if let Some((mean, info)) = prior {
            let m = to_vector(mean);
            let d = Vector3::new(x.x - m.x, x.y - m.y, wrap_angle(x.z - m.z));
            h += info;
            g += info * d;
        }
        // Levenberg damping guards the degenerate direction of a corridor.
        let damped = h + Matrix3::from_diagonal(&h.diagonal()) * 1e-6 + Matrix3::identity() * 1e-9;
        let dx = damped
            .cholesky()
            .map(|c| -c.solve(&g))
            .unwrap_or_else(Vector3::zeros);
        x += dx;
        x.z = wrap_angle(x.z);
        let small = dx.xy().norm() < config.step_tolerance && dx.z.abs() < config.step_tolerance;
        if small && gate <= config.min_correspondence {
            settled += 1;
            if settled >= 2 {
                break;
            }
        }
        gate = (gate * 0.7).max(config.min_correspondence);
    }
    let (h, _, _, inliers, sum_r2) =
        accumulate(reference, scan, &x, config.inlier_distance, config, false);
    let inlier_ratio = inliers as f64 / scan.len() as f64;
    let rms = if inliers > 0 {
        (sum_r2 / inliers as f64).sqrt()
    } else {
        f64::INFINITY
    };
    let dof = (inliers as f64 - 3.0).max(1.0);
    let sigma2 = (sum_r2 / dof).max(config.sigma_floor.powi(2));
    let information = h / (sigma2 * config.covariance_inflation);
    let regular = information + Matrix3::identity() * 1e-9;
    let covariance = regular
        .try_inverse()
        .unwrap_or_else(|| Matrix3::identity() * 1e9);
    let t = SymmetricEigen::new(information.fixed_view::<2, 2>(0, 0).into_owned());
    let (lmin, lmax) = (t.eigenvalues.min(), t.eigenvalues.max());
    Ok(MatchResult {
        reference_from_scan: pose(x.x, x.y, x.z),
        covariance,
        information,
        inlier_ratio,
        rms,
        degeneracy: if lmax > 0.0 { lmin / lmax } else { 0.0 },
        min_translation_information: lmin,
        iterations,
    })
}

/// `(J^T W J, J^T W r, matched, inliers (|r| < inlier_distance), sum r^2 of inliers)`.
fn accumulate(
    reference: &Reference,
    scan: &[Point2<f64>],
    x: &Vector3<f64>,
    gate: f64,
    config: &IcpConfig,
    robust: bool,
) -> (Matrix3<f64>, Vector3<f64>, usize, usize, f64) {
    let (s, c) = x.z.sin_cos();
    let mut h = Matrix3::zeros();
    let mut g = Vector3::zeros();
    let (mut n, mut inliers, mut sum_r2) = (0, 0, 0.0);
    for p in scan {
        let q = Point2::new(c * p.x - s * p.y + x.x, s * p.x + c * p.y + x.y);
        let Some((k, _)) = reference.nearest(&q, gate) else {
            continue;
        };
        let nrm = reference.normals[k];
        let r = nrm.dot(&(q - reference.points[k]));
        let dq = Vector2::new(-s * p.x - c * p.y, c * p.x - s * p.y);
        let j = Vector3::new(nrm.x, nrm.y, nrm.dot(&dq));
        let w = if robust && r.abs() > config.huber {
            config.huber / r.abs()
        } else {
            1.0
        };
        n += 1;
        if !robust {
            if r.abs() >= config.inlier_distance {
                continue;
            }
            inliers += 1;
            sum_r2 += r * r;
        }
        h += j * j.transpose() * w;
        g += j * (w * r);
    }
    (h, g, n, inliers, sum_r2)
}

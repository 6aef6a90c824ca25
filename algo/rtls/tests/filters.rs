//! Kalman filter and RLS against independent textbook / batch formulations, and bad input.

mod common;

use common::*;
use multibot_rtls::{batch_least_squares, KalmanConfig, KalmanFilter, Rls, RtlsError};
use nalgebra::{DMatrix, DVector};

/// A direct textbook Kalman filter: `P^- = P + Q`, `K = P^- a (a^T P^- a + R)^{-1}`,
/// `x = x + K (b - a^T x)`, `P = (I - K a^T) P^-`, written with explicit matrices.
struct Textbook {
    x: DMatrix<f64>,
    p: DMatrix<f64>,
    q: DMatrix<f64>,
    r: f64,
}

impl Textbook {
    fn step(&mut self, a: &[f64], b: f64) {
        let n = self.x.nrows();
        let h = DMatrix::from_row_slice(1, n, a); // measurement matrix (1 x n)
        let p_minus = &self.p + &self.q;
        let s = &h * &p_minus * h.transpose() + DMatrix::from_element(1, 1, self.r);
        let k = &p_minus * h.transpose() * s.try_inverse().unwrap();
        let innovation = DMatrix::from_element(1, 1, b) - &h * &self.x;
        self.x = &self.x + &k * innovation;
        self.p = (DMatrix::identity(n, n) - &k * &h) * p_minus;
    }
}

#[test]
fn kalman_matches_a_textbook_implementation() {
    let mut rng = rng(20);
    let n = 3;
    let x0 = DVector::from_vec(vec![0.5, -1.0, 2.0]);
    let a0 = DMatrix::from_fn(n, n, |_, _| gauss(&mut rng));
    let p0 = &a0 * a0.transpose() + DMatrix::identity(n, n) * 0.5;
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![0.01, 0.0, 0.02]));
    let r = 0.3;
    let mut kf = KalmanFilter::new(x0.clone(), p0.clone(), q.clone(), r).unwrap();
    let mut tb = Textbook {
        x: DMatrix::from_column_slice(n, 1, x0.as_slice()),
        p: p0,
        q,
        r,
    };
    let truth = DVector::from_vec(vec![1.0, 2.0, -1.0]);
    for i in 0..200 {
        let a: Vec<f64> = (0..n).map(|_| gauss(&mut rng)).collect();
        let b = a.iter().zip(truth.iter()).map(|(u, v)| u * v).sum::<f64>() + 0.5 * gauss(&mut rng);
        kf.step(&a, b).unwrap();
        tb.step(&a, b);
        let dx = (kf.state() - tb.x.column(0)).norm() / tb.x.norm();
        let dp = (kf.covariance() - &tb.p).norm() / tb.p.norm();
        assert!(dx <= 1e-12 && dp <= 1e-12, "step {i}: dx {dx:e} dp {dp:e}");
    }
    // A static filter (Q = 0) on the same kind of data converges to the truth.
    let mut kf = KalmanFilter::from_config(n, None, &KalmanConfig::default()).unwrap();
    for _ in 0..400 {
        let a: Vec<f64> = (0..n).map(|_| gauss(&mut rng)).collect();
        let b = a.iter().zip(truth.iter()).map(|(u, v)| u * v).sum::<f64>() + 0.5 * gauss(&mut rng);
        kf.step(&a, b).unwrap();
    }
    assert!((kf.state() - &truth).norm() < 0.15, "{}", kf.state());
}

#[test]
fn kalman_bad_input_changes_nothing() {
    let mut kf = KalmanFilter::from_config(2, None, &KalmanConfig::default()).unwrap();
    kf.step(&[1.0, 2.0], 3.0).unwrap();
    let (x, p) = (kf.state().clone(), kf.covariance().clone());
    assert!(matches!(
        kf.update(&[1.0, f64::NAN], 1.0),
        Err(RtlsError::NonFinite { .. })
    ));
    assert!(matches!(
        kf.step(&[1.0, 1.0], f64::NAN),
        Err(RtlsError::NonFinite { .. })
    ));
    assert!(matches!(
        kf.update(&[1.0], 1.0),
        Err(RtlsError::WrongLength {
            expected: 2,
            got: 1
        })
    ));
    assert_eq!(kf.state(), &x);
    assert_eq!(kf.covariance(), &p);
    let bad = KalmanConfig {
        measurement_std: 0.0,
        ..KalmanConfig::default()
    };
    assert!(matches!(
        bad.validate(),
        Err(RtlsError::InvalidParameter {
            name: "measurement_std",
            ..
        })
    ));
    let not_psd = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
    assert!(matches!(
        KalmanFilter::new(DVector::zeros(2), not_psd, DMatrix::zeros(2, 2), 1.0),
        Err(RtlsError::NotPositiveDefinite { name: "p0" })
    ));
    assert!(matches!(
        KalmanFilter::new(
            DVector::zeros(2),
            DMatrix::identity(3, 3),
            DMatrix::zeros(2, 2),
            1.0
        ),
        Err(RtlsError::WrongShape { name: "p0", .. })
    ));
}

/// RLS without a prior equals batch least squares after every row (beta = 1), and weighted
/// batch least squares with forgetting.
#[test]
fn rls_equals_batch_least_squares() {
    let mut rng = rng(21);
    let x = DVector::from_vec(vec![1.0, -2.0, 0.5]);
    let data = eiv_data(&mut rng, 120, &x, 0.1);
    for beta in [1.0_f64, 0.95] {
        let mut rls = Rls::new(3, beta).unwrap();
        for i in 0..data.nrows() {
            let r = row(&data, i);
            rls.update(&r[..3], r[3]).unwrap();
            let n = i + 1;
            if n < 3 {
                assert!(rls.solution().is_none());
                continue;
            }
            let weights: Vec<f64> = (0..n).map(|k| beta.powi(2 * (n - 1 - k) as i32)).collect();
            let want = batch_least_squares(&data.rows(0, n).into_owned(), Some(&weights)).unwrap();
            let got = rls.solution().expect("determined after 3 generic rows");
            assert!(
                rel(got, &want) <= 1e-9,
                "beta {beta} row {i}: {got} vs {want}"
            );
        }
    }
    let mut rls = Rls::new(2, 1.0).unwrap();
    rls.update(&[1.0, 1.0], 2.0).unwrap();
    assert!(matches!(
        rls.update(&[f64::NAN, 1.0], 2.0),
        Err(RtlsError::NonFinite { .. })
    ));
    assert!(matches!(
        rls.update(&[1.0, 1.0, 1.0], 2.0),
        Err(RtlsError::WrongLength { .. })
    ));
    assert_eq!(rls.rows(), 1);
    assert!(matches!(
        Rls::new(2, 1.5),
        Err(RtlsError::InvalidParameter { name: "beta", .. })
    ));
    let with_prior =
        Rls::with_prior(DVector::zeros(2), DMatrix::identity(2, 2) * 1e6, 1.0).unwrap();
    assert!(with_prior.solution().is_some());
}

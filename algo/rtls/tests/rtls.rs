//! Recursive TLS against the batch SVD oracle, the minimum-norm and gap-tolerance cases,
//! the covariance estimate, and bad input.

mod common;

use common::*;
use multibot_rtls::{batch_tls, batch_tls_with, sorted_svd, Rtls, RtlsConfig, RtlsError};
use nalgebra::{DMatrix, DVector};

/// Noise-free rows `b = a^T x` give `x` to 1e-9 relative after every update from the p-1-th
/// row on, with the paper's zero tolerance (0) and with a small positive one.
#[test]
fn noise_free_data_gives_the_exact_answer() {
    for (x, scale) in [
        (vec![1.5, -2.0, 0.25], 1.0),
        (vec![-4.6, -455.0], 100.0),
        (vec![3.0, 1.0, -1.0, 2.0, 0.5], 1.0),
    ] {
        let x = DVector::from_vec(x);
        let m = x.len();
        for tol in [0.0, 1e-8] {
            let config = RtlsConfig {
                zero_tolerance: tol,
                ..RtlsConfig::default()
            };
            let mut rtls = Rtls::new(m, config).unwrap();
            let mut rng = rng(10);
            for i in 0..40 {
                // With a scale, the first column is the constant `scale` (as in experiment 1).
                let a: Vec<f64> = (0..m)
                    .map(|j| {
                        if j == 0 && scale != 1.0 {
                            scale
                        } else {
                            gauss(&mut rng)
                        }
                    })
                    .collect();
                let b: f64 = a.iter().zip(x.iter()).map(|(p, q)| p * q).sum();
                rtls.push(&a, b).unwrap();
                if i + 1 >= m {
                    let got = rtls.solution().unwrap().x;
                    assert!(rel(&got, &x) <= 1e-9, "tol {tol}, row {i}: {got} vs {x}");
                }
            }
        }
    }
}

/// Noisy data, `beta = 1`: the RTLS solution stays close to the batch TLS solution after
/// every update. Stewart's ULV is approximate: the angle between its noise vector and the
/// SVD's is bounded (to first order) by `||E|| ||F|| / (sigma_min(C)^2 - ||F||^2)`, and the
/// solution error by that angle times `(1 + ||x||) sqrt(1 + ||x||^2)` (from `x = -v_top /
/// v_bot`). The test checks `||x_rtls - x_tls|| <= 2 bound + 1e-9 ||x||` (the computed
/// bound, from the ULV's own E, F, C, at every update; the slack covers round-off and the
/// first-order approximation) and, as plain numbers, relative differences below 1e-9 for
/// small noise (singular value ratio sigma_p / sigma_{p-1} <= 0.07) and 1e-3 for large noise
/// (ratio up to 0.33; 1e-4 once 50 rows are in).
#[test]
fn noisy_rtls_stays_close_to_batch_tls_after_every_update() {
    let x = DVector::from_vec(vec![1.0, -1.4, 3.0]);
    for (sigma, max_rel, max_rel_late) in [(0.05, 1e-9, 1e-10), (0.3, 1e-3, 1e-4)] {
        let mut rng = rng(7);
        let data = eiv_data(&mut rng, 500, &x, sigma);
        let mut rtls = Rtls::new(3, RtlsConfig::default()).unwrap();
        for i in 0..data.nrows() {
            rtls.push_row(&row(&data, i)).unwrap();
            let sub = data.rows(0, i + 1).into_owned();
            let want = batch_tls(&sub).unwrap().x;
            let got = rtls.solution().unwrap().x;
            let d = (&got - &want).norm();
            let nx = want.norm();
            if i >= 3 {
                let l = rtls.ulv().l();
                let smin_c = l
                    .view((0, 0), (3, 3))
                    .into_owned()
                    .svd(false, false)
                    .singular_values
                    .min();
                let (e, f) = (rtls.ulv().e_norm(3), l[(3, 3)].abs());
                assert!(smin_c > f, "row {i}: no gap");
                let bound = e * f / (smin_c * smin_c - f * f) * (1.0 + nx) * (1.0 + nx * nx).sqrt();
                assert!(
                    d <= 2.0 * bound + 1e-9 * nx,
                    "sigma {sigma} row {i}: {d:e} > bound {bound:e}"
                );
            }
            let limit = if i >= 50 { max_rel_late } else { max_rel };
            assert!(
                d <= limit * nx,
                "sigma {sigma} row {i}: relative difference {:e}",
                d / nx
            );
        }
    }
}

/// With forgetting, RTLS tracks the batch TLS of the rows weighted by `beta^age`.
#[test]
fn forgetting_matches_weighted_batch_tls() {
    let beta: f64 = 0.97;
    let x = DVector::from_vec(vec![2.0, 0.5]);
    let mut rng = rng(8);
    let data = eiv_data(&mut rng, 300, &x, 0.05);
    let config = RtlsConfig {
        forgetting: beta,
        ..RtlsConfig::default()
    };
    let mut rtls = Rtls::new(2, config).unwrap();
    for i in 0..data.nrows() {
        rtls.push_row(&row(&data, i)).unwrap();
        if i % 37 == 0 || i + 1 == data.nrows() {
            let n = i + 1;
            let weighted =
                DMatrix::from_fn(n, 3, |r, c| data[(r, c)] * beta.powi((n - 1 - r) as i32));
            let want = batch_tls(&weighted).unwrap().x;
            let got = rtls.solution().unwrap().x;
            assert!(rel(&got, &want) <= 1e-9, "row {i}: {got} vs {want}");
        }
    }
    let eff = (1.0 - beta.powi(600)) / (1.0 - beta * beta);
    assert!((rtls.ulv().effective_rows() - eff).abs() < 1e-9 * eff);
}

/// Two identical columns make the noise subspace two-dimensional: both RTLS (zero tolerance
/// 1e-8) and the batch oracle return the minimum-norm solution, which splits the shared
/// coefficient equally, and it equals `-N_top N_bot^T / ||N_bot||^2`.
#[test]
fn minimum_norm_solution_when_the_noise_subspace_is_multidimensional() {
    let mut rng = rng(9);
    let (s, x3) = (3.0, -1.0); // b = u (x1 + x2) + w x3 with x1 + x2 = s
    let mut data = DMatrix::zeros(30, 4);
    for i in 0..30 {
        let (u, w) = (gauss(&mut rng), gauss(&mut rng));
        data.set_row(
            i,
            &nalgebra::RowDVector::from_vec(vec![u, u, w, s * u + x3 * w]),
        );
    }
    let config = RtlsConfig {
        zero_tolerance: 1e-8,
        ..RtlsConfig::default()
    };
    let mut rtls = Rtls::new(3, config).unwrap();
    for i in 0..30 {
        rtls.push_row(&row(&data, i)).unwrap();
    }
    assert_eq!(rtls.ulv().rank(), 2);
    let got = rtls.solution().unwrap();
    assert_eq!(got.noise_dim, 2);
    let want = DVector::from_vec(vec![s / 2.0, s / 2.0, x3]);
    // The exact minimum-norm TLS solution of the noise-free system.
    let expected = {
        let (_, v) = sorted_svd(&data);
        let n = v.columns(2, 2);
        let bot = n.row(3);
        let top = n.rows(0, 3);
        -(top * bot.transpose()) / bot.norm_squared()
    };
    assert!(rel(&expected, &want) <= 1e-9);
    assert!(rel(&got.x, &want) <= 1e-9, "{} vs {want}", got.x);
    let batch = batch_tls_with(&data, 1e-8, 1e-6).unwrap();
    assert_eq!(batch.noise_dim, 2);
    assert!(rel(&batch.x, &want) <= 1e-9);
}

/// When the smallest singular vector has no `b` component (`gamma = 0`), the rank is
/// lowered and the solution comes from the next singular vector, as in the batch oracle.
#[test]
fn gap_tolerance_lowers_the_rank() {
    let mut rng = rng(11);
    // Columns 0 and 1 are exactly equal (null vector (1, -1, 0, 0): no b component);
    // b = 2 a0 + a2 + noise.
    let mut data = DMatrix::zeros(60, 4);
    for i in 0..60 {
        let (u, w) = (gauss(&mut rng), gauss(&mut rng));
        data.set_row(
            i,
            &nalgebra::RowDVector::from_vec(vec![
                u,
                u,
                w + 0.01 * gauss(&mut rng),
                2.0 * u + w + 0.01 * gauss(&mut rng),
            ]),
        );
    }
    let config = RtlsConfig {
        gap_tolerance: 1e-3,
        ..RtlsConfig::default()
    };
    let mut rtls = Rtls::new(3, config).unwrap();
    for i in 0..60 {
        rtls.push_row(&row(&data, i)).unwrap();
    }
    let got = rtls.solution().unwrap();
    assert!(got.rank_lowered >= 1, "{got:?}");
    let want = batch_tls_with(&data, 0.0, 1e-3).unwrap();
    assert_eq!(want.rank_lowered, got.rank_lowered);
    assert!(rel(&got.x, &want.x) <= 1e-6, "{} vs {}", got.x, want.x);
    // The bounded solution fits the data: x0 + x1 = 2, x2 = 1.
    assert!(
        (got.x[0] + got.x[1] - 2.0).abs() < 0.05 && (got.x[2] - 1.0).abs() < 0.05,
        "{}",
        got.x
    );
    // Without a gap tolerance the plain TLS solution is unbounded (or huge).
    let plain = batch_tls_with(&data, 0.0, 0.0);
    assert!(plain.map(|s| s.x.norm() > 1e6).unwrap_or(true));
}

/// Covariance calibration: over 400 seeded trials, the predicted covariance (mean) matches
/// the empirical covariance of the estimates (trace ratio within [0.75, 1.33]); it grows
/// for scarce data and for a degenerate (near-collinear) geometry.
#[test]
fn covariance_reflects_the_fit() {
    let x = DVector::from_vec(vec![1.0, -2.0]);
    let sigma = 0.05;
    let trial = |rng: &mut rand_chacha::ChaCha8Rng, n: usize, collinear: bool| {
        let mut rtls = Rtls::new(2, RtlsConfig::default()).unwrap();
        for _ in 0..n {
            let a0 = gauss(rng);
            let a1 = if collinear {
                a0 + 0.03 * gauss(rng)
            } else {
                gauss(rng)
            };
            let b = a0 * x[0] + a1 * x[1];
            rtls.push(
                &[a0 + sigma * gauss(rng), a1 + sigma * gauss(rng)],
                b + sigma * gauss(rng),
            )
            .unwrap();
        }
        rtls.estimate().unwrap()
    };
    let mut rng = rng(12);
    let trials = 400;
    let mut mean_cov = DMatrix::<f64>::zeros(2, 2);
    let mut scatter = DMatrix::<f64>::zeros(2, 2);
    for _ in 0..trials {
        let est = trial(&mut rng, 50, false);
        mean_cov += &est.covariance / trials as f64;
        let d = &est.solution.x - &x;
        scatter += &d * d.transpose() / trials as f64;
        assert!(
            (est.noise_std - sigma).abs() < 0.5 * sigma,
            "noise std {}",
            est.noise_std
        );
    }
    let ratio = mean_cov.trace() / scatter.trace();
    assert!(
        (0.75..=1.33).contains(&ratio),
        "predicted/empirical trace {ratio}"
    );
    let scarce = trial(&mut rng, 5, false).covariance.trace();
    let plenty = trial(&mut rng, 200, false).covariance.trace();
    assert!(scarce > 5.0 * plenty, "scarce {scarce} vs plenty {plenty}");
    let degenerate = trial(&mut rng, 50, true).covariance.trace();
    assert!(
        degenerate > 20.0 * mean_cov.trace(),
        "degenerate {degenerate} vs {}",
        mean_cov.trace()
    );
    // Exactly determined (2 rows, 2 unknowns): no degrees of freedom, no prior: an error;
    // with a prior noise level, a covariance.
    let mut rtls = Rtls::new(2, RtlsConfig::default()).unwrap();
    rtls.push(&[1.0, 0.0], 1.0).unwrap();
    rtls.push(&[0.0, 1.0], -2.0).unwrap();
    assert!(matches!(
        rtls.estimate(),
        Err(RtlsError::NotEnoughData { .. })
    ));
    let config = RtlsConfig {
        prior_noise_std: 0.1,
        ..RtlsConfig::default()
    };
    let mut rtls = Rtls::new(2, config).unwrap();
    rtls.push(&[1.0, 0.0], 1.0).unwrap();
    rtls.push(&[0.0, 1.0], -2.0).unwrap();
    let est = rtls.estimate().unwrap();
    assert!((est.noise_std - 0.1).abs() < 1e-12 && est.covariance.trace() > 0.0);
}

/// Bad input is an error and leaves the solver unchanged; bad configuration names the
/// parameter.
#[test]
fn bad_input_is_an_error_and_changes_nothing() {
    let mut rtls = Rtls::new(2, RtlsConfig::default()).unwrap();
    assert_eq!(rtls.solution(), Err(RtlsError::NoData));
    rtls.push(&[1.0, 2.0], 3.0).unwrap();
    rtls.push(&[2.0, -1.0], 0.5).unwrap();
    rtls.push(&[0.5, 0.3], 1.0).unwrap();
    let before = rtls.solution().unwrap();
    let l = rtls.ulv().l().clone();
    assert!(matches!(
        rtls.push(&[1.0, f64::NAN], 1.0),
        Err(RtlsError::NonFinite { index: 1, .. })
    ));
    assert!(matches!(
        rtls.push(&[1.0, 1.0], f64::INFINITY),
        Err(RtlsError::NonFinite { index: 2, .. })
    ));
    assert!(matches!(
        rtls.push(&[1.0], 1.0),
        Err(RtlsError::WrongLength {
            expected: 2,
            got: 1
        })
    ));
    assert!(matches!(
        rtls.push_row(&[1.0, 2.0]),
        Err(RtlsError::WrongLength {
            expected: 3,
            got: 2
        })
    ));
    assert_eq!(rtls.solution().unwrap(), before);
    assert_eq!(rtls.ulv().l(), &l);
    assert_eq!(rtls.ulv().rows(), 3);
    for (config, name) in [
        (
            RtlsConfig {
                gap_tolerance: 1.0,
                ..RtlsConfig::default()
            },
            "gap_tolerance",
        ),
        (
            RtlsConfig {
                zero_tolerance: f64::NAN,
                ..RtlsConfig::default()
            },
            "zero_tolerance",
        ),
        (
            RtlsConfig {
                forgetting: 0.0,
                ..RtlsConfig::default()
            },
            "forgetting",
        ),
        (
            RtlsConfig {
                prior_noise_std: -1.0,
                ..RtlsConfig::default()
            },
            "prior_noise_std",
        ),
    ] {
        match Rtls::new(2, config) {
            Err(RtlsError::InvalidParameter { name: got, .. }) => assert_eq!(got, name),
            other => panic!("{name}: {other:?}"),
        }
    }
    assert!(Rtls::new(0, RtlsConfig::default()).is_err());
    assert!(matches!(
        batch_tls(&DMatrix::from_element(3, 3, f64::NAN)),
        Err(RtlsError::NonFinite { .. })
    ));
    // Config round-trips through serde with unknown fields rejected.
    let json = serde_json::to_string(&RtlsConfig::default()).unwrap();
    let back: RtlsConfig = serde_json::from_str(&json).unwrap();
    assert_eq!(back, RtlsConfig::default());
    assert!(serde_json::from_str::<RtlsConfig>(r#"{"gap_tol": 0.1}"#).is_err());
    let partial: RtlsConfig = serde_json::from_str(r#"{"forgetting": 0.9}"#).unwrap();
    assert_eq!(partial.forgetting, 0.9);
}

/// Starting from a batch equals the batch oracle, and later pushes keep tracking it.
#[test]
fn from_rows_then_push_tracks_batch_tls() {
    let mut rng = rng(13);
    let x = DVector::from_vec(vec![0.5, 2.0]);
    let data = eiv_data(&mut rng, 80, &x, 0.05);
    let first = data.rows(0, 40).into_owned();
    let mut rtls = Rtls::from_rows(&first, RtlsConfig::default()).unwrap();
    assert!(rel(&rtls.solution().unwrap().x, &batch_tls(&first).unwrap().x) <= 1e-12);
    for i in 40..80 {
        rtls.push_row(&row(&data, i)).unwrap();
    }
    assert!(rel(&rtls.solution().unwrap().x, &batch_tls(&data).unwrap().x) <= 1e-9);
    assert_eq!(rtls.ulv().rows(), 80);
}

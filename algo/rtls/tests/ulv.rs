//! ULV decomposition: invariants, rank decisions, batch constructor, bad input.

mod common;

use common::*;
use multibot_rtls::{sorted_svd, RtlsError, Ulv, UlvConfig};
use nalgebra::{DMatrix, DVector};

/// `L` exactly lower triangular and `||V^T V - I|| <= 1e-12` after a million updates with
/// forgetting; the ULV Gram `V L^T L V^T` still equals the directly accumulated weighted
/// Gram matrix (so round-off has not drifted the factorisation either).
#[test]
fn million_updates_keep_l_triangular_and_v_orthogonal() {
    let p = 4;
    let beta = 0.999;
    let config = UlvConfig {
        forgetting: beta,
        ..UlvConfig::default()
    };
    let mut ulv = Ulv::new(p, config).unwrap();
    let mut rng = rng(1);
    let x = DVector::from_vec(vec![1.0, -2.0, 0.5]);
    let mut gram = DMatrix::<f64>::zeros(p, p);
    let mut row = vec![0.0; p];
    for _ in 0..1_000_000 {
        let mut b = 0.0;
        for j in 0..p - 1 {
            let a = gauss(&mut rng);
            b += a * x[j];
            row[j] = a + 0.01 * gauss(&mut rng);
        }
        row[p - 1] = b + 0.01 * gauss(&mut rng);
        ulv.update(&row).unwrap();
        let r = DVector::from_column_slice(&row);
        gram = gram * (beta * beta) + &r * r.transpose();
    }
    assert!(is_exactly_lower(ulv.l()), "L lost its shape:\n{}", ulv.l());
    let orth = orthogonality_error(ulv.v());
    assert!(orth <= 1e-12, "||V^T V - I|| = {orth:e}");
    let gram_err = (ulv.gram() - &gram).norm() / gram.norm();
    assert!(gram_err <= 1e-10, "Gram drift {gram_err:e}");
    assert_eq!(ulv.rank(), p);
}

/// Data with known singular values `[100, 10, 1, 0.1, 0.01]`: the rank is the number of
/// singular values above the tolerance, and raising the tolerance lowers it.
#[test]
fn rank_follows_the_tolerance() {
    let sigma = [100.0, 10.0, 1.0, 0.1, 0.01];
    let p = sigma.len();
    let n = 40;
    let mut rng = rng(2);
    // Random orthonormal U (n x p) and V (p x p) from QR of Gaussian matrices.
    let u = DMatrix::from_fn(n, p, |_, _| gauss(&mut rng)).qr().q();
    let v = DMatrix::from_fn(p, p, |_, _| gauss(&mut rng)).qr().q();
    let data = &u * DMatrix::from_diagonal(&DVector::from_column_slice(&sigma)) * v.transpose();
    let mut last_rank = usize::MAX;
    for (tol, expected) in [
        (0.0, 5),
        (0.003, 5),
        (0.03, 4),
        (0.3, 3),
        (3.0, 2),
        (30.0, 1),
        (300.0, 0),
    ] {
        let config = UlvConfig {
            tolerance: tol,
            ..UlvConfig::default()
        };
        let mut ulv = Ulv::new(p, config).unwrap();
        for i in 0..n {
            ulv.update(&row(&data, i)).unwrap();
        }
        assert_eq!(ulv.rank(), expected, "tolerance {tol}");
        assert!(ulv.rank() <= last_rank);
        last_rank = ulv.rank();
        let batch = Ulv::from_rows(&data, config).unwrap();
        assert_eq!(batch.rank(), expected, "batch, tolerance {tol}");
        // The noise block carries the small singular values: ||[E F]||_F^2 = sum sigma_i^2, i >= r.
        let expected_tail: f64 = sigma[expected..].iter().map(|s| s * s).sum::<f64>().sqrt();
        let tail = ulv.tail_norm(ulv.rank());
        assert!(
            (tail - expected_tail).abs() <= 1e-6 * expected_tail.max(1e-12),
            "{tail} vs {expected_tail}"
        );
    }
}

/// Rank-deficient data (rank 2 in 5 columns, plus 1e-9 noise) gives r = 2 for a tolerance
/// between the noise and the signal, and the noise subspace is the exact null space.
#[test]
fn rank_deficient_data_gives_the_right_rank() {
    let mut rng = rng(3);
    let basis = DMatrix::from_fn(2, 5, |_, _| gauss(&mut rng));
    let config = UlvConfig {
        tolerance: 1e-5,
        ..UlvConfig::default()
    };
    let mut ulv = Ulv::new(5, config).unwrap();
    let mut data = DMatrix::zeros(100, 5);
    for i in 0..100 {
        let c = DMatrix::from_fn(1, 2, |_, _| gauss(&mut rng));
        let r = c * &basis + DMatrix::from_fn(1, 5, |_, _| 1e-9 * gauss(&mut rng));
        data.row_mut(i).copy_from(&r);
        ulv.update(r.as_slice()).unwrap();
        assert!(ulv.rank() <= 2, "row {i}: rank {}", ulv.rank());
    }
    assert_eq!(ulv.rank(), 2);
    // The last three columns of V are orthogonal to the row space.
    let noise = ulv.v().columns(2, 3);
    assert!((&basis * noise).norm() <= 1e-7 * basis.norm());
    // A row with a component of norm ~1 (above the tolerance) outside the row space raises r.
    let outside = {
        let q = ulv.v().column(3).into_owned();
        let c = DMatrix::from_fn(1, 2, |_, _| gauss(&mut rng));
        (c * &basis).transpose() + q
    };
    ulv.update(outside.as_slice()).unwrap();
    assert_eq!(ulv.rank(), 3);
}

/// Refinement keeps `E` small and the deflated last row at the smallest singular value.
#[test]
fn ulv_tracks_the_smallest_singular_value() {
    let mut rng = rng(4);
    let x = DVector::from_vec(vec![0.3, -1.0, 2.0, 0.7, -0.2]);
    let data = eiv_data(&mut rng, 400, &x, 0.05);
    let mut ulv = Ulv::new(6, UlvConfig::default()).unwrap();
    for i in 0..data.nrows() {
        ulv.update(&row(&data, i)).unwrap();
        if i >= 20 {
            let (sigma, _) = sorted_svd(&data.rows(0, i + 1).into_owned());
            let last = ulv.tail_norm(5);
            let smin = sigma[5];
            assert!(
                (last - smin).abs() <= 1e-6 * smin,
                "row {i}: {last} vs {smin}"
            );
            let e = ulv.e_norm(5);
            assert!(
                e <= 1e-6 * smin,
                "row {i}: ||E|| = {e:e}, sigma_min = {smin}"
            );
        }
    }
}

/// The batch constructor and row-by-row updating agree (same singular values, same noise
/// direction).
#[test]
fn from_rows_matches_row_updates() {
    let mut rng = rng(5);
    let x = DVector::from_vec(vec![1.0, 2.0, -1.0]);
    let data = eiv_data(&mut rng, 50, &x, 0.1);
    let batch = Ulv::from_rows(&data, UlvConfig::default()).unwrap();
    let mut ulv = Ulv::new(4, UlvConfig::default()).unwrap();
    for i in 0..data.nrows() {
        ulv.update(&row(&data, i)).unwrap();
    }
    assert!((ulv.gram() - batch.gram()).norm() <= 1e-10 * batch.gram().norm());
    let v_last = ulv.v().column(3);
    let b_last = batch.v().column(3);
    assert!((v_last.dot(&b_last).abs() - 1.0).abs() <= 1e-10);
    assert_eq!(batch.rows(), 50);
    // Batch then more rows: still consistent.
    let mut more = batch.clone();
    let extra = eiv_data(&mut rng, 10, &x, 0.1);
    let mut all = DMatrix::zeros(60, 4);
    all.rows_mut(0, 50).copy_from(&data);
    all.rows_mut(50, 10).copy_from(&extra);
    for i in 0..10 {
        more.update(&row(&extra, i)).unwrap();
    }
    let full = Ulv::from_rows(&all, UlvConfig::default()).unwrap();
    assert!((more.gram() - full.gram()).norm() <= 1e-10 * full.gram().norm());
}

/// A NaN, an infinity or a wrong length is an error and leaves the state unchanged.
#[test]
fn bad_rows_are_errors_and_change_nothing() {
    let mut rng = rng(6);
    let data = eiv_data(&mut rng, 10, &DVector::from_vec(vec![1.0, 1.0]), 0.1);
    let mut ulv = Ulv::new(3, UlvConfig::default()).unwrap();
    for i in 0..10 {
        ulv.update(&row(&data, i)).unwrap();
    }
    let (l, v, r, n) = (ulv.l().clone(), ulv.v().clone(), ulv.rank(), ulv.rows());
    assert!(matches!(
        ulv.update(&[1.0, f64::NAN, 2.0]),
        Err(RtlsError::NonFinite { index: 1, .. })
    ));
    assert!(matches!(
        ulv.update(&[1.0, 2.0, f64::INFINITY]),
        Err(RtlsError::NonFinite { index: 2, .. })
    ));
    assert!(matches!(
        ulv.update(&[1.0, 2.0]),
        Err(RtlsError::WrongLength {
            expected: 3,
            got: 2
        })
    ));
    assert!(matches!(
        ulv.update(&[1.0, 2.0, 3.0, 4.0]),
        Err(RtlsError::WrongLength { .. })
    ));
    assert_eq!(ulv.l(), &l);
    assert_eq!(ulv.v(), &v);
    assert_eq!((ulv.rank(), ulv.rows()), (r, n));
    // Bad configuration values are named.
    let bad = UlvConfig {
        forgetting: 1.5,
        ..UlvConfig::default()
    };
    match Ulv::new(3, bad) {
        Err(RtlsError::InvalidParameter { name, .. }) => assert_eq!(name, "forgetting"),
        other => panic!("{other:?}"),
    }
    let bad = UlvConfig {
        tolerance: -1.0,
        ..UlvConfig::default()
    };
    assert!(matches!(
        bad.validate(),
        Err(RtlsError::InvalidParameter {
            name: "tolerance",
            ..
        })
    ));
    assert!(Ulv::new(0, UlvConfig::default()).is_err());
    let mut nan_data = data.clone();
    nan_data[(3, 1)] = f64::NAN;
    assert!(matches!(
        Ulv::from_rows(&nan_data, UlvConfig::default()),
        Err(RtlsError::NonFinite { .. })
    ));
}

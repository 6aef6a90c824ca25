//! The experiment harness: determinism, exactness without errors, the paper's headline
//! claim for experiment 1 as a seeded statistic.

use multibot_rtls::experiments::{
    experiment1, experiment2, experiment3, format_experiment, run_group, settle_index, CameraRuns,
    ErrorGroup, ExperimentOptions, OneLandmark, TwoLandmarks,
};

fn options(trials: usize, seed: u64) -> ExperimentOptions {
    ExperimentOptions {
        trials,
        seed,
        tune_runs: 20,
        ..ExperimentOptions::default()
    }
}

#[test]
fn experiments_are_deterministic_per_seed() {
    let a = experiment1(&options(20, 5)).unwrap();
    let b = experiment1(&options(20, 5)).unwrap();
    let c = experiment1(&options(20, 6)).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.groups[0].rtls_mean, c.groups[0].rtls_mean);
    let e2 = experiment2(&options(20, 5)).unwrap();
    assert_eq!(e2, experiment2(&options(20, 5)).unwrap());
    assert_eq!(e2.groups[0].rtls_mean.len(), 5);
    let e3 = experiment3(&options(20, 5)).unwrap();
    assert_eq!(e3.groups.len(), 6);
    assert_eq!(e3.groups[0].kf_mean.len(), 15);
    let text = format_experiment(&e3);
    assert!(text.contains("RTLS converged faster in"), "{text}");
}

/// Without angle and time errors the rows are exact: RTLS recovers the start (to 1e-6)
/// once the system is determined, in all three scenarios (experiment 2 with the velocity
/// and bearing errors switched off too).
#[test]
fn without_errors_rtls_recovers_the_start_exactly() {
    let none = ErrorGroup {
        angle_error_deg: 0.0,
        time_std: 0.0,
    };
    let opts = options(3, 1);
    let r1 = run_group(&OneLandmark::paper(), &none, "exact".into(), &opts, 0).unwrap();
    for k in 2..15 {
        assert!(
            r1.rtls_mean[k] < 1e-6,
            "exp 1 measurement {}: {}",
            k + 1,
            r1.rtls_mean[k]
        );
    }
    let exact_camera = CameraRuns {
        true_velocity: [20.0, 20.0],
        velocity_jitter: 0.0,
        bias_deg: 0.0,
        ..CameraRuns::paper()
    };
    let r2 = run_group(&exact_camera, &none, "exact".into(), &opts, 0).unwrap();
    for k in 2..5 {
        assert!(
            r2.rtls_mean[k] < 1e-6,
            "exp 2 image {}: {}",
            k + 1,
            r2.rtls_mean[k]
        );
    }
    let r3 = run_group(&TwoLandmarks::paper(), &none, "exact".into(), &opts, 0).unwrap();
    for k in 3..15 {
        assert!(
            r3.rtls_mean[k] < 1e-6,
            "exp 3 step {}: {}",
            k + 1,
            r3.rtls_mean[k]
        );
    }
    // The Kalman filter, its R tuned to the (zero) residual, gets there too.
    assert!(
        r1.kf_mean[14] < 1e-3 && r1.kf_measurement_std < 1e-5,
        "{r1:?}"
    );
}

/// Seeded statistic (300 trials per group, seed 1): in experiment 1 RTLS ends closer than
/// the Kalman filter in at least 5 of the 6 groups (paper: 5/6) and converges faster in at
/// least 4 (paper: 6/6; seeds 1-4 give 5 or 6 at this trial count).
#[test]
fn experiment1_reproduces_the_papers_comparison() {
    let result = experiment1(&options(300, 1)).unwrap();
    let c = result.comparison();
    assert_eq!(c.groups, 6);
    assert!(c.rtls_closer >= 5, "{c:?}\n{}", format_experiment(&result));
    assert!(c.rtls_faster >= 4, "{c:?}\n{}", format_experiment(&result));
}

/// The paired interval of the final deviations: its mean is the difference of the two
/// means, the significant counts are within the plain ones, and in experiment 1 (300 trials)
/// RTLS ends significantly closer in most groups.
#[test]
fn final_differences_are_paired_and_counted_consistently() {
    let result = experiment1(&options(300, 1)).unwrap();
    for g in &result.groups {
        let d = g.final_kf_minus_rtls;
        let want = g.kf_mean.last().unwrap() - g.rtls_mean.last().unwrap();
        assert!(
            (d.mean - want).abs() <= 1e-9 * want.abs().max(1.0),
            "{d:?} {want}"
        );
        assert_eq!(d.n, 300);
        assert!(d.ci95 > 0.0 && d.ci95.is_finite(), "{d:?}");
    }
    let c = result.comparison();
    assert!(c.rtls_significantly_closer <= c.rtls_closer, "{c:?}");
    assert!(
        c.kf_significantly_closer <= c.groups - c.rtls_closer,
        "{c:?}"
    );
    assert!(
        c.rtls_significantly_closer >= 4,
        "{c:?}\n{}",
        format_experiment(&result)
    );
    assert!(format_experiment(&result).contains("95 % interval excluding zero"));
}

#[test]
fn settle_index_is_the_start_of_the_final_run_below_the_threshold() {
    assert_eq!(settle_index(&[5.0, 1.0, 3.0, 1.0, 0.5], 2.0), Some(4));
    assert_eq!(settle_index(&[1.0, 1.0], 2.0), Some(1));
    assert_eq!(settle_index(&[1.0, 3.0], 2.0), None);
    let bad = ExperimentOptions {
        trials: 0,
        ..ExperimentOptions::default()
    };
    assert!(experiment1(&bad).is_err());
}

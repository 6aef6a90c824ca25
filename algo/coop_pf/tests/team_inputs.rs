//! The team API: joining and leaving, and bad input refused with the state unchanged.

use multibot_coop_pf::{
    CoopPfError, Measurement, Outcome, Pose2, PoseEstimate, RelativeObservation, Team, TeamConfig,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn meas(range: f64, bearing: f64) -> Measurement {
    Measurement {
        range,
        bearing,
        range_stddev: 0.05,
        bearing_stddev: 0.035,
    }
}

fn obs(observer: &str, target: &str, stamp: f64, m: Measurement) -> RelativeObservation {
    RelativeObservation {
        observer: observer.into(),
        target: target.into(),
        stamp,
        measurement: m,
    }
}

fn team() -> Team {
    let mut t = Team::new(TeamConfig::default(), ChaCha8Rng::seed_from_u64(1)).unwrap();
    t.add_high_level("r1").unwrap();
    t.add_high_level("r4").unwrap();
    let prior = PoseEstimate::with_stddevs(Pose2::new(2.0, 1.0, 0.0), 0.2, 0.2, 0.1);
    t.add_low_level("r2", Some(prior)).unwrap();
    t.add_low_level("r3", None).unwrap();
    t.high_level_pose(
        "r1",
        0.0,
        PoseEstimate::with_stddevs(Pose2::new(0.5, 1.0, 0.0), 0.01, 0.01, 0.01),
    )
    .unwrap();
    t.odometry("r2", 0.0, Pose2::default()).unwrap();
    t
}

/// A predicate on the expected error.
type ErrorCheck = fn(&CoopPfError) -> bool;

/// The filter's particles and weights, for "unchanged" checks.
fn snapshot(t: &Team, id: &str) -> (Vec<Pose2>, Vec<f64>) {
    let f = t.filter(id).unwrap();
    (f.particles().to_vec(), f.weights().to_vec())
}

#[test]
fn a_normal_sequence_updates_and_initialises() {
    let mut t = team();
    t.odometry("r2", 0.5, Pose2::new(0.05, 0.0, 0.0)).unwrap();
    let u = t.observe(&obs("r1", "r2", 0.5, meas(1.55, 0.0))).unwrap();
    assert_eq!(u.robot, "r2");
    assert_eq!(u.report.outcome, Outcome::Updated);
    // r3 has no prior: its first observation initialises it on the ring.
    assert!(t.estimate("r3").unwrap().is_none());
    let u = t
        .observe(&obs(
            "r1",
            "r3",
            0.5,
            meas(2.0, std::f64::consts::FRAC_PI_2),
        ))
        .unwrap();
    assert_eq!(u.report.outcome, Outcome::Initialised);
    let e = t.estimate("r3").unwrap().unwrap();
    assert!(e.mean.distance(&Pose2::new(0.5, 3.0, 0.0)) < 0.1, "{e:?}");
    // A low-level robot observing a high-level one updates its own filter.
    let u = t
        .observe(&obs("r2", "r1", 0.6, meas(1.55, std::f64::consts::PI)))
        .unwrap();
    assert_eq!(u.robot, "r2");
    // Leaving and re-joining.
    t.remove("r3").unwrap();
    assert_eq!(
        t.estimate("r3"),
        Err(CoopPfError::UnknownRobot("r3".into()))
    );
    t.add_low_level("r3", None).unwrap();
    assert_eq!(t.low_level_ids().collect::<Vec<_>>(), vec!["r2", "r3"]);
    assert_eq!(
        t.add_high_level("r2"),
        Err(CoopPfError::DuplicateRobot("r2".into()))
    );
    assert_eq!(t.remove("zz"), Err(CoopPfError::UnknownRobot("zz".into())));
}

#[test]
fn bad_input_is_refused_and_leaves_the_state_unchanged() {
    let mut t = team();
    t.odometry("r2", 1.0, Pose2::new(0.1, 0.0, 0.0)).unwrap();
    t.observe(&obs("r1", "r2", 1.0, meas(1.6, 0.0))).unwrap();
    let before = snapshot(&t, "r2");
    let est = t.estimate("r2").unwrap();

    let cases: Vec<(RelativeObservation, ErrorCheck)> = vec![
        (
            obs("zz", "r2", 1.1, meas(1.6, 0.0)),
            |e| matches!(e, CoopPfError::UnknownRobot(id) if id == "zz"),
        ),
        (obs("r1", "zz", 1.1, meas(1.6, 0.0)), |e| {
            matches!(e, CoopPfError::UnknownRobot(_))
        }),
        // r4 is high-level but has no pose yet.
        (
            obs("r4", "r2", 1.1, meas(1.6, 0.0)),
            |e| matches!(e, CoopPfError::NoObserverPose { observer, .. } if observer == "r4"),
        ),
        // r1's pose is from t = 0: too old at t = 1.5 (max_pose_age 1 s).
        (obs("r1", "r2", 1.5, meas(1.6, 0.0)), |e| {
            matches!(e, CoopPfError::NoObserverPose { .. })
        }),
        (obs("r1", "r2", 1.1, meas(f64::NAN, 0.0)), |e| {
            matches!(e, CoopPfError::NotFinite { .. })
        }),
        (obs("r1", "r2", f64::NAN, meas(1.6, 0.0)), |e| {
            matches!(e, CoopPfError::NotFinite { .. })
        }),
        (obs("r1", "r2", 1.1, meas(1.6, f64::INFINITY)), |e| {
            matches!(e, CoopPfError::NotFinite { .. })
        }),
        (
            obs(
                "r1",
                "r2",
                1.1,
                Measurement {
                    range_stddev: 0.0,
                    ..meas(1.6, 0.0)
                },
            ),
            |e| matches!(e, CoopPfError::BadUncertainty { .. }),
        ),
        (obs("r1", "r2", 1.1, meas(-1.0, 0.0)), |e| {
            matches!(e, CoopPfError::BadUncertainty { .. })
        }),
        // Stale: before the last observation (1.0) of r2.
        (obs("r1", "r2", 0.95, meas(1.6, 0.0)), |e| {
            matches!(e, CoopPfError::StaleStamp { .. })
        }),
        (obs("r1", "r4", 1.1, meas(1.6, 0.0)), |e| {
            matches!(e, CoopPfError::Unsupported(_))
        }),
        (obs("r2", "r3", 1.1, meas(1.6, 0.0)), |e| {
            matches!(e, CoopPfError::Unsupported(_))
        }),
        (obs("r2", "r2", 1.1, meas(1.6, 0.0)), |e| {
            matches!(e, CoopPfError::Unsupported(_))
        }),
    ];
    for (o, ok) in cases {
        let e = t.observe(&o).unwrap_err();
        assert!(ok(&e), "{o:?} gave {e}");
        assert_eq!(snapshot(&t, "r2"), before, "state changed by {o:?}");
    }
    // Odometry: unknown robot, NaN, stale.
    assert!(matches!(
        t.odometry("zz", 2.0, Pose2::default()),
        Err(CoopPfError::UnknownRobot(_))
    ));
    assert!(matches!(
        t.odometry("r1", 2.0, Pose2::default()),
        Err(CoopPfError::UnknownRobot(_))
    ));
    assert!(matches!(
        t.odometry("r2", 2.0, Pose2::new(f64::NAN, 0.0, 0.0)),
        Err(CoopPfError::NotFinite { .. })
    ));
    assert!(matches!(
        t.odometry("r2", 0.5, Pose2::default()),
        Err(CoopPfError::StaleStamp { .. })
    ));
    // Poses: NaN, bad covariance, stale, not a high-level robot.
    let good = PoseEstimate::with_stddevs(Pose2::new(0.5, 1.0, 0.0), 0.01, 0.01, 0.01);
    let mut bad = good;
    bad.covariance[(0, 0)] = -1.0;
    assert!(matches!(
        t.high_level_pose("r1", 2.0, bad),
        Err(CoopPfError::BadUncertainty { .. })
    ));
    bad = good;
    bad.mean.theta = f64::NAN;
    assert!(matches!(
        t.high_level_pose("r1", 2.0, bad),
        Err(CoopPfError::NotFinite { .. })
    ));
    assert!(matches!(
        t.high_level_pose("r1", -1.0, good),
        Err(CoopPfError::StaleStamp { .. })
    ));
    assert!(matches!(
        t.high_level_pose("r2", 2.0, good),
        Err(CoopPfError::UnknownRobot(_))
    ));
    assert_eq!(snapshot(&t, "r2"), before);
    assert_eq!(t.estimate("r2").unwrap(), est);
    // An observation behind the latest odometry by more than the tolerance is stale.
    t.odometry("r2", 1.4, Pose2::new(0.12, 0.0, 0.0)).unwrap();
    t.high_level_pose("r1", 1.2, good).unwrap();
    let e = t
        .observe(&obs("r1", "r2", 1.2, meas(1.6, 0.0)))
        .unwrap_err();
    assert!(matches!(e, CoopPfError::StaleStamp { .. }), "{e}");
    // Config validation names the parameter.
    let cfg = TeamConfig {
        max_pose_age: f64::NAN,
        ..Default::default()
    };
    let e = Team::new(cfg, ChaCha8Rng::seed_from_u64(0)).unwrap_err();
    assert!(e.to_string().contains("max_pose_age"), "{e}");
}

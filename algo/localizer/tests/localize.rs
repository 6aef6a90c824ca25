//! The localizer on exact data (known answers), on bad input, and in-process against the
//! simulator library (bearings with the default +-2 degree error, noisy odometry).

use multibot_localizer::{Bearing, Localizer, LocalizerConfig, Method};
use multibot_sim::drive::Twist2;
use multibot_sim::sim::{RobotConfig, Sim};
use multibot_sim::World;
use nalgebra::{Isometry2, Vector2};

const LANDMARKS: [(f64, f64); 3] = [(0.0, 0.0), (6.0, 1.0), (2.0, 5.0)];

/// Exact bearings from the true map pose `map_from_base` to every landmark.
fn exact_bearings(map_from_base: &Isometry2<f64>) -> Vec<Bearing> {
    LANDMARKS
        .iter()
        .map(|&(x, y)| {
            let local = map_from_base.inverse() * nalgebra::Point2::new(x, y);
            Bearing {
                landmark: Vector2::new(x, y),
                bearing: local.y.atan2(local.x),
                stddev: 0.01,
            }
        })
        .collect()
}

#[test]
fn exact_data_gives_the_exact_pose() {
    // The odom frame sits at (3, 2) in the map, rotated by 0.4 rad (known initial yaw).
    let map_from_odom = Isometry2::new(Vector2::new(3.0, 2.0), 0.4);
    let cfg = LocalizerConfig {
        initial_yaw: 0.4,
        heading_gain: 0.0,
        ..LocalizerConfig::default()
    };
    let mut loc = Localizer::new(cfg).unwrap();
    for k in 0..40 {
        let t = k as f64 * 0.1;
        let odom = Isometry2::new(
            Vector2::new(0.05 * k as f64, 0.02 * k as f64),
            0.03 * k as f64,
        );
        loc.on_odometry(t, odom).unwrap();
        if k % 2 == 0 {
            let r = loc
                .on_bearings(t, &exact_bearings(&(map_from_odom * odom)))
                .unwrap();
            assert_eq!(r.used, 3, "{:?}", r.skipped);
        }
    }
    let e = loc.estimate(Method::Rtls).unwrap();
    let err = (e.map_from_odom.translation.vector - map_from_odom.translation.vector).norm();
    assert!(err < 1e-8, "RTLS error {err}");
    assert!(!e.degenerate && e.rows == 60);
    let truth = map_from_odom * Isometry2::new(Vector2::new(0.05 * 39.0, 0.02 * 39.0), 0.03 * 39.0);
    assert!((e.map_from_base.translation.vector - truth.translation.vector).norm() < 1e-8);
    // The KF with a vague prior and tiny measurement noise converges to the same point.
    let kf = loc.estimate(Method::Kf).unwrap();
    let kerr = (kf.map_from_odom.translation.vector - map_from_odom.translation.vector).norm();
    assert!(kerr < 1e-3, "KF error {kerr}");
}

#[test]
fn bad_input_is_skipped_or_refused_and_nothing_is_lost() {
    let mut loc = Localizer::new(LocalizerConfig::default()).unwrap();
    assert!(loc
        .on_bearings(0.0, &exact_bearings(&Isometry2::identity()))
        .is_err()); // no odometry
    assert!(loc.on_odometry(f64::NAN, Isometry2::identity()).is_err());
    assert!(matches!(
        loc.on_odometry(0.0, Isometry2::new(Vector2::new(1e18, 0.0), 0.0)),
        Err(multibot_localizer::Error::OutOfRange { .. })
    ));
    loc.on_odometry(0.0, Isometry2::identity()).unwrap();
    loc.on_odometry(1.0, Isometry2::new(Vector2::new(0.5, 0.0), 0.0))
        .unwrap();
    // Odometry alone is no estimate, for either method.
    assert!(loc.estimate(Method::Kf).is_none());
    assert!(loc.estimate(Method::Rtls).is_none());
    let mut b = exact_bearings(&Isometry2::new(Vector2::new(1.0, 1.0), 0.0));
    b[1].bearing = f64::NAN;
    let r = loc.on_bearings(0.0, &b).unwrap();
    assert_eq!(r.used, 2);
    assert!(r.skipped[0].contains("non-finite"));
    // A landmark 1e9 m away (a corrupted message) is no map position: skipped.
    let mut far = b.clone();
    far[0].landmark = Vector2::new(1e9, 0.0);
    far[1].bearing = 0.3;
    let r = loc.on_bearings(0.0, &far).unwrap();
    assert_eq!(r.used, 2, "{:?}", r.skipped);
    assert!(
        r.skipped[0].contains("not a map position"),
        "{:?}",
        r.skipped
    );
    let mut b = exact_bearings(&Isometry2::new(Vector2::new(1.0, 1.0), 0.0));
    b[1].bearing = f64::NAN;
    // A frame stamped far outside the odometry history is refused, not misplaced.
    assert!(matches!(
        loc.on_bearings(5.0, &b),
        Err(multibot_localizer::Error::OutsideHistory { .. })
    ));
    assert_eq!(loc.estimate(Method::Kf).unwrap().rows, 4);
    // Bad parameters name themselves.
    let bad = LocalizerConfig {
        forgetting: 1.5,
        ..LocalizerConfig::default()
    };
    assert!(Localizer::new(bad)
        .err()
        .unwrap()
        .to_string()
        .contains("forgetting"));
}

#[test]
fn degenerate_geometry_and_long_gaps_say_how_little_is_known() {
    // One landmark dead ahead while driving straight at it: every row is the same line.
    let cfg = LocalizerConfig {
        heading_gain: 0.0,
        ..LocalizerConfig::default()
    };
    let mut loc = Localizer::new(cfg.clone()).unwrap();
    for k in 0..30 {
        let t = k as f64 * 0.1;
        let odom = Isometry2::new(Vector2::new(0.05 * k as f64, 0.0), 0.0);
        loc.on_odometry(t, odom).unwrap();
        let b = [Bearing {
            landmark: Vector2::new(10.0, 0.0),
            bearing: 0.0,
            stddev: 0.01,
        }];
        loc.on_bearings(t, &b).unwrap();
    }
    let e = loc.estimate(Method::Rtls).unwrap();
    assert!(e.degenerate, "parallel rows must be flagged");
    assert!(
        e.covariance[(0, 0)].max(e.covariance[(1, 1)]) > 100.0,
        "{}",
        e.covariance
    );

    // Good geometry, then 20 m of driving with no bearing: the covariance grows with the
    // odometry drift (0.05^2 m^2 per metre).
    let mut loc = Localizer::new(cfg).unwrap();
    let map_from_odom = Isometry2::identity();
    for k in 0..20 {
        let t = k as f64 * 0.1;
        let odom = Isometry2::new(Vector2::new(1.0 + 0.05 * k as f64, 1.0), 0.0);
        loc.on_odometry(t, odom).unwrap();
        loc.on_bearings(t, &exact_bearings(&(map_from_odom * odom)))
            .unwrap();
    }
    let before = loc.estimate(Method::Rtls).unwrap().covariance[(0, 0)];
    for k in 20..220 {
        let odom = Isometry2::new(Vector2::new(2.0 + 0.1 * (k - 20) as f64, 1.0), 0.0);
        loc.on_odometry(k as f64 * 0.1, odom).unwrap();
    }
    let after = loc.estimate(Method::Rtls).unwrap();
    assert!(
        after.covariance[(0, 0)] > before + 0.04,
        "{before} -> {}",
        after.covariance[(0, 0)]
    );
    let kf_after = loc.estimate(Method::Kf).unwrap();
    assert!(kf_after.covariance[(0, 0)] > 0.04);
}

/// The simulator's landmark bearings for robot 0 now, as the node passes them on (the
/// default +-2 degree uniform error: standard deviation 2 / sqrt(3) degrees).
fn camera_frame(sim: &mut Sim) -> Vec<Bearing> {
    let (b, _) = sim.bearings(0);
    let lms = &sim.world().landmarks;
    b.iter()
        .map(|m| Bearing {
            landmark: Vector2::new(lms[m.landmark].x, lms[m.landmark].y),
            bearing: m.bearing,
            stddev: 2f64.to_radians() / 3f64.sqrt(),
        })
        .collect()
}

/// Runs the lab world with one robot driving a loop; returns the final errors (m) of RTLS,
/// KF and dead reckoning, and the RTLS error after every second.
fn lab_run(seed: u64, seconds: f64) -> (f64, f64, f64, Vec<f64>) {
    let world = World::embedded("lab").unwrap();
    assert!(world.landmarks.len() >= 3);
    let start = world.spawn_poses[0];
    let mut robot = RobotConfig::new("robot1", start);
    robot.laser = None;
    let mut sim = Sim::new(world, vec![robot], seed).unwrap();
    let cfg = LocalizerConfig {
        initial_yaw: start.2,
        ..LocalizerConfig::default()
    };
    let mut loc = Localizer::new(cfg).unwrap();
    let dt = 0.01;
    let mut trace = Vec::new();
    let steps = (seconds / dt) as usize;
    for k in 0..steps {
        // A loop that stays in the lab: forward with a slowly varying turn.
        let w = 0.35 * (k as f64 * dt * 0.2).sin() + 0.25;
        sim.set_command(0, Twist2 { v: 0.25, w }).unwrap();
        sim.step(dt);
        let t = sim.time();
        let odom = *sim.robots()[0].odometry.pose();
        loc.on_odometry(t, odom).unwrap();
        if k % 50 == 0 {
            let bearings = camera_frame(&mut sim);
            loc.on_bearings(t, &bearings).unwrap();
        }
        if k % 100 == 99 {
            let truth = sim.robots()[0].pose.translation.vector;
            let e = loc.estimate(Method::Rtls).unwrap();
            trace.push((e.map_from_base.translation.vector - truth).norm());
        }
    }
    let truth = sim.robots()[0].pose;
    let err = |m| {
        let e = loc.estimate(m).unwrap();
        (e.map_from_base.translation.vector - truth.translation.vector).norm()
    };
    let start_iso = Isometry2::new(Vector2::new(start.0, start.1), start.2);
    let dead = start_iso * *sim.robots()[0].odometry.pose();
    let dead_err = (dead.translation.vector - truth.translation.vector).norm();
    (err(Method::Rtls), err(Method::Kf), dead_err, trace)
}

#[test]
fn in_the_simulator_both_estimates_follow_the_robot() {
    // Measured (seeds 1-4): final errors 1.5-3.6 cm (RTLS), 0.8-1.7 cm (KF), dead reckoning
    // 10-35 cm; per-second RTLS errors at most 12 cm.
    let mut worst = (0.0f64, 0.0f64);
    let (mut sum_rtls, mut sum_dead) = (0.0, 0.0);
    for seed in 1..=4 {
        let (rtls, kf, dead, trace) = lab_run(seed, 60.0);
        let late = trace[5..].iter().cloned().fold(0.0, f64::max);
        assert!(
            late < 0.2,
            "seed {seed}: RTLS error up to {late:.3} m after 5 s: {trace:?}"
        );
        worst = (worst.0.max(rtls), worst.1.max(kf));
        sum_rtls += rtls;
        sum_dead += dead;
    }
    assert!(
        worst.0 < 0.1 && worst.1 < 0.1,
        "final errors RTLS/KF {worst:?}"
    );
    assert!(
        sum_dead > 3.0 * sum_rtls,
        "odometry alone drifts: {sum_dead} vs {sum_rtls}"
    );
}

#[test]
fn a_given_pose_restarts_both_estimators_with_the_right_heading() {
    // The odom frame at (3, 2), rotated by 0.4 rad; the localizer told 0 (and no heading
    // correction): on exact bearings its RTLS settles somewhere wrong.
    let map_from_odom = Isometry2::new(Vector2::new(3.0, 2.0), 0.4);
    let cfg = LocalizerConfig {
        initial_yaw: 0.0,
        heading_gain: 0.0,
        ..LocalizerConfig::default()
    };
    let mut loc = Localizer::new(cfg).unwrap();
    let no_odom = Localizer::new(LocalizerConfig::default())
        .unwrap()
        .set_pose(0.0, map_from_odom, nalgebra::Matrix3::identity());
    assert_eq!(no_odom, Err(multibot_localizer::Error::NoOdometry));
    let odom_at = |k: usize| {
        Isometry2::new(
            Vector2::new(0.05 * k as f64, 0.02 * k as f64),
            0.03 * k as f64,
        )
    };
    let run = |loc: &mut Localizer, ks: std::ops::Range<usize>| {
        for k in ks {
            let t = k as f64 * 0.1;
            loc.on_odometry(t, odom_at(k)).unwrap();
            if k % 2 == 0 {
                loc.on_bearings(t, &exact_bearings(&(map_from_odom * odom_at(k))))
                    .unwrap();
            }
        }
    };
    run(&mut loc, 0..20);
    let truth = map_from_odom * odom_at(19);
    let err = |loc: &Localizer, m| {
        loc.estimate(m)
            .map(|e| (e.map_from_base.translation.vector - truth.translation.vector).norm())
    };
    let wrong = err(&loc, Method::Rtls).unwrap();
    assert!(wrong > 0.1, "a 0.4 rad heading error: {wrong} m");
    // The true pose given (RViz's 2D Pose Estimate): the KF is there at once, with the
    // covariance given plus what the yaw's variance moves p0 by; RTLS starts again.
    let cov = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(0.01, 0.02, 0.001));
    loc.set_pose(1.9, truth, cov).unwrap();
    let kf = loc.estimate(Method::Kf).unwrap();
    assert!(err(&loc, Method::Kf).unwrap() < 1e-9);
    assert!((kf.map_from_base.rotation.angle() - truth.rotation.angle()).abs() < 1e-9);
    let d = (map_from_odom.rotation * odom_at(19).translation.vector).norm();
    assert!(
        kf.covariance[(0, 0)] + kf.covariance[(1, 1)] >= 0.03 + d * d * 0.001 - 1e-9,
        "{:?}",
        kf.covariance
    );
    assert!(!kf.degenerate && (kf.covariance[(2, 2)] - 0.001).abs() < 1e-12);
    assert!(loc.estimate(Method::Rtls).is_none(), "RTLS restarts");
    // With the heading right, RTLS solves exactly from the next bearings, the KF stays.
    run(&mut loc, 20..40);
    let truth39 = map_from_odom * odom_at(39);
    let e = loc.estimate(Method::Rtls).unwrap();
    assert!((e.map_from_base.translation.vector - truth39.translation.vector).norm() < 1e-6);
    let k = loc.estimate(Method::Kf).unwrap();
    assert!((k.map_from_base.translation.vector - truth39.translation.vector).norm() < 1e-3);
    // A pose at an older stamp in the history is composed with the odometry since.
    loc.set_pose(2.5, map_from_odom * odom_at(25), cov).unwrap();
    let k = loc.estimate(Method::Kf).unwrap();
    assert!((k.map_from_base.translation.vector - truth39.translation.vector).norm() < 1e-9);
    // Bad input changes nothing.
    let before = loc.estimate(Method::Kf);
    let nan = Isometry2::new(Vector2::new(f64::NAN, 0.0), 0.0);
    assert!(loc.set_pose(3.9, nan, cov).is_err());
    let mut negative = cov;
    negative[(1, 1)] = -1.0;
    assert!(loc.set_pose(3.9, truth39, negative).is_err());
    assert_eq!(loc.estimate(Method::Kf), before);
}

/// The office corridor as a robot of the main scenario drives it: east past the landmark at
/// (14.0, 7.3) at 0.3 m, to the east end, back west past (5.0, 8.7) at 0.25 m. Returns the
/// largest RTLS and KF errors (m) over the frames.
fn office_corridor_run(seed: u64, every: usize, cfg: LocalizerConfig) -> (f64, f64) {
    let world = World::embedded("office").unwrap();
    let mut robot = RobotConfig::new("robot1", (1.5, 8.0, 0.0));
    robot.laser = None;
    let mut sim = Sim::new(world, vec![robot], seed).unwrap();
    let mut loc = Localizer::new(cfg).unwrap();
    let waypoints = [
        (5.0, 8.0),
        (13.0, 7.6),
        (14.6, 7.6),
        (17.0, 8.0),
        (6.0, 8.45),
        (4.2, 8.45),
        (2.0, 8.0),
    ];
    let (mut target, mut k, dt) = (0, 0usize, 0.01);
    let mut worst = (0.0f64, 0.0f64);
    while target < waypoints.len() {
        assert!(k < 100_000, "the robot did not get round");
        let p = sim.robots()[0].pose;
        let (dx, dy) = (
            waypoints[target].0 - p.translation.x,
            waypoints[target].1 - p.translation.y,
        );
        if dx.hypot(dy) < 0.15 {
            target += 1;
            continue;
        }
        let err = multibot_localizer::wrap(dy.atan2(dx) - p.rotation.angle());
        let v = if err.abs() > 0.6 { 0.0 } else { 0.3 };
        let w = (2.0 * err).clamp(-1.0, 1.0);
        sim.set_command(0, Twist2 { v, w }).unwrap();
        sim.step(dt);
        k += 1;
        let t = sim.time();
        loc.on_odometry(t, *sim.robots()[0].odometry.pose())
            .unwrap();
        if k % every == 0 {
            let bearings = camera_frame(&mut sim);
            loc.on_bearings(t, &bearings).unwrap();
            let truth = sim.robots()[0].pose.translation.vector;
            let e = |m| {
                loc.estimate(m)
                    .map(|e| (e.map_from_base.translation.vector - truth).norm())
                    .unwrap_or(0.0)
            };
            worst = (worst.0.max(e(Method::Rtls)), worst.1.max(e(Method::Kf)));
        }
    }
    worst
}

#[test]
fn passing_a_landmark_at_arms_length_does_not_turn_the_heading_away() {
    // A bearing residual to a landmark 0.3 m away is mostly position error (5 cm is 10
    // degrees there), and with one or two landmarks in view heading and position errors
    // look alike. Taken as heading error at a fixed gain per frame, it turned the heading
    // and both estimates ran off (as in the main scenario): worst errors 28-6851 m (RTLS) and
    // 4.4-5.5 m (KF) on seeds 1-4 with bearings at 2 Hz, 4.3-513 m and 1.8-5.4 m at the
    // simulator's 10 Hz. With the heading and position told apart (`correct_heading`),
    // measured over seeds 1-6: worst 0.31-0.96 m at 2 Hz, 0.45-1.21 m at 10 Hz (the
    // corridor's one or two landmarks at a time leave the position along it to the odometry).
    for every in [50, 10] {
        for seed in 1..=4 {
            let (rtls, kf) = office_corridor_run(seed, every, LocalizerConfig::default());
            assert!(
                rtls < 2.0 && kf < 2.0,
                "seed {seed}, a frame every {every} steps of 10 ms: worst RTLS {rtls:.3} m, KF {kf:.3} m"
            );
        }
    }
}

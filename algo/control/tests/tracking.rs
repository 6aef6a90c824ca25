//! In-process path following on the dynamic model: cross-track bound on the paper's line,
//! stopping at the end, refusing bad paths, SFSMNN vs plain SMC chattering, determinism.

use multibot_control::tracking::{run_tracking, PaperPath, TrackingConfig, TrackingRun};
use multibot_control::{
    ControlError, ControllerConfig, ControllerKind, FollowerConfig, WheelLoopConfig,
};
use multibot_sim::dynamics::WheelParams;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn line(kind: ControllerKind, params: &WheelParams) -> TrackingRun {
    run_tracking(
        &PaperPath::Line.points(0.02),
        &WheelLoopConfig::for_kind(kind),
        params,
        &TrackingConfig::default(),
    )
    .unwrap()
}

#[test]
fn follows_the_line_within_bound_and_stops_at_the_end() {
    let nominal = WheelParams::default();
    let mut params = vec![nominal];
    for seed in 0..3 {
        params.push(nominal.randomized(0.3, &mut ChaCha8Rng::seed_from_u64(seed)));
    }
    let tol = FollowerConfig::default().goal_tolerance;
    for (i, p) in params.iter().enumerate() {
        let m = line(ControllerKind::Sfsmnn, p).metrics;
        // Starts 0.5 m off the path; after 5 s within 5 cm of y = x + 1 (measured ~2 cm).
        assert!(m.arrived, "params {i}: did not arrive in {} s", m.duration);
        assert!(
            m.max_cross_track < 0.05,
            "params {i}: {}",
            m.max_cross_track
        );
        assert!(
            m.rms_cross_track < 0.15,
            "params {i}: {}",
            m.rms_cross_track
        );
        // The follower declared arrival near the last point at about the creep speed (the
        // true speed differs from the odometry's by the wheel-radius error, up to 30 %).
        assert!(
            m.final_goal_distance < tol,
            "params {i}: {}",
            m.final_goal_distance
        );
        let creep = FollowerConfig::default().min_speed;
        assert!(
            m.final_speed.abs() < 1.3 * creep + 0.01,
            "params {i}: {}",
            m.final_speed
        );
    }
}

#[test]
fn the_robot_comes_to_rest_after_arrival() {
    // run_tracking ends at arrival; keep the loops on the stop reference for 3 s more.
    use multibot_control::tracking::{start_pose, Plant, PlantConfig};
    use multibot_control::{Feedback, FollowStatus, PathFollower, WheelTorqueLoop};
    let path = PaperPath::Line.points(0.02);
    let cfg = TrackingConfig::default();
    let mut follower = PathFollower::new(cfg.follower.clone()).unwrap();
    follower.set_path(&path).unwrap();
    let mut ctl = WheelTorqueLoop::new(WheelLoopConfig::default()).unwrap();
    let mut plant = Plant::new(
        WheelParams::default(),
        PlantConfig::default(),
        start_pose(&path, &cfg).unwrap(),
    )
    .unwrap();
    let mut fb = Feedback::default();
    let mut arrived_at = None;
    for k in 0..6000 {
        let out = follower.update(&plant.pose()).unwrap();
        if out.status == FollowStatus::Arrived && arrived_at.is_none() {
            arrived_at = Some(k);
        }
        if arrived_at.is_some_and(|a| k > a + 150) {
            break;
        }
        let effort = ctl.update(&out.reference, &fb, 0.02).unwrap();
        fb = plant.step(effort, 0.02).unwrap();
    }
    assert!(arrived_at.is_some());
    let end = path[path.len() - 1];
    let pose = plant.pose();
    let d = ((pose.x - end.0).powi(2) + (pose.y - end.1).powi(2)).sqrt();
    assert!(d < 0.12, "drifted {d} m from the goal");
    assert!(plant.wheels().twist(plant.params()).v.abs() < 0.005);
}

#[test]
fn bad_paths_are_refused() {
    let cfg = WheelLoopConfig::default();
    let p = WheelParams::default();
    let t = TrackingConfig::default();
    assert_eq!(
        run_tracking(&[], &cfg, &p, &t).unwrap_err(),
        ControlError::EmptyPath
    );
    assert_eq!(
        run_tracking(&[(0.0, 0.0), (f64::NAN, 1.0)], &cfg, &p, &t).unwrap_err(),
        ControlError::NonFinitePoint { index: 1 }
    );
}

#[test]
fn sfsmnn_chatters_less_than_plain_smc() {
    let p = WheelParams::default();
    let fuzzy = line(ControllerKind::Sfsmnn, &p).metrics;
    let smc = line(ControllerKind::Smc, &p).metrics;
    // Sign changes per second of both sliding variables (through the noise dead band) and
    // torque total variation (measured: SMC ~11 /s and ~8 N m/s, SFSMNN < 0.1 /s, ~0.4).
    assert!(
        smc.s_v_flips_per_s > 5.0 && smc.s_phi_flips_per_s > 5.0,
        "{smc:?}"
    );
    assert!(
        fuzzy.s_v_flips_per_s < 0.1 * smc.s_v_flips_per_s,
        "{fuzzy:?}"
    );
    assert!(
        fuzzy.s_phi_flips_per_s < 0.1 * smc.s_phi_flips_per_s,
        "{fuzzy:?}"
    );
    assert!(fuzzy.torque_tv_per_s < 0.2 * smc.torque_tv_per_s);
    // Tracking is no worse than 20 % behind.
    assert!(fuzzy.rms_cross_track < 1.2 * smc.rms_cross_track);
}

#[test]
fn tuning_cuts_chattering_of_oversized_singletons_in_closed_loop() {
    // Every initial singleton x4: fixed, the loops chatter; tuned, they settle.
    let scaled = |tuning: bool| {
        let mut cfg = WheelLoopConfig::default();
        for c in [&mut cfg.velocity, &mut cfg.azimuth] {
            if let ControllerConfig::Sfsmnn(s) = c {
                s.small *= 4.0;
                s.big *= 4.0;
                s.tuning = tuning;
            }
        }
        let path = PaperPath::Line.points(0.02);
        run_tracking(
            &path,
            &cfg,
            &WheelParams::default(),
            &TrackingConfig::default(),
        )
        .unwrap()
        .metrics
    };
    let (fixed, tuned) = (scaled(false), scaled(true));
    assert!(fixed.s_phi_flips_per_s > 5.0, "{fixed:?}");
    assert!(
        tuned.s_phi_flips_per_s < 0.2 * fixed.s_phi_flips_per_s,
        "{tuned:?}"
    );
    assert!(
        tuned.s_v_flips_per_s < 0.2 * fixed.s_v_flips_per_s,
        "{tuned:?}"
    );
    assert!(
        tuned.torque_tv_per_s < 0.2 * fixed.torque_tv_per_s,
        "{tuned:?}"
    );
}

#[test]
fn runs_are_deterministic() {
    let p = WheelParams::default().randomized(0.3, &mut ChaCha8Rng::seed_from_u64(7));
    let a = line(ControllerKind::Sfsmnn, &p);
    let b = line(ControllerKind::Sfsmnn, &p);
    assert_eq!(a.metrics, b.metrics);
    assert_eq!(a.trace.len(), b.trace.len());
    assert_eq!(a.trace.last(), b.trace.last());
}

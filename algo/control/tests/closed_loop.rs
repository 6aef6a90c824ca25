//! Closed loops on the simulator's dynamic model: convergence over randomised physical
//! parameters and teleop through the torque loop.

use multibot_control::tracking::{run_reference, PlantConfig, ReferenceSample};
use multibot_control::{
    wrap_angle, ControllerKind, MotionReference, TeleopReference, WheelLoopConfig,
};
use multibot_sim::dynamics::WheelParams;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const DT: f64 = 0.02;

/// Plant measurement model with the odometry calibrated to the true wheels (this test is
/// about the loops, not about odometry bias).
fn calibrated(p: &WheelParams) -> PlantConfig {
    PlantConfig {
        odometry_wheel_radius: p.wheel_radius,
        odometry_half_track: p.half_track,
        ..PlantConfig::default()
    }
}

fn step_response(kind: ControllerKind, params: &WheelParams) -> Vec<ReferenceSample> {
    let reference = MotionReference {
        v: 0.3,
        azimuth: 1.0,
        yaw_rate: 0.0,
    };
    run_reference(
        &WheelLoopConfig::for_kind(kind),
        params,
        &calibrated(params),
        DT,
        10.0,
        |_, _| reference,
    )
    .unwrap()
}

/// (max |v|, max |w|, max |v - 0.3| and max |azimuth - 1| over the last 2 s, |mean v - 0.3|
/// over the last 2 s).
fn summary(trace: &[ReferenceSample]) -> (f64, f64, f64, f64, f64) {
    let tail: Vec<_> = trace.iter().filter(|s| s.t > 8.0).collect();
    let max = |f: &dyn Fn(&ReferenceSample) -> f64, set: &[&ReferenceSample]| {
        set.iter().map(|s| f(s)).fold(0.0f64, f64::max)
    };
    let all: Vec<_> = trace.iter().collect();
    (
        max(&|s| s.v.abs(), &all),
        max(&|s| s.yaw_rate.abs(), &all),
        max(&|s| (s.v - 0.3).abs(), &tail),
        max(&|s| wrap_angle(s.azimuth - 1.0).abs(), &tail),
        (tail.iter().map(|s| s.v).sum::<f64>() / tail.len() as f64 - 0.3).abs(),
    )
}

#[test]
fn smooth_loops_converge_on_randomised_plants() {
    // Step to 0.3 m/s and 1 rad azimuth from rest; +-30 % on every physical parameter.
    for seed in 0..6 {
        let params = WheelParams::default().randomized(0.3, &mut ChaCha8Rng::seed_from_u64(seed));
        for kind in [ControllerKind::Sfsmnn, ControllerKind::Pid] {
            let (v_max, w_max, ev, ephi, _) = summary(&step_response(kind, &params));
            let tag = format!("{} seed {seed}", kind.name());
            // Bounded: no overshoot beyond 0.45 m/s, no spin.
            assert!(v_max < 0.45 && w_max < 3.0, "{tag}: v {v_max} w {w_max}");
            // Converged within 8 s: speed within 1 cm/s (encoder quantisation is ~3 mm/s)
            // and azimuth within 0.02 rad.
            assert!(ev < 0.01, "{tag}: speed error {ev}");
            assert!(ephi < 0.02, "{tag}: azimuth error {ephi}");
        }
    }
}

#[test]
fn plain_smc_is_stable_but_chatters_around_the_reference() {
    for seed in 0..3 {
        let params = WheelParams::default().randomized(0.3, &mut ChaCha8Rng::seed_from_u64(seed));
        let trace = step_response(ControllerKind::Smc, &params);
        let (v_max, w_max, ev, ephi, mean_ev) = summary(&trace);
        assert!(
            v_max < 0.5 && w_max < 3.0,
            "seed {seed}: v {v_max} w {w_max}"
        );
        // Converges on average, with a switching ripple.
        assert!(mean_ev < 0.02, "seed {seed}: mean speed error {mean_ev}");
        assert!(ephi < 0.05, "seed {seed}: azimuth error {ephi}");
        assert!(
            ev > 0.01,
            "seed {seed}: expected a visible ripple, got {ev}"
        );
    }
}

#[test]
fn teleop_commands_are_tracked_through_the_torque_loop() {
    let params = WheelParams::default().randomized(0.3, &mut ChaCha8Rng::seed_from_u64(42));
    let mut teleop = TeleopReference::new(0.5).unwrap();
    let trace = run_reference(
        &WheelLoopConfig::default(),
        &params,
        &calibrated(&params),
        DT,
        10.0,
        |_, fb| teleop.update(0.2, 0.5, fb.azimuth, DT).unwrap(),
    )
    .unwrap();
    let tail: Vec<_> = trace.iter().filter(|s| s.t > 6.0).collect();
    let mean = |f: &dyn Fn(&ReferenceSample) -> f64| {
        tail.iter().map(|s| f(s)).sum::<f64>() / tail.len() as f64
    };
    let (v, w) = (mean(&|s| s.v), mean(&|s| s.yaw_rate));
    assert!((v - 0.2).abs() < 0.01, "v {v}");
    assert!((w - 0.5).abs() < 0.02, "w {w}");
}

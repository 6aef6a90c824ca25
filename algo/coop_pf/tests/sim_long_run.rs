//! In-process with the simulator: a low-level robot driven around the lab for a long run,
//! observed by a high-level one, through the team API. Its estimate stays near the truth
//! while its odometry alone drifts far away.

use multibot_coop_pf::{Measurement, Pose2, PoseEstimate, RelativeObservation, Team, TeamConfig};
use multibot_sim::drive::Twist2;
use multibot_sim::odometry::OdometryNoise;
use multibot_sim::sensors::RelativeSensor;
use multibot_sim::sim::{RobotConfig, Sim};
use multibot_sim::World;
use nalgebra::Isometry2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn pose_of(iso: &Isometry2<f64>) -> Pose2 {
    Pose2::new(iso.translation.x, iso.translation.y, iso.rotation.angle())
}

#[test]
fn estimate_stays_bounded_while_odometry_drifts() {
    let mut hi = RobotConfig::new("r1", (2.5, 2.5, 0.0));
    hi.relative = Some(RelativeSensor::default());
    let mut lo = RobotConfig::new("r2", (1.0, 1.0, 0.0));
    // Poor odometry: 10 cm per metre, 3 degrees per 45 degrees.
    lo.odometry = OdometryNoise {
        translation_stddev_per_m: 0.10,
        rotation_stddev_per_45deg: 3f64.to_radians(),
    };
    for c in [&mut hi, &mut lo] {
        c.laser = None;
        c.bearings = None;
    }
    let sensor = RelativeSensor::default();
    let mut sim = Sim::new(World::embedded("lab").unwrap(), vec![hi, lo], 42).unwrap();
    let mut cfg = TeamConfig::default();
    // Match the filter's motion noise to this odometry, with the usual 1.5x margin.
    cfg.filter.motion.alpha_trans_per_m = 0.15f64.powi(2);
    cfg.filter.motion.alpha_rot_per_rad =
        (4.5f64.to_radians()).powi(2) / std::f64::consts::FRAC_PI_4;
    let mut team = Team::new(cfg, ChaCha8Rng::seed_from_u64(3)).unwrap();
    team.add_high_level("r1").unwrap();
    team.add_low_level(
        "r2",
        Some(PoseEstimate::with_stddevs(
            Pose2::new(1.1, 0.9, 0.1),
            0.2,
            0.2,
            0.2,
        )),
    )
    .unwrap();
    // r2 drives a circle of radius 1.2 m around the centre (0.3 m/s), r1 turns in place.
    sim.set_command(0, Twist2 { v: 0.0, w: 0.3 }).unwrap();
    let (mut worst, mut odo_worst, mut sq, mut count) = (0.0f64, 0.0f64, 0.0, 0usize);
    let start = pose_of(&sim.robots()[1].pose);
    let steps = 1200; // 600 s at 2 Hz
    for k in 0..steps {
        // Steer r2 onto the circle around (2.5, 2.5): tangent heading plus a radial term.
        for _ in 0..10 {
            let p = pose_of(&sim.robots()[1].pose);
            let (dx, dy) = (p.x - 2.5, p.y - 2.5);
            let r = dx.hypot(dy);
            let tangent = dy.atan2(dx) + std::f64::consts::FRAC_PI_2;
            let want = tangent + (r - 1.2).clamp(-0.5, 0.5);
            let w = (2.0 * multibot_coop_pf::wrap_angle(want - p.theta)).clamp(-1.0, 1.0);
            sim.set_command(1, Twist2 { v: 0.3, w }).unwrap();
            sim.step(0.05);
        }
        let t = sim.time();
        let r1 = pose_of(&sim.robots()[0].pose);
        team.high_level_pose("r1", t, PoseEstimate::with_stddevs(r1, 0.01, 0.01, 0.01))
            .unwrap();
        team.odometry("r2", t, pose_of(sim.robots()[1].odometry.pose()))
            .unwrap();
        for o in sim.relative(0) {
            let m = Measurement {
                range: o.range,
                bearing: o.bearing,
                range_stddev: sensor.range_stddev,
                bearing_stddev: sensor.bearing_stddev,
            };
            let obs = RelativeObservation {
                observer: "r1".into(),
                target: "r2".into(),
                stamp: t,
                measurement: m,
            };
            team.observe(&obs).unwrap();
        }
        let truth = pose_of(&sim.robots()[1].pose);
        let est = team.estimate("r2").unwrap().unwrap();
        let odo = start.compose(&pose_of(sim.robots()[1].odometry.pose()));
        if k >= 20 {
            let e = est.mean.distance(&truth);
            worst = worst.max(e);
            sq += e * e;
            count += 1;
        }
        odo_worst = odo_worst.max(odo.distance(&truth));
    }
    assert_eq!(
        sim.robots()[1].collisions,
        0,
        "the circle stays clear of walls"
    );
    // Bounds after the first 10 s (range noise 5 cm, bearing 2 deg at 1.2 m ~ 4 cm): RMS
    // error 8 cm (measured 5.6 cm), worst single step 25 cm (measured 19 cm).
    let rms = (sq / count as f64).sqrt();
    eprintln!("filter RMS {rms:.4} m, worst {worst:.3} m; odometry worst {odo_worst:.3} m");
    assert!(rms < 0.08, "filter RMS error {rms:.3} m");
    assert!(worst < 0.25, "worst filter error {worst:.3} m");
    assert!(odo_worst > 0.5, "odometry drifted only {odo_worst:.3} m");
    assert_eq!(team.reinitialisations("r2").unwrap(), 0);
}

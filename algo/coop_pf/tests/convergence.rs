//! Seeded convergence on simple geometries, and divergence recovery.

use multibot_coop_pf::observation::range_bearing;
use multibot_coop_pf::{
    Algorithm, FilterConfig, Geometry, Measurement, Observation, Outcome, ParticleFilter, Pose2,
    PoseEstimate,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

const ALGS: [Algorithm; 3] = [Algorithm::Pf, Algorithm::PsoPf, Algorithm::PdpsoPf];
const RANGE_SD: f64 = 0.05;
const BEARING_SD: f64 = 0.035; // 2 degrees

/// A noisy observation of `target` by `observer` (the filter's robot is the target).
fn seen_by(observer: Pose2, target: Pose2, rng: &mut ChaCha8Rng) -> Observation {
    let (r, b) = range_bearing(&observer, target.x, target.y);
    let n: f64 = StandardNormal.sample(rng);
    let m: f64 = StandardNormal.sample(rng);
    Observation {
        measurement: Measurement {
            range: r + RANGE_SD * n,
            bearing: b + BEARING_SD * m,
            range_stddev: RANGE_SD,
            bearing_stddev: BEARING_SD,
        },
        geometry: Geometry::SeenBy(PoseEstimate::with_stddevs(observer, 0.005, 0.005, 0.002)),
    }
}

/// A noisy observation of `other` (high-level, known) by the filter's robot at `me`.
fn saw(me: Pose2, other: Pose2, rng: &mut ChaCha8Rng) -> Observation {
    let (r, b) = range_bearing(&me, other.x, other.y);
    let n: f64 = StandardNormal.sample(rng);
    let m: f64 = StandardNormal.sample(rng);
    Observation {
        measurement: Measurement {
            range: r + RANGE_SD * n,
            bearing: b + BEARING_SD * m,
            range_stddev: RANGE_SD,
            bearing_stddev: BEARING_SD,
        },
        geometry: Geometry::Saw(PoseEstimate::with_stddevs(other, 0.005, 0.005, 0.002)),
    }
}

#[test]
fn static_robot_seen_from_two_positions_converges() {
    // Truth (2.5, 2.0); observer first at (0.5, 0.5) then at (4.5, 1.0), ten observations
    // each; prior 0.5 m off with 0.5 m spread. Bound: 12 cm position error in every seed
    // (from 0.58 m at the start). The fused measurement noise after 20 observations is
    // ~2 cm per axis: 100 particles against a 0.5 m prior are ~9 cm apart, and a robot
    // standing still gets no motion noise, so the filters settle 1-8 cm off (measured).
    let truth = Pose2::new(2.5, 2.0, 0.3);
    for alg in ALGS {
        for seed in 0..5 {
            let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
            let mut f = ParticleFilter::new(FilterConfig::with(alg, 100)).unwrap();
            let prior = PoseEstimate::with_stddevs(Pose2::new(2.9, 1.7, 0.0), 0.5, 0.5, 0.5);
            f.init_gaussian(&prior, &mut rng).unwrap();
            for k in 0..20 {
                let observer = if k < 10 {
                    Pose2::new(0.5, 0.5, 0.2)
                } else {
                    Pose2::new(4.5, 1.0, 2.5)
                };
                f.predict(&Pose2::default(), &mut rng).unwrap();
                let r = f
                    .update(&seen_by(observer, truth, &mut rng), &mut rng)
                    .unwrap();
                assert_ne!(
                    r.outcome,
                    Outcome::Reinitialised,
                    "{alg:?} seed {seed} step {k}"
                );
            }
            let e = f.estimate().unwrap();
            let err = e.mean.distance(&truth);
            assert!(err < 0.12, "{alg:?} seed {seed}: error {err:.3} m");
        }
    }
}

#[test]
fn observing_high_level_robots_recovers_position_and_heading() {
    // The low-level robot observes a high-level one at two places in turn; no prior (the
    // first observation initialises on the ring). Its heading enters the bearing, so both
    // position and heading converge. Bounds: 4 degrees; position 10 cm for the swarm
    // filters, 30 cm for the plain PF, which stays impoverished from the wide ring cloud
    // (measured: up to 7 cm and 27 cm).
    let me = Pose2::new(2.0, 2.5, -2.0);
    let others = [Pose2::new(0.5, 0.5, 0.0), Pose2::new(4.0, 4.5, 1.0)];
    for alg in ALGS {
        for seed in 0..3 {
            let mut rng = ChaCha8Rng::seed_from_u64(200 + seed);
            let mut cfg = FilterConfig::with(alg, 300);
            cfg.divergence.misses = 100; // the ring cloud is wide at first
            let mut f = ParticleFilter::new(cfg).unwrap();
            let first = f.update(&saw(me, others[0], &mut rng), &mut rng).unwrap();
            assert_eq!(first.outcome, Outcome::Initialised);
            for k in 0..40 {
                f.predict(&Pose2::default(), &mut rng).unwrap();
                f.update(&saw(me, others[(k / 2) % 2], &mut rng), &mut rng)
                    .unwrap();
            }
            let e = f.estimate().unwrap();
            let err = e.mean.distance(&me);
            let herr = multibot_coop_pf::wrap_angle(e.mean.theta - me.theta).abs();
            let bound = if alg == Algorithm::Pf { 0.3 } else { 0.1 };
            assert!(err < bound, "{alg:?} seed {seed}: position error {err:.3}");
            assert!(
                herr < 4f64.to_radians(),
                "{alg:?} seed {seed}: heading error {herr:.3}"
            );
        }
    }
}

#[test]
fn a_filter_started_far_away_recovers_and_reports_it() {
    let truth = Pose2::new(1.0, 4.0, 0.0);
    let observer = Pose2::new(3.0, 3.0, 0.0);
    for alg in ALGS {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut f = ParticleFilter::new(FilterConfig::with(alg, 100)).unwrap();
        // Confidently wrong: 3 m away with 5 cm spread.
        let prior = PoseEstimate::with_stddevs(Pose2::new(4.0, 1.0, 0.0), 0.05, 0.05, 0.05);
        f.init_gaussian(&prior, &mut rng).unwrap();
        let mut outcomes = Vec::new();
        for _ in 0..15 {
            f.predict(&Pose2::default(), &mut rng).unwrap();
            outcomes.push(
                f.update(&seen_by(observer, truth, &mut rng), &mut rng)
                    .unwrap(),
            );
        }
        let first = outcomes
            .iter()
            .position(|r| r.outcome == Outcome::Reinitialised)
            .unwrap_or_else(|| panic!("{alg:?}: no re-initialisation: {outcomes:?}"));
        // Misses counted 1, 2, then the third triggers (default `misses` = 3).
        assert_eq!(first, 2, "{alg:?}");
        assert_eq!(outcomes[0].misses, 1);
        assert_eq!(outcomes[1].misses, 2);
        assert!(outcomes[first + 1..]
            .iter()
            .all(|r| r.outcome == Outcome::Updated));
        let err = f.estimate().unwrap().mean.distance(&truth);
        assert!(err < 0.05, "{alg:?}: error after recovery {err:.3} m");
    }
}

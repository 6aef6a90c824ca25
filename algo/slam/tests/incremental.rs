//! Incremental updates (`Incremental`) and the incremental start
//! (`PoseGraph::initialize_incremental`): known optima, how often the batch step runs, the
//! gate, landmarks, and the case where a batch solve from odometry misses the optimum.

use multibot_slam::*;
use nalgebra::{Matrix2, Vector2};
use rand::{Rng, SeedableRng};

fn opt() -> OptimizerConfig {
    OptimizerConfig {
        max_iterations: 100,
        kernel: RobustKernel::None,
        ..OptimizerConfig::default()
    }
}

/// The nodes of `full` added to an empty graph one at a time (each from its odometry edge),
/// with every edge whose later end it is, through `Incremental`; the batch reasons seen.
fn replay(full: &PoseGraph, cfg: IncrementalConfig) -> (PoseGraph, Vec<Option<BatchReason>>) {
    let mut g = PoseGraph::new();
    g.add_node(full.poses()[0]).unwrap();
    g.set_fixed(0, true).unwrap();
    let mut inc = Incremental::new(cfg, &g).unwrap();
    let mut reasons = Vec::new();
    for k in 1..full.len() {
        let edges: Vec<_> = full
            .edges()
            .iter()
            .filter(|e| e.from.max(e.to) == k)
            .collect();
        let guess = edges
            .iter()
            .find(|e| e.from == k - 1 && e.to == k)
            .map(|e| g.poses()[k - 1] * e.measurement)
            .unwrap();
        g.add_node(guess).unwrap();
        for e in edges {
            let id = g
                .add_edge(e.from, e.to, e.measurement, e.information, e.kind)
                .unwrap();
            g.set_robust(id, e.robust).unwrap();
        }
        reasons.push(inc.update(&mut g).unwrap().batch);
    }
    inc.finish(&mut g).unwrap();
    (g, reasons)
}

#[test]
fn replayed_graph_ends_at_the_batch_optimum_with_few_batch_steps() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(4);
    let m = manhattan(
        &ManhattanConfig {
            nodes: 1000,
            ..ManhattanConfig::default()
        },
        &mut rng,
    )
    .unwrap();
    let mut batch = m.graph.clone();
    batch.set_fixed(0, true).unwrap();
    let optimum = batch.optimize(&opt()).unwrap().final_cost;
    let (mut g, reasons) = replay(&m.graph, IncrementalConfig::default());
    let cost = g.total_cost(RobustKernel::None);
    let gated = reasons
        .iter()
        .filter(|r| **r == Some(BatchReason::Gate))
        .count();
    let periodic = reasons
        .iter()
        .filter(|r| **r == Some(BatchReason::Periodic))
        .count();
    println!(
        "optimum {optimum:.3}, replayed {cost:.3}; {gated} gated, {periodic} periodic batch steps"
    );
    assert!(
        (cost - optimum).abs() <= 1e-3 * optimum,
        "{cost} vs {optimum}"
    );
    // Most updates are local: batch steps on a small share of the 999 updates.
    assert!(gated + periodic < 200, "{gated} + {periodic}");
    assert!((1..=10).contains(&periodic), "{periodic}");
    // The replay and the batch solve reach the same estimate.
    let (rms, _) = rms_error(g.poses(), batch.poses());
    assert!(rms < 1e-3, "rms {rms}");
    // Nothing left to gain: LM from the replayed estimate moves it by little.
    let after = g.optimize(&opt()).unwrap().final_cost;
    assert!((cost - after) <= 1e-3 * optimum);
}

#[test]
fn a_closure_the_new_node_cannot_satisfy_alone_forces_a_batch_step() {
    // A square loop whose last edge closes on the first node with a 2 m disagreement: the
    // new node, refined alone, cannot satisfy both its odometry and the closure.
    let info = nalgebra::Matrix3::identity() * 100.0;
    let mut full = PoseGraph::new();
    let steps = [
        Se2::new(
            nalgebra::Vector2::new(5.0, 0.0),
            std::f64::consts::FRAC_PI_2,
        ),
        Se2::new(
            nalgebra::Vector2::new(5.0, 0.0),
            std::f64::consts::FRAC_PI_2,
        ),
        Se2::new(
            nalgebra::Vector2::new(5.0, 0.0),
            std::f64::consts::FRAC_PI_2,
        ),
    ];
    let mut p = Se2::identity();
    full.add_node(p).unwrap();
    for (k, s) in steps.iter().enumerate() {
        p *= s;
        full.add_node(p).unwrap();
        full.add_edge(k, k + 1, *s, info, EdgeKind::Odometry)
            .unwrap();
    }
    // Node 3 is at (0, 5); the closure says node 0 is 7 m from it, not 5.
    let closure = Se2::new(
        nalgebra::Vector2::new(7.0, 0.0),
        std::f64::consts::FRAC_PI_2,
    );
    full.add_edge(3, 0, closure, info, EdgeKind::LoopClosure)
        .unwrap();
    let (_, reasons) = replay(&full, IncrementalConfig::default());
    assert_eq!(
        reasons.last().unwrap(),
        &Some(BatchReason::Gate),
        "{reasons:?}"
    );
    assert!(reasons[..reasons.len() - 1].iter().all(|r| r.is_none()));
}

#[test]
fn incremental_start_reaches_the_optimum_where_lm_from_odometry_stops_short() {
    // 1500 poses with 0.1 rad of heading noise per step (the rotation-first test's case):
    // LM from the composed odometry stops at several times the optimum.
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    let m = manhattan(
        &ManhattanConfig {
            nodes: 1500,
            rotation_stddev: 0.1,
            ..ManhattanConfig::default()
        },
        &mut rng,
    )
    .unwrap();
    let mut best = m.graph.clone();
    for (i, t) in m.truth.iter().enumerate() {
        best.set_pose(i, *t).unwrap();
    }
    let optimum = best.optimize(&opt()).unwrap().final_cost;
    let mut odo = m.graph.clone();
    let odo_cost = odo.optimize(&opt()).unwrap().final_cost;
    let mut inc = m.graph.clone();
    let start = inc
        .initialize_incremental(&IncrementalConfig::default())
        .unwrap();
    let inc_cost = inc.optimize(&opt()).unwrap().final_cost;
    println!(
        "optimum {optimum:.1}; LM from odometry {odo_cost:.1}; incremental start ({} batch steps, {} gated) then LM {inc_cost:.1}",
        start.batches, start.gated
    );
    assert!(odo_cost > 2.0 * optimum, "the case is hard for LM");
    assert!(inc_cost <= optimum * 1.001, "{inc_cost} vs {optimum}");
}

#[test]
fn incremental_start_with_landmarks_places_them_from_corrected_poses() {
    // A robot on a circle of 20 m radius, three laps, seeing landmarks within 8 m; exact
    // measurements, so the optimum is the truth (cost 0). The file's estimates: odometry
    // with a heading error of 0.02 rad per step composed (the poses spiral off) and every
    // landmark at the origin.
    let mut rng = rand::rngs::StdRng::seed_from_u64(9);
    let marks: Vec<Vector2<f64>> = (0..40)
        .map(|_| {
            let a = rng.random_range(0.0..std::f64::consts::TAU);
            let r = rng.random_range(14.0..26.0);
            Vector2::new(r * a.cos(), r * a.sin())
        })
        .collect();
    let n = 3 * 120;
    let truth: Vec<Se2> = (0..n)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 120.0;
            Se2::new(
                Vector2::new(20.0 * a.cos(), 20.0 * a.sin()),
                a + std::f64::consts::FRAC_PI_2,
            )
        })
        .collect();
    let mut g = PoseGraph::new();
    let info = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(1e4, 1e4, 1e5));
    let mut drift = truth[0];
    g.add_node(drift).unwrap();
    g.set_fixed(0, true).unwrap();
    for k in 1..n {
        let z = truth[k - 1].inverse() * truth[k];
        drift = drift * z * Se2::new(Vector2::zeros(), 0.02);
        g.add_node(drift).unwrap();
        g.add_edge(k - 1, k, z, info, EdgeKind::Odometry).unwrap();
    }
    let ids: Vec<_> = marks
        .iter()
        .map(|_| g.add_point(Vector2::zeros()).unwrap())
        .collect();
    let mut observations = 0;
    for (k, t) in truth.iter().enumerate() {
        for (l, m) in marks.iter().enumerate() {
            let local = t.inverse() * nalgebra::Point2::from(*m);
            if local.coords.norm() < 8.0 {
                g.add_point_edge(k, ids[l], local.coords, Matrix2::identity() * 100.0)
                    .unwrap();
                observations += 1;
            }
        }
    }
    assert!(observations > 300);
    let start_cost = g.total_cost(RobustKernel::None);
    g.initialize_incremental(&IncrementalConfig::default())
        .unwrap();
    let init_cost = g.total_cost(RobustKernel::None);
    let after = g.optimize(&opt()).unwrap().final_cost;
    let (rms, _) = rms_error(g.poses(), &truth);
    println!("cost {start_cost:.3e} -> start {init_cost:.3e} -> LM {after:.3e}; rms {rms:.2e} m");
    assert!(init_cost < 1e-6 * start_cost);
    assert!(after < 1e-6, "{after}");
    assert!(rms < 1e-4, "rms {rms}");
}

#[test]
fn bad_incremental_parameters_are_refused_by_name() {
    let g = PoseGraph::new();
    for (cfg, name) in [
        (
            IncrementalConfig {
                batch_every: 0,
                ..IncrementalConfig::default()
            },
            "batch_every",
        ),
        (
            IncrementalConfig {
                chi2_gate: f64::NAN,
                ..IncrementalConfig::default()
            },
            "chi2_gate",
        ),
    ] {
        let e = Incremental::new(cfg, &g).unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
    }
}

#[test]
fn auto_start_picks_by_the_graph_and_solves_the_hard_case() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    let m = manhattan(
        &ManhattanConfig {
            nodes: 1500,
            rotation_stddev: 0.1,
            ..ManhattanConfig::default()
        },
        &mut rng,
    )
    .unwrap();
    let mut g = m.graph.clone();
    assert_eq!(Start::Auto.resolve(&g), Start::RotationFirst);
    let rep = g.solve(Start::Auto, &opt()).unwrap();
    assert_eq!(rep.start, Start::RotationFirst);
    // The optimum of this graph (LM from the truth): 1545.4, see the test above.
    assert!(
        rep.optimize.final_cost < 1546.0,
        "{}",
        rep.optimize.final_cost
    );
    assert!(rep.start_cost > rep.optimize.final_cost);
    // A chain: the composed odometry is the optimum, nothing to initialise.
    let mut chain = PoseGraph::new();
    chain.add_node(Se2::identity()).unwrap();
    chain.add_node(Se2::identity()).unwrap();
    chain
        .add_edge(
            0,
            1,
            Se2::new(Vector2::new(1.0, 0.0), 0.0),
            nalgebra::Matrix3::identity(),
            EdgeKind::Odometry,
        )
        .unwrap();
    assert_eq!(Start::Auto.resolve(&chain), Start::Current);
    // Landmarks: the incremental start.
    let p = chain.add_point(Vector2::zeros()).unwrap();
    chain
        .add_point_edge(1, p, Vector2::new(1.0, 0.0), Matrix2::identity())
        .unwrap();
    assert_eq!(Start::Auto.resolve(&chain), Start::Incremental);
    assert_eq!(Start::Current.resolve(&chain), Start::Current);
}

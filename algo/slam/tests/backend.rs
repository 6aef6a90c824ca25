//! Back-end checks: known optimum, dense reference solve, marginals against the dense
//! inverse, robust kernel against a forced outlier, g2o round trip; g2o, TORO and iSAM files
//! written and read back (and optimised to the known optimum), bad and truncated files.

use multibot_slam::se2::{pose, relative_error, to_vector};
use multibot_slam::*;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn small(nodes: usize, seed: u64) -> ManhattanGraph {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cfg = ManhattanConfig {
        nodes,
        min_loop_separation: 4,
        loop_probability: 0.8,
        ..Default::default()
    };
    manhattan(&cfg, &mut rng).unwrap()
}

/// Dense information matrix and gradient over nodes 1.. (node 0 is the gauge), assembled
/// independently of the library's sparse code.
fn dense_system(g: &PoseGraph) -> (DMatrix<f64>, DVector<f64>) {
    let n = 3 * (g.len() - 1);
    let mut h = DMatrix::zeros(n, n);
    let mut b = DVector::zeros(n);
    for e in g.edges() {
        let (err, ja, jb) = relative_error(&g.poses()[e.from], &g.poses()[e.to], &e.measurement);
        let blocks = [(e.from, ja), (e.to, jb)];
        for &(i, ji) in &blocks {
            if i == 0 {
                continue;
            }
            let bi = ji.transpose() * e.information * err;
            for r in 0..3 {
                b[3 * (i - 1) + r] += bi[r];
            }
            for &(j, jj) in &blocks {
                if j == 0 {
                    continue;
                }
                let hij = ji.transpose() * e.information * jj;
                for r in 0..3 {
                    for c in 0..3 {
                        h[(3 * (i - 1) + r, 3 * (j - 1) + c)] += hij[(r, c)];
                    }
                }
            }
        }
    }
    (h, b)
}

#[test]
fn noise_free_graph_reaches_the_known_optimum() {
    let m = small(60, 1);
    let mut g = PoseGraph::new();
    for (k, t) in m.truth.iter().enumerate() {
        // Perturbed start: 0.2 m and 0.1 rad off.
        let off = if k == 0 { 0.0 } else { 1.0 };
        g.add_node(t * pose(0.2 * off, -0.1 * off, 0.1 * off))
            .unwrap();
    }
    for e in m.graph.edges() {
        let z = m.truth[e.from].inverse() * m.truth[e.to];
        g.add_edge(e.from, e.to, z, e.information, e.kind).unwrap();
    }
    let rep = g.optimize(&OptimizerConfig::default()).unwrap();
    assert!(rep.final_cost < 1e-12, "{rep:?}");
    let (pos, rot) = rms_error(g.poses(), &m.truth);
    assert!(pos < 1e-8 && rot < 1e-8, "{pos} {rot}");
}

#[test]
fn optimizer_matches_a_dense_gauss_newton() {
    let m = small(80, 2);
    let mut sparse = m.graph.clone();
    sparse
        .optimize(&OptimizerConfig {
            relative_tolerance: 1e-14,
            ..Default::default()
        })
        .unwrap();
    // Dense Gauss-Newton from the same start.
    let mut dense = m.graph.clone();
    for _ in 0..20 {
        let (h, b) = dense_system(&dense);
        let dx = h.cholesky().unwrap().solve(&(-b));
        for k in 1..dense.len() {
            let v = to_vector(&dense.poses()[k])
                + Vector3::new(dx[3 * k - 3], dx[3 * k - 2], dx[3 * k - 1]);
            dense.set_pose(k, pose(v.x, v.y, v.z)).unwrap();
        }
    }
    for k in 0..dense.len() {
        let d = to_vector(&(dense.poses()[k].inverse() * sparse.poses()[k]));
        assert!(d.norm() < 1e-7, "node {k}: {d}");
    }
    // And the optimum is much closer to the truth than the odometry start.
    assert!(rms_error(sparse.poses(), &m.truth).0 < 0.5 * rms_error(m.graph.poses(), &m.truth).0);
}

#[test]
fn marginals_match_the_dense_inverse() {
    let m = small(70, 3);
    let mut g = m.graph.clone();
    g.optimize(&OptimizerConfig::default()).unwrap();
    let (h, _) = dense_system(&g);
    let cov = h.try_inverse().unwrap();
    let rel = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-9 * scale;
    let scale = cov.abs().max();
    for k in [1usize, 17, 40, 69] {
        let s = g.marginal(k).unwrap();
        for r in 0..3 {
            for c in 0..3 {
                let want = cov[(3 * (k - 1) + r, 3 * (k - 1) + c)];
                assert!(
                    rel(s[(r, c)], want, want.abs().max(1e-3 * scale)),
                    "node {k} ({r},{c}): {} vs {want}",
                    s[(r, c)]
                );
            }
        }
    }
    let joint = g.joint_marginal(&[5, 60]).unwrap();
    for r in 0..3 {
        for c in 0..3 {
            let want = cov[(3 * 4 + r, 3 * 59 + c)];
            assert!(rel(joint[(r, 3 + c)], want, scale), "cross ({r},{c})");
        }
    }
    // The gauge node has zero covariance; the batch query agrees with the single one.
    assert_eq!(g.marginal(0).unwrap(), Matrix3::zeros());
    let many = g.marginals(&[17, 40]).unwrap();
    assert!((many[0] - g.marginal(17).unwrap()).abs().max() < 1e-15 * scale.max(1.0) + 1e-18);
}

#[test]
fn prior_only_graph_predicts_growing_covariance() {
    // The planner's use: a prior at the current estimate, odometry along a plan.
    let mut g = PoseGraph::new();
    let noise = OdometryNoiseModel::default();
    let a = g.add_node(pose(0.0, 0.0, 0.0)).unwrap();
    g.add_prior(a, pose(0.0, 0.0, 0.0), Matrix3::identity() * 1e4)
        .unwrap();
    let step = pose(0.5, 0.0, 0.0);
    let mut prev = a;
    for k in 1..=10 {
        let n = g.add_node(pose(0.5 * k as f64, 0.0, 0.0)).unwrap();
        g.add_edge(prev, n, step, noise.information(&step), EdgeKind::Odometry)
            .unwrap();
        prev = n;
    }
    let c5 = g.marginal(5).unwrap();
    let c10 = g.marginal(10).unwrap();
    assert!(c10.determinant() > c5.determinant());
    // x variance: prior 1e-4 + 10 steps of 0.0025 * 0.5 (+ floors).
    assert!((c10[(0, 0)] - (1e-4 + 10.0 * (0.0025 * 0.5 + 1e-6))).abs() < 1e-9);
}

#[test]
fn a_forced_outlier_is_down_weighted() {
    let m = small(200, 4);
    let mut clean = m.graph.clone();
    clean.optimize(&OptimizerConfig::default()).unwrap();
    let mut g = m.graph.clone();
    let info = Matrix3::from_diagonal(&Vector3::new(400.0, 400.0, 1e4));
    let bad = g
        .add_edge(10, 150, pose(0.5, 0.0, 1.0), info, EdgeKind::LoopClosure)
        .unwrap();
    assert!(g.edges()[bad].robust);
    g.optimize(&OptimizerConfig::default()).unwrap();
    assert!(
        g.edge_weights()[bad] < 1e-3,
        "weight {}",
        g.edge_weights()[bad]
    );
    let (e_clean, _) = rms_error(clean.poses(), &m.truth);
    let (e_robust, _) = rms_error(g.poses(), &m.truth);
    assert!(e_robust < e_clean + 0.01, "{e_robust} vs {e_clean}");
    // Without the kernel the outlier does damage.
    let mut plain = m.graph.clone();
    plain
        .add_edge(10, 150, pose(0.5, 0.0, 1.0), info, EdgeKind::LoopClosure)
        .unwrap();
    plain
        .optimize(&OptimizerConfig {
            kernel: RobustKernel::None,
            ..Default::default()
        })
        .unwrap();
    assert!(rms_error(plain.poses(), &m.truth).0 > e_clean + 0.05);
}

#[test]
fn g2o_round_trip() {
    let m = small(50, 5);
    let mut g = m.graph.clone();
    g.set_fixed(0, true).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.g2o");
    write_g2o(&g, &path).unwrap();
    let back = read_g2o(&path).unwrap();
    assert_eq!(back.graph.poses().len(), g.len());
    for (a, b) in back.graph.poses().iter().zip(g.poses()) {
        // Angles pass through (cos, sin): equal to the last bit or one ulp.
        assert!((to_vector(a) - to_vector(b)).norm() < 1e-15);
    }
    for (a, b) in back.graph.edges().iter().zip(g.edges()) {
        assert_eq!((a.from, a.to, a.kind), (b.from, b.to, b.kind));
        assert!((to_vector(&a.measurement) - to_vector(&b.measurement)).norm() < 1e-15);
        assert_eq!(a.information, b.information);
    }
    assert!(back.graph.is_fixed(0));
    assert_eq!(
        to_g2o(&back.graph).lines().count(),
        to_g2o(&g).lines().count()
    );
    // Bad input is an error with the line.
    assert!(matches!(
        parse_g2o("VERTEX_SE2 0 1 2\n", "x"),
        Err(SlamError::Parse { line: 1, .. })
    ));
    assert!(parse_g2o("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 7 1 0 0 1 0 0 1 0 1\n", "x").is_err());
    assert!(parse_g2o("VERTEX_SE2 0 0 0 nan\n", "x").is_err());
}

/// A noise-free graph: the Manhattan walk's true poses, every edge's measurement the true
/// relative pose (so the optimum has cost 0 at the truth), full information matrices.
fn noise_free(nodes: usize, seed: u64) -> (PoseGraph, Vec<Se2>) {
    let m = small(nodes, seed);
    let mut g = PoseGraph::new();
    for p in &m.truth {
        g.add_node(*p).unwrap();
    }
    g.set_fixed(0, true).unwrap();
    for (k, e) in m.graph.edges().iter().enumerate() {
        let z = m.truth[e.from].inverse() * m.truth[e.to];
        let c = 1.0 + (k % 7) as f64 * 0.1;
        let info =
            nalgebra::Matrix3::new(400.0 * c, 3.0, -2.0, 3.0, 300.0, 1.5, -2.0, 1.5, 900.0 / c);
        let id = g.add_edge(e.from, e.to, z, info, e.kind).unwrap();
        g.set_robust(id, false).unwrap();
    }
    (g, m.truth)
}

#[test]
fn every_format_round_trips_and_reaches_the_known_optimum() {
    use multibot_slam::g2o::{parse_graph, to_isam, to_toro, Format};
    let (g, truth) = noise_free(300, 21);
    let texts = [
        (Format::G2o, to_g2o(&g)),
        (Format::Toro, to_toro(&g)),
        (Format::Isam, to_isam(&g).unwrap()),
    ];
    for (format, text) in &texts {
        assert_eq!(Format::detect(text), Some(*format), "{format:?}");
        let back = parse_graph(text, "mem", *format).unwrap().graph;
        assert_eq!(back.len(), g.len(), "{format:?}");
        assert_eq!(back.edges().len(), g.edges().len(), "{format:?}");
        assert!(back.is_fixed(0), "{format:?}: the gauge");
        for (a, b) in back.edges().iter().zip(g.edges()) {
            assert_eq!((a.from, a.to, a.kind), (b.from, b.to, b.kind), "{format:?}");
            assert!((to_vector(&a.measurement) - to_vector(&b.measurement)).norm() < 1e-15);
            let rel = (a.information - b.information).norm() / b.information.norm();
            // g2o and TORO carry the matrix itself; iSAM its square root.
            let tol = if *format == Format::Isam { 1e-12 } else { 0.0 };
            assert!(rel <= tol, "{format:?}: information off by {rel:e}");
        }
        match format {
            // Vertices carried: the truth itself.
            Format::G2o | Format::Toro => {
                for (a, b) in back.poses().iter().zip(&truth) {
                    assert!(to_vector(&(b.inverse() * a)).norm() < 1e-12);
                }
            }
            // No vertices: the odometry chained from the origin.
            Format::Isam | Format::IsamCovariance => {
                assert!(to_vector(&back.poses()[0]).norm() == 0.0)
            }
        }
        // From a perturbed start, the optimum: cost 0 and the truth (up to the gauge, which
        // is the first pose for the formats with vertices).
        let mut start = back.clone();
        for k in 1..start.len() {
            let v = to_vector(&start.poses()[k]);
            let d = 0.3 * ((k * 7919 % 13) as f64 / 13.0 - 0.5);
            start
                .set_pose(k, pose(v.x + d, v.y - d, v.z + 0.2 * d))
                .unwrap();
        }
        let rep = start.optimize(&OptimizerConfig::default()).unwrap();
        assert!(rep.initial_cost > 1.0, "{format:?}: the start is off");
        assert!(
            start.total_cost(RobustKernel::None) < 1e-12,
            "{format:?}: {rep:?}"
        );
        let origin = truth[0];
        for (k, p) in start.poses().iter().enumerate() {
            let want = if *format == Format::Isam {
                origin.inverse() * truth[k]
            } else {
                truth[k]
            };
            // As a relative pose: headings near +-pi compare across the cut.
            let off = to_vector(&(want.inverse() * p)).norm();
            assert!(off < 1e-6, "{format:?} pose {k}: {off:e}");
        }
    }
    // Files on disk: detected, or named.
    let dir = tempfile::tempdir().unwrap();
    for (format, text) in &texts {
        let path = dir.path().join(format!("g.{}", format.name()));
        write_graph(&g, &path, *format).unwrap();
        assert_eq!(&std::fs::read_to_string(&path).unwrap(), text);
        assert_eq!(read_graph(&path, None).unwrap().graph.len(), g.len());
        assert_eq!(
            read_graph(&path, Some(*format)).unwrap().graph.len(),
            g.len()
        );
    }
    assert!(matches!(
        read_graph(&dir.path().join("missing.g2o"), None),
        Err(SlamError::Io { .. })
    ));
}

#[test]
fn isam_records_read_as_covariances_with_isam_cov() {
    use multibot_slam::g2o::{parse_graph, Format};
    // GTSAM's victoria_park.txt: sigmas 1 cm, 2 mm, 2 mrad; landmark 0.4 m^2 per axis.
    let text = "ODOMETRY 0 1 0.1 0 0 0.0001 0 0 4e-06 0 4e-06\nLANDMARK 1 7 3 1 0.4 0 0.4\n";
    let cov = parse_graph(text, "v.txt", Format::IsamCovariance).unwrap();
    let i = cov.graph.edges()[0].information;
    assert!((i[(0, 0)] - 1e4).abs() < 1e-8 && (i[(1, 1)] - 2.5e5).abs() < 1e-6);
    assert!((cov.graph.point_edges()[0].information[(0, 0)] - 2.5).abs() < 1e-12);
    // The same numbers as iSAM's square-root information: 1e-8 on x.
    let sqrt = parse_graph(text, "v.txt", Format::Isam).unwrap();
    assert!((sqrt.graph.edges()[0].information[(0, 0)] - 1e-8).abs() < 1e-20);
    assert_eq!(Format::from_name("isam-cov"), Some(Format::IsamCovariance));
    // Never guessed from the records, and not writable.
    assert_eq!(Format::detect(text), Some(Format::Isam));
    let bad = parse_graph(
        "ODOMETRY 0 1 1 0 0 0 0 0 1 0 1\n",
        "b.txt",
        Format::IsamCovariance,
    );
    assert!(
        matches!(bad, Err(SlamError::Parse { line: 1, .. })),
        "{bad:?}"
    );
}

#[test]
fn toro_equiv_records_are_kept_and_not_applied() {
    use multibot_slam::g2o::{parse_graph, Format};
    // W10000's shape: a revisit said twice, as an EDGE2 and as an EQUIV.
    let text = "VERTEX2 0 0 0 0\nVERTEX2 1 1 0 0\nVERTEX2 2 0.1 0 0\n\
                EDGE2 0 1 1 0 0 1 0 1 1 0 0\nEDGE2 1 2 -1 0 0 1 0 1 1 0 0\n\
                EDGE2 2 0 0 0 0 1 0 1 1 0 0\nEQUIV 2 0\n";
    let g = parse_graph(text, "w.graph", Format::Toro).unwrap();
    assert_eq!(g.equivalences, vec![(2, 0)]);
    assert_eq!(g.graph.len(), 3);
    assert_eq!(g.graph.edges().len(), 3, "EQUIV adds no edge");
}

#[test]
fn bad_or_truncated_graph_files_are_errors_naming_the_line() {
    use multibot_slam::g2o::{parse_graph, to_isam, to_toro, Format};
    let line_of = |r: multibot_slam::Result<multibot_slam::G2oGraph>| match r {
        Err(SlamError::Parse { line, reason, .. }) => (line, reason),
        other => panic!(
            "expected a parse error, got {:?}",
            other.map(|g| g.graph.len())
        ),
    };
    let cases: &[(Format, &str, usize, &str)] = &[
        (
            Format::Toro,
            "VERTEX2 0 0 0 0\nVERTEX2 1 1 0\n",
            2,
            "needs 4 fields",
        ),
        (
            Format::Toro,
            "VERTEX2 0 0 0 0\nEDGE2 0 1 1 0 0 1 0 1 1 0 0\n",
            2,
            "unknown vertex 1",
        ),
        (
            Format::Toro,
            "VERTEX2 0 0 0 0\nVERTEX2 0 1 0 0\n",
            2,
            "defined twice",
        ),
        (
            Format::Toro,
            "VERTEX2 0 0 0 0\nVERTEX2 1 1 0 0\nEQUIV 1 7\n",
            3,
            "EQUIV of unknown vertex 7",
        ),
        (
            Format::Toro,
            "VERTEX2 0 0 0 0\nVERTEX2 1 1 0 0\nEQUIV 1\n",
            3,
            "EQUIV needs 2 fields",
        ),
        (Format::Toro, "VERTEX2 0 0 0 x\n", 1, "not a number"),
        (Format::Toro, "VERTEX2 0 0 0 inf\n", 1, "non-finite"),
        (
            Format::Toro,
            "VERTEX2 0 0 0 0\nFIX 0\n",
            2,
            "unsupported record `FIX`",
        ),
        (
            Format::Isam,
            "ODOMETRY 0 1 1 0 0 1 0 0 1 0\n",
            1,
            "needs 11 fields",
        ),
        (
            Format::Isam,
            "ODOMETRY 0 1 1 0 0 1 0 0 1 0 1\nEDGE2 5 6 1 0 0 1 0 0 1 0 1\n",
            2,
            "meets no pose",
        ),
        (
            Format::Isam,
            "ODOMETRY 0 1 1 0 0 1 0 0 1 0 1\nLANDMARK 9 7 1 2 1 0 1\n",
            2,
            "LANDMARK from unknown pose 9",
        ),
        (
            Format::Isam,
            "ODOMETRY 0 1 1 0 0 1 0 0 1 0 1\nLANDMARK 1 7 1 2 1 0\n",
            2,
            "LANDMARK needs 7 fields",
        ),
        (
            Format::Isam,
            "ODOMETRY 0 0 1 0 0 1 0 0 1 0 1\n",
            1,
            "to itself",
        ),
        (
            Format::Isam,
            "ODOMETRY 0 1 1 0 nan 1 0 0 1 0 1\n",
            1,
            "not a finite number",
        ),
        (
            Format::G2o,
            "VERTEX_SE2 0 0 0 0\nVERTEX_XY 0 2 3\n",
            2,
            "vertex 0 defined twice",
        ),
        (
            Format::G2o,
            "VERTEX_SE2 0 0 0 0\nEDGE_SE2_XY 0 1 1 1 1 0 1\n",
            2,
            "unknown point vertex 1",
        ),
        (
            Format::G2o,
            "VERTEX_SE2 0 0 0 0\nVERTEX_XY 1 2 3\nEDGE_SE2_XY 0 1 1 1 1 2 1\n",
            3,
            "positive definite",
        ),
        (
            Format::Toro,
            "VERTEX2 0 0 0 0\nVERTEX_XY 1 2 3\n",
            2,
            "TORO has none",
        ),
        (
            Format::G2o,
            "VERTEX2 0 0 0 0\n",
            1,
            "unsupported record `VERTEX2` in a g2o file",
        ),
    ];
    for (format, text, line, what) in cases {
        let (l, reason) = line_of(parse_graph(text, "f", *format));
        assert_eq!(l, *line, "{text:?}: {reason}");
        assert!(reason.contains(what), "{text:?}: {reason}");
    }
    // An information matrix that is not positive definite cannot be written for iSAM.
    let mut g = PoseGraph::new();
    g.add_node(pose(0.0, 0.0, 0.0)).unwrap();
    g.add_node(pose(1.0, 0.0, 0.0)).unwrap();
    let bad = nalgebra::Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    if g.add_edge(0, 1, pose(1.0, 0.0, 0.0), bad, EdgeKind::Odometry)
        .is_ok()
    {
        assert!(to_isam(&g).is_err());
    }
    // Every file cut at every byte, and with bytes flipped, parses or fails cleanly.
    let (g, _) = noise_free(40, 3);
    for (format, text) in [
        (Format::G2o, to_g2o(&g)),
        (Format::Toro, to_toro(&g)),
        (Format::Isam, to_isam(&g).unwrap()),
    ] {
        let bytes = text.as_bytes();
        for cut in (0..bytes.len()).step_by(7) {
            let s = String::from_utf8_lossy(&bytes[..cut]);
            let _ = parse_graph(&s, "cut", format);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..300 {
            let mut b = bytes.to_vec();
            for _ in 0..3 {
                let i = rng.random_range(0..b.len());
                b[i] = b" -.e0123456789\nXNa"[rng.random_range(0..18)];
            }
            let _ = parse_graph(&String::from_utf8_lossy(&b), "flip", format);
        }
    }
    assert!(Format::detect("# nothing\n\n").is_none());
}

#[test]
fn dogleg_reaches_the_same_optimum_as_lm_and_says_why_it_stopped() {
    let plain = |dogleg: bool| OptimizerConfig {
        kernel: RobustKernel::None,
        max_iterations: 100,
        dogleg,
        ..Default::default()
    };
    for seed in 1..=3u64 {
        let m = small(400, seed);
        let mut lm = m.graph.clone();
        let a = lm.optimize(&plain(false)).unwrap();
        let mut dl = m.graph.clone();
        let b = dl.optimize(&plain(true)).unwrap();
        assert!(a.converged && b.converged, "{a:?} {b:?}");
        assert_ne!(b.stop, StopReason::IterationLimit);
        let rel = (b.final_cost - a.final_cost).abs() / a.final_cost;
        assert!(
            rel < 1e-6,
            "seed {seed}: dogleg {} vs LM {}",
            b.final_cost,
            a.final_cost
        );
        assert!(b.final_cost < b.initial_cost);
    }
    // A noise-free graph: the known optimum, cost 0.
    let (mut g, truth) = noise_free(200, 4);
    let r = g.optimize(&plain(true)).unwrap();
    assert!(r.final_cost < 1e-12, "{r:?}");
    for (e, t) in g.poses().iter().zip(&truth) {
        assert!((e.translation.vector - t.translation.vector).norm() < 1e-6);
    }
    // A tiny first radius grows; one iteration allowed stops at the limit, and says so.
    let m = small(200, 5);
    let best = m.graph.clone().optimize(&plain(false)).unwrap().final_cost;
    let mut g = m.graph.clone();
    let r = g
        .optimize(&OptimizerConfig {
            initial_trust_radius: 1e-3,
            ..plain(true)
        })
        .unwrap();
    assert!(
        r.converged && (r.final_cost - best).abs() < 1e-6 * best,
        "{r:?} vs {best}"
    );
    let mut g = m.graph.clone();
    let r = g
        .optimize(&OptimizerConfig {
            max_iterations: 1,
            ..plain(true)
        })
        .unwrap();
    assert!(!r.converged && r.stop == StopReason::IterationLimit);
    assert!(OptimizerConfig {
        initial_trust_radius: 0.0,
        ..plain(true)
    }
    .validate()
    .is_err());
    // Nothing to solve: every node fixed.
    let mut g = m.graph.clone();
    for k in 0..g.len() {
        g.set_fixed(k, true).unwrap();
    }
    assert_eq!(
        g.optimize(&plain(true)).unwrap().stop,
        StopReason::NothingToSolve
    );
}

/// A noise-free graph with landmarks: the Manhattan walk's true poses, its edges exact, and
/// points on a 2 m grid, each observed exactly from the poses within 2.5 m of it.
fn with_landmarks(nodes: usize, seed: u64) -> (PoseGraph, Vec<Se2>, Vec<nalgebra::Vector2<f64>>) {
    let (mut g, truth) = noise_free(nodes, seed);
    let mut points = Vec::new();
    for gx in -6..=6 {
        for gy in -6..=6 {
            let l = nalgebra::Vector2::new(2.0 * gx as f64 + 0.5, 2.0 * gy as f64 + 0.5);
            let seen: Vec<usize> = (0..truth.len())
                .filter(|&k| (truth[k].translation.vector - l).norm() < 2.5)
                .collect();
            if seen.len() < 2 {
                continue;
            }
            let id = g.add_point(l + nalgebra::Vector2::new(0.4, -0.3)).unwrap();
            for k in seen {
                let z = truth[k].inverse() * nalgebra::Point2::from(l);
                let info = nalgebra::Matrix2::new(50.0, 5.0, 5.0, 80.0);
                g.add_point_edge(k, id, z.coords, info).unwrap();
            }
            points.push(l);
        }
    }
    (g, truth, points)
}

#[test]
fn landmarks_reach_the_known_optimum_and_round_trip_through_g2o_and_isam() {
    use multibot_slam::g2o::{parse_graph, to_isam, Format};
    let (g, truth, points) = with_landmarks(300, 22);
    assert!(points.len() > 10 && g.point_edges().len() > 50);
    for dogleg in [false, true] {
        let mut start = g.clone();
        for k in 1..start.len() {
            let v = to_vector(&start.poses()[k]);
            let d = 0.2 * ((k * 7919 % 13) as f64 / 13.0 - 0.5);
            start
                .set_pose(k, pose(v.x + d, v.y - d, v.z + 0.1 * d))
                .unwrap();
        }
        let rep = start
            .optimize(&OptimizerConfig {
                dogleg,
                max_iterations: 100,
                ..OptimizerConfig::default()
            })
            .unwrap();
        assert!(rep.initial_cost > 1.0);
        assert!(
            start.total_cost(RobustKernel::None) < 1e-12,
            "dogleg {dogleg}: {rep:?}"
        );
        for (p, t) in start.points().iter().zip(&points) {
            assert!((p - t).norm() < 1e-6, "{p} vs {t}");
        }
        for (p, t) in start.poses().iter().zip(&truth) {
            assert!(to_vector(&(t.inverse() * p)).norm() < 1e-6);
        }
    }
    // Marginals still come out (landmark slots in the system): positive definite, and a
    // node's covariance with landmarks is no larger than without.
    let mut a = g.clone();
    let with = a.marginal(150).unwrap();
    let (mut b, _) = noise_free(300, 22);
    let without = b.marginal(150).unwrap();
    assert!(with.trace() > 0.0 && with.trace() <= without.trace() + 1e-12);
    // g2o and iSAM carry the landmarks.
    for (format, text) in [
        (Format::G2o, to_g2o(&g)),
        (Format::Isam, to_isam(&g).unwrap()),
    ] {
        let back = parse_graph(&text, "mem", format).unwrap();
        assert_eq!(back.graph.points().len(), g.points().len(), "{format:?}");
        assert_eq!(back.point_file_ids.len(), g.points().len());
        for (x, y) in back.graph.point_edges().iter().zip(g.point_edges()) {
            assert_eq!((x.pose, x.point), (y.pose, y.point), "{format:?}");
            assert!((x.measurement - y.measurement).norm() < 1e-15);
            assert!((x.information - y.information).norm() < 1e-9 * y.information.norm());
        }
        if format == Format::G2o {
            assert_eq!(back.graph.points(), g.points());
        }
        let mut o = back.graph.clone();
        o.optimize(&OptimizerConfig::default()).unwrap();
        assert!(o.total_cost(RobustKernel::None) < 1e-12, "{format:?}");
    }
    let dir = tempfile::tempdir().unwrap();
    assert!(write_graph(&g, &dir.path().join("g.toro"), Format::Toro).is_err());
    // A landmark nobody observes is a clear error; bad landmark data is refused.
    let mut lonely = g.clone();
    lonely.add_point(nalgebra::Vector2::new(1.0, 1.0)).unwrap();
    let e = lonely
        .optimize(&OptimizerConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("never observed"), "{e}");
    let mut bad = g.clone();
    assert!(bad
        .add_point(nalgebra::Vector2::new(f64::NAN, 0.0))
        .is_err());
    assert!(bad
        .add_point_edge(
            0,
            999,
            nalgebra::Vector2::zeros(),
            nalgebra::Matrix2::identity()
        )
        .is_err());
    assert!(bad
        .add_point_edge(
            0,
            0,
            nalgebra::Vector2::zeros(),
            -nalgebra::Matrix2::identity()
        )
        .is_err());
}

#[test]
fn landmark_observations_pull_an_odometry_only_graph_towards_the_truth() {
    // Noisy odometry, no loop closures: the composed estimate drifts. Exact-ish landmark
    // observations (2 cm) from the poses near each point bring it back.
    let m = small(300, 23);
    let mut odo = PoseGraph::new();
    for p in m.graph.poses() {
        odo.add_node(*p).unwrap();
    }
    odo.set_fixed(0, true).unwrap();
    for e in m
        .graph
        .edges()
        .iter()
        .filter(|e| e.kind == EdgeKind::Odometry)
    {
        odo.add_edge(e.from, e.to, e.measurement, e.information, e.kind)
            .unwrap();
    }
    let mut lm = odo.clone();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for gx in -6..=6 {
        for gy in -6..=6 {
            let l = nalgebra::Vector2::new(2.0 * gx as f64 + 0.5, 2.0 * gy as f64 + 0.5);
            let seen: Vec<usize> = (0..m.truth.len())
                .filter(|&k| (m.truth[k].translation.vector - l).norm() < 2.5)
                .collect();
            if seen.len() < 2 {
                continue;
            }
            let first =
                odo.poses()[seen[0]] * (m.truth[seen[0]].inverse() * nalgebra::Point2::from(l));
            let id = lm.add_point(first.coords).unwrap();
            for k in seen {
                let z = m.truth[k].inverse() * nalgebra::Point2::from(l);
                let noise = nalgebra::Vector2::new(
                    rng.random_range(-0.02..0.02),
                    rng.random_range(-0.02..0.02),
                );
                lm.add_point_edge(
                    k,
                    id,
                    z.coords + noise,
                    nalgebra::Matrix2::identity() * 2500.0,
                )
                .unwrap();
            }
        }
    }
    odo.optimize(&OptimizerConfig::default()).unwrap();
    lm.optimize(&OptimizerConfig::default()).unwrap();
    let (e_odo, _) = rms_error(odo.poses(), &m.truth);
    let (e_lm, _) = rms_error(lm.poses(), &m.truth);
    println!("odometry only: rms {e_odo:.3} m; with landmarks: {e_lm:.3} m");
    assert!(e_lm < 0.5 * e_odo && e_lm < 0.1, "{e_lm} vs {e_odo}");
}

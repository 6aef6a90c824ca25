//! The planner facade's statuses and behaviour on hand-made maps.

use multibot_explore::{
    CovarianceMode, NodeEstimate, Optimality, Planner, PlannerConfig, ProbabilityGrid,
    RobotEstimate, Status, Utility,
};
use multibot_slam::se2::pose;
use nalgebra::{Matrix3, Vector3};

fn robot(x: f64, y: f64) -> RobotEstimate {
    RobotEstimate {
        pose: pose(x, y, 0.0),
        covariance: Matrix3::from_diagonal(&Vector3::new(1e-3, 1e-3, 1e-4)),
    }
}

/// A 10 m x 6 m room at 5 cm (walls 10 cm thick), its right part (x > `known_to`) unknown.
fn room(known_to: f64) -> ProbabilityGrid {
    let (w, h, res) = (200usize, 120usize, 0.05);
    let mut g = ProbabilityGrid::unknown(w, h, res, (0.0, 0.0)).unwrap();
    for iy in 0..h as i64 {
        for ix in 0..w as i64 {
            let (x, _) = g.center_of(ix, iy);
            if x > known_to {
                continue;
            }
            let wall = ix < 2 || iy < 2 || ix >= w as i64 - 2 || iy >= h as i64 - 2;
            g.set(ix, iy, if wall { 0.95 } else { 0.05 });
        }
    }
    g
}

fn all_utilities() -> Vec<Utility> {
    let mut v = vec![Utility::NearestFrontier, Utility::Shannon];
    for c in [Optimality::A, Optimality::D, Optimality::E] {
        for mode in [CovarianceMode::Full, CovarianceMode::PerNode] {
            v.push(Utility::Renyi { criterion: c, mode });
        }
    }
    v
}

#[test]
fn statuses_on_special_maps() {
    for u in all_utilities() {
        let mut pl = Planner::new(PlannerConfig {
            utility: u,
            ..Default::default()
        })
        .unwrap();
        // All unknown.
        let unknown = ProbabilityGrid::unknown(50, 50, 0.05, (0.0, 0.0)).unwrap();
        assert_eq!(
            pl.plan(&unknown, &robot(1.0, 1.0), &[]).unwrap().status,
            Status::EmptyMap
        );
        // Fully explored closed room: nothing left.
        let full = room(100.0);
        let r = pl.plan(&full, &robot(5.0, 3.0), &[]).unwrap();
        assert_eq!(r.status, Status::Done);
        assert!(r.candidates.is_empty());
        // Robot inside the wall.
        let r = pl.plan(&full, &robot(0.02, 3.0), &[]).unwrap();
        assert_eq!(r.status, Status::RobotInObstacle);
        // Outside the map.
        let r = pl.plan(&full, &robot(-3.0, 3.0), &[]).unwrap();
        assert_eq!(r.status, Status::RobotOutsideMap);
        // Half explored: exploring, the goal on the frontier at x ~ 6 m.
        let half = room(6.0);
        let r = pl.plan(&half, &robot(2.0, 3.0), &[]).unwrap();
        assert_eq!(r.status, Status::Exploring, "{}", u.label());
        let best = r.best().unwrap();
        assert!((best.goal.0 - 6.0).abs() < 0.3, "{:?}", best.goal);
        assert!((best.goal.1 - 3.0).abs() < 1.0, "{:?}", best.goal);
        assert!(best.utility.is_finite());
        if let Utility::Renyi { .. } = u {
            let (s, a) = (best.sigma.unwrap(), best.alpha.unwrap());
            assert!(s > 0.0 && (a - (1.0 + 1.0 / s)).abs() < 1e-9 * a);
            assert!(best.utility <= best.shannon + 1e-9);
            assert!(best.utility >= 0.0);
        }
        // Robot walled off from the frontier: frontier exists, none reachable.
        let mut boxed = half.clone();
        for iy in 0..120 {
            for ix in 60..62 {
                boxed.set(ix, iy, 0.95);
            }
        }
        let r = pl.plan(&boxed, &robot(1.0, 3.0), &[]).unwrap();
        assert_eq!(r.status, Status::NoReachableFrontier);
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let mut pl = Planner::new(PlannerConfig::default()).unwrap();
    let g = room(6.0);
    let mut r = robot(2.0, 3.0);
    r.covariance[(0, 0)] = f64::NAN;
    assert!(pl.plan(&g, &r, &[]).is_err());
    let r = RobotEstimate {
        pose: pose(f64::NAN, 3.0, 0.0),
        ..robot(2.0, 3.0)
    };
    assert!(pl.plan(&g, &r, &[]).is_err());
    let r = RobotEstimate {
        covariance: Matrix3::zeros(),
        ..robot(2.0, 3.0)
    };
    assert!(pl.plan(&g, &r, &[]).is_err());
    // NaN SLAM nodes are ignored.
    let bad = NodeEstimate {
        pose: pose(f64::NAN, 0.0, 0.0),
        covariance: Matrix3::identity(),
    };
    assert!(pl.plan(&g, &robot(2.0, 3.0), &[bad; 30]).is_ok());
    assert!(ProbabilityGrid::new(2, 2, 0.05, (0.0, 0.0), vec![0.5; 3]).is_err());
    assert!(ProbabilityGrid::new(2, 2, 0.05, (0.0, 0.0), vec![f64::NAN; 4]).is_err());
    assert!(ProbabilityGrid::new(0, 2, 0.05, (0.0, 0.0), vec![]).is_err());
    let cfg = PlannerConfig {
        unknown_prior: 1.5,
        ..Default::default()
    };
    let e = Planner::new(cfg).unwrap_err().to_string();
    assert!(e.contains("unknown_prior"), "{e}");
}

#[test]
fn blacklist_next_best_and_replanning() {
    // Two frontiers: the room's open right side and an unknown notch in the top wall.
    let mut g = room(6.0);
    for ix in 20..40 {
        for iy in 115..120 {
            g.set(ix, iy, 0.5);
        }
    }
    let mut pl = Planner::new(PlannerConfig {
        utility: Utility::NearestFrontier,
        ..Default::default()
    })
    .unwrap();
    let plan = pl.plan(&g, &robot(1.5, 5.0), &[]).unwrap();
    assert!(plan.candidates.len() >= 2, "{}", plan.candidates.len());
    let first = plan.candidates[0].goal;
    let next = pl.next_best(&plan, 0).unwrap().goal;
    assert_ne!(first, next);
    assert_eq!(pl.blacklist().len(), 1);
    // Replanning skips the blacklisted goal ...
    let again = pl.plan(&g, &robot(1.5, 5.0), &[]).unwrap();
    assert!(again
        .candidates
        .iter()
        .all(|c| (c.goal.0 - first.0).hypot(c.goal.1 - first.1) > 0.75));
    // ... until the robot shows it accessible by getting there.
    pl.notify_position(first);
    assert!(pl.blacklist().is_empty());
    // A path through a wall that appeared is detected and replanned around.
    let best = again.best().unwrap().clone();
    let mid = best.path[best.path.len() / 2];
    let mut blocked = g.clone();
    let c = blocked.cell_of(mid.0, mid.1);
    for dx in -3..=3 {
        for dy in -3..=3 {
            blocked.set(c.0 + dx, c.1 + dy, 0.95);
        }
    }
    assert_eq!(pl.first_blocked(&g, (1.5, 5.0), &best.path), None);
    assert!(pl.first_blocked(&blocked, (1.5, 5.0), &best.path).is_some());
    let re = pl.replan(&blocked, (1.5, 5.0), best.goal).unwrap();
    assert_eq!(pl.first_blocked(&blocked, (1.5, 5.0), &re), None);
    assert_eq!(*re.last().unwrap(), best.goal);
}

#[test]
fn renyi_prefers_closing_loops_over_equal_open_paths() {
    // Same map, two SLAM histories: one with structure-rich old nodes along the frontier
    // path. The predicted sigma must be lower with them.
    let g = room(6.0);
    let mut pl = Planner::new(PlannerConfig::default()).unwrap();
    let open = pl.plan(&g, &robot(1.0, 3.0), &[]).unwrap();
    let old: Vec<NodeEstimate> = (0..40)
        .map(|k| NodeEstimate {
            pose: pose(0.5 + 0.15 * k as f64, 3.0, 0.0),
            covariance: Matrix3::from_diagonal(&Vector3::new(1e-4, 1e-4, 1e-5)),
        })
        .collect();
    let closed = pl.plan(&g, &robot(1.0, 3.0), &old).unwrap();
    let (a, b) = (open.best().unwrap(), closed.best().unwrap());
    assert!(b.closures > 0);
    assert!(b.sigma.unwrap() < a.sigma.unwrap());
}

#[test]
fn config_from_yaml_overrides_and_rejects_unknown_fields() {
    let text = "utility: !Renyi\n  criterion: D\n  mode: PerNode\ncostmap:\n  inflation_radius: 0.3\nmax_candidates: 4\n";
    let c: PlannerConfig = serde_norway::from_str(text).unwrap();
    assert_eq!(
        c.utility,
        Utility::Renyi {
            criterion: Optimality::D,
            mode: CovarianceMode::PerNode
        }
    );
    assert_eq!(c.costmap.inflation_radius, 0.3);
    assert_eq!(
        c.costmap.penalty_band,
        PlannerConfig::default().costmap.penalty_band
    );
    assert_eq!(c.max_candidates, 4);
    assert!(c.validate().is_ok());
    assert!(serde_norway::from_str::<PlannerConfig>("max_candidatez: 4\n").is_err());
    let bad: PlannerConfig = serde_norway::from_str("sensor:\n  beams: 1\n").unwrap();
    assert!(bad.validate().unwrap_err().to_string().contains("beams"));
}

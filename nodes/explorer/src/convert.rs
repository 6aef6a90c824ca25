//! Messages to and from the exploration library's types.

use multibot_explore::{Candidate, FrontierRegion, NodeEstimate, ProbabilityGrid, RobotEstimate};
use multibot_msgs::convert::planar_covariance;
use multibot_msgs::geometry_msgs::{Point, Pose, PoseStamped, PoseWithCovariance};
use multibot_msgs::multibot_msgs::{FrontierCandidate, PoseGraph};
use multibot_msgs::nav_msgs::{OccupancyGrid, Path};
use multibot_msgs::std_msgs::{ColorRGBA, Header};
use multibot_msgs::visualization_msgs::Marker;
use nalgebra::{Isometry2, Matrix3};

/// The planner's probability grid from a ROS occupancy grid (-1 unknown = 0.5, 0..=100 =
/// p x 100). Refuses a rotated origin, wrong data length and values outside -1..=100.
pub fn grid(m: &OccupancyGrid) -> Result<ProbabilityGrid, String> {
    let (w, h) = (m.info.width as usize, m.info.height as usize);
    if w == 0 || h == 0 {
        return Err(format!("empty map ({w} x {h})"));
    }
    if m.data.len() != w * h {
        return Err(format!(
            "data has {} cells, width x height is {}",
            m.data.len(),
            w * h
        ));
    }
    let origin: Isometry2<f64> = (&m.info.origin).into();
    if !(origin.translation.x.is_finite() && origin.translation.y.is_finite())
        || origin.rotation.angle().abs() > 1e-6
    {
        return Err("the origin must be finite and not rotated".into());
    }
    let mut p = Vec::with_capacity(w * h);
    for &v in &m.data {
        p.push(match v {
            -1 => 0.5,
            0..=100 => v as f64 / 100.0,
            _ => return Err(format!("cell value {v} is outside -1..=100")),
        });
    }
    let res = m.info.resolution as f64;
    ProbabilityGrid::new(w, h, res, (origin.translation.x, origin.translation.y), p)
        .map_err(|e| e.to_string())
}

fn planar(p: &PoseWithCovariance) -> Result<(Isometry2<f64>, Matrix3<f64>), String> {
    let pose: Isometry2<f64> = (&p.pose).into();
    if !(pose.translation.x.is_finite()
        && pose.translation.y.is_finite()
        && pose.rotation.angle().is_finite())
    {
        return Err("non-finite pose".into());
    }
    // A gauge-fixed node (the SLAM's first) has a zero covariance: positive semidefinite is
    // accepted, with a 1e-9 floor on the diagonal.
    let cov = planar_covariance(&p.covariance) + Matrix3::identity() * 1e-9;
    let symmetric = (cov - cov.transpose()).abs().max() <= 1e-9 * cov.abs().max().max(1.0);
    if cov.iter().any(|v| !v.is_finite()) || !symmetric || cov.cholesky().is_none() {
        return Err("covariance not finite symmetric positive semidefinite".into());
    }
    Ok((pose, cov))
}

/// The robot's estimate from `slam/pose`.
pub fn robot(p: &PoseWithCovariance) -> Result<RobotEstimate, String> {
    let (pose, covariance) = planar(p)?;
    Ok(RobotEstimate { pose, covariance })
}

/// The usable pose-graph nodes and the count of refused ones.
pub fn graph_nodes(m: &PoseGraph) -> (Vec<NodeEstimate>, usize) {
    let mut bad = 0;
    let nodes = m
        .nodes
        .iter()
        .filter_map(|n| match planar(n) {
            Ok((pose, covariance)) => Some(NodeEstimate { pose, covariance }),
            Err(_) => {
                bad += 1;
                None
            }
        })
        .collect();
    (nodes, bad)
}

fn pose_at(x: f64, y: f64, yaw: f64, header: &Header) -> PoseStamped {
    PoseStamped {
        header: header.clone(),
        pose: Pose::planar(x, y, yaw),
    }
}

/// Waypoints every `spacing` metres along `path` (the first and last kept), each heading
/// along the path.
pub fn path(header: Header, path: &[(f64, f64)], spacing: f64) -> Path {
    let mut kept: Vec<(f64, f64)> = vec![];
    let mut acc = 0.0;
    for (i, &p) in path.iter().enumerate() {
        if let Some(&q) = kept.last() {
            acc += (p.0 - path[i - 1].0).hypot(p.1 - path[i - 1].1);
            if acc + 1e-9 < spacing && i + 1 < path.len() {
                continue;
            }
            if p == q {
                continue;
            }
        }
        kept.push(p);
        acc = 0.0;
    }
    let poses = kept
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| {
            let (a, b) = if i + 1 < kept.len() {
                (kept[i], kept[i + 1])
            } else if i > 0 {
                (kept[i - 1], kept[i])
            } else {
                ((x, y), (x + 1.0, y))
            };
            pose_at(x, y, (b.1 - a.1).atan2(b.0 - a.0), &header)
        })
        .collect();
    Path { header, poses }
}

/// The goal, heading along the path's last segment.
pub fn goal(header: Header, path: &[(f64, f64)], goal: (f64, f64)) -> PoseStamped {
    let yaw = match path {
        [.., a, b] => (b.1 - a.1).atan2(b.0 - a.0),
        _ => 0.0,
    };
    pose_at(goal.0, goal.1, yaw, &header)
}

/// A candidate for `exploration/status` (sigma and alpha NaN for utilities without them).
pub fn candidate(c: &Candidate) -> FrontierCandidate {
    FrontierCandidate {
        goal: Point {
            x: c.goal.0,
            y: c.goal.1,
            z: 0.0,
        },
        frontier_cells: c.region_cells as u32,
        path_length: c.length,
        information_gain: c.shannon,
        sigma: c.sigma.unwrap_or(f64::NAN),
        alpha: c.alpha.unwrap_or(f64::NAN),
        utility: c.utility,
        reachable: true,
    }
}

/// `frontiers` markers: a DELETEALL, one cube list per frontier region, the candidate goals
/// (best green, others yellow) with their utilities as text, the best plan as a line strip.
pub fn frontier_markers(
    header: Header,
    grid: &ProbabilityGrid,
    regions: &[FrontierRegion],
    candidates: &[Candidate],
) -> Vec<Marker> {
    let res = grid.resolution();
    let pt = |(x, y): (f64, f64)| Point { x, y, z: 0.0 };
    let color = |r, g, b| ColorRGBA { r, g, b, a: 0.9 };
    let marker = |ns: &str, id, kind, scale: f64, c: ColorRGBA| {
        Marker::uniform(header.clone(), ns, id, kind, scale, c)
    };
    let mut out = vec![Marker {
        header: header.clone(),
        action: Marker::DELETEALL,
        ..Marker::default()
    }];
    for (i, r) in regions.iter().enumerate() {
        let mut m = marker(
            "frontiers",
            i as i32,
            Marker::CUBE_LIST,
            res,
            color(0.1, 0.5, 1.0),
        );
        m.points = r
            .cells
            .iter()
            .map(|&(ix, iy)| pt(grid.center_of(ix, iy)))
            .collect();
        out.push(m);
    }
    for (i, c) in candidates.iter().enumerate() {
        let c_best = if i == 0 {
            color(0.1, 0.9, 0.1)
        } else {
            color(1.0, 0.8, 0.0)
        };
        let mut m = marker("candidates", i as i32, Marker::SPHERE, 0.2, c_best.clone());
        m.pose = Pose::planar(c.goal.0, c.goal.1, 0.0);
        out.push(m);
        let mut t = marker("utilities", i as i32, Marker::TEXT_VIEW_FACING, 0.2, c_best);
        t.pose = Pose::planar(c.goal.0, c.goal.1 + 0.3, 0.0);
        t.text = format!("{:.1}", c.utility);
        out.push(t);
    }
    if let Some(best) = candidates.first() {
        let mut m = marker("plan", 0, Marker::LINE_STRIP, 0.04, color(0.1, 0.9, 0.1));
        m.points = best.path.iter().copied().map(pt).collect();
        out.push(m);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use multibot_msgs::nav_msgs::MapMetaData;

    fn map(w: u32, h: u32, data: Vec<i8>) -> OccupancyGrid {
        OccupancyGrid {
            header: Header::default(),
            info: MapMetaData {
                resolution: 0.05,
                width: w,
                height: h,
                origin: Pose::planar(-1.0, 2.0, 0.0),
                ..Default::default()
            },
            data,
        }
    }

    #[test]
    fn grids_convert_and_bad_ones_are_refused() {
        let g = grid(&map(2, 2, vec![-1, 0, 100, 35])).unwrap();
        assert_eq!(g.probability(0, 0), 0.5);
        assert_eq!(g.probability(1, 1), 0.35);
        assert_eq!(g.origin(), (-1.0, 2.0));
        assert!(grid(&map(2, 2, vec![0; 3]))
            .unwrap_err()
            .contains("3 cells"));
        assert!(grid(&map(0, 0, vec![])).unwrap_err().contains("empty"));
        assert!(grid(&map(1, 1, vec![101])).unwrap_err().contains("101"));
        let mut rotated = map(1, 1, vec![0]);
        rotated.info.origin = Pose::planar(0.0, 0.0, 0.5);
        assert!(grid(&rotated).is_err());
    }

    #[test]
    fn poses_with_bad_covariances_are_refused() {
        let p = |c: Matrix3<f64>| PoseWithCovariance::planar(&Isometry2::identity(), &c);
        assert!(robot(&p(Matrix3::identity() * 0.01)).is_ok());
        assert!(robot(&p(Matrix3::zeros())).is_ok(), "a gauge-fixed node");
        assert!(robot(&p(-Matrix3::identity())).is_err());
        assert!(robot(&p(Matrix3::identity() * f64::NAN)).is_err());
        let mut asym = Matrix3::identity();
        asym[(0, 1)] = 0.5;
        assert!(robot(&p(asym)).is_err());
    }

    #[test]
    fn paths_are_thinned_but_keep_both_ends() {
        let pts: Vec<(f64, f64)> = (0..=40).map(|i| (i as f64 * 0.05, 0.0)).collect();
        let m = path(Header::default(), &pts, 0.25);
        let xs: Vec<f64> = m.poses.iter().map(|p| p.pose.position.x).collect();
        assert_eq!(xs.first(), Some(&0.0));
        assert!((xs.last().unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(xs.len(), 9, "{xs:?}");
        assert!(xs.windows(2).all(|w| w[1] - w[0] < 0.25 + 1e-9));
        assert_eq!(path(Header::default(), &[(1.0, 1.0)], 0.25).poses.len(), 1);
    }
}

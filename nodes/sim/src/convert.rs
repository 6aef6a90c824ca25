//! Simulation state to ROS messages (frames `N/odom`, `N/base_link`, `N/laser`, `map`).

use multibot_msgs::builtin_interfaces::Time;
use multibot_msgs::convert::covariance_from_planar;
use multibot_msgs::geometry_msgs::{
    Point, Pose, PoseWithCovariance, Twist, TwistWithCovariance, Vector3,
};
use multibot_msgs::multibot_msgs::{
    LandmarkBearing, LandmarkBearings, RelativeObservation, RelativeObservations, ResetResponse,
    StepResponse, TeleportResponse,
};
use multibot_msgs::nav_msgs::{MapMetaData, OccupancyGrid, Odometry};
use multibot_msgs::sensor_msgs::{JointState, LaserScan};
use multibot_msgs::std_msgs::Header;
use multibot_msgs::FixedArray;
use multibot_sim::grid::Cell;
use multibot_sim::sensors::{Bearing, BearingSensor, RelativeSensor};
use multibot_sim::sim::{LaserConfig, Robot, Sim, SimError};
use multibot_sim::World;
use nalgebra::Matrix3;

fn twist(v: f64, w: f64) -> Twist {
    Twist {
        linear: Vector3 {
            x: v,
            y: 0.0,
            z: 0.0,
        },
        angular: Vector3 {
            x: 0.0,
            y: 0.0,
            z: w,
        },
    }
}

/// (wheel odometry, ground truth, joint states) of one robot.
pub fn odometry_messages(r: &Robot, t: &Time) -> (Odometry, Odometry, JointState) {
    let n = &r.config.name;
    let (vxy, vyaw) = r.odometry.variances();
    let cov = Matrix3::from_diagonal(&nalgebra::Vector3::new(
        vxy.max(1e-9),
        vxy.max(1e-9),
        vyaw.max(1e-9),
    ));
    let tw = TwistWithCovariance {
        twist: twist(r.twist.v, r.twist.w),
        covariance: FixedArray([0.0; 36]),
    };
    let odom = Odometry {
        header: Header::new(t.clone(), format!("{n}/odom")),
        child_frame_id: format!("{n}/base_link"),
        pose: PoseWithCovariance {
            pose: Pose::from(r.odometry.pose()),
            covariance: covariance_from_planar(&cov, 1e6),
        },
        twist: tw.clone(),
    };
    let truth = Odometry {
        header: Header::new(t.clone(), "map"),
        child_frame_id: format!("{n}/base_link"),
        pose: PoseWithCovariance {
            pose: Pose::from(&r.pose),
            covariance: FixedArray([0.0; 36]),
        },
        twist: tw,
    };
    let joints = JointState {
        header: Header::new(t.clone(), format!("{n}/base_link")),
        name: vec![
            format!("{n}/wheel_right_joint"),
            format!("{n}/wheel_left_joint"),
        ],
        position: vec![r.wheels.angle_right, r.wheels.angle_left],
        velocity: vec![r.wheels.speed_right, r.wheels.speed_left],
        effort: vec![r.effort[0], r.effort[1]],
    };
    (odom, truth, joints)
}

/// A LaserScan in `N/laser`.
pub fn scan_message(
    l: &LaserConfig,
    robot: &str,
    t: &Time,
    ranges: &[f32],
    rate: f64,
) -> LaserScan {
    LaserScan {
        header: Header::new(t.clone(), format!("{robot}/laser")),
        angle_min: l.angle_min() as f32,
        angle_max: (l.angle_min() + l.angle_increment() * (l.beams.saturating_sub(1)) as f64)
            as f32,
        angle_increment: l.angle_increment() as f32,
        time_increment: 0.0,
        scan_time: (1.0 / rate) as f32,
        range_min: l.min_range as f32,
        range_max: l.max_range as f32,
        ranges: ranges.to_vec(),
        intensities: Vec::new(),
    }
}

/// Landmark bearings in `N/base_link`; the stamp carries the timing error.
pub fn bearings_message(
    sim: &Sim,
    s: &BearingSensor,
    robot: &str,
    t: &Time,
    jitter: f64,
    b: &[Bearing],
) -> LandmarkBearings {
    let (model, err) = s.noise.as_msg();
    LandmarkBearings {
        header: Header::new(
            Time::from_secs_f64(t.as_secs_f64() + jitter),
            format!("{robot}/base_link"),
        ),
        bearings: b
            .iter()
            .map(|m| {
                let lm = &sim.world().landmarks[m.landmark];
                LandmarkBearing {
                    id: lm.id.clone(),
                    map_position: Point {
                        x: lm.x,
                        y: lm.y,
                        z: 0.0,
                    },
                    bearing: m.bearing,
                    noise_model: model,
                    bearing_error: err,
                }
            })
            .collect(),
    }
}

/// Relative observations of robot `i` (a high-level robot).
pub fn relative_message(
    sim: &Sim,
    s: &RelativeSensor,
    i: usize,
    t: &Time,
    obs: &[multibot_sim::sensors::RelativeObservation],
) -> RelativeObservations {
    let observer = sim.robots()[i].config.name.clone();
    RelativeObservations {
        header: Header::new(t.clone(), format!("{observer}/base_link")),
        observations: obs
            .iter()
            .map(|o| RelativeObservation {
                observer: observer.clone(),
                target: sim.robots()[o.target].config.name.clone(),
                range: o.range,
                bearing: o.bearing,
                range_stddev: s.range_stddev,
                bearing_stddev: s.bearing_stddev,
            })
            .collect(),
    }
}

/// The ground-truth world as an OccupancyGrid in `map` (0 free, 100 occupied, -1 unknown).
pub fn grid_message(w: &World, t: &Time) -> OccupancyGrid {
    let g = &w.grid;
    let (ox, oy) = g.origin();
    OccupancyGrid {
        header: Header::new(t.clone(), "map"),
        info: MapMetaData {
            map_load_time: t.clone(),
            resolution: g.resolution() as f32,
            width: g.width() as u32,
            height: g.height() as u32,
            origin: Pose::planar(ox, oy, 0.0),
        },
        data: g
            .cells()
            .iter()
            .map(|c| match c {
                Cell::Free => 0,
                Cell::Occupied => 100,
                Cell::Unknown => -1,
            })
            .collect(),
    }
}

fn outcome(r: Result<(), SimError>, ok: &str) -> (bool, String) {
    match r {
        Ok(()) => (true, ok.to_string()),
        Err(e) => {
            log::warn!("refused: {e}");
            (false, e.to_string())
        }
    }
}

pub fn reset_response(r: Result<(), SimError>) -> ResetResponse {
    let (success, message) = outcome(r, "reset");
    ResetResponse { success, message }
}

pub fn teleport_response(r: Result<(), SimError>) -> TeleportResponse {
    let (success, message) = outcome(r, "teleported");
    TeleportResponse { success, message }
}

pub fn step_response(success: bool, message: String, time: f64) -> StepResponse {
    StepResponse {
        success,
        message,
        sim_time: Time::from_secs_f64(time),
    }
}

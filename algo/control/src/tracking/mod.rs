//! In-process tracking simulation: path follower + torque loops + the simulator's dynamic
//! two-wheel model, with the tracking and chattering figures of the bench.

pub mod metrics;
pub mod paths;
pub mod plant;

use multibot_sim::dynamics::WheelParams;

use crate::error::{non_negative, positive, ControlError};
use crate::follower::{check_path, FollowStatus, FollowerConfig, PathFollower};
use crate::loops::{WheelLoopConfig, WheelTorqueLoop};
use crate::types::{wrap_angle, Feedback, MotionReference, Pose2};
pub use metrics::{distance_to_polyline, SignChanges, TrackingMetrics};
pub use paths::PaperPath;
pub use plant::{Plant, PlantConfig};

/// Scenario parameters of a tracking run.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingConfig {
    /// Control period (s).
    pub control_dt: f64,
    /// Time-out (s).
    pub max_time: f64,
    /// Start this far to the left of the path's first point, across its tangent (m).
    pub start_offset: f64,
    /// Start heading minus the path's initial tangent (rad).
    pub start_heading_error: f64,
    /// Maximum cross-track error and velocity error are taken after this time (s).
    pub settle_time: f64,
    /// The path follower.
    pub follower: FollowerConfig,
    /// The plant's measurement and actuation model.
    pub plant: PlantConfig,
    /// Dead band of the sign-change count of `s_v` (m/s).
    pub band_s_v: f64,
    /// Dead band of the sign-change count of `s_phi` (rad/s).
    pub band_s_phi: f64,
}

impl Default for TrackingConfig {
    /// 50 Hz control (a typical odometry rate); 150 s time-out (the longest path, ~30 m
    /// at 0.4 m/s, takes ~80 s); start 0.5 m off the path with 0.5 rad heading error (the
    /// paper's plots start off the path); errors after 5 s of settling; default follower
    /// and plant; sign-change dead bands of 0.01 m/s on `s_v` and 0.05 rad/s on `s_phi`
    /// (about twice the encoder-quantisation noise of each at 50 Hz and 2048 ticks/rev).
    fn default() -> Self {
        TrackingConfig {
            control_dt: 0.02,
            max_time: 150.0,
            start_offset: 0.5,
            start_heading_error: 0.5,
            settle_time: 5.0,
            follower: FollowerConfig::default(),
            plant: PlantConfig::default(),
            band_s_v: 0.01,
            band_s_phi: 0.05,
        }
    }
}

impl TrackingConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("control_dt", self.control_dt)?;
        positive("max_time", self.max_time)?;
        crate::error::finite("start_offset", self.start_offset)?;
        crate::error::finite("start_heading_error", self.start_heading_error)?;
        non_negative("settle_time", self.settle_time)?;
        non_negative("band_s_v", self.band_s_v)?;
        non_negative("band_s_phi", self.band_s_phi)?;
        self.follower.validate()?;
        self.plant.validate()
    }
}

/// One control period of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TraceSample {
    /// Time (s).
    pub t: f64,
    /// True pose.
    pub pose: Pose2,
    /// Measured speed (m/s).
    pub v: f64,
    /// Tracked (ramped) reference speed (m/s).
    pub v_ref: f64,
    /// Cross-track distance to the path (m).
    pub cross_track: f64,
    /// Commanded right torque (N m).
    pub u_right: f64,
    /// Commanded left torque (N m).
    pub u_left: f64,
    /// Velocity sliding variable.
    pub s_v: f64,
    /// Azimuth sliding variable.
    pub s_phi: f64,
    /// Azimuth error (rad).
    pub azimuth_error: f64,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct TrackingRun {
    /// Every control period.
    pub trace: Vec<TraceSample>,
    /// The figures.
    pub metrics: TrackingMetrics,
    /// Output singletons of the (velocity, azimuth) controllers at the end, where tuned.
    pub final_singletons: (Option<[f64; 5]>, Option<[f64; 5]>),
}

/// Start pose for `path` under `cfg` (offset to the left of the first tangent).
pub fn start_pose(path: &[(f64, f64)], cfg: &TrackingConfig) -> Result<Pose2, ControlError> {
    check_path(path)?;
    let p0 = path[0];
    let tangent = match path.get(1) {
        Some(p1) => (p1.1 - p0.1).atan2(p1.0 - p0.0),
        None => 0.0,
    };
    Ok(Pose2 {
        x: p0.0 - cfg.start_offset * tangent.sin(),
        y: p0.1 + cfg.start_offset * tangent.cos(),
        theta: wrap_angle(tangent + cfg.start_heading_error),
    })
}

/// Follows `path` with the loops of `loop_cfg` on a robot with true parameters `params`
/// until arrival or `max_time`.
pub fn run_tracking(
    path: &[(f64, f64)],
    loop_cfg: &WheelLoopConfig,
    params: &WheelParams,
    cfg: &TrackingConfig,
) -> Result<TrackingRun, ControlError> {
    check_path(path)?;
    cfg.validate()?;
    let mut follower = PathFollower::new(cfg.follower.clone())?;
    follower.set_path(path)?;
    let mut ctl = WheelTorqueLoop::new(loop_cfg.clone())?;
    let mut plant = Plant::new(*params, cfg.plant.clone(), start_pose(path, cfg)?)?;
    let dt = cfg.control_dt;
    let steps = (cfg.max_time / dt).ceil() as usize;
    let mut feedback = Feedback {
        azimuth: plant.pose().theta,
        ..Feedback::default()
    };
    let mut trace = Vec::with_capacity(steps.min(1 << 20));
    let mut flips_v = SignChanges::new(cfg.band_s_v);
    let mut flips_phi = SignChanges::new(cfg.band_s_phi);
    let mut flips_phi_raw = SignChanges::new(0.0);
    let (mut tv, mut prev_u) = (0.0, None::<(f64, f64)>);
    let (mut sq_ct, mut sq_v, mut n_v, mut max_ct) = (0.0, 0.0, 0usize, 0.0f64);
    let mut arrived = false;
    let mut t = 0.0;
    for _ in 0..steps {
        let pose = plant.pose();
        let out = follower.update(&pose)?;
        if out.status == FollowStatus::Arrived {
            arrived = true;
            break;
        }
        let effort = ctl.update(&out.reference, &feedback, dt)?;
        let sig = *ctl.signals();
        let cross_track = distance_to_polyline(path, (pose.x, pose.y));
        sq_ct += cross_track * cross_track;
        if t >= cfg.settle_time {
            max_ct = max_ct.max(cross_track);
            sq_v += sig.velocity_error * sig.velocity_error;
            n_v += 1;
        }
        flips_v.push(sig.velocity_s);
        flips_phi.push(sig.azimuth_s);
        flips_phi_raw.push(sig.azimuth_s);
        if let Some((r, l)) = prev_u {
            tv += (effort.right - r).abs() + (effort.left - l).abs();
        }
        prev_u = Some((effort.right, effort.left));
        trace.push(TraceSample {
            t,
            pose,
            v: feedback.v,
            v_ref: sig.v_reference,
            cross_track,
            u_right: effort.right,
            u_left: effort.left,
            s_v: sig.velocity_s,
            s_phi: sig.azimuth_s,
            azimuth_error: sig.azimuth_error,
        });
        feedback = plant.step(effort, dt)?;
        t += dt;
    }
    let n = trace.len().max(1) as f64;
    let duration = t.max(dt);
    let (energy_u2, work) = plant.energy();
    let end = path[path.len() - 1];
    let pose = plant.pose();
    let metrics = TrackingMetrics {
        duration,
        arrived,
        rms_cross_track: (sq_ct / n).sqrt(),
        max_cross_track: max_ct,
        rms_velocity_error: if n_v > 0 {
            (sq_v / n_v as f64).sqrt()
        } else {
            0.0
        },
        s_v_flips_per_s: flips_v.count as f64 / duration,
        s_phi_flips_per_s: flips_phi.count as f64 / duration,
        s_phi_raw_flips_per_s: flips_phi_raw.count as f64 / duration,
        torque_tv_per_s: tv / duration,
        energy_u2,
        work,
        final_goal_distance: ((pose.x - end.0).powi(2) + (pose.y - end.1).powi(2)).sqrt(),
        final_speed: plant.wheels().twist(plant.params()).v,
    };
    Ok(TrackingRun {
        trace,
        metrics,
        final_singletons: (
            ctl.velocity_controller().singletons(),
            ctl.azimuth_controller().singletons(),
        ),
    })
}

/// Drives the loops with `reference(t, measured feedback)` for `duration` seconds from
/// rest at the origin; returns the true plant state after each control period.
pub fn run_reference(
    loop_cfg: &WheelLoopConfig,
    params: &WheelParams,
    plant_cfg: &PlantConfig,
    control_dt: f64,
    duration: f64,
    mut reference: impl FnMut(f64, &Feedback) -> MotionReference,
) -> Result<Vec<ReferenceSample>, ControlError> {
    positive("control_dt", control_dt)?;
    positive("duration", duration)?;
    let mut ctl = WheelTorqueLoop::new(loop_cfg.clone())?;
    let mut plant = Plant::new(*params, plant_cfg.clone(), Pose2::default())?;
    let mut feedback = Feedback::default();
    let steps = (duration / control_dt).ceil() as usize;
    let mut out = Vec::with_capacity(steps.min(1 << 20));
    for k in 0..steps {
        let t = k as f64 * control_dt;
        let r = reference(t, &feedback);
        let effort = ctl.update(&r, &feedback, control_dt)?;
        feedback = plant.step(effort, control_dt)?;
        let twist = plant.wheels().twist(plant.params());
        out.push(ReferenceSample {
            t: t + control_dt,
            reference: r,
            v: twist.v,
            yaw_rate: twist.w,
            azimuth: plant.pose().theta,
            effort,
            azimuth_s: ctl.signals().azimuth_s,
            velocity_s: ctl.signals().velocity_s,
        });
    }
    Ok(out)
}

/// One period of [`run_reference`] (true plant state after the period).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSample {
    /// Time at the end of the period (s).
    pub t: f64,
    /// The reference used.
    pub reference: MotionReference,
    /// True speed (m/s).
    pub v: f64,
    /// True yaw rate (rad/s).
    pub yaw_rate: f64,
    /// True azimuth (rad).
    pub azimuth: f64,
    /// Commanded torques.
    pub effort: crate::types::WheelEffort,
    /// Azimuth sliding variable of the loop.
    pub azimuth_s: f64,
    /// Velocity sliding variable of the loop.
    pub velocity_s: f64,
}

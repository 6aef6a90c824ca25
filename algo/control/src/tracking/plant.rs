//! The in-process plant: `multibot_sim::dynamics` (the paper's two-wheel model) at a fine
//! step, a zero-order hold with an optional delay of whole control periods, and feedback
//! the way a robot measures it: speed and yaw rate from quantised wheel encoders over one
//! control period with the *nominal* geometry (so randomised true geometry biases them),
//! azimuth from a pose estimate (the true heading).

use std::collections::VecDeque;

use multibot_sim::dynamics::{self, WheelParams, WheelState};
use nalgebra::{Isometry2, Vector2};

use crate::error::{check_dt, positive, ControlError};
use crate::types::{Feedback, Pose2, WheelEffort};

/// Measurement and actuation model of the plant.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantConfig {
    /// Fine integration step of the dynamics (s).
    pub plant_dt: f64,
    /// Encoder ticks per wheel revolution; 0 = exact wheel angles.
    pub encoder_ticks: u32,
    /// Control periods between computing a command and applying it.
    pub delay_steps: usize,
    /// Wheel radius the odometry assumes (m).
    pub odometry_wheel_radius: f64,
    /// Half track the odometry assumes (m).
    pub odometry_half_track: f64,
}

impl Default for PlantConfig {
    /// 1 ms dynamics step (the simulator's); 2048 ticks/rev (a 512-line quadrature
    /// encoder); one period of delay (command computed from the previous odometry);
    /// odometry geometry = the simulator's nominal wheels (0.035 m, 0.12 m).
    fn default() -> Self {
        let nominal = WheelParams::default();
        PlantConfig {
            plant_dt: 0.001,
            encoder_ticks: 2048,
            delay_steps: 1,
            odometry_wheel_radius: nominal.wheel_radius,
            odometry_half_track: nominal.half_track,
        }
    }
}

impl PlantConfig {
    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("plant_dt", self.plant_dt)?;
        positive("odometry_wheel_radius", self.odometry_wheel_radius)?;
        positive("odometry_half_track", self.odometry_half_track)?;
        Ok(())
    }
}

/// The simulated robot.
#[derive(Debug, Clone)]
pub struct Plant {
    params: WheelParams,
    cfg: PlantConfig,
    wheels: WheelState,
    pose: Isometry2<f64>,
    pending: VecDeque<WheelEffort>,
    last_counts: [f64; 2],
    applied: WheelEffort,
    energy_u2: f64,
    work: f64,
}

impl Plant {
    /// A robot at rest at `start` with true parameters `params`.
    pub fn new(params: WheelParams, cfg: PlantConfig, start: Pose2) -> Result<Self, ControlError> {
        params.validate().map_err(ControlError::Plant)?;
        cfg.validate()?;
        crate::types::check_pose(&start)?;
        let pending = std::iter::repeat_n(WheelEffort::default(), cfg.delay_steps).collect();
        Ok(Plant {
            params,
            cfg,
            wheels: WheelState::default(),
            pose: Isometry2::new(Vector2::new(start.x, start.y), start.theta),
            pending,
            last_counts: [0.0; 2],
            applied: WheelEffort::default(),
            energy_u2: 0.0,
            work: 0.0,
        })
    }

    /// The true pose.
    pub fn pose(&self) -> Pose2 {
        Pose2 {
            x: self.pose.translation.x,
            y: self.pose.translation.y,
            theta: self.pose.rotation.angle(),
        }
    }

    /// The true wheel state.
    pub fn wheels(&self) -> &WheelState {
        &self.wheels
    }

    /// The true parameters.
    pub fn params(&self) -> &WheelParams {
        &self.params
    }

    /// The torques applied during the last period (after delay and clamping).
    pub fn applied(&self) -> WheelEffort {
        self.applied
    }

    /// Accumulated `integral of u_r^2 + u_l^2` and absolute work (J).
    pub fn energy(&self) -> (f64, f64) {
        (self.energy_u2, self.work)
    }

    fn counts(&self, angle: f64) -> f64 {
        if self.cfg.encoder_ticks == 0 {
            angle
        } else {
            let tick = 2.0 * std::f64::consts::PI / self.cfg.encoder_ticks as f64;
            (angle / tick).floor() * tick
        }
    }

    /// Queues `command` and advances one control period `dt`; returns the feedback
    /// measured at the end of the period. Non-finite commands are refused.
    pub fn step(&mut self, command: WheelEffort, dt: f64) -> Result<Feedback, ControlError> {
        check_dt(dt)?;
        crate::error::finite("effort.right", command.right)?;
        crate::error::finite("effort.left", command.left)?;
        self.pending.push_back(command);
        let effort = self.pending.pop_front().unwrap_or_default();
        let limit = self.params.max_effort;
        self.applied = WheelEffort {
            right: effort.right.clamp(-limit, limit),
            left: effort.left.clamp(-limit, limit),
        };
        let n = (dt / self.cfg.plant_dt).ceil().max(1.0) as usize;
        let h = dt / n as f64;
        let u = self.applied.as_array();
        for _ in 0..n {
            let before = (self.wheels.speed_right, self.wheels.speed_left);
            self.pose = dynamics::step(&self.params, &mut self.wheels, &self.pose, u, h);
            let wr = 0.5 * (before.0 + self.wheels.speed_right);
            let wl = 0.5 * (before.1 + self.wheels.speed_left);
            self.energy_u2 += (u[0] * u[0] + u[1] * u[1]) * h;
            self.work += ((u[0] * wr).abs() + (u[1] * wl).abs()) * h;
        }
        let counts = [
            self.counts(self.wheels.angle_right),
            self.counts(self.wheels.angle_left),
        ];
        let dr = (counts[0] - self.last_counts[0]) / dt;
        let dl = (counts[1] - self.last_counts[1]) / dt;
        self.last_counts = counts;
        let r = self.cfg.odometry_wheel_radius;
        Ok(Feedback {
            v: r * (dr + dl) / 2.0,
            yaw_rate: r * (dr - dl) / (2.0 * self.cfg.odometry_half_track),
            azimuth: self.pose.rotation.angle(),
        })
    }
}

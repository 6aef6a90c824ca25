//! Dynamic mode: the two-wheel mobile robot of `controller-sfsmnn.md` (seed 004), driven by
//! wheel torques (`wheel_effort [right, left]`, N m), integrated at a fine fixed step.
//!
//! Model: `I phi_ddot = (D_r - D_l) L`, `M v_dot = D_r + D_l`,
//! `I_w theta_ddot_{r,l} + c theta_dot_{r,l} = k u_{r,l} - r D_{r,l}`,
//! `v = r (theta_dot_r + theta_dot_l) / 2`, `phi_dot = r (theta_dot_r - theta_dot_l) / (2 L)`.
//! Eliminating the driving forces D with the rolling constraints gives two decoupled
//! first-order equations in the wheel-speed sum and difference:
//! `(I_w + M r^2 / 2) s_ddot = k (u_r + u_l) - c s_dot` for `s = theta_r + theta_l`, and
//! `(I_w + I r^2 / (2 L^2)) d_ddot = k (u_r - u_l) - c d_dot` for `d = theta_r - theta_l`,
//! which this module integrates exactly over each sub-step (constant input: exponential
//! approach), so the step size only matters for the pose integration.

use nalgebra::Isometry2;
use rand::Rng;

use crate::drive::{integrate, Twist2};

/// Physical parameters of a small indoor robot (defaults documented per field).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelParams {
    /// Mass M (kg); 4 kg, a small indoor base with battery and laser.
    pub mass: f64,
    /// Yaw inertia I about the centre of gravity (kg m^2); 0.05, a 4 kg disc of ~0.16 m radius.
    pub inertia: f64,
    /// Distance L from a wheel to the centre of gravity (m); 0.12 (0.24 m track).
    pub half_track: f64,
    /// Wheel radius r (m); 0.035.
    pub wheel_radius: f64,
    /// Wheel (plus reflected rotor) inertia I_w (kg m^2); 2e-4.
    pub wheel_inertia: f64,
    /// Viscous friction c (N m s / rad); 0.005: 0.1 N m holds 20 rad/s (0.7 m/s).
    pub friction: f64,
    /// Driving gain k (N m per unit input); 1: the input is the wheel torque in N m.
    pub gain: f64,
    /// Input saturation |u| (N m); 0.5.
    pub max_effort: f64,
}

impl Default for WheelParams {
    fn default() -> Self {
        WheelParams {
            mass: 4.0,
            inertia: 0.05,
            half_track: 0.12,
            wheel_radius: 0.035,
            wheel_inertia: 2e-4,
            friction: 0.005,
            gain: 1.0,
            max_effort: 0.5,
        }
    }
}

impl WheelParams {
    /// Rejects non-positive or non-finite values, naming the field.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("mass", self.mass),
            ("inertia", self.inertia),
            ("half_track", self.half_track),
            ("wheel_radius", self.wheel_radius),
            ("wheel_inertia", self.wheel_inertia),
            ("friction", self.friction),
            ("gain", self.gain),
            ("max_effort", self.max_effort),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be a positive number, got {v}"));
            }
        }
        Ok(())
    }

    /// Each parameter scaled by an independent factor uniform in [1 - spread, 1 + spread]
    /// (per-run randomisation: the controller must not rely on exact values).
    pub fn randomized<R: Rng + ?Sized>(&self, spread: f64, rng: &mut R) -> WheelParams {
        let s = spread.clamp(0.0, 0.9);
        let mut f = || {
            if s > 0.0 {
                rng.random_range(1.0 - s..=1.0 + s)
            } else {
                1.0
            }
        };
        WheelParams {
            mass: self.mass * f(),
            inertia: self.inertia * f(),
            half_track: self.half_track * f(),
            wheel_radius: self.wheel_radius * f(),
            wheel_inertia: self.wheel_inertia * f(),
            friction: self.friction * f(),
            gain: self.gain * f(),
            max_effort: self.max_effort,
        }
    }
}

/// State of the wheels (angles and speeds, rad and rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelState {
    pub angle_right: f64,
    pub angle_left: f64,
    pub speed_right: f64,
    pub speed_left: f64,
}

impl WheelState {
    /// Body twist from the wheel speeds.
    pub fn twist(&self, p: &WheelParams) -> Twist2 {
        Twist2 {
            v: p.wheel_radius * (self.speed_right + self.speed_left) / 2.0,
            w: p.wheel_radius * (self.speed_right - self.speed_left) / (2.0 * p.half_track),
        }
    }
}

/// Exact solution over `dt` of `m x_ddot = f - c x_dot` for the rate: returns (new rate,
/// integral of the rate over the step).
fn first_order(rate: f64, m: f64, f: f64, c: f64, dt: f64) -> (f64, f64) {
    let steady = f / c;
    let tau = m / c;
    let e = (-dt / tau).exp();
    let new_rate = steady + (rate - steady) * e;
    let integral = steady * dt + (rate - steady) * tau * (1.0 - e);
    (new_rate, integral)
}

/// Advances wheels and pose by `dt` with constant efforts `[right, left]` (clamped to
/// `max_effort`; non-finite efforts are the caller's to reject). Returns the new pose.
pub fn step(
    p: &WheelParams,
    wheels: &mut WheelState,
    pose: &Isometry2<f64>,
    effort: [f64; 2],
    dt: f64,
) -> Isometry2<f64> {
    let ur = effort[0].clamp(-p.max_effort, p.max_effort);
    let ul = effort[1].clamp(-p.max_effort, p.max_effort);
    let r2 = p.wheel_radius * p.wheel_radius;
    let m_sum = p.wheel_inertia + p.mass * r2 / 2.0;
    let m_diff = p.wheel_inertia + p.inertia * r2 / (2.0 * p.half_track * p.half_track);
    let (s_rate, s_int) = first_order(
        wheels.speed_right + wheels.speed_left,
        m_sum,
        p.gain * (ur + ul),
        p.friction,
        dt,
    );
    let (d_rate, d_int) = first_order(
        wheels.speed_right - wheels.speed_left,
        m_diff,
        p.gain * (ur - ul),
        p.friction,
        dt,
    );
    wheels.speed_right = (s_rate + d_rate) / 2.0;
    wheels.speed_left = (s_rate - d_rate) / 2.0;
    wheels.angle_right += (s_int + d_int) / 2.0;
    wheels.angle_left += (s_int - d_int) / 2.0;
    // Pose: the mean twist over the step (exact wheel-angle increments) along an arc.
    let mean = Twist2 {
        v: p.wheel_radius * s_int / 2.0 / dt,
        w: p.wheel_radius * d_int / (2.0 * p.half_track) / dt,
    };
    integrate(pose, mean, dt)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn equal_torques_drive_straight_to_the_steady_speed() {
        let p = WheelParams::default();
        let mut w = WheelState::default();
        let mut pose = Isometry2::identity();
        for _ in 0..10_000 {
            pose = step(&p, &mut w, &pose, [0.1, 0.1], 0.001);
        }
        let v_ss = p.wheel_radius * p.gain * 0.1 / p.friction;
        assert!(
            (w.twist(&p).v - v_ss).abs() < 1e-3 * v_ss,
            "v {} vs {}",
            w.twist(&p).v,
            v_ss
        );
        assert!(pose.translation.y.abs() < 1e-9 && pose.rotation.angle().abs() < 1e-12);
        assert!(pose.translation.x > 0.0);
    }

    #[test]
    fn matches_the_analytic_response() {
        // Wheel-speed sum from rest under constant input: k U / c (1 - exp(-c t / m_sum)).
        let p = WheelParams::default();
        let mut w = WheelState::default();
        let mut pose = Isometry2::identity();
        let t = 0.3;
        for _ in 0..300 {
            pose = step(&p, &mut w, &pose, [0.2, 0.2], 0.001);
        }
        let m_sum = p.wheel_inertia + p.mass * p.wheel_radius.powi(2) / 2.0;
        let tau = m_sum / p.friction;
        let sum = p.gain * 0.4 / p.friction * (1.0 - (-t / tau).exp());
        assert!((w.speed_right + w.speed_left - sum).abs() < 1e-9);
        // Distance: r/2 * integral of the sum.
        let dist =
            p.wheel_radius / 2.0 * p.gain * 0.4 / p.friction * (t - tau * (1.0 - (-t / tau).exp()));
        assert!(
            (pose.translation.x - dist).abs() < 1e-9,
            "{} vs {dist}",
            pose.translation.x
        );
    }

    #[test]
    fn opposite_torques_turn_in_place_and_input_saturates() {
        let p = WheelParams::default();
        let mut w = WheelState::default();
        let mut pose = Isometry2::identity();
        for _ in 0..1000 {
            pose = step(&p, &mut w, &pose, [5.0, -5.0], 0.001); // clamped to 0.5
        }
        assert!(pose.translation.vector.norm() < 1e-9);
        assert!(w.twist(&p).w > 0.0);
        let mut w2 = WheelState::default();
        let pose2 = (0..1000).fold(Isometry2::identity(), |q, _| {
            step(&p, &mut w2, &q, [0.5, -0.5], 0.001)
        });
        assert_eq!(pose.rotation.angle(), pose2.rotation.angle());
    }

    #[test]
    fn randomisation_is_seeded_and_bounded() {
        let p = WheelParams::default();
        let a = p.randomized(0.1, &mut ChaCha8Rng::seed_from_u64(3));
        let b = p.randomized(0.1, &mut ChaCha8Rng::seed_from_u64(3));
        assert_eq!(a, b);
        assert!(a != p && (a.mass / p.mass - 1.0).abs() <= 0.1 + 1e-12);
        assert_eq!(p.randomized(0.0, &mut ChaCha8Rng::seed_from_u64(3)), p);
        assert!(WheelParams { friction: 0.0, ..p }.validate().is_err());
    }
}

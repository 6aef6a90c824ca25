//! SFSMNN: the signed-distance fuzzy sliding-mode map of [`crate::fuzzy`] with on-line
//! tuning of layer 5 (the output singletons) driven by the chattering index.
//!
//! Tuning rule (applied after each output, to the magnitudes `g_S = m_PS = -m_NS` and
//! `g_B = m_PB = -m_NB`, so the table stays antisymmetric and `m_ZE = 0`):
//!
//! * chattering (`beta_k > 0`, see [`crate::chatter`]): the paper's
//!   `m(t+1) = m(t) - eta beta mu_i / sum mu`, taken on the magnitudes and scaled by the
//!   initial magnitude: `g_j <- g_j - eta * beta_k * share_j * g_j0`, where `share_j` is
//!   the layer-4 strength of the pair (`(y_-j + y_+j) / sum y`);
//! * recovery (`beta_k = 0` and `|d_s| >= recovery_threshold * spacing`: no chattering and
//!   the operating point far from the line): `g_j <- g_j + eta_r * share_j * g_j0`;
//! * bounds: `g_j` is clamped to `[min_scale, max_scale] * g_j0`, then `g_S <= g_B` is
//!   restored, so the singletons can neither collapse to zero nor explode and the table
//!   keeps its sign pattern and order.

use serde::{Deserialize, Serialize};

use crate::chatter::ChatterIndex;
use crate::controller::AxisController;
use crate::error::{check_dt, finite, invalid, non_negative, positive, ControlError};
use crate::fuzzy::{signed_distance, FuzzyNet, Layers};

/// SFSMNN parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SfsmnnConfig {
    /// Switching-line slope c (1/s): on the line the error decays as `exp(-c t)`.
    pub slope: f64,
    /// Distance between neighbouring input label centres (units of `d_s`).
    pub input_spacing: f64,
    /// Triangle half-width over the spacing (1 = neighbours cross at 0.5).
    pub width_ratio: f64,
    /// Initial `|m_PS| = |m_NS|` (output units, N m for the wheel loops).
    pub small: f64,
    /// Initial `|m_PB| = |m_NB|` (output units).
    pub big: f64,
    /// Whether layer 5 is tuned on line.
    pub tuning: bool,
    /// eta: shrink per sample per unit of beta, as a fraction of the initial magnitude.
    pub learning_rate: f64,
    /// eta_r: growth per sample during recovery, as a fraction of the initial magnitude.
    pub recovery_rate: f64,
    /// Recovery needs `|d_s| >= recovery_threshold * input_spacing`.
    pub recovery_threshold: f64,
    /// Window N of the chattering index (samples).
    pub chatter_window: usize,
    /// Sign dead band of the chattering index (units of `d_s`; see [`crate::chatter`]).
    pub chatter_deadband: f64,
    /// Lower bound of each magnitude over its initial value.
    pub min_scale: f64,
    /// Upper bound of each magnitude over its initial value.
    pub max_scale: f64,
}

impl Default for SfsmnnConfig {
    /// Azimuth loop of the default robot (sampled at 20-100 Hz): c = 3 /s; spacing 0.15 in
    /// `d_s` (rad/s); singletons 0.05 / 0.08 N m, i.e. a linear-zone slope of about 0.1 N m
    /// per unit of s (the PID baseline's kd) and at most 10 rad/s^2 of yaw acceleration;
    /// eta = 0.005 (a fully chattering window of 10 samples halves a fired pair in ~10
    /// samples), eta_r = 0.002, recovery beyond one spacing; dead band 0.015 in `d_s` (0.05 rad/s
    /// in s, about twice the yaw-rate quantisation of a 2048-tick encoder at 50 Hz); bounds
    /// 0.05x..1.5x of the initial values.
    fn default() -> Self {
        SfsmnnConfig {
            slope: 3.0,
            input_spacing: 0.15,
            width_ratio: 1.0,
            small: 0.05,
            big: 0.08,
            tuning: true,
            learning_rate: 0.005,
            recovery_rate: 0.002,
            recovery_threshold: 1.0,
            chatter_window: 10,
            chatter_deadband: 0.015,
            min_scale: 0.05,
            max_scale: 1.5,
        }
    }
}

impl SfsmnnConfig {
    /// Velocity loop in the integral form of `loops` (error = distance error, rate =
    /// velocity error): c = 3 /s, spacing 0.05 (m/s), singletons 0.16 / 0.25 N m (slope
    /// about 1 N m per m/s, the PID baseline's kd; the 0.25 N m cap leaves torque for the
    /// azimuth loop under the 0.5 N m wheel limit); dead band 0.003 in `d_s` (0.01 m/s in
    /// s, about twice the speed quantisation); the rest as [`Default`].
    pub fn velocity() -> Self {
        SfsmnnConfig {
            input_spacing: 0.05,
            small: 0.16,
            big: 0.25,
            chatter_deadband: 0.003,
            ..SfsmnnConfig::default()
        }
    }

    /// Rejects impossible values, naming the field.
    pub fn validate(&self) -> Result<(), ControlError> {
        positive("slope", self.slope)?;
        FuzzyNet::new(self.input_spacing, self.width_ratio, self.small, self.big)?;
        non_negative("learning_rate", self.learning_rate)?;
        non_negative("recovery_rate", self.recovery_rate)?;
        non_negative("recovery_threshold", self.recovery_threshold)?;
        non_negative("chatter_deadband", self.chatter_deadband)?;
        if self.chatter_window == 0 {
            return Err(invalid("chatter_window", "must be at least 1 sample"));
        }
        if !(self.min_scale.is_finite() && self.min_scale > 0.0 && self.min_scale <= 1.0) {
            return Err(invalid(
                "min_scale",
                format!("must be in (0, 1], got {}", self.min_scale),
            ));
        }
        if !(self.max_scale.is_finite() && self.max_scale >= 1.0) {
            return Err(invalid(
                "max_scale",
                format!("must be finite and >= 1, got {}", self.max_scale),
            ));
        }
        Ok(())
    }
}

/// The SFSMNN controller.
#[derive(Debug, Clone)]
pub struct Sfsmnn {
    cfg: SfsmnnConfig,
    net: FuzzyNet,
    chatter: ChatterIndex,
    last_s: Option<f64>,
    last_layers: Option<Layers>,
}

impl Sfsmnn {
    /// Validates and builds with the initial singletons.
    pub fn new(cfg: SfsmnnConfig) -> Result<Self, ControlError> {
        cfg.validate()?;
        let net = FuzzyNet::new(cfg.input_spacing, cfg.width_ratio, cfg.small, cfg.big)?;
        let chatter = ChatterIndex::new(cfg.chatter_window, cfg.chatter_deadband);
        Ok(Sfsmnn {
            cfg,
            net,
            chatter,
            last_s: None,
            last_layers: None,
        })
    }

    /// Current magnitudes over their initial values `(g_S / g_S0, g_B / g_B0)`.
    pub fn gain_scales(&self) -> (f64, f64) {
        let (s, b) = self.net.magnitudes();
        (s / self.cfg.small, b / self.cfg.big)
    }

    /// The chattering index beta of the last update.
    pub fn beta(&self) -> u32 {
        self.chatter.beta()
    }

    /// All layer values of the last update.
    pub fn last_layers(&self) -> Option<&Layers> {
        self.last_layers.as_ref()
    }

    /// The network (for inspection).
    pub fn net(&self) -> &FuzzyNet {
        &self.net
    }

    fn tune(&mut self, layers: &Layers, d_s: f64, beta: u32) {
        let c = &self.cfg;
        let (mut small, mut big) = self.net.magnitudes();
        let far = d_s.abs() >= c.recovery_threshold * c.input_spacing;
        for (k, g, g0) in [(1, &mut small, c.small), (2, &mut big, c.big)] {
            let share = layers.pair_share(k);
            if beta > 0 {
                *g -= c.learning_rate * beta as f64 * share * g0;
            } else if far {
                *g += c.recovery_rate * share * g0;
            }
            *g = g.clamp(c.min_scale * g0, c.max_scale * g0);
        }
        small = small.min(big);
        // Cannot fail: both are finite and positive and small <= big.
        let _ = self.net.set_magnitudes(small, big);
    }
}

impl AxisController for Sfsmnn {
    fn update(&mut self, e: f64, e_dot: f64, dt: f64) -> Result<f64, ControlError> {
        finite("e", e)?;
        finite("e_dot", e_dot)?;
        check_dt(dt)?;
        let (s, d_s) = signed_distance(e, e_dot, self.cfg.slope);
        finite("s", s)?;
        let layers = self.net.forward(d_s);
        let (_, beta) = self.chatter.push(d_s);
        if self.cfg.tuning {
            self.tune(&layers, d_s, beta);
        }
        self.last_s = Some(s);
        self.last_layers = Some(layers);
        Ok(layers.output)
    }

    fn reset(&mut self) {
        // Cannot fail: the initial values passed validation.
        let _ = self.net.set_magnitudes(self.cfg.small, self.cfg.big);
        self.chatter.reset();
        self.last_s = None;
        self.last_layers = None;
    }

    fn name(&self) -> &'static str {
        "SFSMNN"
    }

    fn sliding_variable(&self) -> Option<f64> {
        self.last_s
    }

    fn singletons(&self) -> Option<[f64; 5]> {
        Some(self.net.singletons())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fast double integrator `x_ddot = 100 u` sampled at 50 Hz with one sample of input
    /// delay; returns the chattering index beta after each step and the controller.
    fn run_double_integrator(cfg: SfsmnnConfig, steps: usize) -> (Vec<u32>, Vec<f64>, Sfsmnn) {
        let (gain, dt) = (100.0, 0.02);
        let mut c = Sfsmnn::new(cfg).unwrap();
        let (mut x, mut v, mut pending) = (0.5, 0.0, 0.0);
        let (mut betas, mut xs) = (Vec::new(), Vec::new());
        for _ in 0..steps {
            let u = c.update(x, v, dt).unwrap();
            let applied = std::mem::replace(&mut pending, u);
            x += v * dt + 0.5 * gain * applied * dt * dt;
            v += gain * applied * dt;
            betas.push(c.beta());
            xs.push(x);
        }
        (betas, xs, c)
    }

    fn too_large(tuning: bool) -> SfsmnnConfig {
        // Linear-zone slope 0.5 / 0.15 / sqrt(10) ~ 1.05 per unit s: the sampled loop gain
        // 0.02 * 100 * 1.05 ~ 2 is far beyond stability, so the output switches every
        // sample between the big singletons.
        SfsmnnConfig {
            small: 0.5,
            big: 1.0,
            chatter_deadband: 1e-3,
            tuning,
            ..SfsmnnConfig::default()
        }
    }

    #[test]
    fn tuning_removes_chattering_on_a_plant_that_chatters() {
        let (fixed, xs_fixed, _) = run_double_integrator(too_large(false), 1500);
        let (tuned, xs_tuned, c) = run_double_integrator(too_large(true), 1500);
        let tail_mean = |b: &[u32]| b[1000..].iter().sum::<u32>() as f64 / 500.0;
        let (b_fixed, b_tuned) = (tail_mean(&fixed), tail_mean(&tuned));
        // Fixed singletons: sign changes in most samples of the window (N = 10).
        assert!(b_fixed > 2.0, "fixed beta {b_fixed}");
        // Tuned: chattering index down by at least a factor of 10 after 20 s.
        assert!(b_tuned < 0.1 * b_fixed, "tuned beta {b_tuned} vs {b_fixed}");
        // And the state is regulated (the fixed loop oscillates with a large amplitude).
        let tail_max = |xs: &[f64]| xs[1000..].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(tail_max(&xs_tuned) < 0.01, "{}", tail_max(&xs_tuned));
        assert!(tail_max(&xs_fixed) > 5.0 * tail_max(&xs_tuned));
        // Gains shrank but stayed within bounds with the table's sign pattern.
        let (ss, sb) = c.gain_scales();
        assert!((0.05 - 1e-12..0.5).contains(&ss), "{ss}");
        assert!((0.05 - 1e-12..=1.5).contains(&sb), "{sb}");
        let m = AxisController::singletons(&c).unwrap();
        assert!(m[0] < m[1] && m[1] < 0.0 && m[2] == 0.0 && 0.0 < m[3] && m[3] < m[4]);
        assert_eq!(m[0], -m[4]);
        assert_eq!(m[1], -m[3]);
    }

    #[test]
    fn singletons_stay_bounded_and_recover_without_chattering() {
        let cfg = SfsmnnConfig {
            chatter_deadband: 0.0,
            ..SfsmnnConfig::default()
        };
        let mut c = Sfsmnn::new(cfg.clone()).unwrap();
        // Alternating large s: chattering in every sample drives both gains to the floor.
        for k in 0..2000 {
            let e = if k % 2 == 0 { 1.0 } else { -1.0 };
            c.update(e, 0.0, 0.01).unwrap();
        }
        let (ss, sb) = c.gain_scales();
        assert!((sb - cfg.min_scale).abs() < 1e-12, "{sb}");
        let m = AxisController::singletons(&c).unwrap();
        assert!(m[3] <= m[4] && ss >= cfg.min_scale - 1e-12, "{ss}");
        // A large error of constant sign (no chattering): the big pair recovers to the cap.
        for _ in 0..5000 {
            c.update(1.0, 0.0, 0.01).unwrap();
        }
        let (_, sb) = c.gain_scales();
        assert!((sb - cfg.max_scale).abs() < 1e-12, "{sb}");
        // Reset restores the initial singletons.
        c.reset();
        assert_eq!(c.gain_scales(), (1.0, 1.0));
        assert_eq!(c.beta(), 0);
    }

    #[test]
    fn untuned_output_is_the_static_map() {
        let cfg = SfsmnnConfig {
            tuning: false,
            ..SfsmnnConfig::default()
        };
        let mut c = Sfsmnn::new(cfg.clone()).unwrap();
        let net = FuzzyNet::new(cfg.input_spacing, cfg.width_ratio, cfg.small, cfg.big).unwrap();
        for k in -20..=20 {
            let (e, e_dot) = (k as f64 * 0.01, k as f64 * -0.02);
            let (_, d) = signed_distance(e, e_dot, cfg.slope);
            assert_eq!(c.update(e, e_dot, 0.02).unwrap(), net.forward(d).output);
        }
        assert!(Sfsmnn::new(SfsmnnConfig {
            min_scale: 0.0,
            ..cfg.clone()
        })
        .is_err());
        assert!(Sfsmnn::new(SfsmnnConfig {
            chatter_window: 0,
            ..cfg
        })
        .is_err());
    }
}

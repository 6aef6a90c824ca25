//! The chattering index of the paper: `alpha_k = 1` when the sliding variable changed sign
//! over one sample (`S(k) S(k-1) < 0`), `beta_k = sum of alpha over the last N samples`.
//!
//! The sign is read through a dead band `delta` (a Schmitt trigger): `S(k)` counts as
//! positive above `+delta`, negative below `-delta`, and keeps the previous sign inside the
//! band; `alpha_k = 1` when that sign flips from sample k-1 to k. With `delta = 0` this is
//! exactly `S(k) S(k-1) < 0`; a `delta` at the measurement-noise level keeps quantisation
//! noise around the surface from counting as chattering (a switching limit cycle crosses
//! the whole band).

use std::collections::VecDeque;

/// Windowed count of sign changes of a sliding variable.
#[derive(Debug, Clone, PartialEq)]
pub struct ChatterIndex {
    window: usize,
    deadband: f64,
    sign: f64,
    alphas: VecDeque<bool>,
    beta: u32,
}

impl ChatterIndex {
    /// An index over `window` samples (at least 1) with sign dead band `deadband` (>= 0).
    pub fn new(window: usize, deadband: f64) -> Self {
        let window = window.max(1);
        ChatterIndex {
            window,
            deadband: deadband.max(0.0),
            sign: 0.0,
            alphas: VecDeque::with_capacity(window),
            beta: 0,
        }
    }

    /// Adds the sample `s`; returns `(alpha_k, beta_k)`.
    pub fn push(&mut self, s: f64) -> (bool, u32) {
        let sign = if s > self.deadband {
            1.0
        } else if s < -self.deadband {
            -1.0
        } else {
            self.sign
        };
        let alpha = self.sign * sign < 0.0;
        self.sign = sign;
        if self.alphas.len() == self.window && self.alphas.pop_front() == Some(true) {
            self.beta -= 1;
        }
        self.alphas.push_back(alpha);
        if alpha {
            self.beta += 1;
        }
        (alpha, self.beta)
    }

    /// The current `beta`.
    pub fn beta(&self) -> u32 {
        self.beta
    }

    /// Window length N (samples).
    pub fn window(&self) -> usize {
        self.window
    }

    /// Forgets the history.
    pub fn reset(&mut self) {
        self.sign = 0.0;
        self.alphas.clear();
        self.beta = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_sign_changes_in_the_window() {
        let mut c = ChatterIndex::new(3, 0.0);
        assert_eq!(c.push(1.0), (false, 0));
        assert_eq!(c.push(-1.0), (true, 1));
        assert_eq!(c.push(1.0), (true, 2));
        assert_eq!(c.push(2.0), (false, 2));
        assert_eq!(c.push(-2.0), (true, 2)); // the first flip left the window
        assert_eq!(c.push(-1.0), (false, 1));
        assert_eq!(c.push(0.0), (false, 1)); // zero is no sign change
        c.reset();
        assert_eq!(c.beta(), 0);
        assert_eq!(c.push(-1.0), (false, 0));
    }

    #[test]
    fn dead_band_ignores_small_flips() {
        let mut c = ChatterIndex::new(10, 0.1);
        for k in 0..10 {
            c.push(if k % 2 == 0 { 0.05 } else { -0.05 });
        }
        assert_eq!(c.beta(), 0);
        c.push(0.5);
        assert_eq!(c.beta(), 0); // first definite sign: no flip yet
        c.push(-0.05); // inside the band: still positive
        assert_eq!(c.push(-0.2), (true, 1));
        assert_eq!(c.push(0.05), (false, 1));
        assert_eq!(c.push(0.15), (true, 2));
    }
}

//! The signed-distance single-input fuzzy sliding-mode map (SFSMC) as the paper's
//! five-layer network: input, membership (triangles), rule (fuzzy AND = min), consequence
//! (fuzzy OR = sum) and output (centre of area, link weights = output singletons).
//!
//! Switching line `s = e_dot + c e`; signed distance `d_s = s / sqrt(1 + c^2)`. Five labels
//! NB NS ZE PS PB on `d_s` with triangular memberships `mu(x) = max(1 - |x - m| / sigma, 0)`
//! centred at `{-2, -1, 0, 1, 2} * spacing`; the input is clamped to the outer centres, which
//! is the same as giving NB and PB shoulders, so some rule always fires. Rule table (from the
//! spec): `d_s` NB NS ZE PS PB -> `u` PB PS ZE NS NB.

use crate::error::{invalid, ControlError};

/// Linguistic labels, in ascending order (index 0 = NB).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Label {
    /// Negative big.
    Nb,
    /// Negative small.
    Ns,
    /// Zero.
    Ze,
    /// Positive small.
    Ps,
    /// Positive big.
    Pb,
}

impl Label {
    /// All labels in ascending order.
    pub const ALL: [Label; 5] = [Label::Nb, Label::Ns, Label::Ze, Label::Ps, Label::Pb];

    /// Position in [`Label::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// The rule table: `RULE_TABLE[i]` is the output label of the rule whose antecedent is
/// `Label::ALL[i]` (`d_s` NB -> `u` PB, ..., `d_s` PB -> `u` NB).
pub const RULE_TABLE: [Label; 5] = [Label::Pb, Label::Ps, Label::Ze, Label::Ns, Label::Nb];

/// Sliding variable `s = e_dot + c e` and signed distance `d_s = s / sqrt(1 + c^2)`.
pub fn signed_distance(e: f64, e_dot: f64, slope: f64) -> (f64, f64) {
    let s = e_dot + slope * e;
    (s, s / (1.0 + slope * slope).sqrt())
}

/// Triangular membership `max(1 - |x - centre| / width, 0)`.
pub fn triangle(x: f64, centre: f64, width: f64) -> f64 {
    (1.0 - (x - centre).abs() / width).max(0.0)
}

/// The values of every layer for one input (for inspection, tests and tuning).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layers {
    /// Layer 1: the (clamped) signed distance.
    pub input: f64,
    /// Layer 2: membership of each input label (ascending order).
    pub membership: [f64; 5],
    /// Layer 3: firing strength of each rule (indexed by antecedent label).
    pub rule: [f64; 5],
    /// Layer 4: strength of each output label (ascending order).
    pub consequence: [f64; 5],
    /// Layer 5: the centre-of-area output.
    pub output: f64,
}

impl Layers {
    /// Share of layer 4 carried by the label pair at distance `k` from ZE (1 = NS/PS,
    /// 2 = NB/PB): `(y_-k + y_+k) / sum y`, the paper's `mu_i / sum mu` factor.
    pub fn pair_share(&self, k: usize) -> f64 {
        let total: f64 = self.consequence.iter().sum();
        if total <= 0.0 || k == 0 || k > 2 {
            return 0.0;
        }
        (self.consequence[2 - k] + self.consequence[2 + k]) / total
    }
}

/// The five-layer network with antisymmetric output singletons
/// `m = [-big, -small, 0, small, big]` (ascending output labels).
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzyNet {
    spacing: f64,
    width: f64,
    small: f64,
    big: f64,
}

impl FuzzyNet {
    /// A network with input centres `k * spacing` (k = -2..2), triangle half-width
    /// `width_ratio * spacing` (> 0.5 so neighbouring triangles overlap) and singleton
    /// magnitudes `0 < small <= big`.
    pub fn new(spacing: f64, width_ratio: f64, small: f64, big: f64) -> Result<Self, ControlError> {
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(invalid(
                "input_spacing",
                format!("must be > 0, got {spacing}"),
            ));
        }
        if !(width_ratio.is_finite() && width_ratio > 0.5 && width_ratio <= 4.0) {
            return Err(invalid(
                "width_ratio",
                format!(
                    "must be in (0.5, 4] so that neighbouring labels overlap, got {width_ratio}"
                ),
            ));
        }
        let mut net = FuzzyNet {
            spacing,
            width: width_ratio * spacing,
            small: 0.0,
            big: 0.0,
        };
        net.set_magnitudes(small, big)?;
        Ok(net)
    }

    /// Sets the singleton magnitudes (`0 < small <= big`, finite).
    pub fn set_magnitudes(&mut self, small: f64, big: f64) -> Result<(), ControlError> {
        if !(small.is_finite() && small > 0.0) {
            return Err(invalid("small", format!("must be > 0, got {small}")));
        }
        if !(big.is_finite() && big >= small) {
            return Err(invalid(
                "big",
                format!("must be finite and >= small ({small}), got {big}"),
            ));
        }
        self.small = small;
        self.big = big;
        Ok(())
    }

    /// Singleton magnitudes `(small, big)`.
    pub fn magnitudes(&self) -> (f64, f64) {
        (self.small, self.big)
    }

    /// Output singletons (layer-5 link weights) in ascending label order.
    pub fn singletons(&self) -> [f64; 5] {
        [-self.big, -self.small, 0.0, self.small, self.big]
    }

    /// Input label centres in ascending order.
    pub fn centres(&self) -> [f64; 5] {
        [-2.0, -1.0, 0.0, 1.0, 2.0].map(|k| k * self.spacing)
    }

    /// Distance between neighbouring input centres (units of `d_s`).
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// Forward pass for the signed distance `d_s` (must be finite).
    pub fn forward(&self, d_s: f64) -> Layers {
        // Layer 1: pass-through; clamping to the outer centres gives NB/PB their shoulders.
        let input = d_s.clamp(-2.0 * self.spacing, 2.0 * self.spacing);
        // Layer 2: triangles.
        let centres = self.centres();
        let membership = centres.map(|m| triangle(input, m, self.width));
        // Layer 3: one antecedent per rule, so min() over it is the membership itself.
        let rule = membership;
        // Layer 4: sum the rules sharing a consequent.
        let mut consequence = [0.0; 5];
        for (i, out) in RULE_TABLE.iter().enumerate() {
            consequence[out.index()] += rule[i];
        }
        // Layer 5: centre of area with the singletons as weights.
        let total: f64 = consequence.iter().sum();
        let weighted: f64 = consequence
            .iter()
            .zip(self.singletons())
            .map(|(y, m)| y * m)
            .sum();
        let output = if total > 0.0 { weighted / total } else { 0.0 };
        Layers {
            input,
            membership,
            rule,
            consequence,
            output,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_table_is_antisymmetric_and_decreasing() {
        for (i, out) in RULE_TABLE.iter().enumerate() {
            assert_eq!(out.index(), 4 - i, "antecedent {i}");
        }
        let net = FuzzyNet::new(1.0, 1.0, 0.5, 1.0).unwrap();
        // Sign pattern: u has the opposite sign of d_s, zero at zero, odd, non-increasing.
        let mut last = f64::INFINITY;
        for k in -30..=30 {
            let d = k as f64 * 0.1;
            let u = net.forward(d).output;
            let u_neg = net.forward(-d).output;
            assert!((u + u_neg).abs() < 1e-12, "odd at {d}");
            assert!(u * d <= 0.0, "sign at {d}: {u}");
            assert!(u <= last + 1e-12, "monotone at {d}");
            last = u;
        }
        assert_eq!(net.forward(0.0).output, 0.0);
        assert_eq!(net.forward(-2.0).output, 1.0); // NB -> PB singleton
        assert_eq!(net.forward(-1.0).output, 0.5); // NS -> PS
        assert_eq!(net.forward(1.0).output, -0.5); // PS -> NS
        assert_eq!(net.forward(9.0).output, -1.0); // clamped: PB shoulder -> NB
    }

    #[test]
    fn centre_of_area_matches_hand_computed_values() {
        // Partition of unity (width = spacing): d = 0.5 fires ZE 0.5 and PS 0.5;
        // u = (0.5 * 0 + 0.5 * (-0.5)) / 1 = -0.25.
        let net = FuzzyNet::new(1.0, 1.0, 0.5, 1.0).unwrap();
        let l = net.forward(0.5);
        assert_eq!(l.membership, [0.0, 0.0, 0.5, 0.5, 0.0]);
        assert_eq!(l.consequence, [0.0, 0.5, 0.5, 0.0, 0.0]);
        assert!((l.output + 0.25).abs() < 1e-12);
        // d = -1.5: NB 0.5 -> PB (1.0), NS 0.5 -> PS (0.5): u = 0.75.
        assert!((net.forward(-1.5).output - 0.75).abs() < 1e-12);
        // Wider triangles (width 1.5): d = 0.25 fires NS 1/6, ZE 5/6, PS 1/2;
        // u = (1/6 * 0.5 + 5/6 * 0 + 1/2 * (-0.5)) / (1/6 + 5/6 + 1/2) = -1/9.
        let wide = FuzzyNet::new(1.0, 1.5, 0.5, 1.0).unwrap();
        let l = wide.forward(0.25);
        let expect_mu = [0.0, 1.0 / 6.0, 5.0 / 6.0, 0.5, 0.0];
        for (a, b) in l.membership.iter().zip(expect_mu) {
            assert!((a - b).abs() < 1e-12, "{:?}", l.membership);
        }
        assert!((l.output + 1.0 / 9.0).abs() < 1e-12, "{}", l.output);
        assert!((l.pair_share(1) - (1.0 / 6.0 + 0.5) / 1.5).abs() < 1e-12);
        assert_eq!(l.pair_share(2), 0.0);
    }

    #[test]
    fn signed_distance_is_the_euclidean_distance_to_the_line() {
        // Line e_dot + 2 e = 0; point (e, e_dot) = (1, 1): s = 3, distance 3 / sqrt(5).
        let (s, d) = signed_distance(1.0, 1.0, 2.0);
        assert_eq!(s, 3.0);
        assert!((d - 3.0 / 5f64.sqrt()).abs() < 1e-12);
        // The foot of the perpendicular lies on the line and is |d| away.
        let n = nalgebra::Vector2::new(2.0, 1.0) / 5f64.sqrt();
        let foot = nalgebra::Vector2::new(1.0, 1.0) - d * n;
        assert!((foot.y + 2.0 * foot.x).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_refused() {
        assert!(FuzzyNet::new(0.0, 1.0, 0.5, 1.0).is_err());
        assert!(FuzzyNet::new(1.0, 0.5, 0.5, 1.0).is_err());
        assert!(FuzzyNet::new(1.0, 1.0, 1.5, 1.0).is_err());
        assert!(FuzzyNet::new(1.0, 1.0, f64::NAN, 1.0).is_err());
        assert!(FuzzyNet::new(1.0, 1.0, 0.0, 1.0).is_err());
    }
}

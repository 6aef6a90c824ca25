//! Properties of the entropies and of the proposed utility (eq. 11-13).

use multibot_explore::{alpha_from_sigma, renyi, renyi_gain, shannon};
use proptest::prelude::*;

proptest! {
    #[test]
    fn gain_is_bounded_by_shannon(p in 0.0f64..=1.0, sigma in 1e-6f64..1e6) {
        let a = alpha_from_sigma(sigma);
        let g = renyi_gain(p, a);
        prop_assert!(g >= 0.0);
        prop_assert!(g <= shannon(p) + 1e-12);
    }

    #[test]
    fn gain_decreases_in_sigma(p in 0.0f64..=1.0, s1 in 1e-5f64..1e4, f in 1.0f64..100.0) {
        let s2 = s1 * f;
        let g1 = renyi_gain(p, alpha_from_sigma(s1));
        let g2 = renyi_gain(p, alpha_from_sigma(s2));
        prop_assert!(g2 <= g1 + 1e-12, "p {} s1 {} s2 {}: {} > {}", p, s1, s2, g2, g1);
    }

    #[test]
    fn renyi_is_below_shannon_and_decreasing_in_alpha(p in 0.001f64..0.999, a in 1.0001f64..1e3, f in 1.0f64..10.0) {
        let h = shannon(p);
        let h1 = renyi(p, a);
        let h2 = renyi(p, a * f);
        prop_assert!(h1 <= h + 1e-12);
        prop_assert!(h2 <= h1 + 1e-12);
        prop_assert!(h2 >= 0.0);
    }
}

#[test]
fn zero_gain_at_certain_cells() {
    for sigma in [1e-6, 1e-3, 0.1, 1.0, 100.0] {
        let a = alpha_from_sigma(sigma);
        assert_eq!(renyi_gain(0.0, a), 0.0);
        assert_eq!(renyi_gain(1.0, a), 0.0);
        assert!(
            renyi_gain(0.5, a).abs() < 1e-12,
            "uniform: H = H_alpha = 1 bit"
        );
    }
}

#[test]
fn renyi_tends_to_shannon_as_alpha_tends_to_one() {
    // Dense sampling of p; |H_alpha - H| shrinks roughly linearly with alpha - 1.
    for k in 1..200 {
        let p = k as f64 / 200.0;
        let h = shannon(p);
        let mut prev = f64::INFINITY;
        for e in [1e-1, 1e-2, 1e-3, 1e-4, 1e-5] {
            let d = (renyi(p, 1.0 + e) - h).abs();
            assert!(d <= prev + 1e-12, "p {p} eps {e}");
            assert!(d <= 2.0 * e, "p {p} eps {e}: {d}");
            prev = d;
        }
    }
}

#[test]
fn gain_extremes_of_sigma() {
    // sigma -> 0: alpha -> inf, gain -> H - H_inf; sigma -> inf: alpha -> 1, gain -> 0.
    let p: f64 = 0.3;
    let h_inf = -(0.7f64).log2();
    assert!((renyi_gain(p, alpha_from_sigma(1e-9)) - (shannon(p) - h_inf)).abs() < 1e-6);
    assert!(renyi_gain(p, alpha_from_sigma(1e9)) < 1e-8);
    assert_eq!(renyi_gain(p, alpha_from_sigma(f64::INFINITY)), 0.0);
}

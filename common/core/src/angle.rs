//! Angles: one wrapping convention for the whole stack, (-pi, pi].

use std::f64::consts::{PI, TAU};

/// Wraps an angle to (-pi, pi]: `-pi` maps to `pi`; finite inputs give finite outputs and NaN
/// stays NaN.
pub fn wrap_angle(a: f64) -> f64 {
    let mut w = a.rem_euclid(TAU);
    if w > PI {
        w -= TAU;
    }
    w
}

/// The signed shortest rotation from `from` to `to`, in (-pi, pi].
pub fn angle_diff(to: f64, from: f64) -> f64 {
    wrap_angle(to - from)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_the_half_open_range_and_keeps_the_direction() {
        assert_eq!(wrap_angle(0.25), 0.25);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-3.5 * PI) - 0.5 * PI).abs() < 1e-12);
        // rem_euclid of a tiny negative number rounds to exactly TAU: still in range.
        let w = wrap_angle(-1e-20);
        assert!(w > -PI && w <= PI, "{w}");
        for k in -50..50 {
            let a = k as f64 * 0.37;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!((w.sin() - a.sin()).abs() < 1e-9 && (w.cos() - a.cos()).abs() < 1e-9);
        }
        assert!(wrap_angle(f64::NAN).is_nan());
    }

    #[test]
    fn the_difference_is_the_short_way_round() {
        assert!((angle_diff(-3.0, 3.0) - (TAU - 6.0)).abs() < 1e-12);
        assert!((angle_diff(3.0, -3.0) + (TAU - 6.0)).abs() < 1e-12);
        assert!((angle_diff(1.0, 0.5) - 0.5).abs() < 1e-12);
    }
}

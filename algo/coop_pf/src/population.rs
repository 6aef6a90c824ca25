//! Population dynamics of the sub-swarms (the paper's eq. 3 and its Lotka-Volterra
//! generalisation), as pure functions on real-valued sizes.
//!
//! Lotka-Volterra competition (`logistic` when there is one swarm or `a = 0`):
//! `dN_j/dt = r_j N_j (K_j - N_j - sum_{i != j} a_ji N_i) / K_j`.

/// One explicit Euler step of length `dt` of the competition equations. `competition[j][i]`
/// is `a_ji`, the effect of swarm `i` on swarm `j` (the diagonal is ignored). Returns the
/// increments `dN_j` (not rounded).
pub fn lotka_volterra_increments(
    sizes: &[f64],
    growth: &[f64],
    capacity: &[f64],
    competition: &[Vec<f64>],
    dt: f64,
) -> Vec<f64> {
    (0..sizes.len())
        .map(|j| {
            let crowd: f64 = (0..sizes.len())
                .filter(|&i| i != j)
                .map(|i| competition[j][i] * sizes[i])
                .sum();
            dt * growth[j] * sizes[j] * (capacity[j] - sizes[j] - crowd) / capacity[j]
        })
        .collect()
}

/// Logistic increment `dt r N (K - N) / K` of one population.
pub fn logistic_increment(size: f64, growth: f64, capacity: f64, dt: f64) -> f64 {
    dt * growth * size * (capacity - size) / capacity
}

/// The coexistence equilibrium of two competing swarms,
/// `N1* = (K1 - a12 K2) / (1 - a12 a21)`, `N2* = (K2 - a21 K1) / (1 - a12 a21)`;
/// `None` when `a12 a21 = 1` or either is not positive (no coexistence).
pub fn two_swarm_equilibrium(k1: f64, k2: f64, a12: f64, a21: f64) -> Option<(f64, f64)> {
    let den = 1.0 - a12 * a21;
    if den.abs() < 1e-12 {
        return None;
    }
    let n1 = (k1 - a12 * k2) / den;
    let n2 = (k2 - a21 * k1) / den;
    (n1 > 0.0 && n2 > 0.0).then_some((n1, n2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn logistic_growth_reaches_the_carrying_capacity() {
        let mut n = 5.0;
        for _ in 0..200 {
            n += logistic_increment(n, 0.5, 40.0, 1.0);
        }
        assert!((n - 40.0).abs() < 1e-6, "{n}");
        // From above it declines to K too.
        let mut n = 70.0;
        for _ in 0..200 {
            n += logistic_increment(n, 0.5, 40.0, 1.0);
        }
        assert!((n - 40.0).abs() < 1e-6, "{n}");
        // Half capacity: the classic closed form N(t) = K / (1 + (K/N0 - 1) e^{-rt}) with a
        // small step agrees with the Euler integration.
        let (k, r, n0, t) = (40.0, 0.5, 5.0, 6.0);
        let mut n = n0;
        let steps = 60000;
        for _ in 0..steps {
            n += logistic_increment(n, r, k, t / steps as f64);
        }
        let exact = k / (1.0 + (k / n0 - 1.0) * f64::exp(-r * t));
        assert!((n - exact).abs() < 1e-3, "{n} {exact}");
    }

    #[test]
    fn two_competing_swarms_reach_the_known_equilibrium() {
        let (k1, k2, a12, a21) = (60.0, 40.0, 0.5, 0.4);
        let (e1, e2) = two_swarm_equilibrium(k1, k2, a12, a21).unwrap();
        assert!((e1 - 40.0 / 0.8).abs() < 1e-12 && (e2 - 16.0 / 0.8).abs() < 1e-12);
        let a = vec![vec![0.0, a12], vec![a21, 0.0]];
        let mut n = vec![5.0, 30.0];
        for _ in 0..500 {
            let d = lotka_volterra_increments(&n, &[0.5, 0.8], &[k1, k2], &a, 1.0);
            n[0] += d[0];
            n[1] += d[1];
        }
        assert!(
            (n[0] - e1).abs() < 1e-6 && (n[1] - e2).abs() < 1e-6,
            "{n:?}"
        );
        // Strong competition from swarm 1 (a21 K1 > K2): swarm 2 dies out.
        assert!(two_swarm_equilibrium(60.0, 40.0, 0.5, 0.9).is_none());
        let a = vec![vec![0.0, 0.5], vec![0.9, 0.0]];
        let mut n = vec![20.0, 20.0];
        for _ in 0..2000 {
            let d = lotka_volterra_increments(&n, &[0.5, 0.5], &[60.0, 40.0], &a, 1.0);
            n[0] += d[0];
            n[1] += d[1];
        }
        assert!((n[0] - 60.0).abs() < 1e-3 && n[1] < 1e-3, "{n:?}");
    }
}

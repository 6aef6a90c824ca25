//! Gradient Sarsa(lambda) with semi-MDP discounting on a small MDP with a closed-form value.
//!
//! A --0.5 s--> B (prob 1/2) or A --1.0 s--> C (prob 1/2); B --1.0 s--> end with reward 1;
//! C --0.3 s--> end with reward 1 (prob 1/2) or 0. One action per state, one indicator
//! feature per state. With gamma = 0.8 per second:
//! Q(B) = 0.8, Q(C) = 0.5 * 0.8^0.3, Q(A) = 0.5 * 0.8^0.5 Q(B) + 0.5 * 0.8 Q(C).

use multibot_learning::{GraWoLF, GraWoLFConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn sarsa_lambda_learns_the_closed_form_semi_mdp_values() {
    let g: f64 = 0.8;
    let qb = g;
    let qc = 0.5 * g.powf(0.3);
    let qa = 0.5 * g.powf(0.5) * qb + 0.5 * g * qc;
    for lambda in [0.0, 0.8] {
        let cfg = GraWoLFConfig {
            lambda,
            // alpha_k = 20 / (20 + k): close to a sample mean, so the estimate settles.
            critic_rate: 1.0,
            critic_decay: 20.0,
            trace_cutoff: 0.0,
            ..GraWoLFConfig::default()
        };
        let mut l = GraWoLF::new(cfg, 3).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..40_000 {
            // Each update's next value uses the weights before the update.
            if rng.random::<bool>() {
                let nq = l.q_of(&[1]).unwrap();
                l.critic_update(&[0], 0.0, 0.5, Some(nq)).unwrap();
                l.critic_update(&[1], g.powf(1.0), 1.0, None).unwrap();
            } else {
                let nq = l.q_of(&[2]).unwrap();
                l.critic_update(&[0], 0.0, 1.0, Some(nq)).unwrap();
                let r = if rng.random::<bool>() {
                    g.powf(0.3)
                } else {
                    0.0
                };
                l.critic_update(&[2], r, 0.3, None).unwrap();
            }
            l.end_episode();
        }
        let w = l.w();
        for (name, got, want) in [("A", w[0], qa), ("B", w[1], qb), ("C", w[2], qc)] {
            assert!(
                (got - want).abs() < 0.01,
                "lambda {lambda}: Q({name}) = {got}, closed form {want}"
            );
        }
    }
}

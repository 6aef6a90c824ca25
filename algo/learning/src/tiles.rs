//! Hashed tile coding (CMAC) of the 7-dimensional task state plus the action.
//!
//! Each of `tilings` tilings partitions the 8-dimensional (state, action) space into boxes:
//! `distance_tile` wide in the three distance dimensions, `velocity_tile` wide in the four
//! velocity dimensions, and the whole action line wide in the action dimension (the action
//! index `i` sits at coordinate `i / (NUM_ACTIONS - 1)` in `[0, 1]`, tile width 1). Tiling `k`
//! is displaced in dimension `d` by `((k (2 d + 1)) mod n) / n` of a tile width (the
//! asymmetric displacements of Sutton's `tiles3`; odd strides keep the tilings distinct in
//! every dimension). A (state, action) pair activates exactly one box per tiling, so it has
//! exactly `tilings` active binary features.
//!
//! Boxes are hashed (SplitMix64 finaliser over the tiling number and the eight integer box
//! coordinates) into a table of `2^table_bits` weights. Distinct boxes may collide and then
//! share a weight; nothing detects or avoids this (Sutton's "unsafe" hashing): a pair of
//! distinct boxes collides with probability `2^-table_bits`. The default table of 2^17
//! entries holds the boxes the game visits with a few percent occupancy (the bench prints
//! it). The hash is a pure function of its input: features are identical on every machine.

use serde::{Deserialize, Serialize};

use crate::error::{check_positive, invalid, Result};
use crate::policy::FeatureSet;

/// Dimensions of the task state (see [`crate::state::TaskState`]).
pub const STATE_DIMS: usize = 7;
/// Number of actions (navigation points on the action line).
pub const NUM_ACTIONS: usize = 7;
/// The first `DISTANCE_DIMS` state dimensions are distances, the rest velocities.
pub const DISTANCE_DIMS: usize = 3;

/// Tile-coding parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TileConfig {
    /// Number of tilings (active features per (state, action)); 16 as in the paper.
    pub tilings: usize,
    /// Tile width in the distance dimensions (m); 0.8 m (800 mm) as in the paper.
    pub distance_tile: f64,
    /// Tile width in the velocity dimensions (m/s); 1.6 m/s (1600 mm/s) as in the paper.
    pub velocity_tile: f64,
    /// log2 of the hash table size; 17 (131072 weights, 1 MiB per f64 vector): a few
    /// percent occupancy after 4000 trials, so collisions are rare.
    pub table_bits: u32,
}

impl Default for TileConfig {
    fn default() -> Self {
        TileConfig {
            tilings: 16,
            distance_tile: 0.8,
            velocity_tile: 1.6,
            table_bits: 17,
        }
    }
}

impl TileConfig {
    /// Rejects impossible values, naming the parameter.
    pub fn validate(&self) -> Result<()> {
        if self.tilings == 0 || self.tilings > 1024 {
            return Err(invalid(
                "tiles.tilings",
                format!("must lie in 1..=1024, got {}", self.tilings),
            ));
        }
        check_positive("tiles.distance_tile", self.distance_tile)?;
        check_positive("tiles.velocity_tile", self.velocity_tile)?;
        if !(4..=28).contains(&self.table_bits) {
            return Err(invalid(
                "tiles.table_bits",
                format!("must lie in 4..=28, got {}", self.table_bits),
            ));
        }
        Ok(())
    }
}

/// The hashed tile coder.
#[derive(Debug, Clone, PartialEq)]
pub struct TileCoder {
    cfg: TileConfig,
    inv_width: [f64; STATE_DIMS],
    mask: u64,
}

/// SplitMix64 finaliser: a bijective, well-mixing 64-bit hash step.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl TileCoder {
    /// A coder; the configuration is validated.
    pub fn new(cfg: TileConfig) -> Result<Self> {
        cfg.validate()?;
        let mut inv_width = [0.0; STATE_DIMS];
        for (d, w) in inv_width.iter_mut().enumerate() {
            *w = if d < DISTANCE_DIMS {
                1.0 / cfg.distance_tile
            } else {
                1.0 / cfg.velocity_tile
            };
        }
        Ok(TileCoder {
            cfg,
            inv_width,
            mask: (1u64 << cfg.table_bits) - 1,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TileConfig {
        &self.cfg
    }

    /// Number of weights (hash table entries).
    pub fn table_size(&self) -> usize {
        1usize << self.cfg.table_bits
    }

    /// Active features per (state, action): the number of tilings.
    pub fn tilings(&self) -> usize {
        self.cfg.tilings
    }

    /// Displacement of tiling `k` in dimension `d`, in tile widths.
    fn offset(&self, k: usize, d: usize) -> f64 {
        let n = self.cfg.tilings;
        ((k * (2 * d + 1)) % n) as f64 / n as f64
    }

    /// Hash of the state part of tiling `k` (the action coordinate is mixed in later).
    fn state_hash(&self, state: &[f64; STATE_DIMS], k: usize) -> u64 {
        let mut h = mix(k as u64 ^ 0x6a09_e667_f3bc_c908);
        for (d, x) in state.iter().enumerate() {
            // Inputs are clamped by the caller; a non-finite value (a bug) still maps to a
            // box (`as` saturates), never panics.
            let c = (x * self.inv_width[d] + self.offset(k, d)).floor() as i64;
            h = mix(h
                ^ (c as u64)
                    .wrapping_add(d as u64)
                    .wrapping_mul(0x9e37_79b9_7f4a_7c15));
        }
        h
    }

    /// Action box of action `a` in tiling `k` (0 or 1: the tile is the whole line).
    fn action_box(&self, a: usize, k: usize) -> u64 {
        let u = a as f64 / (NUM_ACTIONS - 1) as f64;
        (u + self.offset(k, STATE_DIMS)).floor() as u64
    }

    fn index(&self, state_hash: u64, action_box: u64) -> u32 {
        (mix(state_hash ^ action_box.wrapping_mul(0xc2b2_ae3d_27d4_eb4f)) & self.mask) as u32
    }

    /// Active features of one (state, action) pair: exactly `tilings` indices, tiling order.
    pub fn encode(&self, state: &[f64; STATE_DIMS], action: usize) -> Vec<u32> {
        (0..self.cfg.tilings)
            .map(|k| self.index(self.state_hash(state, k), self.action_box(action, k)))
            .collect()
    }

    /// Active features of the state with every action: a [`FeatureSet`] of `NUM_ACTIONS`
    /// actions with `tilings` features each.
    pub fn encode_all(&self, state: &[f64; STATE_DIMS]) -> FeatureSet {
        let n = self.cfg.tilings;
        let mut indices = vec![0u32; NUM_ACTIONS * n];
        for k in 0..n {
            let h = self.state_hash(state, k);
            for a in 0..NUM_ACTIONS {
                indices[a * n + k] = self.index(h, self.action_box(a, k));
            }
        }
        FeatureSet::from_parts(NUM_ACTIONS, n, indices)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn coder() -> TileCoder {
        TileCoder::new(TileConfig::default()).unwrap()
    }

    fn shared(a: &[u32], b: &[u32]) -> usize {
        a.iter().zip(b).filter(|(x, y)| x == y).count()
    }

    const S: [f64; STATE_DIMS] = [1.3, 0.4, -0.2, -0.5, 0.1, 0.3, -0.2];

    #[test]
    fn sixteen_active_features_per_state_action() {
        let c = coder();
        for a in 0..NUM_ACTIONS {
            let f = c.encode(&S, a);
            assert_eq!(f.len(), 16);
            assert!(f.iter().all(|&i| (i as usize) < c.table_size()));
        }
        let all = c.encode_all(&S);
        for a in 0..NUM_ACTIONS {
            assert_eq!(all.action(a), c.encode(&S, a).as_slice());
        }
    }

    #[test]
    fn nearby_states_share_most_tiles_far_ones_few() {
        let c = coder();
        let base = c.encode(&S, 3);
        // 5 cm in one distance dimension: a boundary in at most one or two tilings.
        let mut near = S;
        near[1] += 0.05;
        assert!(shared(&base, &c.encode(&near, 3)) >= 14);
        // 10 cm/s in one velocity dimension (1/16 tile).
        let mut near_v = S;
        near_v[4] += 0.1;
        assert!(shared(&base, &c.encode(&near_v, 3)) >= 14);
        // Half a tile: about half the tilings change.
        let mut half = S;
        half[2] += 0.4;
        let h = shared(&base, &c.encode(&half, 3));
        assert!((6..=10).contains(&h), "half-tile shift shares {h}");
        // Beyond a tile width in one dimension: no box in common (collisions aside).
        let mut far = S;
        far[0] += 2.0;
        assert!(shared(&base, &c.encode(&far, 3)) <= 1);
    }

    #[test]
    fn actions_generalise_along_the_line_but_stay_distinct() {
        let c = coder();
        let f: Vec<Vec<u32>> = (0..NUM_ACTIONS).map(|a| c.encode(&S, a)).collect();
        for a in 0..NUM_ACTIONS {
            for b in (a + 1)..NUM_ACTIONS {
                let s = shared(&f[a], &f[b]);
                // Shared tilings = 16 (1 - |u_a - u_b|) up to rounding.
                let expect = 16.0 * (1.0 - (b - a) as f64 / 6.0);
                assert!((s as f64 - expect).abs() <= 1.0, "{a},{b}: {s} vs {expect}");
                assert!(s < 16, "actions {a} and {b} indistinguishable");
            }
        }
    }

    #[test]
    fn deterministic_and_config_checked() {
        assert_eq!(coder().encode(&S, 2), coder().encode(&S, 2));
        let bad = TileConfig {
            velocity_tile: f64::NAN,
            ..TileConfig::default()
        };
        let e = TileCoder::new(bad).unwrap_err().to_string();
        assert!(e.contains("tiles.velocity_tile"), "{e}");
    }
}

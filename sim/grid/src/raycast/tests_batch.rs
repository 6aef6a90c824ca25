//! Tests of batch casting and of the lane kernels: every result bit-identical to the
//! reference DDA, on every kernel this CPU runs, whatever the mix of rays in a batch.

use super::tests::{heading, start};
use super::{
    cast_dda_dir_cell, fan_directions, maps, vector_available, Kernel, RayBatch, RayCaster,
    RayCasterConfig,
};
use crate::{Cell, Grid};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A ray as (x, y, dx, dy).
pub(super) type Ray = (f64, f64, f64, f64);

/// Casts `rays` as one batch (on every kernel, distances only and with cells) and checks
/// every result against [`cast_dda_dir_cell`]: same cell, same distance bits.
pub(super) fn assert_batch(g: &Grid, rc: &RayCaster, rays: &[Ray]) {
    let mut batch = RayBatch::with_capacity(rays.len());
    for &(x, y, dx, dy) in rays {
        batch.push(x, y, dx, dy);
    }
    let mut rc = rc.clone();
    for on in Kernel::available() {
        rc.set_kernel(on).unwrap();
        let mut d = vec![f64::NAN; rays.len()];
        let mut dc = vec![f64::NAN; rays.len()];
        let mut cells = vec![Some((7, 7)); rays.len()];
        rc.cast_batch(&batch, &mut d);
        rc.cast_batch_cells(&batch, &mut dc, &mut cells);
        for (i, &(x, y, dx, dy)) in rays.iter().enumerate() {
            let want = cast_dda_dir_cell(g, x, y, dx, dy, rc.max_range());
            let msg = format!("ray {i} ({x}, {y}, {dx}, {dy}), kernel {on}");
            assert_eq!(
                d[i].to_bits(),
                want.0.to_bits(),
                "{msg}: {} vs {want:?}",
                d[i]
            );
            assert_eq!(dc[i].to_bits(), want.0.to_bits(), "{msg}");
            assert_eq!(cells[i], want.1, "{msg}");
        }
    }
}

/// `n` rays from [`start`]s along [`heading`]s (directions by `sin_cos`).
fn random_rays(g: &Grid, n: usize, rng: &mut ChaCha8Rng) -> Vec<Ray> {
    (0..n)
        .map(|_| {
            let (x, y) = start(g, rng);
            let (s, c) = heading(rng).sin_cos();
            (x, y, c, s)
        })
        .collect()
}

#[test]
fn kernel_is_reported() {
    let g = Grid::free(4, 4, 0.1, (0.0, 0.0)).unwrap();
    let mut rc = RayCaster::new(&g, 1.0);
    let avail = Kernel::available();
    assert_eq!(rc.kernel(), Kernel::best());
    assert!(avail.contains(&Kernel::best()));
    assert_eq!(
        Kernel::best() == Kernel::Avx2,
        Kernel::Avx2.supported() && !vector_available()
    );
    assert!(avail.contains(&Kernel::PerRay) && avail.contains(&Kernel::Lanes));
    assert_eq!(vector_available(), avail.contains(&Kernel::Avx512));
    assert_eq!(rc.vector_kernel(), Kernel::best() != Kernel::PerRay);
    rc.set_vector_kernel(false);
    assert_eq!(rc.kernel(), Kernel::PerRay);
    assert!(!rc.vector_kernel());
    for k in Kernel::ALL {
        assert_eq!(Kernel::from_name(k.name()), Ok(k));
        match rc.set_kernel(k) {
            Ok(()) => assert!(k.supported() && rc.kernel() == k),
            Err(e) => {
                assert!(!k.supported());
                assert!(e.to_string().contains("does not run"), "{e}");
                assert_ne!(rc.kernel(), k);
            }
        }
    }
    assert!(Kernel::from_name("sse9").is_err());
    #[cfg(target_arch = "x86_64")]
    assert_eq!(
        Kernel::Avx2.supported(),
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    );
    // What this machine runs, for the test log.
    eprintln!(
        "kernels this CPU runs: {:?}",
        avail.iter().map(|k| k.name()).collect::<Vec<_>>()
    );
}

#[test]
fn batches_match_dda_on_worlds_and_noise() {
    let mut rng = ChaCha8Rng::seed_from_u64(51);
    let worlds = [
        maps::office(12.0, 0.05, 4),
        maps::cave(10.0, 0.05, 5),
        maps::arena(12.0, 0.05, 6),
        maps::noise(140, 90, 0.1, (-3.0, 1.0), 0.05, 52),
        maps::noise(40, 60, 0.25, (2.0, -1.0), 0.4, 53),
    ];
    for g in &worlds {
        for range in [0.3, 10.0, 1e3] {
            let rc = RayCaster::new(g, range);
            let rays = random_rays(g, 4000, &mut rng);
            assert_batch(g, &rc, &rays);
        }
    }
}

#[test]
fn every_config_is_exact_in_batches() {
    let mut rng = ChaCha8Rng::seed_from_u64(54);
    let g = maps::office(8.0, 0.05, 33);
    for (n_sub, jump_min) in [(0, 1), (0, 4), (1, 1), (2, 2), (4, 3), (16, 2), (64, 1)] {
        let cfg = RayCasterConfig {
            sectors_per_octant: n_sub,
            jump_min,
        };
        let rc = RayCaster::with_config(&g, 10.0, &cfg).unwrap();
        let rays = random_rays(&g, 1500, &mut rng);
        assert_batch(&g, &rc, &rays);
    }
}

#[test]
fn bad_rays_mixed_into_a_batch() {
    // Every kind of bad or special ray, shuffled among good ones: each gets the scalar
    // caster's answer and its neighbours are unaffected.
    let mut g = Grid::free(60, 40, 0.1, (-1.0, -2.0)).unwrap();
    g.set(20, 20, Cell::Occupied);
    g.set(21, 20, Cell::Unknown);
    let rc = RayCaster::new(&g, 5.0);
    let special: Vec<Ray> = vec![
        (f64::NAN, 0.0, 1.0, 0.0),
        (0.0, f64::INFINITY, 1.0, 0.0),
        (f64::NEG_INFINITY, f64::NAN, 0.0, 1.0),
        (1e300, 0.0, 1.0, 0.0),
        (-1.7e308, 0.0, 1.0, 0.0),
        (0.5, 0.5, 0.0, 0.0),
        (0.5, 0.5, f64::NAN, 1.0),
        (0.5, 0.5, 2.0, 0.0),
        (0.5, 0.5, 0.6, 0.6),
        (0.5, 0.5, 1.0 + 4e-10, 0.0),
        (-1.5, 0.0, 1.0, 0.0),
        (5.0 + 1e-12, 0.0, -1.0, 0.0),
        (1.05, 0.05, 1.0, 0.0),
        (1.15, 0.05, 0.0, -1.0),
        (-1.0, -2.0, 1.0, 0.0),
        (4.99999, 1.99999, -1.0, -0.0),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(55);
    let mut rays = Vec::new();
    for k in 0..40 {
        for &r in &special {
            if rng.random_bool(0.5) {
                rays.push(r);
            }
            for _ in 0..rng.random_range(0..(k % 9 + 1)) {
                let (x, y) = start(&g, &mut rng);
                let (s, c) = heading(&mut rng).sin_cos();
                rays.push((x, y, c, s));
            }
        }
    }
    assert_batch(&g, &rc, &rays);
    assert_batch(&g, &rc, &special);
}

#[test]
fn batch_lengths_and_short_outputs() {
    // Every length around the lane and vector counts (tails), an empty batch, and outputs
    // shorter than the batch (only that many rays are cast, the rest untouched).
    let g = maps::cave(6.0, 0.05, 9);
    let rc = RayCaster::new(&g, 10.0);
    let mut rng = ChaCha8Rng::seed_from_u64(56);
    for n in 0..80 {
        let rays = random_rays(&g, n, &mut rng);
        assert_batch(&g, &rc, &rays);
    }
    let mut b = RayBatch::new();
    assert!(b.is_empty());
    for i in 0..50 {
        b.push_angle(3.0, 3.0, i as f64 * 0.1);
    }
    assert_eq!(b.len(), 50);
    assert_eq!(b.get(50), None);
    let mut out = vec![-1.0; 20];
    rc.cast_batch(&b, &mut out);
    let mut cells = vec![None; 10];
    let mut out2 = vec![-1.0; 30];
    rc.cast_batch_cells(&b, &mut out2, &mut cells);
    for i in 0..30 {
        let (x, y, dx, dy) = b.get(i).unwrap();
        let want = rc.cast_dir_cell(x, y, dx, dy);
        if i < 20 {
            assert_eq!(out[i].to_bits(), want.0.to_bits());
        }
        if i < 10 {
            assert_eq!((out2[i], cells[i]), want);
        } else {
            assert_eq!(out2[i], -1.0, "beyond the cells slice: not cast");
        }
    }
    b.clear();
    assert!(b.is_empty());
    rc.cast_batch(&b, &mut out);
}

#[test]
fn fans_are_the_same_on_every_kernel() {
    let g = maps::office(20.0, 0.05, 1);
    let mut rc = RayCaster::new(&g, 10.0);
    let inc = 1.5 * std::f64::consts::PI / 1080.0;
    let mut dirs = vec![[0.0; 2]; 1080];
    for q in super::bench::random_free_queries(&g, 30, 57) {
        fan_directions(q.theta, inc, &mut dirs);
        let kernels = Kernel::available();
        let n = kernels.len();
        let mut got = vec![vec![0f32; 1080]; n];
        let mut got64 = vec![vec![0f64; 1080]; n];
        let mut by_dirs = vec![vec![0f32; 1080]; n];
        for (k, &kernel) in kernels.iter().enumerate() {
            rc.set_kernel(kernel).unwrap();
            rc.cast_fan(q.x, q.y, q.theta, inc, &mut got[k]);
            rc.cast_fan_f64(q.x, q.y, q.theta, inc, &mut got64[k]);
            rc.cast_fan_dirs(q.x, q.y, &dirs, &mut by_dirs[k]);
            // Each beam is the per-ray caster's (and so the reference's) on its vector.
            for (i, &[dx, dy]) in dirs.iter().enumerate() {
                let want = rc.cast_dir(q.x, q.y, dx, dy);
                assert_eq!(got64[k][i].to_bits(), want.to_bits(), "{kernel} beam {i}");
            }
        }
        for k in 1..n {
            assert_eq!(got[0], got[k], "{}", kernels[k]);
            assert_eq!(got64[0], got64[k], "{}", kernels[k]);
            assert_eq!(by_dirs[0], by_dirs[k], "{}", kernels[k]);
        }
        assert_eq!(by_dirs[0], got[0]);
        // Fewer directions than outputs: only those beams are cast.
        let mut short = vec![-1f32; 1080];
        rc.cast_fan_dirs(q.x, q.y, &dirs[..100], &mut short);
        assert_eq!(&short[..100], &got[0][..100]);
        assert!(short[100..].iter().all(|&d| d == -1.0));
    }
}

#[test]
fn range_threshold_is_the_product_test() {
    use super::table::t_max;
    let mut rng = ChaCha8Rng::seed_from_u64(58);
    for _ in 0..2000 {
        let res = [0.05, 0.1, 1.0 / 16.0, rng.random_range(1e-3..2.0)][rng.random_range(0..4)];
        let range = [0.0, 1e-9, 10.0, 1e9, rng.random_range(0.0..100.0)][rng.random_range(0..5)];
        let tm = t_max(res, range);
        assert!(tm * res <= range, "{res} {range}");
        assert!(tm.next_up() * res > range, "{res} {range}");
        for _ in 0..20 {
            let t = tm * rng.random_range(0.999..1.001);
            assert_eq!(t > tm, t * res > range);
        }
    }
    assert_eq!(t_max(0.05, f64::INFINITY), f64::INFINITY);
    assert_eq!(t_max(0.05, f64::MAX), f64::INFINITY);
}

#[test]
fn kernel_table_codes_round_bounds_down() {
    use super::table::{pack_table, VECTOR_LEVELS};
    // Levels increase; every code stands for a level no larger than the bound it encodes,
    // and the largest such level; blocking cells are 0; slice 0 low nibble, slice 1 high.
    assert!(VECTOR_LEVELS.windows(2).all(|w| w[0] < w[1]));
    assert_eq!(VECTOR_LEVELS[0], 0);
    let np = 256;
    let mask: Vec<bool> = (0..np).map(|i| i % 17 == 0).collect();
    for sectors in [1, 8, 16] {
        let jumps: Vec<u8> = (0..sectors * np).map(|i| (i * 7 % 256) as u8).collect();
        let t = pack_table(&jumps, &mask, np);
        assert_eq!(t.len(), sectors.div_ceil(2) * np + 3);
        for q in 0..sectors.div_ceil(2) {
            for i in 0..np {
                let b = t[q * np + i];
                if mask[i] {
                    assert_eq!(b, 0);
                    continue;
                }
                if 2 * q + 1 >= sectors {
                    assert_eq!(b >> 4, 0, "no odd sector");
                }
                for (slice, code) in [(0, b & 0xf), (1, b >> 4)] {
                    if 2 * q + slice >= sectors {
                        continue;
                    }
                    let j = jumps[(2 * q + slice) * np + i];
                    assert!(code >= 1);
                    let level = VECTOR_LEVELS[code as usize - 1];
                    assert!(level <= j, "level {level} for bound {j}");
                    let next = VECTOR_LEVELS.get(code as usize);
                    assert!(
                        next.is_none_or(|&n| n > j),
                        "bound {j} not rounded to the largest level"
                    );
                }
            }
        }
    }
}

#[test]
fn large_grids_get_smaller_kernel_tables_and_stay_exact() {
    use super::table::{vector_sub, TABLE_BUDGET};
    assert_eq!(vector_sub(1000), 2);
    assert_eq!(vector_sub(TABLE_BUDGET / 8 + 1), 1);
    assert_eq!(vector_sub(TABLE_BUDGET / 4 + 1), 0);
    // 600 x 500 (8 sectors) and 1200 x 1100 (isotropic) noise maps: exact in batches, the
    // kernel's table within the budget.
    let mut rng = ChaCha8Rng::seed_from_u64(59);
    for (w, h) in [(600, 500), (1200, 1100)] {
        let g = maps::noise(w, h, 0.05, (-3.0, -2.0), 0.003, 60);
        let rc = RayCaster::new(&g, 10.0);
        let rays = random_rays(&g, 3000, &mut rng);
        assert_batch(&g, &rc, &rays);
        {
            let kernel = rc.kernel_table_bytes();
            assert_eq!(rc.memory_bytes(), kernel + rc.per_ray_table_bytes());
            assert!(
                kernel <= TABLE_BUDGET.max((w + 2) * (h + 2)) + 3,
                "{kernel} bytes"
            );
        }
    }
}

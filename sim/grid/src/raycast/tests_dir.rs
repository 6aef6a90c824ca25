//! Tests of the direction-vector API, fans' beam vectors, configurations and edge cases.

use super::brute::cast_brute_dir;
use super::tests::{heading, start};
use super::{
    cast_dda_cell, cast_dda_dir_cell, fan_directions, maps, RayCaster, RayCasterConfig, FAN_BLOCK,
};
use crate::{Cell, Grid};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};

#[test]
fn fan_directions_are_the_beam_angles_to_an_ulp() {
    // Rotation of precomputed offsets: within a few ulp of sin_cos of each beam's angle,
    // unit length to 1e-15, and independent of how the fan is split.
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let th0 = rng.random_range(-10.0..10.0);
        let inc = rng.random_range(-0.1..0.1);
        let n = rng.random_range(1..3 * FAN_BLOCK + 5);
        let mut dirs = vec![[0.0; 2]; n];
        fan_directions(th0, inc, &mut dirs);
        let mut tail = vec![[0.0; 2]; n.min(FAN_BLOCK)];
        fan_directions(th0, inc, &mut tail);
        assert_eq!(&dirs[..tail.len()], &tail[..]);
        for (i, &[dx, dy]) in dirs.iter().enumerate() {
            let (s, c) = (th0 + i as f64 * inc).sin_cos();
            worst = worst.max((dx - c).abs()).max((dy - s).abs());
            assert!((dx * dx + dy * dy - 1.0).abs() < 1e-15);
        }
    }
    assert!(worst < 1e-14, "worst component error {worst}");
    let mut d = [[0.0; 2]; 3];
    fan_directions(f64::NAN, 0.1, &mut d);
    assert!(d.iter().all(|v| v[0].is_nan()));
}

/// A random unit direction: uniform, or exactly on an axis or a diagonal, or a near-axis one.
fn direction(rng: &mut ChaCha8Rng) -> (f64, f64) {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    match rng.random_range(0..6) {
        0 => [
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, 1.0),
            (0.0, -1.0),
            (-0.0, 1.0),
            (1.0, -0.0),
        ][rng.random_range(0..6)],
        1 => [(h, h), (-h, h), (h, -h), (-h, -h)][rng.random_range(0..4)],
        2 => {
            let e = rng.random_range(-1e-9..1e-9);
            let (s, c) = (e + [0.0, FRAC_PI_2, PI, -FRAC_PI_2][rng.random_range(0..4)]).sin_cos();
            (c, s)
        }
        _ => {
            let (s, c) = rng.random_range(-PI..PI).sin_cos();
            (c, s)
        }
    }
}

#[test]
fn dda_dir_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut hits = 0;
    for m in 0..60 {
        let (w, h) = (rng.random_range(1..30), rng.random_range(1..30));
        let res = [0.05, 0.1, 0.37, 1.0][m % 4];
        let origin = (rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
        let g = maps::noise(
            w,
            h,
            res,
            origin,
            [0.0, 0.05, 0.2, 0.5][m % 4],
            500 + m as u64,
        );
        for _ in 0..150 {
            let (x, y) = start(&g, &mut rng);
            let (dx, dy) = direction(&mut rng);
            let range = rng.random_range(0.0..40.0) * res;
            let got = cast_dda_dir_cell(&g, x, y, dx, dy, range);
            let want = cast_brute_dir(&g, x, y, dx, dy, range);
            assert_eq!(
                got.1, want.1,
                "map {m} ray ({x}, {y}, {dx}, {dy}) range {range}"
            );
            assert!((got.0 - want.0).abs() <= 1e-9, "{got:?} vs {want:?}");
            hits += got.1.is_some() as usize;
        }
    }
    assert!(hits > 3000, "{hits} hits");
}

#[test]
fn angle_api_is_the_dir_api_on_sin_cos() {
    let g = maps::cave(6.0, 0.05, 9);
    let rc = RayCaster::new(&g, 10.0);
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    for _ in 0..3000 {
        let (x, y) = start(&g, &mut rng);
        let th = heading(&mut rng);
        let (s, c) = th.sin_cos();
        assert_eq!(
            cast_dda_cell(&g, x, y, th, 10.0),
            cast_dda_dir_cell(&g, x, y, c, s, 10.0)
        );
        assert_eq!(rc.cast_cell(x, y, th), rc.cast_dir_cell(x, y, c, s));
    }
}

/// The fast caster against the DDA on the same direction vectors, hit cell and distance bits.
fn check_fast_dir(g: &Grid, rc: &RayCaster, rays: usize, rng: &mut ChaCha8Rng) {
    let range = rc.max_range();
    let mut batch = Vec::with_capacity(rays);
    for _ in 0..rays {
        let (x, y) = start(g, rng);
        let (dx, dy) = direction(rng);
        batch.push((x, y, dx, dy));
        let want = cast_dda_dir_cell(g, x, y, dx, dy, range);
        let got = rc.cast_dir_cell(x, y, dx, dy);
        assert_eq!(got.1, want.1, "ray ({x}, {y}, {dx}, {dy}) range {range}");
        assert_eq!(got.0.to_bits(), want.0.to_bits(), "{got:?} vs {want:?}");
    }
    super::tests_batch::assert_batch(g, rc, &batch);
}

#[test]
fn every_config_is_exact() {
    // Sector counts (0 = isotropic only) and jump thresholds change speed, never results:
    // noise maps, a world, grazing and axis-aligned rays, starts on lines and corners.
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let worlds = [
        maps::noise(90, 70, 0.05, (-1.0, 2.0), 0.02, 31),
        maps::noise(60, 80, 0.1, (0.5, -3.0), 0.2, 32),
        maps::office(8.0, 0.05, 33),
    ];
    for (n_sub, jump_min) in [(0, 1), (0, 4), (1, 1), (2, 2), (4, 3), (16, 2), (64, 1)] {
        let cfg = RayCasterConfig {
            sectors_per_octant: n_sub,
            jump_min,
        };
        for (i, g) in worlds.iter().enumerate() {
            let range = [3.0, 10.0, 50.0][i];
            let rc = RayCaster::with_config(g, range, &cfg).unwrap();
            check_fast_dir(g, &rc, 1500, &mut rng);
        }
    }
}

#[test]
fn config_is_validated() {
    let g = Grid::free(4, 4, 0.1, (0.0, 0.0)).unwrap();
    let bad = [
        RayCasterConfig {
            sectors_per_octant: 65,
            ..Default::default()
        },
        RayCasterConfig {
            jump_min: 0,
            ..Default::default()
        },
        RayCasterConfig {
            jump_min: 255,
            ..Default::default()
        },
    ];
    for (cfg, name) in bad
        .iter()
        .zip(["sectors_per_octant", "jump_min", "jump_min"])
    {
        let e = RayCaster::with_config(&g, 1.0, cfg).unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
    }
    assert!(RayCasterConfig::default().validate().is_ok());
}

#[test]
fn grazing_walls_and_grid_lines() {
    // Rays along grid lines and along wall faces, from cell lines and corners: the cases
    // where a jump landing or a corner step could differ from the reference. 1/16 m cells,
    // so that the faces are exact in binary.
    let r = 0.0625;
    let mut g = Grid::free(120, 90, r, (0.0, 0.0)).unwrap();
    for ix in 10..110 {
        g.set(ix, 40, Cell::Occupied); // a horizontal wall, faces at y = 2.5 and 2.5625
    }
    for iy in 50..85 {
        g.set(70, iy, Cell::Unknown); // an unknown vertical wall, faces at x = 4.375, 4.4375
    }
    g.set(30, 60, Cell::Occupied); // a lone post with lower-left corner (1.875, 3.75)
    let rc = RayCaster::new(&g, 10.0);
    let mut rng = ChaCha8Rng::seed_from_u64(24);
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let mut hits = 0;
    let mut batch = Vec::new();
    for _ in 0..4000 {
        let on = |rng: &mut ChaCha8Rng, n: i64| rng.random_range(0..=n) as f64 * r;
        let (x, y) = match rng.random_range(0..4) {
            0 => (
                rng.random_range(0.0..7.5),
                [2.5, 2.5625, 2.4375][rng.random_range(0..3)],
            ),
            1 => (
                [4.375, 4.4375, 1.875][rng.random_range(0..3)],
                rng.random_range(0.0..5.6),
            ),
            2 => (on(&mut rng, 120), on(&mut rng, 90)),
            _ => (rng.random_range(0.0..7.5), rng.random_range(0.0..5.6)),
        };
        let (dx, dy) = match rng.random_range(0..3) {
            0 => [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)][rng.random_range(0..4)],
            1 => [(h, h), (-h, h), (h, -h), (-h, -h)][rng.random_range(0..4)],
            _ => direction(&mut rng),
        };
        let want = cast_dda_dir_cell(&g, x, y, dx, dy, 10.0);
        assert_eq!(
            rc.cast_dir_cell(x, y, dx, dy),
            want,
            "({x}, {y}, {dx}, {dy})"
        );
        hits += want.1.is_some() as usize;
        batch.push((x, y, dx, dy));
    }
    assert!(hits > 1000);
    super::tests_batch::assert_batch(&g, &rc, &batch);
    // Along the wall's top face (row 41, free): runs to the border at x = 7.5.
    assert_eq!(
        rc.cast_dir_cell(0.25, 2.5625, 1.0, 0.0),
        (7.25, Some((120, 41)))
    );
    // Along its bottom face (y = 2.5 lies in row 40, the wall's): the wall at x = 0.625.
    assert_eq!(
        rc.cast_dir_cell(0.25, 2.5, 1.0, 0.0),
        (0.375, Some((10, 40)))
    );
    // Diagonally from the corner (22, 52) through exact corners into the post (30, 60).
    let d = rc.cast_dir_cell(22.0 * r, 52.0 * r, h, h);
    assert_eq!(d, cast_dda_dir_cell(&g, 22.0 * r, 52.0 * r, h, h, 10.0));
    assert_eq!(d.1, Some((30, 60)));
    assert!(
        (d.0 - 8.0 * std::f64::consts::SQRT_2 * r).abs() < 1e-9,
        "{d:?}"
    );
}

#[test]
fn rays_leaving_the_grid_and_range_extremes() {
    // Starts outside the grid block at once; rays that leave the grid stop at the border
    // cell; tiny and huge ranges.
    let g = maps::noise(50, 40, 0.25, (-2.0, -1.0), 0.01, 41);
    let mut rng = ChaCha8Rng::seed_from_u64(25);
    for range in [0.0, 1e-9, 0.01, 0.3, 1e3, 1e9] {
        let rc = RayCaster::new(&g, range);
        check_fast_dir(&g, &rc, 1000, &mut rng);
    }
    let rc = RayCaster::new(&g, 1e9);
    assert_eq!(rc.cast_dir_cell(-3.0, 0.0, 1.0, 0.0), (0.0, Some((-4, 4))));
    let d = rc.cast_dir_cell(-1.99, 3.0, -1.0, 0.0);
    assert_eq!(d.1, Some((-1, 16)));
    assert!((d.0 - 0.01).abs() < 1e-9);
}

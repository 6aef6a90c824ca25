use super::brute::cast_brute;
use super::{
    cast_dda, cast_dda_cell, cast_dda_dir, cast_dda_dir_cell, fan_directions, maps, RayCaster,
};
use crate::{Cell, Grid};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

const SPECIAL: [f64; 9] = [
    0.0,
    FRAC_PI_2,
    PI,
    -FRAC_PI_2,
    -PI,
    FRAC_PI_4,
    -3.0 * FRAC_PI_4,
    1e-12,
    PI - 1e-13,
];

/// A random start: anywhere (some outside), on cell lines, on corners, or next to a wall.
pub(super) fn start(g: &Grid, rng: &mut ChaCha8Rng) -> (f64, f64) {
    let (ox, oy) = g.origin();
    let r = g.resolution();
    let (w, h) = (g.width() as f64, g.height() as f64);
    let on_line = |rng: &mut ChaCha8Rng, n: f64| (rng.random_range(0..=n as i64) as f64) * r;
    match rng.random_range(0..5) {
        0 => (
            ox + rng.random_range(-1.0..w + 1.0) * r,
            oy + rng.random_range(-1.0..h + 1.0) * r,
        ),
        1 => (ox + on_line(rng, w), oy + rng.random_range(0.0..h) * r),
        2 => (ox + rng.random_range(0.0..w) * r, oy + on_line(rng, h)),
        3 => (ox + on_line(rng, w), oy + on_line(rng, h)),
        _ => {
            // A free cell with a blocking 4-neighbour, if any: start close to that wall.
            for _ in 0..50 {
                let (ix, iy) = (
                    rng.random_range(0..g.width() as i64),
                    rng.random_range(0..g.height() as i64),
                );
                if !g.blocks(ix, iy)
                    && (g.blocks(ix + 1, iy) || g.blocks(ix - 1, iy) || g.blocks(ix, iy + 1))
                {
                    let (cx, cy) = g.center_of(ix, iy);
                    let e = rng.random_range(-0.5..0.5) * r;
                    return (cx + e, cy - e * 0.3);
                }
            }
            (ox + 0.5 * w * r, oy + 0.5 * h * r)
        }
    }
}

pub(super) fn heading(rng: &mut ChaCha8Rng) -> f64 {
    if rng.random_bool(0.25) {
        SPECIAL[rng.random_range(0..SPECIAL.len())]
    } else {
        rng.random_range(-PI..PI)
    }
}

#[test]
fn dda_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut hits, mut misses) = (0, 0);
    for m in 0..120 {
        let (w, h) = (rng.random_range(1..30), rng.random_range(1..30));
        let res = [0.05, 0.1, 0.37, 1.0][m % 4];
        let origin = (rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
        let p = [0.0, 0.05, 0.2, 0.5, 0.9][m % 5];
        let g = maps::noise(w, h, res, origin, p, m as u64);
        for _ in 0..150 {
            let (x, y) = start(&g, &mut rng);
            let th = heading(&mut rng);
            let range = if rng.random_bool(0.3) {
                rng.random_range(0.0..5.0) * res
            } else {
                1e3
            };
            let got = cast_dda_cell(&g, x, y, th, range);
            let want = cast_brute(&g, x, y, th, range);
            assert_eq!(got.1, want.1, "map {m} ray ({x}, {y}, {th}) range {range}");
            assert!(
                (got.0 - want.0).abs() <= 1e-9,
                "map {m}: {got:?} vs {want:?}"
            );
            if got.1.is_some() {
                hits += 1;
            } else {
                misses += 1;
            }
        }
    }
    // Both outcomes are exercised.
    assert!(hits > 5000 && misses > 1000, "{hits} hits, {misses} misses");
}

fn check_fast(g: &Grid, range: f64, rays: usize, rng: &mut ChaCha8Rng) -> usize {
    let rc = RayCaster::new(g, range);
    let mut far = 0;
    let mut batch = Vec::with_capacity(rays);
    for _ in 0..rays {
        let (x, y) = start(g, rng);
        let th = heading(rng);
        let (s, c) = th.sin_cos();
        batch.push((x, y, c, s));
        let want = cast_dda_cell(g, x, y, th, range);
        let got = rc.cast_cell(x, y, th);
        assert_eq!(got.1, want.1, "ray ({x}, {y}, {th}) range {range}");
        assert_eq!(
            got.0.to_bits(),
            want.0.to_bits(),
            "ray ({x}, {y}, {th}): {got:?} vs {want:?}"
        );
        if want.0 > 10.0 * g.resolution() {
            far += 1;
        }
    }
    super::tests_batch::assert_batch(g, &rc, &batch);
    far
}

#[test]
fn fast_matches_dda_on_noise_maps() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for (m, p) in [0.0, 0.001, 0.01, 0.05, 0.2, 0.5, 1.0]
        .into_iter()
        .enumerate()
    {
        for k in 0..4 {
            let (w, h) = (rng.random_range(1..150), rng.random_range(1..150));
            let res = [0.05, 0.1, 0.25, 1.0][k];
            let origin = (rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
            let g = maps::noise(w, h, res, origin, p, (m * 10 + k) as u64);
            check_fast(&g, rng.random_range(0.0..200.0) * res, 3000, &mut rng);
        }
    }
}

#[test]
fn fast_matches_dda_on_worlds() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for (i, g) in [
        maps::office(12.0, 0.05, 4),
        maps::cave(10.0, 0.05, 5),
        maps::arena(12.0, 0.05, 6),
    ]
    .iter()
    .enumerate()
    {
        // Long jumps must actually happen for the comparison to mean anything.
        let far = check_fast(g, 10.0, 20_000, &mut rng);
        assert!(far > 2000, "world {i}: only {far} long rays");
        check_fast(g, 0.3, 2000, &mut rng);
        check_fast(g, 100.0, 2000, &mut rng);
    }
}

#[test]
fn fast_handles_empty_and_full_grids() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let empty = Grid::free(300, 200, 0.05, (-7.5, -5.0)).unwrap();
    check_fast(&empty, 30.0, 5000, &mut rng);
    let full = Grid::new(50, 40, 0.05, (0.0, 0.0), vec![Cell::Unknown; 2000]).unwrap();
    let rc = RayCaster::new(&full, 10.0);
    assert_eq!(rc.cast_cell(1.0, 1.0, 0.3), (0.0, Some((20, 20))));
    check_fast(&full, 10.0, 500, &mut rng);
}

#[test]
fn wall_at_known_distance() {
    // 10 m x 5 m at 5 cm; a wall occupying column 120 (x in [6.0, 6.05)).
    let mut g = Grid::free(200, 100, 0.05, (0.0, 0.0)).unwrap();
    for iy in 0..100 {
        g.set(120, iy, Cell::Occupied);
    }
    let rc = RayCaster::new(&g, 20.0);
    for (x, want) in [(1.0, 5.0), (2.345, 3.655), (5.99, 0.01), (6.0, 0.0)] {
        let d = cast_dda(&g, x, 2.5, 0.0, 20.0);
        assert!((d - want).abs() < 1e-9, "dda from x = {x}: {d}");
        assert!(
            (rc.cast(x, 2.5, 0.0) - want).abs() < 1e-9,
            "fast from x = {x}"
        );
    }
    // Facing away: the wall behind is not seen; the far border is at x = 10.
    assert!((rc.cast(7.0, 2.5, PI) - 0.95).abs() < 1e-9); // wall's right face at 6.05
    assert!((rc.cast(7.0, 2.5, 0.0) - 3.0).abs() < 1e-9);
    // Upwards to the top border (y = 5).
    assert!((rc.cast(3.0, 1.25, FRAC_PI_2) - 3.75).abs() < 1e-9);
    assert_eq!(rc.cast_cell(3.0, 1.25, FRAC_PI_2).1, Some((60, 100)));
    // At 30 degrees the wall is 5 / cos 30 m away (the ray rises 2.89 m, below the top).
    let want = 5.0 / (PI / 6.0).cos();
    assert!((rc.cast(1.0, 0.5, PI / 6.0) - want).abs() < 1e-9);
    assert_eq!(rc.cast_cell(1.0, 0.5, PI / 6.0).1.map(|c| c.0), Some(120));
}

#[test]
fn max_range_is_respected() {
    let mut g = Grid::free(400, 400, 0.05, (0.0, 0.0)).unwrap();
    let rc = RayCaster::new(&g, 10.0);
    assert_eq!(rc.cast(1.0, 1.0, 0.3), 10.0);
    assert_eq!(cast_dda_cell(&g, 1.0, 1.0, 0.3, 10.0), (10.0, None));
    // The border is 18.9 m away along +x from x = 1.1: clipped.
    assert_eq!(rc.cast_cell(1.1, 10.0, 0.0), (10.0, None));
    // A wall 9.99 m away is seen; one 10.05 m away is not.
    for iy in 0..400 {
        g.set(222, iy, Cell::Occupied); // x = 11.1
    }
    let rc = RayCaster::new(&g, 10.0);
    assert!((rc.cast(1.11, 10.0, 0.0) - 9.99).abs() < 1e-9);
    assert_eq!(rc.cast(1.05, 10.0, 0.0), 10.0);
    assert_eq!(RayCaster::new(&g, -1.0).cast(1.05, 10.0, 0.0), 0.0);
}

#[test]
fn fan_equals_dda_on_the_same_vectors() {
    let g = maps::office(20.0, 0.05, 1);
    let rc = RayCaster::new(&g, 10.0);
    let (n, inc) = (1080, 1.5 * PI / 1080.0);
    let mut out = vec![0f32; n];
    let mut out64 = vec![0f64; n];
    let mut out_dirs = vec![0f32; n];
    let mut dirs = vec![[0.0; 2]; n];
    let mut seen = 0;
    for q in super::bench::random_free_queries(&g, 20, 3) {
        let th0 = q.theta - 0.75 * PI;
        rc.cast_fan(q.x, q.y, th0, inc, &mut out);
        rc.cast_fan_f64(q.x, q.y, th0, inc, &mut out64);
        fan_directions(th0, inc, &mut dirs);
        rc.cast_fan_dirs(q.x, q.y, &dirs, &mut out_dirs);
        for i in 0..n {
            let [dx, dy] = dirs[i];
            let want = cast_dda_dir(&g, q.x, q.y, dx, dy, 10.0);
            assert_eq!(out64[i].to_bits(), want.to_bits(), "beam {i}");
            assert_eq!(out[i].to_bits(), (want as f32).to_bits());
            assert_eq!(out_dirs[i].to_bits(), (want as f32).to_bits());
            seen += (want < 10.0) as usize;
        }
    }
    assert!(seen > 1000);
}

#[test]
fn non_finite_input_gives_zero() {
    let g = Grid::free(10, 10, 0.1, (0.0, 0.0)).unwrap();
    let rc = RayCaster::new(&g, 5.0);
    assert_eq!(cast_dda_cell(&g, f64::NAN, 0.5, 0.0, 5.0), (0.0, None));
    assert_eq!(rc.cast_cell(0.5, 0.5, f64::INFINITY), (0.0, None));
    // Direction vectors: zero, non-finite and non-unit ones are rejected by both casters.
    for (dx, dy) in [
        (0.0, 0.0),
        (f64::NAN, 1.0),
        (f64::INFINITY, 0.0),
        (2.0, 0.0),
        (0.6, 0.6),
        (1.0 + 1e-8, 0.0),
    ] {
        assert_eq!(cast_dda_dir_cell(&g, 0.5, 0.5, dx, dy, 5.0), (0.0, None));
        assert_eq!(rc.cast_dir_cell(0.5, 0.5, dx, dy), (0.0, None));
    }
    // Within the tolerance it is accepted (and the same for both).
    let (dx, dy) = (1.0 + 4e-10, 0.0);
    let want = cast_dda_dir_cell(&g, 0.55, 0.5, dx, dy, 5.0);
    assert!((want.0 - 0.45).abs() < 1e-9 && want.1 == Some((10, 5)));
    assert_eq!(rc.cast_dir_cell(0.55, 0.5, dx, dy), want);
    let mut out = [1.0f32; 4];
    rc.cast_fan(f64::NAN, 0.5, 0.0, 0.1, &mut out);
    assert_eq!(out, [0.0; 4]);
    rc.cast_fan_dirs(0.5, f64::INFINITY, &[[1.0, 0.0]; 4], &mut out);
    assert_eq!(out, [0.0; 4]);
}

#[test]
fn fans_match_dda_on_noise_maps() {
    // Fans from starts on cell lines and corners and next to walls, with increments that put
    // beams exactly on the axes and diagonals (pi / 8 divides them) as well as irregular ones.
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let incs = [PI / 8.0, PI / 64.0, 1.5 * PI / 1080.0, 0.0123];
    let (mut hits, mut near, mut beams) = (0, 0, 0);
    for m in 0..24 {
        let (w, h) = (rng.random_range(2..120), rng.random_range(2..120));
        let res = [0.05, 0.1, 0.25][m % 3];
        let origin = (rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
        let p = [0.0, 0.01, 0.1, 0.4][m % 4];
        let g = maps::noise(w, h, res, origin, p, 100 + m as u64);
        let range = [0.01, 2.0, 10.0, 1e4][m % 4];
        let rc = RayCaster::new(&g, range);
        for _ in 0..6 {
            let (x, y) = start(&g, &mut rng);
            let inc = incs[rng.random_range(0..incs.len())];
            let th0 = if rng.random_bool(0.5) {
                0.0
            } else {
                heading(&mut rng)
            };
            let mut out = vec![0f32; 256];
            let mut out64 = vec![0f64; 256];
            rc.cast_fan(x, y, th0, inc, &mut out);
            rc.cast_fan_f64(x, y, th0, inc, &mut out64);
            let mut dirs = vec![[0.0; 2]; out.len()];
            fan_directions(th0, inc, &mut dirs);
            for i in 0..out.len() {
                // The reference is the DDA on the fan's own beam vectors.
                let [dx, dy] = dirs[i];
                let want = cast_dda_dir(&g, x, y, dx, dy, range);
                assert_eq!(
                    out64[i].to_bits(),
                    want.to_bits(),
                    "map {m} ({x}, {y}, {dx}, {dy})"
                );
                assert_eq!(out[i].to_bits(), (want as f32).to_bits());
                // And the same beam by angle is within the cell ambiguity of an ulp.
                let by_angle = cast_dda(&g, x, y, th0 + i as f64 * inc, range);
                near += ((by_angle - want).abs() < 1e-9) as usize;
                hits += (want < range) as usize;
                beams += 1;
            }
        }
    }
    assert!(hits > 10_000, "{hits} hits");
    // The ~1 ulp direction change moves a hit to another cell only on exact grazes.
    assert!(
        near * 1000 >= beams * 995,
        "{near} of {beams} beams agree with the angle API"
    );
}

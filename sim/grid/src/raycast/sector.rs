//! Directional safe-jump tables: for each direction sector and each cell, a distance that
//! every ray starting anywhere in the cell with a heading in the sector travels without
//! entering a blocking cell.
//!
//! # Sectors
//!
//! A heading `(c, s)` is mapped to a *canonical* one `(X, Y)` with `X >= Y >= 0` by three
//! exact symmetries: flip x if `c < 0`, flip y if `s < 0`, swap axes if `|s| > |c|`. The
//! 3 bits select one of 8 orientations; the canonical slope `m = Y / X` in `[0, 1]` is split
//! into `n_sub` equal slices, so there are `8 * n_sub` sectors. The symmetries map cells to
//! cells exactly, so each orientation is computed on the correspondingly flipped/transposed
//! mask with rays going +X with slopes in `[m0, m1]`.
//!
//! # The bound (canonical frame)
//!
//! A ray starting at `(i + a, j + b)`, `a, b in [0, 1]`, slope `m in [m0, m1]`, is in column
//! `i + k` only for `X - X_start in [max(0, k - 1), k + 1]` (`[0, 1]` for `k = 0`), hence at
//! heights in `[j + min(m0 (k-1), m0 (k+1)), j + 1 + max(m1 (k-1), m1 (k+1))]` (for `k = 0`:
//! `[j + min(0, m0), j + 1 + max(0, m1)]`); the rows touched are the floors of these bounds
//! (inclusive). Let `K` be the first column offset whose row range holds a blocking cell (or
//! leaves the mask). Every ray is then free in columns `i .. i + K - 1`, so before it can
//! enter a blocking cell its X must grow by at least `K - 1` (it starts at most at `i + 1`),
//! a path length of at least `(K - 1) sqrt(1 + m0^2)`. The slopes carry a 1e-9 slack against
//! float error in the sector choice, far more than the error of the caster's slope
//! `|minor| * (1 / |major|)` (2 ulp).

use super::dda::floor_i64;

/// Slack on the slice slopes.
const SLOPE_EPS: f64 = 1e-9;

/// Canonical orientation `o` (bits: flip x, flip y, swap) of the heading `(c, s)`, and
/// whether the axes are swapped (`|s| > |c|`; the canonical slope is then `|c| / |s|`, else
/// `|s| / |c|`).
#[inline(always)]
pub(crate) fn orientation(c: f64, s: f64) -> (usize, bool) {
    let swap = s.abs() > c.abs();
    let o = ((c < 0.0) as usize) << 2 | ((s < 0.0) as usize) << 1 | swap as usize;
    (o, swap)
}

/// Summed-area table of a `w` x `h` mask: `sat[(y) * (w + 1) + x]` counts blocked cells with
/// column `< x` and row `< y`.
fn summed_area(mask: &[bool], w: usize, h: usize) -> Vec<u32> {
    let mut sat = vec![0u32; (w + 1) * (h + 1)];
    for y in 0..h {
        let mut row = 0u32;
        for x in 0..w {
            row += mask[y * w + x] as u32;
            sat[(y + 1) * (w + 1) + x + 1] = sat[y * (w + 1) + x + 1] + row;
        }
    }
    sat
}

/// Whether the rectangle of columns `x0..=x1`, rows `y0..=y1` holds a blocked cell or leaves
/// the mask.
#[inline]
fn rect_blocked(sat: &[u32], w: usize, h: usize, x0: i64, x1: i64, y0: i64, y1: i64) -> bool {
    if x0 < 0 || y0 < 0 || x1 >= w as i64 || y1 >= h as i64 {
        return true;
    }
    let s = |x: i64, y: i64| sat[y as usize * (w + 1) + x as usize] as i64;
    s(x1 + 1, y1 + 1) - s(x0, y1 + 1) - s(x1 + 1, y0) + s(x0, y0) > 0
}

/// Safe jumps (cells, capped at `cap`) for all `8 * n_sub` sectors over a padded
/// `pw` x `ph` mask (`true` = blocking), as `8 * n_sub` planes of `pw * ph` bytes indexed
/// like the mask. Blocking cells get 0.
pub(crate) fn sector_tables(mask: &[bool], pw: usize, ph: usize, n_sub: usize, cap: u8) -> Vec<u8> {
    let np = pw * ph;
    let mut out = vec![0u8; 8 * n_sub * np];
    for o in 0..8 {
        let (fx, fy, swap) = (o & 4 != 0, o & 2 != 0, o & 1 != 0);
        let (cw, ch) = if swap { (ph, pw) } else { (pw, ph) };
        // Canonical (X, Y) -> padded original index.
        let orig = |cx: usize, cy: usize| -> usize {
            let (px, py) = if swap { (cy, cx) } else { (cx, cy) };
            let px = if fx { pw - 1 - px } else { px };
            let py = if fy { ph - 1 - py } else { py };
            py * pw + px
        };
        let mut cmask = vec![false; cw * ch];
        for cy in 0..ch {
            for cx in 0..cw {
                cmask[cy * cw + cx] = mask[orig(cx, cy)];
            }
        }
        let sat = summed_area(&cmask, cw, ch);
        for sub in 0..n_sub {
            let m0 = sub as f64 / n_sub as f64 - SLOPE_EPS;
            let m1 = (sub + 1) as f64 / n_sub as f64 + SLOPE_EPS;
            let gain = (1.0 + m0.max(0.0).powi(2)).sqrt() * (1.0 - 1e-12);
            // Row range of column offset k, relative to the start row.
            let rows = |k: i64| -> (i64, i64) {
                if k == 0 {
                    (floor_i64(m0.min(0.0)), floor_i64(1.0 + m1.max(0.0)))
                } else {
                    let (a, b) = ((k - 1) as f64, (k + 1) as f64);
                    (
                        floor_i64((m0 * a).min(m0 * b)),
                        floor_i64(1.0 + (m1 * a).max(m1 * b)),
                    )
                }
            };
            let kcap = (cap as f64 / gain).ceil() as i64 + 2;
            let plane = &mut out[(o * n_sub + sub) * np..(o * n_sub + sub + 1) * np];
            for cy in 0..ch as i64 {
                for cx in 0..cw as i64 {
                    if cmask[cy as usize * cw + cx as usize] {
                        continue;
                    }
                    // First blocking column offset K, galloping over clear chunks.
                    let (lo0, hi0) = rows(0);
                    let mut k_hit = 0;
                    if !rect_blocked(&sat, cw, ch, cx, cx, cy + lo0, cy + hi0) {
                        let (mut k, mut step) = (1i64, 1i64);
                        k_hit = kcap;
                        while k <= kcap {
                            let k2 = (k + step - 1).min(kcap);
                            let (la, ha) = rows(k);
                            let (lb, hb) = rows(k2);
                            if !rect_blocked(
                                &sat,
                                cw,
                                ch,
                                cx + k,
                                cx + k2,
                                cy + la.min(lb),
                                cy + ha.max(hb),
                            ) {
                                k = k2 + 1;
                                step *= 2;
                            } else if step == 1 {
                                k_hit = k;
                                break;
                            } else {
                                step = 1;
                            }
                        }
                    }
                    let f = ((k_hit - 1).max(0) as f64 * gain).floor().min(cap as f64);
                    plane[orig(cx as usize, cy as usize)] = f as u8;
                }
            }
        }
    }
    out
}

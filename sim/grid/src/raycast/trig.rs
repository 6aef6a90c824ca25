//! Ray directions from headings: `(cos theta, sin theta)` by one formula that a scalar call
//! and an AVX-512 vector of eight give bit for bit alike, so that a batch built from headings
//! with [`directions`] can be checked against the per-ray casters on [`sin_cos`]'s vectors.
//!
//! For a batch of random headings libm's `sin_cos` costs more than casting the ray (about
//! 20 ns against 15-20 ns on the batch kernel); eight lanes of this formula cost about one.
//!
//! The formula: `q = round(theta * 2/pi)`; `r = theta - q pi/2` with pi/2 in three parts
//! (32, 32 and 53 bits, so that `q * part` is exact for `|q| < 2^21`), kept as a head and a tail
//! (`r = r_hi + r_lo`, error-free sums); FreeBSD/musl's `__sin` and `__cos` kernels on
//! `|r| <= pi/4` (degree-13 and degree-14 polynomials, the tail as a first-order term); the
//! quadrant `q mod 4` swaps and negates them. Only IEEE additions, subtractions and
//! multiplications, in a fixed order and without fused multiply-adds, so every platform gets
//! the same bits. Measured within 1 ulp of glibc's `sin_cos`, and equal to it in both parts
//! for 93% of headings (the tests). Headings with `|theta| > 2^20` rad, infinities and NaN
//! go to libm's `sin_cos`.

/// Headings beyond this magnitude (rad) use libm's `sin_cos`.
pub const REDUCTION_LIMIT: f64 = 1_048_576.0;

const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
/// pi/2 = C1 + C2 + C3 (+ 1e-37): C1 and C2 have 32 significant bits.
const C1: f64 = 1.570_796_326_734_125_6;
const C2: f64 = 6.077_100_506_303_966e-11;
const C3: f64 = 2.022_266_248_795_950_6e-21;
/// FreeBSD/musl `__sin` coefficients S1..S6, digits as published (polynomial error below
/// 2^-58 on |x| <= pi/4).
#[allow(clippy::excessive_precision)]
const S: [f64; 6] = [
    -1.66666666666666324348e-01,
    8.33333333332248946124e-03,
    -1.98412698298579493134e-04,
    2.75573137070700676789e-06,
    -2.50507602534068634195e-08,
    1.58969099521155010221e-10,
];
/// FreeBSD/musl `__cos` coefficients C1..C6, digits as published (polynomial error below
/// 2^-58 on |x| <= pi/4).
#[allow(clippy::excessive_precision)]
const K: [f64; 6] = [
    4.16666666666666019037e-02,
    -1.38888888888741095749e-03,
    2.48015872894767294178e-05,
    -2.75573143513906633035e-07,
    2.08757232129817482790e-09,
    -1.13596475577881948265e-11,
];

/// `(s, e)` with `s = a + b` rounded and `e` its exact error (Knuth's two-sum).
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `(sin theta, cos theta)` by this module's formula (libm's beyond [`REDUCTION_LIMIT`]).
pub fn sin_cos(theta: f64) -> (f64, f64) {
    if theta.is_nan() || theta.abs() > REDUCTION_LIMIT {
        return theta.sin_cos();
    }
    let q = (theta * FRAC_2_PI).round_ties_even();
    // theta - q C1 and q C2 are exact; the rest is carried as the tail.
    let (t, e) = two_sum(theta - q * C1, 0.0 - q * C2);
    let (x, y) = two_sum(t, e - q * C3);
    let z = x * x;
    let w = z * z;
    // __sin(x, y, 1)
    let rs = S[1] + z * (S[2] + z * S[3]) + z * w * (S[4] + z * S[5]);
    let v = z * x;
    let s = x - ((z * (0.5 * y - v * rs) - y) - v * S[0]);
    // __cos(x, y)
    let rc = z * (K[0] + z * (K[1] + z * K[2])) + w * w * (K[3] + z * (K[4] + z * K[5]));
    let hz = 0.5 * z;
    let w1 = 1.0 - hz;
    let c = w1 + (((1.0 - w1) - hz) + (z * rc - x * y));
    let quadrant = q as i64;
    let (s, c) = if quadrant & 1 != 0 { (c, s) } else { (s, c) };
    let s = if quadrant & 2 != 0 { -s } else { s };
    let c = if (quadrant + 1) & 2 != 0 { -c } else { c };
    (s, c)
}

/// Writes `(cos theta[i], sin theta[i])` into `dx[i], dy[i]` for `i < min` of the three
/// lengths, eight at a time on AVX-512 (bit for bit [`sin_cos`]).
pub fn directions(theta: &[f64], dx: &mut [f64], dy: &mut [f64]) {
    let n = theta.len().min(dx.len()).min(dy.len());
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if vector::available() {
        // SAFETY: the CPU features were checked.
        done = unsafe { vector::directions(&theta[..n], &mut dx[..n], &mut dy[..n]) };
    }
    for i in done..n {
        let (s, c) = sin_cos(theta[i]);
        dx[i] = c;
        dy[i] = s;
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use vector::sin_cos_x8;

#[cfg(target_arch = "x86_64")]
mod vector {
    use super::{C1, C2, C3, FRAC_2_PI, K, REDUCTION_LIMIT, S};
    use std::arch::x86_64::*;

    #[inline]
    #[target_feature(enable = "avx512f")]
    fn add(a: __m512d, b: __m512d) -> __m512d {
        _mm512_add_pd(a, b)
    }

    #[inline]
    #[target_feature(enable = "avx512f")]
    fn sub(a: __m512d, b: __m512d) -> __m512d {
        _mm512_sub_pd(a, b)
    }

    #[inline]
    #[target_feature(enable = "avx512f")]
    fn mul(a: __m512d, b: __m512d) -> __m512d {
        _mm512_mul_pd(a, b)
    }

    #[inline]
    #[target_feature(enable = "avx512f")]
    fn k(v: f64) -> __m512d {
        _mm512_set1_pd(v)
    }

    /// [`super::two_sum`] on eight lanes.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn two_sum(a: __m512d, b: __m512d) -> (__m512d, __m512d) {
        let s = add(a, b);
        let bb = sub(s, a);
        (s, add(sub(a, sub(s, bb)), sub(b, bb)))
    }

    pub(super) fn available() -> bool {
        std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("avx512dq")
    }

    /// `(sin, cos)` of eight headings, bit for bit [`super::sin_cos`] of each (lanes beyond
    /// the reduction limit, or NaN, are redone by it).
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(crate) fn sin_cos_x8(t: __m512d) -> (__m512d, __m512d) {
        let q = _mm512_roundscale_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(mul(
            t,
            k(FRAC_2_PI),
        ));
        // The scalar formula, operation for operation.
        let (t1, e) = two_sum(sub(t, mul(q, k(C1))), sub(k(0.0), mul(q, k(C2))));
        let (x, y) = two_sum(t1, sub(e, mul(q, k(C3))));
        let z = mul(x, x);
        let w = mul(z, z);
        let rs = add(
            add(k(S[1]), mul(z, add(k(S[2]), mul(z, k(S[3]))))),
            mul(mul(z, w), add(k(S[4]), mul(z, k(S[5])))),
        );
        let v = mul(z, x);
        let s = sub(
            x,
            sub(
                sub(mul(z, sub(mul(k(0.5), y), mul(v, rs))), y),
                mul(v, k(S[0])),
            ),
        );
        let rc = add(
            mul(z, add(k(K[0]), mul(z, add(k(K[1]), mul(z, k(K[2])))))),
            mul(
                mul(w, w),
                add(k(K[3]), mul(z, add(k(K[4]), mul(z, k(K[5]))))),
            ),
        );
        let hz = mul(k(0.5), z);
        let w1 = sub(k(1.0), hz);
        let c = add(
            w1,
            add(sub(sub(k(1.0), w1), hz), sub(mul(z, rc), mul(x, y))),
        );
        // In-limit lanes have |q| < 2^20: the conversion is exact.
        let quadrant = _mm512_cvtpd_epi64(q);
        let one = _mm512_set1_epi64(1);
        let two = _mm512_set1_epi64(2);
        let swap = _mm512_test_epi64_mask(quadrant, one);
        let neg_s = _mm512_test_epi64_mask(quadrant, two);
        let neg_c = _mm512_test_epi64_mask(_mm512_add_epi64(quadrant, one), two);
        let (s, c) = (
            _mm512_mask_blend_pd(swap, s, c),
            _mm512_mask_blend_pd(swap, c, s),
        );
        let sign = k(-0.0);
        let mut s = _mm512_mask_xor_pd(s, neg_s, s, sign);
        let mut c = _mm512_mask_xor_pd(c, neg_c, c, sign);
        // |t| <= limit is false for NaN too (ordered, non-signalling compare).
        let inside = _mm512_cmp_pd_mask::<_CMP_LE_OQ>(_mm512_abs_pd(t), k(REDUCTION_LIMIT));
        if inside != 0xff {
            let (mut tt, mut ss, mut cc) = ([0.0; 8], [0.0; 8], [0.0; 8]);
            // SAFETY: eight-lane stores into arrays of eight.
            unsafe {
                _mm512_storeu_pd(tt.as_mut_ptr(), t);
                _mm512_storeu_pd(ss.as_mut_ptr(), s);
                _mm512_storeu_pd(cc.as_mut_ptr(), c);
            }
            for i in 0..8 {
                if inside & (1 << i) == 0 {
                    (ss[i], cc[i]) = super::sin_cos(tt[i]);
                }
            }
            // SAFETY: eight-lane loads from arrays of eight.
            unsafe {
                s = _mm512_loadu_pd(ss.as_ptr());
                c = _mm512_loadu_pd(cc.as_ptr());
            }
        }
        (s, c)
    }

    /// Fills whole vectors of eight; returns how many headings were done (a multiple of 8).
    #[target_feature(enable = "avx512f,avx512dq")]
    pub(super) unsafe fn directions(theta: &[f64], dx: &mut [f64], dy: &mut [f64]) -> usize {
        let n = theta.len() / 8 * 8;
        for b in (0..n).step_by(8) {
            // SAFETY: b + 8 <= n <= every slice's length.
            unsafe {
                let (s, c) = sin_cos_x8(_mm512_loadu_pd(theta.as_ptr().add(b)));
                _mm512_storeu_pd(dx.as_mut_ptr().add(b), c);
                _mm512_storeu_pd(dy.as_mut_ptr().add(b), s);
            }
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raycast::{cast_dda_dir_cell, maps, RayBatch, RayCastError, RayCaster};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    /// |a - b| in units of the spacing of doubles at b.
    fn ulps(a: f64, b: f64) -> f64 {
        let m = b.abs().max(f64::MIN_POSITIVE);
        (a - b).abs() / (f64::from_bits(m.to_bits() + 1) - m)
    }

    /// Random headings over small, medium and large magnitudes, and next to multiples of
    /// pi/4 (where the reduction cancels and the quadrant changes).
    fn headings(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|i| match i % 4 {
                0 => rng.random_range(-PI..PI),
                1 => rng.random_range(-100.0..100.0),
                2 => rng.random_range(-REDUCTION_LIMIT..=REDUCTION_LIMIT),
                _ => {
                    let k = rng.random_range(-4000i32..4000) as f64;
                    k * FRAC_PI_4 + rng.random_range(-1e-9..1e-9) * [0.0, 1.0][i % 8 / 4]
                }
            })
            .collect()
    }

    #[test]
    fn within_one_ulp_of_libm() {
        let (mut worst_s, mut worst_c, mut equal) = (0.0f64, 0.0f64, 0);
        let all = headings(400_000, 1);
        for &t in &all {
            let (s, c) = sin_cos(t);
            let (ls, lc) = t.sin_cos();
            worst_s = worst_s.max(ulps(s, ls));
            worst_c = worst_c.max(ulps(c, lc));
            equal += usize::from(s == ls && c == lc);
        }
        let share = equal as f64 / all.len() as f64;
        eprintln!(
            "against libm: worst sin {worst_s} ulp, cos {worst_c} ulp; both equal for {share:.4}"
        );
        assert!(worst_s <= 1.0 && worst_c <= 1.0, "{worst_s} {worst_c}");
        assert!(share > 0.9, "{share}");
        // Exact values where they are representable.
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(FRAC_PI_2).0, 1.0);
        assert_eq!(sin_cos(-FRAC_PI_2).0, -1.0);
        assert_eq!(sin_cos(PI).1, -1.0);
        // Quadrants: the signs of each.
        for (t, sign) in [
            (0.5, (1.0, 1.0)),
            (2.0, (1.0, -1.0)),
            (-2.0, (-1.0, -1.0)),
            (-0.5, (-1.0, 1.0)),
        ] {
            let (s, c) = sin_cos(t);
            assert_eq!((s.signum(), c.signum()), sign, "{t}");
        }
    }

    #[test]
    fn beyond_the_limit_and_bad_values_are_libm() {
        for t in [
            REDUCTION_LIMIT * 1.000_001,
            -1e300,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            let (s, c) = sin_cos(t);
            let (ls, lc) = t.sin_cos();
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (ls.to_bits(), lc.to_bits()),
                "{t}"
            );
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn vectors_are_the_scalar_bit_for_bit() {
        let mut all = headings(20_000, 2);
        let special = [
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            REDUCTION_LIMIT,
            -REDUCTION_LIMIT,
            REDUCTION_LIMIT * 1.5,
            1e300,
            -1e-300,
            f64::MIN_POSITIVE,
            FRAC_PI_4,
            -3.0 * FRAC_PI_4,
        ];
        // Specials spread among ordinary lanes, and runs of them filling whole vectors.
        for (i, &v) in special.iter().enumerate() {
            all[i * 37] = v;
            for k in 0..8 {
                all[1000 + i * 8 + k] = v;
            }
        }
        for n in (0..40).chain([all.len()]) {
            let t = &all[..n];
            let (mut dx, mut dy) = (vec![7.0; n], vec![7.0; n]);
            directions(t, &mut dx, &mut dy);
            for i in 0..n {
                let (s, c) = sin_cos(t[i]);
                assert_eq!(
                    (dx[i].to_bits(), dy[i].to_bits()),
                    (c.to_bits(), s.to_bits()),
                    "heading {} ({i} of {n})",
                    t[i]
                );
            }
        }
        // Shorter outputs: only what fits is written.
        let (mut dx, mut dy) = (vec![0.0; 5], vec![0.0; 9]);
        directions(&all[..20], &mut dx, &mut dy);
        assert_eq!(dy[5..], [0.0; 4]);
        assert_eq!(dx[4], sin_cos(all[4]).1);
        eprintln!("AVX-512 directions: {}", vector::available());
    }

    #[test]
    fn directions_are_unit_vectors() {
        let t = headings(50_000, 3);
        let (mut dx, mut dy) = (vec![0.0; t.len()], vec![0.0; t.len()]);
        directions(&t, &mut dx, &mut dy);
        for i in 0..t.len() {
            let norm = dx[i] * dx[i] + dy[i] * dy[i];
            assert!((norm - 1.0).abs() < 1e-15, "{} -> {norm}", t[i]);
        }
    }

    #[test]
    fn batches_from_headings_cast_like_the_dda() {
        let g = maps::office(12.0, 0.05, 4);
        let rc = RayCaster::new(&g, 10.0);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let n = 3001;
        let (ox, oy) = g.origin();
        let (w, h) = (
            g.width() as f64 * g.resolution(),
            g.height() as f64 * g.resolution(),
        );
        let x: Vec<f64> = (0..n).map(|_| ox + rng.random::<f64>() * w).collect();
        let y: Vec<f64> = (0..n).map(|_| oy + rng.random::<f64>() * h).collect();
        let mut theta = headings(n, 5);
        // Headings the kernel hands to libm, and bad ones (a NaN direction: distance 0).
        for (i, v) in [f64::NAN, f64::INFINITY, 1e9, -3e7, 0.0, -0.0]
            .into_iter()
            .enumerate()
        {
            theta[i * 101] = v;
            theta[2000 + i] = v;
        }
        let mut batch = RayBatch::new();
        batch.push(0.5, 0.5, 1.0, 0.0);
        batch.extend_headings(&x, &y, &theta).unwrap();
        assert_eq!(batch.len(), n + 1);
        let mut one = RayBatch::new();
        for i in 0..n {
            one.push_heading(x[i], y[i], theta[i]);
            let bits = |r: Option<(f64, f64, f64, f64)>| {
                let (a, b, c, d) = r.unwrap();
                [a, b, c, d].map(f64::to_bits)
            };
            assert_eq!(bits(batch.get(i + 1)), bits(one.get(i)), "ray {i}");
        }
        let mut rc = rc;
        for on in super::super::Kernel::available() {
            rc.set_kernel(on).unwrap();
            let (mut d, mut cells) = (vec![0.0; n + 1], vec![None; n + 1]);
            rc.cast_batch_cells(&batch, &mut d, &mut cells);
            // Cast from the headings directly (directions made inside the kernel).
            let (mut dh, mut ch) = (vec![0.0; n], vec![Some((7, 7)); n]);
            let mut dh_only = vec![0.0; n];
            rc.cast_headings_cells(&x, &y, &theta, &mut dh, &mut ch)
                .unwrap();
            rc.cast_headings(&x, &y, &theta, &mut dh_only).unwrap();
            for i in 0..n {
                let (_, _, dx, dy) = batch.get(i + 1).unwrap();
                let want = cast_dda_dir_cell(&g, x[i], y[i], dx, dy, 10.0);
                let want = (want.0.to_bits(), want.1);
                let msg = format!("ray {i}, heading {}, kernel {on}", theta[i]);
                assert_eq!((d[i + 1].to_bits(), cells[i + 1]), want, "{msg}");
                assert_eq!((dh[i].to_bits(), ch[i]), want, "{msg}");
                assert_eq!(dh_only[i].to_bits(), want.0, "{msg}");
            }
        }
        // Columns of different lengths: an error, and nothing added or cast.
        let err = batch.extend_headings(&x, &y[1..], &theta).unwrap_err();
        assert_eq!(
            err,
            RayCastError::Lengths {
                x: n,
                y: n - 1,
                theta: n
            }
        );
        assert!(err.to_string().contains("different lengths"));
        assert_eq!(batch.len(), n + 1);
        let mut out = vec![-1.0; n];
        assert!(rc.cast_headings(&x, &y, &theta[2..], &mut out).is_err());
        assert!(out.iter().all(|&d| d == -1.0));
    }
}

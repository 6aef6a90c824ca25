//! The AVX2 batch kernel: four rays a vector (f64 lanes), [`VECTORS`] vectors in flight,
//! finished lanes refilled every [`REFILL`] moves.
//!
//! It is the AVX-512 kernel's traversal ([`super::simd`], whose docs give the proof of
//! exactness) on AVX2 + FMA: the same table ([`super::table`]), the same moves (a jump by the
//! table's bound of a cell or more, else the reference's step), the same crossing expressions
//! (IEEE subtract then multiply, never fused) and the same cell recovery (a biased float
//! estimate and one forward correction). Only the plumbing differs: AVX2 has no mask
//! registers (lane masks are all-ones vectors and blends), no scatters and no expanding
//! loads, so new rays enter and results leave one lane at a time, through the scalar side of
//! [`Source`] and [`Sink`]; rays the scalar caster must answer (non-finite or outside start,
//! non-unit direction) are answered at refill and never take a lane. Table indices are 32-bit
//! (the table is at most [`super::table::TABLE_BUDGET`] bytes), gathered with `vpgatherdd`;
//! the 4-bit codes are decoded by one byte shuffle.
//!
//! Every result is bit-identical to the per-ray caster's (and so to the reference DDA's):
//! the exactness tests run every batch and fan on each kernel the machine supports.

use super::dda::is_unit;
use super::kernel::{Sink, Source};
use super::table::{lut, t_max, BIAS};
use super::RayCaster;
use std::arch::x86_64::*;

/// Moves between refills, and vectors of lanes in flight. Measured on the 2-core AMD EPYC
/// (Zen 3) development VM, random rays on a 20 m office map: 6.98 moves a ray, 78 % of lane
/// moves useful, 0.375 refills a ray; refilling every 4 or 8 moves, or 4 or 8 vectors, was
/// no faster (within that VM's +-10 % noise), every 12 moves slower (53 % useful).
const REFILL: u32 = 6;

/// See [`REFILL`].
const VECTORS: usize = 6;

/// Whether this CPU runs the kernel.
#[inline]
pub(crate) fn available() -> bool {
    is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")
}

/// Grid and caster constants, broadcast.
struct Consts {
    planes: *const i32,
    /// Code -> table value (`1 + jump`, 0 blocking), one byte each, for `pshufb`.
    lut: __m128i,
    res: __m256d,
    max_range: __m256d,
    /// See `simd::Consts::t_max`.
    t_max: __m256d,
    /// Table values above this jump (a jump of a cell or more).
    jump_min: __m256d,
    one_margin: __m256d,
    pw: __m256d,
    np: __m256d,
    n_sub: __m256d,
    /// Scalar grid facts for the refill checks.
    width: f64,
    height: f64,
}

/// One vector of four lanes; as `simd::Lanes`, with lane masks as all-ones f64 lanes.
#[derive(Clone, Copy)]
struct Lanes {
    active: __m256d,
    /// Finished lanes (bits) whose results are not reported yet.
    pend: u32,
    rhit: __m256d,
    id: [usize; 4],
    t: __m256d,
    /// Table value of the current cell (i32 lanes).
    c: __m128i,
    /// Bit offset (0 or 4) of the lane's code in its table byte (i32 lanes).
    sh: __m128i,
    base: __m256d,
    u: __m256d,
    v: __m256d,
    oex: __m256d,
    oey: __m256d,
    dx: __m256d,
    dy: __m256d,
    lox: __m256d,
    loy: __m256d,
    invx: __m256d,
    invy: __m256d,
    sx: __m256d,
    sy: __m256d,
    lx: __m256d,
    ly: __m256d,
    tx: __m256d,
    ty: __m256d,
}

impl Lanes {
    #[target_feature(enable = "avx2,fma")]
    fn empty() -> Lanes {
        let z = _mm256_setzero_pd();
        let zi = _mm_setzero_si128();
        Lanes {
            active: z,
            pend: 0,
            rhit: z,
            id: [0; 4],
            t: z,
            c: zi,
            sh: zi,
            base: z,
            u: z,
            v: z,
            oex: z,
            oey: z,
            dx: z,
            dy: z,
            lox: z,
            loy: z,
            invx: z,
            invy: z,
            sx: z,
            sy: z,
            lx: z,
            ly: z,
            tx: z,
            ty: z,
        }
    }
}

const FLOOR: i32 = _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC;

/// The low 32 bits of each 64-bit lane (a lane mask or integer-valued lanes as i32 lanes).
#[target_feature(enable = "avx2,fma")]
#[inline]
fn narrow(m: __m256d) -> __m128i {
    let lo = _mm_castpd_ps(_mm256_castpd256_pd128(m));
    let hi = _mm_castpd_ps(_mm256_extractf128_pd::<1>(m));
    _mm_castps_si128(_mm_shuffle_ps::<0b10_00_10_00>(lo, hi))
}

/// An i32 lane mask as an f64 lane mask.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn widen(m: __m128i) -> __m256d {
    _mm256_castsi256_pd(_mm256_cvtepi32_epi64(m))
}

/// The lane mask of the low four bits of `bits`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn mask_of(bits: u32) -> __m256d {
    let sel = _mm256_setr_epi64x(1, 2, 4, 8);
    let b = _mm256_and_si256(_mm256_set1_epi64x(bits as i64), sel);
    _mm256_castsi256_pd(_mm256_cmpeq_epi64(b, sel))
}

#[target_feature(enable = "avx2,fma")]
#[inline]
fn abs(x: __m256d) -> __m256d {
    _mm256_andnot_pd(_mm256_set1_pd(-0.0), x)
}

/// `max(step, 0)`: the exit-line offset of an axis.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn off(s: __m256d) -> __m256d {
    _mm256_max_pd(s, _mm256_setzero_pd())
}

/// The cell of one axis at parameter `t` (its exit line) and its exit parameter, as
/// `simd::axis`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn axis(
    t: __m256d,
    oe: __m256d,
    d: __m256d,
    lo: __m256d,
    inv: __m256d,
    s: __m256d,
) -> (__m256d, __m256d) {
    // An estimate only (fused is fine): the correction below makes the cell exact.
    let e = _mm256_round_pd::<FLOOR>(_mm256_fmadd_pd(t, d, oe));
    let x0 = _mm256_mul_pd(_mm256_sub_pd(e, lo), inv);
    let next = _mm256_add_pd(e, s);
    let x1 = _mm256_mul_pd(_mm256_sub_pd(next, lo), inv);
    let fwd = _mm256_cmp_pd::<_CMP_LE_OQ>(x0, t);
    (
        _mm256_blendv_pd(e, next, fwd),
        _mm256_blendv_pd(x0, x1, fwd),
    )
}

/// Table index (i32 lanes) of the cells with exit lines `(lx, ly)`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn index(k: &Consts, base: __m256d, lx: __m256d, ly: __m256d) -> __m128i {
    // Integers below 2^31 (the table is bounded): exact, fused or not.
    _mm256_cvtpd_epi32(_mm256_fmadd_pd(ly, k.pw, _mm256_add_pd(lx, base)))
}

/// Table values of the cells at `idx` for the lanes of `g` (0, blocking, elsewhere).
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn lookup(k: &Consts, idx: __m128i, sh: __m128i, g: __m256d) -> __m128i {
    // SAFETY (caller): the indices of `g`'s lanes are cells of the table, which has 3 pad
    // bytes after its last cell for these 4-byte loads.
    let raw =
        unsafe { _mm_mask_i32gather_epi32::<1>(_mm_setzero_si128(), k.planes, idx, narrow(g)) };
    let code = _mm_and_si128(_mm_srlv_epi32(raw, sh), _mm_set1_epi32(0xf));
    // Bytes 1-3 of each lane are 0 and pick lut[0] = 0.
    _mm_shuffle_epi8(k.lut, code)
}

/// One move of every active lane of `l`.
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn advance<K: Sink>(k: &Consts, l: &mut Lanes) {
    let a = l.active;
    let cd = _mm256_cvtepi32_pd(l.c);
    let jump = _mm256_and_pd(a, _mm256_cmp_pd::<_CMP_GT_OQ>(cd, k.jump_min));
    let jt = _mm256_add_pd(_mm256_sub_pd(l.t, k.one_margin), cd);
    // Lanes that are not active stay at their parameter, so they recompute the state they
    // are in (a finished lane keeps its result in `t`, `lx`, `ly` until it is reported): no
    // masked stores, which are slow on AMD cores.
    let tn = _mm256_blendv_pd(
        l.t,
        _mm256_blendv_pd(_mm256_min_pd(l.tx, l.ty), jt, jump),
        a,
    );
    let out = _mm256_and_pd(a, _mm256_cmp_pd::<_CMP_GT_OQ>(tn, k.t_max));
    let (lx, tx) = axis(tn, l.oex, l.dx, l.lox, l.invx, l.sx);
    let (ly, ty) = axis(tn, l.oey, l.dy, l.loy, l.invy, l.sy);
    let g = _mm256_andnot_pd(out, a);
    let idx = index(k, l.base, lx, ly);
    // SAFETY: lanes of `g` are at cells of the padded grid (a jump never leaves it and a
    // step out of the grid enters the blocking border ring first).
    let c = unsafe { lookup(k, idx, l.sh, g) };
    let hit = _mm256_and_pd(g, widen(_mm_cmpeq_epi32(c, _mm_setzero_si128())));
    let done = _mm256_or_pd(out, hit);
    l.t = tn;
    l.lx = lx;
    l.ly = ly;
    l.tx = tx;
    l.ty = ty;
    l.c = c;
    l.active = _mm256_andnot_pd(done, a);
    l.pend |= _mm256_movemask_pd(done) as u32;
    l.rhit = _mm256_or_pd(l.rhit, hit);
}

/// Reports the pending results of `l`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn flush<K: Sink>(k: &Consts, l: &mut Lanes, sink: &mut K) {
    if l.pend == 0 {
        return;
    }
    // The reference's distances, as `simd::flush`; finished lanes are still at their final
    // parameter and cell.
    let pos = _mm256_cmp_pd::<_CMP_GT_OQ>(l.t, _mm256_setzero_pd());
    let dist = _mm256_blendv_pd(
        k.max_range,
        _mm256_and_pd(pos, _mm256_mul_pd(l.t, k.res)),
        l.rhit,
    );
    let mut d = [0.0f64; 4];
    let mut cx = [0.0f64; 4];
    let mut cy = [0.0f64; 4];
    // SAFETY: unaligned stores of four f64 into arrays of four.
    unsafe {
        _mm256_storeu_pd(d.as_mut_ptr(), dist);
        if K::CELLS {
            _mm256_storeu_pd(cx.as_mut_ptr(), _mm256_sub_pd(l.lx, off(l.sx)));
            _mm256_storeu_pd(cy.as_mut_ptr(), _mm256_sub_pd(l.ly, off(l.sy)));
        }
    }
    let hit = _mm256_movemask_pd(l.rhit) as u32;
    let mut p = l.pend;
    while p != 0 {
        let lane = p.trailing_zeros() as usize;
        p &= p - 1;
        let cell = if K::CELLS && hit & (1 << lane) != 0 {
            Some((cx[lane] as i64, cy[lane] as i64))
        } else {
            None
        };
        sink.put_one(l.id[lane], d[lane], cell);
    }
    l.pend = 0;
    l.rhit = _mm256_setzero_pd();
}

/// Fills the idle lanes of `l` with rays `*next..`; rays the scalar path must answer are
/// answered at once and take no lane.
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn refill<S: Source, K: Sink, const SUB: usize>(
    rc: &RayCaster,
    k: &Consts,
    l: &mut Lanes,
    src: &S,
    next: &mut usize,
    sink: &mut K,
) {
    flush(k, l, sink);
    let idle = !(_mm256_movemask_pd(l.active) as u32) & 0xf;
    let n = src.len();
    let (mut u, mut v, mut dx, mut dy) = ([0.0f64; 4], [0.0f64; 4], [0.0f64; 4], [0.0f64; 4]);
    // SAFETY: unaligned stores of four f64 into arrays of four.
    unsafe {
        _mm256_storeu_pd(u.as_mut_ptr(), l.u);
        _mm256_storeu_pd(v.as_mut_ptr(), l.v);
        _mm256_storeu_pd(dx.as_mut_ptr(), l.dx);
        _mm256_storeu_pd(dy.as_mut_ptr(), l.dy);
    }
    let fixed = src.fixed_units();
    let mut fresh = 0u32;
    let mut m = idle;
    'lanes: while m != 0 && *next < n {
        let lane = m.trailing_zeros() as usize;
        m &= m - 1;
        while *next < n {
            let i = *next;
            *next += 1;
            let (ddx, ddy) = src.dir(i);
            let (uu, vv) = match fixed {
                Some(units) => units,
                None => {
                    let (x, y) = src.start(i);
                    rc.cell_units(x, y)
                }
            };
            // The scalar path's checks: unit direction, start cell in the grid (a start that
            // is not finite, or overflows in cell units, floors to a non-finite value).
            let (cx, cy) = (uu.floor(), vv.floor());
            let inside =
                is_unit(ddx, ddy) && cx >= 0.0 && cx < k.width && cy >= 0.0 && cy < k.height;
            if !inside {
                let (x, y) = src.start(i);
                let (d, cell) = rc.cast_dir_cell(x, y, ddx, ddy);
                sink.put_one(i, d, cell);
                continue;
            }
            u[lane] = uu;
            v[lane] = vv;
            dx[lane] = ddx;
            dy[lane] = ddy;
            l.id[lane] = i;
            fresh |= 1 << lane;
            continue 'lanes;
        }
    }
    if fresh == 0 {
        return;
    }
    // SAFETY: unaligned loads of four f64 from arrays of four.
    unsafe {
        l.u = _mm256_loadu_pd(u.as_ptr());
        l.v = _mm256_loadu_pd(v.as_ptr());
        l.dx = _mm256_loadu_pd(dx.as_ptr());
        l.dy = _mm256_loadu_pd(dy.as_ptr());
    }
    let g = mask_of(fresh);
    let (u, v, dx, dy) = (l.u, l.v, l.dx, l.dy);
    let zero = _mm256_setzero_pd();
    let one = _mm256_set1_pd(1.0);
    // Every per-ray constant is recomputed for all lanes (the same operations give the
    // running lanes the same values); only the moving state needs blends.
    let inf = _mm256_set1_pd(f64::INFINITY);
    let posx = _mm256_cmp_pd::<_CMP_GT_OQ>(dx, zero);
    let negx = _mm256_cmp_pd::<_CMP_LT_OQ>(dx, zero);
    let posy = _mm256_cmp_pd::<_CMP_GT_OQ>(dy, zero);
    let negy = _mm256_cmp_pd::<_CMP_LT_OQ>(dy, zero);
    let nzx = _mm256_or_pd(posx, negx);
    let nzy = _mm256_or_pd(posy, negy);
    let minus = _mm256_set1_pd(-1.0);
    l.sx = _mm256_or_pd(_mm256_and_pd(posx, one), _mm256_and_pd(negx, minus));
    l.sy = _mm256_or_pd(_mm256_and_pd(posy, one), _mm256_and_pd(negy, minus));
    l.invx = _mm256_blendv_pd(inf, _mm256_div_pd(one, dx), nzx);
    l.invy = _mm256_blendv_pd(inf, _mm256_div_pd(one, dy), nzy);
    let ninf = _mm256_set1_pd(f64::NEG_INFINITY);
    l.lox = _mm256_blendv_pd(ninf, u, nzx);
    l.loy = _mm256_blendv_pd(ninf, v, nzy);
    let (ofx, ofy) = (off(l.sx), off(l.sy));
    let bias = _mm256_set1_pd(BIAS);
    l.oex = _mm256_sub_pd(_mm256_add_pd(u, ofx), _mm256_mul_pd(l.sx, bias));
    l.oey = _mm256_sub_pd(_mm256_add_pd(v, ofy), _mm256_mul_pd(l.sy, bias));
    // Sector and table plane, as `simd::refill` chooses them (all sums are integers).
    let swap = _mm256_cmp_pd::<_CMP_GT_OQ>(abs(dy), abs(dx));
    let np = k.np;
    let mut base = _mm256_add_pd(k.pw, one);
    base = _mm256_sub_pd(base, _mm256_and_pd(posx, one));
    base = _mm256_sub_pd(base, _mm256_and_pd(posy, k.pw));
    let nibble = match SUB {
        2 => {
            base = _mm256_add_pd(
                base,
                _mm256_and_pd(negx, _mm256_mul_pd(np, _mm256_set1_pd(4.0))),
            );
            base = _mm256_add_pd(base, _mm256_and_pd(negy, _mm256_add_pd(np, np)));
            base = _mm256_add_pd(base, _mm256_and_pd(swap, np));
            let slope = abs(_mm256_blendv_pd(
                _mm256_mul_pd(abs(dy), l.invx),
                _mm256_mul_pd(abs(dx), l.invy),
                swap,
            ));
            _mm256_cmp_pd::<_CMP_GE_OQ>(_mm256_mul_pd(slope, k.n_sub), one)
        }
        1 => {
            base = _mm256_add_pd(base, _mm256_and_pd(negx, _mm256_add_pd(np, np)));
            base = _mm256_add_pd(base, _mm256_and_pd(negy, np));
            swap
        }
        _ => zero,
    };
    l.base = base;
    l.sh = _mm_and_si128(narrow(nibble), _mm_set1_epi32(4));
    // The moving state of the new lanes: at the start cell, t = 0.
    let cx = _mm256_round_pd::<FLOOR>(u);
    let cy = _mm256_round_pd::<FLOOR>(v);
    let lx = _mm256_add_pd(cx, ofx);
    let ly = _mm256_add_pd(cy, ofy);
    l.t = _mm256_blendv_pd(l.t, zero, g);
    l.lx = _mm256_blendv_pd(l.lx, lx, g);
    l.ly = _mm256_blendv_pd(l.ly, ly, g);
    l.tx = _mm256_blendv_pd(l.tx, _mm256_mul_pd(_mm256_sub_pd(lx, l.lox), l.invx), g);
    l.ty = _mm256_blendv_pd(l.ty, _mm256_mul_pd(_mm256_sub_pd(ly, l.loy), l.invy), g);
    let idx = index(k, base, lx, ly);
    // SAFETY: the new lanes start inside the grid.
    let c = unsafe { lookup(k, idx, l.sh, g) };
    l.c = _mm_blendv_epi8(l.c, c, narrow(g));
    // A blocking start cell: distance 0 at the start cell.
    let blocked = _mm256_and_pd(g, widen(_mm_cmpeq_epi32(c, _mm_setzero_si128())));
    let bb = _mm256_movemask_pd(blocked) as u32;
    if bb != 0 {
        let (mut ax, mut ay) = ([0.0f64; 4], [0.0f64; 4]);
        // SAFETY: unaligned stores of four f64 into arrays of four.
        unsafe {
            _mm256_storeu_pd(ax.as_mut_ptr(), cx);
            _mm256_storeu_pd(ay.as_mut_ptr(), cy);
        }
        let mut p = bb;
        while p != 0 {
            let lane = p.trailing_zeros() as usize;
            p &= p - 1;
            sink.put_one(l.id[lane], 0.0, Some((ax[lane] as i64, ay[lane] as i64)));
        }
    }
    l.active = _mm256_or_pd(l.active, _mm256_andnot_pd(blocked, g));
}

/// Casts every ray of `src` into `sink`.
///
/// # Safety
/// The CPU must have AVX2 and FMA ([`available`]); `sink` must take ids below `src.len()`;
/// `rc.vplanes` must be the kernel table.
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn run<S: Source, K: Sink>(rc: &RayCaster, src: &S, sink: &mut K) {
    // SAFETY (caller): as this function's contract.
    unsafe {
        match rc.vsub {
            2 => run_with::<S, K, 2>(rc, src, sink),
            1 => run_with::<S, K, 1>(rc, src, sink),
            _ => run_with::<S, K, 0>(rc, src, sink),
        }
    }
}

/// [`run`] for a table with `SUB` slices per octant.
#[target_feature(enable = "avx2,fma")]
unsafe fn run_with<S: Source, K: Sink, const SUB: usize>(rc: &RayCaster, src: &S, sink: &mut K) {
    debug_assert!(rc.vplanes.len() >= 3 && rc.vplanes.len() < i32::MAX as usize);
    let f = |x: f64| _mm256_set1_pd(x);
    let table = lut();
    let mut bytes = [0u8; 16];
    for (b, &v) in bytes.iter_mut().zip(&table) {
        *b = v as u8;
    }
    let k = Consts {
        planes: rc.vplanes.as_ptr().cast(),
        // SAFETY: an unaligned load of 16 bytes from an array of 16.
        lut: unsafe { _mm_loadu_si128(bytes.as_ptr().cast()) },
        res: f(rc.resolution),
        max_range: f(rc.max_range),
        t_max: f(t_max(rc.resolution, rc.max_range)),
        jump_min: f(1.0),
        one_margin: f(1.0 + super::fast::MARGIN),
        pw: f(rc.pw as f64),
        np: f(rc.np as f64),
        n_sub: f(rc.vsub as f64),
        width: rc.width as f64,
        height: rc.height as f64,
    };
    let n = src.len();
    let mut next = 0usize;
    let mut lanes = [Lanes::empty(); VECTORS];
    let mut until_refill = 0u32;
    loop {
        if next < n {
            if until_refill == 0 {
                until_refill = REFILL;
                for l in lanes.iter_mut() {
                    if next < n {
                        // SAFETY: the kernel's features are enabled here.
                        unsafe { refill::<S, K, SUB>(rc, &k, l, src, &mut next, sink) };
                    }
                }
            }
        } else if lanes.iter().all(|l| _mm256_movemask_pd(l.active) == 0) {
            for l in lanes.iter_mut() {
                flush(&k, l, sink);
            }
            return;
        }
        until_refill = until_refill.saturating_sub(1);
        for l in lanes.iter_mut() {
            // SAFETY: the kernel's features are enabled here.
            unsafe { advance::<K>(&k, l) };
        }
    }
}

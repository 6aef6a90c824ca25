//! The AVX-512 batch kernel: eight rays a vector, [`VECTORS`] vectors in flight, finished
//! lanes refilled every [`REFILL`] moves.
//!
//! # What a lane does
//!
//! A lane runs the fast caster's traversal ([`super::fast`]): jumps by a table's safe
//! distance where it is at least one cell, the reference's steps elsewhere. Both are
//! written as one move per iteration to a new parameter `t'`, the jump's `t + j - MARGIN`
//! or the step's `min(tx, ty)` (the exit parameter of the current cell), followed by the cell
//! the reference traversal is in at `t'`, per axis the one whose entry crossing is `<= t'`
//! and whose exit crossing is `> t'`. For a step this is the reference's own step: the axis
//! whose exit parameter is `t'` moves on (both through an exact corner), the other stays
//! (its exit parameter is `> t'`); for a jump it is `Walk::cell_at`. The cell is found
//! from the float estimate `floor(u + off + t' d)` of the exit line, moved back along the
//! ray by [`BIAS`], and one forward correction: the moved estimate is the answer or the cell
//! before it (see [`BIAS`]), and if its exit crossing is `<= t'` the answer is the next cell.
//! Every crossing parameter is the reference's expression `((line) - lo) * inv` on the same
//! operands (IEEE subtract and multiply, no fused operations), so the hit cell and the
//! distance `t' * resolution` are bit-identical to [`super::cast_dda_dir`]'s. A zero
//! direction component has `lo = -inf`, `inv = +inf` and step 0: its crossings are `+inf`
//! and its cell never moves.
//!
//! # The kernel's table
//!
//! The kernel has its own jump table ([`pack_table`]): 16 direction sectors (2 slices per
//! octant, the bounds of [`super::sector`] raised to the isotropic one), each cell's bound
//! rounded down to one of 15 levels ([`VECTOR_LEVELS`]) and stored as a 4-bit code, two
//! sectors a byte: one byte per padded cell and orientation, the same 1 MB for the
//! 400 x 320 office world as the per-ray caster's 8 one-byte sectors. Larger grids get 8
//! sectors (4 bytes a cell) or the isotropic bound only (1 byte a cell), whatever keeps the
//! table within [`TABLE_BUDGET`] ([`vector_sub`]).
//! Twice the sectors cut the moves a random ray needs on the office world from 7.7 to 7.0,
//! and on a 20 m cave from 9.4 to 7.8 (counted with the scalar traversal on the same
//! tables); a table that does not fit the 2 MB L2 cache costs more than that (16 one-byte
//! sectors, 2 MB, were 40 % slower). Rounding a bound down keeps it safe, so the answers do
//! not depend on the table at all.
//!
//! Rays whose start needs the scalar path's special answers (non-finite start, non-unit
//! direction, start outside the grid) are handed to the scalar caster, so every result is
//! the scalar caster's by construction.
//!
//! # Throughput
//!
//! A ray's traversal is a serial chain (table load, then the next parameter, then the next
//! cell, then the next load), about 80 cycles an iteration. Eight lanes share each chain and
//! [`VECTORS`] independent vectors of lanes run interleaved, so the core overlaps their
//! chains. Every [`REFILL`] moves the finished lanes of each vector report their results
//! (one scatter) and take new rays (expanded loads or gathers, one masked set-up for all of
//! them): refilling less often leaves lanes idle longer, more often costs more set-ups per
//! ray (measured on the development VM's Sapphire Rapids core: 5 vectors, every 6 moves;
//! with the per-ray caster's table 78 % of lane moves were useful, 4.7 rays per refill).

use super::dda::UNIT_TOLERANCE;
use super::kernel::{Sink, Source};
use super::table::{lut, t_max, BIAS};
use super::RayCaster;
use std::arch::x86_64::*;

/// Moves between refills.
const REFILL: u32 = 6;

/// Vectors of lanes in flight.
const VECTORS: usize = 5;

/// Whether this CPU runs the kernel (checked once per call; the check is cached by std).
#[inline]
pub(crate) fn available() -> bool {
    is_x86_feature_detected!("avx512f")
        && is_x86_feature_detected!("avx512dq")
        && is_x86_feature_detected!("avx512vl")
        && is_x86_feature_detected!("bmi2")
        && is_x86_feature_detected!("popcnt")
}

/// Finished lanes handed to a [`Sink`]: the lanes of `k`, for rays `ids`, at distance `dist`
/// (m); for `hit` lanes the blocking cell `(cx, cy)` (integer-valued), else no cell.
pub(crate) struct Finished {
    pub k: __mmask8,
    pub ids: __m512i,
    pub dist: __m512d,
    pub cx: __m512d,
    pub cy: __m512d,
    pub hit: __mmask8,
}

/// Grid and caster constants, broadcast.
struct Consts {
    planes: *const i32,
    /// Code -> table value (`1 + jump`, 0 blocking) of [`VECTOR_LEVELS`].
    lut: __m512i,
    res: __m512d,
    max_range: __m512d,
    /// The largest `t` with `t * res <= max_range` in f64 (products are monotonic in `t`, so
    /// `t * res > max_range` exactly when `t > t_max`).
    t_max: __m512d,
    jump_min: __m256i,
    /// `1 + MARGIN`: a table value `c` jumps `c - (1 + MARGIN)` cells.
    one_margin: __m512d,
    pw: __m512d,
    np: __m512d,
    width: __m512d,
    height: __m512d,
    /// The kernel table's slices per octant.
    n_sub: __m512d,
    origin_x: __m512d,
    origin_y: __m512d,
}

/// One vector of eight lanes. Per axis: `oe` = start + off (the exit-line estimate's
/// origin), `d` the component, `lo`/`inv` the crossing operands, `s` the step (+1, -1, 0),
/// `l` the current cell's exit line, `x` its exit parameter.
#[derive(Clone, Copy)]
struct Lanes {
    active: __mmask8,
    /// Finished lanes whose results (`res`, `rcx`, `rcy`, `rhit`) are not reported yet.
    pend: __mmask8,
    rhit: __mmask8,
    res: __m512d,
    rcx: __m512d,
    rcy: __m512d,
    id: __m512i,
    t: __m512d,
    c: __m256i,
    /// Bit offset (0 or 4) of the lane's sector code in its table byte.
    sh: __m256i,
    base: __m512d,
    u: __m512d,
    v: __m512d,
    oex: __m512d,
    oey: __m512d,
    dx: __m512d,
    dy: __m512d,
    lox: __m512d,
    loy: __m512d,
    invx: __m512d,
    invy: __m512d,
    sx: __m512d,
    sy: __m512d,
    lx: __m512d,
    ly: __m512d,
    tx: __m512d,
    ty: __m512d,
}

const FLOOR: i32 = _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC;

impl Lanes {
    #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
    fn empty() -> Lanes {
        let z = _mm512_setzero_pd();
        Lanes {
            active: 0,
            pend: 0,
            rhit: 0,
            res: z,
            rcx: z,
            rcy: z,
            id: _mm512_setzero_si512(),
            t: z,
            c: _mm256_setzero_si256(),
            sh: _mm256_setzero_si256(),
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

/// The cell of one axis at parameter `t` (its exit line) and its exit parameter (module
/// docs). `oe` is the start plus the exit-line offset, moved back along the ray by
/// [`BIAS`], so the estimate is the answer or the cell before it.
#[target_feature(enable = "avx512f,avx512dq,avx512vl")]
#[inline]
fn axis(
    t: __m512d,
    oe: __m512d,
    d: __m512d,
    lo: __m512d,
    inv: __m512d,
    s: __m512d,
) -> (__m512d, __m512d) {
    // An estimate only (fused is fine): the correction below makes the cell exact.
    let e = _mm512_roundscale_pd(_mm512_fmadd_pd(t, d, oe), FLOOR);
    let x0 = _mm512_mul_pd(_mm512_sub_pd(e, lo), inv);
    let next = _mm512_add_pd(e, s);
    let x1 = _mm512_mul_pd(_mm512_sub_pd(next, lo), inv);
    let fwd = _mm512_cmp_pd_mask(x0, t, _CMP_LE_OQ);
    (
        _mm512_mask_blend_pd(fwd, e, next),
        _mm512_mask_blend_pd(fwd, x0, x1),
    )
}

/// Table index (f64) of the cell with exit lines `(lx, ly)`.
#[target_feature(enable = "avx512f,avx512dq,avx512vl")]
#[inline]
fn index(k: &Consts, l: &Lanes, lx: __m512d, ly: __m512d) -> __m512i {
    // Integers below 2^53: exact, fused or not.
    _mm512_cvtpd_epi64(_mm512_fmadd_pd(ly, k.pw, _mm512_add_pd(lx, l.base)))
}

/// The table value (`1 + jump`, 0 blocking) of the lane's sector from the gathered 4 bytes.
#[target_feature(enable = "avx512f,avx512dq,avx512vl")]
#[inline]
fn decode(k: &Consts, raw: __m256i, sh: __m256i) -> __m256i {
    let code = _mm256_and_si256(_mm256_srlv_epi32(raw, sh), _mm256_set1_epi32(0xf));
    _mm512_castsi512_si256(_mm512_permutexvar_epi32(
        _mm512_castsi256_si512(code),
        k.lut,
    ))
}

/// `max(step, 0)`: the exit-line offset of an axis.
#[target_feature(enable = "avx512f,avx512dq,avx512vl")]
#[inline]
fn off(s: __m512d) -> __m512d {
    _mm512_max_pd(s, _mm512_setzero_pd())
}

/// One move of every active lane of `l`; reports finished lanes to `sink`.
#[target_feature(enable = "avx512f,avx512dq,avx512vl")]
#[inline]
unsafe fn advance<K: Sink>(k: &Consts, l: &mut Lanes) {
    let a = l.active;
    let jump = _mm256_mask_cmpgt_epi32_mask(a, l.c, k.jump_min);
    // t + (c - 1 - MARGIN) as (t - 1 - MARGIN) + c: the first part is off the table load's
    // path (the two differ by an ulp of t, far inside MARGIN).
    let jt = _mm512_add_pd(_mm512_sub_pd(l.t, k.one_margin), _mm512_cvtepi32_pd(l.c));
    let tn = _mm512_mask_blend_pd(jump, _mm512_min_pd(l.tx, l.ty), jt);
    // `tn * res > max_range`, as one comparison (see `Consts::t_max`).
    let out = _mm512_mask_cmp_pd_mask(a, tn, k.t_max, _CMP_GT_OQ);
    let (lx, tx) = axis(tn, l.oex, l.dx, l.lox, l.invx, l.sx);
    let (ly, ty) = axis(tn, l.oey, l.dy, l.loy, l.invy, l.sy);
    let g = a & !out;
    let idx = index(k, l, lx, ly);
    // Lanes outside `g` read code 0 (blocking), which only `g` lanes are tested for; they
    // are finished or idle, so their `c` is never used.
    let raw = _mm512_mask_i64gather_epi32::<1>(_mm256_setzero_si256(), g, idx, k.planes);
    let c = decode(k, raw, l.sh);
    let hit = _mm256_mask_cmpeq_epi32_mask(g, c, _mm256_setzero_si256());
    debug_assert_eq!(hit & jump, 0, "a safe jump landed in a blocking cell");
    let done = out | hit;
    l.t = tn;
    l.lx = lx;
    l.ly = ly;
    l.tx = tx;
    l.ty = ty;
    l.c = c;
    l.active = a & !done;
    // Results wait in the lanes until the next refill reports them (one scatter then): the
    // final parameter and whether it is a hit.
    l.res = _mm512_mask_mov_pd(l.res, done, tn);
    l.pend |= done;
    l.rhit |= hit;
    if K::CELLS {
        l.rcx = _mm512_mask_mov_pd(l.rcx, done, _mm512_sub_pd(lx, off(l.sx)));
        l.rcy = _mm512_mask_mov_pd(l.rcy, done, _mm512_sub_pd(ly, off(l.sy)));
    }
}

/// Reports the pending results of `l`.
#[target_feature(enable = "avx512f,avx512dq,avx512vl")]
#[inline]
unsafe fn flush<K: Sink>(k: &Consts, l: &mut Lanes, sink: &mut K) {
    if l.pend != 0 {
        // The reference's distances: `t * res` for a hit at `t > 0`, 0 at `t <= 0` (a hit
        // entered at once), the range where none was hit.
        let pos = _mm512_cmp_pd_mask(l.res, _mm512_setzero_pd(), _CMP_GT_OQ);
        let dist =
            _mm512_mask_blend_pd(l.rhit, k.max_range, _mm512_maskz_mul_pd(pos, l.res, k.res));
        sink.put(&Finished {
            k: l.pend,
            ids: l.id,
            dist,
            cx: l.rcx,
            cy: l.rcy,
            hit: l.rhit,
        });
        l.pend = 0;
        l.rhit = 0;
    }
}

/// Fills the lanes of `m` with rays `*next..` (at most the remaining ones); rays the scalar
/// path must answer are answered at once.
#[target_feature(enable = "avx512f,avx512dq,avx512vl,bmi2,popcnt")]
#[inline]
unsafe fn refill<S: Source, K: Sink, const SUB: usize>(
    rc: &RayCaster,
    k: &Consts,
    l: &mut Lanes,
    m: __mmask8,
    src: &S,
    next: &mut usize,
    sink: &mut K,
) {
    flush(k, l, sink);
    let left = src.len() - *next;
    let m = if (m.count_ones() as usize) > left {
        _pdep_u32((1u32 << left) - 1, m as u32) as __mmask8
    } else {
        m
    };
    let iota = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
    let ids = _mm512_mask_expand_epi64(
        l.id,
        m,
        _mm512_add_epi64(iota, _mm512_set1_epi64(*next as i64)),
    );
    let [x, y, dx, dy] = src.load(*next, ids, m);
    *next += m.count_ones() as usize;
    let zero = _mm512_setzero_pd();
    let one = _mm512_set1_pd(1.0);
    // The new rays' inputs; every per-ray constant below is then recomputed for all lanes
    // from these (the same operations give the running lanes the same values), so only the
    // moving state needs masked writes.
    match src.fixed_units() {
        Some((u, v)) => {
            l.u = _mm512_set1_pd(u);
            l.v = _mm512_set1_pd(v);
        }
        None => {
            l.u = _mm512_mask_div_pd(l.u, m, _mm512_sub_pd(x, k.origin_x), k.res);
            l.v = _mm512_mask_div_pd(l.v, m, _mm512_sub_pd(y, k.origin_y), k.res);
        }
    }
    l.dx = _mm512_mask_mov_pd(l.dx, m, dx);
    l.dy = _mm512_mask_mov_pd(l.dy, m, dy);
    let (u, v, dx, dy) = (l.u, l.v, l.dx, l.dy);
    // The scalar path's checks: unit direction, start cell in the grid (a start that is not
    // finite, or overflows in cell units, floors to a non-finite value, never inside).
    let len2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
    let unit = _mm512_mask_cmp_pd_mask(
        m,
        _mm512_abs_pd(_mm512_sub_pd(len2, one)),
        _mm512_set1_pd(UNIT_TOLERANCE),
        _CMP_LE_OQ,
    );
    let cx = _mm512_roundscale_pd(u, FLOOR);
    let cy = _mm512_roundscale_pd(v, FLOOR);
    let inside = _mm512_mask_cmp_pd_mask(unit, cx, zero, _CMP_GE_OQ)
        & _mm512_mask_cmp_pd_mask(unit, cx, k.width, _CMP_LT_OQ)
        & _mm512_mask_cmp_pd_mask(unit, cy, zero, _CMP_GE_OQ)
        & _mm512_mask_cmp_pd_mask(unit, cy, k.height, _CMP_LT_OQ);
    let scalar = m & !inside;
    if scalar != 0 {
        let mut id = [0i64; 8];
        _mm512_storeu_si512(id.as_mut_ptr().cast(), ids);
        for (lane, &i) in id.iter().enumerate() {
            if scalar & (1 << lane) != 0 {
                let i = i as usize;
                let (sx, sy) = src.start(i);
                let (ddx, ddy) = src.dir(i);
                let (d, cell) = rc.cast_dir_cell(sx, sy, ddx, ddy);
                sink.put_one(i, d, cell);
            }
        }
    }
    let g = inside;
    // Per axis, as `Walk::new`: step, 1 / d or +inf, start or -inf.
    let inf = _mm512_set1_pd(f64::INFINITY);
    let posx = _mm512_cmp_pd_mask(dx, zero, _CMP_GT_OQ);
    let negx = _mm512_cmp_pd_mask(dx, zero, _CMP_LT_OQ);
    let posy = _mm512_cmp_pd_mask(dy, zero, _CMP_GT_OQ);
    let negy = _mm512_cmp_pd_mask(dy, zero, _CMP_LT_OQ);
    let minus = _mm512_set1_pd(-1.0);
    l.sx = _mm512_mask_blend_pd(negx, _mm512_maskz_mov_pd(posx, one), minus);
    l.sy = _mm512_mask_blend_pd(negy, _mm512_maskz_mov_pd(posy, one), minus);
    l.invx = _mm512_mask_div_pd(inf, posx | negx, one, dx);
    l.invy = _mm512_mask_div_pd(inf, posy | negy, one, dy);
    l.lox = _mm512_mask_mov_pd(_mm512_set1_pd(f64::NEG_INFINITY), posx | negx, u);
    l.loy = _mm512_mask_mov_pd(_mm512_set1_pd(f64::NEG_INFINITY), posy | negy, v);
    let (ofx, ofy) = (off(l.sx), off(l.sy));
    let bias = _mm512_set1_pd(BIAS);
    l.oex = _mm512_sub_pd(_mm512_add_pd(u, ofx), _mm512_mul_pd(l.sx, bias));
    l.oey = _mm512_sub_pd(_mm512_add_pd(v, ofy), _mm512_mul_pd(l.sy, bias));
    // Sector: orientation bits (flip x, flip y, swap) and the slope slice, as the scalar
    // caster chooses it.
    let swap = _mm512_cmp_pd_mask(_mm512_abs_pd(dy), _mm512_abs_pd(dx), _CMP_GT_OQ);
    // The kernel's table: sector p = o * SUB + slice (o = 4 flip_x + 2 flip_y + swap; 0
    // without sectors), its code in byte plane p / 2, nibble p % 2 (see `pack_table`). The
    // table index of exit lines (lx, ly) is ly * pw + lx + base, base = plane * np + pw + 1
    // - off_x - off_y * pw, built here with masked adds.
    let np = k.np;
    let mut base = _mm512_add_pd(k.pw, one);
    base = _mm512_mask_sub_pd(base, posx, base, one);
    base = _mm512_mask_sub_pd(base, posy, base, k.pw);
    let nibble = match SUB {
        // p = 2 o + slice: plane o, nibble slice (slice 1 where m * 2 >= 1, m = the
        // canonical slope, as min(trunc(2 m), 1)).
        2 => {
            base = _mm512_mask_add_pd(base, negx, base, _mm512_mul_pd(np, _mm512_set1_pd(4.0)));
            base = _mm512_mask_add_pd(base, negy, base, _mm512_add_pd(np, np));
            base = _mm512_mask_add_pd(base, swap, base, np);
            let slope = _mm512_abs_pd(_mm512_mask_blend_pd(
                swap,
                _mm512_mul_pd(_mm512_abs_pd(dy), l.invx),
                _mm512_mul_pd(_mm512_abs_pd(dx), l.invy),
            ));
            _mm512_cmp_pd_mask(_mm512_mul_pd(slope, k.n_sub), one, _CMP_GE_OQ)
        }
        // p = o: plane 2 flip_x + flip_y, nibble swap.
        1 => {
            base = _mm512_mask_add_pd(base, negx, base, _mm512_add_pd(np, np));
            base = _mm512_mask_add_pd(base, negy, base, np);
            swap
        }
        _ => 0,
    };
    l.base = base;
    l.sh = _mm256_maskz_mov_epi32(nibble, _mm256_set1_epi32(4));
    // The moving state of the new lanes: at the start cell, t = 0.
    let lx = _mm512_add_pd(cx, ofx);
    let ly = _mm512_add_pd(cy, ofy);
    l.id = ids;
    l.t = _mm512_mask_mov_pd(l.t, g, zero);
    l.lx = _mm512_mask_mov_pd(l.lx, g, lx);
    l.ly = _mm512_mask_mov_pd(l.ly, g, ly);
    l.tx = _mm512_mask_mul_pd(l.tx, g, _mm512_sub_pd(lx, l.lox), l.invx);
    l.ty = _mm512_mask_mul_pd(l.ty, g, _mm512_sub_pd(ly, l.loy), l.invy);
    let idx = index(k, l, lx, ly);
    let raw = _mm512_mask_i64gather_epi32::<1>(_mm256_setzero_si256(), g, idx, k.planes);
    let c = _mm256_mask_mov_epi32(l.c, g, decode(k, raw, l.sh));
    l.c = c;
    // A blocking start cell: distance 0 at the start cell.
    let blocked = _mm256_mask_cmpeq_epi32_mask(g, c, _mm256_setzero_si256());
    if blocked != 0 {
        sink.put(&Finished {
            k: blocked,
            ids,
            dist: zero,
            cx,
            cy,
            hit: blocked,
        });
    }
    l.active |= g & !blocked;
}

/// Casts every ray of `src` into `sink`.
///
/// # Safety
/// The CPU must have the features of [`available`]; `sink` must take ids below `src.len()`;
/// `rc.vplanes` must be the kernel's table.
#[target_feature(enable = "avx512f,avx512dq,avx512vl,bmi2,popcnt")]
pub(crate) unsafe fn run<S: Source, K: Sink>(rc: &RayCaster, src: &S, sink: &mut K) {
    match rc.vsub {
        2 => run_with::<S, K, 2>(rc, src, sink),
        1 => run_with::<S, K, 1>(rc, src, sink),
        _ => run_with::<S, K, 0>(rc, src, sink),
    }
}

/// [`run`] for a table with `SUB` slices per octant.
#[target_feature(enable = "avx512f,avx512dq,avx512vl,bmi2,popcnt")]
unsafe fn run_with<S: Source, K: Sink, const SUB: usize>(rc: &RayCaster, src: &S, sink: &mut K) {
    let f = |x: f64| _mm512_set1_pd(x);
    let k = Consts {
        planes: rc.vplanes.as_ptr().cast(),
        lut: _mm512_loadu_si512(lut().as_ptr().cast()),
        res: f(rc.resolution),
        max_range: f(rc.max_range),
        t_max: f(t_max(rc.resolution, rc.max_range)),
        jump_min: _mm256_set1_epi32(1),
        one_margin: f(1.0 + super::fast::MARGIN),
        pw: f(rc.pw as f64),
        np: f(rc.np as f64),
        width: f(rc.width as f64),
        height: f(rc.height as f64),
        n_sub: f(rc.vsub as f64),
        origin_x: f(rc.origin.0),
        origin_y: f(rc.origin.1),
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
                        let m = !l.active;
                        refill::<S, K, SUB>(rc, &k, l, m, src, &mut next, sink);
                    }
                }
            }
        } else if lanes.iter().all(|l| l.active == 0) {
            for l in lanes.iter_mut() {
                flush(&k, l, sink);
            }
            return;
        }
        until_refill = until_refill.saturating_sub(1);
        for l in lanes.iter_mut() {
            advance::<K>(&k, l);
        }
    }
}

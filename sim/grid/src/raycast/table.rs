//! The lane kernels' table and constants (every kernel and every CPU): the jump table of
//! 4-bit codes ([`pack_table`]), its size for a grid ([`vector_sub`]), the range threshold
//! ([`t_max`]) and the exit-line bias ([`BIAS`]). The `simd` module's docs describe how the
//! kernels use them.

/// How far (cells) the exit-line estimate is moved back along the ray. The float estimate
/// `start + t d` is within ~1e-10 cells of the exact ray for any grid that fits in memory
/// (|start|, t < 2^24 cells), and the crossing parameters the answer is defined by are within
/// the same of the exact crossings, so the moved estimate is never past the answer and never
/// more than one cell short of it (BIAS + 1e-10 < 1): one forward correction is exact.
pub(crate) const BIAS: f64 = 1e-7;

/// Largest kernel table (bytes) for a given sector count: the table must stay in the L2
/// cache (2 MB a core on the development VM; 2 MB tables were measured 40 % slower).
pub(crate) const TABLE_BUDGET: usize = 1_300_000;

/// Direction slices per octant of the kernel's table for `np` padded cells: 2 (16 sectors,
/// 8 bytes a cell) when that fits [`TABLE_BUDGET`], else 1 (8 sectors, 4 bytes a cell), else
/// 0 (the isotropic bound only, 1 byte a cell).
pub(crate) fn vector_sub(np: usize) -> usize {
    if 8 * np <= TABLE_BUDGET {
        2
    } else if 4 * np <= TABLE_BUDGET {
        1
    } else {
        0
    }
}

/// Safe jumps (cells) the kernel's 4-bit codes 1..=15 stand for (code 0: blocking). A cell's
/// bound is rounded down to a level, which is still a safe jump.
pub(crate) const VECTOR_LEVELS: [u8; 15] = [0, 1, 2, 3, 4, 5, 6, 8, 10, 13, 17, 22, 30, 45, 70];

/// The decode table: code -> `1 + level` (0 for code 0), 16 entries.
pub(crate) fn lut() -> [i32; 16] {
    let mut t = [0i32; 16];
    for (c, &l) in VECTOR_LEVELS.iter().enumerate() {
        t[c + 1] = 1 + l as i32;
    }
    t
}

/// The kernel's table from `s` planes of safe jumps (cells, 0 for blocking cells per `mask`)
/// of the padded grid, `s` = 8 x slices per octant or 1: sector `p`'s 4-bit code in byte
/// plane `p / 2`, low nibble for even `p`, high for odd (`ceil(s / 2)` planes of `np` bytes),
/// then 3 pad bytes.
pub(crate) fn pack_table(jumps: &[u8], mask: &[bool], np: usize) -> Vec<u8> {
    let code = |j: u8| -> u8 { 1 + VECTOR_LEVELS.iter().rposition(|&l| l <= j).unwrap_or(0) as u8 };
    let s = jumps.len() / np;
    let mut out = vec![0u8; s.div_ceil(2) * np + 3];
    for (p, plane) in jumps.chunks(np).enumerate() {
        let shift = 4 * (p % 2);
        for (i, b) in out[(p / 2) * np..(p / 2 + 1) * np].iter_mut().enumerate() {
            if !mask[i] {
                *b |= code(plane[i]) << shift;
            }
        }
    }
    out
}

/// The largest `t >= 0` with `t * res <= max_range` (f64 products), for `res > 0` and
/// `max_range >= 0` (`+inf` if every finite `t` qualifies).
pub(crate) fn t_max(res: f64, max_range: f64) -> f64 {
    let ok = |t: f64| t * res <= max_range;
    if ok(f64::MAX) {
        return f64::INFINITY;
    }
    // Non-negative floats are ordered like their bit patterns: bisect those.
    let (mut lo, mut hi) = (0u64, f64::MAX.to_bits()); // ok(lo), !ok(hi)
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if ok(f64::from_bits(mid)) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    f64::from_bits(lo)
}

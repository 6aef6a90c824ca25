//! The portable batch kernel: the lane kernels' traversal ([`super::simd`]) in plain Rust,
//! [`LANES`] rays in flight, for every CPU (aarch64 and baseline x86-64 included).
//!
//! A single ray's traversal is a serial chain (table load, next parameter, next cell); the
//! per-ray caster waits on it at every move. Here every move advances all lanes, written
//! without data-dependent branches (finished and idle lanes compute along and are masked),
//! so the core overlaps the lanes' chains as the vector kernels do with vectors. The table,
//! moves, crossing expressions and cell recovery are the vector kernels' (same operands, no
//! fused operations where the result is defined by them), so every answer is the per-ray
//! caster's, bit for bit.

use super::dda::{floor_i64, is_unit};
use super::kernel::{Sink, Source};
use super::table::{lut, t_max, BIAS};
use super::RayCaster;

/// Rays in flight.
const LANES: usize = 16;

/// Moves between refills.
const REFILL: u32 = 4;

/// Lanes as columns (structure of arrays), so the per-move loops are simple counted loops.
struct Lanes {
    active: [bool; LANES],
    /// Finished, result not reported yet.
    pend: [bool; LANES],
    hit: [bool; LANES],
    id: [usize; LANES],
    t: [f64; LANES],
    /// Table value (`1 + jump`, 0 blocking) of the current cell.
    c: [u32; LANES],
    /// Bit offset (0 or 4) of the lane's code in its table byte.
    sh: [u32; LANES],
    base: [f64; LANES],
    oex: [f64; LANES],
    oey: [f64; LANES],
    dx: [f64; LANES],
    dy: [f64; LANES],
    lox: [f64; LANES],
    loy: [f64; LANES],
    invx: [f64; LANES],
    invy: [f64; LANES],
    sx: [f64; LANES],
    sy: [f64; LANES],
    lx: [f64; LANES],
    ly: [f64; LANES],
    tx: [f64; LANES],
    ty: [f64; LANES],
}

/// `floor(x)` for the finite, small values of a traversal (no libm call on baseline x86-64).
#[inline(always)]
fn floor(x: f64) -> f64 {
    floor_i64(x) as f64
}

/// The cell of one axis at `t` (its exit line) and its exit parameter, as `simd::axis`.
#[inline(always)]
fn axis(t: f64, oe: f64, d: f64, lo: f64, inv: f64, s: f64) -> (f64, f64) {
    let e = floor(t * d + oe);
    let x0 = (e - lo) * inv;
    let next = e + s;
    let x1 = (next - lo) * inv;
    if x0 <= t {
        (next, x1)
    } else {
        (e, x0)
    }
}

struct Consts<'a> {
    table: &'a [u8],
    lut: [u32; 16],
    res: f64,
    max_range: f64,
    t_max: f64,
    one_margin: f64,
    pw: f64,
    np: f64,
    width: f64,
    height: f64,
}

impl Lanes {
    fn new() -> Box<Lanes> {
        Box::new(Lanes {
            active: [false; LANES],
            pend: [false; LANES],
            hit: [false; LANES],
            id: [0; LANES],
            t: [0.0; LANES],
            c: [0; LANES],
            sh: [0; LANES],
            base: [0.0; LANES],
            oex: [0.0; LANES],
            oey: [0.0; LANES],
            dx: [0.0; LANES],
            dy: [0.0; LANES],
            lox: [0.0; LANES],
            loy: [0.0; LANES],
            invx: [0.0; LANES],
            invy: [0.0; LANES],
            sx: [0.0; LANES],
            sy: [0.0; LANES],
            lx: [0.0; LANES],
            ly: [0.0; LANES],
            tx: [0.0; LANES],
            ty: [0.0; LANES],
        })
    }

    /// The table value at exit lines `(lx, ly)` of lane `i` (0 where `go` is false).
    #[inline(always)]
    fn lookup(&self, k: &Consts, i: usize, lx: f64, ly: f64, go: bool) -> u32 {
        // Integer-valued floats below 2^53: exact. Lanes not moving read index 0.
        let idx = if go {
            (ly * k.pw + (lx + self.base[i])) as usize
        } else {
            0
        };
        let code = ((k.table[idx] as u32) >> self.sh[i]) & 0xf;
        if go {
            k.lut[code as usize]
        } else {
            0
        }
    }

    /// One move of every active lane.
    #[inline(always)]
    fn advance(&mut self, k: &Consts) {
        for i in 0..LANES {
            let a = self.active[i];
            let c = self.c[i];
            let jump = c > 1;
            let jt = (self.t[i] - k.one_margin) + c as f64;
            let tn = if jump { jt } else { self.tx[i].min(self.ty[i]) };
            let out = a && tn > k.t_max;
            let (lx, tx) = axis(
                tn,
                self.oex[i],
                self.dx[i],
                self.lox[i],
                self.invx[i],
                self.sx[i],
            );
            let (ly, ty) = axis(
                tn,
                self.oey[i],
                self.dy[i],
                self.loy[i],
                self.invy[i],
                self.sy[i],
            );
            let go = a && !out;
            let cn = self.lookup(k, i, lx, ly, go);
            let hit = go && cn == 0;
            let done = out || hit;
            // Idle lanes keep their state (it may hold a pending result).
            if a {
                self.t[i] = tn;
                self.lx[i] = lx;
                self.ly[i] = ly;
                self.tx[i] = tx;
                self.ty[i] = ty;
                self.c[i] = cn;
            }
            self.active[i] = a && !done;
            self.pend[i] |= done;
            self.hit[i] |= hit;
        }
    }

    /// Reports the pending results.
    fn flush<K: Sink>(&mut self, k: &Consts, sink: &mut K) {
        for i in 0..LANES {
            if !self.pend[i] {
                continue;
            }
            let t = self.t[i];
            let (d, cell) = if self.hit[i] {
                let cx = self.lx[i] - self.sx[i].max(0.0);
                let cy = self.ly[i] - self.sy[i].max(0.0);
                let d = if t > 0.0 { t * k.res } else { 0.0 };
                (d, Some((cx as i64, cy as i64)))
            } else {
                (k.max_range, None)
            };
            sink.put_one(self.id[i], d, if K::CELLS { cell } else { None });
            self.pend[i] = false;
            self.hit[i] = false;
        }
    }

    /// Fills the idle lanes with rays `*next..`; rays the scalar path must answer are
    /// answered at once and take no lane.
    fn refill<S: Source, K: Sink, const SUB: usize>(
        &mut self,
        rc: &RayCaster,
        k: &Consts,
        src: &S,
        next: &mut usize,
        sink: &mut K,
    ) {
        self.flush(k, sink);
        let n = src.len();
        let fixed = src.fixed_units();
        for i in 0..LANES {
            if self.active[i] {
                continue;
            }
            while *next < n {
                let id = *next;
                *next += 1;
                let (dx, dy) = src.dir(id);
                let (u, v) = match fixed {
                    Some(units) => units,
                    None => {
                        let (x, y) = src.start(id);
                        rc.cell_units(x, y)
                    }
                };
                let (cx, cy) = (u.floor(), v.floor());
                let inside =
                    is_unit(dx, dy) && cx >= 0.0 && cx < k.width && cy >= 0.0 && cy < k.height;
                if !inside {
                    let (x, y) = src.start(id);
                    let (d, cell) = rc.cast_dir_cell(x, y, dx, dy);
                    sink.put_one(id, d, cell);
                    continue;
                }
                if self.start::<SUB>(k, i, id, u, v, dx, dy, cx, cy) {
                    self.active[i] = true;
                    break;
                }
                sink.put_one(id, 0.0, Some((cx as i64, cy as i64)));
            }
            if *next >= n {
                break;
            }
        }
    }

    /// Sets lane `i` up for ray `id` from `(u, v)` (cell units, cell `(cx, cy)` in the grid)
    /// along the unit `(dx, dy)`, as `simd::refill` does; false if the start cell blocks.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn start<const SUB: usize>(
        &mut self,
        k: &Consts,
        i: usize,
        id: usize,
        u: f64,
        v: f64,
        dx: f64,
        dy: f64,
        cx: f64,
        cy: f64,
    ) -> bool {
        let (posx, negx, posy, negy) = (dx > 0.0, dx < 0.0, dy > 0.0, dy < 0.0);
        let sx: f64 = if posx {
            1.0
        } else if negx {
            -1.0
        } else {
            0.0
        };
        let sy: f64 = if posy {
            1.0
        } else if negy {
            -1.0
        } else {
            0.0
        };
        let (invx, lox) = if sx != 0.0 {
            (1.0 / dx, u)
        } else {
            (f64::INFINITY, f64::NEG_INFINITY)
        };
        let (invy, loy) = if sy != 0.0 {
            (1.0 / dy, v)
        } else {
            (f64::INFINITY, f64::NEG_INFINITY)
        };
        let (ofx, ofy) = (sx.max(0.0), sy.max(0.0));
        let swap = dy.abs() > dx.abs();
        let (pw, np) = (k.pw, k.np);
        let mut base = pw + 1.0;
        if posx {
            base -= 1.0;
        }
        if posy {
            base -= pw;
        }
        let nibble = match SUB {
            2 => {
                if negx {
                    base += np * 4.0;
                }
                if negy {
                    base += np + np;
                }
                if swap {
                    base += np;
                }
                let slope = if swap {
                    dx.abs() * invy
                } else {
                    dy.abs() * invx
                }
                .abs();
                slope * 2.0 >= 1.0
            }
            1 => {
                if negx {
                    base += np + np;
                }
                if negy {
                    base += np;
                }
                swap
            }
            _ => false,
        };
        self.id[i] = id;
        self.dx[i] = dx;
        self.dy[i] = dy;
        self.sx[i] = sx;
        self.sy[i] = sy;
        self.invx[i] = invx;
        self.invy[i] = invy;
        self.lox[i] = lox;
        self.loy[i] = loy;
        self.oex[i] = (u + ofx) - sx * BIAS;
        self.oey[i] = (v + ofy) - sy * BIAS;
        self.base[i] = base;
        self.sh[i] = if nibble { 4 } else { 0 };
        let (lx, ly) = (cx + ofx, cy + ofy);
        self.t[i] = 0.0;
        self.lx[i] = lx;
        self.ly[i] = ly;
        self.tx[i] = (lx - lox) * invx;
        self.ty[i] = (ly - loy) * invy;
        let c = self.lookup(k, i, lx, ly, true);
        self.c[i] = c;
        c != 0
    }
}

/// Casts every ray of `src` into `sink` (ids below `src.len()`); `rc.vplanes` must be the
/// kernel table.
pub(crate) fn run<S: Source, K: Sink>(rc: &RayCaster, src: &S, sink: &mut K) {
    match rc.vsub {
        2 => run_with::<S, K, 2>(rc, src, sink),
        1 => run_with::<S, K, 1>(rc, src, sink),
        _ => run_with::<S, K, 0>(rc, src, sink),
    }
}

fn run_with<S: Source, K: Sink, const SUB: usize>(rc: &RayCaster, src: &S, sink: &mut K) {
    let table = lut();
    let k = Consts {
        table: &rc.vplanes,
        lut: table.map(|v| v as u32),
        res: rc.resolution,
        max_range: rc.max_range,
        t_max: t_max(rc.resolution, rc.max_range),
        one_margin: 1.0 + super::fast::MARGIN,
        pw: rc.pw as f64,
        np: rc.np as f64,
        width: rc.width as f64,
        height: rc.height as f64,
    };
    let n = src.len();
    let mut next = 0usize;
    let mut lanes = Lanes::new();
    let mut until_refill = 0u32;
    loop {
        if next < n {
            if until_refill == 0 {
                until_refill = REFILL;
                lanes.refill::<S, K, SUB>(rc, &k, src, &mut next, sink);
            }
        } else if !lanes.active.iter().any(|&a| a) {
            lanes.flush(&k, sink);
            return;
        }
        until_refill = until_refill.saturating_sub(1);
        lanes.advance(&k);
    }
}

//! Laser fans: beam directions by rotation, and fan casts on the fast caster.
//!
//! # Beam directions
//!
//! Beam `i` of a fan `(theta0, angle_increment)` has the unit direction
//! `R(theta0 + (B b) inc) (cos(j inc), sin(j inc))` with `b = i / B`, `j = i % B`,
//! `B` = [`FAN_BLOCK`] = 32: one `sin_cos` per block of 32 beams plus 32 for the offsets, one
//! complex multiplication per beam, instead of one `sin_cos` per beam. Both factors are
//! correctly rounded to within an ulp, so the product is within a few ulp (~1e-15) of
//! `(cos, sin)(theta0 + i inc)`: the same beam up to ~1 ulp of direction, and always inside
//! the casters' unit-length tolerance. The direction of a beam depends only on
//! `(theta0, inc, i)`, never on how a fan is split, so [`fan_directions`] gives exactly the
//! vectors [`RayCaster::cast_fan`] casts, and the per-beam reference is
//! [`cast_dda_dir`](super::cast_dda_dir) on those vectors.
//!
//! A fan's beams share their start: its cell units are computed once per fan.

use super::RayCaster;

/// Beams per rotation block of a fan (see the module docs).
pub const FAN_BLOCK: usize = 32;

/// `(cos, sin)` of `j * inc` for `j < FAN_BLOCK`.
#[inline]
fn offsets(inc: f64) -> [[f64; 2]; FAN_BLOCK] {
    let mut o = [[0.0; 2]; FAN_BLOCK];
    for (j, oj) in o.iter_mut().enumerate() {
        let (s, c) = (j as f64 * inc).sin_cos();
        *oj = [c, s];
    }
    o
}

/// Directions of block `b`'s beams into `out` (at most [`FAN_BLOCK`] entries).
#[inline]
fn block_directions(
    theta0: f64,
    inc: f64,
    offs: &[[f64; 2]; FAN_BLOCK],
    b: usize,
    out: &mut [[f64; 2]],
) {
    let (sb, cb) = (theta0 + (b * FAN_BLOCK) as f64 * inc).sin_cos();
    for (d, &[cj, sj]) in out.iter_mut().zip(offs) {
        *d = [cb * cj - sb * sj, sb * cj + cb * sj];
    }
}

/// Unit directions `[dx, dy]` of the beams `theta0 + i * angle_increment` (rad),
/// `i < out.len()`, as the fan casts use them (see the module docs). Non-finite angles give
/// NaN vectors, which every caster answers with 0.
pub fn fan_directions(theta0: f64, angle_increment: f64, out: &mut [[f64; 2]]) {
    let offs = offsets(angle_increment);
    for (b, chunk) in out.chunks_mut(FAN_BLOCK).enumerate() {
        block_directions(theta0, angle_increment, &offs, b, chunk);
    }
}

impl RayCaster {
    /// Casts `out.len()` beams from (x, y) at headings `theta0 + i * angle_increment` (rad),
    /// writing distances (m) into `out` (a laser scan). Beam directions are those of
    /// [`fan_directions`] (within ~1 ulp of `sin_cos` of the heading).
    pub fn cast_fan(&self, x: f64, y: f64, theta0: f64, angle_increment: f64, out: &mut [f32]) {
        if self.vector_kernel() && x.is_finite() && y.is_finite() {
            let mut dirs = vec![[0.0; 2]; out.len()];
            fan_directions(theta0, angle_increment, &mut dirs);
            if self.fan_vector(x, y, &dirs, out) {
                return;
            }
        }
        self.fan(x, y, theta0, angle_increment, out.len(), |i, d| {
            out[i] = d as f32
        });
    }

    /// [`RayCaster::cast_fan`] with f64 output.
    pub fn cast_fan_f64(&self, x: f64, y: f64, theta0: f64, angle_increment: f64, out: &mut [f64]) {
        if self.vector_kernel() && x.is_finite() && y.is_finite() {
            let mut dirs = vec![[0.0; 2]; out.len()];
            fan_directions(theta0, angle_increment, &mut dirs);
            if self.fan_vector(x, y, &dirs, out) {
                return;
            }
        }
        self.fan(x, y, theta0, angle_increment, out.len(), |i, d| out[i] = d);
    }

    /// Casts from (x, y) along each unit direction of `dirs` (e.g. from [`fan_directions`]),
    /// writing distances (m) into `out`; each equals [`RayCaster::cast_dir`] on its vector.
    /// Casts `min(dirs.len(), out.len())` beams.
    pub fn cast_fan_dirs(&self, x: f64, y: f64, dirs: &[[f64; 2]], out: &mut [f32]) {
        if !(x.is_finite() && y.is_finite()) {
            out.iter_mut().for_each(|o| *o = 0.0);
            return;
        }
        if self.fan_vector(x, y, dirs, out) {
            return;
        }
        let (u, v) = self.cell_units(x, y);
        for (o, &[dx, dy]) in out.iter_mut().zip(dirs) {
            *o = self.trace_from(u, v, dx, dy).0 as f32;
        }
    }

    fn fan(
        &self,
        x: f64,
        y: f64,
        theta0: f64,
        inc: f64,
        n: usize,
        mut put: impl FnMut(usize, f64),
    ) {
        if !(x.is_finite() && y.is_finite()) {
            (0..n).for_each(|i| put(i, 0.0));
            return;
        }
        let (u, v) = self.cell_units(x, y);
        let offs = offsets(inc);
        let mut dirs = [[0.0; 2]; FAN_BLOCK];
        for b in 0..n.div_ceil(FAN_BLOCK) {
            let len = FAN_BLOCK.min(n - b * FAN_BLOCK);
            block_directions(theta0, inc, &offs, b, &mut dirs[..len]);
            for (j, &[dx, dy]) in dirs[..len].iter().enumerate() {
                put(b * FAN_BLOCK + j, self.trace_from(u, v, dx, dy).0);
            }
        }
    }
}

//! Batch casting: many rays in one call, answered by the caster's [`Kernel`] (the fastest
//! the CPU runs, unless set otherwise). Every kernel gives every ray's
//! [`RayCaster::cast_dir_cell`] result, bit for bit.

use super::kernel::{Kernel, Sink, Source};
use super::{RayCastError, RayCaster};

/// Rays to cast in one batch, stored as four columns (start x, start y in metres, unit
/// direction dx, dy) so that the kernel loads them with vector loads.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RayBatch {
    x: Vec<f64>,
    y: Vec<f64>,
    dx: Vec<f64>,
    dy: Vec<f64>,
}

impl RayBatch {
    /// An empty batch.
    pub fn new() -> RayBatch {
        RayBatch::default()
    }

    /// An empty batch with room for `n` rays.
    pub fn with_capacity(n: usize) -> RayBatch {
        RayBatch {
            x: Vec::with_capacity(n),
            y: Vec::with_capacity(n),
            dx: Vec::with_capacity(n),
            dy: Vec::with_capacity(n),
        }
    }

    /// Adds a ray from (x, y) (m) along the unit direction (dx, dy). Any values are
    /// accepted; bad ones get the casters' answers for bad input (distance 0).
    pub fn push(&mut self, x: f64, y: f64, dx: f64, dy: f64) {
        self.x.push(x);
        self.y.push(y);
        self.dx.push(dx);
        self.dy.push(dy);
    }

    /// Adds a ray from (x, y) at heading `theta` (rad): direction `theta.sin_cos()`, as
    /// [`RayCaster::cast`] uses it.
    pub fn push_angle(&mut self, x: f64, y: f64, theta: f64) {
        let (s, c) = theta.sin_cos();
        self.push(x, y, c, s);
    }

    /// Adds a ray from (x, y) at heading `theta` (rad), its direction by
    /// [`trig::sin_cos`](super::trig::sin_cos): the direction [`RayBatch::extend_headings`]
    /// gives, within 1 ulp of libm's (which [`RayBatch::push_angle`] uses).
    pub fn push_heading(&mut self, x: f64, y: f64, theta: f64) {
        let (s, c) = super::trig::sin_cos(theta);
        self.push(x, y, c, s);
    }

    /// Adds the rays from (`x[i]`, `y[i]`) at headings `theta[i]` (rad), their directions by
    /// [`trig::directions`](super::trig::directions) (eight at a time on AVX-512, bit for bit
    /// [`RayBatch::push_heading`]). Columns of different lengths are an error and add nothing.
    pub fn extend_headings(
        &mut self,
        x: &[f64],
        y: &[f64],
        theta: &[f64],
    ) -> Result<(), RayCastError> {
        Columns::headings(x, y, theta)?;
        let start = self.len();
        self.x.extend_from_slice(x);
        self.y.extend_from_slice(y);
        self.dx.resize(start + theta.len(), 0.0);
        self.dy.resize(start + theta.len(), 0.0);
        super::trig::directions(theta, &mut self.dx[start..], &mut self.dy[start..]);
        Ok(())
    }

    /// Number of rays.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether the batch has no ray.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Removes every ray (keeps the memory).
    pub fn clear(&mut self) {
        self.x.clear();
        self.y.clear();
        self.dx.clear();
        self.dy.clear();
    }

    /// Ray `i` as (x, y, dx, dy).
    pub fn get(&self, i: usize) -> Option<(f64, f64, f64, f64)> {
        Some((*self.x.get(i)?, self.y[i], self.dx[i], self.dy[i]))
    }
}

/// Rays as columns of starts and either unit directions or headings.
pub(super) struct Columns<'a> {
    x: &'a [f64],
    y: &'a [f64],
    dirs: Dirs<'a>,
}

enum Dirs<'a> {
    /// dx, dy.
    Vectors(&'a [f64], &'a [f64]),
    /// theta, directions by `trig::sin_cos`.
    Headings(&'a [f64]),
}

impl<'a> Columns<'a> {
    fn of(rays: &'a RayBatch) -> Columns<'a> {
        Columns {
            x: &rays.x,
            y: &rays.y,
            dirs: Dirs::Vectors(&rays.dx, &rays.dy),
        }
    }

    fn headings(x: &'a [f64], y: &'a [f64], theta: &'a [f64]) -> Result<Columns<'a>, RayCastError> {
        if x.len() != y.len() || x.len() != theta.len() {
            return Err(RayCastError::Lengths {
                x: x.len(),
                y: y.len(),
                theta: theta.len(),
            });
        }
        Ok(Columns {
            x,
            y,
            dirs: Dirs::Headings(theta),
        })
    }

    fn len(&self) -> usize {
        self.x.len()
    }

    /// Ray `i` as (x, y, dx, dy).
    fn ray(&self, i: usize) -> (f64, f64, f64, f64) {
        let (dx, dy) = self.dir(i);
        (self.x[i], self.y[i], dx, dy)
    }

    #[inline]
    fn dir(&self, i: usize) -> (f64, f64) {
        match self.dirs {
            Dirs::Vectors(dx, dy) => (dx[i], dy[i]),
            Dirs::Headings(theta) => {
                let (s, c) = super::trig::sin_cos(theta[i]);
                (c, s)
            }
        }
    }
}

impl RayCaster {
    /// The kernel batch and fan casts run on.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Runs batch and fan casts on `kernel` (results are identical on every kernel); an error
    /// if this CPU does not run it ([`Kernel::supported`]).
    pub fn set_kernel(&mut self, kernel: Kernel) -> Result<(), RayCastError> {
        if !kernel.supported() {
            return Err(RayCastError::Config {
                parameter: "kernel",
                reason: format!("this CPU does not run the {kernel} kernel"),
            });
        }
        self.kernel = kernel;
        Ok(())
    }

    /// Whether batch casts run on a lane kernel (any [`Kernel`] but [`Kernel::PerRay`]).
    pub fn vector_kernel(&self) -> bool {
        self.kernel.uses_table()
    }

    /// Switches batch and fan casts to the fastest kernel of this CPU (`on`, the default) or
    /// to per-ray casting. Results are identical either way.
    pub fn set_vector_kernel(&mut self, on: bool) {
        self.kernel = if on { Kernel::best() } else { Kernel::PerRay };
    }

    /// Runs the caster's lane kernel on `src` into `sink`; false (nothing cast) for
    /// [`Kernel::PerRay`].
    fn run_kernel<S: Source, K: Sink>(&self, src: &S, sink: &mut K) -> bool {
        debug_assert!(self.kernel.supported() && !self.vplanes.is_empty());
        match self.kernel {
            Kernel::PerRay => return false,
            Kernel::Lanes => super::lanes::run(self, src, sink),
            // SAFETY: `set_kernel` admits supported kernels only (and `build` starts on the
            // best supported one); `vplanes` is the kernel table; the sinks take every id
            // below `src.len()`.
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => unsafe { super::avx2::run(self, src, sink) },
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => unsafe { super::simd::run(self, src, sink) },
            #[cfg(not(target_arch = "x86_64"))]
            Kernel::Avx2 | Kernel::Avx512 => unreachable!("not supported on this CPU"),
        }
        true
    }

    /// Casts every ray of `rays` (up to `out.len()`), writing distances (m) into `out`:
    /// `out[i]` is [`RayCaster::cast_dir`] of ray `i`, bit for bit.
    pub fn cast_batch(&self, rays: &RayBatch, out: &mut [f64]) {
        self.cast_columns(&Columns::of(rays), out);
    }

    /// [`RayCaster::cast_batch`], also writing each ray's blocking cell (as
    /// [`RayCaster::cast_dir_cell`]) into `cells`; casts up to `min(out.len(), cells.len())`
    /// rays.
    pub fn cast_batch_cells(
        &self,
        rays: &RayBatch,
        out: &mut [f64],
        cells: &mut [Option<(i64, i64)>],
    ) {
        self.cast_columns_cells(&Columns::of(rays), out, cells);
    }

    /// Casts the rays from (`x[i]`, `y[i]`) at headings `theta[i]` (rad), up to `out.len()`,
    /// writing distances (m) into `out`: `out[i]` is [`RayCaster::cast_dir`] along
    /// [`trig::sin_cos`](super::trig::sin_cos)`(theta[i])`, bit for bit (so the same as
    /// [`RayBatch::extend_headings`] then [`RayCaster::cast_batch`]). The directions are
    /// computed as rays enter the kernel (eight a vector on AVX-512) and no batch is stored.
    /// Columns of different lengths are an error and cast nothing.
    pub fn cast_headings(
        &self,
        x: &[f64],
        y: &[f64],
        theta: &[f64],
        out: &mut [f64],
    ) -> Result<(), RayCastError> {
        self.cast_columns(&Columns::headings(x, y, theta)?, out);
        Ok(())
    }

    /// [`RayCaster::cast_headings`], also writing each ray's blocking cell into `cells`;
    /// casts up to `min(out.len(), cells.len())` rays.
    pub fn cast_headings_cells(
        &self,
        x: &[f64],
        y: &[f64],
        theta: &[f64],
        out: &mut [f64],
        cells: &mut [Option<(i64, i64)>],
    ) -> Result<(), RayCastError> {
        self.cast_columns_cells(&Columns::headings(x, y, theta)?, out, cells);
        Ok(())
    }

    fn cast_columns(&self, rays: &Columns, out: &mut [f64]) {
        let n = rays.len().min(out.len());
        let src = sources::ColumnSource { rays, n };
        if self.run_kernel(&src, &mut sources::OutSink { out: &mut out[..n] }) {
            return;
        }
        for (i, o) in out[..n].iter_mut().enumerate() {
            let (x, y, dx, dy) = rays.ray(i);
            *o = self.cast_dir(x, y, dx, dy);
        }
    }

    fn cast_columns_cells(
        &self,
        rays: &Columns,
        out: &mut [f64],
        cells: &mut [Option<(i64, i64)>],
    ) {
        let n = rays.len().min(out.len()).min(cells.len());
        if self.kernel.uses_table() {
            let src = sources::ColumnSource { rays, n };
            let mut cx = vec![0i64; n];
            let mut cy = vec![0i64; n];
            let mut hit = vec![0i32; n];
            let mut sink = sources::CellSink {
                out: &mut out[..n],
                cx: &mut cx,
                cy: &mut cy,
                hit: &mut hit,
            };
            if self.run_kernel(&src, &mut sink) {
                for (i, c) in cells[..n].iter_mut().enumerate() {
                    *c = (hit[i] != 0).then_some((cx[i], cy[i]));
                }
                return;
            }
        }
        for i in 0..n {
            let (x, y, dx, dy) = rays.ray(i);
            let (d, c) = self.cast_dir_cell(x, y, dx, dy);
            out[i] = d;
            cells[i] = c;
        }
    }

    /// Fan casts from one finite start along `dirs` into `out` (the kernel's entry for the
    /// `cast_fan*` calls); casts `min(dirs.len(), out.len())`. Returns false on
    /// [`Kernel::PerRay`] (the caller then casts per ray).
    pub(crate) fn fan_vector<T: FanOut>(
        &self,
        x: f64,
        y: f64,
        dirs: &[[f64; 2]],
        out: &mut [T],
    ) -> bool {
        if !self.kernel.uses_table() {
            return false;
        }
        let n = dirs.len().min(out.len());
        debug_assert!(
            x.is_finite() && y.is_finite(),
            "fans start at a finite point"
        );
        let src = sources::FanSource {
            x,
            y,
            units: self.cell_units(x, y),
            dirs: &dirs[..n],
        };
        self.run_kernel(&src, &mut sources::OutSink { out: &mut out[..n] })
    }
}

/// Distances a fan cast writes: f32 (laser scans) or f64.
pub(crate) trait FanOut: Copy {
    /// The distance as this type.
    fn of(d: f64) -> Self;
    /// Writes the finished AVX-512 lanes of `f` into `out`.
    ///
    /// # Safety
    /// Needs AVX-512F; the ids of `f.k` are below `out.len()`.
    #[cfg(target_arch = "x86_64")]
    unsafe fn scatter(out: &mut [Self], f: &super::simd::Finished);
}

impl FanOut for f32 {
    #[inline]
    fn of(d: f64) -> f32 {
        d as f32
    }
    #[cfg(target_arch = "x86_64")]
    #[inline]
    unsafe fn scatter(out: &mut [f32], f: &super::simd::Finished) {
        use std::arch::x86_64::*;
        // SAFETY (caller): the ids of k are below out.len().
        unsafe {
            _mm512_mask_i64scatter_ps::<4>(out.as_mut_ptr(), f.k, f.ids, _mm512_cvtpd_ps(f.dist))
        }
    }
}

impl FanOut for f64 {
    #[inline]
    fn of(d: f64) -> f64 {
        d
    }
    #[cfg(target_arch = "x86_64")]
    #[inline]
    unsafe fn scatter(out: &mut [f64], f: &super::simd::Finished) {
        use std::arch::x86_64::*;
        // SAFETY (caller): the ids of k are below out.len().
        unsafe { _mm512_mask_i64scatter_pd::<8>(out.as_mut_ptr(), f.k, f.ids, f.dist) }
    }
}

/// Whether this machine runs the AVX-512 kernel.
pub fn vector_available() -> bool {
    Kernel::Avx512.supported()
}

mod sources {
    //! Sources and sinks of the lane kernels.

    use super::super::kernel::{Sink, Source};
    use super::{Columns, FanOut};
    #[cfg(target_arch = "x86_64")]
    use {super::super::simd::Finished, super::Dirs, std::arch::x86_64::*};

    pub(super) struct ColumnSource<'a, 'b> {
        pub rays: &'b Columns<'a>,
        pub n: usize,
    }

    impl Source for ColumnSource<'_, '_> {
        #[inline]
        fn len(&self) -> usize {
            self.n
        }
        #[inline]
        fn start(&self, i: usize) -> (f64, f64) {
            (self.rays.x[i], self.rays.y[i])
        }
        #[inline]
        fn dir(&self, i: usize) -> (f64, f64) {
            self.rays.dir(i)
        }
        #[inline]
        fn fixed_units(&self) -> Option<(f64, f64)> {
            None
        }
        #[cfg(target_arch = "x86_64")]
        #[inline]
        unsafe fn load(&self, next: usize, _ids: __m512i, k: __mmask8) -> [__m512d; 4] {
            // SAFETY (caller): popcount(k) rays remain after `next`, and expanded loads read
            // exactly popcount(k) elements.
            unsafe {
                let x = _mm512_maskz_expandloadu_pd(k, self.rays.x.as_ptr().add(next));
                let y = _mm512_maskz_expandloadu_pd(k, self.rays.y.as_ptr().add(next));
                match self.rays.dirs {
                    Dirs::Vectors(dx, dy) => [
                        x,
                        y,
                        _mm512_maskz_expandloadu_pd(k, dx.as_ptr().add(next)),
                        _mm512_maskz_expandloadu_pd(k, dy.as_ptr().add(next)),
                    ],
                    Dirs::Headings(theta) => {
                        let t = _mm512_maskz_expandloadu_pd(k, theta.as_ptr().add(next));
                        let (s, c) = super::super::trig::sin_cos_x8(t);
                        [x, y, c, s]
                    }
                }
            }
        }
    }

    /// Beams from one finite start.
    pub(crate) struct FanSource<'a> {
        pub x: f64,
        pub y: f64,
        /// The start in cell units (`RayCaster::cell_units`).
        pub units: (f64, f64),
        pub dirs: &'a [[f64; 2]],
    }

    impl Source for FanSource<'_> {
        #[inline]
        fn len(&self) -> usize {
            self.dirs.len()
        }
        #[inline]
        fn start(&self, _i: usize) -> (f64, f64) {
            (self.x, self.y)
        }
        #[inline]
        fn dir(&self, i: usize) -> (f64, f64) {
            (self.dirs[i][0], self.dirs[i][1])
        }
        #[inline]
        fn fixed_units(&self) -> Option<(f64, f64)> {
            Some(self.units)
        }
        #[cfg(target_arch = "x86_64")]
        #[inline]
        unsafe fn load(&self, _next: usize, ids: __m512i, k: __mmask8) -> [__m512d; 4] {
            // SAFETY (caller): the ids of k are below dirs.len().
            unsafe {
                let p: *const f64 = self.dirs.as_ptr().cast();
                let i2 = _mm512_add_epi64(ids, ids);
                let z = _mm512_setzero_pd();
                [
                    _mm512_set1_pd(self.x),
                    _mm512_set1_pd(self.y),
                    _mm512_mask_i64gather_pd::<8>(z, k, i2, p),
                    _mm512_mask_i64gather_pd::<8>(
                        z,
                        k,
                        _mm512_add_epi64(i2, _mm512_set1_epi64(1)),
                        p,
                    ),
                ]
            }
        }
    }

    /// Distances only, as f64 or f32.
    pub(crate) struct OutSink<'a, T> {
        pub out: &'a mut [T],
    }

    impl<T: FanOut> Sink for OutSink<'_, T> {
        const CELLS: bool = false;
        #[inline]
        fn put_one(&mut self, id: usize, dist: f64, _cell: Option<(i64, i64)>) {
            self.out[id] = T::of(dist);
        }
        #[cfg(target_arch = "x86_64")]
        #[inline]
        unsafe fn put(&mut self, f: &Finished) {
            // SAFETY (caller): AVX-512F; ids of k are below out.len().
            unsafe { T::scatter(self.out, f) }
        }
    }

    pub(super) struct CellSink<'a> {
        pub out: &'a mut [f64],
        pub cx: &'a mut [i64],
        pub cy: &'a mut [i64],
        /// 1 where the ray entered a blocking cell.
        pub hit: &'a mut [i32],
    }

    impl Sink for CellSink<'_> {
        const CELLS: bool = true;
        #[inline]
        fn put_one(&mut self, id: usize, dist: f64, cell: Option<(i64, i64)>) {
            self.out[id] = dist;
            let (x, y) = cell.unwrap_or((0, 0));
            self.cx[id] = x;
            self.cy[id] = y;
            self.hit[id] = cell.is_some() as i32;
        }
        #[cfg(target_arch = "x86_64")]
        #[inline]
        unsafe fn put(&mut self, f: &Finished) {
            // SAFETY (caller): ids of k are below the slices' lengths.
            unsafe {
                let flag = _mm256_maskz_mov_epi32(f.hit, _mm256_set1_epi32(1));
                _mm512_mask_i64scatter_pd::<8>(self.out.as_mut_ptr(), f.k, f.ids, f.dist);
                _mm512_mask_i64scatter_epi64::<8>(
                    self.cx.as_mut_ptr(),
                    f.k,
                    f.ids,
                    _mm512_cvtpd_epi64(f.cx),
                );
                _mm512_mask_i64scatter_epi64::<8>(
                    self.cy.as_mut_ptr(),
                    f.k,
                    f.ids,
                    _mm512_cvtpd_epi64(f.cy),
                );
                _mm512_mask_i64scatter_epi32::<4>(self.hit.as_mut_ptr(), f.k, f.ids, flag);
            }
        }
    }
}

//! The batch kernels, and what they read rays from and write results to.
//!
//! Batch and fan casts ([`RayCaster::cast_batch`](super::RayCaster::cast_batch),
//! [`RayCaster::cast_fan`](super::RayCaster::cast_fan), ...) run on one of these kernels. All
//! of them give every ray the per-ray caster's answer, bit for bit, so which one runs changes
//! the speed only. A caster starts on [`Kernel::best`] for the CPU it runs on; tests and
//! benchmarks pick each [`Kernel::supported`] one with
//! [`RayCaster::set_kernel`](super::RayCaster::set_kernel).
//!
//! The three lane kernels share one traversal (jumps by the kernel's own 4-bit table, the
//! reference's steps elsewhere, described in the `simd` module) and keep many rays in flight
//! so that the core overlaps their serial chains:
//! - [`Kernel::Avx512`]: eight rays a vector (x86-64 with AVX-512F/DQ/VL);
//! - [`Kernel::Avx2`]: four rays a vector (x86-64 with AVX2 and FMA: most laptops and cloud
//!   CPUs since 2013-2015);
//! - [`Kernel::Lanes`]: sixteen rays in flight in plain Rust, for every CPU.
//!
//! [`Kernel::PerRay`] casts one ray after the other with the per-ray caster (its own 8-sector
//! byte tables). It is the default where neither vector kernel runs: on the 2-core AMD EPYC
//! (Zen 3) development VM the portable lanes cast 3.8-4.4e6 random rays/s against the per-ray
//! caster's 4.8-6.4e6 (baseline x86-64 has no `floor` instruction; with SSE4.1 the lanes
//! reach 4.5-5.2e6, still behind). Nothing here measured it on an ARM core, so it is not the
//! default there either; `Kernel::Lanes` stays for such measurements, exact like the others.

use super::RayCastError;

/// A batch kernel (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Kernel {
    /// One ray after the other ([`RayCaster::cast_dir`](super::RayCaster::cast_dir)).
    PerRay,
    /// Portable lanes: many rays in flight in plain Rust (every CPU).
    Lanes,
    /// Four rays a vector on AVX2 + FMA (x86-64).
    Avx2,
    /// Eight rays a vector on AVX-512F/DQ/VL (x86-64).
    Avx512,
}

impl Kernel {
    /// Every kernel.
    pub const ALL: [Kernel; 4] = [Kernel::PerRay, Kernel::Lanes, Kernel::Avx2, Kernel::Avx512];

    /// A short name for logs and bench tables: `per-ray`, `lanes`, `avx2`, `avx512`.
    pub fn name(self) -> &'static str {
        match self {
            Kernel::PerRay => "per-ray",
            Kernel::Lanes => "lanes",
            Kernel::Avx2 => "avx2",
            Kernel::Avx512 => "avx512",
        }
    }

    /// The kernel called `name` (as [`Kernel::name`] gives it).
    pub fn from_name(name: &str) -> Result<Kernel, RayCastError> {
        Kernel::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| RayCastError::Config {
                parameter: "kernel",
                reason: format!("unknown kernel '{name}' (per-ray, lanes, avx2, avx512)"),
            })
    }

    /// Whether this CPU runs the kernel (checked at run time; std caches the check).
    pub fn supported(self) -> bool {
        match self {
            Kernel::PerRay | Kernel::Lanes => true,
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => super::avx2::available(),
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => super::simd::available(),
            #[cfg(not(target_arch = "x86_64"))]
            Kernel::Avx2 | Kernel::Avx512 => false,
        }
    }

    /// The kernels this CPU runs (in [`Kernel::ALL`]'s order).
    pub fn available() -> Vec<Kernel> {
        Kernel::ALL.into_iter().filter(|k| k.supported()).collect()
    }

    /// The fastest kernel this CPU runs (what a new caster uses): AVX-512, else AVX2, else
    /// per ray (see the module docs for why not the portable lanes).
    pub fn best() -> Kernel {
        [Kernel::Avx512, Kernel::Avx2]
            .into_iter()
            .find(|k| k.supported())
            .unwrap_or(Kernel::PerRay)
    }

    /// Whether the kernel reads the kernel table (`RayCaster::vplanes`).
    pub(crate) fn uses_table(self) -> bool {
        self != Kernel::PerRay
    }
}

impl std::fmt::Display for Kernel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// New rays for a lane kernel. The AVX-512 kernel also loads eight at a time (`load`); the
/// others read one ray at a time.
pub(crate) trait Source {
    /// Number of rays.
    fn len(&self) -> usize;
    /// Start of ray `i` in metres.
    fn start(&self, i: usize) -> (f64, f64);
    /// Direction of ray `i`.
    fn dir(&self, i: usize) -> (f64, f64);
    /// The start in cell units when every ray has the same, finite one (a fan).
    fn fixed_units(&self) -> Option<(f64, f64)>;
    /// Rays `next, next + 1, ..` into the set lanes of `k`, in lane order, as start x, start y
    /// (metres), dx, dy; `popcount(k)` rays remain. Other lanes are unspecified.
    ///
    /// # Safety
    /// Needs AVX-512F/DQ/VL; `next + popcount(k) <= self.len()`.
    #[cfg(target_arch = "x86_64")]
    unsafe fn load(
        &self,
        next: usize,
        ids: std::arch::x86_64::__m512i,
        k: std::arch::x86_64::__mmask8,
    ) -> [std::arch::x86_64::__m512d; 4];
}

/// Where a lane kernel's results go.
pub(crate) trait Sink {
    /// Whether the sink keeps the blocking cells (kernels track them only then).
    const CELLS: bool;
    /// One result: ray `id` at `dist` (m), blocking cell `cell`.
    fn put_one(&mut self, id: usize, dist: f64, cell: Option<(i64, i64)>);
    /// Results of finished AVX-512 lanes (see `simd::Finished`).
    ///
    /// # Safety
    /// Needs AVX-512F/DQ; every id of `f.k` is below the sink's length.
    #[cfg(target_arch = "x86_64")]
    unsafe fn put(&mut self, f: &super::simd::Finished);
}

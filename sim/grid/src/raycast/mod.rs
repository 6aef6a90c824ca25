//! Exact 2D ray casting on a [`Grid`](crate::Grid): the reference Amanatides-Woo caster
//! ([`cast_dda`], [`cast_dda_dir`]) and the fast [`RayCaster`], which returns the same hit
//! cell and the same distance on the same direction vector. Conventions (cell units,
//! half-open cells, corners, direction vectors) are in the `dda` module's docs.

#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)] // SIMD intrinsics, each path behind a run-time CPU check
mod avx2;
#[allow(unsafe_code)] // dispatches to the SIMD kernels after the CPU check
mod batch;
pub mod bench;
mod dda;
mod edt;
mod fan;
mod fast;
#[allow(unsafe_code)] // the SIMD kernels' lane traits (unsafe loads and stores)
mod kernel;
mod lanes;
pub mod maps;
mod sector;
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)] // SIMD intrinsics, each path behind a run-time CPU check
mod simd;
mod table;
#[allow(unsafe_code)] // the vector sine/cosine, behind a run-time CPU check
pub mod trig;

#[cfg(test)]
mod brute;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_batch;
#[cfg(test)]
mod tests_dir;

pub use batch::{vector_available, RayBatch};
pub use dda::{cast_dda, cast_dda_cell, cast_dda_dir, cast_dda_dir_cell, UNIT_TOLERANCE};
pub use edt::squared_edt;
pub use fan::{fan_directions, FAN_BLOCK};
pub use fast::{RayCastError, RayCaster, RayCasterConfig};
pub use kernel::Kernel;

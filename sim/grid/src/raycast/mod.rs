//! Exact 2D ray casting on a [`Grid`](crate::Grid): the reference Amanatides-Woo caster
//! ([`cast_dda`]) and the fast [`RayCaster`], which returns the same hit cell and the same
//! distance. Conventions (cell units, half-open cells, corners) are in the `dda` module's docs.

pub mod bench;
mod dda;
mod fast;
pub mod maps;
mod sector;

#[cfg(test)]
mod brute;
#[cfg(test)]
mod tests;

pub use dda::{cast_dda, cast_dda_cell};
pub use fast::RayCaster;

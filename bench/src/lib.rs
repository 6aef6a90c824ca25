//! What the bench binaries share: their PNG figures ([`plot`]) and the intervals of
//! run-to-run figures ([`stats`]).

#![warn(missing_docs)]

pub mod plot;
#[cfg(test)]
mod plot_tests;
pub mod stats;

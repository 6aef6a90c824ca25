//! What the bench binaries share: their PNG figures ([`plot`]).

#![warn(missing_docs)]

pub mod plot;
#[cfg(test)]
mod plot_tests;

//! What the bench binaries share: their PNG figures ([`plot`]). (The intervals of run-to-run
//! figures are `multibot_core::stats`.)

#![warn(missing_docs)]

pub mod plot;
#[cfg(test)]
mod plot_tests;

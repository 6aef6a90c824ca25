//! Font-free PNG line plots for the bench: a re-export of the `multibot-plot` crate (which
//! this module used to be), so `multibot_control::plot::{line_plot, PlotStyle, Series}`
//! keeps working.

pub use multibot_plot::*;

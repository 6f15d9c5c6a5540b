//! Analysis of simulation output: sampling schedules and fits. Pure: takes numbers, returns
//! numbers; no I/O, no async, no SQL.
//!
//! To add a fit: a function in [`fit`] returning a [`fit::Fit`] (value, standard error, window,
//! goodness) or a [`fit::FitError`] saying why there is no number, plus a known-answer test.

pub mod clusters;
pub mod energy;
pub mod fit;
pub mod fractal;
pub mod frame;
pub mod observe;
pub mod schedule;

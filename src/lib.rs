//! `sweep`: ensemble campaigns of event-driven simulations of wet granular gases.
//!
//! - [`sim`]: the event-driven simulator (pure, deterministic, no I/O).
//! - [`analysis`]: fits and sampling schedules (pure).
//! - [`cli`]: the command line, the only place that touches files, the terminal and the clock.

pub mod analysis;
pub mod cli;
pub mod sim;

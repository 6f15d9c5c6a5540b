//! `sweep`: ensemble campaigns of event-driven simulations of wet granular gases.
//!
//! - [`sim`]: the event-driven simulator (pure, deterministic, no I/O).
//! - [`analysis`]: fits and sampling schedules (pure).
//! - [`campaign`]: sweep files, job ids and the runner of one job (pure).
//! - [`store`]: the SQLite result store (sqlx); knows the schema, not the physics.
//! - [`report`]: figures, CSVs and the HTML page of a campaign (reads store rows).
//! - [`cli`]: the command line, the only place that touches files, the terminal and the clock.

// `!(x > 0.0)` is how this code rejects NaN along with the out-of-range values: keep it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod analysis;
pub mod campaign;
pub mod cli;
pub mod report;
pub mod sim;
pub mod store;

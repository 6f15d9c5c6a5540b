//! `sweep`: ensemble campaigns of event-driven simulations of wet granular gases.
//!
//! - [`sim`]: the event-driven simulator (pure, deterministic, no I/O).
//! - [`analysis`]: fits and sampling schedules (pure).
//! - [`campaign`]: sweep files, job ids and the runner of one job (pure).
//! - [`store`]: the SQLite result store (sqlx); knows the schema, not the physics.
//! - [`report`]: figures, CSVs and the HTML page of a campaign (reads store rows, writes a folder).
//! - [`sched`]: batch schedulers (Slurm): scripts, submission, the queue.
//! - [`exec`]: the campaign engine: planning, the worker pool and its writer, refits, submission
//!   and merging; a campaign runs through it from a test or another binary as from the CLI.
//! - [`cli`]: the command line: parses arguments, calls one `exec` or `report` function, prints.

// `!(x > 0.0)` is how this code rejects NaN along with the out-of-range values: keep it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod analysis;
pub mod campaign;
pub mod cli;
pub mod exec;
pub mod report;
pub mod sched;
pub mod sim;
pub mod store;

//! `sweep`: ensemble campaigns of event-driven simulations of wet granular gases.
//!
//! The front door is [`Project`]: one result store, and everything a user does with it as
//! blocking calls (see [`project`] for an example). The stable API is the crate root, [`project`]
//! and the pure modules:
//!
//! - [`sim`]: the event-driven simulator (pure, deterministic, no I/O).
//! - [`analysis`]: observations, fits and sampling schedules (pure).
//! - [`campaign`]: sweep files, campaigns built in code, job ids, the runner of one job and the
//!   paper's checks of one run (pure).
//!
//! Internal, public for the test suite and the benchmarks, and free to change (ARCHITECTURE.md,
//! "The API boundary"):
//!
//! - `exec`: the campaign engine: planning, the worker pool and its writer, refits,
//!   submission and merging.
//! - `store`: the SQLite result store (sqlx); knows the schema, not the physics.
//! - `report`: figures, CSVs and the HTML page of a campaign (reads store rows, writes a folder).
//! - `sched`: batch schedulers (Slurm): scripts, submission, the queue.
//!
//! The `sweep` binary is a client of [`Project`] like any other program.

// `!(x > 0.0)` is how this code rejects NaN along with the out-of-range values: keep it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod analysis;
pub mod campaign;
#[doc(hidden)]
pub mod exec;
#[doc(hidden)]
pub mod export;
pub mod project;
#[doc(hidden)]
pub mod report;
#[doc(hidden)]
pub mod sched;
pub mod sim;
#[doc(hidden)]
pub mod store;

pub use campaign::{Campaign, JobSpec, RunConfig};
pub use project::{Error, Project, RunOptions, StopToken, load_sweep_file};
pub use sim::{Boundary, Film, Params};

//! Campaigns: sweep files expanded into jobs, job ids, and the runner of one job. Pure like
//! [`crate::sim`] and [`crate::analysis`]: no SQL, no files, no clock, no async.

pub mod build;
pub mod check;
pub mod cost;
pub mod job;
pub mod runner;
pub mod spec;

pub use build::{BuildError, Campaign};
pub use cost::CostModel;
pub use job::{JobSpec, RunConfig};
pub use spec::{SpecError, format_percent, parse, parse_fraction};

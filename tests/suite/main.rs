//! The integration suite: one test crate (one link), a module per area.

mod campaign;
mod cli;
mod doctor;
mod engine;
mod examples;
mod export;
mod faults;
mod fuzz;
mod grow;
mod invariants;
mod layering;
mod parallel;
mod physics;
mod report;
mod scripts;
mod slurm;
mod store;
mod two_body;
mod util;

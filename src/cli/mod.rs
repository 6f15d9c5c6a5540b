//! The command line: parses arguments, sets up tracing, dispatches, prints errors. One file per
//! subcommand, each with its own argument struct. To add a command: a module here with an
//! `Args` struct and a `run(args) -> anyhow::Result<()>`, and a variant in [`Command`].
//!
//! This is the binary's own code, not the library's: it reaches the library only through its
//! public API (`sweep::Project` and the types it hands out), as any other program would.

mod check;
mod doctor;
mod export;
mod gc;
mod merge;
mod plan;
mod query;
mod refit;
mod report;
mod run;
mod show;
mod sim;
mod snapshot;
mod status;
mod submit;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "sweep",
    version,
    about = "Ensemble campaigns of event-driven simulations of wet granular gases"
)]
pub struct Cli {
    /// More log output on stderr (-v info, -vv debug); RUST_LOG overrides.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    /// The result database (SQLite).
    #[arg(long, env = "SWEEP_DB", default_value = "sweep.sqlite", global = true)]
    db: std::path::PathBuf,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run one simulation without the store (for users and benchmarks).
    Sim(sim::Args),
    /// Observe one simulation at every sample, fit t0, gamma, D_f, xi, t_c, and compare with the
    /// paper (long: the physics check of the analysis).
    Check(check::Args),
    /// Expand a sweep file into jobs in the database (only new jobs are added).
    Plan(plan::Args),
    /// Run the pending jobs (of a sweep file, after planning it) on all cores; resumable.
    Run(run::Args),
    /// Jobs by state over the grid, CPU time spent and left, per campaign.
    Status(status::Args),
    /// Read-only SQL on the database, as a table, CSV or JSON.
    Query(query::Args),
    /// The paper's figures, their CSVs and an HTML page for a campaign.
    Report(report::Args),
    /// A campaign's tidy tables (jobs with their fits, per-point means, samples, distributions)
    /// as Parquet or CSV files, for pandas, polars, xarray or R.
    Export(export::Args),
    /// Fit the stored runs of a campaign's finished jobs again with this build's fits.
    Refit(refit::Args),
    /// A stored frame of a job's gas as extended XYZ (for OVITO, ASE, ParaView).
    Snapshot(snapshot::Args),
    /// Check the database: SQLite's integrity, every checksum, done jobs complete, no dead
    /// claims; `--repair` requeues what is damaged.
    Doctor(doctor::Args),
    /// Submit a campaign's unfinished jobs as a Slurm job array (one SQLite shard per task).
    Submit(submit::Args),
    /// Fold the shards of Slurm array tasks into this database (idempotent).
    Merge(merge::Args),
    /// Drop stored data that only some uses need: `--end-states` (what extending a finished
    /// job to a later end continues from).
    Gc(gc::Args),
}

fn init_tracing(verbose: u8) {
    let default = match verbose {
        0 => "warn",
        1 => "info",
        _ => "debug",
    };
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        // Colour only on a terminal: a log redirected to a file stays plain text.
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .try_init();
}

/// Entry point of the binary: exit code 0 on success, 1 on an error, 2 on a usage error.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    init_tracing(cli.verbose);
    let result = match cli.command {
        Command::Sim(args) => sim::run(args),
        Command::Check(args) => check::run(args),
        Command::Plan(args) => plan::run(args, &cli.db),
        Command::Run(args) => run::run(args, &cli.db),
        Command::Status(args) => status::run(args, &cli.db),
        Command::Query(args) => query::run(args, &cli.db),
        Command::Report(args) => report::run(args, &cli.db),
        Command::Export(args) => export::run(args, &cli.db),
        Command::Refit(args) => refit::run(args, &cli.db),
        Command::Snapshot(args) => snapshot::run(args, &cli.db),
        Command::Submit(args) => submit::run(args, &cli.db),
        Command::Merge(args) => merge::run(args, &cli.db),
        Command::Doctor(args) => doctor::run(args, &cli.db),
        Command::Gc(args) => gc::run(args, &cli.db),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // A closed pipe (`sweep sim ... | head`) is not an error.
            if e.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            }) {
                return ExitCode::SUCCESS;
            }
            eprintln!("error: {}", error_text(&e));
            ExitCode::from(1)
        }
    }
}

/// An error and its causes on one line, each cause once: a cause whose text its parent already
/// shows (as sqlx's database errors do) is not repeated.
fn error_text(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out += ": ";
        }
        out += &text;
    }
    out
}

/// The campaign named, or else the newest one, saying so when there were several (`doing` is
/// what the command does with it, as in "reporting campaign quick").
fn pick(project: &sweep::Project, named: Option<&str>, doing: &str) -> anyhow::Result<String> {
    let p = project.campaign_or_newest(named)?;
    if p.among > 1 {
        eprintln!(
            "{doing} campaign {} (the newest of {}; --campaign picks another)",
            p.name, p.among
        );
    }
    Ok(p.name)
}

#[cfg(test)]
mod tests {
    #[derive(Debug, thiserror::Error)]
    #[error("outer: {0}")]
    struct Outer(#[source] Inner);

    #[derive(Debug, thiserror::Error)]
    #[error("inner detail")]
    struct Inner;

    #[test]
    fn a_cause_already_shown_is_not_repeated() {
        let e = anyhow::Error::new(Outer(Inner));
        assert_eq!(format!("{e:#}"), "outer: inner detail: inner detail");
        assert_eq!(super::error_text(&e), "outer: inner detail");
        let e = anyhow::Error::new(Inner).context("reading x");
        assert_eq!(super::error_text(&e), "reading x: inner detail");
    }
}

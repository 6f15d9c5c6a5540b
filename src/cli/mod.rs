//! The command line: parses arguments, sets up tracing, dispatches, prints errors. One file per
//! subcommand, each with its own argument struct. To add a command: a module here with an
//! `Args` struct and a `run(args) -> anyhow::Result<()>`, and a variant in [`Command`].

mod check;
mod merge;
mod plan;
mod query;
mod refit;
mod report;
/// The mapping from analysis results to store rows (public for the benchmarks).
pub mod rows;
mod run;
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
    /// Fit the stored runs of a campaign's finished jobs again with this build's fits.
    Refit(refit::Args),
    /// A stored frame of a job's gas as extended XYZ (for OVITO, ASE, ParaView).
    Snapshot(snapshot::Args),
    /// Submit a campaign's unfinished jobs as a Slurm job array (one SQLite shard per task).
    Submit(submit::Args),
    /// Fold the shards of Slurm array tasks into this database (idempotent).
    Merge(merge::Args),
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
        Command::Refit(args) => refit::run(args, &cli.db),
        Command::Snapshot(args) => snapshot::run(args, &cli.db),
        Command::Submit(args) => submit::run(args, &cli.db),
        Command::Merge(args) => merge::run(args, &cli.db),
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
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

/// The async runtime of the store: two threads are plenty for one SQLite file.
pub(crate) fn runtime() -> std::io::Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
}

/// A fraction given as `0.0195` or as a percentage `1.95%`.
pub fn parse_fraction(s: &str) -> Result<f64, String> {
    let (num, scale) = match s.strip_suffix('%') {
        Some(p) => (p.trim(), 0.01),
        None => (s.trim(), 1.0),
    };
    let x: f64 = num
        .parse()
        .map_err(|_| format!("{s:?} is not a number (write 0.0195 or 1.95%)"))?;
    Ok(x * scale)
}

/// CPU time of this process in seconds (all threads).
pub(crate) fn cpu_seconds() -> f64 {
    clock_seconds(libc::CLOCK_PROCESS_CPUTIME_ID)
}

/// CPU time of the calling thread in seconds.
pub(crate) fn thread_cpu_seconds() -> f64 {
    clock_seconds(libc::CLOCK_THREAD_CPUTIME_ID)
}

fn clock_seconds(clock: libc::clockid_t) -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec into the pointer we own.
    let rc = unsafe { libc::clock_gettime(clock, &mut ts) };
    if rc != 0 {
        return f64::NAN;
    }
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// The campaign named, or else the newest one (saying so when there are several; `doing` is
/// what the command does with it, as in "reporting campaign quick").
pub(crate) async fn campaign_or_newest(
    store: &crate::store::Store,
    named: Option<String>,
    doing: &str,
) -> anyhow::Result<String> {
    if let Some(c) = named {
        return Ok(c);
    }
    let all = store.campaigns().await?;
    let Some(last) = all.last() else {
        anyhow::bail!("no campaigns in {}: run a sweep first", store.path());
    };
    if all.len() > 1 {
        eprintln!(
            "{doing} campaign {last} (the newest of {}; --campaign picks another)",
            all.len()
        );
    }
    Ok(last.clone())
}

#[cfg(test)]
mod tests {
    #[test]
    fn fractions_and_percentages() {
        assert_eq!(super::parse_fraction("0.0195"), Ok(0.0195));
        assert!((super::parse_fraction("1.95%").unwrap() - 0.0195).abs() < 1e-15);
        assert!(super::parse_fraction("abc").unwrap_err().contains("abc"));
    }
}

//! `sweep run [FILE]`: plans the file (if given), runs the campaign's pending jobs through
//! `sweep::Project::run`, and shows its progress. This file owns the arguments, the signals
//! (which set the stop token), the progress bar and the printing.

use anyhow::Result;
use std::path::{Path, PathBuf};
use std::time::Duration;
use sweep::project::{Ended, Progress, RunOptions, StopToken, Summary};
use sweep::{Project, load_sweep_file};

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  sweep run sweeps/quick.toml\n  sweep run --campaign quick --workers 2\n  sweep run --workers 8 --threads-per-job 4   (two jobs at a time, four threads each)\n  sweep run --retry-failed"
)]
pub struct Args {
    /// A sweep file: planned first (only new jobs are added), then its campaign is run.
    pub file: Option<PathBuf>,
    /// Run only this campaign's jobs (default: the file's campaign, or every campaign).
    #[arg(long)]
    pub campaign: Option<String>,
    /// Cores to use (default: all); jobs run side by side, each on its threads.
    #[arg(long, short = 'j')]
    pub workers: Option<usize>,
    /// Threads per job, 1 to 256 (default: the campaign's `[run] threads`, else 1). The results
    /// are the same bits for every value; workers / threads jobs run at a time.
    #[arg(long, value_name = "K")]
    pub threads_per_job: Option<usize>,
    /// Put failed jobs back in the queue first.
    #[arg(long)]
    pub retry_failed: bool,
    /// Seconds between checkpoints of each running job.
    #[arg(long, default_value_t = 60.0)]
    pub checkpoint_every: f64,
    /// A claim whose heartbeat is older than this (seconds) is taken over as abandoned.
    #[arg(long, default_value_t = 120.0)]
    pub stale_after: f64,
    /// Seconds between heartbeats of the running jobs.
    #[arg(long, default_value_t = 10.0, hide = true)]
    pub heartbeat: f64,
    /// Claim at most this many jobs, then finish those and stop.
    #[arg(long)]
    pub max_jobs: Option<u64>,
    /// No progress bar (it is also hidden when stderr is not a terminal).
    #[arg(long)]
    pub no_progress: bool,
    /// Stop claiming jobs after this many seconds, checkpoint the running ones and release them
    /// (a Slurm task uses it to end before its time limit).
    #[arg(long, value_name = "SECS")]
    pub stop_after: Option<f64>,
    /// Then write the campaign's report (figures, CSVs, index.html) into this folder.
    #[arg(long, value_name = "DIR")]
    pub report: Option<PathBuf>,
}

/// A number of seconds from the command line as a duration, refusing what is not positive.
fn seconds(flag: &str, s: f64) -> Result<Duration> {
    if !(s > 0.0) || !s.is_finite() {
        anyhow::bail!("{flag} must be a positive number of seconds, not {s}");
    }
    Ok(Duration::from_secs_f64(s))
}

fn options(a: &Args, campaign: Option<String>) -> Result<RunOptions> {
    let mut o = RunOptions::new(campaign);
    if let Some(w) = a.workers {
        o.workers = w;
    }
    o.threads_per_job = a.threads_per_job;
    o.retry_failed = a.retry_failed;
    o.checkpoint_every = seconds("--checkpoint-every", a.checkpoint_every)?;
    o.stale_after = seconds("--stale-after", a.stale_after)?;
    o.heartbeat = seconds("--heartbeat", a.heartbeat)?;
    o.max_jobs = a.max_jobs;
    o.stop_after = a
        .stop_after
        .map(|s| seconds("--stop-after", s))
        .transpose()?;
    // The engine's own rules (a worker at least, a heartbeat shorter than the stale age), here
    // before the store is opened, so that bad options write nothing.
    o.check()?;
    Ok(o)
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    // Parse the file before touching the database: a bad file writes nothing.
    let planned = match &a.file {
        Some(f) => Some((f.clone(), load_sweep_file(f)?)),
        None => None,
    };
    let campaign = match (&a.campaign, &planned) {
        (Some(c), _) => Some(c.clone()),
        (None, Some((_, c))) => Some(c.name.clone()),
        (None, None) => None,
    };
    let opts = options(&a, campaign.clone())?;
    if a.report.is_some() && campaign.is_none() {
        anyhow::bail!("--report needs a campaign: give a sweep file or --campaign NAME");
    }
    let project = if planned.is_some() {
        Project::create(db)?
    } else {
        Project::open(db)?
    };
    if let Some((path, c)) = &planned {
        let counts = project.plan(c)?;
        eprintln!("{}", super::show::planned_line(&c.name, path, &counts));
    }
    let stop = StopToken::new();
    let bar = Bar::new(a.no_progress);
    let signals = on_signals(stop.clone(), bar.bar.clone())?;
    let summary = project.run(&opts, &stop, |p| bar.show(p));
    signals.close();
    bar.bar.finish_and_clear();
    let summary = summary?;
    eprintln!("{}", summary_line(&summary));
    if summary.interrupted() {
        eprintln!("interrupted: run `sweep run` again to continue from the checkpoints");
    }
    if let (Some(dir), Some(c)) = (&a.report, &campaign) {
        if summary.interrupted() {
            eprintln!("the run was interrupted: writing the report of what is done");
        }
        super::show::report(&project, c, dir)?;
    }
    // Closing checkpoints the write-ahead log into the file, so that a copy of the file
    // alone (a shard fetched from a cluster) holds every result.
    project.close();
    if summary.failed > 0 {
        anyhow::bail!(
            "{} jobs failed (see `sweep query \"select job_id, attempts, error from jobs where state = 'failed'\"`; \
             `sweep run --retry-failed` tries them again)",
            summary.failed
        );
    }
    Ok(())
}

fn summary_line(s: &Summary) -> String {
    let store_pct = if s.cpu_seconds > 0.0 {
        100.0 * s.store_seconds / s.cpu_seconds
    } else {
        0.0
    };
    format!(
        "{} jobs done, {} failed, {} checkpointed and released ({} resumed) in {:.1} s; \
         {} events, {:.3e} events per CPU-second; store {:.2} s in {} transactions ({store_pct:.2} % of simulation CPU)",
        s.done,
        s.failed,
        s.released,
        s.resumed,
        s.wall_seconds,
        s.events,
        s.events as f64 / s.cpu_seconds.max(1e-9),
        s.store_seconds,
        s.transactions,
    )
}

/// SIGINT or SIGTERM: the first asks the engine to checkpoint and release the running jobs, a
/// second exits at once (the jobs then resume from their last periodic checkpoints).
/// The handlers stay until the returned handle is closed.
fn on_signals(
    stop: StopToken,
    bar: indicatif::ProgressBar,
) -> std::io::Result<signal_hook::iterator::Handle> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    // Registered once, before the run: a signal that arrives while the loop is busy is not
    // lost.
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    let handle = signals.handle();
    std::thread::spawn(move || {
        for (seen, _) in signals.forever().enumerate() {
            on_signal(seen + 1, &stop, &bar);
        }
    });
    Ok(handle)
}

/// The `seen`-th signal of the run.
fn on_signal(seen: usize, stop: &StopToken, bar: &indicatif::ProgressBar) {
    if seen > 1 {
        bar.abandon();
        eprintln!(
            "second interrupt: exiting now; the jobs resume from their last periodic checkpoints"
        );
        std::process::exit(130);
    }
    stop.stop();
    bar.suspend(|| {
        eprintln!("interrupted: checkpointing the running jobs (interrupt again to exit at once)")
    });
}

/// The progress bar and the lines printed above it.
struct Bar {
    bar: indicatif::ProgressBar,
}

impl Bar {
    fn new(hidden: bool) -> Bar {
        use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
        let bar = ProgressBar::with_draw_target(
            Some(0),
            if hidden {
                ProgressDrawTarget::hidden()
            } else {
                ProgressDrawTarget::stderr()
            },
        );
        bar.set_style(
            ProgressStyle::with_template("{bar:30} {pos}/{len} jobs  {msg}  ETA {eta}")
                .expect("a valid template"),
        );
        Bar { bar }
    }

    fn say(&self, line: String) {
        self.bar.suspend(|| eprintln!("{line}"));
    }

    fn show(&self, p: Progress) {
        match p {
            Progress::Requeued { jobs } => self.say(format!("{jobs} failed jobs queued again")),
            Progress::TookOver { job_id, claimed_by } => {
                tracing::warn!(%job_id, claimed_by, "took over an abandoned job");
                self.say(format!(
                    "job {job_id} was abandoned by {claimed_by}: it resumes from its last checkpoint"
                ));
            }
            Progress::Started { jobs, finished } => {
                self.bar.set_length(jobs);
                self.bar.set_position(finished);
                self.bar.reset_eta();
            }
            Progress::Threads {
                threads,
                at_once,
                lowered_from,
            } => self.say(match lowered_from {
                Some(k) => format!(
                    "the campaign asks for {k} threads per job, more than the {threads} cores asked for (--workers): {threads} threads, one job at a time"
                ),
                None => format!("{threads} threads per job, {at_once} jobs at a time"),
            }),
            Progress::Claimed { job_id, resumed } => tracing::info!(%job_id, resumed, "claimed"),
            Progress::JobEnded { job_id, ended } => {
                if ended != Ended::Released {
                    self.bar.inc(1);
                }
                tracing::debug!(%job_id, ?ended, "finished");
            }
            Progress::JobFailed {
                job_id,
                attempt,
                error,
            } => tracing::error!(%job_id, attempt, %error, "job failed"),
            Progress::StartedOver { job_id, error } => self.say(format!(
                "warning: {error}\n  job {job_id} starts again from the beginning (its results \
                 will be those of an uninterrupted run); recorded in the table `damage`"
            )),
            Progress::StopAfter { running } => self.say(format!(
                "--stop-after reached: no new jobs; checkpointing {running} running jobs"
            )),
            Progress::Tick {
                running,
                events_per_second,
            } => self.bar.set_message(format!(
                "{running} running, {events_per_second:.3e} events/s"
            )),
        }
    }
}

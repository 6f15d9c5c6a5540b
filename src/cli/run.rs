//! `sweep run [FILE]`: claims pending jobs and runs them on a rayon pool, one simulation per
//! worker thread; one async writer task stores everything in batched transactions.
//!
//! Data flow: store.claim -> rayon worker (campaign::runner, pure) -> channel of [`Write`] ->
//! writer task -> store.apply. Ctrl-C / SIGTERM: workers checkpoint and release their jobs.
//! A process killed outright leaves claims that the next run takes over (dead pid on this host,
//! or a heartbeat older than --stale-after).

use super::rows;
use super::thread_cpu_seconds;
use crate::analysis::observe::Observation;
use crate::campaign::runner::{self, Outcome, Sink};
use crate::sim::EventCounts;
use crate::store::{Claim, Claimed, Store, Usage, Write};
use anyhow::{Context, Result};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use tokio::sync::mpsc;

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  sweep run sweeps/quick.toml\n  sweep run --campaign quick --workers 2\n  sweep run --retry-failed"
)]
pub struct Args {
    /// A sweep file: planned first (only new jobs are added), then its campaign is run.
    pub file: Option<PathBuf>,
    /// Run only this campaign's jobs (default: the file's campaign, or every campaign).
    #[arg(long)]
    pub campaign: Option<String>,
    /// Worker threads, one simulation each (default: all cores).
    #[arg(long, short = 'j')]
    pub workers: Option<usize>,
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

fn unix_now() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

/// This process's claimer name: host, pid and a start stamp (so a reused pid is not us).
fn claimer(host: &str) -> String {
    let stamp = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    format!("{host}/{}/{stamp:x}", std::process::id())
}

/// Whether a claim is abandoned: its process is gone from this host, or its heartbeat is old.
fn is_stale(c: &Claim, host: &str, now: f64, stale_after: f64) -> bool {
    let mut parts = c.claimed_by.split('/');
    if let (Some(h), Some(pid)) = (
        parts.next(),
        parts.next().and_then(|p| p.parse::<i32>().ok()),
    ) {
        // SAFETY: kill with signal 0 only checks that the process exists.
        if h == host
            && pid > 0
            && unsafe { libc::kill(pid, 0) } != 0
            && std::io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH)
        {
            return true;
        }
    }
    now - c.heartbeat_at > stale_after
}

/// The runner's window on the world: samples and checkpoints go to the writer.
struct JobSink {
    job_id: String,
    t0: f64,
    tx: mpsc::Sender<Write>,
    stop: Arc<AtomicBool>,
    events: Arc<AtomicU64>,
    /// The job's event count when this process took it up (its checkpoint's).
    base: u64,
    every: Duration,
    last: Instant,
}

impl JobSink {
    fn send(&self, w: Write) {
        if self.tx.blocking_send(w).is_err() {
            // The writer is gone (a database error): stop everything.
            self.stop.store(true, Ordering::SeqCst);
        }
    }
}

impl Sink for JobSink {
    fn sample(&mut self, index: usize, obs: &Observation, counts: &EventCounts) {
        self.send(Write::Sample {
            job_id: self.job_id.clone(),
            row: rows::sample_row(index, obs, counts, self.t0),
            distributions: rows::sample_distributions(index, obs),
        });
    }
    fn checkpoint(&mut self, next_sample: usize, state: Vec<u8>) {
        self.last = Instant::now();
        self.send(Write::Checkpoint {
            job_id: self.job_id.clone(),
            next_sample: next_sample as i64,
            state,
        });
    }
    fn frame(&mut self, index: usize, t: f64, frame: Vec<u8>) {
        let particles = crate::analysis::frame::Frame::count_in(&frame).unwrap_or(0) as i64;
        self.send(Write::Frame {
            job_id: self.job_id.clone(),
            idx: index as i64,
            t,
            particles,
            frame,
        });
    }
    fn started(&mut self, counts: &EventCounts) {
        self.base = counts.total();
        self.events.store(counts.total(), Ordering::Relaxed);
    }
    fn progress(&mut self, counts: &EventCounts) {
        self.events.store(counts.total(), Ordering::Relaxed);
    }
    fn wants_checkpoint(&mut self) -> bool {
        self.last.elapsed() >= self.every
    }
    fn wants_stop(&mut self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Ended {
    Done,
    Failed,
    Released,
}

struct Finished {
    job_id: String,
    ended: Ended,
    usage: Usage,
    resumed: bool,
    /// Events executed by this process (a resumed job's usage counts those before it too).
    events_here: u64,
}

struct Shared {
    tx: mpsc::Sender<Write>,
    done: mpsc::UnboundedSender<Finished>,
    stop: Arc<AtomicBool>,
    live: Arc<Mutex<HashMap<String, Arc<AtomicU64>>>>,
    worker: String,
    every: Duration,
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into())
}

/// One job on a worker thread, start to end.
fn work(job: Claimed, sh: &Shared) {
    let (cpu0, wall0) = (thread_cpu_seconds(), Instant::now());
    let events = Arc::new(AtomicU64::new(0));
    sh.live
        .lock()
        .unwrap()
        .insert(job.job_id.clone(), events.clone());
    let resumed = job.checkpoint.is_some();
    let mut base = 0;
    let outcome = match rows::spec_from_claim(&job) {
        Err(e) => Err(e),
        Ok(spec) => {
            let mut sink = JobSink {
                job_id: job.job_id.clone(),
                t0: spec.t0_theory(),
                tx: sh.tx.clone(),
                stop: sh.stop.clone(),
                events: events.clone(),
                base: 0,
                every: sh.every,
                last: Instant::now(),
            };
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                match runner::run(&spec, job.checkpoint.as_deref(), &mut sink) {
                    // An unreadable checkpoint costs time, not results: the run is a pure
                    // function of its spec, so starting over gives the same samples.
                    Err(e @ runner::JobError::Checkpoint(_)) => {
                        tracing::warn!(job_id = job.job_id, error = %e, "starting the job over");
                        runner::run(&spec, None, &mut sink)
                    }
                    other => other,
                }
            }));
            base = sink.base;
            match r {
                Ok(Ok(o)) => Ok(o),
                Ok(Err(e)) => Err(e.to_string()),
                Err(p) => Err(format!("the simulation panicked: {}", panic_message(&*p))),
            }
        }
    };
    let usage = Usage {
        events: events.load(Ordering::Relaxed) as i64,
        cpu_seconds: thread_cpu_seconds() - cpu0,
        wall_seconds: wall0.elapsed().as_secs_f64(),
    };
    let (write, ended) = match outcome {
        Ok(Outcome::Done(r)) => (
            Write::Done {
                job_id: job.job_id.clone(),
                worker: sh.worker.clone(),
                fits: rows::fit_rows(&r),
                distributions: rows::final_distributions(&r),
                usage: Usage {
                    events: r.counts.total() as i64,
                    ..usage
                },
            },
            Ended::Done,
        ),
        Ok(Outcome::Stopped) => (
            Write::Released {
                job_id: job.job_id.clone(),
                worker: sh.worker.clone(),
                usage,
            },
            Ended::Released,
        ),
        Err(error) => {
            tracing::error!(job_id = job.job_id, attempt = job.attempts, %error, "job failed");
            (
                Write::Failed {
                    job_id: job.job_id.clone(),
                    worker: sh.worker.clone(),
                    error,
                    usage,
                },
                Ended::Failed,
            )
        }
    };
    let events_here = match &write {
        Write::Done { usage, .. } => usage.events as u64,
        _ => usage.events as u64,
    }
    .saturating_sub(base);
    let _ = sh.tx.blocking_send(write);
    sh.live.lock().unwrap().remove(&job.job_id);
    let _ = sh.done.send(Finished {
        job_id: job.job_id,
        ended,
        usage,
        resumed,
        events_here,
    });
}

/// Time the writer spent in transactions.
#[derive(Default)]
struct WriterStats {
    busy: Duration,
    batches: u64,
    writes: u64,
}

async fn writer(
    store: Store,
    mut rx: mpsc::Receiver<Write>,
    worker: String,
    live: Arc<Mutex<HashMap<String, Arc<AtomicU64>>>>,
    heartbeat: Duration,
    stats: Arc<Mutex<WriterStats>>,
) -> Result<()> {
    let mut tick = tokio::time::interval(heartbeat);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    loop {
        tokio::select! {
            m = rx.recv() => {
                let Some(first) = m else { break };
                let mut batch = vec![first];
                while batch.len() < 1024 {
                    match rx.try_recv() {
                        Ok(m) => batch.push(m),
                        Err(_) => break,
                    }
                }
                let t = Instant::now();
                store.apply(&batch).await.context("cannot store results")?;
                let mut s = stats.lock().unwrap();
                s.busy += t.elapsed();
                s.batches += 1;
                s.writes += batch.len() as u64;
            }
            _ = tick.tick() => {
                let events: Vec<(String, i64)> = live
                    .lock()
                    .unwrap()
                    .iter()
                    .map(|(k, v)| (k.clone(), v.load(Ordering::Relaxed) as i64))
                    .collect();
                let t = Instant::now();
                store.heartbeat(&worker, unix_now(), &events).await.context("cannot write the heartbeat")?;
                stats.lock().unwrap().busy += t.elapsed();
            }
        }
    }
    Ok(())
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    // Parse the file before touching the database: a bad file writes nothing.
    let planned = match &a.file {
        Some(f) => Some((f.clone(), super::plan::load(f)?)),
        None => None,
    };
    if !(a.checkpoint_every > 0.0 && a.stale_after > 0.0 && a.heartbeat > 0.0) {
        anyhow::bail!("--checkpoint-every, --stale-after and --heartbeat must be positive");
    }
    if a.heartbeat >= a.stale_after {
        anyhow::bail!(
            "--stale-after ({} s) must be longer than the heartbeat interval ({} s)",
            a.stale_after,
            a.heartbeat
        );
    }
    let workers = a
        .workers
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if workers == 0 {
        anyhow::bail!("--workers must be at least 1");
    }
    if a.report.is_some() && a.file.is_none() && a.campaign.is_none() {
        anyhow::bail!("--report needs a campaign: give a sweep file or --campaign NAME");
    }
    super::runtime()?.block_on(async move {
        let store = crate::store::open(db, planned.is_some()).await?;
        let campaign = match (&a.campaign, &planned) {
            (Some(c), _) => Some(c.clone()),
            (None, Some((_, c))) => Some(c.name.clone()),
            (None, None) => None,
        };
        if let Some((path, c)) = &planned {
            super::plan::plan(&store, path, c).await?;
        }
        if let Some(c) = &campaign {
            store.require_campaign(c).await?;
        }
        let interrupted = drive(store.clone(), campaign.clone(), workers, &a).await?;
        if let (Some(dir), Some(c)) = (&a.report, &campaign) {
            if interrupted {
                eprintln!("the run was interrupted: writing the report of what is done");
            }
            super::report::report(&store, c, dir).await?;
        }
        Ok(())
    })
}

/// Runs the pending jobs; returns whether the run was interrupted (jobs released).
async fn drive(store: Store, campaign: Option<String>, workers: usize, a: &Args) -> Result<bool> {
    let host = super::plan::host();
    let me = claimer(&host);
    // Inside a Slurm array task, results record the array job and task.
    let env = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
    let place = crate::store::Place {
        host: host.clone(),
        slurm_job_id: env("SLURM_ARRAY_JOB_ID").or_else(|| env("SLURM_JOB_ID")),
        slurm_task_id: env("SLURM_ARRAY_TASK_ID").and_then(|t| t.parse().ok()),
    };
    if a.retry_failed {
        let n = store.retry_failed(campaign.as_deref()).await?;
        eprintln!("{n} failed jobs queued again");
    }
    let now = unix_now();
    for c in store.running_claims(campaign.as_deref()).await? {
        if is_stale(&c, &host, now, a.stale_after) && store.release_stale(&c).await? {
            tracing::warn!(
                job_id = c.job_id,
                claimed_by = c.claimed_by,
                "took over an abandoned job"
            );
            eprintln!(
                "job {} was abandoned by {}: it resumes from its last checkpoint",
                c.job_id, c.claimed_by
            );
        }
    }
    let (todo, done_before) = scope_counts(&store, campaign.as_deref()).await?;

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .thread_name(|i| format!("sweep-worker-{i}"))
        .build()?;
    let (tx, rx) = mpsc::channel::<Write>(4096);
    let (done_tx, mut done_rx) = mpsc::unbounded_channel::<Finished>();
    let stop = Arc::new(AtomicBool::new(false));
    let live: Arc<Mutex<HashMap<String, Arc<AtomicU64>>>> = Default::default();
    let stats: Arc<Mutex<WriterStats>> = Default::default();
    let writer_task = tokio::spawn(writer(
        store.clone(),
        rx,
        me.clone(),
        live.clone(),
        Duration::from_secs_f64(a.heartbeat),
        stats.clone(),
    ));
    let shared = Arc::new(Shared {
        tx,
        done: done_tx,
        stop: stop.clone(),
        live: live.clone(),
        worker: me.clone(),
        every: Duration::from_secs_f64(a.checkpoint_every),
    });

    let bar = progress_bar(todo + done_before, done_before, a.no_progress);
    use tokio::signal::unix::{SignalKind, signal};
    // Streams made once: a signal that arrives while the loop is busy is not lost.
    let mut sigterm = signal(SignalKind::terminate())?;
    let mut sigint = signal(SignalKind::interrupt())?;
    let mut tick = tokio::time::interval(Duration::from_millis(500));
    let deadline = tokio::time::sleep(Duration::from_secs_f64(a.stop_after.unwrap_or(1e9)));
    tokio::pin!(deadline);
    let mut deadline_hit = false;
    let (wall0, mut in_flight, mut claimed) = (Instant::now(), 0usize, 0u64);
    let (mut n_done, mut n_failed, mut n_released, mut n_resumed) = (0u64, 0u64, 0u64, 0u64);
    let mut cpu = 0.0f64;
    let mut events_done = 0u64;
    let mut claiming = true;
    let mut signals = 0;
    loop {
        while claiming && in_flight < workers && !stop.load(Ordering::SeqCst) {
            if a.max_jobs.is_some_and(|m| claimed >= m) {
                claiming = false;
                break;
            }
            match store
                .claim(campaign.as_deref(), &me, &place, unix_now())
                .await?
            {
                Some(job) => {
                    tracing::info!(
                        job_id = job.job_id,
                        resumed = job.checkpoint.is_some(),
                        "claimed"
                    );
                    claimed += 1;
                    in_flight += 1;
                    let sh = shared.clone();
                    pool.spawn(move || work(job, &sh));
                }
                None => claiming = false,
            }
        }
        if in_flight == 0 {
            break;
        }
        tokio::select! {
            f = done_rx.recv() => {
                let Some(f) = f else { break };
                in_flight -= 1;
                cpu += f.usage.cpu_seconds;
                n_resumed += f.resumed as u64;
                events_done += f.events_here;
                match f.ended {
                    Ended::Done => { n_done += 1; bar.inc(1); }
                    Ended::Failed => { n_failed += 1; bar.inc(1); }
                    Ended::Released => n_released += 1,
                }
                tracing::debug!(job_id = f.job_id, ended = ?f.ended, "finished");
                // A slot is free: look again (another process may have released jobs).
                claiming = !stop.load(Ordering::SeqCst);
            }
            _ = &mut deadline, if !deadline_hit => {
                deadline_hit = true;
                stop.store(true, Ordering::SeqCst);
                bar.suspend(|| eprintln!(
                    "--stop-after reached: no new jobs; checkpointing {in_flight} running jobs"
                ));
            }
            _ = sigint.recv() => {
                signals += 1;
                on_signal(&stop, signals, in_flight, &bar);
            }
            _ = sigterm.recv() => {
                signals += 1;
                on_signal(&stop, signals, in_flight, &bar);
            }
            _ = tick.tick() => {
                if writer_task.is_finished() {
                    stop.store(true, Ordering::SeqCst);
                }
                let running: u64 = live.lock().unwrap().values().map(|e| e.load(Ordering::Relaxed)).sum();
                let rate = (events_done + running) as f64 / wall0.elapsed().as_secs_f64().max(1e-9);
                bar.set_message(format!("{in_flight} running, {rate:.3e} events/s"));
            }
        }
    }
    drop(shared);
    writer_task.await.context("the writer task failed")??;
    bar.finish_and_clear();
    let wall = wall0.elapsed().as_secs_f64();
    let s = stats.lock().unwrap();
    let store_pct = if cpu > 0.0 {
        100.0 * s.busy.as_secs_f64() / cpu
    } else {
        0.0
    };
    eprintln!(
        "{n_done} jobs done, {n_failed} failed, {n_released} checkpointed and released ({n_resumed} resumed) in {wall:.1} s; \
         {events_done} events, {:.3e} events per CPU-second; store {:.2} s in {} transactions ({store_pct:.2} % of simulation CPU)",
        events_done as f64 / cpu.max(1e-9),
        s.busy.as_secs_f64(),
        s.batches,
    );
    tracing::info!(writes = s.writes, batches = s.batches, "writer");
    if n_released > 0 {
        eprintln!("interrupted: run `sweep run` again to continue from the checkpoints");
    }
    if n_failed > 0 {
        anyhow::bail!(
            "{n_failed} jobs failed (see `sweep query \"select job_id, attempts, error from jobs where state = 'failed'\"`; \
             `sweep run --retry-failed` tries them again)"
        );
    }
    Ok(n_released > 0)
}

fn on_signal(stop: &AtomicBool, signals: u32, in_flight: usize, bar: &indicatif::ProgressBar) {
    if signals > 1 {
        bar.abandon();
        eprintln!(
            "second interrupt: exiting now; the jobs resume from their last periodic checkpoints"
        );
        std::process::exit(130);
    }
    stop.store(true, Ordering::SeqCst);
    bar.suspend(|| {
        eprintln!(
            "interrupted: checkpointing {in_flight} running jobs (interrupt again to exit at once)"
        )
    });
}

/// Jobs left to do and jobs already finished (done or failed) in the run's scope.
async fn scope_counts(store: &Store, campaign: Option<&str>) -> Result<(u64, u64)> {
    let names = match campaign {
        Some(c) => vec![c.to_string()],
        None => store.campaigns().await?,
    };
    let (mut todo, mut finished) = (0u64, 0u64);
    for c in names {
        for p in crate::store::status(store, &c).await?.points {
            match p.state.as_str() {
                "done" | "failed" => finished += p.jobs as u64,
                _ => todo += p.jobs as u64,
            }
        }
    }
    Ok((todo, finished))
}

fn progress_bar(total: u64, done: u64, hidden: bool) -> indicatif::ProgressBar {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    let bar = ProgressBar::with_draw_target(
        Some(total),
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
    bar.set_position(done);
    bar.reset_eta();
    bar
}

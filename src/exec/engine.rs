//! Running a campaign: pending jobs claimed from the store and run on a rayon pool, one
//! simulation per worker thread; one async writer task stores everything in batched
//! transactions.
//!
//! Data flow: `Store::claim` -> a rayon worker runs [`campaign::runner::run`] (pure) with a
//! [`JobSink`] -> a bounded channel of [`Write`] -> the writer task -> `Store::apply`.
//!
//! Claims: a claim names its process (host, pid and a start stamp). A claim is taken over as
//! abandoned when its process is gone from this host, or its heartbeat is older than
//! [`RunOptions::stale_after`]; the job then resumes from its last checkpoint. A stop request
//! ([`StopToken`], set by the caller on a signal, or by [`RunOptions::stop_after`]) makes every
//! running job checkpoint and go back to `pending`.
//!
//! [`campaign::runner::run`]: crate::campaign::runner::run

use super::ExecError;
use super::clock::{host, thread_cpu_seconds, unix_now};
use super::rows::{self, StoredJobError};
use crate::analysis::observe::Observation;
use crate::campaign::runner::{self, JobError, Outcome, Sink};
use crate::sim::EventCounts;
use crate::store::JobId;
use crate::store::{Blob, Claim, Claimed, Damage, Place, PointState, Store, Usage, Write};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use tokio::sync::mpsc;

/// How a campaign is run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Only this campaign's jobs (None: every campaign's).
    pub campaign: Option<String>,
    /// Cores to use: jobs run side by side on them, `workers / threads` at a time.
    pub workers: usize,
    /// Threads per job (None: the campaign's `[run] threads`; every campaign's most when no
    /// campaign is named). Workers times threads never exceeds `workers`: a campaign's value
    /// above it is lowered to it.
    pub threads_per_job: Option<usize>,
    /// Put failed jobs back in the queue first.
    pub retry_failed: bool,
    /// Time between checkpoints of each running job.
    pub checkpoint_every: Duration,
    /// A claim whose heartbeat is older than this is taken over as abandoned.
    pub stale_after: Duration,
    /// Time between heartbeats of the running jobs.
    pub heartbeat: Duration,
    /// Claim at most this many jobs, then finish those and stop.
    pub max_jobs: Option<u64>,
    /// Stop claiming after this long, checkpoint the running jobs and release them.
    pub stop_after: Option<Duration>,
}

impl RunOptions {
    /// The defaults of `sweep run`: every core, checkpoints every 60 s, heartbeats every 10 s,
    /// claims stale after 120 s.
    pub fn new(campaign: Option<String>) -> RunOptions {
        RunOptions {
            campaign,
            workers: std::thread::available_parallelism().map_or(1, |n| n.get()),
            threads_per_job: None,
            retry_failed: false,
            checkpoint_every: Duration::from_secs(60),
            stale_after: Duration::from_secs(120),
            heartbeat: Duration::from_secs(10),
            max_jobs: None,
            stop_after: None,
        }
    }

    /// Refuses options that cannot work (no worker; a heartbeat no shorter than the stale age).
    pub fn check(&self) -> Result<(), ExecError> {
        let bad = |m: String| Err(ExecError::Options(m));
        if self.workers == 0 {
            return bad("workers must be at least 1".into());
        }
        if let Some(k) = self.threads_per_job {
            if !crate::sim::threads_ok(k) {
                return bad(format!(
                    "threads per job {k}: give 1 to {}",
                    crate::sim::MAX_THREADS
                ));
            }
            if k > self.workers {
                return bad(format!(
                    "threads per job {k} exceed the {} cores asked for (--workers): one job would use more cores than the run may",
                    self.workers
                ));
            }
        }
        if self.checkpoint_every.is_zero() || self.heartbeat.is_zero() {
            return bad("the checkpoint and heartbeat intervals must be positive".into());
        }
        if self.heartbeat >= self.stale_after {
            return bad(format!(
                "the stale age ({} s) must be longer than the heartbeat interval ({} s)",
                self.stale_after.as_secs_f64(),
                self.heartbeat.as_secs_f64()
            ));
        }
        Ok(())
    }
}

/// A stop request shared with the caller (a signal handler sets it): the running jobs
/// checkpoint and are released, and no new job is claimed.
#[derive(Clone, Debug, Default)]
pub struct StopToken(Arc<AtomicBool>);

impl StopToken {
    pub fn new() -> StopToken {
        StopToken::default()
    }
    pub fn stop(&self) {
        self.0.store(true, Ordering::SeqCst)
    }
    pub fn is_stopped(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// How one job's attempt ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    Done,
    Failed,
    /// Checkpointed and back to `pending` (a stop request).
    Released,
}

/// What the engine tells its caller while it runs.
#[derive(Debug, Clone, PartialEq)]
pub enum Progress {
    /// Failed jobs queued again (`retry_failed`).
    Requeued { jobs: u64 },
    /// An abandoned claim taken over: the job resumes from its last checkpoint.
    TookOver { job_id: JobId, claimed_by: String },
    /// Before the first claim: the jobs in scope, and how many of them had finished.
    Started { jobs: u64, finished: u64 },
    /// Jobs run on `threads` threads each, `at_once` side by side; `lowered_from`: the
    /// campaign's threads per job, when the cores asked for are fewer.
    Threads {
        threads: usize,
        at_once: usize,
        lowered_from: Option<usize>,
    },
    /// A job claimed by this process.
    Claimed { job_id: JobId, resumed: bool },
    /// A job's attempt ended here.
    JobEnded { job_id: JobId, ended: Ended },
    /// A job failed, with its message.
    JobFailed {
        job_id: JobId,
        attempt: i64,
        error: String,
    },
    /// A job's checkpoint could not be read: it starts over (same results, more time).
    StartedOver { job_id: JobId, error: String },
    /// `stop_after` was reached: no new jobs, the running ones checkpoint.
    StopAfter { running: usize },
    /// About twice a second: running jobs and the event rate of this process so far.
    Tick {
        running: usize,
        events_per_second: f64,
    },
}

/// What a run did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    pub done: u64,
    pub failed: u64,
    /// Checkpointed and released on a stop request.
    pub released: u64,
    /// Of the jobs run, those that continued from a checkpoint.
    pub resumed: u64,
    /// Events executed by this process.
    pub events: u64,
    /// Simulation CPU seconds of the worker threads.
    pub cpu_seconds: f64,
    pub wall_seconds: f64,
    /// Time the writer spent in transactions, their number and the writes in them.
    pub store_seconds: f64,
    pub transactions: u64,
    pub writes: u64,
}

impl Summary {
    /// Whether the run was interrupted (jobs released to be continued later).
    pub fn interrupted(&self) -> bool {
        self.released > 0
    }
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
pub(crate) fn is_stale(c: &Claim, host: &str, now: f64, stale_after: f64) -> bool {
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
    job_id: JobId,
    t0: f64,
    tx: mpsc::Sender<Write>,
    stop: StopToken,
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
            self.stop.stop();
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
        self.stop.is_stopped()
    }
}

/// Why a job's attempt failed (stored as its `error` text).
#[derive(Debug, thiserror::Error)]
enum JobFailure {
    #[error(transparent)]
    Stored(#[from] StoredJobError),
    #[error(transparent)]
    Run(#[from] JobError),
    #[error("the simulation panicked: {0}")]
    Panic(String),
}

/// A job's attempt as the worker reports it to the claiming loop.
struct Finished {
    job_id: JobId,
    ended: Ended,
    usage: Usage,
    resumed: bool,
    /// Events executed by this process (a resumed job's usage counts those before it too).
    events_here: u64,
    /// Messages for the caller (a failure, a start from the beginning).
    notes: Vec<Progress>,
}

type Live = Arc<Mutex<HashMap<String, Arc<AtomicU64>>>>;

struct Shared {
    /// Threads per job.
    threads: usize,
    tx: mpsc::Sender<Write>,
    done: mpsc::UnboundedSender<Finished>,
    stop: StopToken,
    live: Live,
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
fn work(claimed: Claimed, sh: &Shared) {
    let Claimed { job, checkpoint } = claimed;
    let mut notes = vec![];
    let damaged = |detail: String| Damage {
        job_id: job.job_id.clone(),
        what: Blob::Checkpoint,
        idx: None,
        kind: None,
        detail,
    };
    // A damaged checkpoint is never continued: the run is a pure function of its spec, so
    // starting over gives the results of an uninterrupted run, at the cost of time.
    let start_over = |d: Damage, notes: &mut Vec<Progress>| {
        notes.push(Progress::StartedOver {
            job_id: d.job_id.clone(),
            error: d.to_string(),
        });
        let _ = sh.tx.blocking_send(Write::Damage {
            damage: d,
            found_by: "run",
            action: "the job started again from the beginning".into(),
        });
    };
    let checkpoint = match checkpoint {
        Some(Err(d)) => {
            start_over(d, &mut notes);
            None
        }
        Some(Ok(bytes)) => Some(bytes),
        None => None,
    };
    let (cpu0, wall0) = (thread_cpu_seconds(), Instant::now());
    let events = Arc::new(AtomicU64::new(0));
    sh.live
        .lock()
        .unwrap()
        .insert(job.job_id.to_string(), events.clone());
    let resumed = checkpoint.is_some();
    let mut base = 0;
    // The outcome, and the id of the run config the job ran to (its fits are made with it).
    let outcome: Result<(Outcome, String), JobFailure> = match rows::spec_of(&job) {
        Err(e) => Err(e.into()),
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
                match runner::run_on(&spec, checkpoint.as_deref(), &mut sink, sh.threads) {
                    // A checkpoint that decodes to a state the simulator cannot trust (or to
                    // another job's) is damage the checksum did not see, or a row written
                    // before checksums: the same remedy.
                    Err(e @ (JobError::Checkpoint(_) | JobError::ForeignCheckpoint)) => {
                        start_over(damaged(e.to_string()), &mut notes);
                        runner::run_on(&spec, None, &mut sink, sh.threads)
                    }
                    other => other,
                }
            }));
            base = sink.base;
            match r {
                Ok(Ok(o)) => Ok((o, spec.run.id())),
                Ok(Err(e)) => Err(e.into()),
                Err(p) => Err(JobFailure::Panic(panic_message(&*p))),
            }
        }
    };
    let wall_seconds = wall0.elapsed().as_secs_f64();
    let usage = Usage {
        events: events.load(Ordering::Relaxed) as i64,
        // On several threads the helpers spin while they wait: each holds a core the whole
        // time, and the thread clock sees only this one.
        cpu_seconds: if sh.threads > 1 {
            sh.threads as f64 * wall_seconds
        } else {
            thread_cpu_seconds() - cpu0
        },
        wall_seconds,
        threads: sh.threads as i64,
    };
    let (write, ended) = match outcome {
        Ok((Outcome::Done(mut r), config_id)) => (
            Write::Done {
                job_id: job.job_id.clone(),
                worker: sh.worker.clone(),
                config_id: config_id.into(),
                end_state: crate::store::EndState {
                    next_sample: r.samples as i64,
                    t: r.t_end,
                    state: std::mem::take(&mut r.end_state),
                },
                fits: rows::fit_rows(&r),
                distributions: rows::final_distributions(&r),
                usage: Usage {
                    events: r.counts.total() as i64,
                    ..usage
                },
            },
            Ended::Done,
        ),
        Ok((Outcome::Stopped, _)) => (
            Write::Released {
                job_id: job.job_id.clone(),
                worker: sh.worker.clone(),
                usage,
            },
            Ended::Released,
        ),
        Err(failure) => {
            let error = failure.to_string();
            notes.push(Progress::JobFailed {
                job_id: job.job_id.clone(),
                attempt: job.attempts,
                error: error.clone(),
            });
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
    sh.live.lock().unwrap().remove(&*job.job_id);
    let _ = sh.done.send(Finished {
        job_id: job.job_id,
        ended,
        usage,
        resumed,
        events_here,
        notes,
    });
}

/// How long the writer waits after a write for others to join its transaction: a kill loses at
/// most this much of what was sent (computed again from the last checkpoint), and a small job's
/// thirty-odd writes take a few transactions instead of one each.
const BATCH_LINGER: Duration = Duration::from_millis(100);
/// Writes in one transaction at most.
const BATCH_MAX: usize = 1024;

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
    live: Live,
    heartbeat: Duration,
    stats: Arc<Mutex<WriterStats>>,
) -> Result<(), ExecError> {
    let mut tick = tokio::time::interval(heartbeat);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    loop {
        tokio::select! {
            m = rx.recv() => {
                let Some(first) = m else { break };
                // Group commit: what arrives within BATCH_LINGER of the first write goes into
                // its transaction (small jobs send a few writes at a time).
                let mut batch = vec![first];
                let deadline = tokio::time::Instant::now() + BATCH_LINGER;
                let mut closed = false;
                while batch.len() < BATCH_MAX {
                    match tokio::time::timeout_at(deadline, rx.recv()).await {
                        Ok(Some(m)) => batch.push(m),
                        Ok(None) => {
                            closed = true;
                            break;
                        }
                        Err(_) => break,
                    }
                }
                let t = Instant::now();
                store.apply(&batch).await.map_err(|source| ExecError::Storing { path: store.path().to_string(), source })?;
                {
                    let mut s = stats.lock().unwrap();
                    s.busy += t.elapsed();
                    s.batches += 1;
                    s.writes += batch.len() as u64;
                }
                if closed {
                    break;
                }
            }
            _ = tick.tick() => {
                let events: Vec<(String, i64)> = live
                    .lock()
                    .unwrap()
                    .iter()
                    .map(|(k, v)| (k.clone(), v.load(Ordering::Relaxed) as i64))
                    .collect();
                let t = Instant::now();
                store.heartbeat(&worker, unix_now(), &events).await.map_err(|source| ExecError::Storing { path: store.path().to_string(), source })?;
                stats.lock().unwrap().busy += t.elapsed();
            }
        }
    }
    Ok(())
}

/// Runs the pending jobs of `opts.campaign` (or of every campaign) until none is left or `stop`
/// is set, and says what was done. Failed jobs are counted in the summary, not returned as an
/// error: the error is for a store that cannot be read or written.
pub async fn run_campaign(
    store: &Store,
    opts: &RunOptions,
    stop: &StopToken,
    progress: &mut (dyn FnMut(Progress) + Send),
) -> Result<Summary, ExecError> {
    opts.check()?;
    let campaign = opts.campaign.as_deref();
    if let Some(c) = campaign {
        store.require_campaign(c).await?;
    }
    let host = host();
    let me = claimer(&host);
    // Inside a Slurm array task, results record the array job and task.
    let env = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
    let place = Place {
        host: host.clone(),
        slurm_job_id: env("SLURM_ARRAY_JOB_ID").or_else(|| env("SLURM_JOB_ID")),
        slurm_task_id: env("SLURM_ARRAY_TASK_ID").and_then(|t| t.parse().ok()),
    };
    if opts.retry_failed {
        let jobs = store.retry_failed(campaign).await?;
        progress(Progress::Requeued { jobs });
    }
    let now = unix_now();
    for c in store.running_claims(campaign).await? {
        if is_stale(&c, &host, now, opts.stale_after.as_secs_f64())
            && store.release_stale(&c).await?
        {
            progress(Progress::TookOver {
                job_id: c.job_id,
                claimed_by: c.claimed_by,
            });
        }
    }
    let (todo, finished_before) = scope_counts(store, campaign).await?;
    progress(Progress::Started {
        jobs: todo + finished_before,
        finished: finished_before,
    });

    let asked = match opts.threads_per_job {
        Some(k) => k,
        None => store.campaign_threads(campaign).await?.max(1) as usize,
    };
    let threads = asked.min(opts.workers);
    // Jobs side by side: workers x threads never exceeds the cores asked for.
    let workers = opts.workers / threads;
    if threads > 1 || asked > threads {
        progress(Progress::Threads {
            threads,
            at_once: workers,
            lowered_from: (asked > threads).then_some(asked),
        });
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .thread_name(|i| format!("sweep-worker-{i}"))
        .build()?;
    let (tx, rx) = mpsc::channel::<Write>(4096);
    let (done_tx, mut done_rx) = mpsc::unbounded_channel::<Finished>();
    let live: Live = Default::default();
    let stats: Arc<Mutex<WriterStats>> = Default::default();
    let writer_task = tokio::spawn(writer(
        store.clone(),
        rx,
        me.clone(),
        live.clone(),
        opts.heartbeat,
        stats.clone(),
    ));
    let shared = Arc::new(Shared {
        threads,
        tx,
        done: done_tx,
        stop: stop.clone(),
        live: live.clone(),
        worker: me.clone(),
        every: opts.checkpoint_every,
    });

    let mut tick = tokio::time::interval(Duration::from_millis(500));
    let deadline = tokio::time::sleep(opts.stop_after.unwrap_or(Duration::from_secs(1 << 40)));
    tokio::pin!(deadline);
    let mut deadline_hit = false;
    let wall0 = Instant::now();
    let (mut in_flight, mut claimed) = (0usize, 0u64);
    let mut sum = Summary::default();
    let mut claiming = true;
    loop {
        while claiming && in_flight < workers && !stop.is_stopped() {
            if opts.max_jobs.is_some_and(|m| claimed >= m) {
                claiming = false;
                break;
            }
            match store.claim(campaign, &me, &place, unix_now()).await? {
                Some(job) => {
                    progress(Progress::Claimed {
                        job_id: job.job.job_id.clone(),
                        resumed: matches!(job.checkpoint, Some(Ok(_))),
                    });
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
                sum.cpu_seconds += f.usage.cpu_seconds;
                sum.resumed += f.resumed as u64;
                sum.events += f.events_here;
                match f.ended {
                    Ended::Done => sum.done += 1,
                    Ended::Failed => sum.failed += 1,
                    Ended::Released => sum.released += 1,
                }
                f.notes.into_iter().for_each(&mut *progress);
                progress(Progress::JobEnded { job_id: f.job_id, ended: f.ended });
                // A slot is free: look again (another process may have released jobs).
                claiming = !stop.is_stopped();
            }
            _ = &mut deadline, if !deadline_hit => {
                deadline_hit = true;
                stop.stop();
                progress(Progress::StopAfter { running: in_flight });
            }
            _ = tick.tick() => {
                if writer_task.is_finished() {
                    stop.stop();
                }
                let running: u64 = live.lock().unwrap().values().map(|e| e.load(Ordering::Relaxed)).sum();
                let rate = (sum.events + running) as f64 / wall0.elapsed().as_secs_f64().max(1e-9);
                progress(Progress::Tick { running: in_flight, events_per_second: rate });
            }
        }
    }
    drop(shared);
    writer_task
        .await
        .map_err(|e| ExecError::Writer(e.to_string()))??;
    sum.wall_seconds = wall0.elapsed().as_secs_f64();
    let s = stats.lock().unwrap();
    sum.store_seconds = s.busy.as_secs_f64();
    sum.transactions = s.batches;
    sum.writes = s.writes;
    drop(s);
    // A job run to the furthest of its campaigns' runs is fitted with that run's config: the
    // campaigns whose own config differs get their fits here (nothing is simulated).
    if sum.done > 0 {
        for c in super::campaigns_in_scope(store, None).await? {
            super::refit::fill(store, &c).await?;
        }
    }
    Ok(sum)
}

/// Jobs left to do and jobs already finished (done or failed) in the run's scope.
async fn scope_counts(store: &Store, campaign: Option<&str>) -> Result<(u64, u64), ExecError> {
    let (mut todo, mut finished) = (0u64, 0u64);
    for c in super::campaigns_in_scope(store, campaign).await? {
        for p in crate::store::status(store, &c).await?.points {
            match p.state {
                PointState::Done | PointState::Failed => finished += p.jobs as u64,
                _ => todo += p.jobs as u64,
            }
        }
    }
    Ok((todo, finished))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn claim(by: &str, heartbeat_at: f64) -> Claim {
        Claim {
            job_id: "j".into(),
            claimed_by: by.into(),
            heartbeat_at,
        }
    }

    /// A claim of a live process here is not stale until its heartbeat is old; one of a process
    /// that is gone is stale at once; one of another host only by its heartbeat.
    #[test]
    fn the_take_over_rule() {
        let me = format!("h/{}/1", std::process::id());
        assert!(!is_stale(&claim(&me, 100.0), "h", 150.0, 120.0));
        assert!(is_stale(&claim(&me, 100.0), "h", 221.0, 120.0));
        // pid 0 is never a process of ours to ask about; i32::MAX is far above pid_max.
        let gone = format!("h/{}/1", i32::MAX);
        assert!(is_stale(&claim(&gone, 100.0), "h", 101.0, 120.0));
        assert!(!is_stale(&claim(&gone, 100.0), "other", 101.0, 120.0));
        assert!(is_stale(&claim(&gone, 100.0), "other", 221.0, 120.0));
        assert!(claimer("h").starts_with(&format!("h/{}/", std::process::id())));
    }

    #[test]
    fn options_that_cannot_work_are_refused() {
        let mut o = RunOptions::new(None);
        assert!(o.check().is_ok());
        o.workers = 0;
        assert!(o.check().unwrap_err().to_string().contains("workers"));
        o.workers = 2;
        o.threads_per_job = Some(3);
        assert!(
            o.check()
                .unwrap_err()
                .to_string()
                .contains("exceed the 2 cores")
        );
        o.threads_per_job = Some(0);
        assert!(o.check().unwrap_err().to_string().contains("1 to 256"));
        o.threads_per_job = Some(2);
        assert!(o.check().is_ok());
        o.workers = 1;
        o.threads_per_job = None;
        o.heartbeat = o.stale_after;
        assert!(o.check().unwrap_err().to_string().contains("heartbeat"));
    }
}

//! Runs one job: the simulation advanced to each sample time, observed, and fitted at the end.
//! Pure: it talks to the outside only through a [`Sink`] (where samples and checkpoints go, and
//! whether to stop), so the store, the clock and signals stay in the caller.

use super::job::JobSpec;
use crate::analysis::clusters::{clusters, neighbour_pairs};
use crate::analysis::fractal::partial_clusters;
use crate::analysis::frame::Frame;
use crate::analysis::observe::{
    Exponents, Observation, exponents, largest_cluster_box_counts, observe,
};
use crate::analysis::schedule::same_time;
use crate::sim::{EventCounts, Sim};
use serde::{Deserialize, Serialize};

/// Events executed between two looks at the sink (stop or checkpoint requests): about 10 ms.
pub const CHUNK_EVENTS: u64 = 20_000;
/// Start particles of the partial clusters of the final largest cluster (MODEL.md: 100).
pub const PARTIAL_STARTS: usize = 100;

/// A run that has executed this many events without its clock moving has stopped making
/// progress (a healthy gas advances its clock at every event).
pub const STALL_EVENTS: u64 = 1_000_000;
/// A sample interval may take this many times the events that the job's fastest interval so far
/// would have made in it (the rate of healthy runs rises by at most 1.6 times from one interval
/// to the next in the stored campaigns measured), ...
pub const RATE_FACTOR: f64 = 50.0;
/// ... plus this many events per particle (so that short intervals are never refused) ...
pub const SLACK_PER_PARTICLE: u64 = 10;
/// ... and, with no history (the first interval, or a checkpoint written before histories were
/// kept), this many per particle: about a hundred times the most seen in any interval.
pub const FLOOR_PER_PARTICLE: u64 = 100_000;

/// The events a sample interval `(from, to]` may take, given the `(t, events)` of the samples
/// before it (the run's start, t = 0 and no events, is implied).
pub fn interval_budget(history: &[(f64, u64)], from: f64, to: f64, particles: u64) -> u64 {
    let mut best: Option<f64> = None;
    let mut last = (0.0, 0u64);
    for &(t, e) in history {
        if t > last.0 {
            let rate = e.saturating_sub(last.1) as f64 / (t - last.0);
            best = Some(best.map_or(rate, |b: f64| b.max(rate)));
        }
        last = (t, e);
    }
    match best {
        None => FLOOR_PER_PARTICLE.saturating_mul(particles),
        Some(rate) => {
            let expect = RATE_FACTOR * rate * (to - from).max(0.0);
            (expect.min(u64::MAX as f64 / 2.0) as u64)
                .saturating_add(SLACK_PER_PARTICLE.saturating_mul(particles))
        }
    }
}

/// The events run since the clock last moved: `still` before a chunk of `done` events that took
/// the clock from `clock` to `now` (a chunk that moves it starts the count again).
pub fn still_after(still: u64, clock: f64, now: f64, done: u64) -> u64 {
    if now == clock { still + done } else { 0 }
}

/// Whether a run that has gone `still` events without its clock moving has stalled.
pub fn stalled(still: u64) -> bool {
    still >= STALL_EVENTS
}

/// What the runner reports while it works.
pub trait Sink {
    /// The observation at sample `index` (0-based, in schedule order) with the counters then.
    fn sample(&mut self, index: usize, obs: &Observation, counts: &EventCounts);
    /// A checkpoint from which [`run`] continues bit-identically; `next_sample` samples are done.
    fn checkpoint(&mut self, next_sample: usize, state: Vec<u8>);
    /// A frame of the gas (`analysis::frame::Frame`, encoded) at sample `index`, time `t`.
    fn frame(&mut self, _index: usize, _t: f64, _frame: Vec<u8>) {}
    /// Called once before the first event, with the counters of the state the job starts from
    /// (zero, or those of its checkpoint).
    fn started(&mut self, _counts: &EventCounts) {}
    /// Called every [`CHUNK_EVENTS`] events with the counters so far.
    fn progress(&mut self, _counts: &EventCounts) {}
    /// Asked between chunks: write a checkpoint now (the runner calls [`Sink::checkpoint`]).
    fn wants_checkpoint(&mut self) -> bool {
        false
    }
    /// Asked between chunks: checkpoint and return [`Outcome::Stopped`].
    fn wants_stop(&mut self) -> bool {
        false
    }
}

/// The results of a finished job.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JobResult {
    pub exponents: Exponents,
    /// Box counts of the final largest cluster: (box side, boxes).
    pub box_counts: Vec<(f64, u64)>,
    /// Partial clusters of the final largest cluster: (layer, mean m, mean r_g, starts).
    pub partial_clusters: Vec<(u32, f64, f64, u32)>,
    pub counts: EventCounts,
    pub t_end: f64,
    pub samples: usize,
    /// Whether the stopping rule ended the job before `t_end_t0`.
    pub stopped_early: bool,
    /// The state at the end, from which [`run`] extends the job to a later end.
    #[serde(skip)]
    pub end_state: Vec<u8>,
}

pub enum Outcome {
    Done(Box<JobResult>),
    /// Stopped on request after a checkpoint was handed to the sink.
    Stopped,
}

#[derive(Debug, thiserror::Error)]
pub enum JobError {
    #[error(transparent)]
    Params(#[from] crate::sim::ParamError),
    #[error("the checkpoint cannot be read: {0}")]
    Checkpoint(String),
    #[error("the checkpoint belongs to another job")]
    ForeignCheckpoint,
    /// The run stopped making progress: refused rather than left to spin.
    #[error(
        "the run stopped making progress at t = {t} ({t_t0:.4} t0), before sample {sample}: {why}"
    )]
    Runaway {
        t: f64,
        t_t0: f64,
        sample: usize,
        why: String,
    },
}

/// The resumable state of a job: the simulator and the observations made so far.
#[derive(Serialize, Deserialize)]
struct State {
    spec_id: String,
    next_sample: usize,
    observations: Vec<Observation>,
    /// The event count at each sample taken (empty in checkpoints written before it was kept).
    #[serde(default)]
    events: Vec<u64>,
}

const STATE_MAGIC: &[u8; 8] = b"SWEEPJB1";

fn encode(state: &State, sim: &Sim) -> Vec<u8> {
    let head = serde_json::to_vec(state).expect("job state serialises");
    let body = sim.checkpoint();
    let mut out = Vec::with_capacity(16 + head.len() + body.len());
    out.extend_from_slice(STATE_MAGIC);
    out.extend_from_slice(&(head.len() as u64).to_le_bytes());
    out.extend_from_slice(&head);
    out.extend_from_slice(&body);
    out
}

fn decode(bytes: &[u8]) -> Result<(State, Sim), JobError> {
    let bad = |m: &str| JobError::Checkpoint(m.to_string());
    if bytes.len() < 16 || &bytes[..8] != STATE_MAGIC {
        return Err(bad("not a sweep job checkpoint"));
    }
    let len = u64::from_le_bytes(bytes[8..16].try_into().unwrap()) as usize;
    let head = bytes
        .get(16..16usize.saturating_add(len))
        .ok_or_else(|| bad("truncated"))?;
    let state: State = serde_json::from_slice(head).map_err(|e| bad(&e.to_string()))?;
    let sim = Sim::restore(&bytes[16 + len..]).map_err(|e| bad(&e.to_string()))?;
    Ok((state, sim))
}

/// Decodes a checkpoint or end state of `spec` (as [`run`] would resume it) without running
/// it: the sample it continues from, or why it cannot be trusted.
pub fn inspect(spec: &JobSpec, bytes: &[u8]) -> Result<usize, JobError> {
    let (s, sim) = decode(bytes)?;
    Ok(continued(spec, s, &sim)?.next_sample)
}

/// The state `s` (with simulator `sim`) of `spec`'s job, made to continue `spec`: the same job
/// (its id now, or before schema 7), its samples the first ones of `spec`'s schedule. A state
/// saved at an end that is not one of `spec`'s sample times (the end of a shorter run, being
/// extended) drops that last sample: it is no sample of the longer run.
fn continued(spec: &JobSpec, mut s: State, sim: &Sim) -> Result<State, JobError> {
    if (s.spec_id != spec.id() && s.spec_id != spec.legacy_id()) || sim.params() != &spec.params {
        return Err(JobError::ForeignCheckpoint);
    }
    let times = spec.sample_times();
    let shared = s
        .observations
        .iter()
        .zip(&times)
        .take_while(|(o, t)| same_time(o.t, **t))
        .count();
    let off_schedule = s.observations.len() - shared;
    let bad = |m: String| Err(JobError::Checkpoint(m));
    if off_schedule > 1 || (off_schedule == 1 && s.next_sample != s.observations.len()) {
        return bad(format!(
            "its samples leave this job's schedule at sample {shared} of {}",
            s.observations.len()
        ));
    }
    s.observations.truncate(shared);
    s.events.truncate(shared);
    s.next_sample = s.next_sample.min(shared);
    if let Some(&next) = times.get(s.next_sample)
        && sim.now() > next
    {
        return bad(format!(
            "its clock ({} t0) is past the next sample ({} t0)",
            sim.now() / spec.t0_theory(),
            next / spec.t0_theory()
        ));
    }
    s.spec_id = spec.id();
    Ok(s)
}

/// Runs `spec` from the start, or from `resume`: a checkpoint this function handed out, or the
/// end state of a finished run of the same job to an earlier end (the job is then extended: its
/// later samples, frames and fits are those of a run made to `spec`'s end at once).
pub fn run(
    spec: &JobSpec,
    resume: Option<&[u8]>,
    sink: &mut dyn Sink,
) -> Result<Outcome, JobError> {
    run_on(spec, resume, sink, 1)
}

/// [`run`] with the simulation on `threads` threads ([`Sim::set_threads`]): the same samples,
/// checkpoints, end state and fits to the last bit, in another wall time.
pub fn run_on(
    spec: &JobSpec,
    resume: Option<&[u8]>,
    sink: &mut dyn Sink,
    threads: usize,
) -> Result<Outcome, JobError> {
    let id = spec.id();
    let (mut state, mut sim) = match resume {
        Some(bytes) => {
            let (s, sim) = decode(bytes)?;
            (continued(spec, s, &sim)?, sim)
        }
        None => (
            State {
                spec_id: id,
                next_sample: 0,
                observations: vec![],
                events: vec![],
            },
            Sim::new(&spec.params)?,
        ),
    };
    sim.set_threads(threads);
    sink.started(&sim.counts());
    let times = spec.sample_times();
    let t0 = spec.t0_theory();
    let frames = spec.snapshot_indices();
    let mut stopped_early = false;
    let particles = spec.params.n as u64;
    while state.next_sample < times.len() {
        let ts = times[state.next_sample];
        let k = state.next_sample;
        // The interval's budget, from the job's own history (complete only if the history
        // covers every sample taken).
        let history: Vec<(f64, u64)> = if state.events.len() == k {
            state
                .observations
                .iter()
                .map(|o| o.t)
                .zip(state.events.iter().copied())
                .collect()
        } else {
            vec![]
        };
        let from = if k == 0 { 0.0 } else { times[k - 1] };
        let budget = interval_budget(&history, from, ts, particles);
        // Events are counted from the last sample, or, without a complete history (a checkpoint
        // written before histories were kept), from where this interval's run began here.
        let at_start = history.last().map_or(sim.counts().total(), |h| h.1);
        let (mut clock, mut still) = (sim.now(), 0u64);
        let judge = |sim: &Sim, still: u64| -> Result<(), JobError> {
            let spent = sim.counts().total().saturating_sub(at_start);
            let why = if stalled(still) {
                format!("{still} events without the clock moving")
            } else if spent <= budget {
                return Ok(());
            } else if !history.is_empty() {
                format!(
                    "{spent} events since the last sample, where the job's own history allows \
                     {budget} for this interval ({RATE_FACTOR} times its fastest rate so far)"
                )
            } else {
                format!(
                    "{spent} events in one sample interval, with no history of the job's rate to \
                     judge by (at most {FLOOR_PER_PARTICLE} per particle are allowed)"
                )
            };
            Err(JobError::Runaway {
                t: sim.now(),
                t_t0: sim.now() / t0,
                sample: k,
                why,
            })
        };
        loop {
            // Fewer events than the budget: every event up to ts is done and the clock is at ts.
            let done = sim.advance(ts, CHUNK_EVENTS);
            sink.progress(&sim.counts());
            if done < CHUNK_EVENTS {
                break;
            }
            still = still_after(still, clock, sim.now(), done);
            clock = sim.now();
            judge(&sim, still)?;
            if sink.wants_stop() {
                sink.checkpoint(state.next_sample, encode(&state, &sim));
                return Ok(Outcome::Stopped);
            }
            if sink.wants_checkpoint() {
                sink.checkpoint(state.next_sample, encode(&state, &sim));
            }
        }
        judge(&sim, 0)?;
        sim.advance_to(ts);
        let snap = sim.snapshot();
        let obs = observe(&snap);
        sink.sample(state.next_sample, &obs, &sim.counts());
        let stopping = spec
            .run
            .stop_temperature
            .is_some_and(|limit| obs.temperature < limit);
        if frames.contains(&state.next_sample) || stopping {
            sink.frame(state.next_sample, ts, Frame::of(&snap).encode());
        }
        state.observations.push(obs);
        if state.events.len() + 1 == state.observations.len() {
            state.events.push(sim.counts().total());
        }
        state.next_sample += 1;
        if stopping && state.next_sample < times.len() {
            stopped_early = true;
            break;
        }
        if state.next_sample < times.len() {
            if sink.wants_stop() {
                sink.checkpoint(state.next_sample, encode(&state, &sim));
                return Ok(Outcome::Stopped);
            }
            if sink.wants_checkpoint() {
                sink.checkpoint(state.next_sample, encode(&state, &sim));
            }
        }
    }
    let snap = sim.snapshot();
    let box_counts = largest_cluster_box_counts(&snap);
    let pairs = neighbour_pairs(&snap);
    let c = clusters(&snap, &pairs);
    let partial = match (0..c.mass.len()).max_by_key(|&k| (c.mass[k], std::cmp::Reverse(k))) {
        Some(big) => {
            let mut adjacency = vec![vec![]; snap.r.len()];
            for &(i, j) in &pairs {
                adjacency[i as usize].push(j);
                adjacency[j as usize].push(i);
            }
            partial_clusters(&c, &adjacency, big as u32, PARTIAL_STARTS, spec.params.seed)
        }
        None => vec![],
    };
    let e = exponents(
        &state.observations,
        &box_counts,
        t0,
        spec.params.temperature0,
        &spec.run.windows,
    );
    let end_state = encode(&state, &sim);
    Ok(Outcome::Done(Box::new(JobResult {
        end_state,
        exponents: e,
        box_counts,
        partial_clusters: partial,
        counts: sim.counts(),
        t_end: sim.now(),
        samples: state.observations.len(),
        stopped_early,
    })))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::observe::Windows;

    /// Chunks that leave the clock where it was add up to a stall at exactly STALL_EVENTS; a
    /// chunk that moves the clock starts the count again.
    #[test]
    fn a_stall_is_counted_from_the_clocks_last_move() {
        assert_eq!(still_after(0, 2.5, 2.5, 7), 7);
        assert_eq!(still_after(7, 2.5, 2.5, 5), 12);
        assert_eq!(still_after(12, 2.5, 2.6, 5), 0);
        let chunks = |moved_at: Option<usize>| {
            let (mut still, mut clock) = (0, 1.0);
            (1..=STALL_EVENTS / CHUNK_EVENTS)
                .map(|k| {
                    let now = if Some(k as usize) == moved_at {
                        1.5
                    } else {
                        clock
                    };
                    still = still_after(still, clock, now, CHUNK_EVENTS);
                    clock = now;
                    stalled(still)
                })
                .collect::<Vec<bool>>()
        };
        let fixed = chunks(None);
        assert!(
            fixed.last() == Some(&true),
            "{STALL_EVENTS} events at one time"
        );
        assert_eq!(
            fixed.iter().filter(|s| **s).count(),
            1,
            "stalled at the last chunk only"
        );
        assert!(
            !chunks(Some(30)).iter().any(|s| *s),
            "the clock moved at chunk 30"
        );
        assert!(!stalled(STALL_EVENTS - 1) && stalled(STALL_EVENTS));
    }
    use crate::analysis::schedule::Schedule;
    use crate::campaign::job::RunConfig;
    use crate::sim::Params;

    #[derive(Default)]
    struct Record {
        frames: Vec<usize>,
        samples: Vec<(usize, Observation)>,
        checkpoints: Vec<(usize, Vec<u8>)>,
        stop_after_checkpoints: Option<usize>,
        asks: usize,
        /// Wants a checkpoint at every chance, not every seventh.
        always: bool,
    }

    impl Sink for Record {
        fn sample(&mut self, index: usize, obs: &Observation, _: &EventCounts) {
            self.samples.push((index, obs.clone()));
        }
        fn frame(&mut self, index: usize, _t: f64, frame: Vec<u8>) {
            assert!(Frame::decode(&frame).is_ok());
            self.frames.push(index);
        }
        fn checkpoint(&mut self, next: usize, state: Vec<u8>) {
            self.checkpoints.push((next, state));
        }
        fn wants_checkpoint(&mut self) -> bool {
            self.asks += 1;
            self.always || self.asks.is_multiple_of(7)
        }
        fn wants_stop(&mut self) -> bool {
            self.stop_after_checkpoints
                .is_some_and(|k| self.checkpoints.len() >= k)
        }
    }

    fn spec() -> JobSpec {
        JobSpec {
            params: Params {
                n: 300,
                phi: 0.02,
                ..Params::default()
            },
            run: RunConfig {
                t_end_t0: 1.5,
                schedule: Schedule::default(),
                stop_temperature: None,
                windows: Windows::default(),
                snapshots_t0: vec![0.5],
            },
        }
    }

    /// `spec` run until its second checkpoint, then stopped: what it recorded.
    fn stopped_after_two_checkpoints(spec: &JobSpec) -> Record {
        let mut first = Record {
            stop_after_checkpoints: Some(2),
            ..Record::default()
        };
        assert!(matches!(
            run(spec, None, &mut first).unwrap(),
            Outcome::Stopped
        ));
        first
    }

    fn done(o: Outcome) -> JobResult {
        match o {
            Outcome::Done(r) => *r,
            Outcome::Stopped => panic!("stopped"),
        }
    }

    #[test]
    fn a_stopped_and_resumed_job_equals_a_straight_one() {
        let s = spec();
        let mut straight = Record::default();
        let a = done(run(&s, None, &mut straight).unwrap());
        assert_eq!(a.samples, s.sample_times().len());
        assert!(
            straight.checkpoints.len() >= 3,
            "{}",
            straight.checkpoints.len()
        );

        let first = stopped_after_two_checkpoints(&s);
        let (next, bytes) = first.checkpoints.last().unwrap().clone();
        assert_eq!(first.samples.len(), next);
        let mut second = Record::default();
        let b = done(run(&s, Some(&bytes), &mut second).unwrap());
        assert_eq!(a, b, "resumed results are identical");
        let joined: Vec<_> = first
            .samples
            .iter()
            .chain(&second.samples)
            .cloned()
            .collect();
        assert_eq!(joined, straight.samples);

        let mut other = spec();
        other.params.seed = 9;
        assert!(matches!(
            run(&other, Some(&bytes), &mut Record::default()),
            Err(JobError::ForeignCheckpoint)
        ));
        assert!(matches!(
            run(&s, Some(b"garbage"), &mut Record::default()),
            Err(JobError::Checkpoint(_))
        ));
    }

    #[test]
    fn an_interval_budget_follows_the_jobs_fastest_rate() {
        // No history: the floor.
        assert_eq!(interval_budget(&[], 0.0, 1.0, 10), 10 * FLOOR_PER_PARTICLE);
        // Rates 100 and 300 per unit time: 50 x 300 x 2 + slack.
        let h = [(1.0, 100), (2.0, 400), (4.0, 600)];
        assert_eq!(
            interval_budget(&h, 4.0, 6.0, 10),
            30_000 + 10 * SLACK_PER_PARTICLE
        );
        // A zero-length interval in the history (two samples at one time) is skipped, even
        // with events between them (an infinite rate otherwise).
        let h = [(1.0, 100), (1.0, 100), (2.0, 200)];
        assert_eq!(interval_budget(&h, 2.0, 3.0, 1), 5_000 + SLACK_PER_PARTICLE);
        let h = [(1.0, 100), (1.0, 150), (2.0, 250)];
        assert_eq!(interval_budget(&h, 2.0, 3.0, 1), 5_000 + SLACK_PER_PARTICLE);
        // An absurd rate is capped at half the range, so the slack still adds without wrapping.
        let h = [(1e-300, u64::MAX / 4)];
        assert_eq!(
            interval_budget(&h, 0.0, 1.0, 1),
            (u64::MAX as f64 / 2.0) as u64 + SLACK_PER_PARTICLE
        );
    }

    /// A sink that keeps the defaults: it never asks for a checkpoint or a stop, so the job
    /// runs to its end in one go.
    #[test]
    fn a_sink_with_the_defaults_runs_the_job_through() {
        struct Plain(usize, usize);
        impl Sink for Plain {
            fn sample(&mut self, _: usize, _: &Observation, _: &EventCounts) {
                self.0 += 1;
            }
            fn checkpoint(&mut self, _: usize, _: Vec<u8>) {
                self.1 += 1;
            }
        }
        let s = spec();
        let mut sink = Plain(0, 0);
        let r = done(run(&s, None, &mut sink).unwrap());
        assert_eq!(
            (sink.0, r.samples),
            (s.sample_times().len(), s.sample_times().len())
        );
        assert_eq!(sink.1, 0, "checkpoints nobody asked for");
    }

    /// A checkpoint is read back as the sample it continues from, and only for its own job: the
    /// same gas under another run config (another end) is another job.
    #[test]
    fn a_checkpoint_belongs_to_its_own_job() {
        let s = spec();
        let first = stopped_after_two_checkpoints(&s);
        let (next, bytes) = first.checkpoints.last().unwrap().clone();
        assert!(next >= 2);
        assert_eq!(inspect(&s, &bytes).unwrap(), next);
        // Another end of the same job continues from it, to that end.
        let mut longer = spec();
        longer.run.t_end_t0 = 2.0;
        assert_eq!(inspect(&longer, &bytes).unwrap(), next);
        let resumed = done(run(&longer, Some(&bytes), &mut Record::default()).unwrap());
        let straight = done(run(&longer, None, &mut Record::default()).unwrap());
        assert_eq!(resumed, straight);
        // Another seed or another schedule is another job.
        let mut other = spec();
        other.params.seed += 1;
        let mut sampled = spec();
        sampled.run.schedule.per_decade = 10;
        for foreign in [other, sampled] {
            assert!(matches!(
                inspect(&foreign, &bytes),
                Err(JobError::ForeignCheckpoint)
            ));
            assert!(matches!(
                run(&foreign, Some(&bytes), &mut Record::default()),
                Err(JobError::ForeignCheckpoint)
            ));
        }
        // A state whose clock is past the next sample of the spec is refused: a checkpoint of
        // a run to 1.5 t0, resumed as a run whose schedule begins later.
        let mut late = spec();
        late.run.schedule.start_t0 = 0.011;
        assert!(matches!(
            inspect(&late, &bytes),
            Err(JobError::ForeignCheckpoint)
        ));
    }

    /// A finished run's end state extends the job: the samples, frames and results are those of
    /// a run to the later end at once, for an end that is one of the schedule's times (1.5 t0,
    /// in the band) and one that is not (1.52 t0: its own last sample is no sample of the longer
    /// run and is dropped), both films.
    #[test]
    fn an_end_state_extends_the_job_as_if_it_had_run_to_the_later_end_at_once() {
        for (end, film, on_schedule) in [
            (1.52, crate::sim::Film::Thin, false),
            (1.5, crate::sim::Film::Thick, true),
        ] {
            let mut short = spec();
            short.params.film = film;
            short.run.t_end_t0 = end;
            short.run.snapshots_t0 = vec![0.5, 2.0];
            let mut long = short.clone();
            long.run.t_end_t0 = 2.5;
            let mut straight = Record::default();
            let a = done(run(&long, None, &mut straight).unwrap());
            let mut first = Record::default();
            let s = done(run(&short, None, &mut first).unwrap());
            assert_eq!(
                inspect(&long, &s.end_state).unwrap(),
                first.samples.len() - !on_schedule as usize
            );
            let mut more = Record::default();
            let b = done(run(&long, Some(&s.end_state), &mut more).unwrap());
            assert_eq!(a, b, "{film:?}: results and end state");
            let shared = first.samples.len() - !on_schedule as usize;
            let joined: Vec<_> = first.samples[..shared]
                .iter()
                .chain(&more.samples)
                .cloned()
                .collect();
            assert_eq!(joined, straight.samples, "{film:?}: samples");
            // Frames at 0.5 t0 and at the short end from the first run, then at 2 t0 and the
            // end: with the short end's frame (kept for the shorter campaign) left out, those
            // of the straight run.
            let last = first.samples.len() - 1;
            assert_eq!(first.frames.last(), Some(&last));
            let mut frames: Vec<usize> = first.frames.clone();
            frames.retain(|&k| k != last);
            frames.extend(&more.frames);
            assert_eq!(frames, straight.frames, "{film:?}: frames");
            assert!(more.frames.len() == 2, "{film:?}: {:?}", more.frames);
            assert!(
                b.counts.total() > s.counts.total()
                    && more.samples.len() < straight.samples.len() / 2,
                "{film:?}: only the later part is simulated"
            );
        }
    }

    /// A sink that always wants a checkpoint gets one after every sample but the last (whose
    /// state is the end state), each continuing from the next sample.
    #[test]
    fn a_checkpoint_follows_every_sample_but_the_last() {
        let s = spec();
        let mut every = Record {
            always: true,
            ..Record::default()
        };
        let r = done(run(&s, None, &mut every).unwrap());
        let mut next: Vec<usize> = every.checkpoints.iter().map(|c| c.0).collect();
        next.dedup();
        assert_eq!(next, (1..r.samples).collect::<Vec<_>>());
    }

    /// A state of the job's own id is still checked against its schedule (as a state of an
    /// older schema, whose id did not hold the schedule, must be). Each case is a checkpoint at
    /// sample k, crafted: taken back to sample k - 1 (the clock at that sample's time) it
    /// resumes to the straight run's results; taken back to k - 2 its clock is past the next
    /// sample; with its last sample off the schedule but still to be taken, with its last two
    /// off it, or with its first off it, its samples leave the schedule.
    #[test]
    fn a_state_is_checked_against_the_schedule_it_continues() {
        let s = spec();
        let straight = done(run(&s, None, &mut Record::default()).unwrap());
        let first = stopped_after_two_checkpoints(&s);
        let (k, bytes) = first.checkpoints.last().unwrap().clone();
        assert!(k >= 3, "{k}");
        let crafted = |edit: &dyn Fn(&mut State)| {
            let (mut state, sim) = decode(&bytes).unwrap();
            edit(&mut state);
            encode(&state, &sim)
        };
        let back = |by: usize| {
            move |st: &mut State| {
                st.next_sample -= by;
                st.observations.truncate(st.next_sample);
                st.events.truncate(st.next_sample);
            }
        };
        let one_back = crafted(&back(1));
        assert_eq!(inspect(&s, &one_back).unwrap(), k - 1);
        let resumed = done(run(&s, Some(&one_back), &mut Record::default()).unwrap());
        assert_eq!(resumed, straight);
        let refused = |bytes: &[u8], why: &str| match inspect(&s, bytes) {
            Err(JobError::Checkpoint(m)) => assert!(m.contains(why), "{m}"),
            other => panic!(
                "expected a refusal ({why}), got {:?}",
                other.map_err(|e| e.to_string())
            ),
        };
        refused(&crafted(&back(2)), "is past the next sample");
        let off = |at: usize| move |st: &mut State| st.observations[at].t *= 1.001;
        refused(
            &crafted(&|st| {
                off(k - 1)(st);
                st.next_sample -= 1;
            }),
            &format!("leave this job's schedule at sample {} of {k}", k - 1),
        );
        refused(
            &crafted(&|st| {
                off(k - 2)(st);
                off(k - 1)(st);
            }),
            &format!("at sample {} of {k}", k - 2),
        );
        refused(&crafted(&off(0)), &format!("at sample 0 of {k}"));
    }

    /// A job whose state says it ran 10^4 times fewer events per unit time than it now does is a
    /// runaway: refused with the time and the numbers, not left to spin.
    #[test]
    fn a_run_far_beyond_its_own_history_is_refused() {
        let s = spec();
        let first = stopped_after_two_checkpoints(&s);
        let (_, bytes) = first.checkpoints.last().unwrap().clone();
        let (mut state, sim) = decode(&bytes).unwrap();
        let k = state.next_sample;
        assert!(
            k >= 3 && state.events.len() == k,
            "{k} {}",
            state.events.len()
        );
        // Resumed as it was, it finishes.
        let whole = done(run(&s, Some(&bytes), &mut Record::default()).unwrap());
        assert_eq!(whole.samples, s.sample_times().len());
        // With the history scaled down it is refused in the next interval.
        for e in state.events.iter_mut() {
            *e /= 10_000;
        }
        let crafted = encode(&state, &sim);
        match run(&s, Some(&crafted), &mut Record::default()) {
            Err(
                e @ JobError::Runaway {
                    sample, t, t_t0, ..
                },
            ) => {
                assert_eq!(sample, k);
                assert!((t_t0 - t / s.t0_theory()).abs() < 1e-12 * t_t0, "{t_t0}");
                let times = s.sample_times();
                assert!(t > times[k - 1] && t <= times[k], "{t}");
                let text = e.to_string();
                assert!(text.contains("the job's own history allows"), "{text}");
            }
            Err(e) => panic!("another error: {e}"),
            Ok(_) => panic!("the runaway finished"),
        }
    }

    #[test]
    fn the_stopping_rule_ends_a_cold_job() {
        // The same job without the rule: the first sample colder than the threshold.
        let mut full = Record::default();
        done(run(&spec(), None, &mut full).unwrap());
        let stop_at = 40.0;
        let first_cold = full
            .samples
            .iter()
            .position(|(_, o)| o.temperature < stop_at)
            .expect("the job cools below 40");
        assert!(first_cold > 0 && first_cold + 1 < full.samples.len());
        let mut s = spec();
        s.run.stop_temperature = Some(stop_at);
        let mut rec = Record::default();
        let r = done(run(&s, None, &mut rec).unwrap());
        assert!(r.stopped_early);
        // It stops at that sample, having stored it, and not one later.
        assert_eq!(r.samples, first_cold + 1);
        assert_eq!(rec.samples.len(), first_cold + 1);
        assert_eq!(rec.samples.last().unwrap().1, full.samples[first_cold].1);
        assert!(
            rec.samples[..first_cold]
                .iter()
                .all(|(_, o)| o.temperature >= stop_at)
        );
        assert_eq!(r.t_end, s.sample_times()[first_cold]);
        // Its final frame is that sample's.
        assert_eq!(rec.frames.last(), Some(&first_cold));
        // A job whose end is that very sample is not stopped early: it ran to its end.
        let mut at_end = s.clone();
        at_end.run.t_end_t0 = s.sample_times()[first_cold] / s.t0_theory();
        assert_eq!(at_end.sample_times().len(), first_cold + 1);
        let r = done(run(&at_end, None, &mut Record::default()).unwrap());
        assert_eq!(r.samples, first_cold + 1);
        assert!(!r.stopped_early);
    }
}

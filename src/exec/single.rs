//! One simulation without a store, timed: what `sweep sim` runs (for users and benchmarks).
//! The physics check of one run, `sweep check`, is the pure [`crate::campaign::check`].

use super::ExecError;
use crate::analysis::schedule::Schedule;
use crate::sim::{EventCounts, Memory, Params, Sim};
use serde::Serialize;
use std::time::Instant;

/// Which event queue a run keeps (for measurements: both pop in the same order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Queue {
    Heap,
    Calendar,
}

impl std::str::FromStr for Queue {
    type Err = String;
    fn from_str(s: &str) -> Result<Queue, String> {
        match s {
            "heap" => Ok(Queue::Heap),
            "calendar" => Ok(Queue::Calendar),
            other => Err(format!("invalid --queue {other}: heap or calendar")),
        }
    }
}

/// The simulator's cost knobs, for measurements: none changes the physics (see each setter on
/// [`Sim`]).
#[doc(hidden)]
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tuning {
    pub cell_factor: Option<f64>,
    pub resort_every: Option<f64>,
    pub list_skin: Option<f64>,
    pub queue: Option<Queue>,
}

/// What to run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOptions {
    pub params: Params,
    /// The end, in time units after the warm-up.
    pub t_end: Option<f64>,
    /// The end, in closed-form t0 after the warm-up.
    pub t_end_t0: Option<f64>,
    /// Stop after this many events.
    pub max_events: Option<u64>,
    /// Run untimed to this many t0 first; the end and the rates count from there.
    pub warmup_t0: f64,
    /// Stop at every sample of the default schedule (log-spaced plus a band around t0) rather
    /// than only at the end.
    pub sampled: bool,
    /// Check every invariant at every sample (slow).
    pub validate: bool,
    /// Threads the simulation runs on (1: the serial loop). Changes the wall time only, never a
    /// bit of the trajectory.
    pub threads: usize,
    #[doc(hidden)]
    pub tuning: Tuning,
}

impl SimOptions {
    /// A run of `params` with no end yet (give one of `t_end`, `t_end_t0`, `max_events`).
    pub fn new(params: Params) -> SimOptions {
        SimOptions {
            params,
            t_end: None,
            t_end_t0: None,
            max_events: None,
            warmup_t0: 0.0,
            sampled: false,
            validate: false,
            threads: 1,
            tuning: Tuning::default(),
        }
    }

    /// Refuses what cannot run: invalid parameters, no end, an end or warm-up that is not a
    /// positive time, knobs out of range.
    pub fn check(&self) -> Result<(), ExecError> {
        let bad = |m: String| Err(ExecError::Options(m));
        if let Err(e) = self.params.validate() {
            return bad(format!("cannot set up the simulation: {e}"));
        }
        if self.t_end.is_none() && self.t_end_t0.is_none() && self.max_events.is_none() {
            return bad("give an end: --t-end, --t-end-t0 or --max-events".into());
        }
        for (name, v) in [("--t-end", self.t_end), ("--t-end-t0", self.t_end_t0)] {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return bad(format!("invalid {name} {v}: the end time must be positive"));
            }
        }
        if !crate::sim::threads_ok(self.threads) {
            return bad(format!(
                "invalid --threads {}: give 1 to {}",
                self.threads,
                crate::sim::MAX_THREADS
            ));
        }
        if !(self.warmup_t0.is_finite() && self.warmup_t0 >= 0.0) {
            return bad(format!(
                "invalid --warmup-t0 {}: must be zero or positive",
                self.warmup_t0
            ));
        }
        if let Some(r) = self.tuning.resort_every
            && !(r.is_finite() && r >= 0.0)
        {
            return bad(format!(
                "invalid --resort-every {r}: must be zero or positive"
            ));
        }
        if let Some(s) = self.tuning.list_skin
            && !(s.is_finite() && s > 0.0)
        {
            return bad(format!("invalid --list-skin {s}: must be positive"));
        }
        Ok(())
    }
}

/// What a run did, in the units of MODEL.md; serialised, it is `sweep sim --json`'s object.
#[derive(Clone, Debug, Serialize)]
pub struct SimRun {
    pub params: Params,
    /// Events after the warm-up.
    pub events: u64,
    pub pair_events: u64,
    /// Every event since t = 0, by kind.
    pub events_by_kind: EventCounts,
    pub wall_seconds: f64,
    /// What the threads did (all zero on one thread).
    pub parallel: crate::sim::ParallelStats,
    pub cpu_seconds: f64,
    pub warmup_seconds: f64,
    pub events_per_second: f64,
    pub pair_events_per_cpu_second: f64,
    pub sim_time_per_cpu_second: f64,
    pub ruptures: u64,
    pub e_kin_initial: f64,
    pub e_kin_start: f64,
    pub e_kin_final: f64,
    pub restitution_loss: f64,
    pub t_start: f64,
    pub t_end: f64,
    pub t0_theory: f64,
    pub temperature_final: f64,
    pub bonds: usize,
    pub bytes_per_particle: f64,
    pub memory_bytes: Memory,
    pub box_side: f64,
    pub cells_per_axis: u32,
    pub cell_side: f64,
}

/// Runs one simulation: the warm-up, then to the end or the event budget, stopping at the
/// samples if asked (each one handed to `on_sample`, after the invariants were checked if
/// asked). The rates count from the warm-up's end.
pub fn simulate(
    o: &SimOptions,
    on_sample: &mut dyn FnMut(&Sim) -> Result<(), ExecError>,
) -> Result<SimRun, ExecError> {
    o.check()?;
    let params = &o.params;
    let t0 = params.t0_theory();
    let setup = Instant::now();
    let tuning = &o.tuning;
    let mut sim = match tuning.cell_factor {
        Some(f) => Sim::with_cell_factor(params, f),
        None => Sim::new(params),
    }
    .map_err(|e| ExecError::Options(format!("cannot set up the simulation: {e}")))?;
    if let Some(r) = tuning.resort_every {
        sim.set_resort_interval(r);
    }
    if let Some(q) = tuning.queue {
        sim.use_queue(q == Queue::Calendar);
    }
    if let Some(s) = tuning.list_skin {
        sim.set_list_skin(s);
    }
    sim.set_threads(o.threads);
    tracing::info!(
        seconds = setup.elapsed().as_secs_f64(),
        n = params.n,
        "initial state placed"
    );
    let e_kin_initial = sim.kinetic_energy();

    let warm = Instant::now();
    if o.warmup_t0 > 0.0 {
        sim.advance_to(o.warmup_t0 * t0);
    }
    let warmup_seconds = warm.elapsed().as_secs_f64();
    let start_t = sim.now();
    let start_counts = sim.counts();
    let e_kin_start = sim.kinetic_energy();

    let t_end = o
        .t_end
        .map(|t| start_t + t)
        .or(o.t_end_t0.map(|x| start_t + x * t0));
    let mut budget = o.max_events.unwrap_or(u64::MAX);
    // With only an event budget, sample over a long horizon until the budget runs out.
    let horizon = t_end.unwrap_or(start_t + 1e4 * t0);
    let samples: Vec<f64> = if o.sampled || o.validate {
        Schedule::default()
            .times(t0, horizon)
            .into_iter()
            .filter(|&t| t > start_t)
            .collect()
    } else {
        vec![horizon]
    };

    let cpu0 = super::clock::cpu_seconds();
    let wall = Instant::now();
    for &ts in &samples {
        budget -= sim.advance(ts, budget);
        if o.validate {
            sim.validate()
                .map_err(|what| ExecError::Invariant { t: sim.now(), what })?;
        }
        if o.sampled {
            on_sample(&sim)?;
        }
        if budget == 0 || sim.next_event_time().is_none() {
            break;
        }
    }
    let wall_seconds = wall.elapsed().as_secs_f64();
    let cpu_seconds = super::clock::cpu_seconds() - cpu0;

    let c = sim.counts();
    let events = c.total() - start_counts.total();
    let pair_events = c.pair_events() - start_counts.pair_events();
    let sim_time = sim.now() - start_t;
    let (cells, side) = sim.grid_shape();
    Ok(SimRun {
        params: params.clone(),
        events,
        pair_events,
        events_by_kind: c,
        wall_seconds,
        parallel: sim.parallel_stats(),
        cpu_seconds,
        warmup_seconds,
        events_per_second: events as f64 / wall_seconds,
        pair_events_per_cpu_second: pair_events as f64 / cpu_seconds,
        sim_time_per_cpu_second: sim_time / cpu_seconds,
        ruptures: c.ruptures,
        e_kin_initial,
        e_kin_start,
        e_kin_final: sim.kinetic_energy(),
        restitution_loss: sim.restitution_loss(),
        t_start: start_t,
        t_end: sim.now(),
        t0_theory: t0,
        temperature_final: sim.temperature(),
        bonds: sim.bond_count(),
        bytes_per_particle: sim.memory_bytes() as f64 / params.n as f64,
        memory_bytes: sim.memory(),
        box_side: sim.box_side(),
        cells_per_axis: cells[0],
        cell_side: side,
    })
}

//! The event-driven simulator of the wet granular gas (MODEL.md, "Units and parameters",
//! "Dynamics"). Pure and deterministic: this module does no I/O, knows nothing of async, SQL or
//! files, and a ([`Params`], seed) pair gives a bit-identical run on a given build and platform.
//!
//! # How it works
//! - Free flight between events; every particle carries its own clock (`Kin::t`) and is moved
//!   only when an event changes its velocity (a cell crossing only relabels its cell).
//! - Prediction (`predict.rs`, root finding in [`kinematics`]) is kept apart from execution
//!   (`execute.rs`); [`Sim::step`] pops the earliest event and hands it to one or the other.
//! - Each particle's pending events sit in its record (`record.rs`, `Pending`): its two earliest
//!   pair predictions, each validated on execution by the partner's collision counter; a
//!   *horizon*, the earliest prediction it dropped since its last full scan (a kept prediction
//!   is trusted only while it is earlier); and its next cell crossing, wall hit or sphere exit.
//!   The queue holds one key per particle, the earliest of these ([`queue::Queue`]: a 4-ary
//!   heap, or a calendar queue for large N, with one pop order).
//! - Invariant: for every pair that will next interact at time t, at least one of the two holds
//!   an event no later than t. A particle whose velocity changes re-predicts against all 27
//!   neighbour cells; a crossing scans only the 9 cells it brings into reach.
//! - In the clustered state the gas is on neighbour lists (`lists.rs`, switched in `modes.rs`):
//!   a re-prediction reads the particle's list, and a sphere exit (its list rebuilt) takes the
//!   place of cell crossings.
//! - Every particle has an external id (its index in the initial state and in every snapshot and
//!   checkpoint) and an internal index (where its record lives). Every few events per particle
//!   the records are re-sorted by cell ([`Sim::resort`]), so that neighbours in space are
//!   neighbours in memory. Ties between equal event times are broken by external id, so the
//!   trajectory does not depend on where records live: a run with re-sorting is bit-identical to
//!   one without.
//!
//! # Adding a rule
//! A new pair interaction is a new `PairKind` (`record.rs`): predict it in `predict_with` and in
//! its lanes, `predict_lanes` (`predict.rs`; a unit test holds them to the same bits), apply it
//! in `apply_pair` (`execute.rs`), count it in [`EventCounts`], and add a two-particle test in
//! `tests/suite/two_body.rs`.

mod calendar;
pub mod cells;
mod checkpoint;
mod execute;
mod init;
pub mod kinematics;
mod lists;
mod mem;
mod modes;
mod parallel;
pub mod params;
mod predict;
pub mod queue;
mod record;
mod validate;

pub use checkpoint::CheckpointError;
pub use parallel::{MAX_THREADS, ParallelStats, threads_ok};
pub use params::{Boundary, D, DE, Film, Geometry, MASS, MU, ParamError, Params};
pub use validate::Violation;

use cells::{Grid, NONE};
use kinematics::{time_to_approach, time_to_exit};
use lists::{BONDED, Lists};
use mem::Big;
use queue::Queue;
use record::{Kin, NO_EVENT, PairKind, Pending, SPHERE_EXIT, Slot, WALL_HIGH, WALL_LOW};
use serde::Serialize;

/// Hard-core collisions slower than this (normal relative speed) are elastic even when the
/// restitution is below 1, so that a bonded cluster cannot collapse inelastically into infinitely
/// many collisions in finite time (the "TC model" of inelastic hard spheres).
pub const RESTITUTION_MIN_SPEED: f64 = 1e-3;

/// An inward reflection at d_c whose normal speed is below this fraction of the relative speed is
/// lifted to it (energy kept by the tangential part), so that rounding on the sphere cannot trap
/// a grazing pair in repeated events at one instant. Counted as `grazing`.
pub const GRAZING: f64 = 1e-6;

/// Events executed so far, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct EventCounts {
    /// Hard-core collisions (thin film bond formations among them).
    pub core_collisions: u64,
    /// Bonds formed (thin film: at a core collision; thick film: at a capture through d_c).
    pub bond_formations: u64,
    /// Thick film captures at d_c (a pair event of its own; each is also a bond formation).
    pub captures: u64,
    pub ruptures: u64,
    /// Inward reflections of a bonded pair at d_c.
    pub dc_reflections: u64,
    pub wall_hits: u64,
    pub cell_crossings: u64,
    /// Exits from a neighbour-list sphere, each followed by a rebuild of the particle's list (the
    /// clustered state's counterpart of cell crossings).
    pub list_exits: u64,
    /// Pair events found stale on execution (the partner moved on) and dropped.
    pub stale: u64,
    /// Stale pops that left a particle without a kept prediction, so it rescanned its cells.
    pub rescans: u64,
    /// Inward reflections lifted off the grazing angle (see [`GRAZING`]).
    pub grazing: u64,
}

impl EventCounts {
    /// Pair events: core collisions, captures, ruptures, reflections at d_c.
    pub fn pair_events(&self) -> u64 {
        self.core_collisions + self.captures + self.ruptures + self.dc_reflections
    }
    /// Every executed event (pair events, wall hits, cell crossings, list exits; stale pops not
    /// counted).
    pub fn total(&self) -> u64 {
        self.pair_events() + self.wall_hits + self.cell_crossings + self.list_exits
    }
}

/// The simulator's memory by part, in bytes (allocated capacity, not what the allocator adds).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Memory {
    /// The particle records, the index of external ids and the simulator's own fields.
    pub records: usize,
    /// The bond lists.
    pub bonds: usize,
    /// The cell grid: a head per cell, the links of each particle, the occupancy bitmap.
    pub cells: usize,
    /// The event queue.
    pub queue: usize,
    /// The neighbour lists and their sphere centres (the clustered state only).
    pub lists: usize,
}

impl Memory {
    pub fn total(&self) -> usize {
        self.records + self.bonds + self.cells + self.queue + self.lists
    }
}

/// What one call of [`Sim::step`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// An event was executed.
    Event,
    /// A stale pair event was discarded and its particle re-predicted.
    Stale,
    /// Nothing will ever happen (no particle moves).
    Idle,
}

/// A consistent picture of the gas at one time; reading it never changes the simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    pub t: f64,
    /// Box side.
    pub l: f64,
    pub boundary: Boundary,
    /// Positions, wrapped into the box on periodic axes.
    pub r: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    /// Bonded pairs (i < j), sorted.
    pub bonds: Vec<(u32, u32)>,
}

/// The simulator.
#[derive(Clone, Debug)]
pub struct Sim {
    params: Params,
    l: f64,
    dc: f64,
    /// (d_c (1 + 1e-6))^2: no bonded pair is further apart.
    bond_reach2: f64,
    zmin: f64,
    zmax: f64,
    now: f64,
    /// Per particle: kinematics and pending events, one 128-byte aligned record (two cache lines
    /// that the prefetcher fetches together), so handling a particle costs one miss, not two.
    slots: Big<Slot>,
    /// Internal index of each external id.
    int_of: Big<u32>,
    /// Bonded partners (internal indices) of each internal index, on cells. On neighbour lists
    /// it is empty: the [`BONDED`] flags of the list entries hold the bonds (every bonded pair is
    /// listed), so the clustered state does not keep them twice. Read through `is_bonded` and
    /// `bonded_to`, which serve both.
    bonds: Vec<Vec<u32>>,
    grid: Grid,
    queue: Queue,
    counts: EventCounts,
    /// Events between re-sorts of the records (0: never), and events left until the next one.
    resort_every: u64,
    until_resort: u64,
    /// Whether the cell side follows the state of the gas ([`Sim::adapt_grid`]), and events left
    /// until the next look (counted so that looks fall on the same events after a restore).
    adaptive: bool,
    until_look: u64,
    /// Neighbour lists, in the clustered state: then the cells hold the lists' centres and there
    /// are no cell crossings.
    lists: Option<Lists>,
    /// The skin of the lists when they are next built.
    skin: f64,
    e_initial: f64,
    /// Kinetic energy removed by restitution < 1 (the only loss besides ruptures).
    e_restitution: f64,
    /// Threads an `advance` runs on (`parallel.rs`; 1: the serial loop). How a run is computed,
    /// not what: a checkpoint does not keep it.
    threads: usize,
    /// While a step is run ahead of its turn: its prediction jobs and what it changed.
    deferred: Option<parallel::Deferred>,
    pstats: ParallelStats,
}

/// Default cell side, in units of the mean interparticle distance density^(-1/3), when that is
/// wider than d_c. Chosen by measurement: see BENCHMARKS.md ("cell size").
pub const CELL_FACTOR: f64 = 0.5;

/// Default events per particle between re-sorts of the records by cell. Chosen by measurement:
/// see BENCHMARKS.md ("re-sorting").
pub const RESORT_EVENTS_PER_PARTICLE: f64 = 16.0;

/// Cell side in the clustered state, in mean interparticle distances (never below d_c): when most
/// particles are bonded, crossings are rare and small cells spare pair predictions. Chosen by
/// measurement (BENCHMARKS.md, "cell side"); 0.4 keeps the grid at 16 cells per particle.
pub const CELL_FACTOR_CLUSTERED: f64 = 0.4;

/// The gas is looked at every this many events per particle (events and stale pops, counted
/// from the start of the run) to choose the cell side.
pub const LOOK_EVENTS_PER_PARTICLE: u64 = 8;

/// The skin of the neighbour lists of the clustered state (length units; d = 4): pairs within
/// d_c + skin are listed, and a particle's list is rebuilt when it has moved skin / 2. Chosen by
/// measurement: see BENCHMARKS.md ("neighbour lists").
pub const LIST_SKIN: f64 = 1.0;

/// Bonded fractions (particles with at least one bond) above which the gas turns to neighbour
/// lists (cells of [`CELL_FACTOR_CLUSTERED`] when the box is too small for them), and below which
/// it turns back to cells of [`CELL_FACTOR`].
pub const CLUSTERED_ABOVE: f64 = 0.5;
pub const HOT_BELOW: f64 = 0.25;

impl Sim {
    /// A new simulation in its initial state (MODEL.md, "The initial state"), from parameters and seed.
    pub fn new(params: &Params) -> Result<Sim, ParamError> {
        let geo = params.validate()?;
        let (r, v) = init::initial_state(params, &geo)?;
        Ok(Self::assemble(params, geo, CELL_FACTOR, r, v, &[]))
    }

    /// As [`Sim::new`], with the cell side fixed at `factor` mean interparticle distances (but
    /// never below d_c) for the whole run instead of following the state of the gas. For
    /// measurements of the cost: the physics is the same, the last bits of a trajectory are not.
    /// A checkpoint does not keep the choice (a restored simulator adapts its grid again).
    #[doc(hidden)]
    pub fn with_cell_factor(params: &Params, factor: f64) -> Result<Sim, ParamError> {
        let geo = params.validate()?;
        let (r, v) = init::initial_state(params, &geo)?;
        let mut sim = Self::assemble(params, geo, factor, r, v, &[]);
        sim.adaptive = false;
        Ok(sim)
    }

    /// A simulation from an explicit state (for hand-built cases): `params.n` must equal the
    /// number of particles; the box side follows from `params.phi` as usual.
    pub fn from_state(
        params: &Params,
        r: Vec<[f64; 3]>,
        v: Vec<[f64; 3]>,
        bonds: &[(u32, u32)],
    ) -> Result<Sim, ParamError> {
        let geo = params.validate()?;
        let bad = |name: &'static str, value: String, why: &str| ParamError::Invalid {
            name,
            value,
            why: why.into(),
        };
        if r.len() != params.n as usize || v.len() != r.len() {
            return Err(bad(
                "n",
                params.n.to_string(),
                "does not match the number of positions and velocities",
            ));
        }
        for (i, p) in r.iter().enumerate() {
            for k in 0..3 {
                let (lo, hi) = if params.boundary.periodic(k) {
                    (0.0, geo.l)
                } else {
                    (D / 2.0, geo.l - D / 2.0)
                };
                if !(p[k] >= lo && p[k] <= hi && (p[k] < hi || !params.boundary.periodic(k))) {
                    return Err(bad(
                        "r",
                        format!("{p:?}"),
                        &format!("particle {i} lies outside the box"),
                    ));
                }
            }
        }
        for &(i, j) in bonds {
            if i == j || i.max(j) as usize >= r.len() {
                return Err(bad(
                    "bonds",
                    format!("({i}, {j})"),
                    "not a pair of distinct particles",
                ));
            }
        }
        let sim = Self::assemble(params, geo, CELL_FACTOR, r, v, bonds);
        sim.validate()
            .map_err(|e| bad("r", "(state)".into(), &e.0))?;
        Ok(sim)
    }

    fn assemble(
        params: &Params,
        geo: Geometry,
        factor: f64,
        r: Vec<[f64; 3]>,
        v: Vec<[f64; 3]>,
        bonds: &[(u32, u32)],
    ) -> Sim {
        let n = r.len();
        let mut grid = make_grid(params, &geo, factor, geo.dc);
        let mut kin = Vec::with_capacity(n);
        let mut cells = Vec::with_capacity(n);
        for i in 0..n {
            let cell = grid.cell_of(r[i]);
            grid.insert(i as u32, cell);
            cells.push(cell);
            kin.push(Kin {
                r: r[i],
                v: v[i],
                t: 0.0,
                count: 0,
                ext: i as u32,
            });
        }
        let mut bond_lists = vec![Vec::new(); n];
        for &(i, j) in bonds {
            if !bond_lists[i as usize].contains(&j) {
                bond_lists[i as usize].push(j);
                bond_lists[j as usize].push(i);
            }
        }
        let mut sim = Sim {
            params: params.clone(),
            l: geo.l,
            dc: geo.dc,
            bond_reach2: (geo.dc * (1.0 + 1e-6)).powi(2),
            zmin: D / 2.0,
            zmax: geo.l - D / 2.0,
            now: 0.0,
            slots: kin
                .into_iter()
                .zip(cells)
                .map(|(kin, cell)| Slot::new(kin, Pending::EMPTY, cell, &grid))
                .collect(),
            int_of: (0..n as u32).collect(),
            bonds: bond_lists,
            grid,
            queue: Queue::new(&vec![f64::INFINITY; n], &(0..n as u32).collect::<Vec<_>>()),
            counts: EventCounts::default(),
            resort_every: 0,
            until_resort: 0,
            adaptive: true,
            until_look: 0,
            lists: None,
            skin: LIST_SKIN,
            e_initial: 0.0,
            e_restitution: 0.0,
            threads: 1,
            deferred: None,
            pstats: ParallelStats::default(),
        };
        sim.e_initial = sim.kinetic_energy();
        for i in 0..n as u32 {
            sim.repredict(i);
        }
        // The queue was made before any event was known: its buckets follow the events now.
        sim.queue.retune();
        sim.set_resort_interval(RESORT_EVENTS_PER_PARTICLE);
        sim.start_looks();
        sim
    }

    /// Keeps the events in the 4-ary heap (`calendar = false`) or the calendar queue, until a
    /// restore, whatever N (for measurements: both pop in the same order, so the trajectory is
    /// the same to the last bit).
    #[doc(hidden)]
    pub fn use_queue(&mut self, calendar: bool) {
        let keys: Vec<f64> = self.slots.iter().map(|s| s.pend.key()).collect();
        let ext: Vec<u32> = self.slots.iter().map(|s| s.kin.ext).collect();
        self.queue = if calendar {
            Queue::calendar(&keys, &ext)
        } else {
            Queue::heap(&keys, &ext)
        };
    }

    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Current simulation time.
    pub fn now(&self) -> f64 {
        self.now
    }

    pub fn box_side(&self) -> f64 {
        self.l
    }

    pub fn counts(&self) -> EventCounts {
        self.counts
    }

    pub fn len(&self) -> usize {
        self.slots.len()
    }

    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Kinetic energy at t = 0.
    pub fn initial_energy(&self) -> f64 {
        self.e_initial
    }

    /// Kinetic energy removed by hard-core restitution below 1 so far.
    pub fn restitution_loss(&self) -> f64 {
        self.e_restitution
    }

    /// Cells per axis and cell side of the spatial index.
    pub fn grid_shape(&self) -> ([u32; 3], f64) {
        (self.grid.n, self.grid.side)
    }

    /// The records in external-id order (sums over them do not depend on re-sorting).
    fn by_ext(&self) -> impl Iterator<Item = &Slot> {
        self.int_of.iter().map(|&i| &self.slots[i as usize])
    }

    /// Total kinetic energy sum m v^2 / 2 (velocities are constant between events).
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * MASS * self.by_ext().map(|s| dot(s.kin.v, s.kin.v)).sum::<f64>()
    }

    /// Granular temperature T = (1 / 3N) sum m v^2.
    pub fn temperature(&self) -> f64 {
        2.0 * self.kinetic_energy() / (3.0 * self.slots.len() as f64)
    }

    /// Total momentum.
    pub fn momentum(&self) -> [f64; 3] {
        let mut p = [0.0; 3];
        for k in self.by_ext().map(|s| &s.kin) {
            for (pa, va) in p.iter_mut().zip(k.v) {
                *pa += MASS * va;
            }
        }
        p
    }

    /// Number of bonded pairs.
    pub fn bond_count(&self) -> usize {
        (0..self.slots.len() as u32)
            .map(|i| self.bonded_to(i).count())
            .sum::<usize>()
            / 2
    }

    /// Position of particle `i` at time `t` (not wrapped).
    #[inline]
    fn position_at(&self, i: u32, t: f64) -> [f64; 3] {
        let k = &self.slots[i as usize].kin;
        add_scaled(k.r, k.v, t - k.t)
    }

    /// The state at the current time, without changing the simulation.
    pub fn snapshot(&self) -> Snapshot {
        let mut r = Vec::with_capacity(self.slots.len());
        for &i in &self.int_of {
            let mut p = self.position_at(i, self.now);
            for (k, x) in p.iter_mut().enumerate() {
                if self.params.boundary.periodic(k) {
                    *x = x.rem_euclid(self.l);
                    if *x >= self.l {
                        *x = 0.0;
                    }
                }
            }
            r.push(p);
        }
        let ext = |i: u32| self.slots[i as usize].kin.ext;
        let mut bonds: Vec<(u32, u32)> = (0..self.slots.len() as u32)
            .flat_map(|i| self.bonded_to(i).map(move |j| (ext(i), ext(j))))
            .filter(|&(a, b)| a < b)
            .collect();
        bonds.sort_unstable();
        Snapshot {
            t: self.now,
            l: self.l,
            boundary: self.params.boundary,
            r,
            v: self.by_ext().map(|s| s.kin.v).collect(),
            bonds,
        }
    }

    /// Bytes of heap and struct memory held, over all particles.
    pub fn memory_bytes(&self) -> usize {
        self.memory().total()
    }

    /// Where the bytes of [`Sim::memory_bytes`] are held.
    pub fn memory(&self) -> Memory {
        Memory {
            records: std::mem::size_of::<Sim>()
                + self.slots.capacity() * std::mem::size_of::<Slot>()
                + self.int_of.capacity() * 4,
            bonds: self.bonds.capacity() * std::mem::size_of::<Vec<u32>>()
                + self.bonds.iter().map(|b| b.capacity() * 4).sum::<usize>(),
            cells: self.grid.heap_bytes(),
            queue: self.queue.heap_bytes(),
            lists: self.lists.as_ref().map_or(0, Lists::heap_bytes),
        }
    }

    /// Time of the next event to execute, if any.
    pub fn next_event_time(&self) -> Option<f64> {
        let (t, _) = self.queue.peek();
        t.is_finite().then_some(t)
    }

    /// Executes every event up to and including time `t`, then sets the clock to `t`.
    pub fn advance_to(&mut self, t: f64) {
        self.advance(t, u64::MAX);
    }

    /// Executes the events up to and including time `t`, at most `max_events` of them (stale pops
    /// do not count), and returns how many it executed. When all were done the clock is set to
    /// `t`; when the budget ran out first it stays at the last event.
    pub fn advance(&mut self, t: f64, max_events: u64) -> u64 {
        if self.threads > 1 {
            return self.advance_parallel(t, max_events, true);
        }
        let mut done = 0;
        while done < max_events {
            match self.next_event_time() {
                Some(te) if te <= t => {}
                _ => {
                    if t > self.now {
                        self.now = t;
                    }
                    return done;
                }
            }
            if self.step() == Step::Event {
                done += 1;
            }
        }
        if self.next_event_time().is_none_or(|te| te > t) && t > self.now {
            self.now = t;
        }
        done
    }

    /// Executes `events` events (stale pops do not count). Returns how many were executed (fewer
    /// only if nothing moves any more).
    pub fn advance_events(&mut self, events: u64) -> u64 {
        if self.threads > 1 {
            return self.advance_parallel(f64::INFINITY, events, false);
        }
        let mut done = 0;
        while done < events {
            match self.step() {
                Step::Event => done += 1,
                Step::Stale => {}
                Step::Idle => break,
            }
        }
        done
    }

    /// What [`Sim::step`] takes next, without taking it: its time, its particle and, at a pair
    /// event, its partner (slot indices, as [`Sim::cell_of`] takes them), and whether it is a
    /// stale pair event that `step` discards. For measurements of the event sequence (the
    /// parallelism bench); nothing depends on it. Slot indices hold between steps unless the
    /// records are resorted (`set_resort_interval`, off by default).
    #[doc(hidden)]
    pub fn peek_event(&self) -> Option<(f64, u32, Option<u32>, bool)> {
        let (t, i) = self.queue.peek();
        if !t.is_finite() {
            return None;
        }
        let p = &self.slots[i as usize].pend;
        if p.pair_t <= p.other_t {
            let stale = self.slots[p.partner as usize].kin.count != p.partner_count;
            Some((t, i, Some(p.partner), stale))
        } else {
            Some((t, i, None, false))
        }
    }

    /// The slot whose event is the next earliest after [`Sim::peek_event`]'s, as the queue
    /// holds them now (before that event runs and re-predicts its particles). For the
    /// parallelism bench: how often the step after next is known before the next one runs.
    #[doc(hidden)]
    pub fn peek_runner_up(&self) -> Option<u32> {
        self.queue.runner_up()
    }

    /// The coordinates of the cell that slot `i`'s particle is filed in (see
    /// [`Sim::grid_shape`] for the grid).
    #[doc(hidden)]
    pub fn cell_of(&self, i: u32) -> [u16; 3] {
        self.slots[i as usize].cc
    }

    /// Executes or discards the earliest pending event.
    pub fn step(&mut self) -> Step {
        if !self.queue.peek().0.is_finite() {
            return Step::Idle;
        }
        self.until_look -= 1;
        if self.until_look == 0 {
            self.until_look = self.look_every();
            if self.adaptive {
                self.adapt_grid();
            }
        }
        if self.resort_every > 0 {
            self.until_resort -= 1;
            if self.until_resort == 0 {
                self.resort();
                self.until_resort = self.resort_every;
            }
        }
        let (t, i) = self.queue.peek();
        if !t.is_finite() {
            return Step::Idle;
        }
        // The next event's record is most likely the runner-up's: ask for both its lines now,
        // so that the load overlaps this event's work (a hint; no value depends on it).
        if let Some(k) = self.queue.runner_up() {
            let s = &self.slots[k as usize];
            prefetch(&s.kin);
            prefetch(&s.pend);
        }
        let p = self.slots[i as usize].pend;
        // On lists, the lists and sphere centres this event will read: i's, and its partner's
        // at a pair event.
        if let Some(l) = &self.lists {
            prefetch(l.head(i));
            prefetch(&l.centre[i as usize]);
            if p.pair_t <= p.other_t {
                prefetch(l.head(p.partner));
                prefetch(&l.centre[p.partner as usize]);
            }
        }
        self.run_event(t, i, p)
    }

    /// Executes particle i's earliest pending event `p`, at time t, or discards it if stale.
    #[inline]
    fn run_event(&mut self, t: f64, i: u32, p: Pending) -> Step {
        if p.pair_t <= p.other_t {
            let j = p.partner;
            if self.slots[j as usize].kin.count != p.partner_count {
                self.stale_pop(i, p, t);
                return Step::Stale;
            }
            self.now = t;
            self.apply_pair(i, j, PairKind::from_u8(p.pair_kind).expect("pair kind"), t);
        } else {
            self.now = t;
            self.apply_single(i, p.other_kind, t);
        }
        Step::Event
    }

    /// A stale pair event of i (its partner moved on): the second kept prediction takes its
    /// place if it can be trusted, or i rescans.
    fn stale_pop(&mut self, i: u32, p: Pending, t: f64) {
        self.counts.stale += 1;
        self.now = t;
        let mut q = p;
        if q.pop_pair() {
            self.schedule(parallel::Job {
                i,
                what: parallel::Work::Ready(q),
            });
        } else {
            self.counts.rescans += 1;
            self.repredict(i);
        }
    }
}

/// The cell grid for these parameters, with cells of `factor` mean interparticle distances
/// and never narrower than `reach` (d_c for cells alone, the lists' reach on lists).
fn make_grid(params: &Params, geo: &Geometry, factor: f64, reach: f64) -> Grid {
    let periodic = [0, 1, 2].map(|k| params.boundary.periodic(k));
    let spacing = geo.density.powf(-1.0 / 3.0);
    // A hair above the reach, so that rounding of positions near a cell face never hides a
    // partner.
    let min_side = reach * (1.0 + 1e-9);
    Grid::new(
        geo.l,
        min_side,
        factor * spacing,
        periodic,
        params.n as usize,
    )
}

/// Asks for the cache line of `x` ahead of its use (a hint: it changes no value).
#[inline(always)]
pub(crate) fn prefetch<T>(x: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch never faults and reads nothing into the program; the pointer is to a
    // live value.
    unsafe {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        _mm_prefetch((x as *const T).cast::<i8>(), _MM_HINT_T0);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = x;
}

#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
fn add_scaled(a: [f64; 3], v: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] + v[0] * s, a[1] + v[1] * s, a[2] + v[2] * s]
}

//! The event-driven simulator of the wet granular gas (MODEL.md, "Units and parameters",
//! "Dynamics"). Pure and deterministic: this module does no I/O, knows nothing of async, SQL or
//! files, and a ([`Params`], seed) pair gives a bit-identical run on a given build and platform.
//!
//! # How it works
//! - Free flight between events; every particle carries its own clock (`Kin::t`) and is moved
//!   only when an event changes its velocity (a cell crossing only relabels its cell).
//! - Prediction ([`Sim::predict_pair`], root finding in [`kinematics`]) is kept apart from
//!   execution ([`Sim::step`]).
//! - One pending event per particle, kept in its [`Pending`] record: the earliest pair event
//!   (validated on execution by the partner's collision counter) and the earliest cell crossing
//!   or wall hit. The queue holds one key per particle ([`queue::Queue`]: a 4-ary heap, or a
//!   calendar queue for large N, with one pop order).
//! - Invariant: for every pair that will next interact at time t, at least one of the two holds
//!   an event no later than t. A particle whose velocity changes re-predicts against all 27
//!   neighbour cells; a crossing scans only the 9 cells it brings into reach.
//! - In the clustered state the gas is on neighbour lists ([`lists`]): a re-prediction reads the
//!   particle's list, and a sphere exit (its list rebuilt) takes the place of cell crossings.
//! - Every particle has an external id (its index in the initial state and in every snapshot and
//!   checkpoint) and an internal index (where its record lives). Every few events per particle
//!   the records are re-sorted by cell ([`Sim::resort`]), so that neighbours in space are
//!   neighbours in memory. Ties between equal event times are broken by external id, so the
//!   trajectory does not depend on where records live: a run with re-sorting is bit-identical to
//!   one without.
//!
//! # Adding a rule
//! A new pair interaction is a new [`PairKind`]: predict it in `predict_pair`, apply it in
//! `apply_pair`, count it in [`EventCounts`], and add a two-particle test in `tests/`.

mod calendar;
pub mod cells;
mod checkpoint;
mod init;
pub mod kinematics;
mod lists;
mod mem;
pub mod params;
pub mod queue;

pub use checkpoint::CheckpointError;
pub use params::{Boundary, D, DE, Film, Geometry, MASS, MU, ParamError, Params};

use cells::{Grid, NONE};
use kinematics::{time_to_approach, time_to_exit};
use lists::{BONDED, Lists};
use mem::Big;
use queue::Queue;
use serde::Serialize;

/// Hard-core collisions slower than this (normal relative speed) are elastic even when the
/// restitution is below 1, so that a bonded cluster cannot collapse inelastically into infinitely
/// many collisions in finite time (the "TC model" of inelastic hard spheres).
pub const RESTITUTION_MIN_SPEED: f64 = 1e-3;

/// An inward reflection at d_c whose normal speed is below this fraction of the relative speed is
/// lifted to it (energy kept by the tangential part), so that rounding on the sphere cannot trap
/// a grazing pair in repeated events at one instant. Counted as `grazing`.
pub const GRAZING: f64 = 1e-6;

/// Kinematic state of one particle: 64 bytes, one cache line.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub(crate) struct Kin {
    /// Position at the particle's own time `t`.
    r: [f64; 3],
    v: [f64; 3],
    t: f64,
    /// Incremented whenever the velocity changes: predictions made against an older value are stale.
    count: u32,
    /// External id: the particle's index in the initial state, snapshots and checkpoints.
    ext: u32,
}

/// Everything the event loop touches for one particle (128 bytes: checked below).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(128))]
pub(crate) struct Slot {
    kin: Kin,
    pend: Pending,
    /// Coordinates of the particle's cell.
    cc: [u16; 3],
}

const _: () = assert!(std::mem::size_of::<Slot>() == 128);

impl Slot {
    /// A particle's record, its cell coordinates derived from its cell index.
    fn new(kin: Kin, pend: Pending, cell: u32, grid: &Grid) -> Slot {
        Slot {
            kin,
            pend,
            cc: grid.coords(cell).map(|x| x as u16),
        }
    }
}

/// What a pair event does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum PairKind {
    /// Hard-core contact at d (forms a bond in the thin film model).
    Core = 0,
    /// An unbonded pair approaching through d_c (thick film model): the bond forms.
    Capture = 1,
    /// A bonded pair reaching d_c moving apart: rupture or inward reflection.
    Exit = 2,
}

impl PairKind {
    fn from_u8(x: u8) -> Option<PairKind> {
        match x {
            0 => Some(PairKind::Core),
            1 => Some(PairKind::Capture),
            2 => Some(PairKind::Exit),
            _ => None,
        }
    }
}

/// Single-particle events: `2 k + (v_k > 0)` is a cell crossing on axis k; walls follow, then
/// the exit from a neighbour-list sphere ([`lists`]).
const WALL_LOW: u8 = 6;
const WALL_HIGH: u8 = 7;
const SPHERE_EXIT: u8 = 8;
const NO_EVENT: u8 = 255;

/// The pending events of one particle: its two earliest pair predictions (so that a stale first
/// one usually falls back on the second instead of a rescan of 27 cells) and its next cell
/// crossing or wall hit.
///
/// `horizon` is the earliest time among the predictions it dropped (beyond the two kept) since
/// its last full scan. A kept prediction is the particle's true next pair event only if it is
/// earlier than the horizon: a later one (say, found by a crossing after a stale pop) may hide a
/// dropped earlier one, so then the particle rescans.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Pending {
    pair_t: f64,
    other_t: f64,
    pair2_t: f64,
    horizon: f64,
    partner: u32,
    partner_count: u32,
    partner2: u32,
    partner2_count: u32,
    pair_kind: u8,
    pair2_kind: u8,
    other_kind: u8,
}

impl Pending {
    const EMPTY: Pending = Pending {
        pair_t: f64::INFINITY,
        other_t: f64::INFINITY,
        pair2_t: f64::INFINITY,
        horizon: f64::INFINITY,
        partner: NONE,
        partner_count: 0,
        partner2: NONE,
        partner2_count: 0,
        pair_kind: NO_EVENT,
        pair2_kind: NO_EVENT,
        other_kind: NO_EVENT,
    };

    #[inline]
    fn key(&self) -> f64 {
        self.pair_t.min(self.other_t)
    }

    /// Drops the first pair prediction; the second takes its place. Returns whether the new first
    /// one can be trusted (it is earlier than everything dropped); if not, the caller rescans.
    #[inline]
    fn pop_pair(&mut self) -> bool {
        self.pair_t = self.pair2_t;
        self.partner = self.partner2;
        self.partner_count = self.partner2_count;
        self.pair_kind = self.pair2_kind;
        self.pair2_t = f64::INFINITY;
        self.partner2 = NONE;
        self.partner2_count = 0;
        self.pair2_kind = NO_EVENT;
        self.pair_t.is_finite() && self.pair_t < self.horizon
    }

    /// Keeps the two earliest of the offered predictions, ordered by (time, partner's external
    /// id: `jx` is j's, `ext` gives any other's); the time of anything dropped lowers the horizon.
    #[inline]
    fn offer(&mut self, t: f64, j: u32, jx: u32, count: u32, kind: u8, ext: impl Fn(u32) -> u32) {
        // (t, jx) before (kt, ext(k)); equal times are rare, so the lookup is too.
        let before = |kt: f64, k: u32| t < kt || (t == kt && k != NONE && jx < ext(k));
        if before(self.pair_t, self.partner) {
            if j != self.partner {
                if j != self.partner2 {
                    self.horizon = self.horizon.min(self.pair2_t);
                }
                self.pair2_t = self.pair_t;
                self.partner2 = self.partner;
                self.partner2_count = self.partner_count;
                self.pair2_kind = self.pair_kind;
            }
            self.pair_t = t;
            self.partner = j;
            self.partner_count = count;
            self.pair_kind = kind;
        } else if j == self.partner {
            // A second prediction of the kept first pair: the earlier one stands.
        } else if before(self.pair2_t, self.partner2) {
            if j != self.partner2 {
                self.horizon = self.horizon.min(self.pair2_t);
            }
            self.pair2_t = t;
            self.partner2 = j;
            self.partner2_count = count;
            self.pair2_kind = kind;
        } else if j != self.partner2 {
            self.horizon = self.horizon.min(t);
        }
    }
}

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
    /// Bonded partners (internal indices) of each internal index.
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
    /// A new simulation in its initial state (MODEL.md, "Initial state"), from parameters and seed.
    pub fn new(params: &Params) -> Result<Sim, ParamError> {
        let geo = params.validate()?;
        let (r, v) = init::initial_state(params, &geo)?;
        Ok(Self::assemble(params, geo, CELL_FACTOR, r, v, &[]))
    }

    /// As [`Sim::new`], with the cell side fixed at `factor` mean interparticle distances (but
    /// never below d_c) for the whole run instead of following the state of the gas. For
    /// measurements of the cost: the physics is the same, the last bits of a trajectory are not.
    /// A checkpoint does not keep the choice (a restored simulator adapts its grid again).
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
        sim.validate().map_err(|e| bad("r", "(state)".into(), &e))?;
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
        };
        sim.e_initial = sim.kinetic_energy();
        for i in 0..n as u32 {
            sim.repredict(i);
        }
        sim.set_resort_interval(RESORT_EVENTS_PER_PARTICLE);
        sim.start_looks();
        sim
    }

    /// Events per look at the gas, and the countdown to the next one: looks fall at the same
    /// event numbers (events and stale pops since the start) in a run and in its restored copies.
    fn look_every(&self) -> u64 {
        LOOK_EVENTS_PER_PARTICLE * self.slots.len() as u64
    }

    pub(crate) fn start_looks(&mut self) {
        let seen = self.counts.total() + self.counts.stale;
        self.until_look = self.look_every() - seen % self.look_every();
    }

    /// Chooses the spatial index from the bonded fraction (see [`CLUSTERED_ABOVE`]).
    fn adapt_grid(&mut self) {
        let bonded = self.bonds.iter().filter(|b| !b.is_empty()).count() as f64;
        let fraction = bonded / self.slots.len() as f64;
        if fraction > CLUSTERED_ABOVE {
            if self.lists.is_none() {
                if self.lists_fit() {
                    self.enter_lists();
                } else {
                    self.regrid(CELL_FACTOR_CLUSTERED);
                }
            }
        } else if fraction < HOT_BELOW {
            self.regrid(CELL_FACTOR);
        }
    }

    /// Whether the box holds MIN_CELLS cells as wide as the lists' reach.
    fn lists_fit(&self) -> bool {
        self.l / params::MIN_CELLS as f64 > lists::reach(self.dc, self.skin) * (1.0 + 1e-9)
    }

    /// Puts the gas on neighbour lists now, whatever its state (for measurements; it may turn
    /// back to cells at the next look if it is hot); false when the box is too small for them.
    pub fn use_neighbour_lists(&mut self) -> bool {
        if !self.lists_fit() {
            return false;
        }
        self.enter_lists();
        true
    }

    /// Keeps the events in the 4-ary heap (`calendar = false`) or the calendar queue, until a
    /// restore, whatever N (for measurements: both pop in the same order, so the trajectory is
    /// the same to the last bit).
    pub fn use_queue(&mut self, calendar: bool) {
        let keys: Vec<f64> = self.slots.iter().map(|s| s.pend.key()).collect();
        let ext: Vec<u32> = self.slots.iter().map(|s| s.kin.ext).collect();
        self.queue = if calendar {
            Queue::calendar(&keys, &ext)
        } else {
            Queue::heap(&keys, &ext)
        };
    }

    /// Whether the gas is on neighbour lists (the clustered state) rather than cells alone.
    pub fn uses_lists(&self) -> bool {
        self.lists.is_some()
    }

    /// Sets the skin of the neighbour lists (rebuilt now if the gas is on them). Changes the
    /// cost of a run; the physics is the same, the last bits of a trajectory are not (positions
    /// are wrapped into the box at list rebuilds). For measurements.
    pub fn set_list_skin(&mut self, skin: f64) {
        assert!(skin > 0.0, "a positive skin");
        self.skin = skin;
        if self.lists.is_some() {
            self.enter_lists();
        }
    }

    /// Moves i's position by a box side on every periodic axis where it has left the box (as
    /// a crossing of a periodic face does), so that its position now lies in [0, L).
    fn wrap_into_box(&mut self, i: u32) {
        let p = self.position_at(i, self.now);
        let k = &mut self.slots[i as usize].kin;
        for (a, &x) in p.iter().enumerate() {
            if self.grid.periodic[a] {
                if x < 0.0 {
                    k.r[a] += self.l;
                } else if x >= self.l {
                    k.r[a] -= self.l;
                }
            }
        }
    }

    /// Puts the gas on neighbour lists: every centre where its particle is now, cells as wide
    /// as the reach, every list built, every particle re-predicted.
    fn enter_lists(&mut self) {
        let n = self.slots.len();
        let mut lists = Lists::new(n, self.dc, self.skin);
        for i in 0..n as u32 {
            self.wrap_into_box(i);
            lists.centre[i as usize] = self.position_at(i, self.now);
        }
        let geo = self.params.validate().expect("parameters were validated");
        let reach = lists::reach(self.dc, self.skin);
        let mut grid = make_grid(&self.params, &geo, CELL_FACTOR_CLUSTERED, reach);
        for i in (0..n as u32).rev() {
            let cell = grid.cell_of(lists.centre[i as usize]);
            grid.insert(i, cell);
            self.slots[i as usize].cc = grid.coords(cell).map(|x| x as u16);
        }
        self.grid = grid;
        self.link_all(&mut lists);
        self.lists = Some(lists);
        for i in 0..n as u32 {
            self.repredict(i);
        }
    }

    /// Lists every pair whose centres are within reach (the cells hold the centres).
    fn link_all(&self, lists: &mut Lists) {
        for i in 0..self.slots.len() as u32 {
            for j in self.within_reach(lists, i, true) {
                lists.link(i, j, self.is_bonded(i, j));
            }
        }
    }

    /// The particles whose centres are within reach of i's (other than i; with `above`, only
    /// those of higher index), from the 27 cells around i's cell.
    fn within_reach(&self, lists: &Lists, i: u32, above: bool) -> Vec<u32> {
        let ci = lists.centre[i as usize];
        let mut found = vec![];
        self.grid
            .for_each_neighbour_cell(self.slots[i as usize].cc.map(u32::from), None, |cell| {
                let mut j = self.grid.first(cell);
                while j != NONE {
                    if j > i || (j < i && !above) {
                        let dr = self.separation(ci, lists.centre[j as usize]);
                        if dot(dr, dr) < lists.reach2 {
                            found.push(j);
                        }
                    }
                    j = self.grid.next(j);
                }
            });
        found
    }

    /// Particle i has left its sphere: its centre moves to where it is, and its list is built
    /// again. Its velocity is unchanged, so nobody else's predictions go stale.
    fn rebuild_list(&mut self, i: u32) {
        self.counts.list_exits += 1;
        self.wrap_into_box(i);
        let p = self.position_at(i, self.now);
        let mut lists = self.lists.take().expect("on neighbour lists");
        lists.unlink_all(i);
        lists.centre[i as usize] = p;
        let old = self.grid.index(self.slots[i as usize].cc.map(u32::from));
        let new = self.grid.cell_of(p);
        if new != old {
            self.grid.remove(i, old);
            self.grid.insert(i, new);
            self.slots[i as usize].cc = self.grid.coords(new).map(|x| x as u16);
        }
        for j in self.within_reach(&lists, i, false) {
            lists.link(i, j, self.is_bonded(i, j));
        }
        self.lists = Some(lists);
        self.repredict(i);
    }

    /// Re-sort the records by cell every `events_per_particle` x N events (0: never). Changes
    /// the cost of a run, never its trajectory.
    pub fn set_resort_interval(&mut self, events_per_particle: f64) {
        self.resort_every = (events_per_particle * self.slots.len() as f64).round() as u64;
        self.until_resort = self.resort_every;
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
        self.bonds.iter().map(Vec::len).sum::<usize>() / 2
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
        let mut bonds: Vec<(u32, u32)> = self
            .bonds
            .iter()
            .enumerate()
            .flat_map(|(i, b)| b.iter().map(move |&j| (ext(i as u32), ext(j))))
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
        std::mem::size_of::<Sim>()
            + self.slots.capacity() * std::mem::size_of::<Slot>()
            + self.int_of.capacity() * 4
            + self.bonds.capacity() * std::mem::size_of::<Vec<u32>>()
            + self.bonds.iter().map(|b| b.capacity() * 4).sum::<usize>()
            + self.grid.heap_bytes()
            + self.queue.heap_bytes()
            + self.lists.as_ref().map_or(0, Lists::heap_bytes)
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
        if p.pair_t <= p.other_t {
            let j = p.partner;
            if self.slots[j as usize].kin.count != p.partner_count {
                self.counts.stale += 1;
                self.now = t;
                let pend = &mut self.slots[i as usize].pend;
                if pend.pop_pair() {
                    let key = pend.key();
                    let ext = self.slots[i as usize].kin.ext;
                    self.queue.update(i, ext, key);
                } else {
                    self.counts.rescans += 1;
                    self.repredict(i);
                }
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

    #[inline]
    fn move_to(&mut self, i: u32, t: f64) {
        let k = &mut self.slots[i as usize].kin;
        k.r = add_scaled(k.r, k.v, t - k.t);
        k.t = t;
    }

    #[inline]
    fn is_bonded(&self, i: u32, j: u32) -> bool {
        self.bonds[i as usize].contains(&j)
    }

    fn bond(&mut self, i: u32, j: u32) {
        self.bonds[i as usize].push(j);
        self.bonds[j as usize].push(i);
        if let Some(l) = &mut self.lists {
            l.set_bonded(i, j, true);
        }
    }

    fn unbond(&mut self, i: u32, j: u32) {
        let bi = &mut self.bonds[i as usize];
        let p = bi
            .iter()
            .position(|&x| x == j)
            .expect("bond to break exists");
        bi.swap_remove(p);
        let bj = &mut self.bonds[j as usize];
        let p = bj
            .iter()
            .position(|&x| x == i)
            .expect("bond to break exists");
        bj.swap_remove(p);
        if let Some(l) = &mut self.lists {
            l.set_bonded(i, j, false);
        }
    }

    /// Minimum-image separation r_j - r_i of two positions at one time.
    #[inline]
    fn separation(&self, ri: [f64; 3], rj: [f64; 3]) -> [f64; 3] {
        let mut dr = [rj[0] - ri[0], rj[1] - ri[1], rj[2] - ri[2]];
        let half = 0.5 * self.l;
        for (k, x) in dr.iter_mut().enumerate() {
            if self.grid.periodic[k] {
                if *x > half {
                    *x -= self.l;
                } else if *x < -half {
                    *x += self.l;
                }
            }
        }
        dr
    }

    /// The next event of the pair (i, j) from their current trajectories: its time and kind.
    ///
    /// Both are brought to the current time, where they sit in adjacent cells: with at least 5
    /// cells per axis the minimum image is then the adjacent one, and the straight relative path
    /// to the event stays within half a box, so the image is right for the whole flight. (Taken
    /// at an older clock instead, the image can be wrong: a pair may close in by more than L/2.)
    #[inline]
    ///
    /// `ri` and `vi` are i's position at the current time and its velocity (the caller computes
    /// them once for a whole scan).
    fn predict_pair(&self, i: u32, ri: [f64; 3], vi: [f64; 3], j: u32) -> Option<(f64, PairKind)> {
        let b = &self.slots[j as usize].kin;
        let tr = self.now;
        let dr = self.separation(ri, add_scaled(b.r, b.v, tr - b.t));
        let dv = sub(b.v, vi);
        let r2 = dot(dr, dr);
        // A bonded pair is never further apart than d_c (up to rounding, far below this margin),
        // so the bond list is searched only for pairs that close.
        let bonded = r2 <= self.bond_reach2 && self.is_bonded(i, j);
        debug_assert!(bonded == self.is_bonded(i, j), "bonded pair beyond d_c");
        self.predict_with(tr, dr, dv, bonded)
    }

    /// As [`Sim::predict_pair`], with whether the pair is bonded known (from a list entry).
    #[inline]
    fn predict_known(
        &self,
        ri: [f64; 3],
        vi: [f64; 3],
        j: u32,
        bonded: bool,
    ) -> Option<(f64, PairKind)> {
        let b = &self.slots[j as usize].kin;
        let tr = self.now;
        let dr = self.separation(ri, add_scaled(b.r, b.v, tr - b.t));
        self.predict_with(tr, dr, sub(b.v, vi), bonded)
    }

    /// The next event of a pair at separation `dr` and relative velocity `dv` at time `tr`.
    #[inline]
    fn predict_with(
        &self,
        tr: f64,
        dr: [f64; 3],
        dv: [f64; 3],
        bonded: bool,
    ) -> Option<(f64, PairKind)> {
        let rv = dot(dr, dv);
        let r2 = dot(dr, dr);
        if rv >= 0.0 && !bonded {
            return None;
        }
        let v2 = dot(dv, dv);
        let (dt, kind) = if bonded {
            match time_to_approach(r2, rv, v2, D * D) {
                Some(dt) => (dt, PairKind::Core),
                None => (time_to_exit(r2, rv, v2, self.dc * self.dc)?, PairKind::Exit),
            }
        } else {
            match self.params.film {
                Film::Thin => (time_to_approach(r2, rv, v2, D * D)?, PairKind::Core),
                Film::Thick => (
                    time_to_approach(r2, rv, v2, self.dc * self.dc)?,
                    PairKind::Capture,
                ),
            }
        };
        Some((tr + dt, kind))
    }

    /// Offers the pair (i, j) to i's pending pair events (the two earliest are kept, ties to the
    /// lower id).
    #[inline]
    fn offer(&self, i: u32, ri: [f64; 3], vi: [f64; 3], j: u32, best: &mut Pending) {
        if let Some((t, kind)) = self.predict_pair(i, ri, vi, j) {
            self.keep(t, j, kind, best);
        }
    }

    /// Offers a predicted pair event with j to a particle's pending events.
    #[inline]
    fn keep(&self, t: f64, j: u32, kind: PairKind, best: &mut Pending) {
        let b = &self.slots[j as usize].kin;
        best.offer(t, j, b.ext, b.count, kind as u8, |k| {
            self.slots[k as usize].kin.ext
        });
    }

    /// Scans the cells around i (all 27, or the 9 of one face) for pair events.
    fn scan(&self, i: u32, slab: Option<(usize, i32)>, best: &mut Pending) {
        let c = self.slots[i as usize].cc.map(u32::from);
        let a = &self.slots[i as usize].kin;
        let (ri, vi) = (add_scaled(a.r, a.v, self.now - a.t), a.v);
        self.grid.for_each_neighbour_cell(c, slab, |cell| {
            let mut j = self.grid.first(cell);
            while j != NONE {
                if j != i {
                    self.offer(i, ri, vi, j, best);
                }
                j = self.grid.next(j);
            }
        });
    }

    /// Scans i's listed partners for pair events.
    fn scan_list(&self, i: u32, lists: &Lists, best: &mut Pending) {
        let a = &self.slots[i as usize].kin;
        let (ri, vi) = (add_scaled(a.r, a.v, self.now - a.t), a.v);
        for &e in &lists.nbr[i as usize] {
            let j = e & !BONDED;
            if let Some((t, kind)) = self.predict_known(ri, vi, j, e & BONDED != 0) {
                self.keep(t, j, kind, best);
            }
        }
    }

    /// On neighbour lists: the next wall hit or sphere exit of particle i.
    fn next_single_listed(&self, i: u32, lists: &Lists) -> (f64, u8) {
        let k = &self.slots[i as usize].kin;
        let mut best = (f64::INFINITY, NO_EVENT);
        if !self.grid.periodic[2] && k.v[2] != 0.0 {
            let (target, kind) = if k.v[2] > 0.0 {
                (self.zmax, WALL_HIGH)
            } else {
                (self.zmin, WALL_LOW)
            };
            best = ((k.t + (target - k.r[2]) / k.v[2]).max(self.now), kind);
        }
        let p = sub(
            add_scaled(k.r, k.v, self.now - k.t),
            lists.centre[i as usize],
        );
        if let Some(dt) = time_to_exit(dot(p, p), dot(p, k.v), dot(k.v, k.v), lists.half.powi(2)) {
            let t = self.now + dt;
            if t < best.0 {
                best = (t, SPHERE_EXIT);
            }
        }
        best
    }

    /// The next cell crossing or wall hit of particle i (on lists: wall hit or sphere exit).
    fn next_single(&self, i: u32) -> (f64, u8) {
        if let Some(lists) = &self.lists {
            return self.next_single_listed(i, lists);
        }
        let k = &self.slots[i as usize].kin;
        let c = self.slots[i as usize].cc.map(u32::from);
        let mut best = (f64::INFINITY, NO_EVENT);
        // The axis a indexes the velocity, the cell coordinates, the grid and the event kind.
        #[allow(clippy::needless_range_loop)]
        for a in 0..3 {
            let v = k.v[a];
            if v == 0.0 {
                continue;
            }
            let up = v > 0.0;
            let (target, kind) = if !self.grid.periodic[a] && up && c[a] == self.grid.n[a] - 1 {
                (self.zmax, WALL_HIGH)
            } else if !self.grid.periodic[a] && !up && c[a] == 0 {
                (self.zmin, WALL_LOW)
            } else {
                let face = if up { c[a] + 1 } else { c[a] };
                (face as f64 * self.grid.side, 2 * a as u8 + up as u8)
            };
            let t = (k.t + (target - k.r[a]) / v).max(self.now);
            if t < best.0 {
                best = (t, kind);
            }
        }
        best
    }

    /// Re-predicts every event of particle i from scratch and re-keys it in the queue.
    fn repredict(&mut self, i: u32) {
        let mut p = Pending::EMPTY;
        match &self.lists {
            Some(lists) => self.scan_list(i, lists, &mut p),
            None => self.scan(i, None, &mut p),
        }
        (p.other_t, p.other_kind) = self.next_single(i);
        self.slots[i as usize].pend = p;
        let ext = self.slots[i as usize].kin.ext;
        self.queue.update(i, ext, p.key());
    }

    fn apply_single(&mut self, i: u32, kind: u8, t: f64) {
        if kind == WALL_LOW || kind == WALL_HIGH {
            self.counts.wall_hits += 1;
            self.move_to(i, t);
            let z = if kind == WALL_LOW {
                self.zmin
            } else {
                self.zmax
            };
            let k = &mut self.slots[i as usize].kin;
            k.r[2] = z;
            k.v[2] = -k.v[2];
            k.count = k.count.wrapping_add(1);
            self.repredict(i);
            return;
        }
        if kind == SPHERE_EXIT {
            self.rebuild_list(i);
            return;
        }
        // A cell crossing: relabel the cell (wrapping the position on a periodic face), scan the
        // face of cells it brings into reach, keep the earlier of that and the pending pair event.
        self.counts.cell_crossings += 1;
        let axis = (kind / 2) as usize;
        let offset = if kind % 2 == 1 { 1 } else { -1 };
        let mut c = self.slots[i as usize].cc.map(u32::from);
        let old = self.grid.index(c);
        let n = self.grid.n[axis];
        if offset == 1 && c[axis] == n - 1 {
            c[axis] = 0;
            self.slots[i as usize].kin.r[axis] -= self.l;
        } else if offset == -1 && c[axis] == 0 {
            c[axis] = n - 1;
            self.slots[i as usize].kin.r[axis] += self.l;
        } else {
            c[axis] = (c[axis] as i32 + offset) as u32;
        }
        let new = self.grid.index(c);
        self.grid.remove(i, old);
        self.grid.insert(i, new);
        self.slots[i as usize].cc = c.map(|x| x as u16);
        let mut p = self.slots[i as usize].pend;
        self.scan(i, Some((axis, offset)), &mut p);
        (p.other_t, p.other_kind) = self.next_single(i);
        self.slots[i as usize].pend = p;
        let ext = self.slots[i as usize].kin.ext;
        self.queue.update(i, ext, p.key());
    }

    fn apply_pair(&mut self, i: u32, j: u32, kind: PairKind, t: f64) {
        self.move_to(i, t);
        self.move_to(j, t);
        let (a, b) = (self.slots[i as usize].kin, self.slots[j as usize].kin);
        let dr = self.separation(a.r, b.r);
        let dist = dot(dr, dr).sqrt();
        let nrm = [dr[0] / dist, dr[1] / dist, dr[2] / dist];
        let dv = sub(b.v, a.v);
        let vn = dot(dv, nrm);
        // The change of the normal relative speed; v_i -= dvn/2 n, v_j += dvn/2 n conserve momentum.
        let mut dvn = 0.0;
        let mut tangential_fix = None;
        match kind {
            PairKind::Core => {
                self.counts.core_collisions += 1;
                if vn < 0.0 {
                    let e = if -vn > RESTITUTION_MIN_SPEED {
                        self.params.restitution
                    } else {
                        1.0
                    };
                    dvn = -(1.0 + e) * vn;
                    self.e_restitution += 0.5 * MU * (1.0 - e * e) * vn * vn;
                }
                if self.params.film == Film::Thin && !self.is_bonded(i, j) {
                    self.bond(i, j);
                    self.counts.bond_formations += 1;
                }
            }
            PairKind::Capture => {
                self.counts.captures += 1;
                self.counts.bond_formations += 1;
                self.bond(i, j);
            }
            PairKind::Exit => {
                if vn > 0.0 && 0.5 * MU * vn * vn > DE {
                    self.counts.ruptures += 1;
                    dvn = (vn * vn - 2.0 * DE / MU).sqrt() - vn;
                    self.unbond(i, j);
                } else {
                    self.counts.dc_reflections += 1;
                    let speed = dot(dv, dv).sqrt();
                    let out = if vn > 0.0 { -vn } else { vn };
                    if out > -GRAZING * speed {
                        self.counts.grazing += 1;
                        tangential_fix = Some((vn, GRAZING * speed));
                    } else {
                        dvn = out - vn;
                    }
                }
            }
        }
        if let Some((vn, vmin)) = tangential_fix {
            // New relative velocity: -vmin along n, the tangential part scaled to keep |dv|.
            let vt = [
                dv[0] - vn * nrm[0],
                dv[1] - vn * nrm[1],
                dv[2] - vn * nrm[2],
            ];
            let vt2 = dot(vt, vt);
            let s = if vt2 > 0.0 {
                ((vt2 + vn * vn - vmin * vmin).max(0.0) / vt2).sqrt()
            } else {
                0.0
            };
            let new_dv = [
                vt[0] * s - vmin * nrm[0],
                vt[1] * s - vmin * nrm[1],
                vt[2] * s - vmin * nrm[2],
            ];
            let cm = [
                0.5 * (a.v[0] + b.v[0]),
                0.5 * (a.v[1] + b.v[1]),
                0.5 * (a.v[2] + b.v[2]),
            ];
            self.slots[i as usize].kin.v = add_scaled(cm, new_dv, -0.5);
            self.slots[j as usize].kin.v = add_scaled(cm, new_dv, 0.5);
        } else if dvn != 0.0 {
            let h = 0.5 * dvn;
            self.slots[i as usize].kin.v = add_scaled(a.v, nrm, -h);
            self.slots[j as usize].kin.v = add_scaled(b.v, nrm, h);
        }
        if kind != PairKind::Capture {
            for x in [i, j] {
                let k = &mut self.slots[x as usize].kin;
                k.count = k.count.wrapping_add(1);
            }
        }
        self.repredict(i);
        self.repredict(j);
    }

    /// Rebuilds the cell grid with cells of `factor` mean interparticle distances (never below
    /// d_c) and re-predicts every particle. Unlike [`Sim::resort`] this is part of the trajectory:
    /// predictions are made again at the current time, so later events can differ in the last
    /// bits from a run that kept its grid.
    ///
    /// On neighbour lists, the lists are dropped and the cells hold the positions again.
    pub fn regrid(&mut self, factor: f64) {
        let geo = self.params.validate().expect("parameters were validated");
        let mut grid = make_grid(&self.params, &geo, factor, geo.dc);
        if self.lists.take().is_some() {
            for i in 0..self.slots.len() as u32 {
                self.wrap_into_box(i);
            }
        } else if grid.n == self.grid.n {
            return;
        }
        for i in (0..self.slots.len() as u32).rev() {
            let cell = grid.cell_of(self.position_at(i, self.now));
            grid.insert(i, cell);
            self.slots[i as usize].cc = grid.coords(cell).map(|x| x as u16);
        }
        self.grid = grid;
        for i in 0..self.slots.len() as u32 {
            self.repredict(i);
        }
    }

    /// Rebuilds the grid as [`Sim::regrid`] does and keeps it for the rest of the run (until a
    /// restore). For measurements of the cost.
    pub fn fix_grid(&mut self, factor: f64) {
        self.regrid(factor);
        self.adaptive = false;
    }

    /// Re-sorts the particle records by cell index (x fastest), so that the records a scan of
    /// neighbouring cells reads lie close together in memory. Renames every internal index (in
    /// the records, the pending partners, the bond lists, the cell lists and the queue) and keeps
    /// the external ids; nothing of the trajectory changes.
    pub fn resort(&mut self) {
        let n = self.slots.len();
        let mut order = Vec::with_capacity(n); // new index -> old index
        for cell in 0..self.grid.cell_count() as u32 {
            if self.grid.is_occupied(cell) {
                let at = order.len();
                let mut j = self.grid.first(cell);
                while j != NONE {
                    order.push(j);
                    j = self.grid.next(j);
                }
                order[at..].sort_unstable();
            }
        }
        debug_assert_eq!(order.len(), n);
        let mut new_of_old = vec![0u32; n];
        for (new, &old) in order.iter().enumerate() {
            new_of_old[old as usize] = new as u32;
        }
        // Permute the records in place, cycle by cycle (no second copy of the 128-byte records).
        let mut done = vec![false; n];
        for start in 0..n {
            if done[start] {
                continue;
            }
            let first = self.slots[start];
            let mut at = start;
            loop {
                done[at] = true;
                let from = order[at] as usize;
                if from == start {
                    self.slots[at] = first;
                    break;
                }
                self.slots[at] = self.slots[from];
                at = from;
            }
        }
        let rename = |x: u32| {
            if x == NONE {
                NONE
            } else {
                new_of_old[x as usize]
            }
        };
        for (new, s) in self.slots.iter_mut().enumerate() {
            s.pend.partner = rename(s.pend.partner);
            s.pend.partner2 = rename(s.pend.partner2);
            self.int_of[s.kin.ext as usize] = new as u32;
        }
        if let Some(lists) = &mut self.lists {
            lists.rename(&order, &new_of_old);
        }
        let mut old_bonds = std::mem::take(&mut self.bonds);
        self.bonds = order
            .iter()
            .map(|&old| {
                let mut b = std::mem::take(&mut old_bonds[old as usize]);
                b.iter_mut().for_each(|j| *j = new_of_old[*j as usize]);
                b
            })
            .collect();
        self.grid.clear();
        for i in (0..n as u32).rev() {
            let cell = self.grid.index(self.slots[i as usize].cc.map(u32::from));
            self.grid.insert(i, cell);
        }
        self.queue.rename(&new_of_old);
    }

    /// Checks the exact invariants at the current time; an `Err` says which one broke and where.
    /// Costs O(N) with the cell grid. Meant for tests and debugging.
    pub fn validate(&self) -> Result<(), String> {
        let d2 = (D * (1.0 - 1e-9)).powi(2);
        let dc2 = (self.dc * (1.0 + 1e-9)).powi(2);
        let n = self.slots.len() as u32;
        let pos: Vec<[f64; 3]> = (0..n).map(|i| self.position_at(i, self.now)).collect();
        for i in 0..n {
            let k = &self.slots[i as usize].kin;
            if k.t > self.now {
                return Err(format!(
                    "particle {i} has clock {} after now {}",
                    k.t, self.now
                ));
            }
            // The cell label agrees with the position (on lists: with the centre, and the
            // position is in its sphere), up to rounding at a face.
            let c = self.slots[i as usize].cc.map(u32::from);
            let (held, what) = match &self.lists {
                Some(l) => (l.centre[i as usize], "centre"),
                None => (pos[i as usize], "position"),
            };
            for a in 0..3 {
                let lo = c[a] as f64 * self.grid.side;
                let tol = 1e-9 * self.grid.side;
                let clamped = |x: f64| {
                    (c[a] == 0 && x < lo) || (c[a] + 1 == self.grid.n[a] && x > lo + self.grid.side)
                };
                let outside = held[a] < lo - tol || held[a] > lo + self.grid.side + tol;
                if outside && !(self.lists.is_some() && clamped(held[a])) {
                    return Err(format!(
                        "particle {i}'s {what} {held:?} is outside its cell {c:?}"
                    ));
                }
            }
            if let Some(l) = &self.lists {
                let dr = sub(pos[i as usize], l.centre[i as usize]);
                if dot(dr, dr).sqrt() > l.half * (1.0 + 1e-9) {
                    return Err(format!(
                        "particle {i} at {:?} has left its sphere around {:?} (radius {})",
                        pos[i as usize], l.centre[i as usize], l.half
                    ));
                }
                self.validate_list(i, l)?;
            }
            if !self.grid.periodic[2]
                && (pos[i as usize][2] < self.zmin - 1e-9 || pos[i as usize][2] > self.zmax + 1e-9)
            {
                return Err(format!(
                    "particle {i} at z = {} is beyond a wall",
                    pos[i as usize][2]
                ));
            }
            for &j in &self.bonds[i as usize] {
                if !self.bonds[j as usize].contains(&i) {
                    return Err(format!("bond ({i}, {j}) is one-sided"));
                }
                let dr = self.separation(pos[i as usize], pos[j as usize]);
                if dot(dr, dr) > dc2 {
                    return Err(format!(
                        "bonded pair ({i}, {j}) at distance {} > d_c = {}",
                        dot(dr, dr).sqrt(),
                        self.dc
                    ));
                }
            }
            let mut err = None;
            self.grid.for_each_neighbour_cell(c, None, |cell| {
                let mut j = self.grid.first(cell);
                while j != NONE {
                    if j > i && err.is_none() {
                        let dr = self.separation(pos[i as usize], pos[j as usize]);
                        if dot(dr, dr) < d2 {
                            err = Some(format!(
                                "pair ({i}, {j}) overlaps: distance {} < d",
                                dot(dr, dr).sqrt()
                            ));
                        }
                    }
                    j = self.grid.next(j);
                }
            });
            if let Some(e) = err {
                return Err(e);
            }
            let p = &self.slots[i as usize].pend;
            if self.queue.key(i) != p.key() {
                return Err(format!(
                    "queue key of particle {i} is not its earliest pending event"
                ));
            }
            if p.key() < self.now {
                return Err(format!(
                    "particle {i} has a pending event at {} before now {}",
                    p.key(),
                    self.now
                ));
            }
        }
        Ok(())
    }
}

impl Sim {
    /// Particle i's list holds exactly the particles whose centres are within reach, and each of
    /// them lists i.
    fn validate_list(&self, i: u32, l: &Lists) -> Result<(), String> {
        let mut want = self.within_reach(l, i, false);
        let entries = &l.nbr[i as usize];
        if let Some(&e) = entries
            .iter()
            .find(|&&e| (e & BONDED != 0) != self.is_bonded(i, e & !BONDED))
        {
            return Err(format!(
                "particle {i}'s list marks {} bonded: {}, but the bond lists say {}",
                e & !BONDED,
                e & BONDED != 0,
                self.is_bonded(i, e & !BONDED)
            ));
        }
        let mut have: Vec<u32> = entries.iter().map(|e| e & !BONDED).collect();
        want.sort_unstable();
        have.sort_unstable();
        if want != have {
            return Err(format!(
                "particle {i} lists {have:?}, but the centres within reach are {want:?}"
            ));
        }
        if let Some(&j) = have
            .iter()
            .find(|&&j| !l.nbr[j as usize].iter().any(|&e| e & !BONDED == i))
        {
            return Err(format!("particle {i} lists {j}, which does not list it"));
        }
        Ok(())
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

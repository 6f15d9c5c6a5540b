//! One simulation on several threads, with the serial trajectory to the last bit.
//!
//! # Why the order is the serial one
//! A step of the serial loop ([`Sim::step`]) pops the earliest event, applies it to its one or
//! two particles (the part that must stay in event order: cheap), then predicts their next
//! events (scans of the cells or lists around them: the costly part) and re-keys them in the
//! queue. Only those particles' keys change. So while step k's predictions are still being
//! made, the step after it is already known to be the earliest queue entry other than step k's
//! particles, unless one of their new keys comes earlier (measured: under 2 steps in 10^4 of
//! the hot gas).
//!
//! Here one thread, the *runner*, takes the steps in event order: it picks the next step that
//! way ([`Queue::earliest_excluding`]), applies it, and hands its predictions to *helper*
//! threads as a task in a ring. Up to [`DEPTH`] steps are in flight. Tasks come back and are
//! committed in step order: the predictions written into the records and the queue re-keyed,
//! exactly as the serial step would have done. At each commit the runner checks the steps run
//! ahead: each must still be earlier than every key just committed. If one is not, it and the
//! steps after it are undone (their particles' records, the grid, the bond and the counters
//! restored from what was saved before each ran) and taken again in the right order.
//!
//! A prediction is computed at its event's own time from the records within its reach, so a
//! helper's prediction has the serial bits as long as nothing within reach changed between its
//! step and the moment it runs. The runner guarantees that: it runs a step ahead only if its
//! particles' cells (and, for a cell crossing, the cell it enters) are two or more cells from
//! the cell of every particle whose task is in flight. The cells are at least d_c wide, and on
//! neighbour lists as wide as the lists' reach, so everything a task reads (cells, lists,
//! records, bonds) is out of the runner's way.
//!
//! # Who reads and writes what
//! - The runner alone writes: records, cells, bonds and lists, the queue, counters and clock.
//! - A helper reads the records, cells, lists and bonds within reach of its task's particles
//!   and writes only its task's results.
//! - What would change anything global waits until nothing is in flight, then runs serially:
//!   looking at the gas (which may regrid or enter lists), re-sorting, a sphere exit (it
//!   relinks the lists of its neighbours), and the end of an `advance`.
//! - A checkpoint is taken between calls, with nothing in flight: it does not depend on K.
//!
//! # What is left serial, and what it costs
//! The queue, the cells and the apply part of every step stay on the runner: measured at
//! 59 % (hot) and 41 % (clustered) of a serial step's CPU, they cap the speedup of this scheme
//! at about 1.7 and 2.4 (BENCHMARKS.md, "The parallelism in the serial trajectory"), whatever K.

use super::*;
use std::cell::UnsafeCell;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// What a prediction job does: all of a particle's events from scratch, a cell crossing's
/// scan of the cells it brings into reach (axis, direction, the events it kept), or nothing
/// (a stale pair event's second prediction, already made).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Work {
    Full,
    Face(u8, i8, Pending),
    Ready(Pending),
}

/// A particle's prediction, made after its event ran (`Sim::predict_job`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Job {
    pub(super) i: u32,
    pub(super) what: Work,
}

/// A cell crossing's change of the grid: i moved from `old` to `new`, and was between `links`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct GridUndo {
    pub(super) i: u32,
    pub(super) old: u32,
    pub(super) new: u32,
    pub(super) links: (u32, u32),
}

/// A step's change of the bonds: formed, or broken (with where each partner was in the other's
/// bond list, on cells).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum BondUndo {
    None,
    Formed(u32, u32),
    Broken(u32, u32, u32, u32),
}

/// What a step run ahead did besides its particles' records: its prediction jobs (filed
/// instead of run) and its change of the grid and the bonds (to undo it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Deferred {
    jobs: [Job; 2],
    n: usize,
    pub(super) grid: Option<GridUndo>,
    pub(super) bond: BondUndo,
}

impl Deferred {
    const EMPTY: Deferred = Deferred {
        jobs: [Job {
            i: NONE,
            what: Work::Full,
        }; 2],
        n: 0,
        grid: None,
        bond: BondUndo::None,
    };

    #[inline]
    pub(super) fn push(&mut self, job: Job) {
        self.jobs[self.n] = job;
        self.n += 1;
    }
}

/// The most threads one simulation runs on.
pub const MAX_THREADS: usize = 256;

/// Whether one simulation can run on `threads` threads: 1 to [`MAX_THREADS`]. Every command
/// and file that takes a thread count checks it with this.
pub fn threads_ok(threads: usize) -> bool {
    (1..=MAX_THREADS).contains(&threads)
}

/// Steps in flight at most.
pub const DEPTH: usize = 6;
/// Places in the ring. A task's place is reused `RING` tasks later, so the tasks of the steps
/// in flight must span fewer than `RING` numbers: they do not always follow each other, since
/// an undone step's task number is not given out again (`Sim::pipeline` waits when they would
/// span more).
const RING: usize = 16;

/// A step's predictions, handed to the helpers; the results on lines of their own, so that
/// the runner writing the next jobs and a helper writing results do not share a line.
#[derive(Clone, Copy)]
#[repr(C)]
struct Task {
    now: f64,
    jobs: [Job; 2],
    n: usize,
    out: Results,
}

#[derive(Clone, Copy)]
#[repr(C, align(128))]
struct Results([Pending; 2]);

#[repr(C, align(128))]
struct Place {
    task: UnsafeCell<Task>,
    /// The number of the last task done here, plus one.
    done: Counter,
}

#[repr(align(128))]
struct Counter(AtomicU64);

/// What the runner and the helpers share while a call of `advance` runs on several threads.
struct Ring {
    places: Vec<Place>,
    /// Tasks posted, and tasks taken by a thread, so far.
    posted: Counter,
    taken: Counter,
    stop: AtomicBool,
    sim: *const Sim,
}

// SAFETY: the ring hands tasks between threads through `posted`, `taken` and each place's
// `done` (release on the writing side, acquire on the reading side), so a task is written by one
// thread at a time. `sim` is read by helpers only as the module's documentation says: records
// within reach of a task, which the runner does not write while that task is in flight.
unsafe impl Sync for Ring {}

/// Counts of what happened on the way, for the bench (`Sim::parallel_stats`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ParallelStats {
    /// Steps taken through the pipeline (run ahead or not) and steps run serially (a global
    /// change, a sphere exit, or nothing else to do).
    pub piped: u64,
    pub serial: u64,
    /// Steps run ahead of the ones in flight.
    pub ahead: u64,
    /// Steps undone because an earlier step's new event came first.
    pub undone: u64,
    /// Times the next step had to wait for the steps in flight: within reach of one of them,
    /// its partner in flight, not found in the queue's top, or a global change due.
    pub waits_reach: u64,
    pub waits_partner: u64,
    pub waits_queue: u64,
    pub waits_global: u64,
    /// Tasks done by the runner itself while it waited, and by the helpers.
    pub tasks_runner: u64,
    pub tasks_helpers: u64,
}

/// A step in flight.
struct Flight {
    /// Its task in the ring, if it posted one.
    seq: Option<u64>,
    /// Its jobs (their results are the task's, or made at once: see `post`).
    jobs: [Job; 2],
    nj: usize,
    parts: [u32; 2],
    np: usize,
    /// The queue entry it was taken at (for the check against later commits).
    entry: u128,
    event: bool,
    /// The records of its particles, and the simulator's counters, before it ran.
    saved: [Slot; 2],
    counts: EventCounts,
    e_restitution: f64,
    now: f64,
    until_look: u64,
    until_resort: u64,
    grid: Option<GridUndo>,
    bond: BondUndo,
    /// The time its predictions are made at (its event's).
    at: f64,
}

impl Ring {
    fn new(sim: *const Sim) -> Ring {
        let empty = Task {
            now: 0.0,
            jobs: Deferred::EMPTY.jobs,
            n: 0,
            out: Results([Pending::EMPTY; 2]),
        };
        Ring {
            places: (0..RING)
                .map(|_| Place {
                    task: UnsafeCell::new(empty),
                    done: Counter(AtomicU64::new(0)),
                })
                .collect(),
            posted: Counter(AtomicU64::new(0)),
            taken: Counter(AtomicU64::new(0)),
            stop: AtomicBool::new(false),
            sim,
        }
    }

    /// Takes and does one posted task, if one is waiting; returns whether it did.
    fn help_once(&self) -> bool {
        let t = self.taken.0.load(Ordering::Relaxed);
        if t >= self.posted.0.load(Ordering::Acquire) {
            return false;
        }
        if self
            .taken
            .0
            .compare_exchange_weak(t, t + 1, Ordering::AcqRel, Ordering::Relaxed)
            .is_err()
        {
            return false;
        }
        let place = &self.places[t as usize % RING];
        // SAFETY: task t was written before `posted` passed it (acquire above), and this
        // thread alone took it; the runner reads it again only after `done` says so.
        let task = unsafe { &mut *place.task.get() };
        // SAFETY: see the module's documentation: the records this task reads are not written
        // while it is in flight.
        let sim = unsafe { &*self.sim };
        #[cfg(debug_assertions)]
        super::predict::SPECULATING.with(|s| s.set(true));
        for k in 0..task.n {
            task.out.0[k] = sim.predict_job(&task.jobs[k], task.now);
        }
        #[cfg(debug_assertions)]
        super::predict::SPECULATING.with(|s| s.set(false));
        place.done.0.store(t + 1, Ordering::Release);
        true
    }

    /// A helper's loop: tasks as they come, until told to stop.
    fn help(&self) -> u64 {
        let mut done = 0;
        let mut idle = 0u32;
        loop {
            if self.help_once() {
                done += 1;
                idle = 0;
            } else if self.stop.load(Ordering::Acquire) {
                return done;
            } else {
                idle = backoff(idle);
            }
        }
    }

    fn is_done(&self, seq: Option<u64>) -> bool {
        seq.is_none_or(|s| {
            self.places[s as usize % RING]
                .done
                .0
                .load(Ordering::Acquire)
                > s
        })
    }
}

/// Sets a flag when dropped.
struct StopOnDrop<'a>(&'a AtomicBool);

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
    }
}

/// Spins a while, then yields (the threads may outnumber the cores).
#[inline]
fn backoff(idle: u32) -> u32 {
    if idle < 256 {
        std::hint::spin_loop();
    } else {
        std::thread::yield_now();
    }
    idle.saturating_add(1)
}

/// Why the next step cannot be run ahead now.
enum Wait {
    Reach,
    Partner,
    Queue,
    Global,
    /// Not a step for the pipeline at all: the caller runs it serially or stops.
    Out,
}

impl Sim {
    /// Runs on `threads` threads from now on (1: the serial loop). The trajectory is the same
    /// to the last bit for every value; only the wall time differs.
    pub fn set_threads(&mut self, threads: usize) {
        self.threads = threads.max(1);
    }

    pub fn threads(&self) -> usize {
        self.threads
    }

    /// What the pipeline did so far (see [`ParallelStats`]).
    pub fn parallel_stats(&self) -> ParallelStats {
        self.pstats
    }

    /// [`Sim::advance`] on `self.threads` threads.
    /// With `set_clock`, the clock is set to `t` at the end as [`Sim::advance`] sets it.
    pub(super) fn advance_parallel(&mut self, t: f64, max_events: u64, set_clock: bool) -> u64 {
        let ring = Ring::new(self);
        let helpers = self.threads - 1;
        let mut done = 0;
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..helpers).map(|_| s.spawn(|| ring.help())).collect();
            // The helpers stop however the runner leaves (a panic too: the scope would wait
            // for them forever otherwise).
            let _stop = StopOnDrop(&ring.stop);
            loop {
                done += self.pipeline(&ring, t, max_events - done);
                if done >= max_events {
                    break;
                }
                match self.next_event_time() {
                    Some(te) if te <= t => {}
                    _ => break,
                }
                // What the pipeline does not take, taken as the serial loop takes it.
                self.pstats.serial += 1;
                if self.step() == Step::Event {
                    done += 1;
                }
            }
            ring.stop.store(true, Ordering::Release);
            for h in handles {
                self.pstats.tasks_helpers += h.join().expect("a helper thread panicked");
            }
        });
        if set_clock && self.next_event_time().is_none_or(|te| te > t) && t > self.now {
            self.now = t;
        }
        done
    }

    /// Takes steps through the pipeline until the next one is not for it; returns the events
    /// executed, with nothing left in flight.
    fn pipeline(&mut self, ring: &Ring, t_end: f64, budget: u64) -> u64 {
        let mut flights: VecDeque<Flight> = VecDeque::with_capacity(DEPTH);
        let mut done = 0u64;
        // The earliest queue entry past every step in flight, when known.
        let mut next: Option<u128> = None;
        loop {
            // The first step in flight lands as soon as its task is done: the sooner its
            // particles are free, the fewer steps wait for them.
            if flights.front().is_some_and(|f| ring.is_done(f.seq)) {
                done -= self.land(ring, &mut flights, &mut next);
                continue;
            }
            let span = flights
                .iter()
                .find_map(|f| f.seq)
                .map_or(0, |s| ring.posted.0.load(Ordering::Relaxed) - s);
            if flights.len() == DEPTH || span as usize >= RING {
                self.wait_front(ring, &flights);
                done -= self.land(ring, &mut flights, &mut next);
                continue;
            }
            if done >= budget {
                break;
            }
            match self.launch(ring, &flights, t_end, &mut next) {
                Ok(f) => {
                    done += f.event as u64;
                    flights.push_back(f);
                }
                Err(why) => {
                    if flights.is_empty() {
                        break;
                    }
                    match why {
                        Wait::Reach => self.pstats.waits_reach += 1,
                        Wait::Partner => self.pstats.waits_partner += 1,
                        Wait::Queue => self.pstats.waits_queue += 1,
                        Wait::Global => self.pstats.waits_global += 1,
                        Wait::Out => {}
                    }
                    self.wait_front(ring, &flights);
                    done -= self.land(ring, &mut flights, &mut next);
                }
            }
        }
        while !flights.is_empty() {
            self.wait_front(ring, &flights);
            done -= self.land(ring, &mut flights, &mut next);
        }
        done
    }

    /// Waits for the first step in flight, doing posted tasks meanwhile.
    fn wait_front(&mut self, ring: &Ring, flights: &VecDeque<Flight>) {
        let seq = flights.front().expect("a step in flight").seq;
        let mut idle = 0;
        while !ring.is_done(seq) {
            if ring.help_once() {
                self.pstats.tasks_runner += 1;
            } else {
                idle = backoff(idle);
            }
        }
    }

    /// Picks the step after the ones in flight, runs it, and posts its predictions.
    fn launch(
        &mut self,
        ring: &Ring,
        flights: &VecDeque<Flight>,
        t_end: f64,
        next: &mut Option<u128>,
    ) -> Result<Flight, Wait> {
        let global = self.until_look == 1 || (self.resort_every > 0 && self.until_resort == 1);
        if global {
            return Err(if flights.is_empty() {
                Wait::Out
            } else {
                Wait::Global
            });
        }
        let mut skip = [NONE; 2 * DEPTH];
        for (k, f) in flights.iter().enumerate() {
            skip[2 * k..2 * k + 2].copy_from_slice(&f.parts);
        }
        let skip = &skip[..2 * flights.len()];
        let entry = match next.or_else(|| self.queue.earliest_excluding(skip)) {
            Some(e) => e,
            None if flights.is_empty() => return Err(Wait::Out),
            None => return Err(Wait::Queue),
        };
        let (t, i) = (queue::time_of(entry), queue::int_of(entry));
        if !(t <= t_end) {
            return Err(if flights.is_empty() {
                Wait::Out
            } else {
                Wait::Queue
            });
        }
        let p = self.slots[i as usize].pend;
        let pair = p.pair_t <= p.other_t;
        let mut parts = [i, NONE];
        let mut np = 1;
        // The cells this step writes: its particles' (kinematics, and a bond), and the cell a
        // crossing enters.
        let mut writes = [[0u16; 3]; 2];
        let mut nw = 0;
        if pair {
            let j = p.partner;
            if skip.contains(&j) {
                return Err(Wait::Partner);
            }
            if self.slots[j as usize].kin.count == p.partner_count {
                parts[1] = j;
                np = 2;
                writes = [self.slots[i as usize].cc, self.slots[j as usize].cc];
                nw = 2;
            }
        } else if p.other_kind == SPHERE_EXIT {
            return Err(if flights.is_empty() {
                Wait::Out
            } else {
                Wait::Global
            });
        } else {
            let c = self.slots[i as usize].cc;
            writes[0] = c;
            nw = 1;
            if p.other_kind < WALL_LOW {
                let axis = (p.other_kind / 2) as usize;
                let n = self.grid.n[axis] as u16;
                let mut d = c;
                d[axis] = if p.other_kind % 2 == 1 {
                    (c[axis] + 1) % n
                } else {
                    (c[axis] + n - 1) % n
                };
                writes[1] = d;
                nw = 2;
            }
        }
        for f in flights {
            for r in &f.parts[..f.np] {
                let rc = self.slots[*r as usize].cc;
                if writes[..nw].iter().any(|&w| self.near(w, rc)) {
                    return Err(Wait::Reach);
                }
            }
        }
        let mut f = Flight {
            seq: None,
            jobs: Deferred::EMPTY.jobs,
            nj: 0,
            parts,
            np,
            entry,
            event: true,
            saved: [self.slots[i as usize]; 2],
            counts: self.counts,
            e_restitution: self.e_restitution,
            now: self.now,
            until_look: self.until_look,
            until_resort: self.until_resort,
            grid: None,
            bond: BondUndo::None,
            at: t,
        };
        if np == 2 {
            f.saved[1] = self.slots[parts[1] as usize];
        }
        self.until_look -= 1;
        if self.resort_every > 0 {
            self.until_resort -= 1;
        }
        self.deferred = Some(Deferred::EMPTY);
        f.event = self.run_event(t, i, p) == Step::Event;
        let d = self.deferred.take().expect("the step's jobs");
        (f.grid, f.bond) = (d.grid, d.bond);
        self.pstats.piped += 1;
        if !flights.is_empty() {
            self.pstats.ahead += 1;
        }
        f.seq = self.post(ring, &d);
        (f.jobs, f.nj) = (d.jobs, d.n);
        // The step after this one is most likely the earliest entry past it: its record asked
        // for now, to arrive while this step's predictions are made (a hint; no value
        // depends on it).
        let mut skip_next = [NONE; 2 * DEPTH + 2];
        skip_next[..skip.len()].copy_from_slice(skip);
        skip_next[skip.len()..skip.len() + 2].copy_from_slice(&f.parts);
        *next = self.queue.earliest_excluding(&skip_next[..skip.len() + 2]);
        if let Some(e) = *next {
            let s = &self.slots[queue::int_of(e) as usize];
            prefetch(&s.kin);
            prefetch(&s.pend);
        }
        Ok(f)
    }

    /// Posts a step's jobs as the ring's next task and returns its number; jobs with nothing
    /// to predict (a stale event's second prediction) are done here, and nothing is posted.
    fn post(&mut self, ring: &Ring, d: &Deferred) -> Option<u64> {
        if d.jobs[..d.n]
            .iter()
            .all(|j| matches!(j.what, Work::Ready(_)))
        {
            return None;
        }
        let seq = ring.posted.0.load(Ordering::Relaxed);
        let place = &ring.places[seq as usize % RING];
        // SAFETY: the place's last task, seq - RING, was landed (the tasks in flight span fewer
        // than RING numbers: `Sim::pipeline`), so no other thread touches it until `posted`
        // passes seq.
        let task = unsafe { &mut *place.task.get() };
        task.now = self.now;
        task.jobs = d.jobs;
        task.n = d.n;
        ring.posted.0.store(seq + 1, Ordering::Release);
        Some(seq)
    }

    /// Commits the first step in flight; undoes the steps after it if one of its new events
    /// comes before them. Returns the events undone.
    ///
    /// `next`, the earliest entry past the steps in flight, is kept up to date: the landed
    /// step's new entries join it, and after an undo it is unknown.
    fn land(
        &mut self,
        ring: &Ring,
        flights: &mut VecDeque<Flight>,
        next: &mut Option<u128>,
    ) -> u64 {
        let f = flights.pop_front().expect("a step in flight");
        let out = match f.seq {
            Some(seq) => {
                // SAFETY: `done` passed seq (acquire), so the task's results are written and
                // no thread touches the place until it is posted again.
                let task = unsafe { &*ring.places[seq as usize % RING].task.get() };
                debug_assert!(
                    task.jobs == f.jobs && task.now == f.at,
                    "task {seq} is another step's"
                );
                task.out.0
            }
            None => f.jobs.map(|j| match j.what {
                Work::Ready(p) => p,
                _ => Pending::EMPTY,
            }),
        };
        // In debug builds (the test suite): the step was the earliest, and each prediction is
        // what the serial step makes (nothing within reach changed while it was in flight).
        debug_assert_eq!(
            self.queue.peek(),
            (queue::time_of(f.entry), queue::int_of(f.entry))
        );
        #[cfg(debug_assertions)]
        for (job, &p) in f.jobs[..f.nj].iter().zip(&out) {
            assert_eq!(
                self.predict_job(job, f.at),
                p,
                "particle {}'s prediction",
                job.i
            );
        }
        let mut first = u128::MAX;
        for (job, &p) in f.jobs[..f.nj].iter().zip(&out) {
            self.commit(job.i, p);
            let ext = self.slots[job.i as usize].kin.ext;
            first = first.min(queue::entry(p.key(), ext, job.i));
        }
        *next = next.map(|e| e.min(first));
        let Some(bad) = flights.iter().position(|g| g.entry > first) else {
            return 0;
        };
        *next = None;
        // Every task after `bad` may still be read by a helper: all done before anything is
        // undone.
        let mut idle = 0;
        while flights.iter().any(|g| !ring.is_done(g.seq)) {
            if ring.help_once() {
                self.pstats.tasks_runner += 1;
            } else {
                idle = backoff(idle);
            }
        }
        let mut undone = 0;
        while flights.len() > bad {
            let g = flights.pop_back().expect("a step to undo");
            self.undo(&g);
            undone += g.event as u64;
            self.pstats.undone += 1;
        }
        undone
    }

    /// Puts back what a step run ahead changed.
    fn undo(&mut self, f: &Flight) {
        if let Some(g) = f.grid {
            self.grid.remove(g.i, g.new);
            self.grid.restore(g.i, g.old, g.links);
        }
        self.undo_bond(f.bond);
        for k in 0..f.np {
            self.slots[f.parts[k] as usize] = f.saved[k];
        }
        self.counts = f.counts;
        self.e_restitution = f.e_restitution;
        self.now = f.now;
        self.until_look = f.until_look;
        self.until_resort = f.until_resort;
    }

    /// Whether two cells are within one cell of each other on every axis (across a periodic face
    /// too).
    #[inline]
    fn near(&self, a: [u16; 3], b: [u16; 3]) -> bool {
        (0..3).all(|k| {
            let d = a[k].abs_diff(b[k]);
            d <= 1 || (self.grid.periodic[k] && d + 1 >= self.grid.n[k] as u16)
        })
    }
}

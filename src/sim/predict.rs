//! Prediction: when each pair next interacts (`predict_pair`, root finding in
//! [`super::kinematics`]) and when a particle next crosses a cell face, hits a wall or leaves its
//! list sphere (`next_single`); a particle's pending events are made again in `repredict`.
//! Nothing here changes the trajectory: it only fills [`Pending`] records.
//!
//! On neighbour lists (the clustered state) pairs are predicted [`LANES`] at a time
//! (`scan_list`, `predict_lanes`): the partners' states gathered into small arrays and every
//! root computed without branches, so that the square roots and divisions of several pairs
//! overlap in SIMD registers. Each lane does the operations of the scalar rules
//! (`predict_with`) in their order, without fused multiply-adds, and IEEE square root and
//! division are correctly rounded: the lanes give the scalar bits (tested). The cell scans of the
//! hot gas stay scalar: there half the candidates recede and leave before any root, and the
//! lanes measured slower.

use super::parallel::{Job, Work};
use super::*;

// A task made ahead of a step that it will be undone for may see a neighbour carried past its
// next event (one of the steps in flight, whose new predictions are not committed yet), and so a
// bonded pair beyond d_c. Its predictions are never used: the step is undone when the one
// before it lands. So the debug check of a bond's reach holds for the predictions the runner
// makes and checks when a step lands (`Sim::land`), not for the tasks themselves.
#[cfg(debug_assertions)]
thread_local! {
    pub(super) static SPECULATING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether this thread is making a task's predictions (debug builds; always false otherwise).
#[inline]
fn speculating() -> bool {
    #[cfg(debug_assertions)]
    return SPECULATING.with(|s| s.get());
    #[cfg(not(debug_assertions))]
    false
}

impl Sim {
    /// Minimum-image separation r_j - r_i of two positions at one time.
    #[inline]
    pub(super) fn separation(&self, ri: [f64; 3], rj: [f64; 3]) -> [f64; 3] {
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
    ///
    /// `ri` and `vi` are i's position at the time `tr` and its velocity (the caller computes
    /// them once for a whole scan).
    #[inline]
    pub(super) fn predict_pair(
        &self,
        i: u32,
        ri: [f64; 3],
        vi: [f64; 3],
        j: u32,
        tr: f64,
    ) -> Option<(f64, PairKind)> {
        let b = &self.slots[j as usize].kin;
        let dr = self.separation(ri, add_scaled(b.r, b.v, tr - b.t));
        let dv = sub(b.v, vi);
        let r2 = dot(dr, dr);
        // A bonded pair is never further apart than d_c (up to rounding, far below this margin),
        // so the bond list is searched only for pairs that close.
        let bonded = r2 <= self.bond_reach2 && self.is_bonded(i, j);
        debug_assert!(
            bonded == self.is_bonded(i, j) || speculating(),
            "bonded pair beyond d_c"
        );
        self.predict_with(tr, dr, dv, bonded)
    }

    /// The next event of a pair at separation `dr` and relative velocity `dv` at time `tr`.
    #[inline]
    pub(super) fn predict_with(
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
    pub(super) fn offer(
        &self,
        i: u32,
        ri: [f64; 3],
        vi: [f64; 3],
        j: u32,
        now: f64,
        best: &mut Pending,
    ) {
        if let Some((t, kind)) = self.predict_pair(i, ri, vi, j, now) {
            self.keep(t, j, kind, best);
        }
    }

    /// Offers a predicted pair event with j to a particle's pending events.
    #[inline]
    pub(super) fn keep(&self, t: f64, j: u32, kind: PairKind, best: &mut Pending) {
        let b = &self.slots[j as usize].kin;
        best.offer(t, j, b.ext, b.count, kind as u8, |k| {
            self.slots[k as usize].kin.ext
        });
    }

    /// Scans the cells around i (all 27, or the 9 of one face) for pair events.
    pub(super) fn scan(&self, i: u32, slab: Option<(usize, i32)>, now: f64, best: &mut Pending) {
        let c = self.slots[i as usize].cc.map(u32::from);
        let a = &self.slots[i as usize].kin;
        let (ri, vi) = (add_scaled(a.r, a.v, now - a.t), a.v);
        self.grid.for_each_neighbour_cell(c, slab, |cell| {
            let mut j = self.grid.first(cell);
            while j != NONE {
                if j != i {
                    self.offer(i, ri, vi, j, now, best);
                }
                j = self.grid.next(j);
            }
        });
    }

    /// Scans i's listed partners for pair events, [`LANES`] partners at a time: their states are
    /// gathered into lanes, predicted without branches ([`predict_lanes`], the same operations
    /// in the same order as [`Sim::predict_with`], so the same bits), then offered in list order.
    pub(super) fn scan_list(&self, i: u32, lists: &Lists, now: f64, best: &mut Pending) {
        let a = &self.slots[i as usize].kin;
        let (ri, vi) = (add_scaled(a.r, a.v, now - a.t), a.v);
        let nbr = lists.of(i);
        let well = Well {
            core2: D * D,
            dc2: self.dc * self.dc,
            thin: self.params.film == Film::Thin,
        };
        // Every partner's record asked for at once, so that the misses overlap.
        self.prefetch_partners(nbr);
        for chunk in nbr.chunks(LANES) {
            // Lanes past the chunk's end keep zero separation and velocity, and no bond: no
            // event.
            let mut dr = [[0.0; LANES]; 3];
            let mut dv = [[0.0; LANES]; 3];
            let mut bonded = [false; LANES];
            for (k, &e) in chunk.iter().enumerate() {
                let b = &self.slots[(e & !BONDED) as usize].kin;
                let rj = add_scaled(b.r, b.v, now - b.t);
                for x in 0..3 {
                    dr[x][k] = rj[x] - ri[x];
                    dv[x][k] = b.v[x] - vi[x];
                }
                bonded[k] = e & BONDED != 0;
            }
            for (x, d) in dr.iter_mut().enumerate() {
                if self.grid.periodic[x] {
                    minimum_image(d, self.l);
                }
            }
            let (t, kind) = predict_lanes(now, &dr, &dv, &bonded, well);
            for (k, &e) in chunk.iter().enumerate() {
                if kind[k] != NO_EVENT {
                    self.keep(t[k], e & !BONDED, PAIR_KINDS[kind[k] as usize], best);
                }
            }
        }
    }

    /// Asks for the records of the partners in a list (a hint: it changes no value).
    #[inline]
    pub(super) fn prefetch_partners(&self, list: &[u32]) {
        for &e in list {
            super::prefetch(&self.slots[(e & !BONDED) as usize].kin);
        }
    }

    /// On neighbour lists: the next wall hit or sphere exit of particle i.
    pub(super) fn next_single_listed(&self, i: u32, lists: &Lists, now: f64) -> (f64, u8) {
        let k = &self.slots[i as usize].kin;
        let mut best = (f64::INFINITY, NO_EVENT);
        if !self.grid.periodic[2] && k.v[2] != 0.0 {
            let (target, kind) = if k.v[2] > 0.0 {
                (self.zmax, WALL_HIGH)
            } else {
                (self.zmin, WALL_LOW)
            };
            best = ((k.t + (target - k.r[2]) / k.v[2]).max(now), kind);
        }
        let p = sub(add_scaled(k.r, k.v, now - k.t), lists.centre[i as usize]);
        if let Some(dt) = time_to_exit(dot(p, p), dot(p, k.v), dot(k.v, k.v), lists.half.powi(2)) {
            let t = now + dt;
            if t < best.0 {
                best = (t, SPHERE_EXIT);
            }
        }
        best
    }

    /// The next cell crossing or wall hit of particle i (on lists: wall hit or sphere exit).
    pub(super) fn next_single(&self, i: u32, now: f64) -> (f64, u8) {
        if let Some(lists) = &self.lists {
            return self.next_single_listed(i, lists, now);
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
            let t = (k.t + (target - k.r[a]) / v).max(now);
            if t < best.0 {
                best = (t, kind);
            }
        }
        best
    }

    /// Re-predicts every event of particle i from scratch and re-keys it in the queue.
    pub(super) fn repredict(&mut self, i: u32) {
        self.schedule(Job {
            i,
            what: Work::Full,
        });
    }

    /// The pending events that `job` gives at time `now` (the time of the event that asked for
    /// it). Reads the records of the particles within reach of the job's particle, the cells
    /// and the lists, and writes nothing: jobs of independent events can run on other threads
    /// (`parallel.rs`).
    pub(super) fn predict_job(&self, job: &Job, now: f64) -> Pending {
        let i = job.i;
        let mut p = match job.what {
            Work::Ready(p) => return p,
            Work::Full => Pending::EMPTY,
            Work::Face(_, _, seed) => seed,
        };
        match (&self.lists, job.what) {
            (Some(lists), _) => self.scan_list(i, lists, now, &mut p),
            (None, Work::Face(axis, offset, _)) => {
                self.scan(i, Some((axis as usize, offset as i32)), now, &mut p)
            }
            (None, _) => self.scan(i, None, now, &mut p),
        }
        (p.other_t, p.other_kind) = self.next_single(i, now);
        p
    }

    /// Keeps particle i's new pending events and re-keys it in the queue.
    #[inline]
    pub(super) fn commit(&mut self, i: u32, p: Pending) {
        self.slots[i as usize].pend = p;
        let ext = self.slots[i as usize].kin.ext;
        self.queue.update(i, ext, p.key());
    }

    /// Runs `job` now and commits it, or, while a step is run ahead of its turn
    /// (`parallel.rs`), files it with that step, to be predicted on another thread.
    #[inline]
    pub(super) fn schedule(&mut self, job: Job) {
        if let Some(d) = &mut self.deferred {
            d.push(job);
            return;
        }
        let p = self.predict_job(&job, self.now);
        self.commit(job.i, p);
    }
}

/// Partners predicted together in [`Sim::scan_list`].
pub(super) const LANES: usize = 4;

/// The radii of a pair's events: squared core contact and d_c, and the film.
#[derive(Clone, Copy)]
pub(super) struct Well {
    core2: f64,
    dc2: f64,
    thin: bool,
}

const PAIR_KINDS: [PairKind; 3] = [PairKind::Core, PairKind::Capture, PairKind::Exit];

/// The minimum image of separations along one periodic axis of side `l`, as
/// [`Sim::separation`] takes it.
#[inline(always)]
fn minimum_image(d: &mut [f64; LANES], l: f64) {
    let half = 0.5 * l;
    for x in d.iter_mut() {
        *x = if *x > half {
            *x - l
        } else if *x < -half {
            *x + l
        } else {
            *x
        };
    }
}

/// One value per lane.
#[inline(always)]
fn lanes<T>(f: impl FnMut(usize) -> T) -> [T; LANES] {
    std::array::from_fn(f)
}

/// [`Sim::predict_with`] on [`LANES`] pairs at once: the event times (`tr` plus the root) and
/// kinds (`PairKind as u8`, or [`NO_EVENT`]). Each lane computes both the approach root of
/// [`time_to_approach`] and the exit root of [`time_to_exit`] with their operations in the same
/// order, and keeps the one the scalar branches would have taken, so every lane's bits are those
/// of the scalar prediction.
#[inline(always)]
pub(super) fn predict_lanes(
    tr: f64,
    dr: &[[f64; LANES]; 3],
    dv: &[[f64; LANES]; 3],
    bonded: &[bool; LANES],
    well: Well,
) -> ([f64; LANES], [u8; LANES]) {
    let dot = |a: &[[f64; LANES]; 3], b: &[[f64; LANES]; 3]| {
        lanes(|k| a[0][k] * b[0][k] + a[1][k] * b[1][k] + a[2][k] * b[2][k])
    };
    let rv = dot(dr, dv);
    let r2 = dot(dr, dr);
    let v2 = dot(dv, dv);
    // The approach to the core (bonded, or the thin film) or to d_c (thick film, unbonded).
    let core: [bool; LANES] = lanes(|k| bonded[k] || well.thin);
    let c = lanes(|k| r2[k] - if core[k] { well.core2 } else { well.dc2 });
    let disc = lanes(|k| rv[k] * rv[k] - v2[k] * c[k]);
    let approach = lanes(|k| (c[k] / (-rv[k] + disc[k].sqrt())).max(0.0));
    // A bonded pair that does not reach the core leaves d_c.
    let ce = lanes(|k| r2[k] - well.dc2);
    let q = lanes(|k| (rv[k] * rv[k] - v2[k] * ce[k]).max(0.0).sqrt());
    let num = lanes(|k| if rv[k] <= 0.0 { -rv[k] + q[k] } else { -ce[k] });
    let den = lanes(|k| if rv[k] <= 0.0 { v2[k] } else { rv[k] + q[k] });
    let exit = lanes(|k| (num[k] / den[k]).max(0.0));
    let approaches: [bool; LANES] = lanes(|k| !(rv[k] >= 0.0) && !(disc[k] < 0.0));
    let exits: [bool; LANES] = lanes(|k| bonded[k] && !(v2[k] <= 0.0));
    let t = lanes(|k| {
        tr + if approaches[k] {
            approach[k]
        } else if exits[k] {
            exit[k]
        } else {
            f64::INFINITY
        }
    });
    let kind = lanes(|k| {
        if approaches[k] {
            if core[k] {
                PairKind::Core as u8
            } else {
                PairKind::Capture as u8
            }
        } else if exits[k] {
            PairKind::Exit as u8
        } else {
            NO_EVENT
        }
    });
    (t, kind)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// The lanes give the scalar prediction's bits, lane by lane: pairs bonded and not, both
    /// films, approaching, receding and missing, inside and outside d_c, on the core and on d_c
    /// to rounding, at rest, and a chunk padded with empty lanes.
    #[test]
    fn the_lanes_give_the_scalar_bits() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
        for film in [Film::Thin, Film::Thick] {
            let sim = Sim::new(&Params {
                film,
                n: 64,
                ..Params::default()
            })
            .unwrap();
            let well = Well {
                core2: D * D,
                dc2: sim.dc * sim.dc,
                thin: film == Film::Thin,
            };
            let mut kinds = [0usize; 4];
            for round in 0..4000 {
                let tr = rng.random_range(0.0..1e3);
                let mut dr = [[0.0; LANES]; 3];
                let mut dv = [[0.0; LANES]; 3];
                let mut bonded = [false; LANES];
                let used = if round % 7 == 0 {
                    1 + round % LANES
                } else {
                    LANES
                };
                for k in 0..used {
                    // A direction, a distance around the core and d_c (some exactly on them),
                    // and a relative velocity (some zero).
                    let u: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                    let norm = dot(u, u).sqrt();
                    let dist = match rng.random_range(0..6) {
                        0 => D,
                        1 => sim.dc,
                        _ => rng.random_range(0.9 * D..1.5 * sim.dc),
                    };
                    let still = rng.random_range(0..20) == 0;
                    for x in 0..3 {
                        dr[x][k] = u[x] / norm * dist;
                        dv[x][k] = if still {
                            0.0
                        } else {
                            rng.random_range(-0.5..0.5)
                        };
                    }
                    bonded[k] = dist <= sim.dc && rng.random_range(0..2) == 0;
                }
                let (t, kind) = predict_lanes(tr, &dr, &dv, &bonded, well);
                for k in 0..LANES {
                    let pick = |a: &[[f64; LANES]; 3]| [a[0][k], a[1][k], a[2][k]];
                    let want = sim.predict_with(tr, pick(&dr), pick(&dv), bonded[k]);
                    let got = (kind[k] != NO_EVENT).then(|| (t[k], PAIR_KINDS[kind[k] as usize]));
                    assert_eq!(
                        got.map(|(t, w)| (t.to_bits(), w)),
                        want.map(|(t, w)| (t.to_bits(), w)),
                        "{film} lane {k}: {got:?} against {want:?}"
                    );
                    kinds[got.map_or(3, |(_, w)| w as usize)] += 1;
                }
            }
            // Every outcome was met: core, capture (thick film only), exit, none.
            assert!(
                kinds[0] > 100 && kinds[2] > 100 && kinds[3] > 100,
                "{kinds:?}"
            );
            assert_eq!(kinds[1] > 100, film == Film::Thick, "{kinds:?}");
        }
    }

    /// The minimum image of the lanes is that of [`Sim::separation`].
    #[test]
    fn the_lanes_take_the_minimum_image() {
        let mut d = [9.0, -9.0, 4.0, -4.0];
        minimum_image(&mut d, 10.0);
        assert_eq!(d, [-1.0, 1.0, 4.0, -4.0]);
        let mut d = [5.0, -5.0, 5.0000001, -5.0000001];
        minimum_image(&mut d, 10.0);
        assert_eq!(d[..2], [5.0, -5.0]);
        assert!((d[2] + 4.9999999).abs() < 1e-12 && (d[3] - 4.9999999).abs() < 1e-12);
    }
}

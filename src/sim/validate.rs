//! `Sim::validate`: every invariant of the state checked from scratch (no overlap, bonds within
//! d_c, cells and lists consistent, every pair's next event held by one of the two, ...).

use super::*;

/// A broken invariant of the simulator's state: which one, and where (particles, cells, times).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct Violation(pub String);

impl Sim {
    /// Checks the exact invariants at the current time; an `Err` says which one broke and where.
    /// Costs O(N) with the cell grid. Meant for tests and debugging.
    pub fn validate(&self) -> Result<(), Violation> {
        self.check_invariants().map_err(Violation)
    }

    fn check_invariants(&self) -> Result<(), String> {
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
            for j in self.bonded_to(i) {
                if !self.is_bonded(j, i) {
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

    /// Whether a restored state can be trusted: every number finite, every invariant of
    /// [`Sim::validate`], and the energy account (kinetic energy lost = ruptures x dE + the loss
    /// to restitution, to a part in 10^9 of the initial energy). A checkpoint damaged in a way its
    /// own format cannot see (a flipped bit in a velocity, say) fails one of these, and is
    /// refused rather than continued.
    pub(super) fn check_restored(&self) -> Result<(), String> {
        for (name, x) in [
            ("the clock", self.now),
            ("the initial energy", self.e_initial),
            ("the restitution loss", self.e_restitution),
        ] {
            if !x.is_finite() {
                return Err(format!("{name} is {x}"));
            }
        }
        for s in self.by_ext() {
            let k = &s.kin;
            if !(k.r.iter().chain(&k.v).all(|x| x.is_finite()) && k.t.is_finite()) {
                return Err(format!(
                    "particle {} has position {:?}, velocity {:?} and clock {}",
                    k.ext, k.r, k.v, k.t
                ));
            }
        }
        self.check_invariants()?;
        self.check_predictions()?;
        let lost = self.e_initial - self.kinetic_energy();
        let account = self.counts.ruptures as f64 * DE + self.e_restitution;
        if !((lost - account).abs() <= 1e-9 * self.e_initial.abs().max(f64::MIN_POSITIVE)) {
            return Err(format!(
                "the energy account does not balance: {lost} of the initial {} was lost, but \
                 {} ruptures x dE and restitution account for {account}",
                self.e_initial, self.counts.ruptures
            ));
        }
        Ok(())
    }

    /// Every event that will happen is scheduled: each particle's next crossing (or wall hit,
    /// or sphere exit) is no earlier than its queue key, and the earliest pair event of each
    /// particle with any neighbour is no earlier than the earlier key of the two. A stored
    /// prediction damaged to a later time would otherwise let a pair pass through each other or
    /// a bond stretch past d_c. Predictions made afresh here differ from the stored ones only by
    /// rounding (they are computed from another reference time), hence the tolerance of a part
    /// in 10^6 of the time ahead. Costs one prediction of every neighbour pair.
    pub(super) fn check_predictions(&self) -> Result<(), String> {
        let n = self.slots.len() as u32;
        let key = |i: u32| self.slots[i as usize].pend.key();
        let slack = |t: f64| 1e-6 * (t - self.now).abs().max(1.0);
        for i in 0..n {
            let (ts, _) = self.next_single(i, self.now);
            if key(i) > ts + slack(ts) {
                return Err(format!(
                    "particle {i}'s next crossing or wall hit at {ts} is before its scheduled event at {}",
                    key(i)
                ));
            }
            let mut fresh = Pending::EMPTY;
            match &self.lists {
                Some(l) => self.scan_list(i, l, self.now, &mut fresh),
                None => self.scan(i, None, self.now, &mut fresh),
            }
            let (t, j) = (fresh.pair_t, fresh.partner);
            if t.is_finite() && key(i).min(key(j)) > t + slack(t) {
                return Err(format!(
                    "the pair ({i}, {j}) meets at {t}, before the events scheduled for either ({} and {})",
                    key(i),
                    key(j)
                ));
            }
        }
        Ok(())
    }

    /// Particle i's list holds exactly the particles whose centres are within reach, and each of
    /// them lists i.
    pub(super) fn validate_list(&self, i: u32, l: &Lists) -> Result<(), String> {
        let mut want = self.within_reach(l, i, false);
        let entries = l.of(i);
        // The flags hold the bonds: each pair's two entries must agree.
        if let Some(&e) = entries
            .iter()
            .find(|&&e| (e & BONDED != 0) != l.is_bonded(e & !BONDED, i))
        {
            return Err(format!(
                "particle {i}'s list marks {} bonded: {}, but {}'s list says {}",
                e & !BONDED,
                e & BONDED != 0,
                e & !BONDED,
                l.is_bonded(e & !BONDED, i)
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
            .find(|&&j| !l.of(j).iter().any(|&e| e & !BONDED == i))
        {
            return Err(format!("particle {i} lists {j}, which does not list it"));
        }
        Ok(())
    }
}

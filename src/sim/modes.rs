//! The two modes of the event loop and the choices that follow the gas: the cell grid and its
//! side (`adapt_grid`, `regrid`), the neighbour lists of the clustered state (`enter_lists`,
//! `rebuild_list`), and the re-sorting of the records by cell (`resort`).

use super::*;

impl Sim {
    /// Events per look at the gas, and the countdown to the next one: looks fall at the same
    /// event numbers (events and stale pops since the start) in a run and in its restored copies.
    pub(super) fn look_every(&self) -> u64 {
        LOOK_EVENTS_PER_PARTICLE * self.slots.len() as u64
    }

    pub(crate) fn start_looks(&mut self) {
        let seen = self.counts.total() + self.counts.stale;
        self.until_look = self.look_every() - seen % self.look_every();
    }

    /// Chooses the spatial index from the bonded fraction (see [`CLUSTERED_ABOVE`]).
    pub(super) fn adapt_grid(&mut self) {
        let bonded = (0..self.slots.len() as u32)
            .filter(|&i| self.bonded_to(i).next().is_some())
            .count() as f64;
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
    pub(super) fn lists_fit(&self) -> bool {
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

    /// Whether the gas is on neighbour lists (the clustered state) rather than cells alone.
    pub fn uses_lists(&self) -> bool {
        self.lists.is_some()
    }

    /// Sets the skin of the neighbour lists (rebuilt now if the gas is on them). Changes the
    /// cost of a run; the physics is the same, the last bits of a trajectory are not (positions
    /// are wrapped into the box at list rebuilds). For measurements.
    #[doc(hidden)]
    pub fn set_list_skin(&mut self, skin: f64) {
        assert!(skin > 0.0, "a positive skin");
        self.skin = skin;
        if self.lists.is_some() {
            self.enter_lists();
        }
    }

    /// Moves i's position by a box side on every periodic axis where it has left the box (as
    /// a crossing of a periodic face does), so that its position now lies in [0, L).
    pub(super) fn wrap_into_box(&mut self, i: u32) {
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
    pub(super) fn enter_lists(&mut self) {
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
        self.set_lists(lists);
        for i in 0..n as u32 {
            self.repredict(i);
        }
    }

    /// Puts the gas on `lists`, whose flags now hold the bonds: the bond lists are freed.
    pub(super) fn set_lists(&mut self, lists: Lists) {
        self.lists = Some(lists);
        self.bonds = Vec::new();
    }

    /// Lists every pair whose centres are within reach (the cells hold the centres).
    pub(super) fn link_all(&self, lists: &mut Lists) {
        for i in 0..self.slots.len() as u32 {
            for j in self.within_reach(lists, i, true) {
                lists.link(i, j, self.is_bonded(i, j));
            }
        }
    }

    /// The particles whose centres are within reach of i's (other than i; with `above`, only
    /// those of higher index), from the 27 cells around i's cell.
    pub(super) fn within_reach(&self, lists: &Lists, i: u32, above: bool) -> Vec<u32> {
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
    pub(super) fn rebuild_list(&mut self, i: u32) {
        self.counts.list_exits += 1;
        self.wrap_into_box(i);
        let p = self.position_at(i, self.now);
        let mut lists = self.lists.take().expect("on neighbour lists");
        // i's bonded partners, from its flags before its list goes: every one of them is listed
        // again (a bonded pair's centres are within d_c + skin / 2 of each other).
        let bonded: Vec<u32> = lists.bonded(i).collect();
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
            lists.link(i, j, bonded.contains(&j));
        }
        self.lists = Some(lists);
        self.repredict(i);
    }

    /// Re-sort the records by cell every `events_per_particle` x N events (0: never). Changes
    /// the cost of a run, never its trajectory.
    #[doc(hidden)]
    pub fn set_resort_interval(&mut self, events_per_particle: f64) {
        self.resort_every = (events_per_particle * self.slots.len() as f64).round() as u64;
        self.until_resort = self.resort_every;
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
        if let Some(lists) = self.lists.take() {
            // The bonds go back from the lists' flags to the bond lists.
            self.bonds = (0..self.slots.len() as u32)
                .map(|i| lists.bonded(i).collect())
                .collect();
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
        if self.lists.is_none() {
            let mut old_bonds = std::mem::take(&mut self.bonds);
            self.bonds = order
                .iter()
                .map(|&old| {
                    let mut b = std::mem::take(&mut old_bonds[old as usize]);
                    b.iter_mut().for_each(|j| *j = new_of_old[*j as usize]);
                    b
                })
                .collect();
        }
        self.grid.clear();
        for i in (0..n as u32).rev() {
            let cell = self.grid.index(self.slots[i as usize].cc.map(u32::from));
            self.grid.insert(i, cell);
        }
        self.queue.rename(&new_of_old);
    }
}

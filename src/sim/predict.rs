//! Prediction: when each pair next interacts (`predict_pair`, root finding in
//! [`super::kinematics`]) and when a particle next crosses a cell face, hits a wall or leaves its
//! list sphere (`next_single`); a particle's pending events are made again in `repredict`.
//! Nothing here changes the trajectory: it only fills [`Pending`] records.

use super::*;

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
    #[inline]
    ///
    /// `ri` and `vi` are i's position at the current time and its velocity (the caller computes
    /// them once for a whole scan).
    pub(super) fn predict_pair(
        &self,
        i: u32,
        ri: [f64; 3],
        vi: [f64; 3],
        j: u32,
    ) -> Option<(f64, PairKind)> {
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
    pub(super) fn predict_known(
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
    pub(super) fn offer(&self, i: u32, ri: [f64; 3], vi: [f64; 3], j: u32, best: &mut Pending) {
        if let Some((t, kind)) = self.predict_pair(i, ri, vi, j) {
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
    pub(super) fn scan(&self, i: u32, slab: Option<(usize, i32)>, best: &mut Pending) {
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
    pub(super) fn scan_list(&self, i: u32, lists: &Lists, best: &mut Pending) {
        let a = &self.slots[i as usize].kin;
        let (ri, vi) = (add_scaled(a.r, a.v, self.now - a.t), a.v);
        let nbr = &lists.nbr[i as usize];
        for (k, &e) in nbr.iter().enumerate() {
            // The partner two ahead: its record is in cache by the time it is predicted.
            if let Some(&ahead) = nbr.get(k + 2) {
                super::prefetch(&self.slots[(ahead & !BONDED) as usize].kin);
            }
            let j = e & !BONDED;
            if let Some((t, kind)) = self.predict_known(ri, vi, j, e & BONDED != 0) {
                self.keep(t, j, kind, best);
            }
        }
    }

    /// On neighbour lists: the next wall hit or sphere exit of particle i.
    pub(super) fn next_single_listed(&self, i: u32, lists: &Lists) -> (f64, u8) {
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
    pub(super) fn next_single(&self, i: u32) -> (f64, u8) {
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
    pub(super) fn repredict(&mut self, i: u32) {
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
}

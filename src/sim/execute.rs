//! Execution: what an event does to the particles it names (`apply_pair`, `apply_single`),
//! the bond book-keeping, and the energy account of ruptures and restitution.

use super::parallel::{BondUndo, GridUndo, Job, Work};
use super::*;

impl Sim {
    #[inline]
    pub(super) fn move_to(&mut self, i: u32, t: f64) {
        let k = &mut self.slots[i as usize].kin;
        k.r = add_scaled(k.r, k.v, t - k.t);
        k.t = t;
    }

    /// Whether i and j are bonded: from the bond lists, or on neighbour lists from the flag of
    /// j's entry in i's list.
    #[inline]
    pub(super) fn is_bonded(&self, i: u32, j: u32) -> bool {
        match &self.lists {
            Some(l) => l.is_bonded(i, j),
            None => self.bonds[i as usize].contains(&j),
        }
    }

    /// The bonded partners of i (internal indices): in the order of its bond list, or on
    /// neighbour lists in the order of its list.
    pub(super) fn bonded_to(&self, i: u32) -> impl Iterator<Item = u32> + '_ {
        let own: &[u32] = match &self.lists {
            Some(_) => &[],
            None => &self.bonds[i as usize],
        };
        let listed = self.lists.iter().flat_map(move |l| l.bonded(i));
        own.iter().copied().chain(listed)
    }

    pub(super) fn bond(&mut self, i: u32, j: u32) {
        if let Some(d) = &mut self.deferred {
            d.bond = BondUndo::Formed(i, j);
        }
        if let Some(l) = &mut self.lists {
            l.set_bonded(i, j, true);
            return;
        }
        self.bonds[i as usize].push(j);
        self.bonds[j as usize].push(i);
    }

    pub(super) fn unbond(&mut self, i: u32, j: u32) {
        if let Some(l) = &mut self.lists {
            if let Some(d) = &mut self.deferred {
                d.bond = BondUndo::Broken(i, j, 0, 0);
            }
            l.set_bonded(i, j, false);
            return;
        }
        let bi = &mut self.bonds[i as usize];
        let pi = bi
            .iter()
            .position(|&x| x == j)
            .expect("bond to break exists");
        bi.swap_remove(pi);
        let bj = &mut self.bonds[j as usize];
        let pj = bj
            .iter()
            .position(|&x| x == i)
            .expect("bond to break exists");
        bj.swap_remove(pj);
        if let Some(d) = &mut self.deferred {
            d.bond = BondUndo::Broken(i, j, pi as u32, pj as u32);
        }
    }

    pub(super) fn apply_single(&mut self, i: u32, kind: u8, t: f64) {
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
        let links = self.grid.links(i);
        self.grid.remove(i, old);
        self.grid.insert(i, new);
        self.slots[i as usize].cc = c.map(|x| x as u16);
        if let Some(d) = &mut self.deferred {
            d.grid = Some(GridUndo { i, old, new, links });
        }
        let seed = self.slots[i as usize].pend;
        self.schedule(Job {
            i,
            what: Work::Face(axis as u8, offset as i8, seed),
        });
    }

    pub(super) fn apply_pair(&mut self, i: u32, j: u32, kind: PairKind, t: f64) {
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
        // j's partners are asked for now, to arrive while i's are predicted.
        if let Some(l) = &self.lists {
            self.prefetch_partners(l.of(j));
        }
        self.repredict(i);
        self.repredict(j);
    }
}

impl Sim {
    /// Undoes the bond change of a step run ahead (`parallel.rs`), as if it had not run: a bond
    /// formed is dropped from the end of both lists it was pushed to, a bond broken goes back to
    /// the places it was swapped out of.
    pub(super) fn undo_bond(&mut self, b: BondUndo) {
        match (b, &mut self.lists) {
            (BondUndo::None, _) => {}
            (BondUndo::Formed(i, j), Some(l)) => l.set_bonded(i, j, false),
            (BondUndo::Broken(i, j, _, _), Some(l)) => l.set_bonded(i, j, true),
            (BondUndo::Formed(i, j), None) => {
                assert_eq!(
                    self.bonds[i as usize].pop(),
                    Some(j),
                    "the bond formed last"
                );
                assert_eq!(
                    self.bonds[j as usize].pop(),
                    Some(i),
                    "the bond formed last"
                );
            }
            (BondUndo::Broken(i, j, pi, pj), None) => {
                for (a, b, p) in [(i, j, pi), (j, i, pj)] {
                    let list = &mut self.bonds[a as usize];
                    list.push(b);
                    let last = list.len() - 1;
                    list.swap(p as usize, last);
                }
            }
        }
    }
}

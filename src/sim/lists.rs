//! Neighbour lists for the clustered state (Donev, Torquato and Stillinger's bounding spheres).
//!
//! Every particle has a sphere of radius `half` (half the skin) around a centre: its position
//! when its list was last built. It stays inside until its exit event, when its centre moves to
//! where it is and its list is built again. The pair (i, j) is listed exactly when the centres are
//! closer than `reach` = d_c + skin (a hair wider): then a pair that is not listed is further
//! apart than d_c for as long as both stay in their spheres, so the list holds every partner a
//! particle can meet before its exit event, bonded partners included.
//!
//! In a cluster the particles rattle inside their bonds and rarely leave a small sphere, so a
//! prediction reads a handful of listed partners instead of 27 cells, and there are no cell
//! crossings: the cells hold the centres, which move only at exits.

/// Set in a list entry when the pair is bonded (kept up to date at every bond and rupture), so
/// that a prediction need not search the bond list. The rest of the entry is the partner.
use super::mem::Big;
pub const BONDED: u32 = 1 << 31;

/// The lists of all particles, by internal index.
///
/// Every particle's list sits in one fixed-size stretch of `entries`, `stride` words from the
/// last: its length, then its partners. So a particle's list is found from its index alone, one
/// cache line for up to 15 partners (a scan pays one miss for it, not one for a header and
/// another for the list, and the line can be asked for before the scan); a list that would
/// overflow doubles the stride of all of them.
#[derive(Clone, Debug)]
pub(crate) struct Lists {
    /// Each particle's sphere centre (in the box on periodic axes).
    pub centre: Big<[f64; 3]>,
    /// Particle i's length at `stride * i`, then its listed partners (internal indices, with
    /// [`BONDED`] set for bonded ones), in no particular order.
    entries: Big<u32>,
    stride: usize,
    /// Pairs with centres closer than sqrt(reach2) are listed.
    pub reach2: f64,
    /// A particle leaves its sphere at this distance from its centre (half the skin).
    pub half: f64,
}

/// Words per list at first: a length and 15 partners, 64 bytes.
const STRIDE: usize = 16;

impl Lists {
    /// Empty lists for `n` particles, centres at the origin (set them before use).
    pub fn new(n: usize, dc: f64, skin: f64) -> Lists {
        Lists {
            centre: vec![[0.0; 3]; n].into(),
            entries: vec![0; n * STRIDE].into(),
            stride: STRIDE,
            reach2: reach(dc, skin).powi(2),
            half: 0.5 * skin,
        }
    }

    /// The listed partners of i (with their [`BONDED`] flags).
    #[inline]
    pub fn of(&self, i: u32) -> &[u32] {
        let at = self.stride * i as usize;
        let len = self.entries[at] as usize;
        &self.entries[at + 1..at + 1 + len]
    }

    /// The start of i's list, to be asked for ahead of a scan ([`super::prefetch`]).
    #[inline]
    pub fn head(&self, i: u32) -> &u32 {
        &self.entries[self.stride * i as usize]
    }

    fn of_mut(&mut self, i: u32) -> &mut [u32] {
        let at = self.stride * i as usize;
        let len = self.entries[at] as usize;
        &mut self.entries[at + 1..at + 1 + len]
    }

    fn push(&mut self, i: u32, e: u32) {
        if self.entries[self.stride * i as usize] as usize + 1 == self.stride {
            self.widen();
        }
        let at = self.stride * i as usize;
        let len = self.entries[at] as usize;
        self.entries[at + 1 + len] = e;
        self.entries[at] += 1;
    }

    /// Removes the entry at `k` of i's list (the last takes its place).
    fn swap_remove(&mut self, i: u32, k: usize) {
        let at = self.stride * i as usize;
        let len = self.entries[at] as usize;
        debug_assert!(k < len);
        self.entries[at + 1 + k] = self.entries[at + len];
        self.entries[at] -= 1;
    }

    /// Doubles every list's room.
    fn widen(&mut self) {
        let n = self.centre.len();
        let wide = 2 * self.stride;
        let mut entries = vec![0; n * wide];
        for (i, to) in entries.chunks_exact_mut(wide).enumerate() {
            to[..self.stride]
                .copy_from_slice(&self.entries[i * self.stride..(i + 1) * self.stride]);
        }
        self.entries = entries.into();
        self.stride = wide;
    }

    pub fn link(&mut self, i: u32, j: u32, bonded: bool) {
        let flag = if bonded { BONDED } else { 0 };
        self.push(i, j | flag);
        self.push(j, i | flag);
    }

    /// The partners of i listed as bonded, in list order.
    pub fn bonded(&self, i: u32) -> impl Iterator<Item = u32> + '_ {
        self.of(i)
            .iter()
            .filter(|&&e| e & BONDED != 0)
            .map(|&e| e & !BONDED)
    }

    /// Whether the pair (i, j) is listed as bonded.
    #[inline]
    pub fn is_bonded(&self, i: u32, j: u32) -> bool {
        self.of(i).contains(&(j | BONDED))
    }

    /// Marks the listed pair (i, j) bonded or not (a bonded pair is always listed).
    pub fn set_bonded(&mut self, i: u32, j: u32, bonded: bool) {
        for (a, b) in [(i, j), (j, i)] {
            let e = self
                .of_mut(a)
                .iter_mut()
                .find(|e| **e & !BONDED == b)
                .expect("a bonded pair is listed");
            *e = if bonded { b | BONDED } else { b };
        }
    }

    /// Removes i from every list it is on and empties its own.
    pub fn unlink_all(&mut self, i: u32) {
        let at = self.stride * i as usize;
        for k in 0..self.entries[at] as usize {
            let j = self.entries[at + 1 + k] & !BONDED;
            let pos = self
                .of(j)
                .iter()
                .position(|&x| x & !BONDED == i)
                .expect("listed pairs are listed both ways");
            self.swap_remove(j, pos);
        }
        self.entries[at] = 0;
    }

    /// Renames internal indices after a re-sort: `order[new] = old`.
    pub fn rename(&mut self, order: &[u32], new_of_old: &[u32]) {
        let s = self.stride;
        let mut entries = vec![0; self.entries.len()];
        for (to, &old) in entries.chunks_exact_mut(s).zip(order) {
            let list = self.of(old);
            to[0] = list.len() as u32;
            for (t, &e) in to[1..].iter_mut().zip(list) {
                *t = new_of_old[(e & !BONDED) as usize] | (e & BONDED);
            }
        }
        self.entries = entries.into();
        self.centre = order.iter().map(|&old| self.centre[old as usize]).collect();
    }

    pub fn heap_bytes(&self) -> usize {
        self.centre.capacity() * 24 + self.entries.capacity() * 4
    }
}

/// The listing distance for d_c and a skin, a hair wider than their sum so that rounding of
/// positions on a sphere never hides a partner.
pub fn reach(dc: f64, skin: f64) -> f64 {
    (dc + skin) * (1.0 + 1e-9)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn links_are_symmetric_and_unlinking_removes_both_sides() {
        let mut l = Lists::new(4, 4.28, 0.5);
        l.link(0, 1, false);
        l.link(0, 2, true);
        l.link(2, 3, false);
        l.set_bonded(3, 2, true);
        l.unlink_all(0);
        assert!(l.of(0).is_empty() && l.of(1).is_empty());
        assert_eq!(l.of(2), [3 | BONDED]);
        assert_eq!(l.of(3), [2 | BONDED]);
        // Re-sort: new 0 = old 3, new 1 = old 2, new 2 = old 1, new 3 = old 0.
        l.centre[3] = [1.0, 2.0, 3.0];
        l.rename(&[3, 2, 1, 0], &[3, 2, 1, 0]);
        assert_eq!(l.of(0), [1 | BONDED]);
        assert_eq!(l.of(1), [BONDED]);
        l.set_bonded(0, 1, false);
        assert_eq!((l.of(0)[0], l.of(1)[0]), (1, 0));
        assert_eq!(l.centre[0], [1.0, 2.0, 3.0]);
        assert!(l.reach2 > (4.78f64).powi(2) && l.reach2 < (4.78f64 + 1e-6).powi(2));
    }

    /// A list past its first 15 partners widens every list, and every list keeps its entries.
    #[test]
    fn a_long_list_widens_them_all_and_loses_nothing() {
        let mut l = Lists::new(40, 4.28, 0.5);
        assert_eq!(l.stride, STRIDE);
        l.link(30, 31, true);
        for j in 1..=20 {
            l.link(0, j, j % 3 == 0);
        }
        assert_eq!(l.stride, 2 * STRIDE);
        assert_eq!(l.of(0).len(), 20);
        for j in 1..=20u32 {
            let flag = if j % 3 == 0 { BONDED } else { 0 };
            assert_eq!(l.of(0)[j as usize - 1], j | flag);
            assert_eq!(l.of(j), [flag]);
            assert_eq!(l.is_bonded(j, 0), j % 3 == 0);
        }
        assert_eq!(l.of(30), [31 | BONDED]);
        assert_eq!(l.bonded(0).collect::<Vec<_>>(), [3, 6, 9, 12, 15, 18]);
        l.unlink_all(5);
        assert_eq!(l.of(0).len(), 19);
        assert!(!l.of(0).iter().any(|&e| e & !BONDED == 5));
        l.unlink_all(0);
        assert!((0..40).filter(|&i| i < 30).all(|i| l.of(i).is_empty()));
        assert_eq!(l.heap_bytes(), 40 * 24 + 40 * 2 * STRIDE * 4);
    }
}

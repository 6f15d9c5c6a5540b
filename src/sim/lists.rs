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
#[derive(Clone, Debug)]
pub(crate) struct Lists {
    /// Each particle's sphere centre (in the box on periodic axes).
    pub centre: Big<[f64; 3]>,
    /// Listed partners (internal indices, with [`BONDED`] set for bonded ones), in no particular
    /// order.
    pub nbr: Big<Vec<u32>>,
    /// Pairs with centres closer than sqrt(reach2) are listed.
    pub reach2: f64,
    /// A particle leaves its sphere at this distance from its centre (half the skin).
    pub half: f64,
}

impl Lists {
    /// Empty lists for `n` particles, centres at the origin (set them before use).
    pub fn new(n: usize, dc: f64, skin: f64) -> Lists {
        Lists {
            centre: vec![[0.0; 3]; n].into(),
            nbr: vec![Vec::new(); n].into(),
            reach2: reach(dc, skin).powi(2),
            half: 0.5 * skin,
        }
    }

    pub fn link(&mut self, i: u32, j: u32, bonded: bool) {
        let flag = if bonded { BONDED } else { 0 };
        self.nbr[i as usize].push(j | flag);
        self.nbr[j as usize].push(i | flag);
    }

    /// The partners of i listed as bonded, in list order.
    pub fn bonded(&self, i: u32) -> impl Iterator<Item = u32> + '_ {
        self.nbr[i as usize]
            .iter()
            .filter(|&&e| e & BONDED != 0)
            .map(|&e| e & !BONDED)
    }

    /// Whether the pair (i, j) is listed as bonded.
    #[inline]
    pub fn is_bonded(&self, i: u32, j: u32) -> bool {
        self.nbr[i as usize].contains(&(j | BONDED))
    }

    /// Marks the listed pair (i, j) bonded or not (a bonded pair is always listed).
    pub fn set_bonded(&mut self, i: u32, j: u32, bonded: bool) {
        for (a, b) in [(i, j), (j, i)] {
            let e = self.nbr[a as usize]
                .iter_mut()
                .find(|e| **e & !BONDED == b)
                .expect("a bonded pair is listed");
            *e = if bonded { b | BONDED } else { b };
        }
    }

    /// Removes i from every list it is on and empties its own (keeping the allocation).
    pub fn unlink_all(&mut self, i: u32) {
        let mut mine = std::mem::take(&mut self.nbr[i as usize]);
        for &e in &mine {
            let theirs = &mut self.nbr[(e & !BONDED) as usize];
            let at = theirs
                .iter()
                .position(|&x| x & !BONDED == i)
                .expect("listed pairs are listed both ways");
            theirs.swap_remove(at);
        }
        mine.clear();
        self.nbr[i as usize] = mine;
    }

    /// Renames internal indices after a re-sort: `order[new] = old`.
    pub fn rename(&mut self, order: &[u32], new_of_old: &[u32]) {
        let mut old_nbr = std::mem::take(&mut self.nbr);
        self.nbr = order
            .iter()
            .map(|&old| {
                let mut l = std::mem::take(&mut old_nbr[old as usize]);
                l.iter_mut()
                    .for_each(|e| *e = new_of_old[(*e & !BONDED) as usize] | (*e & BONDED));
                l
            })
            .collect();
        self.centre = order.iter().map(|&old| self.centre[old as usize]).collect();
    }

    pub fn heap_bytes(&self) -> usize {
        self.centre.capacity() * 24
            + self.nbr.capacity() * std::mem::size_of::<Vec<u32>>()
            + self.nbr.iter().map(|l| l.capacity() * 4).sum::<usize>()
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
        assert!(l.nbr[0].is_empty() && l.nbr[1].is_empty());
        assert_eq!(l.nbr[2], vec![3 | BONDED]);
        assert_eq!(l.nbr[3], vec![2 | BONDED]);
        // Re-sort: new 0 = old 3, new 1 = old 2, new 2 = old 1, new 3 = old 0.
        l.centre[3] = [1.0, 2.0, 3.0];
        l.rename(&[3, 2, 1, 0], &[3, 2, 1, 0]);
        assert_eq!(l.nbr[0], vec![1 | BONDED]);
        assert_eq!(l.nbr[1], vec![BONDED]);
        l.set_bonded(0, 1, false);
        assert_eq!((l.nbr[0][0], l.nbr[1][0]), (1, 0));
        assert_eq!(l.centre[0], [1.0, 2.0, 3.0]);
        assert!(l.reach2 > (4.78f64).powi(2) && l.reach2 < (4.78f64 + 1e-6).powi(2));
    }
}

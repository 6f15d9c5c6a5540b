//! The cell grid: a cube cut into cells at least d_c wide, each holding an intrusive doubly
//! linked list of the particles whose centres it contains, and a bitmap of the cells that hold
//! any (most cells of a dilute gas are empty: the bitmap, an eighth of a byte per cell, is read
//! instead of the list heads, which are 32 times larger and mostly out of cache).
//!
//! A pair within d_c is always in the same or adjacent cells, so the 27 cells around a particle
//! hold every partner it can meet next (bonded partners included, as a bond is never longer than
//! d_c). Every axis has at least 5 cells, so the neighbour cells of a periodic axis are distinct
//! and the minimum image of a neighbour is the adjacent one.

use super::mem::Big;
use super::params::MIN_CELLS;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};

pub const NONE: u32 = u32::MAX;

#[derive(Clone, Debug)]
pub struct Grid {
    /// Cells per axis.
    pub n: [u32; 3],
    /// Cell side per axis (the box is a cube, so all equal, but kept per axis for clarity).
    pub side: f64,
    pub periodic: [bool; 3],
    head: Big<u32>,
    /// Bit c is set when cell c holds a particle.
    occupied: Big<u64>,
    next: Big<u32>,
    prev: Big<u32>,
    /// Index offsets of the 27 cells around an interior cell, and of the 9 cells of each face
    /// (axis k, offset -1 at 2k, +1 at 2k + 1): interior cells need no wrapping or clipping.
    block: [i32; 27],
    faces: [[i32; 9]; 6],
}

impl Grid {
    /// A grid over a cube of side `l` with cells no narrower than `min_side`, close to `target`.
    pub fn new(l: f64, min_side: f64, target: f64, periodic: [bool; 3], particles: usize) -> Self {
        // Never narrower than min_side; the parameters are checked for room for MIN_CELLS cells.
        let per_axis = ((l / target.max(min_side)).floor() as u32).max(MIN_CELLS);
        let per_axis = per_axis.min((l / min_side).floor() as u32);
        debug_assert!(
            per_axis >= MIN_CELLS,
            "box of side {l} too small for cells of {min_side}"
        );
        Self::with_cells(l, per_axis, periodic, particles)
    }

    /// A grid of `per_axis` cells on every axis.
    pub fn with_cells(l: f64, per_axis: u32, periodic: [bool; 3], particles: usize) -> Self {
        assert!(
            per_axis <= 1 << 20,
            "{per_axis} cells per axis is beyond the grid's range"
        );
        let cells = (per_axis as usize).pow(3);
        let n = per_axis as i32;
        let delta = |o: [i32; 3]| o[0] + n * (o[1] + n * o[2]);
        let mut block = [0; 27];
        let mut faces = [[0; 9]; 6];
        let mut at = 0;
        let mut face_at = [0; 6];
        for oz in -1..=1 {
            for oy in -1..=1 {
                for ox in -1..=1 {
                    let o = [ox, oy, oz];
                    block[at] = delta(o);
                    at += 1;
                    for k in 0..3 {
                        if o[k] != 0 {
                            let f = 2 * k + (o[k] > 0) as usize;
                            faces[f][face_at[f]] = delta(o);
                            face_at[f] += 1;
                        }
                    }
                }
            }
        }
        Grid {
            n: [per_axis; 3],
            side: l / per_axis as f64,
            periodic,
            head: vec![NONE; cells].into(),
            occupied: vec![0; cells.div_ceil(64)].into(),
            next: vec![NONE; particles].into(),
            prev: vec![NONE; particles].into(),
            block,
            faces,
        }
    }

    pub fn cell_count(&self) -> usize {
        self.head.len()
    }

    #[inline]
    pub fn index(&self, c: [u32; 3]) -> u32 {
        c[0] + self.n[0] * (c[1] + self.n[1] * c[2])
    }

    #[inline]
    pub fn coords(&self, cell: u32) -> [u32; 3] {
        let x = cell % self.n[0];
        let yz = cell / self.n[0];
        [x, yz % self.n[1], yz / self.n[1]]
    }

    /// The cell holding a position (clamped into the grid on non-periodic axes).
    pub fn cell_of(&self, r: [f64; 3]) -> u32 {
        let mut c = [0u32; 3];
        for k in 0..3 {
            let x = (r[k] / self.side).floor();
            let x = x.clamp(0.0, (self.n[k] - 1) as f64) as u32;
            c[k] = x;
        }
        self.index(c)
    }

    #[inline]
    pub fn first(&self, cell: u32) -> u32 {
        self.head[cell as usize]
    }

    #[inline]
    pub fn next(&self, i: u32) -> u32 {
        self.next[i as usize]
    }

    /// The bitmap's word of `cell`. Read and written as an atomic (relaxed: a plain load or
    /// store on x86-64 and aarch64), because while steps are run ahead (`parallel.rs`) a thread
    /// predicting one event reads the word of a cell whose neighbour in the word another event
    /// fills or empties on the thread that runs the events.
    #[inline]
    fn word(&self, cell: u32) -> &AtomicU64 {
        // SAFETY: the pointer is to a live, aligned u64 of the bitmap; through `&self` it is
        // only loaded. Stores go through `set_word` with `&mut self`.
        unsafe { AtomicU64::from_ptr((&raw const self.occupied[cell as usize / 64]).cast_mut()) }
    }

    #[inline]
    fn set_word(&mut self, cell: u32, f: impl Fn(u64) -> u64) {
        let w = &mut self.occupied[cell as usize / 64];
        // SAFETY: as in `word`; the one thread that writes the bitmap holds `&mut self`.
        let a = unsafe { AtomicU64::from_ptr(w) };
        a.store(f(a.load(Relaxed)), Relaxed);
    }

    #[inline]
    pub fn is_occupied(&self, cell: u32) -> bool {
        self.word(cell).load(Relaxed) >> (cell % 64) & 1 == 1
    }

    /// The particles before and after i in its cell's list (for [`Grid::restore`]).
    #[inline]
    pub fn links(&self, i: u32) -> (u32, u32) {
        (self.prev[i as usize], self.next[i as usize])
    }

    /// Puts i back into `cell`'s list between the particles `links` names, where it was before
    /// it was removed (the list unchanged since), as if it had never left.
    pub fn restore(&mut self, i: u32, cell: u32, links: (u32, u32)) {
        let (p, n) = links;
        self.set_word(cell, |w| w | 1 << (cell % 64));
        self.prev[i as usize] = p;
        self.next[i as usize] = n;
        if p == NONE {
            self.head[cell as usize] = i;
        } else {
            self.next[p as usize] = i;
        }
        if n != NONE {
            self.prev[n as usize] = i;
        }
    }

    /// Empties every cell (the particles' links are overwritten as they are inserted again).
    pub fn clear(&mut self) {
        self.head.fill(NONE);
        self.occupied.fill(0);
    }

    pub fn insert(&mut self, i: u32, cell: u32) {
        self.set_word(cell, |w| w | 1 << (cell % 64));
        let h = self.head[cell as usize];
        self.next[i as usize] = h;
        self.prev[i as usize] = NONE;
        if h != NONE {
            self.prev[h as usize] = i;
        }
        self.head[cell as usize] = i;
    }

    pub fn remove(&mut self, i: u32, cell: u32) {
        let (p, n) = (self.prev[i as usize], self.next[i as usize]);
        if p == NONE {
            self.head[cell as usize] = n;
            if n == NONE {
                self.set_word(cell, |w| w & !(1 << (cell % 64)));
            }
        } else {
            self.next[p as usize] = n;
        }
        if n != NONE {
            self.prev[n as usize] = p;
        }
    }

    /// The neighbour coordinates of `c` on axis `k` at offset `o` in -1..=1, if it exists.
    #[inline]
    pub fn shifted(&self, c: u32, k: usize, o: i32) -> Option<u32> {
        let n = self.n[k] as i32;
        let x = c as i32 + o;
        if (0..n).contains(&x) {
            Some(x as u32)
        } else if self.periodic[k] {
            Some(x.rem_euclid(n) as u32)
        } else {
            None
        }
    }

    /// Calls `f` on every occupied cell of the 3 x 3 x 3 block around `c`; with
    /// `slab = Some((k, o))`, only on the 3 x 3 face of that block at offset `o` on axis `k` (the
    /// cells a crossing brings in).
    #[inline]
    pub fn for_each_neighbour_cell(
        &self,
        c: [u32; 3],
        slab: Option<(usize, i32)>,
        mut f: impl FnMut(u32),
    ) {
        if (0..3).all(|k| c[k] >= 1 && c[k] + 1 < self.n[k]) {
            let base = self.index(c) as i32;
            let offsets: &[i32] = match slab {
                None => &self.block,
                Some((k, o)) => &self.faces[2 * k + (o > 0) as usize],
            };
            for &d in offsets {
                let cell = (base + d) as u32;
                if self.is_occupied(cell) {
                    f(cell);
                }
            }
            return;
        }
        let range = |k: usize| match slab {
            Some((sk, o)) if sk == k => o..=o,
            _ => -1..=1,
        };
        for oz in range(2) {
            let Some(z) = self.shifted(c[2], 2, oz) else {
                continue;
            };
            for oy in range(1) {
                let Some(y) = self.shifted(c[1], 1, oy) else {
                    continue;
                };
                for ox in range(0) {
                    let Some(x) = self.shifted(c[0], 0, ox) else {
                        continue;
                    };
                    let cell = self.index([x, y, z]);
                    if self.is_occupied(cell) {
                        f(cell);
                    }
                }
            }
        }
    }

    pub fn heap_bytes(&self) -> usize {
        (self.head.capacity() + self.next.capacity() + self.prev.capacity()) * 4
            + self.occupied.capacity() * 8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A removal undone by `restore` leaves every list, link and occupancy bit as it was.
    #[test]
    fn restore_undoes_a_move() {
        let mut g = Grid::new(50.0, 4.28, 4.28, [true, true, false], 8);
        for i in 0..6 {
            g.insert(i, i % 2);
        }
        g.insert(6, 7);
        let list = |g: &Grid, c: u32| {
            let mut v = vec![];
            let mut j = g.first(c);
            while j != NONE {
                v.push(j);
                j = g.next(j);
            }
            v
        };
        let before: Vec<_> = (0..8).map(|c| (list(&g, c), g.is_occupied(c))).collect();
        for (i, to) in [(2, 7), (4, 3), (0, 1), (6, 0)] {
            let from = if i == 6 { 7 } else { i % 2 };
            let links = g.links(i);
            g.remove(i, from);
            g.insert(i, to);
            g.remove(i, to);
            g.restore(i, from, links);
            let after: Vec<_> = (0..8).map(|c| (list(&g, c), g.is_occupied(c))).collect();
            assert_eq!(after, before, "moving {i} to {to} and back");
        }
    }

    /// The interior fast path visits exactly the cells the general path does.
    #[test]
    fn interior_offsets_match_the_general_path() {
        let mut g = Grid::new(50.0, 4.28, 4.28, [true, true, false], 11 * 11 * 11);
        let n = g.n[0];
        assert_eq!(n, 11);
        for c in 0..g.cell_count() as u32 {
            g.insert(c, c);
        }
        for c in [[1, 1, 1], [3, 5, 7], [n - 2, n - 2, n - 2]] {
            for slab in [
                None,
                Some((0, -1)),
                Some((0, 1)),
                Some((1, -1)),
                Some((1, 1)),
                Some((2, -1)),
                Some((2, 1)),
            ] {
                let mut fast = vec![];
                g.for_each_neighbour_cell(c, slab, |x| fast.push(x));
                let mut slow = vec![];
                let range = |k: usize| match slab {
                    Some((sk, o)) if sk == k => o..=o,
                    _ => -1..=1,
                };
                for oz in range(2) {
                    for oy in range(1) {
                        for ox in range(0) {
                            let p = [c[0] as i32 + ox, c[1] as i32 + oy, c[2] as i32 + oz];
                            slow.push(g.index(p.map(|x| x as u32)));
                        }
                    }
                }
                fast.sort();
                slow.sort();
                assert_eq!(fast, slow, "cell {c:?} slab {slab:?}");
            }
        }
    }

    #[test]
    fn lists_and_neighbours() {
        let mut g = Grid::new(30.0, 4.28, 4.28, [true, true, false], 4);
        assert_eq!(g.n, [7, 7, 7]);
        assert!(g.side >= 4.28);
        for i in 0..4 {
            g.insert(i, 5);
        }
        g.remove(2, 5);
        g.remove(3, 5);
        let mut seen = vec![];
        let mut j = g.first(5);
        while j != NONE {
            seen.push(j);
            j = g.next(j);
        }
        assert_eq!(seen, vec![1, 0]);
        // Only occupied cells are visited, and the bitmap follows inserts and removes.
        let mut visited = vec![];
        g.for_each_neighbour_cell(g.coords(5), None, |c| visited.push(c));
        assert_eq!(visited, vec![5]);
        g.remove(1, 5);
        assert!(g.is_occupied(5));
        g.remove(0, 5);
        assert!(!g.is_occupied(5));
        visited.clear();
        g.for_each_neighbour_cell(g.coords(5), None, |c| visited.push(c));
        assert!(visited.is_empty());
        let mut g = Grid::new(30.0, 4.28, 4.28, [true, true, false], 343);
        for c in 0..343 {
            g.insert(c, c);
        }
        // A corner cell: x and y wrap, z is cut at the wall.
        let mut cells = vec![];
        g.for_each_neighbour_cell([0, 0, 0], None, |c| cells.push(c));
        assert_eq!(cells.len(), 18);
        cells.sort();
        cells.dedup();
        assert_eq!(cells.len(), 18);
        let mut face = vec![];
        g.for_each_neighbour_cell([0, 0, 3], Some((0, -1)), |c| face.push(g.coords(c)));
        assert_eq!(face.len(), 9);
        assert!(face.iter().all(|c| c[0] == 6));
    }
}

//! The event queue: one entry per particle, keyed by the time of its earliest pending event.
//!
//! An indexed 4-ary min-heap (the four children of a node, 16 bytes each, share a cache line,
//! and the tree is half as deep as a binary one): `update` moves a particle's key in O(log N), so
//! a re-predicted particle replaces its entry instead of leaving a stale one behind. Keys (event
//! times, never negative or NaN) are compared as integers with the particle id as tie-break, so
//! the pop order is a total order that depends on the keys alone (not on the history of the
//! heap): a queue rebuilt from a checkpoint pops in exactly the same order. A particle with no
//! event has key `f64::INFINITY`.

const ARITY: usize = 4;

/// A key: the bit pattern of a non-negative time, which orders like the time itself (+inf last),
/// so comparisons are integer comparisons.
#[derive(Clone, Copy, Debug)]
struct Entry {
    t: u64,
    id: u32,
}

#[inline]
fn key_bits(t: f64) -> u64 {
    debug_assert!(t >= 0.0, "event time {t} is negative or NaN");
    // Adding +0 turns a -0 into +0, whose bit pattern is the smallest.
    (t + 0.0).to_bits()
}

#[inline]
fn before(a: Entry, b: Entry) -> bool {
    (a.t, a.id) < (b.t, b.id)
}

#[derive(Clone, Debug)]
pub struct EventQueue {
    heap: Vec<Entry>,
    pos: Vec<u32>,
}

impl EventQueue {
    /// A queue holding particle `i` at key `keys[i]`.
    pub fn new(keys: &[f64]) -> Self {
        let heap: Vec<Entry> = keys
            .iter()
            .enumerate()
            .map(|(i, &t)| Entry {
                t: key_bits(t),
                id: i as u32,
            })
            .collect();
        let pos = (0..keys.len() as u32).collect();
        let mut q = EventQueue { heap, pos };
        for p in (0..q.heap.len().div_ceil(ARITY)).rev() {
            q.sift_down(p);
        }
        q
    }

    pub fn len(&self) -> usize {
        self.heap.len()
    }

    pub fn is_empty(&self) -> bool {
        self.heap.is_empty()
    }

    /// The particle with the earliest key, and the key.
    #[inline]
    pub fn peek(&self) -> (f64, u32) {
        let e = self.heap[0];
        (f64::from_bits(e.t), e.id)
    }

    /// The key of particle `id`.
    pub fn key(&self, id: u32) -> f64 {
        f64::from_bits(self.heap[self.pos[id as usize] as usize].t)
    }

    /// Sets the key of particle `id`.
    #[inline]
    pub fn update(&mut self, id: u32, t: f64) {
        let p = self.pos[id as usize] as usize;
        let old = self.heap[p];
        let new = Entry { t: key_bits(t), id };
        self.heap[p] = new;
        if before(new, old) {
            self.sift_up(p);
        } else {
            self.sift_down(p);
        }
    }

    #[inline]
    fn place(&mut self, p: usize, e: Entry) {
        self.heap[p] = e;
        self.pos[e.id as usize] = p as u32;
    }

    fn sift_up(&mut self, mut p: usize) {
        let e = self.heap[p];
        while p > 0 {
            let parent = (p - 1) / ARITY;
            let pe = self.heap[parent];
            if !before(e, pe) {
                break;
            }
            self.place(p, pe);
            p = parent;
        }
        self.place(p, e);
    }

    fn sift_down(&mut self, mut p: usize) {
        let n = self.heap.len();
        let e = self.heap[p];
        loop {
            let first = ARITY * p + 1;
            if first >= n {
                break;
            }
            let mut c = first;
            for k in first + 1..(first + ARITY).min(n) {
                if before(self.heap[k], self.heap[c]) {
                    c = k;
                }
            }
            let ce = self.heap[c];
            if !before(ce, e) {
                break;
            }
            self.place(p, ce);
            p = c;
        }
        self.place(p, e);
    }

    /// Bytes held by the queue.
    pub fn heap_bytes(&self) -> usize {
        self.heap.capacity() * std::mem::size_of::<Entry>() + self.pos.capacity() * 4
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use std::collections::BTreeSet;

    /// The obviously correct reference: an ordered set of (time bits, id).
    struct Reference {
        set: BTreeSet<(u64, u32)>,
        keys: Vec<f64>,
    }

    // Times here are non-negative, where the bit pattern orders like the value.
    fn bits(t: f64) -> u64 {
        t.to_bits()
    }

    #[test]
    fn agrees_with_a_reference_queue() {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
        let n = 257;
        let keys: Vec<f64> = (0..n).map(|_| rng.random_range(0..50) as f64).collect();
        let mut q = EventQueue::new(&keys);
        let mut r = Reference {
            set: keys
                .iter()
                .enumerate()
                .map(|(i, &t)| (bits(t), i as u32))
                .collect(),
            keys: keys.clone(),
        };
        for step in 0..20000 {
            let (t, id) = q.peek();
            let &(rt, rid) = r.set.iter().next().unwrap();
            assert_eq!((bits(t), id), (rt, rid), "step {step}");
            // Re-key the top (like an executed event) and one random particle (like a partner).
            for who in [id, rng.random_range(0..n as u32)] {
                let nt = if rng.random_bool(0.05) {
                    f64::INFINITY
                } else {
                    t + rng.random_range(0..20) as f64 // many ties on purpose
                };
                r.set.remove(&(bits(r.keys[who as usize]), who));
                r.keys[who as usize] = nt;
                r.set.insert((bits(nt), who));
                q.update(who, nt);
                assert_eq!(q.key(who), nt);
            }
        }
    }
}

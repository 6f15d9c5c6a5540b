//! A calendar queue (after Paul, J. Comput. Phys. 221, 615 (2007)): the same keys, the same pop
//! order and the same interface as the 4-ary heap of [`super::queue`], in O(1) per update.
//!
//! Time is cut into buckets of width `w`. The events of the current bucket (and any earlier one)
//! sit in a small binary heap (`near`); those of the next B - 1 buckets in unsorted doubly linked
//! lists, one per bucket (B, a power of two, is at least N); later ones in a second binary heap
//! (`far`). When `near` runs empty the current bucket advances and the next bucket's list moves
//! into it. An update is then an unlink and a link, or a push into a heap of a few entries,
//! instead of a sift through log4 N levels of a heap far larger than the cache.
//!
//! The pop order is exactly the heap's: every key in a later bucket is larger than every key in
//! `near`, and `near` orders by the whole `u128` (time bits, external id, internal index). The
//! width follows the event rate: every N pops it is set to [`EVENTS_PER_BUCKET`] mean intervals
//! between pops, when it is off by more than a factor 2 (a rebuild, O(N)).

use super::mem::Big;
use super::queue::{entry, int_of, time_of};

/// Events per bucket the width aims at. Chosen by measurement (BENCHMARKS.md, "queue").
pub const EVENTS_PER_BUCKET: f64 = 16.0;

const NONE: u32 = u32::MAX;
const OFF: u8 = 0;
const NEAR: u8 = 1;
const LISTED: u8 = 2;
const FAR: u8 = 3;

#[derive(Clone, Debug)]
pub struct CalendarQueue {
    /// Per internal index: its entry, where it is, its place there (heap position or links).
    key: Big<u128>,
    place: Big<u8>,
    pos: Big<u32>,
    next: Big<u32>,
    prev: Big<u32>,
    head: Big<u32>,
    listed: usize,
    near: Vec<u128>,
    far: Vec<u128>,
    /// The current bucket (absolute: floor(t / w)).
    cur: u64,
    inv_w: f64,
    mask: u64,
    /// Pops since the width was last looked at, and the time then.
    pops: u64,
    mark: f64,
}

impl CalendarQueue {
    /// A queue holding internal index `i` at key `keys[i]`, with external id `ext[i]`.
    pub fn new(keys: &[f64], ext: &[u32]) -> Self {
        assert_eq!(keys.len(), ext.len());
        let n = keys.len();
        let buckets = n.next_power_of_two().max(16);
        let finite: Vec<f64> = keys.iter().copied().filter(|t| t.is_finite()).collect();
        let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
        let mean = finite.iter().sum::<f64>() / finite.len().max(1) as f64;
        // One event per particle, spread over about (mean - lo): pops come every (mean - lo) / n.
        let w = EVENTS_PER_BUCKET * (mean - lo) / finite.len().max(1) as f64;
        let mut q = CalendarQueue {
            key: (0..n).map(|i| entry(keys[i], ext[i], i as u32)).collect(),
            place: vec![OFF; n].into(),
            pos: vec![0; n].into(),
            next: vec![NONE; n].into(),
            prev: vec![NONE; n].into(),
            head: vec![NONE; buckets].into(),
            listed: 0,
            near: Vec::new(),
            far: Vec::new(),
            cur: 0,
            inv_w: 1.0,
            mask: buckets as u64 - 1,
            pops: 0,
            mark: if lo.is_finite() { lo } else { 0.0 },
        };
        q.rebuild(if w > 0.0 && w.is_finite() { w } else { 1.0 });
        q
    }

    /// Re-files every entry with buckets of width `w`, the current one holding the earliest.
    fn rebuild(&mut self, w: f64) {
        self.inv_w = 1.0 / w;
        self.near.clear();
        self.far.clear();
        self.head.fill(NONE);
        self.listed = 0;
        self.place.fill(OFF);
        let first = self
            .key
            .iter()
            .copied()
            .min()
            .map_or(f64::INFINITY, time_of);
        self.cur = if first.is_finite() {
            self.bucket(first)
        } else {
            0
        };
        for i in 0..self.key.len() as u32 {
            self.file(i);
        }
        self.settle();
    }

    #[inline]
    fn bucket(&self, t: f64) -> u64 {
        // A saturating cast: huge times go to the last bucket, which is always far.
        (t * self.inv_w) as u64
    }

    pub fn len(&self) -> usize {
        self.key.len()
    }

    pub fn is_empty(&self) -> bool {
        self.key.is_empty()
    }

    /// The internal index with the earliest key, and the key (+inf when no particle has one).
    #[inline]
    pub fn peek(&self) -> (f64, u32) {
        match self.near.first() {
            Some(&e) => (time_of(e), int_of(e)),
            None => (f64::INFINITY, 0),
        }
    }

    /// The next earliest entry of `near` (the root's earlier child), if any.
    #[inline]
    pub fn runner_up(&self) -> Option<u32> {
        let m = match (self.near.get(1), self.near.get(2)) {
            (Some(&a), Some(&b)) => a.min(b),
            (Some(&a), None) => a,
            _ => return None,
        };
        Some(int_of(m))
    }

    /// The key of internal index `i`.
    pub fn key(&self, i: u32) -> f64 {
        time_of(self.key[i as usize])
    }

    /// Sets the key of internal index `i`, whose external id is `ext`.
    #[inline]
    pub fn update(&mut self, i: u32, ext: u32, t: f64) {
        if self.near.first().is_some_and(|&e| int_of(e) == i) {
            self.count_pop(time_of(self.near[0]));
        }
        self.unfile(i);
        self.key[i as usize] = entry(t, ext, i);
        self.file(i);
        self.settle();
    }

    /// Every N pops: the width is set again when it is off by more than a factor 2.
    #[inline]
    fn count_pop(&mut self, now: f64) {
        self.pops += 1;
        if self.pops < self.key.len().max(64) as u64 {
            return;
        }
        let w = EVENTS_PER_BUCKET * (now - self.mark) / self.pops as f64;
        self.pops = 0;
        self.mark = now;
        let ratio = w * self.inv_w;
        if w > 0.0 && w.is_finite() && !(0.5..=2.0).contains(&ratio) {
            self.rebuild(w);
        }
    }

    /// Puts i where its key belongs.
    #[inline]
    fn file(&mut self, i: u32) {
        let e = self.key[i as usize];
        let t = time_of(e);
        if t == f64::INFINITY {
            self.place[i as usize] = OFF;
            return;
        }
        let b = self.bucket(t);
        if b <= self.cur {
            self.place[i as usize] = NEAR;
            push(&mut self.near, &mut self.pos, e);
        } else if b - self.cur <= self.mask {
            self.place[i as usize] = LISTED;
            let s = (b & self.mask) as usize;
            let h = self.head[s];
            self.next[i as usize] = h;
            self.prev[i as usize] = NONE;
            if h != NONE {
                self.prev[h as usize] = i;
            }
            self.head[s] = i;
            self.listed += 1;
        } else {
            self.place[i as usize] = FAR;
            push(&mut self.far, &mut self.pos, e);
        }
    }

    /// Takes i out of wherever it is.
    #[inline]
    fn unfile(&mut self, i: u32) {
        let at = self.pos[i as usize] as usize;
        match self.place[i as usize] {
            NEAR => remove(&mut self.near, &mut self.pos, at),
            FAR => remove(&mut self.far, &mut self.pos, at),
            LISTED => {
                let (p, n) = (self.prev[i as usize], self.next[i as usize]);
                if p == NONE {
                    let s = (self.bucket(time_of(self.key[i as usize])) & self.mask) as usize;
                    self.head[s] = n;
                } else {
                    self.next[p as usize] = n;
                }
                if n != NONE {
                    self.prev[n as usize] = p;
                }
                self.listed -= 1;
            }
            _ => {}
        }
        self.place[i as usize] = OFF;
    }

    /// Advances the current bucket until `near` holds the earliest key (or nothing is left).
    #[inline]
    fn settle(&mut self) {
        while self.near.is_empty() {
            if self.listed == 0 {
                let Some(&e) = self.far.first() else {
                    return;
                };
                // Nothing in the lists: jump to the far heap's first bucket.
                self.cur = self.bucket(time_of(e));
            } else {
                self.cur += 1;
            }
            // The far entries the calendar now reaches move in.
            while let Some(&e) = self.far.first() {
                if self.bucket(time_of(e)) - self.cur > self.mask {
                    break;
                }
                remove(&mut self.far, &mut self.pos, 0);
                let i = int_of(e);
                self.place[i as usize] = OFF;
                self.file(i);
            }
            let s = (self.cur & self.mask) as usize;
            let mut i = std::mem::replace(&mut self.head[s], NONE);
            while i != NONE {
                let n = self.next[i as usize];
                self.listed -= 1;
                self.place[i as usize] = NEAR;
                push(&mut self.near, &mut self.pos, self.key[i as usize]);
                i = n;
            }
        }
    }

    /// Renames internal indices after the records were re-sorted: `new_of_old[i]` is the new
    /// internal index of the record that was at `i`. The order does not change.
    pub fn rename(&mut self, new_of_old: &[u32]) {
        let n = self.key.len();
        let ren = |x: u32| {
            if x == NONE {
                NONE
            } else {
                new_of_old[x as usize]
            }
        };
        let rekey = |e: u128| (e & !(u32::MAX as u128)) | new_of_old[int_of(e) as usize] as u128;
        let mut key = vec![0; n];
        let mut place = vec![OFF; n];
        let mut pos = vec![0; n];
        let mut next = vec![NONE; n];
        let mut prev = vec![NONE; n];
        for (old, &new) in new_of_old.iter().enumerate() {
            let new = new as usize;
            key[new] = rekey(self.key[old]);
            place[new] = self.place[old];
            pos[new] = self.pos[old];
            next[new] = ren(self.next[old]);
            prev[new] = ren(self.prev[old]);
        }
        for h in self.head.iter_mut() {
            *h = ren(*h);
        }
        for e in self.near.iter_mut().chain(self.far.iter_mut()) {
            *e = rekey(*e);
        }
        (self.key, self.place, self.pos, self.next, self.prev) = (
            key.into(),
            place.into(),
            pos.into(),
            next.into(),
            prev.into(),
        );
    }

    /// Bytes held by the queue.
    pub fn heap_bytes(&self) -> usize {
        self.key.capacity() * 16
            + self.place.capacity()
            + (self.pos.capacity() + self.next.capacity() + self.prev.capacity()) * 4
            + self.head.capacity() * 4
            + (self.near.capacity() + self.far.capacity()) * 16
    }
}

/// Binary min-heap operations on `h`, keeping `pos[int_of(e)]` the position of each entry.
#[inline]
fn push(h: &mut Vec<u128>, pos: &mut [u32], e: u128) {
    h.push(e);
    let last = h.len() - 1;
    up(h, pos, last);
}

#[inline]
fn remove(h: &mut Vec<u128>, pos: &mut [u32], p: usize) {
    let last = h.pop().expect("an entry to remove");
    if p < h.len() {
        let old = h[p];
        h[p] = last;
        pos[int_of(last) as usize] = p as u32;
        if last < old {
            up(h, pos, p);
        } else {
            down(h, pos, p);
        }
    }
}

#[inline]
fn up(h: &mut [u128], pos: &mut [u32], mut p: usize) {
    let e = h[p];
    while p > 0 {
        let parent = (p - 1) / 2;
        if h[parent] <= e {
            break;
        }
        h[p] = h[parent];
        pos[int_of(h[p]) as usize] = p as u32;
        p = parent;
    }
    h[p] = e;
    pos[int_of(e) as usize] = p as u32;
}

#[inline]
fn down(h: &mut [u128], pos: &mut [u32], mut p: usize) {
    let e = h[p];
    loop {
        let mut c = 2 * p + 1;
        if c >= h.len() {
            break;
        }
        if c + 1 < h.len() && h[c + 1] < h[c] {
            c += 1;
        }
        if h[c] >= e {
            break;
        }
        h[p] = h[c];
        pos[int_of(h[p]) as usize] = p as u32;
        p = c;
    }
    h[p] = e;
    pos[int_of(e) as usize] = p as u32;
}

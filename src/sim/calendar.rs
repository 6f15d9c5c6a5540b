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
// Where an entry is, held in `prev` when it is not in a list (a listed entry's `prev` is its
// predecessor, or NONE at the head of its list): the three values no internal index takes.
const NEAR: u32 = u32::MAX - 1;
const FAR: u32 = u32::MAX - 2;
const OFF: u32 = u32::MAX - 3;

/// What the calendar keeps of one internal index, in 20 bytes read together: its key's time and
/// external id (the entry is rebuilt from them and the index), its heap position (in `near` or
/// `far`) or its successor (in a list), and its predecessor in a list or the tag of where else
/// it is.
#[repr(C, packed(4))]
#[derive(Clone, Copy, Debug)]
struct Entry {
    time: f64,
    ext: u32,
    link: u32,
    prev: u32,
}

const _: () = assert!(std::mem::size_of::<Entry>() == 20);

#[derive(Clone, Debug)]
pub struct CalendarQueue {
    /// Per internal index (20 bytes, where an entry, a place byte, a position and two links in
    /// five arrays took 29).
    s: Big<Entry>,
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
        assert!(
            n < OFF as usize,
            "{n} particles: the calendar holds fewer than 2^32 - 3"
        );
        let buckets = n.next_power_of_two().max(16);
        let (lo, w) = first_width(keys.iter().copied());
        let mut q = CalendarQueue {
            s: keys
                .iter()
                .zip(ext)
                .map(|(&t, &ext)| Entry {
                    time: t + 0.0,
                    ext,
                    link: 0,
                    prev: OFF,
                })
                .collect(),
            head: vec![NONE; buckets].into(),
            listed: 0,
            near: Vec::new(),
            far: Vec::new(),
            cur: 0,
            inv_w: 1.0,
            mask: buckets as u64 - 1,
            pops: 0,
            mark: lo,
        };
        q.rebuild(w);
        q
    }

    /// The width set again from the keys alone, as [`CalendarQueue::new`] sets it.
    pub fn retune(&mut self) {
        let (lo, w) = first_width(self.s.iter().map(|e| e.time));
        (self.mark, self.pops) = (lo, 0);
        self.rebuild(w);
    }

    #[inline]
    fn entry(&self, i: u32) -> u128 {
        entry(self.s[i as usize].time, self.s[i as usize].ext, i)
    }

    /// Re-files every entry with buckets of width `w`, the current one holding the earliest.
    fn rebuild(&mut self, w: f64) {
        self.inv_w = 1.0 / w;
        self.near.clear();
        self.far.clear();
        self.head.fill(NONE);
        self.listed = 0;
        for e in self.s.iter_mut() {
            e.prev = OFF;
        }
        let first = self.s.iter().map(|e| e.time).fold(f64::INFINITY, f64::min);
        self.cur = if first.is_finite() {
            self.bucket(first)
        } else {
            0
        };
        for i in 0..self.s.len() as u32 {
            self.file(i);
        }
        self.settle();
        // A width far off (the first one, from keys alone) can have filed most entries in a
        // heap; its room is given back so that it does not stay held for the rest of the run.
        for h in [&mut self.near, &mut self.far] {
            h.shrink_to(2 * h.len());
        }
    }

    #[inline]
    fn bucket(&self, t: f64) -> u64 {
        // A saturating cast: huge times go to the last bucket, which is always far.
        (t * self.inv_w) as u64
    }

    pub fn len(&self) -> usize {
        self.s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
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

    /// See [`super::queue::Queue::earliest_excluding`]: searched in `near` only.
    #[inline]
    pub fn earliest_excluding(&self, skip: &[u32]) -> Option<u128> {
        let h = &self.near;
        let found = super::queue::best_first(
            h.len(),
            |p| h[p],
            |p| (2 * p + 1)..(2 * p + 3).min(h.len()),
            skip,
        );
        if found.is_some() {
            return found;
        }
        // Every entry of `near` skipped (or none there): the earliest past them is in the
        // first of the next few buckets that holds one not skipped. Each bucket holds the
        // entries of one bucket time, all later than `near`'s and earlier than the next
        // bucket's.
        for b in self.cur + 1..self.cur + 4 {
            if b - self.cur > self.mask {
                break;
            }
            let mut best = None;
            let mut i = self.head[(b & self.mask) as usize];
            while i != NONE {
                if !skip.contains(&i) {
                    let e = self.entry(i);
                    best = Some(best.map_or(e, |m: u128| m.min(e)));
                }
                i = self.s[i as usize].link;
            }
            if best.is_some() {
                return best;
            }
        }
        None
    }

    /// The key of internal index `i`.
    pub fn key(&self, i: u32) -> f64 {
        self.s[i as usize].time
    }

    /// Sets the key of internal index `i`, whose external id is `ext`.
    #[inline]
    pub fn update(&mut self, i: u32, ext: u32, t: f64) {
        if self.near.first().is_some_and(|&e| int_of(e) == i) {
            self.count_pop(time_of(self.near[0]));
        }
        self.unfile(i);
        // As the heap's entry holds it: a -0 as +0.
        self.s[i as usize].time = t + 0.0;
        self.s[i as usize].ext = ext;
        self.file(i);
        self.settle();
    }

    /// Every N pops: the width is set again when it is off by more than a factor 2.
    #[inline]
    fn count_pop(&mut self, now: f64) {
        self.pops += 1;
        if self.pops < self.s.len().max(64) as u64 {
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
        let t = self.s[i as usize].time;
        if t == f64::INFINITY {
            self.s[i as usize].prev = OFF;
            return;
        }
        let b = self.bucket(t);
        if b <= self.cur {
            self.s[i as usize].prev = NEAR;
            let e = self.entry(i);
            push(&mut self.near, &mut self.s, e);
        } else if b - self.cur <= self.mask {
            let s = (b & self.mask) as usize;
            let h = self.head[s];
            self.s[i as usize].link = h;
            self.s[i as usize].prev = NONE;
            if h != NONE {
                self.s[h as usize].prev = i;
            }
            self.head[s] = i;
            self.listed += 1;
        } else {
            self.s[i as usize].prev = FAR;
            let e = self.entry(i);
            push(&mut self.far, &mut self.s, e);
        }
    }

    /// Takes i out of wherever it is.
    #[inline]
    fn unfile(&mut self, i: u32) {
        let at = self.s[i as usize].link;
        match self.s[i as usize].prev {
            OFF => return,
            NEAR => remove(&mut self.near, &mut self.s, at as usize),
            FAR => remove(&mut self.far, &mut self.s, at as usize),
            p => {
                // Listed: `at` is the successor, `p` the predecessor or NONE.
                if p == NONE {
                    let s = (self.bucket(self.s[i as usize].time) & self.mask) as usize;
                    self.head[s] = at;
                } else {
                    self.s[p as usize].link = at;
                }
                if at != NONE {
                    self.s[at as usize].prev = p;
                }
                self.listed -= 1;
            }
        }
        self.s[i as usize].prev = OFF;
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
                remove(&mut self.far, &mut self.s, 0);
                let i = int_of(e);
                self.s[i as usize].prev = OFF;
                self.file(i);
            }
            let s = (self.cur & self.mask) as usize;
            let mut i = std::mem::replace(&mut self.head[s], NONE);
            while i != NONE {
                let n = self.s[i as usize].link;
                self.listed -= 1;
                self.s[i as usize].prev = NEAR;
                let e = self.entry(i);
                push(&mut self.near, &mut self.s, e);
                i = n;
            }
        }
    }

    /// Renames internal indices after the records were re-sorted: `new_of_old[i]` is the new
    /// internal index of the record that was at `i`. The order does not change.
    pub fn rename(&mut self, new_of_old: &[u32]) {
        let n = self.s.len();
        // Indices are renamed; NONE and the tags stay.
        let ren = |x: u32| {
            if x >= OFF { x } else { new_of_old[x as usize] }
        };
        let rekey = |e: u128| (e & !(u32::MAX as u128)) | new_of_old[int_of(e) as usize] as u128;
        let mut s = vec![
            Entry {
                time: 0.0,
                ext: 0,
                link: 0,
                prev: OFF,
            };
            n
        ];
        for (old, &new) in new_of_old.iter().enumerate() {
            let mut e = self.s[old];
            // A heap position stays; a list successor is an index.
            if !matches!(e.prev, NEAR | FAR | OFF) {
                e.link = ren(e.link);
            }
            e.prev = ren(e.prev);
            s[new as usize] = e;
        }
        for h in self.head.iter_mut() {
            *h = ren(*h);
        }
        for e in self.near.iter_mut().chain(self.far.iter_mut()) {
            *e = rekey(*e);
        }
        self.s = s.into();
    }

    /// Bytes held by the queue.
    pub fn heap_bytes(&self) -> usize {
        self.s.capacity() * std::mem::size_of::<Entry>()
            + self.head.capacity() * 4
            + (self.near.capacity() + self.far.capacity()) * 16
    }
}

/// The earliest finite key and the first width: [`EVENTS_PER_BUCKET`] mean intervals between
/// pops, estimated from the earlier half of the keys (the median's distance from the earliest
/// over the number below it). The mean of all keys, used before, is thrown far off by a few
/// particles whose next event lies ages away (a slow particle alone in the clustered gas): the
/// width came out thousands of times too wide and the whole queue was filed in `near`.
fn first_width(keys: impl Iterator<Item = f64>) -> (f64, f64) {
    let mut finite: Vec<f64> = keys.filter(|t| t.is_finite()).collect();
    if finite.is_empty() {
        return (0.0, 1.0);
    }
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let half = finite.len() / 2;
    let (_, &mut median, _) = finite.select_nth_unstable_by(half, f64::total_cmp);
    let w = EVENTS_PER_BUCKET * (median - lo) / half.max(1) as f64;
    (lo, if w > 0.0 && w.is_finite() { w } else { 1.0 })
}

/// Binary min-heap operations on `h`, keeping `pos[int_of(e)].link` the position of each entry.
#[inline]
fn push(h: &mut Vec<u128>, pos: &mut [Entry], e: u128) {
    h.push(e);
    let last = h.len() - 1;
    up(h, pos, last);
}

#[inline]
fn remove(h: &mut Vec<u128>, pos: &mut [Entry], p: usize) {
    let last = h.pop().expect("an entry to remove");
    if p < h.len() {
        let old = h[p];
        h[p] = last;
        pos[int_of(last) as usize].link = p as u32;
        if last < old {
            up(h, pos, p);
        } else {
            down(h, pos, p);
        }
    }
}

#[inline]
fn up(h: &mut [u128], pos: &mut [Entry], mut p: usize) {
    let e = h[p];
    while p > 0 {
        let parent = (p - 1) / 2;
        if h[parent] <= e {
            break;
        }
        h[p] = h[parent];
        pos[int_of(h[p]) as usize].link = p as u32;
        p = parent;
    }
    h[p] = e;
    pos[int_of(e) as usize].link = p as u32;
}

#[inline]
fn down(h: &mut [u128], pos: &mut [Entry], mut p: usize) {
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
        pos[int_of(h[p]) as usize].link = p as u32;
        p = c;
    }
    h[p] = e;
    pos[int_of(e) as usize].link = p as u32;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Keys as in the clustered gas: most within one unit, a few ages away. The first width
    /// follows the many, so the current bucket holds a few entries and not the whole queue, and
    /// the queue holds 20 bytes per entry and 4 per bucket, with no heap room left over.
    #[test]
    fn a_few_distant_keys_do_not_widen_the_first_buckets() {
        let n: usize = 4096;
        let keys: Vec<f64> = (0..n)
            .map(|i| {
                if i % 512 == 0 {
                    1e9 * (1 + i) as f64
                } else {
                    (i * 7919 % n) as f64 / n as f64
                }
            })
            .collect();
        let ext: Vec<u32> = (0..n as u32).collect();
        let q = CalendarQueue::new(&keys, &ext);
        assert!(
            (1..=4 * EVENTS_PER_BUCKET as usize).contains(&q.near.len()),
            "{} entries in the current bucket",
            q.near.len()
        );
        // The distant keys (8 of them) beyond the calendar's reach are in the far heap.
        assert_eq!(q.far.len(), 8);
        let room = q.near.capacity() + q.far.capacity();
        assert!(
            room <= 2 * (q.near.len() + q.far.len()),
            "{room} entries of room"
        );
        assert_eq!(
            q.heap_bytes(),
            20 * n + 4 * n.next_power_of_two() + 16 * room
        );
        // A width far too wide files every finite key in `near`; the next rebuild gives the
        // room back.
        let mut wide = q.clone();
        let w = 1.0 / wide.inv_w;
        wide.rebuild(1e12);
        assert!(wide.near.len() >= n - 8, "{} in near", wide.near.len());
        wide.rebuild(w);
        assert_eq!(wide.near.len(), q.near.len());
        let room = wide.near.capacity() + wide.far.capacity();
        assert!(
            room <= 2 * (q.near.len() + q.far.len()),
            "{room} entries of room"
        );
        // The earliest key is the first out.
        let lo = keys.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(q.peek().0, lo);
    }
}

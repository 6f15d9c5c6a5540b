//! The event queue: one entry per particle, keyed by the time of its earliest pending event.
//!
//! An indexed 4-ary min-heap: `update` moves a particle's key in O(log N), so a re-predicted
//! particle replaces its entry instead of leaving a stale one behind. The four children of a node
//! sit in one 64-byte cache line (the root is stored at position 3, so every group of siblings
//! starts on a line boundary), and the tree is half as deep as a binary one. Unused places of the
//! last line hold the largest entry, so a node's children are always compared four at a time.
//!
//! An entry is one `u128`: the bit pattern of the event time (a non-negative time orders like its
//! bits, +inf last), then the particle's external id (its index in the initial state, fixed for
//! the whole run), then its internal index (where its record lives now; re-sorting the records
//! for memory locality changes it). Ordering the whole integer orders by (time, external id), a
//! total order on the keys alone, independent of the history of the heap and of where records
//! live: a queue rebuilt from a checkpoint, or after a re-sort, pops in exactly the same order.
//! A particle with no event has time `f64::INFINITY`.

use super::mem::Big;
#[inline]
fn key_bits(t: f64) -> u64 {
    debug_assert!(t >= 0.0, "event time {t} is negative or NaN");
    // Adding +0 turns a -0 into +0, whose bit pattern is the smallest.
    (t + 0.0).to_bits()
}

#[inline]
pub(crate) fn entry(t: f64, ext: u32, int: u32) -> u128 {
    ((key_bits(t) as u128) << 64) | ((ext as u128) << 32) | int as u128
}

#[inline]
pub(crate) fn int_of(e: u128) -> u32 {
    e as u32
}

#[inline]
pub(crate) fn time_of(e: u128) -> f64 {
    f64::from_bits((e >> 64) as u64)
}

/// Particles from which the simulator keeps its events in the calendar queue rather than the
/// heap: below, the heap fits the cache and is as fast or faster; above, the calendar saves the
/// cache misses of deep sifts. Chosen by measurement (BENCHMARKS.md, "queue").
pub const CALENDAR_FROM: usize = 1 << 17;

/// The simulator's queue: the 4-ary heap, or from [`CALENDAR_FROM`] particles on the calendar.
/// Both pop in exactly the same order, so a run gives the same bits with either.
#[derive(Clone, Debug)]
pub enum Queue {
    Heap(EventQueue),
    Calendar(super::calendar::CalendarQueue),
}

impl Queue {
    pub fn new(keys: &[f64], ext: &[u32]) -> Self {
        if keys.len() >= CALENDAR_FROM {
            Self::calendar(keys, ext)
        } else {
            Self::heap(keys, ext)
        }
    }

    /// Sets the calendar's bucket width from the keys it holds now (after they were all set
    /// one by one on a queue made empty); the heap has nothing to set. The order is unchanged.
    pub fn retune(&mut self) {
        if let Queue::Calendar(q) = self {
            q.retune();
        }
    }

    pub fn calendar(keys: &[f64], ext: &[u32]) -> Self {
        Queue::Calendar(super::calendar::CalendarQueue::new(keys, ext))
    }
    pub fn heap(keys: &[f64], ext: &[u32]) -> Self {
        Queue::Heap(EventQueue::new(keys, ext))
    }
    #[inline]
    pub fn peek(&self) -> (f64, u32) {
        match self {
            Queue::Heap(q) => q.peek(),
            Queue::Calendar(q) => q.peek(),
        }
    }
    /// The internal index most likely to come next after the earliest (a hint for prefetching
    /// its record; the event being handled can still come first again).
    #[inline]
    pub fn runner_up(&self) -> Option<u32> {
        match self {
            Queue::Heap(q) => q.runner_up(),
            Queue::Calendar(q) => q.runner_up(),
        }
    }
    /// The earliest entry whose internal index is not in `skip`, as the queue holds it now:
    /// what would be the earliest if `skip`'s keys were all later. `None` when it is not among
    /// the entries the search reaches (the calendar's earliest bucket, a few dozen entries of
    /// the heap's top); then the caller waits for `skip`'s keys.
    #[inline]
    pub fn earliest_excluding(&self, skip: &[u32]) -> Option<u128> {
        match self {
            Queue::Heap(q) => q.earliest_excluding(skip),
            Queue::Calendar(q) => q.earliest_excluding(skip),
        }
    }
    pub fn key(&self, i: u32) -> f64 {
        match self {
            Queue::Heap(q) => q.key(i),
            Queue::Calendar(q) => q.key(i),
        }
    }
    #[inline]
    pub fn update(&mut self, i: u32, ext: u32, t: f64) {
        match self {
            Queue::Heap(q) => q.update(i, ext, t),
            Queue::Calendar(q) => q.update(i, ext, t),
        }
    }
    pub fn rename(&mut self, new_of_old: &[u32]) {
        match self {
            Queue::Heap(q) => q.rename(new_of_old),
            Queue::Calendar(q) => q.rename(new_of_old),
        }
    }
    pub fn heap_bytes(&self) -> usize {
        match self {
            Queue::Heap(q) => q.heap_bytes(),
            Queue::Calendar(q) => q.heap_bytes(),
        }
    }
}

/// The earliest entry of a min-heap (`len` places, `get` an entry, `children` a place's
/// children) whose internal index is not in `skip`: best first from the root, since no entry
/// of a subtree is earlier than its root. Gives up (`None`) when the search would hold more
/// than a few dozen places, or reaches an empty one.
#[inline]
pub(crate) fn best_first(
    len: usize,
    get: impl Fn(usize) -> u128,
    children: impl Fn(usize) -> std::ops::Range<usize>,
    skip: &[u32],
) -> Option<u128> {
    const ROOM: usize = 48;
    if len == 0 {
        return None;
    }
    let mut open = [(0u128, 0usize); ROOM];
    open[0] = (get(0), 0);
    let mut n = 1;
    while n > 0 {
        let k = (0..n).min_by_key(|&k| open[k].0).expect("an open place");
        let (e, p) = open[k];
        n -= 1;
        open[k] = open[n];
        if e == u128::MAX {
            return None;
        }
        if !skip.contains(&int_of(e)) {
            return Some(e);
        }
        for c in children(p) {
            if n == ROOM {
                return None;
            }
            open[n] = (get(c), c);
            n += 1;
        }
    }
    None
}

/// Four siblings, one cache line.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Line([u128; 4]);

/// Entries are stored from position 3 on (the root), so the children 4p + 1 .. 4p + 4 of the
/// node at logical position p are exactly line p + 1.
const OFFSET: usize = 3;

#[derive(Clone, Debug)]
pub struct EventQueue {
    lines: Big<Line>,
    len: usize,
    /// Logical heap position of each internal index.
    pos: Big<u32>,
}

impl EventQueue {
    /// A queue holding internal index `i` at key `keys[i]`, with external id `ext[i]`.
    pub fn new(keys: &[f64], ext: &[u32]) -> Self {
        assert_eq!(keys.len(), ext.len());
        let len = keys.len();
        let mut q = EventQueue {
            lines: vec![Line([u128::MAX; 4]); (len + OFFSET).div_ceil(4) + 1].into(),
            len,
            pos: (0..len as u32).collect(),
        };
        for (i, (&t, &x)) in keys.iter().zip(ext).enumerate() {
            q.set(i, entry(t, x, i as u32));
        }
        for p in (0..len.div_ceil(4)).rev() {
            q.sift_down(p);
        }
        q
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    #[inline]
    fn get(&self, p: usize) -> u128 {
        let k = p + OFFSET;
        self.lines[k / 4].0[k % 4]
    }

    #[inline]
    fn set(&mut self, p: usize, e: u128) {
        let k = p + OFFSET;
        self.lines[k / 4].0[k % 4] = e;
    }

    /// The internal index with the earliest key, and the key.
    #[inline]
    pub fn peek(&self) -> (f64, u32) {
        let e = self.get(0);
        (f64::from_bits((e >> 64) as u64), int_of(e))
    }

    /// The root's earliest child: the next earliest entry.
    #[inline]
    pub fn runner_up(&self) -> Option<u32> {
        let c = self.lines[1].0;
        let m = c[0].min(c[1]).min(c[2].min(c[3]));
        (m != u128::MAX).then(|| int_of(m))
    }

    /// See [`Queue::earliest_excluding`].
    #[inline]
    pub fn earliest_excluding(&self, skip: &[u32]) -> Option<u128> {
        best_first(
            self.len,
            |p| self.get(p),
            |p| (4 * p + 1)..(4 * p + 5).min(self.len),
            skip,
        )
    }

    /// The key of internal index `i`.
    pub fn key(&self, i: u32) -> f64 {
        f64::from_bits((self.get(self.pos[i as usize] as usize) >> 64) as u64)
    }

    /// Sets the key of internal index `i`, whose external id is `ext`.
    #[inline]
    pub fn update(&mut self, i: u32, ext: u32, t: f64) {
        let p = self.pos[i as usize] as usize;
        let old = self.get(p);
        let new = entry(t, ext, i);
        self.set(p, new);
        if new < old {
            self.sift_up(p);
        } else {
            self.sift_down(p);
        }
    }

    /// Renames internal indices after the records were re-sorted: `new_of_old[i]` is the new
    /// internal index of the record that was at `i`. The order of the heap does not change.
    pub fn rename(&mut self, new_of_old: &[u32]) {
        for p in 0..self.len {
            let e = self.get(p);
            let new = new_of_old[int_of(e) as usize];
            self.set(p, (e & !(u32::MAX as u128)) | new as u128);
            self.pos[new as usize] = p as u32;
        }
    }

    #[inline]
    fn place(&mut self, p: usize, e: u128) {
        self.set(p, e);
        self.pos[int_of(e) as usize] = p as u32;
    }

    fn sift_up(&mut self, mut p: usize) {
        let e = self.get(p);
        while p > 0 {
            let parent = (p - 1) / 4;
            let pe = self.get(parent);
            if e >= pe {
                break;
            }
            self.place(p, pe);
            p = parent;
        }
        self.place(p, e);
    }

    fn sift_down(&mut self, mut p: usize) {
        let e = self.get(p);
        loop {
            let first = 4 * p + 1;
            if first >= self.len {
                break;
            }
            // The four children share line p + 1; places past the end hold u128::MAX.
            let c = self.lines[p + 1].0;
            // The grandchildren's four lines, one of which the next level reads: asked for now,
            // they arrive while this level compares (a hint; no value depends on it).
            if let Some(g) = self.lines.get(first + 1..first + 5) {
                for line in g {
                    super::prefetch(line);
                }
            }
            let (a, ia) = if c[1] < c[0] { (c[1], 1) } else { (c[0], 0) };
            let (b, ib) = if c[3] < c[2] { (c[3], 3) } else { (c[2], 2) };
            let (m, im) = if b < a { (b, ib) } else { (a, ia) };
            if m >= e {
                break;
            }
            self.place(p, m);
            p = first + im;
        }
        self.place(p, e);
    }

    /// Bytes held by the queue.
    pub fn heap_bytes(&self) -> usize {
        self.lines.capacity() * std::mem::size_of::<Line>() + self.pos.capacity() * 4
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use std::collections::BTreeSet;

    // Times here are non-negative, where the bit pattern orders like the value.
    fn bits(t: f64) -> u64 {
        t.to_bits()
    }

    /// Against the obviously correct reference (an ordered set of (time bits, external id)), with
    /// many equal times, external ids that are not the internal indices, and renames between.
    /// Both queues (the heap and the calendar) against the reference, with clustered ties, and
    /// with times spread over many decades (the calendar's far heap and its width changes).
    #[test]
    fn agrees_with_a_reference_queue() {
        for make in [Queue::heap, Queue::calendar] {
            for spread in [false, true] {
                check_against_reference(make, spread);
            }
        }
    }

    fn check_against_reference(make: fn(&[f64], &[u32]) -> Queue, spread: bool) {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
        for n in [1usize, 2, 3, 4, 5, 6, 257, 3000] {
            let keys: Vec<f64> = (0..n).map(|_| rng.random_range(0..50) as f64).collect();
            // External id of internal index i: reversed, so ties go against the internal order.
            let mut ext: Vec<u32> = (0..n as u32).rev().collect();
            let mut q = make(&keys, &ext);
            let mut keys_by_ext = vec![0.0; n];
            for i in 0..n {
                keys_by_ext[ext[i] as usize] = keys[i];
            }
            let mut set: BTreeSet<(u64, u32)> =
                (0..n).map(|x| (bits(keys_by_ext[x]), x as u32)).collect();
            // Steps with two finite entries or more, and those of them with a hint.
            let (mut could, mut named) = (0usize, 0usize);
            let mut excluded = 0usize;
            // Its own stream, so that the steps above it draw what they drew without it.
            let mut other = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(8);
            for step in 0..20000 {
                if step % 5000 == 4999 {
                    // Re-sort: a random permutation of the internal indices.
                    let mut new_of_old: Vec<u32> = (0..n as u32).collect();
                    for k in (1..n).rev() {
                        new_of_old.swap(k, rng.random_range(0..=k));
                    }
                    let mut moved = vec![0; n];
                    for i in 0..n {
                        moved[new_of_old[i] as usize] = ext[i];
                    }
                    ext = moved;
                    q.rename(&new_of_old);
                }
                let (t, id) = q.peek();
                let &(rt, rx) = set.iter().next().unwrap();
                if t == f64::INFINITY {
                    // Nothing left: the calendar names no particle then.
                    assert_eq!(rt, bits(f64::INFINITY), "n {n} step {step}");
                    break;
                }
                assert_eq!((bits(t), ext[id as usize]), (rt, rx), "n {n} step {step}");
                // The prefetch hint names the second entry whenever it names one (the heap
                // always does with two entries or more).
                if set
                    .iter()
                    .nth(1)
                    .is_some_and(|&(t2, _)| t2 != bits(f64::INFINITY))
                {
                    could += 1;
                    named += q.runner_up().is_some() as usize;
                }
                match q.runner_up() {
                    Some(k) => {
                        let &(st, sx) = set.iter().nth(1).expect("a runner-up among two entries");
                        let got = (bits(q.key(k)), ext[k as usize]);
                        assert_eq!(got, (st, sx), "runner-up, n {n} step {step}");
                    }
                    None => assert!(n < 2 || matches!(q, Queue::Calendar(_)), "n {n}"),
                }
                // Past a few of the earliest internal indices, the earliest of the rest, when
                // the queue names one, is the reference's.
                let skip: Vec<u32> = (0..other.random_range(0..6usize))
                    .map(|_| other.random_range(0..n as u32))
                    .chain([id])
                    .collect();
                if let Some(e) = q.earliest_excluding(&skip) {
                    let want = set
                        .iter()
                        .find(|&&(_, x)| !skip.iter().any(|&k| ext[k as usize] == x))
                        .expect("an entry past the skipped ones");
                    let got = (bits(time_of(e)), ext[int_of(e) as usize]);
                    assert_eq!(got, *want, "past {skip:?}, n {n} step {step}");
                    excluded += 1;
                } else {
                    let distinct: BTreeSet<u32> = skip.iter().copied().collect();
                    assert!(
                        matches!(q, Queue::Calendar(_)) || distinct.len() >= n,
                        "the heap gave up past {skip:?}, n {n}"
                    );
                }
                // Re-key the top (like an executed event) and a random one (like a partner).
                for who in [id, rng.random_range(0..n as u32)] {
                    let nt = if rng.random_bool(0.05) {
                        f64::INFINITY
                    } else if spread {
                        // From a millionth to a million times the usual step, rate drifting.
                        let scale = 10f64.powi(rng.random_range(-6..=6)) * (1.0 + step as f64);
                        t + (rng.random_range(0..20) as f64 * scale).floor()
                    } else {
                        t + rng.random_range(0..20) as f64 // many ties on purpose
                    };
                    let x = ext[who as usize];
                    set.remove(&(bits(keys_by_ext[x as usize]), x));
                    keys_by_ext[x as usize] = nt;
                    set.insert((bits(nt), x));
                    q.update(who, x, nt);
                    assert_eq!(q.key(who), nt);
                }
            }
            assert!(
                excluded > 0 || n < 3,
                "no entry past the skipped ones, n {n}"
            );
            // The heap names the runner-up whenever there is one; the calendar whenever its
            // current bucket holds two entries: in 78 to 100 % of these steps.
            let share = named as f64 / could.max(1) as f64;
            if n >= 2 && could > 0 {
                let least = if matches!(q, Queue::Heap(_)) {
                    1.0
                } else {
                    0.7
                };
                assert!(
                    share >= least,
                    "runner-up named in {named} of {could} steps, n {n}"
                );
            }
        }
    }
}

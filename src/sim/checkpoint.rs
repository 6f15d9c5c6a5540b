//! Checkpoints: the full state of a [`Sim`] as bytes, from which a restored simulator continues
//! bit-identically. Taking one reads the state and changes nothing.
//!
//! Format (little endian): magic `SWEEPCK\0`, format version (u32), the parameters as JSON
//! (u32 length + bytes), the clock and energy accounts, the event counters, then per particle its
//! kinematics, its pending events and its bonds; then whether the gas is on neighbour lists, the
//! lists' skin and, if it is, every particle's sphere centre (version 3; version 2, without the
//! lists and the count of list exits, is still read). Particles are written in external-id order and
//! named by external id (partners, bonds), so the bytes do not depend on where the records live
//! (see [`Sim::resort`]). The cell lists and the queue are rebuilt: the queue's pop order is a
//! function of the keys alone, and pair predictions do not depend on the order of a cell's list
//! (ties go to the lower external id), so nothing of the trajectory is lost; the neighbour lists
//! are rebuilt from the centres, as a pair is listed exactly when its centres are within reach.

use super::cells::{Grid, NONE};
use super::lists::Lists;
use super::queue::Queue;
use super::{EventCounts, Kin, Pending, Sim, Slot};
use super::{Params, params::D};

const MAGIC: &[u8; 8] = b"SWEEPCK\0";
const VERSION: u32 = 3;
/// The oldest version this build reads.
const OLDEST: u32 = 2;

#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("not a sweep checkpoint (bad magic bytes)")]
    Magic,
    #[error(
        "checkpoint format version {0} is not supported (this build reads versions {OLDEST} to {VERSION})"
    )]
    Version(u32),
    #[error("checkpoint is truncated or corrupt: {0}")]
    Corrupt(String),
    #[error("the checkpoint's state cannot be trusted: {0}")]
    Untrusted(String),
}

struct Writer(Vec<u8>);

impl Writer {
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.0.extend_from_slice(&x.to_bits().to_le_bytes());
    }
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], CheckpointError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.b.len());
        let end = end.ok_or_else(|| {
            CheckpointError::Corrupt(format!("needs {n} more bytes at offset {}", self.at))
        })?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, CheckpointError> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, CheckpointError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn u64(&mut self) -> Result<u64, CheckpointError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    fn f64(&mut self) -> Result<f64, CheckpointError> {
        Ok(f64::from_bits(self.u64()?))
    }
}

/// The counters in their order in the bytes (version 2 has all but the last).
fn counts_fields(c: &mut EventCounts) -> [&mut u64; 11] {
    [
        &mut c.core_collisions,
        &mut c.bond_formations,
        &mut c.captures,
        &mut c.ruptures,
        &mut c.dc_reflections,
        &mut c.wall_hits,
        &mut c.cell_crossings,
        &mut c.stale,
        &mut c.rescans,
        &mut c.grazing,
        &mut c.list_exits,
    ]
}

impl Sim {
    /// The full state as bytes. Taking a checkpoint never changes the trajectory.
    pub fn checkpoint(&self) -> Vec<u8> {
        let mut w = Writer(Vec::with_capacity(self.slots.len() * 128 + 256));
        w.0.extend_from_slice(MAGIC);
        w.u32(VERSION);
        let params = serde_json::to_vec(&self.params).expect("parameters serialise");
        w.u32(params.len() as u32);
        w.0.extend_from_slice(&params);
        w.u32(self.grid.n[0]);
        w.f64(self.now);
        w.f64(self.e_initial);
        w.f64(self.e_restitution);
        let mut counts = self.counts;
        for c in counts_fields(&mut counts) {
            w.u64(*c);
        }
        let ext = |i: u32| {
            if i == NONE {
                NONE
            } else {
                self.slots[i as usize].kin.ext
            }
        };
        for &i in &self.int_of {
            let Slot {
                kin: k,
                pend: p,
                cc,
            } = &self.slots[i as usize];
            for x in k.r.iter().chain(&k.v) {
                w.f64(*x);
            }
            w.f64(k.t);
            w.u32(k.count);
            w.u32(self.grid.index(cc.map(u32::from)));
            w.f64(p.pair_t);
            w.f64(p.other_t);
            w.u32(ext(p.partner));
            w.u32(p.partner_count);
            w.0.push(p.pair_kind);
            w.0.push(p.other_kind);
            w.f64(p.pair2_t);
            w.u32(ext(p.partner2));
            w.u32(p.partner2_count);
            w.0.push(p.pair2_kind);
            w.f64(p.horizon);
        }
        // Partners by external id, in increasing order: the bytes do not depend on the order in
        // which the bonds (or, on neighbour lists, the list entries) happen to be kept.
        let mut b = Vec::new();
        for &i in &self.int_of {
            b.clear();
            b.extend(self.bonded_to(i).map(ext));
            b.sort_unstable();
            w.u32(b.len() as u32);
            for &j in &b {
                w.u32(j);
            }
        }
        w.0.push(self.lists.is_some() as u8);
        w.f64(self.skin);
        if let Some(l) = &self.lists {
            for &i in &self.int_of {
                for x in l.centre[i as usize] {
                    w.f64(x);
                }
            }
        }
        w.0
    }

    /// A simulator restored from [`Sim::checkpoint`] bytes.
    pub fn restore(bytes: &[u8]) -> Result<Sim, CheckpointError> {
        let mut r = Reader { b: bytes, at: 0 };
        if r.take(8).map_err(|_| CheckpointError::Magic)? != MAGIC {
            return Err(CheckpointError::Magic);
        }
        let version = r.u32()?;
        if !(OLDEST..=VERSION).contains(&version) {
            return Err(CheckpointError::Version(version));
        }
        let len = r.u32()? as usize;
        let params: Params = serde_json::from_slice(r.take(len)?)
            .map_err(|e| CheckpointError::Corrupt(format!("parameters: {e}")))?;
        let geo = params
            .validate()
            .map_err(|e| CheckpointError::Corrupt(format!("parameters: {e}")))?;
        let per_axis = r.u32()?;
        if !(super::params::MIN_CELLS..=u16::MAX as u32).contains(&per_axis)
            || geo.l / per_axis as f64 <= geo.dc
        {
            return Err(CheckpointError::Corrupt(format!(
                "{per_axis} cells per axis do not fit the box"
            )));
        }
        let n = params.n as usize;
        let periodic = [0, 1, 2].map(|k| params.boundary.periodic(k));
        let mut grid = Grid::with_cells(geo.l, per_axis, periodic, n);
        let now = r.f64()?;
        if !(now >= 0.0 && now.is_finite()) {
            return Err(CheckpointError::Corrupt(format!("the clock is at {now}")));
        }
        let e_initial = r.f64()?;
        let e_restitution = r.f64()?;
        let mut counts = EventCounts::default();
        let stored = if version == 2 { 10 } else { 11 };
        for c in counts_fields(&mut counts).into_iter().take(stored) {
            *c = r.u64()?;
        }
        let mut kin = Vec::with_capacity(n);
        let mut cells = Vec::with_capacity(n);
        let mut pending = Vec::with_capacity(n);
        for i in 0..n {
            let mut x = [0.0; 6];
            for c in x.iter_mut() {
                *c = r.f64()?;
            }
            let t = r.f64()?;
            let count = r.u32()?;
            let cell = r.u32()?;
            if cell as usize >= grid.cell_count() {
                return Err(CheckpointError::Corrupt(format!(
                    "particle {i} in cell {cell} of {}",
                    grid.cell_count()
                )));
            }
            kin.push(Kin {
                r: [x[0], x[1], x[2]],
                v: [x[3], x[4], x[5]],
                t,
                count,
                ext: i as u32,
            });
            cells.push(cell);
            let p = Pending {
                pair_t: r.f64()?,
                other_t: r.f64()?,
                partner: r.u32()?,
                partner_count: r.u32()?,
                pair_kind: r.u8()?,
                other_kind: r.u8()?,
                pair2_t: r.f64()?,
                partner2: r.u32()?,
                partner2_count: r.u32()?,
                pair2_kind: r.u8()?,
                horizon: r.f64()?,
            };
            if [p.pair_t, p.other_t, p.pair2_t, p.horizon]
                .iter()
                .any(|t| t.is_nan() || *t < 0.0)
                || !(t >= 0.0 && t.is_finite())
            {
                return Err(CheckpointError::Corrupt(format!(
                    "particle {i} has clock {t} and pending event times {}, {}, {} and horizon {}",
                    p.pair_t, p.other_t, p.pair2_t, p.horizon
                )));
            }
            if (p.pair_t.is_finite() && p.partner as usize >= n)
                || (p.pair2_t.is_finite() && p.partner2 as usize >= n)
            {
                return Err(CheckpointError::Corrupt(format!(
                    "particle {i} has partner {}",
                    p.partner
                )));
            }
            pending.push(p);
        }
        let mut bonds = Vec::with_capacity(n);
        for i in 0..n {
            let m = r.u32()? as usize;
            if m > n {
                return Err(CheckpointError::Corrupt(format!(
                    "particle {i} has {m} bonds"
                )));
            }
            let mut b = Vec::with_capacity(m);
            for _ in 0..m {
                let j = r.u32()?;
                if j as usize >= n {
                    return Err(CheckpointError::Corrupt(format!(
                        "particle {i} bonded to {j}"
                    )));
                }
                b.push(j);
            }
            bonds.push(b);
        }
        let (listed, skin) = if version >= 3 {
            let listed = match r.u8()? {
                0 => false,
                1 => true,
                x => return Err(CheckpointError::Corrupt(format!("list flag {x}"))),
            };
            let skin = r.f64()?;
            if !(skin > 0.0 && skin.is_finite()) {
                return Err(CheckpointError::Corrupt(format!("list skin {skin}")));
            }
            (listed, skin)
        } else {
            (false, super::LIST_SKIN)
        };
        for (i, p) in pending.iter().enumerate() {
            let single_ok = match p.other_kind {
                _ if !p.other_t.is_finite() => true,
                k if listed => {
                    k == super::WALL_LOW || k == super::WALL_HIGH || k == super::SPHERE_EXIT
                }
                k => k <= super::WALL_HIGH,
            };
            let pair_ok = |t: f64, k: u8| !t.is_finite() || super::PairKind::from_u8(k).is_some();
            if !single_ok || !pair_ok(p.pair_t, p.pair_kind) || !pair_ok(p.pair2_t, p.pair2_kind) {
                return Err(CheckpointError::Corrupt(format!(
                    "particle {i} has pending events of kinds {}, {} and {}",
                    p.pair_kind, p.pair2_kind, p.other_kind
                )));
            }
        }
        let mut lists = None;
        if listed {
            let mut l = Lists::new(n, geo.dc, skin);
            for c in l.centre.iter_mut() {
                for x in c.iter_mut() {
                    *x = r.f64()?;
                }
            }
            if geo.l / (per_axis as f64) < super::lists::reach(geo.dc, skin) {
                return Err(CheckpointError::Corrupt(format!(
                    "{per_axis} cells per axis are narrower than the lists' reach"
                )));
            }
            lists = Some(l);
        }
        if r.at != bytes.len() {
            return Err(CheckpointError::Corrupt(format!(
                "{} trailing bytes",
                bytes.len() - r.at
            )));
        }
        for (i, &cell) in cells.iter().enumerate() {
            grid.insert(i as u32, cell);
        }
        let keys: Vec<f64> = pending.iter().map(Pending::key).collect();
        let ids: Vec<u32> = (0..n as u32).collect();
        let mut sim = Sim {
            l: geo.l,
            dc: geo.dc,
            bond_reach2: (geo.dc * (1.0 + 1e-6)).powi(2),
            zmin: D / 2.0,
            zmax: geo.l - D / 2.0,
            params,
            now,
            slots: kin
                .into_iter()
                .zip(pending)
                .zip(cells)
                .map(|((kin, pend), cell)| Slot::new(kin, pend, cell, &grid))
                .collect(),
            queue: Queue::new(&keys, &ids),
            int_of: ids.into(),
            bonds,
            grid,
            counts,
            e_initial,
            e_restitution,
            resort_every: 0,
            until_resort: 0,
            adaptive: true,
            until_look: 0,
            lists: None,
            skin,
            threads: 1,
            deferred: None,
            pstats: super::ParallelStats::default(),
        };
        if let Some(mut l) = lists {
            sim.link_all(&mut l);
            sim.set_lists(l);
        }
        sim.set_resort_interval(super::RESORT_EVENTS_PER_PARTICLE);
        sim.start_looks();
        sim.check_restored().map_err(CheckpointError::Untrusted)?;
        Ok(sim)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small gas after some events, and the offset of particle 0's record in its checkpoint.
    fn state() -> (Sim, Vec<u8>, usize) {
        let p = Params {
            n: 200,
            phi: 0.05,
            ..Params::default()
        };
        let mut sim = Sim::new(&p).unwrap();
        sim.advance_events(20_000);
        let bytes = sim.checkpoint();
        let plen = serde_json::to_vec(&p).unwrap().len();
        let first = 8 + 4 + 4 + plen + 4 + 3 * 8 + 11 * 8;
        (sim, bytes, first)
    }

    fn refused(bytes: &[u8]) -> String {
        match Sim::restore(bytes) {
            Err(CheckpointError::Untrusted(why)) => why,
            Err(e) => panic!("refused for another reason: {e}"),
            Ok(_) => panic!("a damaged state was restored"),
        }
    }

    #[test]
    fn a_restored_state_is_checked_before_it_is_trusted() {
        let (sim, bytes, first) = state();
        let back = Sim::restore(&bytes).unwrap();
        assert_eq!(back.checkpoint(), bytes, "a good state restores as it was");
        assert_eq!(back.kinetic_energy(), sim.kinetic_energy());

        let put = |at: usize, x: f64| {
            let mut b = bytes.clone();
            b[at..at + 8].copy_from_slice(&x.to_bits().to_le_bytes());
            b
        };
        let get =
            |at: usize| f64::from_bits(u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap()));
        // Particle 0's velocity x, a part in 10^3 larger: nothing moves out of place, but the
        // energy account no longer balances.
        let vx = first + 24;
        let why = refused(&put(vx, 1.001 * get(vx)));
        assert!(why.contains("energy account"), "{why}");
        // A NaN position.
        let why = refused(&put(first, f64::NAN));
        assert!(why.contains("particle 0 has position [NaN"), "{why}");
        // Particle 0 put onto particle 1: its position, velocity and clock copied (records are
        // in external-id order, 105 bytes each).
        let rec = 6 * 8 + 8 + 4 + 4 + 8 + 8 + 4 + 4 + 1 + 1 + 8 + 4 + 4 + 1 + 8;
        let mut b = bytes.clone();
        b.copy_within(first + rec..first + rec + 56, first);
        let why = refused(&b);
        assert!(
            why.contains("overlaps") || why.contains("outside its cell"),
            "{why}"
        );
    }
}

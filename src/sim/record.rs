//! The per-particle records of the event loop: kinematics ([`Kin`]), pending events
//! ([`Pending`]) and the 128-byte [`Slot`] that holds both, and the kinds of event.

use super::cells::{Grid, NONE};

/// Kinematic state of one particle: 64 bytes, one cache line.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub(crate) struct Kin {
    /// Position at the particle's own time `t`.
    pub(super) r: [f64; 3],
    pub(super) v: [f64; 3],
    pub(super) t: f64,
    /// Incremented whenever the velocity changes: predictions made against an older value are stale.
    pub(super) count: u32,
    /// External id: the particle's index in the initial state, snapshots and checkpoints.
    pub(super) ext: u32,
}

/// Everything the event loop touches for one particle (128 bytes: checked below).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(128))]
pub(crate) struct Slot {
    pub(super) kin: Kin,
    pub(super) pend: Pending,
    /// Coordinates of the particle's cell.
    pub(super) cc: [u16; 3],
}

const _: () = assert!(std::mem::size_of::<Slot>() == 128);

impl Slot {
    /// A particle's record, its cell coordinates derived from its cell index.
    pub(super) fn new(kin: Kin, pend: Pending, cell: u32, grid: &Grid) -> Slot {
        Slot {
            kin,
            pend,
            cc: grid.coords(cell).map(|x| x as u16),
        }
    }
}

/// What a pair event does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum PairKind {
    /// Hard-core contact at d (forms a bond in the thin film model).
    Core = 0,
    /// An unbonded pair approaching through d_c (thick film model): the bond forms.
    Capture = 1,
    /// A bonded pair reaching d_c moving apart: rupture or inward reflection.
    Exit = 2,
}

impl PairKind {
    pub(super) fn from_u8(x: u8) -> Option<PairKind> {
        match x {
            0 => Some(PairKind::Core),
            1 => Some(PairKind::Capture),
            2 => Some(PairKind::Exit),
            _ => None,
        }
    }
}

/// Single-particle events: `2 k + (v_k > 0)` is a cell crossing on axis k; walls follow, then
/// the exit from a neighbour-list sphere ([`lists`]).
pub(super) const WALL_LOW: u8 = 6;
pub(super) const WALL_HIGH: u8 = 7;
pub(super) const SPHERE_EXIT: u8 = 8;
pub(super) const NO_EVENT: u8 = 255;

/// The pending events of one particle: its two earliest pair predictions (so that a stale first
/// one usually falls back on the second instead of a rescan of 27 cells) and its next cell
/// crossing or wall hit.
///
/// `horizon` is the earliest time among the predictions it dropped (beyond the two kept) since
/// its last full scan. A kept prediction is the particle's true next pair event only if it is
/// earlier than the horizon: a later one (say, found by a crossing after a stale pop) may hide a
/// dropped earlier one, so then the particle rescans.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Pending {
    pub(super) pair_t: f64,
    pub(super) other_t: f64,
    pub(super) pair2_t: f64,
    pub(super) horizon: f64,
    pub(super) partner: u32,
    pub(super) partner_count: u32,
    pub(super) partner2: u32,
    pub(super) partner2_count: u32,
    pub(super) pair_kind: u8,
    pub(super) pair2_kind: u8,
    pub(super) other_kind: u8,
}

impl Pending {
    pub(super) const EMPTY: Pending = Pending {
        pair_t: f64::INFINITY,
        other_t: f64::INFINITY,
        pair2_t: f64::INFINITY,
        horizon: f64::INFINITY,
        partner: NONE,
        partner_count: 0,
        partner2: NONE,
        partner2_count: 0,
        pair_kind: NO_EVENT,
        pair2_kind: NO_EVENT,
        other_kind: NO_EVENT,
    };

    #[inline]
    pub(super) fn key(&self) -> f64 {
        self.pair_t.min(self.other_t)
    }

    /// Drops the first pair prediction; the second takes its place. Returns whether the new first
    /// one can be trusted (it is earlier than everything dropped); if not, the caller rescans.
    #[inline]
    pub(super) fn pop_pair(&mut self) -> bool {
        self.pair_t = self.pair2_t;
        self.partner = self.partner2;
        self.partner_count = self.partner2_count;
        self.pair_kind = self.pair2_kind;
        self.pair2_t = f64::INFINITY;
        self.partner2 = NONE;
        self.partner2_count = 0;
        self.pair2_kind = NO_EVENT;
        self.pair_t.is_finite() && self.pair_t < self.horizon
    }

    /// Keeps the two earliest of the offered predictions, ordered by (time, partner's external
    /// id: `jx` is j's, `ext` gives any other's); the time of anything dropped lowers the horizon.
    #[inline]
    pub(super) fn offer(
        &mut self,
        t: f64,
        j: u32,
        jx: u32,
        count: u32,
        kind: u8,
        ext: impl Fn(u32) -> u32,
    ) {
        // (t, jx) before (kt, ext(k)); equal times are rare, so the lookup is too.
        let before = |kt: f64, k: u32| t < kt || (t == kt && k != NONE && jx < ext(k));
        if before(self.pair_t, self.partner) {
            if j != self.partner {
                if j != self.partner2 {
                    self.horizon = self.horizon.min(self.pair2_t);
                }
                self.pair2_t = self.pair_t;
                self.partner2 = self.partner;
                self.partner2_count = self.partner_count;
                self.pair2_kind = self.pair_kind;
            }
            self.pair_t = t;
            self.partner = j;
            self.partner_count = count;
            self.pair_kind = kind;
        } else if j == self.partner {
            // A second prediction of the kept first pair: the earlier one stands.
        } else if before(self.pair2_t, self.partner2) {
            if j != self.partner2 {
                self.horizon = self.horizon.min(self.pair2_t);
            }
            self.pair2_t = t;
            self.partner2 = j;
            self.partner2_count = count;
            self.pair2_kind = kind;
        } else if j != self.partner2 {
            self.horizon = self.horizon.min(t);
        }
    }
}

//! Sample times: log-spaced over the whole run, plus a dense linear band around t0 where the
//! gas turns from cooling to aggregating. A pure function of its inputs, so a resumed run samples
//! at exactly the same times.

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Schedule {
    /// First sample, in units of t0.
    pub start_t0: f64,
    /// Log-spaced samples per decade of time.
    pub per_decade: u32,
    /// The dense band [band_lo, band_hi] t0 ...
    pub band_lo_t0: f64,
    pub band_hi_t0: f64,
    /// ... with this many evenly spaced samples.
    pub band_samples: u32,
}

impl Default for Schedule {
    fn default() -> Self {
        Schedule {
            start_t0: 0.01,
            per_decade: 20,
            band_lo_t0: 0.5,
            band_hi_t0: 2.0,
            band_samples: 31,
        }
    }
}

impl Schedule {
    /// Sample times in (0, t_end], sorted and distinct: the schedule's own times (log-spaced and
    /// the band, which do not depend on the end) up to the end, and the end itself unless one of
    /// them lies within [`SAME_TIME`] of it, in which case that one is the last sample.
    ///
    /// So the times of a later end begin with those of an earlier end, but for the earlier
    /// end's own sample: a run extended from one end to a later one samples at exactly the
    /// times of a run made to the later end at once.
    pub fn times(&self, t0: f64, t_end: f64) -> Vec<f64> {
        let mut out = Vec::new();
        if !(t_end > 0.0 && t0 > 0.0 && t_end.is_finite() && t0.is_finite()) {
            return out;
        }
        let last = t_end * (1.0 + SAME_TIME);
        let start = self.start_t0 * t0;
        if self.per_decade > 0 && start <= last {
            let decades = (last / start).log10();
            let steps = (decades * self.per_decade as f64).ceil() as u32 + 1;
            for k in 0..=steps {
                out.push(start * 10f64.powf(k as f64 / self.per_decade as f64));
            }
        }
        if self.band_samples > 1 {
            let (lo, hi) = (self.band_lo_t0 * t0, self.band_hi_t0 * t0);
            for k in 0..self.band_samples {
                out.push(lo + (hi - lo) * k as f64 / (self.band_samples - 1) as f64);
            }
        }
        // Past the end only by less than SAME_TIME, where it stands for the end: a time within
        // `last` but not `same_time` as the end (by rounding) would otherwise come before it.
        out.retain(|&t| t > 0.0 && (t <= t_end || same_time(t, t_end)));
        out.sort_by(f64::total_cmp);
        out.dedup_by(|a, b| same_time(*a, *b));
        if !out.last().is_some_and(|&l| same_time(l, t_end)) {
            out.push(t_end);
        }
        out
    }
}

/// Two sample times this close (relative) are one sample: the log-spaced and the band times
/// that are meant to be equal (1 t0 in both) differ by a few ulps.
pub const SAME_TIME: f64 = 1e-9;

/// Whether `a` and `b` are one sample time (within [`SAME_TIME`] of the larger).
pub fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= SAME_TIME * a.abs().max(b.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_spaced_with_a_dense_band_and_the_end() {
        let s = Schedule::default();
        let t = s.times(100.0, 1000.0);
        assert!((t[0] - 1.0).abs() < 1e-12);
        assert_eq!(*t.last().unwrap(), 1000.0);
        assert!(t.windows(2).all(|w| w[0] < w[1]));
        let band = t.iter().filter(|&&x| (50.0..=200.0).contains(&x)).count();
        assert!(band >= 31, "{band}");
        // Three decades at 20 per decade, plus the band (some log samples fall inside it).
        assert!(t.len() >= 61 + 20 && t.len() <= 61 + 31, "{}", t.len());
        assert_eq!(s.times(100.0, 1000.0), t, "a pure function");
        // A run shorter than the first sample still ends with one sample.
        assert_eq!(s.times(100.0, 0.5), vec![0.5]);
    }

    /// Worked out by hand: t0 = 5, t_end = 20, start 0.1 t0 = 0.5, 2 per decade (0.5, 1.58,
    /// 5, 15.8; 50 is past the end), a band of 2 from 1.000000002 t0 (5 + 10^-8, within
    /// 10^-9 t_end of the log sample at 5: one sample) to 2 t0 = 10, and the end.
    /// The times of a later end begin with those of an earlier end: all of them but the
    /// earlier end's own sample when that is not one of the schedule's times, and all of them
    /// when it is (an end on 1 t0 or on 1.6 t0, a band time, ends at the schedule's time, a few ulps off).
    #[test]
    fn a_later_end_begins_with_the_times_of_an_earlier_one() {
        let s = Schedule::default();
        let t0 = 37.25;
        for (e1, e2, on_schedule) in [
            (1.62, 3.2, false),
            (1.6, 3.2, true),
            (3.0, 52.0, false),
            (1.0, 3.2, true),
            (10.0, 20.0, true),
            (0.005, 0.02, false),
        ] {
            let (a, b) = (s.times(t0, e1 * t0), s.times(t0, e2 * t0));
            let shared = if on_schedule { a.len() } else { a.len() - 1 };
            assert_eq!(a[..shared], b[..shared], "{e1} t0 then {e2} t0");
            assert!(b[shared] > a[a.len() - 1], "{e1} t0 then {e2} t0");
            assert_eq!(*b.last().unwrap(), e2 * t0);
            if on_schedule {
                assert!(same_time(a[a.len() - 1], e1 * t0));
            } else {
                assert_eq!(a[a.len() - 1], e1 * t0);
                assert!(
                    !b.iter().any(|&t| same_time(t, e1 * t0)),
                    "the end {e1} t0 is no sample of the later run"
                );
            }
        }
    }

    #[test]
    fn times_by_hand() {
        let s = Schedule {
            start_t0: 0.1,
            per_decade: 2,
            band_lo_t0: 1.0000000002,
            band_hi_t0: 2.0,
            band_samples: 2,
        };
        let log = |k: f64| 0.5 * 10f64.powf(k / 2.0);
        assert_eq!(
            s.times(5.0, 20.0),
            vec![0.5, log(1.0), 5.0, 10.0, log(3.0), 20.0]
        );
        // No log samples; a band from 0 (t = 0 is not a sample) to t0.
        let band = Schedule {
            start_t0: 0.1,
            per_decade: 0,
            band_lo_t0: 0.0,
            band_hi_t0: 1.0,
            band_samples: 3,
        };
        assert_eq!(band.times(10.0, 20.0), vec![5.0, 10.0, 20.0]);
        // Neither log samples nor a band: the end alone.
        let none = Schedule {
            band_samples: 0,
            ..band.clone()
        };
        assert_eq!(none.times(10.0, 20.0), vec![20.0]);
        // A first sample at the edge of the search, t_end (1 + SAME_TIME): a log range of no
        // decade, and a time that by rounding is not `same_time` as the end (their difference
        // is 1.00000008e-9, the bound 1.000000001e-9), so past it. The end alone is sampled,
        // not that time and then the end before it.
        let edge = Schedule {
            start_t0: 1.0 * (1.0 + SAME_TIME),
            band_samples: 0,
            ..s.clone()
        };
        assert!(!same_time(edge.start_t0, 1.0));
        assert_eq!(edge.times(1.0, 1.0), vec![1.0]);
        // Within SAME_TIME of the end, the first sample stands for it and is the only one.
        let at_end = Schedule {
            start_t0: 1.0 + 0.5 * SAME_TIME,
            ..edge.clone()
        };
        assert_eq!(at_end.times(1.0, 1.0), vec![1.0 + 0.5 * SAME_TIME]);
        // The same at an end of 10^10, where SAME_TIME of it is 10 time units.
        assert_eq!(
            at_end.times(1e10, 1e10),
            vec![(1.0 + 0.5 * SAME_TIME) * 1e10]
        );
        // Nothing to sample.
        for (t0, end) in [
            (0.0, 10.0),
            (-1.0, 10.0),
            (10.0, 0.0),
            (10.0, -1.0),
            (f64::NAN, 10.0),
            (10.0, f64::NAN),
            (f64::INFINITY, 10.0),
            (10.0, f64::INFINITY),
        ] {
            assert!(s.times(t0, end).is_empty(), "t0 {t0}, end {end}");
        }
    }
}

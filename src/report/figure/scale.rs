//! An axis laid out: its range from the data, log or linear, and its ticks and labels.

use super::{Axis, Figure, Heat};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;

/// An axis as drawn: whether in log10, its range and ticks, all in plot coordinates (log10 of
/// the data on a log axis).
#[derive(Clone, Debug, PartialEq)]
pub struct Scale {
    pub log: bool,
    pub lo: f64,
    pub hi: f64,
    /// The range of the data alone (None without data).
    pub data: Option<(f64, f64)>,
    /// Labelled ticks: position and label.
    pub ticks: Vec<(f64, String)>,
    /// Unlabelled light grid lines.
    pub minor: Vec<f64>,
}

/// A data value in plot coordinates (log10 on a log axis), None where it cannot be drawn
/// (non-positive on a log axis, not finite).
pub(super) fn plot_coordinate(log: bool, v: f64) -> Option<f64> {
    if log {
        (v > 0.0 && v.is_finite()).then(|| v.log10())
    } else {
        v.is_finite().then_some(v)
    }
}

/// The least factor between the smallest and largest value for which an axis (or a colour
/// bar) is drawn in log10: below it a log axis would show at most one labelled tick.
pub(super) const LOG_MIN_FACTOR: f64 = 5.0;

impl Scale {
    /// A data value in plot coordinates, None where it cannot be drawn (non-positive on a log
    /// axis, not finite).
    pub fn to_plot(&self, v: f64) -> Option<f64> {
        plot_coordinate(self.log, v)
    }

    /// (low, high) of a standard error band about y, in plot coordinates.
    pub(super) fn band(&self, lo: f64, hi: f64) -> Option<(f64, f64)> {
        if !self.log {
            return (lo.is_finite() && hi.is_finite()).then_some((lo, hi));
        }
        let (y, s) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
        let c = self.to_plot(y)?;
        let d = s / y / std::f64::consts::LN_10;
        d.is_finite().then_some((c - d, c + d))
    }

    /// The share of the drawn range the data cover (1 without data, or with a single value,
    /// which is drawn in the middle).
    pub fn data_share(&self) -> f64 {
        match self.data {
            Some((a, b)) if self.hi > self.lo && b > a => (b - a) / (self.hi - self.lo),
            _ => 1.0,
        }
    }
}

/// A plotters coordinate over a [`Scale`]'s range whose key points are its ticks (bold grid
/// lines) and minor ticks (light ones).
pub(super) struct Ticked {
    inner: RangedCoordf64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ticked {
    pub(super) fn of(s: &Scale) -> Ticked {
        Ticked {
            inner: (s.lo..s.hi).into(),
            bold: s.ticks.iter().map(|t| t.0).collect(),
            light: s.minor.clone(),
        }
    }
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(v, limit)
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }
    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
}

/// Superscript digits for `10ⁿ` labels.
pub(super) fn superscript(n: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c as usize - '0' as usize]);
    }
    s
}

/// The label of m x 10^k (m a small integer): plain between 0.001 and 10^4, else `m×10ᵏ`.
pub(super) fn power_label(m: u32, k: i32) -> String {
    if (-3..=4).contains(&k) {
        let v = m as f64 * 10f64.powi(k);
        format!("{v:.*}", (-k).max(0) as usize)
    } else if m == 1 {
        format!("10{}", superscript(k))
    } else {
        format!("{m}×10{}", superscript(k))
    }
}

/// Ticks of a log axis over [lo, hi] (log10 units).
pub(super) fn log_ticks(lo: f64, hi: f64) -> (Vec<(f64, String)>, Vec<f64>) {
    let inside = |v: f64| v >= lo - 1e-12 && v <= hi + 1e-12;
    let (k0, k1) = (lo.floor() as i32, hi.ceil() as i32);
    let decades: Vec<i32> = (k0..=k1).filter(|&k| inside(k as f64)).collect();
    let mut ticks = vec![];
    let mut minor = vec![];
    if decades.len() >= 2 {
        // At most 8 labelled decades; the rest are light lines.
        let step = decades.len().div_ceil(8) as i32;
        for &k in &decades {
            if k.rem_euclid(step) == 0 {
                ticks.push((k as f64, power_label(1, k)));
            } else {
                minor.push(k as f64);
            }
        }
        if decades.len() <= 8 {
            for k in k0..=k1 {
                for m in 2..=9 {
                    let v = k as f64 + (m as f64).log10();
                    if inside(v) {
                        minor.push(v);
                    }
                }
            }
        }
    } else {
        for k in k0..=k1 {
            for m in 1..=9u32 {
                let v = k as f64 + (m as f64).log10();
                if !inside(v) {
                    continue;
                }
                if matches!(m, 1 | 2 | 5) {
                    ticks.push((v, power_label(m, k)));
                } else {
                    minor.push(v);
                }
            }
        }
    }
    (ticks, minor)
}

/// Ticks of a linear axis over [lo, hi]: multiples of 1, 2 or 5 times a power of ten, 4 to 9
/// of them.
pub(super) fn lin_ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return vec![];
    }
    let raw = span / 8.0;
    let e = raw.log10().floor() as i32;
    let base = 10f64.powi(e);
    let m = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|m| m * base >= raw * (1.0 - 1e-12))
        .unwrap_or(10.0);
    let step = m * base;
    let (e, m) = if m == 10.0 { (e + 1, 1.0) } else { (e, m) };
    let decimals = (-e).max(0) as usize;
    let big = lo.abs().max(hi.abs()) >= 1e6 || e < -4;
    let (k0, k1) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
    (k0..=k1)
        .map(|k| {
            let v = k as f64 * step;
            let label = if k == 0 {
                "0".to_string()
            } else if big {
                // k x m x 10^e, written as a mantissa times 10^e.
                let mant = k as f64 * m;
                format!("{mant}×10{}", superscript(e))
            } else {
                format!("{v:.decimals$}")
            };
            (v, label)
        })
        .collect()
}

impl Figure {
    /// Both axes as drawn.
    pub fn scales(&self) -> (Scale, Scale) {
        let pts = self.data_points();
        // Whether each axis is drawn in log10: asked for, and over at least a factor 5.
        let wants_log = |axis: &Axis, vals: &mut dyn Iterator<Item = f64>| {
            if !axis.log || !axis.categories.is_empty() {
                return false;
            }
            let (a, b) = vals
                .filter(|v| *v > 0.0 && v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            a.is_finite() && b / a >= LOG_MIN_FACTOR
        };
        let xlog = wants_log(&self.x, &mut pts.iter().map(|p| p.0));
        let ylog = wants_log(&self.y, &mut pts.iter().map(|p| p.1));
        let mut range = [(f64::INFINITY, f64::NEG_INFINITY); 2];
        for &(x, y) in &pts {
            if let (Some(a), Some(b)) = (plot_coordinate(xlog, x), plot_coordinate(ylog, y)) {
                range[0] = (range[0].0.min(a), range[0].1.max(a));
                range[1] = (range[1].0.min(b), range[1].1.max(b));
            }
        }
        let scale = |axis: &Axis, log: bool, (a, b): (f64, f64)| {
            if !axis.categories.is_empty() {
                let n = axis.categories.len();
                return Scale {
                    log: false,
                    lo: -0.5,
                    hi: n as f64 - 0.5,
                    data: a.is_finite().then_some((a, b)),
                    ticks: axis
                        .categories
                        .iter()
                        .enumerate()
                        .map(|(k, c)| (k as f64, c.clone()))
                        .collect(),
                    minor: vec![],
                };
            }
            let data = a.is_finite().then_some((a, b));
            let (lo, hi) = match data {
                None => (0.0, 1.0),
                Some((a, b)) if b > a => (a - 0.05 * (b - a), b + 0.05 * (b - a)),
                // One value: half a decade, or 10 %, either side.
                Some((a, _)) if log => (a - 0.5, a + 0.5),
                Some((a, _)) => {
                    let w = if a == 0.0 { 1.0 } else { 0.1 * a.abs() };
                    (a - w, a + w)
                }
            };
            let (ticks, minor) = if log {
                log_ticks(lo, hi)
            } else {
                (lin_ticks(lo, hi), vec![])
            };
            Scale {
                log,
                lo,
                hi,
                data,
                ticks,
                minor,
            }
        };
        (
            scale(&self.x, xlog, range[0]),
            scale(&self.y, ylog, range[1]),
        )
    }
}

/// log10 of the smallest and largest positive value of a heat map.
pub(super) fn heat_range(h: &Heat) -> (f64, f64) {
    h.cells
        .iter()
        .map(|c| c.4)
        .filter(|v| *v > 0.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v.log10()), b.max(v.log10()))
        })
}

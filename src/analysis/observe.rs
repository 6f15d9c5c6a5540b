//! Everything measured at one sample time, from a snapshot, and the fits over a whole run.
//! To add an observable: a field in [`Observation`], computed in [`observe`], with a unit test of
//! its own module; the store and report pick it up from here.

use super::clusters::{ClusterStats, clusters, neighbour_pairs, radii_of_gyration};
use super::energy::{Partition, partition};
use super::fit::{Fit, FitError, fit_fractal_dimension, fit_gamma, fit_growth, fit_t0};
use super::fractal::{box_counts, fit_box_counting};
use crate::sim::{D, Snapshot};
use serde::Serialize;

#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Observation {
    pub t: f64,
    pub temperature: f64,
    pub partition: Partition,
    pub clusters: ClusterStats,
    /// (mass, radius of gyration) of every cluster of mass >= 2.
    pub gyration: Vec<(u32, f64)>,
}

/// Granular temperature T = (1 / 3N) sum m v^2 of a snapshot.
pub fn temperature(s: &Snapshot) -> f64 {
    let sum: f64 =
        s.v.iter()
            .map(|v| v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            .sum();
    crate::sim::MASS * sum / (3.0 * s.v.len() as f64)
}

pub fn observe(s: &Snapshot) -> Observation {
    let pairs = neighbour_pairs(s);
    let c = clusters(s, &pairs);
    let rg = radii_of_gyration(&c);
    let gyration = c
        .mass
        .iter()
        .zip(&rg)
        .filter(|(m, _)| **m >= 2)
        .map(|(&m, &r)| (m, r))
        .collect();
    Observation {
        t: s.t,
        temperature: temperature(s),
        partition: partition(s, &c),
        clusters: c.stats(s),
        gyration,
    }
}

/// Box counting of the largest cluster of a snapshot (unwrapped centres), box sides from d / 2
/// to the box side, 4 per doubling.
pub fn largest_cluster_box_counts(s: &Snapshot) -> Vec<(f64, u64)> {
    let pairs = neighbour_pairs(s);
    let c = clusters(s, &pairs);
    let Some(big) = (0..c.mass.len()).max_by_key(|&k| (c.mass[k], std::cmp::Reverse(k))) else {
        return vec![];
    };
    let pts: Vec<[f64; 3]> = (0..c.label.len())
        .filter(|&i| c.label[i] == big as u32)
        .map(|i| c.unwrapped[i])
        .collect();
    box_counts(&pts, D / 2.0, s.l, 4)
}

/// A fit, or why there is none: what the store and the report keep.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Fitted {
    Value(Fit),
    Missing { reason: String },
}

impl From<Result<Fit, FitError>> for Fitted {
    fn from(r: Result<Fit, FitError>) -> Self {
        match r {
            Ok(f) => Fitted::Value(f),
            Err(e) => Fitted::Missing {
                reason: e.to_string(),
            },
        }
    }
}

/// The exponents of one run, each with its window, error and goodness, or the reason it is missing.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Exponents {
    pub t0: Fitted,
    pub t0_theory: f64,
    pub gamma: Fitted,
    pub d_f: Fitted,
    /// D_f from the clusters of each sample alone, in t0 < t < t_c: (t, fit).
    pub d_f_by_sample: Vec<(f64, Fitted)>,
    pub d_f_box: Fitted,
    pub d_f_box_above: Fitted,
    pub l_co: Option<f64>,
    pub xi: Fitted,
    pub t_star: Option<f64>,
    /// The first sample time with a spanning cluster.
    pub t_c: Option<f64>,
    /// The first sample time with a cluster that wraps or is as long as the box (see
    /// [`t_c_long`]), or why there is none.
    pub t_c_long: Result<f64, String>,
    /// Mean coordination at the first sample with T < 0.06 dE.
    pub coordination_asymptotic: Option<f64>,
}

/// The window rules, documented and overridable.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Windows {
    /// t0 is fitted on the samples with T above this (T well above dE).
    pub t0_min_temperature: f64,
    /// gamma is fitted from the first sample with T at or below this to the end.
    pub gamma_max_temperature: f64,
    /// When set, gamma's window also starts no earlier than t_c, the first spanning sample: the
    /// paper's late law holds "when the system is strongly aggregated", and before t_c the
    /// window still holds the end of the transition. Off by default and then left out of the
    /// canonical text, so job ids planned before this key existed stay the same.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub gamma_from_t_c: bool,
    /// D_f (gyration) and xi use the samples from growth_from_t0 t0 up to, not including, t_c
    /// (or to the end): see [`growth_window`].
    pub growth_from_t0: f64,
    /// Smallest cluster mass in the D_f fit.
    pub d_f_min_mass: u32,
    /// t* is searched in [t_star_min_t0 t0, start of the growth window] ("t* fitted near t0").
    pub t_star_min_t0: f64,
    /// The asymptotic coordination is read at the first sample with T below this.
    pub asymptotic_temperature: f64,
}

impl Default for Windows {
    fn default() -> Self {
        Windows {
            t0_min_temperature: 5.0,
            gamma_max_temperature: 0.5,
            gamma_from_t_c: false,
            growth_from_t0: 1.0,
            d_f_min_mass: 3,
            t_star_min_t0: 0.5,
            asymptotic_temperature: 0.06,
        }
    }
}

/// What the fits read of one sample: a part of an [`Observation`], also rebuilt from a store's
/// rows by `sweep refit`.
#[derive(Clone, Debug, PartialEq)]
pub struct FitSample {
    pub t: f64,
    pub temperature: f64,
    pub n_clusters: usize,
    pub spanning: bool,
    /// Whether a cluster wraps or is box-long; `None` where it was not recorded.
    pub box_long: Option<bool>,
    pub coordination: f64,
    /// (mass, radius of gyration) of every cluster of mass >= 2.
    pub gyration: Vec<(u32, f64)>,
}

impl From<&Observation> for FitSample {
    fn from(o: &Observation) -> Self {
        FitSample {
            t: o.t,
            temperature: o.temperature,
            n_clusters: o.clusters.n_clusters,
            spanning: o.clusters.spanning,
            box_long: o.clusters.box_long,
            coordination: o.clusters.coordination,
            gyration: o.gyration.clone(),
        }
    }
}

/// All fits of a run from its observations (in time order) and the final box counts.
pub fn exponents(
    obs: &[Observation],
    final_boxes: &[(f64, u64)],
    t0_theory: f64,
    temperature0: f64,
    w: &Windows,
) -> Exponents {
    let samples: Vec<FitSample> = obs.iter().map(FitSample::from).collect();
    exponents_of(&samples, final_boxes, t0_theory, temperature0, w)
}

/// [`exponents`] from the fitted parts of the samples.
pub fn exponents_of(
    obs: &[FitSample],
    final_boxes: &[(f64, u64)],
    t0_theory: f64,
    temperature0: f64,
    w: &Windows,
) -> Exponents {
    let t: Vec<f64> = obs.iter().map(|o| o.t).collect();
    let temp: Vec<f64> = obs.iter().map(|o| o.temperature).collect();
    let t_c = obs.iter().find(|o| o.spanning).map(|o| o.t);
    let (from, to) = growth_window(t0_theory, t_c, w);
    let growing = |t: f64| t >= from && t < to;
    let gyr: Vec<(u32, f64)> = obs
        .iter()
        .filter(|o| growing(o.t))
        .flat_map(|o| o.gyration.iter().copied())
        .collect();
    let n_cl: Vec<f64> = obs.iter().map(|o| o.n_clusters as f64).collect();
    // fit_growth's window is closed: its upper end is the last time before `to`.
    let last = t
        .iter()
        .copied()
        .rev()
        .find(|&x| growing(x))
        .unwrap_or(from);
    let window = (from, last);
    let (xi, t_star) = match fit_growth(&t, &n_cl, window, w.t_star_min_t0 * t0_theory) {
        Ok((f, ts)) => (Fitted::Value(f), Some(ts)),
        Err(e) => (
            Fitted::Missing {
                reason: e.to_string(),
            },
            None,
        ),
    };
    // Below d every particle is a box of its own (a plateau, not structure): fit from d up.
    let boxes: Vec<(f64, u64)> = final_boxes
        .iter()
        .copied()
        .filter(|b| b.0 >= D * (1.0 - 1e-12))
        .collect();
    let (d_f_box, d_f_box_above, l_co) = match fit_box_counting(&boxes) {
        Ok((a, b, l)) => (Fitted::Value(a), Fitted::Value(b), Some(l)),
        Err(e) => (
            Fitted::Missing {
                reason: e.to_string(),
            },
            Fitted::Missing {
                reason: e.to_string(),
            },
            None,
        ),
    };
    Exponents {
        t0: fit_t0(&t, &temp, temperature0, w.t0_min_temperature).into(),
        t0_theory,
        gamma: gamma_of(&t, &temp, t_c, w).into(),
        d_f: fit_fractal_dimension(&gyr, w.d_f_min_mass).into(),
        d_f_by_sample: obs
            .iter()
            .filter(|o| growing(o.t))
            .map(|o| {
                (
                    o.t,
                    fit_fractal_dimension(&o.gyration, w.d_f_min_mass).into(),
                )
            })
            .collect(),
        d_f_box,
        d_f_box_above,
        l_co,
        xi,
        t_star,
        t_c,
        t_c_long: t_c_long(obs),
        coordination_asymptotic: obs
            .iter()
            .find(|o| o.temperature < w.asymptotic_temperature)
            .map(|o| o.coordination),
    }
}

/// The growth window of D_f (gyration) and of xi: from `growth_from_t0` t0 up to, but not
/// including, t_c (the first spanning sample), or to the end without one. A sample on the start
/// counts whatever its rounding (the schedule puts one at t0, and 0.01 t0 x 10^2 may land an
/// ulp below it), so the start is lowered by a part in 10^9. Returns [from, to).
pub fn growth_window(t0_theory: f64, t_c: Option<f64>, w: &Windows) -> (f64, f64) {
    let from = w.growth_from_t0 * t0_theory * (1.0 - 1e-9);
    (from, t_c.unwrap_or(f64::INFINITY))
}

/// The second spanning time: the first sample at which a cluster wraps or is as long as the
/// box along a periodic axis ([`super::clusters::box_long`]). It is never after t_c. Missing
/// when no sample has such a cluster, or when a sample before the first one has the rule
/// unrecorded (taken before it was kept: rerun the job to have it).
pub fn t_c_long(obs: &[FitSample]) -> Result<f64, String> {
    for (k, o) in obs.iter().enumerate() {
        match o.box_long {
            Some(true) => return Ok(o.t),
            Some(false) => {}
            None => {
                return Err(format!(
                    "box length not recorded from sample {k} on (stored before it was kept)"
                ));
            }
        }
    }
    Err("no box-long cluster by the end of the run".into())
}

/// gamma on its window: from the first sample with T <= gamma_max_temperature, and with
/// `gamma_from_t_c` from t_c on.
fn gamma_of(t: &[f64], temp: &[f64], t_c: Option<f64>, w: &Windows) -> Result<Fit, FitError> {
    let k0 = match (w.gamma_from_t_c, t_c) {
        (false, _) => 0,
        (true, Some(tc)) => t.partition_point(|&x| x < tc),
        (true, None) => return Err(FitError::NoSpanningCluster),
    };
    fit_gamma(&t[k0..], &temp[k0..], w.gamma_max_temperature)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::energy::Partition;

    /// T = m sum v^2 / 3N by hand: v = (1, 0, 0), (0, 2, 0), (1, 1, 1) give 1 + 4 + 3 = 8
    /// over 9.
    #[test]
    fn the_temperature_by_hand() {
        let s = Snapshot {
            t: 0.0,
            l: 100.0,
            boundary: crate::sim::Boundary::Walls,
            r: vec![[10.0, 10.0, 10.0], [20.0, 10.0, 10.0], [30.0, 10.0, 10.0]],
            v: vec![[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [1.0, 1.0, 1.0]],
            bonds: vec![],
        };
        assert_eq!(temperature(&s), 8.0 / 9.0);
    }

    /// Observations that follow the paper's laws exactly: Haff cooling to t0 then the late law,
    /// n_cl ~ (t - t*)^-2 after t0, clusters with r_g = m^(1/2), a spanning cluster from 4 t0.
    fn synthetic(t0: f64) -> Vec<Observation> {
        let (temp0, n, t_star) = (45.0, 1e5, 0.9 * t0);
        let mut out = vec![];
        let mut late_t: f64 = 0.3;
        let mut last_t: f64 = 0.0;
        for k in 1..=500 {
            let t = t0 * 0.01 * 1.015f64.powi(k);
            let temperature = if t < 0.8 * t0 {
                temp0 * (1.0 - t / t0).powi(2)
            } else {
                // dT/dt = -gamma exp(-1/T), gamma = 0.5, by small steps from the last sample.
                let mut tt = last_t.max(0.8 * t0);
                while tt < t {
                    late_t -= 0.01 * 0.5 * (-1.0 / late_t).exp();
                    tt += 0.01;
                }
                late_t
            };
            last_t = t;
            let n_cl = if t > t0 {
                (n * ((t - t_star) / (t0 - t_star)).powf(-2.0)).max(1.0)
            } else {
                n
            };
            let gyration = (2..40).map(|m| (m, (m as f64).sqrt())).collect();
            out.push(Observation {
                t,
                temperature,
                partition: Partition {
                    t_trans: 0.0,
                    t_rot: 0.0,
                    t_int: 0.0,
                    f_trans: 0,
                    f_rot: 0,
                    f_int: 0,
                },
                clusters: ClusterStats {
                    n_clusters: n_cl.round() as usize,
                    mean_mass: 1.0,
                    largest_mass: 1,
                    largest_fraction: 0.0,
                    spanning: t >= 4.0 * t0,
                    box_long: Some(t >= 3.0 * t0),
                    coordination: 2.5,
                    coordination_largest: 3.0,
                    mass_distribution: vec![],
                    coordination_histogram: vec![],
                },
                gyration,
            });
        }
        out
    }

    #[test]
    fn exponents_of_synthetic_laws() {
        let t0 = 500.0;
        let obs = synthetic(t0);
        let boxes: Vec<(f64, u64)> = (0..16)
            .map(|k| (2.0 * 2f64.powi(k), (1e8 / 4f64.powi(k)).max(2.0) as u64))
            .collect();
        let e = exponents(&obs, &boxes, t0, 45.0, &Windows::default());
        let v = |f: &Fitted| match f {
            Fitted::Value(x) => x.value,
            Fitted::Missing { reason } => panic!("missing: {reason}"),
        };
        assert!((v(&e.t0) / t0 - 1.0).abs() < 1e-3, "{:?}", e.t0);
        assert!((v(&e.d_f) - 2.0).abs() < 1e-6);
        assert!((v(&e.xi) - 2.0).abs() < 0.05, "{:?}", e.xi);
        assert!(
            (e.t_star.unwrap() / (0.9 * t0) - 1.0).abs() < 0.05,
            "{:?}",
            e.t_star
        );
        let t_c = e.t_c.unwrap();
        assert!(t_c >= 4.0 * t0 && t_c < 4.1 * t0);
        let t_c_long = e.t_c_long.unwrap();
        assert!(t_c_long >= 3.0 * t0 && t_c_long < 3.1 * t0);
        assert!((v(&e.gamma) / 0.5 - 1.0).abs() < 0.05, "{:?}", e.gamma);
        assert!(!e.d_f_by_sample.is_empty());
        // Too little data: a reason, not a number.
        let e = exponents(&obs[..2], &[], t0, 45.0, &Windows::default());
        assert!(
            matches!(e.t0, Fitted::Missing { .. }) && matches!(e.d_f_box, Fitted::Missing { .. })
        );
    }

    /// t_c_long is the first box-long sample; a sample before it without the rule recorded
    /// leaves it unknown (and says from where), one after it does not matter.
    #[test]
    fn t_c_long_is_the_first_box_long_sample_when_every_earlier_one_is_known() {
        let at = |flags: &[Option<bool>]| {
            let s: Vec<FitSample> = flags
                .iter()
                .enumerate()
                .map(|(k, &b)| FitSample {
                    t: 10.0 * (k + 1) as f64,
                    temperature: 1.0,
                    n_clusters: 1,
                    spanning: false,
                    box_long: b,
                    coordination: 0.0,
                    gyration: vec![],
                })
                .collect();
            t_c_long(&s)
        };
        let (f, t) = (Some(false), Some(true));
        assert_eq!(at(&[f, f, t, f]), Ok(30.0));
        assert_eq!(at(&[f, t, None]), Ok(20.0));
        assert_eq!(
            at(&[f, None, t]),
            Err("box length not recorded from sample 1 on (stored before it was kept)".into())
        );
        assert_eq!(
            at(&[f, f]),
            Err("no box-long cluster by the end of the run".into())
        );
    }

    /// A late law whose gamma changes at t_c (0.2 before, 2 after): the default window mixes
    /// the two, `gamma_from_t_c` fits the late one alone, and without a spanning cluster it says
    /// why it has no number.
    #[test]
    fn gamma_from_t_c_fits_only_the_aggregated_stage() {
        use crate::analysis::fit::late_law_temperature;
        let (t1, temp1, t_c) = (1000.0, 0.3, 3000.0);
        let temp_c = late_law_temperature(temp1, 0.2, t_c - t1);
        let samples: Vec<FitSample> = (0..60)
            .map(|k| {
                let t = t1 * 10f64.powf(k as f64 / 20.0);
                let temperature = if t < t_c {
                    late_law_temperature(temp1, 0.2, t - t1)
                } else {
                    late_law_temperature(temp_c, 2.0, t - t_c)
                };
                FitSample {
                    t,
                    temperature,
                    n_clusters: 10,
                    spanning: t >= t_c,
                    box_long: None,
                    coordination: 6.0,
                    gyration: vec![],
                }
            })
            .collect();
        let gamma = |s: &[FitSample], from_t_c: bool| {
            let w = Windows {
                gamma_from_t_c: from_t_c,
                ..Windows::default()
            };
            exponents_of(s, &[], 500.0, 45.0, &w).gamma
        };
        let Fitted::Value(late) = gamma(&samples, true) else {
            panic!("{:?}", gamma(&samples, true))
        };
        assert!((late.value / 2.0 - 1.0).abs() < 1e-3, "{late:?}");
        // The window starts on the first spanning sample itself (t_c is in it).
        let first_spanning = samples.iter().find(|s| s.spanning).unwrap().t;
        assert_eq!(late.window.0, first_spanning, "{late:?}");
        let Fitted::Value(mixed) = gamma(&samples, false) else {
            panic!()
        };
        assert!((mixed.value / 2.0 - 1.0).abs() > 0.1, "{mixed:?}");
        let unspanned: Vec<FitSample> = samples
            .iter()
            .cloned()
            .map(|s| FitSample {
                spanning: false,
                box_long: None,
                ..s
            })
            .collect();
        assert_eq!(
            gamma(&unspanned, true),
            Fitted::Missing {
                reason: "no spanning cluster: the window starts at t_c".into()
            }
        );
    }

    #[test]
    fn temperature_by_hand() {
        let s = Snapshot {
            t: 0.0,
            l: 100.0,
            boundary: crate::sim::Boundary::Periodic,
            r: vec![[10.0; 3], [30.0; 3], [50.0; 3]],
            // |v|^2 = 1 + 4 + 4, 0 + 0 + 9, 1: 19 over 3 N = 9.
            v: vec![[1.0, 2.0, 2.0], [0.0, 0.0, 3.0], [-1.0, 0.0, 0.0]],
            bonds: vec![],
        };
        assert_eq!(temperature(&s), 19.0 / 9.0);
    }

    /// The largest cluster's box counts: a bonded chain of three touching particles (d = 4,
    /// at rest with each other) beside a single one; box sides from d / 2 up.
    #[test]
    fn the_largest_cluster_is_box_counted_from_half_a_diameter() {
        let mut s = Snapshot {
            t: 0.0,
            l: 100.0,
            boundary: crate::sim::Boundary::Periodic,
            r: vec![
                [60.0, 60.0, 60.0],
                [10.0, 50.0, 50.0],
                [14.0, 50.0, 50.0],
                [18.0, 50.0, 50.0],
            ],
            v: vec![
                [1.0, 0.0, 0.0],
                [0.0, 0.5, 0.0],
                [0.0, 0.5, 0.0],
                [0.0, 0.5, 0.0],
            ],
            bonds: vec![(1, 2), (2, 3)],
        };
        let b = largest_cluster_box_counts(&s);
        assert_eq!(b[0].0, D / 2.0, "{b:?}");
        assert_eq!(
            b[0].1, 3,
            "the chain's three centres, 4 apart, in boxes of side 2"
        );
        assert_eq!(b.last().unwrap().1, 1, "{b:?}");
        assert!(b.windows(2).all(|w| w[0].0 < w[1].0 && w[0].1 >= w[1].1));
        // The same counts as the chain's own centres give, and not the single's.
        let chain = [[10.0, 50.0, 50.0], [14.0, 50.0, 50.0], [18.0, 50.0, 50.0]];
        assert_eq!(b, box_counts(&chain, D / 2.0, 100.0, 4));
        // Its radius of gyration, the single left out: deviations 4, 0, 4 from the centre.
        let o = observe(&s);
        assert_eq!(o.gyration.len(), 1, "{:?}", o.gyration);
        assert_eq!(o.gyration[0].0, 3);
        assert!((o.gyration[0].1 - (32.0f64 / 3.0).sqrt()).abs() < 1e-12);
        s.r.clear();
        s.v.clear();
        s.bonds.clear();
        assert!(largest_cluster_box_counts(&s).is_empty());
    }

    /// The edges of the other windows: box counts below d are left out of the box-counting fit
    /// (the side d itself is in), the asymptotic coordination is taken at the first sample
    /// strictly colder than its threshold, and t* is not searched below t_star_min_t0 t0.
    #[test]
    fn the_box_fit_starts_at_d_and_the_coordination_below_its_threshold() {
        let t0 = 100.0;
        // Box counts: a plateau (every centre its own box) below d, then slope -2 up to the
        // crossover at 8 d and -3 above it.
        let mut boxes: Vec<(f64, u64)> = vec![(0.5 * D, 4096), (0.7 * D, 4096)];
        for k in 0..12 {
            let l = D * 2f64.powf(k as f64 / 2.0);
            let n = if l <= 8.0 * D {
                1e6 * (l / D).powi(-2)
            } else {
                1e6 / 64.0 * (l / (8.0 * D)).powi(-3)
            };
            boxes.push((l, n.round() as u64));
        }
        let temps = [1.0, 0.5, 0.07, 0.06, 0.05, 0.04];
        let obs: Vec<FitSample> = temps
            .iter()
            .enumerate()
            .map(|(k, &temperature)| FitSample {
                t: t0 * (1.0 + k as f64),
                temperature,
                n_clusters: 100,
                spanning: false,
                box_long: None,
                coordination: k as f64,
                gyration: vec![],
            })
            .collect();
        let e = exponents_of(&obs, &boxes, t0, 45.0, &Windows::default());
        let Fitted::Value(f) = &e.d_f_box else {
            panic!("{:?}", e.d_f_box)
        };
        assert_eq!(f.window.0, D, "{f:?}");
        assert!((f.value - 2.0).abs() < 1e-3, "{f:?}");
        assert_eq!(
            e.coordination_asymptotic,
            Some(4.0),
            "T = 0.05 is the first below 0.06"
        );
    }

    /// An exact growth law whose t* (0.3 t0) lies below the scan's floor (0.5 t0): the fit
    /// may not go below the floor.
    #[test]
    fn t_star_is_not_searched_below_its_floor() {
        let t0 = 100.0;
        let obs: Vec<FitSample> = (0..30)
            .map(|k| {
                let t = t0 * (1.0 + 0.1 * k as f64);
                FitSample {
                    t,
                    temperature: 1.0,
                    n_clusters: (1e9 * (t - 0.3 * t0).powi(-2)).round() as usize,
                    spanning: false,
                    box_long: None,
                    coordination: 1.0,
                    gyration: vec![],
                }
            })
            .collect();
        let e = exponents_of(&obs, &[], t0, 45.0, &Windows::default());
        let t_star = e.t_star.unwrap();
        assert!(t_star >= 0.5 * t0 * (1.0 - 1e-12), "t* = {t_star}");
        // Lowering the floor finds the law's own t*.
        let w = Windows {
            t_star_min_t0: 0.1,
            ..Windows::default()
        };
        let t_star = exponents_of(&obs, &[], t0, 45.0, &w).t_star.unwrap();
        assert!((t_star / (0.3 * t0) - 1.0).abs() < 0.02, "t* = {t_star}");
    }

    /// The growth window's edges, one rule for D_f and xi: a sample on t0 (or a rounding below
    /// it) is in, the sample at t_c is out, and so is one before t0.
    #[test]
    fn growth_windows_include_t0_and_exclude_t_c() {
        let t0 = 100.0;
        // Sample k has k + 1 clusters of mass 4 (r_g = 2: D_f = 2) and n_cl on (t - t*)^-2.
        let times = [
            0.5 * t0,
            t0 * (1.0 - 1e-12),
            t0,
            1.25 * t0,
            1.5 * t0,
            1.75 * t0,
            2.0 * t0,
            2.5 * t0,
        ];
        let t_c_at = 6;
        let obs: Vec<FitSample> = times
            .iter()
            .enumerate()
            .map(|(k, &t)| FitSample {
                t,
                temperature: 1.0,
                n_clusters: (1e8 * (t - 0.8 * t0).powi(-2)) as usize,
                spanning: k >= t_c_at,
                box_long: None,
                coordination: 2.0,
                gyration: (0..=k)
                    .map(|i| (4 + i as u32 % 2, 2.0 + 0.1 * i as f64))
                    .collect(),
            })
            .collect();
        let e = exponents_of(&obs, &[], t0, 45.0, &Windows::default());
        assert_eq!(e.t_c, Some(2.0 * t0));
        // In: samples 1 to 5 (t0 less an ulp's worth, t0, 1.25, 1.5, 1.75 t0).
        let inside = 1..t_c_at;
        let Fitted::Value(xi) = &e.xi else {
            panic!("{:?}", e.xi)
        };
        assert_eq!(xi.points, inside.len(), "{xi:?}");
        let Fitted::Value(d_f) = &e.d_f else {
            panic!("{:?}", e.d_f)
        };
        let clusters: usize = inside.clone().map(|k| k + 1).sum();
        assert_eq!(d_f.points, clusters, "{d_f:?}");
        let by_sample: Vec<f64> = e.d_f_by_sample.iter().map(|(t, _)| *t).collect();
        assert_eq!(by_sample, times[inside].to_vec());
        // Without a spanning cluster the window runs to the end, end included.
        let open: Vec<FitSample> = obs
            .iter()
            .cloned()
            .map(|o| FitSample {
                spanning: false,
                box_long: None,
                ..o
            })
            .collect();
        let e = exponents_of(&open, &[], t0, 45.0, &Windows::default());
        let Fitted::Value(xi) = &e.xi else {
            panic!("{:?}", e.xi)
        };
        assert_eq!(xi.points, times.len() - 1);
        assert_eq!(e.d_f_by_sample.len(), times.len() - 1);
    }
}

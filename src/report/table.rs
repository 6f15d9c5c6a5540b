//! The exponent table: each fit averaged over a point's seeds.

use super::curves::mean_se;
use super::data::Data;
use super::points::Point;

/// A fit over seeds: mean, standard error (None below two seeds) and the number of seeds.
pub type Stat = (f64, Option<f64>, usize);

/// One row of the exponent table: a fit's mean, standard error and seed count per point.
#[derive(Clone, Debug)]
pub struct ExponentRow {
    pub point: Point,
    /// (column, (mean, se, seeds))
    pub values: Vec<(&'static str, Option<Stat>)>,
}

/// Fits averaged over seeds per point: t0/t0_theory, gamma, D_f (both), xi, t*/t0, t_c/t0.
pub(super) fn table_of(d: &Data) -> Vec<ExponentRow> {
    d.points
        .iter()
        .map(|p| {
            let scaled = |name: &str, by: f64| {
                let v: Vec<f64> = p
                    .done
                    .iter()
                    .filter_map(|j| d.fit(j, name))
                    .map(|x| x / by)
                    .collect();
                mean_se(&v).map(|(m, se)| (m, se, v.len()))
            };
            ExponentRow {
                point: p.clone(),
                values: vec![
                    ("t0 / t0_theory", scaled("t0", p.t0_theory)),
                    ("gamma", scaled("gamma", 1.0)),
                    ("D_f (gyration)", scaled("d_f", 1.0)),
                    ("D_f (box counting)", scaled("d_f_box", 1.0)),
                    ("xi", scaled("xi", 1.0)),
                    ("t* / t0", scaled("t_star", p.t0_theory)),
                    ("t_c / t0", scaled("t_c", p.t0_theory)),
                ],
            }
        })
        .collect()
}

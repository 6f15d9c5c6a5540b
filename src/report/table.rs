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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::fixtures::{input_of, job, stored_fit};

    /// One row per point, in plan order. Each fit is its mean over the point's seeds, with the
    /// standard error from two seeds on; t0 and the times are in units of the point's
    /// t0_theory (100 here), the exponents as they are; a fit no seed has is left empty.
    #[test]
    fn the_exponent_table_averages_each_fit_over_a_points_seeds() {
        let mut b = job("b");
        b.seed = 2;
        let mut c = job("c");
        c.d_c = 1.05;
        let mut input = input_of(vec![job("a"), b, c]);
        input.fits = vec![
            stored_fit("a", "t0", 90.0),
            stored_fit("b", "t0", 110.0),
            stored_fit("a", "gamma", 0.5),
            stored_fit("b", "gamma", 0.8),
            stored_fit("c", "t_c", 250.0),
        ];
        let rows = table_of(&Data::new(&input));
        assert_eq!(rows.len(), 2);
        assert_eq!((rows[0].point.d_c, rows[1].point.d_c), (1.07, 1.05));
        let value = |r: &ExponentRow, column: &str| {
            r.values
                .iter()
                .find(|v| v.0 == column)
                .unwrap_or_else(|| panic!("no column {column}"))
                .1
        };
        // (0.9, 1.1): mean 1, sample variance 0.02, standard error sqrt(0.02 / 2) = 0.1.
        let (m, se, n) = value(&rows[0], "t0 / t0_theory").unwrap();
        assert!((m - 1.0).abs() < 1e-12 && (se.unwrap() - 0.1).abs() < 1e-12 && n == 2);
        // (0.5, 0.8): mean 0.65, sample variance 0.045, standard error 0.15.
        let (m, se, n) = value(&rows[0], "gamma").unwrap();
        assert!((m - 0.65).abs() < 1e-12 && (se.unwrap() - 0.15).abs() < 1e-12 && n == 2);
        assert_eq!(value(&rows[0], "xi"), None);
        assert_eq!(value(&rows[1], "t_c / t0"), Some((2.5, None, 1)));
        assert_eq!(value(&rows[1], "t0 / t0_theory"), None);
    }
}

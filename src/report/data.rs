//! Indexed views of a report's input: samples by job, fits by (job, name), the points, and the
//! ensemble averages over a point's seeds that the figures and the table read.

use super::curves::mean_se;
use super::load::Input;
use super::points::{Point, points};
use crate::store::{SampleRow, StoredFit};
use std::collections::HashMap;

/// Indexed views of the input: its head (jobs, fits, plans) and the rows of some of its points.
pub(super) struct Data<'a> {
    pub(super) input: &'a Input,
    pub(super) samples: HashMap<&'a str, Vec<&'a SampleRow>>,
    pub(super) fits: HashMap<(&'a str, &'a str), &'a StoredFit>,
    /// The points whose rows are here, in plan order.
    pub(super) points: Vec<Point>,
    /// The distributions by kind and job: (idx, data) in the order stored.
    by_job: HashMap<&'a str, HashMap<&'a str, Vec<(i64, &'a str)>>>,
}

/// Samples and distributions of some points' finished jobs, as the store returns them.
#[derive(Clone, Debug, Default)]
pub(super) struct Rows {
    pub(super) samples: Vec<(String, SampleRow)>,
    pub(super) distributions: HashMap<&'static str, Vec<(String, i64, String)>>,
}

impl<'a> Data<'a> {
    /// Every point of the input, with the rows it holds.
    pub(super) fn new(input: &'a Input) -> Data<'a> {
        Data::of(
            input,
            input.fits.iter(),
            &input.samples,
            &input.distributions,
            points(&input.jobs),
        )
    }

    /// `points` of the input with `fits`, `samples` and `distributions` (theirs, or more).
    pub(super) fn of(
        input: &'a Input,
        fits: impl Iterator<Item = &'a StoredFit>,
        samples: &'a [(String, SampleRow)],
        distributions: &'a HashMap<&'static str, Vec<(String, i64, String)>>,
        points: Vec<Point>,
    ) -> Data<'a> {
        let mut by_job: HashMap<&str, Vec<&SampleRow>> = HashMap::new();
        for (j, s) in samples {
            by_job.entry(j.as_str()).or_default().push(s);
        }
        let mut dists: HashMap<&str, HashMap<&str, Vec<(i64, &str)>>> = HashMap::new();
        for (kind, list) in distributions {
            let of_kind = dists.entry(kind).or_default();
            for (j, idx, data) in list {
                of_kind
                    .entry(j.as_str())
                    .or_default()
                    .push((*idx, data.as_str()));
            }
        }
        Data {
            input,
            samples: by_job,
            fits: fits.map(|f| ((&*f.job_id, f.name.as_str()), f)).collect(),
            points,
            by_job: dists,
        }
    }

    pub(super) fn fit(&self, job: &str, name: &str) -> Option<f64> {
        self.fits.get(&(job, name)).and_then(|f| f.value)
    }

    /// Mean of a fit over a point's seeds.
    pub(super) fn fit_mean(&self, p: &Point, name: &str) -> Option<(f64, Option<f64>, usize)> {
        let v: Vec<f64> = p.done.iter().filter_map(|j| self.fit(j, name)).collect();
        mean_se(&v).map(|(m, se)| (m, se, v.len()))
    }

    pub(super) fn samples(&self, job: &str) -> &[&'a SampleRow] {
        self.samples.get(job).map_or(&[], |v| v.as_slice())
    }

    /// The distributions of one kind of one job: (idx, data) in the order stored.
    pub(super) fn dists_of_job(&self, kind: &str, job: &str) -> &[(i64, &'a str)] {
        self.by_job
            .get(kind)
            .and_then(|m| m.get(job))
            .map_or(&[], |v| v.as_slice())
    }
}

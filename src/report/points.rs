//! The parameter points of a campaign: its jobs grouped over seeds, labelled by what varies.

use super::figure::Style;
use crate::sim::Film;
use crate::store::{JobInfo, JobState};
use std::collections::{BTreeMap, HashMap};

/// One parameter point: the seeds of one (film, phi, n, d_c, T0, boundary, restitution,
/// t_end_t0), every parameter of a job but its seed, so that no mean pools jobs that differ in
/// anything else.
#[derive(Clone, Debug)]
pub struct Point {
    pub film: String,
    pub phi: f64,
    pub n: i64,
    pub d_c: f64,
    pub temperature0: f64,
    pub boundary: String,
    pub restitution: f64,
    pub t_end_t0: f64,
    pub t0_theory: f64,
    /// Jobs planned, and the finished ones (ids).
    pub planned: usize,
    pub done: Vec<String>,
    pub label: String,
    pub color: usize,
}

impl Point {
    /// The thick film dashed, the thin solid.
    pub(super) fn style(&self) -> Style {
        match film_of(&self.film) {
            Some(Film::Thick) => Style::Dashed,
            _ => Style::Line,
        }
    }
}

/// A stored film's model (the schema admits only "thin" and "thick").
pub(super) fn film_of(stored: &str) -> Option<Film> {
    stored.parse().ok()
}

pub(super) fn percent(phi: f64) -> String {
    let p = phi * 100.0;
    let s = format!("{p:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    format!("{s} %")
}

/// The parameter points of a campaign in plan order, labelled by what varies.
pub fn points(jobs: &[JobInfo]) -> Vec<Point> {
    type Key = (String, u64, i64, u64, u64, String, u64, u64);
    let mut order: Vec<Key> = vec![];
    let mut map: HashMap<Key, Point> = HashMap::new();
    for j in jobs {
        let k = (
            j.film.clone(),
            j.phi.to_bits(),
            j.n,
            j.d_c.to_bits(),
            j.temperature0.to_bits(),
            j.boundary.clone(),
            j.restitution.to_bits(),
            j.t_end_t0.to_bits(),
        );
        let p = map.entry(k.clone()).or_insert_with(|| {
            order.push(k);
            Point {
                film: j.film.clone(),
                phi: j.phi,
                n: j.n,
                d_c: j.d_c,
                temperature0: j.temperature0,
                boundary: j.boundary.clone(),
                restitution: j.restitution,
                t_end_t0: j.t_end_t0,
                t0_theory: j.t0_theory,
                planned: 0,
                done: vec![],
                label: String::new(),
                color: 0,
            }
        });
        p.planned += 1;
        if j.state == JobState::Done {
            p.done.push(j.job_id.to_string());
        }
    }
    let mut out: Vec<Point> = order.into_iter().map(|k| map.remove(&k).unwrap()).collect();
    let distinct = |f: &dyn Fn(&Point) -> u64| {
        out.iter()
            .map(f)
            .collect::<std::collections::BTreeSet<_>>()
            .len()
            > 1
    };
    let (many_n, many_t) = (
        distinct(&|p| p.n as u64),
        distinct(&|p| p.temperature0.to_bits()),
    );
    let many_boundary = out.iter().any(|p| p.boundary != out[0].boundary);
    let (many_e, many_end) = (
        distinct(&|p| p.restitution.to_bits()),
        distinct(&|p| p.t_end_t0.to_bits()),
    );
    // Colours by (phi, n, d_c), shared by the two films so that thin and thick pair up.
    let mut colors: BTreeMap<(u64, i64, u64), usize> = BTreeMap::new();
    for p in &out {
        let next = colors.len();
        colors
            .entry((p.phi.to_bits(), p.n, p.d_c.to_bits()))
            .or_insert(next);
    }
    for p in &mut out {
        let mut l = format!("{}, phi {}, d_c {}", p.film, percent(p.phi), p.d_c);
        if many_n {
            l += &format!(", N {}", p.n);
        }
        if many_t {
            l += &format!(", T0 {}", p.temperature0);
        }
        if many_boundary {
            l += &format!(", {}", p.boundary);
        }
        if many_e {
            l += &format!(", e {}", p.restitution);
        }
        if many_end {
            l += &format!(", to {} t0", p.t_end_t0);
        }
        p.label = l;
        p.color = colors[&(p.phi.to_bits(), p.n, p.d_c.to_bits())];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A volume fraction as a percentage to at most three decimals, without trailing zeros.
    #[test]
    fn a_volume_fraction_is_written_in_percent() {
        assert_eq!(percent(0.0195), "1.95 %");
        assert_eq!(percent(0.039), "3.9 %");
        assert_eq!(percent(0.1), "10 %");
        assert_eq!(percent(0.123456), "12.346 %");
        assert_eq!(percent(1.0), "100 %");
    }

    /// The thick film's curves are dashed and the thin film's solid, as in the legend.
    #[test]
    fn the_thick_film_is_dashed_and_the_thin_solid() {
        use crate::report::fixtures::job;
        let mut b = job("b");
        b.film = "thick".into();
        let styles: Vec<(String, Style)> = points(&[job("a"), b])
            .iter()
            .map(|p| (p.film.clone(), p.style()))
            .collect();
        assert_eq!(
            styles,
            [
                ("thin".to_string(), Style::Line),
                ("thick".to_string(), Style::Dashed)
            ]
        );
    }

    /// Each point counts the jobs planned for it and lists the finished ones.
    #[test]
    fn a_point_counts_its_planned_jobs_and_lists_the_finished() {
        use crate::report::fixtures::job;
        let mut jobs: Vec<JobInfo> = ["a", "b", "c", "d"].into_iter().map(job).collect();
        jobs[1].state = JobState::Failed;
        jobs[2].state = JobState::Pending;
        jobs[3].phi = 0.039;
        let points = points(&jobs);
        let counts: Vec<(usize, &[String])> = points
            .iter()
            .map(|p| (p.planned, p.done.as_slice()))
            .collect();
        assert_eq!(
            counts,
            [(3, &["a".to_string()][..]), (1, &["d".to_string()][..])]
        );
    }

    /// A point's label names the film, phi and d_c, and what else differs between the
    /// campaign's points, and nothing that is the same for all of them.
    #[test]
    fn a_points_label_names_only_what_varies_beyond_film_phi_and_d_c() {
        use crate::report::fixtures::job;
        let labels = |jobs: &[JobInfo]| -> Vec<String> {
            points(jobs).into_iter().map(|p| p.label).collect()
        };
        assert_eq!(labels(&[job("a")]), ["thin, phi 1.95 %, d_c 1.07"]);
        let mut b = job("b");
        b.n = 200;
        assert_eq!(
            labels(&[job("a"), b]),
            [
                "thin, phi 1.95 %, d_c 1.07, N 100",
                "thin, phi 1.95 %, d_c 1.07, N 200"
            ]
        );
        let mut c = job("c");
        (c.temperature0, c.restitution, c.t_end_t0) = (20.0, 0.9, 3.0);
        assert_eq!(
            labels(&[job("a"), c]),
            [
                "thin, phi 1.95 %, d_c 1.07, T0 45, e 1, to 2 t0",
                "thin, phi 1.95 %, d_c 1.07, T0 20, e 0.9, to 3 t0"
            ]
        );
    }
}

//! The report's test fixtures: jobs, inputs, samples and fits made by hand, shared by the
//! tests of every part of the report.

use crate::report::load::Input;
use crate::store::{JobInfo, JobState, SampleRow, StoredFit};

pub(crate) fn job(id: &str) -> JobInfo {
    JobInfo {
        job_id: id.into(),
        film: "thin".into(),
        phi: 0.0195,
        n: 100,
        d_c: 1.07,
        seed: 1,
        temperature0: 45.0,
        boundary: "walls".into(),
        restitution: 1.0,
        t0_theory: 100.0,
        t_end_t0: 2.0,
        state: JobState::Done,
        cpu_seconds: 1.0,
        finished_at: None,
    }
}

/// The input of campaign "c" with these jobs and nothing stored yet.
pub(crate) fn input_of(jobs: Vec<JobInfo>) -> Input {
    Input {
        campaign: "c".into(),
        jobs,
        ..Input::default()
    }
}

/// A stored fit of `job` with a value and nothing else.
pub(crate) fn stored_fit(job: &str, name: &str, value: f64) -> StoredFit {
    StoredFit {
        job_id: job.into(),
        name: name.into(),
        value: Some(value),
        stderr: None,
        window_lo: None,
        reason: None,
    }
}

/// Sample `idx` at `t_over_t0` (t0 = 100), with a cool gas of clusters.
pub(crate) fn sample(idx: i64, t_over_t0: f64) -> SampleRow {
    SampleRow {
        idx,
        t: 100.0 * t_over_t0,
        t_over_t0,
        temperature: 1.0,
        t_trans: 1.0,
        t_rot: 1.0,
        t_int: 1.0,
        f_trans: 3,
        f_rot: 0,
        f_int: 0,
        n_clusters: 10,
        mean_mass: 2.0,
        largest_mass: 4,
        largest_fraction: 0.04,
        spanning: false,
        box_long: Some(false),
        coordination: 1.0,
        coordination_largest: 2.0,
        counters: [0; 9],
    }
}

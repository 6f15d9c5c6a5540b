//! Campaigns as values: [`Campaign`], what a sweep file or a program builds, and the checks
//! both share. A campaign built in code ([`Campaign::from_jobs`]) is held to the same rules as
//! a sweep file ([`super::spec::parse`]), with errors that name its origin instead of a line.

use super::job::{JobSpec, RunConfig};
use crate::analysis::schedule::Schedule;
use crate::sim::{MAX_THREADS, ParamError, Params, threads_ok};

/// The most jobs one sweep file may expand to (a typo such as `seed = { first = 1, count =
/// 1000000000 }` must not exhaust memory).
pub const MAX_JOBS: usize = 2_000_000;
/// The latest end time a sweep file may ask for, in t0 (the paper's runs end near 52 t0): it
/// bounds a job's sample count at about 1000 per decade x 326 decades.
pub const MAX_T_END_T0: f64 = 1e6;

/// A parsed and validated sweep file.
#[derive(Debug, Clone, PartialEq)]
pub struct Campaign {
    pub name: String,
    pub description: Option<String>,
    /// Where the campaign came from: the sweep file's name as given to [`parse`](super::spec::parse), or the name
    /// a campaign built in code gives itself (see [`Campaign::from_jobs`]). Stored with each
    /// plan as its provenance.
    pub source: String,
    /// The file's text, kept with the campaign.
    pub text: String,
    /// The file's `[run]` table: every job's run config.
    pub run: RunConfig,
    /// Threads each job runs on (`[run] threads`, 1 by default): how a job runs, not what it
    /// computes, so it is no part of a job's id or run config.
    pub threads: usize,
    /// The jobs of the grid, in grid order (film, phi, n, d_c, temperature0, restitution, boundary, seed; the last varies fastest).
    pub jobs: Vec<JobSpec>,
}

// The checks a sweep file and a campaign built in code share ([`parse`](super::spec::parse), [`Campaign::from_jobs`]).

/// A campaign name: non-empty text without control characters.
pub(super) fn name_ok(name: &str) -> bool {
    !name.is_empty() && !name.chars().any(|c| c.is_control())
}

/// An end time in t0: positive and at most [`MAX_T_END_T0`].
pub(super) fn end_ok(t_end_t0: f64) -> bool {
    t_end_t0.is_finite() && t_end_t0 > 0.0 && t_end_t0 <= MAX_T_END_T0
}

/// A positive finite number (a stopping temperature).
pub(super) fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

/// A frame time in t0: within (0, t_end_t0].
pub(super) fn frame_time_ok(x: f64, t_end_t0: f64) -> bool {
    x.is_finite() && x > 0.0 && x <= t_end_t0
}

/// Whether a point's end, t_end_t0 of its t0, is a finite time.
pub(super) fn finite_end(t0: f64, t_end_t0: f64) -> bool {
    t0 > 0.0 && (t0 * t_end_t0).is_finite()
}

/// What is wrong with a campaign built in code ([`Campaign::from_jobs`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    #[error(
        "campaign {origin}: the name {name:?} must be non-empty text without control characters"
    )]
    Name { origin: String, name: String },
    #[error("campaign {origin}: no jobs")]
    NoJobs { origin: String },
    #[error(
        "campaign {origin}: t_end_t0 = {t_end_t0}: the end time (in multiples of t0) must be positive and at most {MAX_T_END_T0}"
    )]
    End { origin: String, t_end_t0: f64 },
    #[error(
        "campaign {origin}: stop_temperature = {value}: must be a positive temperature (in units of dE)"
    )]
    StopTemperature { origin: String, value: f64 },
    #[error("campaign {origin}: schedule.{key} = {value}: {message}")]
    Schedule {
        origin: String,
        key: String,
        value: String,
        message: String,
    },
    #[error("campaign {origin}: snapshots_t0 = {value}: a snapshot time must lie in (0, t_end_t0]")]
    Snapshot { origin: String, value: f64 },
    #[error("campaign {origin}: job {index}: {error}")]
    Params {
        origin: String,
        index: usize,
        error: ParamError,
    },
    #[error("campaign {origin}: job {index}: t0 is {t0}: the end time is not a finite time")]
    NotFinite {
        origin: String,
        index: usize,
        t0: f64,
    },
    #[error("campaign {origin}: more than {MAX_JOBS} jobs")]
    TooMany { origin: String },
    #[error("campaign {origin}: threads = {threads}: threads per job must be 1 to {MAX_THREADS}")]
    Threads { origin: String, threads: usize },
}

impl Campaign {
    /// The same campaign with each job run on `threads` threads (what `[run] threads` sets in
    /// a sweep file): 1 to [`MAX_THREADS`]. The jobs, their ids and results do not change.
    pub fn with_threads(mut self, threads: usize) -> Result<Campaign, BuildError> {
        if !threads_ok(threads) {
            return Err(BuildError::Threads {
                origin: self.source,
                threads,
            });
        }
        self.threads = threads;
        Ok(self)
    }

    /// A campaign built in code, without a sweep file: every job of `params` run with `run`.
    /// The checks are those of a sweep file ([`parse`](super::spec::parse)): a name, an end in (0, 1e6] t0, a
    /// valid schedule, snapshot times within the run, and valid parameters with a finite end
    /// at each point. `source` names the campaign's origin in its stored provenance (a
    /// program's name, say); the stored text is the canonical JSON of the run and the jobs.
    pub fn from_jobs(
        name: &str,
        source: &str,
        run: RunConfig,
        params: impl IntoIterator<Item = Params>,
    ) -> Result<Campaign, BuildError> {
        let origin = source.to_string();
        let name = name.trim();
        if !name_ok(name) {
            return Err(BuildError::Name {
                origin,
                name: name.to_string(),
            });
        }
        if !end_ok(run.t_end_t0) {
            return Err(BuildError::End {
                origin,
                t_end_t0: run.t_end_t0,
            });
        }
        if let Some(x) = run.stop_temperature
            && !positive(x)
        {
            return Err(BuildError::StopTemperature { origin, value: x });
        }
        if let Err((key, value, message)) = check_schedule(&run.schedule) {
            return Err(BuildError::Schedule {
                origin,
                key: key.to_string(),
                value,
                message,
            });
        }
        if let Some(&x) = run
            .snapshots_t0
            .iter()
            .find(|&&x| !frame_time_ok(x, run.t_end_t0))
        {
            return Err(BuildError::Snapshot { origin, value: x });
        }
        let mut run = run;
        run.snapshots_t0.sort_by(f64::total_cmp);
        run.snapshots_t0.dedup();
        let mut jobs = vec![];
        for (index, p) in params.into_iter().enumerate() {
            if index >= MAX_JOBS {
                return Err(BuildError::TooMany { origin });
            }
            if let Err(error) = p.validate() {
                return Err(BuildError::Params {
                    origin,
                    index,
                    error,
                });
            }
            let t0 = p.t0_theory();
            if !finite_end(t0, run.t_end_t0) {
                return Err(BuildError::NotFinite { origin, index, t0 });
            }
            jobs.push(JobSpec {
                params: p,
                run: run.clone(),
            });
        }
        if jobs.is_empty() {
            return Err(BuildError::NoJobs { origin });
        }
        let text = serde_json::json!({
            "name": name,
            "run": &run,
            "params": jobs.iter().map(|j| &j.params).collect::<Vec<_>>(),
        })
        .to_string();
        Ok(Campaign {
            name: name.to_string(),
            description: None,
            source: origin,
            text,
            run,
            threads: 1,
            jobs,
        })
    }
}

/// What is wrong with a schedule: the key, its value as shown, and why.
pub(super) fn check_schedule(s: &Schedule) -> Result<(), (&'static str, String, String)> {
    if !(s.start_t0.is_finite() && s.start_t0 > 0.0) {
        return Err((
            "start_t0",
            s.start_t0.to_string(),
            "must be positive".into(),
        ));
    }
    if s.per_decade == 0 || s.per_decade > 1000 {
        return Err((
            "per_decade",
            s.per_decade.to_string(),
            "must lie in 1..=1000".into(),
        ));
    }
    if !(s.band_lo_t0.is_finite() && s.band_lo_t0 >= 0.0 && s.band_hi_t0 >= s.band_lo_t0) {
        return Err((
            "band_hi_t0",
            s.band_hi_t0.to_string(),
            format!(
                "the band needs 0 <= band_lo_t0 <= band_hi_t0 (band_lo_t0 = {})",
                s.band_lo_t0
            ),
        ));
    }
    if s.band_samples > 100_000 {
        return Err((
            "band_samples",
            s.band_samples.to_string(),
            "at most 100000".into(),
        ));
    }
    Ok(())
}

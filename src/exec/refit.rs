//! Refitting: the fits of a campaign's finished jobs computed again from their stored samples,
//! with this build's fit code and each job's own windows (after a change of a fit or of its
//! documented rule; nothing is simulated again).

use super::ExecError;
use super::rows::{d_f_by_sample, exponent_rows, spec_of};
use crate::analysis::observe::{FitSample, exponents_of};
use crate::analysis::schedule::SAME_TIME;
use crate::store::JobId;
use crate::store::{FitRow, Store, StoredJob};
use std::collections::HashMap;

/// One fitted value that a refit changes.
#[derive(Clone, Debug, PartialEq)]
pub struct Change {
    pub job_id: JobId,
    pub film: String,
    pub seed: i64,
    pub name: &'static str,
    pub before: Option<f64>,
    pub after: Option<f64>,
}

/// A job's fits of the samples stored so far (`partial`).
#[derive(Clone, Debug)]
pub struct PartialFit {
    pub job: StoredJob,
    pub samples: usize,
    /// The last stored sample's time in t0, and the job's planned end.
    pub reached_t0: f64,
    pub t_end_t0: f64,
    pub fits: Vec<FitRow>,
}

/// What a refit found.
#[derive(Clone, Debug, Default)]
pub struct Refitted {
    /// Finished jobs refitted.
    pub jobs: usize,
    pub changes: Vec<Change>,
    /// With `partial`: every job's fits so far.
    pub partial: Vec<PartialFit>,
}

/// How a refit runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Replace the stored fits.
    Write,
    /// Compute and compare, write nothing.
    DryRun,
    /// Fit the samples stored so far of every job, finished or not; write nothing.
    Partial,
    /// Fit only the finished jobs that have no fits made with the campaign's run config (a
    /// new window or end planned), and write those.
    Fill,
}

/// Fits the campaign's finished jobs that have no fits made with its run config; returns how
/// many. Nothing is simulated.
pub async fn fill(store: &Store, campaign: &str) -> Result<usize, ExecError> {
    Ok(refit(store, campaign, Mode::Fill).await?.jobs)
}

fn parse<T: serde::de::DeserializeOwned>(
    job: &str,
    kind: &str,
    idx: i64,
    text: &str,
) -> Result<T, ExecError> {
    serde_json::from_str(text).map_err(|e| ExecError::Inconsistent {
        job: job.to_string(),
        what: format!("stored {kind} distribution of sample {idx} is unreadable: {e}"),
    })
}

/// Refits the campaign's finished jobs (with [`Mode::Partial`], every job's samples so far).
pub async fn refit(store: &Store, campaign: &str, mode: Mode) -> Result<Refitted, ExecError> {
    let partial = mode == Mode::Partial;
    let inconsistent = |job: &str, what: String| ExecError::Inconsistent {
        job: job.to_string(),
        what,
    };
    let jobs = if mode == Mode::Fill {
        // Usually none is missing: then nothing more is read.
        let missing = crate::store::missing_fits(store, campaign).await?;
        if missing.is_empty() {
            return Ok(Refitted::default());
        }
        let mut jobs = store.campaign_specs(campaign, partial).await?;
        jobs.retain(|j| missing.contains(&*j.job_id));
        jobs
    } else {
        store.campaign_specs(campaign, partial).await?
    };
    if jobs.is_empty() {
        return Err(ExecError::Options(format!(
            "campaign {campaign} has no finished jobs to refit (--partial fits unfinished ones)"
        )));
    }
    let mut samples: HashMap<String, Vec<FitSample>> = HashMap::new();
    for (job, s) in store
        .campaign_samples_of(campaign, partial, SAME_TIME)
        .await?
    {
        let list = samples.entry(job.clone()).or_default();
        if s.idx != list.len() as i64 {
            return Err(inconsistent(
                &job,
                format!(
                    "sample {} is stored but sample {} is missing",
                    s.idx,
                    list.len()
                ),
            ));
        }
        list.push(FitSample {
            t: s.t,
            temperature: s.temperature,
            n_clusters: s.n_clusters as usize,
            spanning: s.spanning,
            box_long: s.box_long,
            coordination: s.coordination,
            gyration: vec![],
        });
    }
    let all = (f64::NEG_INFINITY, f64::INFINITY);
    for (job, idx, text) in store
        .campaign_distributions_of(campaign, "gyration", all.0, all.1, partial, SAME_TIME)
        .await?
    {
        match samples.get_mut(&job).and_then(|v| v.get_mut(idx as usize)) {
            Some(s) => s.gyration = parse(&job, "gyration", idx, &text)?,
            None => {
                return Err(inconsistent(
                    &job,
                    format!("a gyration distribution for sample {idx}, which is not stored"),
                ));
            }
        }
    }
    let mut boxes: HashMap<String, Vec<(f64, u64)>> = HashMap::new();
    for (job, idx, text) in store
        .campaign_distributions_of(campaign, "box_counts", all.0, all.1, partial, SAME_TIME)
        .await?
    {
        boxes.insert(job.clone(), parse(&job, "box_counts", idx, &text)?);
    }
    let old: HashMap<(String, String), Option<f64>> = store
        .campaign_fits(campaign)
        .await?
        .into_iter()
        .map(|f| ((f.job_id.0, f.name), f.value))
        .collect();
    let mut out = Refitted {
        jobs: jobs.len(),
        ..Refitted::default()
    };
    for c in jobs {
        let spec = spec_of(&c).map_err(|source| ExecError::StoredJob {
            job: c.job_id.to_string(),
            source,
        })?;
        let Some(obs) = samples.get(&*c.job_id) else {
            if partial {
                continue;
            }
            return Err(inconsistent(
                &c.job_id,
                "it is done but has no stored samples".into(),
            ));
        };
        let t0 = spec.t0_theory();
        let e = exponents_of(
            obs,
            boxes.get(&*c.job_id).map_or(&[][..], |b| b.as_slice()),
            t0,
            spec.params.temperature0,
            &spec.run.windows,
        );
        let rows: Vec<FitRow> = exponent_rows(&e);
        if partial {
            out.partial.push(PartialFit {
                samples: obs.len(),
                reached_t0: obs.last().map_or(0.0, |o| o.t / t0),
                t_end_t0: spec.run.t_end_t0,
                fits: rows,
                job: c,
            });
            continue;
        }
        for r in &rows {
            let before = old
                .get(&(c.job_id.to_string(), r.name.to_string()))
                .copied()
                .flatten();
            if before != r.value {
                out.changes.push(Change {
                    job_id: c.job_id.clone(),
                    film: c.film.clone(),
                    seed: c.seed,
                    name: r.name,
                    before,
                    after: r.value,
                });
            }
        }
        if matches!(mode, Mode::Write | Mode::Fill) {
            store
                .replace_fits(&c.job_id, &spec.run.id(), &rows, &[d_f_by_sample(&e)])
                .await?;
        }
    }
    Ok(out)
}

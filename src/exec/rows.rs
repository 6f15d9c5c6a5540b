//! The mapping between the physics and the store's rows, both ways: a job's spec and results to
//! rows, and a stored job back to its spec (checked against its id).

use crate::analysis::observe::{Exponents, Fitted, Observation};
use crate::campaign::JobSpec;
use crate::campaign::runner::JobResult;
use crate::sim::EventCounts;
use crate::store::{Distribution, FitRow, JobRow, SampleRow, StoredJob};

/// The store's row of a job whose run config has id `config_id`.
pub fn job_row(spec: &JobSpec, config_id: &str) -> JobRow {
    let p = &spec.params;
    JobRow {
        job_id: spec.id().into(),
        config_id: config_id.into(),
        film: p.film.as_str(),
        phi: p.phi,
        n: p.n,
        d_c: p.d_c,
        seed: p.seed,
        temperature0: p.temperature0,
        boundary: p.boundary.as_str(),
        restitution: p.restitution,
        t_end_t0: spec.run.t_end_t0,
        t0_theory: spec.t0_theory(),
    }
}

/// A stored job that cannot be run or refitted under its id.
#[derive(Debug, thiserror::Error)]
pub enum StoredJobError {
    #[error("the stored job cannot be read: run config: {0}")]
    Config(#[from] serde_json::Error),
    #[error("the stored job cannot be read: {0}")]
    Column(String),
    #[error(
        "the stored job cannot be read: its parameters hash to {found}, not to its id {id} \
         (the row was changed after planning)"
    )]
    Changed { id: String, found: String },
}

/// Rebuilds a stored job's spec from its columns and checks it against the job's id, so that a
/// row edited or damaged since planning is never run under the wrong name.
pub fn spec_of(c: &StoredJob) -> Result<JobSpec, StoredJobError> {
    checked(c, JobSpec::id)
}

/// As [`spec_of`], for a job planned before schema 7 (its id hashed its whole run config).
pub fn spec_of_legacy(c: &StoredJob) -> Result<JobSpec, StoredJobError> {
    checked(c, JobSpec::legacy_id)
}

fn checked(c: &StoredJob, id_of: fn(&JobSpec) -> String) -> Result<JobSpec, StoredJobError> {
    let bad = StoredJobError::Column;
    let run: crate::campaign::RunConfig = serde_json::from_str(&c.config)?;
    let spec = JobSpec {
        params: crate::sim::Params {
            film: c.film.parse().map_err(bad)?,
            phi: c.phi,
            n: u32::try_from(c.n).map_err(|_| bad(format!("n = {}", c.n)))?,
            d_c: c.d_c,
            seed: u64::try_from(c.seed).map_err(|_| bad(format!("seed = {}", c.seed)))?,
            temperature0: c.temperature0,
            boundary: c.boundary.parse().map_err(bad)?,
            restitution: c.restitution,
        },
        run,
    };
    let id = id_of(&spec);
    if c.job_id != id {
        return Err(StoredJobError::Changed {
            id: c.job_id.to_string(),
            found: id,
        });
    }
    Ok(spec)
}

pub fn sample_row(idx: usize, o: &Observation, c: &EventCounts, t0: f64) -> SampleRow {
    let p = &o.partition;
    let k = &o.clusters;
    SampleRow {
        idx: idx as i64,
        t: o.t,
        t_over_t0: o.t / t0,
        temperature: o.temperature,
        t_trans: p.t_trans,
        t_rot: p.t_rot,
        t_int: p.t_int,
        f_trans: p.f_trans as i64,
        f_rot: p.f_rot as i64,
        f_int: p.f_int as i64,
        n_clusters: k.n_clusters as i64,
        mean_mass: k.mean_mass,
        largest_mass: k.largest_mass as i64,
        largest_fraction: k.largest_fraction,
        spanning: k.spanning,
        box_long: k.box_long,
        coordination: k.coordination,
        coordination_largest: k.coordination_largest,
        counters: [
            c.total() as i64,
            c.core_collisions as i64,
            c.bond_formations as i64,
            c.captures as i64,
            c.ruptures as i64,
            c.dc_reflections as i64,
            c.wall_hits as i64,
            c.cell_crossings as i64,
            c.list_exits as i64,
        ],
    }
}

fn json<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string(v).expect("distributions serialise")
}

pub fn sample_distributions(idx: usize, o: &Observation) -> Vec<Distribution> {
    let i = idx as i64;
    vec![
        (i, "mass", json(&o.clusters.mass_distribution)),
        (i, "gyration", json(&o.gyration)),
        (i, "coordination", json(&o.clusters.coordination_histogram)),
    ]
}

fn fit_row(name: &'static str, f: &Fitted) -> FitRow {
    match f {
        Fitted::Value(v) => FitRow {
            name,
            value: Some(v.value),
            stderr: Some(v.stderr),
            window: Some(v.window),
            points: Some(v.points as i64),
            rms: Some(v.rms),
            reason: None,
        },
        Fitted::Missing { reason } => FitRow {
            name,
            value: None,
            stderr: None,
            window: None,
            points: None,
            rms: None,
            reason: Some(reason.clone()),
        },
    }
}

fn scalar(name: &'static str, v: Option<f64>, missing: &str) -> FitRow {
    scalar_or_reason(name, v.ok_or_else(|| missing.to_string()))
}

/// A fit row of a bare value, or of the reason there is none.
fn scalar_or_reason(name: &'static str, v: Result<f64, String>) -> FitRow {
    let (value, reason) = match v {
        Ok(x) => (Some(x), None),
        Err(why) => (None, Some(why)),
    };
    FitRow {
        name,
        value,
        stderr: None,
        window: None,
        points: None,
        rms: None,
        reason,
    }
}

pub fn fit_rows(r: &JobResult) -> Vec<FitRow> {
    exponent_rows(&r.exponents)
}

/// The fit rows of a run's exponents.
pub fn exponent_rows(e: &Exponents) -> Vec<FitRow> {
    vec![
        fit_row("t0", &e.t0),
        fit_row("gamma", &e.gamma),
        fit_row("d_f", &e.d_f),
        fit_row("d_f_box", &e.d_f_box),
        fit_row("d_f_box_above", &e.d_f_box_above),
        fit_row("xi", &e.xi),
        scalar("t_star", e.t_star, "no growth fit"),
        scalar("t_c", e.t_c, "no spanning cluster by the end of the run"),
        scalar_or_reason("t_c_long", e.t_c_long.clone()),
        scalar("l_co", e.l_co, "no box-counting fit"),
        scalar(
            "coordination_asymptotic",
            e.coordination_asymptotic,
            "T never fell below the asymptotic temperature",
        ),
    ]
}

/// The distributions of the final state, kept at the index of the last sample (so that they
/// stay with that end when the job is extended past it), and D_f by sample.
pub fn final_distributions(r: &JobResult) -> Vec<Distribution> {
    let last = r.samples as i64 - 1;
    vec![
        (last, "box_counts", json(&r.box_counts)),
        (last, "partial_clusters", json(&r.partial_clusters)),
        d_f_by_sample(&r.exponents),
    ]
}

/// D_f of each sample alone, as a per-job distribution: (t, value, stderr) rows.
pub fn d_f_by_sample(e: &Exponents) -> Distribution {
    let by_sample: Vec<(f64, Option<f64>, Option<f64>)> = e
        .d_f_by_sample
        .iter()
        .map(|(t, f)| match f {
            Fitted::Value(v) => (*t, Some(v.value), Some(v.stderr)),
            Fitted::Missing { .. } => (*t, None, None),
        })
        .collect();
    (-1, "d_f_by_sample", json(&by_sample))
}

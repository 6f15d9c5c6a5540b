//! `sweep doctor`: the store's examination (integrity, checksums, invariants) and the claims
//! held by processes that are gone, judged by the engine's own take-over rule; and the repair.

use super::ExecError;
use super::clock::{host, unix_now};
use super::engine::is_stale;
use super::rows;
use crate::campaign::runner;
use crate::store::{Blob, Damage, Examined, Problem, Store};
use std::time::Duration;

/// What the doctor found and, with `repair`, mended.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Diagnosis {
    pub problems: Vec<Problem>,
    pub examined: Examined,
    /// Running jobs whose claims were looked at.
    pub claims: u64,
    /// Of the problems, those that were mended (only with `repair`).
    pub mended: Vec<Problem>,
}

impl Diagnosis {
    /// Problems still there: all of them without `repair`, the unmended ones with it.
    pub fn left(&self) -> Vec<&Problem> {
        self.problems
            .iter()
            .filter(|p| !self.mended.contains(p))
            .collect()
    }
}

/// Examines the store; with `repair`, mends what can be mended without deleting a good result.
/// A claim is dead under the rule of `sweep run`: its process is gone from this host, or its
/// heartbeat is older than `stale_after`.
pub async fn doctor(
    store: &Store,
    stale_after: Duration,
    repair: bool,
) -> Result<Diagnosis, ExecError> {
    let (mut problems, examined) = store.examine().await?;
    // A checkpoint whose checksum is right (or that has none: written before checksums) must
    // also decode to a state the simulator trusts, as `sweep run` would resume it. Those whose
    // checksum failed are already among the problems.
    let mut after = String::new();
    loop {
        let page = store.checkpoints_after(&after, 64).await?;
        for (job, bytes) in &page {
            after = job.job_id.to_string();
            let already = problems.iter().any(|p| {
                matches!(p, Problem::Damaged(d) if d.job_id == job.job_id && d.what == Blob::Checkpoint)
            });
            if already {
                continue;
            }
            let Ok(spec) = rows::spec_of(job) else {
                continue;
            };
            if let Err(e) = runner::inspect(&spec, bytes) {
                problems.push(Problem::Damaged(Damage {
                    job_id: job.job_id.clone(),
                    what: Blob::Checkpoint,
                    idx: None,
                    kind: None,
                    detail: format!("it does not decode to a state that can be continued: {e}"),
                }));
            }
        }
        if page.len() < 64 {
            break;
        }
    }
    let claims = store.running_claims(None).await?;
    let (me, now) = (host(), unix_now());
    for c in &claims {
        if is_stale(c, &me, now, stale_after.as_secs_f64()) {
            problems.push(Problem::DeadClaim {
                job_id: c.job_id.clone(),
                claimed_by: c.claimed_by.clone(),
                heartbeat_age: now - c.heartbeat_at,
            });
        }
    }
    let mended = if repair {
        store.repair(&problems).await?
    } else {
        vec![]
    };
    Ok(Diagnosis {
        problems,
        examined,
        claims: claims.len() as u64,
        mended,
    })
}

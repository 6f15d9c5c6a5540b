//! Reading a campaign's rows from the store: everything the report needs, as plain rows.

use super::points::points;
use crate::store::{Damage, JobInfo, PlanInfo, SampleRow, Store, StoreError, StoredFit};
use std::collections::HashMap;

/// Everything the report reads, as the store returns it.
#[derive(Clone, Debug, Default)]
pub struct Input {
    pub campaign: String,
    pub description: Option<String>,
    pub jobs: Vec<JobInfo>,
    pub samples: Vec<(String, SampleRow)>,
    pub fits: Vec<StoredFit>,
    pub plans: Vec<PlanInfo>,
    /// Distributions by kind: (job, idx, JSON).
    pub distributions: HashMap<&'static str, Vec<(String, i64, String)>>,
    /// Frames to draw: up to three of the first finished job of each point, (job, time, bytes).
    pub frames: Vec<(String, f64, Vec<u8>)>,
    /// Frames that failed their checksum: left out of the report (which says so), nothing else.
    pub damaged: Vec<Damage>,
}

/// Frames drawn per parameter point.
pub const FRAMES_PER_POINT: usize = 3;

/// The distributions the report reads and the sample window (in t0) it needs of each.
pub const DISTRIBUTIONS: [(&str, f64, f64); 6] = [
    ("mass", 0.0, f64::INFINITY),
    ("gyration", 1.0, f64::INFINITY),
    ("coordination", 0.0, f64::INFINITY),
    ("box_counts", 0.0, 0.0),
    ("partial_clusters", 0.0, 0.0),
    ("d_f_by_sample", 0.0, 0.0),
];

/// Reads everything the report of `campaign` needs from the store.
pub async fn load(store: &Store, campaign: &str) -> crate::store::Result<Input> {
    store.require_campaign(campaign).await?;
    let mut distributions = HashMap::new();
    for (kind, from, to) in DISTRIBUTIONS {
        distributions.insert(
            kind,
            store
                .campaign_distributions(campaign, kind, from, to)
                .await?,
        );
    }
    let jobs = store.campaign_jobs(campaign).await?;
    // The frames of the first finished job of each point: the first, middle and last stored.
    let mut by_job: HashMap<String, Vec<(i64, f64)>> = HashMap::new();
    for (j, idx, t, _) in store.campaign_frames(campaign).await? {
        by_job.entry(j).or_default().push((idx, t));
    }
    let (mut frames, mut damaged) = (vec![], vec![]);
    for p in points(&jobs) {
        let Some((job, list)) = p.done.iter().find_map(|j| by_job.get(j).map(|l| (j, l))) else {
            continue;
        };
        let mut pick: Vec<usize> = match list.len() {
            0 => vec![],
            n if n <= FRAMES_PER_POINT => (0..n).collect(),
            n => vec![0, n / 2, n - 1],
        };
        pick.dedup();
        for k in pick {
            let (idx, t) = list[k];
            match store.frame(job, idx).await {
                Ok(Some(bytes)) => frames.push((job.clone(), t, bytes)),
                Ok(None) => {}
                Err(StoreError::Damaged(d)) => damaged.push(d),
                Err(e) => return Err(e),
            }
        }
    }
    Ok(Input {
        campaign: campaign.to_string(),
        description: store.campaign_description(campaign).await?,
        frames,
        damaged,
        jobs,
        samples: store.campaign_samples(campaign).await?,
        fits: store.campaign_fits(campaign).await?,
        plans: store.campaign_plans(campaign).await?,
        distributions,
    })
}

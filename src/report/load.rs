//! Reading a campaign's rows from the store: everything the report needs, as plain rows.

use super::points::points;
use crate::analysis::schedule::SAME_TIME;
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
                .campaign_distributions(campaign, kind, from, to, SAME_TIME)
                .await?,
        );
    }
    let jobs = store.campaign_jobs(campaign).await?;
    // The frames of the first finished job of each point: the first, middle and last stored.
    let mut by_job: HashMap<String, Vec<(i64, f64)>> = HashMap::new();
    for (j, idx, t, _) in store.campaign_frames(campaign, SAME_TIME).await? {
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
        samples: store.campaign_samples(campaign, SAME_TIME).await?,
        fits: store.campaign_fits(campaign).await?,
        plans: store.campaign_plans(campaign).await?,
        distributions,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::fixtures::sample;
    use crate::store::Write;
    use crate::store::tests::{on_a_new_store, plan_jobs, row};

    /// The pictures of a point are of its first, middle and last stored frame: all of them when
    /// it has three or fewer.
    #[test]
    fn a_point_draws_its_first_middle_and_last_frame() {
        for (stored, drawn) in [
            (1, vec![100.0]),
            (2, vec![100.0, 200.0]),
            (3, vec![100.0, 200.0, 300.0]),
            (4, vec![100.0, 300.0, 400.0]),
            (7, vec![100.0, 400.0, 700.0]),
        ] {
            on_a_new_store(|s, _| async move {
                plan_jobs(&s, &[row("a", 100)]).await;
                // A frame at each sample, at t = 100, 200, ... (the campaign ends at 1000).
                let writes: Vec<Write> = (0..stored)
                    .flat_map(|i| {
                        let at = sample(i, (i + 1) as f64);
                        let frame = Write::Frame {
                            job_id: "a".into(),
                            idx: i,
                            t: at.t,
                            particles: 100,
                            frame: vec![i as u8; 4],
                        };
                        let sample = Write::Sample {
                            job_id: "a".into(),
                            row: at,
                            distributions: vec![],
                        };
                        [sample, frame]
                    })
                    .collect();
                s.apply(&writes).await.unwrap();
                sqlx::query("UPDATE jobs SET state = 'done'")
                    .execute(s.pool())
                    .await
                    .unwrap();
                let input = load(&s, "k").await.unwrap();
                let times: Vec<f64> = input.frames.iter().map(|f| f.1).collect();
                assert_eq!(times, drawn, "{stored} frames stored");
                for (job, t, bytes) in &input.frames {
                    assert_eq!(
                        (job.as_str(), bytes),
                        ("a", &vec![(*t / 100.0 - 1.0) as u8; 4])
                    );
                }
                assert!(input.damaged.is_empty());
            });
        }
    }
}

//! Reading a campaign's rows from the store: everything the report needs, as plain rows.

use super::data::Rows;
use super::points::{Point, points};
use crate::analysis::schedule::SAME_TIME;
use crate::store::{Damage, JobInfo, PlanInfo, SampleRow, Store, StoreError, StoredFit, Window};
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

/// The most jobs of one point whose frames are asked for in one query, while looking for the
/// first of its finished jobs that has frames.
const MAX_FRAME_ASK: usize = 1024;

/// The distributions the report reads and the sample window (in t0) it needs of each.
pub const DISTRIBUTIONS: [(&str, f64, f64); 6] = [
    ("mass", 0.0, f64::INFINITY),
    ("gyration", 1.0, f64::INFINITY),
    ("coordination", 0.0, f64::INFINITY),
    ("box_counts", 0.0, 0.0),
    ("partial_clusters", 0.0, 0.0),
    ("d_f_by_sample", 0.0, 0.0),
];

/// Reads everything the report of `campaign` needs from the store, every row at once.
pub async fn load(store: &Store, campaign: &str) -> crate::store::Result<Input> {
    let mut input = head(store, campaign).await?;
    let mut distributions = HashMap::new();
    for (kind, from, to) in DISTRIBUTIONS {
        distributions.insert(
            kind,
            store
                .campaign_distributions(campaign, kind, from, to, SAME_TIME)
                .await?,
        );
    }
    input.distributions = distributions;
    input.samples = store.campaign_samples(campaign, SAME_TIME).await?;
    Ok(input)
}

/// Reads all but the rows: the campaign's jobs, fits, plans and description, and the frames to
/// draw (samples and distributions are left empty, for [`rows`] to read a few points at a time).
pub(super) async fn head(store: &Store, campaign: &str) -> crate::store::Result<Input> {
    store.require_campaign(campaign).await?;
    let jobs = store.campaign_jobs(campaign).await?;
    // The frames of the first finished job of each point that has any: the first, middle and
    // last stored. Asked of each point's first finished job, then of its next two, four and
    // so on for the points still without, so that points whose jobs have no frames cost a
    // number of queries that grows as the log of their seeds, not as their seeds.
    let pts = points(&jobs);
    // Per point: its job and that job's frames (sample index, time).
    type Chosen<'a> = Option<(&'a String, Vec<(i64, f64)>)>;
    let mut chosen: Vec<Chosen> = vec![None; pts.len()];
    let (mut from, mut width) = (0usize, 1usize);
    loop {
        fn slice(p: &Point, from: usize, width: usize) -> &[String] {
            &p.done[from.min(p.done.len())..(from + width).min(p.done.len())]
        }
        let asked = |p| slice(p, from, width);
        let ask: Vec<String> = pts
            .iter()
            .zip(&chosen)
            .filter(|(_, c)| c.is_none())
            .flat_map(|(p, _)| asked(p).iter().cloned())
            .collect();
        if ask.is_empty() {
            break;
        }
        let mut by_job: HashMap<String, Vec<(i64, f64)>> = HashMap::new();
        for (j, idx, t, _) in store.campaign_frames_in(campaign, &ask, SAME_TIME).await? {
            by_job.entry(j).or_default().push((idx, t));
        }
        for (p, c) in pts.iter().zip(&mut chosen) {
            if c.is_none()
                && let Some(j) = asked(p).iter().find(|j| by_job.contains_key(*j))
            {
                *c = Some((j, by_job.remove(j).unwrap()));
            }
        }
        from += width;
        width = (width * 2).min(MAX_FRAME_ASK);
    }
    let (mut frames, mut damaged) = (vec![], vec![]);
    for (job, list) in chosen.into_iter().flatten() {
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
        samples: vec![],
        fits: store.campaign_fits(campaign).await?,
        plans: store.campaign_plans(campaign).await?,
        distributions: HashMap::new(),
    })
}

/// The samples and distributions of `jobs` (finished jobs of the campaign), in the order
/// [`load`] reads them; of the distributions, those that the figures use: with `all_masses`
/// the mass distribution of every sample, else only of the samples in [t0, 2 t0) (the mass
/// collapse; the map is of the first finished point only), and the coordination histogram of
/// the last sample alone (or of every sample of a job whose last has none).
pub(super) async fn rows(
    store: &Store,
    campaign: &str,
    jobs: &[String],
    all_masses: bool,
) -> crate::store::Result<Rows> {
    let mut rows = Rows::default();
    if jobs.is_empty() {
        return Ok(rows);
    }
    let kinds: Vec<(&'static str, Window)> = DISTRIBUTIONS
        .into_iter()
        .map(|(kind, from, to)| {
            let w = match kind {
                "mass" if !all_masses => Window::Times(1.0, 2.0),
                "coordination" => Window::Last,
                _ => Window::Times(from, to),
            };
            (kind, w)
        })
        .collect();
    // The two queries at once, on two of the store's connections.
    let t = std::time::Instant::now();
    let (lists, samples) = tokio::try_join!(
        store.campaign_distributions_in(campaign, &kinds, jobs, SAME_TIME),
        store.campaign_samples_in(campaign, jobs, SAME_TIME),
    )?;
    for ((kind, _), list) in kinds.into_iter().zip(lists) {
        rows.distributions.insert(kind, list);
    }
    rows.samples = samples;
    // A job without a histogram at its last sample (a row removed by `sweep doctor`) gets the
    // latest it has, as when every sample's are read.
    let coordination = rows.distributions.get_mut("coordination").unwrap();
    let with: std::collections::HashSet<&str> =
        coordination.iter().map(|(j, _, _)| j.as_str()).collect();
    let without: Vec<String> = jobs
        .iter()
        .filter(|j| !with.contains(j.as_str()))
        .cloned()
        .collect();
    if !without.is_empty() {
        let all = Window::Times(0.0, f64::INFINITY);
        let more = store
            .campaign_distributions_in(campaign, &[("coordination", all)], &without, SAME_TIME)
            .await?;
        coordination.extend(more.into_iter().flatten());
        coordination.sort_by(|a, b| (a.0.as_str(), a.1).cmp(&(b.0.as_str(), b.1)));
    }
    tracing::debug!(
        jobs = jobs.len(),
        seconds = t.elapsed().as_secs_f64(),
        "report rows read"
    );
    Ok(rows)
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

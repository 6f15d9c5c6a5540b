//! `sweep refit`: the fits of a campaign's finished jobs computed again from their stored
//! samples, with this build's fit code and each job's own windows, and stored in place of the old
//! ones (after a change of a fit or of its documented rule; nothing is simulated again).

use super::rows::{d_f_by_sample, exponent_rows, spec_from_claim};
use crate::analysis::observe::{FitSample, exponents_of};
use crate::store::{FitRow, open};
use anyhow::{Context, Result, bail};
use std::collections::HashMap;
use std::path::Path;

#[derive(clap::Args, Debug)]
#[command(after_help = "Example:\n  sweep refit --campaign quick --dry-run")]
pub struct Args {
    /// The campaign (default: the most recently created one).
    #[arg(long)]
    pub campaign: Option<String>,
    /// Show what would change, write nothing.
    #[arg(long)]
    pub dry_run: bool,
}

fn parse<T: serde::de::DeserializeOwned>(job: &str, kind: &str, idx: i64, text: &str) -> Result<T> {
    serde_json::from_str(text).with_context(|| {
        format!("job {job}: stored {kind} distribution of sample {idx} is unreadable")
    })
}

fn shown(v: Option<f64>) -> String {
    v.map_or("null".into(), |x| format!("{x:.6}"))
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    super::runtime()?.block_on(async {
        let store = open(db, false).await?;
        let campaign = super::campaign_or_newest(&store, a.campaign, "refitting").await?;
        let jobs = store.campaign_done_specs(&campaign).await?;
        if jobs.is_empty() {
            bail!("campaign {campaign} has no finished jobs to refit");
        }
        let mut samples: HashMap<String, Vec<FitSample>> = HashMap::new();
        for (job, s) in store.campaign_samples(&campaign).await? {
            let list = samples.entry(job.clone()).or_default();
            if s.idx != list.len() as i64 {
                bail!(
                    "job {job}: sample {} is stored but sample {} is missing",
                    s.idx,
                    list.len()
                );
            }
            list.push(FitSample {
                t: s.t,
                temperature: s.temperature,
                n_clusters: s.n_clusters as usize,
                spanning: s.spanning,
                coordination: s.coordination,
                gyration: vec![],
            });
        }
        for (job, idx, text) in store
            .campaign_distributions(&campaign, "gyration", f64::NEG_INFINITY, f64::INFINITY)
            .await?
        {
            let list = samples.get_mut(&job).and_then(|v| v.get_mut(idx as usize));
            match list {
                Some(s) => s.gyration = parse(&job, "gyration", idx, &text)?,
                None => bail!(
                    "job {job}: a gyration distribution for sample {idx}, which is not stored"
                ),
            }
        }
        let mut boxes: HashMap<String, Vec<(f64, u64)>> = HashMap::new();
        for (job, idx, text) in store
            .campaign_distributions(&campaign, "box_counts", f64::NEG_INFINITY, f64::INFINITY)
            .await?
        {
            boxes.insert(job.clone(), parse(&job, "box_counts", idx, &text)?);
        }
        let old: HashMap<(String, String), Option<f64>> = store
            .campaign_fits(&campaign)
            .await?
            .into_iter()
            .map(|f| ((f.job_id, f.name), f.value))
            .collect();
        let mut changed = 0;
        for c in &jobs {
            let spec = spec_from_claim(c).map_err(anyhow::Error::msg)?;
            let Some(obs) = samples.get(&c.job_id) else {
                bail!("job {} is done but has no stored samples", c.job_id);
            };
            let e = exponents_of(
                obs,
                boxes.get(&c.job_id).map_or(&[][..], |b| b.as_slice()),
                spec.t0_theory(),
                spec.params.temperature0,
                &spec.run.windows,
            );
            let rows: Vec<FitRow> = exponent_rows(&e);
            for r in &rows {
                let before = old
                    .get(&(c.job_id.clone(), r.name.to_string()))
                    .copied()
                    .flatten();
                if before != r.value {
                    changed += 1;
                    println!(
                        "{} {} seed {} {:>24}: {} -> {}",
                        c.job_id,
                        c.film,
                        c.seed,
                        r.name,
                        shown(before),
                        shown(r.value)
                    );
                }
            }
            if !a.dry_run {
                store
                    .replace_fits(&c.job_id, &rows, &[d_f_by_sample(&e)])
                    .await?;
            }
        }
        eprintln!(
            "campaign {campaign}: {} finished jobs refitted, {changed} fitted values changed{}",
            jobs.len(),
            if a.dry_run {
                " (dry run: nothing written)"
            } else {
                ""
            }
        );
        Ok(())
    })
}

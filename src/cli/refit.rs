//! `sweep refit`: the fits of a campaign's finished jobs computed again from their stored
//! samples, with this build's fit code and each job's own windows, and stored in place of the old
//! ones (after a change of a fit or of its documented rule; nothing is simulated again).

use super::rows::{d_f_by_sample, exponent_rows, spec_from_claim};
use crate::analysis::observe::{FitSample, exponents_of};
use crate::store::{FitRow, open, open_read_only};
use anyhow::{Context, Result, bail};
use std::collections::HashMap;
use std::path::Path;

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  sweep refit --campaign quick --dry-run\n  sweep refit --campaign validation --partial   (a running job's fits so far)"
)]
pub struct Args {
    /// The campaign (default: the most recently created one).
    #[arg(long)]
    pub campaign: Option<String>,
    /// Show what would change, write nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Also fit the samples stored so far of jobs that are not done, and print every fit of
    /// every job (nothing is written: a partial run's fits are not its results).
    #[arg(long)]
    pub partial: bool,
}

fn fit_line(r: &FitRow) -> String {
    match (r.value, r.stderr, &r.reason) {
        (Some(v), Some(e), _) => format!(
            "{v:.6} +- {e:.6} ({} points, rms {:.3e})",
            r.points.unwrap_or(0),
            r.rms.unwrap_or(f64::NAN)
        ),
        (Some(v), None, _) => format!("{v:.6}"),
        (None, _, Some(why)) => format!("none: {why}"),
        (None, _, None) => "none".into(),
    }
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
        let partial = a.partial;
        let dry_run = a.dry_run || partial;
        // A dry run (and --partial, which is one) writes nothing, so it never migrates the file.
        let store = if dry_run {
            let s = open_read_only(db).await?;
            s.require_current(if partial {
                "refit --partial"
            } else {
                "refit --dry-run"
            })
            .await?;
            s
        } else {
            open(db, false).await?
        };
        let campaign = super::campaign_or_newest(&store, a.campaign, "refitting").await?;
        let jobs = store.campaign_specs(&campaign, partial).await?;
        if jobs.is_empty() {
            bail!(
                "campaign {campaign} has no finished jobs to refit (--partial fits unfinished ones)"
            );
        }
        let mut samples: HashMap<String, Vec<FitSample>> = HashMap::new();
        for (job, s) in store.campaign_samples_of(&campaign, partial).await? {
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
            .campaign_distributions_of(
                &campaign,
                "gyration",
                f64::NEG_INFINITY,
                f64::INFINITY,
                partial,
            )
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
            .campaign_distributions_of(
                &campaign,
                "box_counts",
                f64::NEG_INFINITY,
                f64::INFINITY,
                partial,
            )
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
                if partial {
                    continue;
                }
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
            if partial {
                let last = obs.last().map_or(0.0, |o| o.t / spec.t0_theory());
                println!(
                    "{} {} phi {} n {} d_c {} seed {}: {} samples, to {last:.3} t0 of {}",
                    c.job_id,
                    c.film,
                    c.phi,
                    c.n,
                    c.d_c,
                    c.seed,
                    obs.len(),
                    spec.run.t_end_t0
                );
                for r in &rows {
                    println!("  {:>24}: {}", r.name, fit_line(r));
                }
                continue;
            }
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
            if !dry_run {
                store
                    .replace_fits(&c.job_id, &rows, &[d_f_by_sample(&e)])
                    .await?;
            }
        }
        if partial {
            eprintln!("campaign {campaign}: fits of the samples stored so far (nothing written)");
            return Ok(());
        }
        eprintln!(
            "campaign {campaign}: {} finished jobs refitted, {changed} fitted values changed{}",
            jobs.len(),
            if dry_run {
                " (dry run: nothing written)"
            } else {
                ""
            }
        );
        Ok(())
    })
}

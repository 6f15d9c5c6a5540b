//! `sweep submit`: a campaign's unfinished jobs as a Slurm job array. Each array task runs
//! `sweep run` on its own SQLite shard (no SQLite file shared by writers on a network
//! filesystem) and stops before its time limit; `sweep merge` folds the shards back.

use crate::store::{Store, open};
use anyhow::{Context, Result, bail};
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  sweep submit --campaign paper --jobs-per-task 4 --partition short --time 04:00:00\n  sweep submit --dry-run                    (write the script and shards, submit nothing)\n  sweep merge && sweep submit --missing      (again what did not finish)"
)]
pub struct Args {
    /// The campaign (default: the newest).
    #[arg(long)]
    pub campaign: Option<String>,
    /// Array tasks (default: one per job, as many as --max-array-size allows).
    #[arg(long)]
    pub tasks: Option<usize>,
    /// Simulations per array task (instead of --tasks), run one after another.
    #[arg(long, conflicts_with = "tasks")]
    pub jobs_per_task: Option<usize>,
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit of each task, HH:MM:SS (or D-HH:MM:SS); tasks stop claiming and checkpoint
    /// before it.
    #[arg(long, default_value = "01:00:00")]
    pub time: String,
    /// CPUs per task (worker threads of its `sweep run`).
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: usize,
    /// The cluster's MaxArraySize (Slurm's default is 1001: task ids 0..=1000).
    #[arg(long, default_value_t = 1000)]
    pub max_array_size: usize,
    /// Seconds between checkpoints inside the tasks.
    #[arg(long, default_value_t = 60.0)]
    pub checkpoint_every: f64,
    /// Submit only what has not finished: first merge the existing shards, then submit the jobs
    /// that are not done and not in a task still queued or running.
    #[arg(long)]
    pub missing: bool,
    /// Write the script and the shards, print what would be submitted, submit nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Folder for shards and scripts (default: DB.shards next to the database).
    #[arg(long)]
    pub shard_dir: Option<PathBuf>,
}

/// Seconds of a Slurm time limit: MM, MM:SS, HH:MM:SS or D-HH:MM:SS.
pub fn parse_time(s: &str) -> Result<u64> {
    let bad = || anyhow::anyhow!("--time {s:?}: expected HH:MM:SS, MM:SS, MM or D-HH:MM:SS");
    let (days, rest) = match s.split_once('-') {
        Some((d, r)) => (d.parse::<u64>().map_err(|_| bad())?, r),
        None => (0, s),
    };
    let parts: Vec<u64> = rest
        .split(':')
        .map(|p| p.parse::<u64>().map_err(|_| bad()))
        .collect::<Result<_>>()?;
    let secs = match (days > 0, parts.as_slice()) {
        (false, [m]) => m * 60,
        (false, [m, s]) => m * 60 + s,
        (_, [h, m, s]) => h * 3600 + m * 60 + s,
        (true, [h]) => h * 3600,
        (true, [h, m]) => h * 3600 + m * 60,
        _ => return Err(bad()),
    };
    let total = days * 86400 + secs;
    if total == 0 {
        return Err(bad());
    }
    Ok(total)
}

/// The tasks of the array: job indices dealt round-robin (longest first) over `k` tasks.
pub fn deal(priorities: &[f64], k: usize) -> Vec<Vec<usize>> {
    let mut order: Vec<usize> = (0..priorities.len()).collect();
    order.sort_by(|&a, &b| priorities[b].total_cmp(&priorities[a]).then(a.cmp(&b)));
    let mut tasks = vec![vec![]; k];
    for (i, j) in order.into_iter().enumerate() {
        tasks[i % k].push(j);
    }
    tasks.retain(|t| !t.is_empty());
    tasks
}

/// Array tasks of earlier submissions still queued or running, as shard paths (from squeue).
fn active_shards(subs: &[crate::store::Submission]) -> Result<HashSet<String>> {
    let ids: Vec<&str> = subs
        .iter()
        .filter_map(|s| s.slurm_job_id.as_deref())
        .collect();
    let mut out = HashSet::new();
    if ids.is_empty() {
        return Ok(out);
    }
    let o = Command::new("squeue")
        .args([
            "-h",
            "-r",
            "-t",
            "PENDING,RUNNING,CONFIGURING,COMPLETING,SUSPENDED",
            "-o",
            "%F %K",
            "-j",
        ])
        .arg(ids.join(","))
        .output()
        .context("cannot run squeue to see which tasks still run (needed by --missing)")?;
    if !o.status.success() {
        // squeue fails for ids it no longer knows: then nothing of them is active.
        let e = String::from_utf8_lossy(&o.stderr);
        if !e.contains("Invalid job id") {
            bail!("squeue failed: {e}");
        }
        return Ok(out);
    }
    for line in String::from_utf8_lossy(&o.stdout).lines() {
        let mut f = line.split_whitespace();
        if let (Some(job), Some(task)) = (f.next(), f.next())
            && let Some(s) = subs.iter().find(|s| s.slurm_job_id.as_deref() == Some(job))
        {
            out.insert(format!("{}/task-{task}.sqlite", s.shard_dir));
        }
    }
    Ok(out)
}

fn shq(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    let limit = parse_time(&a.time)?;
    if a.cpus_per_task == 0
        || a.max_array_size == 0
        || a.tasks == Some(0)
        || a.jobs_per_task == Some(0)
    {
        bail!("--cpus-per-task, --max-array-size, --tasks and --jobs-per-task must be at least 1");
    }
    super::runtime()?.block_on(async {
        let store = open(db, false).await?;
        let campaign = match &a.campaign {
            Some(c) => {
                store.require_campaign(c).await?;
                c.clone()
            }
            None => store.campaigns().await?.pop().context("no campaigns in the database")?,
        };
        let subs = store.submissions(&campaign).await?;
        if !a.missing && subs.iter().any(|s| s.slurm_job_id.is_some()) {
            bail!(
                "campaign {campaign} was submitted before ({} submissions): `sweep merge`, then `sweep submit --missing` \
                 submits what did not finish",
                subs.len()
            );
        }
        let mut busy = HashSet::new();
        if a.missing {
            let active = active_shards(&subs)?;
            let done: Vec<PathBuf> = super::merge::recorded_shards(&store, Some(&campaign))
                .await?
                .into_iter()
                .filter(|p| !active.contains(&p.display().to_string()))
                .collect();
            super::merge::merge_all(&store, &done).await?;
            for shard in &active {
                let s = crate::store::open_read_only(Path::new(shard)).await?;
                for j in s.campaign_jobs(&campaign).await? {
                    busy.insert(j.job_id);
                }
            }
        }
        let jobs: Vec<_> = store
            .unfinished_jobs(&campaign)
            .await?
            .into_iter()
            .filter(|j| !busy.contains(&j.row.job_id))
            .collect();
        if jobs.is_empty() {
            eprintln!(
                "campaign {campaign}: nothing to submit ({} jobs still in queued or running tasks)",
                busy.len()
            );
            return Ok(());
        }
        let mut k = match (a.tasks, a.jobs_per_task) {
            (Some(t), _) => t.min(jobs.len()),
            (None, Some(m)) => jobs.len().div_ceil(m),
            (None, None) => jobs.len(),
        };
        if k > a.max_array_size {
            eprintln!(
                "{k} tasks exceed the array size limit {}: packing {} jobs per task",
                a.max_array_size,
                jobs.len().div_ceil(a.max_array_size)
            );
            k = a.max_array_size;
        }
        let tasks = deal(&jobs.iter().map(|j| j.row.n as f64 * j.row.t_end_t0).collect::<Vec<_>>(), k);
        let base = a
            .shard_dir
            .clone()
            .unwrap_or_else(|| PathBuf::from(format!("{}.shards", db.display())));
        let dir = base.join(format!("s{}", subs.len() + 1));
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let dir = std::fs::canonicalize(&dir)?;
        let prov = crate::store::Provenance {
            file: format!("submit of {}", db.display()),
            file_text: String::new(),
            sweep_version: env!("CARGO_PKG_VERSION").to_string(),
            git_commit: option_env!("SWEEP_GIT_COMMIT").map(str::to_string),
            host: super::plan::host(),
        };
        let description = store.campaign_description(&campaign).await?;
        let mut recorded = vec![];
        for (t, idx) in tasks.iter().enumerate() {
            let shard = dir.join(format!("task-{t}.sqlite"));
            if shard.exists() {
                bail!("{} exists already: choose another --shard-dir", shard.display());
            }
            let s: Store = open(&shard, true).await?;
            let slice: Vec<_> = idx.iter().map(|&i| jobs[i].clone()).collect();
            s.fill_shard(&campaign, description.as_deref(), &slice, &prov).await?;
            s.pool().close().await;
            recorded.push((shard.display().to_string(), slice.len() as i64));
        }
        // Stop claiming and checkpoint before the limit: 10 % of it, at least 2 and at most 15 minutes
        // (never more than half the limit).
        let margin = (limit / 10).clamp(120, 900).min(limit / 2);
        let exe = std::env::current_exe().context("cannot find the sweep binary")?;
        let mut script = format!(
            "#!/bin/bash\n# Written by sweep {} for campaign {campaign}: {} jobs in {} tasks.\n\
             #SBATCH --job-name={}\n#SBATCH --array=0-{}\n#SBATCH --time={}\n#SBATCH --cpus-per-task={}\n\
             #SBATCH --output={}/task-%a.log\n",
            env!("CARGO_PKG_VERSION"),
            jobs.len(),
            tasks.len(),
            format!("sweep-{campaign}").replace(|c: char| !c.is_ascii_alphanumeric() && c != '-', "_"),
            tasks.len() - 1,
            a.time,
            a.cpus_per_task,
            dir.display()
        );
        if let Some(p) = &a.partition {
            script += &format!("#SBATCH --partition={p}\n");
        }
        script += &format!(
            "set -euo pipefail\nexec {} --db {}/task-\"$SLURM_ARRAY_TASK_ID\".sqlite run --campaign {} \\\n  \
             --workers \"${{SLURM_CPUS_PER_TASK:-1}}\" --no-progress --stop-after {} --checkpoint-every {}\n",
            shq(&exe.display().to_string()),
            shq(&dir.display().to_string()),
            shq(&campaign),
            limit - margin,
            a.checkpoint_every
        );
        let script_path = dir.join("array.sbatch");
        std::fs::write(&script_path, &script)?;
        if a.dry_run {
            println!("{script}");
            eprintln!(
                "dry run: {} jobs in {} tasks; script {} and shards in {}; nothing submitted",
                jobs.len(),
                tasks.len(),
                script_path.display(),
                dir.display()
            );
            return Ok(());
        }
        let o = Command::new("sbatch")
            .arg("--parsable")
            .arg(&script_path)
            .output()
            .context("cannot run sbatch (is this a Slurm login node?)")?;
        if !o.status.success() {
            bail!("sbatch refused the array: {}", String::from_utf8_lossy(&o.stderr).trim());
        }
        let out = String::from_utf8_lossy(&o.stdout);
        let job_id = out.trim().split(';').next().unwrap_or("").to_string();
        store
            .record_submission(&campaign, Some(&job_id), &dir.display().to_string(), &script, &recorded)
            .await?;
        println!("{job_id}");
        eprintln!(
            "submitted Slurm array {job_id}: {} jobs in {} tasks (shards in {}); watch with `sweep status`, then `sweep merge`",
            jobs.len(),
            tasks.len(),
            dir.display()
        );
        Ok(())
    })
}

/// The state of a campaign's arrays from squeue, one line per submission (None without squeue).
pub fn queue_lines(subs: &[crate::store::Submission]) -> Option<Vec<String>> {
    let ids: Vec<&str> = subs
        .iter()
        .filter_map(|s| s.slurm_job_id.as_deref())
        .collect();
    if ids.is_empty() {
        return Some(vec![]);
    }
    let o = Command::new("squeue")
        .args(["-h", "-r", "-t", "all", "-o", "%F %T", "-j"])
        .arg(ids.join(","))
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&o.stdout);
    let mut lines = vec![];
    for s in subs {
        let Some(id) = s.slurm_job_id.as_deref() else {
            continue;
        };
        let mut counts: std::collections::BTreeMap<&str, usize> = Default::default();
        for l in text.lines() {
            let mut f = l.split_whitespace();
            if f.next() == Some(id) {
                *counts.entry(f.next().unwrap_or("?")).or_default() += 1;
            }
        }
        let states = if counts.is_empty() {
            "no longer in the queue".to_string()
        } else {
            counts
                .iter()
                .map(|(k, v)| format!("{v} {k}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        lines.push(format!(
            "  slurm array {id} ({} tasks, {} jobs, submitted {}): {states}",
            s.tasks, s.jobs, s.submitted_at
        ));
    }
    Some(lines)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_limits_and_dealing() {
        assert_eq!(parse_time("01:00:00").unwrap(), 3600);
        assert_eq!(parse_time("30").unwrap(), 1800);
        assert_eq!(parse_time("05:30").unwrap(), 330);
        assert_eq!(parse_time("1-02:00:00").unwrap(), 93600);
        assert!(parse_time("soon").is_err() && parse_time("0").is_err());
        let t = deal(&[1.0, 5.0, 3.0, 2.0, 4.0], 2);
        assert_eq!(t, vec![vec![1, 2, 0], vec![4, 3]]);
        assert_eq!(deal(&[1.0], 4), vec![vec![0]]);
    }
}

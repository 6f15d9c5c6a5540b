//! Submitting a campaign's unfinished jobs to a batch scheduler as an array of tasks. Each task
//! runs `sweep run` on its own SQLite shard (no SQLite file shared by writers on a network
//! filesystem) and stops before its time limit; [`super::merge`] folds the shards back.

use super::ExecError;
use super::merge::{merge_all, recorded_shards};
use crate::sched::{Scheduler, TaskArray, slurm::parse_time};
use crate::store::{MergeCounts, Store, Write, open, open_read_only};
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// How to pack and submit.
#[derive(Clone, Debug)]
pub struct SubmitOptions {
    /// The campaign (None: the newest).
    pub campaign: Option<String>,
    /// Array tasks (None: one per job, as many as `max_array_size` allows).
    pub tasks: Option<usize>,
    /// Jobs per task (instead of `tasks`).
    pub jobs_per_task: Option<usize>,
    pub partition: Option<String>,
    /// Each task's time limit, HH:MM:SS (or D-HH:MM:SS).
    pub time: String,
    /// CPUs per task (None: the threads per job, so one job at a time).
    pub cpus_per_task: Option<usize>,
    /// Threads per job (None: the campaign's `[run] threads`).
    pub threads_per_job: Option<usize>,
    pub max_array_size: usize,
    pub checkpoint_every: f64,
    /// Merge the finished shards first, then submit only what is neither done nor in a task
    /// still queued or running.
    pub missing: bool,
    /// Write the script and shards, submit nothing.
    pub dry_run: bool,
    /// Folder for shards and scripts (None: DB.shards beside the database).
    pub shard_dir: Option<PathBuf>,
    /// The binary the tasks run (by its absolute path).
    pub exe: PathBuf,
}

/// What a submission did.
#[derive(Clone, Debug)]
pub struct Submitted {
    pub campaign: String,
    /// With `missing`: the shards merged first and what each added.
    pub merged: Vec<(PathBuf, MergeCounts)>,
    /// Jobs skipped because a task still queued or running holds them.
    pub busy: usize,
    /// Jobs and tasks of the new array (0 when there was nothing to submit).
    pub jobs: usize,
    pub tasks: usize,
    /// Tasks asked for, when more than the array size allows (then packed tighter).
    pub capped_from: Option<usize>,
    pub dir: PathBuf,
    pub script_path: PathBuf,
    pub script: String,
    /// The scheduler's id of the array (None for a dry run or nothing to submit).
    pub job_id: Option<String>,
    /// Estimated CPU seconds of the submitted jobs (on one thread), and the cost model's words.
    pub estimate: f64,
    pub model: String,
    /// Threads per job and CPUs per task asked of the scheduler; the speedup assumed at those
    /// threads, in words (empty on one thread).
    pub threads: usize,
    pub cpus_per_task: usize,
    pub speedup: String,
    /// Jobs estimated to take longer than a task may run: each continues from its checkpoints
    /// over resubmissions (`sweep merge && sweep submit --missing`), at most `resubmissions`.
    pub long_jobs: usize,
    pub resubmissions: usize,
    /// Checkpoints that failed their checksum: recorded and deleted, so those jobs start from
    /// the beginning in their shards.
    pub damaged: Vec<crate::store::Damage>,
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

/// Tasks by estimated cost, longest job first, each into the first task it fits: at most
/// `per_task` jobs, and estimated seconds at most `workers` x `per_worker` (the task's claim
/// time on each of its workers). A job longer than `per_worker` gets a task of its own: it runs
/// across several tasks through its checkpoints.
pub fn pack(costs: &[f64], per_worker: f64, workers: usize, per_task: usize) -> Vec<Vec<usize>> {
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]).then(a.cmp(&b)));
    let room = per_worker * workers as f64;
    let mut tasks: Vec<(Vec<usize>, f64)> = vec![];
    for j in order {
        let c = costs[j];
        let fits = |t: &(Vec<usize>, f64)| {
            t.0.len() < per_task && c <= per_worker && t.1 + c <= room && t.1 <= room
        };
        match tasks.iter_mut().find(|t| fits(t)) {
            Some(t) => {
                t.0.push(j);
                t.1 += c;
            }
            None => tasks.push((vec![j], if c > per_worker { f64::INFINITY } else { c })),
        }
    }
    tasks.into_iter().map(|t| t.0).collect()
}

/// Seconds a task may claim jobs for: its limit less 10 % (at least 2 and at most 15 minutes,
/// never more than half the limit), so that it checkpoints before it is killed.
pub fn claim_time(limit: u64) -> u64 {
    limit - (limit / 10).clamp(120, 900).min(limit / 2)
}

/// Packs the campaign's unfinished jobs into shards and submits them as one array. `db` is the
/// store's path (shards go beside it by default).
pub async fn submit(
    store: &Store,
    db: &Path,
    o: &SubmitOptions,
    sched: &dyn Scheduler,
) -> Result<Submitted, ExecError> {
    let limit = parse_time(&o.time)?;
    if o.cpus_per_task == Some(0)
        || o.threads_per_job == Some(0)
        || o.max_array_size == 0
        || o.tasks == Some(0)
        || o.jobs_per_task == Some(0)
    {
        return Err(ExecError::Options(
            "--cpus-per-task, --threads-per-job, --max-array-size, --tasks and --jobs-per-task must be at least 1"
                .into(),
        ));
    }
    let campaign = super::campaign_or_newest(store, o.campaign.as_deref())
        .await?
        .name;
    let threads = match o.threads_per_job {
        Some(k) => k,
        None => store.campaign_threads(Some(&campaign)).await? as usize,
    };
    if !crate::sim::threads_ok(threads) {
        return Err(ExecError::Options(format!(
            "--threads-per-job {threads}: give 1 to {}",
            crate::sim::MAX_THREADS
        )));
    }
    let cpus = o.cpus_per_task.unwrap_or(threads);
    if cpus < threads {
        return Err(ExecError::Options(format!(
            "--cpus-per-task {cpus} is fewer than the {threads} threads per job of campaign {campaign}: \
             give at least {threads} (or --threads-per-job {cpus})"
        )));
    }
    let subs = store.submissions(&campaign).await?;
    if !o.missing && subs.iter().any(|s| s.slurm_job_id.is_some()) {
        return Err(ExecError::Options(format!(
            "campaign {campaign} was submitted before ({} submissions): `sweep merge`, then `sweep submit --missing` \
             submits what did not finish",
            subs.len()
        )));
    }
    let mut out = Submitted {
        campaign: campaign.clone(),
        merged: vec![],
        busy: 0,
        jobs: 0,
        tasks: 0,
        capped_from: None,
        dir: PathBuf::new(),
        script_path: PathBuf::new(),
        script: String::new(),
        job_id: None,
        damaged: vec![],
        estimate: 0.0,
        model: String::new(),
        threads,
        cpus_per_task: cpus,
        speedup: String::new(),
        long_jobs: 0,
        resubmissions: 0,
    };
    let mut busy = HashSet::new();
    if o.missing {
        let ids: Vec<&str> = subs
            .iter()
            .filter_map(|s| s.slurm_job_id.as_deref())
            .collect();
        let active: HashSet<String> = sched
            .active_jobs(&ids)?
            .into_iter()
            .filter_map(|t| {
                let s = subs
                    .iter()
                    .find(|s| s.slurm_job_id.as_deref() == Some(&t.array))?;
                Some(format!("{}/task-{}.sqlite", s.shard_dir, t.task))
            })
            .collect();
        let finished: Vec<PathBuf> = recorded_shards(store, Some(&campaign))
            .await?
            .into_iter()
            .filter(|p| !active.contains(&p.display().to_string()))
            .collect();
        out.merged = merge_all(store, &finished).await?;
        for shard in &active {
            let s = open_read_only(Path::new(shard)).await?;
            for j in s.campaign_jobs(&campaign).await? {
                busy.insert(j.job_id);
            }
        }
    }
    out.busy = busy.len();
    let jobs: Vec<_> = store
        .unfinished_jobs(&campaign)
        .await?
        .into_iter()
        .filter(|j| !busy.contains(&j.row.job_id))
        .collect();
    out.damaged = jobs.iter().filter_map(|j| j.damaged.clone()).collect();
    if !out.damaged.is_empty() && !o.dry_run {
        let writes: Vec<Write> = out
            .damaged
            .iter()
            .map(|d| Write::Damage {
                damage: d.clone(),
                found_by: "submit",
                action: "deleted; the job starts from the beginning in its shard".into(),
            })
            .collect();
        store.apply(&writes).await?;
    }
    if jobs.is_empty() {
        return Ok(out);
    }
    // Each job's estimated CPU seconds, by the cost model of the store's finished jobs.
    let model = super::plan::cost_model(store).await?;
    let costs: Vec<f64> = jobs
        .iter()
        .map(|j| model.seconds(j.row.film, j.row.phi, j.row.n as f64, j.row.t_end_t0))
        .collect();
    out.estimate = costs.iter().sum();
    out.model = model.describe();
    out.speedup = model.describe_speedup(threads);
    // Tasks are packed by wall time: a job's CPU on one thread over the speedup at its threads,
    // cpus / threads of them side by side.
    let speedup = model.speedup(threads).0;
    let walls: Vec<f64> = costs.iter().map(|c| c / speedup).collect();
    let slots = cpus / threads;
    let per_worker = claim_time(limit) as f64;
    out.long_jobs = walls.iter().filter(|&&c| c > per_worker).count();
    out.resubmissions = walls
        .iter()
        .map(|&c| ((c / per_worker).ceil() as usize).saturating_sub(1))
        .max()
        .unwrap_or(0);
    // `--tasks K` deals over K tasks (no more than there are jobs); otherwise pack by cost.
    // Either way, more tasks than the array allows are dealt over the array's size.
    let tasks = match o.tasks {
        Some(t) => deal(&walls, t.min(jobs.len())),
        None => pack(&walls, per_worker, slots, o.jobs_per_task.unwrap_or(1)),
    };
    let tasks = if tasks.len() > o.max_array_size {
        out.capped_from = Some(tasks.len());
        deal(&walls, o.max_array_size)
    } else {
        tasks
    };
    let base = o
        .shard_dir
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.shards", db.display())));
    let dir = base.join(format!("s{}", subs.len() + 1));
    let made = |source| ExecError::Write {
        what: "the shard folder",
        path: dir.clone(),
        source,
    };
    std::fs::create_dir_all(&dir).map_err(made)?;
    let dir = std::fs::canonicalize(&dir).map_err(made)?;
    let prov = super::plan::provenance(format!("submit of {}", db.display()), String::new());
    let description = store.campaign_description(&campaign).await?;
    let mut recorded = vec![];
    for (t, idx) in tasks.iter().enumerate() {
        let shard = dir.join(format!("task-{t}.sqlite"));
        if shard.exists() {
            return Err(ExecError::Options(format!(
                "{} exists already: choose another --shard-dir",
                shard.display()
            )));
        }
        let s: Store = open(&shard, true).await?;
        let slice: Vec<_> = idx.iter().map(|&i| jobs[i].clone()).collect();
        s.fill_shard(
            &campaign,
            description.as_deref(),
            &slice,
            threads as i64,
            &prov,
        )
        .await?;
        s.close().await;
        recorded.push((shard.display().to_string(), slice.len() as i64));
    }
    let array = TaskArray {
        campaign: campaign.clone(),
        jobs: jobs.len(),
        tasks: tasks.len(),
        time: o.time.clone(),
        cpus_per_task: cpus,
        threads_per_job: threads,
        partition: o.partition.clone(),
        dir: dir.clone(),
        exe: o.exe.clone(),
        stop_after: claim_time(limit),
        checkpoint_every: o.checkpoint_every,
    };
    out.script = sched.make_script(&array);
    out.script_path = dir.join("array.sbatch");
    std::fs::write(&out.script_path, &out.script).map_err(|source| ExecError::Write {
        what: "the batch script",
        path: out.script_path.clone(),
        source,
    })?;
    out.jobs = jobs.len();
    out.tasks = tasks.len();
    out.dir = dir.clone();
    if o.dry_run {
        return Ok(out);
    }
    let job_id = sched.submit(&out.script_path)?;
    store
        .record_submission(
            &campaign,
            Some(&job_id),
            &dir.display().to_string(),
            &out.script,
            &recorded,
        )
        .await?;
    out.job_id = Some(job_id);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dealing_and_the_claim_time() {
        let t = deal(&[1.0, 5.0, 3.0, 2.0, 4.0], 2);
        assert_eq!(t, vec![vec![1, 2, 0], vec![4, 3]]);
        assert_eq!(deal(&[1.0], 4), vec![vec![0]]);
        assert_eq!(claim_time(3600), 3600 - 360);
        assert_eq!(claim_time(600), 600 - 120);
        assert_eq!(claim_time(200), 100);
        assert_eq!(claim_time(86400), 86400 - 900);
    }

    /// Packing by cost: four jobs of 10 h into tasks of 4 h run alone (each over resubmissions);
    /// small jobs fill a task up to its workers' time and its job count.
    #[test]
    fn packing_by_estimated_cost() {
        let h = 3600.0;
        assert_eq!(
            pack(&[10.0 * h; 4], 3.8 * h, 1, 4),
            vec![vec![0], vec![1], vec![2], vec![3]]
        );
        // 1 h each, a 3.8 h task of 2 workers: 7 fit (7 h <= 7.6 h), at most 8 per task.
        let t = pack(&[h; 10], 3.8 * h, 2, 8);
        assert_eq!(t.iter().map(|t| t.len()).collect::<Vec<_>>(), [7, 3]);
        // The job count caps a task too, and the longest go first.
        let t = pack(&[1.0, 5.0, 3.0, 2.0, 4.0], 100.0, 1, 2);
        assert_eq!(t, vec![vec![1, 4], vec![2, 3], vec![0]]);
        // A long job never takes company; short ones still share.
        let t = pack(&[10.0, 1.0, 1.0], 5.0, 4, 4);
        assert_eq!(t, vec![vec![0], vec![1, 2]]);
        assert!(pack(&[], 1.0, 1, 1).is_empty());
    }
}

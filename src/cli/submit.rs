//! `sweep submit`: a campaign's unfinished jobs as a Slurm job array (see
//! `sweep::Project::submit`).

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use sweep::Project;
use sweep::project::Slurm;
use sweep::project::SubmitOptions;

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
    /// CPUs per task, the cores of its `sweep run` (default: the threads per job).
    #[arg(long)]
    pub cpus_per_task: Option<usize>,
    /// Threads per job (default: the campaign's `[run] threads`, else 1); each task runs
    /// cpus-per-task / threads-per-job jobs at a time.
    #[arg(long, value_name = "K")]
    pub threads_per_job: Option<usize>,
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

pub fn run(a: Args, db: &Path) -> Result<()> {
    let opts = SubmitOptions {
        campaign: a.campaign,
        tasks: a.tasks,
        jobs_per_task: a.jobs_per_task,
        partition: a.partition,
        time: a.time,
        cpus_per_task: a.cpus_per_task,
        threads_per_job: a.threads_per_job,
        max_array_size: a.max_array_size,
        checkpoint_every: a.checkpoint_every,
        missing: a.missing,
        dry_run: a.dry_run,
        shard_dir: a.shard_dir,
        exe: std::env::current_exe().context("cannot find the sweep binary")?,
    };
    // The time limit is checked before the database is opened.
    sweep::project::parse_slurm_time(&opts.time)?;
    let project = Project::open(db)?;
    let s = project.submit(&opts, &Slurm)?;
    eprint!("{}", super::show::merged_lines(&s.merged));
    for d in &s.damaged {
        eprintln!("warning: {d}; the job starts from the beginning in its shard");
    }
    if s.jobs == 0 {
        eprintln!(
            "campaign {}: nothing to submit ({} jobs still in queued or running tasks)",
            s.campaign, s.busy
        );
        return Ok(());
    }
    if let Some(k) = s.capped_from {
        eprintln!(
            "{k} tasks exceed the array size limit {}: packing {} jobs per task",
            opts.max_array_size,
            s.jobs.div_ceil(opts.max_array_size)
        );
    }
    eprintln!(
        "estimated CPU time: {} (by {})",
        super::status::hours(s.estimate),
        s.model
    );
    if s.threads > 1 {
        eprintln!(
            "{}; {} CPUs per task, {} jobs at a time",
            s.speedup,
            s.cpus_per_task,
            s.cpus_per_task / s.threads
        );
    }
    if s.long_jobs > 0 {
        eprintln!(
            "{} jobs are estimated to run longer than a task of {} may: each continues from its checkpoints \
             over up to {} resubmissions (`sweep merge && sweep submit --missing` after each array)",
            s.long_jobs, opts.time, s.resubmissions
        );
    }
    match &s.job_id {
        None => {
            println!("{}", s.script);
            eprintln!(
                "dry run: {} jobs in {} tasks; script {} and shards in {}; nothing submitted",
                s.jobs,
                s.tasks,
                s.script_path.display(),
                s.dir.display()
            );
        }
        Some(id) => {
            println!("{id}");
            eprintln!(
                "submitted Slurm array {id}: {} jobs in {} tasks (shards in {}); watch with `sweep status`, then `sweep merge`",
                s.jobs,
                s.tasks,
                s.dir.display()
            );
        }
    }
    Ok(())
}

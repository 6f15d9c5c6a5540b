//! Batch schedulers: how a campaign's array of tasks is described to a cluster, submitted and
//! watched. [`Scheduler`] is the seam; [`slurm::Slurm`] is the one implementation. A scheduler
//! knows nothing of the store or the physics: it renders a script from a [`TaskArray`], runs the
//! scheduler's own commands, and parses what they print.

pub mod slurm;

use std::path::{Path, PathBuf};

/// An array of identical tasks, each running `sweep run` on its own shard `DIR/task-K.sqlite`.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskArray {
    pub campaign: String,
    /// Jobs in the whole array (for the script's header).
    pub jobs: usize,
    pub tasks: usize,
    /// The task time limit as the user wrote it (HH:MM:SS, ...).
    pub time: String,
    pub cpus_per_task: usize,
    /// Threads each job runs on (`cpus_per_task / threads_per_job` jobs at a time).
    pub threads_per_job: usize,
    pub partition: Option<String>,
    /// Where the shards, the script and the task logs are.
    pub dir: PathBuf,
    /// The `sweep` binary the tasks run (by its absolute path).
    pub exe: PathBuf,
    /// Seconds after which a task stops claiming and checkpoints.
    pub stop_after: u64,
    pub checkpoint_every: f64,
}

/// A task as the scheduler lists it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TaskState {
    /// The array's job id.
    pub array: String,
    /// The task's index in the array.
    pub task: String,
    /// The scheduler's state name (PENDING, RUNNING, COMPLETED, ...).
    pub state: String,
}

impl TaskState {
    /// Queued or running: its shard is still being written.
    pub fn is_active(&self) -> bool {
        matches!(
            self.state.as_str(),
            "PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING" | "SUSPENDED"
        )
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SchedError {
    #[error("cannot run {command} (is this a {scheduler} login node?): {source}")]
    Unavailable {
        command: &'static str,
        scheduler: &'static str,
        #[source]
        source: std::io::Error,
    },
    #[error("{command} failed: {message}")]
    Failed {
        command: &'static str,
        message: String,
    },
    #[error("{0}")]
    TimeLimit(String),
}

/// What `sweep submit` and `sweep status` need of a batch scheduler.
pub trait Scheduler {
    /// The batch script of an array (pure: the same array gives the same text).
    fn make_script(&self, array: &TaskArray) -> String;
    /// Submits the script at `path`; returns the array's job id.
    fn submit(&self, path: &Path) -> Result<String, SchedError>;
    /// The tasks of these arrays that the scheduler still lists, in any state. An id it no
    /// longer knows has no tasks.
    fn queue(&self, arrays: &[&str]) -> Result<Vec<TaskState>, SchedError>;
    /// The tasks of these arrays still queued or running.
    fn active_jobs(&self, arrays: &[&str]) -> Result<Vec<TaskState>, SchedError> {
        Ok(self
            .queue(arrays)?
            .into_iter()
            .filter(TaskState::is_active)
            .collect())
    }
}

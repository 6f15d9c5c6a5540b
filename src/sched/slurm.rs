//! Slurm: an `sbatch` job array, watched with `squeue`.

use super::{SchedError, Scheduler, TaskArray, TaskState};
use std::path::Path;
use std::process::Command;

/// The Slurm commands on this machine's PATH.
#[derive(Clone, Copy, Debug, Default)]
pub struct Slurm;

/// Seconds of a Slurm time limit: MM, MM:SS, HH:MM:SS or D-HH:MM:SS.
pub fn parse_time(s: &str) -> Result<u64, SchedError> {
    let bad = || {
        SchedError::TimeLimit(format!(
            "--time {s:?}: expected HH:MM:SS, MM:SS, MM or D-HH:MM:SS"
        ))
    };
    let (days, rest) = match s.split_once('-') {
        Some((d, r)) => (d.parse::<u64>().map_err(|_| bad())?, r),
        None => (0, s),
    };
    let parts: Vec<u64> = rest
        .split(':')
        .map(|p| p.parse::<u64>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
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

/// A word quoted for the shell.
fn shq(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// The array's `#SBATCH` script: each task runs `sweep run` on its own shard and stops claiming
/// at `stop_after` seconds.
pub fn script(a: &TaskArray) -> String {
    let name = format!("sweep-{}", a.campaign)
        .replace(|c: char| !c.is_ascii_alphanumeric() && c != '-', "_");
    let mut s = format!(
        "#!/bin/bash\n# Written by sweep {} for campaign {}: {} jobs in {} tasks.\n\
         #SBATCH --job-name={name}\n#SBATCH --array=0-{}\n#SBATCH --time={}\n#SBATCH --cpus-per-task={}\n\
         #SBATCH --output={}/task-%a.log\n",
        env!("CARGO_PKG_VERSION"),
        a.campaign,
        a.jobs,
        a.tasks,
        a.tasks.saturating_sub(1),
        a.time,
        a.cpus_per_task,
        a.dir.display()
    );
    if let Some(p) = &a.partition {
        s += &format!("#SBATCH --partition={p}\n");
    }
    s += &format!(
        "set -euo pipefail\nexec {} --db {}/task-\"$SLURM_ARRAY_TASK_ID\".sqlite run --campaign {} \\\n  \
         --workers \"${{SLURM_CPUS_PER_TASK:-1}}\"{} --no-progress --stop-after {} --checkpoint-every {}\n",
        shq(&a.exe.display().to_string()),
        shq(&a.dir.display().to_string()),
        shq(&a.campaign),
        match a.threads_per_job {
            k if k > 1 => format!(" --threads-per-job {k}"),
            _ => String::new(),
        },
        a.stop_after,
        a.checkpoint_every
    );
    s
}

/// `squeue` lines `ARRAY_JOB_ID TASK_ID STATE` as tasks.
pub fn parse_queue(text: &str) -> Vec<TaskState> {
    text.lines()
        .filter_map(|l| {
            let mut f = l.split_whitespace();
            Some(TaskState {
                array: f.next()?.to_string(),
                task: f.next()?.to_string(),
                state: f.next().unwrap_or("?").to_string(),
            })
        })
        .collect()
}

impl Scheduler for Slurm {
    fn make_script(&self, array: &TaskArray) -> String {
        script(array)
    }

    fn submit(&self, path: &Path) -> Result<String, SchedError> {
        let o = Command::new("sbatch")
            .arg("--parsable")
            .arg(path)
            .output()
            .map_err(|source| SchedError::Unavailable {
                command: "sbatch",
                scheduler: "Slurm",
                source,
            })?;
        if !o.status.success() {
            return Err(SchedError::Failed {
                command: "sbatch",
                message: format!(
                    "it refused the array: {}",
                    String::from_utf8_lossy(&o.stderr).trim()
                ),
            });
        }
        // `--parsable` prints `JOB_ID` or `JOB_ID;CLUSTER`.
        let out = String::from_utf8_lossy(&o.stdout);
        Ok(out.trim().split(';').next().unwrap_or("").to_string())
    }

    fn queue(&self, arrays: &[&str]) -> Result<Vec<TaskState>, SchedError> {
        if arrays.is_empty() {
            return Ok(vec![]);
        }
        let o = Command::new("squeue")
            .args(["-h", "-r", "-t", "all", "-o", "%F %K %T", "-j"])
            .arg(arrays.join(","))
            .output()
            .map_err(|source| SchedError::Unavailable {
                command: "squeue",
                scheduler: "Slurm",
                source,
            })?;
        if !o.status.success() {
            // squeue fails for ids it no longer knows: then none of their tasks is listed.
            let e = String::from_utf8_lossy(&o.stderr);
            if e.contains("Invalid job id") {
                return Ok(vec![]);
            }
            return Err(SchedError::Failed {
                command: "squeue",
                message: e.trim().to_string(),
            });
        }
        Ok(parse_queue(&String::from_utf8_lossy(&o.stdout)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    #[test]
    fn time_limits() {
        assert_eq!(parse_time("01:00:00").unwrap(), 3600);
        assert_eq!(parse_time("30").unwrap(), 1800);
        assert_eq!(parse_time("05:30").unwrap(), 330);
        assert_eq!(parse_time("1-02:00:00").unwrap(), 93600);
        assert_eq!(parse_time("2-1").unwrap(), 2 * 86400 + 3600);
        for bad in ["soon", "0", "1:2:3:4", "-5", ""] {
            let e = parse_time(bad).unwrap_err().to_string();
            assert!(e.contains(&format!("{bad:?}")), "{bad}: {e}");
        }
    }

    fn array(partition: Option<&str>) -> TaskArray {
        TaskArray {
            campaign: "paper small".into(),
            jobs: 10,
            tasks: 3,
            time: "04:00:00".into(),
            cpus_per_task: 2,
            threads_per_job: 1,
            partition: partition.map(str::to_string),
            dir: PathBuf::from("/scratch/it's/s1"),
            exe: PathBuf::from("/opt/sweep"),
            stop_after: 13500,
            checkpoint_every: 60.0,
        }
    }

    /// The whole text: directives, the shard path by task id, quoting, the stop time.
    #[test]
    fn the_script_text() {
        let s = script(&array(Some("short")));
        let expect = format!(
            "#!/bin/bash\n# Written by sweep {} for campaign paper small: 10 jobs in 3 tasks.\n\
             #SBATCH --job-name=sweep-paper_small\n#SBATCH --array=0-2\n#SBATCH --time=04:00:00\n\
             #SBATCH --cpus-per-task=2\n#SBATCH --output=/scratch/it's/s1/task-%a.log\n\
             #SBATCH --partition=short\nset -euo pipefail\n\
             exec '/opt/sweep' --db '/scratch/it'\\''s/s1'/task-\"$SLURM_ARRAY_TASK_ID\".sqlite run --campaign 'paper small' \\\n  \
             --workers \"${{SLURM_CPUS_PER_TASK:-1}}\" --no-progress --stop-after 13500 --checkpoint-every 60\n",
            env!("CARGO_PKG_VERSION")
        );
        assert_eq!(s, expect);
        assert!(!script(&array(None)).contains("--partition"));
        // Jobs of two threads: the task's sweep run is told so.
        let two = script(&TaskArray {
            threads_per_job: 2,
            ..array(None)
        });
        assert!(
            two.contains(
                "--workers \"${SLURM_CPUS_PER_TASK:-1}\" --threads-per-job 2 --no-progress"
            ),
            "{two}"
        );
        assert_eq!(Slurm.make_script(&array(None)), script(&array(None)));
    }

    #[test]
    fn queue_lines_parse_into_tasks() {
        let q = parse_queue("41 0 RUNNING\n41 1 PENDING\n41 2 COMPLETED\n\n42 7\n");
        assert_eq!(q.len(), 4);
        assert_eq!(
            q[0],
            TaskState {
                array: "41".into(),
                task: "0".into(),
                state: "RUNNING".into()
            }
        );
        let active: Vec<_> = q
            .iter()
            .filter(|t| t.is_active())
            .map(|t| t.task.as_str())
            .collect();
        assert_eq!(active, ["0", "1"]);
        assert_eq!(q[3].state, "?");
    }
}

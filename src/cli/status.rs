//! `sweep status`: per campaign, jobs by state over the grid (phi by N), CPU time spent and an
//! estimate of what is left.

use anyhow::Result;
use std::collections::BTreeMap;
use std::path::Path;
use sweep::Project;
use sweep::campaign::CostModel;
use sweep::project::{PointState, PointStatus, Scheduler, Slurm, Submission};

#[derive(clap::Args, Debug)]
#[command(after_help = "Example:\n  sweep status\n  sweep status --campaign quick")]
pub struct Args {
    /// Only this campaign (default: all).
    #[arg(long)]
    pub campaign: Option<String>,
}

/// Bits of a float for use as an ordered map key (the grid values are positive).
fn key(x: f64) -> u64 {
    x.to_bits()
}

/// The remaining CPU seconds by the cost model: a pending, running or released job counts
/// only the simulated time it has left (`work_left`, n x t0 still to run), at its film's cost
/// per particle per t0 at its phi.
///
/// The cost of a t0 is close to even along a run: the late-stage jobs to 50 t0 of VALIDATION.md
/// had run 24 % of their events at 12.6 t0 (the hot start is cheap: a dilute gas), so the work
/// left scales with the simulated time left.
fn remaining_cpu(points: &[PointStatus], model: &CostModel) -> f64 {
    points
        .iter()
        .filter(|p| p.state.has_work_left())
        .map(|p| model.per_particle_t0(&p.film, p.phi, p.n as f64).0 * p.work_left)
        .sum()
}

pub(crate) fn hours(s: f64) -> String {
    if s < 60.0 {
        format!("{s:.1} s")
    } else if s < 3600.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.2} h", s / 3600.0)
    }
}

pub fn render(c: &sweep::project::CampaignStatus, model: &CostModel) -> String {
    let mut by_state: BTreeMap<PointState, i64> = BTreeMap::new();
    let (mut events, mut cpu) = (0i64, 0.0f64);
    for p in &c.points {
        *by_state.entry(p.state).or_default() += p.jobs;
        events += p.events;
        cpu += p.cpu_seconds;
    }
    let total: i64 = by_state.values().sum();
    let get = |s: PointState| by_state.get(&s).copied().unwrap_or(0);
    let extend = match get(PointState::Extend) {
        0 => String::new(),
        k => format!(", {k} waiting to be extended"),
    };
    let mut out = format!(
        "campaign {}: {total} jobs: {} done, {} running, {} pending{extend}, {} failed\n",
        c.name,
        get(PointState::Done),
        get(PointState::Running),
        get(PointState::Pending),
        get(PointState::Failed)
    );
    let left = remaining_cpu(&c.points, model);
    let running = get(PointState::Running);
    out += &format!(
        "  {events} events; CPU {} spent, {}; {}\n",
        hours(cpu),
        if left <= 0.0 {
            "none left".to_string()
        } else {
            format!("about {} left", hours(left))
        },
        match running {
            r if r > 0 && left > 0.0 => {
                // A job on K threads takes its CPU on one thread over the speedup at K.
                let speedup = model.speedup(c.threads as usize).0;
                format!(
                    "ETA about {} at {r} running jobs",
                    hours(left / speedup / r as f64)
                )
            }
            _ if left > 0.0 => "ETA unknown: no job is running".into(),
            _ => "nothing left to run".into(),
        }
    );
    if left > 0.0 {
        out += &format!("  (CPU left by {})\n", model.describe());
        if c.threads > 1 {
            out += &format!(
                "  (wall time left with {})\n",
                model.describe_speedup(c.threads as usize)
            );
        }
    }
    // The grid: one table per film, phi down, n across.
    let mut films: BTreeMap<&str, BTreeMap<u64, BTreeMap<i64, [i64; 4]>>> = BTreeMap::new();
    for p in &c.points {
        let cell = films
            .entry(p.film.as_str())
            .or_default()
            .entry(key(p.phi))
            .or_default()
            .entry(p.n)
            .or_default();
        let k = match p.state {
            PointState::Done => 0,
            PointState::Running => 1,
            PointState::Pending | PointState::Extend => 2,
            PointState::Failed => 3,
        };
        cell[k] += p.jobs;
    }
    for (film, rows) in &films {
        let ns: std::collections::BTreeSet<i64> =
            rows.values().flat_map(|r| r.keys().copied()).collect();
        let mut table = vec![
            std::iter::once(format!("{film} film: phi \\ n"))
                .chain(ns.iter().map(|n| n.to_string()))
                .collect::<Vec<_>>(),
        ];
        for (phi, cells) in rows {
            let mut row = vec![sweep::campaign::format_percent(f64::from_bits(*phi))];
            for n in &ns {
                row.push(match cells.get(n) {
                    None => "-".into(),
                    Some(s) => {
                        let mut t = format!("{}/{}", s[0], s.iter().sum::<i64>());
                        if s[1] > 0 {
                            t += &format!(" +{}r", s[1]);
                        }
                        if s[3] > 0 {
                            t += &format!(" !{}f", s[3]);
                        }
                        t
                    }
                });
            }
            table.push(row);
        }
        out += &super::show::align(&table, 2);
    }
    out += "  (cells: done/total, +running, !failed)\n";
    out
}

/// The state of a campaign's arrays from the scheduler, one line per submission (None when the
/// scheduler cannot be asked).
fn queue_lines(subs: &[Submission], sched: &dyn Scheduler) -> Option<Vec<String>> {
    let ids: Vec<&str> = subs
        .iter()
        .filter_map(|s| s.slurm_job_id.as_deref())
        .collect();
    let tasks = sched.queue(&ids).ok()?;
    let mut lines = vec![];
    for s in subs {
        let Some(id) = s.slurm_job_id.as_deref() else {
            continue;
        };
        let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
        for t in tasks.iter().filter(|t| t.array == id) {
            *counts.entry(t.state.as_str()).or_default() += 1;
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

pub fn run(a: Args, db: &Path) -> Result<()> {
    let project = Project::open_read_only(db)?;
    project.require_current("status")?;
    let names = project.campaigns_in_scope(a.campaign.as_deref())?;
    let model = project.cost_model()?;
    if names.is_empty() {
        println!("no campaigns in {}", project.path());
    }
    for name in names {
        print!("{}", render(&project.status(&name)?, &model));
        let subs = project.submissions(&name).unwrap_or_default();
        match queue_lines(&subs, &Slurm) {
            Some(lines) => lines.iter().for_each(|l| println!("{l}")),
            None if !subs.is_empty() => {
                println!(
                    "  {} Slurm submissions; squeue is not reachable from here",
                    subs.len()
                )
            }
            None => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(state: PointState, cpu: f64, work: f64, work_left: f64) -> PointStatus {
        PointStatus {
            film: "thick".into(),
            phi: 0.0195,
            n: 400,
            state,
            jobs: 1,
            events: 0,
            cpu_seconds: cpu,
            work,
            work_left,
        }
    }

    /// A finished job sets the cost per unit of work; a job half way counts half its work;
    /// without a finished job the default model gives an estimate too.
    #[test]
    fn the_estimate_counts_only_the_work_left() {
        use sweep::campaign::cost::Done;
        let done = point(PointState::Done, 100.0, 1000.0, 0.0);
        let model = CostModel::fit(&[Done {
            film: done.film.clone(),
            phi: done.phi,
            n: done.n,
            jobs: 1,
            cpu_seconds: 100.0,
            work: 1000.0,
        }]);
        assert_eq!(remaining_cpu(std::slice::from_ref(&done), &model), 0.0);
        let half = point(PointState::Pending, 60.0, 1000.0, 500.0);
        let fresh = point(PointState::Running, 0.0, 2000.0, 2000.0);
        let left = remaining_cpu(&[done.clone(), half.clone(), fresh], &model);
        assert!((left - 250.0).abs() < 1e-9, "{left}");
        let default = remaining_cpu(&[half], &CostModel::default());
        assert!(
            (default
                - CostModel::default()
                    .per_particle_t0("thick", 0.0195, 400.0)
                    .0
                    * 500.0)
                .abs()
                < 1e-9
        );
        let text = render(
            &sweep::project::CampaignStatus {
                name: "c".into(),
                points: vec![point(PointState::Pending, 0.0, 1e5, 1e5)],
                threads: 1,
            },
            &CostModel::default(),
        );
        // 3.8e-5 / 0.0195 x (400 / 2000)^0.2 x 1e5 = 141 s.
        assert!(text.contains("about 2.4 min left"), "{text}");
        assert!(text.contains("the default cost model"), "{text}");
        assert!(!text.contains("threads per job"), "{text}");
        // Two jobs running on two threads each: the wall time left is the CPU left over the
        // speedup at two threads (0.78 by default), shared by the two.
        let text = render(
            &sweep::project::CampaignStatus {
                name: "c".into(),
                points: vec![
                    point(PointState::Pending, 0.0, 1e5, 1e5),
                    point(PointState::Running, 0.0, 1e5, 0.0),
                    point(PointState::Running, 0.0, 1e5, 0.0),
                ],
                threads: 2,
            },
            &CostModel::default(),
        );
        // 141 s / 0.78 / 2 = 90.6 s.
        assert!(
            text.contains("ETA about 1.5 min at 2 running jobs"),
            "{text}"
        );
        assert!(text.contains("2 threads per job at 0.78 times"), "{text}");
    }
}

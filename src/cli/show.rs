//! What more than one command prints: the plan line, merged shards, the report's summary,
//! aligned tables. (Each command's own output stays in its file.)

use anyhow::Result;
use std::path::{Path, PathBuf};
use sweep::Project;
use sweep::project::{MergeCounts, Planned};

/// What `sweep plan` and `sweep run FILE` print after planning: the line of counts, then a line
/// for each kind of change to stored jobs, and a warning for what cannot be had.
pub(super) fn planned_line(campaign: &str, file: &Path, planned: &Planned) -> String {
    let counts = &planned.counts;
    let shared = if counts.shared > 0 {
        format!(
            " ({} of them already stored by another campaign)",
            counts.shared
        )
    } else {
        String::new()
    };
    let mut out = format!(
        "campaign {campaign}: {} jobs in {}: {} new{shared}, {} already planned",
        counts.total,
        file.display(),
        counts.new,
        counts.total - counts.new
    );
    if planned.extended > 0 {
        out += &format!(
            "\n  {} finished jobs to be extended from their end states (only the later part is simulated)",
            planned.extended
        );
    }
    if planned.retargeted > 0 {
        out += &format!(
            "\n  {} unfinished jobs now run to this file's end",
            planned.retargeted
        );
    }
    if planned.refitted > 0 {
        out += &format!(
            "\n  {} finished jobs fitted with this file's windows and end (nothing simulated)",
            planned.refitted
        );
    }
    if planned.rerun > 0 {
        out += &format!(
            "\n  {} jobs to be run again from t = 0 (as asked)",
            planned.rerun
        );
    }
    if planned.running > 0 {
        out += &format!(
            "\n  {} jobs are running to an earlier end: plan the file again when they are done to extend them",
            planned.running
        );
    }
    if !planned.not_extendable.is_empty() {
        out += &format!(
            "\nwarning: {} finished jobs cannot be extended: their end states were dropped \
             (`sweep gc --end-states`); plan with --rerun-from-start to run them again from t = 0 \
             (first: {})",
            planned.not_extendable.len(),
            planned.not_extendable[0]
        );
    }
    if !planned.frames_missed.is_empty() {
        let (job, t) = &planned.frames_missed[0];
        out += &format!(
            "\nwarning: {} frames are asked for at times that jobs have already run past (first: \
             job {job} at {t} t0): they cannot be had without running those jobs again; plan \
             with --rerun-for-snapshots to do so",
            planned.frames_missed.len()
        );
    }
    out
}

/// One line per merged shard: what it brought in.
pub(super) fn merged_lines(merged: &[(PathBuf, MergeCounts)]) -> String {
    merged
        .iter()
        .map(|(s, c)| {
            format!(
                "{}: {} jobs done, {} failed, {} samples, {} checkpoints new here\n",
                s.display(),
                c.jobs_done,
                c.jobs_failed,
                c.samples,
                c.checkpoints
            )
        })
        .collect()
}

/// Writes the report of `campaign` from an open store and says where it is.
pub(super) fn report(project: &Project, campaign: &str, out: &Path) -> Result<()> {
    let b = project.report(campaign, out)?;
    eprintln!(
        "report of campaign {campaign} ({} jobs done): {} figures in {} (read {:.2} s, total {:.2} s); open {}",
        b.done,
        b.written.figures,
        out.display(),
        b.read_seconds,
        b.total_seconds,
        b.index.display()
    );
    if !b.written.empty.is_empty() {
        eprintln!("figures without data yet: {}", b.written.empty.join(", "));
    }
    for d in &b.damaged {
        eprintln!(
            "warning: {d}; the report leaves this frame out (`sweep doctor` lists every damaged row)"
        );
    }
    Ok(())
}

/// Columns padded to their widest cell, `indent` spaces in front of each line.
pub(super) fn align(rows: &[Vec<String>], indent: usize) -> String {
    let cols = rows.iter().map(Vec::len).max().unwrap_or(0);
    let width: Vec<usize> = (0..cols)
        .map(|k| {
            rows.iter()
                .filter_map(|r| r.get(k))
                .map(|s| s.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = String::new();
    for r in rows {
        out += &" ".repeat(indent);
        for (k, s) in r.iter().enumerate() {
            if k > 0 {
                out += "  ";
            }
            out += s;
            if k + 1 < r.len() {
                out += &" ".repeat(width[k] - s.chars().count());
            }
        }
        out += "\n";
    }
    out
}

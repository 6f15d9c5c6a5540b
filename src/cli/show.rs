//! What more than one command prints: the plan line, merged shards, the report's summary,
//! aligned tables. (Each command's own output stays in its file.)

use crate::store::{MergeCounts, PlanCounts, Store};
use anyhow::Result;
use std::path::{Path, PathBuf};

/// The line `sweep plan` and `sweep run FILE` print after planning.
pub(super) fn planned_line(campaign: &str, file: &Path, counts: &PlanCounts) -> String {
    let shared = if counts.shared > 0 {
        format!(
            " ({} of them already stored by another campaign)",
            counts.shared
        )
    } else {
        String::new()
    };
    format!(
        "campaign {campaign}: {} jobs in {}: {} new{shared}, {} already planned",
        counts.total,
        file.display(),
        counts.new,
        counts.total - counts.new
    )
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
pub(super) async fn report(store: &Store, campaign: &str, out: &Path) -> Result<()> {
    let b = crate::report::build(store, campaign, out).await?;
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

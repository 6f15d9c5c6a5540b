//! Made-up results in the shape of real ones, for the benchmarks at scale (`cargo bench --bench
//! scale`): every pending job of a campaign becomes done, with samples, distributions, fits and
//! an end state, written by SQL alone in one transaction, so that a store of 10^5 finished jobs
//! is made in seconds without simulating. Checksums are real: `sweep doctor` finds nothing.

use super::checksum::crc;
use super::{Result, Store};

/// What each job gets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shape {
    /// Samples per job, evenly spaced to the campaign's end.
    pub samples: i64,
    /// Entries of each sample's mass and gyration distributions.
    pub bins: usize,
    /// Bytes of each job's end state.
    pub end_state_bytes: usize,
}

impl Default for Shape {
    /// About a job of N = 100 to 1 t0: 30 samples, 20 masses, a 4 kB end state.
    fn default() -> Shape {
        Shape {
            samples: 30,
            bins: 20,
            end_state_bytes: 4096,
        }
    }
}

fn pairs(n: usize, f: impl Fn(usize) -> String) -> String {
    let v: Vec<String> = (1..=n).map(|m| format!("[{m},{}]", f(m))).collect();
    format!("[{}]", v.join(","))
}

impl Store {
    /// Makes every pending job of `campaign` done with made-up results of `shape`; returns the
    /// jobs filled. The values vary from job to job (a hash of the row), the same on every run.
    pub async fn fill_synthetic(&self, campaign: &str, shape: &Shape) -> Result<u64> {
        let mass = pairs(shape.bins, |m| (1000 / m).to_string());
        let gyration = pairs(shape.bins, |m| format!("{:.3}", (m as f64).sqrt()));
        let coordination = "[40,30,20,8,2]".to_string();
        let boxes = pairs(12, |k| (4096 >> k).max(1).to_string());
        let partial = "[[1,2,0.5,10],[2,5,0.9,10],[3,9,1.3,10]]".to_string();
        let d_f = "[[1.0,2.0,0.1],[2.0,2.05,0.08]]".to_string();
        let state = vec![7u8; shape.end_state_bytes];
        let mut tx = self.write_tx().await?;
        sqlx::query("DROP TABLE IF EXISTS temp.fill")
            .execute(&mut *tx)
            .await?;
        sqlx::query(
            "CREATE TEMP TABLE fill AS
             SELECT cj.job_id, cj.config_id, cj.t_end, j.t0_theory,
                    (cj.position * 2654435761) % 1000 / 1000.0 AS u
             FROM campaign_jobs cj JOIN jobs j ON j.job_id = cj.job_id
             WHERE cj.campaign = ?1 AND j.state = 'pending'",
        )
        .bind(campaign)
        .execute(&mut *tx)
        .await?;
        let series =
            "WITH RECURSIVE seq(k) AS (SELECT 0 UNION ALL SELECT k + 1 FROM seq WHERE k + 1 < ?1)";
        sqlx::query(sqlx::AssertSqlSafe(format!(
            "{series}
             INSERT INTO samples (job_id, idx, t, t_over_t0, temperature, t_trans, t_rot, t_int,
                 f_trans, f_rot, f_int, n_clusters, mean_mass, largest_mass, largest_fraction,
                 spanning, box_long, coordination, coordination_largest, events,
                 core_collisions,
                 bond_formations, captures, ruptures, dc_reflections, wall_hits,
                 cell_crossings, list_exits)
             SELECT f.job_id, k, f.t_end * (k + 1) / ?1, f.t_end * (k + 1) / ?1 / f.t0_theory,
                    45.0 / (1 + k + f.u), 45.0 / (1 + k), 1.0 / (1 + k), 0.5 / (1 + k),
                    300, 20, 10, 100 - 2 * k, 1.0 + 0.1 * k, 2 + k, 0.01 * (2 + k),
                    k + 1 = ?1, k + 2 >= ?1, 0.1 * k, 1.5, 1000 * (k + 1), 900 * (k + 1), 50 * k, 10 * k,
                    40 * k, 5 * k, 30 * k, 100 * k, 0
             FROM fill f CROSS JOIN seq"
        )))
        .bind(shape.samples)
        .execute(&mut *tx)
        .await?;
        // Each sample's mass, gyration and coordination; the final state's box counts and
        // partial clusters at the last sample; the job's D_f by sample.
        for (kind, data, last_only) in [
            ("mass", &mass, false),
            ("gyration", &gyration, false),
            ("coordination", &coordination, false),
            ("box_counts", &boxes, true),
            ("partial_clusters", &partial, true),
        ] {
            sqlx::query(sqlx::AssertSqlSafe(format!(
                "{series}
                 INSERT INTO distributions (job_id, idx, kind, data, crc32c)
                 SELECT f.job_id, k, ?2, ?3, ?4 FROM fill f CROSS JOIN seq
                 WHERE NOT ?5 OR k + 1 = ?1"
            )))
            .bind(shape.samples)
            .bind(kind)
            .bind(data)
            .bind(crc(data.as_bytes()))
            .bind(last_only)
            .execute(&mut *tx)
            .await?;
        }
        sqlx::query(
            "INSERT INTO distributions (job_id, idx, kind, data, crc32c)
             SELECT job_id, -1, 'd_f_by_sample', ?1, ?2 FROM fill",
        )
        .bind(&d_f)
        .bind(crc(d_f.as_bytes()))
        .execute(&mut *tx)
        .await?;
        for (name, value, stderr) in [
            (
                "t0",
                "f.t0_theory * (0.98 + 0.04 * f.u)",
                "0.01 * f.t0_theory",
            ),
            ("gamma", "0.5 + 0.1 * f.u", "0.02"),
            ("d_f", "1.9 + 0.2 * f.u", "0.05"),
            ("d_f_box", "1.95 + 0.1 * f.u", "0.04"),
            ("d_f_box_above", "2.9 + 0.2 * f.u", "0.1"),
            ("xi", "1.8 + 0.4 * f.u", "0.1"),
            ("t_star", "f.t0_theory * (0.8 + 0.4 * f.u)", "NULL"),
            ("t_c", "4 + 2 * f.u", "NULL"),
            ("t_c_long", "3 + 2 * f.u", "NULL"),
            ("l_co", "20 + 10 * f.u", "NULL"),
            ("coordination_asymptotic", "2 + f.u", "NULL"),
        ] {
            sqlx::query(sqlx::AssertSqlSafe(format!(
                "INSERT INTO fits (job_id, config_id, name, value, stderr, window_lo, window_hi,
                     points, rms)
                 SELECT f.job_id, f.config_id, ?1, {value}, {stderr}, 0.0, f.t_end, ?2, 0.01
                 FROM fill f"
            )))
            .bind(name)
            .bind(shape.samples)
            .execute(&mut *tx)
            .await?;
        }
        sqlx::query(
            "INSERT INTO end_states (job_id, next_sample, t, state, crc32c, saved_at)
             SELECT job_id, ?1, t_end, ?2, ?3, strftime('%Y-%m-%dT%H:%M:%fZ', 'now') FROM fill",
        )
        .bind(shape.samples)
        .bind(&state)
        .bind(crc(&state))
        .execute(&mut *tx)
        .await?;
        let filled = sqlx::query(
            "UPDATE jobs SET state = 'done', attempts = 1, events = 1000 * ?1,
                 cpu_seconds = 0.25, wall_seconds = 0.25, host = 'synthetic',
                 started_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'),
                 finished_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now')
             WHERE job_id IN (SELECT job_id FROM fill)",
        )
        .bind(shape.samples)
        .execute(&mut *tx)
        .await?
        .rows_affected();
        sqlx::query("DROP TABLE temp.fill")
            .execute(&mut *tx)
            .await?;
        tx.commit().await?;
        Ok(filled)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::tests::{on_a_new_store, plan_jobs, row};

    /// Filled jobs are done and complete, every checksum holds, and the campaign's views see
    /// their samples and fits; a job not pending is left alone.
    #[test]
    fn synthetic_jobs_are_done_complete_and_checksummed() {
        on_a_new_store(|s, _| async move {
            plan_jobs(&s, &[row("a", 100), row("b", 100), row("c", 200)]).await;
            sqlx::query("UPDATE jobs SET state = 'failed' WHERE job_id = 'c'")
                .execute(s.pool())
                .await
                .unwrap();
            let shape = Shape::default();
            assert_eq!(s.fill_synthetic("k", &shape).await.unwrap(), 2);
            let (problems, seen) = s.examine().await.unwrap();
            assert!(problems.is_empty(), "{problems:?}");
            assert_eq!(seen.jobs, 3);
            let samples = s.campaign_samples("k", 1e-9).await.unwrap();
            assert_eq!(samples.len(), 2 * shape.samples as usize);
            // The last sample is at the campaign's end (t_end = 2 t0 = 1000).
            let (_, last) = samples.last().unwrap();
            assert_eq!((last.idx, last.t, last.spanning), (29, 1000.0, true));
            let e = s.exponents("k").await.unwrap();
            assert_eq!(e.len(), 2);
            assert!(e.iter().all(|x| x.t0.is_some() && x.xi.is_some()));
            assert_ne!(e[0].gamma, e[1].gamma);
            let state: String = sqlx::query_scalar("SELECT state FROM jobs WHERE job_id = 'c'")
                .fetch_one(s.pool())
                .await
                .unwrap();
            assert_eq!(state, "failed");
            // Filling again finds nothing pending.
            assert_eq!(s.fill_synthetic("k", &shape).await.unwrap(), 0);
        });
    }
}

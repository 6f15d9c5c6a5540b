//! The single writer's side: a batch of [`Write`]s applied in one transaction, and the damage
//! records.

use super::{Blob, Damage, Distribution, FitRow, Result, Store, Write, checksum};
use sqlx::{Sqlite, Transaction};

impl Store {
    /// Applies a batch of writes in one transaction, in order. Consecutive samples go in as
    /// multi-row statements (a statement's round trip costs more than its rows).
    pub async fn apply(&self, batch: &[Write]) -> Result<()> {
        let mut tx = self.write_tx().await?;
        let mut k = 0;
        while k < batch.len() {
            let run = batch[k..]
                .iter()
                .take_while(|w| matches!(w, Write::Sample { .. }))
                .count();
            if run > 0 {
                insert_samples(&mut tx, &batch[k..k + run]).await?;
                k += run;
            } else {
                apply_one(&mut tx, &batch[k]).await?;
                k += 1;
            }
        }
        tx.commit().await?;
        Ok(())
    }
}

/// Rows per multi-row INSERT: 32 samples of 27 values, 64 distributions of 5 (far below
/// SQLite's limit of 32766 values per statement).
const SAMPLES_PER_STATEMENT: usize = 32;
const DISTRIBUTIONS_PER_STATEMENT: usize = 64;

/// `INSERT INTO table (columns) VALUES (?, ...), ... tail` for `rows` rows of `width` values.
fn insert_sql(head: &str, width: usize, rows: usize, tail: &str) -> String {
    let one = format!("({})", vec!["?"; width].join(", "));
    format!("{head} VALUES {} {tail}", vec![one; rows].join(", "))
}

/// The samples of `writes` (each a [`Write::Sample`]) and then their distributions. A resumed
/// job repeats the samples after its checkpoint: identical, so kept once.
async fn insert_samples(tx: &mut Transaction<'static, Sqlite>, writes: &[Write]) -> Result<()> {
    let mut dists: Vec<(&str, &Distribution)> = vec![];
    let rows: Vec<(&str, &super::SampleRow)> = writes
        .iter()
        .map(|w| match w {
            Write::Sample {
                job_id,
                row,
                distributions,
            } => {
                dists.extend(distributions.iter().map(|d| (job_id.as_str(), d)));
                (job_id.as_str(), row)
            }
            _ => unreachable!("insert_samples takes samples only"),
        })
        .collect();
    for chunk in rows.chunks(SAMPLES_PER_STATEMENT) {
        let sql = insert_sql(
            "INSERT INTO samples (job_id, idx, t, t_over_t0, temperature, t_trans, t_rot, t_int,
               f_trans, f_rot, f_int, n_clusters, mean_mass, largest_mass, largest_fraction, spanning,
               box_long, coordination, coordination_largest, events, core_collisions, bond_formations, captures,
               ruptures, dc_reflections, wall_hits, cell_crossings, list_exits)",
            28,
            chunk.len(),
            "ON CONFLICT (job_id, idx) DO NOTHING",
        );
        let mut q = sqlx::query(sqlx::AssertSqlSafe(sql));
        for &(job_id, s) in chunk {
            q = q
                .bind(job_id)
                .bind(s.idx)
                .bind(s.t)
                .bind(s.t_over_t0)
                .bind(s.temperature)
                .bind(s.t_trans)
                .bind(s.t_rot)
                .bind(s.t_int)
                .bind(s.f_trans)
                .bind(s.f_rot)
                .bind(s.f_int)
                .bind(s.n_clusters)
                .bind(s.mean_mass)
                .bind(s.largest_mass)
                .bind(s.largest_fraction)
                .bind(s.spanning)
                .bind(s.box_long)
                .bind(s.coordination)
                .bind(s.coordination_largest);
            for c in s.counters {
                q = q.bind(c);
            }
        }
        q.execute(&mut **tx).await?;
    }
    insert_distributions(tx, &dists).await
}

/// Distributions (job, (sample index, kind, JSON)) with their checksums; one already stored is
/// kept.
async fn insert_distributions(
    tx: &mut Transaction<'static, Sqlite>,
    d: &[(&str, &Distribution)],
) -> Result<()> {
    for chunk in d.chunks(DISTRIBUTIONS_PER_STATEMENT) {
        let sql = insert_sql(
            "INSERT INTO distributions (job_id, idx, kind, data, crc32c)",
            5,
            chunk.len(),
            "ON CONFLICT DO NOTHING",
        );
        let mut q = sqlx::query(sqlx::AssertSqlSafe(sql));
        for &(job_id, (idx, kind, data)) in chunk {
            q = q
                .bind(job_id)
                .bind(idx)
                .bind(*kind)
                .bind(data)
                .bind(checksum::crc(data.as_bytes()));
        }
        q.execute(&mut **tx).await?;
    }
    Ok(())
}

/// Records a finding in `damage`; a damaged checkpoint is deleted (never continued).
pub(crate) async fn record_damage(
    tx: &mut Transaction<'static, Sqlite>,
    damage: &Damage,
    found_by: &str,
    action: &str,
) -> Result<()> {
    sqlx::query(
        "INSERT INTO damage (job_id, found_at, found_by, what, idx, kind, detail, action)
         VALUES (?1, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?2, ?3, ?4, ?5, ?6, ?7)",
    )
    .bind(&damage.job_id)
    .bind(found_by)
    .bind(damage.what.as_str())
    .bind(damage.idx)
    .bind(&damage.kind)
    .bind(&damage.detail)
    .bind(action)
    .execute(&mut **tx)
    .await?;
    if damage.what == Blob::Checkpoint {
        sqlx::query("DELETE FROM checkpoints WHERE job_id = ?1")
            .bind(&damage.job_id)
            .execute(&mut **tx)
            .await?;
    }
    Ok(())
}

async fn apply_one(tx: &mut Transaction<'static, Sqlite>, w: &Write) -> Result<()> {
    match w {
        Write::Sample { .. } => insert_samples(tx, std::slice::from_ref(w)).await?,
        Write::Checkpoint {
            job_id,
            next_sample,
            state,
        } => {
            sqlx::query(
                "INSERT INTO checkpoints (job_id, next_sample, state, saved_at, crc32c)
                 VALUES (?1, ?2, ?3, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?4)
                 ON CONFLICT (job_id) DO UPDATE SET next_sample = excluded.next_sample,
                   state = excluded.state, saved_at = excluded.saved_at, crc32c = excluded.crc32c",
            )
            .bind(job_id)
            .bind(next_sample)
            .bind(state.as_slice())
            .bind(checksum::crc(state))
            .execute(&mut **tx)
            .await?;
        }
        Write::Frame {
            job_id,
            idx,
            t,
            particles,
            frame,
        } => {
            sqlx::query(
                "INSERT INTO snapshots (job_id, idx, t, n, frame, crc32c) VALUES (?1, ?2, ?3, ?4, ?5, ?6)
                 ON CONFLICT (job_id, idx) DO NOTHING",
            )
            .bind(job_id)
            .bind(idx)
            .bind(t)
            .bind(particles)
            .bind(frame.as_slice())
            .bind(checksum::crc(frame))
            .execute(&mut **tx)
            .await?;
        }
        Write::Done {
            job_id,
            worker,
            config_id,
            end_state,
            fits,
            distributions,
            usage,
        } => {
            let n = sqlx::query(
                "UPDATE jobs SET state = 'done', claimed_by = NULL, error = NULL,
                   finished_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now'),
                   events = ?3, cpu_seconds = cpu_seconds + ?4, wall_seconds = wall_seconds + ?5,
                   threads = MAX(COALESCE(threads, 1), ?6)
                 WHERE job_id = ?1 AND claimed_by = ?2 AND state = 'running'",
            )
            .bind(job_id)
            .bind(worker)
            .bind(usage.events)
            .bind(usage.cpu_seconds)
            .bind(usage.wall_seconds)
            .bind(usage.threads)
            .execute(&mut **tx)
            .await?
            .rows_affected();
            if n == 0 {
                // Our claim was taken over (we were thought dead): the other run stores it.
                tracing::warn!(
                    %job_id,
                    "claim lost before the job finished; its results are left to the new claimer"
                );
                return Ok(());
            }
            upsert_fits(tx, job_id, config_id, fits).await?;
            let dists: Vec<(&str, &Distribution)> =
                distributions.iter().map(|d| (job_id.as_str(), d)).collect();
            insert_distributions(tx, &dists).await?;
            sqlx::query("DELETE FROM checkpoints WHERE job_id = ?1")
                .bind(job_id)
                .execute(&mut **tx)
                .await?;
            sqlx::query(
                "INSERT INTO end_states (job_id, next_sample, t, state, crc32c, saved_at)
                 VALUES (?1, ?2, ?3, ?4, ?5, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
                 ON CONFLICT (job_id) DO UPDATE SET next_sample = excluded.next_sample,
                   t = excluded.t, state = excluded.state, crc32c = excluded.crc32c,
                   saved_at = excluded.saved_at",
            )
            .bind(job_id)
            .bind(end_state.next_sample)
            .bind(end_state.t)
            .bind(end_state.state.as_slice())
            .bind(checksum::crc(&end_state.state))
            .execute(&mut **tx)
            .await?;
        }
        Write::Failed {
            job_id,
            worker,
            error,
            usage,
        } => {
            sqlx::query(
                "UPDATE jobs SET state = 'failed', claimed_by = NULL, error = ?3,
                   cpu_seconds = cpu_seconds + ?4, wall_seconds = wall_seconds + ?5,
                   threads = MAX(COALESCE(threads, 1), ?6)
                 WHERE job_id = ?1 AND claimed_by = ?2",
            )
            .bind(job_id)
            .bind(worker)
            .bind(error)
            .bind(usage.cpu_seconds)
            .bind(usage.wall_seconds)
            .bind(usage.threads)
            .execute(&mut **tx)
            .await?;
        }
        Write::Damage {
            damage,
            found_by,
            action,
        } => record_damage(tx, damage, found_by, action).await?,
        Write::Released {
            job_id,
            worker,
            usage,
        } => {
            sqlx::query(
                "UPDATE jobs SET state = 'pending', claimed_by = NULL, events = ?3,
                   cpu_seconds = cpu_seconds + ?4, wall_seconds = wall_seconds + ?5,
                   threads = MAX(COALESCE(threads, 1), ?6)
                 WHERE job_id = ?1 AND claimed_by = ?2 AND state = 'running'",
            )
            .bind(job_id)
            .bind(worker)
            .bind(usage.events)
            .bind(usage.cpu_seconds)
            .bind(usage.wall_seconds)
            .bind(usage.threads)
            .execute(&mut **tx)
            .await?;
        }
    }
    Ok(())
}

/// Writes a job's fits under a run config, replacing any stored under the same names.
pub(crate) async fn upsert_fits(
    tx: &mut Transaction<'static, Sqlite>,
    job_id: &str,
    config_id: &str,
    fits: &[FitRow],
) -> Result<()> {
    for f in fits {
        sqlx::query(
            "INSERT INTO fits (job_id, config_id, name, value, stderr, window_lo, window_hi, points, \
               rms, reason)
             VALUES (?1, ?10, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)
             ON CONFLICT (job_id, config_id, name) DO UPDATE SET value = excluded.value,
               stderr = excluded.stderr, window_lo = excluded.window_lo,
               window_hi = excluded.window_hi, points = excluded.points, rms = excluded.rms,
               reason = excluded.reason",
        )
        .bind(job_id)
        .bind(f.name)
        .bind(f.value)
        .bind(f.stderr)
        .bind(f.window.map(|w| w.0))
        .bind(f.window.map(|w| w.1))
        .bind(f.points)
        .bind(f.rms)
        .bind(&f.reason)
        .bind(config_id)
        .execute(&mut **tx)
        .await?;
    }
    Ok(())
}

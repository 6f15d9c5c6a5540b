//! A campaign's tables in tidy form, streamed row by row in a fixed column order, for
//! `sweep export`. Nothing is held but the row at hand: the callers write each row out as it
//! comes, so memory does not grow with the campaign.

use super::checksum::{self, Blob};
use super::{Cell, Result, Store, StoreError};
use futures_util::TryStreamExt;
use sqlx::Row;

/// A column's storage class, as the export writes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Text,
    Integer,
    Real,
}

/// A column of an exported table: its name (the store's own) and its class; `nullable` where
/// the store can hold no value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Column {
    pub name: &'static str,
    pub kind: Kind,
    pub nullable: bool,
}

const fn text(name: &'static str) -> Column {
    Column {
        name,
        kind: Kind::Text,
        nullable: false,
    }
}
const fn int(name: &'static str) -> Column {
    Column {
        name,
        kind: Kind::Integer,
        nullable: false,
    }
}
const fn real(name: &'static str) -> Column {
    Column {
        name,
        kind: Kind::Real,
        nullable: false,
    }
}
const fn opt(c: Column) -> Column {
    Column {
        nullable: true,
        ..c
    }
}

/// The tables a campaign exports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Table {
    /// One row per job of the campaign, in grid order: its parameters, the campaign's run of
    /// it, its state and cost, and each of the campaign's fits with its standard error.
    Jobs,
    /// One row per parameter point: the means over seeds and their standard errors (the
    /// `exponents_mean` view).
    Points,
    /// One row per job and sample the campaign sees (done jobs), by job and sample.
    Samples,
    /// The distributions the campaign sees, one row per entry (see [`DIST_COLUMNS`]).
    Distributions,
}

/// The fits of the `fits` table, each exported as `name` and `name_err`.
pub const FITS: [&str; 10] = [
    "t0",
    "gamma",
    "d_f",
    "d_f_box",
    "d_f_box_above",
    "xi",
    "t_star",
    "t_c",
    "l_co",
    "coordination_asymptotic",
];

const JOB_COLUMNS: &[Column] = &[
    text("campaign"),
    text("job_id"),
    text("film"),
    real("phi"),
    int("n"),
    real("d_c"),
    int("seed"),
    real("temperature0"),
    text("boundary"),
    real("restitution"),
    real("t_end_t0"),
    opt(real("t_end")),
    opt(real("stop_temperature")),
    text("config_id"),
    text("config"),
    text("state"),
    int("attempts"),
    int("events"),
    real("cpu_seconds"),
    real("wall_seconds"),
    opt(text("started_at")),
    opt(text("finished_at")),
    opt(text("host")),
    opt(text("error")),
    real("t0_theory"),
    opt(real("t0")),
    opt(real("t0_err")),
    opt(real("gamma")),
    opt(real("gamma_err")),
    opt(real("d_f")),
    opt(real("d_f_err")),
    opt(real("d_f_box")),
    opt(real("d_f_box_err")),
    opt(real("d_f_box_above")),
    opt(real("d_f_box_above_err")),
    opt(real("xi")),
    opt(real("xi_err")),
    opt(real("t_star")),
    opt(real("t_star_err")),
    opt(real("t_c")),
    opt(real("t_c_err")),
    opt(real("l_co")),
    opt(real("l_co_err")),
    opt(real("coordination_asymptotic")),
    opt(real("coordination_asymptotic_err")),
];

const POINT_COLUMNS: &[Column] = &[
    text("campaign"),
    text("film"),
    real("phi"),
    int("n"),
    real("d_c"),
    real("temperature0"),
    text("boundary"),
    real("restitution"),
    real("t_end_t0"),
    int("seeds"),
    real("t0_theory"),
    opt(real("t0_ratio")),
    opt(real("t0_ratio_se")),
    opt(real("gamma")),
    opt(real("gamma_se")),
    opt(real("d_f")),
    opt(real("d_f_se")),
    opt(real("d_f_box")),
    opt(real("d_f_box_se")),
    opt(real("xi")),
    opt(real("xi_se")),
    opt(real("t_star")),
    opt(real("t_star_se")),
    opt(real("t_c")),
    opt(real("t_c_se")),
    opt(real("coordination_asymptotic")),
];

const SAMPLE_COLUMNS: &[Column] = &[
    text("job_id"),
    int("idx"),
    real("t"),
    real("t_over_t0"),
    real("temperature"),
    real("t_trans"),
    real("t_rot"),
    real("t_int"),
    int("f_trans"),
    int("f_rot"),
    int("f_int"),
    int("n_clusters"),
    real("mean_mass"),
    int("largest_mass"),
    real("largest_fraction"),
    int("spanning"),
    real("coordination"),
    real("coordination_largest"),
    int("events"),
    int("core_collisions"),
    int("bond_formations"),
    int("captures"),
    int("ruptures"),
    int("dc_reflections"),
    int("wall_hits"),
    int("cell_crossings"),
    int("list_exits"),
];

/// The distributions' columns: the job, the sample (`idx` -1 and no `t` for a job's own
/// distributions), the kind, and the entry's numbers `x`, `y`, `z`, `w` as the kind defines
/// them (README, "sweep export").
pub const DIST_COLUMNS: &[Column] = &[
    text("job_id"),
    int("idx"),
    opt(real("t")),
    text("kind"),
    real("x"),
    opt(real("y")),
    opt(real("z")),
    opt(real("w")),
];

/// What the store hands out for the distributions: one stored row (JSON `data`) per job,
/// sample and kind, which the caller spreads into [`DIST_COLUMNS`].
const DIST_STORED: &[Column] = &[
    text("job_id"),
    int("idx"),
    opt(real("t")),
    text("kind"),
    text("data"),
];

impl Table {
    pub const ALL: [Table; 4] = [
        Table::Jobs,
        Table::Points,
        Table::Samples,
        Table::Distributions,
    ];

    /// The table's name, which is also its file's stem.
    pub fn name(self) -> &'static str {
        match self {
            Table::Jobs => "jobs",
            Table::Points => "points",
            Table::Samples => "samples",
            Table::Distributions => "distributions",
        }
    }

    pub fn parse(name: &str) -> Option<Table> {
        Table::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The exported columns, in order.
    pub fn columns(self) -> &'static [Column] {
        match self {
            Table::Jobs => JOB_COLUMNS,
            Table::Points => POINT_COLUMNS,
            Table::Samples => SAMPLE_COLUMNS,
            Table::Distributions => DIST_COLUMNS,
        }
    }

    /// The columns of the rows [`Store::export_rows`] hands out.
    pub fn stored_columns(self) -> &'static [Column] {
        match self {
            Table::Distributions => DIST_STORED,
            t => t.columns(),
        }
    }
}

/// The jobs: the `exponents` view's pivot of the fits, with every fit's error, on the
/// campaign's jobs whether fitted or not.
static JOBS_SQL: std::sync::LazyLock<String> = std::sync::LazyLock::new(|| {
    let mut fits = String::new();
    for f in FITS {
        fits += &format!(
            ", MAX(CASE WHEN f.name = '{f}' THEN f.value END) AS {f}, \
             MAX(CASE WHEN f.name = '{f}' THEN f.stderr END) AS {f}_err"
        );
    }
    format!(
        concat!(
            "SELECT cj.campaign, j.job_id, j.film, j.phi, j.n, j.d_c, j.seed, j.temperature0,
                    j.boundary, j.restitution, cj.t_end_t0, cj.t_end, cj.stop_temperature,
                    cj.config_id, rc.config,
                    CASE WHEN j.state <> 'done' AND ",
            fitted_for_campaign!(),
            " THEN 'done' ELSE j.state END AS state,
                    j.attempts, j.events, j.cpu_seconds, j.wall_seconds, j.started_at,
                    j.finished_at, j.host, j.error, j.t0_theory{fits}
             FROM campaign_jobs cj
             JOIN jobs j ON j.job_id = cj.job_id
             JOIN run_configs rc ON rc.config_id = cj.config_id
             LEFT JOIN fits f ON f.job_id = cj.job_id AND f.config_id = cj.config_id
             WHERE cj.campaign = ?1
             GROUP BY cj.job_id
             ORDER BY cj.position"
        ),
        fits = fits
    )
});

const POINTS_SQL: &str = "SELECT campaign, film, phi, n, d_c, temperature0, boundary, restitution,
        t_end_t0, seeds, t0_theory, t0_ratio, t0_ratio_se, gamma, gamma_se, d_f, d_f_se,
        d_f_box, d_f_box_se, xi, xi_se, t_star, t_star_se, t_c, t_c_se, coordination_asymptotic
    FROM exponents_mean WHERE campaign = ?1
    ORDER BY film, phi, n, d_c, temperature0, boundary, restitution, t_end_t0";

const SAMPLES_SQL: &str = concat!(
    campaign_view!("?3"),
    "SELECT s.job_id, s.pos AS idx, s.t, s.t_over_t0, s.temperature, s.t_trans, s.t_rot,
            s.t_int, s.f_trans, s.f_rot, s.f_int, s.n_clusters, s.mean_mass, s.largest_mass,
            s.largest_fraction, s.spanning, s.coordination, s.coordination_largest, s.events,
            s.core_collisions, s.bond_formations, s.captures, s.ruptures, s.dc_reflections,
            s.wall_hits, s.cell_crossings, s.list_exits
     FROM v s ORDER BY s.job_id, s.pos"
);

/// The job's own distributions (idx -1), those of the samples the campaign sees, and the final
/// state's kinds (box counts, partial clusters) at the campaign's last sample only.
const DISTRIBUTIONS_SQL: &str = concat!(
    campaign_view!("?3"),
    "SELECT job_id, idx, t, kind, data, crc32c, stored_idx FROM (
       SELECT d.job_id, -1 AS idx, NULL AS t, d.kind, d.data, d.crc32c, d.idx AS stored_idx
       FROM cjobs c JOIN distributions d ON d.job_id = c.job_id AND d.idx = -1
       UNION ALL
       SELECT d.job_id, s.pos, s.t, d.kind, d.data, d.crc32c, d.idx
       FROM v s JOIN distributions d ON d.job_id = s.job_id AND d.idx = s.idx
       WHERE d.kind NOT IN ('box_counts', 'partial_clusters') OR s.pos = s.last)
     ORDER BY job_id, idx, kind"
);

fn cell(row: &sqlx::sqlite::SqliteRow, i: usize, c: &Column) -> Result<Cell> {
    Ok(match c.kind {
        Kind::Text => row
            .try_get::<Option<String>, _>(i)?
            .map_or(Cell::Null, Cell::Text),
        Kind::Integer => row
            .try_get::<Option<i64>, _>(i)?
            .map_or(Cell::Null, Cell::Integer),
        Kind::Real => row
            .try_get::<Option<f64>, _>(i)?
            .map_or(Cell::Null, Cell::Real),
    })
}

impl Store {
    /// Streams `table` of `campaign` to `each`, one row at a time in the columns of
    /// [`Table::stored_columns`] (the cells may be taken), and returns the rows streamed.
    /// Distributions are checked against their checksums on the way. `same_time` is the
    /// analysis' tolerance within which a sample is the campaign's end.
    pub async fn export_rows<E: From<StoreError>>(
        &self,
        table: Table,
        campaign: &str,
        same_time: f64,
        mut each: impl FnMut(&mut [Cell]) -> std::result::Result<(), E>,
    ) -> std::result::Result<u64, E> {
        self.require_campaign(campaign).await?;
        let query = match table {
            Table::Jobs => sqlx::query(JOBS_SQL.as_str()).bind(campaign),
            Table::Points => sqlx::query(POINTS_SQL).bind(campaign),
            // The campaign's view of its done jobs (`?2`: jobs not done do not count).
            Table::Samples => sqlx::query(SAMPLES_SQL)
                .bind(campaign)
                .bind(false)
                .bind(same_time),
            Table::Distributions => sqlx::query(DISTRIBUTIONS_SQL)
                .bind(campaign)
                .bind(false)
                .bind(same_time),
        };
        let columns = table.stored_columns();
        let mut rows = query.fetch(self.pool());
        let mut cells = Vec::with_capacity(columns.len());
        let mut count = 0u64;
        while let Some(row) = rows.try_next().await.map_err(StoreError::from)? {
            cells.clear();
            for (i, c) in columns.iter().enumerate() {
                cells.push(cell(&row, i, c)?);
            }
            if table == Table::Distributions {
                verify_distribution(&row, &cells)?;
            }
            each(&mut cells)?;
            count += 1;
        }
        Ok(count)
    }
}

fn verify_distribution(row: &sqlx::sqlite::SqliteRow, cells: &[Cell]) -> Result<()> {
    let (Cell::Text(job), Cell::Text(kind), Cell::Text(data)) = (&cells[0], &cells[3], &cells[4])
    else {
        unreachable!("the distributions' job, kind and data are NOT NULL text");
    };
    let stored_idx: i64 = row.try_get("stored_idx")?;
    checksum::verify(
        data.as_bytes(),
        row.try_get("crc32c")?,
        job,
        Blob::Distribution,
        Some(stored_idx),
        Some(kind),
    )
    .map_err(StoreError::Damaged)
}

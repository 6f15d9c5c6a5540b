//! A campaign's tables in tidy form, streamed row by row in a fixed column order, for
//! `sweep export`. Nothing is held but the row at hand: the callers write each row out as it
//! comes, so memory does not grow with the campaign.

use super::checksum::{self, Blob};
use super::raw::{Bind, Row};
use super::{Result, Store, StoreError};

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
pub const FITS: [&str; 11] = [
    "t0",
    "gamma",
    "d_f",
    "d_f_box",
    "d_f_box_above",
    "xi",
    "t_star",
    "t_c",
    "t_c_long",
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
    int("threads"),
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
    opt(real("t_c_long")),
    opt(real("t_c_long_err")),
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
    opt(real("t_c_long")),
    opt(real("t_c_long_se")),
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
    opt(int("box_long")),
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
                    j.attempts, j.events, j.cpu_seconds, j.wall_seconds,
                    COALESCE(j.threads, 1) AS threads, j.started_at,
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
        d_f_box, d_f_box_se, xi, xi_se, t_star, t_star_se, t_c, t_c_se, t_c_long,
        t_c_long_se, coordination_asymptotic
    FROM exponents_mean WHERE campaign = ?1
    ORDER BY film, phi, n, d_c, temperature0, boundary, restitution, t_end_t0";

/// The samples the campaign sees (done jobs): job_id, stored idx, t, place and last place, by
/// job and place. The rows are narrow: the sort of the view's window is all the sorting the
/// export asks of SQLite.
const PLACES_SQL: &str = concat!(
    campaign_view!("?3"),
    "SELECT job_id, idx, t, pos, last FROM place ORDER BY job_id, pos"
);

/// Every sample of the campaign's done jobs, in the key's order (no sort).
const SAMPLE_ROWS_SQL: &str = concat!(
    campaign_view!("?3"),
    "SELECT s.job_id, s.idx, s.t, s.t_over_t0, s.temperature, s.t_trans, s.t_rot,
            s.t_int, s.f_trans, s.f_rot, s.f_int, s.n_clusters, s.mean_mass, s.largest_mass,
            s.largest_fraction, s.spanning, s.box_long, s.coordination, s.coordination_largest,
            s.events, s.core_collisions, s.bond_formations, s.captures, s.ruptures, s.dc_reflections,
            s.wall_hits, s.cell_crossings, s.list_exits
     FROM cjobs c JOIN samples s ON s.job_id = c.job_id ORDER BY c.job_id, s.idx"
);

/// Every distribution of the campaign's done jobs, in the key's order (no sort).
const DIST_ROWS_SQL: &str = concat!(
    campaign_view!("?3"),
    "SELECT d.job_id, d.idx, d.kind, d.data, d.crc32c
     FROM cjobs c JOIN distributions d ON d.job_id = c.job_id ORDER BY c.job_id, d.idx, d.kind"
);

/// The kinds of the final state, exported at the campaign's last sample only.
const FINAL_KINDS: [&str; 2] = ["box_counts", "partial_clusters"];

/// One value of an exported row, lent by the store for the time of the call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value<'a> {
    Null,
    Integer(i64),
    Real(f64),
    Text(&'a str),
}

/// The most columns a table has (the jobs' 45), for the row buffer on the stack.
const MAX_COLUMNS: usize = 48;

impl Store {
    /// Streams `table` of `campaign` to `each`, one row at a time in the columns of
    /// [`Table::stored_columns`], and returns the rows streamed. The values are lent for the
    /// call only. Distributions are checked against their checksums on the way. `same_time` is
    /// the analysis' tolerance within which a sample is the campaign's end.
    ///
    /// The samples and distributions are the campaign's view of its done jobs: the view's
    /// places are read in one statement, each job's rows in another in the table's own order,
    /// and the two are joined here, job by job, so that SQLite never sorts whole rows.
    pub async fn export_rows<E: From<StoreError>>(
        &self,
        table: Table,
        campaign: &str,
        same_time: f64,
        mut each: impl FnMut(&[Value<'_>]) -> std::result::Result<(), E>,
    ) -> std::result::Result<u64, E> {
        self.require_campaign(campaign).await?;
        let columns = table.stored_columns();
        assert!(columns.len() <= MAX_COLUMNS);
        // `?2` false: jobs not done do not count.
        let view = [
            Bind::Text(campaign),
            Bind::Integer(0),
            Bind::Real(same_time),
        ];
        match table {
            Table::Jobs | Table::Points => {
                let sql = if table == Table::Jobs {
                    JOBS_SQL.as_str()
                } else {
                    POINTS_SQL
                };
                self.each_raw_row(sql, &[Bind::Text(campaign)], |row| {
                    let mut values = [Value::Null; MAX_COLUMNS];
                    for (i, c) in columns.iter().enumerate() {
                        values[i] = typed(row, i, c)?;
                    }
                    each(&values[..columns.len()])
                })
                .await
            }
            Table::Samples | Table::Distributions => {
                self.with_raw(|h| {
                    h.exec("BEGIN")?;
                    let mut places = Places {
                        cursor: h.prepare(PLACES_SQL, &view)?,
                        ahead: None,
                        ahead_job: String::new(),
                        job: vec![],
                    };
                    let n = if table == Table::Samples {
                        let rows = h.prepare(SAMPLE_ROWS_SQL, &view)?;
                        samples_by_place(rows, &mut places, &mut each)?
                    } else {
                        let rows = h.prepare(DIST_ROWS_SQL, &view)?;
                        distributions_by_place(rows, &mut places, &mut each)?
                    };
                    drop(places);
                    h.exec("COMMIT")?;
                    Ok(n)
                })
                .await
            }
        }
    }
}

/// A column's value read as its kind.
fn typed<'r>(row: &'r Row<'_>, i: usize, c: &Column) -> Result<Value<'r>> {
    Ok(match c.kind {
        Kind::Text => row.text(i)?.map_or(Value::Null, Value::Text),
        kind => number(row, i, kind),
    })
}

/// A column of numbers read as its kind (borrowing nothing from the row).
fn number(row: &Row<'_>, i: usize, kind: Kind) -> Value<'static> {
    match kind {
        Kind::Integer => row.integer(i).map_or(Value::Null, Value::Integer),
        Kind::Real => row.real(i).map_or(Value::Null, Value::Real),
        Kind::Text => unreachable!("column {i} is text, not a number"),
    }
}

/// A sample the campaign sees: its stored index, time, place and the job's last place.
#[derive(Clone, Copy, Debug)]
struct Place {
    idx: i64,
    t: f64,
    pos: i64,
    last: i64,
}

/// The places, read job by job alongside a table's rows (both in job order).
struct Places<'h> {
    cursor: super::raw::Cursor<'h>,
    /// The place read ahead (of the job `ahead_job`), not yet taken.
    ahead: Option<Place>,
    /// The job of the place read ahead (kept to be refilled, not reallocated).
    ahead_job: String,
    /// The places of the job at hand, by place.
    job: Vec<Place>,
}

impl Places<'_> {
    /// Loads the places of `job` into `self.job` (none: the campaign sees no sample of it).
    fn load(&mut self, job: &str) -> Result<()> {
        self.job.clear();
        loop {
            if self.ahead.is_none() {
                let Some(row) = self.cursor.next()? else {
                    return Ok(());
                };
                self.ahead_job.clear();
                self.ahead_job.push_str(row.text(0)?.unwrap_or_default());
                self.ahead = Some(Place {
                    idx: row.integer(1).unwrap_or_default(),
                    t: row.real(2).unwrap_or_default(),
                    pos: row.integer(3).unwrap_or_default(),
                    last: row.integer(4).unwrap_or_default(),
                });
            }
            match self.ahead_job.as_str().cmp(job) {
                // A job of the view without rows in the table: passed over.
                std::cmp::Ordering::Less => self.ahead = None,
                std::cmp::Ordering::Equal => self.job.extend(self.ahead.take()),
                std::cmp::Ordering::Greater => return Ok(()),
            }
        }
    }
}

/// Reads `rows` (job_id first, in job order) job by job: `hold` takes each row into `held`;
/// once a job's rows are all read, `flush` gets the job, its places and what was held (which
/// it leaves empty for the next job).
fn by_job<H, E: From<StoreError>>(
    mut rows: super::raw::Cursor<'_>,
    places: &mut Places<'_>,
    held: &mut H,
    mut hold: impl FnMut(&Row<'_>, &mut H) -> std::result::Result<(), E>,
    mut flush: impl FnMut(&str, &[Place], &mut H) -> std::result::Result<(), E>,
) -> std::result::Result<(), E> {
    let mut end = |job: &str, held: &mut H| -> std::result::Result<(), E> {
        places.load(job)?;
        flush(job, &places.job, held)
    };
    let mut job = String::new();
    while let Some(row) = rows.next()? {
        let id = row.text(0)?.unwrap_or_default();
        if id != job {
            if !job.is_empty() {
                end(&job, held)?;
            }
            job.clear();
            job.push_str(id);
        }
        hold(&row, held)?;
    }
    if !job.is_empty() {
        end(&job, held)?;
    }
    Ok(())
}

/// The number of sample columns after job_id and idx.
const SAMPLE_VALUES: usize = 26;

/// A sample row held: its stored index and its values past the key.
type HeldSample = (i64, [Value<'static>; SAMPLE_VALUES]);

/// The samples, each job's rows gathered, then handed out in the order of its places, with the
/// place as `idx`.
fn samples_by_place<E: From<StoreError>>(
    rows: super::raw::Cursor<'_>,
    places: &mut Places<'_>,
    each: &mut impl FnMut(&[Value<'_>]) -> std::result::Result<(), E>,
) -> std::result::Result<u64, E> {
    let columns = &SAMPLE_COLUMNS[2..];
    debug_assert_eq!(columns.len(), SAMPLE_VALUES);
    let mut count = 0u64;
    // The job's rows by stored index.
    let mut held: Vec<HeldSample> = vec![];
    by_job::<_, E>(
        rows,
        places,
        &mut held,
        |row, held| {
            let mut values = [Value::Null; SAMPLE_VALUES];
            for (k, c) in columns.iter().enumerate() {
                // A sample's values past its key are numbers.
                values[k] = number(row, k + 2, c.kind);
            }
            held.push((row.integer(1).unwrap_or_default(), values));
            Ok(())
        },
        |job, places, held| {
            for p in places {
                let Ok(k) = held.binary_search_by_key(&p.idx, |(i, _)| *i) else {
                    continue;
                };
                let mut values = [Value::Null; 2 + SAMPLE_VALUES];
                values[0] = Value::Text(job);
                values[1] = Value::Integer(p.pos);
                values[2..].copy_from_slice(&held[k].1);
                each(&values)?;
                count += 1;
            }
            held.clear();
            Ok(())
        },
    )?;
    Ok(count)
}

/// A distribution row held: its stored index, and where its kind and data are in the job's
/// text.
struct HeldDist {
    idx: i64,
    kind: std::ops::Range<usize>,
    data: std::ops::Range<usize>,
    crc32c: Option<i64>,
}

/// The distributions, each job's rows gathered, then handed out as job_id, idx, t, kind, data:
/// the job's own (idx -1, no t) first, then each place's in order, by kind, the final state's
/// kinds at the last place only.
fn distributions_by_place<E: From<StoreError>>(
    rows: super::raw::Cursor<'_>,
    places: &mut Places<'_>,
    each: &mut impl FnMut(&[Value<'_>]) -> std::result::Result<(), E>,
) -> std::result::Result<u64, E> {
    let mut count = 0u64;
    // The job's rows by stored index and kind, and the text they point into.
    let mut held: (Vec<HeldDist>, String) = (vec![], String::new());
    by_job::<_, E>(
        rows,
        places,
        &mut held,
        |row, (held, text)| {
            let kind = append(text, row.text(2)?.unwrap_or_default());
            let data = append(text, row.text(3)?.unwrap_or_default());
            held.push(HeldDist {
                idx: row.integer(1).unwrap_or_default(),
                kind,
                data,
                crc32c: row.integer(4),
            });
            Ok(())
        },
        |job, places, (held, text)| {
            let mut emit = |d: &HeldDist, idx: i64, t: Option<f64>| -> std::result::Result<(), E> {
                let kind = &text[d.kind.clone()];
                let data = &text[d.data.clone()];
                checksum::verify(
                    data.as_bytes(),
                    d.crc32c,
                    job,
                    Blob::Distribution,
                    Some(d.idx),
                    Some(kind),
                )
                .map_err(StoreError::Damaged)?;
                count += 1;
                each(&[
                    Value::Text(job),
                    Value::Integer(idx),
                    t.map_or(Value::Null, Value::Real),
                    Value::Text(kind),
                    Value::Text(data),
                ])
            };
            // Rows by stored index, then kind: those of one index are a run.
            let run = |idx: i64| {
                let from = held.partition_point(|d| d.idx < idx);
                let to = held.partition_point(|d| d.idx <= idx);
                &held[from..to]
            };
            for d in run(-1) {
                emit(d, -1, None)?;
            }
            for p in places {
                for d in run(p.idx) {
                    if p.pos == p.last || !FINAL_KINDS.contains(&&text[d.kind.clone()]) {
                        emit(d, p.pos, Some(p.t))?;
                    }
                }
            }
            held.clear();
            text.clear();
            Ok(())
        },
    )?;
    Ok(count)
}

/// Appends `s` to `text` and returns where it now stands.
fn append(text: &mut String, s: &str) -> std::ops::Range<usize> {
    let from = text.len();
    text.push_str(s);
    from..text.len()
}

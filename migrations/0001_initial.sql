-- The sweep result store, schema 1. Every table and column is documented in README.md
-- ("The result store"); users query it with plain SQL, so names here are an interface.
-- Times are ISO 8601 UTC text, except heartbeat_at (unix seconds, compared by the claimers).

CREATE TABLE campaigns (
    name        TEXT PRIMARY KEY,
    description TEXT,
    created_at  TEXT NOT NULL
);

-- One row per `sweep plan` (or `sweep run FILE`): the file's text and where it came from.
CREATE TABLE plans (
    plan_id       INTEGER PRIMARY KEY,
    campaign      TEXT NOT NULL REFERENCES campaigns(name),
    file          TEXT NOT NULL,
    file_text     TEXT NOT NULL,
    sweep_version TEXT NOT NULL,
    git_commit    TEXT,
    host          TEXT NOT NULL,
    planned_at    TEXT NOT NULL,
    jobs_total    INTEGER NOT NULL,
    jobs_new      INTEGER NOT NULL
);

-- How jobs are run and fitted (end time, sampling schedule, stopping rule, fit windows), as
-- canonical JSON; one row per distinct `[run]` table, shared by all the jobs planned with it.
CREATE TABLE run_configs (
    config_id TEXT PRIMARY KEY,
    config    TEXT NOT NULL
);

-- A job is one simulation; job_id is a hash of its canonical parameters (the columns film ..
-- restitution and its run config), so the same point planned twice, or in two campaigns, is one
-- job. priority = n * t_end_t0: longer jobs are claimed first.
CREATE TABLE jobs (
    job_id       TEXT PRIMARY KEY,
    film         TEXT NOT NULL CHECK (film IN ('thin', 'thick')),
    phi          REAL NOT NULL,
    n            INTEGER NOT NULL,
    d_c          REAL NOT NULL,
    seed         INTEGER NOT NULL,
    temperature0 REAL NOT NULL,
    boundary     TEXT NOT NULL,
    restitution  REAL NOT NULL,
    t_end_t0     REAL NOT NULL,
    t0_theory    REAL NOT NULL,
    config_id    TEXT NOT NULL REFERENCES run_configs(config_id),
    priority     REAL NOT NULL,
    state        TEXT NOT NULL DEFAULT 'pending'
                 CHECK (state IN ('pending', 'running', 'done', 'failed')),
    attempts     INTEGER NOT NULL DEFAULT 0,
    claimed_by   TEXT,
    heartbeat_at REAL,
    started_at   TEXT,
    finished_at  TEXT,
    events       INTEGER NOT NULL DEFAULT 0,
    cpu_seconds  REAL NOT NULL DEFAULT 0,
    wall_seconds REAL NOT NULL DEFAULT 0,
    error        TEXT,
    host         TEXT
);
CREATE INDEX jobs_by_state ON jobs(state, priority DESC);

CREATE TABLE campaign_jobs (
    campaign TEXT NOT NULL REFERENCES campaigns(name),
    job_id   TEXT NOT NULL REFERENCES jobs(job_id),
    position INTEGER NOT NULL,
    PRIMARY KEY (campaign, job_id)
) WITHOUT ROWID;
CREATE INDEX campaign_jobs_by_job ON campaign_jobs(job_id);

-- One row per job and sample time.
CREATE TABLE samples (
    job_id               TEXT NOT NULL REFERENCES jobs(job_id),
    idx                  INTEGER NOT NULL,
    t                    REAL NOT NULL,
    t_over_t0            REAL NOT NULL,
    temperature          REAL NOT NULL,
    t_trans              REAL NOT NULL,
    t_rot                REAL NOT NULL,
    t_int                REAL NOT NULL,
    f_trans              INTEGER NOT NULL,
    f_rot                INTEGER NOT NULL,
    f_int                INTEGER NOT NULL,
    n_clusters           INTEGER NOT NULL,
    mean_mass            REAL NOT NULL,
    largest_mass         INTEGER NOT NULL,
    largest_fraction     REAL NOT NULL,
    spanning             INTEGER NOT NULL,
    coordination         REAL NOT NULL,
    coordination_largest REAL NOT NULL,
    events               INTEGER NOT NULL,
    core_collisions      INTEGER NOT NULL,
    bond_formations      INTEGER NOT NULL,
    captures             INTEGER NOT NULL,
    ruptures             INTEGER NOT NULL,
    dc_reflections       INTEGER NOT NULL,
    wall_hits            INTEGER NOT NULL,
    cell_crossings       INTEGER NOT NULL,
    PRIMARY KEY (job_id, idx)
) WITHOUT ROWID;

-- Distributions as JSON arrays of rows, per sample (idx >= 0) or for the end of the job (idx = -1).
-- kind: mass [[m, N_m]], gyration [[m, r_g]], coordination [N_0, N_1, ...] (per sample);
-- box_counts [[L_box, N_box]], partial_clusters [[layer, m, r_g, starts]], d_f_by_sample
-- [[t, D_f, stderr]] (per job).
CREATE TABLE distributions (
    job_id TEXT NOT NULL REFERENCES jobs(job_id),
    idx    INTEGER NOT NULL,
    kind   TEXT NOT NULL,
    data   TEXT NOT NULL,
    PRIMARY KEY (job_id, idx, kind)
) WITHOUT ROWID;

-- Every fit of a finished job: value, standard error, window, points, rms residual, or the
-- reason there is no value. Scalars without an error (t_star, t_c, l_co, coordination_asymptotic)
-- are rows with only a value.
CREATE TABLE fits (
    job_id    TEXT NOT NULL REFERENCES jobs(job_id),
    name      TEXT NOT NULL,
    value     REAL,
    stderr    REAL,
    window_lo REAL,
    window_hi REAL,
    points    INTEGER,
    rms       REAL,
    reason    TEXT,
    PRIMARY KEY (job_id, name)
) WITHOUT ROWID;

-- The last checkpoint of an unfinished job (deleted when the job is done).
CREATE TABLE checkpoints (
    job_id      TEXT PRIMARY KEY REFERENCES jobs(job_id),
    next_sample INTEGER NOT NULL,
    state       BLOB NOT NULL,
    saved_at    TEXT NOT NULL
);

-- One row per finished job and campaign.
CREATE VIEW exponents AS
SELECT cj.campaign, j.job_id, j.film, j.phi, j.n, j.d_c, j.seed, j.temperature0,
       MAX(CASE WHEN f.name = 't0' THEN f.value END)                      AS t0,
       MAX(CASE WHEN f.name = 't0' THEN f.stderr END)                     AS t0_err,
       j.t0_theory,
       MAX(CASE WHEN f.name = 'gamma' THEN f.value END)                   AS gamma,
       MAX(CASE WHEN f.name = 'gamma' THEN f.stderr END)                  AS gamma_err,
       MAX(CASE WHEN f.name = 'd_f' THEN f.value END)                     AS d_f,
       MAX(CASE WHEN f.name = 'd_f' THEN f.stderr END)                    AS d_f_err,
       MAX(CASE WHEN f.name = 'd_f_box' THEN f.value END)                 AS d_f_box,
       MAX(CASE WHEN f.name = 'd_f_box' THEN f.stderr END)                AS d_f_box_err,
       MAX(CASE WHEN f.name = 'd_f_box_above' THEN f.value END)           AS d_f_box_above,
       MAX(CASE WHEN f.name = 'd_f_box_above' THEN f.stderr END)          AS d_f_box_above_err,
       MAX(CASE WHEN f.name = 'l_co' THEN f.value END)                    AS l_co,
       MAX(CASE WHEN f.name = 'xi' THEN f.value END)                      AS xi,
       MAX(CASE WHEN f.name = 'xi' THEN f.stderr END)                     AS xi_err,
       MAX(CASE WHEN f.name = 't_star' THEN f.value END)                  AS t_star,
       MAX(CASE WHEN f.name = 't_c' THEN f.value END)                     AS t_c,
       MAX(CASE WHEN f.name = 'coordination_asymptotic' THEN f.value END) AS coordination_asymptotic
FROM jobs j
JOIN campaign_jobs cj ON cj.job_id = j.job_id
LEFT JOIN fits f ON f.job_id = j.job_id
WHERE j.state = 'done'
GROUP BY cj.campaign, j.job_id;

-- The exponents averaged over seeds per parameter point; *_se is the standard error of the mean
-- (sample standard deviation / sqrt(count)), NULL with fewer than two values.
CREATE VIEW exponents_mean AS
SELECT campaign, film, phi, n, d_c, temperature0,
       COUNT(*) AS seeds,
       AVG(t0_theory) AS t0_theory,
       AVG(t0 / t0_theory) AS t0_ratio,
       CASE WHEN COUNT(t0) > 1 THEN sqrt(max(0.0, AVG(t0 * t0 / (t0_theory * t0_theory)) - AVG(t0 / t0_theory) * AVG(t0 / t0_theory)) / (COUNT(t0) - 1)) END AS t0_ratio_se,
       AVG(gamma) AS gamma,
       CASE WHEN COUNT(gamma) > 1 THEN sqrt(max(0.0, AVG(gamma * gamma) - AVG(gamma) * AVG(gamma)) / (COUNT(gamma) - 1)) END AS gamma_se,
       AVG(d_f) AS d_f,
       CASE WHEN COUNT(d_f) > 1 THEN sqrt(max(0.0, AVG(d_f * d_f) - AVG(d_f) * AVG(d_f)) / (COUNT(d_f) - 1)) END AS d_f_se,
       AVG(d_f_box) AS d_f_box,
       CASE WHEN COUNT(d_f_box) > 1 THEN sqrt(max(0.0, AVG(d_f_box * d_f_box) - AVG(d_f_box) * AVG(d_f_box)) / (COUNT(d_f_box) - 1)) END AS d_f_box_se,
       AVG(xi) AS xi,
       CASE WHEN COUNT(xi) > 1 THEN sqrt(max(0.0, AVG(xi * xi) - AVG(xi) * AVG(xi)) / (COUNT(xi) - 1)) END AS xi_se,
       AVG(t_star) AS t_star,
       CASE WHEN COUNT(t_star) > 1 THEN sqrt(max(0.0, AVG(t_star * t_star) - AVG(t_star) * AVG(t_star)) / (COUNT(t_star) - 1)) END AS t_star_se,
       AVG(t_c) AS t_c,
       CASE WHEN COUNT(t_c) > 1 THEN sqrt(max(0.0, AVG(t_c * t_c) - AVG(t_c) * AVG(t_c)) / (COUNT(t_c) - 1)) END AS t_c_se,
       AVG(coordination_asymptotic) AS coordination_asymptotic
FROM exponents
GROUP BY campaign, film, phi, n, d_c, temperature0;

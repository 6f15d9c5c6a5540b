-- Schema 7: a job is its physics and its sample schedule. How far a campaign runs it (its end
-- and stopping temperature) and how it fits it (the windows) belong to the campaign:
--
-- * `jobs.config_id` and `jobs.t_end_t0` are the run the job is (or was last) run to: the
--   furthest any of its campaigns asked for. `jobs.id_version` is 2 for ids of the new kind
--   (hashed over the parameters and the schedule); rows planned before have 1 until the program
--   re-identifies them on the first open for writing (SQL cannot hash).
-- * `campaign_jobs` gains the campaign's own run config for the job, its end (in t0 and as a
--   time) and its stopping temperature: the campaign sees the job's samples up to there.
-- * `fits` are kept per job and run config: two campaigns sharing a job with different windows
--   or ends each have their own fits, and the `exponents` view shows each campaign its own.
-- * `end_states` keeps the state a finished job can be extended from.
-- * The distributions of a job's final state (box counts, partial clusters) are kept at the
--   index of its last sample instead of -1, so that a job extended past that end keeps them for
--   the campaigns that end there.
ALTER TABLE jobs ADD COLUMN id_version INTEGER NOT NULL DEFAULT 1;

ALTER TABLE campaign_jobs ADD COLUMN config_id TEXT REFERENCES run_configs(config_id);
ALTER TABLE campaign_jobs ADD COLUMN t_end_t0 REAL;
ALTER TABLE campaign_jobs ADD COLUMN t_end REAL;
ALTER TABLE campaign_jobs ADD COLUMN stop_temperature REAL;
UPDATE campaign_jobs SET
    config_id = (SELECT j.config_id FROM jobs j WHERE j.job_id = campaign_jobs.job_id),
    t_end_t0 = (SELECT j.t_end_t0 FROM jobs j WHERE j.job_id = campaign_jobs.job_id),
    t_end = (SELECT j.t_end_t0 * j.t0_theory FROM jobs j WHERE j.job_id = campaign_jobs.job_id),
    stop_temperature = (SELECT json_extract(c.config, '$.stop_temperature')
                        FROM jobs j JOIN run_configs c ON c.config_id = j.config_id
                        WHERE j.job_id = campaign_jobs.job_id);

DROP VIEW exponents_mean;
DROP VIEW exponents;

CREATE TABLE fits_by_config (
    job_id    TEXT NOT NULL REFERENCES jobs(job_id),
    config_id TEXT NOT NULL REFERENCES run_configs(config_id),
    name      TEXT NOT NULL,
    value     REAL,
    stderr    REAL,
    window_lo REAL,
    window_hi REAL,
    points    INTEGER,
    rms       REAL,
    reason    TEXT,
    PRIMARY KEY (job_id, config_id, name)
) WITHOUT ROWID;
INSERT INTO fits_by_config
SELECT f.job_id, j.config_id, f.name, f.value, f.stderr, f.window_lo, f.window_hi, f.points,
       f.rms, f.reason
FROM fits f JOIN jobs j ON j.job_id = f.job_id;
DROP TABLE fits;
ALTER TABLE fits_by_config RENAME TO fits;

CREATE TABLE end_states (
    job_id      TEXT PRIMARY KEY REFERENCES jobs(job_id),
    next_sample INTEGER NOT NULL,
    t           REAL NOT NULL,
    state       BLOB NOT NULL,
    crc32c      INTEGER NOT NULL,
    saved_at    TEXT NOT NULL
);

UPDATE distributions SET idx = (SELECT MAX(s.idx) FROM samples s WHERE s.job_id = distributions.job_id)
WHERE idx = -1 AND kind IN ('box_counts', 'partial_clusters')
  AND EXISTS (SELECT 1 FROM samples s WHERE s.job_id = distributions.job_id);

-- A campaign's exponents are its own fits of each job: those made with its run config.
CREATE VIEW exponents AS
SELECT cj.campaign, j.job_id, j.film, j.phi, j.n, j.d_c, j.seed, j.temperature0,
       j.boundary, j.restitution, cj.t_end_t0,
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
JOIN fits f ON f.job_id = j.job_id AND f.config_id = cj.config_id
GROUP BY cj.campaign, j.job_id;

CREATE VIEW exponents_mean AS
SELECT campaign, film, phi, n, d_c, temperature0, boundary, restitution, t_end_t0,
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
GROUP BY campaign, film, phi, n, d_c, temperature0, boundary, restitution, t_end_t0;

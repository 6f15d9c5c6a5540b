-- Schema 8: a second spanning rule. `samples.box_long` is 1 when some cluster wraps or, unwrapped
-- through its bonds, is as long as the box along a periodic axis; NULL in rows stored before it
-- was recorded. Its first sample is the fit `t_c_long`, which the views show beside `t_c`.
ALTER TABLE samples ADD COLUMN box_long INTEGER;

DROP VIEW exponents_mean;
DROP VIEW exponents;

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
       MAX(CASE WHEN f.name = 't_c_long' THEN f.value END)                AS t_c_long,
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
       AVG(t_c_long) AS t_c_long,
       CASE WHEN COUNT(t_c_long) > 1 THEN sqrt(max(0.0, AVG(t_c_long * t_c_long) - AVG(t_c_long) * AVG(t_c_long)) / (COUNT(t_c_long) - 1)) END AS t_c_long_se,
       AVG(coordination_asymptotic) AS coordination_asymptotic
FROM exponents
GROUP BY campaign, film, phi, n, d_c, temperature0, boundary, restitution, t_end_t0;

-- Schema 2: frames of the gas for looking at it (`sweep snapshot`, pictures in the report).
-- One row per job and sample index; `frame` is the binary form of `analysis::frame::Frame`
-- (magic SWEEPFR1, t, L, pbc flags, count, then per particle: unwrapped position and velocity
-- as 3 + 3 little-endian f32, cluster id u32, coordination u8: 29 bytes).
CREATE TABLE snapshots (
    job_id TEXT NOT NULL REFERENCES jobs(job_id),
    idx    INTEGER NOT NULL,
    t      REAL NOT NULL,
    n      INTEGER NOT NULL,
    frame  BLOB NOT NULL,
    PRIMARY KEY (job_id, idx)
) WITHOUT ROWID;

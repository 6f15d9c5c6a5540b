-- Schema 3: running on Slurm. Where each result was computed, the job arrays submitted, and the
-- shards merged back.
ALTER TABLE jobs ADD COLUMN slurm_job_id TEXT;
ALTER TABLE jobs ADD COLUMN slurm_task_id INTEGER;

-- One row per `sweep submit`: the array's Slurm job id (NULL for --dry-run), its script and the
-- folder of its shards (one SQLite file per array task: task-<i>.sqlite).
CREATE TABLE submissions (
    submission_id INTEGER PRIMARY KEY,
    campaign      TEXT NOT NULL REFERENCES campaigns(name),
    slurm_job_id  TEXT,
    tasks         INTEGER NOT NULL,
    jobs          INTEGER NOT NULL,
    shard_dir     TEXT NOT NULL,
    script        TEXT NOT NULL,
    submitted_at  TEXT NOT NULL
);

CREATE TABLE submission_tasks (
    submission_id INTEGER NOT NULL REFERENCES submissions(submission_id),
    task          INTEGER NOT NULL,
    shard         TEXT NOT NULL,
    jobs          INTEGER NOT NULL,
    PRIMARY KEY (submission_id, task)
);

-- One row per shard merged by `sweep merge` (merging again adds a row but no results).
CREATE TABLE merges (
    merge_id    INTEGER PRIMARY KEY,
    shard       TEXT NOT NULL,
    merged_at   TEXT NOT NULL,
    jobs_done   INTEGER NOT NULL,
    samples     INTEGER NOT NULL
);

-- Schema 9: threads per job. `campaigns.threads` is how many threads the campaign runs each of
-- its jobs on (the sweep file's `[run] threads`); `jobs.threads` the threads of the run that
-- finished or last ran the job, NULL in rows stored before it was recorded (one thread). A
-- job's trajectory and results are the same for every value: only its wall time differs.
ALTER TABLE campaigns ADD COLUMN threads INTEGER NOT NULL DEFAULT 1 CHECK (threads BETWEEN 1 AND 256);
ALTER TABLE jobs ADD COLUMN threads INTEGER CHECK (threads IS NULL OR threads BETWEEN 1 AND 256);

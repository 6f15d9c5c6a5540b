-- Schema 6: every blob and JSON text the store writes carries its CRC-32C (Castagnoli), computed
-- on write and checked on every read. Rows written before this schema have NULL and are read
-- unchecked (the simulator still validates a restored state). Damage that was found is kept in
-- `damage`, one row per finding, with what was done about it.
ALTER TABLE checkpoints ADD COLUMN crc32c INTEGER;
ALTER TABLE snapshots ADD COLUMN crc32c INTEGER;
ALTER TABLE distributions ADD COLUMN crc32c INTEGER;

CREATE TABLE damage (
    damage_id INTEGER PRIMARY KEY,
    job_id    TEXT NOT NULL,
    found_at  TEXT NOT NULL,
    found_by  TEXT NOT NULL,
    what      TEXT NOT NULL,
    idx       INTEGER,
    kind      TEXT,
    detail    TEXT NOT NULL,
    action    TEXT NOT NULL
);
CREATE INDEX damage_by_job ON damage(job_id);

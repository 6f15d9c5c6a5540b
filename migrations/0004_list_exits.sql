-- Schema 4: the clustered state runs on neighbour lists, whose sphere exits are counted apart
-- from cell crossings (EventCounts::list_exits). Rows stored before this schema have 0.
ALTER TABLE samples ADD COLUMN list_exits INTEGER NOT NULL DEFAULT 0;

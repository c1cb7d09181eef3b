-- shearflow schema v6: each sample's bytes stored once. Until v5 a samples_stored event
-- carried its samples in the payload and the samples projection held them again; from
-- v6 the samples table is part of the log, like checkpoint_blobs: the store writes one
-- row per sample in the event's transaction, the event names the rows ({"first_index",
-- "count", "samples": [their indices]}), and --rebuild-projections reads the samples
-- from the rows instead of clearing them. Events written before v6 keep their inline
-- samples (events are never rewritten); the projector reads both forms. Like the
-- events, the rows are never changed or removed.
CREATE TRIGGER samples_refuse_update BEFORE UPDATE ON samples
BEGIN
  SELECT RAISE(ABORT, 'samples are append-only: UPDATE refused');
END;

CREATE TRIGGER samples_refuse_delete BEFORE DELETE ON samples
BEGIN
  SELECT RAISE(ABORT, 'samples are append-only: DELETE refused');
END;

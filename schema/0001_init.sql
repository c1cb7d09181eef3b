-- shearflow schema v1: the append-only event log and the projections built from it.

-- The truth: one row per thing that happened, never changed, never removed.
CREATE TABLE events (
  seq      INTEGER PRIMARY KEY AUTOINCREMENT,
  time     REAL    NOT NULL,              -- Unix seconds when the server recorded it
  type     TEXT    NOT NULL,
  sweep_id TEXT,
  job_id   TEXT,
  attempt  INTEGER,                       -- the lease attempt (fencing token) it belongs to
  payload  TEXT    NOT NULL CHECK (json_valid(payload))
);
CREATE INDEX events_by_job ON events (job_id, seq);
CREATE INDEX events_by_sweep ON events (sweep_id, seq);
CREATE INDEX events_by_type ON events (type);

CREATE TRIGGER events_refuse_update BEFORE UPDATE ON events
BEGIN
  SELECT RAISE(ABORT, 'events are append-only: UPDATE refused');
END;

CREATE TRIGGER events_refuse_delete BEFORE DELETE ON events
BEGIN
  SELECT RAISE(ABORT, 'events are append-only: DELETE refused');
END;

-- Content-addressed checkpoint bytes. Not a projection: events name a checkpoint by
-- its SHA-256; only blobs still referenced by latest_checkpoints are kept.
CREATE TABLE checkpoint_blobs (
  sha256 TEXT PRIMARY KEY,
  data   BLOB NOT NULL
);

-- Projections: dropped and rebuilt from the events by --rebuild-projections.
CREATE TABLE sweeps (
  sweep_id    TEXT    PRIMARY KEY,
  name        TEXT    NOT NULL,
  request     TEXT    NOT NULL,           -- {"base", "grid", "seeds"} as submitted
  created_seq INTEGER NOT NULL,
  created_at  REAL    NOT NULL
);

CREATE TABLE sweep_jobs (
  sweep_id TEXT    NOT NULL,
  job_id   TEXT    NOT NULL,
  position INTEGER NOT NULL,              -- order of the job in the sweep's expansion
  PRIMARY KEY (sweep_id, job_id)
) WITHOUT ROWID;
CREATE INDEX sweep_jobs_by_job ON sweep_jobs (job_id);

CREATE TABLE jobs (
  job_id           TEXT    PRIMARY KEY,
  created_seq      INTEGER NOT NULL,
  created_at       REAL    NOT NULL,
  updated_at       REAL    NOT NULL,
  spec             TEXT    NOT NULL,      -- spec_to_json
  canonical        TEXT    NOT NULL,      -- canonical_spec, hashed into job_id
  seed             INTEGER NOT NULL,
  state            TEXT    NOT NULL
                   CHECK (state IN ('queued', 'running', 'completed', 'failed', 'cancelled')),
  attempt          INTEGER NOT NULL DEFAULT 0,
  failed_attempts  INTEGER NOT NULL DEFAULT 0,
  worker           TEXT,
  lease_expires_at REAL,
  t_end            REAL    NOT NULL,
  total_steps      INTEGER NOT NULL,
  samples_expected INTEGER NOT NULL,
  samples_stored   INTEGER NOT NULL DEFAULT 0,
  progress_step    INTEGER NOT NULL DEFAULT 0,
  progress_time    REAL    NOT NULL DEFAULT 0,
  last_error       TEXT,
  finished_at      REAL
);
CREATE INDEX jobs_by_state ON jobs (state, created_seq);

CREATE TABLE samples (
  job_id       TEXT    NOT NULL,
  sample_index INTEGER NOT NULL,
  step         INTEGER NOT NULL,
  time         REAL    NOT NULL,
  data         TEXT    NOT NULL,          -- sample_to_json
  PRIMARY KEY (job_id, sample_index)
) WITHOUT ROWID;

CREATE TABLE latest_checkpoints (
  job_id       TEXT    PRIMARY KEY,
  step         INTEGER NOT NULL,
  time         REAL    NOT NULL,
  samples_done INTEGER NOT NULL,
  bytes        INTEGER NOT NULL,
  sha256       TEXT    NOT NULL,
  attempt      INTEGER NOT NULL,
  stored_at    REAL    NOT NULL
);

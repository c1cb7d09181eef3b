-- shearflow schema v2: aggregate projections over the seeds of each parameter point
-- (a spec minus seed and t_end), kept up to date in the transaction that stores the
-- samples and rebuilt with the other projections. Vectors are BLOBs of little-endian
-- IEEE doubles (see server/aggregate_projection.hpp for their layout). The two per-index
-- tables are rowid tables: their rows (about 2 KB) stay on one page there, where a
-- WITHOUT ROWID table would spill each into overflow pages.

-- One row per parameter point that has jobs.
CREATE TABLE aggregate_points (
  point_key TEXT PRIMARY KEY,              -- 16 hex digits of SHA-256 of the canonical point
  spec      TEXT NOT NULL,                 -- spec_to_json without seed and t_end
  canonical TEXT NOT NULL
);

-- Which point (and seed group) each job belongs to.
CREATE TABLE point_jobs (
  job_id     TEXT    PRIMARY KEY,
  point_key  TEXT    NOT NULL,
  seed       INTEGER NOT NULL,
  seed_group INTEGER NOT NULL,            -- jackknife group of the seed
  t_end      REAL    NOT NULL
);
CREATE INDEX point_jobs_by_point ON point_jobs (point_key);

-- Per point and sample index: over the seeds that reached it, sums and sums of squares
-- of every profile bin and scalar.
CREATE TABLE aggregate_samples (
  point_key    TEXT    NOT NULL,
  sample_index INTEGER NOT NULL,
  time         REAL    NOT NULL,
  seeds        INTEGER NOT NULL,
  bins         INTEGER NOT NULL,
  sums         BLOB    NOT NULL,
  squares      BLOB    NOT NULL,
  PRIMARY KEY (point_key, sample_index)
);

-- Per point and sample index: v_x sums per seed group (the jackknife of t_l).
CREATE TABLE aggregate_vx_groups (
  point_key    TEXT    NOT NULL,
  sample_index INTEGER NOT NULL,
  time         REAL    NOT NULL,
  counts       BLOB    NOT NULL,           -- seeds per group, as doubles
  sums         BLOB    NOT NULL,           -- group-major: groups x bins
  PRIMARY KEY (point_key, sample_index)
);

-- Per job: sums over its steady-state samples (time >= t_end / 2).
CREATE TABLE job_steady_sums (
  job_id    TEXT    PRIMARY KEY,
  point_key TEXT    NOT NULL,
  samples   INTEGER NOT NULL,
  bins      INTEGER NOT NULL,
  sums      BLOB    NOT NULL
);
CREATE INDEX job_steady_sums_by_point ON job_steady_sums (point_key);

-- Shear-wave jobs: the transverse current and shear modulus of each sample.
CREATE TABLE job_currents (
  job_id        TEXT    NOT NULL,
  sample_index  INTEGER NOT NULL,
  time          REAL    NOT NULL,
  current       BLOB    NOT NULL,
  shear_modulus REAL    NOT NULL,
  PRIMARY KEY (job_id, sample_index)
) WITHOUT ROWID;

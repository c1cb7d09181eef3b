-- shearflow schema v4: the strain of each stress-mode job (the yield runs of Fig. 1),
-- folded in as its samples arrive, so that every seed is classified on its own curve
-- (core/analysis/yield_stress.hpp): whether |strain| passed 10, the last sample, and the
-- least-squares line strain(t) over the last quarter of the run, t >= 0.75 t_end, kept as
-- running co-moments (analysis::RunningLine). The server rebuilds the projections once
-- after this migration, so that older databases gain the rows of their yield runs.
CREATE TABLE job_strains (
  job_id           TEXT    PRIMARY KEY,
  point_key        TEXT    NOT NULL,
  samples          INTEGER NOT NULL,
  last_time        REAL    NOT NULL,
  last_strain      REAL    NOT NULL,
  max_abs_strain   REAL    NOT NULL,
  late_start       REAL    NOT NULL,      -- 0.75 t_end
  late_count       INTEGER NOT NULL,      -- samples with time >= late_start
  late_mean_time   REAL    NOT NULL,
  late_mean_strain REAL    NOT NULL,
  late_m_tt        REAL    NOT NULL,      -- sum (t - mean t)^2
  late_m_ts        REAL    NOT NULL,      -- sum (t - mean t)(strain - mean strain)
  late_m_ss        REAL    NOT NULL       -- sum (strain - mean strain)^2
);
CREATE INDEX job_strains_by_point ON job_strains (point_key);

-- shearflow schema v3: each seed counts once in the ensemble of its point.
-- A point (spec minus seed and t_end) can hold two jobs of one seed, e.g. a quick look
-- at t_end = 20000 and the full run to 40000 of the same sweep. Their trajectories are
-- the same up to the shorter t_end (the dynamics do not depend on t_end), so a seed's
-- sample at an index is folded into the point's sums once, by whichever job stored it
-- first; the steady state of a seed is its longest job's. The server rebuilds the
-- projections once after this migration, so that older databases drop their doubles.
CREATE TABLE aggregate_seed_samples (
  point_key    TEXT    NOT NULL,
  seed         INTEGER NOT NULL,
  sample_index INTEGER NOT NULL,
  PRIMARY KEY (point_key, seed, sample_index)
) WITHOUT ROWID;

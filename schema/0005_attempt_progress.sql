-- shearflow schema v5: an interrupted attempt that advanced its job is not a failure.
-- progress_attempt is the latest attempt that stored new samples or a new checkpoint
-- (0: none yet); a lease that expires under that attempt does not count toward
-- --max-attempts (docs/PROTOCOL.md). The server rebuilds the projections once after
-- this migration, so that older databases count their attempts by the same rule.
ALTER TABLE jobs ADD COLUMN progress_attempt INTEGER NOT NULL DEFAULT 0;

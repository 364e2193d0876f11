-- The initial target probability map (Fig. 11, right) of the first episode of the latest run
-- that stored maps: p per cell (x, y).
-- sqlite3 -header -column DB < analysis/queries/initial_tpm.sql
WITH target AS (
  SELECT run_id, min(episode) AS episode FROM tpm_map
  WHERE run_id = (SELECT max(run_id) FROM tpm_map WHERE stage = 'initial') AND stage = 'initial'
  GROUP BY run_id)
SELECT m.run_id, m.episode, m.x, m.y, m.p
FROM tpm_map m JOIN target USING (run_id, episode)
WHERE m.stage = 'initial'
ORDER BY m.y, m.x;

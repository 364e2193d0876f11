-- The final target probability map of the first episode of each search policy's latest run
-- that stored maps: the background of the trajectory figure (Fig. 12).
-- sqlite3 -header -column DB < analysis/queries/final_tpm.sql
WITH latest AS (
  SELECT r.search_policy, max(m.run_id) AS run_id
  FROM tpm_map m JOIN run_list r USING (run_id)
  WHERE m.stage = 'final' AND r.status = 'done'
  GROUP BY r.search_policy),
target AS (
  SELECT l.search_policy, l.run_id, min(m.episode) AS episode
  FROM latest l JOIN tpm_map m USING (run_id)
  GROUP BY l.search_policy, l.run_id)
SELECT t.search_policy, m.run_id, m.episode, m.x, m.y, m.p
FROM tpm_map m JOIN target t USING (run_id, episode)
WHERE m.stage = 'final'
ORDER BY t.search_policy, m.y, m.x;

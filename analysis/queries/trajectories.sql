-- UAV trajectories (Fig. 12): for each search policy's latest finished run that stored
-- cycles, the cell of every UAV in every cycle of its first episode (cycle 1 is the start;
-- label every 4th), with mu.
-- sqlite3 -header -column DB < analysis/queries/trajectories.sql
WITH latest AS (
  SELECT r.search_policy, max(t.run_id) AS run_id
  FROM trajectories t JOIN run_list r USING (run_id)
  WHERE r.status = 'done'
  GROUP BY r.search_policy),
target AS (
  SELECT l.search_policy, l.run_id, min(t.episode) AS episode
  FROM latest l JOIN trajectories t USING (run_id)
  GROUP BY l.search_policy, l.run_id)
SELECT g.search_policy, t.run_id, t.episode, t.uav, t.cycle, t.x, t.y, t.heading, t.mu
FROM trajectories t JOIN target g USING (run_id, episode)
ORDER BY g.search_policy, t.uav, t.cycle;

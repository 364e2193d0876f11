-- The targets behind the trajectory figure (Fig. 12): for each search policy's latest
-- finished run that stored cycles (the runs and first episodes trajectories.sql picks), the
-- target cells and how each ended (found = 1 declared present, 0 wrongly cleared, NULL
-- unresolved), with the grid size.
-- sqlite3 -header -column DB < analysis/queries/trajectory_targets.sql
WITH latest AS (
  SELECT r.search_policy, max(t.run_id) AS run_id
  FROM trajectories t JOIN run_list r USING (run_id)
  WHERE r.status = 'done'
  GROUP BY r.search_policy),
target AS (
  SELECT l.search_policy, l.run_id, min(t.episode) AS episode
  FROM latest l JOIN trajectories t USING (run_id)
  GROUP BY l.search_policy, l.run_id)
SELECT g.search_policy, t.run_id, t.episode, t.target, t.x, t.y, t.found, r.grid_x, r.grid_y
FROM target_layout t JOIN target g USING (run_id, episode) JOIN run_list r USING (run_id)
ORDER BY g.search_policy, t.target;

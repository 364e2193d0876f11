-- Target layout (Fig. 11, left): the targets of the first episode of the latest run that
-- stored them, with how each ended (found = 1 declared present, 0 wrongly cleared, NULL
-- unresolved), and the grid size.
-- sqlite3 -header -column DB < analysis/queries/target_layout.sql
WITH target AS (
  SELECT run_id, min(episode) AS episode FROM target_layout
  WHERE run_id = (SELECT max(run_id) FROM target_layout)
  GROUP BY run_id)
SELECT t.run_id, t.episode, t.target, t.x, t.y, t.found, r.grid_x, r.grid_y
FROM target_layout t JOIN target USING (run_id, episode) JOIN run_list r USING (run_id)
ORDER BY t.target;

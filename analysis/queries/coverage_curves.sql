-- Coverage vs. cycle per method (search policy x spectrum policy x jammer count) over every
-- finished single run that stored cycles (Fig. 13 with --spectrum perfect, Fig. 14 with a
-- learned or reference spectrum policy). An episode that completed early keeps its final
-- coverage for the later cycles, so every episode counts at every cycle up to the longest
-- episode of its method.
-- sqlite3 -header -column DB < analysis/queries/coverage_curves.sql
WITH RECURSIVE
eps AS (
  SELECT run_id, search_policy, spectrum_policy, jammers FROM run_list
  WHERE status = 'done' AND batch IS NULL AND trace_level <> 'summary'),
curve AS (
  SELECT c.run_id, c.episode, c.cycle, c.coverage, e.search_policy, e.spectrum_policy, e.jammers
  FROM coverage_curve c JOIN eps e USING (run_id)),
last AS (  -- SQLite: with max(), the bare column `coverage` comes from the row of the max
  SELECT run_id, episode, search_policy, spectrum_policy, jammers, max(cycle) AS last_cycle,
         coverage
  FROM curve GROUP BY run_id, episode),
groups AS (
  SELECT search_policy, spectrum_policy, jammers, max(last_cycle) AS n
  FROM last GROUP BY search_policy, spectrum_policy, jammers),
horizon AS (SELECT coalesce(max(n), 0) AS n FROM groups),
steps(cycle) AS (
  SELECT 1 UNION ALL SELECT cycle + 1 FROM steps, horizon WHERE cycle < horizon.n),
filled AS (
  SELECT search_policy, spectrum_policy, jammers, cycle, coverage FROM curve
  UNION ALL
  SELECT l.search_policy, l.spectrum_policy, l.jammers, s.cycle, l.coverage
  FROM last l
  JOIN groups g ON g.search_policy IS l.search_policy AND g.spectrum_policy IS l.spectrum_policy
               AND g.jammers IS l.jammers
  JOIN steps s ON s.cycle > l.last_cycle AND s.cycle <= g.n)
SELECT search_policy, spectrum_policy, jammers, cycle,
       count(*) AS episodes,
       round(avg(coverage), 5) AS mean_coverage,
       round(min(coverage), 5) AS min_coverage,
       round(max(coverage), 5) AS max_coverage
FROM filled
GROUP BY search_policy, spectrum_policy, jammers, cycle
ORDER BY search_policy, spectrum_policy, jammers, cycle;

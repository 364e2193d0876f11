-- Coverage vs. cycle per method (search policy x spectrum policy x jammer count) over every
-- finished single run that stored cycles (Fig. 13 with --spectrum perfect, Fig. 14 with a
-- learned or reference spectrum policy). An episode that completed early keeps its final
-- coverage for the later cycles, so every episode counts at every cycle up to the longest.
-- sqlite3 -header -column DB < analysis/queries/coverage_curves.sql
WITH RECURSIVE
eps AS (
  SELECT st.run_id, st.episode, st.cycles, r.search_policy, r.spectrum_policy, r.jammers
  FROM search_steps st JOIN run_list r USING (run_id)
  WHERE r.status = 'done' AND r.batch IS NULL AND r.trace_level <> 'summary'),
horizon AS (SELECT coalesce(max(cycles), 0) AS n FROM eps),
steps(cycle) AS (
  SELECT 0 UNION ALL SELECT cycle + 1 FROM steps, horizon WHERE cycle < horizon.n),
groups AS (
  SELECT search_policy, spectrum_policy, jammers, max(cycles) AS n
  FROM eps GROUP BY search_policy, spectrum_policy, jammers),
filled AS (
  SELECT e.search_policy, e.spectrum_policy, e.jammers, s.cycle,
         (SELECT c.coverage FROM coverage_curve c
          WHERE c.run_id = e.run_id AND c.episode = e.episode AND c.cycle <= s.cycle
          ORDER BY c.cycle DESC LIMIT 1) AS coverage
  FROM eps e
  JOIN groups g ON g.search_policy IS e.search_policy AND g.spectrum_policy IS e.spectrum_policy
               AND g.jammers IS e.jammers
  JOIN steps s ON s.cycle <= g.n)
SELECT search_policy, spectrum_policy, jammers, cycle,
       count(coverage) AS episodes,
       round(avg(coverage), 5) AS mean_coverage,
       round(min(coverage), 5) AS min_coverage,
       round(max(coverage), 5) AS max_coverage
FROM filled
GROUP BY search_policy, spectrum_policy, jammers, cycle
ORDER BY search_policy, spectrum_policy, jammers, cycle;

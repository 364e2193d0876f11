-- The runs behind the coverage curves (Fig. 13, 14; the same runs coverage_curves.sql
-- averages): finished single runs (not sweeps) that stored cycles, with their methods.
-- sqlite3 -header -column DB < analysis/queries/coverage_runs.sql
SELECT r.run_id, r.search_policy, r.spectrum_policy, r.jammers,
       count(DISTINCT c.episode) AS episodes
FROM run_list r JOIN coverage_curve c USING (run_id)
WHERE r.status = 'done' AND r.batch IS NULL AND r.trace_level <> 'summary'
GROUP BY r.run_id
ORDER BY r.run_id;

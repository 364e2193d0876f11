-- Cycles to completion vs. jammer count from the latest sweep (the latest batch): one row per
-- series (search and spectrum policy plus every swept key other than jammer.count) and jammer
-- count. mean_cycles_to_completion averages the completed episodes only; completion_rate says
-- how many completed; mean_cycles counts every episode (cut ones at the cycle limit).
-- sqlite3 -header -column DB < analysis/queries/cycles_vs_jammers.sql
WITH latest AS (
  SELECT batch FROM run_list WHERE kind <> 'train' AND batch IS NOT NULL AND status = 'done'
  ORDER BY run_id DESC LIMIT 1),
other_keys AS (
  SELECT run_id, group_concat(key || '=' || value, ',') AS params
  FROM (SELECT run_id, key, value FROM run_parameters
        WHERE key <> 'jammer.count' AND batch = (SELECT batch FROM latest)
        ORDER BY run_id, key)
  GROUP BY run_id)
SELECT r.search_policy || '/' || r.spectrum_policy || coalesce(' ' || o.params, '') AS series,
       r.search_policy, r.spectrum_policy, r.jammers,
       count(DISTINCT r.run_id) AS runs,
       count(*) AS episodes,
       round(avg(st.completed), 4) AS completion_rate,
       round(avg(st.cycles_to_completion), 3) AS mean_cycles_to_completion,
       min(st.cycles_to_completion) AS min_cycles_to_completion,
       max(st.cycles_to_completion) AS max_cycles_to_completion,
       round(avg(st.cycles), 3) AS mean_cycles,
       round(avg(st.final_coverage), 4) AS mean_final_coverage
FROM search_steps st
JOIN run_list r USING (run_id)
LEFT JOIN other_keys o USING (run_id)
WHERE r.batch = (SELECT batch FROM latest) AND r.status = 'done'
GROUP BY series, r.search_policy, r.spectrum_policy, r.jammers
ORDER BY series, r.jammers;

-- Throughput vs. jammer count from the latest sweep (the latest batch): one row per series
-- (spectrum policy plus every swept key other than jammer.count) and jammer count, averaged
-- over the seeds (runs) of the cell, with the spread of the per-run means.
-- sqlite3 -header -column DB < analysis/queries/throughput_vs_jammers.sql
WITH latest AS (
  SELECT batch FROM run_list WHERE kind <> 'train' AND batch IS NOT NULL AND status = 'done'
  ORDER BY run_id DESC LIMIT 1),
other_keys AS (
  SELECT run_id, group_concat(key || '=' || value, ',') AS params
  FROM (SELECT run_id, key, value FROM run_parameters
        WHERE key <> 'jammer.count' AND batch = (SELECT batch FROM latest)
        ORDER BY run_id, key)
  GROUP BY run_id)
SELECT s.spectrum_policy || coalesce(' ' || o.params, '') AS series,
       s.spectrum_policy, s.jammers,
       count(*) AS runs,
       round(avg(s.mean_sum_rate_mbps), 4) AS mean_sum_rate_mbps,
       round(min(s.mean_sum_rate_mbps), 4) AS min_sum_rate_mbps,
       round(max(s.mean_sum_rate_mbps), 4) AS max_sum_rate_mbps,
       round(avg(s.genie_fraction), 4) AS genie_fraction,
       round(avg(s.upload_success_rate), 4) AS upload_success_rate
FROM run_summary s
JOIN run_list r USING (run_id)
LEFT JOIN other_keys o USING (run_id)
WHERE r.batch = (SELECT batch FROM latest) AND s.status = 'done' AND s.episodes > 0
GROUP BY series, s.spectrum_policy, s.jammers
ORDER BY series, s.jammers;

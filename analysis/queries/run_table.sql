-- The summary table of the latest finished run (what `cosearch run` prints): one row per
-- run with slot-weighted throughput, upload success, completion and coverage.
-- sqlite3 -header -column DB < analysis/queries/run_table.sql
SELECT run_id, spectrum_policy, search_policy, jammers, episodes,
       round(mean_sum_rate_mbps, 3) AS mean_sum_rate_mbps,
       round(genie_fraction, 4) AS genie_fraction,
       round(upload_success_rate, 4) AS upload_success_rate,
       round(completion_rate, 3) AS completion_rate,
       round(mean_cycles_to_completion, 2) AS mean_cycles_to_completion,
       round(mean_final_coverage, 4) AS mean_final_coverage,
       round(mean_targets_found, 2) AS mean_targets_found,
       round(mean_wrongly_cleared, 2) AS mean_wrongly_cleared
FROM run_summary
WHERE run_id = (SELECT max(run_id) FROM run_summary WHERE status = 'done' AND episodes > 0);

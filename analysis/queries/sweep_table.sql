-- The table of the latest sweep (the latest batch): one row per grid cell and policy pair,
-- over its seeds. The README's sweep table.
-- sqlite3 -header -column DB < analysis/queries/sweep_table.sql
SELECT label, spectrum_policy, search_policy, jammers, runs, episodes,
       round(mean_sum_rate_mbps, 3) AS mean_sum_rate_mbps,
       round(genie_fraction, 4) AS genie_fraction,
       round(upload_success_rate, 4) AS upload_success_rate,
       round(completion_rate, 3) AS completion_rate,
       round(mean_cycles_to_completion, 2) AS mean_cycles_to_completion,
       round(mean_final_coverage, 4) AS mean_final_coverage
FROM sweep_summary
WHERE batch = (SELECT batch FROM run_list
               WHERE kind <> 'train' AND batch IS NOT NULL AND status = 'done'
               ORDER BY run_id DESC LIMIT 1)
ORDER BY spectrum_policy, search_policy, jammers, label;

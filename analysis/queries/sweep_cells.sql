-- Every cell of every sweep batch (the throughput and cycles vs. jammer count figures): one
-- row per batch, grid cell (label) and policy pair, over the cell's seeds, from sweep_summary,
-- with the spread of cycles to completion over the completed episodes from search_steps.
-- Not the batches of training runs (`cosearch train` names a batch too).
-- min/max_sum_rate_mbps are over episodes; genie_sum_rate_mbps = mean / genie_fraction.
-- sqlite3 -header -column DB < analysis/queries/sweep_cells.sql
WITH spread AS (
  SELECT r.batch, r.label, r.spectrum_policy, r.search_policy, r.jammers,
         min(st.cycles_to_completion) AS min_cycles_to_completion,
         max(st.cycles_to_completion) AS max_cycles_to_completion,
         sum(st.completed) AS completed_episodes
  FROM search_steps st JOIN run_list r USING (run_id)
  WHERE r.status = 'done' AND r.batch IS NOT NULL AND r.kind <> 'train'
  GROUP BY r.batch, r.label, r.spectrum_policy, r.search_policy, r.jammers)
SELECT s.batch, s.label, s.spectrum_policy, s.search_policy, s.jammers, s.runs, s.episodes,
       s.mean_sum_rate_mbps, s.min_sum_rate_mbps, s.max_sum_rate_mbps, s.genie_fraction,
       s.mean_sum_rate_mbps / NULLIF(s.genie_fraction, 0) AS genie_sum_rate_mbps,
       s.upload_success_rate, s.completion_rate, s.mean_cycles_to_completion, s.mean_cycles,
       p.min_cycles_to_completion, p.max_cycles_to_completion, p.completed_episodes,
       s.mean_final_coverage, s.first_run_id, s.last_run_id
FROM sweep_summary s
LEFT JOIN spread p ON p.batch IS s.batch AND p.label IS s.label
  AND p.spectrum_policy IS s.spectrum_policy AND p.search_policy IS s.search_policy
  AND p.jammers IS s.jammers
WHERE s.batch IN (SELECT batch FROM run_list WHERE kind <> 'train') AND s.jammers IS NOT NULL
ORDER BY s.last_run_id, s.batch, s.spectrum_policy, s.search_policy, s.label, s.jammers;

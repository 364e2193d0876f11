-- Throughput by spectrum policy over every finished single run (runs of a sweep excluded),
-- split by jammer count: mean sum rate in Mbit/s (slot-weighted), fraction of the genie,
-- upload success, switches per slot. The README's policy table.
-- sqlite3 -header -column DB < analysis/queries/throughput_by_policy.sql
SELECT s.spectrum_policy, s.jammers,
       count(*) AS runs,
       sum(s.episodes) AS episodes,
       round(avg(s.mean_sum_rate_mbps), 3) AS mean_sum_rate_mbps,
       round(avg(s.genie_fraction), 4) AS genie_fraction,
       round(avg(s.upload_success_rate), 4) AS upload_success_rate,
       round(avg(s.switches_per_slot), 4) AS switches_per_slot
FROM run_summary s JOIN run_list r USING (run_id)
WHERE s.status = 'done' AND s.episodes > 0 AND r.batch IS NULL AND r.kind = 'run'
GROUP BY s.spectrum_policy, s.jammers
ORDER BY s.jammers, genie_fraction DESC;

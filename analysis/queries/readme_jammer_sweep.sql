-- README table: per jammer count, each channel policy's mean sum rate (Mbit/s), fraction of
-- the genie's sum rate, upload success and mean search cycles, over every sweep run in the
-- file (make one with the four `cosearch sweep` commands in the README).
-- sqlite3 -header -column DB < analysis/queries/readme_jammer_sweep.sql
SELECT r.jammers,
       round(avg(CASE WHEN r.spectrum_policy = 'random' THEN s.genie_fraction END), 3) AS random,
       round(avg(CASE WHEN r.spectrum_policy = 'fixed' THEN s.genie_fraction END), 3) AS fixed,
       round(avg(CASE WHEN r.spectrum_policy = 'sense-avoid' THEN s.genie_fraction END), 3) AS sense_avoid,
       round(avg(CASE WHEN r.spectrum_policy = 'sweep-predict' THEN s.genie_fraction END), 3) AS sweep_predict,
       round(avg(CASE WHEN r.spectrum_policy = 'genie' THEN s.genie_fraction END), 3) AS genie,
       round(avg(CASE WHEN r.spectrum_policy = 'random' THEN s.mean_sum_rate_mbps END), 2) AS random_mbps,
       round(avg(CASE WHEN r.spectrum_policy = 'sweep-predict' THEN s.mean_sum_rate_mbps END), 2) AS sweep_predict_mbps,
       round(avg(CASE WHEN r.spectrum_policy = 'random' THEN s.upload_success_rate END), 3) AS random_uploads,
       round(avg(CASE WHEN r.spectrum_policy = 'fixed' THEN s.upload_success_rate END), 3) AS fixed_uploads,
       round(avg(CASE WHEN r.spectrum_policy = 'sweep-predict' THEN s.upload_success_rate END), 3) AS sweep_predict_uploads,
       round(avg(CASE WHEN r.spectrum_policy = 'random' THEN s.mean_cycles END), 1) AS random_cycles,
       round(avg(CASE WHEN r.spectrum_policy = 'fixed' THEN s.mean_cycles END), 1) AS fixed_cycles,
       round(avg(CASE WHEN r.spectrum_policy = 'sweep-predict' THEN s.mean_cycles END), 1) AS sweep_predict_cycles
FROM run_summary s JOIN run_list r USING (run_id)
WHERE r.kind = 'sweep' AND s.status = 'done'
GROUP BY r.jammers ORDER BY r.jammers;

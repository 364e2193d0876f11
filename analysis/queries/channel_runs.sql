-- Runs stored at trace = full (the runs that can draw Fig. 8 and Fig. 9), with the channel
-- switch penalty varsigma_0 each ran with: the swept value (run_parameters key
-- radio.switch_penalty) if a sweep set it, else the command-line override in run_list.overrides
-- (`radio.switch_penalty=0`), else NULL (the scenario file's value).
-- sqlite3 -header -column DB < analysis/queries/channel_runs.sql
WITH full_runs AS (
  SELECT DISTINCT run_id FROM slot_choices),
swept AS (
  SELECT run_id, value FROM run_parameters WHERE key = 'radio.switch_penalty'),
ovr AS (
  SELECT run_id, ' ' || coalesce(overrides, '') || ' ' AS o FROM run_list),
tail AS (
  SELECT run_id,
         CASE WHEN instr(o, ' radio.switch_penalty=') > 0
              THEN substr(o, instr(o, ' radio.switch_penalty=') + 22) END AS t
  FROM ovr)
SELECT r.run_id, r.kind, r.batch, r.label, r.spectrum_policy, r.search_policy, r.jammers,
       r.channels, r.slots_per_cycle, r.scenario_path,
       coalesce(s.value, CASE WHEN t.t IS NOT NULL THEN substr(t.t, 1, instr(t.t, ' ') - 1) END)
         AS switch_penalty
FROM full_runs f
JOIN run_list r USING (run_id)
LEFT JOIN swept s USING (run_id)
LEFT JOIN tail t USING (run_id)
WHERE r.status = 'done'
ORDER BY r.run_id;

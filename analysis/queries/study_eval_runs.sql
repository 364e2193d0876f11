-- Every evaluation run of a study, one row each: its section, methods (a baseline's name or
-- the algorithm of a checkpoint, with the checkpoint's learner seed), grid point and the
-- run's summary (fraction of the genie, uploads, switches per slot, cycles, completion).
-- sqlite3 -header -column DB < analysis/queries/study_eval_runs.sql
SELECT c.section, c.spectrum, c.search, c.spectrum_learned, c.search_learned, c.train_seed,
       c.params, c.jammers, c.run_id, c.wall_s, s.episodes, s.genie_fraction,
       s.upload_success_rate, s.switches_per_slot, s.mean_sum_rate_mbps, s.mean_cycles,
       s.completion_rate, s.mean_final_coverage
FROM study_runs c JOIN run_summary s USING (run_id)
WHERE c.kind = 'eval'
ORDER BY c.section, c.spectrum, c.search, c.train_seed, c.run_id;

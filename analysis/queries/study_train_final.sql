-- Where each study training run ended: the mean over its last tenth of episodes (at least
-- one) of the return, the fraction of the genie (spectrum) and the cycles (search), with the
-- cell's wall time.
-- sqlite3 -header -column DB < analysis/queries/study_train_final.sql
WITH n AS (SELECT run_id, max(episode) + 1 AS episodes FROM training_curve GROUP BY run_id)
SELECT c.section, c.task, c.algo, c.seed, c.params, c.run_id, c.wall_s, n.episodes,
       avg(t.reward) AS final_reward, avg(t.genie_fraction) AS final_genie_fraction,
       avg(t.cycles) AS final_cycles
FROM study_runs c JOIN n USING (run_id) JOIN training_curve t USING (run_id)
WHERE c.kind = 'train' AND t.episode >= n.episodes - max(1, n.episodes / 10)
GROUP BY c.cell
ORDER BY c.section, c.algo, c.params, c.seed;

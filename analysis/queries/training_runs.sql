-- The training runs behind Fig. 7 (task spectrum) and Fig. 10 (task search): one row per
-- run, task and algorithm, with the episodes stored and the last episode's reward.
-- sqlite3 -header -column DB < analysis/queries/training_runs.sql
SELECT run_id, seed, label, task, algo, count(*) AS episodes, max(episode) AS last_episode,
       round(avg(reward), 4) AS mean_reward
FROM training_curve
GROUP BY run_id, task, algo
ORDER BY task, algo, run_id;

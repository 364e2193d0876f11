-- docs/STUDIES.md table: the latest training run's curve in blocks of 10 episodes: mean return per
-- step, fraction of the genie's sum rate (spectrum) or cycles and coverage (search).
-- sqlite3 -header -column DB < analysis/queries/readme_training_curve.sql
WITH latest AS (SELECT max(run_id) AS run_id FROM training_curve)
SELECT task, algo, min(episode) || '-' || max(episode) AS episodes,
       round(avg(reward / steps), 4) AS reward_per_step,
       round(avg(genie_fraction), 4) AS genie_fraction,
       round(avg(cycles), 1) AS cycles,
       round(avg(coverage), 4) AS coverage
FROM training_curve WHERE run_id = (SELECT run_id FROM latest)
GROUP BY task, algo, episode / 10 ORDER BY min(episode);

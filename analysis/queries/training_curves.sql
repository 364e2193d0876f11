-- Training curves (Fig. 7 spectrum, Fig. 10 search): reward per episode for each task and
-- algorithm, averaged over the training runs (seeds), with the band min..max over them.
-- sqlite3 -header -column DB < analysis/queries/training_curves.sql
SELECT task, algo, episode,
       count(*) AS runs,
       avg(reward) AS mean_reward,
       min(reward) AS min_reward,
       max(reward) AS max_reward,
       avg(genie_fraction) AS mean_genie_fraction,
       avg(cycles) AS mean_cycles,
       avg(coverage) AS mean_coverage
FROM training_curve
GROUP BY task, algo, episode
ORDER BY task, algo, episode;

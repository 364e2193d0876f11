-- Study training curves (Fig. 7 spectrum, Fig. 10 search, from `cosearch study`): per training
-- section, task, algorithm, grid point (params) and episode, the mean, min and max over seeds
-- of the return, the fraction of the genie (spectrum) and the cycles (search).
-- sqlite3 -header -column DB < analysis/queries/study_training_curves.sql
SELECT section, task, algo, params, episode, seeds, mean_reward, min_reward, max_reward,
       mean_genie_fraction, min_genie_fraction, max_genie_fraction,
       mean_cycles, min_cycles, max_cycles
FROM study_training_curve
ORDER BY section, task, algo, params, episode;

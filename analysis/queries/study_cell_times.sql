-- Wall time of the cells of a study (as the study process measured them: child start to
-- exit) and CPU time (user + system), per section and algorithm.
-- sqlite3 -header -column DB < analysis/queries/study_cell_times.sql
SELECT section, kind, coalesce(algo, '') AS algo, count(*) AS cells,
       round(avg(wall_s), 2) AS mean_s, round(min(wall_s), 2) AS min_s,
       round(max(wall_s), 2) AS max_s, round(sum(wall_s), 2) AS total_s,
       round(avg(cpu_s), 2) AS mean_cpu_s, round(sum(cpu_s), 2) AS total_cpu_s
FROM study_runs
GROUP BY section, kind, algo
ORDER BY kind DESC, section, algo;

-- The table of the single-layout study (single_layout.sh; issue 15 goal 2; docs/STUDIES.md).
-- Per layout seed and policy: the mean cycles over the 20 evaluation episodes (a truncated
-- episode counts its 500), the layout's exact team-tour bound (episode_bounds, the same for
-- every episode of one layout) and their ratio; the goal is ratio <= 1.2. A learned row is
-- named by its checkpoint, CKPT_DIR/layoutL/NAME@SEED.ckpt, its seeds pooled.
WITH
play AS (
  SELECT r.run_id, r.wall_s,
         CAST(substr(r.overrides, instr(r.overrides, 'tpm.layout_seed=') + 16) AS INTEGER) AS layout,
         replace(r.search_policy, rtrim(r.search_policy, replace(r.search_policy, '/', '')), '') AS file
  FROM runs r
  WHERE r.kind = 'run' AND r.status = 'done' AND instr(r.overrides, 'tpm.layout_seed=') > 0),
named AS (
  SELECT run_id, layout,
         CASE WHEN instr(file, '@') > 0 THEN substr(file, 1, instr(file, '@') - 1) ELSE file END AS name,
         CASE WHEN instr(file, '@') > 0
              THEN CAST(substr(file, instr(file, '@') + 1) AS INTEGER) END AS seed
  FROM play),
per_run AS (
  SELECT n.layout, n.name, n.seed, avg(e.cycles) AS mean, avg(e.completed) AS finished,
         avg(b.tour) AS tour
  FROM named n JOIN episodes e USING (run_id)
  LEFT JOIN episode_bounds b ON b.run_id = e.run_id AND b.episode = e.episode
  GROUP BY n.run_id),
train AS (  -- training wall time per row and layout, from the checkpoint each run wrote
  SELECT CAST(substr(r.overrides, instr(r.overrides, 'tpm.layout_seed=') + 16) AS INTEGER) AS layout,
         replace(p.value, rtrim(p.value, replace(p.value, '/', '')), '') AS file, r.wall_s
  FROM runs r JOIN run_params p ON p.run_id = r.run_id AND p.key = 'checkpoint'
  WHERE r.kind = 'train' AND r.status = 'done')
SELECT layout, name AS policy,
       group_concat(seed, ' ') AS seeds,
       printf('%.1f', avg(mean)) AS cycles,
       group_concat(printf('%.1f', mean), ' ') AS per_seed,
       printf('%.2f', avg(finished)) AS finished,
       printf('%.0f', avg(tour)) AS tour_bound,
       printf('%.2f', avg(mean) / avg(tour)) AS over_bound,
       CASE WHEN avg(mean) <= 1.2 * avg(tour) THEN 'yes' ELSE 'no' END AS "<=1.2x",
       (SELECT CAST(round(avg(t.wall_s)) AS INTEGER) FROM train t
        WHERE t.layout = per_run.layout AND substr(t.file, 1, instr(t.file, '@') - 1) = per_run.name)
         AS train_s
FROM per_run
GROUP BY layout, name
ORDER BY layout, avg(mean);

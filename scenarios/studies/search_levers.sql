-- The table of the learned-search lever study (search_levers.sh; docs/STUDIES.md, issue 15).
-- A training run is named by its checkpoint, CKPT_DIR/NAME@SEED.ckpt; its playback is the
-- `cosearch run` whose search policy is that file. Cycles count 500 for a truncated episode.
-- anchor_ce is the anchor's cross-entropy (train_episodes.anchor_loss) late in training.
WITH
base(run_id, kind, path, wall_s) AS (
  SELECT r.run_id, r.kind,
         CASE r.kind WHEN 'train' THEN (SELECT value FROM run_params p
                                        WHERE p.run_id = r.run_id AND p.key = 'checkpoint')
                     ELSE r.search_policy END,
         r.wall_s
  FROM runs r WHERE r.status = 'done'),
named AS (  -- basename, then NAME and SEED around the '@'
  SELECT run_id, kind, wall_s, replace(path, rtrim(path, replace(path, '/', '')), '') AS file
  FROM base),
parts AS (
  SELECT run_id, kind, wall_s,
         CASE WHEN instr(file, '@') > 0 THEN substr(file, 1, instr(file, '@') - 1) ELSE file END AS name,
         CASE WHEN instr(file, '@') > 0
              THEN CAST(substr(file, instr(file, '@') + 1, length(file) - instr(file, '@') - 5) AS INTEGER) END AS seed
  FROM named),
curve AS (
  SELECT p.name, p.seed, t.episode / 100 AS block, avg(t.cycles) AS cycles
  FROM parts p JOIN train_episodes t USING (run_id) WHERE p.kind = 'train'
  GROUP BY p.name, p.seed, block),
train AS (
  SELECT name, seed, wall_s FROM parts WHERE kind = 'train'),
anchor AS (  -- the anchor's cross-entropy over each run's last 100 episodes, seeds pooled
  SELECT p.name, avg(t.anchor_loss) AS loss
  FROM parts p JOIN train_episodes t USING (run_id)
  WHERE p.kind = 'train' AND t.episode >= (SELECT max(u.episode) - 99 FROM train_episodes u
                                           WHERE u.run_id = t.run_id)
  GROUP BY p.name),
ranked AS (  -- every playback episode of a row, all seeds pooled, in order of cycles
  SELECT p.name, e.cycles, row_number() OVER (PARTITION BY p.name ORDER BY e.cycles) AS k,
         count(*) OVER (PARTITION BY p.name) AS n
  FROM parts p JOIN episodes e USING (run_id) WHERE p.kind = 'run'),
quantiles AS (  -- nearest-rank median and p90
  SELECT name, min(CASE WHEN k >= (n + 1) / 2 THEN cycles END) AS median,
         min(CASE WHEN k * 10 >= n * 9 THEN cycles END) AS p90
  FROM ranked GROUP BY name),
play AS (
  SELECT p.name, p.seed, avg(e.cycles) AS mean, avg(e.completed) AS finished,
         avg(e.targets_found) AS found, avg(e.wrongly_cleared) AS wrong
  FROM parts p JOIN episodes e USING (run_id) WHERE p.kind = 'run'
  GROUP BY p.name, p.seed)
SELECT pl.name AS row,
       group_concat(pl.seed, ' ') AS seeds,
       (SELECT CAST(round(avg(cycles)) AS INTEGER) FROM curve c WHERE c.name = pl.name AND block = 0) AS "0-99",
       (SELECT CAST(round(avg(cycles)) AS INTEGER) FROM curve c WHERE c.name = pl.name AND block = 1) AS "100-199",
       (SELECT CAST(round(avg(cycles)) AS INTEGER) FROM curve c WHERE c.name = pl.name AND block = 2) AS "200-299",
       (SELECT CAST(round(avg(cycles)) AS INTEGER) FROM curve c WHERE c.name = pl.name AND block = 9) AS "900-999",
       printf('%.1f', avg(pl.mean)) AS playback,
       group_concat(printf('%.1f', pl.mean), ' ') AS per_seed,
       (SELECT median FROM quantiles q WHERE q.name = pl.name) AS median,
       (SELECT p90 FROM quantiles q WHERE q.name = pl.name) AS p90,
       printf('%.2f', avg(pl.finished)) AS finished,
       printf('%.1f', avg(pl.found)) AS found,
       printf('%.2f', avg(pl.wrong)) AS wrong,
       (SELECT CAST(round(avg(wall_s)) AS INTEGER) FROM train t WHERE t.name = pl.name) AS train_s,
       -- NULL without an anchor (and in databases of schema version 1)
       (SELECT printf('%.2f', loss) FROM anchor a WHERE a.name = pl.name AND loss IS NOT NULL) AS anchor_ce
FROM play pl
GROUP BY pl.name
ORDER BY max(pl.seed IS NOT NULL), avg(pl.mean);

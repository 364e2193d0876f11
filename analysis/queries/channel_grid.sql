-- The channel grid of Fig. 8: for the first four slots of the first episode of the latest
-- run stored at trace = full, every channel that a UAV chose (kind 'uav', who = the UAV) or
-- a jammer occupied (kind 'jammer', who = how many jammers). Every other channel of the
-- `channels` was free.
-- sqlite3 -header -column DB < analysis/queries/channel_grid.sql
WITH target AS (
  SELECT run_id, min(episode) AS episode FROM slot_choices
  WHERE run_id = (SELECT max(run_id) FROM slot_choices)
  GROUP BY run_id),
cells AS (
  SELECT s.run_id, s.episode, s.slot_index, s.channel, 'uav' AS kind, s.uav AS who,
         s.jammed, s.collided, s.rate_mbps
  FROM slot_choices s JOIN target t USING (run_id, episode)
  UNION ALL
  SELECT j.run_id, j.episode, j.slot_index, j.channel, 'jammer', j.jammers, 1, NULL, NULL
  FROM jammed_channels j JOIN target t USING (run_id, episode))
SELECT c.run_id, c.episode, c.slot_index, c.channel, c.kind, c.who, c.jammed, c.collided,
       c.rate_mbps, r.channels
FROM cells c JOIN run_list r USING (run_id)
WHERE c.slot_index < (SELECT min(slot_index) FROM cells) + 4
ORDER BY c.slot_index, c.channel, c.kind, c.who;

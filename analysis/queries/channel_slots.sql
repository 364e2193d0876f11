-- Channel occupancy behind Fig. 8 (first four slots) and Fig. 9 (first 18 slots): for every
-- run stored at trace = full, the first 18 slots of its first episode, one row per UAV choice
-- (kind 'uav', who = the UAV, with jammed/collided/switched) and one per jammed channel
-- (kind 'jammer', who = how many jammers were on it). Channels with no row were free.
-- sqlite3 -header -column DB < analysis/queries/channel_slots.sql
WITH firsts AS (
  SELECT run_id, min(episode) AS episode FROM slot_choices GROUP BY run_id),
starts AS (
  SELECT s.run_id, s.episode, min(s.slot_index) AS first_slot
  FROM slot_choices s JOIN firsts USING (run_id, episode)
  GROUP BY s.run_id, s.episode)
SELECT s.run_id, s.episode, s.slot_index - st.first_slot AS slot, s.cycle, s.slot AS cycle_slot,
       'uav' AS kind, s.uav AS who, s.channel, s.jammed, s.collided, s.switched, s.rate_mbps
FROM slot_choices s JOIN starts st USING (run_id, episode)
WHERE s.slot_index < st.first_slot + 18
UNION ALL
SELECT j.run_id, j.episode, j.slot_index - st.first_slot, j.cycle, j.slot,
       'jammer', j.jammers, j.channel, 1, NULL, NULL, NULL
FROM jammed_channels j JOIN starts st USING (run_id, episode)
WHERE j.slot_index >= st.first_slot AND j.slot_index < st.first_slot + 18
ORDER BY 1, 3, 6, 7, 8;

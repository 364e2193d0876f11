-- Channel choices over 18 slots (Fig. 9): for every run stored at trace = full, the channel
-- of each UAV in the first 18 slots of its first episode, with switches. Runs that differ
-- only in the switch penalty (learning.varsigma) are told apart by label and run_parameters.
-- sqlite3 -header -column DB < analysis/queries/channel_choices.sql
WITH firsts AS (
  SELECT run_id, min(episode) AS episode, min(slot_index) AS first_slot
  FROM slot_choices GROUP BY run_id)
SELECT s.run_id, r.label, r.spectrum_policy, s.slot_index, s.uav, s.channel, s.switched,
       s.jammed, s.collided
FROM slot_choices s
JOIN firsts f ON f.run_id = s.run_id AND f.episode = s.episode
JOIN run_list r ON r.run_id = s.run_id
WHERE s.slot_index < f.first_slot + 18
ORDER BY s.run_id, s.slot_index, s.uav;

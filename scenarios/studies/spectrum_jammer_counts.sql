-- The fraction of the genie's sum rate (slot-weighted over each policy's runs) per jammer
-- count, one column per spectrum policy: spectrum_jammer_counts.sh's table.
SELECT jammers,
       printf('%.4f', sum(CASE WHEN spectrum_policy = 'sweep-predict' THEN rate END) / sum(CASE WHEN spectrum_policy = 'sweep-predict' THEN genie END)) AS "sweep-predict",
       printf('%.4f', sum(CASE WHEN spectrum_policy = './mix@1.ckpt' THEN rate END) / sum(CASE WHEN spectrum_policy = './mix@1.ckpt' THEN genie END)) AS "0-6, seed 1",
       printf('%.4f', sum(CASE WHEN spectrum_policy = './mix@2.ckpt' THEN rate END) / sum(CASE WHEN spectrum_policy = './mix@2.ckpt' THEN genie END)) AS "0-6, seed 2",
       printf('%.4f', sum(CASE WHEN spectrum_policy = './three@1.ckpt' THEN rate END) / sum(CASE WHEN spectrum_policy = './three@1.ckpt' THEN genie END)) AS "3 only, seed 1",
       printf('%.4f', sum(CASE WHEN spectrum_policy = './three@2.ckpt' THEN rate END) / sum(CASE WHEN spectrum_policy = './three@2.ckpt' THEN genie END)) AS "3 only, seed 2",
       printf('%.4f', sum(CASE WHEN spectrum_policy = './mix2000@1.ckpt' THEN rate END) / sum(CASE WHEN spectrum_policy = './mix2000@1.ckpt' THEN genie END)) AS "0-6 x 2000, seed 1",
       printf('%.4f', sum(CASE WHEN spectrum_policy = './mix2000@2.ckpt' THEN rate END) / sum(CASE WHEN spectrum_policy = './mix2000@2.ckpt' THEN genie END)) AS "0-6 x 2000, seed 2"
FROM (SELECT r.spectrum_policy, r.jammers, e.mean_sum_rate_bps * e.slots AS rate,
             e.genie_sum_rate_bps * e.slots AS genie
      FROM runs r JOIN episodes e USING (run_id) WHERE r.status = 'done')
GROUP BY jammers ORDER BY jammers;

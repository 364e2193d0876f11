-- spectrum_jammer_counts.sh's table: the fraction of the genie's sum rate per jammer count
-- (slot-weighted over each policy's runs), sweep-predict beside each trained family (the
-- checkpoint ./FAMILY@SEED.ckpt): the mean over its seeds and its worst seed.
WITH per_policy AS (
  SELECT r.spectrum_policy AS policy, r.jammers,
         sum(e.mean_sum_rate_bps * e.slots) / sum(e.genie_sum_rate_bps * e.slots) AS fraction
  FROM runs r JOIN episodes e USING (run_id) WHERE r.status = 'done'
  GROUP BY r.spectrum_policy, r.jammers),
named AS (
  SELECT jammers, fraction,
         CASE WHEN instr(policy, '@') > 0 THEN substr(policy, 3, instr(policy, '@') - 3)
              ELSE policy END AS family
  FROM per_policy),
family AS (
  SELECT jammers, family, avg(fraction) AS mean, min(fraction) AS worst, count(*) AS seeds
  FROM named GROUP BY jammers, family)
SELECT jammers,
       printf('%.4f', max(CASE family WHEN 'sweep-predict' THEN mean END)) AS "sweep-predict",
       printf('%.4f / %.4f', max(CASE family WHEN 'mix' THEN mean END),
              max(CASE family WHEN 'mix' THEN worst END)) AS "0-6 x 1000: mean / worst",
       printf('%.4f / %.4f', max(CASE family WHEN 'mix2000' THEN mean END),
              max(CASE family WHEN 'mix2000' THEN worst END)) AS "0-6 x 2000: mean / worst",
       printf('%.4f / %.4f', max(CASE family WHEN 'mix4000' THEN mean END),
              max(CASE family WHEN 'mix4000' THEN worst END)) AS "0-6 x 4000: mean / worst",
       printf('%.4f / %.4f', max(CASE family WHEN 'three' THEN mean END),
              max(CASE family WHEN 'three' THEN worst END)) AS "3 x 1000: mean / worst",
       max(CASE family WHEN 'mix' THEN seeds END) AS seeds
FROM family GROUP BY jammers ORDER BY jammers;

#!/usr/bin/env bash
# The shipped policies (scenarios/policies/README.md) load and play as documented: the
# spectrum policy at 0.99 of the genie or more over 5 episodes of seed 1000 (documented:
# 0.9999), the one trained on every jammer count as below, the small-scenario search policy finishing all 100 held-out layouts in at most
# 17.0 cycles on average (documented: 15.76; lawnmower takes 17.7), the paper-scenario search
# policy as below; all are policy files of `cosearch export` that name their training run,
# and an export plays as its checkpoint.
set -euo pipefail
bin=$1 src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
"$bin" run "$src/scenarios/paper.ini" --spectrum "$src/scenarios/policies/spectrum-mappo.ckpt" \
  --search greedy --episodes 5 --seed 1000 --trace summary --db p.db --quiet > /dev/null
"$bin" run "$src/scenarios/small_search.ini" \
  --search "$src/scenarios/policies/small-search-mappo.ckpt" --spectrum perfect \
  --episodes 100 --seed 1000 --trace summary --db p.db --quiet > /dev/null
read -r genie < <(sqlite3 p.db \
  "SELECT sum(mean_sum_rate_bps * slots) / sum(genie_sum_rate_bps * slots) FROM episodes WHERE run_id = 1")
read -r cycles finished < <(sqlite3 -separator ' ' p.db \
  "SELECT avg(cycles), avg(completed) FROM episodes WHERE run_id = 2")
echo "spectrum-mappo.ckpt: $genie of the genie; small-search-mappo.ckpt: $cycles cycles, finished $finished"
awk -v g="$genie" -v c="$cycles" -v f="$finished" 'BEGIN { exit !(g >= 0.99 && f == 1 && c <= 17.0) }' ||
  { echo "FAIL: want >= 0.99 of the genie and all layouts finished in <= 17.0 cycles" >&2; exit 1; }
# The paper-scenario search policy (MAPPO with imitation of tour, binary16 weights) finishes
# the first 20 held-out layouts in at most 55 cycles on average (documented: 50.1 there,
# 50.01 over all 100; greedy takes 50.3 on these 20).
"$bin" run "$src/scenarios/paper.ini" \
  --search "$src/scenarios/policies/paper-search-mappo-imitation.ckpt" --spectrum perfect \
  --episodes 20 --seed 1000 --trace summary --db p.db --quiet > /dev/null
read -r pcycles pfinished < <(sqlite3 -separator ' ' p.db \
  "SELECT avg(cycles), avg(completed) FROM episodes WHERE run_id = 3")
echo "paper-search-mappo-imitation.ckpt: $pcycles cycles, finished $pfinished"
awk -v c="$pcycles" -v f="$pfinished" 'BEGIN { exit !(f == 1 && c <= 55.0) }' ||
  { echo "FAIL: want all 20 layouts finished in <= 55.0 cycles" >&2; exit 1; }
# The channel policy trained on every jammer count 0-6 keeps at least 0.995 of the genie over
# 5 episodes of seed 1000 at 6 jammers (documented: 0.9982; sweep-predict 0.9966 and
# spectrum-mappo.ckpt, trained at 3 only, 0.9800 on the same episodes).
"$bin" run "$src/scenarios/paper.ini" \
  --spectrum "$src/scenarios/policies/spectrum-mappo-jammers0-6.ckpt" --jammer.count=6 \
  --search greedy --episodes 5 --seed 1000 --trace summary --db p.db --quiet > /dev/null
read -r genie6 < <(sqlite3 p.db \
  "SELECT sum(mean_sum_rate_bps * slots) / sum(genie_sum_rate_bps * slots) FROM episodes WHERE run_id = 4")
echo "spectrum-mappo-jammers0-6.ckpt at 6 jammers: $genie6 of the genie"
awk -v g="$genie6" 'BEGIN { exit !(g >= 0.995) }' ||
  { echo "FAIL: want >= 0.995 of the genie at 6 jammers" >&2; exit 1; }
# Each shipped file is a policy file that names the training run behind it.
for f in spectrum-mappo.ckpt spectrum-mappo-jammers0-6.ckpt small-search-mappo.ckpt \
  paper-search-mappo-imitation.ckpt; do
  "$bin" export "$src/scenarios/policies/$f" --show > show.txt
  grep -q '^trained by: cosearch train ' show.txt ||
    { echo "FAIL: $f names no training command:" >&2; cat show.txt >&2; exit 1; }
done
# `cosearch export` of a fresh checkpoint: the policy file records the run from the database
# and plays the same episodes as the checkpoint.
"$bin" train search "$src/scenarios/small_search.ini" --algo mappo --episodes 20 --seed 5 \
  --trace-store none --db t.db --out fresh.ckpt --quiet > /dev/null
"$bin" export fresh.ckpt --db t.db --note "cli_policies" --out fresh.policy.ckpt 2> /dev/null
"$bin" export fresh.policy.ckpt --show > show.txt
grep -qF 'trained by: cosearch train search' show.txt && grep -qF -- '--episodes 20 --seed 5' show.txt &&
  grep -qF 'note: cli_policies' show.txt || { echo "FAIL: provenance:" >&2; cat show.txt >&2; exit 1; }
for f in fresh.ckpt fresh.policy.ckpt; do
  "$bin" run "$src/scenarios/small_search.ini" --search "./$f" --spectrum perfect --episodes 5 \
    --seed 1000 --trace summary --db e.db --quiet > /dev/null
done
same=$(sqlite3 e.db "SELECT count(*) FROM episodes a JOIN episodes b ON a.episode = b.episode
  AND a.run_id = 1 AND b.run_id = 2 WHERE a.cycles = b.cycles AND a.targets_found = b.targets_found")
[[ "$same" == 5 ]] || { echo "FAIL: the policy file played $same of 5 episodes as the checkpoint" >&2; exit 1; }
"$bin" export fresh.policy.ckpt --out again.ckpt 2> err.txt && { echo "FAIL: re-exported a policy file" >&2; exit 1; }
grep -q "expected section 'cosearch-learner'" err.txt || { cat err.txt >&2; exit 1; }
echo "export: provenance recorded, 5 of 5 episodes played alike"

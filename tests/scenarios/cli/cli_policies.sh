#!/usr/bin/env bash
# The shipped policies (scenarios/policies/README.md) load and play as documented: the
# spectrum policy at 0.99 of the genie or more over 5 episodes of seed 1000 (documented:
# 0.9999), the small-scenario search policy finishing all 100 held-out layouts in at most
# 17.0 cycles on average (documented: 15.76; lawnmower takes 17.7).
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

#!/usr/bin/env bash
# The learned-search regression (issue 15): MAPPO trained 1000 episodes on the small search
# scenario (scenarios/small_search.ini: 10 x 10 grid, 2 UAVs, 3 targets) must learn to
# search. Its greedy playback on the 100 held-out layouts of seed 1000 must finish every
# layout within the 200-cycle limit and need at most 25 cycles on average.
#
# Where 25 comes from (docs/STUDIES.md, "Learned search"): on those 100 layouts the greedy
# heuristic takes 13.5 cycles, lawnmower 17.7, and an actor trained for 2 episodes truncates
# at 200 on 41-98 % of them; the 1000-episode baseline played back in 18.1 and 17.6 for seeds
# 11 and 12, and in 20.5 for seed 11 at revision 82c3f60 (whose learner draws from named
# streams). 25 leaves room for another instruction set's weights (docs/RELIABILITY.md); a
# learner that stops learning fails.
set -euo pipefail
bin=$1 src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
"$bin" train search "$src/scenarios/small_search.ini" --algo mappo --episodes 1000 --seed 11 \
  --threads 1 --trace-store memory --db t.db --out s.ckpt --quiet
"$bin" run "$src/scenarios/small_search.ini" --search ./s.ckpt --spectrum perfect \
  --episodes 100 --seed 1000 --trace summary --db r.db --quiet > /dev/null
read -r mean finished < <(sqlite3 -separator ' ' r.db \
  'SELECT avg(cycles), avg(completed) FROM episodes')
echo "learned search, 100 held-out layouts: mean $mean cycles, finished $finished"
awk -v m="$mean" -v f="$finished" 'BEGIN { exit !(f == 1 && m <= 25) }' ||
  { echo "FAIL: want every layout finished and a mean <= 25 cycles" >&2; exit 1; }

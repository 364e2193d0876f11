#!/usr/bin/env bash
# `cosearch sweep` over jammer counts: one run per cell and seed, committed separately, and a
# table per cell. Throughput falls with the jammer count for random channels and holds near
# the genie for sweep-predict.
set -euo pipefail
bin=$1 src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
for p in random sweep-predict; do
  "$bin" sweep "$src/scenarios/paper.ini" --grid jammer.count=0,3,6 --seeds 2 --jobs 2 \
    --spectrum $p --search greedy --run.max_cycles=60 --db "$tmp/s.db" --quiet --json > "$tmp/$p.json"
done
test "$(sqlite3 "$tmp/s.db" "select count(*) from runs where kind = 'sweep' and status = 'done'")" = 12
python3 - "$tmp" <<'PY'
import json, sys
tmp = sys.argv[1]
def load(p):
    return {r["cell"]: r for r in map(json.loads, open(f"{tmp}/{p}.json"))}
rnd, sp = load("random"), load("sweep-predict")
g = [rnd[f"jammer.count={n}"]["genie_fraction"] for n in (0, 3, 6)]
assert g[0] > g[1] > g[2], g
s = [sp[f"jammer.count={n}"]["genie_fraction"] for n in (0, 3, 6)]
assert min(s) > 0.95, s  # near the genie: 0.96 measured with 6 jammers
print("random:", g, "sweep-predict:", s)
PY

#!/usr/bin/env bash
# `cosearch run` prints a table, and the throughput and search_steps views return rows that
# agree with it (the issue's first check, exactly as a user would type it).
set -euo pipefail
bin=$1 src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
"$bin" run "$src/scenarios/paper.ini" --spectrum sweep-predict --search greedy --episodes 5 \
  --db a.db --quiet > table.txt
cat table.txt
grep -q '^mean ' table.txt
"$bin" run "$src/scenarios/paper.ini" --spectrum sweep-predict --search greedy --episodes 5 \
  --db b.db --quiet --json > rows.json
# Printed per-episode throughput and cycles, from the JSON rows (the same numbers as the table).
python3 - "$tmp" <<'PY'
import json, sqlite3, sys
tmp = sys.argv[1]
rows = [json.loads(l) for l in open(f"{tmp}/rows.json")]
eps = [r for r in rows if r["episode"] != "mean"]
assert len(eps) == 5, eps
db = sqlite3.connect(f"{tmp}/b.db")
thr = db.execute("select episode, mean_sum_rate_mbps, genie_fraction, upload_success_rate "
                 "from throughput order by episode").fetchall()
steps = db.execute("select episode, cycles_to_completion, cycles, final_coverage "
                   "from search_steps order by episode").fetchall()
assert len(thr) == 5 and len(steps) == 5
for r, t, s in zip(eps, thr, steps):
    assert r["episode"] == t[0] == s[0]
    assert abs(r["throughput_mbps"] - t[1]) < 1e-12, (r, t)
    assert abs(r["genie_fraction"] - t[2]) < 1e-12, (r, t)
    assert abs(r["upload_success"] - t[3]) < 1e-12, (r, t)
    assert r["cycles"] == s[2] and (s[1] is None or s[1] == s[2]), (r, s)
    assert abs(r["coverage"] - s[3]) < 1e-12
print("views agree with the printed rows:", len(eps), "episodes")
PY
# The same table, read back as a user without the sqlite3 shell would.
"$bin" query a.db throughput > view.txt
test "$(wc -l < view.txt)" -ge 7
# --bounds: each episode's tour bound beside its cycles, the same numbers as episode_bounds,
# and cycles_over_tour = cycles / tour (the mean row: total cycles over total bound).
"$bin" run "$src/scenarios/paper.ini" --spectrum perfect --search greedy --episodes 3 \
  --db c.db --quiet --json --bounds > bounds.json
python3 - "$tmp" <<'PY'
import json, sqlite3, sys
tmp = sys.argv[1]
rows = [json.loads(l) for l in open(f"{tmp}/bounds.json")]
eps = [r for r in rows if r["episode"] != "mean"]
mean = [r for r in rows if r["episode"] == "mean"][0]
db = sqlite3.connect(f"{tmp}/c.db")
b = db.execute("select episode, tour, best, confirmation from episode_bounds order by episode").fetchall()
assert len(eps) == 3 and len(b) == 3, (eps, b)
for r, (e, tour, best, confirmation) in zip(eps, b):
    assert r["episode"] == e and r["tour_bound"] == tour, (r, tour)
    assert abs(r["cycles_over_tour"] - r["cycles"] / tour) < 1e-12
    assert confirmation == 15 and best >= tour >= 15, (tour, best)
assert abs(mean["cycles_over_tour"] - sum(r["cycles"] for r in eps) / sum(x[1] for x in b)) < 1e-12
print("bounds agree with episode_bounds:", [x[1] for x in b])
PY
# Without --bounds nothing is computed or stored.
python3 -c "import sqlite3, sys; assert sqlite3.connect(sys.argv[1]).execute('select count(*) from episode_bounds').fetchone()[0] == 0" a.db

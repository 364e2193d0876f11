#!/usr/bin/env bash
# The same command twice with the same seed gives identical rows in every table except the
# times; another seed gives different rows.
set -euo pipefail
bin=$1 src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
run() { "$bin" run "$src/scenarios/paper.ini" --episodes 2 --trace full --quiet --db "$tmp/$1.db" "${@:2}" > /dev/null; }
dump() {
  # Every table but runs (times, paths); run_id is 1 in each fresh file.
  for t in run_params episodes cycles uav_cycles targets tpm slots jammer_slots events event_types; do
    echo "== $t"
    sqlite3 -csv "$tmp/$1.db" "select * from $t order by 1,2,3,4,5" | grep -v '^$' || true
  done
  sqlite3 -csv "$tmp/$1.db" "select seed, spectrum_policy, search_policy, episodes, trace_level, scenario_text from runs"
}
run a --seed 5
run b --seed 5
run c --seed 6
dump a > "$tmp/a.txt"; dump b > "$tmp/b.txt"; dump c > "$tmp/c.txt"
lines=$(wc -l < "$tmp/a.txt")
test "$lines" -gt 10000   # slots, events and maps are all there
cmp "$tmp/a.txt" "$tmp/b.txt"
if cmp -s "$tmp/a.txt" "$tmp/c.txt"; then echo "seed 6 gave the same rows as seed 5" >&2; exit 1; fi
echo "same seed: identical $lines lines; other seed: different"

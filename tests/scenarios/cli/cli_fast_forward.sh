#!/usr/bin/env bash
# Sweeping jammers fast-forwarded between upload windows (jammer.fast_forward = true, the
# default) store exactly the slot rows, jammer rows, cycles and episode figures of the
# hop-by-hop reference (false), with far fewer kernel events; only the event log and the
# fingerprint differ. Also with hops inside the slots (dwell 1.3 slots, offset 0.5).
set -euo pipefail
bin=$1 src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
run() {
  "$bin" run "$src/scenarios/paper.ini" --episodes 2 --trace full --quiet --db "$tmp/$1.db" \
    "${@:2}" > /dev/null
}
dump() {
  for t in episodes cycles uav_cycles targets tpm slots jammer_slots; do
    echo "== $t"
    sqlite3 -csv "$tmp/$1.db" "select * from $t order by 1,2,3,4,5" | grep -v '^$' || true
  done
}
events() { sqlite3 "$tmp/$1.db" "select count(*) from events"; }
for shape in paper split; do
  rm -f "$tmp"/*.db
  extra=()
  if [ "$shape" = split ]; then extra=(--jammer.dwell_slots=1.3 --jammer.hop_offset_slots=0.5); fi
  run ff "${extra[@]}"
  run hop "${extra[@]}" --jammer.fast_forward=false
  dump ff > "$tmp/ff.txt"; dump hop > "$tmp/hop.txt"
  slots=$(sqlite3 "$tmp/ff.db" "select count(*) from slots")
  test "$slots" -gt 1000
  cmp "$tmp/ff.txt" "$tmp/hop.txt"
  e_ff=$(events ff) e_hop=$(events hop)
  test $((e_ff * 3)) -lt "$e_hop"
  echo "$shape: $slots slot rows identical; events $e_hop hop by hop, $e_ff fast-forwarded"
done

#!/usr/bin/env bash
# `cosearch bench des --ns3`. Built with ns-3 (MODE=ns3): every ns-3 case and ratio is printed
# with a positive value, next to the unchanged kernel and std_pq cases. Built without
# (MODE=no-ns3): one clear error naming libns3-dev and how to rebuild, exit 2, nothing on stdout.
set -uo pipefail
bin=$1 mode=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
"$bin" bench des 1000 --quick --ns3 --json > "$tmp/out.json" 2> "$tmp/err.txt"; rc=$?
if [ "$mode" = no-ns3 ]; then
  fail=0
  [ $rc -eq 2 ] || { echo "FAIL: exit $rc, want 2"; fail=1; }
  [ ! -s "$tmp/out.json" ] || { echo "FAIL: stdout not empty:"; cat "$tmp/out.json"; fail=1; }
  for want in "built without ns-3" "apt-get install libns3-dev" "-DCOSEARCH_NS3=ON"; do
    grep -qF -- "$want" "$tmp/err.txt" || { echo "FAIL: stderr lacks '$want'"; fail=1; }
  done
  cat "$tmp/err.txt"
  exit $fail
fi
[ $rc -eq 0 ] || { echo "FAIL: exit $rc"; cat "$tmp/err.txt"; exit 1; }
python3 - "$tmp/out.json" <<'PY'
import json, sys
rows = [json.loads(line) for line in open(sys.argv[1])]
got = {(r["case"], r["metric"]): r["value"] for r in rows}
assert all(r["bench"] == "des" for r in rows), rows
want = []
for case in ("kernel", "std_pq", "ns3_heap", "ns3_priority_queue", "ns3_map"):
    want += [(f"{case}/1000", "events_per_s"), (f"{case}/1000", "events_per_cpu_s")]
want += [("ratio/1000", "kernel_over_std_pq")]
want += [("ratio_ns3/1000", f"kernel_over_ns3_{s}") for s in ("heap", "priority_queue", "map")]
missing = [w for w in want if w not in got]
assert not missing, f"missing cases: {missing}"
bad = {w: got[w] for w in want if not got[w] > 0}
assert not bad, f"not positive: {bad}"
assert len(rows) == len(want), f"unexpected rows: {set(got) - set(want)}"
for w in want:
    print(f"ok {w[0]} {w[1]} = {got[w]:.4g}")
PY

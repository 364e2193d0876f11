#!/usr/bin/env bash
# `cosearch train ... --view 0` (issue 19): each checkpoint the trainer writes is played once,
# greedily, into the live view. After training the server keeps serving until SIGINT (exit
# 0). Through the WebSocket protocol the page uses, the view must hold one episode per
# checkpoint, and its last one (the final checkpoint's) must be the episode that `cosearch run
# --search CKPT` plays with the same index: the same number of cycles and final coverage.
set -euo pipefail
bin=$1 src=$2
tmp=$(mktemp -d)
pid=""
cleanup() {
  if [ -n "$pid" ]; then kill -INT "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
cd "$tmp"
"$bin" train search "$src/scenarios/small_search.ini" --episodes 30 --save-every 10 --seed 3 \
  --trace-store memory --db t.db --out s.ckpt --quiet --view 0 > out.txt 2> err.txt &
pid=$!
for _ in $(seq 1 600); do
  grep -q "still serving" err.txt 2>/dev/null && break
  kill -0 "$pid" 2>/dev/null || { cat err.txt >&2; echo "FAIL: train --view exited early" >&2; exit 1; }
  sleep 0.1
done
grep -q "still serving" err.txt || { cat err.txt >&2; echo "FAIL: no 'still serving'" >&2; exit 1; }
port=$(grep -oE '127\.0\.0\.1:[0-9]+' err.txt | head -1 | cut -d: -f2)
played=$(grep -oE '[0-9]+ episodes played' err.txt | grep -oE '^[0-9]+')
# Saves after episodes 10 and 20 are each played at the next episode's end; the save at 30
# and the final checkpoint come after the last episode, so the final one is played once.
[ "$played" = 3 ] || { cat err.txt >&2; echo "FAIL: $played episodes played, want 3" >&2; exit 1; }
last=$((played - 1))
read -r cycles coverage < <(python3 - "$src" "$port" "$last" <<'PY'
import json, sys
sys.path.insert(0, sys.argv[1] + "/tests/scenarios/view")
from wsclient import WsClient
port, last = int(sys.argv[2]), int(sys.argv[3])
c = WsClient(port)
c.send("runs")
runs = c.recv_json()
assert runs["live"] and runs["episodes"] == last + 1, runs
c.send(f"open 1 {last}")
h = c.recv_json()
assert h["type"] == "header" and h["complete"], h
c.send(f"frames {h['cycles']} 1")
f = json.loads(c.recv())["frames"][-1]
assert f["c"] == h["cycles"], (f, h["cycles"])
print(h["cycles"], "%.6f" % f["cov"])
PY
)
"$bin" run "$src/scenarios/small_search.ini" --search ./s.ckpt --spectrum perfect \
  --episodes "$played" --trace cycles --db r.db --quiet > /dev/null
read -r want_cycles want_coverage < <(sqlite3 -separator ' ' r.db \
  "SELECT cycles, printf('%.6f', final_coverage) FROM episodes WHERE episode = $last")
echo "train --view: $played episodes; the last: $cycles cycles, coverage $coverage;" \
  "cosearch run: $want_cycles cycles, coverage $want_coverage"
[ "$cycles" = "$want_cycles" ] || { echo "FAIL: cycles differ" >&2; exit 1; }
[ "$coverage" = "$want_coverage" ] || { echo "FAIL: coverage differs" >&2; exit 1; }
kill -INT "$pid"
status=0
wait "$pid" || status=$?
pid=""
[ "$status" = 0 ] || { echo "FAIL: train --view exited $status after SIGINT" >&2; exit 1; }
echo PASS

#!/usr/bin/env bash
# A run killed mid-way (SIGKILL: no chance to clean up) leaves no partial run, and the file
# passes PRAGMA integrity_check; a run interrupted with SIGINT is recorded as 'interrupted'
# with no rows. A finished run before them is untouched. Training interrupted keeps its curve.
set -euo pipefail
bin=$1 src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
db=$tmp/k.db
"$bin" run "$src/scenarios/paper.ini" --episodes 1 --quiet --db "$db" > /dev/null
before=$(sqlite3 "$db" "select count(*) from episodes")
"$bin" run "$src/scenarios/paper.ini" --episodes 100000 --trace full --quiet --db "$db" > /dev/null 2>&1 &
pid=$!
sleep 2
kill -KILL $pid
wait $pid 2>/dev/null || true
test "$(sqlite3 "$db" 'pragma integrity_check')" = ok
test "$(sqlite3 "$db" 'select count(*) from runs')" = 1
test "$(sqlite3 "$db" 'select count(*) from episodes')" = "$before"
test "$(sqlite3 "$db" 'select count(*) from slots')" = 0
echo "SIGKILL: no partial run, integrity ok"
"$bin" run "$src/scenarios/paper.ini" --episodes 100000 --quiet --db "$db" > /dev/null 2>&1 &
pid=$!
sleep 2
kill -INT $pid
rc=0; wait $pid || rc=$?
test $rc -eq 130
test "$(sqlite3 "$db" "select status from runs where run_id = 2")" = interrupted
test "$(sqlite3 "$db" 'select count(*) from episodes where run_id = 2')" = 0
test "$(sqlite3 "$db" 'pragma integrity_check')" = ok
echo "SIGINT: recorded as interrupted, no rows"
# Training interrupted with SIGINT stops after the update in hand: exit 130, the checkpoint
# written and playable, the curve so far kept under status 'interrupted'.
"$bin" train spectrum "$src/scenarios/paper.ini" --episodes 100000 --slots 50 --json --quiet \
  --db "$db" --out "$tmp/i.ckpt" > "$tmp/i.json" 2> "$tmp/i.err" &
pid=$!
for _ in $(seq 100); do test -s "$tmp/i.json" && break; sleep 0.1; done
kill -INT $pid
rc=0; wait $pid || rc=$?
test $rc -eq 130
grep -q 'interrupted: ' "$tmp/i.err"
run=$(sqlite3 "$db" "select max(run_id) from runs")
test "$(sqlite3 "$db" "select status from runs where run_id = $run")" = interrupted
rows=$(sqlite3 "$db" "select count(*) from train_episodes where run_id = $run")
test "$rows" -ge 1 && test "$rows" -eq "$(wc -l < "$tmp/i.json")"
"$bin" run "$src/scenarios/paper.ini" --spectrum "$tmp/i.ckpt" --episodes 1 --quiet --db "$db" > /dev/null
echo "SIGINT in training: $rows episodes kept as interrupted, checkpoint plays"

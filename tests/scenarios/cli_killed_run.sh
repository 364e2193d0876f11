#!/usr/bin/env bash
# A run killed mid-way (SIGKILL: no chance to clean up) leaves no partial run, and the file
# passes PRAGMA integrity_check; a run interrupted with SIGINT is recorded as 'interrupted'
# with no rows. A finished run before them is untouched.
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

#!/usr/bin/env bash
# SIGINT and SIGTERM are handled the same way by every long command (one InterruptGuard,
# scenarios/cli/interrupt.h): run, sweep, train and study stop at their next check, record what was
# in flight as 'interrupted' with no partial rows, and exit with status 130; the file passes
# PRAGMA integrity_check. The signal is sent once the process catches both (SigCgt in
# /proc/PID/status), so the test does not depend on the machine's speed.
set -euo pipefail
bin=$1 src=$2
pid=
tmp=$(mktemp -d); trap '[ -z "$pid" ] || kill -KILL $pid 2> /dev/null || true; rm -rf "$tmp"' EXIT
ini=$(cd "$src" && pwd)/scenarios/paper.ini  # absolute: the study file names it
db=$tmp/i.db

. "$(dirname "$0")/wait_for_handlers.sh"

last_run() { sqlite3 "$db" "select max(run_id) from runs"; }

"$bin" run "$ini" --episodes 1 --run.max_cycles=20 --quiet --db "$db" > /dev/null
cat > "$tmp/s.ini" <<INI
[study]
scenario = $ini
seeds = 1, 2, 3, 4

[train.spectrum]
task = spectrum
algos = mappo
episodes = 100000
slots = 50
INI
for sig in INT TERM; do
  # run: the run in hand is recorded as interrupted, with no episode rows.
  "$bin" run "$ini" --episodes 100000 --quiet --db "$db" > /dev/null 2> "$tmp/run.err" &
  pid=$!
  wait_for_handlers $pid
  kill -$sig $pid
  rc=0; wait $pid || rc=$?
  test $rc -eq 130 || { echo "FAIL: run SIG$sig exited $rc"; cat "$tmp/run.err"; exit 1; }
  run=$(last_run)
  test "$(sqlite3 "$db" "select status from runs where run_id = $run")" = interrupted
  test "$(sqlite3 "$db" "select count(*) from episodes where run_id = $run")" = 0
  echo "run, SIG$sig: exit 130, run $run interrupted, no rows"

  # sweep: the runs in flight are recorded as interrupted without rows; runs done stay whole.
  "$bin" sweep "$ini" --grid jammer.count=0,1 --seeds 50 --run.episodes=1000 --jobs 2 --quiet \
    --db "$db" > /dev/null 2> "$tmp/sweep.err" &
  pid=$!
  wait_for_handlers $pid
  kill -$sig $pid
  rc=0; wait $pid || rc=$?
  test $rc -eq 130 || { echo "FAIL: sweep SIG$sig exited $rc"; cat "$tmp/sweep.err"; exit 1; }
  grep -q '^interrupted: ' "$tmp/sweep.err"
  test "$(sqlite3 "$db" "select count(*) from runs r join episodes e using (run_id)
    where r.status <> 'done'")" = 0
  test "$(sqlite3 "$db" "select count(*) from runs where kind = 'sweep' and status = 'done'
    and episodes <> (select count(*) from episodes e where e.run_id = runs.run_id)")" = 0
  echo "sweep, SIG$sig: exit 130, $(sqlite3 "$db" "select count(*) from runs where kind = 'sweep' and status = 'interrupted'") run(s) interrupted in all, no partial rows"

  # train: the update in hand finishes, the checkpoint is written, the curve kept.
  rm -f "$tmp/t.ckpt"
  "$bin" train spectrum "$ini" --episodes 100000 --slots 50 --quiet --db "$db" \
    --out "$tmp/t.ckpt" > /dev/null 2> "$tmp/train.err" &
  pid=$!
  wait_for_handlers $pid
  kill -$sig $pid
  rc=0; wait $pid || rc=$?
  test $rc -eq 130 || { echo "FAIL: train SIG$sig exited $rc"; cat "$tmp/train.err"; exit 1; }
  grep -q '^interrupted: ' "$tmp/train.err"
  run=$(last_run)
  test "$(sqlite3 "$db" "select status from runs where run_id = $run")" = interrupted
  test -s "$tmp/t.ckpt"
  echo "train, SIG$sig: exit 130, run $run interrupted, checkpoint written"

  # study: the cells in flight are stopped and discarded, nothing of them is merged.
  "$bin" study "$tmp/s.ini" --db "$tmp/study-$sig.db" --work "$tmp/work-$sig" --jobs 2 --quiet \
    > /dev/null 2> "$tmp/study.err" &
  pid=$!
  wait_for_handlers $pid
  kill -$sig $pid
  rc=0; wait $pid || rc=$?
  test $rc -eq 130 || { echo "FAIL: study SIG$sig exited $rc"; cat "$tmp/study.err"; exit 1; }
  grep -q '^interrupted: ' "$tmp/study.err"
  if [ -f "$tmp/study-$sig.db" ]; then
    test "$(sqlite3 "$tmp/study-$sig.db" "select count(*) from runs")" = 0
  fi
  echo "study, SIG$sig: exit 130, no cell merged"
done
test "$(sqlite3 "$db" 'pragma integrity_check')" = ok
test "$(sqlite3 "$db" "select status from runs where run_id = 1")" = done
echo "integrity ok, the first run intact"

#!/usr/bin/env bash
# Faults while writing: the disk filling up during a commit (a file-size limit), the results
# directory turning read-only (a tmpfs remounted read-only, when this machine lets the test
# mount one), the database deleted under a running sweep, and a checkpoint that cannot be
# written or whose writer is killed. Each gives one error line and exit status 2 (a kill is
# a kill), and leaves what was there before whole: PRAGMA integrity_check ok, no partial run.
set -uo pipefail
bin=$1 src=$2
pid=
tmp=$(mktemp -d); trap '[ -z "$pid" ] || kill -KILL $pid 2> /dev/null || true; rm -rf "$tmp"' EXIT
cd "$tmp"
ini=$src/scenarios/paper.ini
fail=0
say() { echo "$@"; }
bad() { echo "FAIL $*"; fail=1; }
one_error_line() {  # FILE SUBSTRING: exactly one line, an "error:" line holding SUBSTRING
  [ "$(wc -l < "$1")" -eq 1 ] && grep -q '^error: ' "$1" && grep -qF -- "$2" "$1"
}
intact() {  # DB DONE-RUNS EPISODES: integrity ok, only the runs done before, no partial rows
  [ "$(sqlite3 "$1" 'pragma integrity_check')" = ok ] &&
    [ "$(sqlite3 "$1" "select count(*) from runs where status = 'done'")" = "$2" ] &&
    [ "$(sqlite3 "$1" 'select count(*) from episodes')" = "$3" ] &&
    [ "$(sqlite3 "$1" "select count(*) from slots join runs using (run_id) where status <> 'done'")" = 0 ]
}

# 1. The disk fills up during a commit: a file-size limit (SIGXFSZ ignored, so write() fails
#    with EFBIG as on a full disk) a little above the file's size, then a full-trace run.
"$bin" run "$ini" --episodes 1 --run.max_cycles=20 --quiet --db full.db > /dev/null 2>&1
kb=$(( $(stat -c %s full.db) / 1024 + 64 ))
rc=0
(trap '' XFSZ; ulimit -f $kb; exec "$bin" run "$ini" --episodes 20 --trace full --quiet \
  --db full.db) > /dev/null 2> err.txt || rc=$?
if [ $rc -eq 2 ] && one_error_line err.txt "results database full.db" && intact full.db 1 1; then
  say "ok disk_full: $(cat err.txt)"
else bad "disk_full: exit $rc"; cat err.txt; fi

# 2. The results directory turns read-only (a private mount namespace, so nothing leaks).
if unshare --mount --propagation private true 2> /dev/null; then
  rc=0
  unshare --mount --propagation private bash -c '
    set -e
    mkdir ro && mount -t tmpfs -o size=8m tmpfs ro
    "$0" run "$1" --episodes 1 --run.max_cycles=20 --quiet --db ro/r.db > /dev/null 2>&1
    mount -o remount,ro ro
    rc=0; "$0" run "$1" --episodes 1 --run.max_cycles=20 --quiet --db ro/r.db > /dev/null 2> err.txt || rc=$?
    mount -o remount,rw ro
    [ "$(sqlite3 ro/r.db "pragma integrity_check")" = ok ] || exit 5
    [ "$(sqlite3 ro/r.db "select count(*) from runs")" = 1 ] || exit 6
    [ "$(sqlite3 ro/r.db "select count(*) from episodes")" = 1 ] || exit 7
    exit $rc' "$bin" "$ini" || rc=$?
  if [ $rc -eq 2 ] && one_error_line err.txt "results database ro/r.db"; then say "ok read_only_dir: $(cat err.txt)"
  else bad "read_only_dir: exit $rc"; cat err.txt; fi
else
  say "skipped read_only_dir: this machine does not let the test make a mount namespace"
fi

# 3. The database is deleted under a running sweep: the next commit says so, exit 2.
"$bin" sweep "$ini" --grid jammer.count=0,1 --seeds 5000 --run.max_cycles=30 --jobs 2 --quiet \
  --db gone.db > /dev/null 2> err.txt &
pid=$!
for _ in $(seq 600); do
  [ "$(sqlite3 gone.db 'select count(*) from runs' 2> /dev/null || echo 0)" -ge 2 ] && break
  sleep 0.05
done
rm -f gone.db gone.db-wal gone.db-shm
rc=0; wait $pid || rc=$?; pid=
if [ $rc -eq 2 ] && grep -q "deleted or replaced" err.txt && [ "$(grep -c '^error: ' err.txt)" -eq 1 ]; then
  say "ok deleted_db: $(grep '^error: ' err.txt)"
else bad "deleted_db: exit $rc"; cat err.txt; fi

# 4. A checkpoint that cannot be written (the size limit again) leaves the previous one whole.
"$bin" train spectrum "$ini" --episodes 2 --slots 20 --trace-store none --quiet --db c1.db \
  --out c.ckpt > /dev/null 2>&1
cp c.ckpt c.orig
kb=$(( $(stat -c %s c.ckpt) / 1024 / 2 ))
rc=0
(trap '' XFSZ; ulimit -f $kb; exec "$bin" train spectrum "$ini" --episodes 2 --slots 20 \
  --trace-store none --quiet --db c2.db --out c.ckpt) > /dev/null 2> err.txt || rc=$?
if [ $rc -eq 2 ] && one_error_line err.txt "checkpoint c.ckpt" && cmp -s c.ckpt c.orig; then
  say "ok checkpoint_full: $(cat err.txt)"
else bad "checkpoint_full: exit $rc, checkpoint $(cmp -s c.ckpt c.orig && echo unchanged || echo CHANGED)"; cat err.txt; fi

# 5. Killed (SIGKILL) at random moments while --save-every 1 rewrites the checkpoint: what is
#    left at the path always loads and plays.
for k in 1 2 3 4 5; do
  "$bin" train spectrum "$ini" --episodes 100000 --slots 20 --save-every 1 --trace-store none \
    --quiet --db k.db --out k.ckpt > /dev/null 2>&1 &
  pid=$!
  for _ in $(seq 600); do [ -s k.ckpt ] && break; sleep 0.02; done
  sleep "0.$((RANDOM % 5))$((RANDOM % 10))"
  kill -KILL $pid; wait $pid 2> /dev/null; pid=
  if ! "$bin" run "$ini" --spectrum k.ckpt --episodes 1 --run.max_cycles=2 --trace summary \
    --quiet --db play.db > /dev/null 2> err.txt; then bad "killed_save $k:"; cat err.txt; fi
done
say "ok killed_save: 5 kills during --save-every, the checkpoint left always plays"
exit $fail

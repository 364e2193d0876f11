#!/usr/bin/env bash
# `cosearch study` end to end: a study killed mid-way (SIGKILL: no clean-up) and restarted
# runs every cell exactly once and keeps the cells that had finished untouched; SIGINT stops
# it with exit 130 and keeps the finished cells; a bad study file exits 2 and writes nothing.
set -euo pipefail
bin=$1 src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/s.ini" <<INI
[study]
scenario = $src/scenarios/paper.ini
seeds = 1, 2

[train.spectrum]
task = spectrum
algos = mappo, ippo
episodes = 40
slots = 100

[eval.spectrum]
spectrum = random, @spectrum
search = greedy
episodes = 1
INI
# 4 training cells (2 algorithms x 2 seeds) and 5 evaluations (random + 4 checkpoints).
test "$("$bin" study "$tmp/s.ini" --list 2>/dev/null | wc -l)" = 9
db=$tmp/s.db
"$bin" study "$tmp/s.ini" --db "$db" --jobs 1 > "$tmp/1.out" 2> "$tmp/1.err" &
pid=$!
cells() { sqlite3 "$db" "select count(*) from study_cells" 2>/dev/null || echo 0; }
for _ in $(seq 600); do test "$(cells)" -ge 2 && break; sleep 0.1; done
kill -KILL $pid
wait $pid 2>/dev/null || true
sleep 0.5  # the running cell dies with the study (PR_SET_PDEATHSIG)
done1=$(cells)
test "$done1" -ge 2
test "$done1" -lt 9
# No run without its cell: a cell's rows and its study_cells row commit together.
test "$(sqlite3 "$db" 'select count(*) from runs')" = "$done1"
test "$(sqlite3 "$db" 'pragma integrity_check')" = ok
sqlite3 "$db" "select cell, run_id, finished_at from study_cells order by cell" > "$tmp/before"
echo "SIGKILL after $done1 cells: each finished cell has its one run"
"$bin" study "$tmp/s.ini" --db "$db" --jobs 2 > "$tmp/2.out" 2> "$tmp/2.err"
grep -q "9 cells: $done1 done before, $((9 - done1)) ran now, 0 failed" "$tmp/2.err"
test "$(cells)" = 9
# Every cell ran once: one run per cell, one cell per run, nine in all.
test "$(sqlite3 "$db" 'select count(*) from runs')" = 9
test "$(sqlite3 "$db" 'select count(distinct run_id) from study_cells')" = 9
# The cells finished before the kill were not run again: same run ids, same times.
sqlite3 "$db" "select cell, run_id, finished_at from study_cells order by cell" > "$tmp/after"
test "$(comm -23 "$tmp/before" "$tmp/after" | wc -l)" = 0
# Each evaluation of a checkpoint played it: 4 learned evaluations, 1 baseline.
test "$(sqlite3 "$db" "select count(*) from study_runs where kind = 'eval' and spectrum_learned = 1")" = 4
test "$(sqlite3 "$db" "select count(*) from study_evaluations")" = 3
echo "restart: ran the $((9 - done1)) missing cells only"
# A third run finds nothing to do.
"$bin" study "$tmp/s.ini" --db "$db" 2> "$tmp/3.err"
grep -q "9 cells: 9 done before, 0 ran now" "$tmp/3.err"
test "$(sqlite3 "$db" 'select count(*) from runs')" = 9
echo "rerun: nothing to do"

# SIGINT: exit 130, finished cells kept, nothing of the stopped cell.
db2=$tmp/i.db
"$bin" study "$tmp/s.ini" --db "$db2" --jobs 1 > /dev/null 2> "$tmp/i.err" &
pid=$!
cells2() { sqlite3 "$db2" "select count(*) from study_cells" 2>/dev/null || echo 0; }
for _ in $(seq 600); do test "$(cells2)" -ge 1 && break; sleep 0.1; done
kill -INT $pid
rc=0; wait $pid || rc=$?
test $rc -eq 130
grep -q "interrupted: finished cells are kept" "$tmp/i.err"
n2=$(cells2)
test "$n2" -ge 1
test "$(sqlite3 "$db2" 'select count(*) from runs')" = "$n2"
test "$(ls "$db2.cells" | grep -c 'part.db' || true)" = 0
echo "SIGINT: exit 130, $n2 cells kept, no part left"

# Bad study files: one line naming file:line, key and value; exit 2; no database.
printf '[study]\nscenario = %s/scenarios/paper.ini\n[train.a]\ntask = spectrum\nalgos = mappo, ppo\n' \
  "$src" > "$tmp/bad.ini"
rc=0; "$bin" study "$tmp/bad.ini" --db "$tmp/bad.db" 2> "$tmp/bad.err" || rc=$?
test $rc -eq 2
grep -q "bad.ini:5: algos = \"ppo\": expected mappo, ippo, qmix or iql" "$tmp/bad.err"
test ! -e "$tmp/bad.db"
echo "bad study file: exit 2, no database"

# Shards: two jobs of the same study (a job array), merged, then the final pass over the
# merged database runs what played checkpoints of both shards. The result equals the
# one-process study cell for cell, and every training curve matches value for value.
for i in 0 1; do
  "$bin" study "$tmp/s.ini" --shard $i/2 --db "$tmp/part-$i.db" --work "$tmp/shared" --quiet \
    2> "$tmp/shard-$i.err"
done
"$bin" merge "$tmp/part-0.db" "$tmp/part-1.db" --db "$tmp/all.db" 2> "$tmp/merge.err"
"$bin" study "$tmp/s.ini" --db "$tmp/all.db" --work "$tmp/shared" --quiet 2> "$tmp/final.err"
grep -q "9 cells: .* 0 failed" "$tmp/final.err"
q_cells="select cell from study_cells order by cell"
test "$(sqlite3 "$tmp/all.db" "$q_cells")" = "$(sqlite3 "$db" "$q_cells")"
q_curve="select c.cell, t.episode, t.reward, t.genie_fraction from study_runs c
         join train_episodes t using (run_id) order by 1, 2"
test "$(sqlite3 "$tmp/all.db" "$q_curve")" = "$(sqlite3 "$db" "$q_curve")"
q_eval="select spectrum, search, train_seed, genie_fraction, upload_success_rate from study_runs
        join run_summary using (run_id) where study_runs.kind = 'eval' order by 1, 2, 3"
test "$(sqlite3 "$tmp/all.db" "$q_eval")" = "$(sqlite3 "$db" "$q_eval")"
test "$(sqlite3 "$tmp/all.db" 'select count(*) from runs')" = 9
echo "shards 0/2 and 1/2, merged, final pass: equal to the one-process study"
# A part of another revision is refused (exit 2, naming it), --force merges it.
sqlite3 "$tmp/part-1.db" "update runs set git_revision = 'other'"
rc=0; "$bin" merge "$tmp/part-1.db" --db "$tmp/all.db" 2> "$tmp/m2.err" || rc=$?
test $rc -eq 2
grep -q "git_revision = \"other\": not the revision" "$tmp/m2.err"
"$bin" merge "$tmp/part-0.db" --db "$tmp/forced.db" 2> /dev/null
"$bin" merge "$tmp/part-1.db" --db "$tmp/forced.db" --force 2> /dev/null
test "$(sqlite3 "$tmp/forced.db" 'select count(*) from study_cells')" = \
  "$(( $(sqlite3 "$tmp/part-0.db" 'select count(*) from study_cells') + \
       $(sqlite3 "$tmp/part-1.db" 'select count(*) from study_cells') ))"
echo "merge refuses another revision unless --force"
# A part merged twice is refused: its cells are done already.
rc=0; "$bin" merge "$tmp/part-0.db" --db "$tmp/all.db" 2> "$tmp/m3.err" || rc=$?
test $rc -eq 2
grep -q "already in" "$tmp/m3.err"
echo "merge refuses a part merged twice"

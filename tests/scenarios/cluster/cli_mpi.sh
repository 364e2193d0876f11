#!/usr/bin/env bash
# `mpirun -np 3 cosearch sweep|study` writes the same database, row for row (times and host
# names excepted: tests/scenarios/cluster/same_rows.py), as the same grid in one process.
set -euo pipefail
bin=$1 src=$2 mpirun=$3
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
# As root (CI) Open MPI wants --allow-run-as-root; two cores take three ranks oversubscribed.
mpi=("$mpirun" --oversubscribe -np 3)
if [ "$(id -u)" -eq 0 ]; then mpi+=(--allow-run-as-root); fi
same() { python3 "$src/tests/scenarios/cluster/same_rows.py" "$@"; }

# A sweep of 3 x 3 = 9 runs with every slot stored (trace = full).
grid=(--grid jammer.count=0,1,3 --seeds 3 --episodes 2 --run.trace=full --jobs 1 -q)
"$bin" sweep "${grid[@]}" --db "$tmp/one.db" > "$tmp/one.txt"
"${mpi[@]}" "$bin" sweep "${grid[@]}" --db "$tmp/mpi.db" > "$tmp/mpi.txt"
diff "$tmp/one.txt" "$tmp/mpi.txt"
test "$(sqlite3 "$tmp/mpi.db" 'select count(*) from runs')" = 9
test "$(sqlite3 "$tmp/mpi.db" 'select count(distinct batch) from runs')" = 1
same "$tmp/one.db" "$tmp/mpi.db"
echo "sweep: 9 runs, the same rows over 3 ranks as in one process"

# A study: 2 training cells and the 3 evaluations (a baseline, the 2 checkpoints). Run from
# two folders with the same relative names, so the cells' commands are the same text.
mkdir -p "$tmp/a" "$tmp/b"
cat > "$tmp/s.ini" <<INI
[study]
scenario = $src/scenarios/paper.ini
seeds = 1, 2

[train.spectrum]
task = spectrum
algos = mappo
episodes = 20
slots = 50

[eval.spectrum]
spectrum = random, @spectrum
search = greedy
episodes = 1
INI
(cd "$tmp/a" && "$bin" study ../s.ini --db s.db --jobs 1 --quiet 2> one.err)
(cd "$tmp/b" && "${mpi[@]}" "$bin" study ../s.ini --db s.db --jobs 1 --quiet 2> mpi.err)
grep -q "5 cells: 0 done before, 5 ran now, 0 failed" "$tmp/b/mpi.err"
same --by-cell "$tmp/a/s.db" "$tmp/b/s.db"
echo "study: 5 cells, the same rows over 3 ranks as in one process"

#!/usr/bin/env bash
# A worker rank killed (SIGKILL) mid-sweep loses only the run in its hands: rank 0 hands it
# out again, the other ranks finish the grid, the run ends with a message naming the dead
# rank, and the database is the same, row for row, as the one-process run (docs/CLUSTER.md).
set -euo pipefail
bin=$1 src=$2 mpirun=$3
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
# --enable-recovery: without it Open MPI aborts the whole job when one rank dies.
mpi=("$mpirun" --oversubscribe --enable-recovery -np 3)
if [ "$(id -u)" -eq 0 ]; then mpi+=(--allow-run-as-root); fi

# Runs of about a second each, so that the kill most likely finds rank 1 inside one.
grid=(--grid jammer.count=1,3 --seeds 6 --episodes 150 --run.trace=summary --jobs 1 -q)
"$bin" sweep "${grid[@]}" --db "$tmp/one.db" > /dev/null
"${mpi[@]}" "$bin" sweep "${grid[@]}" --db "$tmp/mpi.db" > "$tmp/mpi.out" 2> "$tmp/mpi.err" &
launcher=$!
# Rank 1 is the child of mpirun whose environment says OMPI_COMM_WORLD_RANK=1.
rank1=""
for _ in $(seq 300); do
  for p in $(pgrep -P $launcher || true); do
    if tr '\0' '\n' < /proc/$p/environ 2>/dev/null | grep -qx OMPI_COMM_WORLD_RANK=1; then
      rank1=$p
    fi
  done
  test -n "$rank1" && break
  sleep 0.1
done
test -n "$rank1"
runs() { sqlite3 "$tmp/mpi.db" "select count(*) from runs" 2>/dev/null || echo 0; }
for _ in $(seq 600); do test "$(runs)" -ge 2 && break; sleep 0.1; done
test "$(runs)" -lt 10  # killed mid-grid
kill -KILL "$rank1"
rc=0
wait $launcher || rc=$?
cat "$tmp/mpi.err" >&2
# After a death the ranks leave MPI unfinalized (Open MPI 4.1's MPI_Finalize waits for the dead
# rank), so mpirun may say the job ended improperly: its status is not the test's measure.
echo "mpirun exit status $rc"
# Killed between two runs (its result sent, the next not yet received) it held none.
if grep -Eq "cluster: rank 1 \(pid $rank1 on .*\) died; cell [0-9]+ handed out again" "$tmp/mpi.err"; then
  lost=1
else
  grep -Eq "cluster: rank 1 \(pid $rank1 on .*\) died; it held no cell" "$tmp/mpi.err"
  lost=0
fi
grep -q "sweep over 3 ranks: 1 ranks lost, $lost runs handed out again, 0 runs failed" "$tmp/mpi.err"
test "$(sqlite3 "$tmp/mpi.db" 'select count(*) from runs')" = 12
python3 "$src/tests/scenarios/cluster/same_rows.py" "$tmp/one.db" "$tmp/mpi.db"
echo "rank 1 killed holding $lost run(s): handed out again, the database as in one process"

#!/usr/bin/env bash
# The figures of docs/CLUSTER.md, measured in one window so that they share the machine's load:
#   scaling:  a sweep of 200 runs (4 jammer counts x 50 seeds, 3 episodes, trace = summary)
#             in one process and under mpirun -np 1 and -np 2 (one thread per rank),
#             interleaved, ROUNDS times;
#   rank 0:   200 trivial runs (1 episode, no jammer) on -np 2, 4 and 6 oversubscribed ranks
#             with rank 0 only dispatching and writing (COSEARCH_MPI_ROOT_JOBS=0): the runs
#             per second one rank 0 takes.
# Usage: scenarios/cluster/scaling.sh build/bin/cosearch [ROUNDS [EPISODES]]
#   EPISODES: episodes per run of the scaling sweep (default 3, about 50 ms of work a run;
#   30 makes each run about 0.5 s, the regime where spreading runs over ranks pays).
set -euo pipefail
bin=$1 rounds=${2:-2} episodes=${3:-3}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
mpi=(mpirun --oversubscribe)
if [ "$(id -u)" -eq 0 ]; then mpi+=(--allow-run-as-root); fi
now() { date +%s.%N; }
timed() {  # label, command...: prints label, wall seconds, 1-min load before
  local label=$1; shift
  rm -f "$tmp/x.db"*
  local load t0 t1
  load=$(cut -d' ' -f1 /proc/loadavg); t0=$(now)
  "$@" --db "$tmp/x.db" -q > /dev/null
  t1=$(now)
  local runs
  runs=$(sqlite3 "$tmp/x.db" "select count(*) from runs")
  printf '%-26s %8.2f s  %4d runs  %7.1f runs/s  load %s\n' "$label" \
    "$(echo "$t1 - $t0" | bc)" "$runs" "$(echo "$runs / ($t1 - $t0)" | bc -l)" "$load"
}
grid=(sweep --grid jammer.count=0,1,2,3 --seeds 50 --episodes "$episodes" --run.trace=summary)
echo "== scaling: 200 runs, $episodes episodes each; $(nproc) cores"
for r in $(seq "$rounds"); do
  timed "one process, --jobs 1" "$bin" "${grid[@]}" --jobs 1
  timed "mpirun -np 1" "${mpi[@]}" -np 1 "$bin" "${grid[@]}" --jobs 1
  timed "mpirun -np 2" "${mpi[@]}" -np 2 "$bin" "${grid[@]}" --jobs 1
  timed "one process, --jobs 2" "$bin" "${grid[@]}" --jobs 2
done
trivial=(sweep --grid jammer.count=0,0,0,0 --seeds 50 --episodes 1 --run.trace=summary --jobs 1)
echo "== rank 0: 200 trivial runs (1 episode), rank 0 dispatching and writing only"
timed "one process, --jobs 1" "$bin" "${trivial[@]}"
for np in 2 4 6; do
  timed "mpirun -np $np" "${mpi[@]}" -np $np -x COSEARCH_MPI_ROOT_JOBS=0 "$bin" "${trivial[@]}"
done

#!/usr/bin/env bash
# The example report of the README: runs the co-simulation into a fresh results database and
# draws every figure it can into analysis/example_report/ (PNGs + report.md).
#
#   analysis/make_example_report.sh [COSEARCH_BINARY] [DB]
#
# COSEARCH_BINARY defaults to build/bin/cosearch (build it first:
# cmake -S . -B build -G Ninja && ninja -C build cosearch); DB defaults to
# ${TMPDIR:-/tmp}/cosearch-example/results.db and is recreated. About a minute on 2 cores.
# Fig. 7 comes from a short spectrum training: MAPPO and IPPO, two seeds, 100 episodes of
# 1000 slots (the paper trains 1000 episodes; QMIX and IQL take minutes for 100 episodes on
# 2 cores and are left out). The search training (Fig. 10) takes minutes per few episodes and
# is left out too, so the report lists it under "Not drawn".
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$src/build/bin/cosearch}
db=${2:-${TMPDIR:-/tmp}/cosearch-example/results.db}
out=$src/analysis/example_report
[ -x "$bin" ] || { echo "error: $bin is not an executable (build cosearch first)" >&2; exit 2; }
mkdir -p "$(dirname "$db")"
rm -f "$db" "$db-wal" "$db-shm"
cd "$src"
run() {
  echo "+ cosearch run scenarios/paper.ini $*"
  "$bin" run scenarios/paper.ini --db "$db" --quiet "$@" > /dev/null
}

# Spectrum reward per training episode (Fig. 7). Rollouts stay in memory (--trace-store
# memory): the curve goes to the database, the rollouts need not.
dir=$(dirname "$db")
for algo in mappo ippo; do
  for seed in 1 2; do
    train=(spectrum scenarios/paper.ini --algo "$algo" --seed "$seed" --episodes 100 --slots 1000)
    echo "+ cosearch train ${train[*]} --trace-store memory"
    "$bin" train "${train[@]}" --trace-store memory --db "$db" \
      --out "$dir/spectrum-$algo-$seed.ckpt" --quiet > /dev/null
  done
done

# Throughput and cycles to completion vs. jammer count: 0..6 jammers x 4 spectrum policies x 3
# seeds, greedy search (sweeps first, so the single runs below are the latest of each policy).
sweep=(--grid jammer.count=0,1,2,3,4,5,6 --grid run.spectrum=random,sense-avoid,sweep-predict,genie
       --seeds 3 --jobs 2)
echo "+ cosearch sweep scenarios/paper.ini ${sweep[*]}"
"$bin" sweep scenarios/paper.ini "${sweep[@]}" --db "$db" --quiet > /dev/null

# Coverage vs. cycle with perfect spectrum collaboration (Fig. 13), each search policy.
for search in lawnmower spiral greedy; do
  run --spectrum perfect --search "$search" --episodes 5
done
# Coverage vs. cycle with the reference spectrum policies (Fig. 14); channel grids at trace
# full (Fig. 8); the same run with switch penalty 0 and 0.1 (Fig. 9).
for search in lawnmower spiral; do
  run --spectrum sweep-predict --search "$search" --episodes 5
done
for spectrum in fixed genie random sense-avoid; do
  run --spectrum "$spectrum" --search greedy --episodes 5 --trace full
done
run --spectrum sweep-predict --search greedy --episodes 5 --trace full --radio.switch_penalty=0
# Last, so the target layout, maps and greedy trajectories (Fig. 11, 12) come from it.
run --spectrum sweep-predict --search greedy --episodes 5 --trace full

rm -rf "$out"
echo "+ cosearch report $db --out analysis/example_report --dpi 100"
"$bin" report "$db" --out "$out" --dpi 100
cat >> "$out/report.md" <<'EOF'

## How this report was made

`analysis/make_example_report.sh` ran `cosearch sweep` and `cosearch run` on
`scenarios/paper.ini` into a fresh database, then
`cosearch report DB --out analysis/example_report --dpi 100`; the script lists every command.
EOF

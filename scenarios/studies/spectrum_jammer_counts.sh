#!/usr/bin/env bash
# Issue 16, item 4: a MAPPO channel policy trained on every jammer count it will meet
# (learning.spectrum_jammer_counts = 0..6, docs/MODEL.md §5.1) against one trained at the
# paper's 3 jammers, both played in the co-simulation at 0-6 jammers beside sweep-predict; and
# the first trained for 2000 and 4000 episodes instead of 1000.
#   scenarios/studies/spectrum_jammer_counts.sh          # in the current directory
# Settings (environment): COSEARCH (build/bin/cosearch), SEEDS ("1 2 3 4"), EVAL_SEEDS (10).
# Training checkpoints and sweep.db are kept; finished steps are skipped on a rerun.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
COSEARCH=${COSEARCH:-build/bin/cosearch}
SEEDS=${SEEDS:-"1 2 3 4"}
EVAL_SEEDS=${EVAL_SEEDS:-10}
scenario=$here/../paper.ini
for seed in $SEEDS; do
  [ -f "mix@$seed.ckpt" ] || "$COSEARCH" train spectrum "$scenario" --algo mappo --episodes 1000 \
    --seed "$seed" --trace-store none --db train.db --out "mix@$seed.ckpt" --quiet \
    --learning.spectrum_jammer_counts=0,1,2,3,4,5,6
  [ -f "three@$seed.ckpt" ] || "$COSEARCH" train spectrum "$scenario" --algo mappo --episodes 1000 \
    --seed "$seed" --trace-store none --db train.db --out "three@$seed.ckpt" --quiet
  # The mix again with 2 and 4 times the episodes: one change at a time against mix@SEED.
  for episodes in 2000 4000; do
    [ -f "mix$episodes@$seed.ckpt" ] || "$COSEARCH" train spectrum "$scenario" --algo mappo \
      --episodes "$episodes" --seed "$seed" --trace-store none --db train.db \
      --out "mix$episodes@$seed.ckpt" --quiet --learning.spectrum_jammer_counts=0,1,2,3,4,5,6
  done
done
policies=(sweep-predict)
for seed in $SEEDS; do policies+=("./mix@$seed.ckpt" "./three@$seed.ckpt" "./mix2000@$seed.ckpt" "./mix4000@$seed.ckpt"); done
for p in "${policies[@]}"; do
  if [ -f sweep.db ] && [ "$(sqlite3 sweep.db "SELECT count(*) FROM runs WHERE spectrum_policy = '$p'")" != 0 ]; then
    continue
  fi
  "$COSEARCH" sweep "$scenario" --grid jammer.count=0,1,2,3,4,5,6 --seeds "$EVAL_SEEDS" --jobs 2 \
    --spectrum "$p" --search greedy --db sweep.db --quiet > /dev/null
done
sqlite3 -header -column sweep.db < "$here/spectrum_jammer_counts.sql"

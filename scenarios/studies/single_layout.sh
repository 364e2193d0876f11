#!/usr/bin/env bash
# The paper's protocol (issue 15 goal 2; docs/STUDIES.md, "One layout"): every training
# episode searches the same layout (`tpm.layout_seed = L`, the readings still random), then the
# checkpoint plays that layout greedily in 20 episodes of held-out readings (seed 1000), beside
# the exact team-tour bound of the layout (`cosearch run --bounds`) and the heuristics on the
# same 20 episodes.
#
#   scenarios/studies/single_layout.sh [ROW ...]      # default: every row of the grid
#
# All runs go into one results database; rows already in it are skipped, so the study can be
# resumed or extended. Then prints the table (single_layout.sql). Settings (environment):
#   COSEARCH   the binary                    (build/bin/cosearch)
#   DB         results database              (single_layout.db)
#   CKPT_DIR   checkpoints and training logs (single_layout.ckpt), one folder per layout
#   LAYOUTS    layout seeds                  ("1 2 3")
#   EPISODES   training episodes per run     (1000, the paper's schedule)
#   SEEDS      training seeds                ("11 12")
#   JOBS       runs side by side             (2), each on one thread, niced
#   GRID       the grid file                 (scenarios/studies/single_layout.grid)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
COSEARCH=${COSEARCH:-build/bin/cosearch}
DB=${DB:-single_layout.db}
CKPT_DIR=${CKPT_DIR:-single_layout.ckpt}
LAYOUTS=${LAYOUTS:-"1 2 3"}
EPISODES=${EPISODES:-1000}
SEEDS=${SEEDS:-"11 12"}
JOBS=${JOBS:-2}
GRID=${GRID:-$here/single_layout.grid}
SCENARIO=${SCENARIO:-scenarios/paper.ini}
EVAL="--spectrum perfect --episodes 20 --seed 1000 --trace summary --bounds --db $DB --quiet"

done_already() {  # $1: a search policy (name or checkpoint path), $2: layout seed
  [[ -f "$DB" ]] || return 1
  local n
  n=$(sqlite3 -cmd ".timeout 60000" "$DB" "SELECT count(*) FROM runs WHERE kind = 'run' AND
      status = 'done' AND search_policy = '$1' AND ' ' || overrides || ' ' LIKE
      '% tpm.layout_seed=$2 %'") || { echo "single_layout: cannot read $DB" >&2; exit 1; }
  [[ "$n" != 0 ]]
}

one() {  # LAYOUT NAME SEED [OVERRIDE ...]
  set -e
  local layout=$1 name=$2 seed=$3; shift 3
  local dir="$CKPT_DIR/layout$layout"
  local ck="$dir/$name@$seed.ckpt"
  mkdir -p "$dir"
  if done_already "$ck" "$layout"; then echo "skip $ck (in $DB)" >&2; return 0; fi
  nice -n 10 "$COSEARCH" train search "$SCENARIO" --algo mappo --episodes "$EPISODES" \
    --threads 1 --seed "$seed" --tpm.layout_seed="$layout" --trace-store none --db "$DB" \
    --out "$ck" "$@" 2> "$dir/$name@$seed.log"
  # shellcheck disable=SC2086
  nice -n 10 "$COSEARCH" run "$SCENARIO" --search "$ck" --tpm.layout_seed="$layout" $EVAL \
    > /dev/null
  echo "done $ck" >&2
}
export -f one done_already
export COSEARCH DB CKPT_DIR EPISODES SCENARIO EVAL

for layout in $LAYOUTS; do
  for ref in greedy tour rollout lawnmower; do
    # shellcheck disable=SC2086
    done_already "$ref" "$layout" ||
      "$COSEARCH" run "$SCENARIO" --search "$ref" --tpm.layout_seed="$layout" $EVAL > /dev/null
  done
done

want=" $* "
for layout in $LAYOUTS; do
  while read -r name overrides; do
    [[ -z "$name" || "$name" == \#* ]] && continue
    [[ $# -gt 0 && "$want" != *" $name "* ]] && continue
    for seed in $SEEDS; do echo "$layout $name $seed${overrides:+ $overrides}"; done
  done < "$GRID"
done | xargs -r -P "$JOBS" -L 1 bash -c 'one "$@"' one

sqlite3 -header -column "$DB" < "$here/single_layout.sql"

#!/usr/bin/env bash
# The learned-search lever study of issue 15 (docs/STUDIES.md, "Learned search (issue 15)").
#
#   scenarios/studies/search_levers.sh [ROW ...]      # default: every row of the grid
#
# For every row of the grid (search_levers.grid: a name and its overrides) and every training
# seed, trains MAPPO on the paper scenario, then plays the checkpoint back greedily on the 100
# held-out layouts of seed 1000 (never a training seed), all into one results database; the
# greedy heuristic, lawnmower and spiral run once on the same layouts as the reference. Then prints
# the study table (search_levers.sql). Rows already in the database are skipped, so a study
# can be resumed or extended. Settings (environment):
#   COSEARCH   the binary                    (build/bin/cosearch)
#   DB         results database              (search_levers.db)
#   CKPT_DIR   checkpoints and training logs (search_levers.ckpt)
#   EPISODES   training episodes per run     (200; a row may set its own with --episodes N)
#   SEEDS      training seeds                ("11 12")
#   JOBS       runs side by side             (2), each on one thread, niced
#   GRID       the grid file                 (scenarios/studies/search_levers.grid)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
COSEARCH=${COSEARCH:-build/bin/cosearch}
DB=${DB:-search_levers.db}
CKPT_DIR=${CKPT_DIR:-search_levers.ckpt}
EPISODES=${EPISODES:-200}
SEEDS=${SEEDS:-"11 12"}
JOBS=${JOBS:-2}
GRID=${GRID:-$here/search_levers.grid}
SCENARIO=${SCENARIO:-scenarios/paper.ini}
EVAL="--spectrum perfect --episodes 100 --seed 1000 --trace summary --db $DB --quiet"
mkdir -p "$CKPT_DIR"

done_already() {  # $1: a checkpoint path; true when its playback is in the database
  [[ -f "$DB" ]] || return 1
  local n  # wait out the other jobs' writes; an unreadable database stops the study
  n=$(sqlite3 -cmd ".timeout 60000" "$DB" "SELECT count(*) FROM runs WHERE kind = 'run' AND status = 'done' AND search_policy = '$1'") ||
    { echo "search_levers: cannot read $DB" >&2; exit 1; }
  [[ "$n" != 0 ]]
}

one() {  # NAME SEED [OVERRIDE ...]
  set -e
  local name=$1 seed=$2; shift 2
  local ck="$CKPT_DIR/$name@$seed.ckpt"
  if done_already "$ck"; then echo "skip $ck (in $DB)" >&2; return 0; fi
  # A row that goes on from another row's checkpoint names it as {ckpt}/ROW@{seed}.ckpt.
  set -- "${@//\{seed\}/$seed}"
  set -- "${@//\{ckpt\}/$CKPT_DIR}"
  local a prev=""
  for a in "$@"; do
    if [[ "$prev" == --init && ! -f "$a" ]]; then
      echo "search_levers: row $name, seed $seed starts from $a: train that row first" >&2
      return 1
    fi
    prev=$a
  done
  local episodes=(--episodes "$EPISODES")
  [[ " $* " == *" --episodes "* ]] && episodes=()  # the row sets its own schedule
  # No trace store: the memory store keeps every rollout (about 2.7 MB a paper search episode,
  # 11 GB at 4000 episodes, which two jobs side by side do not have), and the update is the
  # same bit for bit without it.
  nice -n 10 "$COSEARCH" train search "$SCENARIO" --algo mappo "${episodes[@]}" --threads 1 \
    --seed "$seed" --trace-store none --db "$DB" --out "$ck" "$@" 2> "$CKPT_DIR/$name@$seed.log"
  # shellcheck disable=SC2086
  nice -n 10 "$COSEARCH" run "$SCENARIO" --search "$ck" $EVAL > /dev/null
  echo "done $ck" >&2
}
export -f one done_already
export COSEARCH DB CKPT_DIR EPISODES SCENARIO EVAL

for ref in greedy lawnmower spiral tour rollout; do
  done_already "$ref" || "$COSEARCH" run "$SCENARIO" --search "$ref" $EVAL > /dev/null
done

want=" $* "
while read -r name overrides; do
  [[ -z "$name" || "$name" == \#* ]] && continue
  [[ $# -gt 0 && "$want" != *" $name "* ]] && continue
  # (no trailing blank: xargs -L would join the next line)
  for seed in $SEEDS; do echo "$name $seed${overrides:+ $overrides}"; done
done < "$GRID" | xargs -r -P "$JOBS" -L 1 bash -c 'one "$@"' one

sqlite3 -header -column "$DB" < "$here/search_levers.sql"

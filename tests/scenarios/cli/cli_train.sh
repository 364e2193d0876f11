#!/usr/bin/env bash
# `cosearch train` end to end on a tiny budget: one JSON object per episode with the required
# keys, the curve in training_curve, the rollouts in the trace tables, a checkpoint that
# `cosearch run --spectrum FILE` plays, and `--replay` reproducing the weights bit for bit.
set -euo pipefail
bin=$1 src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
"$bin" train spectrum "$src/scenarios/paper.ini" --algo mappo --episodes 4 --slots 100 \
  --db t.db --out a.ckpt --json --quiet > curve.json
test "$(wc -l < curve.json)" = 4
/usr/bin/env python3 - <<'PY'
import json
rows = [json.loads(l) for l in open("curve.json")]
for r in rows:
    for k in ("episode", "reward", "steps", "wall_s", "genie_fraction"):
        assert k in r, (k, r)
    assert r["steps"] == 100 and 0 < r["genie_fraction"] <= 1.0 + 1e-9
PY
test "$(sqlite3 t.db 'select count(*) from training_curve')" = 4
test "$(sqlite3 t.db 'select count(*) from trace_steps')" = 400
"$bin" train spectrum "$src/scenarios/paper.ini" --algo mappo --episodes 4 --slots 100 \
  --replay t.db --out b.ckpt --quiet
# The weights, optimiser moments and normaliser must be equal bit for bit. Only the learner's
# RNG state (4 x 64 bits near the end of the file) may differ: training drew actions from it,
# the replay does not.
same_weights() {
  local size diffs
  size=$(stat -c %s "$1")
  test "$size" = "$(stat -c %s "$2")"
  diffs=$( (cmp -l "$1" "$2" || true) | awk -v s="$size" '{ if ($1 < s - 128) bad++; n++ } END { print n + 0, bad + 0 }')
  set -- $diffs
  test "$1" -le 32 && test "$2" = 0
  echo "replayed updates give the same weights bit for bit ($1 RNG-state bytes differ)"
}
same_weights a.ckpt b.ckpt
# An anchored search run (one rollout of imitation, then PPO with the teacher's labels): the
# labels are in the trace, and the replay anchors to them.
anchored=(--algo mappo --episodes 6 --run.max_cycles=12 --learning.search_obs=ego
  --learning.search_conv=4 --learning.search_hidden=32 --learning.imitation_teacher=tour
  --learning.imitation_episodes=2 --learning.imitation_anchor=1)
"$bin" train search "$src/scenarios/small_search.ini" "${anchored[@]}" --db anchor.db \
  --out anchored.ckpt --quiet
test "$(sqlite3 anchor.db 'select count(*) from trace_steps where label is not null')" -gt 0
# The curve says which episodes imitated and, after them, the anchor's cross-entropy.
test "$(sqlite3 anchor.db 'select count(*) from train_episodes where imitation = 1')" = 2
test "$(sqlite3 anchor.db 'select count(*) from train_episodes where imitation is null')" = 0
test "$(sqlite3 anchor.db 'select count(*) from train_episodes where imitation = 1 and
  anchor_loss is not null')" = 0
test "$(sqlite3 anchor.db 'select count(*) from training_curve where imitation = 0 and
  anchor_loss > 0')" -ge 2
"$bin" train search "$src/scenarios/small_search.ini" "${anchored[@]}" --replay anchor.db \
  --out anchored_replay.ckpt --quiet
same_weights anchored.ckpt anchored_replay.ckpt
# --init: anchored PPO from that run's policy file (the actors; the critics from --seed),
# recorded with the run; a replay with the same --init repeats its updates bit for bit.
"$bin" export anchored.ckpt --out anchored.policy > /dev/null
init=(--algo mappo --episodes 4 --run.max_cycles=12 --learning.search_obs=ego
  --learning.search_conv=4 --learning.search_hidden=32 --learning.imitation_teacher=tour
  --learning.imitation_anchor=1 --seed 9 --init anchored.policy)
"$bin" train search "$src/scenarios/small_search.ini" "${init[@]}" --db init.db --out init.ckpt --quiet
test "$(sqlite3 init.db "select value from run_params where key = 'init'")" = anchored.policy
"$bin" train search "$src/scenarios/small_search.ini" "${init[@]}" --replay init.db \
  --out init_replay.ckpt --quiet
same_weights init.ckpt init_replay.ckpt
# Actors of another shape: a clear error naming --init and both shapes, and nothing written.
set +e
"$bin" train search "$src/scenarios/small_search.ini" "${init[@]}" --learning.search_hidden=16 \
  --db bad.db --out bad.ckpt --quiet 2> err_init.txt; rc=$?
set -e
cat err_init.txt
test $rc = 2 && grep -q -- '--init = "anchored.policy": its actors are 2 x (input' err_init.txt
grep -q "hidden 32, 9 actions), this run's are 2 x (input" err_init.txt
test ! -e bad.db && test ! -e bad.ckpt
# Threads split an update by network, never inside a sum: two threads train the same
# checkpoint, every byte of it (the random streams too).
"$bin" train search "$src/scenarios/small_search.ini" "${anchored[@]}" --threads 2 \
  --db anchor2.db --out anchored2.ckpt --quiet
cmp anchored.ckpt anchored2.ckpt
"$bin" run "$src/scenarios/paper.ini" --spectrum a.ckpt --episodes 1 --db t.db --quiet > run.txt
grep -Eq '^ *0 ' run.txt
"$bin" train search "$src/scenarios/paper.ini" --algo ippo --episodes 2 --run.max_cycles=15 \
  --learning.search_conv=4 --learning.search_hidden=32 \
  --db t.db --out s.ckpt --json --quiet > search.json
grep -q '"cycles":15' search.json
"$bin" run "$src/scenarios/paper.ini" --spectrum genie --search s.ckpt --episodes 1 \
  --run.max_cycles=20 --db t.db --quiet > /dev/null
# The ego observation trains and plays back from its checkpoint alone (no scenario key).
"$bin" train search "$src/scenarios/paper.ini" --algo mappo --episodes 1 --run.max_cycles=10 \
  --learning.search_obs=ego --learning.search_conv=4 --learning.search_hidden=32 \
  --db t.db --out e.ckpt --json --quiet > ego.json
grep -q '"cycles":10' ego.json
"$bin" run "$src/scenarios/paper.ini" --spectrum perfect --search e.ckpt --episodes 1 \
  --run.max_cycles=10 --db t.db --quiet > /dev/null
# The paper-shape search networks (conv 16, 32 then 256, 128) are exercised by the learner's
# own tests and `cosearch bench learner`; here small ones keep the test short.
set +e
"$bin" run "$src/scenarios/paper.ini" --search a.ckpt --db t.db --quiet 2> err.txt; rc=$?
set -e
test $rc = 2 && grep -q 'checkpoint is for' err.txt
echo "train, replay, play: ok"

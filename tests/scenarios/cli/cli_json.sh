#!/usr/bin/env bash
# Every --json line the CLI prints is one JSON object that Python's json module reads strictly
# (NaN and Infinity refused): run, sweep, query, train (PPO and QMIX, before and after the
# first update) and bench. All of them go through analysis::JsonWriter; the undefined-loss
# case is pinned in tests/scenarios/json_lines_test.cpp.
set -euo pipefail
bin=$1 src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
ini=$src/scenarios/paper.ini
"$bin" run "$ini" --episodes 2 --run.max_cycles=20 --db a.db --quiet --json > run.jsonl
"$bin" sweep "$ini" --grid jammer.count=0,1 --seeds 2 --run.max_cycles=20 --db a.db --quiet \
  --json > sweep.jsonl
"$bin" query a.db run_summary --json > query.jsonl
"$bin" train spectrum "$ini" --algo mappo --episodes 3 --slots 20 --db a.db --out m.ckpt \
  --quiet --json > train_mappo.jsonl
"$bin" train spectrum "$ini" --algo qmix --episodes 3 --slots 20 --db a.db --out q.ckpt \
  --quiet --json > train_qmix.jsonl
"$bin" bench des 1000 --quick --json > bench.jsonl 2> /dev/null
python3 - <<'PY'
import glob, json
def refuse(constant):
    raise ValueError(f"non-JSON constant {constant}")
total = 0
for name in sorted(glob.glob("*.jsonl")):
    lines = open(name).read().splitlines()
    assert lines, f"{name}: no output"
    for n, line in enumerate(lines, 1):
        try:
            row = json.loads(line, parse_constant=refuse)
        except ValueError as e:
            raise SystemExit(f"FAIL: {name}:{n}: {e}: {line}")
        assert isinstance(row, dict), f"{name}:{n}: not an object: {line}"
    total += len(lines)
train = [json.loads(l) for l in open("train_mappo.jsonl")]
assert train[0]["learner"] == {} and "policy_loss" in train[-1]["learner"], train
print(f"{total} JSON lines from run, sweep, query, train and bench parse strictly")
PY

#!/usr/bin/env bash
# Runs one regression scenario with its fixed seed and non-learning policies and compares its
# summary rows (every episodes column but wall time, and the run's event fingerprint) with
# the expected file checked into the repository.
#   regression.sh COSEARCH SCENARIO EXPECTED          compare (CTest)
#   regression.sh COSEARCH SCENARIO EXPECTED --update rewrite EXPECTED on purpose
set -euo pipefail
bin=$1 scenario=$2 expected=$3 mode=${4:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" run "$scenario" --db "$tmp/r.db" --quiet > /dev/null
sqlite3 -header -csv "$tmp/r.db" "
  SELECT episode, seed, cycles, completed, cycles_to_completion, initial_coverage,
         final_coverage, targets, targets_found, wrongly_cleared, slots, mean_sum_rate_bps,
         genie_sum_rate_bps, upload_success_rate, switches, jammed_uav_slots,
         collided_uav_slots, total_reward
  FROM episodes ORDER BY episode;
  SELECT key, value FROM run_params WHERE key IN ('fingerprint', 'events') ORDER BY key;" \
  > "$tmp/actual.csv"
if [ "$mode" = "--update" ]; then
  cp "$tmp/actual.csv" "$expected"
  echo "updated $expected"
  exit 0
fi
if ! diff -u "$expected" "$tmp/actual.csv"; then
  echo "regression: $scenario differs from $expected" >&2
  echo "(if the change is intended: make regression-update, and review the diff)" >&2
  exit 1
fi
echo "regression: $(basename "$scenario") matches"

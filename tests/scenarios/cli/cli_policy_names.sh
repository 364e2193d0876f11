#!/usr/bin/env bash
# One rule tells a checkpoint from a policy name in --spectrum, --search and run.spectrum /
# run.search (scenarios/world/learned_policies.h): a value containing '/' or ending in .ckpt is a
# checkpoint path, anything else a policy name. A file named like a policy is never loaded
# in its place; a mistyped checkpoint is an error naming the rule, never a policy.
set -uo pipefail
bin=$1 src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
fail=0
ini=$src/scenarios/paper.ini
rule="a value containing '/' or ending in .ckpt is a checkpoint path, anything else a policy name"
check() {  # check NAME EXPECTED-SUBSTRING ARGS...: exit 2, the message, the rule, no database
  local name=$1 want=$2; shift 2
  "$bin" "$@" > out.txt 2> err.txt; local rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL $name: exit $rc, want 2"; cat err.txt; fail=1; fi
  if ! grep -qF -- "$want" err.txt; then echo "FAIL $name: stderr lacks '$want':"; cat err.txt; fail=1; fi
  if ! grep -qF -- "$rule" err.txt; then echo "FAIL $name: stderr does not state the rule"; fail=1; fi
  if [ "$(wc -l < err.txt)" -ne 1 ]; then echo "FAIL $name: not one line"; cat err.txt; fail=1; fi
  if [ -e x.db ]; then echo "FAIL $name: x.db was written"; rm -f x.db*; fail=1; fi
  echo "ok $name: $(head -1 err.txt)"
}
ok() {  # ok NAME ARGS...: runs and exits 0
  local name=$1; shift
  if "$bin" "$@" > out.txt 2> err.txt; then echo "ok $name"; else
    echo "FAIL $name: exit $?"; cat err.txt; fail=1; fi
}
# Files named like policies, in the working directory: they must not be loaded.
echo "not a checkpoint" > greedy
echo "not a checkpoint" > sweep-predict
ok name_beside_file run "$ini" --spectrum sweep-predict --search greedy --episodes 1 \
  --run.max_cycles=5 --quiet --db ok.db
printf '[run]\nspectrum = sweep-predict\nsearch = greedy\nmax_cycles = 5\n' > names.ini
ok key_beside_file run names.ini --episodes 1 --quiet --db ok.db
# A checkpoint path that does not exist is an error, whichever way it is given.
check missing_ckpt '--search = "se.ckpt": no such checkpoint file' run "$ini" --search se.ckpt --db x.db
check missing_path '--spectrum = "./greedy2": no such checkpoint file' run "$ini" --spectrum ./greedy2 --db x.db
printf '[run]\nsearch = models/se.ckpt\n' > ckpt.ini
check missing_key 'models/se.ckpt": no such checkpoint file' run ckpt.ini --db x.db
check sweep_missing '--spectrum = "sp.ckpt": no such checkpoint file' sweep "$ini" --spectrum sp.ckpt --seeds 1 --db x.db
# A file that exists but is no checkpoint, named as a path: the checkpoint reader's error.
"$bin" run "$ini" --search ./greedy --db x.db > out.txt 2> err.txt; rc=$?
if [ $rc -ne 2 ] || [ -e x.db ]; then echo "FAIL not_a_checkpoint: exit $rc"; cat err.txt; fail=1; else
  echo "ok not_a_checkpoint: $(head -1 err.txt)"; fi
# A mistyped name is an unknown policy, with the rule.
check typo_name '--search = "gredy": unknown search policy' run "$ini" --search gredy --db x.db
check typo_spectrum '--spectrum = "sweep-predikt": unknown channel policy' run "$ini" --spectrum sweep-predikt --db x.db
exit $fail

#!/usr/bin/env bash
# `cosearch report` end to end (CTest label `report`):
#  1. a small database made by `cosearch run` (two spectrum policies at trace full, one of
#     them also with switch penalty 0; a perfect-spectrum lawnmower run) and a tiny
#     `cosearch sweep`, plus FAKE training rows from tests/report/training_fixture.py (a
#     fixture standing in for `cosearch train`), gives every figure: each PNG exists, is a
#     PNG (magic bytes, IHDR) of sane size, and report.md names every figure with its runs'
#     scenario, seed and revision;
#  2. --run restricts the report to the given runs (and a figure drawn in part says so);
#  3. a database with only a summary-trace run gives a report listing what is missing;
#  4. a text file, a SQLite file without the cosearch meta table, a newer schema version and
#     a missing file exit 2 with one error line, through cosearch report and report.py alike.
set -euo pipefail
bin=$1 src=$2
py=/usr/bin/python3
[ -x "$py" ] || py=python3
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$src"
db=$tmp/r.db
run() { "$bin" run scenarios/paper.ini --episodes 1 --db "$db" --quiet "$@" > /dev/null; }
run --spectrum sweep-predict --search greedy --trace full
run --spectrum sweep-predict --search greedy --trace full --radio.switch_penalty=0
run --spectrum random --search greedy --trace full
run --spectrum perfect --search lawnmower
"$bin" sweep scenarios/paper.ini --grid jammer.count=0,3 --seeds 1 --jobs 2 --spectrum random \
  --run.max_cycles=60 --db "$db" --quiet > /dev/null
"$py" tests/report/training_fixture.py "$db" --episodes 40 > /dev/null
# A real, short `cosearch train` too, once the command exists (IQL: an algorithm the fixture
# does not fake, so its curve is its own).
if "$bin" train --help > /dev/null 2>&1; then
  "$bin" train spectrum scenarios/paper.ini --algo iql --episodes 3 --slots 50 --db "$db" \
    --out "$tmp/spectrum.ckpt" --quiet > /dev/null
  test "$(sqlite3 "$db" "SELECT count(*) FROM training_curve WHERE algo = 'iql'")" = 3
fi

figures="fig07_spectrum_training fig08_channel_grid fig09_channel_choices fig10_search_training
fig11_targets_initial_tpm fig12_trajectories fig13_coverage_perfect fig14_coverage_spectrum
sweep_throughput_vs_jammers sweep_cycles_vs_jammers"
titles=("Fig. 7 " "Fig. 8 " "Fig. 9 " "Fig. 10 " "Fig. 11 " "Fig. 12 " "Fig. 13 " "Fig. 14 "
        "Throughput vs. jammer count" "Cycles to completion vs. jammer count")

# check_png FILE: PNG signature, an IHDR chunk first, width >= 400 px, height >= 200 px.
check_png() {
  "$py" - "$1" <<'PY'
import struct, sys
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{sys.argv[1]}: not a PNG"
length, kind = struct.unpack(">I4s", data[8:16])
assert kind == b"IHDR" and length == 13, f"{sys.argv[1]}: no IHDR chunk first"
w, h = struct.unpack(">II", data[16:24])
assert 400 <= w <= 4000 and 200 <= h <= 4000, f"{sys.argv[1]}: {w} x {h} px"
assert data[-8:-4] == b"IEND", f"{sys.argv[1]}: truncated (no IEND)"
PY
}

# 1. Every figure.
out=$tmp/full
"$bin" report "$db" --out "$out" > "$tmp/full.log"
for f in $figures; do
  test -f "$out/$f.png" || { echo "missing $f.png"; cat "$tmp/full.log"; exit 1; }
  check_png "$out/$f.png"
  grep -q "($f.png)" "$out/report.md" || { echo "report.md does not embed $f.png"; exit 1; }
done
for t in "${titles[@]}"; do
  grep -q "^### $t" "$out/report.md" || { echo "report.md lacks a section '$t'"; exit 1; }
done
grep -q "scenario \`scenarios/paper.ini\` · seed 1 · revision" "$out/report.md"
grep -q "^Every figure was drawn." "$out/report.md"
grep -q "^### Throughput by spectrum policy" "$out/report.md"   # the README tables
grep -q "^### The latest sweep" "$out/report.md"
grep -q "fixture" "$out/report.md"   # the fake training runs are visible as such
# Fig. 9 found the two runs that differ in the switch penalty.
grep -A6 "^### Fig. 9 " "$out/report.md" | grep -q "Data: runs [0-9]*, [0-9]* "

"$bin" report --help | grep -q -- "--out DIR"

# 2. --run 1,4: the sweep-predict run (penalty 0.1 only) and the perfect-spectrum lawnmower run.
# Fig. 8, 11-14 are drawn, Fig. 9 in part (one penalty value), the sweeps and training not.
out=$tmp/two
"$py" analysis/report.py "$db" --out "$out" --run 1,4 > /dev/null
for f in fig08_channel_grid fig09_channel_choices fig11_targets_initial_tpm fig12_trajectories \
         fig13_coverage_perfect fig14_coverage_spectrum; do
  check_png "$out/$f.png"
done
for f in fig07_spectrum_training fig10_search_training sweep_throughput_vs_jammers; do
  test ! -e "$out/$f.png"
done
grep -q "^- \*\*Fig. 9 .*(drawn in part): only one switch-penalty value" "$out/report.md"
grep -q "^- \*\*Throughput vs. jammer count\*\*: no sweep" "$out/report.md"
grep -q "restricted to runs 1, 4" "$out/report.md"
test "$(grep -c '^| [0-9]* | run |' "$out/report.md")" = 2   # the run table: runs 1 and 4

# 3. Only a summary-trace run: nothing to draw but the report says what is missing.
sdb=$tmp/summary.db out=$tmp/summary
"$bin" run scenarios/paper.ini --episodes 1 --trace summary --db "$sdb" --quiet > /dev/null
"$bin" report "$sdb" --out "$out" > /dev/null
test -f "$out/report.md"
test -z "$(ls "$out"/*.png 2>/dev/null)"
for t in "${titles[@]}"; do
  grep -q "^- \*\*$t" "$out/report.md" ||
    { echo "'Not drawn' lacks '$t'"; cat "$out/report.md"; exit 1; }
done
grep -q "no \`cosearch train\` run" "$out/report.md"

# 4. Foreign files: exit 2, one line on stderr naming the file, nothing written.
echo "not a database" > "$tmp/text.db"
sqlite3 "$tmp/plain.db" "CREATE TABLE t(a)"
cp "$sdb" "$tmp/newer.db"
sqlite3 "$tmp/newer.db" "UPDATE meta SET value = '99' WHERE key = 'schema_version'"
for f in text.db plain.db newer.db missing.db; do
  for how in cosearch python; do
    set +e
    if [ $how = cosearch ]; then
      "$bin" report "$tmp/$f" --out "$tmp/no-$f" 2> "$tmp/err"
    else
      "$py" analysis/report.py "$tmp/$f" --out "$tmp/no-$f" 2> "$tmp/err"
    fi
    rc=$?
    set -e
    test $rc -eq 2 || { echo "$how on $f: exit $rc, want 2"; cat "$tmp/err"; exit 1; }
    test "$(wc -l < "$tmp/err")" -eq 1 ||
      { echo "$how on $f: not one line"; cat "$tmp/err"; exit 1; }
    grep -q "^error: cosearch report: $tmp/$f: " "$tmp/err"
    test ! -e "$tmp/no-$f"
  done
done
grep -q "schema version 99 is newer" <("$py" analysis/report.py "$tmp/newer.db" 2>&1 || true)
echo "report: every figure drawn and valid; --run, missing data and foreign files handled"

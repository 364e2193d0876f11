#!/usr/bin/env bash
# The view page in a real browser (headless Chromium): it loads from the server, plays the
# episode to the end, and what the page shows must equal the database.
#
#   browser_test.sh COSEARCH ROOT replay|live [OUTDIR]
#
# replay: `cosearch view DB` over a small database (two runs: trace full and trace cycles);
#         the page plays run 1, episode 1 to its end.
# live:   `cosearch run --view 0 --view-wait`: the page follows the run as it happens; after
#         the commit it must show the stored episode's last cycle and coverage.
# Both check the DOM's cycle counter and coverage against the database, that the map canvas
# is not blank, and save a screenshot OUTDIR/view_MODE.png (default OUTDIR: a temp dir).
# Exits 77 (CTest: skipped) when chromium is not installed.
set -euo pipefail
cosearch=$1
root=$2
mode=$3
out=${4:-}
chromium=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$chromium" ]; then
  echo "SKIP: chromium not installed (Debian package chromium; .ci/install-deps installs it)"
  exit 77
fi
tmp=$(mktemp -d)
pid=""
cleanup() {
  if [ -n "$pid" ]; then kill -INT "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
[ -n "$out" ] || out=$tmp
mkdir -p "$out"
db=$tmp/view.db
fail() {
  echo "FAIL: $*" >&2
  [ -f "$tmp/chromium.log" ] && tail -n 5 "$tmp/chromium.log" >&2
  [ -f "$tmp/dom.html" ] && head -c 3000 "$tmp/dom.html" >&2
  exit 1
}

# Waits for "PATTERN:PORT" or ":PORT/" in a log and prints the port.
wait_port() {
  local log=$1
  for _ in $(seq 1 300); do
    local p
    p=$(grep -oE '127\.0\.0\.1:[0-9]+' "$log" 2>/dev/null | head -1 | cut -d: -f2 || true)
    if [ -n "$p" ]; then echo "$p"; return 0; fi
    sleep 0.1
  done
  cat "$log" >&2
  return 1
}

if [ "$mode" = replay ]; then
  "$cosearch" run "$root/scenarios/paper.ini" --episodes 2 --seed 11 --trace full --db "$db" \
    --quiet > /dev/null
  "$cosearch" run "$root/scenarios/paper.ini" --episodes 1 --seed 12 --trace cycles --db "$db" \
    --quiet > /dev/null
  run=1
  episode=1
  "$cosearch" view "$db" --port 0 > "$tmp/server.log" 2>&1 &
  pid=$!
  port=$(wait_port "$tmp/server.log")
  url="http://127.0.0.1:$port/?run=$run&episode=$episode&autoplay=1&speed=max&truth=1"
elif [ "$mode" = live ]; then
  episode=0
  "$cosearch" run "$root/scenarios/paper.ini" --episodes 1 --seed 13 --trace full --db "$db" \
    --quiet --view 0 --view-wait --view-pace 40 > "$tmp/run.out" 2> "$tmp/server.log" &
  pid=$!
  port=$(wait_port "$tmp/server.log")
  url="http://127.0.0.1:$port/?autoplay=1&truth=1"
else
  echo "usage: browser_test.sh COSEARCH ROOT replay|live [OUTDIR]" >&2
  exit 2
fi

# The page marks <body data-state="ended"> once it shows the last cycle (or ?stop=K; live:
# once the run is stored). Chromium runs in real time, driven over the DevTools protocol
# (tests/scenarios/view/devtools.py waits for that mark, up to 120 s); the DOM goes to dom.html.
play_to_end() {
  timeout 150 python3 "$root/tests/scenarios/view/devtools.py" dom "$chromium" "$1" > "$tmp/dom.html" \
    2>>"$tmp/chromium.log"
}
play_to_end "$url" || fail "the page did not reach the end of the episode"

if [ "$mode" = live ]; then
  run=$(grep -oE 'data-run="[0-9]+"' "$tmp/dom.html" | grep -oE '[0-9]+')
  [ -n "$run" ] || fail "the live page does not name the stored run"
fi
cycles_db=$(sqlite3 "$db" "SELECT cycles FROM search_steps WHERE run_id = $run AND episode = $episode")
coverage_db=$(sqlite3 "$db" "SELECT printf('%.6f', coverage) FROM coverage_curve WHERE run_id = $run AND episode = $episode ORDER BY cycle DESC LIMIT 1")
cycle_dom=$(grep -oE '<span id="cycle">[0-9]+</span>' "$tmp/dom.html" | grep -oE '[0-9]+')
coverage_dom=$(grep -oE 'id="coverage" data-value="[0-9.]+"' "$tmp/dom.html" | grep -oE '[0-9]+\.[0-9]+')
ink=$(grep -oE 'id="ink" hidden="" data-value="[0-9]+"' "$tmp/dom.html" | grep -oE '[0-9]+"$' | tr -d '"')
echo "$mode: run $run episode $episode: cycle DOM $cycle_dom / DB $cycles_db," \
  "coverage DOM $coverage_dom / DB $coverage_db, map ink $ink px"
[ "$cycle_dom" = "$cycles_db" ] || fail "cycle counter $cycle_dom != database $cycles_db"
[ "$coverage_dom" = "$coverage_db" ] || fail "coverage $coverage_dom != database $coverage_db"
# Not blank: the 25 x 25 map alone paints every sampled pixel of its 520 x 520 canvas.
[ "${ink:-0}" -gt 1000 ] || fail "the map canvas is blank ($ink pixels drawn)"

if [ "$mode" = replay ]; then
  # Mid-episode too: ?stop=20 plays to cycle 20, whose coverage is not the trivial 1.
  play_to_end "$url&stop=20" || fail "the page did not stop at cycle 20"
  mid_db=$(sqlite3 "$db" "SELECT printf('%.6f', coverage) FROM coverage_curve WHERE run_id = $run AND episode = $episode AND cycle = 20")
  mid_cycle=$(grep -oE '<span id="cycle">[0-9]+</span>' "$tmp/dom.html" | grep -oE '[0-9]+')
  mid_dom=$(grep -oE 'id="coverage" data-value="[0-9.]+"' "$tmp/dom.html" | grep -oE '[0-9]+\.[0-9]+')
  echo "replay: stopped at cycle $mid_cycle: coverage DOM $mid_dom / DB $mid_db"
  [ "$mid_cycle" = 20 ] || fail "stopped at cycle $mid_cycle, not 20"
  [ "$mid_dom" = "$mid_db" ] || fail "coverage at cycle 20: $mid_dom != database $mid_db"
fi

# The screenshot, the same way; a PNG of a drawn page is tens of KB.
shot="$out/view_$mode.png"
shot_url="$url"
# A replay is pictured mid-episode (cycle 25), where the map still shows work left.
[ "$mode" = replay ] && shot_url="$url&stop=25"
if [ "$mode" = live ]; then
  # The run is over: the server replays its stored episode to a new page from the live feed.
  shot_url="http://127.0.0.1:$port/?autoplay=1&truth=1"
fi
# In real time over the DevTools protocol: it waits for the page to reach its end.
timeout 150 python3 "$root/tests/scenarios/view/devtools.py" shot "$chromium" "$shot_url" "$shot" \
  2>>"$tmp/chromium.log" > /dev/null || fail "no screenshot: $(tail -3 "$tmp/chromium.log")"
[ -s "$shot" ] || fail "no screenshot"
size=$(stat -c %s "$shot")
[ "$size" -gt 20000 ] || fail "the screenshot is nearly empty ($size bytes)"
echo "$mode: screenshot $shot ($size bytes)"

if [ "$mode" = live ]; then
  # The run kept serving after its commit; SIGINT ends it with status 0.
  kill -INT "$pid"
  status=0
  wait "$pid" || status=$?
  pid=""
  [ "$status" = 0 ] || fail "cosearch run --view exited $status after SIGINT"
fi
echo "PASS"

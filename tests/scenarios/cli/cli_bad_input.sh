#!/usr/bin/env bash
# Each kind of bad input gives one error line naming the file, the key and the value, exit
# status 2, and no database file.
set -uo pipefail
bin=$1 src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
fail=0
check() {  # check NAME EXPECTED-SUBSTRING ARGS...
  local name=$1 want=$2; shift 2
  "$bin" "$@" > out.txt 2> err.txt; local rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL $name: exit $rc, want 2"; cat err.txt; fail=1; fi
  if ! grep -qF -- "$want" err.txt; then echo "FAIL $name: stderr lacks '$want':"; cat err.txt; fail=1; fi
  if [ -e x.db ]; then echo "FAIL $name: x.db was written"; rm -f x.db*; fail=1; fi
  echo "ok $name: $(head -1 err.txt)"
}
printf '[radio]\nfrequency = 2e9\n' > unknown.ini
check unknown_key 'unknown.ini:2: radio.frequency = "2e9": unknown key' run unknown.ini --db x.db
printf '[jammer]\npower_dbm = abc\n' > type.ini
check wrong_type 'type.ini:2: jammer.power_dbm = "abc": expected a number in dBm' run type.ini --db x.db
printf '[sensor]\np_f = 1.5\n' > prob.ini
check probability 'prob.ini:2: sensor.p_f = "1.5"' run prob.ini --db x.db
printf '[radio]\nbandwidth_hz = -1e6\n' > power.ini
check negative_linear 'power.ini:2: radio.bandwidth_hz' run power.ini --db x.db
printf '[radio]\nupload_slots = 0\n' > nc.ini
check zero_upload_slots 'nc.ini:2: radio.upload_slots = "0"' run nc.ini --db x.db
printf '[uav]\ncount = 626\nstart_cells =\n' > uavs.ini
check more_uavs_than_cells 'uavs.ini:2: uav.count = "626": more UAVs than the 625 cells' run uavs.ini --db x.db
printf '[jammer]\ncount = 1\npositions_m = 7000,100\n' > jam.ini
check jammer_outside 'jam.ini:3: jammer.positions_m' run jam.ini --db x.db
check unreadable 'missing.ini: cannot read the scenario file' run missing.ini --db x.db
check override '--jammer.count: jammer.count = "many": expected a whole number' run --jammer.count=many --db x.db
check policy '--spectrum = "psychic": unknown channel policy' run --spectrum psychic --db x.db
check imitation_task 'learning.imitation_episodes = "10": only the search task' train spectrum --learning.imitation_episodes=10 --episodes 20 --db x.db
check imitation_algo 'learning.imitation_episodes = "10": needs --algo mappo or ippo' train search --algo qmix --learning.imitation_episodes=10 --episodes 20 --db x.db
printf 'not a database\n' > foreign.db
check foreign_db 'foreign.db' query foreign.db throughput
exit $fail

# Sourced by the CLI tests that signal a running command. wait_for_handlers PID returns once
# the process catches SIGINT (bit 1) and SIGTERM (bit 14 of SigCgt in /proc/PID/status), that
# is once its InterruptGuard is in place, so a signal sent next is handled, whatever the
# machine's speed; it fails after 60 s.
wait_for_handlers() {
  local pid=$1 mask
  for _ in $(seq 1200); do
    mask=$(awk '/^SigCgt:/ {print $2}' "/proc/$pid/status" 2> /dev/null || echo 0)
    if (( (16#${mask:-0} & 0x4002) == 0x4002 )); then return 0; fi
    sleep 0.05
  done
  echo "FAIL: process $pid never caught SIGINT and SIGTERM"
  return 1
}

"""Load: 32 concurrent Python clients step through `cosearch serve --threads 2` for a bounded
time; every episode's trajectory digest must equal the in-process one (server_reference), and
the server's resident memory must stay flat from one round to the next.
Usage: load_test.py COSEARCH SERVER_REFERENCE SOURCE_DIR"""

import os
import signal
import sys
import threading
import time

import server_testlib as lib

cosearch, ref_binary, src = sys.argv[1:4]
lib.add_client_path(src)
from cosearch_client import CosearchEnv  # noqa: E402

CLIENTS = 32
SEEDS = [1, 2, 3, 4]
SPECTRUM_SLOTS = 60
SEARCH_OVERRIDES = {"run.max_cycles": 15}
# Growth allowed between the two rounds' end states (allocator slack, not a leak).
RSS_SLACK_KB = int(os.environ.get("COSEARCH_RSS_SLACK_KB", "4096"))

refs = {}
for s in SEEDS:
    refs[("spectrum", s)] = lib.reference(ref_binary, "spectrum", s, slots=SPECTRUM_SLOTS)[0]
    refs[("search", s)] = lib.reference(ref_binary, "search", s, overrides=SEARCH_OVERRIDES)[0]


def round_of(port, seconds):
    stats = {"episodes": 0, "steps": 0, "bad": [], "errors": []}
    lock = threading.Lock()
    deadline = time.monotonic() + seconds

    def client(i):
        task = "spectrum" if i % 2 == 0 else "search"
        try:
            env = CosearchEnv("127.0.0.1", port, task=task,
                              slots=SPECTRUM_SLOTS if task == "spectrum" else None,
                              overrides=SEARCH_OVERRIDES if task == "search" else None)
            ep = 0
            while time.monotonic() < deadline:
                seed = SEEDS[(i + ep) % len(SEEDS)]
                digest, steps, _, _ = lib.run_episode(env, seed)
                with lock:
                    stats["episodes"] += 1
                    stats["steps"] += steps
                    if digest != refs[(task, seed)]:
                        stats["bad"].append((i, task, seed))
                ep += 1
            env.close()
        except Exception as e:  # noqa: BLE001 - reported as a failure below
            with lock:
                stats["errors"].append("client %d: %r" % (i, e))

    threads = [threading.Thread(target=client, args=(i,)) for i in range(CLIENTS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return stats


proc, port = lib.start_server(cosearch, "--threads", "2")
ok = True
try:
    rss0 = lib.vm_rss_kb(proc.pid)
    t0 = time.monotonic()
    r1 = round_of(port, 5.0)
    time.sleep(0.5)
    rss1 = lib.vm_rss_kb(proc.pid)
    print("round 1: %d episodes, %d steps in %.1f s, %d mismatches, %d errors; VmRSS %d -> %d kB"
          % (r1["episodes"], r1["steps"], time.monotonic() - t0, len(r1["bad"]),
             len(r1["errors"]), rss0, rss1))
    r2 = round_of(port, 3.0)
    time.sleep(0.5)
    rss2 = lib.vm_rss_kb(proc.pid)
    print("round 2: %d episodes, %d steps, %d mismatches, %d errors; VmRSS %d kB (%+d kB)"
          % (r2["episodes"], r2["steps"], len(r2["bad"]), len(r2["errors"]), rss2, rss2 - rss1))
    for r in (r1, r2):
        for e in r["errors"][:5]:
            print("error:", e)
        for b in r["bad"][:5]:
            print("mismatch:", b)
        if r["errors"] or r["bad"] or r["episodes"] < CLIENTS:
            ok = False
    if rss2 - rss1 > RSS_SLACK_KB:
        print("FAIL: server memory grew by %d kB between rounds" % (rss2 - rss1))
        ok = False
finally:
    proc.send_signal(signal.SIGTERM)
    rc = proc.wait(timeout=10)
    if rc != 0:
        print("FAIL: server exit status %d" % rc)
        ok = False
print("all ok" if ok else "FAILED")
sys.exit(0 if ok else 1)

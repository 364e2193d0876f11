#!/usr/bin/env python3
"""Steps per second from one Python client over loopback: one connection, one environment,
sequential calls, per task, through the PettingZoo-style step() (dicts) and step_arrays()
(arrays), with compact steps (protocol version 2) and, with --protocols, JSON steps (version
1) beside them. With --cosearch the script starts `cosearch serve` itself, reports the
server's CPU time per step as well as the client's, and afterwards prints the in-process
rates of `cosearch bench server` from the same run:

    /usr/bin/python3 analysis/python/examples/bench_client.py --cosearch build/bin/cosearch

Against a running server instead (no server CPU, no in-process figures):

    cosearch serve --port 5555 &
    python3 analysis/python/examples/bench_client.py --port 5555

The machine's load average is printed with the figures: on a shared machine the rates vary
with it, the CPU times per step much less.
"""

import argparse
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from cosearch_client import CosearchEnv  # noqa: E402

_TICK = os.sysconf("SC_CLK_TCK")


def bench_arrays(env, seconds):
    rep = env.reset_arrays(seed=1)
    steps, t0 = 0, time.perf_counter()
    end = t0 + seconds
    while True:
        acts = rep.arrays["mask"].argmax(axis=1).tolist()  # the first allowed action
        rep = env.step_arrays(acts)
        steps += 1
        if rep.header["terminated"] or rep.header["truncated"]:
            rep = env.reset_arrays(seed=steps)
            if time.perf_counter() > end:
                break
        elif steps % 256 == 0 and time.perf_counter() > end:
            break
    return steps, time.perf_counter() - t0


def bench_dicts(env, seconds):
    obs, infos = env.reset(seed=1)
    steps, t0 = 0, time.perf_counter()
    end = t0 + seconds
    while True:
        actions = {a: int(infos[a]["action_mask"].argmax()) for a in env.agents}
        obs, rewards, terms, truncs, infos = env.step(actions)
        steps += 1
        if not env.agents:
            obs, infos = env.reset(seed=steps)
            if time.perf_counter() > end:
                break
        elif steps % 256 == 0 and time.perf_counter() > end:
            break
    return steps, time.perf_counter() - t0


APIS = {"dicts": ("step()", bench_dicts), "arrays": ("step_arrays()", bench_arrays)}


def process_cpu_seconds(pid):
    """User + system CPU seconds of process `pid` (all its threads), from /proc."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / _TICK


def load_average():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def start_server(cosearch, threads):
    proc = subprocess.Popen([cosearch, "serve", "--port", "0", "--threads", str(threads)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    if not line.startswith("listening on "):
        proc.kill()
        raise SystemExit("cosearch serve did not start: %r %s" % (line, proc.stderr.read()))
    return proc, int(line.rsplit(":", 1)[1])


def in_process_rates(cosearch, quick):
    """The rows of `cosearch bench server --json` ({"case", "metric", "value", ...})."""
    cmd = [cosearch, "bench", "server", "--json"] + (["--quick"] if quick else [])
    out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                         text=True).stdout
    return [json.loads(line) for line in out.splitlines() if line.startswith("{")]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cosearch", help="the cosearch binary: start its server on a free port "
                    "and print its in-process rates too")
    ap.add_argument("--threads", type=int, default=2, help="server threads (with --cosearch)")
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=5555)
    ap.add_argument("--seconds", type=float, default=5.0, help="per figure")
    ap.add_argument("--tasks", default="spectrum,search")
    ap.add_argument("--apis", default="dicts,arrays", help="dicts (step()), arrays (step_arrays())")
    ap.add_argument("--protocols", default="compact",
                    help="compact (version-2 binary steps), json (version-1 JSON steps)")
    ap.add_argument("--json", action="store_true", help="one JSON object per figure")
    args = ap.parse_args()

    server, port = None, args.port
    if args.cosearch:
        server, port = start_server(args.cosearch, args.threads)
    rows = []
    try:
        for task in args.tasks.split(","):
            for protocol in args.protocols.split(","):
                with CosearchEnv(args.host, port, task=task,
                                 compact=(protocol == "compact")) as env:
                    if protocol == "compact" and not env.compact:
                        print("note: the server speaks version %d only: JSON steps" % env.version,
                              file=sys.stderr)
                    for api in args.apis.split(","):
                        label, fn = APIS[api]
                        c0 = time.process_time()
                        s0 = process_cpu_seconds(server.pid) if server else None
                        steps, wall = fn(env, args.seconds)
                        row = {"task": task, "api": label, "protocol": protocol,
                               "steps_per_s": steps / wall,
                               "client_cpu_us_per_step": (time.process_time() - c0) / steps * 1e6,
                               "load": load_average()}
                        if server:
                            row["server_cpu_us_per_step"] = (
                                (process_cpu_seconds(server.pid) - s0) / steps * 1e6)
                        rows.append(row)
                        if args.json:
                            print(json.dumps(row), flush=True)
    finally:
        if server:
            server.terminate()
            server.wait()
    if not args.json:
        print("one Python client over loopback (%s), one environment, sequential calls"
              % sys.executable)
        print("%-9s %-14s %-8s %10s %12s %12s  %s" % ("task", "call", "protocol", "steps/s",
                                                    "client us", "server us", "load average"))
        for r in rows:
            srv = r.get("server_cpu_us_per_step")
            print("%-9s %-14s %-8s %10.0f %12.1f %12s  %s" % (
                r["task"], r["api"], r["protocol"], r["steps_per_s"],
                r["client_cpu_us_per_step"], "%.1f" % srv if srv is not None else "-", r["load"]))
    if args.cosearch:
        # After the Python runs, so that the two do not compete for the cores.
        load = load_average()
        rates = in_process_rates(args.cosearch, quick=args.seconds < 1)
        for r in rates:
            if args.json:
                print(json.dumps({"task": r["case"], "api": r["metric"],
                                  "steps_per_s": r["value"], "load": load}))
        if not args.json:
            print("cosearch bench server (same run, load average %s):" % load)
            for r in rates:
                print("%-9s %-28s %12.4g %s" % (r["case"], r["metric"], r["value"], r["unit"]))


if __name__ == "__main__":
    main()

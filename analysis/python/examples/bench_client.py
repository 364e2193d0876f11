#!/usr/bin/env python3
"""Steps per second from one Python client over loopback, per task, with the array API
(step_arrays) and the PettingZoo-style dict API (step). Compare with the in-process rate of
`cosearch bench server`.

    cosearch serve --port 5555 &
    python3 analysis/python/examples/bench_client.py --seconds 5
"""

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from cosearch_client import CosearchEnv  # noqa: E402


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
    return steps / (time.perf_counter() - t0)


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
    return steps / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=5555)
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--tasks", default="spectrum,search")
    ap.add_argument("--json", action="store_true", help="one JSON object per figure")
    args = ap.parse_args()
    for task in args.tasks.split(","):
        with CosearchEnv(args.host, args.port, task=task) as env:
            for api, fn in (("arrays", bench_arrays), ("dicts", bench_dicts)):
                rate = fn(env, args.seconds)
                if args.json:
                    print('{"task":"%s","api":"%s","steps_per_s":%.1f}' % (task, api, rate))
                else:
                    print("%-9s %-7s %10.0f steps/s" % (task, api, rate))


if __name__ == "__main__":
    main()

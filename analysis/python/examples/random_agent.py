#!/usr/bin/env python3
"""A random masked agent on `cosearch serve`: prints each episode's return and metrics.

    cosearch serve --port 5555 &
    python3 analysis/python/examples/random_agent.py --task search --episodes 3
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from cosearch_client import CosearchEnv  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=5555)
    ap.add_argument("--task", default="spectrum", choices=["spectrum", "search"])
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--slots", type=int, default=None, help="spectrum episode length")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="scenario override, e.g. --set run.max_cycles=100")
    args = ap.parse_args()
    overrides = dict(kv.split("=", 1) for kv in args.set)
    rng = np.random.default_rng(args.seed)
    with CosearchEnv(args.host, args.port, task=args.task, overrides=overrides, slots=args.slots) as env:
        for ep in range(args.episodes):
            obs, infos = env.reset(seed=args.seed + ep)
            ret, steps = 0.0, 0
            while env.agents:
                actions = {a: int(rng.choice(np.flatnonzero(infos[a]["action_mask"])))
                           for a in env.agents}
                obs, rewards, terms, truncs, infos = env.step(actions)
                ret += sum(rewards.values())
                steps += 1
            metrics = infos[env.possible_agents[0]]["episode"]
            shown = ", ".join("%s %.4g" % kv for kv in metrics.items())
            print("episode %d: %d steps, return %.4f; %s" % (ep, steps, ret, shown))


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""A tiny independent policy-gradient (REINFORCE with a mean baseline, parameters shared by
all agents) trained on `cosearch serve`. Needs PyTorch; without it, says so and exits 0.

    cosearch serve --port 5555 &
    python3 analysis/python/examples/train_torch.py --task spectrum --episodes 20 --slots 200
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

try:
    import torch
except ImportError:
    print("train_torch.py: PyTorch is not installed (pip install torch); nothing to do")
    sys.exit(0)

from cosearch_client import CosearchEnv  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=5555)
    ap.add_argument("--task", default="spectrum", choices=["spectrum", "search"])
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--slots", type=int, default=200)
    ap.add_argument("--lr", type=float, default=3e-3)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    torch.manual_seed(args.seed)
    env = CosearchEnv(args.host, args.port, task=args.task,
                      slots=args.slots if args.task == "spectrum" else None)
    rep = env.reset_arrays(seed=args.seed)
    obs_dim, n_actions = env.spec["obs_dim"], env.spec["num_actions"]
    policy = torch.nn.Sequential(torch.nn.Linear(obs_dim, 64), torch.nn.Tanh(),
                                 torch.nn.Linear(64, n_actions))
    opt = torch.optim.Adam(policy.parameters(), lr=args.lr)
    for ep in range(args.episodes):
        if ep > 0:
            rep = env.reset_arrays(seed=args.seed + ep)
        logps, rewards = [], []
        done = False
        while not done:
            obs = torch.from_numpy(np.array(rep.arrays["obs"]))
            mask = torch.from_numpy(np.array(rep.arrays["mask"], dtype=bool))
            logits = policy(obs).masked_fill(~mask, -1e9)
            dist = torch.distributions.Categorical(logits=logits)
            act = dist.sample()
            logps.append(dist.log_prob(act))
            rep = env.step_arrays(act.tolist())
            rewards.append(torch.from_numpy(np.array(rep.arrays["reward"])))
            done = rep.header["terminated"] or rep.header["truncated"]
        r = torch.stack(rewards)                      # [T, n]
        ret = torch.flip(torch.cumsum(torch.flip(r, [0]), 0), [0])  # undiscounted return-to-go
        adv = (ret - ret.mean()) / (ret.std() + 1e-8)
        loss = -(torch.stack(logps) * adv).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
        metrics = rep.header.get("metrics", {})
        shown = ", ".join("%s %.4g" % kv for kv in list(metrics.items())[:2])
        print("episode %d: return %.3f per agent; %s" % (ep, float(r.sum(0).mean()), shown))
    env.close()


if __name__ == "__main__":
    main()

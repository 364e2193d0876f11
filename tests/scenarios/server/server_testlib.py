"""Shared helpers of the server's Python tests: start `cosearch serve`, the action rule of
tests/scenarios/server/trajectory.h, and trajectory digests comparable with server_reference's."""

import hashlib
import json
import os
import re
import select
import subprocess
import sys
import tempfile

import numpy as np


def add_client_path(src):
    sys.path.insert(0, os.path.join(src, "analysis", "python"))


def start_server(cosearch, *extra):
    """Starts `cosearch serve --port 0 ...`; returns (process, port)."""
    p = subprocess.Popen([cosearch, "serve", "--port", "0", *extra], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    ready, _, _ = select.select([p.stdout], [], [], 20)
    if not ready:
        p.kill()
        raise RuntimeError("cosearch serve printed nothing in 20 s")
    line = p.stdout.readline()
    m = re.match(r"listening on 127\.0\.0\.1:(\d+)$", line.strip())
    if not m:
        p.kill()
        raise RuntimeError("unexpected first line %r; stderr %r" % (line, p.stderr.read()))
    return p, int(m.group(1))


def rule_action(t, agent, seed, mask):
    """The first allowed action at or after (7 t + 3 agent + seed) mod A (trajectory.h)."""
    a_count = len(mask)
    start = (t * 7 + agent * 3 + seed) % a_count
    for k in range(a_count):
        a = (start + k) % a_count
        if mask[a]:
            return a
    raise AssertionError("no allowed action")


def run_episode(env, seed):
    """One episode through the PettingZoo-style API with the rule's actions. Returns
    (sha256 hex of the trajectory bytes, steps, reward_sum, episode metrics)."""
    h = hashlib.sha256()
    obs, infos = env.reset(seed=seed)
    agents = list(env.possible_agents)

    def record(rewards=None):
        if rewards is not None:
            h.update(np.array([rewards[a] for a in agents], dtype=np.float32).tobytes())
        h.update(np.stack([obs[a] for a in agents]).astype(np.float32).tobytes())
        h.update(np.stack([infos[a]["action_mask"] for a in agents]).astype(np.uint8).tobytes())
        h.update(np.asarray(env.state(), dtype=np.float32).tobytes())

    record()
    t, reward_sum = 0, 0.0
    while env.agents:
        actions = {a: rule_action(t, i, seed, infos[a]["action_mask"]) for i, a in enumerate(agents)}
        obs, rewards, terms, truncs, infos = env.step(actions)
        t += 1
        for a in agents:
            reward_sum += rewards[a]
        record(rewards)
    return h.hexdigest(), t, reward_sum, infos[agents[0]]["episode"]


def reference(ref_binary, task, seed, slots=None, overrides=None):
    """The in-process episode from server_reference: (sha256 hex, steps, reward_sum, metrics)."""
    with tempfile.NamedTemporaryFile(suffix=".bin") as f:
        args = [ref_binary, task, str(seed), f.name]
        if slots is not None:
            args.append("slots=%d" % slots)
        for k, v in (overrides or {}).items():
            args.append("%s=%s" % (k, v))
        out = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
        digest = hashlib.sha256(open(f.name, "rb").read()).hexdigest()
    return digest, out["steps"], out["reward_sum"], out["metrics"]


def vm_rss_kb(pid):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")

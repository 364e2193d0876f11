"""End to end through `cosearch serve` with the Python client: seeded episodes equal the
in-process ones (server_reference) byte for byte, with the same rewards and final coverage,
with compact steps (protocol version 2) and JSON steps, which give equal step() results;
error replies for masked, out-of-range and out-of-order requests; SIGTERM stops the server.
Usage: python_e2e_test.py COSEARCH SERVER_REFERENCE SOURCE_DIR"""

import signal
import sys

import server_testlib as lib

cosearch, ref_binary, src = sys.argv[1:4]
lib.add_client_path(src)
from cosearch_client import CosearchEnv, CosearchError  # noqa: E402

failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


proc, port = lib.start_server(cosearch, "--threads", "2")
try:
    for compact in (True, False):
        how = "compact steps" if compact else "JSON steps"
        # Spectrum: 40 slots, seed 21.
        env = CosearchEnv("127.0.0.1", port, task="spectrum", slots=40, compact=compact)
        check(env.compact == compact and env.version == 2,
              "%s: version %d, compact %s" % (how, env.version, env.compact))
        got = lib.run_episode(env, 21)
        ref = lib.reference(ref_binary, "spectrum", 21, slots=40)
        check(got[0] == ref[0], "%s: spectrum trajectory bytes equal in-process (%s)"
              % (how, got[0][:16]))
        check(got[1] == ref[1] == 40, "%s: spectrum steps %d == %d" % (how, got[1], ref[1]))
        check(got[2] == ref[2], "%s: spectrum reward sum %r == %r" % (how, got[2], ref[2]))
        check(got[3]["genie_fraction"] == ref[3]["genie_fraction"],
              "%s: spectrum genie_fraction %r == %r"
              % (how, got[3]["genie_fraction"], ref[3]["genie_fraction"]))
        # A second episode on the same connection (the task instance is reused).
        got = lib.run_episode(env, 22)
        ref = lib.reference(ref_binary, "spectrum", 22, slots=40)
        check(got[0] == ref[0], "%s: second spectrum episode on the connection equal in-process"
              % how)
        env.close()

        # Search: 30 cycles, seed 8.
        ov = {"run.max_cycles": 30}
        env = CosearchEnv("127.0.0.1", port, task="search", overrides=ov, compact=compact)
        got = lib.run_episode(env, 8)
        ref = lib.reference(ref_binary, "search", 8, overrides=ov)
        check(got[0] == ref[0], "%s: search trajectory bytes equal in-process (%s)"
              % (how, got[0][:16]))
        check(got[1] == ref[1], "%s: search steps %d == %d" % (how, got[1], ref[1]))
        check(got[2] == ref[2], "%s: search reward sum %r == %r" % (how, got[2], ref[2]))
        check(got[3]["coverage"] == ref[3]["coverage"],
              "%s: search final coverage %r == %r" % (how, got[3]["coverage"], ref[3]["coverage"]))
        env.close()

    # Compact and JSON steps give the same PettingZoo-style results, infos included.
    for task, kw in (("spectrum", {"slots": 25}), ("search", {"overrides": {"run.max_cycles": 20}})):
        envs = [CosearchEnv("127.0.0.1", port, task=task, compact=c, **kw) for c in (True, False)]
        (obs_c, infos_c), (obs_j, infos_j) = [e.reset(seed=4) for e in envs]
        same, t = True, 0
        while envs[0].agents:
            actions = {a: lib.rule_action(t, i, 4, infos_c[a]["action_mask"])
                       for i, a in enumerate(envs[0].possible_agents)}
            rc, rj = [e.step(actions) for e in envs]
            t += 1
            for a in envs[0].possible_agents:
                ic, ij = dict(rc[4][a]), dict(rj[4][a])
                same = same and (ic.pop("action_mask") == ij.pop("action_mask")).all()
                same = same and ic == ij and type(ic.get("cycles")) is type(ij.get("cycles"))
                same = same and (rc[0][a] == rj[0][a]).all() and rc[1][a] == rj[1][a]
                same = same and rc[2][a] == rj[2][a] and rc[3][a] == rj[3][a]
            infos_c = rc[4]
        check(same and t > 0 and not envs[1].agents,
              "%s: compact and JSON step() results equal over %d steps (infos %s)"
              % (task, t, sorted(k for k in infos_c["uav_0"] if k != "action_mask")))
        for e in envs:
            e.close()

    ov = {"run.max_cycles": 30}
    env = CosearchEnv("127.0.0.1", port, task="search", overrides=ov)
    # Robustness through the client: a masked action, then the environment still works.
    obs, infos = env.reset(seed=1)
    masked = [a for a in range(env.num_actions()) if not infos["uav_0"]["action_mask"][a]]
    check(len(masked) > 0, "search agent 0 starts with a masked action")
    actions = {a: lib.rule_action(0, i, 1, infos[a]["action_mask"]) for i, a in enumerate(env.agents)}
    bad = dict(actions, uav_0=masked[0])
    try:
        env.step(bad)
        check(False, "masked action raises")
    except CosearchError as e:
        check("is masked" in str(e) and not e.fatal, "masked action: %s" % e)
    try:
        env.step(dict(actions, uav_0=99))
        check(False, "out-of-range action raises")
    except CosearchError as e:
        check("out of range" in str(e), "out-of-range action: %s" % e)
    try:
        env.conn.request({"type": "step", "actions": [0]})
        check(False, "wrong action count raises")
    except CosearchError as e:
        check("wrong number of actions" in str(e), "wrong count: %s" % e)
    try:
        env.step_arrays([0])
        check(False, "wrong action count raises (compact client)")
    except CosearchError as e:
        check("wrong number of actions" in str(e), "wrong count (compact client): %s" % e)
    try:
        env.step_arrays([2 ** 40] * env.spec["num_agents"])
        check(False, "an action beyond i32 raises")
    except CosearchError as e:
        check("out of range" in str(e), "an action beyond i32: %s" % e)
    obs, rewards, terms, truncs, infos = env.step(actions)
    check(set(rewards) == set(env.possible_agents), "a valid step after the errors works")
    try:
        env.conn.request({"type": "reset", "task": "search", "overrides": {"uav.count": "x"}})
        check(False, "bad override raises")
    except CosearchError as e:
        check("uav.count" in str(e), "bad override: %s" % e)
    try:
        env.conn.request({"type": "step", "actions": [0] * env.spec["num_agents"]})
        check(False, "step after a failed reset raises")
    except CosearchError as e:
        check("step before reset" in str(e), "step after a failed reset: %s" % e)
    env.close()

    # Oversized: fatal error, then the connection is closed; the server keeps serving.
    env = CosearchEnv("127.0.0.1", port, task="spectrum")
    env.conn.send_raw((2 << 20).to_bytes(4, "little"))
    try:
        env.conn.recv()
        check(False, "oversized message raises")
    except CosearchError as e:
        check(e.fatal and "exceeds the limit" in str(e), "oversized: %s" % e)
    env2 = CosearchEnv("127.0.0.1", port, task="spectrum", slots=3)
    env2.reset(seed=1)
    check(len(env2.agents) == env2.spec["num_agents"] > 0, "a new client is served after that")
    env2.close()
finally:
    proc.send_signal(signal.SIGTERM)
    try:
        rc = proc.wait(timeout=10)
    except Exception:
        proc.kill()
        rc = None
check(rc == 0, "SIGTERM stops the server cleanly (exit %r)" % rc)

if failures:
    print("%d failure(s)" % len(failures))
    sys.exit(1)
print("all ok")

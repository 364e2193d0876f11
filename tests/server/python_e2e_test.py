"""End to end through `cosearch serve` with the Python client: seeded episodes equal the
in-process ones (server_reference) byte for byte, with the same rewards and final coverage;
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
    # Spectrum: 40 slots, seed 21.
    env = CosearchEnv("127.0.0.1", port, task="spectrum", slots=40)
    got = lib.run_episode(env, 21)
    ref = lib.reference(ref_binary, "spectrum", 21, slots=40)
    check(got[0] == ref[0], "spectrum trajectory bytes equal in-process (%s)" % got[0][:16])
    check(got[1] == ref[1] == 40, "spectrum steps %d == %d" % (got[1], ref[1]))
    check(got[2] == ref[2], "spectrum reward sum %r == %r" % (got[2], ref[2]))
    check(got[3]["genie_fraction"] == ref[3]["genie_fraction"],
          "spectrum genie_fraction %r == %r" % (got[3]["genie_fraction"], ref[3]["genie_fraction"]))
    # A second episode on the same connection (the task instance is reused).
    got = lib.run_episode(env, 22)
    ref = lib.reference(ref_binary, "spectrum", 22, slots=40)
    check(got[0] == ref[0], "second spectrum episode on the connection equal in-process")
    env.close()

    # Search: 30 cycles, seed 8.
    ov = {"run.max_cycles": 30}
    env = CosearchEnv("127.0.0.1", port, task="search", overrides=ov)
    got = lib.run_episode(env, 8)
    ref = lib.reference(ref_binary, "search", 8, overrides=ov)
    check(got[0] == ref[0], "search trajectory bytes equal in-process (%s)" % got[0][:16])
    check(got[1] == ref[1], "search steps %d == %d" % (got[1], ref[1]))
    check(got[2] == ref[2], "search reward sum %r == %r" % (got[2], ref[2]))
    check(got[3]["coverage"] == ref[3]["coverage"],
          "search final coverage %r == %r" % (got[3]["coverage"], ref[3]["coverage"]))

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

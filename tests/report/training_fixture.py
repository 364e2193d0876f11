#!/usr/bin/env python3
"""TEST FIXTURE, not a learner: inserts fake training runs into a results database so the
report's training-curve figures (Fig. 7 spectrum, Fig. 10 search) can be tested before
`cosearch train` exists. Each fake run is a `runs` row with kind 'train', label
'fixture: fake training run', and train_episodes rows whose reward rises along a known curve.

    python3 tests/report/training_fixture.py DB [--episodes N]
"""
import argparse
import math
import sqlite3

p = argparse.ArgumentParser()
p.add_argument("db")
p.add_argument("--episodes", type=int, default=60)
a = p.parse_args()
con = sqlite3.connect(a.db)
with con:
    # (task, algo, seed): 2 seeds of MAPPO and IPPO on the spectrum task, 2 seeds of QMIX and
    # 1 of IPPO on the search task.
    for task, algo, seed in [("spectrum", "mappo", 1), ("spectrum", "mappo", 2),
                             ("spectrum", "ippo", 1), ("spectrum", "ippo", 2),
                             ("search", "qmix", 1), ("search", "qmix", 2),
                             ("search", "ippo", 1)]:
        cur = con.execute(
            "INSERT INTO runs(kind, status, started_at, finished_at, wall_s, scenario_path,"
            " overrides, seed, git_revision, spectrum_policy, search_policy, episodes,"
            " trace_level, label, uavs, channels, jammers, grid_x, grid_y, slots_per_cycle,"
            " cycle_limit) VALUES ('train', 'done', '2026-12-12T00:00:00.000Z',"
            " '2026-12-12T00:00:01.000Z', 1.0, 'scenarios/paper.ini', 'fixture', ?, 'fixture',"
            " ?, ?, ?, 'summary', 'fixture: fake training run', 3, 16, 3, 25, 25, 10, 500)",
            (seed, algo if task == "spectrum" else "sweep-predict",
             algo if task == "search" else "greedy", a.episodes))
        run_id = cur.lastrowid
        top = {"mappo": 9.0, "ippo": 8.0, "qmix": 40.0}[algo]
        for ep in range(a.episodes):
            # A saturating learning curve plus a seed-dependent wiggle (so the band shows).
            reward = top * (1 - math.exp(-ep / (a.episodes / 5))) + 0.6 * math.sin(ep * seed)
            con.execute(
                "INSERT INTO train_episodes(run_id, task, algo, episode, reward, steps, wall_s,"
                " genie_fraction, cycles, coverage, policy_loss, value_loss, entropy)"
                " VALUES (?, ?, ?, ?, ?, ?, 0.01, ?, ?, ?, NULL, NULL, NULL)",
                (run_id, task, algo, ep, reward, 100,
                 0.9 if task == "spectrum" else None,
                 60 if task == "search" else None,
                 1.0 if task == "search" else None))
print("fixture: inserted fake training runs")

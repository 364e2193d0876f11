#!/usr/bin/env python3
"""cosearch report: turn a cosearch results database into the paper's figures.

    python3 analysis/report.py DB --out DIR [--run RUN_ID ...] [--dpi N]
    cosearch report DB --out DIR            (the same; runs this script)

Writes DIR/*.png and DIR/report.md, which embeds every figure with a caption and the
scenario, seed and git revision of the runs behind it, and lists under "Not drawn" every
figure the database holds no data for, and what is missing.

Reads only the documented views of analysis/SCHEMA.md, through the query files in
analysis/queries/ (each runnable as `sqlite3 DB < analysis/queries/NAME.sql`). `--run`
restricts every view to the given runs by shadowing each view with a TEMP view of the same
name (SQLite resolves unqualified names in the temp schema first), so the query files run
unchanged. The database is opened read-only.

Exit status: 0 report written; 1 plotting failed (e.g. matplotlib missing); 2 bad input
(a file that is not a cosearch results database, a newer schema, unknown run ids, bad
options). Standard library, numpy and matplotlib (Agg) only.
"""

from __future__ import annotations

import argparse
import configparser
import math
import os
import sqlite3
import sys
from dataclasses import dataclass, field
from urllib.parse import quote

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import study_report  # noqa: E402  (analysis/study_report.py: the `cosearch study` figures)
QUERIES_DIR = os.path.join(HERE, "queries")
# Version 2 only added columns (train_episodes.imitation, anchor_loss) that the report does not
# read, so it reads files of either version alike.
KNOWN_SCHEMA_VERSION = 2
# The documented views (analysis/SCHEMA.md). The report needs all of them to exist.
VIEWS = [
    "throughput", "coverage_curve", "search_steps", "run_list", "run_summary",
    "sweep_summary", "run_parameters", "training_curve", "trajectories", "target_layout",
    "tpm_map", "slot_choices", "jammed_channels", "event_trace",
]
PROG = "cosearch report"


class InputProblem(Exception):
    """Bad input: reported as one line on stderr, exit status 2."""


# ----------------------------------------------------------------------------------------
# Database access


def open_database(path: str, runs: list[int] | None) -> tuple[sqlite3.Connection, int]:
    """Opens DB read-only and checks it is a cosearch results database; returns the
    connection and its schema version. Raises InputProblem naming the file otherwise."""
    if not os.path.exists(path):
        raise InputProblem(f"{path}: no such file")
    if os.path.isdir(path):
        raise InputProblem(f"{path}: is a directory, not a results database")
    try:
        with open(path, "rb") as f:
            head = f.read(16)
    except OSError as e:
        raise InputProblem(f"{path}: cannot read ({e.strerror})") from None
    if head != b"SQLite format 3\x00":
        raise InputProblem(f"{path}: not a SQLite database (not a cosearch results database)")
    try:
        con = sqlite3.connect(f"file:{quote(os.path.abspath(path))}?mode=ro", uri=True)
        con.row_factory = sqlite3.Row
        names = {r[0] for r in con.execute(
            "SELECT name FROM sqlite_master WHERE type IN ('table', 'view')")}
    except sqlite3.Error as e:
        raise InputProblem(f"{path}: cannot read the database ({e})") from None
    if "meta" not in names:
        raise InputProblem(f"{path}: SQLite file without a cosearch meta table "
                           "(not a cosearch results database)")
    try:
        row = con.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
    except sqlite3.Error as e:
        raise InputProblem(f"{path}: unreadable meta table ({e})") from None
    if row is None:
        raise InputProblem(f"{path}: meta table has no schema_version "
                           "(not a cosearch results database)")
    try:
        version = int(row[0])
    except ValueError:
        raise InputProblem(f"{path}: meta schema_version '{row[0]}' is not a number") from None
    if version > KNOWN_SCHEMA_VERSION:
        raise InputProblem(f"{path}: schema version {version} is newer than this report knows "
                           f"({KNOWN_SCHEMA_VERSION}); use a newer cosearch")
    missing = [v for v in VIEWS if v not in names]
    if missing:
        raise InputProblem(f"{path}: not a complete cosearch results database "
                           f"(missing views: {', '.join(missing)})")
    if runs:
        restrict_to_runs(con, path, runs)
    return con, version


def restrict_to_runs(con: sqlite3.Connection, path: str, runs: list[int]) -> None:
    """Shadows every documented view by a TEMP view holding only the rows of `runs`.
    sweep_summary has no run_id: it keeps the batches that hold one of the runs."""
    known = {r[0] for r in con.execute("SELECT run_id FROM main.run_list")}
    unknown = [r for r in runs if r not in known]
    if unknown:
        raise InputProblem(f"{path}: no run {', '.join(map(str, unknown))} in the database")
    ids = ",".join(str(int(r)) for r in runs)
    for v in VIEWS:
        if v == "sweep_summary":
            where = (f"batch IN (SELECT batch FROM main.run_list WHERE run_id IN ({ids}))")
        else:
            where = f"run_id IN ({ids})"
        con.execute(f"CREATE TEMP VIEW {v} AS SELECT * FROM main.{v} WHERE {where}")


def query(con: sqlite3.Connection, name: str) -> list[dict]:
    """Runs analysis/queries/NAME.sql and returns its rows as dicts."""
    with open(os.path.join(QUERIES_DIR, name + ".sql"), encoding="utf-8") as f:
        sql = f.read()
    return [dict(r) for r in con.execute(sql)]


# ----------------------------------------------------------------------------------------
# Figures


@dataclass
class Figure:
    """One figure of the report: drawn (file set) or not (missing says why)."""
    key: str
    title: str
    file: str | None = None
    caption: str = ""
    runs: list[int] = field(default_factory=list)
    missing: str = ""  # why it was not drawn (file is None)
    partial: str = ""  # what a drawn figure lacks


def grid_with_legend(nrows: int, ncols: int, figsize, legend_in: float = 0.45,
                     sharex: bool = False):
    """A figure of nrows x ncols axes above a full-width strip for the legend (matplotlib
    3.6 has no loc='outside ...'). Returns (fig, axes[nrows][ncols], legend_axes)."""
    import numpy as np
    import matplotlib.pyplot as plt
    fig = plt.figure(figsize=figsize, layout="constrained")
    body = (figsize[1] - legend_in) / nrows
    gs = fig.add_gridspec(nrows + 1, ncols, height_ratios=[body] * nrows + [legend_in])
    axes = np.empty((nrows, ncols), dtype=object)
    for i in range(nrows):
        for j in range(ncols):
            axes[i, j] = fig.add_subplot(gs[i, j], sharex=axes[0, 0] if sharex and i else None)
    leg = fig.add_subplot(gs[nrows, :])
    leg.set_axis_off()
    return fig, axes, leg


TRAIN_HINT = "no `cosearch train` run in this database"
SPECTRUM_ORDER = ["sweep-predict", "sense-avoid", "random", "genie", "fixed", "perfect"]
SEARCH_ORDER = ["greedy", "lawnmower", "spiral"]


def policy_rank(name: str | None, order: list[str]) -> tuple[int, str]:
    """Learned policies (names outside the reference list) first, then the reference order."""
    name = name or ""
    return (order.index(name) + 1 if name in order else 0, name)


class Report:
    def __init__(self, con, out_dir: str, dpi: int, db_path: str, study: bool = False):
        self.con = con
        self.study = study
        self.out = out_dir
        self.dpi = dpi
        self.db_path = db_path
        self.figures: list[Figure] = []
        self.runs = {r["run_id"]: r for r in query(con, "report_runs")}

    # -- helpers --------------------------------------------------------------------------

    def save(self, fig, name: str) -> str:
        import matplotlib.pyplot as plt
        fig.savefig(os.path.join(self.out, name), dpi=self.dpi)
        plt.close(fig)
        return name

    def run_phrase(self, run_id: int) -> str:
        r = self.runs.get(run_id, {})
        return (f"run {run_id} ({r.get('spectrum_policy')}/{r.get('search_policy')}, "
                f"{r.get('jammers')} jammers)")

    # -- Fig. 7 and Fig. 10: training curves ----------------------------------------------

    def training(self, key: str, task: str, title: str, ylabel: str, file: str) -> Figure:
        import numpy as np
        from matplotlib.ticker import MaxNLocator
        f = Figure(key, title)
        rows = [r for r in query(self.con, "training_curves") if r["task"] == task]
        if not rows:
            f.missing = (f"no rows in `training_curve` with task = '{task}' ({TRAIN_HINT})")
            return f
        runs = [r for r in query(self.con, "training_runs") if r["task"] == task]
        algos = sorted({r["algo"] for r in rows})
        fig, axes, leg = grid_with_legend(1, 1, (8, 4.6), legend_in=0.4)
        ax = axes[0, 0]
        notes = []
        for i, algo in enumerate(algos):
            a = [r for r in rows if r["algo"] == algo]
            ep = np.array([r["episode"] for r in a], dtype=float)
            mean = np.array([r["mean_reward"] for r in a], dtype=float)
            lo = np.array([r["min_reward"] for r in a], dtype=float)
            hi = np.array([r["max_reward"] for r in a], dtype=float)
            w = len(ep) // 50 if len(ep) >= 250 else 1  # long runs: average over 2% of them
            if w > 1:
                k = np.ones(w) / w
                mean, lo, hi = (np.convolve(v, k, mode="valid") for v in (mean, lo, hi))
                ep = ep[w - 1:]
            seeds = max(r["runs"] for r in a)
            colour = f"C{i}"
            ax.plot(ep, mean, color=colour, lw=1.6,
                    label=f"{algo.upper()} ({'mean of ' if seeds > 1 else ''}{seeds} seed"
                    f"{'s' if seeds != 1 else ''})")
            if seeds > 1:
                ax.fill_between(ep, lo, hi, color=colour, alpha=0.2, lw=0)
            if w > 1:
                notes.append(f"{algo.upper()} {w}")
        ax.set_xlabel("training episode")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        leg.legend(*ax.get_legend_handles_labels(), loc="center", ncols=min(4, len(algos)),
                   fontsize=9, frameon=False)
        ax.set_title(title, fontsize=11)
        f.file = self.save(fig, file)
        f.runs = sorted({r["run_id"] for r in runs})
        f.caption = ("Return of each training episode per algorithm, mean over the training "
                     "runs (seeds) with the band from the lowest to the highest seed"
                     + (f"; moving average over episodes ({', '.join(notes)})" if notes else "")
                     + ".")
        return f

    # -- Fig. 8: the channel grid of four slots -------------------------------------------

    def channel_data(self):
        runs = query(self.con, "channel_runs")
        slots = query(self.con, "channel_slots")
        by_run: dict[int, list[dict]] = {}
        for s in slots:
            by_run.setdefault(s["run_id"], []).append(s)
        return runs, by_run

    def channel_grid(self) -> Figure:
        from matplotlib.patches import Patch, Rectangle
        f = Figure("fig8", "Fig. 8 — channel grid of four slots")
        runs, by_run = self.channel_data()
        runs = [r for r in runs if r["run_id"] in by_run]
        if not runs:
            f.missing = ("no run stored at trace = full (`slot_choices`, `jammed_channels` are "
                         "empty); run `cosearch run ... --trace full`")
            return f
        latest: dict[str, dict] = {}
        for r in runs:  # the latest full-trace run of each spectrum policy
            latest[r["spectrum_policy"]] = r
        chosen = sorted(latest.values(), key=lambda r: policy_rank(r["spectrum_policy"],
                                                                  SPECTRUM_ORDER))[:3]
        n = len(chosen)
        channels = max([int(r["channels"] or 0) for r in chosen] +
                       [s["channel"] + 1 for r in chosen for s in by_run[r["run_id"]]])
        fig, axes, leg = grid_with_legend(n, 1, (8, 0.45 + 1.6 * n + 0.4))
        c_free, c_jam, c_uav, c_uav_jam = "#f2f2f2", "#f4a3a3", "#5b9bd5", "#8b1a1a"
        c_coll = "#d9861c"
        collided_any = False
        for ax, r in zip(axes[:, 0], chosen):
            rows = [s for s in by_run[r["run_id"]] if s["slot"] < 4]
            jam = {(s["slot"], s["channel"]): s["who"] for s in rows if s["kind"] == "jammer"}
            uav: dict[tuple[int, int], list[int]] = {}
            for s in rows:
                if s["kind"] == "uav":
                    uav.setdefault((s["slot"], s["channel"]), []).append(s["who"])
            for slot in range(4):
                for ch in range(channels):
                    jammed = (slot, ch) in jam
                    users = uav.get((slot, ch), [])
                    colour = (c_uav_jam if users and jammed else c_coll if len(users) > 1
                              else c_uav if users else c_jam if jammed else c_free)
                    collided_any = collided_any or (len(users) > 1 and not jammed)
                    ax.add_patch(Rectangle((ch - 0.5, slot - 0.5), 1, 1, facecolor=colour,
                                           edgecolor="white", lw=1.5))
                    if users:
                        ax.text(ch, slot, ",".join(f"U{u}" for u in sorted(users)),
                                ha="center", va="center", fontsize=8 if len(users) < 2 else 6.5,
                                color="white", fontweight="bold")
            ax.set_xlim(-0.5, channels - 0.5)
            ax.set_ylim(3.5, -0.5)
            ax.set_xticks(range(channels))
            ax.set_yticks(range(4))
            ax.set_yticklabels([f"slot {i}" for i in range(4)], fontsize=9)
            ax.tick_params(axis="x", labelsize=9)
            ax.set_title(f"spectrum policy {r['spectrum_policy']} (run {r['run_id']}, "
                         f"{r['jammers']} jammers)", fontsize=10)
            for sp in ax.spines.values():
                sp.set_visible(False)
        axes[-1, 0].set_xlabel("channel index (1 MHz channels)")
        handles = [Patch(facecolor=c_free, label="free"), Patch(facecolor=c_jam, label="jammed"),
                   Patch(facecolor=c_uav, label="chosen by UAV Ui, free"),
                   Patch(facecolor=c_uav_jam, label="chosen by UAV Ui, jammed")]
        if collided_any:
            handles.append(Patch(facecolor=c_coll, label="two UAVs (collision)"))
        leg.legend(handles=handles, loc="center", ncols=len(handles), fontsize=8.5,
                   frameon=False, columnspacing=1.2, handlelength=1.5)
        f.file = self.save(fig, "fig08_channel_grid.png")
        f.runs = [r["run_id"] for r in chosen]
        f.caption = ("The first four 100 ms slots of the first episode: each channel free, "
                     "jammed (a jammer on it for some of the slot) or chosen by a UAV (Ui). "
                     "One panel per spectrum policy (its latest run at trace = full).")
        others = sorted(set(latest) - {r["spectrum_policy"] for r in chosen})
        if others:
            f.caption += f" Not shown (at most three panels): {', '.join(others)}."
        return f

    # -- Fig. 9: channel choices over 18 slots for two switch penalties -------------------

    def penalty_of(self, r: dict) -> tuple[str, str]:
        """(value, where it came from) of radio.switch_penalty for a run."""
        if r["switch_penalty"] is not None:
            return str(r["switch_penalty"]), "set for the run"
        path = r["scenario_path"]
        # The scenario file as given, or relative to the database or to the source tree.
        candidates = [] if not path else [path] if os.path.isabs(path) else [
            path, os.path.join(os.path.dirname(os.path.abspath(self.db_path)), path),
            os.path.join(HERE, "..", path)]
        for c in candidates:
            if not os.path.isfile(c):
                continue
            cp = configparser.ConfigParser(inline_comment_prefixes=("#", ";"))
            try:
                cp.read(c, encoding="utf-8")
                if cp.has_option("radio", "switch_penalty"):
                    return cp.get("radio", "switch_penalty").strip(), f"from {path}"
                return "0.1", f"model default; {path} does not set it"
            except configparser.Error:
                break
        return "0.1", "model default; scenario file not found"

    def channel_choices(self) -> Figure:
        from matplotlib.patches import Patch, Rectangle
        from matplotlib.lines import Line2D
        f = Figure("fig9", "Fig. 9 — channel choices over 18 slots for two switch penalties")
        runs, by_run = self.channel_data()
        runs = [r for r in runs if r["run_id"] in by_run]
        if not runs:
            f.missing = ("no run stored at trace = full; run two `cosearch run ... --trace full` "
                         "that differ in `--radio.switch_penalty=` (e.g. 0 and 0.1)")
            return f
        for r in runs:
            r["penalty"], r["penalty_from"] = self.penalty_of(r)
        # Runs of the same policy pair that differ in the penalty; the pair with most values.
        groups: dict[tuple, dict[str, dict]] = {}
        for r in runs:
            groups.setdefault((r["spectrum_policy"], r["search_policy"]), {})[r["penalty"]] = r
        best = max(groups.items(), key=lambda kv: (len(kv[1]), policy_rank(
            kv[0][0], SPECTRUM_ORDER)[0] == 0, max(x["run_id"] for x in kv[1].values())))
        def as_number(v: str) -> float:
            try:
                return float(v)
            except ValueError:
                return math.inf
        values = sorted(best[1], key=as_number)
        if "0" in values and "0.1" in values:  # the paper's pair
            values = ["0", "0.1"]
        elif len(values) > 2:
            values = [values[0], values[-1]]
        chosen = [best[1][v] for v in values]
        n = len(chosen)
        channels = max([int(r["channels"] or 0) for r in chosen] +
                       [s["channel"] + 1 for r in chosen for s in by_run[r["run_id"]]])
        fig, axes, leg = grid_with_legend(n, 1, (8, 0.4 + 3.0 * n), legend_in=0.4, sharex=True)
        markers = ["o", "s", "^", "D", "v", "P", "X"]
        uavs_seen = 0
        choices = []
        for ax, r in zip(axes[:, 0], chosen):
            rows = by_run[r["run_id"]]
            for s in rows:
                if s["kind"] == "jammer":
                    ax.add_patch(Rectangle((s["slot"] - 0.5, s["channel"] - 0.5), 1, 1,
                                           facecolor="#f4a3a3", edgecolor="none"))
            uavs = sorted({s["who"] for s in rows if s["kind"] == "uav"})
            uavs_seen = max(uavs_seen, len(uavs))
            switches = 0
            choices.append(sorted((s["slot"], s["who"], s["channel"]) for s in rows
                                  if s["kind"] == "uav"))
            for u in uavs:
                pts = sorted((s["slot"], s["channel"], s["switched"]) for s in rows
                             if s["kind"] == "uav" and s["who"] == u)
                switches += sum(p[2] for p in pts[1:])
                off = (u - (len(uavs) - 1) / 2) * 0.12  # keep shared channels apart
                ax.step([p[0] for p in pts], [p[1] + off for p in pts], where="mid",
                        color=f"C{u}", lw=1.4, marker=markers[u % len(markers)], ms=4.5)
            ax.set_ylim(-0.7, channels - 0.3)
            ax.set_yticks(range(0, channels, 2 if channels > 8 else 1))
            ax.set_ylabel("channel index")
            ax.grid(axis="y", alpha=0.25)
            ax.set_title(f"switch penalty ς₀ = {r['penalty']} ({r['penalty_from']}): "
                         f"{switches} switches in 18 slots — run {r['run_id']}, "
                         f"{r['spectrum_policy']}", fontsize=10)
        axes[-1, 0].set_xlim(-0.5, 17.5)
        axes[-1, 0].set_xticks(range(18))
        axes[-1, 0].set_xlabel("slot (100 ms each, first 18 slots of episode 0)")
        handles = [Line2D([], [], color=f"C{u}", marker=markers[u % len(markers)], ms=4.5,
                          label=f"UAV {u}") for u in range(uavs_seen)]
        handles.append(Patch(facecolor="#f4a3a3", label="jammed channel"))
        leg.legend(handles=handles, loc="center", ncols=len(handles), fontsize=9, frameon=False)
        f.file = self.save(fig, "fig09_channel_choices.png")
        f.runs = [r["run_id"] for r in chosen]
        f.caption = ("Each UAV's channel in the first 18 slots of episode 0, over the jammed "
                     "channels, for runs of the same policies that differ only in the channel "
                     "switch penalty ς₀ (`radio.switch_penalty`); the title counts the "
                     "switches.")
        if n == 2 and choices[0] == choices[1]:
            f.caption += (f" Both runs chose the same channels: spectrum policy "
                          f"`{chosen[0]['spectrum_policy']}` does not use the switch penalty "
                          "(only a learned policy is rewarded by it).")
        if n < 2:
            f.caption += (" Only one switch-penalty value is in the database: the second panel "
                          "needs another full-trace run of the same policies with a different "
                          "`--radio.switch_penalty=`.")
            f.partial = ("only one switch-penalty value; needs a second full-trace run of the "
                         "same policies that differs in `radio.switch_penalty`")
        return f

    # -- Fig. 11: target layout and initial TPM -------------------------------------------

    def targets_and_prior(self) -> Figure:
        import numpy as np
        import matplotlib.pyplot as plt
        from matplotlib.lines import Line2D
        from matplotlib.ticker import MaxNLocator
        f = Figure("fig11", "Fig. 11 — target layout and initial target probability map")
        targets = query(self.con, "target_layout")
        tpm = query(self.con, "initial_tpm")
        if not tpm:
            f.missing = ("no target probability maps (`tpm_map` is empty): needs a run at trace "
                         "= cycles or full")
            return f
        run_id, episode = tpm[0]["run_id"], tpm[0]["episode"]
        targets = [t for t in targets if t["run_id"] == run_id and t["episode"] == episode]
        gx = max(t["x"] for t in tpm) + 1
        gy = max(t["y"] for t in tpm) + 1
        grid = np.zeros((gy, gx))
        for t in tpm:
            grid[t["y"], t["x"]] = t["p"]
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(8, 4.1), layout="constrained")
        style = {1: ("o", "#2ca02c", "found (declared present)"),
                 0: ("X", "#d62728", "wrongly cleared"),
                 None: ("s", "#7f7f7f", "unresolved")}
        for found, (m, c, _) in style.items():
            pts = [t for t in targets if t["found"] == found]
            if pts:
                a1.scatter([t["x"] for t in pts], [t["y"] for t in pts], marker=m, s=60, c=c,
                           edgecolors="black", linewidths=0.5, zorder=3)
        a1.set_xlim(-0.5, gx - 0.5)
        a1.set_ylim(-0.5, gy - 0.5)
        a1.set_aspect("equal")
        a1.set_xticks(np.arange(-0.5, gx, 1), minor=True)
        a1.set_yticks(np.arange(-0.5, gy, 1), minor=True)
        a1.grid(which="minor", color="#dddddd", lw=0.5)
        a1.set_title(f"{len(targets)} targets", fontsize=10)
        a1.set_xlabel("x (cell index)")
        a1.set_ylabel("y (cell index)")
        present = [Line2D([], [], ls="", marker=m, color=c, mec="black", mew=0.5, ms=7,
                          label=lab) for found, (m, c, lab) in style.items()
                   if any(t["found"] == found for t in targets)]
        a1.legend(handles=present, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=2,
                  fontsize=8, frameon=False)
        im = a2.imshow(grid, origin="lower", cmap="viridis", vmin=0,
                       vmax=max(0.05, math.ceil(grid.max() * 20) / 20),
                       interpolation="nearest")
        a2.set_title("initial map (prior)", fontsize=10)
        a2.set_xlabel("x (cell index)")
        a2.set_ylabel("y (cell index)")
        cb = fig.colorbar(im, ax=a2, shrink=0.85)
        cb.locator = MaxNLocator(5)
        cb.update_ticks()
        cb.set_label("p (probability of a target in the cell)")
        f.file = self.save(fig, "fig11_targets_initial_tpm.png")
        f.runs = [run_id]
        f.caption = (f"Left: the true target cells of episode {episode} of "
                     f"{self.run_phrase(run_id)}, marked by how each ended. Right: the initial "
                     f"target probability map the search starts from.")
        return f

    # -- Fig. 12: trajectories over the final TPM -----------------------------------------

    def trajectories(self) -> Figure:
        import numpy as np
        import matplotlib.pyplot as plt
        from matplotlib.lines import Line2D
        f = Figure("fig12", "Fig. 12 — UAV trajectories over the final target probability map")
        traj = query(self.con, "trajectories")
        if not traj:
            f.missing = ("no trajectories (`trajectories` is empty): needs a run at trace = "
                         "cycles or full")
            return f
        maps = query(self.con, "final_tpm")
        targets = query(self.con, "trajectory_targets")
        policies = sorted({t["search_policy"] for t in traj},
                          key=lambda p: policy_rank(p, SEARCH_ORDER))[:8]
        n = len(policies)
        ncols = 1 if n == 1 else 2
        nrows = math.ceil(n / ncols)
        size = 7.0 if n == 1 else 4.0
        spare = nrows * ncols > n  # three policies: the fourth cell holds legend and colour bar
        if spare:
            fig, axes = plt.subplots(nrows, ncols, figsize=(8, size * nrows), layout="constrained",
                                     squeeze=False)
            leg = axes[-1, -1]
            leg.set_axis_off()
        else:
            fig, axes, leg = grid_with_legend(nrows, ncols, (8, size * nrows + 0.6), legend_in=0.6)
        im = None
        runs = []
        cleared_any = False
        for idx, pol in enumerate(policies):
            ax = axes[idx // ncols, idx % ncols]
            rows = [t for t in traj if t["search_policy"] == pol]
            run_id, episode = rows[0]["run_id"], rows[0]["episode"]
            runs.append(run_id)
            m = [x for x in maps if x["run_id"] == run_id and x["episode"] == episode]
            tg = [x for x in targets if x["run_id"] == run_id and x["episode"] == episode]
            gx = max([x["x"] for x in m + rows] + [x["grid_x"] - 1 for x in tg]) + 1
            gy = max([x["y"] for x in m + rows] + [x["grid_y"] - 1 for x in tg]) + 1
            if m:
                grid = np.full((gy, gx), np.nan)
                for x in m:
                    grid[x["y"], x["x"]] = x["p"]
                im = ax.imshow(grid, origin="lower", cmap="Greys", vmin=0, vmax=1,
                               interpolation="nearest", alpha=0.55)
            uavs = sorted({t["uav"] for t in rows})
            cycles = 0
            for u in uavs:
                p = sorted((t["cycle"], t["x"], t["y"]) for t in rows if t["uav"] == u)
                cycles = max(cycles, p[-1][0])
                xs, ys = [q[1] for q in p], [q[2] for q in p]
                ax.plot(xs, ys, color=f"C{u}", lw=1.3, alpha=0.9)
                ax.plot(xs[0], ys[0], marker="*", ms=13, color=f"C{u}", mec="black", mew=0.7,
                        zorder=5)
                for c, x, y in p:
                    if c % 4 == 0:
                        ax.annotate(str(c), (x, y), xytext=(2, 2), textcoords="offset points",
                                    fontsize=6 if n > 1 else 7, color=f"C{u}",
                                    fontweight="bold")
                        ax.plot(x, y, marker="o", ms=2.5, color=f"C{u}")
            ok = [t for t in tg if t["found"] != 0]
            bad = [t for t in tg if t["found"] == 0]
            cleared_any = cleared_any or bool(bad)
            if ok:
                ax.scatter([t["x"] for t in ok], [t["y"] for t in ok], marker="X", s=45,
                           c="#d62728", edgecolors="white", linewidths=0.6, zorder=4)
            if bad:
                ax.scatter([t["x"] for t in bad], [t["y"] for t in bad], marker="o", s=40,
                           facecolors="none", edgecolors="#d62728", linewidths=1.4, zorder=4)
            ax.set_xlim(-0.5, gx - 0.5)
            ax.set_ylim(-0.5, gy - 0.5)
            ax.set_aspect("equal")
            ax.set_xlabel("x (cell index)")
            ax.set_ylabel("y (cell index)")
            r = self.runs.get(run_id, {})
            ax.set_title(f"{pol} search, {r.get('spectrum_policy')} spectrum\n"
                         f"run {run_id}, episode {episode}: {cycles} cycles", fontsize=9.5)
        handles = [Line2D([], [], color="C0", lw=1.3, label="trajectory (colour = UAV)"),
                   Line2D([], [], ls="", marker="*", ms=11, color="#aaaaaa", mec="black",
                          label="start cell"),
                   Line2D([], [], ls="", marker="o", ms=3, color="C0",
                          label="every 4th cycle (number)"),
                   Line2D([], [], ls="", marker="X", ms=8, color="#d62728", label="target")]
        if cleared_any:
            handles.append(Line2D([], [], ls="", marker="o", ms=7, mfc="none", mec="#d62728",
                                  mew=1.4, label="target wrongly cleared"))
        if spare:
            leg.legend(handles=handles, loc="upper center", ncols=1, fontsize=9, frameon=False)
            cax = leg.inset_axes([0.1, 0.25, 0.8, 0.07])
        else:
            leg.legend(handles=handles, loc="center left", ncols=2, fontsize=8, frameon=False)
            cax = leg.inset_axes([0.62, 0.45, 0.36, 0.22])
        if im is not None:
            cb = fig.colorbar(im, cax=cax, orientation="horizontal")
            cb.set_label("final p (probability of a target in the cell)", fontsize=9)
        else:
            cax.set_axis_off()
        f.file = self.save(fig, "fig12_trajectories.png")
        f.runs = runs
        f.caption = ("The cell each UAV sensed from in every cycle of the first episode of the "
                     "latest run of each search policy (stars: start cells; numbers: every 4th "
                     "cycle), over the final target probability map, with the true targets.")
        return f

    # -- Fig. 13 and Fig. 14: coverage vs. cycle ------------------------------------------

    def coverage(self, key: str, perfect: bool) -> Figure:
        import numpy as np
        import matplotlib.pyplot as plt
        if perfect:
            f = Figure(key, "Fig. 13 — coverage vs. cycle with perfect spectrum collaboration")
        else:
            f = Figure(key, "Fig. 14 — coverage vs. cycle with learned or reference spectrum "
                       "policies")
        rows = [r for r in query(self.con, "coverage_curves")
                if (r["spectrum_policy"] == "perfect") == perfect]
        if not rows:
            f.missing = ("no finished single run (not a sweep) at trace >= cycles with spectrum "
                         + ("policy `perfect`; run `cosearch run ... --spectrum perfect`"
                            if perfect else "policy other than `perfect`"))
            return f
        series: dict[tuple, list[dict]] = {}
        for r in rows:
            key = (r["search_policy"], r["spectrum_policy"], r["jammers"])
            series.setdefault(key, []).append(r)
        many_jammers = len({k[2] for k in series}) > 1
        keys = sorted(series, key=lambda k: (policy_rank(k[0], SEARCH_ORDER),
                                             policy_rank(k[1], SPECTRUM_ORDER), k[2] or 0))
        fig, ax = plt.subplots(figsize=(8, 4.6), layout="constrained")
        styles = ["-", "--", ":", "-."]
        spectra = sorted({k[1] for k in keys}, key=lambda p: policy_rank(p, SPECTRUM_ORDER))
        searches = sorted({k[0] for k in keys}, key=lambda p: policy_rank(p, SEARCH_ORDER))
        lowest = min(r["min_coverage"] or 0.0 for r in rows)
        for i, k in enumerate(keys):
            s = sorted(series[k], key=lambda r: r["cycle"])
            c = np.array([r["cycle"] for r in s])
            mean = np.array([r["mean_coverage"] for r in s])
            eps = max(r["episodes"] for r in s)
            label = k[0] if perfect else f"{k[1]} / {k[0]}"
            if many_jammers:
                label += f", {k[2]} jammers"
            label += f" ({eps} ep.)"
            # Fig. 13: colour = search policy; Fig. 14: colour = spectrum policy, line = search.
            if many_jammers:
                colour = f"C{i % 10}"
            elif perfect:
                colour = f"C{searches.index(k[0]) % 10}"
            else:
                colour = f"C{spectra.index(k[1]) % 10}"
            ls = "-" if perfect else styles[searches.index(k[0]) % len(styles)]
            lw, z = 1.6, 2
            if k[1] == "genie" and not perfect and not many_jammers:
                colour, lw, z = "black", 1.0, 3  # the upper bound, thin and on top
            ax.plot(c, mean, color=colour, ls=ls, lw=lw, label=label, zorder=z)
            if eps > 1:
                ax.fill_between(c, [r["min_coverage"] for r in s], [r["max_coverage"] for r in s],
                                color=colour, alpha=0.10, lw=0)
        ax.set_xlabel("search cycle (count; cycle 0 = initial map)")
        ax.set_ylabel("coverage η (fraction of cells resolved)")
        ax.set_ylim(max(0.0, math.floor((lowest - 0.02) * 20) / 20), 1.01)
        ax.set_xlim(left=0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8.5, loc="lower right", ncols=1 if len(keys) <= 6 else 2,
                  title=None if perfect else "spectrum / search policy", title_fontsize=8.5)
        f.file = self.save(fig, "fig13_coverage_perfect.png" if perfect
                           else "fig14_coverage_spectrum.png")
        f.runs = sorted({r["run_id"] for r in query(self.con, "coverage_runs")
                         if (r["spectrum_policy"] == "perfect") == perfect})
        f.caption = ("Coverage after each search cycle, mean over the episodes of each method "
                     "(search policy" + ("" if perfect else " + spectrum policy") +
                     ") with the band from the lowest to the highest episode; an episode that "
                     "completed early keeps its final coverage.")
        if perfect:
            f.caption += " Every UAV uploads on an interference-free channel (spectrum `perfect`)."
        return f

    # -- sweeps: throughput and cycles to completion vs. jammer count ---------------------

    def sweep_series(self):
        cells = query(self.con, "sweep_cells")
        # Series: policy pair + every swept key except jammer.count (from the label); the
        # latest batch of each series wins.
        series: dict[str, dict] = {}
        for c in cells:
            other = ",".join(kv for kv in (c["label"] or "").split(",")
                             if kv and not kv.startswith(("jammer.count=", "run.spectrum=",
                                                          "run.search=")))
            name = f"{c['spectrum_policy']} spectrum / {c['search_policy']} search"
            if other:
                name += f" ({other})"
            s = series.setdefault(name, {"batch": c["batch"], "cells": [], "last": 0})
            if c["batch"] != s["batch"]:
                if c["last_run_id"] > s["last"]:
                    s.update(batch=c["batch"], cells=[])
                else:
                    continue
            s["cells"].append(c)
            s["last"] = max(s["last"], c["last_run_id"])
        series = {k: v for k, v in series.items()
                  if len({c["jammers"] for c in v["cells"]}) >= 2}
        return series

    def sweep_figure(self, key: str, cycles: bool) -> Figure:
        import numpy as np
        import matplotlib.pyplot as plt
        from matplotlib.lines import Line2D
        title = ("Cycles to completion vs. jammer count" if cycles
                 else "Throughput vs. jammer count")
        f = Figure(key, title)
        series = self.sweep_series()
        if not series:
            f.missing = ("no sweep over at least two jammer counts (`sweep_summary`); run "
                         "`cosearch sweep SCENARIO --grid jammer.count=0,1,2,3 --seeds 3`")
            return f
        if not cycles:  # the `perfect` spectrum policy models no rates: nothing to draw
            series = {k: v for k, v in series.items()
                      if any(c["mean_sum_rate_mbps"] is not None for c in v["cells"])}
            if not series:
                f.missing = ("the sweeps hold no rates (spectrum policy `perfect` models none); "
                             "sweep another spectrum policy")
                return f
        names = sorted(series, key=lambda n: policy_rank(n.split(" ")[0], SPECTRUM_ORDER))
        if cycles:
            fig, ax = plt.subplots(figsize=(8, 4.6), layout="constrained")
        else:
            fig, axes, leg = grid_with_legend(1, 2, (8, 4.3), legend_in=0.55)
            ax, ax2 = axes[0, 0], axes[0, 1]
        runs = set()
        cut_any = False
        genie = (np.array([]), np.array([]))
        for i, name in enumerate(names):
            cells = sorted(series[name]["cells"], key=lambda c: c["jammers"])
            j = np.array([c["jammers"] for c in cells], dtype=float)
            colour = f"C{i}"
            seeds = max(c["runs"] for c in cells)
            for c in cells:
                runs.update(r["run_id"] for r in self.runs.values()
                            if r["batch"] == c["batch"] and r["label"] == c["label"]
                            and r["spectrum_policy"] == c["spectrum_policy"]
                            and r["search_policy"] == c["search_policy"])
            if not cycles:
                m = np.array([c["mean_sum_rate_mbps"] for c in cells], dtype=float)
                ax.plot(j, m, color=colour, marker="o", lw=1.6, label=f"{name}, {seeds} seeds")
                if len(names) == 1:  # with several series the episode bands hide the lines
                    ax.fill_between(j, np.array([c["min_sum_rate_mbps"] for c in cells],
                                                dtype=float),
                                    np.array([c["max_sum_rate_mbps"] for c in cells], dtype=float),
                                    color=colour, alpha=0.12, lw=0)
                g = np.array([c["genie_sum_rate_mbps"] or np.nan for c in cells], dtype=float)
                if len(cells) > len(genie[1]):
                    genie = (j, g)
                gf = np.array([np.nan if c["genie_fraction"] is None else c["genie_fraction"]
                               for c in cells], dtype=float)
                ax2.plot(j, gf, color=colour, marker="o", lw=1.6)
            else:
                m = np.array([c["mean_cycles_to_completion"] if c["mean_cycles_to_completion"]
                              is not None else np.nan for c in cells], dtype=float)
                ax.plot(j, m, color=colour, marker="o", lw=1.6, label=f"{name}, {seeds} seeds")
                lo = [c["min_cycles_to_completion"] for c in cells]
                hi = [c["max_cycles_to_completion"] for c in cells]
                lo = np.array([np.nan if v is None else v for v in lo], dtype=float)
                hi = np.array([np.nan if v is None else v for v in hi], dtype=float)
                ax.fill_between(j, lo, hi, color=colour, alpha=0.15, lw=0)
                mc = np.array([c["mean_cycles"] for c in cells], dtype=float)
                partial = np.array([c["completion_rate"] < 1 for c in cells])
                if partial.any():
                    cut_any = True
                    ax.plot(j[partial], mc[partial], ls="", marker="v", ms=7, mfc="none",
                            mec=colour, mew=1.4)
                    for x, y, c in zip(j[partial], mc[partial],
                                       [c for c in cells if c["completion_rate"] < 1]):
                        ax.annotate(f"{c['completed_episodes'] or 0}/{c['episodes']}",
                                    (x, y), xytext=(6, -4 - 9 * i), textcoords="offset points",
                                    fontsize=7.5, color=colour)
        ax.set_xlabel("jammers (count)")
        ax.set_xticks(sorted({c["jammers"] for s in series.values() for c in s["cells"]}))
        ax.grid(alpha=0.3)
        handles, labels = ax.get_legend_handles_labels()
        if not cycles:
            single = len(names) == 1  # the genie's rate differs per series (other paths)
            if single:
                ax.plot(genie[0], genie[1], color="grey", ls="--", lw=1.2, zorder=1)
            ax.set_ylabel("mean sum rate over UAVs (Mbit/s)")
            ax.set_ylim(bottom=0)
            ax.set_title("sum rate", fontsize=10)
            ax2.set_xlabel("jammers (count)")
            ax2.set_xticks(ax.get_xticks())
            ax2.set_ylabel("fraction of the genie's rate")
            ax2.set_ylim(0, 1.02)
            ax2.grid(alpha=0.3)
            ax2.set_title("sum rate / genie sum rate", fontsize=10)
            if single:
                handles.append(Line2D([], [], color="grey", ls="--", lw=1.0))
                labels.append("genie (interference-free) rate")
            caption = ("Left: mean sum rate over the UAVs in every slot (Mbit/s, slot-weighted "
                       "over the seeds of each grid cell) against the number of jammers"
                       + (", with the band from the worst to the best episode" if len(names) == 1
                          else "")
                       + ("; dashed: the genie's rate (every UAV on an interference-free "
                          "channel) on the same episodes" if len(names) == 1 else "") +
                       ". Right: the sum rate as a fraction of the genie's rate on the same "
                       "episodes (the genie puts every UAV on an interference-free channel).")
        else:
            ax.set_ylabel("cycles to completion (count)")
            ax.set_ylim(bottom=0)
            if cut_any:
                handles.append(Line2D([], [], ls="", marker="v", mfc="none", mec="grey", mew=1.4))
                labels.append("mean cycles incl. cut episodes (k/n completed)")
            caption = ("Search cycles until every cell was resolved, mean over the completed "
                       "episodes of each grid cell with the band from the fastest to the slowest; "
                       "where some episodes hit the cycle limit, triangles give the mean over all "
                       "episodes (cut ones at the limit) and how many completed.")
        if cycles:
            ax.legend(handles, labels, fontsize=8.5, loc="best")
        else:
            leg.legend(handles, labels, fontsize=8.5, loc="center", ncols=2, frameon=False)
        f.file = self.save(fig, "sweep_cycles_vs_jammers.png" if cycles
                           else "sweep_throughput_vs_jammers.png")
        f.runs = sorted(runs)
        f.caption = caption
        return f

    # -- the whole report -----------------------------------------------------------------

    def build(self) -> None:
        steps = [
            lambda: self.training("fig7", "spectrum",
                                  "Fig. 7 — spectrum reward per training episode",
                                  "episode return: Σ over slots of (1 − ς) R / R_free (–)",
                                  "fig07_spectrum_training.png"),
            self.channel_grid,
            self.channel_choices,
            lambda: self.training("fig10", "search",
                                  "Fig. 10 — search reward per training episode",
                                  "episode return: drop in total uncertainty (–)",
                                  "fig10_search_training.png"),
            self.targets_and_prior,
            self.trajectories,
            lambda: self.coverage("fig13", True),
            lambda: self.coverage("fig14", False),
            lambda: self.sweep_figure("sweep_throughput", False),
            lambda: self.sweep_figure("sweep_cycles", True),
        ]
        if self.study:
            # A study database: its own training figures with the baselines' lines, and the
            # general figures over the study's methods, each from the sections that feed it.
            keys = ["fig7", "fig8", "fig9", "fig10", "fig11", "fig12", "fig13", "fig14",
                    "sweep", "sweep"]
            steps[0] = lambda: study_report.training_figure(
                self, query, Figure, "fig7", "spectrum",
                "Fig. 7 — spectrum task: training per algorithm, with the baselines",
                "fig07_spectrum_training.png")
            steps[3] = lambda: study_report.training_figure(
                self, query, Figure, "fig10", "search",
                "Fig. 10 — search task: training per algorithm, with the baselines",
                "fig10_search_training.png")
            for key, step in zip(keys, steps):
                study_report.scope(self.con, key)
                self.figures.append(step())
            study_report.scope(self.con, None)
            return
        for step in steps:
            self.figures.append(step())

    def provenance(self, runs: list[int]) -> str:
        """'scenario path, seed(s), revision(s)' of a list of runs, compact."""
        rows = [self.runs[r] for r in runs if r in self.runs]
        if not rows:
            return ""
        def uniq(k):
            vals = []
            for r in rows:
                v = r.get(k)
                v = "?" if v is None else str(v)
                if v not in vals:
                    vals.append(v)
            return vals
        seeds = uniq("seed")
        seed_text = (", ".join(seeds) if len(seeds) <= 6
                     else f"{len(seeds)} seeds ({seeds[0]} … {seeds[-1]})")
        ids = runs if len(runs) <= 8 else None
        run_text = (f"run{'s' if len(runs) > 1 else ''} {', '.join(map(str, ids))}" if ids
                    else f"{len(runs)} runs ({runs[0]} … {runs[-1]})")
        return (f"{run_text} · scenario {', '.join(f'`{s}`' for s in uniq('scenario_path'))} · "
                f"seed {seed_text} · revision {', '.join(f'`{g}`' for g in uniq('git_revision'))}")

    def write_markdown(self, restricted: list[int] | None) -> str:
        drawn = [f for f in self.figures if f.file]
        missing = [f for f in self.figures if not f.file]
        lines = ["# cosearch report", ""]
        done = sum(1 for r in self.runs.values() if r["status"] == "done")
        lines.append(f"Database `{self.db_path}`: {len(self.runs)} run"
                     f"{'s' if len(self.runs) != 1 else ''} ({done} done)"
                     + (f", restricted to runs {', '.join(map(str, restricted))}" if restricted
                        else "") + ". "
                     f"{len(drawn)} of {len(self.figures)} figures drawn. Made by "
                     "`cosearch report` (analysis/report.py) from the documented views; the SQL "
                     "behind each figure is in `analysis/queries/`.")
        lines += ["", "## Figures", ""]
        if not drawn:
            lines += ["No figure could be drawn from this database (see *Not drawn*).", ""]
        for f in drawn:
            lines += [f"### {f.title}", "", f"![{f.title}]({f.file})", "", f.caption]
            prov = self.provenance(f.runs)
            if prov:
                lines += ["", f"Data: {prov}."]
            lines.append("")
        lines += self.tables()
        if self.study:
            lines += study_report.tables(self, query)
        lines += ["## Not drawn", ""]
        partial = [f for f in drawn if f.partial]
        if not missing and not partial:
            lines += ["Every figure was drawn.", ""]
        for f in missing:
            lines.append(f"- **{f.title}**: {f.missing}.")
        for f in partial:
            lines.append(f"- **{f.title}** (drawn in part): {f.partial}.")
        lines += ["", "## Runs", ""]
        lines += self.runs_table()
        text = "\n".join(lines) + "\n"
        with open(os.path.join(self.out, "report.md"), "w", encoding="utf-8") as fh:
            fh.write(text)
        return text

    TABLES = [
        ("throughput_by_policy", "Throughput by spectrum policy",
         "Every finished single run (not sweeps), per spectrum policy and jammer count: mean sum "
         "rate (Mbit/s, slot-weighted), fraction of the genie's rate, upload success, switches "
         "per slot."),
        ("sweep_table", "The latest sweep",
         "One row per grid cell and policy pair of the latest sweep batch, over its seeds."),
    ]

    def tables(self) -> list[str]:
        """The README tables (analysis/queries/throughput_by_policy.sql, sweep_table.sql) as
        Markdown, when they have rows."""
        out = []
        for name, title, caption in self.TABLES:
            rows = query(self.con, name)
            if not rows:
                continue
            if not out:
                out += ["## Tables", ""]
            cols = list(rows[0])
            out += [f"### {title}", "", f"{caption} (`analysis/queries/{name}.sql`)", "",
                    "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
            for r in rows:
                out.append("| " + " | ".join(fmt_cell(r[c]) for c in cols) + " |")
            out.append("")
        return out

    def runs_table(self) -> list[str]:
        """One line per single run and one per sweep batch."""
        out = ["| runs | kind | scenario | overrides | seed | revision | spectrum / search | "
               "trace | status |", "|---|---|---|---|---|---|---|---|---|"]
        batches: dict[str, list[dict]] = {}
        def grouped(r: dict) -> bool:  # a sweep's runs share a line (a training run has one)
            return bool(r["batch"]) and r["kind"] != "train"
        for r in self.runs.values():
            if grouped(r):
                batches.setdefault(r["batch"], []).append(r)
        shown = set()
        for rid, r in sorted(self.runs.items()):
            if grouped(r):
                if r["batch"] in shown:
                    continue
                shown.add(r["batch"])
                b = batches[r["batch"]]
                ids = sorted(x["run_id"] for x in b)
                seeds = sorted({x["seed"] for x in b if x["seed"] is not None})
                cells = sorted({x["label"] or "" for x in b})
                pols = sorted({f"{x['spectrum_policy']} / {x['search_policy']}" for x in b})
                status = ", ".join(sorted({x["status"] for x in b}))
                out.append(f"| {ids[0]}–{ids[-1]} ({len(ids)}) | sweep `{r['batch']}` | "
                           f"`{r['scenario_path']}` | {len(cells)} cells: "
                           f"{'; '.join(cells[:3])}{' …' if len(cells) > 3 else ''} | "
                           f"{', '.join(map(str, seeds[:6]))}{' …' if len(seeds) > 6 else ''} | "
                           f"`{r['git_revision']}` | {', '.join(pols)} | {r['trace_level']} | "
                           f"{status} |")
            else:
                what = r["overrides"] or (f"({r['label']})" if r["label"] else "")
                out.append(f"| {rid} | {r['kind']} | `{r['scenario_path']}` | {what} | "
                           f"{r['seed']} | `{r['git_revision']}` | "
                           f"{r['spectrum_policy'] or '–'} / {r['search_policy'] or '–'} | "
                           f"{r['trace_level']} | {r['status']} |")
        return out


def fmt_cell(v) -> str:
    """A table cell: NULL as an empty cell, reals to 4 significant digits."""
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v).replace("|", "\\|")


def parse_args(argv: list[str]) -> argparse.Namespace:
    class Parser(argparse.ArgumentParser):
        def error(self, message):  # one line, exit status 2 (argparse's default is 2, too)
            self.print_usage(sys.stderr)
            print(f"error: {PROG}: {message}", file=sys.stderr)
            sys.exit(2)

    p = Parser(prog=PROG, description="Draw the paper's figures from a cosearch results "
               "database into DIR/*.png and DIR/report.md (figures without data are listed "
               "under 'Not drawn').")
    p.add_argument("db", metavar="DB", help="results database (cosearch run/sweep/train --db)")
    p.add_argument("--out", metavar="DIR", default="report", help="output folder (default report)")
    p.add_argument("--run", metavar="RUN_ID", action="append", default=[],
                   help="only these runs (repeat or comma-separate)")
    p.add_argument("--dpi", type=int, default=100, help="PNG resolution (default 100: 800 px wide)")
    a = p.parse_args(argv)
    runs = []
    for item in a.run:
        for tok in item.split(","):
            tok = tok.strip()
            if not tok:
                continue
            if not tok.isdigit():
                p.error(f"--run: '{tok}' is not a run id")
            runs.append(int(tok))
    a.runs = runs or None
    if not 20 <= a.dpi <= 600:
        p.error(f"--dpi {a.dpi}: choose 20 .. 600")
    return a


def main(argv: list[str]) -> int:
    a = parse_args(argv)
    try:
        con, _ = open_database(a.db, a.runs)
    except InputProblem as e:
        print(f"error: {PROG}: {e}", file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy  # noqa: F401
    except ImportError as e:
        print(f"error: {PROG}: {e.name} is missing: install python3-matplotlib and python3-numpy "
              f"for {sys.executable}, or run Debian's /usr/bin/python3 (`cosearch report` does)",
              file=sys.stderr)
        return 1
    plt.rcParams.update({"font.size": 10, "axes.titlesize": 10.5, "axes.labelsize": 10,
                         "savefig.facecolor": "white", "figure.facecolor": "white"})
    try:
        os.makedirs(a.out, exist_ok=True)
    except OSError as e:
        print(f"error: {PROG}: --out {a.out}: {e.strerror}", file=sys.stderr)
        return 2
    report = Report(con, a.out, a.dpi, a.db, study=study_report.has_study(con) and not a.runs)
    try:
        report.build()
    except sqlite3.Error as e:
        print(f"error: {PROG}: {a.db}: query failed ({e})", file=sys.stderr)
        return 2
    report.write_markdown(a.runs)
    drawn = [f for f in report.figures if f.file]
    print(f"report: {len(drawn)} of {len(report.figures)} figures in "
          f"{os.path.join(a.out, 'report.md')}")
    for f in report.figures:
        print(f"  {'drawn  ' if f.file else 'missing'} {f.title}"
              + (f" -> {f.file}" if f.file else f": {f.missing}"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

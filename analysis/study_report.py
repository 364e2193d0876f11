"""The study part of `cosearch report`: figures and tables from a `cosearch study` database.

A study database holds `study_cells` (one row per cell: section, task, algorithm, seed, the
methods an evaluation played, its run). report.py calls in here when that table has rows:

- `relabel_sql` names each evaluation run's methods by what they are ("MAPPO" for a
  checkpoint trained by MAPPO, "random" for a baseline) in a TEMP view that shadows
  `run_list`, optionally restricted to some study sections, so that the general figures
  (Fig. 8, 9, 11-14) draw the study's methods, each from the section that feeds it;
- `fig7`, `fig10`: training curves per algorithm, mean and band over seeds, with the
  baselines' evaluations as reference lines;
- `tables`: the spectrum and search tables (mean and spread over seeds), the switch-penalty
  table of Fig. 9, the paper's claims beside the measured figures, and the cells' wall times.

Sections are found by name (docs/STUDY.md): train.spectrum, train.search, train.penalty,
eval.spectrum, eval.channels, eval.penalty, eval.search, eval.jammed.
"""

from __future__ import annotations

import math
import statistics

ALGOS = ["mappo", "ippo", "qmix", "iql"]
SPECTRUM_BASELINES = ["random", "fixed", "sense-avoid", "sweep-predict"]
SEARCH_BASELINES = ["greedy", "lawnmower", "spiral"]
# Which study sections feed which general figure (report.py's figure keys).
FIGURE_SECTIONS = {
    "fig8": ["eval.channels"],
    "fig9": ["eval.penalty"],
    "fig11": ["eval.search"],
    "fig12": ["eval.search"],
    "fig13": ["eval.search"],
    "fig14": ["eval.jammed"],
}


def has_study(con) -> bool:
    names = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type IN "
                                       "('table', 'view')")}
    if "study_cells" not in names or "study_runs" not in names:
        return False
    return con.execute("SELECT count(*) FROM study_cells").fetchone()[0] > 0


def sections(con) -> set[str]:
    return {r[0] for r in con.execute("SELECT DISTINCT section FROM study_cells")}


def relabel_sql(con, only_sections: list[str] | None) -> str:
    """A TEMP view `run_list` over main.run_list whose spectrum/search policies name the
    study's methods; with `only_sections`, only those sections' runs (plus non-study runs
    are dropped)."""
    cols = [r[1] for r in con.execute("PRAGMA main.table_info(run_list)")]
    sel = []
    for c in cols:
        if c == "spectrum_policy":
            sel.append("CASE WHEN c.spectrum_learned = 1 THEN upper(c.spectrum) "
                       "WHEN c.kind = 'eval' THEN c.spectrum ELSE r.spectrum_policy END "
                       "AS spectrum_policy")
        elif c == "search_policy":
            sel.append("CASE WHEN c.search_learned = 1 THEN upper(c.search) "
                       "WHEN c.kind = 'eval' THEN c.search ELSE r.search_policy END "
                       "AS search_policy")
        else:
            sel.append(f"r.{c}")
    where = ""
    if only_sections:
        names = ", ".join("'" + s.replace("'", "''") + "'" for s in only_sections)
        where = f" WHERE c.section IN ({names})"
    return ("CREATE TEMP VIEW run_list AS SELECT " + ", ".join(sel) +
            " FROM main.run_list r LEFT JOIN main.study_cells c USING (run_id)" + where)


def scope(con, figure_key: str | None) -> None:
    """Shadows run_list for one general figure: the study's labels, restricted to the
    sections that feed it when the study has them."""
    con.execute("DROP VIEW IF EXISTS temp.run_list")
    wanted = FIGURE_SECTIONS.get(figure_key or "", [])
    present = [s for s in wanted if s in sections(con)]
    con.execute(relabel_sql(con, present or None))


def moving(values, w):
    import numpy as np
    v = np.array(values, dtype=float)
    if w <= 1 or len(v) < w:
        return v
    return np.convolve(v, np.ones(w) / w, mode="valid")


def pick_section(curves, task, preferred):
    """The training section for a task: `preferred` if present, else the one with most
    algorithms; its runs without a grid point (params '') when there are any."""
    secs = {}
    for r in curves:
        if r["task"] == task:
            secs.setdefault(r["section"], set()).add(r["algo"])
    if not secs:
        return None
    return preferred if preferred in secs else max(secs, key=lambda s: (len(secs[s]), s))


def training_figure(rep, query, Figure, key, task, title, file):
    """Fig. 7 (task spectrum) or Fig. 10 (task search) from a study: left the episode
    return, right the task's figure of merit (fraction of the genie / cycles) with the
    baselines' evaluations as horizontal lines."""
    import matplotlib.pyplot as plt
    f = Figure(key, title)
    curves = query(rep.con, "study_training_curves")
    sec = pick_section(curves, task, f"train.{task}")
    if sec is None:
        f.missing = f"no study training section for the {task} task"
        return f
    rows = [r for r in curves if r["section"] == sec and r["task"] == task]
    plain = [r for r in rows if not r["params"]]
    rows = plain or rows
    algos = sorted({r["algo"] for r in rows},
                   key=lambda a: (ALGOS.index(a) if a in ALGOS else 9, a))
    evals = query(rep.con, "study_eval_runs")
    if task == "spectrum":
        ref_section, ref_metric, ref_names = "eval.spectrum", "genie_fraction", SPECTRUM_BASELINES
        m_mean, m_lo, m_hi = "mean_genie_fraction", "min_genie_fraction", "max_genie_fraction"
        ylabel = "fraction of the genie's sum rate (–)"
    else:
        ref_section, ref_metric, ref_names = "eval.search", "mean_cycles", SEARCH_BASELINES
        m_mean, m_lo, m_hi = "mean_cycles", "min_cycles", "max_cycles"
        ylabel = "cycles in the episode (count; lower is better)"
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained")
    n_ep = max(r["episode"] for r in rows) + 1
    w = max(1, n_ep // 50) if n_ep >= 200 else 1
    seeds_seen = 0
    for i, algo in enumerate(algos):
        a = sorted((r for r in rows if r["algo"] == algo), key=lambda r: r["episode"])
        ep = [r["episode"] for r in a][w - 1:]
        seeds = max(r["seeds"] for r in a)
        seeds_seen = max(seeds_seen, seeds)
        for ax, (mk, lk, hk) in ((a1, ("mean_reward", "min_reward", "max_reward")),
                                 (a2, (m_mean, m_lo, m_hi))):
            mean = moving([r[mk] for r in a], w)
            ax.plot(ep, mean, color=f"C{i}", lw=1.5,
                    label=f"{algo.upper()} ({seeds} seed{'s' if seeds != 1 else ''})")
            if seeds > 1:
                ax.fill_between(ep, moving([r[lk] for r in a], w), moving([r[hk] for r in a], w),
                                color=f"C{i}", alpha=0.18, lw=0)
    refs = []
    styles = [":", "--", "-.", (0, (5, 1, 1, 1))]
    for j, name in enumerate(ref_names):
        vals = [e[ref_metric] for e in evals if e["section"] == ref_section
                and not e["spectrum_learned"] and not e["search_learned"]
                and (e["spectrum"] if task == "spectrum" else e["search"]) == name
                and e[ref_metric] is not None]
        if not vals:
            continue
        v = sum(vals) / len(vals)
        refs.append(f"{name} {v:.3f}" if task == "spectrum" else f"{name} {v:.1f}")
        a2.axhline(v, color="black", ls=styles[j % len(styles)], lw=1.0,
                   label=f"{name} (evaluated)")
    a1.set_xlabel("training episode")
    a1.set_ylabel("episode return (–)")
    a1.set_title("return per training episode", fontsize=10)
    a2.set_xlabel("training episode")
    a2.set_ylabel(ylabel)
    a2.set_title("figure of merit, with the baselines", fontsize=10)
    for ax in (a1, a2):
        ax.grid(alpha=0.3)
    a1.legend(fontsize=8, loc="best")
    a2.legend(fontsize=7.5, loc="best", ncols=2)
    fig.suptitle(title, fontsize=11)
    f.file = rep.save(fig, file)
    f.runs = sorted({r["run_id"] for r in query(rep.con, "study_train_final")
                     if r["section"] == sec})
    f.caption = (f"Study section `[{sec}]`: each algorithm's training curve, mean over "
                 f"{seeds_seen} seed(s) with the band from the lowest to the highest"
                 + (f", moving average over {w} episodes" if w > 1 else "") + ". Right: "
                 + ("the fraction of the genie's sum rate in the training episode" if
                    task == "spectrum" else "the cycles the training episode ran (the cycle "
                    "limit when it did not finish)")
                 + f"; lines: the baselines evaluated in `[{ref_section}]` (co-simulation, "
                 + ("greedy search" if task == "spectrum" else "perfect spectrum") + ")"
                 + (": " + ", ".join(refs) if refs else " (none in the database)") + ".")
    if task == "spectrum":
        f.caption += (" The training episodes are contiguous slots (the spectrum task); the "
                      "baselines play inside the co-simulation's upload windows.")
    return f


def mean_sd(vals):
    vals = [v for v in vals if v is not None]
    if not vals:
        return None, None, 0
    m = sum(vals) / len(vals)
    sd = statistics.stdev(vals) if len(vals) > 1 else 0.0
    return m, sd, len(vals)


def fmt_ms(m, sd, n, digits=3):
    if m is None:
        return ""
    if n > 1:
        return f"{m:.{digits}f} ± {sd:.{digits}f}"
    return f"{m:.{digits}f}"


def md_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return out


def spectrum_rows(final, evals):
    """Per algorithm and baseline: training end (last tenth of the episodes) and the
    co-simulation evaluation ([eval.spectrum]), mean ± sd over seeds."""
    rows, summary = [], {}
    for algo in ALGOS:
        tr = [r["final_genie_fraction"] for r in final
              if r["section"] == "train.spectrum" and r["algo"] == algo and not r["params"]]
        ev = [e for e in evals if e["section"] == "eval.spectrum" and e["spectrum_learned"]
              and e["spectrum"] == algo]
        if not tr and not ev:
            continue
        g = mean_sd([e["genie_fraction"] for e in ev])
        u = mean_sd([e["upload_success_rate"] for e in ev])
        s = mean_sd([e["switches_per_slot"] for e in ev])
        rate = mean_sd([e["mean_sum_rate_mbps"] for e in ev])
        summary[algo] = {"train": mean_sd(tr)[0], "genie": g[0], "rate": rate[0]}
        rows.append([algo.upper(), fmt_ms(*mean_sd(tr)), fmt_ms(*g), fmt_ms(*u), fmt_ms(*s),
                     fmt_ms(*rate, digits=2), max(g[2], mean_sd(tr)[2])])
    for name in SPECTRUM_BASELINES:
        ev = [e for e in evals if e["section"] == "eval.spectrum" and not e["spectrum_learned"]
              and e["spectrum"] == name]
        if not ev:
            continue
        g = mean_sd([e["genie_fraction"] for e in ev])
        summary[name] = {"genie": g[0], "rate": mean_sd([e["mean_sum_rate_mbps"]
                                                          for e in ev])[0]}
        rows.append([name, "", fmt_ms(*g), fmt_ms(*mean_sd([e["upload_success_rate"] for e in ev])),
                     fmt_ms(*mean_sd([e["switches_per_slot"] for e in ev])),
                     fmt_ms(*mean_sd([e["mean_sum_rate_mbps"] for e in ev]), digits=2), len(ev)])
    return rows, summary


def search_rows(final, evals):
    rows, summary = [], {}
    names = ALGOS + SEARCH_BASELINES
    for name in names:
        learned = name in ALGOS
        tr = [r["final_cycles"] for r in final
              if r["section"] == "train.search" and r["algo"] == name and not r["params"]]
        per = {}
        for sec in ("eval.search", "eval.jammed"):
            ev = [e for e in evals if e["section"] == sec and bool(e["search_learned"]) == learned
                  and e["search"] == name]
            per[sec] = (mean_sd([e["mean_cycles"] for e in ev]),
                        mean_sd([e["completion_rate"] for e in ev]))
        if not tr and per["eval.search"][0][2] == 0 and per["eval.jammed"][0][2] == 0:
            continue
        summary[name] = per["eval.search"][0][0]
        rows.append([name.upper() if learned else name,
                     fmt_ms(*mean_sd(tr), digits=1) if learned else "",
                     fmt_ms(*per["eval.search"][0], digits=1),
                     fmt_ms(*per["eval.search"][1], digits=2),
                     fmt_ms(*per["eval.jammed"][0], digits=1),
                     fmt_ms(*per["eval.jammed"][1], digits=2)])
    return rows, summary


def order_text(scores, higher_better):
    known = [(a, v) for a, v in scores.items() if v is not None]
    known.sort(key=lambda kv: -kv[1] if higher_better else kv[1])
    return " > ".join(a.upper() for a, _ in known)


def claims(spec, search):
    """The paper's claims beside what this study measured, one sentence each."""
    out = []
    def pct(a, b):
        return None if a is None or b in (None, 0) else 100.0 * (a / b - 1.0)
    m, q, i = (spec.get(a, {}).get("rate") for a in ("mappo", "qmix", "iql"))
    for other, paper, val in (("QMIX", 68.7, pct(m, q)), ("IQL", 146.2, pct(m, i))):
        if val is None:
            out.append([f"MAPPO's throughput {paper}% above {other}", "not measured", "needs "
                        f"MAPPO and {other} in [eval.spectrum]"])
            continue
        verdict = ("agrees in direction" if val > 0 else "disagrees: MAPPO is not above")
        size = ("close to the paper's gap" if abs(val - paper) < paper / 4 else
                "a smaller gap than the paper's" if val < paper else
                "a larger gap than the paper's")
        out.append([f"MAPPO's throughput {paper}% above {other}",
                    f"{val:+.1f}% (mean sum rate in the co-simulation)",
                    f"{verdict}; {size}" if val > 0 else verdict])
    spec_scores = {a: spec.get(a, {}).get("genie") for a in ALGOS}
    search_scores = {a: search.get(a) for a in ALGOS}
    for task, scores, hb in (("spectrum", spec_scores, True), ("search", search_scores, False)):
        got = order_text(scores, hb)
        if sum(v is not None for v in scores.values()) < 4:
            out.append([f"MAPPO ≈ IPPO > QMIX > IQL ({task})", got or "not measured",
                        "needs all four algorithms evaluated"])
            continue
        v = scores
        better = (lambda a, b: v[a] > v[b]) if hb else (lambda a, b: v[a] < v[b])
        holds = better("ippo", "qmix") and better("mappo", "qmix") and better("qmix", "iql")
        close = abs(v["mappo"] - v["ippo"]) <= 0.02 * abs(v["mappo"] or 1)
        metric = "fraction of the genie" if task == "spectrum" else "cycles to finish, lower first"
        out.append([f"MAPPO ≈ IPPO > QMIX > IQL ({task})", f"{got} ({metric})",
                    ("agrees" if holds and close else
                     "agrees on the order, MAPPO and IPPO differ by more than 2%" if holds else
                     "disagrees: the measured order differs")])
    ms = search.get("mappo")
    for b in SEARCH_BASELINES:
        bv = search.get(b)
        if ms is None or bv is None:
            out.append([f"MAPPO search 16.7-48.3% fewer steps than the baselines ({b})",
                        "not measured", "needs MAPPO and the baseline in [eval.search]"])
            continue
        fewer = 100.0 * (1 - ms / bv)
        out.append([f"MAPPO search 16.7-48.3% fewer steps than the baselines ({b})",
                    f"{fewer:+.1f}% ({ms:.1f} against {bv:.1f} cycles)",
                    "agrees" if 16.7 <= fewer <= 48.3 else
                    "agrees in direction, outside the paper's range" if fewer > 0 else
                    "disagrees: the learned policy needs more cycles than this baseline"])
    return out


def tables(rep, query) -> list[str]:
    final = query(rep.con, "study_train_final")
    evals = query(rep.con, "study_eval_runs")
    out = ["## Study tables", ""]
    srows, spec = spectrum_rows(final, evals)
    if srows:
        out += ["### Spectrum task", "",
                "Per algorithm: the fraction of the genie at the end of training (mean over the "
                "last tenth of the episodes of `[train.spectrum]`), then in the co-simulation "
                "(`[eval.spectrum]`: greedy search, the paper scenario's jammers) the fraction of "
                "the genie, upload success, switches per slot and sum rate; mean ± standard "
                "deviation over seeds (`analysis/queries/study_train_final.sql`, "
                "`study_eval_runs.sql`).", ""]
        out += md_table(["method", "training: genie fraction", "genie fraction",
                         "upload success", "switches/slot", "sum rate (Mbit/s)", "seeds"], srows)
        out.append("")
    pen = [e for e in evals if e["section"] == "eval.penalty"]
    if pen:
        by = {}
        for e in pen:
            p = ""
            for kv in (e["params"] or "").split(","):
                if kv.startswith("radio.switch_penalty="):
                    p = kv.split("=", 1)[1]
            by.setdefault(p, []).append(e)
        trained = {}
        for r in final:
            if r["section"] == "train.penalty":
                p = r["params"].split("radio.switch_penalty=")[-1].split(",")[0]
                trained.setdefault(p, []).append(r["final_genie_fraction"])
        rows = []
        for p in sorted(by, key=lambda s: float(s) if s else -1):
            ev = by[p]
            rows.append([p, fmt_ms(*mean_sd([e["switches_per_slot"] for e in ev])),
                         fmt_ms(*mean_sd([e["genie_fraction"] for e in ev])),
                         fmt_ms(*mean_sd(trained.get(p, [])))])
        out += ["### Switch penalty (Fig. 9)", "",
                "MAPPO trained with each switch penalty ς₀ (`[train.penalty]`), played in the "
                "co-simulation at the same penalty (`[eval.penalty]`).", ""]
        out += md_table(["ς₀", "switches/slot", "genie fraction", "training: genie fraction"],
                        rows)
        out.append("")
    qrows, search = search_rows(final, evals)
    if qrows:
        out += ["### Search task", "",
                "Cycles to finish (the cycle limit when an episode did not), mean ± sd over seeds: "
                "at the end of training (last tenth of `[train.search]`), and played back in the "
                "co-simulation with perfect spectrum (`[eval.search]`) and with the learned MAPPO "
                "spectrum policy under 3 sweeping jammers (`[eval.jammed]`).", ""]
        out += md_table(["method", "training: cycles", "perfect: cycles", "perfect: completed",
                         "jammed: cycles", "jammed: completed"], qrows)
        out.append("")
    out += ["### The paper's claims beside this study", "",
            "Made from the tables above (analysis/study_report.py `claims`).", ""]
    out += md_table(["paper", "this study", "verdict"], claims(spec, search))
    out.append("")
    times = query(rep.con, "study_cell_times")
    if times:
        total = sum(t["total_s"] or 0 for t in times)
        cpu = sum(t["total_cpu_s"] or 0 for t in times)
        out += ["### Cell wall times", "",
                f"Child process start to exit, as the study measured it, and the child's CPU "
                f"time (user + system): {total:.0f} s of cells and {cpu:.0f} CPU-s in all "
                "(`analysis/queries/study_cell_times.sql`).", ""]
        out += md_table(["section", "kind", "algo", "cells", "mean s", "min s", "max s",
                         "total s", "mean CPU s", "total CPU s"],
                        [[t["section"], t["kind"], t["algo"], t["cells"], t["mean_s"],
                          t["min_s"], t["max_s"], t["total_s"], t["mean_cpu_s"],
                          t["total_cpu_s"]] for t in times])
        out.append("")
    return out

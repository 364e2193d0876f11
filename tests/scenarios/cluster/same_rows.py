#!/usr/bin/env python3
"""Compares two cosearch results databases row for row, except the columns that hold times
and host names (TIME_COLUMNS). Exit 0 when equal; else prints the first differences, exit 1.

    same_rows.py A.db B.db            every table in rowid order (a sweep: run ids must match)
    same_rows.py --by-cell A.db B.db  run ids replaced by the study cell that made the run,
                                      rows sorted (a study: cells finish in any order)
"""
import re
import sqlite3
import sys

# Times (started_at, finished_at, wall_s, cpu_s), the sweep's batch name (a time and a pid) and the
# machine's name: the only columns a run on other ranks or at another moment may change.
TIME_COLUMNS = {"started_at", "finished_at", "wall_s", "cpu_s", "batch", "host"}
# Names made of a start time and a pid ("train-spectrum-2026-12-17T13:28:30.325Z-26185", the
# training trace of a run) compare as their prefix.
TIME_PID = re.compile(r"-\d{4}-\d\d-\d\dT[\d:.]+Z-\d+$")


def dump(path, by_cell):
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    cell_of = {}
    if by_cell:
        cell_of = dict(db.execute("SELECT run_id, cell FROM study_cells"))
    out = {}
    tables = [r[0] for r in db.execute(
        "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name")]
    for t in tables:
        cols = [r[1] for r in db.execute(f"PRAGMA table_info('{t}')")]
        keep = [c for c in cols if c not in TIME_COLUMNS]
        rows = []
        # Tables WITHOUT ROWID are read in primary-key order.
        sql = f"SELECT {', '.join(keep)} FROM '{t}'"
        try:
            cur = db.execute(sql + " ORDER BY rowid")
        except sqlite3.OperationalError:
            cur = db.execute(sql)
        for r in cur:
            r = list(r)
            if t == "meta" and str(r[0]).endswith("_at"):
                continue  # created_at: when the file was made
            if by_cell and "run_id" in keep:
                i = keep.index("run_id")
                r[i] = cell_of.get(r[i], f"run {r[i]} without a cell")
            r = [TIME_PID.sub("-TIME-PID", v) if isinstance(v, str) else v for v in r]
            rows.append(tuple(repr(v) for v in r))
        out[t] = (keep, sorted(rows) if by_cell else rows)
    return out


def main():
    args = sys.argv[1:]
    by_cell = "--by-cell" in args
    a_path, b_path = [x for x in args if x != "--by-cell"]
    a, b = dump(a_path, by_cell), dump(b_path, by_cell)
    bad = 0
    for t in sorted(set(a) | set(b)):
        if t not in a or t not in b:
            print(f"table {t}: only in {a_path if t in a else b_path}")
            bad += 1
            continue
        (ca, ra), (cb, rb) = a[t], b[t]
        if ca != cb or ra != rb:
            bad += 1
            print(f"table {t}: {len(ra)} rows against {len(rb)}")
            for x, y in zip(ra, rb):
                if x != y:
                    print(f"  {x}\n  {y}")
                    break
    rows = sum(len(r) for _, r in a.values())
    if bad:
        print(f"{bad} tables differ")
        return 1
    print(f"same: {len(a)} tables, {rows} rows (times and hosts excepted)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

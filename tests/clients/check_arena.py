#!/usr/bin/env python3
"""Check declutter's Planner Arena output with OMPL's own parser.

    check_arena.py LOG DB --experiments E --planners P --runs R

Loads the OMPL benchmark log LOG (written by `declutter experiment --ompl-log`) with the
official `ompl_benchmark_statistics.py` code (`pip install ompl`: `readBenchmarkLog`, then
`computeViews`, Planner Arena's best-configuration views) into a fresh database, checks its
row counts, and compares every table of it — columns, types and values — with DB, the
database `declutter export --sqlite` wrote directly. Exit 0 when all agree.
"""

import argparse
import os
import sqlite3
import sys
import tempfile

from ompl.tools import computeViews, readBenchmarkLog


def tables(path):
    c = sqlite3.connect(path)
    out = {}
    for (t,) in c.execute(
        "SELECT name FROM sqlite_master WHERE type='table' AND name NOT LIKE 'sqlite_%' ORDER BY name"
    ):
        out[t] = (list(c.execute(f"PRAGMA table_info({t})")), c.execute(f"SELECT * FROM {t} ORDER BY rowid").fetchall())
    c.close()
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log")
    ap.add_argument("db")
    ap.add_argument("--experiments", type=int, required=True)
    ap.add_argument("--planners", type=int, required=True)
    ap.add_argument("--runs", type=int, required=True)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        parsed = os.path.join(d, "parsed.db")
        readBenchmarkLog(parsed, [a.log], False)
        computeViews(parsed, False)
        want = {"experiments": a.experiments, "plannerConfigs": a.planners, "runs": a.runs,
                "enums": 0, "progress": 0}
        got = tables(parsed)
        problems = []
        counts = {t: len(rows) for t, (_, rows) in got.items()}
        if counts != want:
            problems.append(f"the parser's database has {counts}, expected {want}")
        c = sqlite3.connect(parsed)
        views = sorted(r[0] for r in c.execute("SELECT name FROM sqlite_master WHERE type='view'"))
        best = c.execute("SELECT COUNT(*) FROM bestPlannerConfigs").fetchone()[0]
        c.close()
        if best != a.planners:
            problems.append(f"bestPlannerConfigs has {best} rows, expected {a.planners}")
        direct = tables(a.db)
        for t in sorted(set(got) | set(direct)):
            if got.get(t) != direct.get(t):
                problems.append(f"table {t} differs between the parser's database and {a.db}")
    if problems:
        print("\n".join(problems), file=sys.stderr)
        sys.exit(1)
    print(f"{a.log}: parsed by OMPL's readBenchmarkLog: {counts}; views {views}; "
          f"{a.db} has the same tables, columns and values")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Markdown tables of docs/results.md from the JSON that benches/paper_tables.sh writes.

    python3 benches/results_table.py [DIR]      (default DIR: target/paper-tables)
"""
import json
import os
import sys

ENVS = ["2arms", "3arms", "kuka4", "kuka5", "kuka7", "kuka3arms"]
PLANNERS = ["sipp", "lazy-sipp", "dijkstra-h", "dijkstra-h-bt"]


def pct(x):
    return "–" if x is None else f"{100 * x:.1f}%"


def num(x, d=1):
    return "–" if x is None else f"{x:,.{d}f}"


def table(d, suffix, title):
    reports = {}
    for env in ENVS:
        path = os.path.join(d, f"{env}{suffix}.json")
        if os.path.exists(path):
            with open(path) as f:
                reports[env] = json.load(f)
    if not reports:
        return
    envs = [e for e in ENVS if e in reports]
    print(f"### {title}\n")
    print("problems: " + ", ".join(
        f"{e} {reports[e]['problems']} ({reports[e]['common_successes']} solved by all)" for e in envs) + "\n")
    rows = [
        ("success rate (± std over 5 groups)",
         lambda s: f"{pct(s['success_rate'])} ± {pct(s['success_rate_std'])}"),
        ("path time ratio", lambda s: pct(s["path_time_ratio"])),
        ("collision checks (mean, common successes)", lambda s: num(s["collision_checks"])),
        ("edge checks (mean, common successes)", lambda s: num(s["edge_checks"])),
        ("collision checks (mean, the planner's own successes)", lambda s: num(s["collision_checks_own"])),
        ("collision checks (median, all problems)", lambda s: num(s["collision_checks_median"], 0)),
        ("wall ms (mean, common successes)", lambda s: num(s["wall_ms"], 2)),
        ("wall ms (mean, the planner's own successes)", lambda s: num(s["wall_ms_own"], 2)),
        ("wall ms (median, all problems)", lambda s: num(s["wall_ms_median"], 2)),
    ]
    for label, f in rows:
        cells = {(p, e): (f(reports[e]["planners"][p]) if p in reports[e]["planners"] else "–")
                 for p in PLANNERS for e in envs}
        if all(c == "–" for c in cells.values()):
            continue  # e.g. rows over common successes on hard sets, where Dijkstra-H solves none
        print(f"**{label}**\n")
        print("| planner | " + " | ".join(envs) + " |")
        print("|---|" + "---|" * len(envs))
        for p in PLANNERS:
            print(f"| {p} | " + " | ".join(cells[(p, e)] for e in envs) + " |")
        print()


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "target/paper-tables"
    table(d, "", "Random problems")
    table(d, "-hard", "Hard problems (Dijkstra-H fails, SIPP solves)")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Issue #17: the spread behind a mean path time ratio, and how the failures failed, from the
runs file of `dynaplan eval --runs RUNS.json`.

Per planner: its successes, the mean and median of plan length over the optimum, the mean
without the TAIL longest plans and without the longest alone, the TAIL longest, and the
failures counted by their reason (e.g. "dead end at vertex 0, step 1").

    python3 benches/runs_summary.py RUNS.json [--tail 5]
"""

import argparse
import collections
import json
import statistics


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs")
    ap.add_argument("--tail", type=int, default=5)
    a = ap.parse_args()
    with open(a.runs) as f:
        d = json.load(f)
    for name, runs in zip(d["planners"], d["runs"]):
        ratios = sorted(r["duration"] / o for r, o in zip(runs, d["optimal"])
                        if r["success"] and o)
        print(f"{name}: {len(ratios)} of {len(runs)} solved")
        if ratios:
            pct = lambda xs: f"{100 * statistics.mean(xs):.1f}%" if xs else "–"
            print(f"  path time ratio: mean {pct(ratios)}, median "
                  f"{100 * statistics.median(ratios):.1f}%, without the {a.tail} longest "
                  f"{pct(ratios[:-a.tail])}, without the longest {pct(ratios[:-1])}")
            print(f"  the {a.tail} longest: "
                  + ", ".join(f"{100 * x:.0f}%" for x in ratios[-a.tail:]))
        failures = collections.Counter(r.get("failure", "?") for r in runs if not r["success"])
        for reason, n in failures.most_common():
            print(f"  failed {n}: {reason}")


if __name__ == "__main__":
    main()

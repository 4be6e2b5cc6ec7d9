#!/usr/bin/env python3
"""docs/results-tables.md, the tables of docs/results.md, from the JSON that benches/paper_tables.sh
writes.

    python3 benches/results_table.py [DIR [BOUNDS [REFERENCE]]] > docs/results-tables.md
    (default DIR: target/paper-tables)

Every planner row says how it was run: "paper's protocol" (a planner of the paper, one plan on
the problem's roadmap, the authors' stepping and backtracking rules) or "ours" (a planner or a
rule the paper does not have: lazy SIPP, depth-first backtracking, the hybrid, the dead-end
retry of ENV[-hard]-retry.json, whose rows are named "+ retry").

BOUNDS, the folder benches/wait_rule_bound.sh writes (target/wait-rule-bound), adds to the
learned planner's targets the most any planner can solve there under the paper's wait rule, so
that a missed success target reads as reachable or not. REFERENCE, the `dynaplan eval --json`
report of hard kuka7 problems drawn in pybullet (`benches/reference_problems.py --hard`, with
`brute-force-waits --max-waits 1` among its planners), adds their one-wait ceiling to the
issue's targets.
"""
import json
import os
import statistics
import sys

ENVS = ["2arms", "3arms", "kuka4", "kuka5", "kuka7", "kuka3arms"]
PLANNERS = ["sipp", "lazy-sipp", "dijkstra-h", "dijkstra-h-bt", "dijkstra-h-dfs", "gnn-te-bc",
            "gnn-te", "gnn-te-bt", "gnn-te-dfs", "hybrid"]
NAMES = {"sipp": "SIPP", "lazy-sipp": "lazy SIPP", "dijkstra-h": "Dijkstra-H",
         "dijkstra-h-bt": "Dijkstra-H w. BT", "dijkstra-h-dfs": "Dijkstra-H w. DFS (ours)",
         "gnn-te-bc": "GNN-TE w/o DAgger", "gnn-te": "GNN-TE", "gnn-te-bt": "GNN-TE w. BT",
         "gnn-te-dfs": "GNN-TE w. DFS (ours)", "hybrid": "hybrid (ours)"}
VARIANTS = ["full", "no-te", "no-global", "no-local", "basic"]
# the paper's planners, run as its evaluation runs them (one try on the provided graphs)
PAPER_PROTOCOL = {"sipp", "dijkstra-h", "dijkstra-h-bt", "gnn-te-bc", "gnn-te", "gnn-te-bt"}
# the learned planners with the dead-end retry (ours), from ENV[-hard]-retry.json
RETRY = ["gnn-te", "gnn-te-bt"]


def protocol(planner):
    """How a row's planner was run: the paper's protocol, or ours."""
    return "paper's protocol" if planner in PAPER_PROTOCOL else "ours"


def with_retries(d, name):
    """Report `name` with the retry file's planners added as "NAME+retry" (ours). Their
    figures over "common successes" are over that file's planners only, so the tables leave
    them out (`comparable`)."""
    r = load(d, name)
    extra = load(d, f"{name}-retry")
    if r is not None and extra is not None:
        r = dict(r, planners=dict(r["planners"]))
        for p, s in extra["planners"].items():
            r["planners"][f"{p}+retry"] = s
    return r


def comparable(p, label):
    """Whether row `p` has a figure for a metric called `label` (a retry row's common
    successes are another set's)."""
    return "+" not in p or "common successes" not in label


def row_planners():
    """The planners of the tables, each retried one after its plain row."""
    out = []
    for p in PLANNERS:
        out.append(p)
        if p in RETRY:
            out.append(f"{p}+retry")
    return out


def row_name(p):
    base, _, retry = p.partition("+")
    return NAMES[base] + (" + retry (ours)" if retry else "")


def paper(a2, k4, k5, k7, a3, k3):
    """The paper's columns (2Arms, Kuka-4DoF, Kuka-5DoF, Kuka-7DoF, 3Arms, Kuka3Arms)."""
    return {"2arms": a2, "kuka4": k4, "kuka5": k5, "kuka7": k7, "3arms": a3, "kuka3arms": k3}


# The paper's appendix tables 4-6 and its backtracking table (percent, percent, counts).
PAPER_SUCCESS = {
    ("sipp", ""): paper(100, 100, 100, 100, 100, 100),
    ("sipp", "-hard"): paper(100, 100, 100, 100, 100, 100),
    ("gnn-te", ""): paper(94.1, 97.8, 97.6, 98.8, 92.1, 97.4),
    ("gnn-te", "-hard"): paper(62.5, 34.9, 37.9, 38.1, 52.5, 42.1),
    ("gnn-te-bc", ""): paper(94.1, 97.5, 97.7, 98.8, 91.5, 97.3),
    ("gnn-te-bc", "-hard"): paper(58.1, 33.3, 36.8, 36.5, 51.6, 42.6),
    ("gnn-te-bt", ""): paper(98.0, 97.8, 97.7, 98.9, 97.1, 97.4),
    ("gnn-te-bt", "-hard"): paper(89.3, 36.4, 40.8, 39.4, 82.6, 44.3),
    ("dijkstra-h", ""): paper(89.7, 96.3, 96.2, 97.7, 85.9, 93.9),
    ("dijkstra-h", "-hard"): paper(0, 0, 0, 0, 0, 0),
    ("dijkstra-h-bt", ""): paper(94.1, 96.7, 96.2, 97.8, 92.4, 94.2),
    ("dijkstra-h-bt", "-hard"): paper(50.7, 10.1, 5.8, 2.8, 45.8, 2.7),
}
PAPER_RATIO = {
    ("gnn-te", ""): paper(107.55, 132.71, 171.39, 172.83, 120.76, 186.18),
    ("gnn-te", "-hard"): paper(123.31, 189.54, 183.33, 167.65, 134.54, 152.52),
    ("gnn-te-bc", ""): paper(109.67, 148.1, 161.40, 170.05, 130.48, 181.74),
    ("gnn-te-bc", "-hard"): paper(121.41, 250.26, 232.67, 193.12, 154.85, 164.67),
    ("dijkstra-h", ""): paper(123.73, 212.09, 198.72, 199.22, 177.88, 189.23),
}
PAPER_CHECKS = {
    ("sipp", ""): paper(60440, 171337, 196568, 268603, 96714, 269034),
    ("sipp", "-hard"): paper(1080768, 145280, 182697, 257783, 114337, 255174),
    ("gnn-te", ""): paper(17.24, 37.36, 56.89, 61.99, 33.08, 72.63),
    ("gnn-te", "-hard"): paper(47.31, 155.7, 108.25, 110.65, 65.93, 90.42),
    ("gnn-te-bc", ""): paper(21.13, 42.00, 61.79, 69.39, 47.48, 73.33),
    ("gnn-te-bc", "-hard"): paper(47.91, 160.43, 166.61, 164.41, 98.67, 98.41),
    ("dijkstra-h", ""): paper(56.21, 236.50, 229.35, 236.95, 103.74, 237.93),
}


def pct(x):
    return "–" if x is None else f"{100 * x:.1f}%"


def num(x, d=1):
    return "–" if x is None else f"{x:,.{d}f}"


def load(d, name):
    path = os.path.join(d, f"{name}.json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def table(d, suffix, title):
    reports = {e: r for e in ENVS if (r := with_retries(d, f"{e}{suffix}")) is not None}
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
        ("collision checks in the paper's unit (Σ 1 + ⌊d/0.5⌋ per edge attempt; mean, common successes)",
         lambda s: num(s.get("paper_checks"))),
        ("decisions per plan (moves + waited steps; mean, the planner's own successes)",
         lambda s: num(s.get("decisions"))),
        ("collision checks (mean, the planner's own successes)", lambda s: num(s["collision_checks_own"])),
        ("collision checks (median, all problems)", lambda s: num(s["collision_checks_median"], 0)),
        ("wall ms (mean, common successes)", lambda s: num(s["wall_ms"], 2)),
        ("wall ms (mean, the planner's own successes)", lambda s: num(s["wall_ms_own"], 2)),
        ("wall ms (median, all problems)", lambda s: num(s["wall_ms_median"], 2)),
    ]
    for label, f in rows:
        cells = {(p, e): (f(reports[e]["planners"][p])
                          if p in reports[e]["planners"] and comparable(p, label) else "–")
                 for p in row_planners() for e in envs}
        if all(c == "–" for c in cells.values()):
            continue  # e.g. rows over common successes on hard sets, where Dijkstra-H solves none
        print(f"**{label}**\n")
        print("| planner | run as | " + " | ".join(envs) + " |")
        print("|---|---|" + "---|" * len(envs))
        for p in row_planners():
            if any(p in reports[e]["planners"] for e in envs):
                print(f"| {p} | {protocol(p)} | " + " | ".join(cells[(p, e)] for e in envs) + " |")
        print()


def side_by_side(d):
    """Ours next to the paper's: success on both sets; on random sets also the path time ratio
    and the checks over the common successes (edge checks, the paper's unit for the learned
    planner and Dijkstra-H; all collision checks for SIPP)."""
    print("### Next to the paper (ours / paper)\n")
    metrics = [
        ("", "random: success rate (%)", PAPER_SUCCESS, lambda p, s: 100 * s["success_rate"]),
        ("-hard", "hard: success rate (%)", PAPER_SUCCESS, lambda p, s: 100 * s["success_rate"]),
        ("", "random: path time ratio (%, each planner's own successes, as the paper)", PAPER_RATIO,
         lambda p, s: None if s["path_time_ratio"] is None else 100 * s["path_time_ratio"]),
        ("", "random: collision checks (mean, common successes; SIPP: configuration-time checks, "
             "the others in the paper's unit, Σ 1 + ⌊d/0.5⌋ per edge attempt)",
         PAPER_CHECKS, lambda p, s: s["collision_checks"] if p == "sipp" else s.get("paper_checks")),
    ]
    for suffix, label, ref, f in metrics:
        reports = {e: r for e in ENVS if (r := with_retries(d, f"{e}{suffix}")) is not None}
        envs = [e for e in ENVS if e in reports]
        if not envs:
            continue
        print(f"**{label}**\n")
        print("| planner | run as | " + " | ".join(envs) + " |")
        print("|---|---|" + "---|" * len(envs))
        for p in row_planners():
            if not any(p in reports[e]["planners"] for e in envs):
                continue
            cells = []
            for e in envs:
                s = reports[e]["planners"].get(p)
                ours = None if s is None or not comparable(p, label) else f(p.partition("+")[0], s)
                paper_value = None if "+" in p else ref.get((p, suffix), {}).get(e)
                cells.append(f"{num(ours)} / {num(paper_value)}")
            print(f"| {row_name(p)} | {protocol(p)} | " + " | ".join(cells) + " |")
        print()


def pairs(d):
    """GNN-TE against SIPP on their common successes (files ENV[-hard]-pair.json)."""
    rows = []
    for suffix, kind in [("", "random"), ("-hard", "hard")]:
        for e in ENVS:
            r = load(d, f"{e}{suffix}-pair")
            if r is None:
                continue
            s, g = r["planners"]["sipp"], r["planners"]["gnn-te"]
            ratio = None if not g["collision_checks"] else s["collision_checks"] / g["collision_checks"]
            rows.append((e, kind, r["problems"], r["common_successes"], g, s, ratio))
    if not rows:
        return
    print("### GNN-TE against SIPP on their common successes\n")
    print("| env | set | problems | both solved | GNN-TE success (paper) | path time ratio (paper) | "
          "paper's unit (paper) | edge checks | collision checks GNN-TE | collision checks SIPP | SIPP / GNN-TE | "
          "wall ms GNN-TE | wall ms SIPP |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for e, kind, n, common, g, s, ratio in rows:
        suffix = "" if kind == "random" else "-hard"
        ps = PAPER_SUCCESS[("gnn-te", suffix)][e]
        pr = PAPER_RATIO[("gnn-te", suffix)][e]
        pc = PAPER_CHECKS[("gnn-te", suffix)][e]
        print(f"| {e} | {kind} | {n} | {common} | {pct(g['success_rate'])} ({ps}%) | "
              f"{pct(g['path_time_ratio'])} ({pr}%) | {num(g.get('paper_checks'))} ({pc}) | "
              f"{num(g['edge_checks'])} | "
              f"{num(g['collision_checks'])} | {num(s['collision_checks'])} | "
              f"{num(ratio, 0)}× | {num(g['wall_ms'], 2)} | {num(s['wall_ms'], 2)} |")
    print()


def targets(d, bounds=None, reference=None):
    """The issues' targets (the paper's problems and protocol, faithfully), each marked met or
    not: issue 31's (the authors' backtracking and problems) first."""
    rand, hard = load(d, "kuka7"), load(d, "kuka7-hard")
    if rand is None or hard is None:
        return
    dh = rand["planners"]["dijkstra-h"]
    bt = hard["planners"]["dijkstra-h-bt"]
    sipp = rand["planners"]["sipp"]
    checks = []
    hard2 = load(d, "2arms-hard")
    if hard2 is not None and "dijkstra-h-bt" in hard2["planners"]:
        bt2 = hard2["planners"]["dijkstra-h-bt"]["success_rate"]
        checks.append(("2arms hard: Dijkstra-H w. BT within 12 points of the paper's 50.7% (#31)",
                       pct(bt2), abs(100 * bt2 - 50.7) <= 12))
    checks += [
        ("kuka7 hard: Dijkstra-H w. BT ≤ 8% (#31)", pct(bt["success_rate"]),
         bt["success_rate"] <= 0.08),
        ("kuka7 random: Dijkstra-H within 2.5 points of the pybullet-drawn 97.7% (#31)",
         pct(dh["success_rate"]), abs(100 * dh["success_rate"] - 97.7) <= 2.5),
    ]
    cap = ceiling(bounds, "kuka7-hard")
    if cap is not None:
        checks.append(("kuka7 hard: one-wait ceiling within 6 points of the pybullet-drawn 30.0% "
                       "(#31; 40 problems, judged on the capsules)", f"{cap:.1f}%",
                       abs(cap - 30.0) <= 6))
        ref = None
        if reference is not None and os.path.exists(reference):
            with open(reference) as f:
                planners = json.load(f)["planners"]
            if "brute-force-waits" in planners:
                ref = 100 * planners["brute-force-waits"]["success_rate"]
        if ref is not None:
            checks.append((f"kuka7 hard: one-wait ceiling within 6 points of the pybullet-drawn "
                           f"{ref:.1f}% (#31; {os.path.basename(reference)}, judged by the "
                           "authors' rule)", f"{cap:.1f}%", abs(cap - ref) <= 6))
    checks += [
        ("kuka7 random: Dijkstra-H success within 5 points of the paper's 97.7%",
         pct(dh["success_rate"]), abs(100 * dh["success_rate"] - 97.7) <= 5),
        ("kuka7 random: Dijkstra-H path time ratio within 30 points of the paper's 199.2%",
         pct(dh["path_time_ratio"]),
         dh["path_time_ratio"] is not None and abs(100 * dh["path_time_ratio"] - 199.22) <= 30),
        ("kuka7 hard: the paper's Dijkstra-H w. BT solves ≤ 15%", pct(bt["success_rate"]),
         bt["success_rate"] <= 0.15),
        ("kuka7 random: mean expert (SIPP) decisions per problem ≥ 5", num(sipp.get("decisions")),
         (sipp.get("decisions") or 0) >= 5),
    ]
    print("### The issue's targets\n")
    print("| target | measured | run as | met |")
    print("|---|---|---|---|")
    for label, value, ok in checks:
        print(f"| {label} | {value} | paper's protocol | {'yes' if ok else '**no**'} |")
    print()
    print("The same figures for every iiwa environment (ours / paper):\n")
    print("| env | Dijkstra-H success, random | Dijkstra-H path time ratio, random | "
          "Dijkstra-H w. BT success, hard | SIPP decisions per problem, random / hard |")
    print("|---|---|---|---|---|")
    for e in ["kuka4", "kuka5", "kuka7", "kuka3arms"]:
        r, h = load(d, e), load(d, f"{e}-hard")
        if r is None or h is None:
            continue
        a, b = r["planners"]["dijkstra-h"], h["planners"]["dijkstra-h-bt"]
        print(f"| {e} | {pct(a['success_rate'])} / {PAPER_SUCCESS[('dijkstra-h', '')][e]}% | "
              f"{pct(a['path_time_ratio'])} / {PAPER_RATIO[('dijkstra-h', '')][e]}% | "
              f"{pct(b['success_rate'])} / {PAPER_SUCCESS[('dijkstra-h-bt', '-hard')][e]}% | "
              f"{num(r['planners']['sipp'].get('decisions'))} / {num(h['planners']['sipp'].get('decisions'))} |")
    print()


def ablations(d):
    """The paper's ablations on 2arms (files 2arms[-hard]-ablation-VARIANT.json)."""
    found = {}
    for suffix in ["", "-hard"]:
        for v in VARIANTS:
            r = load(d, f"2arms{suffix}-ablation-{v}")
            if r is not None:
                # older reports evaluated the full network as gnn-te-bc
                name = "gnn-te-bc" if "gnn-te-bc" in r["planners"] else "gnn-te"
                found[(v, suffix)] = (r["planners"][name], r["planners"]["sipp"])
    if not found:
        return
    print("### Ablations on 2arms (the shipped network, one part taken out, all by the short recipe; `full` is 2arms-full)\n")
    print("| variant | success random | success hard | path time ratio random | path time ratio hard | "
          "edge checks random | collision checks random (SIPP's) |")
    print("|---|---|---|---|---|---|---|")
    for v in VARIANTS:
        r, h = found.get((v, "")), found.get((v, "-hard"))
        cell = lambda x, f: "–" if x is None else f(x)
        print(f"| {v} | {cell(r, lambda x: pct(x[0]['success_rate']))} | {cell(h, lambda x: pct(x[0]['success_rate']))} | "
              f"{cell(r, lambda x: pct(x[0]['path_time_ratio']))} | {cell(h, lambda x: pct(x[0]['path_time_ratio']))} | "
              f"{cell(r, lambda x: num(x[0]['edge_checks']))} | "
              f"{cell(r, lambda x: num(x[0]['collision_checks']) + ' (' + num(x[1]['collision_checks'], 0) + ')')} |")
    # the paper's claim: the full network above every ablation
    for suffix, label in (("", "random"), ("-hard", "hard")):
        full = found.get(("full", suffix))
        rest = [(v, found.get((v, suffix))) for v in VARIANTS if v != "full"]
        if full is None or any(x is None for _, x in rest):
            continue
        below = [v for v, x in rest if x[0]["success_rate"] >= full[0]["success_rate"]]
        verdict = "yes" if not below else "no: " + ", ".join(below) + " at or above it"
        print(f"\nThe full network above every ablation in success, {label} problems: {verdict}.")
    print()


HORIZONS = [1000, 400, 200]


def horizons(d):
    """GNN-TE's success and path time ratio on random problems if plans longer than a time
    horizon failed (files ENV.runs.json): the paper counts a success "given a limited time
    horizon" and does not say which."""
    rows = []
    for e in ENVS:
        r = load(d, f"{e}.runs")
        if r is None or "gnn-te" not in r["planners"]:
            continue
        runs = r["runs"][r["planners"].index("gnn-te")]
        plans = [(run["duration"], best, run["stats"]["paper_checks"])
                 for run, best in zip(runs, r["optimal"]) if run["success"] and best]
        cells = []
        for h in [None] + HORIZONS:
            kept = [(a / b, c) for a, b, c in plans if h is None or a <= h]
            mean = sum(x for x, _ in kept) / len(kept) if kept else None
            unit = sum(c for _, c in kept) / len(kept) if kept else None
            cells.append(f"{pct(len(kept) / len(runs))} / {pct(mean)} / {num(unit)}")
        median = statistics.median(a / b for a, b, _ in plans) if plans else None
        longest = max((a for a, _, _ in plans), default=None)
        rows.append((e, cells, median, longest))
    if not rows:
        return
    print("### GNN-TE's path time ratio under a time horizon (random problems)\n")
    print("Success / mean path time ratio / mean edge attempts in the paper's unit (over GNN-TE's "
          "own successes) if plans longer than H steps counted as failures (the paper's \"limited "
          "time horizon\", whose length it does not give); the median ratio and the longest plan "
          "without a horizon.\n")
    print("| env | no horizon | " + " | ".join(f"H = {h}" for h in HORIZONS) +
          " | median ratio | longest plan (steps) |")
    print("|---|---|" + "---|" * len(HORIZONS) + "---|---|")
    for e, cells, median, longest in rows:
        ref = (f" (paper {PAPER_SUCCESS[('gnn-te', '')][e]}% / {PAPER_RATIO[('gnn-te', '')][e]}% / "
               f"{PAPER_CHECKS[('gnn-te', '')][e]})")
        print(f"| {e}{ref} | " + " | ".join(cells) + f" | {pct(median)} | {num(longest, 0)} |")
    print()


def learned_targets(d, bounds=None):
    """Issue 17's targets for GNN-TE in every environment, each marked met or not: success on
    random and hard sets at least the paper's; on random sets a path time ratio (own successes)
    and edge attempts in the paper's unit (every planner's common successes) at most the
    paper's. With `bounds` (benches/wait_rule_bound.sh's folder) a missed success target shows
    the one-wait ceiling, the most `brute-force-waits` solves on the set's roadmaps."""
    rows = []
    for e in ENVS:
        r, h = load(d, e), load(d, f"{e}-hard")
        if r is None or h is None or "gnn-te" not in r["planners"]:
            continue
        g, gh = r["planners"]["gnn-te"], h["planners"]["gnn-te"]
        cells = [
            (100 * g["success_rate"], PAPER_SUCCESS[("gnn-te", "")][e], True, "%",
             ceiling(bounds, e)),
            (100 * gh["success_rate"], PAPER_SUCCESS[("gnn-te", "-hard")][e], True, "%",
             ceiling(bounds, f"{e}-hard")),
            (None if g["path_time_ratio"] is None else 100 * g["path_time_ratio"],
             PAPER_RATIO[("gnn-te", "")][e], False, "%", None),
            (g.get("paper_checks"), PAPER_CHECKS[("gnn-te", "")][e], False, "", None),
        ]
        rows.append((e, cells))
    if not rows:
        return
    print("### The learned planner's targets (GNN-TE against the paper's GNN-TE)\n")
    print("Every figure is GNN-TE under the paper's protocol (one plan on the problem's roadmap, "
          "the paper's wait rule).\n")
    print("| env | success, random | success, hard | path time ratio, random | "
          "paper's unit, random (common successes) | targets met |")
    print("|---|---|---|---|---|---|")
    total = met_all = beyond = 0
    for e, cells in rows:
        out, met = [], 0
        for ours, ref, higher, unit, cap in cells:
            ok = ours is not None and (ours >= ref if higher else ours <= ref)
            met += ok
            if ours is None:
                mark = "–"
            elif ok:
                mark = "met"
            else:
                gap = abs(ref - ours)
                mark = f"**missed by {gap:.{1 if gap >= 0.1 else 2}f}**"
                if cap is not None and cap < ref:
                    beyond += 1
                    mark += f" (one-wait ceiling {cap:.1f}%)"
            out.append(f"{num(ours)}{unit} / {ref}{unit}: {mark}")
        total, met_all = total + len(cells), met_all + met
        print(f"| {e} | " + " | ".join(out) + f" | {met} of {len(cells)} |")
    print()
    if bounds is not None:
        print(f"{met_all} of {total} met; of the {total - met_all} missed, {beyond} lie above "
              "the one-wait ceiling (what `brute-force-waits` solves with at most one wait in a "
              "row on the set's roadmaps: no planner under the paper's rule reaches them without "
              f"growing the roadmap), {total - met_all - beyond} below it.\n")


def ceiling(bounds, name):
    """Percent of set `name` that `brute-force-waits` solves in `bounds`, or None."""
    if bounds is None:
        return None
    b = load(bounds, name)
    if b is None or "brute-force-waits" not in b["planners"]:
        return None
    return 100 * b["planners"]["brute-force-waits"]["success_rate"]


HEADER = """# The paper's tables, measured (generated)

Written by `python3 benches/results_table.py target/paper-tables target/wait-rule-bound >
docs/results-tables.md` from what `benches/paper_tables.sh` and `benches/wait_rule_bound.sh`
measure; how the sets were drawn and run, and what the tables say, is
[results.md](results.md). Do not edit by hand.
"""


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "target/paper-tables"
    bounds = sys.argv[2] if len(sys.argv) > 2 else None
    reference = sys.argv[3] if len(sys.argv) > 3 else None
    print(HEADER)
    targets(d, bounds, reference)
    learned_targets(d, bounds)
    side_by_side(d)
    pairs(d)
    horizons(d)
    ablations(d)
    table(d, "", "Random problems")
    table(d, "-hard", "Hard problems (Dijkstra-H fails, SIPP solves)")


if __name__ == "__main__":
    main()

"""Issue #17: what GNN-TE does in its longest plans (the tail that lifts its mean path time ratio).

For every problem of a set that GNN-TE (the shipped model, the dead-end retry on) solves with a
plan longer than MIN_STEPS steps, prints the optimum, the plan's length, how many of its
waypoints are neighbours of the goal, and at which waypoints the edge into the goal was free
(the plan cut there plus that edge passes `dynaplan.validate` on the problem's own roadmap:
after the dead-end retry's added samples nothing is found free), with the earliest arrival one
of them would have given.

    target/py-venv/bin/python benches/long_plans.py target/paper-tables/kuka7.dps [--min-steps 1000]
"""

import argparse

import dynaplan


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("set")
    ap.add_argument("--min-steps", type=int, default=1000)
    ap.add_argument("--planner", default="gnn-te")
    a = ap.parse_args()
    problems = dynaplan.ProblemSet.read(a.set).problems()
    print("| problem | optimum | plan (steps) | waypoints | next to the goal | free edges into the goal at waypoints | earliest arrival through one |")
    print("|---|---|---|---|---|---|---|")
    for i, p in enumerate(problems):
        plan = dynaplan.plan(p, a.planner)
        if not plan.success:
            continue
        w = [(int(v), int(t)) for v, t in plan.waypoints()]
        if w[-1][1] <= a.min_steps:
            continue
        goal, n = p.goal, len(p.vertices())
        steps = {(int(u), int(v)): int(s) for (u, v), s in zip(p.edges(), p.edge_steps())}
        beside = sum(1 for v, _ in w if (v, goal) in steps)
        free = []
        for k, (v, t) in enumerate(w[:-1]):
            # waypoints on samples the dead-end retry added are not in the problem's roadmap
            if v >= n or (v, goal) not in steps:
                continue
            arrival = t + steps[(v, goal)]
            try:
                dynaplan.validate(p, w[: k + 1] + [(goal, arrival)])
            except Exception:
                continue
            free.append((k, arrival))
        earliest = min((t for _, t in free), default=None)
        print(f"| {i} | {p.optimal_arrival} | {w[-1][1]} | {len(w)} | {beside} | "
              f"{', '.join(str(k) for k, _ in free)} | {earliest} |")


if __name__ == "__main__":
    main()

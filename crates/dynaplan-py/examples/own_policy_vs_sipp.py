"""Your own planner against SIPP through the validator: a stub policy written in Python (greedy
by distance to the goal, blind to the obstacles) plans each problem from the arrays the bindings
give; dynaplan's validator judges its plans, and SIPP's optimum is the yardstick.

    python crates/dynaplan-py/examples/own_policy_vs_sipp.py [COUNT] [SEED]
"""

import sys
from collections import defaultdict

import numpy as np

import dynaplan


def greedy_policy(problem, max_moves=200):
    """Walks from the start to the unvisited neighbour nearest the goal until it arrives."""
    vertices, edges, steps = problem.vertices(), problem.edges(), problem.edge_steps()
    neighbours = defaultdict(list)
    for (a, b), s in zip(edges.tolist(), steps.tolist()):
        if a != b:
            neighbours[a].append((b, s))
    goal = vertices[problem.goal]
    here, t = problem.start, problem.start_time
    path, seen = [(here, t)], {here}
    while here != problem.goal and len(path) <= max_moves:
        options = [(np.linalg.norm(vertices[b] - goal), b, s) for b, s in neighbours[here] if b not in seen]
        if not options:
            return None  # a dead end
        _, here, s = min(options)
        t += s
        seen.add(here)
        path.append((here, t))
    return path if here == problem.goal else None


def main():
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 1
    problems = dynaplan.generate("2arms", count=count, seed=seed, vertices=300, k=20)
    sipp = dynaplan.Planner("sipp").plan_many(problems.problems())
    valid, ratios, reasons = 0, [], defaultdict(int)
    for problem, optimum in zip(problems.problems(), sipp):
        path = greedy_policy(problem)
        if path is None:
            reasons["dead end"] += 1
            continue
        try:
            dynaplan.validate(problem, path)
        except dynaplan.InvalidPlanError as e:
            reasons[str(e).split(" between ")[0].split(" at ")[0]] += 1
            continue
        valid += 1
        ratios.append((path[-1][1] - problem.start_time) / (optimum.arrival - problem.start_time))
    print(f"greedy policy: {valid} of {count} plans valid", end="")
    if ratios:
        print(f", arriving at {100 * np.mean(ratios):.1f}% of SIPP's optimal time on those")
    else:
        print()
    for reason, n in sorted(reasons.items(), key=lambda x: -x[1]):
        print(f"  {n} × {reason}")
    print(f"SIPP: {sum(p.success for p in sipp)} of {count} (optimal by construction)")


if __name__ == "__main__":
    main()

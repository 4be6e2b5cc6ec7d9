#!/usr/bin/env python3
"""Where our kuka7 problems differ from the ones pybullet draws: the authors' recipe run stage
by stage under several collision rules, with the same random numbers, next to our generator.

    python3 benches/generator_stages.py [--count 200] [--seed 5] [--rules hull-contact,capsule-exact]
        [--ours N] [--out target/generator-stages] [--bin target/release/dynaplan]

Needs pybullet and numpy (`pip install pybullet numpy`). Every draw i of a rule uses the numpy
generator seeded with (seed, i), so two rules draw the same numbers until one of their verdicts
differs: the first stage at which the two draws part is that draw's first difference. The rules
(benches/reference_problems.py) are the authors' `hull-contact` (pybullet's contact points
between the convex hulls of its iiwa meshes) and the parts it is made of: `hull-exact` (the same
hulls, a closest-point distance below zero), `capsule-contact` and `capsule-exact`
(dynaplan's fitted capsules, model_capsules.urdf, which the kuka7 preset collides). Each drawn
problem is then judged by dynaplan in the world that decides contact as its draw did
(reference_problems.world_rule: hull-contact is the kuka7 preset's rule), in the paper's
discrete time model: SIPP-solvable, and Dijkstra-H's verdict on the SIPP-solvable ones.

`--ours N` adds our own generator (`dynaplan generate --env kuka7`, N problems, seed SEED;
`--ours-env kuka7-capsules` its fast variant): its random numbers are not numpy's, so it is
compared by the distributions of the same stages, read off its first 200 problems in pybullet
under `--ours-rule` (default hull-contact, the rule the kuka7 preset computes), and by
dynaplan's verdicts on all of them.

Prints one markdown table of the stages (docs/environments.md quotes it) and, for every pair of
rules, where their coupled draws first part; writes each set (`RULE.dps`) and its runs under
--out.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile

import numpy as np
import pybullet as p

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference_problems as ref  # noqa: E402

# how many of our generator's problems are read back into stage records (all are judged)
STATS = 200
STAGES = ["base", "source", "start", "obstacle_end", "goal", "cuboid_tries", "samples_rejected"]


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def draw_rule(rule, count, seed):
    """COUNT draws under `rule`: one stage record per draw, and the problem JSON of the ones
    that completed."""
    p.resetSimulation()
    urdf = ref.arm_urdf(rule)
    ego = p.loadURDF(urdf, [0, 0, 0], useFixedBase=True)
    touching = ref.Touching(rule)
    records = []
    for i in range(count):
        rng = np.random.default_rng([seed, i])
        stages = {}
        drawn = ref.draw(rng, urdf, ego, touching, stages)
        stages["problem"] = None if drawn is None else ref.problem_json(i, seed, drawn, rule)
        records.append(stages)
        print(f"\r{rule}: {i + 1}/{count} drawn", end="", file=sys.stderr)
    print(file=sys.stderr)
    return records


def judge(records, out, name, binary):
    """SIPP and Dijkstra-H (discrete time, the world each problem names) on the completed draws."""
    done = [r for r in records if r["problem"] is not None]
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for k, r in enumerate(done):
            path = os.path.join(tmp, f"{k:05}.json")
            with open(path, "w") as f:
                json.dump(r["problem"], f)
            paths.append(path)
        set_file = os.path.join(out, f"{name}.dps")
        run([binary, "import", *paths, "--out", set_file])
    verdicts(done, set_file, os.path.join(out, f"{name}.runs.json"), binary)


def verdicts(records, set_file, runs_file, binary):
    """SIPP's and Dijkstra-H's verdicts on the problems of `set_file`, one per record."""
    run([binary, "eval", "--problems", set_file, "--planners", "sipp,dijkstra-h",
         "--time-model", "discrete", "--quiet", "--runs", runs_file])
    with open(runs_file) as f:
        sipp, dijkstra = json.load(f)["runs"]
    for r, s, d in zip(records, sipp, dijkstra):
        r["sipp"], r["dijkstra_h"] = s["success"], d["success"]


def ours(env, rule, count, seed, out, binary):
    """Our generator's problems of preset `env`, the first STATS of them read back into stage
    records in pybullet under `rule` (the one the preset computes), all judged by dynaplan."""
    set_file = os.path.join(out, f"ours-{env}.dps")
    run([binary, "generate", "--env", env, "--count", str(count), "--seed", str(seed),
         "--time-model", "discrete", "--out", set_file, "--quiet"])
    p.resetSimulation()
    urdf = ref.arm_urdf(rule)
    ego = p.loadURDF(urdf, [0, 0, 0], useFixedBase=True)
    touching = ref.Touching(rule)
    records = []
    for i in range(min(count, STATS)):
        problem = json.loads(run([binary, "export", "--problems", set_file, "--index", str(i),
                                  "--json"]))
        world = problem["world"]
        (obstacle,) = world["obstacles"]
        base = obstacle["base"]
        xyz = base["xyz"]
        quat = base.get("quat_xyzw") or p.getQuaternionFromEuler(base["rpy"])
        obs = p.loadURDF(urdf, xyz, quat, useFixedBase=True)
        bodies = [obs]
        try:
            trajectory = np.array(obstacle["trajectory"])
            vertices = problem["roadmap"]["vertices"]
            start, goal = np.array(vertices[problem["start"]]), np.array(vertices[problem["goal"]])
            ref.set_q(ego, start)
            ref.set_q(obs, trajectory[0])
            yaw = p.getEulerFromQuaternion(quat)[2]
            record = {"base": [xyz[0], xyz[1], yaw], "start": start.tolist(),
                      "ee_gap": float(np.linalg.norm(ref.link7(ego) - ref.link7(obs))),
                      "goal": goal.tolist(), "source": trajectory[0].tolist(),
                      "obstacle_end": trajectory[-1].tolist()}
            for c in world["cuboids"]:
                shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=c["half_extents"])
                bodies.append(p.createMultiBody(0, shape, basePosition=c["center"]))
            record["cuboid_tries"] = [0] * (len(bodies) - 1)
            # the rejection rate of fresh samples in the world the roadmap was drawn in
            ref.set_q(obs, trajectory[-1])
            rng = np.random.default_rng([seed, i])
            rejected, kept = 0, 0
            while kept < 1000:
                q = rng.uniform(0, math.pi, 7)
                ref.set_q(ego, q)
                if any(touching(ego, b) for b in bodies):
                    rejected += 1
                else:
                    kept += 1
            record["samples_rejected"] = rejected
        finally:
            for b in bodies:
                p.removeBody(b)
        records.append(record)
        print(f"\rours: {i + 1}/{min(count, STATS)} read", end="", file=sys.stderr)
    print(file=sys.stderr)
    records += [{} for _ in range(count - len(records))]
    verdicts(records, set_file, os.path.join(out, f"ours-{env}.runs.json"), binary)
    return records


def mean_sd(values):
    values = [v for v in values if v is not None]
    if not values:
        return "–"
    m = statistics.fmean(values)
    se = statistics.stdev(values) / math.sqrt(len(values)) if len(values) > 1 else 0.0
    return f"{m:.3f} ± {se:.3f}"


def percent(hits, n):
    return f"{100 * hits / n:.1f}% ({hits}/{n})" if n else "–"


def summary(records, coupled):
    """The stage rows of one set of records."""
    n = len(records)
    done = [r for r in records if "samples_rejected" in r]
    judged_all = [r for r in records if "sipp" in r]
    rows = {}
    if coupled:
        failed = {s: sum(r.get("failed") == s for r in records) for s in ("start", "goal")}
        rows["draws failed: no free start / no free goal"] = (
            f"{percent(failed['start'], n)} / {percent(failed['goal'], n)}")
        rows["start: tries before the accepted one"] = mean_sd([r.get("start_try") for r in done])
        rows["goal: tries before the accepted one"] = mean_sd([r.get("goal_try") for r in done])
    gaps = sorted(r["ee_gap"] for r in done)
    rows["start: end-effector gap to the obstacle's (median, m)"] = (
        f"{statistics.median(gaps):.3f}" if gaps else "–")
    rows["start: end effectors within 0.1 m"] = percent(sum(g < 0.1 for g in gaps), len(gaps))
    rows["cuboids kept per problem"] = mean_sd(
        [sum(t is not None for t in r["cuboid_tries"]) for r in done])
    rows["roadmap samples rejected per 1000 kept"] = mean_sd(
        [r["samples_rejected"] for r in done])
    judged = judged_all
    solvable = [r for r in judged if r["sipp"]]
    if coupled:
        rows["SIPP-solvable (dynaplan, the draw's rule)"] = percent(len(solvable), len(judged))
    rows["Dijkstra-H on the SIPP-solvable ones"] = percent(
        sum(r["dijkstra_h"] for r in solvable), len(solvable))
    return rows


def close(a, b, tol=1e-9):
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(close(x, y, tol) for x, y in zip(a, b))
    if a is None or b is None:
        return a is b
    return abs(a - b) <= tol


def first_difference(a, b):
    """The first stage at which two coupled draws part (None: they never do)."""
    for stage in STAGES:
        if stage not in a or stage not in b:
            if stage in a or stage in b or a.get("failed") != b.get("failed"):
                return stage
            return None
        if not close(a[stage], b[stage]):
            return stage
    for verdict in ("sipp", "dijkstra_h"):
        if a.get(verdict) != b.get(verdict):
            return verdict
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=200)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--rules", default="hull-contact,capsule-exact")
    ap.add_argument("--ours", type=int, default=0, metavar="N",
                    help="add N problems of our generator (same seed)")
    ap.add_argument("--ours-env", default="kuka7",
                    help="our preset (default kuka7; kuka7-capsules: the fast variant)")
    ap.add_argument("--ours-rule", choices=ref.COLLISION_RULES, default="hull-contact",
                    help="the pybullet rule that preset computes, for its stage records")
    ap.add_argument("--out", default=os.path.join(ref.ROOT, "target/generator-stages"))
    ap.add_argument("--bin", default=os.path.join(ref.ROOT, "target/release/dynaplan"))
    args = ap.parse_args()
    rules = args.rules.split(",")
    for r in rules:
        if r not in ref.COLLISION_RULES:
            ap.error(f"unknown rule {r!r} (known: {', '.join(ref.COLLISION_RULES)})")
    os.makedirs(args.out, exist_ok=True)
    p.connect(p.DIRECT)
    sets = {}
    for rule in rules:
        records = draw_rule(rule, args.count, args.seed)
        judge(records, args.out, rule, args.bin)
        with open(os.path.join(args.out, f"{rule}.stages.json"), "w") as f:
            json.dump([{k: v for k, v in r.items() if k != "problem"} for r in records], f)
        sets[rule] = summary(records, coupled=True), records
    if args.ours:
        records = ours(args.ours_env, args.ours_rule, args.ours, args.seed, args.out, args.bin)
        sets[f"ours (dynaplan generate --env {args.ours_env})"] = (
            summary(records, coupled=False), records)

    names = list(sets)
    rows = list(dict.fromkeys(k for s, _ in sets.values() for k in s))
    print(f"| stage ({args.count} draws, seed {args.seed}) | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(names))
    for row in rows:
        print(f"| {row} | " + " | ".join(sets[n][0].get(row, "–") for n in names) + " |")
    for i, a in enumerate(rules):
        for b in rules[i + 1:]:
            parts = [first_difference(x, y) for x, y in zip(sets[a][1], sets[b][1])]
            counted = {s: parts.count(s) for s in STAGES + ["sipp", "dijkstra_h"] if parts.count(s)}
            print(f"\n{a} against {b}: the first stage where the coupled draws part: "
                  + ", ".join(f"{s} {n}" for s, n in counted.items())
                  + f"; never {parts.count(None)} of {len(parts)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""Draws kuka7 problems the way the GNN-TE authors' generator does, in pybullet, as a dynaplan
problem set: the calibration our own workspace-ik generator is compared with.

    python3 benches/reference_problems.py --count 100 --seed 1 --out ref-kuka7.dps [--hard]
    target/release/dynaplan eval --problems ref-kuka7.dps --planners sipp,dijkstra-h

Needs pybullet and numpy (`pip install pybullet numpy`). Written from the recipe in
shared/reference/reference-facts.md ("iiwa problem generation"): pybullet's
calculateInverseKinematics for lbr_iiwa_link_7 without joint limits, seeded with the arm's
current joint state; collision is pybullet contact between the convex hulls of pybullet's
kuka_iiwa meshes; the roadmap is 1000 samples uniform in [0, pi]^7 rejected against the cuboids
and the obstacle's last pose, k = 50. The configurations it draws may leave the iiwa's joint
limits, as the reference's do. Problems are written as JSON (`dynaplan export`'s format) and
joined with `dynaplan import`; problems SIPP cannot solve are dropped (`dynaplan eval --planners
sipp` decides), as the reference drops them, and drawing goes on until COUNT remain. With
`--hard` only problems Dijkstra-H fails are kept too (the paper's hard sets).
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
import pybullet as p
import pybullet_data

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
L = 39 / 19


def set_q(body, q):
    for j, v in enumerate(q):
        p.resetJointState(body, j, float(v))


def link7(body):
    return np.array(p.getLinkState(body, 6, computeForwardKinematics=True)[4])


def ik(body, target):
    return np.array(p.calculateInverseKinematics(body, 6, [float(v) for v in target]))


# How two bodies are judged touching. The authors' rule is "hull-contact": pybullet's contact
# points between the convex hulls of its kuka_iiwa meshes after performCollisionDetection,
# which also reports pairs a few millimetres apart. The others isolate its two parts: the
# shapes (hulls or dynaplan's fitted capsules, model_capsules.urdf read by pybullet) and the
# rule (contact points, or an exact closest-point distance below zero).
COLLISION_RULES = ("hull-contact", "hull-exact", "capsule-contact", "capsule-exact")


def arm_urdf(rule):
    """The iiwa file pybullet loads for `rule`."""
    if rule.startswith("capsule"):
        return os.path.join(ROOT, "fixtures/robots/kuka_iiwa/model_capsules.urdf")
    return os.path.join(pybullet_data.getDataPath(), "kuka_iiwa/model.urdf")


class Touching:
    """`touching(a, b)` under one collision rule, counting the checks it answers."""

    def __init__(self, rule):
        self.contact = rule.endswith("contact")
        self.checks = 0

    def __call__(self, a, b):
        self.checks += 1
        if self.contact:
            p.performCollisionDetection()
            return len(p.getContactPoints(a, b)) > 0
        return any(pt[8] < 0.0 for pt in p.getClosestPoints(a, b, 0.0))


def draw(rng, urdf, ego, touching, stages=None):
    """One draw: (obstacle base, trajectory, start, goal, cuboids, samples) or None.

    `stages`, a dict, receives what each stage decided (the stage-by-stage comparison of
    benches/generator_stages.py reads it): "failed" names the stage a failed draw stopped at.
    """
    stages = {} if stages is None else stages
    while True:
        r = rng.uniform(0.5, 0.55)
        a = rng.uniform(-math.pi / 2, math.pi / 2)
        bx, by = r * math.cos(a), r * math.sin(a)
        if by > 0.01:
            break
    yaw = a - 3 * math.pi / 2
    stages["base"] = [bx, by, yaw]
    quat = p.getQuaternionFromEuler([0, 0, yaw])
    obs = p.loadURDF(urdf, [bx, by, 0], quat, useFixedBase=True)
    bodies = [obs]
    try:
        set_q(ego, np.zeros(7))
        xo = rng.uniform() * bx / 4 + bx / 2
        yo = (bx / by) * (xo - bx / 2) + by / 2
        zo = rng.choice([1.0, -1.0, 0.5, -0.5])
        source = ik(obs, [xo, yo, zo])
        stages["source"] = source.tolist()
        set_q(obs, source)
        start = None
        for attempt in range(100):
            q = ik(ego, np.array([xo, yo, zo]) + rng.uniform(-0.1, 0.1, 3))
            set_q(ego, q)
            if not touching(ego, obs):
                start = q
                stages["start_try"] = attempt
                break
        if start is None:
            stages["failed"] = "start"
            return None
        stages["start"] = start.tolist()
        stages["ee_gap"] = float(np.linalg.norm(link7(ego) - link7(obs)))
        e = link7(obs)
        qs = ik(obs, [e[0], e[1], 1.0 if e[2] < 0.3 else -1.0]) + rng.uniform(-0.01, 0.01, 7)
        end = source + L * (qs - source) / np.linalg.norm(qs - source)
        stages["obstacle_end"] = end.tolist()
        trajectory = np.linspace(source, end, 40)
        set_q(obs, end)
        e = link7(ego)
        dest = np.array([e[0], e[1], 1.0 if e[2] < 0.4 else -1.0])
        goal = None
        for attempt in range(100):
            dest = dest + rng.uniform(-0.2, 0.2, 3)
            set_q(ego, start)
            qs = ik(ego, dest)
            g = start + L * (qs - start) / np.linalg.norm(qs - start)
            set_q(ego, g)
            if not touching(ego, obs):
                goal = g
                stages["goal_try"] = attempt
                break
        if goal is None:
            stages["failed"] = "goal"
            return None
        stages["goal"] = goal.tolist()
        cuboids = []
        tries = []
        for _ in range(rng.integers(2, 5)):
            for attempt in range(100):
                half = rng.uniform(0.1, 0.2, 3)
                centre = rng.uniform(-0.5, 0.6, 3)
                shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half.tolist())
                box = p.createMultiBody(0, shape, basePosition=centre.tolist())
                clear = True
                set_q(ego, start)
                set_q(obs, source)
                clear &= not touching(ego, box) and not touching(obs, box)
                set_q(ego, goal)
                clear &= not touching(ego, box)
                for q in trajectory:
                    if not clear:
                        break
                    set_q(obs, q)
                    clear &= not touching(obs, box)
                if clear:
                    bodies.append(box)
                    cuboids.append((centre, half))
                    tries.append(attempt)
                    break
                p.removeBody(box)
            else:
                tries.append(None)
        stages["cuboid_tries"] = tries
        set_q(obs, trajectory[-1])
        samples = []
        rejected = 0
        while len(samples) < 1000:
            q = rng.uniform(0, math.pi, 7)
            set_q(ego, q)
            if not any(touching(ego, b) for b in bodies):
                samples.append(q)
            else:
                rejected += 1
        stages["samples_rejected"] = rejected
        return (bx, by, yaw), trajectory, start, goal, cuboids, samples
    finally:
        for b in bodies:
            p.removeBody(b)


def world_rule(rule):
    """The arm file and collision settings of the dynaplan world that judges a problem drawn
    under `rule` the way the draw did: the kuka7 preset's (pybullet's hulls, contact within
    4 mm, static pairs untested) for hull-contact, its capsule variant's for capsule-contact,
    exact contact between every pair for the -exact rules."""
    urdf = ("@fixtures/robots/kuka_iiwa/model_capsules.urdf" if rule.startswith("capsule")
            else "@fixtures/robots/kuka_iiwa/model.urdf")
    contact = rule.endswith("contact")
    settings = {"contact_distance": 0.004 if rule == "hull-contact" else 0.0,
                "ignore_static_pairs": contact}
    return urdf, settings


def problem_json(index, seed, drawn, rule="hull-contact"):
    (bx, by, yaw), trajectory, start, goal, cuboids, samples = drawn
    urdf, settings = world_rule(rule)
    return {
        "env": "kuka7", "seed": seed, "attempt": index,
        "world": {
            # the reference passes no joint limits to its IK and samples [0, pi]^7: its
            # configurations may leave the iiwa's limits, so the arms here ignore them (as the
            # kuka presets do)
            "ego": {"urdf": urdf, "ignore_limits": True},
            "ego_base": {"xyz": [0, 0, 0], "rpy": [0, 0, 0]},
            "obstacles": [{
                "arm": {"urdf": urdf, "ignore_limits": True},
                "base": {"xyz": [bx, by, 0.0], "rpy": [0, 0, yaw]},
                "trajectory": trajectory.tolist(),
            }],
            "cuboids": [{"center": c.tolist(), "half_extents": h.tolist(), "rpy": [0, 0, 0]}
                        for c, h in cuboids],
            "horizon": 40, "speed": 1 / 19, "self_collision": False,
            # the paper's time model: collisions checked at the integer steps
            "time_model": "discrete",
            **settings,
        },
        "roadmap": {"vertices": [start.tolist(), goal.tolist()] + [s.tolist() for s in samples],
                    "connection": {"kind": "knn", "k": 50},
                    # where the samples were drawn (and where a dead-end retry draws more)
                    "sample_box": [[0.0, math.pi]] * 7},
        "start": 0, "goal": 1, "start_time": 0,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", required=True)
    ap.add_argument("--hard", action="store_true", help="keep only problems Dijkstra-H fails")
    ap.add_argument("--collision", choices=COLLISION_RULES, default="hull-contact",
                    help="how the draw judges contact (the authors': hull-contact)")
    ap.add_argument("--bin", default=os.path.join(ROOT, "target/release/dynaplan"))
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    p.connect(p.DIRECT)
    urdf = arm_urdf(args.collision)
    touching = Touching(args.collision)
    ego = p.loadURDF(urdf, [0, 0, 0], useFixedBase=True)
    with tempfile.TemporaryDirectory() as tmp:
        kept, drawn = [], 0
        while len(kept) < args.count:
            batch = []
            # the reference keeps about two draws in three (and one in thirty for hard sets)
            while len(batch) < (30 if args.hard else 2) * (args.count - len(kept)):
                problem = draw(rng, urdf, ego, touching)
                if problem is None:
                    continue
                path = os.path.join(tmp, f"{drawn:05}.json")
                with open(path, "w") as f:
                    json.dump(problem_json(drawn, args.seed, problem, args.collision), f)
                batch.append(path)
                drawn += 1
            # keep what SIPP solves
            batch_set = os.path.join(tmp, "batch.dps")
            runs = os.path.join(tmp, "runs.json")
            subprocess.run([args.bin, "import", *batch, "--out", batch_set], check=True,
                           capture_output=True)
            planners = "sipp,dijkstra-h" if args.hard else "sipp"
            subprocess.run([args.bin, "eval", "--problems", batch_set, "--planners", planners,
                            "--quiet", "--runs", runs], check=True, capture_output=True)
            with open(runs) as f:
                outcome = json.load(f)["runs"]
            solved = [r["success"] for r in outcome[0]]
            if args.hard:
                solved = [s and not d["success"] for s, d in zip(solved, outcome[1])]
            kept += [path for path, ok in zip(batch, solved) if ok]
            print(f"\r{min(len(kept), args.count)}/{args.count} kept of {drawn} drawn",
                  end="", file=sys.stderr)
        print(file=sys.stderr)
        subprocess.run([args.bin, "import", *kept[:args.count], "--out", args.out], check=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
"""dynaplan's iiwa against pybullet, the simulator the GNN-TE authors' code collides with.

    python3 benches/pybullet_check.py [--pairs 2000] [--seed 1] [--bin target/release/dynaplan]

Needs pybullet and numpy (`pip install pybullet numpy`); nothing of dynaplan's build or tests
depends on it. Three checks:

1. Forward kinematics: the world position of every link frame of pybullet_data's
   kuka_iiwa/model.urdf at random configurations, from pybullet and from `dynaplan robot
   inspect` on dynaplan's models (fixtures/robots/kuka_iiwa/model.urdf, pybullet's own file,
   and fixtures/robots/iiwa_description/urdf/iiwa7.urdf, dynaplan's earlier capsule model).
2. Inverse kinematics: `dynaplan robot ik --pybullet` against pybullet's
   calculateInverseKinematics (default arguments) for random targets and seeds.
3. Collision: arm–arm placements drawn as the kuka7 preset draws them (the ego at the origin,
   the obstacle base at radius U[0.5, 0.55), angle U[-pi/2, pi/2) redrawn until y > 0.01, yaw
   angle + pi/2; both configurations uniform in [0, pi] within the joint limits). pybullet
   answers with getClosestPoints at distance 0 between the two arms (convex hulls of the STL
   meshes, as its URDF importer makes them); dynaplan with `dynaplan robot distance --pairs`
   for each collision model. Prints the agreement of every model with pybullet.
4. pybullet's contact test, the one the GNN-TE authors' code uses (getContactPoints after
   performCollisionDetection), on the same placements: how often it reports contact at each
   distance (dynaplan's hull distance), which is where the kuka presets' contact distance
   (dynaplan_robot::PYBULLET_CONTACT_DISTANCE, 4 mm) comes from, and the agreement of the
   presets' rule (hulls, contact under 4 mm) and of the fast variant's (capsules, exact) with it.
5. Static pairs: a cuboid (a static body) through the iiwa's fixed base link, and one through
   its first moving link: which of them pybullet's contact test reports (it never pairs two
   static bodies, so the kuka presets leave such pairs untested, `ignore_static_pairs`).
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
MODELS = {
    "pybullet meshes (fixtures/robots/kuka_iiwa/model.urdf)": "fixtures/robots/kuka_iiwa/model.urdf",
    "capsules (fixtures/robots/kuka_iiwa/model_capsules.urdf)": "fixtures/robots/kuka_iiwa/model_capsules.urdf",
    "old capsules (fixtures/robots/iiwa_description/urdf/iiwa7.urdf)": "fixtures/robots/iiwa_description/urdf/iiwa7.urdf",
}


def quat_z(yaw):
    return [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]


def sample_base(rng):
    while True:
        r = rng.uniform(0.5, 0.55)
        a = rng.uniform(-math.pi / 2, math.pi / 2)
        x, y = r * math.cos(a), r * math.sin(a)
        if y > 0.01:
            return [x, y, 0.0] + quat_z(a + math.pi / 2)


def place_base(body, pose):
    """Puts the URDF root link frame of `body` at `pose` (x y z qx qy qz qw).

    resetBasePositionAndOrientation places the base's centre of mass, not its link frame
    (loadURDF's basePosition is the link frame), so the inertial offset is composed in.
    """
    info = p.getDynamicsInfo(body, -1)
    pos, orn = p.multiplyTransforms(pose[:3], pose[3:], info[3], info[4])
    p.resetBasePositionAndOrientation(body, pos, orn)


def set_q(body, q):
    for j, v in enumerate(q):
        p.resetJointState(body, j, float(v))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=2000)
    ap.add_argument("--fk", type=int, default=50, help="configurations for the FK check")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--bin", default=os.path.join(ROOT, "target/release/dynaplan"))
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)

    p.connect(p.DIRECT)
    urdf = os.path.join(pybullet_data.getDataPath(), "kuka_iiwa/model.urdf")
    ego = p.loadURDF(urdf, [0, 0, 0], useFixedBase=True)
    obs = p.loadURDF(urdf, [2, 2, 0], useFixedBase=True)
    n = p.getNumJoints(ego)
    lower = np.array([p.getJointInfo(ego, j)[8] for j in range(n)])
    upper = np.array([p.getJointInfo(ego, j)[9] for j in range(n)])
    lo, hi = np.maximum(lower, 0.0), np.minimum(upper, math.pi)

    # 1. forward kinematics
    print(f"forward kinematics, {args.fk} random configurations (largest link-frame gap):")
    worst = {m: 0.0 for m in MODELS.values()}
    for _ in range(args.fk):
        q = rng.uniform(lower, upper)
        set_q(ego, q)
        ref = [p.getLinkState(ego, j, computeForwardKinematics=True)[4] for j in range(n)]
        for path in MODELS.values():
            out = subprocess.run(
                [args.bin, "robot", "inspect", os.path.join(ROOT, path), "--json",
                 "--q", ",".join(repr(float(v)) for v in q)],
                check=True, capture_output=True, text=True).stdout
            links = json.loads(out)["links"]
            for j in range(n):
                gap = float(np.linalg.norm(np.array(links[j + 1]["position"]) - np.array(ref[j])))
                worst[path] = max(worst[path], gap)
    for name, path in MODELS.items():
        print(f"  {name}: {worst[path] * 1000:.4f} mm")

    # 2. inverse kinematics: pybullet's calculateInverseKinematics against `dynaplan robot ik
    # --pybullet` from random seeds towards random targets
    worst_ik = 0.0
    for _ in range(args.fk):
        seed = rng.uniform(lower, upper)
        target = [rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-1.0, 1.2)]
        set_q(ego, seed)
        ref = np.array(p.calculateInverseKinematics(ego, 6, target))
        out = subprocess.run(
            [args.bin, "robot", "ik", os.path.join(ROOT, "fixtures/robots/kuka_iiwa/model.urdf"),
             "--link", "lbr_iiwa_link_7", "--pybullet", "--json",
             "--target", ",".join(repr(v) for v in target),
             "--seed", ",".join(repr(float(v)) for v in seed)],
            check=True, capture_output=True, text=True).stdout
        worst_ik = max(worst_ik, float(np.abs(np.array(json.loads(out)["q"]) - ref).max()))
    print(f"inverse kinematics, {args.fk} random targets and seeds: largest joint gap "
          f"{worst_ik:.2e} rad (dynaplan robot ik --pybullet against calculateInverseKinematics)")

    # 3. collision answers
    pairs, answers, contacts = [], [], []
    for _ in range(args.pairs):
        base = sample_base(rng)
        qa, qb = rng.uniform(lo, hi), rng.uniform(lo, hi)
        place_base(obs, base)
        set_q(ego, qa)
        set_q(obs, qb)
        pts = p.getClosestPoints(ego, obs, 0.0)
        answers.append(any(pt[8] <= 0.0 for pt in pts))
        p.performCollisionDetection()
        contacts.append(len(p.getContactPoints(ego, obs)) > 0)
        pairs.append({"base_a": [0, 0, 0, 0, 0, 0, 1], "q_a": qa.tolist(),
                      "base_b": base, "q_b": qb.tolist()})
    colliding = sum(answers)
    print(f"collision, {args.pairs} placements ({colliding} colliding in pybullet):")
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(pairs, f)
        pairs_file = f.name
    try:
        distances = {}
        for name, path in MODELS.items():
            out = subprocess.run(
                [args.bin, "robot", "distance", os.path.join(ROOT, path), "--pairs", pairs_file,
                 "--json"], check=True, capture_output=True, text=True).stdout
            rows = json.loads(out)
            distances[path] = [0.0 if r["in_collision"] else r["distance"] for r in rows]
            ours = [r["in_collision"] for r in rows]
            agree = sum(a == b for a, b in zip(ours, answers))
            false_pos = sum(a and not b for a, b in zip(ours, answers))
            false_neg = sum(b and not a for a, b in zip(ours, answers))
            print(f"  {name}: agreement {100.0 * agree / len(answers):.2f}% "
                  f"(collides only here: {false_pos}, only in pybullet: {false_neg})")
        hull = distances["fixtures/robots/kuka_iiwa/model.urdf"]
        print(f"pybullet's contact test (getContactPoints), the same {args.pairs} placements "
              f"({sum(contacts)} in contact), by dynaplan's hull distance:")
        for lo, hi in [(0.0, 1e-9), (1e-9, 0.002), (0.002, 0.004), (0.004, 0.006),
                       (0.006, 0.01), (0.01, 0.05)]:
            inside = [c for d, c in zip(hull, contacts) if lo <= d < hi]
            label = "touching" if hi <= 1e-9 else f"{lo * 1000:.0f}-{hi * 1000:.0f} mm apart"
            print(f"  {label}: {len(inside)} placements, {sum(inside)} reported in contact")
        rules = [(f"hulls, contact under {mm} mm{' (the kuka presets)' if mm == 4 else ''}",
                  hull, mm / 1000) for mm in (0, 2, 3, 4, 5, 6, 8)]
        rules.append(("fitted capsules, exact (the -capsules variants)",
                      distances["fixtures/robots/kuka_iiwa/model_capsules.urdf"], 1e-12))
        for name, ds, limit in rules:
            agree = sum((d < max(limit, 1e-12)) == c for d, c in zip(ds, contacts))
            print(f"  {name}: agreement with it {100.0 * agree / len(contacts):.2f}%")
    finally:
        os.unlink(pairs_file)

    # 5. static pairs
    set_q(ego, np.zeros(n))
    print("static pairs: a cuboid through the ego's fixed base, and one through its link 1:")
    for name, centre, half in [("base (link 0, fixed)", [0, 0, 0.05], [0.2, 0.2, 0.04]),
                               ("link 1 (moves with joint 1)", [0, 0, 0.25], [0.2, 0.2, 0.04])]:
        shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=half)
        box = p.createMultiBody(0, shape, basePosition=centre)
        p.performCollisionDetection()
        contact = len(p.getContactPoints(ego, box)) > 0
        penetrating = any(pt[8] < 0 for pt in p.getClosestPoints(ego, box, 0.0))
        print(f"  {name}: closest points penetrate {penetrating}, contact reported {contact}")
        p.removeBody(box)
    return 0


if __name__ == "__main__":
    sys.exit(main())

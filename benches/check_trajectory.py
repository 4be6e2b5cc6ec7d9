#!/usr/bin/env python3
"""An independent check of a trajectory `dynaplan plan --scene S --trajectory T.csv` wrote.

Reads the scene (TOML) and the robot's URDF with the Python standard library only, not through
dynaplan, and checks the CSV against them:

* the columns are the URDF's movable joints that are not frozen or mimic joints, in URDF order;
* the first sample is the scene's start and the last its goal;
* steps are consecutive and times advance by one constant step;
* every position lies within the URDF limits and every velocity within the URDF velocity limit;
* positions follow the velocities (q[k+1] = q[k] + v[k] * dt) and the last velocity is zero;
* no joint moves more than the world's speed in one step.

Run: python3 benches/check_trajectory.py SCENE.toml TRAJECTORY.csv   (exit 1 and a line saying
what is wrong when a check fails).
"""

import csv
import math
import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

TOL = 1e-9


def fail(msg):
    print(f"check_trajectory: {msg}", file=sys.stderr)
    sys.exit(1)


def speed_of(value):
    if isinstance(value, str):
        num, _, den = value.partition("/")
        return float(num) / float(den or 1)
    return float(value)


def main(scene_path, csv_path):
    scene_path = Path(scene_path)
    scene = tomllib.loads(scene_path.read_text())
    world, plan = scene["world"], scene["plan"]
    ego = world["ego"]
    frozen = set(ego.get("frozen", {}))
    urdf = ET.parse(scene_path.parent / ego["urdf"]).getroot()
    joints = []
    for j in urdf.iter("joint"):
        if j.get("type") not in ("revolute", "prismatic", "continuous"):
            continue
        if j.find("mimic") is not None or j.get("name") in frozen:
            continue
        limit = j.find("limit")
        if j.get("type") == "continuous":
            lo, hi = -math.pi, math.pi
        else:
            lo, hi = float(limit.get("lower")), float(limit.get("upper"))
        vel = float(limit.get("velocity")) if limit is not None and limit.get("velocity") else None
        joints.append((j.get("name"), lo, hi, vel))
    planning = ego.get("planning_joints")
    if planning:
        joints = [j for j in joints if j[0] in planning]
    names = [j[0] for j in joints]
    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], [[float(x) for x in r] for r in rows[1:]]
    want = ["step", "time"] + names + [n + "_velocity" for n in names]
    if header != want:
        fail(f"columns {header} are not {want}")
    if len(rows) < 2:
        fail("fewer than two samples")
    n = len(names)
    pos = [r[2:2 + n] for r in rows]
    vel = [r[2 + n:] for r in rows]
    for what, got, expect in (("start", pos[0], plan["start"]), ("goal", pos[-1], plan["goal"])):
        if max(abs(a - b) for a, b in zip(got, expect)) > 1e-9:
            fail(f"the first/last sample {got} is not the scene's {what} {expect}")
    dt = rows[1][1] - rows[0][1]
    if dt <= 0:
        fail(f"the step duration {dt} is not positive")
    speed = speed_of(world["speed"])
    for k, r in enumerate(rows):
        if int(r[0]) != int(rows[0][0]) + k:
            fail(f"sample {k}: step {r[0]} does not follow")
        if abs(r[1] - k * dt) > 1e-9 * max(1.0, k * dt):
            fail(f"sample {k}: time {r[1]} is not {k} steps of {dt} s")
        for (name, lo, hi, vmax), q, v in zip(joints, pos[k], vel[k]):
            if not (lo - TOL <= q <= hi + TOL):
                fail(f"sample {k}: {name} = {q} outside [{lo}, {hi}]")
            if vmax is not None and abs(v) > vmax * (1 + 1e-9):
                fail(f"sample {k}: {name} moves at {v}, above its limit {vmax}")
        if k + 1 < len(rows):
            for name, q, v, q1 in zip(names, pos[k], vel[k], pos[k + 1]):
                if abs(q + v * dt - q1) > 1e-9:
                    fail(f"sample {k}: {name} does not reach the next sample's position")
                if abs(q1 - q) > speed + 1e-12:
                    fail(f"sample {k}: {name} moves {abs(q1 - q)} in one step, above the speed {speed}")
    if any(abs(v) > 0 for v in vel[-1]):
        fail("the last sample is still moving")
    print(f"check_trajectory: {len(rows)} samples of {n} joints at {dt:.6f} s per step: all checks pass")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        fail("usage: check_trajectory.py SCENE.toml TRAJECTORY.csv")
    main(sys.argv[1], sys.argv[2])

#!/usr/bin/env python3
"""A second independent check of the Panda workcell's trajectory, by pybullet (Bullet's own
collision detection, not parry): every sample and 7 instants between samples, the ego Panda
among the other Panda on its joint-space line, the moving box (slerped between keyframes) and
the static mesh; fails on any contact.

pybullet needs the visual meshes our fixture leaves out, so both Pandas are pybullet_data's own
franka_panda/panda.urdf (the file ours is a byte-for-byte copy of); the scene's other fields are
read from the scene file. Written for fixtures/scenes/panda_workcell.toml (one obstacle arm on a
`{ from, to, steps }` line, box and mesh shapes, the ego's fingers frozen at 0.02, the other's
at 0).

Run: pip install pybullet==3.2.6 "numpy<2"
     python3 benches/check_trajectory_pybullet.py fixtures/scenes/panda_workcell.toml plan.csv
"""
import csv
import math
import sys
import tomllib
from pathlib import Path

import pybullet as p
import pybullet_data

scene_path = Path(sys.argv[1]); traj = sys.argv[2]
scene = tomllib.loads(scene_path.read_text())
w = scene["world"]; d = scene_path.parent
p.connect(p.DIRECT)
def quat(rpy): return p.getQuaternionFromEuler([float(x) if not isinstance(x,str) else (math.pi if x=="pi" else float(x)) for x in rpy])
p.setAdditionalSearchPath(pybullet_data.getDataPath())
# pybullet needs the visual meshes: load pybullet's own copy of the same URDF
ego = p.loadURDF("franka_panda/panda.urdf", [0,0,0], useFixedBase=True)
o = w["obstacles"][0]
obs = p.loadURDF("franka_panda/panda.urdf", o["base"]["xyz"], quat(o["base"]["rpy"]), useFixedBase=True)
def joints(body):
    return [i for i in range(p.getNumJoints(body)) if p.getJointInfo(body, i)[2] in (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC)]
ej, oj = joints(ego), joints(obs)
def setq(body, js, q, finger):
    for i, v in zip(js[:7], q): p.resetJointState(body, i, v)
    for i in js[7:]: p.resetJointState(body, i, finger)
tr = o["trajectory"]; steps = tr["steps"]
def obs_q(t):
    t = min(max(t, 0), steps - 1); s = t / (steps - 1)
    return [a + s * (b - a) for a, b in zip(tr["from"], tr["to"])]
shapes = []
for sh in w.get("shapes", []):
    g = sh["geometry"]
    if g["kind"] == "box":
        cs = p.createCollisionShape(p.GEOM_BOX, halfExtents=[x/2 for x in g["size"]])
    else:
        cs = p.createCollisionShape(p.GEOM_MESH, fileName=str(d / g["file"]))
    b = p.createMultiBody(0, cs)
    shapes.append((sh, b))
def pose_at(sh, t):
    if "pose" in sh: return sh["pose"].get("xyz",[0,0,0]), quat(sh["pose"].get("rpy",[0,0,0]))
    k = sh["keyframes"]
    if t <= k[0]["step"]: f = k[0]["pose"]; return f.get("xyz"), quat(f.get("rpy",[0,0,0]))
    if t >= k[-1]["step"]: f = k[-1]["pose"]; return f.get("xyz"), quat(f.get("rpy",[0,0,0]))
    for a, b in zip(k, k[1:]):
        if a["step"] <= t <= b["step"]:
            u = (t - a["step"]) / (b["step"] - a["step"])
            pa = a["pose"].get("xyz"); pb = b["pose"].get("xyz")
            qa = quat(a["pose"].get("rpy",[0,0,0])); qb = quat(b["pose"].get("rpy",[0,0,0]))
            return [x + u*(y-x) for x, y in zip(pa, pb)], p.getQuaternionSlerp(qa, qb, u)
rows = list(csv.reader(open(traj)))[1:]
rows = [[float(x) for x in r] for r in rows]
worst = 1e9; bad = 0
for k, r in enumerate(rows):
    nxt = rows[min(k+1, len(rows)-1)]
    for i in range(8 if k+1 < len(rows) else 1):
        f = i / 8; t = r[0] + f
        q = [a + f*(b-a) for a, b in zip(r[2:9], nxt[2:9])]
        setq(ego, ej, q, 0.02); setq(obs, oj, obs_q(t), 0.0)
        for sh, b in shapes:
            pos, orn = pose_at(sh, t); p.resetBasePositionAndOrientation(b, pos, orn)
        p.performCollisionDetection()
        for other in [obs] + [b for _, b in shapes]:
            for c in p.getClosestPoints(ego, other, 0.05):
                worst = min(worst, c[8])
                if c[8] < 0: bad += 1
print(f"pybullet: min distance {worst:.4f} m over {len(rows)} samples x 8, {bad} contacts")
sys.exit(1 if bad else 0)

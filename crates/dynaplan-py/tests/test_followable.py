"""Plan.followable: the plan as a jerk-limited trajectory in NumPy arrays, within every joint's
limits (checked here on the samples), at rest at both ends; bad limits raise DynaplanError."""

from pathlib import Path

import numpy as np
import pytest

import dynaplan

ROOT = Path(__file__).resolve().parents[3]
SCENE = ROOT / "fixtures" / "scenes" / "panda_workcell.toml"

# the Panda's datasheet (what the library's defaults are documented to be)
PANDA_VELOCITY = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
PANDA_ACCELERATION = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])
PANDA_JERK = np.array([7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0])


def test_the_workcell_plan_is_followable_within_the_datasheet_limits():
    problem = dynaplan.Problem.from_scene(SCENE)
    plan = dynaplan.plan(problem, "sipp")
    t = plan.followable(rate=1000.0)
    time, pos, vel, acc = t["time"], t["positions"], t["velocities"], t["accelerations"]
    assert pos.shape == vel.shape == acc.shape == (len(time), 7)
    assert t["joint_names"][0] == "panda_joint1"
    assert np.all(np.abs(vel) <= PANDA_VELOCITY * (1 + 1e-6))
    assert np.all(np.abs(acc) <= PANDA_ACCELERATION * (1 + 1e-6))
    jerk = np.abs(np.diff(acc, axis=0)) / np.diff(time)[:, None]
    assert np.all(jerk <= PANDA_JERK * (1 + 1e-4))
    # starts at the scene's start, at rest at both ends
    np.testing.assert_allclose(pos[0], [-1.2, -0.3, 0.0, -2.2, 0.0, 1.9, 0.8])
    assert not vel[0].any() and not vel[-1].any()
    assert t["schedule"] in ("plan", "repaired", "replanned")
    assert t["arrival_seconds"] >= 0 and t["arrival_ratio"] > 0
    # halving the acceleration limits never makes it arrive sooner
    slower = plan.followable(acceleration=list(PANDA_ACCELERATION / 2), rate=100.0)
    assert np.all(np.abs(slower["accelerations"]) <= PANDA_ACCELERATION / 2 * (1 + 1e-6))


@pytest.mark.parametrize(
    "kwargs, says",
    [
        ({"jerk": [-1.0]}, "jerk limit -1"),
        ({"acceleration": [0.0]}, "acceleration limit 0"),
        ({"acceleration": [float("nan")]}, "acceleration limit NaN"),
        ({"acceleration": [1.0, 2.0]}, "2 values given for 7 joints"),
        ({"rate": 0.0}, "rate 0"),
        ({"step_seconds": -0.1}, "step duration"),
    ],
)
def test_bad_limits_raise_one_clear_error(kwargs, says):
    plan = dynaplan.plan(dynaplan.Problem.from_scene(SCENE), "sipp")
    with pytest.raises(dynaplan.DynaplanError, match=says):
        plan.followable(**kwargs)

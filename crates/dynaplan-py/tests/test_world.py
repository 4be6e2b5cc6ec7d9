"""The world's checks from Python (`dynaplan.World`): agreement with the Rust validator, batched
checks equal to one-by-one ones, the distance, problems between configurations, bad input."""

import threading
from pathlib import Path

import numpy as np
import pytest

import dynaplan

SMALL = dict(vertices=200, k=20)
SCENE = Path(__file__).resolve().parents[3] / "fixtures" / "scenes" / "panda_workcell.toml"


@pytest.fixture(scope="module")
def problems():
    return dynaplan.generate("2arms", count=6, seed=3, **SMALL)


def world_accepts(world, problem, waypoints):
    """Whether the world's own checks accept a plan: every motion free with the edge's duration,
    every wait free at its steps and between them, the goal held until the obstacles rest."""
    q = problem.vertices()
    last = world.horizon - 1
    for (v, t), (w, t2) in zip(waypoints[:-1], waypoints[1:]):
        if v == w:
            if not all(world.is_free(q[v], s) for s in range(t, min(t2, last) + 1)):
                return False
            if not all(world.interval_free(q[v], q[v], s) for s in range(t, min(t2, last))):
                return False
        elif world.motion_steps(q[v], q[w]) != t2 - t or not world.motion_free(q[v], q[w], t):
            return False
    goal, arrival = waypoints[-1]
    return all(world.is_free(q[goal], s) for s in range(arrival, last + 1)) and all(
        world.interval_free(q[goal], q[goal], s) for s in range(arrival, last)
    )


def test_the_worlds_checks_agree_with_the_validator_on_delayed_plans(problems):
    verdicts = []
    for p in problems.problems():
        world = p.world()
        plan = dynaplan.plan(p, "sipp").waypoints().tolist()
        for delay in range(1, 12, 2):
            # the same path, leaving the start `delay` steps later
            delayed = [(p.start, 0)] + [(v, t + delay) for v, t in plan]
            try:
                dynaplan.validate(p, delayed)
                valid = True
            except dynaplan.InvalidPlanError:
                valid = False
            assert world_accepts(world, p, delayed) == valid, (p.start, delay)
            verdicts.append(valid)
    # both verdicts occur, so the agreement means something
    assert any(verdicts) and not all(verdicts)


def test_is_free_many_answers_and_counts_as_is_free_one_by_one(problems):
    world = problems[0].world()
    rng = np.random.default_rng(7)
    limits = world.joint_limits()
    qs = rng.uniform(limits[:, 0], limits[:, 1], size=(500, world.dof))
    ts = rng.integers(0, world.horizon, size=500)
    batched = world.is_free_many(qs, ts)
    assert batched.dtype == np.bool_ and batched.shape == (500,)
    counts = world.reset_counts()
    assert counts["collision_checks"] == 500
    one_by_one = [world.is_free(q, int(t)) for q, t in zip(qs, ts)]
    assert world.counts()["collision_checks"] == 500
    assert batched.tolist() == one_by_one
    assert 0 < sum(one_by_one) < 500
    # one step for every row
    assert world.is_free_many(qs, 3).tolist() == [world.is_free(q, 3) for q in qs]
    # the fractional-time check agrees at the steps
    assert [world.is_free_at(q, float(t)) for q, t in zip(qs[:50], ts[:50])] == one_by_one[:50]


def test_is_free_many_runs_beside_other_python_threads(problems):
    world = problems[1].world()
    rng = np.random.default_rng(8)
    limits = world.joint_limits()
    qs = rng.uniform(limits[:, 0], limits[:, 1], size=(20_000, world.dof))
    expected = world.is_free_many(qs, 5)
    out = [None, None]

    def run(i):
        out[i] = world.is_free_many(qs, 5)

    threads = [threading.Thread(target=run, args=(i,)) for i in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(np.array_equal(o, expected) for o in out)


def test_the_distance_decides_as_the_check_does(problems):
    world = problems[2].world()
    rng = np.random.default_rng(9)
    limits = world.joint_limits()
    near = 0
    for _ in range(300):
        q = rng.uniform(limits[:, 0], limits[:, 1])
        t = int(rng.integers(0, world.horizon))
        d, free = world.distance(q, t), world.is_free(q, t)
        assert d >= 0.0
        if d > 1e-3:
            assert free, (q, t, d)
        if not free:
            assert d <= 1e-3, (q, t, d)
            near += 1
    assert near > 0


def test_a_one_step_motion_is_its_poses_and_its_interval(problems):
    p = problems[3]
    world = p.world()
    q, e = p.vertices(), p.edges()
    steps = p.edge_steps()
    checked = 0
    for (u, v), s in zip(e, steps):
        if s != 1 or u == v:
            continue
        for t in range(0, world.horizon - 1, 7):
            whole = world.motion_free(q[u], q[v], t)
            parts = (
                world.is_free(q[u], t)
                and world.is_free(q[v], t + 1)
                and world.interval_free(q[u], q[v], t)
            )
            assert whole == parts
            checked += 1
    assert checked > 10


def test_a_problem_between_configurations_plans_like_a_scene():
    scene = dynaplan.Problem.from_scene(SCENE)
    world = dynaplan.World.from_scene(SCENE)
    assert world.dof == 7 and world.time_model == "continuous"
    start, goal = scene.vertices()[0], scene.vertices()[1]
    p = dynaplan.Problem.from_configurations(world, start, goal, samples=300, k=15, seed=2)
    assert p.dof == 7 and (p.start, p.goal) == (0, 1)
    assert np.array_equal(p.vertices()[0], start) and np.array_equal(p.vertices()[1], goal)
    plan = dynaplan.plan(p, "lazy-sipp")
    assert plan.success
    dynaplan.validate(p, plan.waypoints())
    # the same seed, the same roadmap and plan
    again = dynaplan.Problem.from_configurations(world, start, goal, samples=300, k=15, seed=2)
    assert np.array_equal(again.vertices(), p.vertices())
    assert dynaplan.plan(again, "lazy-sipp").waypoints().tolist() == plan.waypoints().tolist()


def test_a_drawn_problems_world_takes_other_configurations(problems):
    p = problems[4]
    v = p.vertices()
    other = dynaplan.Problem.from_configurations(p, v[5], v[9], samples=150, k=15, seed=1)
    assert other.env == "2arms" and other.start == 0 and other.goal == 1
    assert np.array_equal(other.vertices()[0], v[5])
    plan = dynaplan.plan(other, "sipp")
    assert plan.success
    dynaplan.validate(other, plan.waypoints())


def test_bad_input_raises_one_clear_error_each(problems):
    world = problems[5].world()
    q = problems[5].vertices()[0]
    last = world.horizon - 1 + 10_000
    with pytest.raises(dynaplan.DynaplanError, match="3 values but the arm has 2"):
        world.is_free([0.0, 0.0, 0.0], 0)
    with pytest.raises(dynaplan.DynaplanError, match="NaN|not finite|finite"):
        world.is_free([float("nan"), 0.0], 0)
    with pytest.raises(dynaplan.DynaplanError, match=f"outside the world's steps 0..={last}"):
        world.is_free(q, last + 1)
    with pytest.raises(dynaplan.DynaplanError, match="outside the world's steps"):
        world.is_free(q, -1)
    with pytest.raises(dynaplan.DynaplanError, match="outside the world's steps"):
        world.is_free_at(q, float("nan"))
    with pytest.raises(dynaplan.DynaplanError, match="outside the world's steps"):
        world.motion_free(q, q, last + 5)
    with pytest.raises(dynaplan.DynaplanError, match="qs has 3 columns"):
        world.is_free_many(np.zeros((4, 3)), 0)
    with pytest.raises(dynaplan.DynaplanError, match="ts has 2 entries for the 4 rows"):
        world.is_free_many(np.zeros((4, 2)), np.zeros(2, dtype=np.int64))
    bad = np.zeros((4, 2))
    bad[2, 1] = np.nan
    before = world.counts()["collision_checks"]
    with pytest.raises(dynaplan.DynaplanError, match="row 2"):
        world.is_free_many(bad, 0)
    assert world.counts()["collision_checks"] - before <= 4
    with pytest.raises(dynaplan.DynaplanError, match="ts\\[1\\] = -3"):
        world.is_free_many(np.zeros((2, 2)), np.array([0, -3]))
    with pytest.raises(dynaplan.DynaplanError, match="start"):
        dynaplan.Problem.from_configurations(world, [0.0], q, samples=10)
    with pytest.raises(dynaplan.DynaplanError):
        dynaplan.World.from_scene(Path("no-such-scene.toml"))
    with pytest.raises(dynaplan.DynaplanError, match="time model"):
        dynaplan.World.from_scene(SCENE, time_model="sometimes")


def test_shortcut_plans_leave_the_roadmap_and_the_worlds_checks_accept_them(problems):
    shortened = 0
    for p in problems.problems():
        sipp, short = dynaplan.plan(p, "sipp"), dynaplan.plan(p, "sipp+shortcut")
        assert short.success and short.arrival <= sipp.arrival
        short.validate()
        if short.arrival < sipp.arrival:
            shortened += 1
        # the plan as configurations and steps, checked motion by motion by the World
        world, qs, ws = p.world(), short.configurations(), short.waypoints()
        for (qa, (va, ta)), (qb, (vb, tb)) in zip(zip(qs, ws), zip(qs[1:], ws[1:])):
            if va == vb:
                assert all(world.is_free(qa, t) for t in range(ta, tb + 1))
            else:
                assert world.motion_steps(qa, qb) == tb - ta
                assert world.motion_free(qa, qb, int(ta))
    assert shortened > 0
    with pytest.raises(dynaplan.DynaplanError, match="unknown planner `sipp\\+nothing`"):
        dynaplan.plan(problems[0], "sipp+nothing")


def test_a_presets_world_is_the_first_drawn_problems():
    world = dynaplan.World.from_preset("2arms", seed=5, time_model="discrete")
    p = dynaplan.generate("2arms", count=1, seed=5)[0]
    assert world.time_model == "discrete" and world.dof == p.dof == 2
    q = p.vertices()
    same = p.world()
    assert [world.is_free(v, t) for v in q[:50] for t in (0, 7)] == [
        same.is_free(v, t) for v in q[:50] for t in (0, 7)
    ]
    with pytest.raises(dynaplan.DynaplanError):
        dynaplan.World.from_preset("no-such-env")

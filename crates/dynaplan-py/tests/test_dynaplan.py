"""The Python bindings: generation, files, arrays, planning, validation, the expert, evaluation
and errors (small problems: 200 samples, k = 20)."""

import threading
from pathlib import Path

import numpy as np
import pytest

import dynaplan

SMALL = dict(vertices=200, k=20)


@pytest.fixture(scope="module")
def problems():
    return dynaplan.generate("2arms", count=6, seed=3, **SMALL)


def test_presets_and_planners_are_listed():
    assert "2arms" in dynaplan.environments() and "kuka7" in dynaplan.environments()
    names = [n for n, _ in dynaplan.planners()]
    for name in ("sipp", "lazy-sipp", "dijkstra-h", "gnn-te", "hybrid", "auto"):
        assert name in names


def test_the_same_seed_draws_the_same_problems_and_shards_join_into_the_set(problems):
    again = dynaplan.generate("2arms", count=6, seed=3, **SMALL)
    halves = [dynaplan.generate("2arms", count=6, seed=3, shard=f"{i}/2", **SMALL) for i in (0, 1)]
    joined = [p for h in halves for p in h.problems()]
    assert len(joined) == len(problems) == 6
    for a, b, c in zip(problems.problems(), again.problems(), joined):
        assert np.array_equal(a.vertices(), b.vertices())
        assert np.array_equal(a.vertices(), c.vertices())
        assert (a.start, a.goal) == (c.start, c.goal)
    other = dynaplan.generate("2arms", count=1, seed=4, **SMALL)
    assert not np.array_equal(other[0].vertices(), problems[0].vertices())


def test_sets_round_trip_through_dps_files_and_bad_files_raise(problems, tmp_path):
    path = tmp_path / "set.dps"
    problems.write(path)
    back = dynaplan.ProblemSet.read(path)
    assert (back.env, len(back), back.seed, back.hard) == ("2arms", 6, 3, False)
    assert np.array_equal(back[-1].edges(), problems[5].edges())
    bad = tmp_path / "bad.dps"
    bad.write_bytes(b"not a problem set")
    with pytest.raises(dynaplan.DynaplanError, match="not a dynaplan problem-set file"):
        dynaplan.ProblemSet.read(bad)
    with pytest.raises(dynaplan.DynaplanError):
        dynaplan.ProblemSet.read(tmp_path / "missing.dps")
    with pytest.raises(IndexError):
        problems[6]


def test_a_problem_reads_as_arrays(problems):
    p = problems[0]
    v, e, steps, tokens = p.vertices(), p.edges(), p.edge_steps(), p.tokens()
    assert v.dtype == np.float64 and v.shape == (202, p.dof) and p.dof == 2
    assert e.dtype == np.int64 and e.shape[1] == 2 and len(steps) == len(e)
    assert e.min() >= 0 and e.max() < len(v) and (steps >= 1).all()
    assert tokens.dtype == np.float32 and tokens.shape[0] == p.horizon == 40
    (traj,) = p.obstacle_trajectories()
    assert traj.shape[0] == p.horizon and traj.shape[1] == 2
    assert p.joint_names == ["joint1", "joint2"]
    assert p.optimal_arrival is not None and p.env == "2arms"


def test_planners_plan_and_their_plans_validate(problems):
    sipp, lazy = dynaplan.Planner("sipp"), dynaplan.Planner("lazy-sipp")
    for p in problems.problems():
        a, b = sipp.plan(p), lazy.plan(p)
        assert a.success and b.success and a.failure is None
        assert a.arrival == b.arrival == p.optimal_arrival
        w = a.waypoints()
        assert w.dtype == np.int64 and tuple(w[0]) == (p.start, p.start_time)
        assert w[-1][0] == p.goal and w[-1][1] == a.arrival
        dynaplan.validate(p, w)
        dynaplan.validate(p, [tuple(x) for x in w.tolist()])
        stats = b.stats()
        assert stats["collision_checks"] > 0 and stats["wall_ms"] > 0


def test_rollout_planners_wait_at_most_max_waits_steps_in_a_row():
    hard = dynaplan.generate("2arms", count=4, seed=5, hard=True, **SMALL)
    for waits in (1, 3):
        planner = dynaplan.Planner("dijkstra-h", max_waits=waits)
        for p in hard.problems():
            plan = planner.plan(p)
            if not plan.success:
                continue
            dynaplan.validate(p, plan.waypoints())
            vertices = [int(v) for v, _ in plan.waypoints()]
            run = longest = 0
            for a, b in zip(vertices, vertices[1:]):
                run = run + 1 if a == b else 0
                longest = max(longest, run)
            assert longest <= waits
    with pytest.raises(OverflowError):
        dynaplan.Planner("dijkstra-h", max_waits=-1)


def test_plan_attempts_bound_the_learned_planners_dead_end_retries():
    hard = dynaplan.generate("2arms", count=6, seed=5, hard=True, vertices=60, k=8)
    make = lambda **kw: dynaplan.Planner("gnn-te", env="2arms", **kw)
    default, one, reference, four = (
        make(), make(plan_attempts=1), make(plan_attempts=2), make(plan_attempts=4))
    retried = 0
    for p in hard.problems():
        # the default is the paper's protocol: one plan in all, no retry
        a, b = default.plan(p), one.plan(p)
        assert a.success == b.success
        assert np.array_equal(a.waypoints(), b.waypoints())
        r, f = reference.plan(p), four.plan(p)
        for plan in (a, r, f):
            # each waypoint's configuration, from the roadmap the plan was made on (grown or not)
            c = plan.configurations()
            assert c.shape == (len(plan.waypoints()), 2)
            assert plan.success or (plan.failure_kind is not None and len(c) == 0)
        if f.success:
            assert np.array_equal(f.configurations()[0], p.vertices()[p.start])
        if r.success:
            # the first two plans are the two-plan retry's
            assert f.success and np.array_equal(r.waypoints(), f.waypoints())
        else:
            retried += 1
            assert f.stats()["edge_checks"] >= r.stats()["edge_checks"]
    # the set has problems the reference's two plans fail, where more plans are made
    assert retried > 0


def test_plan_many_equals_plans_one_by_one_and_threads_are_checked(problems):
    lazy = dynaplan.Planner("lazy-sipp")
    many = lazy.plan_many(problems.problems())
    one = [lazy.plan(p) for p in problems.problems()]
    assert [m.arrival for m in many] == [o.arrival for o in one]
    assert [m.stats()["collision_checks"] for m in many] == [
        o.stats()["collision_checks"] for o in one
    ]
    single = lazy.plan_many(problems.problems(), threads=1)
    assert [s.arrival for s in single] == [m.arrival for m in many]
    with pytest.raises(dynaplan.DynaplanError, match="threads"):
        lazy.plan_many(problems.problems(), threads=0)


def test_two_python_threads_plan_at_once(problems):
    results = {}

    def work(name):
        results[name] = [x.arrival for x in dynaplan.Planner(name).plan_many(problems.problems())]

    threads = [threading.Thread(target=work, args=(n,)) for n in ("sipp", "lazy-sipp")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results["sipp"] == results["lazy-sipp"]


def test_the_validator_rejects_bad_plans_with_the_librarys_message(problems):
    p = problems[0]
    good = dynaplan.plan(p, "sipp").waypoints()
    with pytest.raises(dynaplan.InvalidPlanError):
        dynaplan.validate(p, good[:-1])  # stops short of the goal
    late = good.copy()
    late[:, 1] += 1  # leaves the start a step late
    with pytest.raises(dynaplan.InvalidPlanError):
        dynaplan.validate(p, late)
    with pytest.raises(dynaplan.InvalidPlanError, match="no roadmap edge"):
        dynaplan.validate(p, [(p.start, 0), (p.goal, 1)])
    with pytest.raises(dynaplan.DynaplanError, match="not \\(vertex, step\\)"):
        dynaplan.validate(p, [(p.start, 0, 1)])
    with pytest.raises(dynaplan.DynaplanError, match="not a vertex and a step"):
        dynaplan.validate(p, [(-1, 0)])


def test_a_plan_becomes_a_joint_trajectory_in_seconds(problems):
    plan = dynaplan.plan(problems[1], "sipp")
    t = plan.trajectory()
    n = plan.arrival - problems[1].start_time + 1
    assert t["positions"].shape == t["velocities"].shape == (n, 2)
    assert np.allclose(np.diff(t["time"]), t["step_seconds"])
    assert t["joint_names"] == ["joint1", "joint2"]
    slow = plan.trajectory(step_seconds=1.0)
    assert np.allclose(np.diff(slow["time"]), 1.0)
    with pytest.raises(dynaplan.DynaplanError):
        plan.trajectory(step_seconds=-1.0)


def test_the_experts_decisions_follow_sipps_plan(problems):
    p = problems[2]
    d = expert = dynaplan.expert_decisions(p)
    assert d.dtype == np.int64 and d.shape[1] == 3
    assert tuple(d[0][:2]) == (p.start, p.start_time) and d[-1][2] == p.goal
    edges = {tuple(x) for x in p.edges().tolist()}
    for (v, t, nxt), (v2, t2, _) in zip(expert[:-1], expert[1:]):
        assert (v, nxt) in edges and v2 == nxt and t2 > t


def test_evaluate_gives_one_record_per_problem_and_planner(problems):
    records = dynaplan.evaluate(problems, ["sipp", "dijkstra-h", "gnn-te"], threads=2)
    assert len(records) == 3 * len(problems)
    sipp = [r for r in records if r["planner"] == "sipp"]
    assert all(r["success"] and r["path_time_ratio"] == 1.0 for r in sipp)
    assert {r["problem"] for r in records} == set(range(len(problems)))
    for r in records:
        assert set(r) >= {"success", "arrival", "optimal", "collision_checks", "wall_ms"}
        assert r["success"] == (r["failure"] is None)


def test_learned_planners_use_the_shipped_model_and_scenes_plan(problems):
    plan = dynaplan.plan(problems[0], "hybrid")
    assert plan.success
    dynaplan.validate(problems[0], plan.waypoints())
    fast = dynaplan.Planner("gnn-te", env="2arms", loops=2, focus=1.5).plan(problems[0])
    if fast.success:
        dynaplan.validate(problems[0], fast.waypoints())
    scene = Path(__file__).resolve().parents[3] / "fixtures/scenes/panda_workcell.toml"
    workcell = dynaplan.Problem.from_scene(scene)
    assert workcell.env is None and workcell.dof == 7
    plan = dynaplan.plan(workcell, "lazy-sipp")
    assert plan.arrival == 90
    dynaplan.validate(workcell, plan.waypoints())
    t = plan.trajectory()
    assert np.allclose(np.diff(t["time"]), 0.0230, atol=5e-4)  # the scene's step
    with pytest.raises(dynaplan.DynaplanError, match="learned planner needs"):
        dynaplan.plan(workcell, "gnn-te")


def test_bad_names_and_settings_raise_the_librarys_errors():
    with pytest.raises(dynaplan.DynaplanError, match="unknown planner `nope`"):
        dynaplan.Planner("nope")
    with pytest.raises(dynaplan.DynaplanError, match="unknown environment `nope`"):
        dynaplan.generate("nope", 1)
    with pytest.raises(dynaplan.DynaplanError):
        dynaplan.generate("2arms", 2, shard="3/2")
    with pytest.raises(dynaplan.DynaplanError):
        dynaplan.generate("2arms", 1, time_model="sometimes")
    with pytest.raises(dynaplan.DynaplanError, match="a learned planner needs"):
        dynaplan.Planner("gnn-te")
    with pytest.raises(dynaplan.DynaplanError):
        dynaplan.Planner("gnn-te", env="2arms", focus=0.5)
    with pytest.raises(dynaplan.DynaplanError):
        dynaplan.Problem.from_scene("/nonexistent/scene.toml")


def test_vertices_are_a_read_only_view_that_outlives_its_problem():
    p = dynaplan.generate("2arms", count=1, seed=9, **SMALL)[0]
    a, b = p.vertices(), p.vertices()
    assert not a.flags.writeable and not a.flags.owndata
    assert a.ctypes.data == b.ctypes.data  # the same memory, not two copies
    with pytest.raises(ValueError):
        a[0, 0] = 1.0
    first = a[p.start].copy()
    del p, b
    import gc

    gc.collect()
    assert np.array_equal(a[0], first)  # the array keeps the roadmap alive


def test_train_runs_the_cli_schedule_and_resumes(tmp_path):
    small = dict(count=4, vertices=60, k=8)
    train = dynaplan.generate("2arms", seed=11, **small)
    out = tmp_path / "m"
    first = dynaplan.train(train, out, epochs=1, dagger_rounds=1, round_epochs=1, seed=3)
    assert [e["epoch"] for e in first["epochs"]] == [1, 2]
    assert first["rounds"] == 1
    for f in ["m.json", "m.bpk", "m.train.json", "m.log.csv", "m-bc.json"]:
        assert (tmp_path / f).exists(), f
    # the trained model plans
    p = dynaplan.Planner("gnn-te", env="2arms", model=str(tmp_path / "m.json"))
    assert p.plan(train[0]).stats()["edge_checks"] > 0
    # a resumed run keeps its options, and may add rounds
    with pytest.raises(dynaplan.DynaplanError, match="--seed"):
        dynaplan.train(train, out, epochs=1, dagger_rounds=1, round_epochs=1, seed=4, resume=True)
    more = dynaplan.train(train, out, epochs=1, dagger_rounds=2, round_epochs=1, seed=3, resume=True)
    assert more["rounds"] == 2 and len(more["epochs"]) == 3
    # a trained model is not replaced without resume
    with pytest.raises(dynaplan.DynaplanError, match="already"):
        dynaplan.train(train, out, epochs=1, seed=3)


def test_every_declared_planner_option_is_a_keyword_of_planner():
    import inspect
    keywords = inspect.signature(dynaplan.Planner).parameters
    declared = 0
    for name, _ in dynaplan.planners():
        for option, doc in dynaplan.planner_params(name):
            assert option in keywords, f"{name} declares {option}, which Planner() lacks"
            assert doc
            declared += 1
    assert declared > 0
    assert dynaplan.planner_params("sipp") == []
    with pytest.raises(dynaplan.DynaplanError, match="unknown planner"):
        dynaplan.planner_params("nope")

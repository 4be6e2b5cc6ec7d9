"""Replanning from Python: the step-by-step loop (revise at the current step, advance) against a
simulated truth, whole scenarios beside the plan-once baseline, and bad revisions refused."""

import numpy as np
import pytest

import dynaplan

SMALL = dict(vertices=200, k=20)


@pytest.fixture(scope="module")
def problems():
    return dynaplan.generate("2arms", count=4, seed=5, time_model="continuous", **SMALL)


def test_the_loop_revises_and_reaches_the_goal(problems):
    problem = problems[0]
    truth = dynaplan.Truth(problem, "stop", seed=2)
    r = dynaplan.Replanner(problem, "lazy-sipp")
    goal = problem.vertices()[problem.goal]
    events = set(truth.events())
    for _ in range(200):
        t = r.step
        if t > 0 and (t % 5 == 0 or t in events):
            out = r.revise(t, truth.predicted_trajectories(t))
            assert set(out) == {"still_valid", "replanned", "plan_found", "retimed", "latency_ms"}
        if r.arrived:
            break
        r.advance()
    assert r.arrived
    ex = r.executed()
    assert ex.shape[1] == 2 and len(ex) == r.step + 1
    np.testing.assert_array_equal(ex[-1], goal)


def test_a_scenario_reports_the_replanner_beside_plan_once(problems):
    out = dynaplan.replan_scenario(problems[1], "speed", seed=1)
    for key in ("replanning", "plan_once"):
        assert set(out[key]) == {"reached", "arrival", "collision", "success"}
    assert out["replanning"]["collision"] is None


def test_bad_revisions_raise_one_clear_error(problems):
    problem = problems[2]
    truth = dynaplan.Truth(problem, "speed", seed=0)
    r = dynaplan.Replanner(problem)
    r.advance()
    r.advance()
    with pytest.raises(dynaplan.DynaplanError, match="revision at step 1 while the robot is at step 2"):
        r.revise(1, truth.predicted_trajectories(2))
    with pytest.raises(dynaplan.DynaplanError, match="0 trajectories given"):
        r.revise(2, [])
    bad = truth.predicted_trajectories(2)
    bad[0][3, 1] = np.nan
    with pytest.raises(dynaplan.DynaplanError, match="obstacle arm 0.*step 3"):
        r.revise(2, bad)
    with pytest.raises(dynaplan.DynaplanError, match="unknown deviation"):
        dynaplan.Truth(problem, "teleport")
    # nothing lost: the loop goes on
    assert r.revise(2, truth.predicted_trajectories(2))["plan_found"]


def test_predictions_as_sets_and_a_deadline(problems):
    problem = problems[3]
    truth = dynaplan.Truth(problem, "random-walk", seed=4)
    spreads = truth.spreads(5, lookahead=1)
    assert len(spreads) == 1 and spreads[0].shape == (len(truth.predicted_trajectories(5)[0]),)
    assert spreads[0][5] == 0.0 and spreads[0].max() > 0.0
    assert dynaplan.Truth(problem, "stop", seed=4).spreads(5) == [None]
    r = dynaplan.Replanner(problem, "lazy-sipp", deadline_ms=50.0)
    for _ in range(5):
        r.advance()
    out = r.revise(5, truth.predicted_trajectories(5), spreads=spreads)
    assert set(out) == {"still_valid", "replanned", "plan_found", "retimed", "latency_ms"}
    assert isinstance(r.unresolved, bool)
    # the options: no retiming, a search cut short going on at the next steps
    other = dynaplan.Replanner(problem, "lazy-sipp", deadline_ms=50.0, retime=False, resume=True)
    for _ in range(5):
        other.advance()
    assert not other.revise(5, truth.predicted_trajectories(5), spreads=spreads)["retimed"]
    # remembering or not, the same revisions
    runs = [dynaplan.Replanner(problem, "lazy-sipp", remember=m) for m in (True, False)]
    for step in range(1, 25):
        outs = []
        for run in runs:
            run.advance()
            if step % 3 == 0:
                out = run.revise(step, truth.predicted_trajectories(step))
                outs.append({k: v for k, v in out.items() if k != "latency_ms"})
        assert len(set(map(str, outs))) <= 1, step
    with pytest.raises(dynaplan.DynaplanError, match="2 spreads given"):
        r.revise(5, truth.predicted_trajectories(5), spreads=[None, None])
    bad = [spreads[0].copy()]
    bad[0][7] = np.nan
    with pytest.raises(dynaplan.DynaplanError, match="spread of obstacle arm 0, step 7"):
        r.revise(5, truth.predicted_trajectories(5), spreads=bad)
    with pytest.raises(dynaplan.DynaplanError, match="deadline_ms 0"):
        dynaplan.Replanner(problem, deadline_ms=0.0)
    s = dynaplan.replan_scenario(problem, "random-walk", seed=4, spread=1)
    assert set(s["replanning"]) == {"reached", "arrival", "collision", "success"}
    with pytest.raises(dynaplan.DynaplanError, match="spread must be"):
        dynaplan.replan_scenario(problem, "random-walk", spread="soon")

"""dynaplan's checker inside OMPL: a space-time planning problem (joints × time) solved by OMPL's
RRT, with `dynaplan.World` as its StateValidityChecker and MotionValidator.

OMPL's states here are a configuration and a time (in steps). A state is valid where the ego is
free at that time (`World.is_free_at`); a motion is valid where time goes forward no faster than
the world's speed limit allows and the ego is free along it (`World.segment_free`, sampled at
eight instants a step). The goal is the goal configuration at any step from the earliest
arrival the speed limit allows to a time bound (RRT's goal bias samples them), the bound grown
until a path is found; the path is then checked as
dynaplan's goal test asks (the goal pose held free until the obstacles rest) and set beside
SIPP's optimum on dynaplan's roadmap.

    pip install crates/dynaplan-py ompl==2.0.1
    python crates/dynaplan-py/examples/ompl_space_time.py [COUNT] [ITERATIONS] [--scene FILE]

COUNT random 2arms problems (default 5), at most ITERATIONS of RRT per problem (default 20000,
a budget in iterations rather than seconds so that, with OMPL's random seed set, every run
plans the same paths), and the scene file given, if any. Exits non-zero if a path OMPL reports
fails dynaplan's own checks.
"""

import argparse
import math
import os
import sys

import dynaplan
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou


# how far RRT extends its tree at once: this many steps of time (and as far in joints)
RANGE_STEPS = 8


class SpaceTimeMotions(ob.MotionValidator):
    """OMPL's motion validator over joints × time, answered by a dynaplan World (the time
    coordinate is scaled by the speed limit: a step is `world.speed` long)."""

    def __init__(self, si, world, dof):
        super().__init__(si)
        self.world, self.dof = world, dof

    def checkMotion(self, s1, s2, *_):
        q1 = [s1[i] for i in range(self.dof)]
        q2 = [s2[i] for i in range(self.dof)]
        t1, t2 = s1[self.dof] / self.world.speed, s2[self.dof] / self.world.speed
        if t2 <= t1 or math.dist(q1, q2) > self.world.speed * (t2 - t1):
            return False  # backwards in time, or faster than the speed limit
        return self.world.segment_free(q1, t1, q2, t2)


def plan_with_ompl(world, start, goal, start_time, iterations):
    """`plan_within` under growing time bounds (10, 20, 40 steps after the earliest arrival,
    then three horizons), the iterations shared among them: a late bound lets RRT arrive late."""
    earliest = start_time + math.ceil(math.dist(start, goal) / world.speed)
    bounds = [earliest + 10, earliest + 20, earliest + 40, max(3 * world.horizon, earliest + 80)]
    for last in bounds:
        path = plan_within(world, start, goal, start_time, last, iterations // len(bounds))
        if path is not None:
            return path
    return None


def plan_within(world, start, goal, start_time, last, iterations):
    """RRT over joints × time (up to step `last`) from (start, start_time) to the goal
    configuration at every step it could be reached; the path as (configuration, time) pairs,
    or None. OMPL sees time scaled by the speed limit, so that a motion at the limit runs at
    45° to the time axis and the planner's distances weigh joints and time alike."""
    dof, scale = world.dof, world.speed
    space = ob.RealVectorStateSpace(dof + 1)
    bounds = ob.RealVectorBounds(dof + 1)
    for i, (lo, hi) in enumerate(world.joint_limits()):
        bounds.setLow(i, float(lo))
        bounds.setHigh(i, float(hi))
    bounds.setLow(dof, start_time * scale)
    bounds.setHigh(dof, last * scale)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)

    def valid(s):
        return world.is_free_at([s[i] for i in range(dof)], s[dof] / scale)

    si.setStateValidityChecker(valid)
    motions = SpaceTimeMotions(si, world, dof)
    si.setMotionValidator(motions)
    si.setup()
    pdef = ob.ProblemDefinition(si)
    s = space.allocState()
    for i in range(dof):
        s[i] = float(start[i])
    s[dof] = start_time * scale
    pdef.addStartState(s)
    goals = ob.GoalStates(si)
    earliest = start_time + math.ceil(math.dist(start, goal) / world.speed)
    for t in range(min(earliest, last), last + 1):
        g = space.allocState()
        for i in range(dof):
            g[i] = float(goal[i])
        g[dof] = t * scale
        goals.addState(g)
    pdef.setGoal(goals)
    planner = og.RRT(si)
    planner.setGoalBias(0.2)
    planner.setRange(scale * RANGE_STEPS)
    planner.setProblemDefinition(pdef)
    planner.setup()
    done = [0]

    def spent():
        done[0] += 1
        return done[0] > iterations

    if not planner.solve(ob.PlannerTerminationCondition(spent)) or not pdef.hasExactSolution():
        return None
    path = pdef.getSolutionPath()
    return [
        ([path.getState(k)[i] for i in range(dof)], path.getState(k)[dof] / scale)
        for k in range(path.getStateCount())
    ]


def holds_the_goal(world, goal, arrival):
    """dynaplan's goal test: the goal pose free from the arrival until the obstacles rest (at
    every step, and at 32 instants a step between)."""
    rest = world.horizon - 1
    if arrival >= rest:
        return world.is_free_at(goal, arrival)  # nothing moves any more
    steps = range(math.ceil(arrival), rest + 1)
    return world.segment_free(goal, arrival, goal, rest, per_step=32) and all(
        world.is_free(goal, t) for t in steps
    )


def run(label, problem, iterations):
    """Plans one problem with OMPL and checks the path: whether no reported path failed, and
    the arrival over SIPP's (None without a path)."""
    world = problem.world()
    q = problem.vertices()
    start, goal = q[problem.start].tolist(), q[problem.goal].tolist()
    path = plan_with_ompl(world, start, goal, problem.start_time, iterations)
    counts = world.counts()
    sipp = dynaplan.plan(problem, "sipp")
    if path is None:
        print(f"{label}: OMPL found no path in {iterations} iterations; SIPP arrives at step {sipp.arrival}")
        return True, None
    arrival = path[-1][1]
    # the path again, through the world's checks at four times the planner's resolution
    check = problem.world()
    free = all(
        check.segment_free(a, ta, b, tb, per_step=32)
        for (a, ta), (b, tb) in zip(path[:-1], path[1:])
    ) and holds_the_goal(check, goal, arrival)
    print(
        f"{label}: OMPL RRT arrives at {arrival:.1f} ({len(path)} states, "
        f"{counts['collision_checks']} collision checks), SIPP on its roadmap at step "
        f"{sipp.arrival}; the path {'passes' if free else 'FAILS'} dynaplan's checks"
    )
    return free, arrival / sipp.arrival


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("count", nargs="?", type=int, default=5)
    parser.add_argument("iterations", nargs="?", type=int, default=20000)
    parser.add_argument("--seed", type=int, default=1, help="OMPL's random seed")
    parser.add_argument("--scene", help="also plan this scene file")
    args = parser.parse_args()
    ou.setLogLevel(ou.LOG_WARN)
    ou.RNG.setSeed(args.seed)
    ok, ratios = True, []
    for i, p in enumerate(dynaplan.generate("2arms", count=args.count, seed=21, vertices=300, k=20)):
        free, ratio = run(f"2arms problem {i}", p, args.iterations)
        ok &= free
        ratios.append(ratio)
    solved = [r for r in ratios if r is not None]
    print(
        f"2arms: OMPL's RRT solved {len(solved)} of {len(ratios)} in {args.iterations} iterations each"
        + (f", arriving at {sum(solved) / len(solved):.3f} of SIPP's arrival on its roadmap" if solved else "")
    )
    if args.scene:
        free, _ = run(args.scene, dynaplan.Problem.from_scene(args.scene), args.iterations)
        ok &= free
    sys.stdout.flush()
    # OMPL's nanobind bindings report leaked instances at interpreter teardown (their
    # reference counting, not this script's): skip the teardown
    os._exit(0 if ok else 1)


if __name__ == "__main__":
    main()

"""dynaplan from Python: motion planning for robot arms among moving obstacles.

Problem generation (seeded, sharded), `.dps` problem sets, SIPP and the other planners by name,
plans with their stats and joint trajectories, the plan validator, the expert's decisions for
imitation and evaluation into records — the Rust library, through its own API::

    import dynaplan
    problems = dynaplan.generate("2arms", count=4, seed=1)
    plan = dynaplan.plan(problems[0], "sipp")
    print(plan.arrival, plan.stats()["collision_checks"])
"""

from ._dynaplan import (
    DynaplanError,
    InvalidPlanError,
    NoSafeTimingError,
    Plan,
    Planner,
    Problem,
    ProblemSet,
    Replanner,
    Truth,
    World,
    __version__,
    environments,
    evaluate,
    expert_decisions,
    generate,
    plan,
    planner_params,
    replan_scenario,
    planners,
    train,
    validate,
)

__all__ = [
    "DynaplanError",
    "InvalidPlanError",
    "NoSafeTimingError",
    "Plan",
    "Planner",
    "Problem",
    "ProblemSet",
    "Replanner",
    "Truth",
    "World",
    "__version__",
    "environments",
    "evaluate",
    "expert_decisions",
    "generate",
    "plan",
    "planner_params",
    "replan_scenario",
    "planners",
    "train",
    "validate",
]

"""Type stubs of the extension module (see the Rust sources in crates/dynaplan-py/src)."""

from os import PathLike
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

class DynaplanError(Exception):
    """An error of the dynaplan library, with its message."""

class InvalidPlanError(DynaplanError):
    """A plan the validator rejects."""

_Path = Union[str, PathLike[str]]

class Problem:
    """One planning problem: a roadmap, a world of moving obstacles, a start and a goal."""

    @staticmethod
    def from_scene(path: _Path) -> Problem: ...
    @property
    def env(self) -> Optional[str]: ...
    @property
    def dof(self) -> int: ...
    @property
    def horizon(self) -> int: ...
    @property
    def start(self) -> int: ...
    @property
    def goal(self) -> int: ...
    @property
    def start_time(self) -> int: ...
    @property
    def goal_test(self) -> str: ...
    @property
    def optimal_arrival(self) -> Optional[int]: ...
    @property
    def joint_names(self) -> list[str]: ...
    def vertices(self) -> npt.NDArray[np.float64]: ...
    def edges(self) -> npt.NDArray[np.int64]: ...
    def edge_steps(self) -> npt.NDArray[np.int64]: ...
    def tokens(self) -> npt.NDArray[np.float32]: ...
    def obstacle_trajectories(self) -> list[npt.NDArray[np.float64]]: ...

class ProblemSet:
    """A set of problems, as `dynaplan generate` writes it (`.dps`)."""

    @staticmethod
    def read(path: _Path) -> ProblemSet: ...
    def write(self, path: _Path) -> None: ...
    @property
    def env(self) -> str: ...
    @property
    def hard(self) -> bool: ...
    @property
    def seed(self) -> Optional[int]: ...
    def __len__(self) -> int: ...
    def __getitem__(self, index: int) -> Problem: ...
    def problems(self) -> list[Problem]: ...

class Plan:
    """A planner's plan of a problem (or why there is none) and what it cost."""

    @property
    def success(self) -> bool: ...
    @property
    def failure(self) -> Optional[str]: ...
    @property
    def arrival(self) -> Optional[int]: ...
    @property
    def failure_kind(self) -> Optional[str]: ...
    def waypoints(self) -> npt.NDArray[np.int64]: ...
    def configurations(self) -> npt.NDArray[np.float64]: ...
    def stats(self) -> dict[str, Union[int, float]]: ...
    def trajectory(self, step_seconds: Optional[float] = None) -> dict[str, Any]: ...

class Planner:
    """A planner made by name from dynaplan's registry."""

    def __init__(
        self,
        name: str,
        env: Optional[str] = None,
        model: Optional[_Path] = None,
        backend: str = "fused",
        budget: int = 200,
        loops: Optional[int] = None,
        focus: Optional[float] = None,
        max_waits: Optional[int] = None,
        plan_attempts: int = 1,
        whole_encode: bool = False,
        backtracking: Optional[str] = None,
        model_variant: Optional[str] = None,
    ) -> None: ...
    @property
    def name(self) -> str: ...
    def plan(self, problem: Problem) -> Plan: ...
    def plan_many(
        self, problems: Sequence[Problem], threads: Optional[int] = None
    ) -> list[Plan]: ...

def environments() -> list[str]: ...
def planners() -> list[tuple[str, str]]: ...
def planner_params(name: str) -> list[tuple[str, str]]: ...
def generate(
    env: str,
    count: int,
    seed: int = 0,
    hard: bool = False,
    vertices: int = 1000,
    k: int = 50,
    time_model: Optional[str] = None,
    shard: Optional[str] = None,
) -> ProblemSet: ...
def plan(problem: Problem, planner: str = "sipp", model: Optional[_Path] = None) -> Plan: ...
def validate(
    problem: Problem, waypoints: Union[Sequence[Sequence[int]], npt.NDArray[np.int64]]
) -> None: ...
def expert_decisions(problem: Problem) -> npt.NDArray[np.int64]: ...
def evaluate(
    problems: ProblemSet,
    planners: Sequence[str],
    model: Optional[_Path] = None,
    threads: Optional[int] = None,
) -> list[dict[str, Any]]: ...

def train(
    train: ProblemSet,
    out: _Path,
    epochs: int,
    val: Optional[ProblemSet] = None,
    mine: Optional[ProblemSet] = None,
    dagger_rounds: int = 0,
    dagger_problems: int = 0,
    round_epochs: int = 2,
    mine_per_round: int = 50,
    variant: str = "full",
    labels: str = "per-step",
    seed: int = 0,
    lr: float = 1e-3,
    accumulation: int = 10,
    min_loops: int = 1,
    max_loops: int = 9,
    checkpoint_every: int = 1,
    backend: str = "flex",
    resume: bool = False,
) -> dict[str, Any]: ...

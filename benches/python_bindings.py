"""Issue #19: problems generated and solved by SIPP per second, from Python (the bindings) and
from the command line, side by side in one run.

Each round, alternately: Python generates COUNT problems (`dynaplan.generate`) and SIPP plans
them all (`Planner("sipp").plan_many`); the CLI generates the same problems
(`dynaplan generate --out`) and evaluates SIPP on them (`dynaplan eval --planners sipp`). Both use
every core. Prints the median rate of each over the rounds and the bindings' overhead.

    target/py-venv/bin/python benches/python_bindings.py [--count 100] [--rounds 3]
        [--env 2arms] [--cli target/release/dynaplan]
"""

import argparse
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import dynaplan


def python_round(env, count, seed):
    start = time.perf_counter()
    problems = dynaplan.generate(env, count=count, seed=seed)
    plans = dynaplan.Planner("sipp").plan_many(problems.problems())
    elapsed = time.perf_counter() - start
    assert all(p.success for p in plans)
    return elapsed


def cli_round(cli, env, count, seed, work):
    out = Path(work) / f"{env}-{seed}.dps"
    start = time.perf_counter()
    subprocess.run(
        [cli, "generate", "--env", env, "--count", str(count), "--seed", str(seed), "--out", str(out),
         "--quiet", "--force"],
        check=True, stdout=subprocess.DEVNULL)
    subprocess.run(
        [cli, "eval", "--problems", str(out), "--planners", "sipp", "--quiet", "--json"],
        check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--count", type=int, default=100)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--env", default="2arms")
    ap.add_argument("--cli", default="target/release/dynaplan")
    a = ap.parse_args()
    py, cli = [], []
    with tempfile.TemporaryDirectory() as work:
        for r in range(a.rounds):
            seed = 1000 + r
            py.append(python_round(a.env, a.count, seed))
            cli.append(cli_round(a.cli, a.env, a.count, seed, work))
    rate_py = a.count / statistics.median(py)
    rate_cli = a.count / statistics.median(cli)
    print(f"{a.env}, {a.count} problems a round, {a.rounds} rounds (medians)")
    print(f"| path | problems generated and solved by SIPP per second | seconds per round |")
    print(f"|---|---|---|")
    print(f"| Python bindings | {rate_py:.1f} | {', '.join(f'{x:.2f}' for x in py)} |")
    print(f"| command line | {rate_cli:.1f} | {', '.join(f'{x:.2f}' for x in cli)} |")
    print(f"bindings' overhead: {100 * (rate_cli / rate_py - 1):+.1f}% of the CLI's time")


if __name__ == "__main__":
    main()

"""Issue #19: the evaluation of docs/results.md sharded over a Dask cluster through the Python
bindings, checked against the same evaluation in one process.

Each task generates one shard of the set (`dynaplan.generate(..., shard="I/N")`, the same
problems `dynaplan generate --shard` draws) and evaluates the planners on it with one thread;
the driver joins the records and compares them, wall times aside, with one in-process
`dynaplan.evaluate` of the whole set. With no --scheduler it starts a local cluster of
--workers processes; give a scheduler's address to use a real one (every worker needs the
package installed and the repository's fixtures at the same path).

    target/py-venv/bin/python benches/dask_eval.py [--env 2arms] [--count 40] [--shards 8]
        [--planners sipp,lazy-sipp,dijkstra-h] [--workers 2] [--scheduler tcp://host:8786]
"""

import argparse
import time


def shard_records(env, count, seed, shard, planners, vertices, k):
    import dynaplan

    problems = dynaplan.generate(env, count=count, seed=seed, shard=shard, vertices=vertices, k=k)
    return dynaplan.evaluate(problems, planners, threads=1)


def key(record):
    return (record["seed"], record["planner"])


def strip(record):
    return {k: v for k, v in record.items() if k not in ("wall_ms", "problem")}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--env", default="2arms")
    ap.add_argument("--count", type=int, default=40)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--shards", type=int, default=8)
    ap.add_argument("--planners", default="sipp,lazy-sipp,dijkstra-h")
    ap.add_argument("--vertices", type=int, default=1000)
    ap.add_argument("--k", type=int, default=50)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scheduler")
    a = ap.parse_args()
    planners = a.planners.split(",")

    from dask.distributed import Client, LocalCluster

    cluster = None
    if a.scheduler:
        client = Client(a.scheduler)
    else:
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True)
        client = Client(cluster)
    start = time.perf_counter()
    futures = [
        client.submit(shard_records, a.env, a.count, a.seed, f"{i}/{a.shards}", planners,
                      a.vertices, a.k, pure=False)
        for i in range(a.shards)
    ]
    sharded = [r for f in futures for r in f.result()]
    cluster_s = time.perf_counter() - start
    client.close()
    if cluster is not None:
        cluster.close()

    import dynaplan

    start = time.perf_counter()
    whole = dynaplan.evaluate(
        dynaplan.generate(a.env, count=a.count, seed=a.seed, vertices=a.vertices, k=a.k), planners)
    local_s = time.perf_counter() - start
    same = sorted(map(strip, sharded), key=key) == sorted(map(strip, whole), key=key)
    print(f"{len(sharded)} records from {a.shards} shards on "
          f"{a.scheduler or f'a local cluster of {a.workers} workers'} in {cluster_s:.1f} s; "
          f"one process: {len(whole)} records in {local_s:.1f} s")
    for name in planners:
        runs = [r for r in sharded if r["planner"] == name]
        print(f"  {name}: {sum(r['success'] for r in runs)}/{len(runs)} solved")
    if not same:
        raise SystemExit("the sharded records differ from the single-process ones")
    print("the sharded records equal the single-process ones (wall times aside)")


if __name__ == "__main__":
    main()

#!/usr/bin/env bash
# Issue #18: the learned planners against lazy SIPP in wall time on the held-out sets of
# docs/results.md (one thread, one run): lazy SIPP, the hybrid (GNN-TE depth-first under 200
# edge attempts, then lazy SIPP), auto (lazy SIPP under a budget worth one encode, then the
# hybrid) and GNN-TE depth-first alone, with a given model and focus. Prints per set the mean
# and median wall time, success and path time ratio of each, and the oracle that picks the faster
# of lazy SIPP and the hybrid per problem (what any per-problem choice between the two could reach
# at best).
#
# Run: benches/auto_vs_lazy.sh ENV MODEL [STRETCH] [SETS_DIR] [WORK_DIR]
#   e.g. benches/auto_vs_lazy.sh 2arms target/models-w16/2arms 1.25
#   MODEL "-" runs the shipped models: hybrid and auto on ENV-fast where it is shipped, GNN-TE
#   depth-first on ENV.
#   LOOPS=N encodes with N message-passing loops instead of the model's.
set -euo pipefail
env=${1:?ENV}
model=${2:?MODEL (a checkpoint without .json)}
stretch=${3:--}
sets=${4:-target/paper-tables}
work=${5:-target/auto-vs-lazy}
mkdir -p "$work"
cargo build --release -p dynaplan-cli
bin=${DYNAPLAN_BIN:-target/release/dynaplan}
opts=()
[ "$model" = - ] || opts=(--model "$model")
[ "$stretch" = - ] || opts+=(--focus "$stretch")
[ -z "${LOOPS:-}" ] || opts+=(--loops "$LOOPS")
for s in $env $env-hard; do
  RAYON_NUM_THREADS=1 $bin eval --problems "$sets/$s.dps" --time-model discrete --quiet \
    --planners lazy-sipp,hybrid,auto,gnn-te-dfs "${opts[@]}" \
    --runs "$work/$s.runs.json" --json > "$work/$s.json"
done
python3 - "$work" "$env" "$model" "$stretch" <<'PY'
import json, os, statistics as st, sys
work, env, model, stretch = sys.argv[1:]
print(f"model {model}, focus {stretch}, loops {os.environ.get('LOOPS') or 'the model' + chr(39) + 's'}")
print("| set | planner | success | path time ratio | wall mean | wall median |")
print("|---|---|---|---|---|---|")
for s in (env, env + "-hard"):
    r = json.load(open(f"{work}/{s}.json"))["planners"]
    runs = json.load(open(f"{work}/{s}.runs.json"))
    for name in ("lazy-sipp", "hybrid", "auto", "gnn-te-dfs"):
        g = r[name]
        print(f"| {s} | {name} | {100 * g['success_rate']:.1f}% | {100 * g['path_time_ratio']:.1f}% | "
              f"{g['wall_ms']:.2f} ms | {g['wall_ms_median']:.2f} ms |")
    p = runs["planners"]
    wall = lambda n: [x["stats"]["wall_ms"] for x in runs["runs"][p.index(n)]]
    best = [min(a, b) for a, b in zip(wall("lazy-sipp"), wall("hybrid"))]
    print(f"| {s} | oracle min(lazy SIPP, hybrid) | | | {st.mean(best):.2f} ms | {st.median(best):.2f} ms |")
PY

#!/usr/bin/env bash
# Issue 36: replanning against revised predictions. Freshly drawn held-out sets (2arms and
# kuka7, seed 2036: no training or test set uses it), continuous time, lazy SIPP, one thread; a
# revision every 5 steps and at the events; per deviation kind the omniscient SIPP's solved
# count, the replanner's successes and collisions with the true obstacles (the independent
# sampled check, 20 instants a step), the plan-once baseline's, arrival over the omniscient
# optimum, and the revision latency (all revisions, and those that replanned: p50/p99).
#
# Run: benches/replanning.sh [N_2ARMS [N_KUKA7 [WORK_DIR [PLANNER [REPLAN OPTIONS...]]]]]
#      (defaults 200, 100; e.g. `benches/replanning.sh 200 100 target/replanning lazy-sipp
#      --search-budget 100` for a bounded latency)
set -euo pipefail
n2=${1:-200} n7=${2:-100} work=${3:-target/replanning} planner=${4:-lazy-sipp}
shift $(( $# < 4 ? $# : 4 ))
bin=target/release/dynaplan
cargo build --release -p dynaplan-cli --quiet
mkdir -p "$work"
"$bin" generate --env 2arms --count "$n2" --seed 2036 --out "$work/2arms.dps" --quiet --force
"$bin" generate --env kuka7 --count "$n7" --seed 2036 --out "$work/kuka7.dps" --quiet --force
for env in 2arms kuka7; do
  RAYON_NUM_THREADS=1 "$bin" replan --problems "$work/$env.dps" --time-model continuous \
    --planner "$planner" --quiet --runs "$work/$env-runs.jsonl" "$@"
done

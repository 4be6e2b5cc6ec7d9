#!/usr/bin/env bash
# Issue 34: what a user sees of the batched checks — the mean and median `wall_ms` of
# `RAYON_NUM_THREADS=1 dynaplan eval` for two builds of the CLI, side by side in one run
# (alternating, ROUNDS times), on freshly drawn random 2arms and kuka7 sets in both time models,
# with the collision checks (which must be equal: the batched checks count as the scalar ones).
#
# Run: benches/batched_checks.sh OLD_BINARY NEW_BINARY [PLANNERS [COUNT [ROUNDS [WORK_DIR]]]]
#   e.g. build the commit before the change in a worktree (git worktree add ../old <commit>;
#   cargo build --release -p dynaplan-cli there) and pass its target/release/dynaplan.
set -euo pipefail
old=$1 new=$2 planners=${3:-sipp} count=${4:-40} rounds=${5:-2} work=${6:-target/batched-checks}
mkdir -p "$work"
for env in 2arms kuka7; do
  "$new" generate --env "$env" --count "$count" --seed 11 --out "$work/$env.dps" --quiet --force
done
for env in 2arms kuka7; do
  for model in discrete continuous; do
    for round in $(seq "$rounds"); do
      for side in old new; do
        bin=$([ "$side" = old ] && echo "$old" || echo "$new")
        RAYON_NUM_THREADS=1 "$bin" eval --problems "$work/$env.dps" --planners "$planners" \
          --time-model "$model" --json --quiet 2>/dev/null |
          python3 -c "
import json, sys
d = json.load(sys.stdin)
for name, p in d['planners'].items():
    print(f\"$env $model round $round $side {name}: wall_ms mean {p['wall_ms']:.2f} \"
          f\"median {p['wall_ms_median']:.2f}, collision checks {p['collision_checks']:.1f}\")"
      done
    done
  done
done

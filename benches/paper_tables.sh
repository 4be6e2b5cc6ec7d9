#!/usr/bin/env bash
# Regenerates the problem sets and the tables of docs/results.md.
#
#   benches/paper_tables.sh [OUT_DIR] [COUNT] [HARD_COUNT]
#
# Random sets: COUNT problems per environment (default 100), seed 1, the paper's settings
# (1000 samples, k = 50, T = 40). Hard sets (Dijkstra-H fails, SIPP solves): HARD_COUNT per
# environment (default 100), seed 2. A count of 0 skips that half. Evaluation runs on one thread (RAYON_NUM_THREADS=1) so the
# wall times are single-core; generation uses every core.
set -euo pipefail
out=${1:-target/paper-tables}
count=${2:-100}
hard=${3:-100}
mkdir -p "$out"
cargo build --release -p dynaplan-cli
bin=target/release/dynaplan
planners=sipp,lazy-sipp,dijkstra-h,dijkstra-h-bt
for env in 2arms 3arms kuka4 kuka5 kuka7 kuka3arms; do
  if [ "$count" -gt 0 ]; then
    $bin generate --env "$env" --count "$count" --seed 1 --out "$out/$env.dps" --quiet
    RAYON_NUM_THREADS=1 $bin eval --problems "$out/$env.dps" --planners "$planners" --quiet --json > "$out/$env.json"
    RAYON_NUM_THREADS=1 $bin eval --problems "$out/$env.dps" --planners "$planners" --quiet
  fi
  if [ "$hard" -gt 0 ]; then
    $bin generate --env "$env" --count "$hard" --seed 2 --hard --out "$out/$env-hard.dps" --quiet
    RAYON_NUM_THREADS=1 $bin eval --problems "$out/$env-hard.dps" --planners "$planners" --quiet --json > "$out/$env-hard.json"
    RAYON_NUM_THREADS=1 $bin eval --problems "$out/$env-hard.dps" --planners "$planners" --quiet
  fi
done

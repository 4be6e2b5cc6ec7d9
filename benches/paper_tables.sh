#!/usr/bin/env bash
# Regenerates the problem sets and the tables of docs/results.md.
#
#   benches/paper_tables.sh [OUT_DIR] [COUNT] [HARD_COUNT]
#
# Random sets: COUNT problems per environment (default 200), seed 1, the paper's settings
# (1000 samples, k = 50, T = 40, each preset's generator: workspace-ik for the iiwa presets,
# the paper's discrete time model: collisions checked at the steps only).
# Every planner runs under the paper's protocol (the CLI's default): one plan on the problem's
# roadmap, no dead-end retry; "-bt" is the reference's backtracking, "-dfs" ours. Hard sets (Dijkstra-H fails, SIPP solves): HARD_COUNT per
# environment (default 200), seed 2. A count of 0 skips that half. Existing sets are extended,
# not redrawn. Evaluation runs on one thread (RAYON_NUM_THREADS=1) so the wall times are
# single-core; generation uses every core.
#
# Per set it writes ENV[-hard].json (every planner; the learned ones with the shipped models
# when fixtures/models/ENV.json exists) with its runs in ENV[-hard].runs.json, ENV[-hard]-retry.json
# (GNN-TE and GNN-TE w. BT with the dead-end retry, ours),
# ENV[-hard]-pair.json (SIPP and GNN-TE alone, from those runs, so that their common successes
# do not depend on Dijkstra-H) and, for 2arms, one 2arms[-hard]-ablation-VARIANT.json per
# shipped ablation model (fixtures/models/2arms-VARIANT, all five trained by one recipe; `full`
# is the network they compare with, the shipped 2arms network trained by that recipe).
# ENVS="2arms kuka7" limits the environments (two such runs side by side use both cores and
# keep each evaluation single-threaded).
# Finally it draws the overall-performance figures random.svg and hard.svg from the reports.
set -euo pipefail
out=${1:-target/paper-tables}
count=${2:-200}
hard=${3:-200}
mkdir -p "$out"
cargo build --release -p dynaplan-cli
bin=${DYNAPLAN_BIN:-target/release/dynaplan}
for env in ${ENVS:-2arms 3arms kuka4 kuka5 kuka7 kuka3arms}; do
  planners=sipp,lazy-sipp,dijkstra-h,dijkstra-h-bt,dijkstra-h-dfs
  learned=0
  if [ -f "fixtures/models/$env.json" ] && [ -f "fixtures/models/$env-bc.json" ]; then
    planners=$planners,gnn-te-bc,gnn-te,gnn-te-bt,gnn-te-dfs,hybrid
    learned=1
  fi
  for kind in random hard; do
    if [ "$kind" = random ]; then n=$count; seed=1; flag=(); suffix=""; else n=$hard; seed=2; flag=(--hard); suffix="-hard"; fi
    [ "$n" -gt 0 ] || continue
    set_file="$out/$env$suffix.dps"
    $bin generate --env "$env" --count "$n" --seed $seed "${flag[@]}" --time-model discrete \
      --out "$set_file" --quiet
    eval_set() { RAYON_NUM_THREADS=1 $bin eval --problems "$set_file" --time-model discrete --quiet "$@"; }
    eval_set --planners "$planners" --runs "$out/$env$suffix.runs.json" --json > "$out/$env$suffix.json"
    echo "evaluated $set_file"
    if [ $learned = 1 ]; then
      # what the dead-end retry (ours: two plans, the second on a roadmap grown by 200 samples)
      # adds to the paper's protocol; results_table.py shows these rows as "+ retry (ours)"
      eval_set --planners gnn-te,gnn-te-bt --plan-attempts 2 --json > "$out/$env$suffix-retry.json"
      # SIPP and GNN-TE alone: the same runs, their common successes among themselves
      $bin merge "$out/$env$suffix.runs.json" --planners sipp,gnn-te --json > "$out/$env$suffix-pair.json"
      if [ "$env" = 2arms ]; then
        for variant in full no-te no-global no-local basic; do
          # the ablations and the `full` network they compare with (2arms-full), trained by
          # one recipe (the short one: docs/training.md)
          model="fixtures/models/2arms-$variant"
          [ -f "$model.json" ] || continue
          eval_set --planners sipp,gnn-te --model "$model" --json \
            > "$out/2arms$suffix-ablation-$variant.json"
        done
      fi
    fi
  done
done
# the overall-performance figures over every environment evaluated so far
for kind in random hard; do
  suffix=""; [ "$kind" = hard ] && suffix="-hard"
  reports=()
  for env in 2arms 3arms kuka4 kuka5 kuka7 kuka3arms; do
    [ -s "$out/$env$suffix.json" ] && reports+=("$out/$env$suffix.json")
  done
  if [ ${#reports[@]} -gt 0 ]; then
    $bin plot "${reports[@]}" --title "$kind problems" --out "$out/$kind.svg"
  fi
done

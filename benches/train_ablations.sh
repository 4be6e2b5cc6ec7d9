#!/usr/bin/env bash
# Trains the paper's ablations of GNN-TE on 2arms (fixtures/models/2arms-VARIANT.{json,bpk}).
#
#   benches/train_ablations.sh [VARIANT ...]   # default: full no-te no-global no-local basic
#
# One recipe for all five: 800 training problems (seed 100, 200 samples, k = 20), 50
# validation problems (seed 200), 6 epochs of behaviour cloning, no DAgger, seed 0. `full` is
# the full network trained the same way (fixtures/models/2arms-full), which every ablation
# compares with (`--planners gnn-te --model fixtures/models/2arms-full`). Resumable like
# train_models.sh; work files go to target/models/ablations/ (override with MODELS_WORK=DIR).
set -euo pipefail
work=${MODELS_WORK:-target/models/ablations}
variants=("$@")
[ ${#variants[@]} -gt 0 ] || variants=(full no-te no-global no-local basic)
mkdir -p "$work" fixtures/models
cargo build --release -p dynaplan-cli
bin="$work/dynaplan.$$"
cp target/release/dynaplan "$bin"
trap 'rm -f "$bin"' EXIT
# the shipped models were trained in the paper's discrete time model
small=(--vertices 200 --k 20 --time-model discrete --quiet)
env=2arms
$bin generate --env $env --count 800 --seed 100 "${small[@]}" --out "$work/$env-train.dps"
$bin generate --env $env --count 50 --seed 200 "${small[@]}" --out "$work/$env-val.dps"
for variant in "${variants[@]}"; do
  out="$work/$env-$variant"
  resume=()
  [ -f "$out.train.json" ] && resume=(--resume)
  $bin train --env $env --variant "$variant" --train "$work/$env-train.dps" \
    --val "$work/$env-val.dps" --epochs 6 --seed 0 --out "$out" "${resume[@]}"
  cp "$out.json" "$out.bpk" fixtures/models/
  echo "shipped fixtures/models/$env-$variant.{json,bpk}"
done

#!/usr/bin/env bash
# Trains the paper's ablations of GNN-TE on 2arms (fixtures/models/2arms-VARIANT.{json,bpk}).
#
#   benches/train_ablations.sh [VARIANT ...]   # default: no-te no-global no-local basic
#
# Same data and seed as benches/train_models.sh, behaviour cloning only (its 6 epochs, no
# DAgger), so each ablation compares with the full network's behaviour-cloning model
# fixtures/models/2arms-bc (`--planners gnn-te-bc`). Resumable like train_models.sh.
set -euo pipefail
work=${MODELS_WORK:-target/models}
variants=("$@")
[ ${#variants[@]} -gt 0 ] || variants=(no-te no-global no-local basic)
mkdir -p "$work" fixtures/models
cargo build --release -p dynaplan-cli
bin="$work/dynaplan.$$"
cp target/release/dynaplan "$bin"
trap 'rm -f "$bin"' EXIT
small=(--vertices 200 --k 20 --quiet)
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

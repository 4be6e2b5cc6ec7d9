#!/usr/bin/env bash
# Trains the shipped GNN-TE models (fixtures/models/ENV.{json,bpk} and ENV-bc.{json,bpk}).
#
#   benches/train_models.sh [ENV ...]        # default: all six environments
#
# The recipe (docs/training.md): small training graphs (200 samples, k = 20; the network does
# not depend on the graph's size), 1200 training problems (seed 100), 50 validation problems
# (seed 200), a pool of 250 hard problems for mining (seed 300), up to 40 of which each DAgger
# round mines (the pool problems the model fails on); 10 epochs of behaviour cloning, then 5
# DAgger rounds, each followed by 3 epochs. The iiwa environments train late-edge-attention
# networks (over 1-4 loops, encoding with one).
# Everything is seeded and resumable: run the same command again after an interruption and it
# continues where it stopped (problem sets resume, training resumes from its checkpoint).
# Work files go to target/models/ (override with MODELS_WORK=DIR).
set -euo pipefail
work=${MODELS_WORK:-target/models}
# LABELS=followable trains with the followable labels (docs/training.md); SHIP=0 leaves
# fixtures/models/ alone (for experiments)
labels=${LABELS:-per-step}
ship=${SHIP:-1}
# TRAIN_ARGS="--width 16 --loops 2" passes more options to `dynaplan train` (issue 18's smaller
# networks; with SHIP=0 and a MODELS_WORK of their own)
read -r -a extra <<< "${TRAIN_ARGS:-}"
envs=("$@")
[ ${#envs[@]} -gt 0 ] || envs=(2arms 3arms kuka4 kuka5 kuka7 kuka3arms)
mkdir -p "$work" fixtures/models
cargo build --release -p dynaplan-cli
# a private copy, so that rebuilding the workspace meanwhile does not touch the running binary
bin="$work/dynaplan.$$"
cp target/release/dynaplan "$bin"
trap 'rm -f "$bin"' EXIT
# the shipped models were trained in the paper's discrete time model
small=(--vertices 200 --k 20 --time-model discrete --quiet)
for env in "${envs[@]}"; do
  train=1200 pool=250 mine=40 schedule=(--epochs 10 --dagger-rounds 5 --round-epochs 3)
  network=()
  case $env in
    2arms|3arms) ;;
    # the iiwa models: late edge attention (issue 18: the planar network's quality at a sixth of
    # its encode and a third of its epoch), trained over 1-4 loops, encoding with one
    *) network=(--variant late-edge-attention --loops 1 --max-loops 4) ;;
  esac
  $bin generate --env "$env" --count $train --seed 100 "${small[@]}" --out "$work/$env-train.dps"
  $bin generate --env "$env" --count 50 --seed 200 "${small[@]}" --out "$work/$env-val.dps"
  $bin generate --env "$env" --count $pool --seed 300 --hard "${small[@]}" --out "$work/$env-pool.dps"
  resume=()
  [ -f "$work/$env.train.json" ] && resume=(--resume)
  $bin train --env "$env" --train "$work/$env-train.dps" --val "$work/$env-val.dps" \
    --mine "$work/$env-pool.dps" --mine-per-round $mine "${schedule[@]}" --seed 0 \
    --labels "$labels" --out "$work/$env" "${network[@]}" "${extra[@]}" "${resume[@]}"
  [ "$ship" = 1 ] || continue
  for name in "$env" "$env-bc"; do
    cp "$work/$name.json" "$work/$name.bpk" fixtures/models/
  done
  echo "shipped fixtures/models/$env.{json,bpk} and $env-bc.{json,bpk}"
done

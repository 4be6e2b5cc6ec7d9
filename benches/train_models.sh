#!/usr/bin/env bash
# Trains the shipped GNN-TE models (fixtures/models/ENV.{json,bpk} and ENV-bc.{json,bpk}).
#
#   benches/train_models.sh [ENV ...]        # default: all six environments
#
# The recipe (docs/training.md): small training graphs (200 samples, k = 20; the network does
# not depend on the graph's size), 1200 training problems (seed 100), 50 validation problems
# (seed 200), a pool of 250 hard problems for mining (seed 300), up to 40 of which each DAgger
# round mines (the pool problems the model fails on); 10 epochs of behaviour cloning, then 5
# DAgger rounds, each followed by 3 epochs; kuka4, kuka7 and kuka3arms: 2000 problems, 20
# epochs, then 5 rounds of 4 (60-105 minutes on one core); 2arms the same with 12 rounds. Every environment but 3arms trains a
# late-edge-attention network (over 1-4 loops, encoding with one); 3arms the full network.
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
# FAST=1 trains ENV-fast (no node messages) for the hybrid instead (below).
# ABLATION=no-te (or no-global, no-local, basic) trains the paper's ablation of the network by
# the same recipe as ENV-ABLATION, shipped without its -bc model (benches/train_ablations.sh)
ablation=${ABLATION:-}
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
  # training problems, behaviour-cloning epochs, epochs after each DAgger round, DAgger
  # rounds: 1200, 10, 3, 5; the shipped kuka4, kuka7 and kuka3arms models have the long
  # recipe, 2000, 20, 4, 5 (issue 17: random kuka7's path time ratio 253.5 -> 169.5%, hard
  # kuka3arms 15.0 -> 25.0%, docs/results.md), 2arms
  # the long recipe with 12 rounds (hard 2arms 53.0 -> 70.0%, random path time ratio 125.0 ->
  # 107.6%); the ablations, the 2arms-full they compare with and the -fast models keep the
  # short one
  recipe=(1200 10 3 5)
  if [ -z "$ablation" ] && [ "${FAST:-0}" != 1 ]; then
    case "$env" in
      2arms) recipe=(2000 20 4 12) ;;
      kuka4 | kuka7 | kuka3arms) recipe=(2000 20 4 5) ;;
    esac
  fi
  # POOL=N MINE=M change the hard pool and the problems mined per round, TRAIN=N the training
  # problems, EPOCHS=E ROUNDS=R ROUND_EPOCHS=F the schedule (experiments)
  train=${TRAIN:-${recipe[0]}} pool=${POOL:-250} mine=${MINE:-40}
  schedule=(--epochs "${EPOCHS:-${recipe[1]}}" --dagger-rounds "${ROUNDS:-${recipe[3]}}"
    --round-epochs "${ROUND_EPOCHS:-${recipe[2]}}")
  # a set of another size has a file of its own (a set is extended, never cut short)
  sets=$work/$env-train.dps
  [ "$train" = 1200 ] || sets=$work/$env-train-$train.dps
  # late edge attention (issue 18: the full network's quality at a tenth of its encode and a
  # third of its epoch), trained over 1-4 loops, encoding with one; 3arms keeps the full
  # network at five loops (late attention lost it 13.5 points of hard problems: docs/training.md)
  variant=late-edge-attention
  # LOOPS="--loops 0 --min-loops 0 --max-loops 0" replaces the loop options (issue 18's
  # network without node messages)
  read -r -a loops <<< "${LOOPS:---loops 1 --max-loops 4}"
  # (LATE_3ARMS=1 trains 3arms's late-attention network too, the model measured and not shipped)
  [ "$env" = 3arms ] && [ "${LATE_3ARMS:-0}" != 1 ] && variant=full loops=()
  name=$env shipped=("$env" "$env-bc")
  if [ -n "$ablation" ]; then
    variant=$variant+$ablation name=$env-$ablation shipped=("$name")
  fi
  # FAST=1 trains ENV-fast, the network without node messages that `hybrid` and `auto` load
  # where it is shipped (issue 18); late edge attention on every environment, 3arms too, so
  # that it encodes on demand
  if [ "${FAST:-0}" = 1 ]; then
    variant=late-edge-attention
    loops=(--loops 0 --min-loops 0 --max-loops 0) name=$env-fast shipped=("$env-fast")
  fi
  network=(--variant "$variant" "${loops[@]}")
  $bin generate --env "$env" --count $train --seed 100 "${small[@]}" --out "$sets"
  # EXTRA_TRAIN="VERTICES K COUNT" adds COUNT training problems on roadmaps of that size
  # (seed 101) to the small ones (issue 17's mixed-size training)
  if [ -n "${EXTRA_TRAIN:-}" ]; then
    read -r ev ek ec <<< "$EXTRA_TRAIN"
    $bin generate --env "$env" --count "$ec" --seed 101 --vertices "$ev" --k "$ek" \
      --time-model discrete --quiet --out "$work/$env-train-$ev-vertices.dps"
    sets=$sets,$work/$env-train-$ev-vertices.dps
  fi
  $bin generate --env "$env" --count 50 --seed 200 "${small[@]}" --out "$work/$env-val.dps"
  $bin generate --env "$env" --count $pool --seed 300 --hard "${small[@]}" --out "$work/$env-pool.dps"
  resume=()
  [ -f "$work/$name.train.json" ] && resume=(--resume)
  $bin train --env "$env" --train "$sets" --val "$work/$env-val.dps" \
    --mine "$work/$env-pool.dps" --mine-per-round $mine "${schedule[@]}" --seed 0 \
    --labels "$labels" --out "$work/$name" "${network[@]}" "${extra[@]}" "${resume[@]}"
  [ "$ship" = 1 ] || continue
  for model in "${shipped[@]}"; do
    cp "$work/$model.json" "$work/$model.bpk" fixtures/models/
    echo "shipped fixtures/models/$model.{json,bpk}"
  done
done

#!/usr/bin/env bash
# Issue #17's GPU check, prepared for a machine with a GPU (nothing else depends on it): one
# training epoch and the learned planner's plans (encode + rollout) timed on each backend, side
# by side in one run, written as a markdown table for docs/training.md.
#
#   benches/gpu_check.sh [OUT_DIR]           # default target/gpu-check
#
# BACKENDS="flex auto" (default) are the `--backend` values compared: `auto` is burn's default
# device, a GPU when the binary was built with `--features cuda` or `--features wgpu` (the
# CLI's), flex otherwise (the table says which device ran). DYNAPLAN_BIN=PATH runs a binary
# built elsewhere (a GPU machine without crates.io access: build it with
# `cargo build --release -p dynaplan-cli --features wgpu` where the registry is, and carry it);
# without it the script builds one with GPU_FEATURES (default: none, a CPU-only dry run).
# TRAIN=N (default 100) small 2arms training problems for the epoch, PLANS=N (default 20)
# full-size test problems per environment; the plans are timed with the shipped 2arms model
# (late edge attention, one loop) and 3arms model (the full network at five loops, whose time
# is mostly the encode).
set -euo pipefail
out=${1:-target/gpu-check}
backends=${BACKENDS:-flex auto}
train=${TRAIN:-100}
plans=${PLANS:-20}
mkdir -p "$out"
if [ -n "${DYNAPLAN_BIN:-}" ]; then
  bin=$DYNAPLAN_BIN
else
  features=()
  [ -n "${GPU_FEATURES:-}" ] && features=(--features "$GPU_FEATURES")
  cargo build --release -p dynaplan-cli "${features[@]}"
  bin=target/release/dynaplan
fi
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,memory.total --format=csv,noheader \
  > "$out/device.txt" || echo "no nvidia-smi" > "$out/device.txt"
small=(--vertices 200 --k 20 --time-model discrete --quiet)
$bin generate --env 2arms --count "$train" --seed 100 "${small[@]}" --out "$out/train.dps"
$bin generate --env 2arms --count 10 --seed 200 "${small[@]}" --out "$out/val.dps"
for env in 2arms 3arms; do
  $bin generate --env "$env" --count "$plans" --seed 1 --time-model discrete --quiet \
    --out "$out/$env-test.dps"
done
for backend in $backends; do
  # one epoch of behaviour cloning, the shipped 2arms network's shape, no DAgger
  rm -f "$out/train-$backend".*
  $bin train --env 2arms --train "$out/train.dps" --val "$out/val.dps" --epochs 1 \
    --dagger-rounds 0 --variant late-edge-attention --loops 1 --max-loops 4 --seed 0 \
    --backend "$backend" --quiet --out "$out/train-$backend"
  for env in 2arms 3arms; do
    $bin eval --problems "$out/$env-test.dps" --time-model discrete --quiet --planners gnn-te \
      --model "fixtures/models/$env" --backend "$backend" --json > "$out/plan-$env-$backend.json"
  done
done
python3 - "$out" "$(cat "$out/device.txt")" $backends <<'PY'
import csv, json, sys
out, device, backends = sys.argv[1], sys.argv[2], sys.argv[3:]
print(f"device: {device}")
print()
print("| backend | one training epoch (s) | 2arms plan, mean ms | 3arms plan, mean ms | 2arms / 3arms success |")
print("|---|---|---|---|---|")
for b in backends:
    epoch = list(csv.DictReader(open(f"{out}/train-{b}.log.csv")))[0]["wall_s"]
    cells = []
    success = []
    for env in ("2arms", "3arms"):
        r = json.load(open(f"{out}/plan-{env}-{b}.json"))["planners"]["gnn-te"]
        cells.append(f"{r['wall_ms']:.2f}")
        success.append(f"{100 * r['success_rate']:.0f}%")
    print(f"| {b} | {float(epoch):.1f} | {cells[0]} | {cells[1]} | {' / '.join(success)} |")
PY

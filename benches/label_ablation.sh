#!/usr/bin/env bash
# Issue #17, items 1-2: the same training with the shipped per-step labels and with the
# followable labels (only the expert steps the learned planner's rules allow, the loss masked to
# the slots they allow), on benches/short_ablation.sh's budget and sets.
#
# Run: benches/label_ablation.sh [WORK_DIR]   (resumable: run it again after an interruption)
exec "$(dirname "$0")/short_ablation.sh" "${1:-target/label-ablation}" \
  per-step:"--labels per-step" followable:"--labels followable"

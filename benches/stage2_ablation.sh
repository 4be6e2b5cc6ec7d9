#!/usr/bin/env bash
# Issue #17, item 4: Stage 2 on the encoded obstacle window (ours, shipped) against the raw
# tokens plus TE (the authors' code, `--variant raw-local`), on benches/short_ablation.sh's
# budget and sets. The per-step arm is the label ablation's, reused if that ran in WORK_DIR.
#
# Run: benches/stage2_ablation.sh [WORK_DIR]   (resumable: run it again after an interruption)
exec "$(dirname "$0")/short_ablation.sh" "${1:-target/label-ablation}" \
  per-step:"--labels per-step" raw-local:"--labels per-step --variant raw-local"

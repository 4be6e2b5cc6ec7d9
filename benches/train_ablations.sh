#!/usr/bin/env bash
# Trains the paper's ablations of GNN-TE on 2arms (fixtures/models/2arms-VARIANT.{json,bpk}).
#
#   benches/train_ablations.sh [VARIANT ...]   # default: full no-te no-global no-local basic
#
# Each is the shipped 2arms network (late edge attention) with one part taken out, trained by
# the short recipe on the same problem sets with the same seeds (`ABLATION=VARIANT
# benches/train_models.sh 2arms`: 1200 problems, 10 epochs of behaviour cloning, 5 DAgger
# rounds of 3 epochs with hard-problem mining); `full` (fixtures/models/2arms-full) is the
# network they compare with, by the same recipe (the shipped 2arms model has the long one).
# Resumable like train_models.sh, and sharing its work files
# (MODELS_WORK, default target/models/): train the shipped model first, or run one ablation
# alone before running two side by side, so that the problem sets exist before two runs read
# them.
set -euo pipefail
variants=("$@")
[ ${#variants[@]} -gt 0 ] || variants=(full no-te no-global no-local basic)
for variant in "${variants[@]}"; do
  ABLATION=$variant "$(dirname "$0")/train_models.sh" 2arms
done

#!/usr/bin/env bash
# Behaviour A/B on the shipped presets: two builds of the CLI generate the same small sets for
# all six environments (10 random problems, seed 5; 6 hard, seed 7) and evaluate nine planners
# on them; the script reports every set and run log that differs (wall times aside).
#
# Run: benches/ab_presets.sh OLD_BINARY NEW_BINARY [WORK_DIR]
#   e.g. build the old commit in a worktree (git worktree add ../old <commit>; cargo build
#   --release -p dynaplan-cli there) and pass its target/release/dynaplan as OLD_BINARY.
set -euo pipefail
old=$1 new=$2 work=${3:-target/ab}
planners=sipp,lazy-sipp,dijkstra-h,dijkstra-h-bt,dijkstra-h-dfs,gnn-te,gnn-te-bt,gnn-te-dfs,hybrid
for side in old new; do
  bin=$([ $side = old ] && echo "$old" || echo "$new")
  mkdir -p "$work/$side"
  for env in 2arms 3arms kuka4 kuka5 kuka7 kuka3arms; do
    "$bin" generate --env $env --count 10 --seed 5 --out "$work/$side/$env.dps" --quiet --force
    "$bin" generate --env $env --count 6 --seed 7 --hard --out "$work/$side/$env-hard.dps" --quiet --force
    for s in $env $env-hard; do
      "$bin" eval --problems "$work/$side/$s.dps" --planners $planners --runs "$work/$side/$s.runs.json" \
        --quiet --json > /dev/null
    done
  done
done
python3 - "$work" <<'PY'
import filecmp, glob, json, os, sys
work = sys.argv[1]
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if "wall" not in k}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
differ, runs = 0, 0
for f in sorted(glob.glob(f"{work}/old/*")):
    g = f.replace("/old/", "/new/")
    if f.endswith(".runs.json"):
        a, b = json.load(open(f)), json.load(open(g))
        runs += sum(len(r) for r in a["runs"])
        same = strip(a) == strip(b)
    else:
        same = filecmp.cmp(f, g, shallow=False)
    if not same:
        differ += 1
        print("differs:", os.path.basename(f))
print(f"{runs} runs compared; {differ} files differ")
sys.exit(1 if differ else 0)
PY

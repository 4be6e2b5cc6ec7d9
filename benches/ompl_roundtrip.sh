#!/usr/bin/env bash
# Checks `dynaplan eval --ompl-log` with OMPL's own ompl_benchmark_statistics.py (from the
# `ompl` wheel on PyPI, in a virtual environment under target/): the log must load into
# Planner Arena's SQLite schema with one run per problem and planner, and the solved rates
# in the database must equal the ones dynaplan reports.
#
#   benches/ompl_roundtrip.sh            (needs python3 with venv, and PyPI)
set -euo pipefail
work=target/ompl-roundtrip
venv=target/ompl-venv
mkdir -p "$work"
if [ ! -x "$venv/bin/ompl_benchmark_statistics" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet "ompl==2.0.1"
fi
cargo build --release -p dynaplan-cli
bin=target/release/dynaplan
$bin generate --env 2arms --count 12 --seed 5 --vertices 150 --k 15 --out "$work/set.dps" --force --quiet
planners=sipp,lazy-sipp,dijkstra-h
$bin eval --problems "$work/set.dps" --planners $planners --quiet --json \
  --ompl-log "$work/set.log" > "$work/set.json"
rm -f "$work/set.db"
"$venv/bin/ompl_benchmark_statistics" -d "$work/set.db" "$work/set.log" > /dev/null
python3 - "$work" <<'PY'
import json, sqlite3, sys
work = sys.argv[1]
report = json.load(open(f"{work}/set.json"))
db = sqlite3.connect(f"{work}/set.db")
rows = db.execute("""SELECT plannerConfigs.name, COUNT(*), AVG(solved), SUM(collision_checks)
                     FROM runs JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id
                     GROUP BY plannerConfigs.name""").fetchall()
assert {r[0] for r in rows} == set(report["planners"]), rows
for name, runs, solved, checks in rows:
    assert runs == report["problems"], (name, runs)
    ours = report["planners"][name]["success_rate"]
    assert abs(solved - ours) < 1e-9, (name, solved, ours)
    assert checks > 0, name
views = db.execute("SELECT COUNT(*) FROM bestPlannerConfigs").fetchone()[0]
assert views == len(rows), views
print(f"OMPL round trip: {len(rows)} planners x {report['problems']} runs load into Planner Arena's schema")
PY

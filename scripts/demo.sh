#!/usr/bin/env bash
# The main job: set up, build, and run the default demo on the simulated paper rig: the NMPC
# pushing a ball two laps around the paper's 25 mm circle (camera in the loop), next to the
# PID baseline's state machine, ending with their table and the plots written.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
cd "$root"
./build/app/ferro study scenarios/paper-transport-circle.yaml --controllers nmpc,pid --seeds 1 --out runs/demo
echo
sed -n '/^## Ball transport/,/^## The paper/p' runs/demo/report.md | sed '$d'
echo "plots:"
ls -1 runs/demo/plots/*.png
echo "runs: runs/demo/runs/*/log.csv and summary.json; report: runs/demo/report.md"

#!/usr/bin/env bash
# The main job: set up, build, and run the default demo on the simulated paper rig.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
cd "$root"
./build/app/ferro sim scenarios/paper-circle-w02-tangential.yaml --out runs/demo

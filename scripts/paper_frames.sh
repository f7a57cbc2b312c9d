#!/usr/bin/env bash
# The three rendered frames of docs/estimation.md ("The paper camera"): the same moment of three
# paper scenarios on the ideal and on the paper profile, side by side with the droplet enlarged
# (scripts/compare_frames.py), written to docs/frames/.
# Usage: scripts/paper_frames.sh [OUT_DIR]   (default docs/frames; runs in build/paper-frames;
#        PYTHON: a Python with matplotlib, default /usr/bin/python3, as ferro study's)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/docs/frames}
work=$root/build/paper-frames
ferro=$root/build/app/ferro
mkdir -p "$out" "$work"
frame() {  # SCENARIO SECONDS TITLE
  for profile in ideal paper; do
    "$ferro" sim "$root/scenarios/$1.yaml" --controller nmpc --profile "$profile" --out "$work/$1-$profile" \
      --snapshot "$2:$work/$1-$profile.png" > /dev/null
  done
  "${PYTHON:-/usr/bin/python3}" "$root/scripts/compare_frames.py" "$work/$1-ideal.png" "$work/$1-paper.png" "$out/$1-t$2.png" "$3"
  echo "wrote $out/$1-t$2.png"
}
frame paper-circle-w02-none 12 "the 0.2 rad/s circle, no deformation, at 12 s"
frame paper-circle-w02-radial 12 "the 0.2 rad/s circle, radial deformation, at 12 s"
frame paper-transport-line 20 "the ball along the line, pushed, at 20 s"

#!/usr/bin/env bash
# Configures and builds Ferro (Release, warnings on, FERRO_WERROR off) into build/. Arguments
# are passed to CMake's configure step: scripts/test.sh (CI) passes -DFERRO_WERROR=ON. CMake's
# cache keeps an option until it is given again (-DFERRO_WERROR=OFF).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$root/build" -j "$(nproc)"

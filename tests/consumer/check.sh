#!/usr/bin/env bash
# Installs the built tree into a fresh prefix, builds tests/consumer against it with
# find_package(Ferro) and runs the result. Usage: check.sh BUILD_DIR CONSUMER_SOURCE_DIR [SANITIZE]
# SANITIZE: the build's FERRO_SANITIZE list; its instrumented libraries need it at the link too.
set -euo pipefail
build=$(cd "$1" && pwd)
source=$(cd "$2" && pwd)
prefix=$build/consumer/prefix
rm -rf "$build/consumer"
cmake --install "$build" --prefix "$prefix" >/dev/null
for path in bin/ferro include/ferro/model/rig.hpp share/ferro/config/rig-paper.yaml lib/cmake/Ferro/FerroConfig.cmake; do
  [ -e "$prefix/$path" ] || { echo "not installed: $path"; exit 1; }
done
flags=()
if [ -n "${3:-}" ]; then
  flags=("-DCMAKE_CXX_FLAGS=-fsanitize=$3" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=$3")
fi
cmake -S "$source" -B "$build/consumer/build" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release "${flags[@]}" >/dev/null
cmake --build "$build/consumer/build" >/dev/null
"$build/consumer/build/ferro_consumer"

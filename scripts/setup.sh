#!/usr/bin/env bash
# Installs with apt exactly the Debian packages Ferro needs that are not installed yet.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  coinor-libipopt-dev libeigen3-dev libopencv-dev libsuitesparse-dev libyaml-cpp-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libssl-dev python3 python3-matplotlib
  clang libfuzzer-14-dev clang-format
  libcpp-httplib-dev chromium python3-websocket
  slurm-wlm munge
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages are installed"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"

#!/usr/bin/env bash
# Installs what the project needs from Debian's packages (only what is missing), then configures and
# builds into build/. Safe to run twice. Run as root, or as a user who may sudo.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake pkg-config git procps
          libzmq3-dev cppzmq-dev libeigen3-dev libhdf5-dev libgtest-dev libtoml11-dev
          python3 python3-zmq python3-numpy python3-h5py python3-matplotlib)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "setup: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#packages[@]} packages already installed"
fi

echo "setup: configuring build/ (Release)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
echo "setup: building with $(nproc) jobs"
cmake --build build -j"$(nproc)"
echo "setup: done; executables in build/bin/"

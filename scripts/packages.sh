#!/usr/bin/env bash
# Installs the Debian 12 packages MOJO Studio needs, quietly and only when missing (idempotent).
# Usage: scripts/packages.sh [build|test]   (test adds the fuzzing toolchain, python3-numpy, Xvfb, ffmpeg and
# chromium, Blender 3.4 (the export import test), and the npm packages of tools/gltf: the Khronos glTF validator and three.js)
set -euo pipefail
PACKAGES=(
  cmake ninja-build g++ pkg-config ccache git
  zlib1g-dev libeigen3-dev nlohmann-json3-dev
  libtorch-dev libgloo-dev libceres-dev
  libglfw3-dev libglm-dev libosmesa6-dev libimgui-dev libtinygltf-dev libopenimageio-dev
  libgtest-dev libbenchmark-dev
)
if [ "${1:-build}" = "test" ]; then
  PACKAGES+=(clang-14 libclang-rt-14-dev clang-format python3-numpy chromium xvfb xauth libgl1-mesa-dri ffmpeg blender xdotool)
fi
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" > /tmp/mojo-apt.log 2>&1 || {
    tail -30 /tmp/mojo-apt.log
    exit 1
  }
fi
if [ "${1:-build}" = "test" ] && command -v npm > /dev/null 2>&1; then
  # tools/gltf/package-lock.json pins gltf-validator and three; npm ci is skipped when installed.
  here="$(cd "$(dirname "$0")/.." && pwd)/tools/gltf"
  if [ ! -d "$here/node_modules/gltf-validator" ] || [ ! -d "$here/node_modules/three" ]; then
    (cd "$here" && npm ci --no-audit --no-fund --loglevel=error > /tmp/mojo-npm.log 2>&1) || {
      tail -20 /tmp/mojo-npm.log
      exit 1
    }
  fi
fi

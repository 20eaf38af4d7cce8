#!/usr/bin/env bash
# The main job: builds the `mojo` program and runs it on the bundled demo clip.
# Installs the Debian packages it needs first. Usage: scripts/demo.sh [FILE...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/packages.sh build
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo > build.configure.log 2>&1 || {
  cat build.configure.log; exit 1; }
cmake --build build -j "$(nproc)" --target mojo
if [ $# -eq 0 ]; then set -- assets/demo/demo_walk.bvh; fi
./build/app/cli/mojo info "$@"
# MOJO end to end on the first clip: 10 futures of 3 s from frame 30 (2 s in), with recursive
# projection onto the built-in body, using the shipped model (assets/models).
if [ -f assets/models/dlow_cmu41.pt ] && ./build/app/cli/mojo --help | grep -q predict; then
  mkdir -p build/demo
  ./build/app/cli/mojo predict "$1" --frame 30 --samples 10 --out build/demo/prediction.npz
fi

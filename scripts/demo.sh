#!/usr/bin/env bash
# The demo: builds MOJO Studio and opens it on the project's own demo clip with the shipped
# model. Without a display the same state is rendered headless (OSMesa) and the output paths are
# printed; a glTF export and a filmstrip of the futures are made too. Installs the Debian packages
# it needs first. Usage: scripts/demo.sh [CLIP] [mojo-studio settings flags...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/packages.sh build
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo > build.configure.log 2>&1 || {
  cat build.configure.log; exit 1; }
cmake --build build -j "$(nproc)" --target mojo mojo-studio
clip=assets/demo/demo_walk.bvh
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then clip=$1; shift; fi
./build/app/cli/mojo info "$clip"
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
  exec ./build/app/studio/mojo-studio "$clip" "$@"
fi
mkdir -p build/demo
echo "no display: the Studio's state rendered headless, plus an export and a filmstrip"
./build/app/studio/mojo-studio --headless "$clip" --ui --samples 10 --frame 40 \
  --screenshot build/demo/studio.png --log build/demo/studio.log "$@"
./build/app/cli/mojo predict "$clip" --frame 46 --samples 10 --force --out build/demo/prediction.npz
./build/app/cli/mojo export build/demo/prediction.npz --force --out build/demo/prediction.glb
./build/app/cli/mojo render "$clip" --samples 4 --filmstrip --poses 6 --start-frame 46 \
  --force --out build/demo/filmstrip.png
echo "outputs: build/demo/studio.png build/demo/prediction.glb build/demo/filmstrip.png"

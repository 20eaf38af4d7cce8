#!/usr/bin/env bash
# Regenerates the README's pictures (docs/images/) with the project's own renderer: the Studio
# with its UI (mojo-studio --headless --ui) and states drawn by `mojo render`. Needs a build.
# Usage: scripts/make_screenshots.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build}
mkdir -p docs/images
clip=assets/demo/demo_walk.bvh
"$B/app/studio/mojo-studio" --headless "$clip" --ui --samples 10 --frame 40 --start-frame 46 \
  --width 1280 --height 720 --screenshot docs/images/studio.png
"$B/app/cli/mojo" render --force "$clip" --samples 10 --frame 44 --start-frame 46 --layout overlay \
  --width 960 --height 540 --out docs/images/overlay.png
"$B/app/cli/mojo" render --force "$clip" --samples 5 --frame 50 --start-frame 46 --layout lineup \
  --markers --error-colors --width 960 --height 540 --out docs/images/lineup_errors.png
"$B/app/cli/mojo" render --force "$clip" --samples 4 --filmstrip --poses 6 --tile 160x220 \
  --start-frame 46 --out docs/images/filmstrip.png

#!/usr/bin/env bash
# Builds MOJO Studio and runs every test: the main build (all of CTest: unit, ../shared data,
# programs), an address+undefined sanitizer build of the engine tests, and a short libFuzzer run
# of each fuzz target. Installs the Debian packages it needs first.
# Usage: scripts/test.sh        Environment: MOJO_FUZZ_SECONDS (default 20 per target; 0 skips)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
JOBS=${JOBS:-$(nproc)}
FUZZ_SECONDS=${MOJO_FUZZ_SECONDS:-20}

bash scripts/packages.sh test

echo "== code style (clang-format, .clang-format)"
if command -v clang-format > /dev/null 2>&1; then
  unformatted=$(git ls-files '*.cpp' '*.h' | grep -v '^third_party/' |
    xargs clang-format --dry-run 2>&1 | grep -c 'warning:' || true)
  if [ "$unformatted" != "0" ]; then
    git ls-files '*.cpp' '*.h' | grep -v '^third_party/' | xargs clang-format --dry-run 2>&1 | head -20
    echo "clang-format: $unformatted places differ from .clang-format (run clang-format -i)"; exit 1
  fi
fi

echo "== main build (build/, warnings are errors)"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMOJO_WARNINGS_AS_ERRORS=ON \
  > build.configure.log 2>&1 || {
  cat build.configure.log; exit 1; }
grep -A12 "MOJO Studio .* configuration" build.configure.log || true
cmake --build build -j "$JOBS"
(cd build && ctest -j "$JOBS" --output-on-failure --timeout 600)

echo "== sanitizer build of the engine tests (build-asan/: address,undefined)"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMOJO_SANITIZE=address,undefined \
  -DMOJO_BUILD_MODEL=OFF -DMOJO_BUILD_APP=OFF > build-asan.configure.log 2>&1 || {
  cat build-asan.configure.log; exit 1; }
cmake --build build-asan -j "$JOBS"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest -j "$JOBS" --output-on-failure --timeout 900)

if [ "$FUZZ_SECONDS" -gt 0 ]; then
  echo "== fuzzing (build-fuzz/, clang-14, ${FUZZ_SECONDS} s per target)"
  CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DMOJO_SANITIZE=address,undefined -DMOJO_BUILD_FUZZERS=ON -DMOJO_BUILD_MODEL=OFF \
    -DMOJO_BUILD_APP=OFF -DMOJO_BUILD_TESTS=ON > build-fuzz.configure.log 2>&1 || {
    cat build-fuzz.configure.log; exit 1; }
  cmake --build build-fuzz -j "$JOBS" --target bvh_fuzzer asf_amc_fuzzer npz_fuzzer prediction_fuzzer \
    json_fuzzer
  for t in bvh asf_amc npz prediction json; do
    work=$(mktemp -d)
    cp -r "$ROOT/tests/fuzz/corpus/$t/." "$work/"
    (cd build-fuzz && "./tests/fuzz/${t}_fuzzer" -max_total_time="$FUZZ_SECONDS" -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 "$work" 2>&1 | tail -4) || {
      echo "fuzz target $t found a crash: the reproducer is in build-fuzz/ (crash-*);" \
           "add it to tests/fuzz/corpus/$t/ and fix the reader"; exit 1; }
    rm -rf "$work"
  done
fi
echo "== all tests passed"

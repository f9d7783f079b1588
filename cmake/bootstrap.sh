#!/usr/bin/env bash
# The newcomer's entry point (README): installs what is missing, builds, then
#   demo  runs the main job on a built-in sample and leaves its files in out/demo/
#   test  runs the whole test suite (ctest)
#   asan  builds with AddressSanitizer + UndefinedBehaviorSanitizer and runs the unit tests
# Build trees: build/ (release with debug info) and build-asan/. ccache is used when present.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
what="${1:-}"
case "$what" in demo | test | asan) ;; *)
  echo "usage: bash cmake/bootstrap.sh demo|test|asan" >&2
  exit 2
  ;;
esac

bash cmake/setup.sh
jobs="$(nproc)"

configure_and_build() { # dir, extra cmake args...
  local dir="$1"
  shift
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >/dev/null
  cmake --build "$dir" -j "$jobs"
}

case "$what" in
demo)
  configure_and_build build -DSERPENTINE_TESTS=OFF
  ./build/src/cli/serpentine demo -o out/demo
  echo "demo: wrote out/demo/demo.gltf (+ .bin), demo.glb, demo.obj (+ .mtl), demo.png, path.svg, report.json" >&2
  ;;
test)
  configure_and_build build -DSERPENTINE_TESTS=ON -DSERPENTINE_BENCHMARKS=ON
  ctest --test-dir build --output-on-failure --no-tests=error -j "$jobs"
  ;;
asan)
  configure_and_build build-asan -DSERPENTINE_SANITIZE=ON -DSERPENTINE_TESTS=ON -DSERPENTINE_BENCHMARKS=OFF
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure --no-tests=error -j "$jobs" -L unit
  ;;
esac

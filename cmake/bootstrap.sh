#!/usr/bin/env bash
# The newcomer's entry point (README): installs what is missing, builds, then
#   demo  runs the main job on a built-in sample and leaves its files in out/demo/
#   test  runs the whole test suite (ctest)
#   asan  builds with AddressSanitizer + UndefinedBehaviorSanitizer and runs the unit tests, the
#         command-line tests and the hostile-input corpus (tests/hostile) on the sanitized program
#   fuzz  builds the libFuzzer harnesses with clang and runs each for FUZZ_SECONDS (default 30)
# Build trees: build/ (release with debug info) and build-asan/. ccache is used when present.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
what="${1:-}"
case "$what" in demo | test | asan | fuzz) ;; *)
  echo "usage: bash cmake/bootstrap.sh demo|test|asan|fuzz" >&2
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
  configure_and_build build-asan -DSERPENTINE_SANITIZE=ON -DSERPENTINE_TESTS=ON -DSERPENTINE_BENCHMARKS=OFF -DSERPENTINE_PYTHON=OFF
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-asan --output-on-failure --no-tests=error -j "$jobs" -L 'unit|cli' \
    -E '^(gltf_validator|assimp_import|blender_render)$' 
  ;;
fuzz)
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSERPENTINE_FUZZ=ON \
    -DSERPENTINE_TESTS=ON -DSERPENTINE_BENCHMARKS=OFF >/dev/null
  harnesses=(raw_header label_table inr_header scene gltf mesh_obj mesh_off mesh_ply mesh_stl)
  cmake --build build-fuzz -j "$jobs" --target "${harnesses[@]/#/fuzz_}"
  for h in "${harnesses[@]}"; do
    corpus="build-fuzz/corpus/$h"
    mkdir -p "$corpus"
    cp tests/fuzz/corpus/"$h"/* "$corpus"/
    echo "fuzz_$h: ${FUZZ_SECONDS:-30} s" >&2
    ./build-fuzz/tests/fuzz_"$h" -max_total_time="${FUZZ_SECONDS:-30}" -print_final_stats=1 "$corpus" 2>&1 | tail -3
  done
  ;;
esac

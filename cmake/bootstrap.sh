#!/usr/bin/env bash
# The newcomer's entry point (README): installs what is missing, builds, then
#   demo  runs the main job on a built-in sample and leaves its files in out/demo/
#   test  runs the whole test suite (ctest)
#   asan  builds with AddressSanitizer + UndefinedBehaviorSanitizer and runs the unit tests, the
#         command-line tests and the hostile-input corpus (tests/hostile) on the sanitized program
#   fuzz  builds the libFuzzer harnesses with clang and runs each for FUZZ_SECONDS (default 30)
#   bench runs the quick benchmarks with their peers in the same run and prints the ratios
#         (docs/architecture.md, "Benchmarks"; a report, never a pass or fail on timings)
# Build trees: build/ (release with debug info) and build-asan/. ccache is used when present.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
what="${1:-}"
case "$what" in demo | test | asan | fuzz | bench) ;; *)
  echo "usage: bash cmake/bootstrap.sh demo|test|asan|fuzz|bench" >&2
  exit 2
  ;;
esac

bash cmake/setup.sh
jobs="$(nproc)"

# Release with line tables (-g1: file and line in perf, gdb and sanitizer reports; no local
# variables), which compiles a third faster than -g (docs/architecture.md, "Continuous integration").
configure_and_build() { # dir, extra cmake args...
  local dir="$1"
  shift
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
    "$@" >/dev/null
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
bench)
  configure_and_build build -DSERPENTINE_TESTS=ON -DSERPENTINE_BENCHMARKS=ON
  # Debian's Python: the peers (scikit-image, VTK) are its packages.
  /usr/bin/python3 tests/bench/bench_mask_mesh.py --python-path build/python --exe build/src/cli/serpentine --sizes 256 --repeat 9
  ./build/tests/bench/bench_skeleton --benchmark_filter='BM_FlowOnCgalMeshes/3/' --benchmark_format=json \
    --benchmark_out=build/bench_flow.json --benchmark_out_format=json >/dev/null 2>&1
  /usr/bin/python3 - build/bench_flow.json <<'PY'
import json, sys
runs = {r["name"].split("/")[2]: r["real_time"] for r in json.load(open(sys.argv[1]))["benchmarks"]}
print("CGAL flow on the elephant: ours %.0f ms, CGAL's example call %.0f ms, ratio %.2fx the time"
      % (runs["0"], runs["1"], runs["0"] / runs["1"]))
PY
  ./build/tests/bench/bench_skeleton --benchmark_filter='BM_Thinning256/6' 2>&1 | grep -v '^\*\*\*'
  ./build/tests/bench/bench_deform --benchmark_filter='BM_GridDeformCapsule' 2>&1 | grep -v '^\*\*\*'
  # The vertex deformation against Blender's Curve modifier (when Blender is installed).
  /usr/bin/python3 tests/bench/bench_blender_curve.py --bench-deform build/tests/bench/bench_deform --repeat 3
  ./build/tests/bench/bench_tube_render --benchmark_filter='BM_Still/64|BM_BareEmbree/segments:64/packets:1' 2>&1 | grep -v '^\*\*\*'
  ;;
fuzz)
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSERPENTINE_FUZZ=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
    -DSERPENTINE_TESTS=ON -DSERPENTINE_BENCHMARKS=OFF >/dev/null
  harnesses=(raw_header label_table inr_header scene gltf mesh_obj mesh_off mesh_ply mesh_stl)
  cmake --build build-fuzz -j "$jobs" --target "${harnesses[@]/#/fuzz_}"
  rm -rf build-fuzz/artifacts && mkdir -p build-fuzz/artifacts
  for h in "${harnesses[@]}"; do
    corpus="build-fuzz/corpus/$h"
    mkdir -p "$corpus"
    cp tests/fuzz/corpus/"$h"/* "$corpus"/
    echo "fuzz_$h: ${FUZZ_SECONDS:-30} s" >&2
    log="build-fuzz/fuzz_$h.log"
    # A failure prints libFuzzer's report and the input that caused it (hex), which CI's log keeps:
    # its bytes are enough to make the file again and keep it under tests/fuzz/corpus once fixed.
    if ! ./build-fuzz/tests/fuzz_"$h" -max_total_time="${FUZZ_SECONDS:-30}" -print_final_stats=1 \
      -artifact_prefix="build-fuzz/artifacts/$h-" "$corpus" >"$log" 2>&1; then
      grep -A 40 -m 1 -E '^==[0-9]+==|ERROR: libFuzzer|runtime error' "$log" >&2 || tail -40 "$log" >&2
      for a in build-fuzz/artifacts/"$h"-*; do
        [ -f "$a" ] && echo "input $a ($(stat -c %s "$a") bytes):" >&2 && head -c 4096 "$a" | od -A d -t x1z -v >&2
      done
      exit 1
    fi
    tail -5 "$log"
    echo "fuzz_$h: corpus of $(ls "$corpus" | wc -l) inputs" >&2
  done
  ;;
esac

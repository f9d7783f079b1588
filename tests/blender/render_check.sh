#!/usr/bin/env bash
# Files that open ready to render (docs/architecture.md, "Lights"): Serpentine runs a Z-up scene (the
# vessel in tissue, a CT volume in LPS) and the demo, and Blender (Debian's 3.4, background mode)
# imports each .glb as written, finds the camera upright and the three lights, and renders it with
# Cycles: not black, and covering the pixels Serpentine's own still covers (tests/blender/render_check.py).
# Usage: render_check.sh SERPENTINE_BINARY WORK_DIR
set -euo pipefail
bin="$1"
work="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
samples="$here/../../samples"
command -v blender >/dev/null || { echo "blender is not installed: run bash cmake/setup.sh" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
failed=0
for scene in vessel_in_tissue demo_coax; do
  "$bin" -q run "$samples/$scene.json" -o "$work/$scene" --spp 4 --width 320
  log="$work/$scene/blender.log"
  if blender -b --factory-startup --python-exit-code 1 --python "$here/render_check.py" -- \
    "$work/$scene/$scene.glb" "$work/$scene/$scene.png" "$work/$scene/blender.png" >"$log" 2>&1; then
    echo "ok   $scene"
  else
    echo "FAIL $scene" >&2
    failed=1
  fi
  grep -E "^blender|Error" "$log" || true
done
exit "$failed"

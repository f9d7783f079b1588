#!/usr/bin/env bash
# A second reader on what we write: Open Asset Import Library (assimp info, Debian's assimp-utils)
# opens the textured box and the spider leg as .glb, .gltf and .obj and finds their materials and
# textures: the box's texture embedded in the .glb and named beside the .gltf and .obj; the spider's
# five textured materials and its parts by name (docs/deformation.md, "Tests").
# Usage: assimp_check.sh SERPENTINE_BINARY WORK_DIR
set -euo pipefail
bin="$1"
work="$2"
samples="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../samples" && pwd)"
command -v assimp >/dev/null || { echo "assimp (assimp-utils) is not installed: run bash cmake/setup.sh" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"
"$bin" -q run "$samples/mesh_box_textured.json" -o "$work/box"
"$bin" -q run "$samples/mesh_spider_leg.json" -o "$work/spider"
failed=0
# expect FILE WHAT PATTERN COUNT: at least COUNT lines of `assimp info FILE` match PATTERN.
expect() {
  local n
  n="$(assimp info "$1" 2>/dev/null | grep -cE "$3" || true)"
  if ((n < $4)); then
    echo "FAIL $(basename "$1"): $2 (at least $4 lines matching '$3', found $n)" >&2
    failed=1
  else
    echo "ok   $(basename "$1"): $2"
  fi
}
box="$work/box/mesh_box_textured"
expect "$box.glb" "the texture embedded" "Textures \(embed\.\): +1$" 1
expect "$box.glb" "the base colour texture on its material" "tex\.file.*BaseColor" 1
expect "$box.gltf" "the texture named by its material" "tex\.file.*BaseColor" 1
expect "$box.obj" "the texture named by the MTL" "tex\.file.*Diffuse" 1
for f in "$box".gltf "$box".obj; do
  for t in $(assimp info "$f" 2>/dev/null | grep -oE "'[^']+\.(png|jpg)'" | tr -d "'" | sort -u); do
    [[ -f "$work/box/$t" ]] || { echo "FAIL $(basename "$f"): texture $t is not beside it" >&2; failed=1; }
  done
done
spider="$work/spider/mesh_spider_leg"
for f in "$spider".glb "$spider".obj; do
  expect "$f" "four textured materials" "tex\.file.*(Diffuse|BaseColor)" 4
  expect "$f" "the leg and the body by name" "^ +[0-9]+ \((Bein1Li|Kopf|HLeib01)[^)]*\)" 3
done
exit "$failed"

#!/usr/bin/env bash
# Every glTF/GLB the program writes passes the Khronos glTF validator with 0 errors and 0 warnings:
# the demo, a plain-tube scene through `run`, `tube` straight to .gltf and .glb, a scene with a
# volume structure and translucent context, `volume mesh` to .gltf and .glb, `skeleton`'s lines
# over the mesh, the deformed structures of the bent vessel (with its tube and context), the stem
# mesh (with its UVs), the textured box and the spider leg (textures and context parts), the
# coax's labels, and the coax swept from its cross-section image.
# Usage: validate_outputs.sh SERPENTINE_BINARY WORK_DIR
set -euo pipefail
bin="$1"
work="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
samples="$here/../../samples"
if [[ ! -f "$here/node_modules/gltf-validator/package.json" ]]; then
  echo "gltf-validator is not installed: run bash cmake/setup.sh" >&2
  exit 1
fi
rm -rf "$work"
mkdir -p "$work"
"$bin" -q demo -o "$work/demo"
"$bin" -q run "$samples/fig6_1_four_sections.json" -o "$work/run"
"$bin" -q tube "$samples/fig6_5_moved_nodes.json" -o "$work/tube/moved.gltf"
"$bin" -q tube "$samples/fig6_10_excluded_node.json" -o "$work/tube/excluded.glb"
"$bin" -q run "$samples/vessel_in_tissue.json" -o "$work/volume_run"
"$bin" -q volume mesh "$samples/volumes/coax_labels.nrrd" --labels 2 -o "$work/volume/coax.gltf"
"$bin" -q volume mesh "$samples/volumes/vessel.nrrd" --iso 200 --level 1 -o "$work/volume/vessel.glb"
"$bin" -q skeleton "$samples/volumes/vessel_labels.nrrd" --labels 2 --spp 1 -o "$work/skeleton"
"$bin" -q run "$samples/bent_vessel_sections.json" -o "$work/deform_run"
"$bin" -q deform "$samples/mesh_stem_deform.json" -o "$work/deform_mesh"
"$bin" -q run "$samples/mesh_box_textured.json" -o "$work/mesh_box"
"$bin" -q run "$samples/mesh_spider_leg.json" -o "$work/mesh_spider"
"$bin" -q deform "$samples/coax_volume_sections.json" -o "$work/deform_labels"
"$bin" -q run "$samples/coax_image_sweep.json" -o "$work/image_sweep"
mapfile -t files < <(find "$work" -name '*.gltf' -o -name '*.glb' | sort)
echo "validating ${#files[@]} files"
node "$here/validate_gltf.mjs" "${files[@]}"

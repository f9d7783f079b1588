# SPDX-License-Identifier: GPL-3.0-or-later
# Blender's own glTF importer on a file Serpentine wrote: the named parts, the materials and the
# textures arrive. Run in Blender's background mode (Debian's blender 3.4):
#   blender -b --factory-startup --python tests/blender/import_check.py -- FILE.glb PART [PART...]
# Exits 1 naming what is missing: a part (object) by name, a material without its image texture.
import sys

import bpy
import numpy

# Debian 12 pairs Blender 3.4 with NumPy 1.24, which removed the alias numpy.bool that Blender
# 3.4's glTF importer still uses; restore it so the importer runs as it did with its own NumPy.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

args = sys.argv[sys.argv.index("--") + 1:]
path, parts = args[0], args[1:]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
objects = {o.name: o for o in bpy.data.objects}
problems = []
for name in parts:
    if name not in objects:
        problems.append(f"no object named {name}")
textured = 0
for mat in bpy.data.materials:
    if not mat.use_nodes:
        continue
    for node in mat.node_tree.nodes:
        if node.type == "TEX_IMAGE" and node.image is not None and node.image.size[0] > 0:
            textured += 1
meshes = [o for o in bpy.data.objects if o.type == "MESH"]
cameras = [o for o in bpy.data.objects if o.type == "CAMERA"]
print(f"blender: {len(meshes)} meshes, {len(bpy.data.materials)} materials, {textured} image textures, "
      f"{len(bpy.data.images)} images, {len(cameras)} cameras")
if textured == 0:
    problems.append("no material samples an image texture")
if problems:
    print("blender import check failed: " + "; ".join(problems))
    sys.exit(1)

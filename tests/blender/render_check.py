# SPDX-License-Identifier: GPL-3.0-or-later
# A file Serpentine wrote opens ready to render in Blender (docs/architecture.md, "Lights"): a plain
# import has the scene's camera, looking as the still does and upright (glTF's +Y up is Blender's +Z
# up), the still's three lights, and a small Cycles render of it is not black and shows the
# structure where Serpentine's own still shows it. Run in Blender's background mode (Debian's 3.4):
#   blender -b --factory-startup --python tests/blender/render_check.py -- FILE.glb STILL.png OUT.png
# Exits 1 naming what is wrong.
import sys

import bpy
import numpy

# Debian 12 pairs Blender 3.4 with NumPy 1.24, which removed the alias numpy.bool that Blender
# 3.4's glTF importer still uses; restore it so the importer runs as it did with its own NumPy.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

glb, still_path, out_path = sys.argv[sys.argv.index("--") + 1:][:3]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=glb)
scene = bpy.context.scene
problems = []

cameras = [o for o in bpy.data.objects if o.type == "CAMERA"]
suns = [o for o in bpy.data.objects if o.type == "LIGHT" and o.data.type == "SUN"]
print(f"blender: {len(cameras)} cameras, {len(suns)} suns: "
      + ", ".join(f"{s.name} {s.data.energy:.2f}" for s in suns))
if len(cameras) != 1:
    problems.append(f"{len(cameras)} cameras, 1 expected")
if len(suns) != 3:
    problems.append(f"{len(suns)} sun lights, 3 expected (key, fill, rim)")

still = bpy.data.images.load(still_path)
sw, sh = still.size
width = 160
height = max(1, round(width * sh / sw))
if cameras:
    cam = cameras[0]
    scene.camera = cam
    # Upright: the camera's own up (its local +Y) is Blender's +Z, up to its pitch.
    up = cam.matrix_world.to_3x3().col[1].normalized()
    forward = -cam.matrix_world.to_3x3().col[2].normalized()
    level = (up.z ** 2 + forward.z ** 2) ** 0.5  # 1 when the camera rolls not at all about forward
    print(f"blender: camera up {tuple(round(c, 3) for c in up)}, forward {tuple(round(c, 3) for c in forward)}")
    if up.z < 0.5 or level < 0.99:
        problems.append(f"the camera is not upright: its up is {tuple(round(c, 3) for c in up)}")

scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 16
scene.cycles.use_denoising = False
scene.render.resolution_x, scene.render.resolution_y = width, height
scene.render.resolution_percentage = 100
scene.render.film_transparent = True
scene.render.image_settings.file_format = "PNG"
scene.render.image_settings.color_mode = "RGBA"
scene.render.filepath = out_path
bpy.ops.render.render(write_still=True)

render = bpy.data.images.load(out_path)
rgba = numpy.array(render.pixels[:], dtype=numpy.float32).reshape(height, width, 4)
covered = rgba[..., 3] > 0.5
lit = rgba[..., :3][covered].mean() if covered.any() else 0.0
print(f"blender: render {width}x{height}, {covered.mean():.1%} covered, mean colour of what is covered {lit:.3f}")
if not covered.any():
    problems.append("the render shows nothing")
elif lit < 0.05:
    problems.append(f"the render is black (mean {lit:.3f})")

# Where the still shows something (not its white background), at the render's size.
px = numpy.array(still.pixels[:], dtype=numpy.float32).reshape(sh, sw, 4)
ys = (numpy.arange(height) + 0.5) * sh / height
xs = (numpy.arange(width) + 0.5) * sw / width
small = px[ys.astype(int)][:, xs.astype(int)]
shown = (small[..., :3] < 0.97).any(axis=2)
union = (covered | shown).sum()
iou = (covered & shown).sum() / union if union else 0.0
print(f"blender: the render and the still cover the same pixels to {iou:.2f} (intersection over union)")
if iou < 0.6:
    problems.append(f"the render and the still disagree on where the structure is (IoU {iou:.2f} < 0.6)")

if problems:
    print("blender render check failed: " + "; ".join(problems))
    sys.exit(1)
print("blender render check passed")

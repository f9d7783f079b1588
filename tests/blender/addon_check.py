# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender (background mode) runs the add-on on a mesh nobody here wrote: assimp's textured spider
(OBJ with MTL), its leg Bein1Li laid along a snaking path for the scene's camera. Checks the new
collection (the deformed leg with the leg's own materials and UV map, more vertices to bend, the
curve as a curve object), that the original is hidden and unchanged, that a volume file's labels
are laid too, that a bad case (no faces) is reported, and that a small Cycles render of the result
is not empty.

blender -b --factory-startup --python tests/blender/addon_check.py -- REPO OUT.png [WxH]
"""
import math
import os
import sys

import bpy
from mathutils import Vector

args = sys.argv[sys.argv.index("--") + 1:]
repo, out_png = args[0], args[1]
width, height = (int(x) for x in (args[2] if len(args) > 2 else "320x240").split("x"))
sys.path.insert(0, os.path.join(repo, "blender"))
import serpentine_addon  # noqa: E402

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


serpentine_addon.register()
check(serpentine_addon.bl_info["blender"] <= bpy.app.version, "the add-on is for this Blender")

# The factory scene's cube goes; the spider comes in, its leg is the active object.
bpy.ops.object.select_all(action="SELECT")
for o in list(bpy.context.scene.objects):
    if o.type == "MESH":
        bpy.data.objects.remove(o)
bpy.ops.import_scene.obj(filepath="/usr/share/assimp/models/OBJ/spider.obj", use_split_groups=True)
leg = next(o for o in bpy.context.scene.objects if o.type == "MESH" and o.name.startswith("Bein1Li"))
bpy.context.view_layer.objects.active = leg
before = [tuple(v.co) for v in leg.data.vertices]
materials = [m.name for m in leg.data.materials if m]
uv_layers = [uv.name for uv in leg.data.uv_layers]
check(len(materials) > 0 and len(uv_layers) > 0, f"the leg has materials {materials} and UV maps {uv_layers}")

# The camera looks at the spider from the front, a little above.
bbox = [o.matrix_world @ Vector(c) for o in bpy.context.scene.objects if o.type == "MESH" for c in o.bound_box]
lo = Vector((min(p.x for p in bbox), min(p.y for p in bbox), min(p.z for p in bbox)))
hi = Vector((max(p.x for p in bbox), max(p.y for p in bbox), max(p.z for p in bbox)))
centre, size = (lo + hi) / 2, (hi - lo).length
cam = bpy.context.scene.camera
cam.location = centre + Vector((0, -1.6 * size, 0.6 * size))
cam.rotation_euler = (centre - cam.location).to_track_quat("-Z", "Y").to_euler()
cam.data.clip_start, cam.data.clip_end = 0.01 * size, 20 * size
scene = bpy.context.scene
scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = width, height, 100

result = bpy.ops.serpentine.lay_along()
check(result == {"FINISHED"}, f"the operator finished ({result})")
collection = next((c for c in bpy.data.collections if c.name == "Serpentine: " + leg.name), None)
check(collection is not None, "a new collection holds the result")
objs = {o.type: o for o in collection.objects} if collection else {}
deformed, curve = objs.get("MESH"), objs.get("CURVE")
check(deformed is not None and curve is not None, "a deformed mesh and a curve object")
if deformed:
    check(len(deformed.data.vertices) > len(before), "the deformed leg has the leg's vertices and more, to bend")
    check([m.name for m in deformed.data.materials if m] == materials, "and its materials")
    check([uv.name for uv in deformed.data.uv_layers] == uv_layers, "and its UV maps")
    moved = max((deformed.matrix_world @ v.co - leg.matrix_world @ Vector(b)).length
                for v, b in zip(deformed.data.vertices, before))
    check(moved > 0.05 * size, f"it moved ({moved:.3f} of a scene {size:.3f} across)")
if curve:
    check(len(curve.data.splines) == 1 and len(curve.data.splines[0].points) > 100, "the curve has its points")
check(leg.hide_get() and leg.hide_render, "the original is hidden")
check([tuple(v.co) for v in leg.data.vertices] == before, "and unchanged")

# A volume file instead of a mesh: the vessel sample's labels, meshed, laid along the path.
scene.serpentine.volume = os.path.join(repo, "samples", "volumes", "vessel_labels.nrrd")
scene.serpentine.labels = "vessel"
scene.serpentine.cap_scale = 1.6
result = bpy.ops.serpentine.lay_along()
check(result == {"FINISHED"}, f"the operator lays a volume's labels ({result})")
made = [c for c in bpy.data.collections if c.name.startswith("Serpentine: vessel_labels.nrrd")]
check(len(made) == 1 and any(o.type == "MESH" for o in made[0].objects), "on its own collection")
for o in list(made[0].objects) if made else []:
    o.hide_render = True  # the render below shows the leg
scene.serpentine.volume = ""

# A mesh without faces is reported, not a crash.
verts_only = bpy.data.meshes.new("points")
verts_only.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [], [])
points = bpy.data.objects.new("points", verts_only)
scene.collection.objects.link(points)
bpy.context.view_layer.objects.active = points
try:
    failed = bpy.ops.serpentine.lay_along()
except RuntimeError as e:  # background mode turns the operator's ERROR report into an exception
    failed = {"CANCELLED"}
    check("a mesh with faces expected" in str(e), f"the error names what was expected ({e})")
check(failed == {"CANCELLED"}, "a mesh without faces is refused")
bpy.data.objects.remove(points)

# A small Cycles render of the result, with a sun, is not empty.
sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", type="SUN"))
sun.data.energy = 3
sun.rotation_euler = (math.radians(40), 0, math.radians(30))
scene.collection.objects.link(sun)
scene.render.engine = "CYCLES"
scene.cycles.samples = 16
scene.cycles.device = "CPU"
scene.cycles.use_denoising = False  # Debian builds Blender without OpenImageDenoise
scene.render.film_transparent = True
scene.render.filepath = out_png
bpy.ops.render.render(write_still=True)
img = bpy.data.images.load(out_png)
alpha = list(img.pixels)[3::4]
covered = sum(a > 0.5 for a in alpha) / len(alpha)
check(covered > 0.01, f"the render shows the result ({100 * covered:.1f}% of the frame covered)")

print("addon_check:", "FAILED " + "; ".join(failures) if failures else "passed")
sys.exit(1 if failures else 0)

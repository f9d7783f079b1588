# SPDX-License-Identifier: GPL-3.0-or-later
"""Serpentine inside Blender: lay the selected mesh along a snaking path built for the active
camera's view (docs/blender.md). Needs the Python module serpentine (docs/python.md), found in
the repository's build tree, where `cmake --install` put it, or on SERPENTINE_PYTHONPATH."""

bl_info = {
    "name": "Serpentine",
    "author": "The Serpentine developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > Serpentine",
    "description": "Lay a tubular mesh along a snaking path toward the camera (focus+context illustrations)",
    "category": "Object",
}

import math
import os
import sys

import bpy
from mathutils import Matrix, Vector


def _module_paths():
    """Where the module may be: $SERPENTINE_PYTHONPATH, the build tree of the repository this
    add-on lives in (symlinked or not), and cmake --install's usual prefixes."""
    here = os.path.dirname(os.path.realpath(__file__))
    paths = [p for p in os.environ.get("SERPENTINE_PYTHONPATH", "").split(os.pathsep) if p]
    paths.append(os.path.normpath(os.path.join(here, "..", "..", "build", "python")))
    for prefix in (os.path.expanduser("~/.local"), "/usr/local", "/usr"):
        paths.append(os.path.join(prefix, "lib", "python3", "dist-packages"))
    return paths


def _serpentine():
    """The module serpentine, or an ImportError saying where it was looked for."""
    try:
        import serpentine
        return serpentine
    except ImportError:
        pass
    for p in _module_paths():
        if os.path.isdir(os.path.join(p, "serpentine")) and p not in sys.path:
            sys.path.insert(0, p)
    try:
        import serpentine
        return serpentine
    except ImportError as e:
        raise ImportError("the Python module serpentine was not found (looked in "
                          + ", ".join(_module_paths()) + "): build Serpentine, or set SERPENTINE_PYTHONPATH") from e


class SerpentineSettings(bpy.types.PropertyGroup):
    """The panel's parameters, with the scene file's defaults and ranges (docs/scene.md)."""
    rows: bpy.props.IntProperty(name="Rows", default=3, min=1, max=9, description="curve.grid: rows of the grid")
    cols: bpy.props.IntProperty(name="Columns", default=3, min=1, max=64, description="curve.grid: columns")
    sections: bpy.props.IntProperty(name="Sections", default=3, min=1, max=16,
                                    description="sections: equal sections along the curve, each ending in a focal cap")
    spacing: bpy.props.EnumProperty(name="Depth spacing", default="log",
                                    items=[("log", "Log", "eq. 3.1: depth steps shrink toward the eye"),
                                           ("uniform", "Uniform", "equal depth steps")])
    near: bpy.props.FloatProperty(name="Nearest", default=0.5, min=0.05, max=10,
                                  description="curve.depth.offset: the nearest node, as a share of the camera's distance to the object")
    far: bpy.props.FloatProperty(name="Farthest", default=1.1, min=0.1, max=20,
                                 description="the farthest node, as a share of the camera's distance to the object")
    margin: bpy.props.FloatProperty(name="Margin", default=0.12, min=0.0, max=0.45,
                                    description="curve.box: the frame's margin around the grid, as a share of the frame")
    scale: bpy.props.FloatProperty(name="Thickness", default=1.0, min=0.05, max=10,
                                   description="structure.scale: the cross-section's scale")
    cap_facing: bpy.props.BoolProperty(name="Caps face the eye", default=True,
                                       description="curve.cap_facing: turn each section's end toward the camera")
    cap_scale: bpy.props.FloatProperty(name="Cap scale", default=1.6, min=1.0, max=100.0,
                                       description="sections[].cap.scale: each section widens to this over its last quarter")
    volume: bpy.props.StringProperty(name="Volume", subtype="FILE_PATH", default="",
                                     description="structure.volume: a label volume (NRRD, NIfTI, MetaImage, ...) to mesh and lay, instead of the selected mesh")
    labels: bpy.props.StringProperty(name="Labels", default="",
                                     description="structure.labels: the volume's labels, ids or names, separated by commas")


def _vertical_fov(camera, width, height):
    """The camera's vertical field of view in degrees, as Blender fits the sensor to the frame."""
    cam = camera.data
    fit = cam.sensor_fit
    if fit == "VERTICAL" or (fit == "AUTO" and height > width):
        return math.degrees(cam.angle_y if fit == "VERTICAL" else cam.angle)
    return math.degrees(2 * math.atan(math.tan(cam.angle_x / 2) * height / width))


def _mesh_arrays(mesh, world, to_mm):
    """A mesh's vertices in world millimetres (through `world`) and its triangles (polygons split)."""
    import numpy as np
    mesh.calc_loop_triangles()
    vertices = np.array([tuple(world @ v.co) for v in mesh.vertices], dtype=float) * to_mm
    triangles = np.array([tuple(t.vertices) for t in mesh.loop_triangles], dtype=np.int64)
    return vertices, triangles


def _refined_copy(obj, max_edge):
    """A copy of the object's mesh in world coordinates whose edges are at most `max_edge` long
    (world units): long edges are halved, linearly, until none is longer (at most 8 times). A
    coarse mesh (a low-poly leg: rings only at its joints) bends only where it has vertices; the
    copy keeps the shape, the materials and the UVs (interpolated along the cuts)."""
    import bmesh
    mesh = obj.data.copy()
    bm = bmesh.new()
    bm.from_mesh(mesh)
    bm.transform(obj.matrix_world)
    for _ in range(8):
        long_edges = [e for e in bm.edges if e.calc_length() > max_edge]
        if not long_edges:
            break
        bmesh.ops.subdivide_edges(bm, edges=long_edges, cuts=1, use_grid_fill=True)
    bm.to_mesh(mesh)
    bm.free()
    return mesh


def _scene(context, settings, centre_mm, to_mm):
    """A scene dict (docs/scene.md) for the active camera and the render size, in millimetres."""
    render = context.scene.render
    width = max(16, int(render.resolution_x * render.resolution_percentage / 100))
    height = max(16, int(render.resolution_y * render.resolution_percentage / 100))
    cam = context.scene.camera
    world = cam.matrix_world
    eye = Vector(world.translation) * to_mm
    forward = (world.to_3x3() @ Vector((0, 0, -1))).normalized()
    up = (world.to_3x3() @ Vector((0, 1, 0))).normalized()
    distance = max((Vector(centre_mm) - eye).dot(forward), 1e-3)
    m = settings.margin
    near, far = settings.near, max(settings.far, settings.near * 1.05)
    return {
        "camera": {"position": list(eye), "look_at": list(eye + forward * distance), "up": list(up),
                   "fov_deg": _vertical_fov(cam, width, height)},
        "image": {"width": width, "height": height},
        "curve": {
            "box": [m * width, m * height, (1 - m) * width, (1 - m) * height],
            "grid": [settings.rows, settings.cols],
            "start": [m * width, m * height],
            "end": [(1 - m) * width, (1 - m) * height],
            "depth": {"spacing": settings.spacing, "offset": near * distance, "change": (far - near) * distance},
            "cap_facing": settings.cap_facing,
            "time_limit_s": 10,
        },
        "sections": [{"length": 1} for _ in range(settings.sections)],
    }


def lay_along_snaking_path(context, obj, settings, progress=None):
    """Builds the curve for the active camera, deforms `obj` along it and adds the results to a new
    collection: the deformed copy (the original's materials and UVs, its long edges cut so that it
    bends), the curve as a Blender curve.
    Hides the original. Returns (collection, deformed object, curve object, warnings)."""
    import numpy as np
    serpentine = _serpentine()
    step = progress or (lambda k: None)
    to_mm = 1000.0 * context.scene.unit_settings.scale_length
    vertices, triangles = _mesh_arrays(obj.data, obj.matrix_world, to_mm)
    if len(triangles) == 0:
        raise ValueError(obj.name + ": a mesh with faces expected")
    step(1)
    skeleton = serpentine.skeleton(vertices, triangles)
    axis = skeleton["curve"]
    # The copy that bends: edges no longer than a 60th of the skeleton.
    axis_length = float(np.linalg.norm(np.diff(axis, axis=0), axis=1).sum())
    mesh = _refined_copy(obj, axis_length / 60 / to_mm)
    mesh.name = obj.data.name + " (snaking)"
    vertices, triangles = _mesh_arrays(mesh, Matrix.Identity(4), to_mm)
    scene = _scene(context, settings, vertices.mean(axis=0), to_mm)
    step(2)
    curve = serpentine.snaking_curve(scene)
    eye = np.array(scene["camera"]["position"])
    # The skeleton's end nearer the eye goes where the curve ends, nearest the eye.
    if np.linalg.norm(axis[0] - eye) < np.linalg.norm(axis[-1] - eye):
        axis = axis[::-1]
    step(3)
    laid = serpentine.deform(vertices, triangles, axis, curve, scale=settings.scale,
                             cap_scale=settings.cap_scale if settings.cap_scale > 1 else None)
    warnings = list(skeleton["warnings"])
    if laid["folding_triangles"]:
        warnings.append(f"{laid['folding_triangles']} triangles fold where the curve bends tighter than "
                        "the mesh is thick: lower Thickness or raise Farthest")
    step(4)

    collection = bpy.data.collections.new("Serpentine: " + obj.name)
    context.scene.collection.children.link(collection)
    mesh.vertices.foreach_set("co", (laid["vertices"] / to_mm).ravel())
    mesh.update()
    deformed = bpy.data.objects.new(obj.name + " (snaking)", mesh)
    deformed.matrix_world = Matrix.Identity(4)  # the vertices are in world coordinates
    collection.objects.link(deformed)

    data = bpy.data.curves.new("snaking curve", type="CURVE")
    data.dimensions = "3D"
    spline = data.splines.new("POLY")
    points = curve["points"] / to_mm
    spline.points.add(len(points) - 1)
    for p, q in zip(spline.points, points):
        p.co = (q[0], q[1], q[2], 1.0)
    curve_obj = bpy.data.objects.new("snaking curve", data)
    collection.objects.link(curve_obj)

    obj.hide_set(True)
    obj.hide_render = True
    return collection, deformed, curve_obj, warnings


def volume_object(context, settings):
    """A mesh object of the volume's labels (serpentine.mesh_volume), in world coordinates."""
    serpentine = _serpentine()
    path = bpy.path.abspath(settings.volume)
    labels = [x.strip() for x in settings.labels.split(",") if x.strip()]
    if not labels:
        raise ValueError(path + ": labels: the structure's labels expected (ids or names, separated by commas)")
    # Label names come from an ITK-SNAP table beside the volume (vessel_labels.nrrd: vessel_labels.txt).
    stem = path[: -len(".nii.gz")] if path.endswith(".nii.gz") else os.path.splitext(path)[0]
    table = stem + ".txt" if os.path.isfile(stem + ".txt") else None
    vertices, triangles = serpentine.mesh_volume(path, labels=labels, label_table=table)
    to_mm = 1000.0 * context.scene.unit_settings.scale_length
    mesh = bpy.data.meshes.new(os.path.basename(path) + " " + settings.labels)
    mesh.from_pydata([tuple(v / to_mm) for v in vertices], [], [tuple(int(i) for i in t) for t in triangles])
    mesh.update()
    obj = bpy.data.objects.new(mesh.name, mesh)
    context.scene.collection.objects.link(obj)
    return obj


class SERPENTINE_OT_lay_along(bpy.types.Operator):
    """Lay the active mesh along a snaking path built for the active camera"""
    bl_idname = "serpentine.lay_along"
    bl_label = "Lay along a snaking path"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        has_input = (obj is not None and obj.type == "MESH") or bool(context.scene.serpentine.volume)
        return has_input and context.scene.camera is not None

    def execute(self, context):
        wm = context.window_manager
        wm.progress_begin(0, 4)
        settings = context.scene.serpentine
        try:
            # A volume file, when one is named, else the selected mesh.
            obj = volume_object(context, settings) if settings.volume else context.active_object
            _, deformed, _, warnings = lay_along_snaking_path(context, obj, settings, wm.progress_update)
        except (ImportError, ValueError, RuntimeError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        for w in warnings:
            self.report({"WARNING"}, w)
        self.report({"INFO"}, "laid " + deformed.name + " along a snaking path")
        return {"FINISHED"}


class SERPENTINE_PT_panel(bpy.types.Panel):
    bl_label = "Serpentine"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Serpentine"

    def draw(self, context):
        s = context.scene.serpentine
        layout = self.layout
        col = layout.column(align=True)
        col.label(text="Grid")
        row = col.row(align=True)
        row.prop(s, "rows")
        row.prop(s, "cols")
        col.prop(s, "sections")
        col.prop(s, "margin")
        col = layout.column(align=True)
        col.label(text="Depth")
        col.prop(s, "spacing", text="")
        col.prop(s, "near")
        col.prop(s, "far")
        col = layout.column(align=True)
        col.prop(s, "scale")
        col.prop(s, "cap_scale")
        col.prop(s, "cap_facing")
        col = layout.column(align=True)
        col.label(text="Or a volume file")
        col.prop(s, "volume", text="")
        col.prop(s, "labels")
        layout.operator(SERPENTINE_OT_lay_along.bl_idname, icon="CURVE_PATH")
        if context.scene.camera is None:
            layout.label(text="The scene needs a camera", icon="ERROR")


classes = (SerpentineSettings, SERPENTINE_OT_lay_along, SERPENTINE_PT_panel)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Scene.serpentine = bpy.props.PointerProperty(type=SerpentineSettings)


def unregister():
    del bpy.types.Scene.serpentine
    for c in reversed(classes):
        bpy.utils.unregister_class(c)

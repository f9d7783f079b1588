# SPDX-License-Identifier: GPL-3.0-or-later
"""Serpentine from Python: focus+context illustrations along snaking paths.

The stages of the program as functions on plain data (docs/python.md). Arrays are NumPy arrays,
copied in and out; lengths are in the scene's units (millimetres unless the scene says otherwise),
points are rows (x, y, z). Bad input raises InputError (a ValueError) with the same one-line message
the command line prints; a grid with no path raises InfeasibleError (an InputError). The GIL is
released while C++ works, so other Python threads run meanwhile.

Long calls (snaking_curve, build, Illustration.write and .render, render) take progress=None or a
callable progress(task, done, total), called at each progress point: the start of each phase
(done = total = 0), each step of the path search, each rendered row. Ctrl-C (KeyboardInterrupt),
or an exception the callable raises, stops the work at the next progress point and is raised;
nothing is written.

    import serpentine
    ill = serpentine.build("samples/vessel_in_tissue.json")
    rgba = ill.render(width=640, spp=8)       # (480, 640, 4) uint8
    ill.write("out/vessel")                    # the files `serpentine run` writes
"""

import json as _json
import os as _os

from . import _base
from ._base import InfeasibleError, InputError, __version__


class _Stages:
    """serpentine._serpentine, imported on first use: its libraries (OpenVDB, ITK, CGAL, Embree)
    are about 50 MiB of memory and 0.05 s to load, which meshing a mask never needs
    (docs/python.md, "Two modules")."""

    def __getattr__(self, name):
        from . import _serpentine

        for key, value in vars(_serpentine).items():  # later calls skip this method
            if not key.startswith("__"):
                setattr(self, key, value)
        return getattr(_serpentine, name)


_core = _Stages()


def __getattr__(name):
    """The module's attributes that live in _serpentine (PEP 562): Illustration."""
    if name == "Illustration":
        return _core.Illustration
    raise AttributeError("module 'serpentine' has no attribute " + repr(name))


def __dir__():
    return sorted(set(globals()) | {"Illustration"})

__all__ = [
    "InputError",
    "InfeasibleError",
    "Illustration",
    "solve_path",
    "snaking_curve",
    "read_volume",
    "mesh_volume",
    "mesh_array",
    "skeleton",
    "deform",
    "build",
    "render",
    "set_log_level",
    "__version__",
]


def _scene_text(scene):
    """A scene as the C++ side takes it: (a file path, False), or (a dict's JSON text, True)."""
    if isinstance(scene, dict):
        return _json.dumps(scene), True
    if isinstance(scene, (str, _os.PathLike)):
        return _os.fspath(scene), False
    raise TypeError("scene: a path or a dict expected, got " + type(scene).__name__)


def set_log_level(verbosity):
    """Sets what Serpentine logs to stderr: -1 warnings only, 0 information (default), 1 debug."""
    _core.set_log_level(int(verbosity))


def solve_path(rows, cols, start, end, exclude=(), time_limit=None, box=None):
    """The minimum-turn Hamiltonian path through a rows x cols grid (docs/paths.md).

    start, end: (row, col) nodes; exclude: (row, col) nodes the path leaves out; time_limit: seconds
    for the search (None: the default 60 s; past it, or past 80% of the free memory, the best path
    found and a proven lower bound);
    box: (x0, y0, x1, y1) the grid spans, in pixels (default: square cells, (0, 0, cols, rows)).

    Returns a dict: nodes, an (n, 2) int32 array of (row, col) in path order; total_turn_deg;
    optimal (proven); lower_bound_deg; method ("bounds", "exact" or "beam+relaxation").
    """
    return _core.solve_path(
        int(rows),
        int(cols),
        tuple(start),
        tuple(end),
        [tuple(c) for c in exclude],
        None if time_limit is None else float(time_limit),
        None if box is None else tuple(float(v) for v in box),
    )


def snaking_curve(scene, base=".", samples=201, progress=None):
    """The snaking curve of a scene (a path to a scene file, or a dict of one; docs/scene.md).

    Relative paths in a dict resolve against base. Returns curve.json's fields (path, nurbs,
    sections, metrics, as `serpentine curve` writes them) plus arrays: control_points (n, 3),
    weights (n,), knots, degree; and at `samples` points equally spaced in arc length, the curve's
    rotation-minimizing frames (the tubes' own): points, tangents, normals, binormals (samples, 3)
    and arc_length (samples,).
    """
    return _core.snaking_curve(*_scene_text(scene), str(base), int(samples), progress)


def read_volume(path, label_table=None):
    """A volume file (NRRD, NIfTI, MetaImage, DICOM directory, INR, VDB) as a dict: voxels, a float32
    array indexed [k, j, i] (the file's x fastest); spacing, origin (the centre of voxel 0) and
    direction (3 x 3, columns the i, j, k axes) in world units; integer_valued; and for a label
    volume, labels: {id: {"voxels": count, "name": ..., "color": [r, g, b] (sRGB)}}, the names and
    colours from label_table (an ITK-SNAP or Slicer table) when given."""
    return _core.read_volume(_os.fspath(path), None if label_table is None else _os.fspath(label_table))


def mesh_volume(path, labels=(), iso=None, label_table=None, level=0):
    """The surface of a volume's labels (ids or names from label_table) or of an iso-value of its
    intensities, as `serpentine volume mesh` makes it: (vertices (n, 3) float64 in world units,
    triangles (m, 3) int32). level halves the resolution that many times."""
    return _core.mesh_volume(
        _os.fspath(path),
        [str(x) for x in labels],
        None if iso is None else float(iso),
        None if label_table is None else _os.fspath(label_table),
        int(level),
    )


def mesh_array(voxels, iso=0.5, spacing=(1, 1, 1), origin=(0, 0, 0), smoothing=1):
    """The surface of a NumPy volume, as scikit-image's marching_cubes takes it: voxels a 3-D array
    in read_volume's (k, j, i) order. A mask (bool or uint8) is meshed straight from its voxels at or
    above iso, each vertex placed along its edge by `smoothing` binomial passes (docs/volumes.md,
    "Meshing a mask"); other arrays give the iso-surface of their trilinear interpolation through a
    level set smoothed `smoothing` times. spacing and origin are along i, j, k (x, y, z). Returns
    (vertices (n, 3) float64 in world units, triangles (m, 3) int32): closed, manifold, triangles
    counter-clockwise seen from outside."""
    return _base.mesh_array(voxels, float(iso), [float(x) for x in spacing], [float(x) for x in origin],
                            int(smoothing))


def skeleton(vertices=None, faces=None, method="auto", levels=3, volume=None, labels=(), label_table=None,
             ends=None):
    """The curve skeleton of a structure (docs/skeletons.md), as `serpentine skeleton` finds it.

    Either a closed triangle mesh, vertices (n, 3) and faces (m, 3) vertex indices (CGAL's mean
    curvature flow), or a volume file and its labels (ids, or names from label_table): the labels'
    mask thinned and their surface's flow, both run and compared. method: "auto" (the thinning for
    a volume, the flow for a mesh), "thinning" or "mcf". Returns a dict: path (the branchless path,
    ends extended, (k, 3)); curve (the smoothed curve, 201 points); method (the one used); warnings
    (branches, loops, repairs, disagreement); branches (side branches), branch_nodes (junctions),
    loops; spur_length; reason (why that method); ends (each end's kind, "rounded", "flat", "open",
    "tip" or "inner", and point (1, 3)); graph_nodes and graph_edges (the flow's graph); for a
    volume, agreement_voxels (the two skeletons' Hausdorff distance) and thinning_nodes. ends, (2, 3)
    world points (like VMTK's seed points): the skeleton between the graph nodes nearest them instead
    of the longest path.
    """
    return _core.skeleton(vertices, faces, str(method), int(levels),
                          None if volume is None else _os.fspath(volume), [str(x) for x in labels],
                          None if label_table is None else _os.fspath(label_table),
                          ends)


def deform(vertices, faces, skeleton, curve, start=0.0, end=1.0, scale=1.0, preserve_volume=False, roll_deg=0.0,
           cap_scale=None):
    """Lays a mesh along a curve by the sweep map (thesis section 4.1.5; docs/deformation.md).

    vertices (n, 3), faces (m, 3): the mesh, in the same units as the rest. skeleton (k, 3): the
    mesh's axis, start to end (skeleton()["curve"], or any polyline). curve: where it goes, a dict
    with degree, control_points, weights and knots (snaking_curve()'s, or any NURBS). start, end:
    the stretch of the curve the skeleton fills, as fractions of its length. scale: the
    cross-section's; preserve_volume thins it by 1/sqrt(stretch); roll_deg twists it to that angle
    at the end. cap_scale (in [1, 100], sections[].cap.scale): each of the curve's sections (its
    "sections", fractions of its length; else the stretch [start, end]) widens smoothly to this
    scale over its last quarter, the focal caps of a scene's structure sections. Each point goes to the curve's frame at its own arc length along the skeleton, its
    offset from the skeleton kept in the frame (the first frames agree: no roll where it starts).

    Returns a dict: vertices (n, 3) in the input's order (UV seams and faces unchanged, so the
    input's faces and UVs go with them), normals (n, 3) recomputed, folding_triangles (those at a
    vertex where the map folds: the mesh is thicker than the bend is tight), stretch (the curve's
    stretch over the skeleton's length).
    """
    return _core.deform(vertices, faces, skeleton, dict(curve), float(start), float(end), float(scale),
                        bool(preserve_volume), float(roll_deg), None if cap_scale is None else float(cap_scale))


def build(scene, base=".", name="", progress=None):
    """Builds every part of a scene (a path or a dict) as `serpentine run` does, writing nothing.

    Returns an Illustration: parts (dicts of name, vertices, triangles, normals, uvs, material,
    path), curve (as snaking_curve), report (report.json's figures), write(dir, still=True) (the
    files of `run`, all or none, the still unless still=False; returns their paths) and render(width, height, spp) (an RGBA uint8 array).
    name: the files' stem (default the scene file's).
    """
    return _core.build(*_scene_text(scene), str(base), str(name), progress)


def render(source, width=0, height=0, spp=16, progress=None):
    """The Embree still of an Illustration, or of a .glb/.gltf file from its camera: an (h, w, 4)
    uint8 RGBA array. width 0 takes the scene's image; height 0 keeps its aspect."""
    if isinstance(source, _core.Illustration):
        return source.render(int(width), int(height), int(spp), progress)
    return _core.render_file(_os.fspath(source), int(width), int(height), int(spp), progress)

# SPDX-License-Identifier: GPL-3.0-or-later
"""The Python module against independent truths (docs/python.md): the path against brute force on
small grids, a sphere volume meshes to a sphere, a cylinder's skeleton is its axis, volumes
round-trip exactly, bad input raises InputError with the command line's message, and build() of
samples gives the same report figures as `serpentine run`.

Run by ctest (python_module) with PYTHONPATH at the build tree's python/ and SERPENTINE_EXE the
program; by hand: PYTHONPATH=build/python SERPENTINE_EXE=build/src/cli/serpentine pytest tests/python
"""

import itertools
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import serpentine

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLES = os.path.join(HERE, "..", "..", "samples")
EXE = os.environ.get("SERPENTINE_EXE", "serpentine")


def brute_force_turn(rows, cols, start, end, excluded=()):
    """The least total turn (degrees) of a Hamiltonian path from start to end by 8-neighbour steps
    that never uses both diagonals of one square, over every such path; None if there is none."""
    nodes = [(r, c) for r in range(rows) for c in range(cols) if (r, c) not in excluded]
    pos = {n: (n[1] + 0.5, n[0] + 0.5) for n in nodes}
    best = [None]

    def turn(a, b, c):
        u = (pos[b][0] - pos[a][0], pos[b][1] - pos[a][1])
        v = (pos[c][0] - pos[b][0], pos[c][1] - pos[b][1])
        cos = (u[0] * v[0] + u[1] * v[1]) / math.hypot(*u) / math.hypot(*v)
        return math.degrees(math.acos(max(-1.0, min(1.0, cos))))

    def walk(path, seen, diagonals, cost):
        if best[0] is not None and cost >= best[0] - 1e-9:
            return
        here = path[-1]
        if len(path) == len(nodes):
            if here == end:
                best[0] = cost
            return
        for dr, dc in itertools.product((-1, 0, 1), repeat=2):
            nxt = (here[0] + dr, here[1] + dc)
            if (dr, dc) == (0, 0) or nxt not in pos or nxt in seen or (nxt == end and len(path) + 1 < len(nodes)):
                continue
            square = None
            if dr and dc:  # a diagonal of the square with corners here and nxt
                square = (min(here[0], nxt[0]), min(here[1], nxt[1]))
                kind = (dr * dc) > 0
                if (square, not kind) in diagonals:
                    continue
            extra = turn(path[-2], here, nxt) if len(path) >= 2 else 0.0
            seen.add(nxt)
            path.append(nxt)
            if square is not None:
                diagonals.add((square, kind))
            walk(path, seen, diagonals, cost + extra)
            if square is not None:
                diagonals.discard((square, kind))
            path.pop()
            seen.discard(nxt)

    walk([start], {start}, set(), 0.0)
    return best[0]


@pytest.mark.parametrize(
    "rows,cols,start,end,excluded",
    [(3, 3, (0, 0), (2, 2), ()), (3, 4, (0, 0), (2, 3), ()), (2, 5, (0, 0), (1, 4), ()),
     (3, 4, (1, 0), (1, 3), ()), (4, 4, (0, 0), (3, 3), ((1, 2),)), (3, 5, (0, 2), (2, 2), ())],
)
def test_path_is_the_brute_force_optimum(rows, cols, start, end, excluded):
    p = serpentine.solve_path(rows, cols, start, end, exclude=excluded)
    want = brute_force_turn(rows, cols, start, end, set(excluded))
    assert want is not None
    assert p["optimal"]
    assert p["total_turn_deg"] == pytest.approx(want, abs=1e-6)
    nodes = [tuple(n) for n in p["nodes"]]
    assert nodes[0] == start and nodes[-1] == end
    assert sorted(nodes) == sorted((r, c) for r in range(rows) for c in range(cols) if (r, c) not in excluded)


def test_no_path_is_an_infeasible_error():
    # On a 1 x 3 grid no Hamiltonian path joins the middle to an end... it does; the two ends
    # of a 3 x 3 grid's middle row do not: a path from centre to centre is impossible.
    with pytest.raises(serpentine.InfeasibleError):
        serpentine.solve_path(3, 3, (1, 1), (1, 1))
    with pytest.raises(serpentine.InputError, match="end: a node of the 3x4 grid expected"):
        serpentine.solve_path(3, 4, (0, 0), (5, 3))


def write_nrrd(path, voxels, spacing):
    """A raw little-endian float NRRD of voxels indexed [k, j, i], written by hand."""
    k, j, i = voxels.shape
    header = (
        "NRRD0004\ntype: float\ndimension: 3\nspace: left-posterior-superior\n"
        f"sizes: {i} {j} {k}\nspace directions: ({spacing[0]},0,0) (0,{spacing[1]},0) (0,0,{spacing[2]})\n"
        "encoding: raw\nendian: little\nspace origin: (0,0,0)\n\n"
    )
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(np.ascontiguousarray(voxels, dtype="<f4").tobytes())


def ball(n, radius, spacing):
    k, j, i = np.meshgrid(*(np.arange(n) for _ in range(3)), indexing="ij")
    c = (n - 1) / 2
    d = np.sqrt(((i - c) * spacing[0]) ** 2 + ((j - c) * spacing[1]) ** 2 + ((k - c) * spacing[2]) ** 2)
    return (d <= radius).astype(np.float32), c


def test_volume_round_trips_exactly(tmp_path):
    rng = np.random.default_rng(3)
    voxels = rng.random((5, 6, 7)).astype(np.float32)
    write_nrrd(tmp_path / "v.nrrd", voxels, (0.5, 0.75, 2.0))
    v = serpentine.read_volume(tmp_path / "v.nrrd")
    assert v["voxels"].shape == (5, 6, 7)
    assert v["voxels"].dtype == np.float32
    np.testing.assert_array_equal(v["voxels"], voxels)
    assert v["spacing"] == pytest.approx([0.5, 0.75, 2.0])


def test_a_sphere_volume_meshes_to_a_sphere(tmp_path):
    spacing = (1.0, 1.0, 1.0)
    voxels, c = ball(40, 12.0, spacing)
    write_nrrd(tmp_path / "ball.nrrd", voxels, spacing)
    vertices, triangles = serpentine.mesh_volume(tmp_path / "ball.nrrd", labels=[1])
    assert vertices.shape[1] == 3 and triangles.shape[1] == 3
    r = np.linalg.norm(vertices - np.array([c, c, c]), axis=1)
    assert abs(r.mean() - 12.0) < 0.6
    assert r.std() < 0.5
    # Closed and oriented: the divergence theorem gives a ball's volume, of a radius within half a
    # voxel of the mask's.
    a, b, d = (vertices[triangles[:, k]] for k in range(3))
    volume = abs(np.einsum("ij,ij->i", a, np.cross(b, d)).sum()) / 6
    assert 4 / 3 * math.pi * 11.5**3 < volume < 4 / 3 * math.pi * 12.5**3


def enclosed_volume(vertices, triangles):
    """The signed volume by the divergence theorem: positive for a closed mesh facing outward."""
    a, b, d = (vertices[triangles[:, k]] for k in range(3))
    return np.einsum("ij,ij->i", a, np.cross(b, d)).sum() / 6


def test_mesh_array_is_the_analytic_sphere_on_anisotropic_offset_voxels():
    # A smooth field, 9 - |p - c| (iso 0), on voxels of 0.5 x 0.75 x 1.0 placed at an origin: the
    # surface is the sphere of radius 9 about c in world coordinates, whatever the voxels.
    spacing, origin = (0.5, 0.75, 1.0), (3.0, -2.0, 5.0)
    shape = (26, 34, 50)  # (k, j, i): 25, 24.75 and 25 world units across
    k, j, i = np.meshgrid(*(np.arange(n) for n in shape), indexing="ij")
    world = np.stack([origin[0] + i * spacing[0], origin[1] + j * spacing[1], origin[2] + k * spacing[2]], -1)
    c = np.array([15.5, 10.5, 17.0])
    field = (9.0 - np.linalg.norm(world - c, axis=-1)).astype(np.float32)
    vertices, triangles = serpentine.mesh_array(field, iso=0.0, spacing=spacing, origin=origin, smoothing=0)
    r = np.linalg.norm(vertices - c, axis=1)
    assert np.abs(r - 9.0).max() < 0.05
    assert enclosed_volume(vertices, triangles) == pytest.approx(4 / 3 * math.pi * 9.0**3, rel=0.01)


def test_mesh_array_keeps_a_cavity_as_marching_cubes_does():
    # A hollow ball (radii 12 and 6): two surfaces, the cavity's facing in, so the enclosed volume is
    # the shell's, as scikit-image's marching_cubes (the peer) finds it on the same mask (6282;
    # ours 6259 unsmoothed). Smoothed, each surface stays within half a voxel of the mask's
    # (docs/volumes.md, "Smoothing is constrained"; one pass measured 5948).
    measure = pytest.importorskip("skimage.measure")
    outer, c = ball(40, 12.0, (1, 1, 1))
    inner, _ = ball(40, 6.0, (1, 1, 1))
    shell = outer - inner
    v, f, _, _ = measure.marching_cubes(shell, 0.5)
    peer = abs(enclosed_volume(v[:, ::-1], f))
    assert enclosed_volume(*serpentine.mesh_array(shell, smoothing=0)) == pytest.approx(peer, rel=0.01)
    vertices, triangles = serpentine.mesh_array(shell)
    ours = enclosed_volume(vertices, triangles)
    assert 4 / 3 * math.pi * (11.5**3 - 6.5**3) < ours < 4 / 3 * math.pi * (12.5**3 - 5.5**3)
    assert ours < 0.95 * enclosed_volume(*serpentine.mesh_array(outer))
    r = np.linalg.norm(vertices - c, axis=1)
    assert ((r > 4) & (r < 8)).any() and ((r > 10) & (r < 14)).any() and not ((r > 8) & (r < 10)).any()


def test_mesh_array_meshes_a_byte_mask_as_marching_cubes_does():
    # A uint8 mask goes straight from its voxels (docs/volumes.md, "Meshing a mask"). Unsmoothed it
    # is marching cubes at 0.5 with the vertices at the edges' midpoints: scikit-image's triangle
    # count and enclosed volume on the same hollow ball, on anisotropic voxels. Smoothed, the
    # vertices move along their edges only (the same triangles); the shell's volume stays within 1%
    # of the analytic one (measured 0.57% under: the smoothing's pull on the curved surfaces).
    measure = pytest.importorskip("skimage.measure")
    spacing = (0.8, 1.0, 1.25)
    outer, c = ball(44, 16.0, spacing)
    inner, _ = ball(44, 7.0, spacing)
    shell = (outer - inner).astype(np.uint8)
    v, f, _, _ = measure.marching_cubes(shell, 0.5, spacing=spacing[::-1])
    peer = abs(enclosed_volume(v[:, ::-1], f))
    vertices, triangles = serpentine.mesh_array(shell, spacing=spacing, smoothing=0)
    assert len(triangles) == len(f)
    assert enclosed_volume(vertices, triangles) == pytest.approx(peer, rel=1e-3)
    smooth_vertices, smooth_triangles = serpentine.mesh_array(shell.astype(bool), spacing=spacing)
    assert np.array_equal(smooth_triangles, triangles)
    analytic = 4 / 3 * math.pi * (16.0**3 - 7.0**3)
    assert enclosed_volume(smooth_vertices, smooth_triangles) == pytest.approx(analytic, rel=0.01)
    # Every edge of the closed surface has two triangles, traversed in opposite directions.
    directed = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    assert len(np.unique(directed, axis=0)) == len(directed)
    assert np.array_equal(np.unique(directed, axis=0), np.unique(directed[:, ::-1], axis=0))


def test_mesh_array_checks_its_arguments():
    with pytest.raises(serpentine.InputError, match="voxels: a 3-D array expected, got 2"):
        serpentine.mesh_array(np.zeros((4, 4)))
    with pytest.raises(serpentine.InputError, match="spacing: spacings in"):
        serpentine.mesh_array(np.zeros((4, 4, 4)), spacing=(1, -1, 1))
    with pytest.raises(serpentine.InputError, match="spacing: three numbers"):
        serpentine.mesh_array(np.zeros((4, 4, 4)), spacing=(1, 1))
    bad = np.zeros((4, 4, 4))
    bad[1, 2, 3] = np.nan
    with pytest.raises(serpentine.InputError, match="voxels: finite values"):
        serpentine.mesh_array(bad)
    with pytest.raises(serpentine.InputError, match="voxels: 1 to 65536"):
        serpentine.mesh_array(np.zeros((0, 4, 4)))
    empty_vertices, empty_triangles = serpentine.mesh_array(np.zeros((4, 4, 4)))
    assert len(empty_vertices) == 0 and len(empty_triangles) == 0


def test_meshing_a_mask_loads_none_of_the_heavy_libraries():
    # A fresh interpreter: importing the package and meshing a mask keeps serpentine._serpentine
    # (and with it OpenVDB, ITK, CGAL, Embree) unloaded; a float array and build() load it, and
    # both modules raise the one InputError class (docs/python.md, "Two modules").
    script = """
import sys, numpy as np, serpentine
def loaded():
    maps = open("/proc/self/maps").read()
    return "serpentine._serpentine" in sys.modules, "libopenvdb" in maps
mask = np.zeros((12, 12, 12), np.uint8)
mask[3:9, 3:9, 3:9] = 1
vertices, triangles = serpentine.mesh_array(mask)
print(len(triangles), *loaded())
try:
    serpentine.mesh_array(np.zeros((2, 2)))
except serpentine.InputError as e:
    print(type(e).__module__)
vertices, triangles = serpentine.mesh_array(mask.astype(np.float32))
print(len(triangles) > 0, *loaded())
try:
    serpentine.build({"no such key": 1})
except serpentine.InputError as e:
    print(type(e).__module__, isinstance(e, ValueError))
"""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(serpentine.__file__))))
    assert run.returncode == 0, run.stderr
    lines = run.stdout.split("\n")
    assert lines[0].split()[1:] == ["False", "False"] and int(lines[0].split()[0]) > 0
    assert lines[1] == "serpentine._base"
    assert lines[2] == "True True True"
    assert lines[3] == "serpentine._base True"


def closed_cylinder(radius, length, segments=48, rings=60):
    """A closed cylinder along z with its ends capped by fans: vertices and triangles."""
    v = []
    for r in range(rings + 1):
        z = length * r / rings
        for s in range(segments):
            t = 2 * math.pi * s / segments
            v.append((radius * math.cos(t), radius * math.sin(t), z))
    f = []
    for r in range(rings):
        for s in range(segments):
            a, b = r * segments + s, r * segments + (s + 1) % segments
            f += [(a, b, b + segments), (a, b + segments, a + segments)]
    bottom, top = len(v), len(v) + 1
    v += [(0, 0, 0), (0, 0, length)]
    for s in range(segments):
        f.append((bottom, (s + 1) % segments, s))
        f.append((top, rings * segments + s, rings * segments + (s + 1) % segments))
    return np.array(v, dtype=float), np.array(f, dtype=np.int64)


def test_a_cylinders_skeleton_is_its_axis():
    vertices, faces = closed_cylinder(3.0, 60.0)
    k = serpentine.skeleton(vertices, faces)
    assert k["method"] == "mcf"
    assert k["branches"] == 0 and k["loops"] == 0
    off_axis = np.hypot(k["curve"][:, 0], k["curve"][:, 1])
    assert off_axis.max() < 0.3  # a tenth of the radius
    span = k["curve"][:, 2].max() - k["curve"][:, 2].min()
    assert span > 50.0  # most of the 60 mm, the ends extended into the caps


def test_bad_meshes_are_input_errors():
    vertices, faces = closed_cylinder(3.0, 60.0, segments=8, rings=4)
    with pytest.raises(serpentine.InputError, match="faces: vertex indices in"):
        serpentine.skeleton(vertices, np.array([[0, 1, 999]]))
    with pytest.raises(serpentine.InputError, match="vertices: an \\(n, 3\\) array expected"):
        serpentine.skeleton(vertices[:, :2], faces)
    bad = vertices.copy()
    bad[0, 0] = np.nan
    with pytest.raises(serpentine.InputError, match="finite coordinates"):
        serpentine.skeleton(bad, faces)


def run_cli(*args):
    return subprocess.run([EXE, *args], capture_output=True, text=True)


def test_scene_errors_carry_the_command_lines_message(tmp_path):
    scene = {"curve": {"box": [0, 0, 400, 300], "grid": [3, 0], "start": [0, 0], "end": [1, 1]}}
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(scene))
    cli = run_cli("curve", str(path), "-o", str(tmp_path / "out"))
    assert cli.returncode == 2
    with pytest.raises(serpentine.InputError) as e:
        serpentine.snaking_curve(str(path))
    assert cli.stderr.strip() == "serpentine: error: " + str(e.value)
    with pytest.raises(TypeError):
        serpentine.build(42)


def test_the_curve_is_the_command_lines(tmp_path):
    scene = os.path.join(SAMPLES, "fig6_5_moved_nodes.json")
    assert run_cli("-q", "curve", scene, "-o", str(tmp_path)).returncode == 0
    want = json.loads((tmp_path / "curve.json").read_text())
    got = serpentine.snaking_curve(scene)
    assert got["path"] == want["path"]
    assert got["metrics"] == want["metrics"]
    np.testing.assert_allclose(got["control_points"], np.array(want["nurbs"]["control_points"]), rtol=0, atol=1e-9)
    # The sampled points lie on the curve: the first and last are its ends.
    np.testing.assert_allclose(got["points"][0], got["control_points"][0], atol=1e-9)
    np.testing.assert_allclose(got["points"][-1], got["control_points"][-1], atol=1e-9)
    assert np.allclose(np.linalg.norm(got["tangents"], axis=1), 1)


def figures(report):
    """report.json without what depends on the moment or on writing: every time (as
    tests/pipeline/compare_reports.py leaves them out), the files and the still."""
    if isinstance(report, dict):
        return {k: figures(v) for k, v in report.items()
                if k not in ("files", "render") and not any(t in k for t in ("seconds", "per_second", "timings", "rays"))}
    if isinstance(report, list):
        return [figures(v) for v in report]
    return report


EVERY_SAMPLE = sorted(os.path.splitext(f)[0] for f in os.listdir(SAMPLES) if f.endswith(".json"))
@pytest.mark.parametrize("sample", EVERY_SAMPLE)
def test_build_gives_the_figures_of_run(tmp_path, sample):
    """Every sample: build() gives the figures `serpentine run` writes, or fails with its message."""
    scene = os.path.join(SAMPLES, sample + ".json")
    cli = run_cli("-q", "run", scene, "-o", str(tmp_path / "cli"), "--no-still")
    if cli.returncode != 0:
        assert cli.returncode == 2, cli.stderr
        with pytest.raises(serpentine.InputError) as e:
            serpentine.build(scene)
        assert cli.stderr.strip().splitlines()[-1] == "serpentine: error: " + str(e.value)
        return
    want = json.loads((tmp_path / "cli" / "report.json").read_text())
    ill = serpentine.build(scene)
    # Every sample, the remeshed meshes too: CGAL's flow is deterministic (docs/skeletons.md,
    # "Determinism"), where the elephant's, the femur's and the spider's leg's figures once varied.
    assert ill.name == sample
    assert figures(ill.report) == figures(want)
    if sample == "demo_coax":  # and the files it writes are run's, with the same report
        written = ill.write(str(tmp_path / "py"), still=False)
        assert sorted(os.path.basename(p) for p in written) == sorted(want["files"])
        assert figures(json.loads((tmp_path / "py" / "report.json").read_text())) == figures(want)
    names = [p["name"] for p in ill.parts]
    assert len(names) == want["counts"]["parts"]
    assert sum(len(p["triangles"]) for p in ill.parts) == want["counts"]["triangles"]


def test_the_still_is_the_command_lines(tmp_path):
    scene = os.path.join(SAMPLES, "fig6_5_moved_nodes.json")
    assert run_cli("-q", "run", scene, "-o", str(tmp_path), "--width", "160", "--spp", "2").returncode == 0
    ill = serpentine.build(scene)
    rgba = ill.render(width=160, spp=2)
    assert rgba.shape == (120, 160, 4) and rgba.dtype == np.uint8
    from_file = serpentine.render(tmp_path / "fig6_5_moved_nodes.glb", width=160, spp=2)
    np.testing.assert_array_equal(rgba, from_file)
    assert (rgba[..., :3] < 200).any(), "something is drawn"


def open_tube(radius, length, segments=32, rings=40):
    """An open tube along z (no caps): vertices and triangles."""
    v, f = closed_cylinder(radius, length, segments, rings)
    n = (rings + 1) * segments
    return v[:n], np.array([t for t in f if max(t) < n], dtype=np.int64)


def straight_curve(p0, p1):
    """A clamped cubic NURBS along the segment p0 -> p1 (control points evenly spaced)."""
    cps = np.linspace(p0, p1, 4)
    return {"degree": 3, "control_points": cps, "weights": np.ones(4), "knots": [0, 0, 0, 0, 1, 1, 1, 1]}


def quarter_circle(radius):
    """The exact quarter circle of `radius` about the origin in z = 0, from (R, 0, 0) to (0, R, 0),
    as a rational quadratic (weights 1, 1/sqrt(2), 1)."""
    return {"degree": 2, "control_points": np.array([[radius, 0, 0], [radius, radius, 0], [0, radius, 0]]),
            "weights": np.array([1, math.sqrt(0.5), 1]), "knots": [0, 0, 0, 1, 1, 1]}


def test_a_straight_tube_deforms_to_itself():
    vertices, faces = open_tube(2.0, 40.0)
    axis = np.array([[0, 0, 0], [0, 0, 40.0]])
    d = serpentine.deform(vertices, faces, axis, straight_curve([0, 0, 0], [0, 0, 40.0]))
    assert d["stretch"] == pytest.approx(1, abs=1e-6)
    assert d["folding_triangles"] == 0
    np.testing.assert_allclose(d["vertices"], vertices, atol=1e-6 * 40)


def test_a_straight_tube_bends_onto_an_exact_arc():
    # A tube of radius 2 along z, laid along a quarter circle of radius 30: every vertex ends 2 from
    # the arc (the analytic distance to the circle), and the tube's length becomes the arc's.
    R, r = 30.0, 2.0
    length = R * math.pi / 2
    vertices, faces = open_tube(r, length)
    axis = np.array([[0, 0, 0], [0, 0, length]])
    d = serpentine.deform(vertices, faces, axis, quarter_circle(R))
    q = d["vertices"]
    to_circle = np.hypot(np.hypot(q[:, 0], q[:, 1]) - R, q[:, 2])
    np.testing.assert_allclose(to_circle, r, rtol=0.01)
    assert d["stretch"] == pytest.approx(1, rel=1e-3)
    assert d["folding_triangles"] == 0
    # The ends land on the arc's ends: the first ring about (R, 0, 0), the last about (0, R, 0).
    first, last = q[:32].mean(axis=0), q[-32:].mean(axis=0)
    np.testing.assert_allclose(first, [R, 0, 0], atol=0.05)
    np.testing.assert_allclose(last, [0, R, 0], atol=0.05)
    # A bend tighter than the tube is thick folds, and says so.
    tight = serpentine.deform(vertices * [1, 1, 0.1], faces, axis * [1, 1, 0.1], quarter_circle(1.0))
    assert tight["folding_triangles"] > 0


def test_deform_checks_its_arguments():
    vertices, faces = open_tube(2.0, 40.0, 8, 4)
    axis = np.array([[0, 0, 0], [0, 0, 40.0]])
    with pytest.raises(serpentine.InputError, match="skeleton: an \\(n, 3\\) array of at least 2 points"):
        serpentine.deform(vertices, faces, axis[:1], straight_curve([0, 0, 0], [0, 0, 1]))
    bad = straight_curve([0, 0, 0], [0, 0, 1])
    bad["knots"] = [0, 1]
    with pytest.raises(serpentine.InputError, match="curve: a consistent NURBS curve expected"):
        serpentine.deform(vertices, faces, axis, bad)
    with pytest.raises(serpentine.InputError, match="start"):
        serpentine.deform(vertices, faces, axis, straight_curve([0, 0, 0], [0, 0, 1]), start=0.8, end=0.2)


def test_deform_along_a_scenes_curve_keeps_the_mesh(tmp_path):
    # The curve snaking_curve() returns is a curve deform() takes; faces stay as they were.
    vertices, faces = open_tube(3.0, 100.0)
    c = serpentine.snaking_curve(os.path.join(SAMPLES, "fig6_5_moved_nodes.json"))
    d = serpentine.deform(vertices, faces, np.array([[0, 0, 0], [0, 0, 100.0]]), c, start=0.1, end=0.4)
    assert d["vertices"].shape == vertices.shape
    assert np.isfinite(d["vertices"]).all()


def test_progress_reaches_the_callback():
    seen = []
    ill = serpentine.build(os.path.join(SAMPLES, "demo_coax.json"), progress=lambda *t: seen.append(t))
    tasks = [t for t, _, _ in seen]
    assert "path" in tasks and "tubes" in tasks
    seen.clear()
    ill.render(width=160, spp=1, progress=lambda *t: seen.append(t))
    assert seen[-1] == ("render", 120, 120)
    assert all(0 <= d <= n for _, d, n in seen)


def test_an_exception_in_the_callback_stops_the_work_and_nothing_is_written(tmp_path):
    ill = serpentine.build(os.path.join(SAMPLES, "fig6_5_moved_nodes.json"))

    def stop(task, done, total):
        if task == "render" and done > 10:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        ill.write(str(tmp_path / "out"), progress=stop)
    assert not (tmp_path / "out").exists()
    # The listener is gone afterwards: the next call runs to its end.
    assert len(ill.write(str(tmp_path / "again"), still=False)) > 3


def test_ctrl_c_interrupts_a_long_still(tmp_path):
    import _thread
    import threading
    import time
    ill = serpentine.build(os.path.join(SAMPLES, "fig6_5_moved_nodes.json"))
    timer = threading.Timer(0.3, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        ill.render(width=1280, spp=512)  # a minute's work
    assert time.monotonic() - start < 10


def test_focal_caps_widen_the_last_quarter_of_each_section():
    # A straight tube along a straight curve with two sections: its radius is the tube's over the
    # first three quarters of each section and grows to cap_scale times it at each section's end.
    r, length = 2.0, 80.0
    vertices, faces = open_tube(r, length, segments=16, rings=160)
    axis = np.array([[0, 0, 0], [0, 0, length]])
    curve = dict(straight_curve([0, 0, 0], [0, 0, length]), sections=[{"start": 0, "end": 0.5}, {"start": 0.5, "end": 1}])
    d = serpentine.deform(vertices, faces, axis, curve, cap_scale=2.0)
    q = d["vertices"]
    radius, z = np.hypot(q[:, 0], q[:, 1]), q[:, 2]
    for s0, s1 in ((0, 40), (40, 80)):
        body = (z > s0 + 1) & (z < s0 + 0.75 * (s1 - s0) - 1)
        np.testing.assert_allclose(radius[body], r, rtol=1e-6)
        end = np.abs(z - (s1 - 1e-9)) < 0.3
        assert radius[end].max() == pytest.approx(2 * r, rel=0.02)
    with pytest.raises(serpentine.InputError, match="cap_scale"):
        serpentine.deform(vertices, faces, axis, curve, cap_scale=0.5)


def test_the_curves_frames_are_orthonormal_and_follow_it():
    c = serpentine.snaking_curve(os.path.join(SAMPLES, "demo_coax.json"), samples=401)
    t, n, b = c["tangents"], c["normals"], c["binormals"]
    for u, v in ((t, n), (t, b), (n, b)):
        np.testing.assert_allclose(np.einsum("ij,ij->i", u, v), 0, atol=1e-9)
    np.testing.assert_allclose(np.cross(t, n), b, atol=1e-9)  # right-handed
    # Equally spaced in arc length, the last at the curve's length; the tangent is the chord's
    # direction between close samples.
    s = c["arc_length"]
    np.testing.assert_allclose(np.diff(s), s[-1] / 400, rtol=1e-6)
    assert s[-1] == pytest.approx(c["metrics"]["length"], rel=1e-4)
    chords = np.diff(c["points"], axis=0)
    chords /= np.linalg.norm(chords, axis=1)[:, None]
    assert np.einsum("ij,ij->i", chords, t[:-1]).min() > 0.99


def test_a_label_volume_reads_with_its_labels():
    v = serpentine.read_volume(os.path.join(SAMPLES, "volumes", "vessel_labels.nrrd"),
                               label_table=os.path.join(SAMPLES, "volumes", "vessel_labels.txt"))
    assert v["integer_valued"]
    counts = {i: int((v["voxels"] == i).sum()) for i in (0, 1, 2)}
    assert {i: info["voxels"] for i, info in v["labels"].items()} == counts
    assert v["labels"][2]["name"] == "vessel"


def test_a_volumes_skeleton_runs_both_methods_like_the_command_line(tmp_path):
    volume = os.path.join(SAMPLES, "volumes", "vessel_labels.nrrd")
    k = serpentine.skeleton(volume=volume, labels=[2])
    assert k["agreement_voxels"] < 2
    assert [e["kind"] for e in k["ends"]] == ["rounded", "rounded"]
    cli = run_cli("-q", "skeleton", volume, "--labels", "2", "--spp", "1", "-o", str(tmp_path))
    assert cli.returncode == 0, cli.stderr
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["used"] == k["method"]
    assert report["reason"] == k["reason"]
    # Chosen ends: the same skeleton between two points near its ends, as the command line's.
    ends = [e["point"][0] for e in k["ends"]]
    chosen = serpentine.skeleton(volume=volume, labels=[2], ends=ends)
    assert np.abs(chosen["path"][[0, -1]] - np.array(ends)).max() < 0.5
    with pytest.raises(serpentine.InputError, match="ends"):
        serpentine.skeleton(volume=volume, labels=[2], ends=[[0, 0, 0]])
    with pytest.raises(serpentine.InputError, match="a mesh \\(vertices and faces\\) or a volume"):
        serpentine.skeleton()
    with pytest.raises(serpentine.InputError, match="labels"):
        serpentine.skeleton(volume=volume)


def test_a_mesh_without_a_camera_is_framed_wherever_it_lies(tmp_path):
    # An OBJ has no camera: the still looks from +Z at the centre of its bounds, however far from
    # the origin it lies (it took the default camera at (0, 0, 800) and missed such meshes).
    vertices, triangles = closed_cylinder(30.0, 60.0, segments=16, rings=4)
    vertices = vertices + np.array([5000.0, -3000.0, 200.0])
    with open(tmp_path / "far.obj", "w") as f:
        for p in vertices:
            f.write("v %g %g %g\n" % tuple(p))
        for t in triangles:
            f.write("f %d %d %d\n" % tuple(t + 1))
    Image = pytest.importorskip("PIL.Image")  # python3-pil: a dependency of python3-skimage
    r = run_cli("render", str(tmp_path / "far.obj"), "-o", str(tmp_path / "far.png"), "--width", "64", "--spp", "1")
    assert r.returncode == 0, r.stderr
    img = np.asarray(Image.open(tmp_path / "far.png"))
    assert img.shape[:2] == (48, 64)
    covered = (img[..., :3].astype(int).sum(-1) < 750).nonzero()  # not the white background
    assert len(covered[0]) > 100
    assert abs(covered[0].mean() - 23.5) < 3 and abs(covered[1].mean() - 31.5) < 3

#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Vertex deformation against Blender's Curve modifier, in one run (issue 20; figures in
docs/deformation.md, "Measured").

The same million-vertex tube as bench_deform's BM_VertexDeformMillion (radius 12 around x from 16
to 516, 1000 x 1000 vertices) bent along the same clamped cubic B-spline (a NURBS of order 4 with
end points in Blender), deformed along x. Blender evaluates the modifier through its dependency
graph (the evaluated mesh's copy included; the same with the modifier off is printed too, and
subtracted); Serpentine's side is bench_deform's BM_VertexDeformMillion: deform_vertices in the
mesh's own storage, its copy made untimed as Blender's is subtracted (the seam-aware normals
included; BM_VertexDeformMillionCopy, into a new mesh, runs beside it). Both use every core.

usage: bench_blender_curve.py --bench-deform BUILD/tests/bench/bench_deform [--blender blender]
                              [--repeat 5]
Prints vertices per second for both and the ratio; exits 0 (a benchmark, not a test), also when
Blender is missing (said on stderr).
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

BLENDER = r"""
import bpy, json, math, sys, time
repeat = int(sys.argv[sys.argv.index("--") + 1])
bpy.ops.wm.read_factory_settings(use_empty=True)
around, along = 1000, 1000
verts = []
for j in range(along):
    x = 16 + 500.0 * j / (along - 1)
    for i in range(around):
        t = 2 * math.pi * i / around
        verts.append((x, 16 + 12 * math.cos(t), 16 + 12 * math.sin(t)))
faces = []
for j in range(along - 1):
    for i in range(around):
        a, b = j * around + i, j * around + (i + 1) % around
        faces.append((a, b, b + around, a + around))
mesh = bpy.data.meshes.new("tube")
mesh.from_pydata(verts, [], faces)
tube = bpy.data.objects.new("tube", mesh)
bpy.context.scene.collection.objects.link(tube)
curve = bpy.data.curves.new("target", "CURVE")
curve.dimensions = "3D"
spline = curve.splines.new("NURBS")
points = [(0, 0, 0), (250, 0, 0), (300, 150, 40), (50, 200, 80), (50, 350, 120), (300, 400, 160)]
spline.points.add(len(points) - 1)
for p, c in zip(spline.points, points):
    p.co = (c[0], c[1], c[2], 1.0)
spline.order_u = 4
spline.use_endpoint_u = True
spline.resolution_u = 64
target = bpy.data.objects.new("target", curve)
bpy.context.scene.collection.objects.link(target)
modifier = tube.modifiers.new("curve", "CURVE")
modifier.object = target
modifier.deform_axis = "POS_X"


def evaluate():
    times = []
    for _ in range(repeat):
        tube.update_tag()
        t = time.perf_counter()
        graph = bpy.context.evaluated_depsgraph_get()
        graph.update()
        evaluated = tube.evaluated_get(graph)
        n = len(evaluated.data.vertices)
        times.append(time.perf_counter() - t)
    return sorted(times)[len(times) // 2], n


with_modifier, n = evaluate()
modifier.show_viewport = False
without, _ = evaluate()
print("RESULT " + json.dumps({"vertices": n, "with": with_modifier, "without": without,
                              "version": bpy.app.version_string}))
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench-deform", required=True, help="the build's tests/bench/bench_deform")
    ap.add_argument("--blender", default="blender")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    out = subprocess.run([args.bench_deform, "--benchmark_filter=BM_VertexDeformMillion/", "--benchmark_format=json"],
                         capture_output=True, text=True, check=True)
    ours = json.loads(out.stdout)["benchmarks"][0]["vertices_per_s"]
    print("serpentine deform_vertices     %6.2f M vertices/s" % (ours / 1e6))
    if not shutil.which(args.blender):
        print("blender: not installed; the Curve modifier left out", file=sys.stderr)
        return 0
    with tempfile.TemporaryDirectory() as scratch:
        script = os.path.join(scratch, "curve.py")
        with open(script, "w") as f:
            f.write(BLENDER)
        run = subprocess.run([args.blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python", script,
                              "--", str(args.repeat)], capture_output=True, text=True)
    lines = [l for l in run.stdout.splitlines() if l.startswith("RESULT ")]
    if run.returncode != 0 or not lines:
        print("blender failed: %s" % (run.stderr.strip().splitlines()[-1:] or run.stdout.strip().splitlines()[-1:]),
              file=sys.stderr)
        return 0
    r = json.loads(lines[0][len("RESULT "):])
    modifier_s = max(r["with"] - r["without"], 1e-9)
    theirs = r["vertices"] / modifier_s
    print("blender %-8s curve modifier %6.2f M vertices/s (evaluation %.3f s, %.3f s without the modifier)"
          % (r["version"], theirs / 1e6, r["with"], r["without"]))
    print("  ratio serpentine / blender: %.2fx the speed (target 5x)" % (ours / theirs))
    return 0


if __name__ == "__main__":
    sys.exit(main())

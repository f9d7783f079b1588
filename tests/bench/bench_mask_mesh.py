#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Mask -> surface mesh against the peers a user would reach for, in one run (issue 20; the
figures are in docs/volumes.md, "Measured").

The masks are helix tubes (three turns, the tube's radius a twentieth of the side) at 256^3 and
512^3, made with scipy's exact distance transform. Each tool runs in its own process on the same
.npy file, so its peak memory is its own. Two figures: the process's peak (VmHWM: the interpreter,
the tool's libraries and the mask's own bytes included; serpentine's module alone is 50 MiB of
libraries) and that peak less the process's size before the first call, the memory the meshing
itself took. Each call's results are dropped before the next call, for every tool:

  serpentine   serpentine.mesh_array on the uint8 mask: meshed straight from the voxels
               (docs/volumes.md, "Meshing a mask"), smoothing 1, and raw (smoothing 0)
  skimage      skimage.measure.marching_cubes(mask, 0.5)
  vtk          vtkFlyingEdges3D at 0.5 (python3-vtk9), when installed

and, when libcgal-demo's data is installed, CGAL's liver CT (label 255) end to end, file to OBJ:
`serpentine volume mesh` against VTK's MetaImage reader, vtkDiscreteFlyingEdges3D and OBJ writer
(both read the same .mha).

Usage: bench_mask_mesh.py --python-path BUILD/python [--exe BUILD/src/cli/serpentine]
                          [--sizes 256 512] [--tree 1024] [--repeat 3]
Prints one table row per tool and size (median seconds of the calls after the first, the first
call's, triangles, the two peaks) and the ratios
serpentine / peer; exits 0 (a benchmark, not a test).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

RUN = r"""
import json, sys, time
import numpy as np
tool, path, repeat = sys.argv[1], sys.argv[2], int(sys.argv[3])
if tool.startswith("serpentine"):
    import serpentine
elif tool == "skimage":
    from skimage import measure
elif tool == "vtk":
    import vtk
    from vtk.util import numpy_support
mask = np.load(path)


def status(key):
    return int([l for l in open("/proc/self/status") if l.startswith(key)][0].split()[1]) / 1024


# The process before the first call: the interpreter, the tool's libraries and the mask.
base = status("VmRSS:")
times, triangles = [], 0
v = f = fe = image = None
for _ in range(repeat):
    v = f = fe = image = None  # the previous call's results go before the next call, for every tool
    if tool.startswith("serpentine"):
        t = time.perf_counter()
        v, f = serpentine.mesh_array(mask, 0.5, smoothing=0 if tool.endswith("raw") else 1)
        times.append(time.perf_counter() - t)
        triangles = len(f)
    elif tool == "skimage":
        t = time.perf_counter()
        v, f, _, _ = measure.marching_cubes(mask, 0.5)
        times.append(time.perf_counter() - t)
        triangles = len(f)
    elif tool == "vtk":
        t = time.perf_counter()
        image = vtk.vtkImageData()
        image.SetDimensions(mask.shape[2], mask.shape[1], mask.shape[0])
        image.GetPointData().SetScalars(numpy_support.numpy_to_vtk(mask.ravel(), deep=False))
        fe = vtk.vtkFlyingEdges3D()
        fe.SetInputData(image)
        fe.SetValue(0, 0.5)
        fe.ComputeNormalsOff()
        fe.Update()
        times.append(time.perf_counter() - t)
        triangles = fe.GetOutput().GetNumberOfCells()
# VmHWM, not ru_maxrss: the latter keeps the parent's peak across fork and exec.
print(json.dumps({"times": times, "triangles": triangles, "peak_mib": status("VmHWM:"), "base_mib": base}))
"""


VTK_LIVER = r"""
import sys, vtk
reader = vtk.vtkMetaImageReader()
reader.SetFileName(sys.argv[1])
fe = vtk.vtkDiscreteFlyingEdges3D()
fe.SetInputConnection(reader.GetOutputPort())
fe.SetValue(0, 255)
fe.ComputeNormalsOn()
writer = vtk.vtkOBJWriter()
writer.SetInputConnection(fe.GetOutputPort())
writer.SetFileName(sys.argv[2])
writer.Write()
"""


TO_MHA = r"""
import sys
import numpy as np
import serpentine
v = serpentine.read_volume(sys.argv[1])
k, j, i = v["voxels"].shape
with open(sys.argv[2], "wb") as f:
    f.write(("ObjectType = Image\nNDims = 3\nDimSize = %d %d %d\nElementSpacing = %r %r %r\n"
             "Offset = %r %r %r\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n"
             % ((i, j, k) + tuple(v["spacing"]) + tuple(v["origin"]))).encode())
    f.write(v["voxels"].astype(np.uint8).tobytes())
"""


def timed(argv, env=None):
    """Wall seconds and peak resident MiB of one child process."""
    import time
    t = time.perf_counter()
    p = subprocess.Popen(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t
    p.returncode = os.waitstatus_to_exitcode(status)
    err = p.stderr.read().decode(errors="replace")
    if p.returncode != 0:
        raise RuntimeError("%s failed: %s" % (argv[0], err.strip().splitlines()[-1:]))
    return wall, usage.ru_maxrss / 1024


def liver(args, env, scratch):
    """CGAL's liver, label 255, file to OBJ: serpentine's command against VTK's pipeline."""
    tar = "/usr/share/doc/libcgal-dev/data.tar.gz"
    if not os.path.exists(tar) or not args.exe:
        print("liver: libcgal-demo's data or --exe missing; left out", file=sys.stderr)
        return
    inr = os.path.join(scratch, "liver.inr.gz")
    with open(inr, "wb") as f:
        subprocess.run(["tar", "-xzf", tar, "-O", "data/images/liver.inr.gz"], stdout=f, check=True)
    mha = os.path.join(scratch, "liver.mha")
    # In a child of its own: this process stays small, and a child's peak memory counts the
    # parent's at fork.
    subprocess.run([sys.executable, "-c", TO_MHA, inr, mha], env=env, check=True)
    rows = {}
    for name, argv in (("serpentine", [os.path.abspath(args.exe), "volume", "mesh", mha, "--labels", "255",
                                        "-o", os.path.join(scratch, "liver_s.obj")]),
                       ("vtk", [sys.executable, "-c", VTK_LIVER, mha, os.path.join(scratch, "liver_v.obj")])):
        if name == "vtk" and not have("vtk"):
            continue
        runs = [timed(argv, env) for _ in range(args.repeat)]
        rows[name] = (statistics.median(r[0] for r in runs), max(r[1] for r in runs))
        print("%-15s liver  %8.3f s  end to end, peak %6.0f MiB" % ((name,) + rows[name]), flush=True)
    if len(rows) == 2:
        print("  ratio serpentine / vtk on the liver: %.2fx the time, %.2fx the memory" %
              (rows["serpentine"][0] / rows["vtk"][0], rows["serpentine"][1] / rows["vtk"][1]))


def helix_mask(n):
    import numpy as np
    from scipy import ndimage
    line = np.ones((n, n, n), dtype=bool)
    t = np.linspace(0, 6 * np.pi, 40 * n)
    r, z0, z1 = 0.3 * n, 0.1 * n, 0.9 * n
    x = n / 2 + r * np.cos(t)
    y = n / 2 + r * np.sin(t)
    z = z0 + (z1 - z0) * t / t[-1]
    line[np.rint(z).astype(int), np.rint(y).astype(int), np.rint(x).astype(int)] = False
    return (ndimage.distance_transform_edt(line) <= n / 20).astype(np.uint8)


def vessel_tree(n, depth=8, seed=1):
    """A sparse mask: a branching tube tree in an n^3 box (uint8), the root n/64 voxels in radius at
    the bottom, each branch 0.8 as long and 0.75 as thick as its parent, 2^depth - 1 branches. Each
    branch fills only its own bounding box."""
    import numpy as np
    rng = np.random.default_rng(seed)
    mask = np.zeros((n, n, n), dtype=np.uint8)

    def segment(a, b, r):
        lo = np.maximum(np.floor(np.minimum(a, b) - r - 1).astype(int), 0)
        hi = np.minimum(np.ceil(np.maximum(a, b) + r + 1).astype(int), n - 1)
        if (hi < lo).any():
            return
        z, y, x = np.ogrid[lo[2]:hi[2] + 1, lo[1]:hi[1] + 1, lo[0]:hi[0] + 1]
        d = b - a
        t = np.clip(((x - a[0]) * d[0] + (y - a[1]) * d[1] + (z - a[2]) * d[2]) / d.dot(d), 0, 1)
        dist2 = (x - a[0] - t * d[0]) ** 2 + (y - a[1] - t * d[1]) ** 2 + (z - a[2] - t * d[2]) ** 2
        mask[lo[2]:hi[2] + 1, lo[1]:hi[1] + 1, lo[0]:hi[0] + 1] |= (dist2 <= r * r).astype(np.uint8)

    def branch(a, direction, length, r, level):
        b = a + direction * length
        segment(a, b, r)
        if level + 1 >= depth:
            return
        for side in (-1, 1):
            axis = rng.normal(size=3)
            axis -= axis.dot(direction) * direction
            axis /= np.linalg.norm(axis)
            angle = side * rng.uniform(0.35, 0.6)
            child = np.cos(angle) * direction + np.sin(angle) * axis
            branch(b, child / np.linalg.norm(child), 0.8 * length, 0.75 * r, level + 1)

    branch(np.array([n / 2, n / 2, 0.04 * n]), np.array([0.0, 0.0, 1.0]), 0.28 * n, n / 64, 0)
    return mask


def have(module):
    return subprocess.run([sys.executable, "-c", "import " + module], capture_output=True).returncode == 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--python-path", required=True, help="the build's python/ directory (the serpentine package)")
    ap.add_argument("--exe", help="the serpentine program, for the liver end to end")
    ap.add_argument("--sizes", type=int, nargs="*", default=[256, 512])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--tree", type=int, nargs="*", default=[],
                    help="also mesh a sparse vessel tree at these sizes (1024: a 1 GiB mask; serpentine and VTK)")
    ap.add_argument("--json", help="write the results to this file")
    args = ap.parse_args()
    env = dict(os.environ, PYTHONPATH=os.path.abspath(args.python_path))
    tools = ["serpentine", "serpentine-raw", "skimage"] + (["vtk"] if have("vtk") else [])
    if "vtk" not in tools:
        print("vtk: python3-vtk9 is not installed; VTK's flying edges left out", file=sys.stderr)
    results = []
    with tempfile.TemporaryDirectory() as scratch:
        liver(args, env, scratch)  # first, while this process is small
        for n, shape in [(n, "helix") for n in args.sizes] + [(n, "tree") for n in args.tree]:
            path = os.path.join(scratch, "%s%d.npy" % (shape, n))
            maker = "helix_mask" if shape == "helix" else "vessel_tree"
            subprocess.run([sys.executable, "-c", "import sys, bench_mask_mesh as b, numpy as np; "
                            "np.save(sys.argv[1], b.%s(int(sys.argv[2])))" % maker, path, str(n)],
                           env=dict(env, PYTHONPATH=os.path.dirname(os.path.abspath(__file__))), check=True)
            mask_mib = n ** 3 / 2 ** 20
            rows = {}
            # scikit-image's marching cubes works on a float copy (4 GiB at 1024^3): left out there.
            for tool in tools if shape == "helix" else [t for t in tools if t != "skimage"]:
                out = subprocess.run([sys.executable, "-c", RUN, tool, path, str(args.repeat)], env=env,
                                     capture_output=True, text=True)
                if out.returncode != 0:
                    print("%s at %d^3 failed: %s" % (tool, n, out.stderr.strip().splitlines()[-1:]), file=sys.stderr)
                    continue
                r = json.loads(out.stdout.strip().splitlines()[-1])
                # The first call in a fresh process apart from the rest: it also pays for loading the
                # library's code, starting threads and touching new memory, which cost 2-3x the warm
                # call on some hosts (a virtual machine's page faults).
                times = r["times"]
                r.update(tool=tool, shape=shape, size=n, first=times[0],
                         median=statistics.median(times[1:] if len(times) > 1 else times), mask_mib=mask_mib)
                rows[tool] = r
                results.append(r)
                work = r["peak_mib"] - r["base_mib"]
                print("%-15s %-5s %4d^3  %8.3f s (first call %.3f s)  %8d triangles  peak %5.0f MiB (%.1fx the "
                      "mask), %5.0f MiB above the loaded mask and libraries (%.2fx)" %
                      (tool, shape, n, r["median"], r["first"], r["triangles"], r["peak_mib"],
                       r["peak_mib"] / mask_mib, work, work / mask_mib), flush=True)
            if "serpentine" in rows:
                for peer in ("skimage", "vtk"):
                    if peer in rows:
                        print("  ratio serpentine / %s, %s at %d^3: %.2fx the time, %.2fx on the first call "
                              "(>1: serpentine slower)" % (peer, shape, n, rows["serpentine"]["median"] /
                                                           rows[peer]["median"], rows["serpentine"]["first"] /
                                                           rows[peer]["first"]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())

#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The same inputs, the same bytes, on any number of threads (docs/architecture.md, "Determinism").

Each job runs twice: on one core (taskset -c 0; oneTBB sizes its pool by the process's affinity)
and on every core. Every file of the two output directories must be equal byte for byte, except
report.json, whose timings ("seconds" and the keys ending in "_s", "_seconds" and "_per_second")
are dropped before the two are compared. Exits 1 naming each file that differs.

usage: determinism.py SERPENTINE_EXE SAMPLES_DIR SCRATCH_DIR
"""
import json
import os
import shutil
import subprocess
import sys

JOBS = [
    ("demo", ["demo"]),
    ("bent_vessel", ["run", "bent_vessel_sections.json"]),  # a volume, both skeletons, the grid deformation
    ("sculpt", ["run", "layered_cube_sculpt.json"]),  # the sculpting grid, a .vdb
    ("elephant", ["run", "mesh_elephant.json"]),  # CGAL's flow, the vertex deformation
    # A mask meshed straight from its voxels (parallel slices and layers), to a file in the directory.
    ("vessel_mesh", ["volume", "mesh", "volumes/vessel_labels.nrrd", "--labels", "2", "-o", "vessel.glb"]),
]


def without_timings(value):
    if isinstance(value, dict):
        return {k: without_timings(v) for k, v in value.items()
                if not (k == "seconds" or k.endswith(("_s", "_seconds", "_per_second")))}
    if isinstance(value, list):
        return [without_timings(v) for v in value]
    return value


def files(root):
    out = []
    for d, _, names in os.walk(root):
        out += [os.path.relpath(os.path.join(d, n), root) for n in names]
    return sorted(out)


def main():
    exe, samples, scratch = sys.argv[1:4]
    one_core = ["taskset", "-c", "0"] if shutil.which("taskset") and (os.cpu_count() or 1) > 1 else []
    if not one_core:
        print("determinism: taskset or a second core missing; comparing two runs on the same cores")
    failures = []
    for name, args in JOBS:
        outs = []
        for run, prefix in (("one", one_core), ("all", [])):
            out = os.path.join(scratch, name + "_" + run)
            shutil.rmtree(out, ignore_errors=True)
            if "-o" in args:  # a command writing one file: into the run's directory
                os.makedirs(out)
                n = args.index("-o")
                argv = [exe] + args[:2] + [os.path.join(samples, args[2])] + args[3:n + 1] + [
                    os.path.join(out, args[n + 1])]
            else:
                argv = [exe] + args[:1] + [os.path.join(samples, a) for a in args[1:]] + ["-o", out]
            r = subprocess.run(prefix + argv, capture_output=True, text=True, cwd=scratch)
            if r.returncode != 0:
                failures.append("%s (%s cores): exit %d: %s" % (name, run, r.returncode, r.stderr.strip()[-300:]))
                break
            outs.append(out)
        if len(outs) != 2:
            continue
        a, b = files(outs[0]), files(outs[1])
        if a != b:
            failures.append("%s: different files: %s" % (name, sorted(set(a) ^ set(b))))
            continue
        differ = []
        for f in a:
            pa, pb = os.path.join(outs[0], f), os.path.join(outs[1], f)
            if os.path.basename(f) == "report.json":
                same = without_timings(json.load(open(pa))) == without_timings(json.load(open(pb)))
            else:
                same = open(pa, "rb").read() == open(pb, "rb").read()
            if not same:
                differ.append(f)
        failures += ["%s: %s differs between one core and all" % (name, f) for f in differ]
        print("determinism: %s, %d of %d files the same on one core and on %d"
              % (name, len(a) - len(differ), len(a), os.cpu_count() or 1))
    for f in failures:
        print("FAIL " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

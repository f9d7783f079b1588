#!/usr/bin/env python3
"""Compares the report.json files of two runs of every sample (a directory per sample under each
root): part names, triangle counts and every figure but the timings must be the same. Used to show
that a refactoring keeps what `run` writes (docs/architecture.md).

usage: compare_reports.py BEFORE_DIR AFTER_DIR
"""
import json
import math
import pathlib
import sys

TIMING = ("seconds", "per_second", "timings", "rays")


def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if not any(t in k for t in TIMING)}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v


def diff(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'after' if k not in a else 'before'}")
            else:
                diff(a[k], b[k], f"{path}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} items before, {len(b)} after")
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]", out)
    elif isinstance(a, float) or isinstance(b, float):
        if not (isinstance(a, (int, float)) and isinstance(b, (int, float))) or not math.isclose(
                a, b, rel_tol=1e-9, abs_tol=1e-12):
            out.append(f"{path}: {a} before, {b} after")
    elif a != b:
        out.append(f"{path}: {a!r} before, {b!r} after")


def main():
    before, after = map(pathlib.Path, sys.argv[1:3])
    failed = 0
    compared = 0
    for rb in sorted(before.glob("*/report.json")):
        ra = after / rb.parent.name / "report.json"
        if not ra.exists():
            print(f"{rb.parent.name}: no report after")
            failed += 1
            continue
        out = []
        diff(strip(json.loads(rb.read_text())), strip(json.loads(ra.read_text())), rb.parent.name, out)
        compared += 1
        for line in out:
            print(line)
        failed += bool(out)
    print(f"{compared} reports compared, {failed} differ")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

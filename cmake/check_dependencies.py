#!/usr/bin/env python3
"""The dependency arrows between Serpentine's stages (docs/architecture.md), checked on every
#include: a stage's sources and public headers may include headers of the stages it may depend on
and of no other. Run by CI; exits 1 naming each include that breaks an arrow.

usage: check_dependencies.py [ROOT]
"""
import pathlib
import re
import sys

# stage -> the stages it may include (besides itself). The order of docs/architecture.md.
ALLOWED = {
    "core": set(),
    "curve": {"core"},
    "model": {"core", "curve"},
    "volume": {"core"},
    "sculpt": {"core", "volume"},
    "skeleton": {"core", "curve", "volume"},
    "deform": {"core", "curve", "volume"},
    "render": {"core"},
    "exporters": {"core", "curve", "volume"},  # the io target: readers and writers of files
    "pipeline": {"core", "curve", "model", "volume", "sculpt", "skeleton", "deform", "render", "exporters"},
    "cli": {"core", "curve", "model", "volume", "sculpt", "skeleton", "deform", "render", "exporters", "pipeline"},
}
# Headers private to one stage and the stages that link it explicitly (CMake: serpentine_volume_openvdb).
PRIVATE = {"serpentine/volume/openvdb_support.h": {"volume", "sculpt", "deform"}}

INCLUDE = re.compile(r'^\s*#\s*include\s*"(serpentine/([a-z_]+)/[^"]+)"')


def stage_of(path: pathlib.Path, root: pathlib.Path) -> str | None:
    parts = path.relative_to(root).parts
    if parts[0] == "exporters":
        return "exporters"
    if parts[0] == "src" and len(parts) > 2:
        return parts[1]
    if parts[0] == "include" and len(parts) > 3:
        return parts[2]
    return None


def main() -> int:
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    bad = []
    files = 0
    for path in sorted(root.glob("src/**/*")) + sorted(root.glob("include/**/*")) + sorted(root.glob("exporters/**/*")):
        if path.suffix not in (".h", ".cpp", ".in") or not path.is_file():
            continue
        stage = stage_of(path, root)
        if stage is None:
            continue
        if stage not in ALLOWED:
            bad.append(f"{path.relative_to(root)}: stage '{stage}' is not in the table of check_dependencies.py")
            continue
        files += 1
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            header, other = m.group(1), m.group(2)
            if header in PRIVATE and stage not in PRIVATE[header]:
                bad.append(f"{path.relative_to(root)}:{n}: {stage} includes {header}, private to {sorted(PRIVATE[header])}")
            elif other != stage and other not in ALLOWED[stage]:
                bad.append(f"{path.relative_to(root)}:{n}: {stage} may not include {header} ({stage} may depend on: "
                           f"{', '.join(sorted(ALLOWED[stage])) or 'nothing'})")
    for b in bad:
        print(b, file=sys.stderr)
    print(f"dependencies: {files} files, {len(bad)} includes against the arrows")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())

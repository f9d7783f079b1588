#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Writes the hostile-input corpus: files that look valid and are wrong in one field each.

    make_corpus.py OUTDIR

Python 3 standard library only, deterministic (the same bytes on every run; the FIFO and the
symbolic links are made afresh). The cases that run these files are in cases.py; run_hostile.py
runs them. The layout of OUTDIR:

    special/   FIFOs, links to /dev/zero and /dev/urandom, directories, symlink loops and missing
               names, each with the extension of every role (scene .json, mesh .obj/.ply/.glb,
               volume .nrrd/.nii, label table .txt, glTF buffer .bin, raw data .raw, image .png),
               and the headers that point at them (a .gltf whose buffer is the FIFO, ...)
    meshes/    OBJ, OFF, PLY (ASCII and binary), STL (ASCII and binary): a valid box and variants
    gltf/      a valid box with a camera (.gltf + .glb) and variants
    volumes/   NRRD, NIfTI, MetaImage, raw + sidecar, INRIMAGE, VDB, DICOM: valid and variants
    labels/    label tables
    images/    PNG cross-section images
    scenes/    scene files: the valid bases and one wrong field each
    outside.raw, outside.mhd ...  files a header must not reach (they lie outside volumes/)

The variant tables (MESHES, GLTFS, VOLUMES, ...) are imported by cases.py, so a file written here
and the case that runs it cannot drift apart.
"""
import base64
import copy
import gzip
import json
import math
import os
import shutil
import struct
import sys
import zlib

# ---------------------------------------------------------------------------------------------
# helpers


def write(root, rel, data):
    path = os.path.join(root, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    if isinstance(data, str):
        data = data.encode("utf-8", "surrogatepass")
    with open(path, "wb") as f:
        f.write(data)
    return path


def write_json(root, rel, obj, **kw):
    return write(root, rel, json.dumps(obj, indent=1, allow_nan=True, **kw) + "\n")


def gzip_bytes(data):
    # mtime=0 keeps the bytes deterministic.
    return gzip.compress(data, compresslevel=6, mtime=0)


# ---------------------------------------------------------------------------------------------
# special files: FIFO, devices, directory, symlink loop, missing

SPECIAL_KINDS = ["fifo", "zero", "urandom", "dir", "loop", "missing"]
# The extensions a special file takes, one per role it plays.
SPECIAL_EXTS = [".json", ".obj", ".ply", ".stl", ".glb", ".gltf", ".nrrd", ".nii", ".nii.gz", ".mha",
                ".txt", ".bin", ".raw", ".png", ".vdb"]


def make_special(root):
    d = os.path.join(root, "special")
    os.makedirs(d, exist_ok=True)
    for kind in SPECIAL_KINDS:
        for ext in SPECIAL_EXTS:
            name = os.path.join(d, kind + ext)
            if os.path.lexists(name):
                if os.path.isdir(name) and not os.path.islink(name):
                    shutil.rmtree(name)
                else:
                    os.remove(name)
            if kind == "fifo":
                os.mkfifo(name)
            elif kind == "zero":
                os.symlink("/dev/zero", name)
            elif kind == "urandom":
                os.symlink("/dev/urandom", name)
            elif kind == "dir":
                os.makedirs(name)
            elif kind == "loop":
                # loop.EXT -> loop.EXT.b -> loop.EXT
                other = name + ".b"
                if os.path.lexists(other):
                    os.remove(other)
                os.symlink(os.path.basename(other), name)
                os.symlink(os.path.basename(name), other)
            elif kind == "missing":
                pass  # never created


# ---------------------------------------------------------------------------------------------
# meshes: a 1 x 1 x 10 box (a bar, so its skeleton is a line), and one wrong thing each

BOX_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 10), (1, 0, 10), (1, 1, 10), (0, 1, 10)]
BOX_F = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4),
         (3, 7, 6), (3, 6, 2), (0, 4, 7), (0, 7, 3), (1, 2, 6), (1, 6, 5)]


def bar_mesh(n=20):
    """A finer bar (1 x 1 x 10, n rings) so that deformation and skeletons have something to bend."""
    verts, faces = [], []
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    for i in range(n + 1):
        z = 10.0 * i / n
        for x, y in square:
            verts.append((float(x), float(y), z))
    for i in range(n):
        for k in range(4):
            a, b = 4 * i + k, 4 * i + (k + 1) % 4
            c, d = a + 4, b + 4
            faces.append((a, b, d))
            faces.append((a, d, c))
    top = 4 * n
    faces += [(0, 2, 1), (0, 3, 2), (top, top + 1, top + 2), (top, top + 2, top + 3)]
    return verts, faces


def fmt_num(x):
    if isinstance(x, str):
        return x
    return repr(float(x))


def obj_text(verts, faces, one_based=True):
    lines = ["# hostile corpus: box"]
    lines += ["v %s %s %s" % tuple(fmt_num(c) for c in v) for v in verts]
    lines += ["f " + " ".join(str(i + 1 if one_based else i) if isinstance(i, int) else i for i in f)
              for f in faces]
    return "\n".join(lines) + "\n"


def off_text(verts, faces, counts=None):
    nv, nf = counts if counts else (len(verts), len(faces))
    lines = ["OFF", "%s %s 0" % (nv, nf)]
    lines += ["%s %s %s" % tuple(fmt_num(c) for c in v) for v in verts]
    lines += ["%d %s" % (len(f), " ".join(str(i) for i in f)) for f in faces]
    return "\n".join(lines) + "\n"


def ply_ascii(verts, faces, end_header=True, counts=None):
    nv, nf = counts if counts else (len(verts), len(faces))
    h = ["ply", "format ascii 1.0", "element vertex %s" % nv, "property float x", "property float y",
         "property float z", "element face %s" % nf, "property list uchar int vertex_indices"]
    if end_header:
        h.append("end_header")
    body = ["%s %s %s" % tuple(fmt_num(c) for c in v) for v in verts]
    body += ["%d %s" % (len(f), " ".join(str(i) for i in f)) for f in faces]
    return "\n".join(h + body) + "\n"


def ply_binary_header(nv, nf, count_type="uchar", end_header=True):
    h = ["ply", "format binary_little_endian 1.0", "element vertex %d" % nv, "property float x",
         "property float y", "property float z", "element face %d" % nf,
         "property list %s int vertex_indices" % count_type]
    if end_header:
        h.append("end_header")
    return ("\n".join(h) + "\n").encode()


def ply_binary(verts, faces, count_type="uchar"):
    out = bytearray(ply_binary_header(len(verts), len(faces), count_type))
    for v in verts:
        out += struct.pack("<3f", *[float(c) for c in v])
    cfmt = {"uchar": "<B", "uint": "<I", "int": "<i"}[count_type]
    for f in faces:
        out += struct.pack(cfmt, len(f))
        out += struct.pack("<%di" % len(f), *f)
    return bytes(out)


def stl_ascii(verts, faces):
    lines = ["solid box"]
    for f in faces:
        lines.append(" facet normal 0 0 0")
        lines.append("  outer loop")
        for i in f:
            lines.append("   vertex %s %s %s" % tuple(fmt_num(c) for c in verts[i]))
        lines.append("  endloop")
        lines.append(" endfacet")
    lines.append("endsolid box")
    return "\n".join(lines) + "\n"


def stl_binary(verts, faces, count=None, keep=None):
    head = b"hostile corpus binary STL".ljust(80, b" ")
    n = len(faces) if count is None else count
    out = bytearray(head + struct.pack("<I", n))
    for f in faces[: keep if keep is not None else len(faces)]:
        out += struct.pack("<3f", 0, 0, 0)
        for i in f:
            out += struct.pack("<3f", *[float(c) for c in verts[i]])
        out += struct.pack("<H", 0)
    return bytes(out)


def with_vertex(verts, index, value):
    v = [list(p) for p in verts]
    v[index][0] = value
    return [tuple(p) for p in v]


def with_face(faces, index, face):
    f = list(faces)
    f[index] = face
    return f


NAN_TEXT = {"nan": "nan", "inf": "inf", "1e400": "1e400"}
NAN_BIN = {"nan": float("nan"), "inf": float("inf")}

# name -> (bytes or str). Every name's extension picks the reader.
MESHES = {}


def build_meshes():
    V, F = BOX_V, BOX_F
    m = {}
    m["ok.obj"] = obj_text(*bar_mesh())
    m["ok_box.off"] = off_text(V, F)
    m["ok_box.ply"] = ply_ascii(V, F)
    m["ok_box_bin.ply"] = ply_binary(V, F)
    m["ok_box.stl"] = stl_ascii(V, F)
    m["ok_box_bin.stl"] = stl_binary(V, F)
    for tag, text in NAN_TEXT.items():
        m["coord_%s.obj" % tag] = obj_text(with_vertex(V, 3, text), F)
        m["coord_%s.off" % tag] = off_text(with_vertex(V, 3, text), F)
        m["coord_%s_ascii.ply" % tag] = ply_ascii(with_vertex(V, 3, text), F)
        m["coord_%s_ascii.stl" % tag] = stl_ascii(with_vertex(V, 3, text), F)
    for tag, x in NAN_BIN.items():
        m["coord_%s_bin.ply" % tag] = ply_binary(with_vertex(V, 3, x), F)
        m["coord_%s_bin.stl" % tag] = stl_binary(with_vertex(V, 3, x), F)
    # face indices: OBJ is 1-based, negative ones count back from the end (-100 reaches nowhere)
    m["face_zero.obj"] = obj_text(V, with_face(F, 5, ("0", "1", "2")), one_based=True)
    m["face_negative.obj"] = obj_text(V, with_face(F, 5, ("-100", "1", "2")))
    m["face_out_of_range.obj"] = obj_text(V, with_face(F, 5, ("1", "2", "9")))
    m["face_int_overflow.obj"] = obj_text(V, with_face(F, 5, ("1", "2", "4294967298")))
    m["face_two_vertices.obj"] = obj_text(V, with_face(F, 5, ("1", "2")))
    m["face_negative.off"] = off_text(V, with_face(F, 5, (-1, 1, 2)))
    m["face_out_of_range.off"] = off_text(V, with_face(F, 5, (0, 1, 8)))
    m["face_huge_index.off"] = off_text(V, with_face(F, 5, (0, 1, 4294967295)))
    m["face_two_vertices.off"] = off_text(V, with_face(F, 5, (0, 1)))
    m["face_negative_ascii.ply"] = ply_ascii(V, with_face(F, 5, (-1, 1, 2)))
    m["face_out_of_range_ascii.ply"] = ply_ascii(V, with_face(F, 5, (0, 1, 8)))
    m["face_two_vertices_ascii.ply"] = ply_ascii(V, with_face(F, 5, (0, 1)))
    m["face_negative_bin.ply"] = ply_binary(V, with_face(F, 5, (-1, 1, 2)))
    m["face_out_of_range_bin.ply"] = ply_binary(V, with_face(F, 5, (0, 1, 2147483647)))
    m["face_two_vertices_bin.ply"] = ply_binary(V, with_face(F, 5, (0, 1)))
    # a binary PLY whose one face claims 4e9 indices, in a 220-byte file
    huge = bytearray(ply_binary_header(3, 1, "uint"))
    for v in [(0, 0, 0), (1, 0, 0), (0, 1, 0)]:
        huge += struct.pack("<3f", *v)
    huge += struct.pack("<I", 4000000000)
    huge += struct.pack("<3i", 0, 1, 2)
    assert len(huge) <= 220, len(huge)
    m["list_count_4e9.ply"] = bytes(huge.ljust(220, b"\0"))
    # element counts far past the file
    m["vertex_count_4e9_bin.ply"] = bytes(ply_binary_header(4000000000, 1)) + b"\0" * 64
    m["vertex_count_4e9_ascii.ply"] = ply_ascii(V, F, counts=(4000000000, 12))
    m["vertex_count_4e9.off"] = off_text(V, F, counts=(4000000000, 12))
    m["face_count_4e9.off"] = off_text(V, F, counts=(8, 4000000000))
    m["negative_count.off"] = off_text(V, F, counts=(-8, 12))
    # the counts beside the keyword: OpenMesh read them from the next line (every triangle dropped;
    # libFuzzer's file below made it loop on faces it never had, 2 GB of error messages); OFF is
    # read by our own reader now, which takes them as Geomview and CGAL do
    m["ok_counts_on_keyword_line.off"] = off_text(V, F).replace("OFF\n", "OFF ", 1)
    # a face colour in a plain OFF: OpenMesh read it as the next face's corner count (1 of 12
    # triangles kept; a colour of 4444444444444444446 made it push 4e9 corners)
    m["ok_face_colours.off"] = "\n".join(line + " .7 0 0" if line.startswith("3 ") else line
                                          for line in off_text(V, F).split("\n"))
    m["fuzz_face_loop.off"] = bytes.fromhex(
        "4f4646203120300a3031322020363737373737373737373737373737373737373737373737373737"
        "373737373737373737370a332031203035360a332032203380ffffff203220360a33203320302034"
        "34200a3820312020300a3020350a334f4646203120300a3031322020360a332031203035360a3320"
        "32202030203520338034")
    m["no_end_header.ply"] = ply_ascii(V, F, end_header=False)
    m["no_end_header_bin.ply"] = ply_binary_header(8, 12, end_header=False) + b"\0" * 200
    for ext in ["obj", "off", "ply", "stl"]:
        m["empty.%s" % ext] = b""
    m["garbage.ply"] = bytes((i * 131 + 7) % 256 for i in range(4096))
    m["garbage.off"] = bytes((i * 131 + 7) % 256 for i in range(4096))
    m["garbage.obj"] = bytes((i * 131 + 7) % 256 for i in range(4096))
    # binary STL: 1000 triangles claimed, 2 present; the count 0xffffffff; 50 bytes of a triangle
    m["truncated_bin.stl"] = stl_binary(V, F, count=1000, keep=2)
    m["count_4e9_bin.stl"] = stl_binary(V, F, count=0xFFFFFFFF, keep=2)
    m["header_only_bin.stl"] = stl_binary(V, F, count=12, keep=0)
    m["half_triangle_bin.stl"] = stl_binary(V, F, count=1, keep=1)[:84 + 25]
    m["truncated_ascii.stl"] = stl_ascii(V, F)[:300]
    m["only_lines.obj"] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n"
    m["only_vertices.obj"] = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
    m["degenerate.obj"] = "v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n"
    m["mtllib_fifo.obj"] = "mtllib ../special/fifo.txt\n" + obj_text(V, F)
    m["mtllib_passwd.obj"] = "mtllib /etc/passwd\nusemtl root\n" + obj_text(V, F)
    m["map_kd_fifo.obj"] = "mtllib map_kd_fifo.mtl\nusemtl m\n" + obj_text(V, F)
    m["map_kd_fifo.mtl"] = "newmtl m\nKd 1 0 0\nmap_Kd ../special/fifo.png\n"
    m["map_kd_zero.obj"] = "mtllib map_kd_zero.mtl\nusemtl m\n" + obj_text(V, F)
    m["map_kd_zero.mtl"] = "newmtl m\nKd 1 0 0\nmap_Kd ../special/zero.png\n"
    m["vt_nan.obj"] = obj_text(V, F).replace("f ", "vt nan 0\nf ", 1)
    return m


# ---------------------------------------------------------------------------------------------
# glTF: a 1 x 1 x 10 m box with normals, UVs, indices and a camera


def box_buffers():
    V, F = BOX_V, BOX_F
    pos = b"".join(struct.pack("<3f", *v) for v in V)
    nrm = b"".join(struct.pack("<3f", 0, 0, 1) for _ in V)
    uv = b"".join(struct.pack("<2f", v[0], v[1]) for v in V)
    idx = b"".join(struct.pack("<3H", *f) for f in F)
    return pos, nrm, uv, idx


def gltf_base(uri=None):
    pos, nrm, uv, idx = box_buffers()
    blob = pos + nrm + uv + idx
    g = {
        "asset": {"version": "2.0", "generator": "serpentine hostile corpus"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [
            {"name": "box", "mesh": 0},
            {"name": "camera", "camera": 0, "translation": [0.5, 0.5, 40.0]},
        ],
        "cameras": [{"type": "perspective",
                     "perspective": {"yfov": 0.6, "aspectRatio": 1.3333, "znear": 0.01, "zfar": 1000}}],
        "meshes": [{"name": "box", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                                                   "indices": 3, "mode": 4}]}],
        "buffers": [{"byteLength": len(blob),
                     "uri": uri if uri is not None else
                     "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(pos), "target": 34962},
            {"buffer": 0, "byteOffset": len(pos), "byteLength": len(nrm), "target": 34962},
            {"buffer": 0, "byteOffset": len(pos) + len(nrm), "byteLength": len(uv), "target": 34962},
            {"buffer": 0, "byteOffset": len(pos) + len(nrm) + len(uv), "byteLength": len(idx), "target": 34963},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 10]},
            {"bufferView": 1, "componentType": 5126, "count": 8, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 8, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 36, "type": "SCALAR"},
        ],
    }
    return g, blob


def glb_bytes(g, blob, json_len=None, bin_len=None, total=None, json_type=0x4E4F534A, magic=b"glTF",
              version=2, cut=None):
    gj = copy.deepcopy(g)
    for b in gj["buffers"]:
        b.pop("uri", None)
    j = json.dumps(gj, separators=(",", ":")).encode()
    j += b" " * ((4 - len(j) % 4) % 4)
    bb = blob + b"\0" * ((4 - len(blob) % 4) % 4)
    body = struct.pack("<II", len(j) if json_len is None else json_len, json_type) + j
    body += struct.pack("<II", len(bb) if bin_len is None else bin_len, 0x004E4942) + bb
    out = magic + struct.pack("<II", version, 12 + len(body) if total is None else total) + body
    return out[:cut] if cut is not None else out


def mutate(g, path, value):
    """Sets g[path...] = value, path a list of keys and indices."""
    t = g
    for k in path[:-1]:
        if isinstance(t, dict) and k not in t:
            t[k] = {}
        t = t[k]
    if value is DELETE:
        del t[path[-1]]
    else:
        t[path[-1]] = value
    return g


DELETE = object()

# name -> bytes
GLTFS = {}


def build_gltfs():
    out = {}
    g, blob = gltf_base()
    out["ok.gltf"] = json.dumps(g, indent=1)
    out["ok.glb"] = glb_bytes(g, blob)

    def variant(name, *edits, glb=False):
        h, b = gltf_base()
        for path, value in edits:
            mutate(h, path, value)
        out[name + ".gltf"] = json.dumps(h, indent=1)
        if glb:
            out[name + ".glb"] = glb_bytes(h, b)

    variant("count_huge", (["accessors", 0, "count"], 6148914691236517206), glb=True)
    variant("count_huge_indices", (["accessors", 3, "count"], 6148914691236517206))
    variant("count_u64_max", (["accessors", 0, "count"], 18446744073709551615))
    variant("count_negative", (["accessors", 0, "count"], -1))
    variant("normal_short", (["accessors", 1, "count"], 4), glb=True)
    variant("texcoord_short", (["accessors", 2, "count"], 4), glb=True)
    variant("normal_longer", (["accessors", 1, "count"], 9))
    variant("accessor_byteoffset_huge", (["accessors", 0, "byteOffset"], 18446744073709551600), glb=True)
    variant("view_byteoffset_huge", (["bufferViews", 0, "byteOffset"], 18446744073709551600), glb=True)
    variant("view_bytelength_huge", (["bufferViews", 0, "byteLength"], 18446744073709551600))
    variant("view_longer_than_buffer", (["bufferViews", 3, "byteLength"], 100000), glb=True)
    variant("buffer_bytelength_lies", (["buffers", 0, "byteLength"], 100000))
    variant("buffer_bytelength_huge", (["buffers", 0, "byteLength"], 18446744073709551615))
    variant("bytestride_huge", (["bufferViews", 0, "byteStride"], 4294967292))
    variant("bytestride_small", (["bufferViews", 0, "byteStride"], 4))
    variant("view_buffer_oob", (["bufferViews", 0, "buffer"], 7))
    variant("accessor_view_oob", (["accessors", 0, "bufferView"], 99))
    variant("position_accessor_oob", (["meshes", 0, "primitives", 0, "attributes", "POSITION"], 99))
    variant("indices_accessor_oob", (["meshes", 0, "primitives", 0, "indices"], 99))
    variant("mesh_index_oob", (["nodes", 0, "mesh"], 5), glb=True)
    variant("mesh_index_huge", (["nodes", 0, "mesh"], 2147483647))
    variant("material_oob", (["meshes", 0, "primitives", 0, "material"], 42))
    # a cycle: box -> back -> box (the helper cannot append a node)
    h, b = gltf_base()
    h["nodes"][0]["children"] = [2]
    h["nodes"].append({"name": "back", "children": [0]})
    out["node_cycle.gltf"] = json.dumps(h, indent=1)
    out["node_cycle.glb"] = glb_bytes(h, b)
    h, b = gltf_base()
    h["nodes"][0]["children"] = [0]
    out["node_self_child.gltf"] = json.dumps(h, indent=1)
    out["node_self_child.glb"] = glb_bytes(h, b)
    h, b = gltf_base()
    h["nodes"][1]["children"] = [0]  # node 0 in the scene and under node 1: two parents
    out["node_two_parents.gltf"] = json.dumps(h, indent=1)
    h, b = gltf_base()
    h["nodes"][0]["children"] = [99]
    out["node_child_oob.gltf"] = json.dumps(h, indent=1)
    h, b = gltf_base()
    h["nodes"][0]["children"] = [-1]
    out["node_child_negative.gltf"] = json.dumps(h, indent=1)
    # a chain 100000 nodes deep: the walk must not recurse on the stack
    h, b = gltf_base()
    n0 = len(h["nodes"])
    chain = 100000
    h["nodes"][1]["children"] = [n0]
    for i in range(chain):
        h["nodes"].append({"children": [n0 + i + 1]} if i + 1 < chain else {"mesh": 0})
    out["node_chain_deep.gltf"] = json.dumps(h, separators=(",", ":"))
    variant("scene_node_oob", (["scenes", 0, "nodes"], [0, 1, 99]))
    variant("scene_index_oob", (["scene"], 7))
    variant("scene_index_negative", (["scene"], -5))
    variant("camera_position_1e308", (["nodes", 1, "translation"], [0.5, 0.5, 1e308]), glb=True)
    variant("camera_position_1e308_all", (["nodes", 1, "translation"], [1e308, 1e308, 1e308]))
    variant("camera_position_1e400", (["nodes", 1, "translation"], [0.5, 0.5, 1e400]))
    variant("camera_matrix_1e308", (["nodes", 1, "translation"], DELETE),
            (["nodes", 1, "matrix"], [1e308, 0, 0, 0, 0, 1e308, 0, 0, 0, 0, 1e308, 0, 0, 0, 40, 1]))
    variant("camera_matrix_singular", (["nodes", 1, "translation"], DELETE),
            (["nodes", 1, "matrix"], [0] * 15 + [1]))
    variant("camera_scale_zero", (["nodes", 1, "scale"], [0, 0, 0]))
    variant("camera_rotation_zero", (["nodes", 1, "rotation"], [0, 0, 0, 0]))
    variant("camera_aspect_4473925", (["cameras", 0, "perspective", "aspectRatio"], 4473925), glb=True)
    variant("camera_aspect_tiny", (["cameras", 0, "perspective", "aspectRatio"], 1e-300))
    variant("camera_aspect_1e308", (["cameras", 0, "perspective", "aspectRatio"], 1e308))
    variant("camera_yfov_zero", (["cameras", 0, "perspective", "yfov"], 0))
    variant("camera_yfov_huge", (["cameras", 0, "perspective", "yfov"], 1e308))
    variant("camera_yfov_negative", (["cameras", 0, "perspective", "yfov"], -1))
    variant("camera_index_oob", (["nodes", 1, "camera"], 9))
    variant("node_translation_1e308", (["nodes", 0, "translation"], [1e308, 0, 0]))
    variant("node_scale_1e308", (["nodes", 0, "scale"], [1e308, 1e308, 1e308]))
    variant("node_scale_zero", (["nodes", 0, "scale"], [0, 0, 0]))
    variant("node_matrix_short", (["nodes", 0, "matrix"], [1, 0, 0]))
    variant("node_matrix_singular", (["nodes", 0, "matrix"], [0] * 16))
    variant("position_double", (["accessors", 0, "componentType"], 5130), glb=True)
    variant("position_bogus_type", (["accessors", 0, "componentType"], 1))
    variant("position_uint", (["accessors", 0, "componentType"], 5125))
    variant("position_scalar", (["accessors", 0, "type"], "SCALAR"))
    variant("position_mat4", (["accessors", 0, "type"], "MAT4"))
    variant("position_type_bogus", (["accessors", 0, "type"], "VEC7"))
    variant("indices_float", (["accessors", 3, "componentType"], 5126))
    variant("indices_vec3", (["accessors", 3, "type"], "VEC3"))
    variant("normal_ubyte", (["accessors", 1, "componentType"], 5121))
    variant("texcoord_double", (["accessors", 2, "componentType"], 5130))
    variant("wrong_json_type_accessors", (["accessors"], {"0": 1}))
    variant("wrong_json_type_count", (["accessors", 0, "count"], "eight"))
    variant("wrong_json_type_nodes", (["nodes"], "nodes"))
    variant("wrong_json_type_primitives", (["meshes", 0, "primitives"], {"attributes": {}}))
    variant("wrong_json_type_translation", (["nodes", 1, "translation"], "far"))
    variant("sparse_accessor", (["accessors", 0, "sparse"],
                                {"count": 1, "indices": {"bufferView": 3, "componentType": 5123},
                                 "values": {"bufferView": 0}}))
    variant("sparse_count_huge", (["accessors", 0, "sparse"],
                                  {"count": 6148914691236517206,
                                   "indices": {"bufferView": 3, "componentType": 5123},
                                   "values": {"bufferView": 0}}))
    variant("points_only", (["meshes", 0, "primitives", 0, "mode"], 0))
    variant("mode_bogus", (["meshes", 0, "primitives", 0, "mode"], 77))
    variant("no_scenes", (["scenes"], []), (["scene"], DELETE))
    variant("asset_version_1", (["asset", "version"], "1.0"))
    variant("no_asset", (["asset"], DELETE))
    variant("extension_required", (["extensionsRequired"], ["KHR_draco_mesh_compression"]),
            (["extensionsUsed"], ["KHR_draco_mesh_compression"]))
    variant("bad_base64", (["buffers", 0, "uri"], "data:application/octet-stream;base64,!!!!not base64!!!!"))
    variant("data_uri_wrong_length", (["buffers", 0, "uri"], "data:application/octet-stream;base64,AAAA"))
    variant("uri_passwd", (["buffers", 0, "uri"], "/etc/passwd"))
    variant("uri_dotdot_passwd", (["buffers", 0, "uri"], "../../../../../../../../etc/passwd"))
    variant("uri_empty", (["buffers", 0, "uri"], ""))
    variant("uri_missing_bin", (["buffers", 0, "uri"], "no_such_file.bin"))
    # index values past the vertex count (the buffer holds 65535 as the first index)
    h, b = gltf_base()
    pos, nrm, uv, idx = box_buffers()
    idx2 = struct.pack("<H", 65535) + idx[2:]
    blob2 = pos + nrm + uv + idx2
    h["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob2).decode()
    out["index_value_oob.gltf"] = json.dumps(h, indent=1)
    # NaN and infinity inside the position buffer
    for tag, x in NAN_BIN.items():
        h, b = gltf_base()
        pos2 = struct.pack("<3f", x, 0, 0) + pos[12:]
        blob3 = pos2 + nrm + uv + idx
        h["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob3).decode()
        out["position_%s.gltf" % tag] = json.dumps(h, indent=1)
    # deep nesting in extras: the JSON parser must not run out of stack
    h, b = gltf_base()
    text = json.dumps(h, indent=1)
    depth = 200000
    out["deep_extras.gltf"] = text[:-1].rstrip() + ',\n "extras": ' + "[" * depth + "]" * depth + "\n}\n"
    out["top_level_array.gltf"] = "[]\n"
    out["top_level_number.gltf"] = "42\n"
    out["empty.gltf"] = ""
    out["empty.glb"] = b""
    out["truncated_json.gltf"] = json.dumps(g, indent=1)[:400]
    out["not_utf8.gltf"] = json.dumps(g, indent=1).replace('"box"', '"b\udcffx"', 1).encode("utf-8", "surrogateescape")
    # .glb with lying chunk lengths
    out["glb_json_chunk_long.glb"] = glb_bytes(g, blob, json_len=0x7FFFFFF0)
    out["glb_json_chunk_wrap.glb"] = glb_bytes(g, blob, json_len=0xFFFFFFF8)
    out["glb_json_chunk_zero.glb"] = glb_bytes(g, blob, json_len=0)
    out["glb_json_chunk_odd.glb"] = glb_bytes(g, blob, json_len=13)
    out["glb_bin_chunk_long.glb"] = glb_bytes(g, blob, bin_len=0x7FFFFFF0)
    out["glb_bin_chunk_wrap.glb"] = glb_bytes(g, blob, bin_len=0xFFFFFFF8)
    out["glb_bin_chunk_short.glb"] = glb_bytes(g, blob, bin_len=16)
    out["glb_total_long.glb"] = glb_bytes(g, blob, total=0x7FFFFFF0)
    out["glb_total_short.glb"] = glb_bytes(g, blob, total=20)
    out["glb_total_wrap.glb"] = glb_bytes(g, blob, total=0xFFFFFFFF)
    out["glb_json_type_wrong.glb"] = glb_bytes(g, blob, json_type=0x12345678)
    out["glb_version_1.glb"] = glb_bytes(g, blob, version=1)
    out["glb_header_only.glb"] = glb_bytes(g, blob, cut=12)
    out["glb_truncated_half.glb"] = glb_bytes(g, blob, cut=len(glb_bytes(g, blob)) // 2)
    out["glb_magic_only.glb"] = b"glTF"
    return out


def special_gltf_refs():
    """.gltf files in special/ whose buffer (or image) is a special file beside them."""
    out = {}
    for kind in SPECIAL_KINDS:
        g, blob = gltf_base(uri=kind + ".bin")
        out["buffer_%s.gltf" % kind] = json.dumps(g, indent=1)
        g, blob = gltf_base()
        g["images"] = [{"uri": kind + ".png"}]
        g["textures"] = [{"source": 0}]
        g["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
        g["meshes"][0]["primitives"][0]["material"] = 0
        out["image_%s.gltf" % kind] = json.dumps(g, indent=1)
    return out


# ---------------------------------------------------------------------------------------------
# volumes: an 8 x 8 x 8 label volume (a ball of label 1 in label 0, a slab of label 2)

N = 8


def label_voxels():
    data = bytearray()
    for k in range(N):
        for j in range(N):
            for i in range(N):
                r2 = (i - 3.5) ** 2 + (j - 3.5) ** 2 + (k - 3.5) ** 2
                data.append(1 if r2 <= 6.5 else (2 if k == 0 else 0))
    return bytes(data)


def cube_voxels(n=24):
    """A block of label 1 (voxels 2..n-3) around a ball of label 2: something to drill into."""
    data = bytearray()
    c = (n - 1) / 2
    for k in range(n):
        for j in range(n):
            for i in range(n):
                inside = all(2 <= x <= n - 3 for x in (i, j, k))
                ball = (i - c) ** 2 + (j - c) ** 2 + (k - c) ** 2 <= 36
                data.append(2 if ball else 1 if inside else 0)
    return bytes(data)


def float_voxels():
    return b"".join(struct.pack("<f", float(v) * 50.0) for v in label_voxels())


def nrrd(fields, data, body=None):
    base = {
        "type": "unsigned char",
        "dimension": "3",
        "space": "left-posterior-superior",
        "sizes": "%d %d %d" % (N, N, N),
        "space directions": "(1,0,0) (0,1,0) (0,0,1)",
        "kinds": "domain domain domain",
        "endian": "little",
        "encoding": "raw",
        "space origin": "(0,0,0)",
    }
    for k, v in fields.items():
        if v is None:
            base.pop(k, None)
        else:
            base[k] = v
    head = "NRRD0004\n# hostile corpus\n" + "".join("%s: %s\n" % kv for kv in base.items())
    if body is not None:
        return head.encode() + body
    return head.encode() + b"\n" + data


NIFTI_DT = {"uint8": (2, 8), "int16": (4, 16), "float32": (16, 32), "rgb": (128, 24), "int64": (1024, 64),
            "bogus": (77, 8)}


def nifti(dims=(N, N, N), dtype="uint8", pixdim=(1.0, 1.0, 1.0), vox_offset=352.0, qform_code=0,
          sform_code=1, srow=None, quatern=(0.0, 0.0, 0.0), qoffset=(0.0, 0.0, 0.0), data=None,
          scl_slope=1.0, scl_inter=0.0, dim0=None, sizeof_hdr=348, magic=b"n+1\0", cut=None):
    code, bitpix = NIFTI_DT[dtype]
    h = bytearray(348)
    struct.pack_into("<i", h, 0, sizeof_hdr)
    dim = [dim0 if dim0 is not None else len(dims)] + list(dims) + [1] * (7 - len(dims))
    struct.pack_into("<8h", h, 40, *dim)
    struct.pack_into("<h", h, 70, code)
    struct.pack_into("<h", h, 72, bitpix)
    struct.pack_into("<8f", h, 76, 1.0, *(list(pixdim) + [1.0] * (7 - len(pixdim))))
    struct.pack_into("<f", h, 108, vox_offset)
    struct.pack_into("<f", h, 112, scl_slope)
    struct.pack_into("<f", h, 116, scl_inter)
    struct.pack_into("<B", h, 123, 2)  # xyzt_units: mm
    h[148:148 + 15] = b"hostile corpus\0"
    struct.pack_into("<h", h, 252, qform_code)
    struct.pack_into("<h", h, 254, sform_code)
    struct.pack_into("<3f", h, 256, *quatern)
    struct.pack_into("<3f", h, 268, *qoffset)
    if srow is None:
        srow = [[pixdim[0], 0, 0, 0], [0, pixdim[1], 0, 0], [0, 0, pixdim[2], 0]]
    for r in range(3):
        struct.pack_into("<4f", h, 280 + 16 * r, *[float(x) for x in srow[r]])
    h[344:348] = magic
    if data is None:
        data = label_voxels() if dtype == "uint8" else float_voxels() if dtype == "float32" else b"\0" * 4096
    out = bytes(h) + b"\0\0\0\0" + data
    return out[:cut] if cut is not None else out


def mha(fields, data, local=True):
    base = [("ObjectType", "Image"), ("NDims", "3"), ("BinaryData", "True"), ("BinaryDataByteOrderMSB", "False"),
            ("CompressedData", "False"), ("TransformMatrix", "1 0 0 0 1 0 0 0 1"), ("Offset", "0 0 0"),
            ("ElementSpacing", "1 1 1"), ("DimSize", "%d %d %d" % (N, N, N)), ("ElementType", "MET_UCHAR"),
            ("ElementDataFile", "LOCAL")]
    d = dict(base)
    for k, v in fields.items():
        if v is None:
            d.pop(k, None)
        else:
            d[k] = v
    # ElementDataFile must be last.
    order = [k for k, _ in base if k in d and k != "ElementDataFile"] + \
            [k for k in d if k not in dict(base)] + ["ElementDataFile"]
    text = "".join("%s = %s\n" % (k, d[k]) for k in order if k in d)
    return text.encode() + (data if local else b"")


def inr(fields, data):
    base = [("XDIM", str(N)), ("YDIM", str(N)), ("ZDIM", str(N)), ("VDIM", "1"), ("TYPE", "unsigned fixed"),
            ("PIXSIZE", "8 bits"), ("SCALE", "2**0"), ("CPU", "decm"), ("VX", "1"), ("VY", "1"), ("VZ", "1")]
    d = dict(base)
    d.update({k: v for k, v in fields.items() if v is not None})
    for k, v in fields.items():
        if v is None:
            d.pop(k, None)
    text = "#INRIMAGE-4#{\n" + "".join("%s=%s\n" % (k, d[k]) for k in d)
    head = text.encode()
    pad = 256 - 4 - len(head)
    head += b"\n" * max(pad, 0) + b"##}\n"
    return head + data


def fake_dicom():
    # a DICM preamble and a few garbage elements: GDCM must refuse it, not crash
    return b"\0" * 128 + b"DICM" + bytes((i * 37 + 11) % 256 for i in range(600))


def png_chunk(tag, payload):
    return struct.pack(">I", len(payload)) + tag + payload + struct.pack(">I", zlib.crc32(tag + payload) & 0xFFFFFFFF)


def png(width, height, pixels=None, ihdr_dims=None, cut=None):
    """An 8-bit RGBA PNG: a disc of orange on transparent, or `pixels` rows."""
    if pixels is None:
        rows = []
        for y in range(height):
            row = bytearray([0])
            for x in range(width):
                inside = (x - width / 2 + 0.5) ** 2 + (y - height / 2 + 0.5) ** 2 <= (width / 3) ** 2
                row += bytes([200, 120, 60, 255]) if inside else bytes([0, 0, 0, 0])
            rows.append(bytes(row))
        pixels = b"".join(rows)
    w, h = ihdr_dims if ihdr_dims else (width, height)
    data = b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
    data += png_chunk(b"IDAT", zlib.compress(pixels, 9)) + png_chunk(b"IEND", b"")
    return data[:cut] if cut is not None else data


# name -> bytes, in volumes/
VOLUMES = {}


def build_volumes():
    L = label_voxels()
    Fv = float_voxels()
    v = {}
    v["ok.nrrd"] = nrrd({}, L)
    v["ok_float.nrrd"] = nrrd({"type": "float"}, Fv)
    v["sculpt_cube.nrrd"] = nrrd({"sizes": "24 24 24"}, cube_voxels())
    v["ok.nii"] = nifti()
    v["ok.nii.gz"] = gzip_bytes(nifti())
    v["ok.mha"] = mha({}, L)
    v["ok.inr"] = inr({}, L)
    v["ok.raw"] = L
    v["ok.raw.json"] = json.dumps({"dims": [N, N, N], "type": "uint8", "spacing": [1, 1, 1]})
    # NRRD
    v["origin_1e308.nrrd"] = nrrd({"space origin": "(1e308,0,0)"}, L)
    v["origin_1e400.nrrd"] = nrrd({"space origin": "(1e400,0,0)"}, L)
    v["origin_nan.nrrd"] = nrrd({"space origin": "(nan,0,0)"}, L)
    v["directions_nan.nrrd"] = nrrd({"space directions": "(nan,0,0) (0,1,0) (0,0,1)"}, L)
    v["directions_inf.nrrd"] = nrrd({"space directions": "(inf,0,0) (0,1,0) (0,0,1)"}, L)
    v["directions_zero.nrrd"] = nrrd({"space directions": "(0,0,0) (0,1,0) (0,0,1)"}, L)
    v["directions_parallel.nrrd"] = nrrd({"space directions": "(1,0,0) (1,0,0) (0,0,1)"}, L)
    v["directions_1e308.nrrd"] = nrrd({"space directions": "(1e308,0,0) (0,1e308,0) (0,0,1e308)"}, L)
    v["directions_tiny.nrrd"] = nrrd({"space directions": "(1e-300,0,0) (0,1e-300,0) (0,0,1e-300)"}, L)
    nospace = {"space": None, "space directions": None, "space origin": None}
    v["spacings_negative.nrrd"] = nrrd(dict(nospace, spacings="-1 1 1"), L)
    v["spacings_zero.nrrd"] = nrrd(dict(nospace, spacings="0 1 1"), L)
    v["spacings_nan.nrrd"] = nrrd(dict(nospace, spacings="nan 1 1"), L)
    # exactly 100 bytes claiming 1500 x 1500 x 1000 floats (9 GB)
    head = nrrd({"type": "float", "sizes": "1500 1500 1000", "space": None, "space directions": None,
                 "space origin": None, "kinds": None}, b"", body=b"")
    head = head.replace(b"# hostile corpus\n", b"")
    small = head + b"\n"
    v["claims_1500x1500x1000_float.nrrd"] = small + b"\0" * (100 - len(small))
    assert len(v["claims_1500x1500x1000_float.nrrd"]) == 100, len(small)
    v["sizes_huge.nrrd"] = nrrd({"sizes": "2000000000 2000000000 2000000000"}, L)
    v["sizes_zero.nrrd"] = nrrd({"sizes": "0 8 8"}, L)
    v["sizes_negative.nrrd"] = nrrd({"sizes": "-8 8 8"}, L)
    v["dimension_4.nrrd"] = nrrd({"dimension": "4", "sizes": "8 8 8 1",
                                  "space directions": "(1,0,0) (0,1,0) (0,0,1) none",
                                  "kinds": "domain domain domain list"}, L)
    v["dimension_1.nrrd"] = nrrd({"dimension": "1", "sizes": "512", "space directions": "(1,0,0)",
                                  "space": None, "space origin": None, "kinds": "domain"}, L)
    v["type_int64.nrrd"] = nrrd({"type": "long long"}, L * 8)
    v["type_bogus.nrrd"] = nrrd({"type": "quaternion"}, L)
    v["truncated.nrrd"] = nrrd({}, L[: len(L) // 2])
    v["truncated_float.nrrd"] = nrrd({"type": "float"}, Fv[: len(Fv) // 2])
    v["gzip_garbage.nrrd"] = nrrd({"encoding": "gzip"}, bytes((i * 77 + 3) % 256 for i in range(600)))
    noise = bytes((i * 2654435761 >> 7) % 251 for i in range(N * N * N))  # does not compress
    v["gzip_truncated.nrrd"] = nrrd({"encoding": "gzip"}, gzip_bytes(noise)[:300])
    v["bzip2_garbage.nrrd"] = nrrd({"encoding": "bzip2"}, b"BZh9" + bytes((i * 7) % 256 for i in range(300)))
    v["float_nan.nrrd"] = nrrd({"type": "float"}, struct.pack("<f", float("nan")) + Fv[4:])
    v["float_inf.nrrd"] = nrrd({"type": "float"}, Fv[:40] + struct.pack("<f", float("inf")) + Fv[44:])
    v["byte_skip_huge.nrrd"] = nrrd({"byte skip": "1000000000000"}, L)
    v["byte_skip_one_past.nrrd"] = nrrd({"byte skip": "1"}, L)  # the voxels one byte short after it
    v["byte_skip_fraction.nrrd"] = nrrd({"byte skip": "0.5"}, L)
    v["line_skip_huge.nrrd"] = nrrd({"line skip": "2000000000"}, L)
    v["no_blank_line.nrrd"] = nrrd({}, L, body=b"")  # header ends with the file
    v["not_nrrd.nrrd"] = b"NRRD9999\n" + L
    v["empty.nrrd"] = b""
    v["garbage.nrrd"] = bytes((i * 131 + 7) % 256 for i in range(2048))
    # detached headers: data files that must not be reached
    det = {"data file": None}
    v["data_etc_passwd.nhdr"] = nrrd(dict(det, **{"data file": "/etc/passwd"}), b"", body=b"")
    v["data_dotdot_passwd.nhdr"] = nrrd(dict(det, **{"data file": "../../etc/passwd"}), b"", body=b"")
    v["data_deep_dotdot_passwd.nhdr"] = nrrd(
        dict(det, **{"data file": "../../../../../../../../../../etc/passwd"}), b"", body=b"")
    v["data_outside.nhdr"] = nrrd(dict(det, **{"data file": "../outside.raw"}), b"", body=b"")
    v["data_list_dotdot.nhdr"] = nrrd(dict(det, **{"data file": "LIST"}), b"",
                                      body=b"../outside.raw\n")
    v["data_format_string.nhdr"] = nrrd(dict(det, **{"data file": "../outside%03d.raw 0 7 1 2"}), b"", body=b"")
    v["data_missing.nhdr"] = nrrd(dict(det, **{"data file": "no_such_data.raw"}), b"", body=b"")
    v["data_self.nhdr"] = nrrd(dict(det, **{"data file": "data_self.nhdr"}), b"", body=b"")
    v["data_empty_name.nhdr"] = nrrd(dict(det, **{"data file": ""}), b"", body=b"")
    v["ok_detached.nhdr"] = nrrd(dict(det, **{"data file": "ok.raw"}), b"", body=b"")
    # NIfTI
    nan = float("nan")
    v["sform_nan.nii"] = nifti(sform_code=1, srow=[[nan, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]])
    v["sform_inf.nii"] = nifti(sform_code=1, srow=[[1, 0, 0, float("inf")], [0, 1, 0, 0], [0, 0, 1, 0]])
    v["sform_singular.nii"] = nifti(sform_code=1, srow=[[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]])
    v["sform_1e38.nii"] = nifti(sform_code=1, srow=[[3e38, 0, 0, 3e38], [0, 3e38, 0, 0], [0, 0, 3e38, 0]])
    v["qform_pixdim_zero.nii"] = nifti(qform_code=1, sform_code=0, pixdim=(0.0, 0.0, 0.0))
    v["qform_pixdim_one_zero.nii"] = nifti(qform_code=1, sform_code=0, pixdim=(1.0, 0.0, 1.0))
    v["qform_pixdim_nan.nii"] = nifti(qform_code=1, sform_code=0, pixdim=(nan, 1.0, 1.0))
    v["qform_pixdim_negative.nii"] = nifti(qform_code=1, sform_code=0, pixdim=(-1.0, -1.0, -1.0))
    v["qform_quatern_nan.nii"] = nifti(qform_code=1, sform_code=0, quatern=(nan, 0.0, 0.0))
    v["qform_quatern_huge.nii"] = nifti(qform_code=1, sform_code=0, quatern=(1e30, 1e30, 1e30))
    v["qform_offset_nan.nii"] = nifti(qform_code=1, sform_code=0, qoffset=(nan, 0.0, 0.0))
    v["no_form_pixdim_zero.nii"] = nifti(qform_code=0, sform_code=0, pixdim=(0.0, 0.0, 0.0))
    v["vox_offset_past_end.nii"] = nifti(vox_offset=1e9)
    v["vox_offset_just_past.nii"] = nifti(vox_offset=352.0 + 400)
    v["vox_offset_nan.nii"] = nifti(vox_offset=nan)
    v["vox_offset_negative.nii"] = nifti(vox_offset=-1e9)
    full = nifti()
    v["truncated.nii"] = full[: 352 + len(L) // 2]
    v["truncated_header.nii"] = full[:200]
    v["truncated.nii.gz"] = gzip_bytes(full[: 352 + len(L) // 2])
    gz = gzip_bytes(nifti(data=bytes(range(256)) * 2))
    v["truncated_stream.nii.gz"] = gz[: len(gz) // 2]
    v["gzip_garbage.nii.gz"] = b"\x1f\x8b\x08\x00" + bytes((i * 29 + 1) % 256 for i in range(500))
    v["dims_huge.nii"] = nifti(dims=(32767, 32767, 32767), dtype="float32")
    v["dims_huge.nii.gz"] = gzip_bytes(nifti(dims=(32767, 32767, 32767), dtype="float32"))
    v["dims_negative.nii"] = nifti(dims=(-8, 8, 8))
    v["dims_zero.nii"] = nifti(dims=(0, 8, 8))
    v["dim0_zero.nii"] = nifti(dim0=0)
    v["dim0_8.nii"] = nifti(dim0=8)
    v["dim0_negative.nii"] = nifti(dim0=-3)
    v["datatype_rgb.nii"] = nifti(dtype="rgb", data=b"\0" * (3 * N * N * N))
    v["datatype_int64.nii"] = nifti(dtype="int64", data=b"\0" * (8 * N * N * N))
    v["datatype_bogus.nii"] = nifti(dtype="bogus")
    v["float_nan.nii"] = nifti(dtype="float32", data=struct.pack("<f", nan) + Fv[4:])
    v["scl_slope_nan.nii"] = nifti(scl_slope=nan)
    v["scl_slope_inf.nii"] = nifti(scl_slope=float("inf"))
    v["scl_overflow.nii"] = nifti(scl_slope=3e38, scl_inter=3e38)  # label 1 scales to 6e38: not a float
    v["sizeof_hdr_wrong.nii"] = nifti(sizeof_hdr=1234)
    v["magic_wrong.nii"] = nifti(magic=b"xyz\0")
    v["empty.nii"] = b""
    v["empty.nii.gz"] = b""
    # MetaImage
    v["element_data_outside.mha"] = mha({"ElementDataFile": "../outside.raw"}, b"", local=False)
    v["element_data_passwd.mha"] = mha({"ElementDataFile": "/etc/passwd"}, b"", local=False)
    v["element_data_dotdot_passwd.mhd"] = mha({"ElementDataFile": "../../../../../../../../etc/passwd"}, b"",
                                              local=False)
    v["element_data_outside.mhd"] = mha({"ElementDataFile": "../outside.raw"}, b"", local=False)
    v["element_data_list.mhd"] = mha({"ElementDataFile": "LIST 2D"}, b"../outside.raw\n", local=True)
    v["element_data_pattern.mhd"] = mha({"ElementDataFile": "../outside%d.raw 1 8 1"}, b"", local=False)
    v["element_data_missing.mhd"] = mha({"ElementDataFile": "no_such.raw"}, b"", local=False)
    v["ok_detached.mhd"] = mha({"ElementDataFile": "ok.raw"}, b"", local=False)
    v["compressed_garbage.mha"] = mha({"CompressedData": "True", "CompressedDataSize": "400"},
                                      bytes((i * 53 + 9) % 256 for i in range(400)))
    v["compressed_size_lies.mha"] = mha({"CompressedData": "True", "CompressedDataSize": "4000000000"},
                                        zlib.compress(L))
    v["compressed_truncated.mha"] = mha({"CompressedData": "True"}, zlib.compress(L)[:30])
    v["compressed_bomb.mha"] = mha({"CompressedData": "True", "DimSize": "64 64 64"},
                                   zlib.compress(b"\0" * (64 * 64 * 128)))  # twice the voxels claimed
    v["dimsize_lies.mha"] = mha({"DimSize": "100 100 100"}, L)
    v["dimsize_huge.mha"] = mha({"DimSize": "100000 100000 100000"}, L)
    v["dimsize_negative.mha"] = mha({"DimSize": "-8 8 8"}, L)
    v["dimsize_zero.mha"] = mha({"DimSize": "0 8 8"}, L)
    v["dimsize_short.mha"] = mha({"DimSize": "8"}, L)
    v["ndims_4.mha"] = mha({"NDims": "4", "DimSize": "8 8 8 1"}, L)
    v["ndims_0.mha"] = mha({"NDims": "0"}, L)
    v["ndims_negative.mha"] = mha({"NDims": "-1"}, L)
    v["ndims_huge.mha"] = mha({"NDims": "2000000000"}, L)
    v["spacing_zero.mha"] = mha({"ElementSpacing": "0 1 1"}, L)
    v["spacing_negative.mha"] = mha({"ElementSpacing": "-1 1 1"}, L)
    v["spacing_nan.mha"] = mha({"ElementSpacing": "nan 1 1"}, L)
    v["offset_1e308.mha"] = mha({"Offset": "1e308 0 0"}, L)
    v["offset_nan.mha"] = mha({"Offset": "nan 0 0"}, L)
    v["transform_singular.mha"] = mha({"TransformMatrix": "0 0 0 0 0 0 0 0 0"}, L)
    v["element_type_bogus.mha"] = mha({"ElementType": "MET_BOGUS"}, L)
    v["element_channels_3.mha"] = mha({"ElementNumberOfChannels": "3"}, L * 3)
    v["element_channels_huge.mha"] = mha({"ElementNumberOfChannels": "2000000000"}, L)
    v["header_size_huge.mha"] = mha({"HeaderSize": "1000000000000"}, L)
    v["float_nan.mha"] = mha({"ElementType": "MET_FLOAT"}, struct.pack("<f", nan) + Fv[4:])
    v["no_element_data_file.mha"] = mha({"ElementDataFile": None}, b"", local=False)
    v["empty.mha"] = b""
    # raw + JSON sidecar
    def raw(name, header, data=L):
        v[name + ".raw"] = data
        v[name + ".raw.json"] = header if isinstance(header, str) else json.dumps(header)
    raw("dims_lie", {"dims": [100, 100, 100], "type": "uint8"})
    raw("dims_huge", {"dims": [1 << 30, 1 << 30, 1 << 30], "type": "float64"})
    raw("dims_zero", {"dims": [0, 8, 8], "type": "uint8"})
    raw("dims_float", {"dims": [8.5, 8, 8], "type": "uint8"})
    raw("dims_1e400", '{"dims": [1e400, 8, 8], "type": "uint8"}')
    raw("dims_two", {"dims": [8, 64], "type": "uint8"})
    raw("type_bogus", {"dims": [8, 8, 8], "type": "complex128"})
    raw("type_int64", {"dims": [8, 8, 8], "type": "int64"}, L * 8)
    raw("float_nan", {"dims": [8, 8, 8], "type": "float32"}, struct.pack("<f", nan) + Fv[4:])
    raw("spacing_zero", {"dims": [8, 8, 8], "type": "uint8", "spacing": [0, 1, 1]})
    raw("spacing_negative", {"dims": [8, 8, 8], "type": "uint8", "spacing": [-1, 1, 1]})
    raw("spacing_nan_string", {"dims": [8, 8, 8], "type": "uint8", "spacing": ["nan", 1, 1]})
    raw("origin_1e308", {"dims": [8, 8, 8], "type": "uint8", "origin": [1e308, 0, 0]})
    raw("direction_singular", {"dims": [8, 8, 8], "type": "uint8", "direction": [0] * 9})
    raw("direction_short", {"dims": [8, 8, 8], "type": "uint8", "direction": [1, 0, 0]})
    raw("offset_huge", {"dims": [8, 8, 8], "type": "uint8", "offset": 18446744073709551615})
    raw("offset_negative", {"dims": [8, 8, 8], "type": "uint8", "offset": -1})
    raw("endian_bogus", {"dims": [8, 8, 8], "type": "uint16", "endian": "middle"}, L * 2)
    raw("unknown_key", {"dims": [8, 8, 8], "type": "uint8", "comment": "x"})
    raw("top_level_array", "[8, 8, 8]")
    raw("not_json", "{dims: 8")
    raw("deep_nesting", "[" * 200000 + "]" * 200000)
    for name, target in [("data_passwd", "/etc/passwd"), ("data_dotdot_passwd", "../../etc/passwd"),
                         ("data_outside", "../outside.raw"), ("data_missing", "no_such.raw"),
                         ("data_empty", ""), ("data_self", "data_self.json")]:
        v[name + ".json"] = json.dumps({"dims": [N, N, N], "type": "uint8", "data": target})
    # INRIMAGE
    v["xdim_huge.inr"] = inr({"XDIM": "1073741824", "YDIM": "1073741824", "ZDIM": "1073741824"}, L)
    v["xdim_zero.inr"] = inr({"XDIM": "0"}, L)
    v["vx_zero.inr"] = inr({"VX": "0"}, L)
    v["vx_nan.inr"] = inr({"VX": "nan"}, L)
    v["tx_nan.inr"] = inr({"TX": "nan"}, L)
    v["truncated.inr"] = inr({}, L[:100])
    v["no_end.inr"] = b"#INRIMAGE-4#{\nXDIM=8\nYDIM=8\nZDIM=8\n"
    v["vdim_3.inr"] = inr({"VDIM": "3"}, L * 3)
    v["inr_gz_garbage.inr.gz"] = b"\x1f\x8b\x08\x00" + bytes((i * 29 + 1) % 256 for i in range(500))
    v["inr_truncated.inr.gz"] = gzip_bytes(inr({}, L))[:80]
    # OpenVDB
    v["garbage.vdb"] = bytes((i * 131 + 7) % 256 for i in range(2048))
    v["empty.vdb"] = b""
    v["magic_only.vdb"] = struct.pack("<q", 0x56444220) + struct.pack("<I", 224) + b"\0" * 40
    v["magic_huge_counts.vdb"] = struct.pack("<q", 0x56444220) + struct.pack("<III", 224, 8, 1) + \
        b"\0" + b"0123456789abcdef0123456789abcdef"[:36].ljust(36, b"0") + struct.pack("<I", 0xFFFFFFFF) + \
        b"\xff" * 64
    # DICOM directories
    v["dicom_garbage/slice1.dcm"] = fake_dicom()
    v["dicom_garbage/slice2.dcm"] = fake_dicom()
    v["dicom_empty/.keep"] = b""
    # wrong extension
    v["unknown_format.xyz"] = L
    return v


# label tables, in labels/
LABELS = {
    "ok.txt": '# ITK-SNAP Label Description File\n    1   217  140   51     1    1   1  "ball"\n'
              '    2   230  230  217     1    1   1  "slab"\n',
    "id_negative.txt": '   -1   217  140   51     1    1   1  "ball"\n',
    "id_huge.txt": '   16777216   217  140   51     1    1   1  "ball"\n',
    "id_overflow.txt": '   99999999999999999999999   217  140   51     1    1   1  "ball"\n',
    "unclosed_quote.txt": '    1   217  140   51     1    1   1  "ball\n',
    "color_300.txt": '    1   300  140   51     1    1   1  "ball"\n',
    "color_nan.txt": '    1   nan  140   51     1    1   1  "ball"\n',
    "color_missing.txt": '    1  "ball"\n',
    "slicer_nan.txt": "1 ball nan 0 0 255\n",
    "duplicate.txt": '    1 1 1 1 1 1 1 "a"\n    1 2 2 2 1 1 1 "b"\n',
    "empty.txt": "",
    "comments_only.txt": "# nothing\n# here\n",
    "nul_in_name.txt": '    1   217  140   51     1    1   1  "ba\0ll"\n',
    "newline_name.txt": '    1   217  140   51     1    1   1  "ba\rll"\n',
    "binary.txt": bytes((i * 131 + 7) % 256 for i in range(2048)),
    "long_line.txt": "1 " + "x" * 1000000 + " 1 2 3\n",
}


# images, in images/
IMAGES = {}


def build_images():
    IMAGES["ok.png"] = png(32, 32)
    IMAGES["truncated.png"] = png(32, 32, cut=60)
    IMAGES["ihdr_huge.png"] = png(32, 32, ihdr_dims=(100000, 100000))
    IMAGES["ihdr_zero.png"] = png(32, 32, ihdr_dims=(0, 32))
    IMAGES["ihdr_2e9.png"] = png(32, 32, ihdr_dims=(2000000000, 2000000000))
    IMAGES["not_png.png"] = b"GIF89a" + b"\0" * 100
    IMAGES["empty.png"] = b""
    IMAGES["one_colour.png"] = png(8, 8, pixels=b"".join(b"\0" + bytes([9, 9, 9, 255]) * 8 for _ in range(8)))


# ---------------------------------------------------------------------------------------------
# scenes

def base_scene():
    """A tube scene that builds in well under a second (2 x 3 grid, small image)."""
    return {
        "camera": {"position": [0, 0, 800], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 40},
        "image": {"width": 320, "height": 240},
        "curve": {"box": [60, 40, 260, 200], "grid": [2, 3], "start": [60, 40], "end": [260, 200],
                  "depth": {"spacing": "log", "change": 300, "offset": 150}},
        "sections": [{"length": 0.5, "radius": 6, "cap": {"scale": 1.6, "tilt_deg": 25}},
                     {"length": 0.5, "radius": 5, "cap": {"scale": 1.6, "tilt_deg": 25}}],
        "tube": {"segments": 16, "on_overlap": "shrink"},
        "output": {"still": {"spp": 1}},
    }


def layered_scene(names=("jacket", "core")):
    s = base_scene()
    s["layers"] = [{"name": names[0], "radius": 6, "color": "#2f3440"},
                   {"name": names[1], "radius": 3, "color": "#c8783c"}]
    s["sections"] = [{"length": 0.5}, {"length": 0.5}]
    return s


def mesh_scene(mesh, axis=True, extra=None):
    s = base_scene()
    s["camera"] = {"position": [60, -80, 30], "look_at": [0.5, 0.5, 5], "up": [0, 0, 1], "fov_deg": 40}
    s["curve"]["depth"] = {"spacing": "log", "change": 40, "offset": 60}
    s["sections"] = [{"source": "structure", "length": 0.75, "cap": {"scale": 1.0}},
                     {"source": "tube", "length": 0.25, "radius": 0.4, "cap": {"scale": 1.5}}]
    s["structure"] = {"mesh": mesh, "voxel_size": 0.1}
    if axis:
        s["structure"]["axis"] = [[0.5, 0.5, 0], [0.5, 0.5, 10]]
    s["deform"] = {"compare": False}
    if extra:
        s.update(extra)
    return s


def volume_scene(volume, labels=(1,), block="structure"):
    s = base_scene()
    s["camera"] = {"position": [60, -50, 30], "look_at": [3.5, 3.5, 3.5], "up": [0, 0, 1], "fov_deg": 40}
    s["curve"]["depth"] = {"spacing": "log", "change": 30, "offset": 50}
    s["sections"] = [{"length": 1, "radius": 0.5}]
    s[block] = {"volume": volume, "labels": list(labels)}
    return s


def sculpt_scene(volume="@/volumes/sculpt_cube.nrrd", grid=None):
    s = base_scene()
    s["camera"] = {"position": [70, -50, 60], "look_at": [11.5, 11.5, 11.5], "up": [0, 0, 1], "fov_deg": 40}
    s["context"] = {"volume": "@/volumes/sculpt_cube.nrrd", "labels": [1, 2], "opacity": 1}
    s["sculpt"] = {"volume": volume, "radius": 1.5, "forbidden": [2],
                   "strokes": [{"tool": "drill", "center": [160, 120], "radius_px": 8, "depth": 4}]}
    if grid is not None:
        s["sculpt"]["grid"] = grid
    return s


# The scene fields and a value of the wrong JSON type for each. A field inside an array element is
# set on element 0 of `setup`'s array.
WRONG_TYPE_FIELDS = [
    # (name, path, wrong value, setup)
    ("camera", ["camera"], [1, 2, 3], None),
    ("camera.position", ["camera", "position"], "far", None),
    ("camera.position.len2", ["camera", "position"], [0, 0], None),
    ("camera.position.elem", ["camera", "position"], [0, "0", 800], None),
    ("camera.look_at", ["camera", "look_at"], {"x": 0}, None),
    ("camera.up", ["camera", "up"], True, None),
    ("camera.fov_deg", ["camera", "fov_deg"], "40", None),
    ("image", ["image"], "1280x960", None),
    ("image.width", ["image", "width"], 320.5, None),
    ("image.height", ["image", "height"], "240", None),
    ("curve", ["curve"], [], None),
    ("curve.box", ["curve", "box"], {"x0": 0}, None),
    ("curve.grid", ["curve", "grid"], "2x3", None),
    ("curve.grid.float", ["curve", "grid"], [2.5, 3], None),
    ("curve.start", ["curve", "start"], 60, None),
    ("curve.end", ["curve", "end"], None, None),
    ("curve.exclude", ["curve", "exclude"], [0, 1], None),
    ("curve.move", ["curve", "move"], {"node": [0, 0]}, None),
    ("curve.move[].node", ["curve", "move", 0, "node"], "0,0", "move"),
    ("curve.move[].to", ["curve", "move", 0, "to"], [1], "move"),
    ("curve.depth", ["curve", "depth"], "log", None),
    ("curve.depth.spacing", ["curve", "depth", "spacing"], 2, None),
    ("curve.depth.change", ["curve", "depth", "change"], [300], None),
    ("curve.depth.offset", ["curve", "depth", "offset"], False, None),
    ("curve.degree", ["curve", "degree"], 3.5, None),
    ("curve.turn_weight_135", ["curve", "turn_weight_135"], "0.75", None),
    ("curve.weights", ["curve", "weights"], 1, None),
    ("curve.weights[].node", ["curve", "weights", 0, "node"], 1, "weights"),
    ("curve.weights[].weight", ["curve", "weights", 0, "weight"], "heavy", "weights"),
    ("curve.start_tangent", ["curve", "start_tangent"], "up", None),
    ("curve.end_tangent", ["curve", "end_tangent"], [1, 0], None),
    ("curve.cap_facing", ["curve", "cap_facing"], "yes", None),
    ("curve.cap_facing_deg", ["curve", "cap_facing_deg"], True, None),
    ("curve.time_limit_s", ["curve", "time_limit_s"], "5", None),
    ("layers", ["layers"], {"name": "a"}, None),
    ("layers[].name", ["layers", 0, "name"], 7, "layers"),
    ("layers[].radius", ["layers", 0, "radius"], "6", "layers"),
    ("layers[].color", ["layers", 0, "color"], 255, "layers"),
    ("layers[].color.bad", ["layers", 0, "color"], "#12345g", "layers"),
    ("layers[].metallic", ["layers", 0, "metallic"], "1", "layers"),
    ("layers[].roughness", ["layers", 0, "roughness"], [0.5], "layers"),
    ("sections", ["sections"], {"length": 1}, None),
    ("sections[].length", ["sections", 0, "length"], "0.5", None),
    ("sections[].source", ["sections", 0, "source"], 1, None),
    ("sections[].level", ["sections", 0, "level"], "0", None),
    ("sections[].radius", ["sections", 0, "radius"], [6], None),
    ("sections[].color", ["sections", 0, "color"], {"r": 1}, None),
    ("sections[].strip", ["sections", 0, "strip"], 0.5, "layers"),
    ("sections[].cap", ["sections", 0, "cap"], 1.6, None),
    ("sections[].cap.scale", ["sections", 0, "cap", "scale"], "1.6", None),
    ("sections[].cap.tilt_deg", ["sections", 0, "cap", "tilt_deg"], None, None),
    ("tube", ["tube"], True, None),
    ("tube.segments", ["tube", "segments"], 16.5, None),
    ("tube.on_overlap", ["tube", "on_overlap"], False, None),
    ("output", ["output"], "all", None),
    ("output.gltf", ["output", "gltf"], "true", None),
    ("output.glb", ["output", "glb"], 1, None),
    ("output.obj", ["output", "obj"], None, None),
    ("output.still", ["output", "still"], "yes", None),
    ("output.still.spp", ["output", "still", "spp"], 1.5, None),
    ("output.still.width", ["output", "still", "width"], "320", None),
    ("output.still.frame", ["output", "still", "frame"], 1, None),
    ("output.still.outline", ["output", "still", "outline"], "thick", None),
    ("output.still.crease_deg", ["output", "still", "crease_deg"], [45], None),
    ("output.still.depth_cue", ["output", "still", "depth_cue"], "0.5", None),
    ("output.still.ground", ["output", "still", "ground"], {}, None),
    ("output.up", ["output", "up"], [0, 1, 0], None),
    ("structure", ["structure"], "vessel", None),
    ("structure.mesh", ["structure", "mesh"], 1, "structure_mesh"),
    ("structure.node", ["structure", "node"], 3, "structure_mesh"),
    ("structure.scale", ["structure", "scale"], "2", "structure_mesh"),
    ("structure.units", ["structure", "units"], 1000, "structure_mesh"),
    ("structure.axis", ["structure", "axis"], [0, 0, 1], "structure_mesh"),
    ("structure.ends", ["structure", "ends"], "both", "structure_volume"),
    ("structure.volume", ["structure", "volume"], ["a.nrrd"], "structure_volume"),
    ("structure.label_file", ["structure", "label_file"], 5, "structure_volume"),
    ("structure.label_table", ["structure", "label_table"], True, "structure_volume"),
    ("structure.labels", ["structure", "labels"], 1, "structure_volume"),
    ("structure.labels.elem", ["structure", "labels"], [1.5], "structure_volume"),
    ("structure.range", ["structure", "range"], "0..1", "structure_volume_range"),
    ("structure.iso", ["structure", "iso"], "50", "structure_volume_iso"),
    ("structure.box", ["structure", "box"], [0, 0, 0], "structure_volume"),
    ("structure.box_units", ["structure", "box_units"], 1, "structure_volume"),
    ("structure.level", ["structure", "level"], 0.5, "structure_volume"),
    ("structure.voxel_size", ["structure", "voxel_size"], "1", "structure_volume"),
    ("structure.smoothing", ["structure", "smoothing"], 1.5, "structure_volume"),
    ("structure.adaptivity", ["structure", "adaptivity"], "0", "structure_volume"),
    ("structure.color", ["structure", "color"], 0xff0000, "structure_volume"),
    ("structure.opacity", ["structure", "opacity"], "1", "structure_volume"),
    ("sculpt", ["sculpt"], [], None),
    ("sculpt.volume", ["sculpt", "volume"], 1, "sculpt"),
    ("sculpt.grid", ["sculpt", "grid"], [], "sculpt"),
    ("sculpt.forbidden", ["sculpt", "forbidden"], 3, "sculpt"),
    ("sculpt.only", ["sculpt", "only"], "1", "sculpt"),
    ("sculpt.background", ["sculpt", "background"], [0.5], "sculpt"),
    ("sculpt.radius", ["sculpt", "radius"], "2", "sculpt"),
    ("sculpt.threshold", ["sculpt", "threshold"], True, "sculpt"),
    ("sculpt.cutoff", ["sculpt", "cutoff"], "0.05", "sculpt"),
    ("sculpt.smoothing", ["sculpt", "smoothing"], 1.5, "sculpt"),
    ("sculpt.strokes", ["sculpt", "strokes"], {"tool": "drill"}, "sculpt"),
    ("sculpt.strokes[].tool", ["sculpt", "strokes", 0, "tool"], 1, "sculpt"),
    ("sculpt.strokes[].center", ["sculpt", "strokes", 0, "center"], "middle", "sculpt"),
    ("sculpt.strokes[].polygon", ["sculpt", "strokes", 0, "polygon"], [1, 2, 3], "sculpt"),
    ("sculpt.strokes[].path", ["sculpt", "strokes", 0, "path"], 5, "sculpt_laser"),
    ("sculpt.strokes[].radius_px", ["sculpt", "strokes", 0, "radius_px"], "20", "sculpt"),
    ("sculpt.strokes[].depth", ["sculpt", "strokes", 0, "depth"], [20], "sculpt"),
    ("sculpt.strokes[].layer_spacing", ["sculpt", "strokes", 0, "layer_spacing"], "0", "sculpt"),
    ("cross_section", ["cross_section"], "coax.png", None),
    ("cross_section.image", ["cross_section", "image"], 1, "cross_section"),
    ("cross_section.pixel_size", ["cross_section", "pixel_size"], "0.1", "cross_section"),
    ("cross_section.voxel_size", ["cross_section", "voxel_size"], [0.3], "cross_section"),
    ("cross_section.roll_deg", ["cross_section", "roll_deg"], "180", "cross_section"),
    ("cross_section.adaptivity", ["cross_section", "adaptivity"], True, "cross_section"),
    ("deform", ["deform"], 1, None),
    ("deform.attach", ["deform", "attach"], "true", "structure_mesh"),
    ("deform.reverse", ["deform", "reverse"], 0, "structure_mesh"),
    ("deform.preserve_volume", ["deform", "preserve_volume"], "no", "structure_mesh"),
    ("deform.roll_deg", ["deform", "roll_deg"], "90", "structure_mesh"),
    ("deform.skeleton", ["deform", "skeleton"], 1, "structure_mesh"),
    ("deform.levels", ["deform", "levels"], 2.5, "structure_mesh"),
    ("deform.fit", ["deform", "fit"], True, "structure_mesh"),
    ("deform.compare", ["deform", "compare"], "false", "structure_mesh"),
    ("deform.strip_labels", ["deform", "strip_labels"], 1, "structure_volume"),
    ("context", ["context"], "tissue", None),
    ("context.volume", ["context", "volume"], 1, "context_volume"),
    ("context.label_file", ["context", "label_file"], [], "context_volume"),
    ("context.label_table", ["context", "label_table"], {}, "context_volume"),
    ("context.labels", ["context", "labels"], "1,2", "context_volume"),
    ("context.range", ["context", "range"], [0], "context_volume_range"),
    ("context.iso", ["context", "iso"], [50], "context_volume_iso"),
    ("context.level", ["context", "level"], "1", "context_volume"),
    ("context.voxel_size", ["context", "voxel_size"], False, "context_volume"),
    ("context.smoothing", ["context", "smoothing"], "1", "context_volume"),
    ("context.adaptivity", ["context", "adaptivity"], [0], "context_volume"),
    ("context.color", ["context", "color"], "red", "context_volume"),
    ("context.opacity", ["context", "opacity"], "0.3", "context_volume"),
    ("context.mesh", ["context", "mesh"], 2, "context_mesh"),
    ("context.units", ["context", "units"], "furlong", "context_mesh"),
    ("unknown_top_key", ["colour"], "#ffffff", None),
    ("unknown_nested_key", ["camera", "zoom"], 2, None),
]

# Fields that take numbers, each given NaN-like values: the string "NaN", 1e400, -1e400, 1e308.
NAN_LIKE_FIELDS = [
    ("camera.fov_deg", ["camera", "fov_deg"]),
    ("camera.position[2]", ["camera", "position", 2]),
    ("curve.depth.change", ["curve", "depth", "change"]),
    ("curve.box[2]", ["curve", "box", 2]),
    ("sections[].radius", ["sections", 0, "radius"]),
    ("sections[].length", ["sections", 0, "length"]),
    ("curve.time_limit_s", ["curve", "time_limit_s"]),
]
NAN_LIKE_VALUES = [("string_nan", "NaN"), ("1e400", "__1e400__"), ("neg_1e400", "__-1e400__"),
                   ("1e308", 1e308), ("neg_1e308", -1e308)]


def setup_scene(setup):
    s = base_scene()
    if setup == "move":
        s["curve"]["move"] = [{"node": [0, 0], "to": [70, 50]}]
    elif setup == "weights":
        s["curve"]["weights"] = [{"node": [0, 1], "weight": 2}]
    elif setup == "layers":
        s = layered_scene()
    elif setup == "structure_mesh":
        s = mesh_scene("@/meshes/ok.obj")
    elif setup in ("structure_volume", "structure_volume_range", "structure_volume_iso"):
        s = volume_scene("@/volumes/ok.nrrd")
        if setup != "structure_volume":
            del s["structure"]["labels"]
            s["structure"]["range" if setup.endswith("range") else "iso"] = [1, 2] if setup.endswith("range") else 1
    elif setup in ("context_volume", "context_volume_range", "context_volume_iso"):
        s = volume_scene("@/volumes/ok.nrrd", block="context")
        if setup != "context_volume":
            del s["context"]["labels"]
            s["context"]["range" if setup.endswith("range") else "iso"] = [1, 2] if setup.endswith("range") else 1
    elif setup == "context_mesh":
        s["context"] = {"mesh": "@/meshes/ok.obj"}
    elif setup == "sculpt":
        s = sculpt_scene()
    elif setup == "sculpt_laser":
        s = sculpt_scene()
        s["sculpt"]["strokes"] = [{"tool": "laser", "path": [[100, 100], [200, 120]], "radius_px": 5}]
    elif setup == "cross_section":
        s["cross_section"] = {"image": "@/images/ok.png", "pixel_size": 0.2}
        s["sections"] = [{"source": "image", "length": 1}]
    return s


def json_with_markers(obj):
    """JSON text; the string markers __1e400__ become the bare number (json cannot write it)."""
    text = json.dumps(obj, indent=1)
    return text.replace('"__1e400__"', "1e400").replace('"__-1e400__"', "-1e400")


SCENES = {}


def build_scenes():
    sc = {}
    sc["ok.json"] = json.dumps(base_scene(), indent=1)
    sc["ok_layers.json"] = json.dumps(layered_scene(), indent=1)
    sc["ok_mesh.json"] = json.dumps(mesh_scene("@/meshes/ok.obj"), indent=1)
    sc["ok_volume.json"] = json.dumps(volume_scene("@/volumes/ok.nrrd"), indent=1)
    sc["ok_sculpt.json"] = json.dumps(sculpt_scene(), indent=1)
    for name, path, value, setup in WRONG_TYPE_FIELDS:
        s = setup_scene(setup)
        mutate(s, path, value)
        sc["wrong_type/%s.json" % name] = json.dumps(s, indent=1)
    for name, path in NAN_LIKE_FIELDS:
        for tag, value in NAN_LIKE_VALUES:
            s = base_scene()
            if path[-1] == "time_limit_s":
                s["curve"]["time_limit_s"] = 1
            mutate(s, path, value)
            sc["nan_like/%s__%s.json" % (name.replace("[", ".").replace("]", ""), tag)] = json_with_markers(s)
    # literals JSON does not have
    text = json.dumps(base_scene(), indent=1)
    sc["nan_like/literal_NaN.json"] = text.replace('"fov_deg": 40', '"fov_deg": NaN')
    sc["nan_like/literal_Infinity.json"] = text.replace('"fov_deg": 40', '"fov_deg": Infinity')
    sc["nan_like/literal_nan_lower.json"] = text.replace('"fov_deg": 40', '"fov_deg": nan')
    sc["nan_like/number_429491e308672961.json"] = text.replace('"fov_deg": 40', '"fov_deg": 429491e308672961')
    sc["nan_like/integer_huge.json"] = text.replace('"width": 320', '"width": 18446744073709551617')
    sc["nan_like/integer_u64.json"] = text.replace('"width": 320', '"width": 18446744073709551615')
    sc["nan_like/integer_i64_min.json"] = text.replace('"width": 320', '"width": -9223372036854775808')
    sc["nan_like/integer_as_float.json"] = text.replace('"width": 320', '"width": 320.0')
    sc["nan_like/integer_exp.json"] = text.replace('"width": 320', '"width": 3.2e2')
    # the top level not an object
    sc["top/array.json"] = "[]\n"
    sc["top/array_of_scene.json"] = "[" + json.dumps(base_scene()) + "]\n"
    sc["top/number.json"] = "42\n"
    sc["top/string.json"] = '"scene"\n'
    sc["top/null.json"] = "null\n"
    sc["top/true.json"] = "true\n"
    sc["top/empty.json"] = ""
    sc["top/whitespace.json"] = " \n\t\n"
    sc["top/truncated.json"] = text[: len(text) // 2]
    sc["top/trailing_garbage.json"] = text + "}\n"
    sc["top/two_objects.json"] = text + text
    sc["top/deep_array.json"] = "[" * 300000 + "]" * 300000
    sc["top/deep_object.json"] = '{"a":' * 200000 + "1" + "}" * 200000
    sc["top/deep_in_field.json"] = text[:-2].rstrip() + ',\n "unknown": ' + "[" * 300000 + "]" * 300000 + "\n}\n"
    sc["top/bom.json"] = "\ufeff" + text
    sc["top/nul_byte.json"] = text[:20] + "\0" + text[20:]
    sc["top/not_utf8.json"] = text.replace('"camera"', '"cam\udcffera"', 1)
    sc["top/comments.json"] = "// a comment\n" + text
    sc["top/duplicate_key.json"] = text.replace('"image":', '"image": {"width": 0, "height": 0},\n "image":', 1)
    sc["top/missing_curve.json"] = json.dumps({k: v for k, v in base_scene().items() if k != "curve"})
    sc["top/huge_string.json"] = text.replace('"log"', '"' + "x" * 5000000 + '"')
    # huge grids
    for rows, cols in [(65, 2), (999999, 2), (64, 64), (10, 10), (0, 3), (-1, 3), (2, 2147483648)]:
        s = base_scene()
        s["curve"]["grid"] = [rows, cols]
        sc["grid/grid_%sx%s.json" % (rows, cols)] = json.dumps(s, indent=1)
    s = base_scene()
    s["curve"]["grid"] = [9, 64]
    s["curve"]["box"] = [0, 0, 320, 240]
    s["curve"]["start"], s["curve"]["end"] = [0, 0], [320, 240]
    sc["grid/grid_9x64_no_limit.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["curve"]["exclude"] = [[0, 0], [0, 1], [0, 2], [1, 0], [1, 1], [1, 2]]
    sc["grid/all_excluded.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["curve"]["exclude"] = [[99, 99]]
    sc["grid/exclude_outside.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["curve"]["exclude"] = [[0, 0]] * 100000
    sc["grid/exclude_repeated.json"] = json.dumps(s)
    s = base_scene()
    s["sections"] = [{"length": 1e-300, "radius": 6}, {"length": 1, "radius": 6}]
    sc["grid/section_length_tiny.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["sections"] = [{"length": 1, "radius": 1e9}]
    sc["grid/section_radius_1e9.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["sections"] = [{"length": 1, "radius": 6}] * 257
    sc["grid/sections_257.json"] = json.dumps(s)
    s = base_scene()
    s["sections"] = [{"length": 1, "radius": 6}] * 256
    s["output"]["still"] = False
    sc["grid/sections_256.json"] = json.dumps(s)
    # layer names: a newline, a NUL, an injected OBJ line, not-UTF-8 bytes, an empty name
    inj = "jacket\nv 123456789 0 0\nmtllib /etc/passwd\nnewmtl injected"
    for tag, name in [("newline", inj), ("nul", "jack\u0000et"), ("cr", "jack\ret"), ("tab", "jack\tet"),
                      ("space", "jack et"), ("hash", "#jacket"), ("slash", "../../jacket"), ("empty", ""),
                      ("long", "j" * 100000), ("quote", 'jack"et\\'), ("unicode", "J\u00e4cket\u2028\u0085x")]:
        s = layered_scene((name, "core"))
        s["output"]["still"] = False
        sc["names/layer_%s.json" % tag] = json.dumps(s, indent=1)
    s = layered_scene(("jacket", "core"))
    s["output"]["still"] = False
    t = json.dumps(s, indent=1).replace('"jacket"', '"jack\\ud800et"')
    sc["names/layer_lone_surrogate.json"] = t
    t = json.dumps(s, indent=1).replace('"jacket"', '"jack\udcffet"')
    sc["names/layer_not_utf8.json"] = t
    s = layered_scene(("same", "same"))
    sc["names/layer_duplicate.json"] = json.dumps(s, indent=1)
    s = mesh_scene("@/meshes/ok.obj")
    s["structure"]["node"] = "no\nsuch\u0000node"
    sc["names/structure_node_nul.json"] = json.dumps(s, indent=1)
    # camera and image: an aspect that overflows the still's size, degenerate cameras
    s = base_scene()
    s["image"] = {"width": 1, "height": 16384}
    s["output"]["still"] = {"spp": 1, "width": 16384}
    sc["camera/aspect_overflow_still.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["image"] = {"width": 16384, "height": 16384}
    s["output"]["still"] = {"spp": 1}
    sc["camera/image_16384_square.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["image"] = {"width": 1, "height": 16384}
    sc["camera/aspect_1x16384.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["camera"]["position"] = [0, 0, 1e300]
    sc["camera/position_1e300.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["camera"]["position"] = [0, 0, 0]
    sc["camera/position_is_look_at.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["camera"]["up"] = [0, 0, 1]
    sc["camera/up_parallel_view.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["camera"]["up"] = [0, 0, 0]
    sc["camera/up_zero.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["camera"]["look_at"] = [1e-300, 0, 800 - 1e-300]
    sc["camera/look_at_epsilon.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["curve"]["box"] = [0, 0, 1e7, 1e7]
    s["curve"]["start"], s["curve"]["end"] = [0, 0], [1e7, 1e7]
    sc["camera/box_1e7.json"] = json.dumps(s, indent=1)
    s = base_scene()
    s["curve"]["depth"] = {"spacing": "log", "change": 1e9, "offset": 1e-300}
    sc["camera/depth_extreme.json"] = json.dumps(s, indent=1)
    # file references in scenes: every special kind in every role
    for kind in SPECIAL_KINDS:
        sc["refs/mesh_%s.json" % kind] = json.dumps(mesh_scene("@/special/%s.obj" % kind), indent=1)
        sc["refs/mesh_glb_%s.json" % kind] = json.dumps(mesh_scene("@/special/%s.glb" % kind), indent=1)
        sc["refs/volume_%s.json" % kind] = json.dumps(volume_scene("@/special/%s.nrrd" % kind), indent=1)
        s = volume_scene("@/volumes/ok.nrrd")
        s["structure"]["label_table"] = "@/special/%s.txt" % kind
        sc["refs/label_table_%s.json" % kind] = json.dumps(s, indent=1)
        s = volume_scene("@/volumes/ok.nrrd")
        s["structure"]["label_file"] = "@/special/%s.nrrd" % kind
        sc["refs/label_file_%s.json" % kind] = json.dumps(s, indent=1)
        s = volume_scene("@/volumes/ok.nrrd", block="context")
        s["context"]["volume"] = "@/special/%s.nii" % kind
        sc["refs/context_volume_%s.json" % kind] = json.dumps(s, indent=1)
        s = base_scene()
        s["context"] = {"mesh": "@/special/%s.ply" % kind}
        sc["refs/context_mesh_%s.json" % kind] = json.dumps(s, indent=1)
        s = base_scene()
        s["cross_section"] = {"image": "@/special/%s.png" % kind, "pixel_size": 0.2}
        s["sections"] = [{"source": "image", "length": 1}]
        sc["refs/cross_section_%s.json" % kind] = json.dumps(s, indent=1)
        sc["refs/sculpt_volume_%s.json" % kind] = json.dumps(sculpt_scene("@/special/%s.nrrd" % kind), indent=1)
        sc["refs/sculpt_grid_%s.json" % kind] = json.dumps(sculpt_scene(grid="@/special/%s.vdb" % kind), indent=1)
        sc["refs/mesh_gltf_buffer_%s.json" % kind] = json.dumps(
            mesh_scene("@/special/buffer_%s.gltf" % kind), indent=1)
    s = volume_scene("/etc/passwd")
    sc["refs/volume_etc_passwd.json"] = json.dumps(s, indent=1)
    s = mesh_scene("/etc/passwd")
    sc["refs/mesh_etc_passwd.json"] = json.dumps(s, indent=1)
    s = volume_scene("")
    sc["refs/volume_empty_path.json"] = json.dumps(s, indent=1)
    s = mesh_scene("")
    sc["refs/mesh_empty_path.json"] = json.dumps(s, indent=1)
    s = volume_scene("@/volumes/ok.nrrd")
    s["structure"]["label_file"] = "@/volumes/ok_float.nrrd"
    s["structure"]["labels"] = [1]
    s["structure"]["volume"] = "@/volumes/ok.nii"
    sc["refs/label_file_other_grid_ok.json"] = json.dumps(s, indent=1)
    # scene references to hostile files of each kind
    for mesh in ["mtllib_fifo.obj", "mtllib_passwd.obj", "map_kd_fifo.obj", "map_kd_zero.obj",
                 "coord_nan.obj", "coord_1e400.obj", "face_out_of_range.obj", "face_zero.obj",
                 "coord_nan_bin.ply", "list_count_4e9.ply", "no_end_header.ply", "truncated_bin.stl",
                 "coord_inf_bin.stl", "coord_nan.off", "face_two_vertices.off", "empty.obj"]:
        sc["refs/deform_mesh_%s.json" % mesh] = json.dumps(mesh_scene("@/meshes/" + mesh), indent=1)
    for g in ["count_huge.glb", "node_cycle.gltf", "normal_short.gltf", "mesh_index_oob.gltf",
              "glb_json_chunk_wrap.glb", "view_longer_than_buffer.gltf", "position_nan.gltf"]:
        sc["refs/deform_gltf_%s.json" % g] = json.dumps(mesh_scene("@/gltf/" + g), indent=1)
    for vol in ["sform_nan.nii", "claims_1500x1500x1000_float.nrrd", "data_dotdot_passwd.nhdr",
                "element_data_outside.mha", "truncated.nii.gz", "dims_lie.raw", "float_nan.nrrd",
                "origin_1e308.nrrd"]:
        sc["refs/run_volume_%s.json" % vol] = json.dumps(volume_scene("@/volumes/" + vol), indent=1)
    for lab in ["unclosed_quote.txt", "binary.txt", "nul_in_name.txt"]:
        s = volume_scene("@/volumes/ok.nrrd")
        s["structure"]["label_table"] = "@/labels/" + lab
        sc["refs/label_table_%s.json" % lab] = json.dumps(s, indent=1)
    for img in ["truncated.png", "ihdr_huge.png", "ihdr_2e9.png", "not_png.png", "empty.png", "one_colour.png",
                "ihdr_zero.png"]:
        s = base_scene()
        s["cross_section"] = {"image": "@/images/" + img, "pixel_size": 0.2}
        s["sections"] = [{"source": "image", "length": 1}]
        sc["refs/cross_section_%s.json" % img] = json.dumps(s, indent=1)
    for vdb in ["garbage.vdb", "empty.vdb", "magic_only.vdb"]:
        sc["refs/sculpt_grid_%s.json" % vdb] = json.dumps(sculpt_scene(grid="@/volumes/" + vdb), indent=1)
    # the 2CylinderEngine as a whole, no axis: the flow on a real asset
    sc["refs/engine_whole.json"] = json.dumps(
        mesh_scene("/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb", axis=False),
        indent=1)
    s = mesh_scene("@/meshes/ok.obj")
    s["structure"]["voxel_size"] = 1e-6
    s["deform"]["compare"] = True
    sc["refs/mesh_voxel_size_tiny.json"] = json.dumps(s, indent=1)
    s = volume_scene("@/volumes/ok.nrrd")
    s["structure"]["voxel_size"] = 1e-6
    sc["refs/volume_voxel_size_tiny.json"] = json.dumps(s, indent=1)
    s = volume_scene("@/volumes/ok.nrrd")
    s["structure"]["labels"] = [99]
    sc["refs/volume_empty_mask.json"] = json.dumps(s, indent=1)
    s = volume_scene("@/volumes/ok.nrrd")
    s["structure"]["labels"] = ["nosuchname"]
    sc["refs/volume_label_name_without_table.json"] = json.dumps(s, indent=1)
    s = sculpt_scene()
    s["sculpt"]["strokes"][0]["radius_px"] = 1e5
    s["sculpt"]["strokes"][0]["depth"] = 1e9
    sc["refs/sculpt_stroke_huge.json"] = json.dumps(s, indent=1)
    s = sculpt_scene()
    s["sculpt"]["radius"] = 1e6
    sc["refs/sculpt_radius_huge.json"] = json.dumps(s, indent=1)
    s = sculpt_scene()
    s["sculpt"]["strokes"] = []
    sc["refs/sculpt_no_strokes.json"] = json.dumps(s, indent=1)
    return sc


# ---------------------------------------------------------------------------------------------
# files just outside volumes/: what a detached header must not reach

OUTSIDE = {"outside.raw": None, "outside.mhd": None}


def main(argv):
    if len(argv) != 2 or argv[1].startswith("-"):
        sys.stderr.write("usage: make_corpus.py OUTDIR\n")
        return 2
    root = os.path.abspath(argv[1])
    os.makedirs(root, exist_ok=True)
    make_special(root)
    MESHES.clear(), MESHES.update(build_meshes())
    GLTFS.clear(), GLTFS.update(build_gltfs())
    VOLUMES.clear(), VOLUMES.update(build_volumes())
    build_images()
    SCENES.clear(), SCENES.update(build_scenes())
    for name, data in MESHES.items():
        write(root, "meshes/" + name, data)
    for name, data in GLTFS.items():
        write(root, "gltf/" + name, data)
    for name, data in special_gltf_refs().items():
        write(root, "special/" + name, data)
    # raw sidecars whose data file is a special file, and a sidecar that is itself one
    for kind in SPECIAL_KINDS:
        write(root, "special/rawdata_%s.json" % kind,
              json.dumps({"dims": [N, N, N], "type": "uint8", "data": kind + ".raw"}))
        write(root, "special/%s.raw.json" % kind, json.dumps({"dims": [N, N, N], "type": "uint8"}))
        write(root, "special/nhdr_%s.nhdr" % kind,
              nrrd({"data file": kind + ".raw"}, b"", body=b""))
        write(root, "special/mhd_%s.mhd" % kind, mha({"ElementDataFile": kind + ".raw"}, b"", local=False))
    write(root, "special/sidecar_zero.raw", label_voxels())
    link = os.path.join(root, "special", "sidecar_zero.raw.json")
    if os.path.lexists(link):
        os.remove(link)
    os.symlink("/dev/zero", link)
    write(root, "special/sidecar_fifo.raw", label_voxels())
    fifo = os.path.join(root, "special", "sidecar_fifo.raw.json")
    if os.path.lexists(fifo):
        os.remove(fifo)
    os.mkfifo(fifo)
    for name, data in VOLUMES.items():
        write(root, "volumes/" + name, data)
    for name, data in LABELS.items():
        write(root, "labels/" + name, data)
    for name, data in IMAGES.items():
        write(root, "images/" + name, data)
    for name, data in SCENES.items():
        # "@/x" in a scene is the corpus's x, relative to the scene file
        prefix = "../" * (name.count("/") + 1)
        write(root, "scenes/" + name, data.replace('"@/', '"' + prefix))
    write(root, "outside.raw", label_voxels())
    write(root, "outside.mhd", mha({"ElementDataFile": "outside.raw"}, b"", local=False))
    with open(os.path.join(root, "CORPUS_STAMP"), "w") as f:
        f.write(corpus_stamp())
    return 0


def corpus_stamp():
    """What CORPUS_STAMP holds: a digest of this script, so that a corpus made by another version is remade."""
    import hashlib
    with open(os.path.abspath(__file__), "rb") as f:
        return "serpentine hostile corpus " + hashlib.sha1(f.read()).hexdigest() + "\n"


def ensure_tables():
    """Fills the variant tables without writing anything (for cases.py)."""
    if not MESHES:
        MESHES.update(build_meshes())
        GLTFS.update(build_gltfs())
        VOLUMES.update(build_volumes())
        build_images()
        SCENES.update(build_scenes())


if __name__ == "__main__":
    sys.exit(main(sys.argv))

# SPDX-License-Identifier: GPL-3.0-or-later
"""The hostile-input cases: what to run on the corpus (make_corpus.py) and what must come out.

Each case is a dict:

    name      unique, "group/what"
    argv      the program's arguments; placeholders {c} the corpus directory, {o} the case's fresh
              output directory, {s} the samples directory, {a} assimp's glTF2 test models
    code      the exit code expected: 2 (bad input, the default), 0, or a tuple of the codes allowed
              ((0, 2): "may be read or refused, but must not crash, hang or fail internally";
              (1, 2): "must fail", for output that cannot be written)
    expect    a substring (or a list of alternatives) the error line must contain, usually the name
              of the offending file or the field; None: any message
    timeout   seconds before SIGKILL (default: the runner's --timeout, 30)
    max_time  seconds the command may take to answer (a time limit honoured), checked after it ends
    slow      True: skipped by --skip-slow
    prep      for output cases: what the output directory holds before the run, a list of
              ("dir", rel) and ("file", rel, text) and ("symlink", rel, target); the check is then
              "the directory is as it was" instead of "the directory is empty"
    check     "obj_safe": when it exits 0, the OBJ/MTL it wrote must have no injected lines
    needs     "assimp": skipped when /usr/share/assimp/models/glTF2 is not there
    allow_stray  True: other lines on stderr are expected (the usage text after no command)

Every case, whatever its code, must also: not die of a signal, not exceed its time limit, write
nothing into the working directory or TMPDIR, leave no `*.tmp-*` file beside its inputs, and
(on failure) print exactly one `serpentine: error: ` line, last, that is not `internal:`.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_corpus as mc  # noqa: E402

ASSIMP = "/usr/share/assimp/models/glTF2"

CASES = []
_names = set()


def case(name, argv, code=2, expect=None, timeout=None, max_time=None, slow=False, prep=None, check=None,
         needs=None, allow_stray=False):
    assert name not in _names, name
    _names.add(name)
    CASES.append({"name": name, "argv": list(argv), "code": code, "expect": expect, "timeout": timeout,
                  "max_time": max_time, "slow": slow, "prep": prep, "check": check, "needs": needs,
                  "allow_stray": allow_stray})


MISSING_DATA = {"data_missing.json": "no_such.raw", "data_missing.nhdr": "no_such_data.raw",
                "element_data_missing.mhd": "no_such.raw"}
MAY = (0, 2)        # may be read or refused
MUST_FAIL = (1, 2)  # output that cannot be written: 2 or the I/O failure's 1, never a crash
RENDER_SMALL = ["--width", "64", "--height", "48", "--spp", "1"]
QUICK = 10          # seconds: a refusal is instant, a FIFO that blocks must not cost 30 s


def build():
    mc.ensure_tables()
    K = mc.SPECIAL_KINDS

    # ---- special files in every role ---------------------------------------------------------
    for k in K:
        sp = "{c}/special/" + k
        t = QUICK
        case("special/scene/curve/%s" % k, ["curve", sp + ".json", "-o", "{o}"], expect=k + ".json", timeout=t)
        case("special/scene/run/%s" % k, ["run", sp + ".json", "-o", "{o}", "--no-still"], expect=k + ".json",
             timeout=t)
        case("special/scene/sculpt/%s" % k, ["sculpt", sp + ".json", "-o", "{o}"], expect=k + ".json", timeout=t)
        case("special/scene/tube/%s" % k, ["tube", sp + ".json", "-o", "{o}/t.glb"], expect=k + ".json", timeout=t)
        for ext in [".obj", ".ply", ".stl", ".glb", ".gltf"]:
            case("special/mesh/skeleton/%s%s" % (k, ext), ["skeleton", sp + ext, "-o", "{o}"], expect=k + ext,
                 timeout=t)
        for ext in [".glb", ".gltf"]:
            case("special/mesh/render/%s%s" % (k, ext), ["render", sp + ext, "-o", "{o}/x.png"] + RENDER_SMALL,
                 expect=k + ext, timeout=t)
        case("special/mesh/deform/%s.obj" % k, ["deform", "{c}/scenes/refs/mesh_%s.json" % k, "-o", "{o}",
                                                "--no-still"], expect=k + ".obj", timeout=t)
        case("special/mesh/deform/%s.glb" % k, ["deform", "{c}/scenes/refs/mesh_glb_%s.json" % k, "-o", "{o}",
                                                "--no-still"], expect=k + ".glb", timeout=t)
        case("special/mesh/run_context/%s.ply" % k, ["run", "{c}/scenes/refs/context_mesh_%s.json" % k, "-o",
                                                     "{o}", "--no-still"], expect=k + ".ply", timeout=t)
        for ext in [".nrrd", ".nii", ".nii.gz", ".mha", ".vdb", ".raw"]:
            case("special/volume/info/%s%s" % (k, ext), ["volume", "info", sp + ext], expect=k + ext, timeout=t)
        case("special/volume/mesh/%s.nrrd" % k, ["volume", "mesh", sp + ".nrrd", "--labels", "1", "-o",
                                                 "{o}/m.obj"], expect=k + ".nrrd", timeout=t)
        case("special/volume/skeleton/%s.nii" % k, ["skeleton", sp + ".nii", "--labels", "1", "-o", "{o}"],
             expect=k + ".nii", timeout=t)
        case("special/volume/run/%s.nrrd" % k, ["run", "{c}/scenes/refs/volume_%s.json" % k, "-o", "{o}",
                                                "--no-still"], expect=k + ".nrrd", timeout=t)
        case("special/volume/run_context/%s.nii" % k, ["run", "{c}/scenes/refs/context_volume_%s.json" % k,
                                                       "-o", "{o}", "--no-still"], expect=k + ".nii", timeout=t)
        case("special/volume/sculpt/%s.nrrd" % k, ["sculpt", "{c}/scenes/refs/sculpt_volume_%s.json" % k, "-o",
                                                   "{o}"], expect=k + ".nrrd", timeout=t)
        case("special/volume/sculpt_grid/%s.vdb" % k, ["sculpt", "{c}/scenes/refs/sculpt_grid_%s.json" % k,
                                                       "-o", "{o}"], expect=k + ".vdb", timeout=t)
        case("special/label_file/info/%s.nrrd" % k, ["volume", "info", "{c}/volumes/ok.nrrd", "--label-file",
                                                     sp + ".nrrd"], expect=k + ".nrrd", timeout=t)
        case("special/label_file/run/%s.nrrd" % k, ["run", "{c}/scenes/refs/label_file_%s.json" % k, "-o", "{o}",
                                                    "--no-still"], expect=k + ".nrrd", timeout=t)
        case("special/label_table/info/%s.txt" % k, ["volume", "info", "{c}/volumes/ok.nrrd", "--label-table",
                                                     sp + ".txt"], expect=k + ".txt", timeout=t)
        case("special/label_table/mesh/%s.txt" % k, ["volume", "mesh", "{c}/volumes/ok.nrrd", "--labels", "1",
                                                     "--label-table", sp + ".txt", "-o", "{o}/m.obj"],
             expect=k + ".txt", timeout=t)
        case("special/label_table/run/%s.txt" % k, ["run", "{c}/scenes/refs/label_table_%s.json" % k, "-o", "{o}",
                                                    "--no-still"], expect=k + ".txt", timeout=t)
        case("special/gltf_buffer/render/%s.bin" % k, ["render", "{c}/special/buffer_%s.gltf" % k, "-o",
                                                       "{o}/x.png"] + RENDER_SMALL,
             expect=["buffer_%s.gltf" % k, k + ".bin"], timeout=t)
        case("special/gltf_buffer/skeleton/%s.bin" % k, ["skeleton", "{c}/special/buffer_%s.gltf" % k, "-o",
                                                         "{o}"], expect=["buffer_%s.gltf" % k, k + ".bin"], timeout=t)
        case("special/gltf_buffer/deform/%s.bin" % k, ["deform", "{c}/scenes/refs/mesh_gltf_buffer_%s.json" % k,
                                                       "-o", "{o}", "--no-still"],
             expect=["buffer_%s.gltf" % k, k + ".bin"], timeout=t)
        # an image a glTF names: a missing or unreadable texture may be dropped with a warning
        case("special/gltf_image/render/%s.png" % k, ["render", "{c}/special/image_%s.gltf" % k, "-o",
                                                      "{o}/x.png"] + RENDER_SMALL, code=MAY, expect=["image_%s.gltf" % k, k + ".png"], timeout=t)
        case("special/raw_data/sidecar_data/%s.raw" % k, ["volume", "info", "{c}/special/rawdata_%s.json" % k],
             expect=["rawdata_%s.json" % k, k + ".raw"], timeout=t)
        case("special/raw_data/nhdr_data/%s.raw" % k, ["volume", "info", "{c}/special/nhdr_%s.nhdr" % k],
             expect=["nhdr_%s.nhdr" % k, k + ".raw"], timeout=t)
        case("special/raw_data/mhd_data/%s.raw" % k, ["volume", "info", "{c}/special/mhd_%s.mhd" % k],
             expect=["mhd_%s.mhd" % k, k + ".raw"], timeout=t)
        case("special/image/run/%s.png" % k, ["run", "{c}/scenes/refs/cross_section_%s.json" % k, "-o", "{o}",
                                              "--no-still"], expect=k + ".png", timeout=t)
    case("special/raw_sidecar_is_dev_zero", ["volume", "info", "{c}/special/sidecar_zero.raw"],
         expect="sidecar_zero.raw", timeout=QUICK)
    case("special/raw_sidecar_is_fifo", ["volume", "info", "{c}/special/sidecar_fifo.raw"],
         expect="sidecar_fifo.raw", timeout=QUICK)
    for dev in ["/dev/zero", "/dev/urandom", "/dev/null", "/dev/stdin", "/proc/self/status"]:
        tag = dev.strip("/").replace("/", "_")
        case("special/direct/curve_%s" % tag, ["curve", dev, "-o", "{o}"], expect=dev, timeout=QUICK)
        case("special/direct/volume_info_%s" % tag, ["volume", "info", dev], expect=dev, timeout=QUICK)
        case("special/direct/skeleton_%s" % tag, ["skeleton", dev, "--labels", "1", "-o", "{o}"], expect=dev,
             timeout=QUICK)
        case("special/direct/render_%s" % tag, ["render", dev, "-o", "{o}/x.png"], expect=dev, timeout=QUICK)
    case("special/direct/volume_info_etc", ["volume", "info", "/etc"], expect="/etc", timeout=QUICK)
    case("special/direct/volume_info_root", ["volume", "info", "/"], timeout=QUICK)

    # ---- meshes ------------------------------------------------------------------------------
    for name in sorted(mc.MESHES):
        if name.endswith(".mtl"):
            continue
        argv = ["skeleton", "{c}/meshes/" + name, "-o", "{o}"]
        if name.startswith("ok"):
            case("mesh/skeleton/" + name, argv, code=0, timeout=60)
        elif name.startswith(("mtllib_", "map_kd_")):
            # skeleton reads geometry only; deform reads the materials
            case("mesh/deform/" + name, ["deform", "{c}/scenes/refs/deform_mesh_%s.json" % name, "-o", "{o}",
                                         "--no-still"], code=MAY, timeout=QUICK)
        else:
            case("mesh/skeleton/" + name, argv, expect=name)
    # render reads every mesh format through the asset reader (deform's), not CGAL's soup (skeleton's)
    for name in sorted(mc.MESHES):
        if name.endswith(".mtl"):
            continue
        code = 0 if name.startswith("ok") else MAY if name.startswith(("mtllib_", "map_kd_", "degenerate")) else 2
        case("mesh/render/" + name, ["render", "{c}/meshes/" + name, "-o", "{o}/x.png"] + RENDER_SMALL, code=code,
             expect=name if code == 2 else None, timeout=QUICK if code == MAY else None)
    for name in sorted(mc.SCENES):
        if name.startswith("refs/deform_mesh_"):
            mesh = name[len("refs/deform_mesh_"):-len(".json")]
            if not mesh.startswith(("mtllib_", "map_kd_")):
                case("mesh/deform/" + mesh, ["deform", "{c}/scenes/" + name, "-o", "{o}", "--no-still"],
                     expect=mesh)
    case("mesh/deform/ok.obj", ["deform", "{c}/scenes/ok_mesh.json", "-o", "{o}", "--no-still"], code=0,
         timeout=60)

    # ---- glTF ----------------------------------------------------------------------------------
    lenient = {  # Khronos-invalid, but a reader may ignore the field: read or refused, never a crash
        "material_oob", "node_scale_zero", "node_matrix_short", "node_matrix_singular", "position_uint",
        "normal_ubyte", "deep_extras", "node_chain_deep", "indices_vec3", "not_utf8",
    }
    skeleton_too = {"count_huge", "normal_short", "texcoord_short", "accessor_byteoffset_huge",
                    "view_longer_than_buffer", "mesh_index_oob", "node_cycle", "node_self_child", "position_nan",
                    "index_value_oob", "deep_extras", "node_chain_deep", "glb_json_chunk_wrap",
                    "glb_bin_chunk_wrap", "glb_total_short", "view_byteoffset_huge", "count_u64_max"}
    for name in sorted(mc.GLTFS):
        stem = name.rsplit(".", 1)[0]
        code = 0 if stem == "ok" else MAY if stem in lenient else 2
        expect = None if code == 0 else name
        small = [] if stem.startswith("camera_aspect") else RENDER_SMALL
        case("gltf/render/" + name, ["render", "{c}/gltf/" + name, "-o", "{o}/x.png"] + (small or ["--spp", "1"]),
             code=code, expect=expect, timeout=QUICK if stem == "node_chain_deep" else None)
        if stem in skeleton_too or stem == "ok":
            case("gltf/skeleton/" + name, ["skeleton", "{c}/gltf/" + name, "-o", "{o}"], code=code,
                 expect=expect, timeout=60 if code == 0 else QUICK if stem == "node_chain_deep" else None)
    for name in sorted(mc.SCENES):
        if name.startswith("refs/deform_gltf_"):
            g = name[len("refs/deform_gltf_"):-len(".json")]
            case("gltf/deform/" + g, ["deform", "{c}/scenes/" + name, "-o", "{o}", "--no-still"], expect=g)

    # assimp's test models (Debian's assimp-testmodels)
    A = "{a}/"
    for bad in ["badArray", "badExtension", "badNumber", "badObject", "badString", "badUint"]:
        f = A + "wrongTypes/%s.gltf" % bad
        case("assimp/render/wrongTypes/%s" % bad, ["render", f, "-o", "{o}/x.png"] + RENDER_SMALL,
             expect=bad + ".gltf", needs="assimp")
    for rel in ["IncorrectVertexArrays/Cube.gltf", "issue_3269/texcoord_crash.gltf", "RecursiveNodes/RecursiveNodes.gltf",
                "SchemaFailures/sceneWrongType.gltf", "IndexOutOfRange/IndexOutOfRange.gltf",
                "IndexOutOfRange/AllIndicesOutOfRange.gltf", "MissingBin/BoxTextured.gltf",
                "BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "TestNoRootNode/NoScene.gltf",
                "TestNoRootNode/SceneWithoutNodes.gltf"]:
        base = os.path.basename(rel)
        # texcoord_crash (assimp issue 3269) crashed assimp; a primitive has TEXCOORD_1 and no TEXCOORD_0 under
        # a texture on set 0: refusing it or rendering it without the texture are both fine, a crash is not
        code = MAY if rel.startswith("issue_3269") else 2
        case("assimp/render/" + rel, ["render", A + rel, "-o", "{o}/x.png"] + RENDER_SMALL, code=code,
             expect=base if code == 2 else None, needs="assimp")
        if rel.startswith(("IncorrectVertexArrays", "issue_3269", "RecursiveNodes")):  # the reader is render's
            case("assimp/skeleton/" + rel, ["skeleton", A + rel, "-o", "{o}"], code=code,
                 expect=base if code == 2 else None, needs="assimp")
    case("assimp/render/BoxBadNormals-glTF-Binary/BoxBadNormals.glb",
         ["render", A + "BoxBadNormals-glTF-Binary/BoxBadNormals.glb", "-o", "{o}/x.png"] + RENDER_SMALL,
         code=MAY, needs="assimp")
    for rel in ["BoxTextured-glTF/BoxTextured.gltf", "BoxTextured-glTF-Binary/BoxTextured.glb",
                "BoxTextured-glTF-Embedded/BoxTextured.gltf", "2CylinderEngine-glTF-Binary/2CylinderEngine.glb"]:
        case("assimp/render_valid/" + rel, ["render", A + rel, "-o", "{o}/x.png"] + RENDER_SMALL, code=0,
             needs="assimp")
    case("assimp/deform/2CylinderEngine_whole", ["deform", "{c}/scenes/refs/engine_whole.json", "-o", "{o}",
                                                 "--no-still"], code=MAY, timeout=180, slow=True, needs="assimp")
    case("assimp/deform/mesh_engine_rod_sample", ["deform", "{s}/mesh_engine_rod.json", "-o", "{o}", "--no-still"],
         code=MAY, timeout=180, slow=True, needs="assimp")
    case("assimp/skeleton/2CylinderEngine", ["skeleton", A + "2CylinderEngine-glTF-Binary/2CylinderEngine.glb",
                                             "-o", "{o}", "--time-limit", "20"], code=MAY, timeout=120, slow=True,
         needs="assimp")

    # ---- volumes -------------------------------------------------------------------------------
    valid = {"ok.nrrd", "sculpt_cube.nrrd", "ok_float.nrrd", "ok.nii", "ok.nii.gz", "ok.mha", "ok.inr", "ok.raw", "ok_detached.nhdr",
             "ok_detached.mhd"}
    may = {  # a reader may take these as they are (NIfTI's own rules), or refuse them
        "dimension_4.nrrd", "header_size_huge.mha", "sizeof_hdr_wrong.nii",
        "scl_slope_nan.nii", "scl_slope_inf.nii", "magic_wrong.nii", "compressed_bomb.mha", "directions_tiny.nrrd",
        "sform_1e38.nii", "qform_quatern_huge.nii",
    }
    for name in sorted(mc.VOLUMES):
        if name.endswith(".raw.json"):
            continue  # the sidecar of X.raw: the case opens X.raw
        if name.endswith(".raw") and (name[:-4] + ".raw.json") not in mc.VOLUMES and name != "ok.raw":
            continue
        if name == "ok.raw" and "ok.raw.json" not in mc.VOLUMES:
            continue
        if "/" in name:
            if name.endswith(".keep"):
                name = name.split("/")[0]
            elif name.endswith("slice2.dcm"):
                continue
            else:
                name = name.split("/")[0]
        path = "{c}/volumes/" + name
        code = 0 if name in valid else MAY if name in may else 2
        expect = None if code == 0 else name
        if name in MISSING_DATA:  # naming the data file that is not there is as good
            expect = [name, MISSING_DATA[name]]
        case("volume/info/" + name, ["volume", "info", path], code=code, expect=expect)
        # A valid volume of zeros (compressed_bomb.mha): read whole, then nothing in the range to mesh.
        mesh_expect = "no voxel selected" if name == "compressed_bomb.mha" else expect
        case("volume/mesh/" + name, ["volume", "mesh", path, "--range", "0.5,1e6", "-o", "{o}/m.obj"], code=code,
             expect=mesh_expect)
    for name in ["origin_1e308.nrrd", "sform_nan.nii", "directions_1e308.nrrd", "offset_1e308.mha",
                 "qform_pixdim_zero.nii", "ok.nrrd"]:
        case("volume/skeleton/" + name, ["skeleton", "{c}/volumes/" + name, "--labels", "1", "-o", "{o}"],
             code=0 if name == "ok.nrrd" else 2, expect=None if name == "ok.nrrd" else name, timeout=60)
    for name in sorted(mc.SCENES):
        if name.startswith("refs/run_volume_"):
            vol = name[len("refs/run_volume_"):-len(".json")]
            case("volume/run/" + vol, ["run", "{c}/scenes/" + name, "-o", "{o}", "--no-still"], expect=vol)
    case("volume/run/ok", ["run", "{c}/scenes/ok_volume.json", "-o", "{o}", "--no-still"], code=0, timeout=60)
    case("volume/run/label_file_other_grid", ["run", "{c}/scenes/refs/label_file_other_grid_ok.json", "-o", "{o}",
                                              "--no-still"], code=MAY)
    case("volume/run/voxel_size_tiny", ["run", "{c}/scenes/refs/volume_voxel_size_tiny.json", "-o", "{o}",
                                        "--no-still"], expect="voxel_size")
    case("volume/run/empty_mask", ["run", "{c}/scenes/refs/volume_empty_mask.json", "-o", "{o}", "--no-still"])
    case("volume/run/label_name_without_table", ["run", "{c}/scenes/refs/volume_label_name_without_table.json",
                                                 "-o", "{o}", "--no-still"])
    case("mesh/deform/voxel_size_tiny", ["deform", "{c}/scenes/refs/mesh_voxel_size_tiny.json", "-o", "{o}",
                                         "--no-still"], expect="voxel_size")

    # ---- label tables --------------------------------------------------------------------------
    for name in sorted(mc.LABELS):
        code = 0 if name == "ok.txt" else MAY if name in ("newline_name.txt", "nul_in_name.txt",
                                                          "long_line.txt") else 2
        case("labels/info/" + name, ["volume", "info", "{c}/volumes/ok.nrrd", "--label-table",
                                     "{c}/labels/" + name], code=code, expect=None if code == 0 else name)
    for name in sorted(mc.SCENES):
        if name.startswith("refs/label_table_") and name.endswith(".txt.json"):
            lab = name[len("refs/label_table_"):-len(".json")]
            case("labels/run/" + lab, ["run", "{c}/scenes/" + name, "-o", "{o}", "--no-still"],
                 code=MAY if lab == "nul_in_name.txt" else 2, expect=lab)

    # ---- images (cross sections) ---------------------------------------------------------------
    for name in sorted(mc.SCENES):
        if name.startswith("refs/cross_section_") and name.endswith(".png.json"):
            img = name[len("refs/cross_section_"):-len(".json")]
            case("image/run/" + img, ["run", "{c}/scenes/" + name, "-o", "{o}", "--no-still"], expect=img)

    # ---- sculpt ---------------------------------------------------------------------------------
    for vdb in ["garbage.vdb", "empty.vdb", "magic_only.vdb"]:
        case("sculpt/grid/" + vdb, ["sculpt", "{c}/scenes/refs/sculpt_grid_%s.json" % vdb, "-o", "{o}"],
             expect=vdb)
    case("sculpt/stroke_huge", ["sculpt", "{c}/scenes/refs/sculpt_stroke_huge.json", "-o", "{o}"], code=MAY)
    case("sculpt/radius_huge", ["sculpt", "{c}/scenes/refs/sculpt_radius_huge.json", "-o", "{o}"], code=MAY)
    case("sculpt/no_strokes", ["sculpt", "{c}/scenes/refs/sculpt_no_strokes.json", "-o", "{o}"],
         expect="strokes")
    case("sculpt/no_sculpt_block", ["sculpt", "{c}/scenes/ok.json", "-o", "{o}"], expect="sculpt")
    case("sculpt/ok", ["sculpt", "{c}/scenes/ok_sculpt.json", "-o", "{o}", "--spp", "1"], code=0, timeout=60)

    # ---- scene JSON -----------------------------------------------------------------------------
    for fname, path, value, setup in mc.WRONG_TYPE_FIELDS:
        field = fname
        for suffix in (".len2", ".elem", ".float", ".bad"):
            if field.endswith(suffix):
                field = field[: -len(suffix)]
        field = field.replace("[]", "[0]")
        if fname == "unknown_top_key":
            field = "colour"
        elif fname == "unknown_nested_key":
            field = "camera.zoom"
        case("scene/wrong_type/" + fname, ["curve", "{c}/scenes/wrong_type/%s.json" % fname, "-o", "{o}"],
             expect=field)
    for fname, path in mc.NAN_LIKE_FIELDS:
        stem = fname.replace("[", ".").replace("]", "")
        field = fname.replace("[]", "[0]").split("[")[0] if "[]" not in fname else fname.replace("[]", "[0]")
        for tag, _ in mc.NAN_LIKE_VALUES:
            f = "%s__%s.json" % (stem, tag)
            # 1e400 does not parse as a double: the JSON reader's own message, naming the file
            exp = [field, f] if "1e400" in tag else field
            case("scene/nan_like/%s__%s" % (stem, tag), ["curve", "{c}/scenes/nan_like/" + f, "-o", "{o}"],
                 expect=exp)
    for f in ["literal_NaN", "literal_Infinity", "literal_nan_lower", "number_429491e308672961", "integer_huge",
              "integer_u64", "integer_i64_min"]:
        case("scene/nan_like/" + f, ["curve", "{c}/scenes/nan_like/%s.json" % f, "-o", "{o}"], expect=f + ".json")
    for f in ["integer_as_float", "integer_exp"]:
        case("scene/nan_like/" + f, ["curve", "{c}/scenes/nan_like/%s.json" % f, "-o", "{o}"], code=MAY)
    for name in sorted(mc.SCENES):
        if name.startswith("top/"):
            stem = name[4:-5]
            code = MAY if stem in ("bom", "duplicate_key") else 2
            case("scene/top/" + stem, ["curve", "{c}/scenes/" + name, "-o", "{o}"], code=code,
                 expect=None if code != 2 else os.path.basename(name))
    # grids
    for rows, cols in [(65, 2), (999999, 2), (64, 64), (10, 10), (0, 3), (-1, 3), (2, 2147483648)]:
        case("scene/grid/%sx%s" % (rows, cols), ["curve", "{c}/scenes/grid/grid_%sx%s.json" % (rows, cols), "-o",
                                                 "{o}"], expect="curve.grid")
    case("scene/grid/9x64_no_time_limit", ["curve", "{c}/scenes/grid/grid_9x64_no_limit.json", "-o", "{o}"],
         code=MAY, timeout=120, slow=True)
    case("scene/grid/all_excluded", ["curve", "{c}/scenes/grid/all_excluded.json", "-o", "{o}"])
    case("scene/grid/exclude_outside", ["curve", "{c}/scenes/grid/exclude_outside.json", "-o", "{o}"],
         expect="curve.exclude")
    case("scene/grid/exclude_repeated_100000", ["curve", "{c}/scenes/grid/exclude_repeated.json", "-o", "{o}"],
         code=MAY, max_time=10)
    case("scene/grid/sections_257", ["curve", "{c}/scenes/grid/sections_257.json", "-o", "{o}"],
         expect="sections")
    case("scene/grid/sections_256_tube", ["tube", "{c}/scenes/grid/sections_256.json", "-o", "{o}/t.glb"],
         code=MAY)
    case("scene/grid/section_length_tiny_tube", ["tube", "{c}/scenes/grid/section_length_tiny.json", "-o",
                                                 "{o}/t.glb"], code=MAY)
    case("scene/grid/section_radius_1e9_tube", ["tube", "{c}/scenes/grid/section_radius_1e9.json", "-o",
                                                "{o}/t.glb"], code=MAY)
    # names: refused, or written so that no line is injected into the OBJ/MTL
    for name in sorted(mc.SCENES):
        if name.startswith("names/layer_"):
            stem = name[len("names/"):-5]
            code = 2 if stem in ("layer_duplicate", "layer_lone_surrogate", "layer_not_utf8") else MAY
            case("scene/names/" + stem, ["run", "{c}/scenes/" + name, "-o", "{o}", "--no-still"], code=code,
                 check="obj_safe")
    case("scene/names/structure_node_nul", ["deform", "{c}/scenes/names/structure_node_nul.json", "-o", "{o}",
                                            "--no-still"], expect="structure.node")
    # cameras and image sizes
    case("scene/camera/aspect_overflow_still", ["run", "{c}/scenes/camera/aspect_overflow_still.json", "-o",
                                                "{o}"], expect="aspect_overflow_still.json")
    case("scene/camera/aspect_1x16384_width_16384", ["run", "{c}/scenes/camera/aspect_1x16384.json", "-o", "{o}",
                                                     "--width", "16384"], expect=["aspect_1x16384.json", "--width"])
    case("scene/camera/image_16384_square", ["run", "{c}/scenes/camera/image_16384_square.json", "-o", "{o}"],
         code=MAY, timeout=120, slow=True)
    for stem in ["position_1e300", "position_is_look_at", "up_parallel_view", "up_zero"]:
        case("scene/camera/" + stem, ["run", "{c}/scenes/camera/%s.json" % stem, "-o", "{o}", "--no-still"],
             expect="camera")
    for stem in ["look_at_epsilon", "box_1e7", "depth_extreme"]:
        case("scene/camera/" + stem, ["run", "{c}/scenes/camera/%s.json" % stem, "-o", "{o}", "--no-still"],
             code=MAY)
    # scene references to files that are not there or not files
    for stem, cmd in [("volume_etc_passwd", "run"), ("mesh_etc_passwd", "deform"), ("volume_empty_path", "run"),
                      ("mesh_empty_path", "deform")]:
        case("scene/refs/" + stem, [cmd, "{c}/scenes/refs/%s.json" % stem, "-o", "{o}", "--no-still"])
    case("scene/ok/curve", ["curve", "{c}/scenes/ok.json", "-o", "{o}"], code=0)
    case("scene/ok/run", ["run", "{c}/scenes/ok.json", "-o", "{o}"], code=0, timeout=60)
    case("scene/ok/run_layers", ["run", "{c}/scenes/ok_layers.json", "-o", "{o}", "--no-still"], code=0,
         check="obj_safe")

    # ---- the command line ------------------------------------------------------------------------
    P = ["path", "--grid", "3x4", "--start", "0,0", "--end", "2,3"]
    for v in ["nan", "inf", "-1", "-nan", "1e400", "abc", ""]:
        case("cli/path/time_limit_%s" % (v or "empty"), P + ["--time-limit", v], expect="--time-limit")
    case("cli/path/time_limit_1e308", ["path", "--grid", "7x7", "--start", "0,0", "--end", "0,6", "--time-limit",
                                       "1e308"], code=MAY, max_time=10)
    case("cli/path/grid_999999x2", ["path", "--grid", "999999x2", "--start", "0,0", "--end", "0,1"],
         expect="--grid")
    case("cli/path/grid_2x999999", ["path", "--grid", "2x999999", "--start", "0,0", "--end", "1,0"],
         expect="--grid")
    case("cli/path/grid_1e5x2", ["path", "--grid", "1e5x2", "--start", "0,0", "--end", "0,1"], expect="--grid")
    case("cli/path/grid_nan", ["path", "--grid", "nanx3", "--start", "0,0", "--end", "0,1"], expect="--grid")
    case("cli/path/grid_0x3", ["path", "--grid", "0x3", "--start", "0,0", "--end", "0,1"], expect="--grid")
    case("cli/path/grid_10x10", ["path", "--grid", "10x10", "--start", "0,0", "--end", "9,9"], expect="--grid")
    case("cli/path/grid_9x64_time_limit_5", ["path", "--grid", "9x64", "--start", "0,0", "--end", "8,63",
                                             "--time-limit", "5"], code=MAY, timeout=30, max_time=12)
    case("cli/path/start_is_end", ["path", "--grid", "3x4", "--start", "0,0", "--end", "0,0"])
    case("cli/path/start_outside", ["path", "--grid", "3x4", "--start", "5,5", "--end", "2,3"], expect="--start")
    case("cli/path/start_huge", ["path", "--grid", "3x4", "--start", "2147483648,0", "--end", "2,3"],
         expect="--start")
    case("cli/path/start_excluded", P + ["--exclude", "0,0"])
    case("cli/path/box_nan", P + ["--box", "nan,0,100,100"], expect="--box")
    case("cli/path/box_inverted", P + ["--box", "100,100,0,0"], expect="--box")
    case("cli/path/box_1e308", P + ["--box", "0,0,1e308,1e308"], code=MAY)
    case("cli/path/ok", P + ["--json"], code=0)

    R = ["render", "{c}/gltf/ok.glb", "-o", "{o}/x.png"]
    for opt, vals in [("--fov", ["nan", "0", "180", "-1", "1e308", "inf"]),
                      ("--width", ["0", "-5", "2147483648", "nan", "1e9"]),
                      ("--height", ["0", "nan", "-1"]),
                      ("--spp", ["0", "-1", "nan", "2147483647"]),
                      ("--seed", ["-1", "nan", "18446744073709551616"]),
                      ("--background", ["#zzzzzz", "", "red", "#12345"]),
                      ("--eye", ["nan,0,0", "1,2", "inf,0,0"]),
                      ("--look-at", ["nan,0,0", "0,0,0,0"]),
                      ("--outline", ["nan", "-1", "1e9"]),
                      ("--crease", ["nan", "-1"]),
                      ("--depth-cue", ["2", "nan"]),
                      ("--ground", ["nan", "-0.5"]),
                      ("--ao", ["nan", "-1", "inf"])]:
        for v in vals:
            extra = [] if opt in ("--width", "--height") else RENDER_SMALL
            if opt == "--spp":
                extra = ["--width", "16", "--height", "16"]
            case("cli/render%s_%s" % (opt, v or "empty"), R + extra + [opt, v], expect=opt, max_time=10)
    case("cli/render/width_height_100000", R + ["--width", "100000", "--height", "100000"], expect="--width")
    case("cli/render/eye_is_look_at", R + RENDER_SMALL + ["--eye", "0,0,0", "--look-at", "0,0,0"])
    case("cli/render/look_at_1e308", R + RENDER_SMALL + ["--look-at", "1e308,0,0"], code=MAY)
    case("cli/render/output_jpg", ["render", "{c}/gltf/ok.glb", "-o", "{o}/x.jpg"] + RENDER_SMALL, expect="x.jpg")
    case("cli/render/output_empty", ["render", "{c}/gltf/ok.glb", "-o", ""] + RENDER_SMALL)
    case("cli/render/input_txt", ["render", "{c}/labels/ok.txt", "-o", "{o}/x.png"] + RENDER_SMALL, expect="ok.txt")

    VM = ["volume", "mesh", "{s}/volumes/coax_labels.nrrd", "--labels", "1"]
    OUTM = ["-o", "{o}/m.obj"]
    for v in ["nan", "-1", "inf", "1e308"]:
        case("cli/volume_mesh/voxel_size_%s" % v, VM + ["--voxel-size", v] + OUTM, expect="--voxel-size")
    case("cli/volume_mesh/voxel_size_0.0001", VM + ["--voxel-size", "0.0001"] + OUTM, expect="voxel", timeout=60)
    case("cli/volume_mesh/voxel_size_0.001", VM + ["--voxel-size", "0.001"] + OUTM, expect="voxel", timeout=60)
    VMb = ["volume", "mesh", "{s}/volumes/coax_labels.nrrd"]
    for label, args, exp in [
        ("iso_nan", ["--iso", "nan"], "--iso"),
        ("range_inverted", ["--range", "5,1"], "--range"),
        ("range_nan", ["--range", "nan,1"], "--range"),
        ("range_one", ["--range", "1"], "--range"),
        ("box_nan", ["--labels", "1", "--box", "nan,0,0,1,1,1"], "--box"),
        ("box_inverted", ["--labels", "1", "--box", "10,10,10,0,0,0"], "--box"),
        ("box_voxels_outside", ["--labels", "1", "--box-voxels", "--box", "1000,1000,1000,2000,2000,2000"], None),
        ("level_99", ["--labels", "1", "--level", "99"], "--level"),
        ("level_-1", ["--labels", "1", "--level", "-1"], "--level"),
        ("smoothing_1e9", ["--labels", "1", "--smoothing", "1000000000"], "--smoothing"),
        ("smoothing_-1", ["--labels", "1", "--smoothing", "-1"], "--smoothing"),
        ("adaptivity_nan", ["--labels", "1", "--adaptivity", "nan"], "--adaptivity"),
        ("adaptivity_2", ["--labels", "1", "--adaptivity", "2"], "--adaptivity"),
        ("labels_999", ["--labels", "999"], None),
        ("labels_empty", ["--labels", ""], "--labels"),
        ("labels_name_without_table", ["--labels", "core"], "core"),
        ("labels_huge", ["--labels", "99999999999999999999"], "--labels"),
        ("labels_and_iso", ["--labels", "1", "--iso", "3"], None),
        ("no_selection", [], None),
    ]:
        case("cli/volume_mesh/" + label, VMb + args + OUTM, expect=exp, max_time=20)
    case("cli/volume_mesh/output_stl", VM + ["-o", "{o}/m.stl"], expect="m.stl")
    case("cli/volume_mesh/output_empty", VM + ["-o", ""])
    case("cli/volume_mesh/ok", VM + OUTM, code=0, timeout=60)
    case("cli/volume_info/label_file_other_grid", ["volume", "info", "{c}/volumes/ok.nrrd", "--label-file",
                                                   "{s}/volumes/coax_labels.nrrd"], expect="grid")
    for v in ["0", "-1", "nan", "100000", "1e9"]:
        case("cli/sample/size_%s" % v, ["sample", "coax", "-o", "{o}", "--size", v], expect="--size", max_time=20)
    case("cli/sample/bogus_name", ["sample", "bogus", "-o", "{o}"])
    case("cli/sample/output_empty", ["sample", "coax", "-o", ""])

    SK = ["skeleton", "{c}/meshes/ok.obj", "-o", "{o}"]
    for label, args, exp in [
        ("levels_1000", ["--levels", "1000"], "--levels"), ("levels_-1", ["--levels", "-1"], "--levels"),
        ("max_disagreement_nan", ["--max-disagreement", "nan"], "--max-disagreement"),
        ("from_nan", ["--from", "nan,0,0", "--to", "0,0,1"], "--from"),
        ("from_only", ["--from", "0,0,0"], None),
        ("from_is_to", ["--from", "0,0,0", "--to", "0,0,0"], "--to"),
        ("use_bogus", ["--use", "bogus"], "--use"), ("use_thinning_on_mesh", ["--use", "thinning"], "--use"),
        ("mcf_max_angle_nan", ["--mcf-max-angle", "nan"], "--mcf-max-angle"),
        ("mcf_iterations_-1", ["--mcf-iterations", "-1"], "--mcf-iterations"),
        ("mcf_min_edge_-1", ["--mcf-min-edge", "-1"], "--mcf-min-edge"),
        ("mcf_quality_nan", ["--mcf-quality", "nan"], "--mcf-quality"),
        ("time_limit_nan", ["--time-limit", "nan"], "--time-limit"),
        ("time_limit_-1", ["--time-limit", "-1"], "--time-limit"),
        ("spp_0", ["--spp", "0"], "--spp"),
    ]:
        case("cli/skeleton/" + label, SK + args, expect=exp, max_time=20)
    case("cli/skeleton/volume_without_labels", ["skeleton", "{c}/volumes/ok.nrrd", "-o", "{o}"],
         expect="--labels")
    case("cli/skeleton/output_empty", ["skeleton", "{c}/meshes/ok.obj", "-o", ""])

    RUN = ["run", "{c}/scenes/ok.json", "-o", "{o}"]
    for label, args, exp in [
        ("spp_0", ["--spp", "0"], "--spp"), ("spp_nan", ["--spp", "nan"], "--spp"),
        ("width_0", ["--width", "0"], "--width"), ("width_8", ["--width", "8"], "--width"),
        ("width_1000000", ["--width", "1000000"], "--width"),
        ("name_dotdot_x", ["--name", "../x", "--no-still"], "--name"),
        ("name_abs", ["--name", "/tmp/serpentine_hostile_abs", "--no-still"], "--name"),
        ("name_empty", ["--name", "", "--no-still"], "--name"),
        ("name_dot", ["--name", ".", "--no-still"], "--name"),
        ("name_dotdot", ["--name", "..", "--no-still"], "--name"),
        ("unknown_option", ["--bogus"], None),
    ]:
        case("cli/run/" + label, RUN + args, expect=exp)
    case("cli/run/output_empty", ["run", "{c}/scenes/ok.json", "-o", "", "--no-still"])
    case("cli/deform/name_dotdot_x", ["deform", "{c}/scenes/ok_mesh.json", "-o", "{o}", "--no-still", "--name",
                                      "../x"], expect="--name")
    case("cli/deform/name_abs", ["deform", "{c}/scenes/ok_mesh.json", "-o", "{o}", "--no-still", "--name",
                                 "/tmp/serpentine_hostile_abs"], expect="--name")
    case("cli/deform/output_empty", ["deform", "{c}/scenes/ok_mesh.json", "-o", "", "--no-still"])
    case("cli/tube/output_stl", ["tube", "{c}/scenes/ok.json", "-o", "{o}/t.stl"], expect="t.stl")
    case("cli/tube/output_no_extension", ["tube", "{c}/scenes/ok.json", "-o", "{o}/t"])
    case("cli/tube/output_empty", ["tube", "{c}/scenes/ok.json", "-o", ""])
    case("cli/curve/output_empty", ["curve", "{c}/scenes/ok.json", "-o", ""])
    case("cli/curve/output_missing", ["curve", "{c}/scenes/ok.json"])
    case("cli/sculpt/output_empty", ["sculpt", "{c}/scenes/ok_sculpt.json", "-o", ""])
    case("cli/sculpt/spp_0", ["sculpt", "{c}/scenes/ok_sculpt.json", "-o", "{o}", "--spp", "0"], expect="--spp")
    case("cli/demo/output_empty", ["demo", "-o", ""])
    case("cli/demo/width_0", ["demo", "-o", "{o}", "--width", "0"], expect="--width")
    case("cli/demo/spp_0", ["demo", "-o", "{o}", "--spp", "0"], expect="--spp")
    case("cli/global/no_arguments", [], allow_stray=True)
    case("cli/global/unknown_command", ["bogus-command"])
    case("cli/global/curve_no_arguments", ["curve"])
    case("cli/global/version", ["--version"], code=0)

    # ---- output that cannot be written -----------------------------------------------------------
    def out_case(name, argv, prep):
        case("output/" + name, argv, code=MUST_FAIL, prep=prep, timeout=60)

    out_case("curve_o_is_regular_file", ["curve", "{c}/scenes/ok.json", "-o", "{o}/afile"],
             [("file", "afile", "I am a file\n")])
    out_case("run_o_is_regular_file", ["run", "{c}/scenes/ok.json", "-o", "{o}/afile", "--no-still"],
             [("file", "afile", "I am a file\n")])
    out_case("demo_o_is_regular_file", ["demo", "-o", "{o}/afile", "--no-still"], [("file", "afile", "x\n")])
    out_case("volume_mesh_parent_is_regular_file", ["volume", "mesh", "{c}/volumes/ok.nrrd", "--labels", "1", "-o",
                                                    "{o}/afile/m.obj"], [("file", "afile", "x\n")])
    out_case("volume_mesh_target_is_directory", ["volume", "mesh", "{c}/volumes/ok.nrrd", "--labels", "1", "-o",
                                                 "{o}/adir.obj"], [("dir", "adir.obj")])
    out_case("render_target_is_directory", ["render", "{c}/gltf/ok.glb", "-o", "{o}/adir.png"] + RENDER_SMALL,
             [("dir", "adir.png")])
    out_case("tube_target_is_directory", ["tube", "{c}/scenes/ok.json", "-o", "{o}/adir.glb"], [("dir", "adir.glb")])
    for target in ["demo.png", "demo.gltf", "demo.bin", "demo.glb", "demo.obj", "demo.mtl", "path.svg",
                   "report.json"]:
        still = ["--width", "64", "--spp", "1"] if target == "demo.png" else ["--no-still"]
        out_case("demo_%s_is_directory" % target, ["demo", "-o", "{o}"] + still, [("dir", target)])
    for target in ["curve.json", "curve.obj", "path.svg"]:
        out_case("curve_%s_is_directory" % target, ["curve", "{c}/scenes/ok.json", "-o", "{o}"], [("dir", target)])
    for target in ["ok.gltf", "ok.obj", "report.json"]:
        out_case("run_%s_is_directory" % target, ["run", "{c}/scenes/ok.json", "-o", "{o}", "--no-still"],
                 [("dir", target)])
    out_case("sample_labels_txt_is_directory", ["sample", "coax", "-o", "{o}"], [("dir", "coax_labels.txt")])
    out_case("skeleton_report_is_directory", ["skeleton", "{c}/meshes/ok.obj", "-o", "{o}"],
             [("dir", "report.json")])
    out_case("sculpt_vdb_is_directory", ["sculpt", "{c}/scenes/ok_sculpt.json", "-o", "{o}", "--spp", "1"],
             [("dir", "sculpt.vdb")])
    out_case("o_dangling_symlink", ["curve", "{c}/scenes/ok.json", "-o", "{o}/dangling"],
             [("symlink", "dangling", "/nonexistent/serpentine/hostile")])
    out_case("o_symlink_loop", ["curve", "{c}/scenes/ok.json", "-o", "{o}/loop"],
             [("symlink", "loop", "loop")])
    out_case("render_o_dangling_symlink_dir", ["render", "{c}/gltf/ok.glb", "-o", "{o}/dangling/x.png"] + RENDER_SMALL,
             [("symlink", "dangling", "/nonexistent/serpentine/hostile")])
    return CASES


build()

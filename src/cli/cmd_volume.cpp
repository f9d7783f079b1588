// SPDX-License-Identifier: GPL-3.0-or-later
// serpentine volume info|mesh: the volume stage alone; serpentine sample: synthetic volumes.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/core/progress.h"
#include "serpentine/pipeline/illustration.h"
#include "serpentine/pipeline/steps.h"
#include "serpentine/volume/level_set.h"
#include "serpentine/volume/samples.h"
#include "serpentine/volume/surface.h"
#include "serpentine/volume/volume_io.h"

namespace serpentine::cli {
namespace {

// ---- volume info ----

struct InfoOptionsCli {
  std::string file, label_file, label_table;
  bool json = false;
};

nlohmann::json vec_json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

void run_info(const InfoOptionsCli& o) {
  const Volume v = read_volume(o.file);
  const auto& g = v.geometry;
  const auto [lo, hi] = v.range();
  std::optional<Volume> label_volume;
  if (!o.label_file.empty()) {
    label_volume = read_volume(o.label_file);
    if (!label_volume->geometry.same_grid(g))
      throw InputError(o.label_file, "grid", "the label volume's grid must match " + o.file + "'s");
  }
  const LabelTable table = o.label_table.empty() ? LabelTable{} : read_label_table(o.label_table);
  const Volume& labels = label_volume ? *label_volume : v;
  // A label histogram for integer-valued volumes with a modest number of distinct values.
  nlohmann::json label_json = nullptr;
  std::map<int, std::size_t> histogram;
  if (integer_valued(labels)) {
    histogram = label_histogram(labels);
    if (histogram.size() > 1024) histogram.clear();
  }
  const double voxel_mm3 = g.spacing.prod();
  if (!histogram.empty()) {
    label_json = nlohmann::json::array();
    for (const auto& [id, count] : histogram) {
      nlohmann::json entry{{"id", id}, {"voxels", count}, {"volume_mm3", count * voxel_mm3}};
      if (auto it = table.find(id); it != table.end()) entry["name"] = it->second.name;
      label_json.push_back(entry);
    }
  }
  if (o.json) {
    nlohmann::json direction = nlohmann::json::array();
    for (int r = 0; r < 3; ++r)
      direction.push_back({g.direction(r, 0), g.direction(r, 1), g.direction(r, 2)});
    const nlohmann::json out{
        {"dims", g.dims},         {"spacing", vec_json(g.spacing)},   {"origin", vec_json(g.origin)},
        {"direction", direction}, {"type", scalar_type_name(v.type)}, {"range", {lo, hi}},
        {"labels", label_json}};
    std::cout << out.dump(2) << "\n";
    return;
  }
  std::cout << fmt::format("{}: {}, {} x {} x {} voxels of {}\n", o.file, volume_format_name(o.file),
                           g.dims[0], g.dims[1], g.dims[2], scalar_type_name(v.type));
  std::cout << fmt::format("  spacing   {:.6g} {:.6g} {:.6g} mm\n  origin    {:.6g} {:.6g} {:.6g} mm\n",
                           g.spacing[0], g.spacing[1], g.spacing[2], g.origin[0], g.origin[1], g.origin[2]);
  for (int r = 0; r < 3; ++r)
    std::cout << fmt::format("  {}{:9.6f} {:9.6f} {:9.6f}\n", r == 0 ? "direction " : "          ",
                             g.direction(r, 0), g.direction(r, 1), g.direction(r, 2));
  const auto [wlo, whi] = g.world_bounds();
  std::cout << fmt::format("  extent    {:.6g} x {:.6g} x {:.6g} mm\n  range     {:.6g} .. {:.6g}\n",
                           whi.x() - wlo.x(), whi.y() - wlo.y(), whi.z() - wlo.z(), lo, hi);
  if (histogram.empty()) {
    std::cout << "  labels    none (not an integer label volume)\n";
    return;
  }
  std::cout << fmt::format("  labels    {} distinct\n", histogram.size());
  for (const auto& [id, count] : histogram) {
    const auto it = table.find(id);
    std::cout << fmt::format("  {:>8}  {:>10} voxels  {:>12.1f} mm3  {}\n", id, count, count * voxel_mm3,
                             it == table.end() ? "" : it->second.name);
  }
}

// ---- volume mesh ----

struct MeshOptionsCli {
  std::string file, out, labels, iso, range, box, label_file, label_table;
  bool box_voxels = false;
  int level = 0, smoothing = 1;
  double voxel_size = 0, adaptivity = 0;
};

void run_mesh(const MeshOptionsCli& o) {
  const std::filesystem::path out(o.out);
  const std::string ext = out.extension().string();
  if (ext != ".obj" && ext != ".glb" && ext != ".gltf" && ext != ".vdb")
    throw InputError("command line", "--output",
                     "a file ending in .obj, .glb, .gltf or .vdb expected, got '" + o.out + "'");
  SurfaceSpec spec;
  spec.volume = o.file;
  if (!o.label_file.empty()) spec.label_file = o.label_file;
  if (!o.label_table.empty()) spec.label_table = o.label_table;
  if (!o.labels.empty()) spec.labels = split_list(o.labels);
  if (!o.iso.empty()) spec.iso = parse_number_list(o.iso, "--iso", 1, "a number (the iso-value)")[0];
  if (!o.range.empty()) {
    const auto r = parse_number_list(o.range, "--range", 2, "LO,HI intensities");
    if (!(r[0] <= r[1])) throw InputError("command line", "--range", "LO <= HI expected");
    spec.range = std::make_pair(r[0], r[1]);
  }
  if (!o.box.empty()) {
    const auto b = parse_number_list(o.box, "--box", 6, "X0,Y0,Z0,X1,Y1,Z1");
    Box3 box{Vec3(b[0], b[1], b[2]), Vec3(b[3], b[4], b[5]), o.box_voxels};
    if ((box.min.array() > box.max.array()).any())
      throw InputError("command line", "--box", "X0 <= X1, Y0 <= Y1 and Z0 <= Z1 expected");
    spec.box = box;
  }
  if (o.labels.empty() && o.iso.empty() && o.range.empty())
    throw InputError("command line", "--labels", "one of --labels, --iso or --range expected");
  spec.level = o.level;
  spec.level_set.voxel_size = o.voxel_size;
  spec.level_set.smoothing = o.smoothing;
  spec.adaptivity = o.adaptivity;
  spec.level_set_wanted = ext == ".vdb";
  const Surface s = [&] {
    const Activity shown("surface from the volume");
    return extract_surface(spec, "command line", "--");
  }();
  const MeshTopology topo = inspect_topology(s.mesh);
  const std::string closed =
      topo.watertight() ? "closed and manifold"
      : topo.closed_manifold()
          ? fmt::format("closed and manifold, {} of its triangles of zero area", topo.degenerate_triangles)
          : "NOT closed and manifold";
  if (s.level_set.voxel_size() > 0)
    logger().info("{} mask voxels; level set of {} active voxels at {:.4g} mm; {} triangles, {}",
                  s.mask_voxels, s.level_set.active_voxels(), s.level_set.voxel_size(),
                  s.mesh.triangles.size(), closed);
  else
    logger().info("{} mask voxels; meshed from the voxels: {} triangles, {}", s.mask_voxels,
                  s.mesh.triangles.size(), closed);
  OutputSet files;
  if (ext == ".vdb") {
    files.add(out, encode_vdb({&s.level_set}));
  } else {
    Assembly a;
    Part part = surface_part(s, "structure", std::nullopt, kStructureColor);
    const auto [lo, hi] = bounds(s.mesh);
    // Seen from the front of a patient (ITK's LPS: anterior is -y), head up (+z).
    a.camera = frame_bounds(lo, hi, Vec3(0, -1, 0), Vec3(0, 0, 1));
    a.parts.push_back(std::move(part));
    add_model_files(files, a, out.parent_path(), out.stem().string(),
                    {ext == ".gltf", ext == ".glb", ext == ".obj"});
  }
  files.commit();
  for (const auto& p : files.paths()) logger().info("wrote {}", p.string());
}

// ---- sample ----

struct SampleOptionsCli {
  std::string name, out;
  int size = 0;
};

void run_sample(const SampleOptionsCli& o) {
  const SampleVolume s = [&] {
    const Activity shown("sample volume");
    return make_sample(o.name, o.size);
  }();
  const std::filesystem::path dir(o.out);
  OutputSet files;
  auto add = [&](const Volume& v, const std::string& file) {
    for (auto& [path, bytes] : encode_volume(v, dir / file)) files.add(path, std::move(bytes));
  };
  add(s.labels, s.name + "_labels.nrrd");
  if (s.intensity) add(*s.intensity, s.name + ".nrrd");
  files.add(dir / (s.name + "_labels.txt"), format_label_table(s.table));
  files.commit();
  for (const auto& p : files.paths()) logger().info("wrote {}", p.string());
}

}  // namespace

CommandSpec volume_command() {
  return {
      "volume", "the volume stage alone: inspect a volume, or mesh its structure", [](CLI::App& sub) {
        sub.footer(
            "Reads NRRD (.nrrd, .nhdr), NIfTI (.nii, .nii.gz), MetaImage (.mha, .mhd), DICOM series (a "
            "directory), INRIMAGE (.inr, .inr.gz), OpenVDB (.vdb) and raw data with a JSON sidecar (X.raw + "
            "X.raw.json: dims, type, spacing, origin, direction, endian, offset). Voxel spacing, origin and "
            "direction cosines are honoured: everything is in world coordinates, millimetres (ITK's LPS for "
            "medical formats).");
        sub.require_subcommand(1, 1);
        auto info = std::make_shared<InfoOptionsCli>();
        CLI::App* i =
            sub.add_subcommand("info", "dimensions, spacing, origin, direction, type, range, labels");
        i->group("Subcommands");
        i->footer(
            "Prints what the volume's header and data say. The label histogram (voxel count and volume per "
            "label) is given for integer-valued volumes with at most 1024 distinct values. --json prints "
            "one object with keys dims, spacing, origin, direction (row-major 3×3), type, range and "
            "labels ([{id, voxels, volume_mm3, name}] or null).");
        i->add_option("FILE", info->file, "the volume (file or DICOM directory)")
            ->required()
            ->type_name("FILE");
        i->add_flag("--json", info->json, "print one JSON object");
        i->add_option("--label-file", info->label_file, "a label volume on the same grid: its histogram")
            ->type_name("FILE");
        i->add_option("--label-table", info->label_table, "label names (ITK-SNAP or Slicer colour table)")
            ->type_name("FILE");

        auto mesh = std::make_shared<MeshOptionsCli>();
        CLI::App* m =
            sub.add_subcommand("mesh", "the structure's level set or mesh: .vdb, .obj, .glb or .gltf");
        m->group("Subcommands");
        m->footer(
            "Selects the structure: voxels of --labels (ids, or names from --label-table), or intensities "
            "in --range or at or above --iso, optionally inside --box (world mm, or voxel indices with "
            "--box-voxels). For .obj, .glb and .gltf a mask is meshed straight from its voxels: marching "
            "cubes, closed and manifold, each vertex placed along its edge by --smoothing binomial passes "
            "(up to 8). A .vdb output, --voxel-size, --adaptivity, more passes or an --iso of intensities go "
            "through an OpenVDB narrow-band level set (signed distance in mm, cubic voxels of --voxel-size, "
            "default the smallest spacing, Gaussian passes) and OpenVDB's volume-to-mesh. --level k halves "
            "the resolution k times first (the resolution pyramid). Meshes are in world coordinates (glTF "
            "in metres).");
        m->add_option("FILE", mesh->file, "the volume (intensities, or labels alone)")
            ->required()
            ->type_name("FILE");
        m->add_option("-o,--output", mesh->out, "output: .vdb (level set), .obj, .glb or .gltf (mesh)")
            ->required()
            ->type_name("OUT");
        m->add_option("--labels", mesh->labels, "label ids or names, comma-separated")->type_name("L,...");
        m->add_option("--iso", mesh->iso, "intensity iso-value: the structure is at or above it")
            ->type_name("V");
        m->add_option("--range", mesh->range, "intensity range, inclusive")->type_name("LO,HI");
        m->add_option("--box", mesh->box, "the focal subvolume, world mm")->type_name("X0,Y0,Z0,X1,Y1,Z1");
        m->add_flag("--box-voxels", mesh->box_voxels, "--box is in voxel indices, not millimetres");
        m->add_option("--label-file", mesh->label_file, "the label volume, when FILE holds intensities")
            ->type_name("FILE");
        m->add_option("--label-table", mesh->label_table, "label names and colours")->type_name("FILE");
        m->add_option("--level", mesh->level, "pyramid level: halve the resolution this many times")
            ->check(CLI::Range(0, 6))
            ->capture_default_str()
            ->type_name("K");
        m->add_option("--voxel-size", mesh->voxel_size,
                      "level-set voxel size in mm (0: smallest spacing; a size meshes through the level set)")
            ->check(number_in(0.0, 1e6))
            ->capture_default_str()
            ->type_name("MM");
        m->add_option("--smoothing", mesh->smoothing,
                      "smoothing passes (binomial along the voxels' edges, or the level set's Gaussian)")
            ->check(CLI::Range(0, 20))
            ->capture_default_str()
            ->type_name("N");
        m->add_option("--adaptivity", mesh->adaptivity, "volume-to-mesh adaptivity, 0 (uniform) to 1")
            ->check(number_in(0.0, 1.0))
            ->capture_default_str()
            ->type_name("A");
        return [i, m, info, mesh] {
          if (i->parsed()) run_info(*info);
          if (m->parsed()) run_mesh(*mesh);
        };
      }};
}

CommandSpec sample_command() {
  return {"sample", "synthetic segmented volumes as NRRD: coax, vessel, lshape, sphere", [](CLI::App& sub) {
            auto o = std::make_shared<SampleOptionsCli>();
            sub.footer(
                "Writes DIR/NAME_labels.nrrd (the label volume), DIR/NAME.nrrd (noisy intensities, for the "
                "vessel) and DIR/NAME_labels.txt (ITK-SNAP label names and colours). coax: a straight "
                "coaxial cable of four nested labels (core, insulation, shield, jacket). vessel: a bent "
                "vessel through a block of tissue. lshape: the two hexahedra of thesis Figure 4.9. sphere: "
                "a ball of radius 20 mm on anisotropic voxels with rotated direction cosines.");
            sub.add_option("NAME", o->name, "coax, vessel, lshape or sphere")->required();
            sub.add_option("-o,--output", o->out, "the directory to write into")
                ->check(non_empty_path())
                ->required()
                ->type_name("DIR");
            sub.add_option("--size", o->size, "voxels along the longest side (default per sample)")
                ->check(CLI::Range(16, 512))
                ->type_name("N");
            return [o] { run_sample(*o); };
          }};
}

}  // namespace serpentine::cli

// SPDX-License-Identifier: GPL-3.0-or-later
// serpentine skeleton: the skeleton stage alone, on a volume or a mesh.
#include <memory>

#include "command.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/core/progress.h"
#include "serpentine/exporters/mesh_read.h"
#include "serpentine/pipeline/skeleton_figure.h"
#include "serpentine/volume/surface.h"

namespace serpentine::cli {
namespace {

struct SkeletonOptionsCli {
  std::string input, out, labels, label_file, label_table, use, from, to;
  double max_disagreement = 2.0, time_limit = 120;
  int levels = 3, spp = 16;
  McfParams mcf;  ///< 0: CGAL's default
  bool not_medial = false;
};

void run_skeleton_command(const SkeletonOptionsCli& o) {
  const bool mesh_input = is_mesh_file(o.input);
  SkeletonOptions options;
  if (!o.use.empty()) options.method = parse_skeleton_method(o.use, "command line", "--use");
  if (mesh_input && options.method == SkeletonMethod::thinning)
    throw InputError("command line", "--use", "mcf expected for a mesh (thinning needs a volume)");
  if (o.from.empty() != o.to.empty())
    throw InputError("command line", o.from.empty() ? "--from" : "--to",
                     "both ends expected (--from X,Y,Z --to X,Y,Z)");
  if (!o.from.empty()) {
    options.ends = std::pair{parse_vec3(o.from, "--from"), parse_vec3(o.to, "--to")};
    if (!((options.ends->second - options.ends->first).norm() > 0))
      throw InputError("command line", "--to", "a point other than --from expected");
  }
  options.levels = o.levels;
  options.max_disagreement_voxels = o.max_disagreement;
  options.mcf = o.mcf;
  options.mcf.time_limit_s = o.time_limit;
  if (o.not_medial) options.mcf.medially_centered = false;
  TriangleMesh mesh;
  std::optional<Volume> mask;
  double voxel = 0;  // a mesh: the flow's mean edge length
  if (mesh_input) {
    if (!o.labels.empty()) throw InputError("command line", "--labels", "no labels for a mesh input");
    mesh = read_mesh_soup(o.input);
  } else {
    if (o.labels.empty())
      throw InputError("command line", "--labels", "the structure's labels expected for a volume");
    SurfaceSpec spec;
    spec.volume = o.input;
    if (!o.label_file.empty()) spec.label_file = o.label_file;
    if (!o.label_table.empty()) spec.label_table = o.label_table;
    spec.labels = split_list(o.labels);
    spec.keep_mask = true;
    Surface s = [&] {
      const Activity shown("surface from the volume");
      return extract_surface(spec, "command line", "--");
    }();
    mesh = std::move(s.mesh);
    mask = std::move(s.mask);
    voxel = mask->geometry.spacing.minCoeff();
  }
  logger().info("{}: {} vertices, {} triangles", o.input, mesh.positions.size(), mesh.triangles.size());
  const SkeletonFigure figure = [&] {
    const Activity shown("skeletons");
    return skeleton_figure(mesh, mask ? &*mask : nullptr, voxel, !mesh_input, o.input, options);
  }();
  const Activity shown("files and the still");
  OutputSet files = skeleton_files(figure, o.out, o.spp);
  files.commit();
  for (const auto& p : files.paths()) logger().info("wrote {}", p.string());
}

}  // namespace

CommandSpec skeleton_command() {
  return {
      "skeleton", "curve skeletons of a volume's structure or a mesh, cross-checked", [](CLI::App& sub) {
        auto o = std::make_shared<SkeletonOptionsCli>();
        sub.footer(
            "INPUT is a volume (with --labels: NRRD, NIfTI, MetaImage, DICOM directory, INR, VDB, raw) or "
            "a mesh (.obj, .ply, .off, .stl, .gltf, .glb). The structure's mesh is checked and repaired "
            "(duplicate points, degenerate faces, the largest component kept, open boundaries capped and "
            "taken as ends) and skeletonized by CGAL's mean curvature flow; a volume's mask is also thinned "
            "(Lee, Kashyap & Chu 1994). Each skeleton's longest path (or the one between --from and --to), "
            "spurs pruned and ends moved to the centre of a rounded end's cap, a flat end's face or an open "
            "end's boundary, is compared with the other (Hausdorff and mean distance, in voxels); the more "
            "medial one is used unless --use says, and smoothed by cubic B-spline reverse subdivision. The "
            "flow's parameters are --mcf-*, "
            "CGAL's defaults when left out. Writes DIR/skeleton_mcf.obj and "
            "DIR/skeleton_thinning.obj (the skeleton graphs as OBJ lines, world coordinates), "
            "DIR/skeleton.obj (the smoothed curve), DIR/skeleton.glb and DIR/skeleton.png (the lines over "
            "the translucent mesh) and DIR/report.json (agreement, branches, loops, used, the flow's "
            "parameters and repairs).");
        sub.add_option("INPUT", o->input, "volume or mesh file")->required()->type_name("FILE");
        sub.add_option("--labels", o->labels, "the structure's labels (ids or names), comma-separated")
            ->type_name("L,...");
        sub.add_option("--label-file", o->label_file, "labels on the volume's grid, when separate")
            ->type_name("FILE");
        sub.add_option("--label-table", o->label_table, "label names (ITK-SNAP or Slicer table)")
            ->type_name("FILE");
        sub.add_option(
               "--use", o->use,
               "the skeleton the curve comes from: thinning or mcf (default: the more medial of the two, "
               "measured; the flow for a mesh)")
            ->type_name("WHICH");
        sub.add_option("--from", o->from,
                       "the skeleton's first end: the graph node nearest this point, X,Y,Z (world units)")
            ->type_name("X,Y,Z");
        sub.add_option("--to", o->to, "the skeleton's last end, X,Y,Z (with --from)")->type_name("X,Y,Z");
        sub.add_option("--levels", o->levels, "levels of reverse subdivision")
            ->check(CLI::Range(0, 8))
            ->capture_default_str()
            ->type_name("N");
        sub.add_option("--max-disagreement", o->max_disagreement,
                       "warn above this Hausdorff distance, voxels")
            ->check(number_in(0, 1e6))
            ->capture_default_str()
            ->type_name("VOXELS");
        sub.add_option("--time-limit", o->time_limit, "stop the flow after this long, seconds")
            ->check(number_in(0, 1e6))
            ->capture_default_str()
            ->type_name("S");
        sub.add_option("--mcf-max-angle", o->mcf.max_triangle_angle_deg,
                       "flow: largest triangle angle before a face is split, degrees (0: CGAL's 110)")
            ->check(number_in(0, 180.0))
            ->type_name("DEG");
        sub.add_option("--mcf-min-edge", o->mcf.min_edge_length,
                       "flow: shortest edge before it is collapsed (0: CGAL's 0.002 of the diagonal)")
            ->check(number_in(0, 1e12))
            ->type_name("LEN");
        sub.add_option("--mcf-iterations", o->mcf.max_iterations,
                       "flow: most contraction steps (0: CGAL's 500)")
            ->check(CLI::Range(0, 100000))
            ->type_name("N");
        sub.add_option("--mcf-area-factor", o->mcf.area_variation_factor,
                       "flow: converged when the area changes less than this fraction (0: CGAL's 0.0001)")
            ->check(number_in(0, 1.0))
            ->type_name("F");
        sub.add_option("--mcf-quality", o->mcf.quality_speed_tradeoff,
                       "flow: mesh quality against speed weight (0: CGAL's 0.1)")
            ->check(number_in(0, 1e6))
            ->type_name("W");
        sub.add_option("--mcf-medial-speed", o->mcf.medially_centered_speed_tradeoff,
                       "flow: medial centring against speed weight (0: CGAL's 0.2)")
            ->check(number_in(0, 1e6))
            ->type_name("W");
        sub.add_flag("--mcf-not-medial", o->not_medial, "flow: do not pull the skeleton to the medial axis");
        sub.add_option("--spp", o->spp, "samples per pixel of the still")
            ->check(CLI::Range(1, 4096))
            ->capture_default_str()
            ->type_name("N");
        sub.add_option("-o,--output", o->out, "output directory")
            ->check(non_empty_path())
            ->required()
            ->type_name("DIR");
        return [o] { run_skeleton_command(*o); };
      }};
}

}  // namespace serpentine::cli

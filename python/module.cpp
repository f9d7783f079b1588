// SPDX-License-Identifier: GPL-3.0-or-later
// The Python face of Serpentine (docs/python.md): the stages as functions on plain data, NumPy
// arrays in and out, the GIL released while C++ works. The package serpentine/__init__.py wraps
// these with its docstrings; this module is serpentine._serpentine, imported on first use, and
// serpentine._base (base_module.cpp) holds the errors and mask meshing ("Two modules").
#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "module_common.h"
#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/core/progress.h"
#include "serpentine/curve/arc_length.h"
#include "serpentine/curve/frames.h"
#include "serpentine/curve/metrics.h"
#include "serpentine/curve/path.h"
#include "serpentine/deform/deform.h"
#include "serpentine/deform/sweep.h"
#include "serpentine/exporters/curve_files.h"
#include "serpentine/exporters/gltf.h"
#include "serpentine/model/scene.h"
#include "serpentine/pipeline/illustration.h"
#include "serpentine/pipeline/report.h"
#include "serpentine/pipeline/steps.h"
#include "serpentine/render/still.h"
#include "serpentine/skeleton/skeleton.h"
#include "serpentine/volume/level_set.h"
#include "serpentine/volume/surface.h"
#include "serpentine/volume/volume_io.h"

namespace py = pybind11;
using namespace serpentine;
using serpentine::python::adopt_rows;

namespace {

using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Ints = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

/// An (n, 3) array of `points`, copied.
py::array_t<double> points_array(const std::vector<Vec3>& points) {
  py::array_t<double> a({py::ssize_t(points.size()), py::ssize_t(3)});
  auto v = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) v(py::ssize_t(i), k) = points[i][k];
  return a;
}

py::array_t<double> doubles_array(const std::vector<double>& values) {
  py::array_t<double> a(py::ssize_t(values.size()));
  std::memcpy(a.mutable_data(), values.data(), values.size() * sizeof(double));
  return a;
}

py::array_t<std::int32_t> triangles_array(const std::vector<std::array<int, 3>>& triangles) {
  py::array_t<std::int32_t> a({py::ssize_t(triangles.size()), py::ssize_t(3)});
  auto v = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) v(py::ssize_t(i), k) = triangles[i][std::size_t(k)];
  return a;
}

/// The rows of an (n, 3) array of finite points, n >= `at_least`. @throw InputError naming `field`
std::vector<Vec3> points_from(const Doubles& points, const std::string& field, py::ssize_t at_least = 0) {
  if (points.ndim() != 2 || points.shape(1) != 3 || points.shape(0) < at_least)
    throw InputError("python", field,
                     at_least > 0
                         ? "an (n, 3) array of at least " + std::to_string(at_least) + " points expected"
                         : std::string("an (n, 3) array expected"));
  std::vector<Vec3> out;
  const auto v = points.unchecked<2>();
  for (py::ssize_t i = 0; i < v.shape(0); ++i) {
    out.emplace_back(v(i, 0), v(i, 1), v(i, 2));
    if (!out.back().allFinite()) throw InputError("python", field, "finite coordinates expected");
  }
  return out;
}

/// A mesh from an (n, 3) array of vertices and an (m, 3) array of vertex indices.
/// @throw InputError naming the argument for a wrong shape or an index out of range
TriangleMesh mesh_from(const Doubles& vertices, const Ints& faces) {
  TriangleMesh m;
  m.positions = points_from(vertices, "vertices");
  if (faces.ndim() != 2 || faces.shape(1) != 3)
    throw InputError("python", "faces", "an (m, 3) array expected");
  const auto n = std::int64_t(m.positions.size());
  const auto f = faces.unchecked<2>();
  for (py::ssize_t i = 0; i < f.shape(0); ++i) {
    std::array<int, 3> t{};
    for (int k = 0; k < 3; ++k) {
      const std::int64_t j = f(i, k);
      if (j < 0 || j >= n)
        throw InputError("python", "faces", "vertex indices in [0, " + std::to_string(n) + ") expected");
      t[std::size_t(k)] = int(j);
    }
    m.triangles.push_back(t);
  }
  return m;
}

py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

/// A scene: the file at `scene`, or when `is_text` the JSON text of one (the package turns a dict
/// into text), relative paths in it resolved against `base`.
Scene scene_from(const std::string& scene, bool is_text, const std::string& base) {
  if (!is_text) return load_scene(scene);
  return parse_scene(scene, base == "." ? "scene" : (std::filesystem::path(base) / "scene").string());
}

/// The curve as the package's snaking_curve() returns it: curve.json's fields (path, NURBS,
/// sections, metrics) and arrays of `samples` points along it with their frames.
py::dict curve_dict(const SnakingCurve& curve, const CurveMetrics& metrics, const Camera& camera,
                    const ImageSize& image, int samples) {
  std::string text;
  {
    py::gil_scoped_release released;
    text = curve_json(curve, metrics, camera, image);
  }
  py::dict d = json_loads(text);
  const NurbsCurve& n = curve.nurbs;
  d["degree"] = n.degree;
  d["control_points"] = points_array(n.control_points);
  d["weights"] = doubles_array(n.weights);
  d["knots"] = doubles_array(n.knots);
  // Rotation-minimizing frames equally spaced in arc length, the first normal as the tubes take
  // it (docs/tubes.md): the curve's own frames, for laying anything along it.
  std::vector<Vec3> points, tangents, normals, binormals;
  std::vector<double> arc;
  {
    py::gil_scoped_release released;
    const ArcLength length(n);
    const Vec3 t0 = n.derivatives(n.u_min(), 1)[1].normalized();
    for (const Frame& f : curve_frames(n, length, std::max(2, samples), orthogonal_to(t0, Vec3::UnitY()))) {
      points.push_back(f.origin);
      tangents.push_back(f.tangent);
      normals.push_back(f.normal);
      binormals.push_back(f.binormal);
      arc.push_back(f.s);
    }
  }
  d["points"] = points_array(points);
  d["tangents"] = points_array(tangents);
  d["normals"] = points_array(normals);
  d["binormals"] = points_array(binormals);
  d["arc_length"] = doubles_array(arc);
  return d;
}

/// The NURBS of a curve dict (snaking_curve()'s: degree, control_points, weights, knots).
/// @throw InputError (`curve`) when they do not make a curve
NurbsCurve nurbs_from(const py::dict& curve) {
  for (const char* key : {"degree", "control_points", "weights", "knots"})
    if (!curve.contains(key))
      throw InputError("python", std::string("curve.") + key, "required field is missing");
  NurbsCurve n;
  n.degree = curve["degree"].cast<int>();
  n.control_points = points_from(curve["control_points"].cast<Doubles>(), "curve.control_points", 2);
  n.weights = curve["weights"].cast<std::vector<double>>();
  n.knots = curve["knots"].cast<std::vector<double>>();
  try {
    n.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError("python", "curve", std::string("a consistent NURBS curve expected: ") + e.what());
  }
  return n;
}

py::dict material_dict(const Material& m) {
  py::dict d;
  d["name"] = m.name;
  d["base_color"] = std::vector<double>{m.base_color.r, m.base_color.g, m.base_color.b, m.base_color.a};
  d["metallic"] = m.metallic;
  d["roughness"] = m.roughness;
  d["base_color_texture"] =
      m.base_color_texture ? py::object(py::int_(m.base_color_texture.texture)) : py::none();
  return d;
}

py::dict part_dict(const Part& p) {
  py::dict d;
  d["name"] = p.name;
  d["vertices"] = points_array(p.mesh.positions);
  d["triangles"] = triangles_array(p.mesh.triangles);
  d["normals"] = points_array(p.mesh.normals);
  py::array_t<double> uvs({py::ssize_t(p.mesh.uvs.size()), py::ssize_t(2)});
  auto u = uvs.mutable_unchecked<2>();
  for (std::size_t i = 0; i < p.mesh.uvs.size(); ++i)
    u(py::ssize_t(i), 0) = p.mesh.uvs[i].x(), u(py::ssize_t(i), 1) = p.mesh.uvs[i].y();
  d["uvs"] = uvs;
  d["material"] = material_dict(p.material);
  d["path"] = p.path;
  return d;
}

py::array_t<std::uint8_t> image_array(const RgbaImage& img) {
  py::array_t<std::uint8_t> a({py::ssize_t(img.height), py::ssize_t(img.width), py::ssize_t(4)});
  std::memcpy(a.mutable_data(), img.pixels.data(), img.pixels.size());
  return a;
}

/// Runs `work` with the GIL released, watched: at every progress point of the C++ side (each
/// phase's start, each step of the path search, each rendered row; docs/python.md) the listener
/// takes the GIL, checks for Ctrl-C (on the main thread, where Python delivers it) and calls
/// `callback(task, done, total)` unless it is None. A KeyboardInterrupt, or an exception the
/// callback raises, cancels the work (Cancelled unwinds the C++ side, nothing is written) and is
/// raised here.
template <class Work>
auto watched(const py::object& callback, Work&& work) {
  std::mutex mutex;
  std::optional<py::error_already_set> raised;
  ProgressListener previous =
      set_progress_listener([&](const std::string& task, std::size_t done, std::size_t total) {
        const py::gil_scoped_acquire gil;
        const std::lock_guard<std::mutex> lock(mutex);
        if (raised) return false;
        if (PyErr_CheckSignals() != 0) {
          raised.emplace();  // the KeyboardInterrupt the signal handler raised
          return false;
        }
        if (!callback.is_none()) try {
            callback(task, done, total);
          } catch (py::error_already_set& e) {
            raised.emplace(std::move(e));
            return false;
          }
        return true;
      });
  struct Restore {
    ProgressListener listener;
    ~Restore() { set_progress_listener(std::move(listener)); }
  } restore{std::move(previous)};
  try {
    const py::gil_scoped_release released;
    return work();
  } catch (const Cancelled&) {
    if (raised) throw std::move(*raised);
    throw;
  }
}

/// An illustration built in C++, held for Python.
struct PyIllustration {
  Illustration ill;
  std::string name;
};

}  // namespace

PYBIND11_MODULE(_serpentine, m) {
  m.doc() = "Serpentine's C++ stages; use the package serpentine (docs/python.md)";
  m.attr("__version__") = SERPENTINE_VERSION;
  // The errors are serpentine._base's classes, whichever module raises them.
  const py::module_ errors = py::module_::import("serpentine._base");
  m.attr("InputError") = errors.attr("InputError");
  m.attr("InfeasibleError") = errors.attr("InfeasibleError");
  serpentine::python::translate_errors(py::object(errors.attr("InputError")).release().ptr(),
                                       py::object(errors.attr("InfeasibleError")).release().ptr());

  m.def(
      "set_log_level", [](int verbosity) { set_log_verbosity(verbosity); }, py::arg("verbosity"));

  m.def(
      "solve_path",
      [](int rows, int cols, std::pair<int, int> start, std::pair<int, int> end,
         const std::vector<std::pair<int, int>>& exclude, std::optional<double> time_limit,
         std::optional<std::array<double, 4>> box) {
        PathResult p;
        Grid g;
        {
          py::gil_scoped_release released;
          const std::array<double, 4> b =
              box.value_or(std::array<double, 4>{0, 0, double(cols), double(rows)});
          g = make_grid(Box2{b[0], b[1], b[2], b[3]}, rows, cols);
          std::vector<Cell> cells;
          for (const auto& [r, c] : exclude) cells.push_back({r, c});
          exclude_cells(g, cells);
          PathOptions o;
          if (time_limit) {
            if (!(*time_limit > 0 && *time_limit <= 1e6))
              throw InputError("python", "time_limit", "seconds in (0, 1e6] expected");
            o.time_limit_s = *time_limit;
          }
          const Cell s{start.first, start.second}, t{end.first, end.second};
          for (const auto& [c, name] : {std::pair{s, "start"}, std::pair{t, "end"}})
            if (!g.inside(c))
              throw InputError(
                  "python", name,
                  "a node of the " + std::to_string(rows) + "x" + std::to_string(cols) + " grid expected");
          p = min_turn_path(g, s, t, o);
        }
        py::array_t<std::int32_t> nodes({py::ssize_t(p.nodes.size()), py::ssize_t(2)});
        auto v = nodes.mutable_unchecked<2>();
        for (std::size_t i = 0; i < p.nodes.size(); ++i)
          v(py::ssize_t(i), 0) = p.nodes[i].row, v(py::ssize_t(i), 1) = p.nodes[i].col;
        py::dict d;
        d["nodes"] = nodes;
        d["total_turn_deg"] = rad_to_deg(p.total_turn_rad);
        d["optimal"] = p.optimal;
        d["lower_bound_deg"] = rad_to_deg(p.lower_bound_rad);
        d["method"] = p.method;
        return d;
      },
      py::arg("rows"), py::arg("cols"), py::arg("start"), py::arg("end"),
      py::arg("exclude") = std::vector<std::pair<int, int>>{}, py::arg("time_limit") = py::none(),
      py::arg("box") = py::none());

  m.def(
      "snaking_curve",
      [](const std::string& scene, bool is_text, const std::string& base, int samples,
         const py::object& progress) {
        Scene s;
        SnakingCurve c;
        CurveMetrics metrics;
        watched(progress, [&] {
          s = scene_from(scene, is_text, base);
          Progress shown("path", path_progress_steps(s.curve.rows * s.curve.cols));
          c = make_scene_curve(s, &shown);
          metrics = measure_curve(c, s.camera, s.image);
          return 0;
        });
        return curve_dict(c, metrics, s.camera, s.image, samples);
      },
      py::arg("scene"), py::arg("is_text"), py::arg("base") = ".", py::arg("samples") = 201,
      py::arg("progress") = py::none());

  m.def(
      "read_volume",
      [](const std::string& path, std::optional<std::string> label_table) {
        Volume v;
        LabelTable table;
        std::map<int, std::size_t> histogram;
        bool labels = false;
        {
          py::gil_scoped_release released;
          v = read_volume(path);
          if (label_table) table = read_label_table(*label_table);
          labels = integer_valued(v);
          if (labels) histogram = label_histogram(v);
        }
        const auto& g = v.geometry;
        // NumPy's order is (k, j, i): the file's x varies fastest, as it is stored.
        py::array_t<float> voxels({py::ssize_t(g.dims[2]), py::ssize_t(g.dims[1]), py::ssize_t(g.dims[0])});
        std::memcpy(voxels.mutable_data(), v.values.data(), v.values.size() * sizeof(float));
        py::dict d;
        d["voxels"] = voxels;
        d["spacing"] = std::vector<double>{g.spacing.x(), g.spacing.y(), g.spacing.z()};
        d["origin"] = std::vector<double>{g.origin.x(), g.origin.y(), g.origin.z()};
        std::vector<std::vector<double>> dir(3, std::vector<double>(3));
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) dir[std::size_t(r)][std::size_t(c)] = g.direction(r, c);
        d["direction"] = dir;
        d["integer_valued"] = labels;
        // A label volume's labels: id -> voxels, and the name and sRGB colour the table gives.
        py::dict ids;
        for (const auto& [id, count] : histogram) {
          py::dict info;
          info["voxels"] = count;
          if (const auto it = table.find(id); it != table.end()) {
            info["name"] = it->second.name;
            info["color"] = std::vector<double>(it->second.color.begin(), it->second.color.end());
          }
          ids[py::int_(id)] = info;
        }
        d["labels"] = ids;
        return d;
      },
      py::arg("path"), py::arg("label_table") = py::none());

  m.def(
      "mesh_volume",
      [](const std::string& path, const std::vector<std::string>& labels, std::optional<double> iso,
         std::optional<std::string> label_table, int level) {
        Surface s;
        {
          py::gil_scoped_release released;
          SurfaceSpec spec;
          spec.volume = path;
          spec.labels = labels;
          if (iso) spec.iso = *iso;
          if (label_table) spec.label_table = *label_table;
          spec.level = level;
          spec.level_set_wanted = false;
          s = extract_surface(spec, "python", "");
        }
        return py::make_tuple(adopt_rows(std::move(s.mesh.positions)),
                              adopt_rows(std::move(s.mesh.triangles)));
      },
      py::arg("path"), py::arg("labels") = std::vector<std::string>{}, py::arg("iso") = py::none(),
      py::arg("label_table") = py::none(), py::arg("level") = 0);

  // The surface of a float array's trilinear field through its level set, for _base.mesh_array,
  // which has checked the array's shape, the iso-value, spacing, origin and passes.
  m.def(
      "_mesh_field",
      [](const py::array_t<float, py::array::c_style | py::array::forcecast>& floats, double iso,
         const std::array<double, 3>& spacing, const std::array<double, 3>& origin, int smoothing) {
        if (!floats || floats.ndim() != 3)
          throw InputError("python", "voxels", "a 3-D array of numbers expected");
        Volume v;
        // NumPy's order is (k, j, i), as read_volume gives it.
        v.geometry.dims = {int(floats.shape(2)), int(floats.shape(1)), int(floats.shape(0))};
        v.geometry.spacing = Vec3(spacing[0], spacing[1], spacing[2]);
        v.geometry.origin = Vec3(origin[0], origin[1], origin[2]);
        v.values.assign(floats.data(), floats.data() + floats.size());
        TriangleMesh mesh;
        {
          py::gil_scoped_release released;
          for (float x : v.values)
            if (!std::isfinite(x)) throw InputError("python", "voxels", "finite values expected");
          LevelSetOptions options;
          options.smoothing = smoothing;
          mesh = mesh_level_set(level_set_from_volume(v, iso, options));
        }
        return py::make_tuple(adopt_rows(std::move(mesh.positions)), adopt_rows(std::move(mesh.triangles)));
      },
      py::arg("voxels"), py::arg("iso"), py::arg("spacing"), py::arg("origin"), py::arg("smoothing"));

  m.def(
      "skeleton",
      [](const std::optional<Doubles>& vertices, const std::optional<Ints>& faces, const std::string& method,
         int levels, std::optional<std::string> volume, const std::vector<std::string>& labels,
         std::optional<std::string> label_table, const std::optional<Doubles>& ends) {
        if (volume.has_value() == (vertices.has_value() || faces.has_value()))
          throw InputError("python", "volume",
                           "a mesh (vertices and faces) or a volume with its labels expected");
        TriangleMesh mesh;
        if (vertices) {
          if (!faces) throw InputError("python", "faces", "the mesh's faces expected");
          mesh = mesh_from(*vertices, *faces);
        }
        SkeletonOptions o;
        if (ends) {
          const std::vector<Vec3> two = points_from(*ends, "ends");
          if (two.size() != 2) throw InputError("python", "ends", "two points, an array (2, 3), expected");
          o.ends = std::pair{two[0], two[1]};
        }
        StructureSkeleton k;
        {
          py::gil_scoped_release released;
          o.method = method == "auto" ? SkeletonMethod::automatic
                                      : parse_skeleton_method(method, "python", "method");
          o.levels = levels;
          if (volume) {
            // As `serpentine skeleton VOLUME --labels`: the labels' surface and mask, both skeletons
            // compared; the thinning unless method says otherwise.
            if (labels.empty())
              throw InputError("python", "labels", "the structure's labels expected for a volume");
            SurfaceSpec spec;
            spec.volume = *volume;
            spec.labels = labels;
            if (label_table) spec.label_table = *label_table;
            spec.keep_mask = true;
            Surface surface = extract_surface(spec, "python", "");
            o.cross_check = true;
            k = structure_skeleton(surface.mesh, &*surface.mask, surface.mask->geometry.spacing.minCoeff(),
                                   *volume, o);
          } else {
            k = structure_skeleton(mesh, nullptr, 0, "python", o);
          }
        }
        py::dict d;
        d["path"] = points_array(k.path.points);
        d["method"] = skeleton_method_name(k.used);
        if (k.agreement) {  // both skeletons ran (a volume): how far apart, in voxels
          d["agreement_voxels"] = k.agreement->hausdorff / k.voxel;
          if (k.thinned) d["thinning_nodes"] = points_array(k.thinned->nodes);
        }
        d["warnings"] = k.warnings;
        d["spur_length"] = k.spur_length;
        d["branches"] = k.path.branches;
        d["branch_nodes"] = k.path.branch_nodes;
        d["loops"] = k.path.loops;
        d["reason"] = k.reason;
        py::list ends_out;
        for (const PathEnd& e : k.ends) {
          py::dict end;
          end["kind"] = path_end_name(e.kind);
          end["point"] = points_array({e.point});
          ends_out.append(end);
        }
        d["ends"] = ends_out;
        if (k.flow) {
          d["graph_nodes"] = points_array(k.flow->graph.nodes);
          d["graph_edges"] = k.flow->graph.edges;
        }
        const NurbsCurve& n = k.curve;
        std::vector<Vec3> samples;
        for (int i = 0; i <= 200; ++i)
          samples.push_back(n.point(n.u_min() + (n.u_max() - n.u_min()) * i / 200));
        d["curve"] = points_array(samples);
        return d;
      },
      py::arg("vertices") = py::none(), py::arg("faces") = py::none(), py::arg("method") = "auto",
      py::arg("levels") = 3, py::arg("volume") = py::none(), py::arg("labels") = std::vector<std::string>{},
      py::arg("label_table") = py::none(), py::arg("ends") = py::none());

  m.def(
      "deform",
      [](const Doubles& vertices, const Ints& faces, const Doubles& skeleton, const py::dict& curve,
         double start, double end, double scale, bool preserve_volume, double roll_deg,
         std::optional<double> cap_scale) {
        const TriangleMesh mesh = mesh_from(vertices, faces);
        const std::vector<Vec3> axis = points_from(skeleton, "skeleton", 2);
        const NurbsCurve target = nurbs_from(curve);
        if (!(start >= 0 && start < end && end <= 1))
          throw InputError("python", "start",
                           "0 <= start < end <= 1 (fractions of the curve's length) expected");
        if (!(scale > 0 && scale <= 100))
          throw InputError("python", "scale", "a number in (0, 100] expected");
        if (!std::isfinite(roll_deg)) throw InputError("python", "roll_deg", "a finite angle expected");
        if (cap_scale && !(*cap_scale >= 1 && *cap_scale <= 100))
          throw InputError("python", "cap_scale", "a number in [1, 100] expected (sections[].cap.scale)");
        // The focal caps: each of the curve's sections (or the whole stretch) widens to cap_scale over
        // its last quarter, as the structure's sections of a scene do.
        std::vector<std::pair<double, double>> sections;
        if (cap_scale && curve.contains("sections"))
          for (const py::handle& sec : curve["sections"].cast<py::list>())
            sections.emplace_back(sec["start"].cast<double>(), sec["end"].cast<double>());
        if (cap_scale && sections.empty()) sections.emplace_back(start, end);
        TriangleMesh out;
        std::size_t folding = 0;
        double stretch = 0;
        {
          py::gil_scoped_release released;
          // The unit of sampling: the mesh's mean edge length, as the flow's skeleton takes it.
          double edges = 0;
          for (const auto& t : mesh.triangles)
            for (int k = 0; k < 3; ++k)
              edges += (mesh.positions[std::size_t(t[std::size_t(k)])] -
                        mesh.positions[std::size_t(t[std::size_t((k + 1) % 3)])])
                           .norm();
          const double h = mesh.triangles.empty() ? 1.0 : edges / double(3 * mesh.triangles.size());
          const double length = ArcLength(target).total();
          const SweepCurve src(clamped_bspline(axis, 1), std::max(0.5 * h, 1e-4), Vec3(0, 0, 1), 8 * h);
          const SweepCurve tgt(target, std::max(0.5 * h, length / 20000), src.frames().front().normal, 8 * h);
          SweepOptions o;
          o.target_s0 = start * length;
          o.target_s1 = end * length;
          o.scale = scale;
          o.preserve_volume = preserve_volume;
          o.roll_deg = roll_deg;
          if (cap_scale)
            o.profile = [=](double t) {
              double k = 1;
              for (const auto& [a, b] : sections) k *= focal_cap(t, a * length, b * length, *cap_scale);
              return k;
            };
          const SweepMap map(src, tgt, o);
          out = deform_vertices(mesh, map);
          folding = folding_triangles(mesh, map);
          stretch = map.stretch();
        }
        py::dict d;
        d["vertices"] = points_array(out.positions);
        d["normals"] = points_array(out.normals);
        d["folding_triangles"] = folding;
        d["stretch"] = stretch;
        return d;
      },
      py::arg("vertices"), py::arg("faces"), py::arg("skeleton"), py::arg("curve"), py::arg("start") = 0.0,
      py::arg("end") = 1.0, py::arg("scale") = 1.0, py::arg("preserve_volume") = false,
      py::arg("roll_deg") = 0.0, py::arg("cap_scale") = py::none());

  py::class_<PyIllustration>(m, "Illustration")
      .def_property_readonly("parts",
                             [](const PyIllustration& p) {
                               py::list parts;
                               for (const Part& part : p.ill.assembly.parts) parts.append(part_dict(part));
                               return parts;
                             })
      .def_property_readonly("report",
                             [](const PyIllustration& p) { return json_loads(report_json(p.ill.report)); })
      .def_property_readonly("curve",
                             [](const PyIllustration& p) {
                               return curve_dict(p.ill.curve, p.ill.metrics, p.ill.layout_camera,
                                                 p.ill.assembly.image, 201);
                             })
      .def_property_readonly("name", [](const PyIllustration& p) { return p.name; })
      .def(
          "write",
          [](PyIllustration& p, const std::string& dir, bool still, const py::object& progress) {
            std::vector<std::string> written;
            watched(progress, [&] {
              if (dir.empty()) throw InputError("python", "dir", "a directory expected");
              // The scene's still, unless asked for none (restored however the writing ends).
              struct Restore {
                bool& flag;
                bool was;
                ~Restore() { flag = was; }
              } restore{p.ill.output.still, p.ill.output.still};
              p.ill.output.still = p.ill.output.still && still;
              OutputSet files = illustration_files(p.ill, dir, p.name);
              for (const auto& f : files.paths()) written.push_back(f.string());
              files.commit();
              return 0;
            });
            return written;
          },
          py::arg("dir"), py::arg("still") = true, py::arg("progress") = py::none())
      .def(
          "render",
          [](const PyIllustration& p, int width, int height, int spp, const py::object& progress) {
            RgbaImage img;
            watched(progress, [&] {
              const ImageSize size = p.ill.assembly.image;
              if (width <= 0) width = size.width;
              if (height <= 0) height = int(std::lround(double(width) * size.height / size.width));
              Progress shown("render", std::size_t(height));
              img = render_illustration(p.ill, width, height, spp, nullptr, &shown);
              return 0;
            });
            return image_array(img);
          },
          py::arg("width") = 0, py::arg("height") = 0, py::arg("spp") = 16, py::arg("progress") = py::none());

  m.def(
      "build",
      [](const std::string& scene, bool is_text, const std::string& base, const std::string& name,
         const py::object& progress) {
        auto p = std::make_unique<PyIllustration>();
        watched(progress, [&] {
          const Scene s = scene_from(scene, is_text, base);
          Progress shown("path", path_progress_steps(s.curve.rows * s.curve.cols));
          p->ill = build_illustration(s, {}, &shown);
          p->name = name.empty() ? std::filesystem::path(s.source).stem().string() : name;
          return 0;
        });
        return p;
      },
      py::arg("scene"), py::arg("is_text"), py::arg("base") = ".", py::arg("name") = "",
      py::arg("progress") = py::none());

  m.def(
      "render_file",
      [](const std::string& path, int width, int height, int spp, const py::object& progress) {
        RgbaImage img;
        watched(progress, [&] {
          const Assembly a = read_gltf(path);
          StillOptions o;
          o.width = width;
          o.height = height;
          if (width > 0 && height <= 0)
            o.height = int(std::lround(double(width) * a.image.height / a.image.width));
          o.spp = spp;
          Progress shown("render", std::size_t(o.height > 0 ? o.height : a.image.height));
          img = render_still(a, o, nullptr, &shown);
          return 0;
        });
        return image_array(img);
      },
      py::arg("path"), py::arg("width") = 0, py::arg("height") = 0, py::arg("spp") = 16,
      py::arg("progress") = py::none());
}

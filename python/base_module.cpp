// SPDX-License-Identifier: GPL-3.0-or-later
// serpentine._base, the light part of the Python module (docs/python.md, "Two modules"): the
// errors, the version and the meshing of NumPy arrays. It links the core and the mask mesher
// only (each module has its own copy of the core: _base logs nothing, and set_log_level is
// _serpentine's), so `import serpentine` and mesh_array on a mask load no OpenVDB, ITK, CGAL or Embree;
// other arrays are meshed by serpentine._serpentine (module.cpp), imported then.
#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "module_common.h"
#include "serpentine/core/error.h"
#include "serpentine/volume/mask_mesh.h"

namespace py = pybind11;
using namespace serpentine;
using serpentine::python::adopt_rows;

PYBIND11_MODULE(_base, m) {
  m.doc() = "Serpentine's errors and array meshing; use the package serpentine (docs/python.md)";
  m.attr("__version__") = SERPENTINE_VERSION;
  // The errors' classes, which _serpentine raises too.
  PyObject* input_error = py::exception<InputError>(m, "InputError", PyExc_ValueError).release().ptr();
  serpentine::python::translate_errors(
      input_error, py::exception<InfeasibleError>(m, "InfeasibleError", input_error).release().ptr());

  m.def(
      "mesh_array",
      [](py::array voxels, double iso, const std::vector<double>& spacing, const std::vector<double>& origin,
         int smoothing) -> py::object {
        if (voxels.ndim() != 3)
          throw InputError("python", "voxels",
                           fmt::format("a 3-D array expected, got {} dimensions", voxels.ndim()));
        for (int axis = 0; axis < 3; ++axis)
          if (voxels.shape(axis) < 1 || voxels.shape(axis) > (1 << 16))
            throw InputError("python", "voxels",
                             fmt::format("1 to 65536 voxels along each axis expected, got {} along axis {}",
                                         voxels.shape(axis), axis));
        if (!std::isfinite(iso)) throw InputError("python", "iso", "a finite number expected");
        if (spacing.size() != 3 || origin.size() != 3)
          throw InputError("python", spacing.size() != 3 ? "spacing" : "origin", "three numbers expected");
        for (double s : spacing)
          if (!(s > 0 && s < 1e6)) throw InputError("python", "spacing", "spacings in (0, 1e6) expected");
        for (double o : origin)
          if (!(std::abs(o) < 1e12)) throw InputError("python", "origin", "finite coordinates expected");
        if (smoothing < 0 || smoothing > 8) throw InputError("python", "smoothing", "0 to 8 passes expected");
        // A mask (bool or uint8) is meshed straight from its voxels (docs/volumes.md, "Meshing a
        // mask"); other values through the level set of their trilinear field, for sub-voxel
        // iso-values, by _serpentine.
        const char kind = voxels.dtype().kind();
        if (!(kind == 'b' || (kind == 'u' && voxels.dtype().itemsize() == 1))) {
          auto floats = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(voxels);
          if (!floats) {
            PyErr_Clear();
            throw InputError("python", "voxels", "numbers expected");
          }
          return py::module_::import("serpentine._serpentine")
              .attr("_mesh_field")(floats, iso, spacing, origin, smoothing);
        }
        VolumeGeometry g;
        // NumPy's order is (k, j, i), as read_volume gives it.
        g.dims = {int(voxels.shape(2)), int(voxels.shape(1)), int(voxels.shape(0))};
        g.spacing = Vec3(spacing[0], spacing[1], spacing[2]);
        g.origin = Vec3(origin[0], origin[1], origin[2]);
        const auto bytes =
            py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(voxels);
        TriangleMesh mesh;
        {
          py::gil_scoped_release released;
          MaskMeshOptions options;
          options.smoothing = smoothing;
          options.normals = false;
          mesh = mesh_mask(bytes.data(), g, iso, options);
        }
        return py::make_tuple(adopt_rows(std::move(mesh.positions)), adopt_rows(std::move(mesh.triangles)));
      },
      py::arg("voxels"), py::arg("iso") = 0.5, py::arg("spacing") = std::vector<double>{1, 1, 1},
      py::arg("origin") = std::vector<double>{0, 0, 0}, py::arg("smoothing") = 1);
}

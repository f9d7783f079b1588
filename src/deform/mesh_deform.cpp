// SPDX-License-Identifier: GPL-3.0-or-later
// The sweep deformation of mesh vertices.

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include "serpentine/core/error.h"
#include "serpentine/deform/deform.h"
#include "serpentine/volume/volume.h"

namespace serpentine {

TriangleMesh deform_vertices(const TriangleMesh& mesh, const SweepMap& map) {
  TriangleMesh out = mesh;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.positions.size(), 1024), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      out.positions[v] = map.forward(mesh.positions[v]);
  });
  compute_vertex_normals(out);
  return out;
}

}  // namespace serpentine

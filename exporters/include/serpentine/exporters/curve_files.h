// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The files of `serpentine curve`: curve.json (docs/curve.md), curve.obj and path.svg.

#include <nlohmann/json.hpp>
#include <string>

#include "serpentine/curve/metrics.h"
#include "serpentine/curve/snaking_curve.h"

namespace serpentine {

/// curve.json: `path`, `nurbs` (world coordinates), `sections` (arc-length fractions), `metrics`,
/// plus `grid`, `depths`, `camera` and `image`. Deterministic text.
std::string curve_json(const SnakingCurve& curve, const CurveMetrics& metrics, const Camera& camera,
                       const ImageSize& image);

/// The `metrics` object of curve.json and report.json: the three criteria and the geometry checks.
nlohmann::json curve_metrics_json(const CurveMetrics& metrics);

/// curve.obj: the evaluated curve as one OBJ line element of `samples` vertices (equal arc-length
/// steps, world units) in object `snaking_curve`, and the control polygon in object `control_polygon`.
std::string curve_obj(const SnakingCurve& curve, int samples = 512);

/// path.svg: the image frame, box B, grid, excluded and moved nodes, the path, the projected curve
/// drawn as a ribbon whose width follows perspective, section ends and a caption of the metrics.
std::string path_svg(const SnakingCurve& curve, const CurveMetrics& metrics, const Camera& camera,
                     const ImageSize& image);

/// "tinygltf <version>, OpenMesh <version>": the libraries the io target reads and writes with,
/// for `serpentine --version`.
std::string io_library_version();

}  // namespace serpentine

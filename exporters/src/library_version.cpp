// SPDX-License-Identifier: GPL-3.0-or-later
#include <tiny_gltf.h>

#include <OpenMesh/Core/System/config.h>

#include "serpentine/exporters/curve_files.h"

namespace serpentine {
std::string io_library_version() {
  tinygltf::Model probe;  // proves the prebuilt library links
  probe.asset.version = "2.0";
  return std::string("tinygltf ") + SERPENTINE_TINYGLTF_VERSION + ", OpenMesh " +
         std::to_string((OM_VERSION >> 16) & 0xff) + "." + std::to_string((OM_VERSION >> 8) & 0xff);
}
}  // namespace serpentine

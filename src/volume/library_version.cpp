// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/volume/library_version.h"

#include <openvdb/version.h>

#include "readers.h"

namespace serpentine {
std::string volume_library_version() {
  return std::string("OpenVDB ") + openvdb::getLibraryVersionString() + ", " + detail::itk_version();
}
}  // namespace serpentine

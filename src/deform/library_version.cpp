// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/deform/library_version.h"

#include <OpenMesh/Core/System/config.h>

#include <sstream>

namespace serpentine {
std::string deform_library_version() {
  std::ostringstream s;
  s << "OpenMesh " << ((OM_VERSION >> 16) & 0xff) << '.' << ((OM_VERSION >> 8) & 0xff);
  return s.str();
}
}  // namespace serpentine

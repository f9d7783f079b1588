// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/skeleton/library_version.h"

#include <CGAL/version.h>

namespace serpentine {
std::string skeleton_library_version() { return std::string("CGAL ") + CGAL_VERSION_STR; }
}  // namespace serpentine

// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The version of the library the volume stage is built on, for `serpentine --version`.

#include <string>

namespace serpentine {

/// "<library> <version>", as compiled in.
std::string volume_library_version();

}  // namespace serpentine

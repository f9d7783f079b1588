// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Logging (spdlog) to stderr with levels chosen by `-v` / `-q`.

#include <spdlog/spdlog.h>

namespace serpentine {

/// Sets the stderr log level from the command line: verbosity 0 = info (default), 1 = debug,
/// 2+ = trace, -1 = warnings and errors only (`-q`).
void set_log_verbosity(int verbosity);

/// The shared logger; messages look like `serpentine: info: ...`.
spdlog::logger& logger();

}  // namespace serpentine

// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/core/log.h"

#include <spdlog/sinks/stdout_sinks.h>

namespace serpentine {

spdlog::logger& logger() {
  static std::shared_ptr<spdlog::logger> log = [] {
    auto l =
        std::make_shared<spdlog::logger>("serpentine", std::make_shared<spdlog::sinks::stderr_sink_mt>());
    l->set_pattern("serpentine: %l: %v");
    l->set_level(spdlog::level::info);
    return l;
  }();
  return *log;
}

void set_log_verbosity(int verbosity) {
  auto level = spdlog::level::info;
  if (verbosity < 0) level = spdlog::level::warn;
  if (verbosity == 1) level = spdlog::level::debug;
  if (verbosity >= 2) level = spdlog::level::trace;
  logger().set_level(level);
}

}  // namespace serpentine

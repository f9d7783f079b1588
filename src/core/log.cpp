// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/core/log.h"

#include <spdlog/sinks/stdout_sinks.h>

#include "serpentine/core/progress.h"

namespace serpentine {
namespace {

/// stderr, after clearing a progress line that would otherwise run into the message.
class StderrSink final : public spdlog::sinks::stderr_sink_mt {
 public:
  void log(const spdlog::details::log_msg& msg) override {
    clear_progress_line();
    spdlog::sinks::stderr_sink_mt::log(msg);
  }
};

}  // namespace

spdlog::logger& logger() {
  static std::shared_ptr<spdlog::logger> log = [] {
    auto l = std::make_shared<spdlog::logger>("serpentine", std::make_shared<StderrSink>());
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

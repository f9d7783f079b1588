// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace serpentine {
namespace {
bool g_quiet = false;
}

Progress::Progress(std::string task, std::size_t total)
    : task_(std::move(task)), total_(total ? total : 1), last_(std::chrono::steady_clock::now()) {}

Progress::~Progress() { finish(); }

bool Progress::enabled() { return !g_quiet && isatty(STDERR_FILENO); }
void Progress::set_quiet(bool quiet) { g_quiet = quiet; }

void Progress::update(std::size_t done) {
  if (!enabled()) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_ < std::chrono::milliseconds(100) && done < total_) return;
  last_ = now;
  drawn_ = true;
  std::fprintf(stderr, "\r%s: %3zu%% (%zu/%zu)", task_.c_str(), done * 100 / total_, done, total_);
  std::fflush(stderr);
}

void Progress::finish() {
  if (!drawn_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  drawn_ = false;
}

}  // namespace serpentine

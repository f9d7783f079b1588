// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// A progress display for long work: a single rewritten stderr line when stderr is a terminal,
/// nothing otherwise (pipes, CI logs, `-q`).

#include <chrono>
#include <cstddef>
#include <string>

namespace serpentine {

/// Reports `done / total` steps of a named task. Cheap to call often: it redraws at most ten times
/// a second. Long operations take a `Progress*` (may be null) in the manner of OpenVDB's interrupter.
class Progress {
 public:
  /// @param task shown before the counter; @param total number of steps (> 0)
  Progress(std::string task, std::size_t total);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// Marks `done` steps finished (monotonic).
  void update(std::size_t done);
  /// Clears the line.
  void finish();

  /// Whether progress lines are drawn at all (stderr is a terminal and not quieted).
  static bool enabled();
  /// Turns progress off globally (`-q`).
  static void set_quiet(bool quiet);

 private:
  std::string task_;
  std::size_t total_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace serpentine

// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// A progress display for long work: a single rewritten stderr line when stderr is a terminal,
/// nothing otherwise (pipes, CI logs, `-q`).

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "serpentine/core/error.h"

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

  /// Marks `done` steps finished (monotonic). @throw Cancelled when the listener says to stop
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
  bool told_ = false;  ///< the listener was told once: later updates are throttled
  std::chrono::steady_clock::time_point last_;
};

/// Names a phase of long work that has no steps to count, for as long as it runs: from its second
/// second on, "task: 3 s" on the progress line, redrawn every half second by a thread of its own
/// (none is started when progress is off). The line is cleared when it ends.
/// \code
///   { const Activity shown("sweep the cross-section"); sweep(...); }
/// \endcode
class Activity {
 public:
  /// @throw Cancelled when the progress listener says to stop
  explicit Activity(std::string task);
  ~Activity();
  Activity(const Activity&) = delete;
  Activity& operator=(const Activity&) = delete;

 private:
  struct Ticker;
  std::unique_ptr<Ticker> ticker_;
};

/// The work was cancelled by the progress listener (the Python module's Ctrl-C or callback).
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
};

/// Told of the progress of long work, whatever the terminal: every Progress::update (at most ten
/// times a second, and the last) as (task, done, total), and every Activity as it starts as
/// (task, 0, 0). It may be called from any thread. Returning false cancels the work: the update
/// (or the Activity's constructor) throws Cancelled.
using ProgressListener = std::function<bool(const std::string& task, std::size_t done, std::size_t total)>;

/// Sets the process's one listener (an empty function: none); returns the one it replaces.
ProgressListener set_progress_listener(ProgressListener listener);

/// The task of the Progress or Activity started last (empty before any): what the program names
/// when work fails without saying what it was doing (not enough memory).
std::string last_task();

/// Clears a progress line if one is drawn, so a log message starts at the line's beginning (the
/// logger's sink calls it; the line is redrawn at its next update).
void clear_progress_line();

}  // namespace serpentine

// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/core/progress.h"

#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>

namespace serpentine {
namespace {
bool g_quiet = false;
std::atomic<bool> g_line_drawn{false};  // a progress line is on stderr, not yet cleared
std::mutex g_line_mutex;                // one writer of the progress line at a time
std::mutex g_listener_mutex;
ProgressListener g_listener;
std::mutex g_task_mutex;
std::string g_last_task;

void note_task(const std::string& task) {
  const std::lock_guard<std::mutex> lock(g_task_mutex);
  g_last_task = task;
}

/// Tells the listener, if any. @throw Cancelled when it says to stop
void tell(const std::string& task, std::size_t done, std::size_t total) {
  ProgressListener listener;
  {
    const std::lock_guard<std::mutex> lock(g_listener_mutex);
    listener = g_listener;
  }
  if (listener && !listener(task, done, total)) throw Cancelled();
}
}  // namespace

ProgressListener set_progress_listener(ProgressListener listener) {
  const std::lock_guard<std::mutex> lock(g_listener_mutex);
  std::swap(g_listener, listener);
  return listener;
}

std::string last_task() {
  const std::lock_guard<std::mutex> lock(g_task_mutex);
  return g_last_task;
}

void clear_progress_line() {
  if (!g_line_drawn.exchange(false)) return;
  const std::lock_guard<std::mutex> lock(g_line_mutex);
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
}

Progress::Progress(std::string task, std::size_t total)
    : task_(std::move(task)), total_(total ? total : 1), last_(std::chrono::steady_clock::now()) {
  note_task(task_);
}

Progress::~Progress() { finish(); }

bool Progress::enabled() { return !g_quiet && isatty(STDERR_FILENO); }
void Progress::set_quiet(bool quiet) { g_quiet = quiet; }

void Progress::update(std::size_t done) {
  const auto now = std::chrono::steady_clock::now();
  if (told_ && now - last_ < std::chrono::milliseconds(100) && done < total_) return;
  last_ = now;
  told_ = true;
  tell(task_, done, total_);
  if (!enabled()) return;
  drawn_ = true;
  const std::lock_guard<std::mutex> lock(g_line_mutex);
  std::fprintf(stderr, "\r%s: %3zu%% (%zu/%zu)", task_.c_str(), done * 100 / total_, done, total_);
  std::fflush(stderr);
  g_line_drawn = true;
}

void Progress::finish() {
  if (!drawn_) return;
  drawn_ = false;
  clear_progress_line();
}

struct Activity::Ticker {
  std::string task;
  std::mutex mutex;
  std::condition_variable wake;
  bool done = false;
  std::thread thread;
};

Activity::Activity(std::string task) {
  note_task(task);
  tell(task, 0, 0);
  if (!Progress::enabled()) return;
  ticker_ = std::make_unique<Ticker>();
  ticker_->task = std::move(task);
  ticker_->thread = std::thread([t = ticker_.get()] {
    const auto start = std::chrono::steady_clock::now();
    std::unique_lock<std::mutex> lock(t->mutex);
    // Quiet for the first second, then twice a second until done.
    for (auto next = start + std::chrono::seconds(1);
         !t->wake.wait_until(lock, next, [t] { return t->done; }); next += std::chrono::milliseconds(500)) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const std::lock_guard<std::mutex> line(g_line_mutex);
      std::fprintf(stderr, "\r%s: %.0f s\033[K", t->task.c_str(), s);
      std::fflush(stderr);
      g_line_drawn = true;
    }
  });
}

Activity::~Activity() {
  if (!ticker_) return;
  {
    const std::lock_guard<std::mutex> lock(ticker_->mutex);
    ticker_->done = true;
  }
  ticker_->wake.notify_one();
  ticker_->thread.join();
  clear_progress_line();
}

}  // namespace serpentine

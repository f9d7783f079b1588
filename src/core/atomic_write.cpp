// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/core/atomic_write.h"

#include <fcntl.h>
#include <sys/file.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstring>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <system_error>

#include "serpentine/core/error.h"

namespace serpentine {
namespace fs = std::filesystem;

namespace {

// Interrupts: the signal handler and NoInterrupt share these two (lock-free atomics are
// async-signal-safe). The handler records the signal first and then looks at the depth; a section
// lowers the depth first and then looks for a signal, so no interrupt is lost between the two.
std::atomic<int> g_depth{0};
std::atomic<int> g_pending{0};
// Set when an output set is in place: the command's work is done, and an interrupt from then on
// is held so that the command ends as it succeeded. Exit code 130 or 143 always means nothing was
// written (a SIGINT in the last instant of a commit exited 130 with the new files in place).
std::atomic<bool> g_written{false};

[[noreturn]] void exit_interrupted(int sig) {
  const char* line = sig == SIGINT ? "serpentine: interrupted (SIGINT); nothing was written\n"
                                   : "serpentine: terminated (SIGTERM); nothing was written\n";
  ssize_t ignored = ::write(STDERR_FILENO, line, std::strlen(line));
  (void)ignored;
  ::_exit(128 + sig);
}

extern "C" void on_interrupt(int sig) {
  g_pending.store(sig);
  if (g_depth.load() == 0 && !g_written.load()) exit_interrupted(sig);
}

std::string suffix() { return std::to_string(getpid()); }
fs::path temporary_for(const fs::path& path) { return path.string() + ".tmp-" + suffix(); }
fs::path backup_for(const fs::path& path) { return path.string() + ".old-" + suffix(); }

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

bool present(const fs::path& p) {
  std::error_code ec;
  return fs::symlink_status(p, ec).type() != fs::file_type::not_found && !ec;
}

// An exclusive lock on a directory (flock on its descriptor) for as long as it lives: two commands
// committing into the same directory take turns, so their files never interleave.
class DirectoryLock {
 public:
  explicit DirectoryLock(const fs::path& dir) : fd_(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)) {
    if (fd_ >= 0) ::flock(fd_, LOCK_EX);
  }
  ~DirectoryLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the lock
  }
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_;
};

}  // namespace

void exit_on_interrupt() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  // A file-size limit (ulimit -f) makes a write fail with EFBIG instead of killing the process, so
  // it is reported like a full disk and rolled back.
  std::signal(SIGXFSZ, SIG_IGN);
}

NoInterrupt::NoInterrupt() { ++g_depth; }

NoInterrupt::~NoInterrupt() {
  if (--g_depth == 0 && g_pending.load() != 0 && !g_written.load()) exit_interrupted(g_pending.load());
}

void OutputSet::add(fs::path path, std::string contents) {
  files_.emplace_back(std::move(path), std::move(contents));
}

std::vector<fs::path> OutputSet::paths() const {
  std::vector<fs::path> out;
  for (const auto& f : files_) out.push_back(f.first);
  return out;
}

void OutputSet::commit() {
  if (committed_) throw InternalError("an output set committed twice");
  const NoInterrupt no_interrupt;  // an interrupt waits until the set is in place or rolled back

  // What was done, to be undone on failure, newest first.
  std::vector<fs::path> temporaries, created_dirs;
  std::vector<std::pair<fs::path, bool>> placed;  // target, whether an earlier file was moved aside
  auto roll_back = [&] {
    for (auto it = placed.rbegin(); it != placed.rend(); ++it) {
      std::error_code ec;
      if (it->second)
        fs::rename(backup_for(it->first), it->first, ec);  // the earlier file back over the new one
      else
        fs::remove(it->first, ec);
    }
    for (const auto& t : temporaries) remove_quietly(t);
    for (auto it = created_dirs.rbegin(); it != created_dirs.rend(); ++it) remove_quietly(*it);
  };
  auto fail = [&](const fs::path& path, const std::string& what) {
    roll_back();
    throw IoError(path.string(), what);
  };

  // Step 0: the directories (each one made is remembered) and their locks; every target either
  // absent or a file that may be replaced, checked before anything is written.
  std::set<fs::path> dirs;
  for (const auto& f : files_) dirs.insert(f.first.has_parent_path() ? f.first.parent_path() : fs::path("."));
  for (const auto& dir : dirs) {
    std::vector<fs::path> missing;
    for (fs::path d = dir; !d.empty() && !present(d); d = d.parent_path()) {
      missing.push_back(d);
      if (d == d.parent_path()) break;
    }
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
      std::error_code ec;
      fs::create_directory(*it, ec);
      if (ec) fail(*it, "cannot create directory: " + ec.message());
      created_dirs.push_back(*it);
    }
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) fail(dir, "a directory to write into expected, got a file");
  }
  std::vector<std::unique_ptr<DirectoryLock>> locks;  // in sorted order: no two commands deadlock
  for (const auto& dir : dirs) locks.push_back(std::make_unique<DirectoryLock>(dir));
  for (const auto& f : files_) {
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(f.first, ec);
    if (st.type() != fs::file_type::not_found && st.type() != fs::file_type::regular &&
        st.type() != fs::file_type::symlink)
      fail(f.first, "cannot be replaced: something other than a file is in the way");
  }

  // Step 1: every file to its temporary beside its target, in parallel (copying into the page
  // cache is the kernel's CPU time: a twentieth of the demo, with the other core idle); the first
  // failure in the set's order is the one reported.
  for (const auto& f : files_) temporaries.push_back(temporary_for(f.first));
  std::vector<const char*> failures(files_.size(), nullptr);
  tbb::parallel_for(std::size_t(0), files_.size(), [&](std::size_t i) {
    const std::string& contents = files_[i].second;
    std::ofstream out(temporaries[i], std::ios::binary | std::ios::trunc);
    if (!out) {
      failures[i] = "cannot be written";
      return;
    }
    out.write(contents.data(), std::streamsize(contents.size()));
    out.close();
    if (!out) failures[i] = "write failed (disk full or file too large)";
  });
  for (std::size_t i = 0; i < files_.size(); ++i)
    if (failures[i]) fail(files_[i].first, failures[i]);
  // Step 2: each into place, an earlier file of the same name moved aside first.
  for (const auto& [path, contents] : files_) {
    std::error_code ec;
    const bool had = present(path);
    if (had) {
      fs::rename(path, backup_for(path), ec);
      if (ec) fail(path, "cannot be replaced: " + ec.message());
    }
    fs::rename(temporary_for(path), path, ec);
    if (ec) {
      if (had) fs::rename(backup_for(path), path, ec);
      fail(path, "cannot be renamed into place: " + ec.message());
    }
    placed.emplace_back(path, had);
  }
  // An interrupt that came during the commit: the set is rolled back before the program exits
  // (by no_interrupt's end), so an interrupted command never leaves its output, whole or not.
  if (g_pending.load() != 0) {
    roll_back();
    return;
  }
  // Step 3: the set is in place; the earlier files go.
  for (const auto& [path, had] : placed)
    if (had) remove_quietly(backup_for(path));
  for (auto& f : files_) std::string().swap(f.second);  // the bytes are on disk; the paths stay
  committed_ = true;
  g_written.store(true);  // before no_interrupt ends: a held interrupt no longer exits
}

void write_file_atomically(const fs::path& path, const std::string& contents) {
  OutputSet out;
  out.add(path, contents);
  out.commit();
}

InputKind check_input_file(const fs::path& path, bool allow_directory) {
  const std::string source = path.string();
  if (path.empty()) throw InputError("", "file", "a file path expected, got an empty one");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // follows symlinks
  if (ec) {
    if (ec == std::errc::too_many_symbolic_link_levels)
      throw InputError(source, "file", "a file expected; the path is a loop of symbolic links");
    if (ec == std::errc::no_such_file_or_directory || ec == std::errc::not_a_directory)
      throw InputError(source, "file", "does not exist");
    throw InputError(source, "file", "cannot be read: " + ec.message());
  }
  switch (st.type()) {
    case fs::file_type::regular:
      return InputKind::file;
    case fs::file_type::directory:
      if (allow_directory) return InputKind::directory;
      throw InputError(source, "file", "a file expected, got a directory");
    case fs::file_type::not_found:
      throw InputError(source, "file", "does not exist");
    case fs::file_type::fifo:
      throw InputError(source, "file", "a regular file expected, got a FIFO (named pipe)");
    case fs::file_type::character:
    case fs::file_type::block:
      throw InputError(source, "file", "a regular file expected, got a device");
    case fs::file_type::socket:
      throw InputError(source, "file", "a regular file expected, got a socket");
    default:
      throw InputError(source, "file", "a regular file expected");
  }
}

fs::path detached_file(const fs::path& header, const std::string& name, const std::string& field) {
  fs::path dir, file;
  try {
    dir = fs::weakly_canonical(fs::absolute(header).parent_path());
    file = fs::weakly_canonical(dir / name);
  } catch (const fs::filesystem_error& e) {
    throw InputError(header.string(), field,
                     "a data file expected, got '" + name + "': " +
                         (e.code() == std::errc::too_many_symbolic_link_levels ? "a loop of symbolic links"
                                                                               : e.code().message()));
  }
  const auto mismatch = std::mismatch(dir.begin(), dir.end(), file.begin(), file.end());
  if (name.empty() || fs::path(name).is_absolute() || mismatch.first != dir.end())
    throw InputError(header.string(), field,
                     "a data file beside the header or in a folder below it expected, got '" + name + "'");
  return file;
}

std::string read_file(const fs::path& path) {
  check_input_file(path);
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) throw InputError(path.string(), "file", "cannot be read");
  std::string bytes(size, '\0');
  in.read(bytes.data(), std::streamsize(size));
  if (std::uintmax_t(in.gcount()) != size)
    throw InputError(path.string(), "file", "cannot be read (it changed while being read)");
  return bytes;
}

}  // namespace serpentine

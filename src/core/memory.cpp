// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/core/memory.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include "serpentine/core/error.h"

namespace serpentine {
namespace {

// A "Name:   1234 kB" field of /proc/meminfo or /proc/self/status, in bytes; -1 when absent.
double proc_field(const char* file, const std::string& name) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(name + ":", 0) != 0) continue;
    std::istringstream fields(line.substr(name.size() + 1));
    double kb = -1;
    fields >> kb;
    return kb * 1024;
  }
  return -1;
}

}  // namespace

std::uint64_t memory_available() {
  double available = proc_field("/proc/meminfo", "MemAvailable");
  const double swap = proc_field("/proc/meminfo", "SwapFree");
  if (available < 0)
    available = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGESIZE));
  else if (swap > 0)
    available += swap;
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    const double mapped = std::max(0.0, proc_field("/proc/self/status", "VmSize"));
    available = std::min(available, std::max(0.0, double(limit.rlim_cur) - mapped));
  }
  return std::uint64_t(std::max(0.0, available));
}

std::string format_bytes(double bytes) {
  static const char* const units[] = {"MiB", "GiB", "TiB", "PiB", "EiB"};
  double v = bytes / (1024.0 * 1024);
  int u = 0;
  while (v >= 1024 && u < 4) v /= 1024, ++u;
  return fmt::format("{:.3g} {}", v, units[u]);
}

void require_memory(double bytes, const std::string& what, const std::string& source,
                    const std::string& field) {
  const double available = double(memory_available());
  if (!(bytes <= 0.8 * available))  // NaN too; a fifth kept for the rest of the work
    throw InputError(source, field,
                     "not enough memory for " + what + ": needs " + format_bytes(bytes) + ", " +
                         format_bytes(available) + " free");
}

}  // namespace serpentine

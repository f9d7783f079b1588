// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Scratch files for the volume tests: a private directory per test program, and volumes written
// through encode_volume as a user's files would be.
#include <unistd.h>

#include <filesystem>
#include <string>

#include "serpentine/core/atomic_write.h"
#include "serpentine/volume/volume_io.h"

namespace serpentine::test {

inline std::filesystem::path scratch(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("serpentine_test_volume_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

/// Writes what encode_volume returns; gives the main file's path.
inline std::filesystem::path write_volume(const Volume& v, const std::string& name) {
  const auto path = scratch(name);
  for (const auto& [file, bytes] : encode_volume(v, path)) write_file_atomically(file, bytes);
  return path;
}

}  // namespace serpentine::test

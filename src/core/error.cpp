// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/core/error.h"

namespace serpentine {

InputError::InputError(std::string source, std::string field, std::string expected)
    : std::runtime_error(source + ": " + field + ": " + expected),
      source_(std::move(source)),
      field_(std::move(field)),
      expected_(std::move(expected)) {}

InputError InputError::with_source(const std::string& source) const {
  return InputError(source, field_, expected_);
}

IoError::IoError(const std::string& path, const std::string& what) : std::runtime_error(path + ": " + what) {}

}  // namespace serpentine

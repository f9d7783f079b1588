// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/core/error.h"

namespace serpentine {
namespace {

std::string input_line(const std::string& source, const std::string& field, const std::string& expected) {
  std::string line = source.empty() ? std::string() : source + ": ";
  if (!field.empty()) line += field + ": ";
  return line + expected;
}

}  // namespace

InputError::InputError(std::string source, std::string field, std::string expected)
    : Error(input_line(source, field, expected)),
      source_(std::move(source)),
      field_(std::move(field)),
      expected_(std::move(expected)) {}

InputError InputError::with_source(const std::string& source) const {
  return InputError(source, field_, expected_);
}

IoError::IoError(const std::string& path, const std::string& what) : Error(path + ": " + what) {}

}  // namespace serpentine

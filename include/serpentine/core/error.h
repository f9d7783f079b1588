// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Typed exceptions thrown by every Serpentine library, all derived from serpentine::Error. The
/// program catches them once in `main`, prints one line and exits: 2 for InputError (bad input), 1
/// for anything else (docs/architecture.md, "Errors").

#include <stdexcept>
#include <string>

namespace serpentine {

/// The base of every error Serpentine throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input: a file, a field in it, and what was expected. `what()` is
/// `<source>: <field>: <expected>`, the line the program prints after `serpentine: error: `.
/// A library function that knows the field but not the file leaves `source` empty; the scene reader
/// or the command line attaches it once (`with_source`).
class InputError : public Error {
 public:
  /// @param source the file (or `command line`) the bad value came from; empty when not known here
  /// @param field  the field, as a JSON-pointer-like path (`curve.grid[1]`) or option (`--grid`)
  /// @param expected what was expected, or what is wrong, in a few words
  InputError(std::string source, std::string field, std::string expected);

  const std::string& source() const noexcept { return source_; }
  const std::string& field() const noexcept { return field_; }
  const std::string& expected() const noexcept { return expected_; }

  /// The same error attributed to another source (a library function knows the field, the caller
  /// knows the file).
  InputError with_source(const std::string& source) const;

 private:
  std::string source_, field_, expected_;
};

/// A request that is well-formed but has no solution (no Hamiltonian path, a grid cut in two).
/// It is bad input: exit code 2.
class InfeasibleError : public InputError {
 public:
  using InputError::InputError;
};

/// Reading or writing a file failed (permissions, disk full, missing directory).
class IoError : public Error {
 public:
  /// @param path the file; @param what what failed
  IoError(const std::string& path, const std::string& what);
};

/// A failure inside Serpentine or a library it calls that no input should cause (a broken
/// precondition, a device that cannot be created): exit code 1.
class InternalError : public Error {
 public:
  using Error::Error;
};

}  // namespace serpentine

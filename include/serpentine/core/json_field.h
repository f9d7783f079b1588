// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Typed, range-checked reads from a JSON document, each error naming the field's path: the one
/// reader of the scene file and the raw-volume sidecar. Header-only over nlohmann-json; include it
/// from .cpp files only (a target that includes it links nlohmann_json).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "serpentine/core/error.h"
#include "serpentine/core/geometry.h"

namespace serpentine {

/// A JSON value with its path in the document (`curve.depth.change`, `curve.exclude[2]`).
class JsonField {
 public:
  JsonField(const nlohmann::json& value, std::string path, const std::string& source)
      : v_(value), path_(std::move(path)), source_(source) {}

  [[noreturn]] void fail(const std::string& expected) const { throw InputError(source_, path_, expected); }
  const std::string& path() const { return path_; }
  const nlohmann::json& json() const { return v_; }
  bool is_null() const { return v_.is_null(); }

  /// Requires an object whose keys are all in `allowed`.
  const JsonField& object(const std::set<std::string>& allowed) const {
    if (!v_.is_object()) fail("an object expected, got " + type_name());
    for (const auto& item : v_.items())
      if (!allowed.count(item.key())) {
        std::string keys;
        for (const auto& k : allowed) keys += (keys.empty() ? "" : ", ") + k;
        JsonField(item.value(), child_path(item.key()), source_).fail("unknown key (allowed: " + keys + ")");
      }
    return *this;
  }
  bool has(const std::string& key) const { return v_.is_object() && v_.contains(key); }
  JsonField operator[](const std::string& key) const {
    if (!has(key)) JsonField(nullptr, child_path(key), source_).fail("required field is missing");
    return JsonField(v_.at(key), child_path(key), source_);
  }
  JsonField operator[](std::size_t i) const {
    return JsonField(v_.at(i), path_ + "[" + std::to_string(i) + "]", source_);
  }

  std::size_t array(std::size_t min_size, std::size_t max_size) const {
    if (!v_.is_array()) fail("an array expected, got " + type_name());
    if (v_.size() < min_size || v_.size() > max_size)
      fail(min_size == max_size ? "an array of " + std::to_string(min_size) + " values expected"
                                : "an array of " + std::to_string(min_size) + " to " +
                                      std::to_string(max_size) + " values expected");
    return v_.size();
  }
  double number(double lo, double hi, bool open_lo = false) const {
    if (!v_.is_number()) fail("a number expected, got " + type_name());
    const double x = v_.get<double>();
    if (!(open_lo ? x > lo : x >= lo) || !(x <= hi))
      fail("a number in " + std::string(open_lo ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + "] expected, got " +
           fmt(x));
    return x;
  }
  int integer(int lo, int hi) const {
    if (!v_.is_number_integer()) fail("an integer expected, got " + type_name());
    const long long x = v_.get<long long>();
    if (x < lo || x > hi)
      fail("an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] expected, got " +
           std::to_string(x));
    return int(x);
  }
  bool boolean() const {
    if (!v_.is_boolean()) fail("true or false expected, got " + type_name());
    return v_.get<bool>();
  }
  /// An array of exactly `n` numbers, each finite and in [-lim, lim].
  std::vector<double> numbers(std::size_t n, double lim = 1e300) const {
    array(n, n);
    std::vector<double> out;
    for (std::size_t i = 0; i < n; ++i) out.push_back((*this)[i].number(-lim, lim));
    return out;
  }
  /// An unsigned integer (a byte count, an index) no larger than `hi`.
  std::size_t count(std::size_t hi) const {
    if (!v_.is_number_unsigned()) fail("an integer >= 0 expected, got " + type_name());
    const auto x = v_.get<std::uint64_t>();
    if (x > hi) fail("an integer <= " + std::to_string(hi) + " expected, got " + std::to_string(x));
    return std::size_t(x);
  }
  /// A non-empty string.
  std::string text() const {
    if (!v_.is_string() || v_.get<std::string>().empty())
      fail("a non-empty string expected, got " + type_name());
    return v_.get<std::string>();
  }
  std::string one_of(const std::set<std::string>& choices) const {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : " or ") + ("\"" + c + "\"");
    if (!v_.is_string() || !choices.count(v_.get<std::string>())) fail(list + " expected");
    return v_.get<std::string>();
  }
  /// One of the named choices, as its enum value (the names in errors as one_of lists them).
  template <class E>
  E choice(const std::vector<std::pair<const char*, E>>& choices) const {
    std::set<std::string> names;
    for (const auto& c : choices) names.insert(c.first);
    const std::string name = one_of(names);
    for (const auto& c : choices)
      if (name == c.first) return c.second;
    return choices.front().second;  // unreachable: one_of accepted a listed name
  }
  Vec2 vec2(double lim = 1e7) const {
    array(2, 2);
    return {(*this)[0].number(-lim, lim), (*this)[1].number(-lim, lim)};
  }
  Vec3 vec3(double lim = 1e9) const {
    array(3, 3);
    return {(*this)[0].number(-lim, lim), (*this)[1].number(-lim, lim), (*this)[2].number(-lim, lim)};
  }

 private:
  std::string child_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  std::string type_name() const { return v_.is_null() ? "null" : v_.type_name(); }
  static std::string fmt(double x) {
    std::string s = std::to_string(x);
    while (s.size() > 1 && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  }

  const nlohmann::json& v_;
  std::string path_;
  const std::string& source_;
};

}  // namespace serpentine

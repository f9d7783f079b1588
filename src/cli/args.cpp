// SPDX-License-Identifier: GPL-3.0-or-later
#include <cmath>
#include <cstdlib>
#include <sstream>

#include <fmt/format.h>

#include "command.h"
#include "serpentine/core/error.h"

namespace serpentine::cli {
namespace {

/// Splits "a<sep>b<sep>..." into exactly `count` numbers; false when it does not parse.
bool split_numbers(const std::string& text, char sep, std::size_t count, std::vector<double>& out) {
  std::stringstream ss(text);
  std::string item;
  out.clear();
  while (std::getline(ss, item, sep)) {
    std::size_t used = 0;
    try {
      out.push_back(std::stod(item, &used));
    } catch (const std::exception&) {
      return false;
    }
    if (used != item.size() || !std::isfinite(out.back())) return false;
  }
  return out.size() == count && (text.empty() || text.back() != sep);
}

bool is_integer(double x) { return std::floor(x) == x && std::abs(x) < 1e6; }

}  // namespace

std::pair<int, int> parse_grid_size(const std::string& text, const std::string& option) {
  std::vector<double> v;
  if (!split_numbers(text, 'x', 2, v) || !is_integer(v[0]) || !is_integer(v[1]) || v[0] < 1 || v[1] < 1)
    throw InputError("command line", option,
                     "ROWSxCOLS with whole numbers >= 1 expected (e.g. 3x4), got '" + text + "'");
  return {int(v[0]), int(v[1])};
}

Cell parse_cell(const std::string& text, const std::string& option) {
  std::vector<double> v;
  if (!split_numbers(text, ',', 2, v) || !is_integer(v[0]) || !is_integer(v[1]) || v[0] < 0 || v[1] < 0)
    throw InputError("command line", option,
                     "ROW,COL with whole numbers >= 0 expected (e.g. 2,3), got '" + text + "'");
  return {int(v[0]), int(v[1])};
}

Box2 parse_box(const std::string& text, const std::string& option) {
  std::vector<double> v;
  if (!split_numbers(text, ',', 4, v) || !(v[2] > v[0]) || !(v[3] > v[1]))
    throw InputError("command line", option,
                     "X0,Y0,X1,Y1 pixels with X0 < X1 and Y0 < Y1 expected, got '" + text + "'");
  return {v[0], v[1], v[2], v[3]};
}

Vec3 parse_vec3(const std::string& text, const std::string& option) {
  std::vector<double> v;
  if (!split_numbers(text, ',', 3, v))
    throw InputError("command line", option, "X,Y,Z expected (three numbers), got '" + text + "'");
  return {v[0], v[1], v[2]};
}

CLI::Validator non_empty_path() {
  return CLI::Validator(
      [](std::string& v) { return v.empty() ? std::string("a path expected, got an empty one") : ""; }, "");
}

CLI::Validator number_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& v) {
        // CLI11's Range lets NaN through (every comparison with it is false): a finite number only.
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (v.empty() || *end != '\0' || !std::isfinite(x) || x < lo || x > hi)
          return "a number in [" + fmt::format("{}", lo) + ", " + fmt::format("{}", hi) +
                 "] expected, got '" + v + "'";
        return std::string();
      },
      "NUMBER in [" + fmt::format("{}", lo) + " - " + fmt::format("{}", hi) + "]");
}

CLI::Validator plain_file_name() {
  return CLI::Validator(
      [](std::string& v) {
        if (v.empty() || v == "." || v == ".." || v.find('/') != std::string::npos ||
            v.find('\0') != std::string::npos)
          return "a plain file name expected (no directory part), got '" + v + "'";
        return std::string();
      },
      "");
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) items.push_back(item);
  return items;
}

std::vector<double> parse_number_list(const std::string& text, const std::string& option, std::size_t count,
                                      const std::string& what) {
  std::vector<double> v;
  if (!split_numbers(text, ',', count, v))
    throw InputError("command line", option, what + " expected, got '" + text + "'");
  return v;
}

}  // namespace serpentine::cli

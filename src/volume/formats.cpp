// SPDX-License-Identifier: GPL-3.0-or-later
// The bytes Serpentine parses itself: the raw sidecar header and raw voxels, label lookup tables and
// the INRIMAGE-4 header, with the checks every reader shares. No ITK, CGAL or OpenVDB here, so the
// fuzz harnesses (tests/fuzz) build against this file alone, with any compiler.
#include <fmt/format.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>

#include "readers.h"
#include "serpentine/core/error.h"
#include "serpentine/core/json_field.h"
#include "serpentine/core/memory.h"
#include "serpentine/volume/formats.h"

namespace serpentine {

bool has_suffix(const std::filesystem::path& path, const char* suffix) {
  std::string name = path.filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  const std::size_t n = std::strlen(suffix);
  return name.size() >= n && name.compare(name.size() - n, n, suffix) == 0;
}

namespace detail {

std::size_t scalar_size(ScalarType type) {
  switch (type) {
    case ScalarType::u8:
    case ScalarType::i8:
      return 1;
    case ScalarType::u16:
    case ScalarType::i16:
      return 2;
    case ScalarType::u32:
    case ScalarType::i32:
    case ScalarType::f32:
      return 4;
    case ScalarType::f64:
      return 8;
  }
  return 4;
}

std::vector<float> to_float(const void* data, ScalarType type, std::size_t count, const std::string& source) {
  std::vector<float> out(count);
  auto convert = [&](auto tag) {
    using T = decltype(tag);
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < count; ++i) {
      T v;
      std::memcpy(&v, bytes + i * sizeof(T), sizeof(T));
      out[i] = static_cast<float>(v);
    }
  };
  visit_scalar(type, convert);
  if (type == ScalarType::f32 || type == ScalarType::f64) {
    const auto bad = std::find_if(out.begin(), out.end(), [](float v) { return !std::isfinite(v); });
    if (bad != out.end())
      throw InputError(source, "data",
                       fmt::format("finite values expected, voxel {} is {}", bad - out.begin(), *bad));
  }
  return out;
}

std::string from_float(const float* first, std::size_t count, ScalarType type) {
  std::string bytes(count * scalar_size(type), '\0');
  visit_scalar(type, [&](auto tag) {
    using T = decltype(tag);
    for (std::size_t i = 0; i < count; ++i) {
      const T v = static_cast<T>(first[i]);
      std::memcpy(&bytes[i * sizeof(T)], &v, sizeof(T));
    }
  });
  return bytes;
}

void check_geometry(const VolumeGeometry& g, ScalarType type, const std::string& source) {
  for (int a = 0; a < 3; ++a) {
    if (g.dims[a] < 1) throw InputError(source, fmt::format("dims[{}]", a), "at least 1 voxel expected");
    // Bounded as well as finite: an origin or a spacing of 1e308 passed here and stopped OpenVDB
    // ("Non-zero scale values required") with an internal error.
    if (!(g.spacing[a] > 0) || !(g.spacing[a] <= 1e6))
      throw InputError(source, fmt::format("spacing[{}]", a),
                       fmt::format("a positive voxel size up to 1e6 expected, got {}", g.spacing[a]));
    if (!(std::abs(g.origin[a]) <= 1e12))
      throw InputError(source, fmt::format("origin[{}]", a),
                       fmt::format("a finite number within 1e12 expected, got {}", g.origin[a]));
  }
  if (!g.direction.allFinite() || std::abs(g.direction.determinant()) < 1e-6)
    throw InputError(source, "direction", "an invertible 3×3 direction matrix expected");
  // Refuse before allocating: the file's data, our float copy and the reader's buffer.
  const double voxels = static_cast<double>(g.dims[0]) * g.dims[1] * g.dims[2];
  const double bytes = voxels * (sizeof(float) + scalar_size(type));
  if (bytes > 1e18)
    throw InputError(source, "dims", fmt::format("a volume of {:.3g} voxels is too large", voxels));
  require_memory(bytes, "the volume", source, "dims");
}

InrHeader parse_inr_header(const std::string& bytes, const std::string& source) {
  std::istringstream in(bytes);
  std::string line;
  if (!std::getline(in, line) || line != "#INRIMAGE-4#{")
    throw InputError(source, "header", "an INRIMAGE-4 file expected (first line \"#INRIMAGE-4#{\")");
  InrHeader h;
  long long dims[3] = {0, 0, 0};
  std::string kind;
  int bits = 0;
  bool ended = false;
  auto number = [&](const std::string& field, const std::string& text) {
    std::istringstream value(text);
    double v = 0;
    if (!(value >> v)) throw InputError(source, field, "a number expected, got '" + text + "'");
    return v;
  };
  while (std::getline(in, line)) {
    if (line.rfind("##}", 0) == 0) {
      ended = true;
      break;
    }
    const auto eq = line.find('=');
    if (line.empty() || line[0] == '#' || eq == std::string::npos) continue;
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (key == "XDIM" || key == "YDIM" || key == "ZDIM") {
      const double v = number(key, value);
      if (!(v >= 1 && v <= 1 << 30)) throw InputError(source, key, "1 to 2^30 voxels expected, got " + value);
      dims[key[0] - 'X'] = static_cast<long long>(v);
    } else if (key == "VDIM") {
      h.vdim = static_cast<int>(number(key, value));
      if (h.vdim != 1) throw InputError(source, "VDIM", "a scalar image (VDIM=1) expected, got " + value);
    } else if (key == "VX" || key == "VY" || key == "VZ") {
      const double v = number(key, value);
      if (!(v > 0 && v < 1e9)) throw InputError(source, key, "a positive voxel size expected, got " + value);
      h.geometry.spacing[key[1] - 'X'] = v;
    } else if (key == "TX" || key == "TY" || key == "TZ") {
      h.geometry.origin[key[1] - 'X'] = number(key, value);
    } else if (key == "TYPE") {
      kind = value;
    } else if (key == "PIXSIZE") {
      bits = static_cast<int>(number(key, value));
    }
  }
  if (!ended) throw InputError(source, "header", "truncated: no \"##}\" line ends it");
  const std::streamoff end = in.tellg();
  h.header_bytes = end < 0 ? bytes.size() : static_cast<std::size_t>(end);
  for (int a = 0; a < 3; ++a) {
    if (dims[a] == 0) throw InputError(source, std::string(1, static_cast<char>('X' + a)) + "DIM", "missing");
    h.geometry.dims[a] = static_cast<int>(dims[a]);
  }
  if (kind == "float" && bits == 32)
    h.type = ScalarType::f32;
  else if (kind == "float" && bits == 64)
    h.type = ScalarType::f64;
  else if (kind == "unsigned fixed" && bits == 8)
    h.type = ScalarType::u8;
  else if (kind == "unsigned fixed" && bits == 16)
    h.type = ScalarType::u16;
  else if (kind == "unsigned fixed" && bits == 32)
    h.type = ScalarType::u32;
  else if (kind == "signed fixed" && bits == 8)
    h.type = ScalarType::i8;
  else if (kind == "signed fixed" && bits == 16)
    h.type = ScalarType::i16;
  else if (kind == "signed fixed" && bits == 32)
    h.type = ScalarType::i32;
  else
    throw InputError(
        source, "TYPE",
        fmt::format("unsigned fixed, signed fixed (8-32 bits) or float (32, 64 bits) expected, got '{}' "
                    "with PIXSIZE {}",
                    kind, bits));
  check_geometry(h.geometry, h.type, source);
  return h;
}

}  // namespace detail

RawHeader parse_raw_header(const std::string& text, const std::string& source) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for huge numbers
    throw InputError(source, "json", std::string("valid JSON expected: ") + e.what());
  }
  if (!j.is_object()) throw InputError(source, "(root)", "a JSON object expected");
  const JsonField root(j, "", source);
  root.object({"dims", "type", "spacing", "origin", "direction", "endian", "offset", "data"});
  RawHeader h;
  if (!root.has("dims")) throw InputError(source, "dims", "missing; [nx, ny, nz] expected");
  const JsonField dims = root["dims"];
  dims.array(3, 3);
  for (std::size_t a = 0; a < 3; ++a) h.geometry.dims[a] = dims[a].integer(1, 1 << 30);
  static const std::vector<std::pair<const char*, ScalarType>> kTypes{
      {"uint8", ScalarType::u8},    {"int8", ScalarType::i8},    {"uint16", ScalarType::u16},
      {"int16", ScalarType::i16},   {"uint32", ScalarType::u32}, {"int32", ScalarType::i32},
      {"float32", ScalarType::f32}, {"float64", ScalarType::f64}};
  h.type = root["type"].choice(kTypes);
  if (root.has("spacing")) {
    const auto s = root["spacing"].numbers(3);
    h.geometry.spacing = Vec3(s[0], s[1], s[2]);
  }
  if (root.has("origin")) {
    const auto o = root["origin"].numbers(3);
    h.geometry.origin = Vec3(o[0], o[1], o[2]);
  }
  if (root.has("direction")) {
    const auto d = root["direction"].numbers(9);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) h.geometry.direction(r, c) = d[std::size_t(3 * r + c)];
  }
  if (root.has("endian")) h.big_endian = root["endian"].one_of({"little", "big"}) == "big";
  if (root.has("offset")) h.offset = root["offset"].count(std::numeric_limits<std::size_t>::max());
  if (root.has("data")) h.data_file = root["data"].text();
  detail::check_geometry(h.geometry, h.type, source);
  return h;
}

Volume decode_raw(const RawHeader& header, const std::string& bytes, const std::string& source) {
  const std::size_t size = detail::scalar_size(header.type);
  const std::size_t need = header.geometry.voxel_count() * size;
  if (header.offset > bytes.size() || bytes.size() - header.offset < need)
    throw InputError(source, "data",
                     fmt::format("truncated: {} bytes of voxels expected after offset {}, the file has {}",
                                 need, header.offset, bytes.size()));
  std::string data = bytes.substr(header.offset, need);
  if (header.big_endian && size > 1)
    for (std::size_t i = 0; i < data.size(); i += size)
      std::reverse(data.begin() + i, data.begin() + i + size);
  Volume v;
  v.geometry = header.geometry;
  v.type = header.type;
  v.values = detail::to_float(data.data(), header.type, header.geometry.voxel_count(), source);
  return v;
}

LabelTable parse_label_table(const std::string& text, const std::string& source) {
  LabelTable table;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = fmt::format("line {}", number);
    std::istringstream fields(line);
    long long id = 0;
    if (!(fields >> id) || id < 0 || id >= 16777216)
      throw InputError(source, where, "a label id (0 to 2^24-1) expected at the start of the line");
    LabelInfo info;
    const auto quote = line.find('"');
    if (quote != std::string::npos) {
      // ITK-SNAP: IDX R G B A VIS MSH "LABEL", colours 0-255.
      const auto end = line.find('"', quote + 1);
      if (end == std::string::npos)
        throw InputError(source, where, "a closing '\"' after the label name expected");
      info.name = line.substr(quote + 1, end - quote - 1);
      double rgb[3];
      for (double& c : rgb)
        if (!(fields >> c) || c < 0 || c > 255)
          throw InputError(source, where, "R G B from 0 to 255 expected");
      info.color = {rgb[0] / 255, rgb[1] / 255, rgb[2] / 255};
    } else {
      // Slicer / FreeSurfer: id name r g b [a], colours 0-255.
      double rgb[3];
      if (!(fields >> info.name)) throw InputError(source, where, "a label name after the id expected");
      for (double& c : rgb)
        if (!(fields >> c) || c < 0 || c > 255)
          throw InputError(source, where, "r g b from 0 to 255 expected");
      info.color = {rgb[0] / 255, rgb[1] / 255, rgb[2] / 255};
    }
    if (table.count(static_cast<int>(id)))
      throw InputError(source, where, fmt::format("label {} is defined twice", id));
    table[static_cast<int>(id)] = info;
  }
  if (table.empty()) throw InputError(source, "labels", "at least one label line expected");
  return table;
}

std::string format_label_table(const LabelTable& table) {
  std::string out = "# ITK-SNAP Label Description File\n# IDX   -R-  -G-  -B-  -A--  VIS MSH  LABEL\n";
  auto byte = [](double c) { return static_cast<int>(std::lround(std::clamp(c, 0.0, 1.0) * 255)); };
  for (const auto& [id, info] : table)
    out += fmt::format("{:5} {:5} {:4} {:4} {:5} {:4} {:3}  \"{}\"\n", id, byte(info.color[0]),
                       byte(info.color[1]), byte(info.color[2]), 1, 1, 1, info.name);
  return out;
}

}  // namespace serpentine

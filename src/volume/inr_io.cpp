// SPDX-License-Identifier: GPL-3.0-or-later
// INRIMAGE-4 (.inr, .inr.gz), CGAL's volume format, read by CGAL's ImageIO. Its header is parsed here
// first so that huge or malformed headers are refused before CGAL allocates.
#include <CGAL/ImageIO.h>
#include <fmt/format.h>
#include <zlib.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <sstream>

#include "readers.h"
#include "serpentine/core/error.h"

namespace serpentine::detail {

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

Volume read_inr(const std::filesystem::path& path) {
  const std::string source = path.string();
  // The header is at most a few 256-byte blocks; gzread reads plain files too.
  gzFile file = gzopen(source.c_str(), "rb");
  if (!file) throw InputError(source, "file", "cannot be read");
  std::string head(4096, '\0');
  const int got = gzread(file, head.data(), static_cast<unsigned>(head.size()));
  gzclose(file);
  if (got <= 0) throw InputError(source, "header", "empty or unreadable");
  head.resize(static_cast<std::size_t>(got));
  const InrHeader header = parse_inr_header(head, source);

  std::unique_ptr<_image, void (*)(_image*)> image(nullptr, ::_freeImage);
  {
    // CGAL's ImageIO prints its own complaints to stderr; ours is the one line the user gets.
    std::fflush(stderr);
    const int saved = ::dup(2), null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, 2);
    image.reset(::_readImage(source.c_str()));
    std::fflush(stderr);
    if (saved >= 0) ::dup2(saved, 2), ::close(saved);
    if (null >= 0) ::close(null);
  }
  if (!image) throw InputError(source, "data", "truncated or corrupt (CGAL ImageIO could not read it)");
  if (static_cast<int>(image->xdim) != header.geometry.dims[0] ||
      static_cast<int>(image->ydim) != header.geometry.dims[1] ||
      static_cast<int>(image->zdim) != header.geometry.dims[2])
    throw InputError(source, "header", "dimensions CGAL read differ from the header's");
  Volume v;
  v.geometry = header.geometry;
  v.type = header.type;
  v.values = to_float(image->data, header.type, v.geometry.voxel_count(), source);
  return v;
}

}  // namespace serpentine::detail

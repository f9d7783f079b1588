// SPDX-License-Identifier: GPL-3.0-or-later
// INRIMAGE-4 (.inr, .inr.gz), CGAL's volume format, read by CGAL's ImageIO. Its header is parsed first
// (parse_inr_header, formats.cpp) so that huge or malformed headers are refused before CGAL allocates.
#include <CGAL/ImageIO.h>
#include <fmt/format.h>
#include <zlib.h>

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "readers.h"
#include "serpentine/core/error.h"

namespace serpentine::detail {

std::string read_start(const std::filesystem::path& path, std::size_t n) {
  gzFile file = gzopen(path.c_str(), "rb");  // gzread reads plain files too
  if (!file) throw InputError(path.string(), "file", "cannot be read");
  std::string head(n, '\0');
  const int got = gzread(file, head.data(), static_cast<unsigned>(n));
  gzclose(file);
  head.resize(got > 0 ? static_cast<std::size_t>(got) : 0);
  return head;
}

double stream_size(const std::filesystem::path& path, double limit) {
  gzFile file = gzopen(path.c_str(), "rb");
  if (!file) throw InputError(path.string(), "file", "cannot be read");
  std::vector<char> chunk(1 << 20);
  double total = 0;
  int got = 0;
  while (total < limit && (got = gzread(file, chunk.data(), static_cast<unsigned>(chunk.size()))) > 0)
    total += got;
  gzclose(file);
  return total;
}

Volume read_inr(const std::filesystem::path& path) {
  const std::string source = path.string();
  // The header is at most a few 256-byte blocks.
  const std::string head = read_start(path, 4096);
  if (head.empty()) throw InputError(source, "header", "empty or unreadable");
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

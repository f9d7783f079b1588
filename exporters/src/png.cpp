// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/exporters/png.h"

#include <stb_image.h>
#include <tbb/parallel_for.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>

#include "serpentine/core/error.h"

namespace serpentine {
namespace {

constexpr std::size_t kChannels = 4;
/// The filtered rows are deflated in pieces of this size, in parallel, each primed with the 32 KiB
/// before it (as pigz does) and ended by a sync flush: one zlib stream whose bytes do not depend on
/// the number of threads (docs/tubes.md, "Export").
constexpr std::size_t kPiece = std::size_t(1) << 18;
constexpr std::size_t kWindow = std::size_t(1) << 15;

int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/// Byte i of a row under filter F (PNG's none, sub, up, average, Paeth); `up` is a row of zeros
/// for the first row.
template <int F>
std::uint8_t filtered(const std::uint8_t* row, const std::uint8_t* up, std::size_t i) {
  const int x = row[i], a = i >= kChannels ? row[i - kChannels] : 0, b = up[i],
            c = i >= kChannels ? up[i - kChannels] : 0;
  if constexpr (F == 0) return std::uint8_t(x);
  if constexpr (F == 1) return std::uint8_t(x - a);
  if constexpr (F == 2) return std::uint8_t(x - b);
  if constexpr (F == 3) return std::uint8_t(x - (a + b) / 2);
  if constexpr (F == 4) return std::uint8_t(x - paeth(a, b, c));
}

template <int F>
long filter_cost(const std::uint8_t* row, const std::uint8_t* up, std::size_t n) {
  long cost = 0;
  for (std::size_t i = 0; i < n; ++i) cost += std::abs(int(std::int8_t(filtered<F>(row, up, i))));
  return cost;
}

template <int F>
void write_filtered(const std::uint8_t* row, const std::uint8_t* up, std::size_t n, std::uint8_t* out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = filtered<F>(row, up, i);
}

/// Row y behind its filter byte, with the filter whose bytes, read as signed, have the smallest sum
/// of magnitudes: libpng's heuristic, and stb's.
void filter_row(const RgbaImage& image, int y, const std::uint8_t* zeros, std::uint8_t* out) {
  const std::size_t n = std::size_t(image.width) * kChannels;
  const std::uint8_t* row = image.pixels.data() + std::size_t(y) * n;
  const std::uint8_t* up = y > 0 ? row - n : zeros;
  using Cost = long (*)(const std::uint8_t*, const std::uint8_t*, std::size_t);
  using Write = void (*)(const std::uint8_t*, const std::uint8_t*, std::size_t, std::uint8_t*);
  static constexpr std::array<Cost, 5> kCost{filter_cost<0>, filter_cost<1>, filter_cost<2>, filter_cost<3>,
                                             filter_cost<4>};
  static constexpr std::array<Write, 5> kWrite{write_filtered<0>, write_filtered<1>, write_filtered<2>,
                                               write_filtered<3>, write_filtered<4>};
  std::array<long, 5> cost;
  for (std::size_t f = 0; f < 5; ++f) cost[f] = kCost[f](row, up, n);
  const auto best =
      std::size_t(std::min_element(cost.begin(), cost.end()) - cost.begin());  // the first of equals
  out[0] = std::uint8_t(best);
  kWrite[best](row, up, n, out + 1);
}

/// Raw deflate of data[begin, end), primed with the window before `begin`; the last piece ends
/// the stream, the others end on a byte boundary (a sync flush).
std::string deflate_piece(const std::vector<std::uint8_t>& data, std::size_t begin, std::size_t end) {
  z_stream z{};
  if (deflateInit2(&z, Z_DEFAULT_COMPRESSION, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("png: zlib cannot start a deflate stream");
  if (begin > 0) {
    const std::size_t from = begin > kWindow ? begin - kWindow : 0;
    deflateSetDictionary(&z, data.data() + from, uInt(begin - from));
  }
  z.next_in = const_cast<Bytef*>(data.data() + begin);
  z.avail_in = uInt(end - begin);
  const int flush = end == data.size() ? Z_FINISH : Z_SYNC_FLUSH;
  // deflateBound's room is enough for one call; the loop only keeps zlib's rule that a call which
  // fills the output is repeated with more room until it has flushed everything.
  std::string out;
  std::size_t used = 0;
  int rc = Z_OK;
  for (std::size_t room = deflateBound(&z, uLong(end - begin)) + 16;; room *= 2) {
    out.resize(used + room);
    z.next_out = reinterpret_cast<Bytef*>(out.data() + used);
    z.avail_out = uInt(room);
    rc = deflate(&z, flush);
    used += room - z.avail_out;
    if (rc == Z_STREAM_ERROR || rc == Z_BUF_ERROR ||
        (flush == Z_FINISH ? rc == Z_STREAM_END : z.avail_out > 0))
      break;
  }
  out.resize(used);
  deflateEnd(&z);
  if (rc != (flush == Z_FINISH ? Z_STREAM_END : Z_OK) || z.avail_in != 0)
    throw std::runtime_error("png: zlib deflate failed");
  return out;
}

void put32(std::string& s, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) s.push_back(char((v >> shift) & 0xff));
}

void put_chunk(std::string& png, const char* type, const std::string& body) {
  put32(png, std::uint32_t(body.size()));
  const std::size_t at = png.size();
  png.append(type, 4);
  png += body;
  put32(png, std::uint32_t(crc32(0, reinterpret_cast<const Bytef*>(png.data() + at), uInt(png.size() - at))));
}

}  // namespace

std::string encode_png(const RgbaImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != std::size_t(image.width) * std::size_t(image.height) * kChannels)
    throw std::invalid_argument("encode_png: width * height RGBA pixels expected");
  const std::size_t stride = std::size_t(image.width) * kChannels + 1;
  std::vector<std::uint8_t> rows(stride * std::size_t(image.height));
  const std::vector<std::uint8_t> zeros(stride);
  tbb::parallel_for(0, image.height, [&](int y) {
    filter_row(image, y, zeros.data(), rows.data() + std::size_t(y) * stride);
  });

  const std::size_t pieces = (rows.size() + kPiece - 1) / kPiece;
  auto end_of = [&](std::size_t i) { return std::min(rows.size(), (i + 1) * kPiece); };
  std::vector<std::string> deflated(pieces);
  std::vector<uLong> adler(pieces);
  tbb::parallel_for(std::size_t(0), pieces, [&](std::size_t i) {
    deflated[i] = deflate_piece(rows, i * kPiece, end_of(i));
    adler[i] = adler32(adler32(0, nullptr, 0), rows.data() + i * kPiece, uInt(end_of(i) - i * kPiece));
  });
  std::string idat = "\x78\x9c";  // zlib header: deflate, 32 KiB window, default level
  uLong check = adler32(0, nullptr, 0);
  for (std::size_t i = 0; i < pieces; ++i) {
    idat += deflated[i];
    check = adler32_combine(check, adler[i], z_off_t(end_of(i) - i * kPiece));
  }
  put32(idat, std::uint32_t(check));

  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  put32(ihdr, std::uint32_t(image.width));
  put32(ihdr, std::uint32_t(image.height));
  ihdr += std::string("\x08\x06\x00\x00\x00", 5);  // 8 bits, RGBA, deflate, adaptive filters, no interlace
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "IDAT", idat);
  put_chunk(png, "IEND", "");
  return png;
}

RgbaImage decode_png(const std::string& bytes, const std::string& source) {
  int w = 0, h = 0, channels = 0;
  unsigned char* data = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(bytes.data()),
                                              int(bytes.size()), &w, &h, &channels, 4);
  if (!data)
    throw InputError(source, "png", stbi_failure_reason() ? stbi_failure_reason() : "cannot be decoded");
  RgbaImage img;
  img.width = w;
  img.height = h;
  img.pixels.assign(data, data + std::size_t(w) * std::size_t(h) * 4);
  stbi_image_free(data);
  return img;
}

}  // namespace serpentine

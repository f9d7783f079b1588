// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/exporters/png.h"

#include <stb_image.h>
#include <stb_image_write.h>

#include "serpentine/core/error.h"

namespace serpentine {

std::string encode_png(const RgbaImage& image) {
  std::string out;
  stbi_write_png_to_func(
      [](void* context, void* data, int size) {
        static_cast<std::string*>(context)->append(static_cast<const char*>(data), std::size_t(size));
      },
      &out, image.width, image.height, 4, image.pixels.data(), image.width * 4);
  return out;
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

// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// An 8-bit RGBA image, rows top to bottom, sRGB-encoded colour and straight (non-premultiplied) alpha.

#include <cstdint>
#include <vector>

namespace serpentine {

struct RgbaImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  ///< #width*height*4

  std::uint8_t* at(int x, int y) {
    return &pixels[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4];
  }
  const std::uint8_t* at(int x, int y) const {
    return &pixels[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4];
  }
};

}  // namespace serpentine

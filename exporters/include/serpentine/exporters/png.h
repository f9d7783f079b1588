// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// PNG encoding (zlib, in parallel pieces) and decoding (stb).

#include <string>

#include "serpentine/core/image.h"

namespace serpentine {

/// The image as PNG bytes (RGBA).
std::string encode_png(const RgbaImage& image);

/// PNG bytes as an RGBA image. @param source names the bytes in errors
/// @throw InputError (`<source>: png: ...`) when they are not a PNG stb can read
RgbaImage decode_png(const std::string& bytes, const std::string& source);

}  // namespace serpentine

// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer harness: the raw-volume sidecar header parser, then decoding a few bytes with it.
#include <cstddef>
#include <cstdint>
#include <string>

#include "serpentine/core/error.h"
#include "serpentine/volume/formats.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const serpentine::RawHeader h = serpentine::parse_raw_header(text, "fuzz.json");
    // Decode the input itself as the voxel bytes: too short is an InputError, never a crash.
    if (h.geometry.voxel_count() <= 4096) serpentine::decode_raw(h, text, "fuzz.raw");
  } catch (const serpentine::InputError&) {
  }
  return 0;
}

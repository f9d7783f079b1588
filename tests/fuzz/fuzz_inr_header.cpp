// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer harness: the INRIMAGE-4 header check that runs before CGAL's ImageIO allocates.
#include <cstddef>
#include <cstdint>
#include <string>

#include "../../src/volume/readers.h"
#include "serpentine/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    serpentine::detail::parse_inr_header(std::string(reinterpret_cast<const char*>(data), size), "fuzz.inr");
  } catch (const serpentine::InputError&) {
  }
  return 0;
}

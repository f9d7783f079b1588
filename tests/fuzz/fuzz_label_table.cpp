// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer harness: label lookup tables (ITK-SNAP, Slicer / FreeSurfer colour tables).
#include <cstddef>
#include <cstdint>
#include <string>

#include "serpentine/core/error.h"
#include "serpentine/volume/formats.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const serpentine::LabelTable t =
        serpentine::parse_label_table(std::string(reinterpret_cast<const char*>(data), size), "fuzz.txt");
    // What we write, we read back the same.
    if (serpentine::parse_label_table(serpentine::format_label_table(t), "again").size() != t.size())
      __builtin_trap();
  } catch (const serpentine::InputError&) {
  }
  return 0;
}

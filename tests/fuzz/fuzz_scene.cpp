// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer harness: the scene file's parser (docs/scene.md). Every input is either a scene or one
// InputError; nothing else may escape, and nothing may crash.
#include <cstddef>
#include <cstdint>
#include <string>

#include "serpentine/core/error.h"
#include "serpentine/model/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    serpentine::parse_scene(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json");
  } catch (const serpentine::InputError&) {
  }
  return 0;
}

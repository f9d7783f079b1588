// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// One 64-bit mixing function for the hash tables and random streams of every stage.

#include <cstdint>

namespace serpentine {

/// SplitMix64's finaliser: every input bit flips about half of the output bits, so neighbouring
/// keys (cells, path states, a pixel's samples) land far apart.
inline std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30, x *= 0xbf58476d1ce4e5b9ULL, x ^= x >> 27, x *= 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace serpentine

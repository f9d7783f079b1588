// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Memory needs checked before big allocations (grids, level sets, the path solver's tables), so a
/// request the machine cannot hold is refused with one line naming what needed it, instead of
/// failing deep inside a library (docs/architecture.md, "Errors").

#include <cstdint>
#include <string>

namespace serpentine {

/// Bytes this process may still allocate: the smaller of the machine's available memory
/// (MemAvailable in /proc/meminfo, swap included) and what the address-space limit (RLIMIT_AS)
/// leaves beside what the process has mapped. Without /proc: the physical memory.
std::uint64_t memory_available();

/// Refuses work that needs more than 80% of memory_available() (a fifth is kept for the rest).
/// @param bytes the estimated need (a double: estimates of absurd requests overflow 64 bits)
/// @throw InputError (`<source>: <field>: not enough memory for <what>: needs N GiB, M GiB free`)
void require_memory(double bytes, const std::string& what, const std::string& source,
                    const std::string& field);

/// "1.5 GiB", "320 MiB": a byte count for messages.
std::string format_bytes(double bytes);

}  // namespace serpentine

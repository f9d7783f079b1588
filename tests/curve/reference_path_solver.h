// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The first exact frontier-DP solver, frozen as an oracle for the optimized one.
#include "serpentine/curve/path.h"

namespace serpentine::test {

/// Same contract as min_turn_path without a time limit.
PathResult reference_min_turn_path(const Grid& grid, Cell s, Cell t, const PathOptions& options = {},
                                   Progress* progress = nullptr);

}  // namespace serpentine::test

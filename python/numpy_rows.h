// SPDX-License-Identifier: GPL-3.0-or-later
// Meshes handed to NumPy by both parts of the Python module (docs/python.md, "Two modules").
#pragma once

#include <pybind11/numpy.h>

#include <type_traits>
#include <utility>
#include <vector>

namespace serpentine::python {

/// An (n, 3) array over the rows' own memory, which it keeps alive: a mesh handed to NumPy as it
/// was made, no copy (a copy's fresh pages were a quarter of a first call on a 256³ mask;
/// docs/python.md).
template <class Row>
auto adopt_rows(std::vector<Row>&& rows) {
  namespace py = pybind11;
  using Scalar = std::remove_const_t<std::remove_pointer_t<decltype(rows.front().data())>>;
  static_assert(sizeof(Row) == 3 * sizeof(Scalar), "rows of three packed scalars expected");
  if (rows.empty()) return py::array_t<Scalar>(std::vector<py::ssize_t>{0, 3});
  auto* owner = new std::vector<Row>(std::move(rows));
  const py::capsule base(owner, [](void* p) { delete static_cast<std::vector<Row>*>(p); });
  return py::array_t<Scalar>({py::ssize_t(owner->size()), py::ssize_t(3)}, owner->front().data(), base);
}

}  // namespace serpentine::python

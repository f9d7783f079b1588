// SPDX-License-Identifier: GPL-3.0-or-later
// What both parts of the Python module share (docs/python.md, "Two modules"): meshes handed to
// NumPy, and the errors raised as serpentine._base's classes.
#pragma once

#include <pybind11/numpy.h>

#include <exception>
#include <type_traits>
#include <utility>
#include <vector>

#include "serpentine/core/error.h"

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

/// The Python classes of InputError and InfeasibleError (serpentine._base's), one pair a module.
inline PyObject* input_error_class = nullptr;
inline PyObject* infeasible_error_class = nullptr;

/// Errors raised from this module carry the program's one-line message: InputError and
/// InfeasibleError (an InputError in C++, and so in Python) as the given classes, whose
/// references are kept for the interpreter's life (a static Python object would be released
/// after the interpreter is gone); the program's other errors as RuntimeError.
inline void translate_errors(PyObject* input_error, PyObject* infeasible_error) {
  input_error_class = input_error;
  infeasible_error_class = infeasible_error;
  pybind11::register_local_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InfeasibleError& e) {
      PyErr_SetString(infeasible_error_class, e.what());
    } catch (const InputError& e) {
      PyErr_SetString(input_error_class, e.what());
    } catch (const Error& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });
}

}  // namespace serpentine::python

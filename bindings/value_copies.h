#pragma once
/// @file value_copies.h
/// copy.copy and copy.deepcopy for a bound value type (options, paths, rigid motions): a C++ copy, as every
/// member is a value. Registered after the class, on the class object the module holds.

#include <pybind11/pybind11.h>

namespace shape_manifold::bindings {

/// Adds __copy__ and __deepcopy__ to the class `name` of `module`, bound to T.
template <typename T>
void def_value_copies(pybind11::module_& module, const char* name) {
  pybind11::class_<T> bound(module.attr(name));
  bound.def("__copy__", [](const T& self) { return T(self); }, "A copy (every member is a value).")
      .def("__deepcopy__", [](const T& self, const pybind11::dict&) { return T(self); }, pybind11::arg("memo"),
           "A copy (every member is a value).");
}

}  // namespace shape_manifold::bindings

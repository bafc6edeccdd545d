#pragma once
/// @file numpy_conversion.h
/// Checked conversions between numpy arrays and the core's Eigen types, shared by the bind_*.cpp files.
/// Inputs are checked here (rank, shape, dtype) so that a wrong array raises a ValueError naming the
/// argument and the expected shape instead of reaching the core as a wrongly sized matrix. Float
/// inputs are read in place when they already are C-contiguous float64 (numpy's default), otherwise
/// converted once; index inputs are always copied, to the core's int.

#include "shape_manifold/mesh_features.h"
#include "shape_manifold/mesh_topology.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>

#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace shape_manifold::bindings {

namespace py = pybind11;

/// C-contiguous float64 array, the layout the core's row-major matrices map onto.
using Float64Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
/// C-contiguous int64 array: wide enough for any integer input before the int32 range check.
using Int64Array = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

/// Argument type of every array input: a numpy array passes as it is, any other array-like (list,
/// tuple, buffer) is converted by numpy first, so that `from_polygons(3, [0, 1, 2], [3])` works.
/// (A plain py::array argument would refuse lists with a TypeError.)
class ArrayLike : public py::array {
 public:
  using py::array::array;
};

/// One expected axis of an array: its name in messages ("#V", "3") and its size, or -1 for any size.
struct Dimension {
  const char* symbol;
  py::ssize_t size;
};

/// "(5000, 3)" for an array's actual shape.
inline std::string shape_string(const py::array& input) {
  std::string text = "(";
  for (py::ssize_t axis = 0; axis < input.ndim(); ++axis) {
    text += (axis ? ", " : "") + std::to_string(input.shape(axis));
  }
  return text + (input.ndim() == 1 ? ",)" : ")");
}

/// Throws ValueError "<name> must have shape (#V, 3) = (5000, 3), got (5000, 2)" unless `input` has
/// the expected rank and sizes.
inline void require_shape(const py::array& input, const char* name, std::initializer_list<Dimension> shape) {
  bool matches = input.ndim() == static_cast<py::ssize_t>(shape.size());
  std::string symbolic, numeric;
  py::ssize_t axis = 0;
  for (const Dimension& dimension : shape) {
    const std::string size = dimension.size < 0 ? dimension.symbol : std::to_string(dimension.size);
    symbolic += (axis ? ", " : "") + std::string(dimension.symbol);
    numeric += (axis ? ", " : "") + size;
    if (matches && dimension.size >= 0 && input.shape(axis) != dimension.size) matches = false;
    ++axis;
  }
  if (matches) return;
  const std::string tail = shape.size() == 1 ? ",)" : ")";
  std::string expected = "(" + symbolic + tail;
  if (numeric != symbolic) expected += " = (" + numeric + tail;
  throw py::value_error(std::string(name) + " must have shape " + expected + ", got " + shape_string(input));
}

/// Float64, C-contiguous version of a real-valued input (no copy if it already is one). Floats of any
/// width and integers convert; bool, complex and object arrays are refused rather than cast, as a
/// cast would hide a wrong argument.
inline Float64Array float64_array(const py::array& input, const char* name) {
  const char kind = input.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::value_error(std::string(name) + " must hold real numbers (float32 or float64), got " +
                          std::string(py::str(input.dtype())));
  }
  Float64Array converted = Float64Array::ensure(input);
  if (!converted) throw py::error_already_set();
  return converted;
}

/// A read-only Eigen view of a float array, together with the array that owns the viewed data.
template <typename Matrix>
struct ArrayView {
  Float64Array data;
  Eigen::Map<const Matrix> map;
};

/// #rows x 3 positions; `rows.size` -1 accepts any number of rows.
inline ArrayView<Points> points_view(const py::array& input, const char* name, Dimension rows) {
  require_shape(input, name, {rows, {"3", 3}});
  Float64Array data = float64_array(input, name);
  const Eigen::Map<const Points> map(data.data(), data.shape(0), 3);
  return {std::move(data), map};
}

/// A vector of `size` values; `size.size` -1 accepts any length.
inline ArrayView<Eigen::VectorXd> vector_view(const py::array& input, const char* name, Dimension size) {
  require_shape(input, name, {size});
  Float64Array data = float64_array(input, name);
  const Eigen::Map<const Eigen::VectorXd> map(data.data(), data.shape(0));
  return {std::move(data), map};
}

/// A stack of frames, shape (n, ...): one row per frame holding its entries flattened row-major.
inline ArrayView<RowMatrix> stack_view(const py::array& input, const char* name, std::initializer_list<Dimension> shape) {
  require_shape(input, name, shape);
  Float64Array data = float64_array(input, name);
  const py::ssize_t frames = data.shape(0);
  const py::ssize_t width = frames > 0 ? data.size() / frames : 0;
  const Eigen::Map<const RowMatrix> map(data.data(), frames, width);
  return {std::move(data), map};
}

/// Weights of #rows entries, or none (empty: every row weighs 1) when `input` is None.
inline Eigen::VectorXd optional_weights(const std::optional<ArrayLike>& input, const char* name, Dimension rows) {
  if (!input) return Eigen::VectorXd();
  return vector_view(*input, name, rows).map;
}

/// int copy of an integer array of any shape (flattened row-major), refusing values outside int32
/// that a plain cast would silently wrap onto valid indices. An empty array holds no indices whatever
/// its dtype (numpy makes [] float64).
inline std::vector<int> index_vector(const py::array& input, const char* name) {
  if (input.size() == 0) return {};
  const char kind = input.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    throw py::value_error(std::string(name) + " must hold integers, got " + std::string(py::str(input.dtype())));
  }
  const Int64Array wide = Int64Array::ensure(input);
  if (!wide) throw py::error_already_set();
  std::vector<int> indices(static_cast<std::size_t>(wide.size()));
  const std::int64_t* values = wide.data();
  for (std::size_t i = 0; i < indices.size(); ++i) {
    const bool unsigned_overflow = kind == 'u' && values[i] < 0;  // uint64 above int64 wrapped negative
    if (unsigned_overflow || values[i] < std::numeric_limits<int>::min() || values[i] > std::numeric_limits<int>::max()) {
      throw py::value_error(std::string(name) + " holds " + (unsigned_overflow ? std::string("a value above 2**63") : std::to_string(values[i])) +
                            " at flat position " + std::to_string(i) + ", outside the int32 range of indices");
    }
    indices[i] = static_cast<int>(values[i]);
  }
  return indices;
}

/// Throws ValueError unless every index lies in [0, count), for core functions that trust their indices.
inline void require_indices_below(const std::vector<int>& indices, int count, const char* name) {
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] < 0 || indices[i] >= count) {
      throw py::value_error(std::string(name) + " holds index " + std::to_string(indices[i]) + " at position " +
                            std::to_string(i) + ", outside [0, " + std::to_string(count) + ")");
    }
  }
}

/// Read-only numpy view of `data`, which `owner` holds; the view keeps `owner` alive.
template <typename Element>
py::array readonly_view(const Element* data, std::vector<py::ssize_t> shape, const py::object& owner) {
  py::array view = py::array_t<Element>(std::move(shape), data, owner);
  view.attr("flags").attr("writeable") = false;
  return view;
}

/// numpy array that takes over `values` (moved, not copied) and frees it with the array.
/// `shape` must hold exactly values.size() entries in C order.
template <typename Container>
py::array owning_array(Container values, std::vector<py::ssize_t> shape) {
  using Element = std::remove_const_t<std::remove_pointer_t<decltype(values.data())>>;
  auto* owned = new Container(std::move(values));
  const py::capsule free_with_array(owned, [](void* pointer) { delete static_cast<Container*>(pointer); });
  return py::array_t<Element>(std::move(shape), owned->data(), free_with_array);
}

/// (m,) parameters of a path as a std::vector (ValueError unless 1-D and numeric).
inline std::vector<double> parameters_from(const py::array& input) {
  const auto view = vector_view(input, "parameters", {"m", -1});
  return {view.map.data(), view.map.data() + view.map.size()};
}

/// (n,) float64 numpy array taking over a vector of n values (curve parameters and the like).
inline py::array vector_array(std::vector<double> values) {
  const auto size = static_cast<py::ssize_t>(values.size());
  return owning_array(std::move(values), {size});
}

}  // namespace shape_manifold::bindings

namespace pybind11::detail {

template <>
struct handle_type_name<shape_manifold::bindings::ArrayLike> {
  static constexpr auto name = const_name("numpy.typing.ArrayLike");
};

/// Loads an ArrayLike through numpy's own conversion (numpy.asarray semantics, no dtype change).
template <>
struct type_caster<shape_manifold::bindings::ArrayLike> : pyobject_caster<shape_manifold::bindings::ArrayLike> {
  bool load(handle source, bool convert) {
    if (!convert && !isinstance<array>(source)) return false;  // the no-convert overload pass stays strict
    array converted = array::ensure(source);
    if (!converted) return false;
    value = reinterpret_steal<shape_manifold::bindings::ArrayLike>(converted.release());
    return true;
  }
};

}  // namespace pybind11::detail

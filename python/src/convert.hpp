#pragma once
// Conversions between Python objects and the Eigen types of vfix, for the bindings only. Every
// check throws std::invalid_argument (raised in Python as vfix.Error, a ValueError) with one
// line naming the argument and what was expected: a wrong shape or dtype is never reshaped,
// truncated or cast silently.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "vfix/core/types.hpp"

namespace vfix::python {

namespace py = pybind11;

[[noreturn]] inline void fail(const std::string& what) { throw std::invalid_argument(what); }

/// repr() of a Python object, shortened for an error message.
inline std::string describe(py::handle obj) {
  std::string s = py::repr(obj).cast<std::string>();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

inline std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// `obj` as a float64 numpy array (a copy when it is not one already). Accepted: float and
/// integer arrays, lists and tuples of numbers. Refused: None, strings, complex, bool, object.
inline py::array_t<double> as_float_array(py::handle obj, std::string_view name) {
  const std::string who(name);
  if (obj.is_none()) fail(who + ": expected an array of numbers, got None");
  if (py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj))
    fail(who + ": expected an array of numbers, got the string " + describe(obj));
  py::array arr;
  try {
    arr = py::module_::import("numpy").attr("asarray")(obj);
  } catch (py::error_already_set&) {
    fail(who + ": expected an array of numbers, got " + describe(obj));
  }
  const char kind = arr.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    fail(who + ": expected real numbers (float64), got dtype " + py::str(arr.dtype()).cast<std::string>() + " from " +
         describe(obj));
  return py::array_t<double>::ensure(arr);
}

/// Throws naming `name[i]` if some entry is NaN or infinite.
template <class Derived>
void require_finite(const Eigen::DenseBase<Derived>& v, std::string_view name) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v.derived().data()[i]))
      fail(std::string(name) + "[" + std::to_string(i) + "]: expected a finite number, got " +
           std::to_string(v.derived().data()[i]));
}

/// A vector of exactly `size` entries (any size when size < 0), 1-D only.
inline VecX to_vector(py::handle obj, std::string_view name, Eigen::Index size = -1, bool finite = true) {
  const py::array_t<double> a = as_float_array(obj, name);
  if (a.ndim() != 1 || (size >= 0 && a.shape(0) != size))
    fail(std::string(name) + ": expected an array of shape (" + (size >= 0 ? std::to_string(size) : "n") +
         ",), got shape " + shape_text(a));
  VecX v(a.shape(0));
  const auto r = a.unchecked<1>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) v[i] = r(i);
  if (finite) require_finite(v, name);
  return v;
}

inline Vec3 to_vec3(py::handle obj, std::string_view name) { return to_vector(obj, name, 3); }

/// A 2-D array of `rows` × `cols` (any count when negative), into a column-major matrix.
inline MatX to_matrix(py::handle obj, std::string_view name, Eigen::Index rows, Eigen::Index cols, bool finite = true) {
  const py::array_t<double> a = as_float_array(obj, name);
  if (a.ndim() != 2 || (rows >= 0 && a.shape(0) != rows) || (cols >= 0 && a.shape(1) != cols))
    fail(std::string(name) + ": expected an array of shape (" + (rows >= 0 ? std::to_string(rows) : "m") + ", " +
         (cols >= 0 ? std::to_string(cols) : "n") + "), got shape " + shape_text(a));
  MatX m(a.shape(0), a.shape(1));
  const auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (py::ssize_t j = 0; j < a.shape(1); ++j) m(i, j) = r(i, j);
  if (finite) require_finite(m, name);
  return m;
}

/// A real number (Python int or float, numpy scalar); bool, strings and arrays are refused.
inline double to_double(py::handle obj, std::string_view name) {
  const bool number = PyFloat_Check(obj.ptr()) || (PyIndex_Check(obj.ptr()) && !PyBool_Check(obj.ptr())) ||
                      (py::hasattr(obj, "__float__") && !py::isinstance<py::array>(obj) && !PyComplex_Check(obj.ptr()));
  if (!number || PyBool_Check(obj.ptr()) || py::isinstance<py::bool_>(obj))
    fail(std::string(name) + ": expected a number, got " + describe(obj));
  const double v = PyFloat_AsDouble(obj.ptr());
  if (v == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    fail(std::string(name) + ": expected a number, got " + describe(obj));
  }
  return v;
}

/// An integer (Python int, numpy integer); bool and floats are refused, never truncated.
inline int to_int(py::handle obj, std::string_view name) {
  if (PyBool_Check(obj.ptr()) || py::isinstance<py::bool_>(obj) || !PyIndex_Check(obj.ptr()))
    fail(std::string(name) + ": expected an integer, got " + describe(obj));
  PyObject* index = PyNumber_Index(obj.ptr());
  if (!index) {
    PyErr_Clear();
    fail(std::string(name) + ": expected an integer, got " + describe(obj));
  }
  const long long v = PyLong_AsLongLong(index);
  Py_DECREF(index);
  if (PyErr_Occurred() || v < -2147483647LL || v > 2147483647LL) {
    PyErr_Clear();
    fail(std::string(name) + ": integer out of range, got " + describe(obj));
  }
  return static_cast<int>(v);
}

inline bool to_bool(py::handle obj, std::string_view name) {
  if (!py::isinstance<py::bool_>(obj)) fail(std::string(name) + ": expected True or False, got " + describe(obj));
  return obj.cast<bool>();
}

inline std::string to_string_arg(py::handle obj, std::string_view name) {
  if (!py::isinstance<py::str>(obj)) fail(std::string(name) + ": expected a string, got " + describe(obj));
  return obj.cast<std::string>();
}

/// One of `words` (by its position in the list): the spelling of the scenario format.
template <class Enum>
Enum to_choice(py::handle obj, std::string_view name, std::initializer_list<std::pair<const char*, Enum>> words) {
  std::string allowed;
  if (py::isinstance<py::str>(obj)) {
    const std::string s = obj.cast<std::string>();
    for (const auto& [word, value] : words)
      if (s == word) return value;
  }
  for (const auto& [word, value] : words) allowed += (allowed.empty() ? "\"" : ", \"") + std::string(word) + "\"";
  fail(std::string(name) + ": expected one of " + allowed + ", got " + describe(obj));
}

}  // namespace vfix::python

namespace vfix::python {

/// A name from a URDF or a label as a Python str. Names are UTF-8; bytes that are not (a
/// hostile file) come through as surrogate escapes instead of failing the call.
inline py::str name_str(const std::string& s) {
  PyObject* o = PyUnicode_DecodeUTF8(s.data(), static_cast<Py_ssize_t>(s.size()), "surrogateescape");
  if (!o) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(o);
}

}  // namespace vfix::python

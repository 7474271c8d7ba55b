#pragma once
// What every source of the extension module wvs._wvs shares: the bind_* functions that module.cpp
// calls in order, the array conventions and their checks, and the options binder.
//
// Array conventions (docs/python.md): points cross as (n, 2) float64 arrays, row i = (u_i, v_i).
// A C-contiguous (n, 2) array has the memory of the column-major 2 x n Eigen::Matrix2Xd of the
// C++ API (u_0 v_0 u_1 v_1 ...), so it is read in place through an Eigen::Map; any other layout or
// dtype is converted once by numpy (forcecast). 3D points likewise cross as (n, 3).

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <array>
#include <functional>
#include <map>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "wvs/errors.hpp"
#include "wvs/io/names.hpp"

namespace wvs::python {

namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_geometry(py::module_& m);  // camera, pose, weights, interaction matrix
void bind_laws(py::module_& m);
void bind_tuning(py::module_& m);
void bind_simulation(py::module_& m);  // scenarios, simulate, verify, sweeps, step
void bind_estimation(py::module_& m);
void bind_bench(py::module_& m);
void bind_arena(py::module_& m);  // the arena's laws (docs/arena.md)

/// A float64 array, C-contiguous (numpy converts anything else once, on the way in).
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using BoolArray = py::array_t<bool, py::array::c_style | py::array::forcecast>;

/// "(3, 2)" for a message.
std::string shape_text(const py::array& a);

/// The (n, cols) array `a` as a column-major cols x n matrix, in place (no copy).
/// @throws wvs::InvalidInput(field) if `a` is not two-dimensional with `cols` columns, or (n >= 0)
///   does not have n rows.
template <int Cols>
Eigen::Map<const Eigen::Matrix<double, Cols, Eigen::Dynamic>> points_view(const DoubleArray& a, const char* field,
                                                                           Eigen::Index n = -1) {
  if (a.ndim() != 2 || a.shape(1) != Cols || (n >= 0 && a.shape(0) != n))
    throw InvalidInput(field,
                       "an array of shape (" + (n >= 0 ? std::to_string(n) : std::string("n")) + ", " +
                           std::to_string(Cols) + ")",
                       "shape " + shape_text(a));
  return {a.data(), Cols, static_cast<Eigen::Index>(a.shape(0))};
}

/// The 1D array `a` of n entries (n >= 0) in place.
/// @throws wvs::InvalidInput(field) on another shape.
Eigen::Map<const Eigen::VectorXd> vector_view(const DoubleArray& a, const char* field, Eigen::Index n = -1);

/// A fresh numpy array holding a copy of v (shape (size,)).
py::array_t<double> to_numpy(const Eigen::Ref<const Eigen::VectorXd>& v);
/// A fresh (cols, rows) numpy array holding the transpose of M: the (n, 2) convention for a 2 x n.
py::array_t<double> to_numpy_points(const Eigen::Ref<const Eigen::MatrixXd>& M);

// ---------------------------------------------------------------------------------------------
// Options structs: one `field` call per C++ member binds a read-write property and the matching
// keyword of the constructor, with the same conversion, so that adding a member to a C++ options
// struct is one line here. A value of the wrong type raises wvs.InvalidInput naming the field.

/// How a Python value becomes a T. Enums are also accepted by the word that names them in a
/// scenario file (the table of wvs/io/names.hpp), passed as `words`.
template <typename T>
T convert_option(const std::string& field, py::handle value,
                 const std::vector<std::pair<std::string, T>>* words = nullptr) {
  if constexpr (std::is_enum_v<T>) {
    if (words != nullptr && py::isinstance<py::str>(value)) {
      const std::string word = value.cast<std::string>();
      std::string list;
      for (const auto& [name, v] : *words) {
        if (name == word) return v;
        list += (list.empty() ? "" : ", ") + name;
      }
      throw InvalidInput(field, "one of " + list, "'" + word + "'");
    }
  }
  // A bool is an int in Python; an option that is a number must not take True silently, nor a
  // flag take 2.
  if constexpr (std::is_same_v<T, bool>) {
    if (!py::isinstance<py::bool_>(value))
      throw InvalidInput(field, "True or False", py::repr(value).cast<std::string>());
  } else if constexpr (std::is_arithmetic_v<T>) {
    if (py::isinstance<py::bool_>(value))
      throw InvalidInput(field, "a number", py::repr(value).cast<std::string>());
  }
  try {
    return value.cast<T>();
  } catch (const py::cast_error&) {
    throw InvalidInput(field, std::string("a value of type ") + py::type_id<T>(),
                       py::repr(value).cast<std::string>());
  }
}

template <typename Options>
class OptionsBinder {
 public:
  OptionsBinder(py::module_& m, const char* name, const char* doc) : cls_(m, name, doc) {}

  /// Binds `Options::*member` as the property and keyword `name`.
  template <typename T, typename Base>
  OptionsBinder& field(const char* name, T Base::*member, const char* doc,
                       std::vector<std::pair<std::string, T>> words = {}) {
    static_assert(std::is_base_of_v<Base, Options>);
    const std::string key = name;
    auto setter = [key, member, words](Options& o, py::handle value) {
      o.*member = convert_option<T>(key, value, words.empty() ? nullptr : &words);
    };
    setters_.emplace(key, setter);
    order_.push_back(key);
    if constexpr (std::is_class_v<T>) {
      // A nested struct (BellShape, VerifyThresholds) is returned by reference, so that
      // `options.shape.n = 4` changes the options.
      cls_.def_property(
          name, py::cpp_function([member](Options& o) -> T& { return o.*member; }, py::return_value_policy::reference_internal),
          py::cpp_function([setter](Options& o, py::handle v) { setter(o, v); }), doc);
    } else {
      cls_.def_property(
          name, [member](const Options& o) { return o.*member; },
          [setter](Options& o, py::handle v) { setter(o, v); }, doc);
    }
    return *this;
  }

  /// The keyword constructor (every field optional, `initial`'s values otherwise: the C++ defaults
  /// unless a field has none in Python, as a law's gain; an unknown keyword raises wvs.InvalidInput
  /// naming it), __repr__, equality by fields and `fields()`.
  py::class_<Options>& finish(const Options& initial = Options{}) {
    auto setters = setters_;
    auto order = order_;
    cls_.def(py::init([setters, order, initial](const py::kwargs& kwargs) {
               Options o = initial;
               assign(o, setters, order, kwargs);
               return o;
             }),
             "Keyword arguments: any of the fields (see fields()); the others keep their defaults.");
    cls_.def("__repr__", [order](py::handle self) {
      std::string text = py::str(self.get_type().attr("__name__")).cast<std::string>() + "(";
      for (std::size_t k = 0; k < order.size(); ++k)
        text += (k ? ", " : "") + order[k] + "=" + py::repr(self.attr(order[k].c_str())).cast<std::string>();
      return text + ")";
    });
    cls_.def("__eq__", [order](py::handle self, py::handle other) {
      if (!py::isinstance(other, self.get_type())) return false;
      for (const auto& key : order)
        // Arrays (a dof mask, an interaction matrix) compare element-wise: numpy.array_equal.
        if (py::isinstance<py::array>(self.attr(key.c_str())) || py::isinstance<py::array>(other.attr(key.c_str()))) {
          if (!py::module_::import("numpy").attr("array_equal")(self.attr(key.c_str()), other.attr(key.c_str())).cast<bool>())
            return false;
        } else if (!self.attr(key.c_str()).equal(other.attr(key.c_str()))) {
          return false;
        }
      return true;
    });
    cls_.def_static("fields", [order] { return order; }, "The names of the fields, in declaration order.");
    cls_.def("replace", [setters, order](const Options& self, const py::kwargs& kwargs) {
      Options o = self;
      assign(o, setters, order, kwargs);
      return o;
    }, "A copy with the given fields changed (as dataclasses.replace).");
    return cls_;
  }

  py::class_<Options>& cls() { return cls_; }

 private:
  using Setter = std::function<void(Options&, py::handle)>;
  static void assign(Options& o, const std::map<std::string, Setter>& setters, const std::vector<std::string>& order,
                     const py::kwargs& kwargs) {
    for (const auto& [key, value] : kwargs) {
      const std::string name = py::cast<std::string>(key);
      const auto it = setters.find(name);
      if (it == setters.end()) {
        std::string list;
        for (const auto& k : order) list += (list.empty() ? "" : ", ") + k;
        throw InvalidInput(name, "a field among " + list, "an unknown keyword");
      }
      it->second(o, value);
    }
  }

  py::class_<Options> cls_;
  std::map<std::string, Setter> setters_;
  std::vector<std::string> order_;
};

/// The words of a names.hpp table as the binder takes them.
template <typename Enum, std::size_t N>
std::vector<std::pair<std::string, Enum>> words_of(const std::array<EnumName<Enum>, N>& table) {
  std::vector<std::pair<std::string, Enum>> words;
  for (const auto& entry : table) words.emplace_back(std::string(entry.name), entry.value);
  return words;
}

/// A py::enum_ whose values are the words of a names.hpp table ("current", "desired", ...).
template <typename Enum, std::size_t N>
py::enum_<Enum> bind_enum(py::module_& m, const char* name, const std::array<EnumName<Enum>, N>& table,
                          const char* doc) {
  py::enum_<Enum> e(m, name, doc);
  for (const auto& entry : table) e.value(std::string(entry.name).c_str(), entry.value);
  return e;
}

}  // namespace wvs::python

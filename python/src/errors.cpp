// The typed errors of wvs (core/include/wvs/errors.hpp, InfeasibleTuning of tuning.hpp) as Python
// exceptions, with the hierarchy of the C++ classes and the standard exception a Python caller
// expects: wvs.Error is a RuntimeError, wvs.InvalidInput also a ValueError (bad input), with the
// field it names as `.field`.
#include <Python.h>

#include "bindings.hpp"
#include "wvs/tuning/tuning.hpp"

namespace wvs::python {
namespace {

// The exception classes live as long as the interpreter: never released (a static py::object
// would be destroyed after the interpreter has finalised).
PyObject* g_error = nullptr;
PyObject* g_invalid_input = nullptr;
PyObject* g_insufficient_features = nullptr;
PyObject* g_degenerate_configuration = nullptr;
PyObject* g_infeasible_tuning = nullptr;

PyObject* new_exception(py::module_& m, const char* name, py::tuple bases, const char* doc) {
  const std::string qualified = std::string("wvs.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (type == nullptr) throw py::error_already_set();
  m.add_object(name, py::handle(type));
  return type;
}

// A message as a Python str. It may quote bytes of a file that are not UTF-8 (a scenario's unknown
// key), which py::str would refuse with a UnicodeDecodeError in place of the wvs error: they are
// replaced by U+FFFD.
py::str text(const std::string& message) {
  PyObject* decoded = PyUnicode_DecodeUTF8(message.data(), static_cast<Py_ssize_t>(message.size()), "replace");
  if (decoded == nullptr) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(decoded);
}

// Raises `type(message)` with the attributes given.
void raise(PyObject* type, const std::string& message, const std::vector<std::pair<const char*, py::object>>& attributes) {
  py::object exception = py::reinterpret_borrow<py::object>(type)(text(message));
  for (const auto& [name, value] : attributes) exception.attr(name) = value;
  PyErr_SetObject(type, exception.ptr());
}

}  // namespace

std::string shape_text(const py::array& a) {
  std::string text = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) text += (k ? ", " : "") + std::to_string(a.shape(k));
  return text + (a.ndim() == 1 ? ",)" : ")");
}

Eigen::Map<const Eigen::VectorXd> vector_view(const DoubleArray& a, const char* field, Eigen::Index n) {
  if (a.ndim() != 1 || (n >= 0 && a.shape(0) != n))
    throw InvalidInput(field, "an array of shape (" + (n >= 0 ? std::to_string(n) : std::string("n")) + ",)",
                       "shape " + shape_text(a));
  return {a.data(), static_cast<Eigen::Index>(a.shape(0))};
}

py::array_t<double> to_numpy(const Eigen::Ref<const Eigen::VectorXd>& v) {
  py::array_t<double> a(v.size());
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

py::array_t<double> to_numpy_points(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  py::array_t<double> a({M.cols(), M.rows()});
  auto out = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < M.cols(); ++i)
    for (Eigen::Index r = 0; r < M.rows(); ++r) out(i, r) = M(r, i);
  return a;
}

void bind_errors(py::module_& m) {
  const py::handle runtime_error(PyExc_RuntimeError), value_error(PyExc_ValueError);
  g_error = new_exception(m, "Error", py::make_tuple(runtime_error),
                          "Base of every error wvs raises (wvs::Error; a RuntimeError).");
  g_invalid_input = new_exception(
      m, "InvalidInput", py::make_tuple(py::handle(g_error), value_error),
      "Bad input from the caller (wvs::InvalidInput): the message says what was expected and what was got;\n"
      "`.field` names the offending field or argument, e.g. 'points[3].Z', 'lambda', 'pixels'.");
  g_insufficient_features = new_exception(
      m, "InsufficientFeatures", py::make_tuple(py::handle(g_invalid_input)),
      "Fewer points carry weight (or are measured) than the law needs (wvs::InsufficientFeatures);\n"
      "`.needed` and `.got` are the two counts.");
  g_degenerate_configuration = new_exception(
      m, "DegenerateConfiguration", py::make_tuple(py::handle(g_error)),
      "A point set whose geometry makes the law undefined: collinear points, a singular W* L*\n"
      "(wvs::DegenerateConfiguration).");
  g_infeasible_tuning = new_exception(
      m, "InfeasibleTuning", py::make_tuple(py::handle(g_invalid_input)),
      "No (n, m) of the requested kind in the box satisfies Eq. (2) (wvs::InfeasibleTuning).");

  // Most derived first: the first matching catch raises.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InfeasibleTuning& e) {
      raise(g_infeasible_tuning, e.what(), {{"field", text(e.field())}});
    } catch (const InsufficientFeatures& e) {
      raise(g_insufficient_features, e.what(),
            {{"field", text(e.field())}, {"needed", py::int_(e.needed())}, {"got", py::int_(e.got())}});
    } catch (const InvalidInput& e) {
      raise(g_invalid_input, e.what(), {{"field", text(e.field())}});
    } catch (const DegenerateConfiguration& e) {
      raise(g_degenerate_configuration, e.what(), {});
    } catch (const Error& e) {
      raise(g_error, e.what(), {});
    }
  });
}

}  // namespace wvs::python

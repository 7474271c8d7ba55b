// The weight shape (n, m) from Eq. (2) (analysis/tuning/include/wvs/tuning/tuning.hpp): the exact
// pair, the NLopt optimum, the integer optimum and the check of a pair. tune() releases the GIL.
#include "bindings.hpp"
#include "wvs/tuning/tuning.hpp"

namespace wvs::python {

void bind_tuning(py::module_& m) {
  py::enum_<TuningObjective>(m, "TuningObjective", "What the optimiser looks for among the pairs meeting Eq. (2).")
      .value("gentlest_transition", TuningObjective::gentlest_transition,
             "minimise max |d gamma / dx| (1/px): bounds the W-dot term Eq. (9) drops (the default)")
      .value("widest_flat_top", TuningObjective::widest_flat_top,
             "maximise the width (px) of the band where gamma >= 1 - alpha");

  OptionsBinder<TuningProblem>(m, "TuningProblem",
                               "alpha, beta and the image interval of Eq. (2); defaults the paper's case\n"
                               "(alpha = 0.1, beta = 0.2, [0, 500] pixels).")
      .field("alpha", &TuningProblem::alpha, "weight lost at x_beta, left at x_half_beta; in (0, 0.5)")
      .field("beta", &TuningProblem::beta, "distance of x_beta from the border, fraction of the interval; in (0, 0.5)")
      .field("x_min", &TuningProblem::x_min, "pixels")
      .field("x_max", &TuningProblem::x_max, "pixels, > x_min")
      .finish()
      .def("validate", &TuningProblem::validate, "Raises wvs.InvalidInput naming the bad field.");

  const std::vector<std::pair<std::string, TuningObjective>> objectives{
      {"gentlest_transition", TuningObjective::gentlest_transition}, {"widest_flat_top", TuningObjective::widest_flat_top}};
  OptionsBinder<TuningOptions>(m, "TuningOptions", "How tune() optimises (n, m).")
      .field("objective", &TuningOptions::objective, "TuningObjective or its word", objectives)
      .field("integer", &TuningOptions::integer, "integer n, m (the lattice of the box, enumerated)")
      .field("min_order", &TuningOptions::min_order, "lower bound of n and m")
      .field("max_order", &TuningOptions::max_order, "upper bound of n and m")
      .field("xtol_rel", &TuningOptions::xtol_rel, "NLopt's relative tolerance on (n, m)")
      .field("max_evaluations", &TuningOptions::max_evaluations, "NLopt's evaluation budget")
      .field("constraint_margin", &TuningOptions::constraint_margin, "relative margin of the constraints")
      .finish()
      .def("validate", &TuningOptions::validate, "Raises wvs.InvalidInput naming the bad field.");

  py::class_<Eq2Check>(m, "Eq2Check", "Both sides of Eq. (2) and Eq. (3) at one pair (n, m).")
      .def_readonly("n", &Eq2Check::n)
      .def_readonly("m", &Eq2Check::m)
      .def_readonly("x_beta", &Eq2Check::x_beta)
      .def_readonly("x_half_beta", &Eq2Check::x_half_beta)
      .def_readonly("x_beta_mirror", &Eq2Check::x_beta_mirror)
      .def_readonly("x_half_beta_mirror", &Eq2Check::x_half_beta_mirror)
      .def_readonly("required_at_beta", &Eq2Check::required_at_beta, "1 - alpha")
      .def_readonly("required_at_half_beta", &Eq2Check::required_at_half_beta, "alpha")
      .def_readonly("gamma_at_beta", &Eq2Check::gamma_at_beta)
      .def_readonly("gamma_at_half_beta", &Eq2Check::gamma_at_half_beta)
      .def_readonly("gamma_at_beta_mirror", &Eq2Check::gamma_at_beta_mirror)
      .def_readonly("gamma_at_half_beta_mirror", &Eq2Check::gamma_at_half_beta_mirror)
      .def_readonly("margin_beta", &Eq2Check::margin_beta, ">= 0 where the condition holds")
      .def_readonly("margin_half_beta", &Eq2Check::margin_half_beta)
      .def_readonly("margin_beta_mirror", &Eq2Check::margin_beta_mirror)
      .def_readonly("margin_half_beta_mirror", &Eq2Check::margin_half_beta_mirror)
      .def_readonly("satisfies_eq2", &Eq2Check::satisfies_eq2)
      .def_readonly("satisfies_eq3", &Eq2Check::satisfies_eq3)
      .def_readonly("satisfies", &Eq2Check::satisfies, "both");

  py::class_<ExactPair>(m, "ExactPair", "The pair meeting both conditions of Eq. (2) with equality.")
      .def_readonly("n", &ExactPair::n)
      .def_readonly("m", &ExactPair::m)
      .def_readonly("usable", &ExactPair::usable)
      .def_readonly("message", &ExactPair::message);

  py::class_<OptimizedPair>(m, "OptimizedPair", "The optimiser's (or the lattice enumeration's) answer.")
      .def_readonly("n", &OptimizedPair::n)
      .def_readonly("m", &OptimizedPair::m)
      .def_readonly("objective", &OptimizedPair::objective)
      .def_readonly("method", &OptimizedPair::method)
      .def_readonly("status", &OptimizedPair::status)
      .def_readonly("nlopt_result", &OptimizedPair::nlopt_result)
      .def_readonly("evaluations", &OptimizedPair::evaluations)
      .def_readonly("feasible_points", &OptimizedPair::feasible_points)
      .def_readonly("usable", &OptimizedPair::usable)
      .def_readonly("message", &OptimizedPair::message);

  py::class_<EqualOrders>(m, "EqualOrders", "The n = m = k pairs meeting Eq. (2): k in [lo, hi].")
      .def_readonly("lo", &EqualOrders::lo)
      .def_readonly("hi", &EqualOrders::hi)
      .def_readonly("exists", &EqualOrders::exists);

  py::class_<TuningResult>(m, "TuningResult", "What tune() returns.")
      .def_readonly("problem", &TuningResult::problem)
      .def_readonly("options", &TuningResult::options)
      .def_readonly("exact", &TuningResult::exact)
      .def_readonly("exact_check", &TuningResult::exact_check)
      .def_readonly("exact_objective", &TuningResult::exact_objective)
      .def_readonly("continuous", &TuningResult::continuous)
      .def_readonly("optimized", &TuningResult::optimized, "the integer optimum if options.integer, else continuous")
      .def_readonly("optimized_check", &TuningResult::optimized_check)
      .def_readonly("equal_orders", &TuningResult::equal_orders)
      .def_readonly("feasible_polygon", &TuningResult::feasible_polygon,
                    "the feasible (n, m) of the box, a counter-clockwise polygon (list of pairs)");

  // By value: the copies are made with the GIL held, so that another thread changing the Python
  // objects cannot race the run.
  m.def("tune", [](TuningProblem problem, TuningOptions options) { return tune(problem, options); },
        py::arg("problem") = TuningProblem{}, py::arg("options") = TuningOptions{},
        py::call_guard<py::gil_scoped_release>(),
        "Solves Eq. (2): exact pair, NLopt optimum, integer optimum if asked, feasible polygon.\n"
        "Raises wvs.InvalidInput for a bad problem or options, wvs.InfeasibleTuning if nothing fits.");
  m.def("exact_pair", &exact_pair, py::arg("problem") = TuningProblem{},
        "The pair meeting both conditions of Eq. (2) with equality (log-log linear system).");
  m.def("check", &check, py::arg("problem"), py::arg("n"), py::arg("m"),
        "Eq. (2) and Eq. (3) evaluated at (n, m).");
}

}  // namespace wvs::python

#pragma once
// Private to core/src (not installed): what both laws hand to the solve of Eq. (9). The terms with
// Mansard's continuous inverse, in the form of solve_weighted_task_terms (TaskTerms, control.hpp),
// so that both laws and the invariant law's image-based fallback hand the same three terms to
// apply_control; and the pseudo-inverse solve's input, set up from a law's options in one place.

#include <optional>

#include "wvs/continuous_inverse.hpp"
#include "wvs/control.hpp"
#include "wvs/law_options.hpp"
#include "wvs/task.hpp"

namespace wvs::detail {

/// e = J^(+H) (s - s*), d = e (C = J^(+H) recomputed: C W L-hat = I on the dof kept) and
/// v_ff = J^(+H) s*-dot. The columns of the dof not controlled are zeroed in J first
/// (vpServo::setCameraDoF, as the pseudo-inverse solve does). Allocates nothing.
inline void solve_continuous_terms(Eigen::Ref<MatrixX6d> J, const Eigen::Ref<const Eigen::VectorXd>& h,
                                   const Eigen::Ref<const Eigen::VectorXd>& error,
                                   const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot,
                                   const DofMask& controlled_dof, ContinuousInverse& inverse, TaskTerms& terms,
                                   LawDiagnostics& diag) {
  for (int j = 0; j < 6; ++j)
    if (!controlled_dof(j)) J.col(j).setZero();
  // With lambda = 0 the twist of solve_continuous_task is the feed-forward alone.
  solve_continuous_task(J, h, error, s_star_dot, 0.0, inverse, terms.v_ff, terms.e, diag);
  terms.d = terms.e;
}

/// The input of solve_weighted_task_terms for a law's stacks A = W L-hat, b = W (s - s*) and, with
/// feed-forward, f = W s*-dot (Eq. 4 and 9): its gain, C* = (W* L*)^+ when C is fixed at the
/// reference, the diagnostics it asks for and its dof mask. Eq. (8)'s D is the caller's to add.
inline WeightedTaskInput pseudo_inverse_input(const MatrixX6d& A, const Eigen::VectorXd& b,
                                              const std::optional<Eigen::Ref<const Eigen::VectorXd>>& f,
                                              const LawOptions& options, const Matrix6Xd& C_star) {
  WeightedTaskInput in{A, b};
  if (f) in.f.emplace(*f);
  in.lambda = options.lambda;
  if (options.gain_matrix == GainMatrix::kFixedAtReference) in.C_fixed.emplace(C_star);
  in.full_diagnostics = options.full_diagnostics;
  in.controlled_dof = options.control.controlled_dof;
  return in;
}

}  // namespace wvs::detail

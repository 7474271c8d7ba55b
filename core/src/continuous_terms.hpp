#pragma once
// Private to core/src (not installed): the terms of Eq. (9) with Mansard's continuous inverse, in
// the form of solve_weighted_task_terms (TaskTerms, control.hpp), so that both laws and the
// invariant law's image-based fallback hand the same three terms to apply_control.

#include <optional>

#include "wvs/continuous_inverse.hpp"
#include "wvs/control.hpp"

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

}  // namespace wvs::detail

#pragma once
/// @file positivity.hpp
/// The linear algebra of the positivity checks of `wvs verify` (step_check.hpp): the smallest
/// eigenvalue of a symmetric part and the pseudo-inverse C = (W L)^+ with the laws' rank threshold.
/// The reference combination matrix C* = (W* L*)^+ (the text after Eq. 9) is the law's own C_star().

#include <Eigen/Core>

#include "wvs/task.hpp"

namespace wvs {

/// lambda_min((M + M^T) / 2): M + M^T > 0 iff this is > 0.
double min_symmetric_eigenvalue(const Matrix6d& M);

/// The pseudo-inverse of a k x 6 matrix (C = (W L)^+), rank threshold kRankThreshold as the laws use.
Matrix6Xd pseudo_inverse(const MatrixX6d& A);

}  // namespace wvs

#pragma once
/// @file positivity.hpp
/// The linear algebra of the positivity checks of `wvs verify` (step_check.hpp): the smallest
/// eigenvalue of a symmetric part, the pseudo-inverse C = (W L)^+ with the laws' rank threshold,
/// and the reference combination matrix C* = (W* L*)^+ of each law (the text after Eq. 9).

#include <Eigen/Core>

#include "wvs/image_based_law.hpp"
#include "wvs/invariant_law.hpp"
#include "wvs/task.hpp"

namespace wvs {

using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// lambda_min((M + M^T) / 2): M + M^T > 0 iff this is > 0.
double min_symmetric_eigenvalue(const Matrix6d& M);

/// The pseudo-inverse of a k x 6 matrix (C = (W L)^+), rank threshold kRankThreshold as the laws use.
Matrix6Xd pseudo_inverse(const MatrixX6d& A);

/// C* = (W* L*)^+ of an image-based law: its reference points, depths and weights (1 if unweighted).
Matrix6Xd reference_gain(const ImageBasedLaw& law);

/// C* = (W* L_q*)^+ of an invariant law (Section IV): L_q at the reference, rows of point i times w_i.
Matrix6Xd reference_gain(const InvariantLaw& law);

}  // namespace wvs

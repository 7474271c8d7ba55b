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

/// The spectral radius of the frozen delayed loop e_{j+1} = e_j - a M e_{j-d} (an image every
/// frame, the command held over it, d frames of latency, a = lambda T): the largest |z| over the
/// roots of det(z^{d+1} I - z^d I + a M) = prod_i (z^{d+1} - z^d + a mu_i), mu_i the eigenvalues
/// of M. The loop is stable iff it is < 1; d = 0 gives max |1 - a mu_i|.
/// @throws wvs::InvalidInput if d < 0 or d > kMaxDelayedFrames (the companion matrices would be large).
double delayed_spectral_radius(const Matrix6d& M, double a, int d);

/// The largest latency delayed_spectral_radius takes, frames.
inline constexpr int kMaxDelayedFrames = 32;

}  // namespace wvs

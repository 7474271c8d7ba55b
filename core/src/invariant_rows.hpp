#pragma once
// Implementation detail of core/src (not installed): invariant_interaction_matrix in its two
// passes (invariant_space.cpp), so that the invariant law can fuse the second with the weighting
// of its rows and the normal equations (invariant_law.cpp), and the last step of Eq. (11), which
// the law's vectorised pass (invariant_point_kernel.cpp) shares with set_second_moment.

#include <Eigen/Core>

#include "wvs/invariant_space.hpp"

namespace wvs::detail {

/// C_i of invariant_interaction_matrix, carried by five 6-vectors over the points (see there):
/// Phi(T^-1 S-dot_k T^-T) q_i = (a c00_k + b c01_k + c c02_k, b c11_k + c c12_k, 0), q_i = (a, b, c),
/// kept as the three 2 x 6 blocks by which a, b and c multiply: P_a = [c00; 0], P_b = [c01; c11],
/// P_c = [c02; c12].
struct InvariantCorrection {
  using RowPair = Eigen::Matrix<double, 2, 6>;
  RowPair P_a = RowPair::Zero(), P_b = RowPair::Zero(), P_c = RowPair::Zero();
  bool valid = false;  ///< some point carries weight (otherwise every row is zero and stays so)

  /// L_qi = G_i - C_i on the point's rows 0 and 1 (row 2 is zero): the second pass, point i.
  template <class Q>
  RowPair corrected(const Q& q_i, const RowPair& G_i) const {
    return G_i - (q_i(0) * P_a + q_i(1) * P_b + q_i(2) * P_c);
  }
};

/// The sums of Eq. (11) over the points carrying weight, w_i = gamma_i^2 and p_i = (u_i, v_i, 1):
/// sum w u^2, sum w u v, sum w u, sum w v^2, sum w v and sum w, each added in the points' order as
/// (w u) u, (w u) v, w u, (w v) v, w v, w.
struct SecondMomentSums {
  double s00 = 0.0, s01 = 0.0, s02 = 0.0, s11 = 0.0, s12 = 0.0, sum_w = 0.0;
};

/// S of Eq. (11) from its sums (sum_w > 0): each divided by sum w, S(2, 2) = 1 exactly.
void second_moment_of_sums(const SecondMomentSums& sums, Eigen::Matrix3d& S);

/// The first pass: G_i = T_m^-1 L_mi on rows 3i, 3i + 1 of L_q (row 3i + 2 zero, and all three
/// zero where gamma_i = 0), and the correction C. Arguments as invariant_interaction_matrix's.
InvariantCorrection invariant_rows_uncorrected(const Eigen::Ref<const Eigen::Matrix3d>& T_m_inverse,
                                               const Eigen::Ref<const Eigen::Matrix2Xd>& m,
                                               const Eigen::Ref<const Eigen::Matrix3Xd>& q,
                                               const Eigen::Ref<const Eigen::VectorXd>& depths,
                                               const Eigen::Ref<const Eigen::VectorXd>& gamma,
                                               Eigen::Ref<MatrixX6d> L_q);

}  // namespace wvs::detail

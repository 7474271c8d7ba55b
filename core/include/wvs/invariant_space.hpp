#pragma once
/// @file invariant_space.hpp
/// The weighted projective space Q^gamma of Section IV of García-Aracil, Pérez, Sabater, Malis et
/// al., "Preserving the continuity of visual servoing despite changing image features" (IROS
/// 2004), after Malis, "Visual servoing invariant to changes in camera intrinsic parameters"
/// (IEEE TRA 2004):
///
///   S   = (1/n) sum_i gamma_i^2 p_i p_i^T            Eq. (11), gamma_i of Eq. (10), sum gamma_i^2 = n
///   S   = T T^T,  T upper triangular, diag(T) > 0    Eq. (14)
///   q_i = T^-1 p_i                                    Eq. (16)
///
/// p_i = (u_i, v_i, 1) in pixels, or m_i = (x_i, y_i, 1) in normalized coordinates: since p = K m
/// with K upper triangular, S_p = K S_m K^T (Eq. 12) and, the upper-triangular factor with a
/// positive diagonal being unique, T_p = K T_m (Eq. 15), so q does not depend on K (Eq. 16).
///
/// The paper says "Cholesky decomposition", but the usual Cholesky factor (Eigen's LLT) is LOWER
/// triangular, and then L_p = K L_m Q for some rotation Q that depends on K: q = Q^T L_m^-1 m is
/// no longer invariant. Only the upper factor gives Eq. (15); `upper_triangular_factor` computes it.
///
/// The normalization: S is divided by sum_i gamma_i^2 (= n after Eq. (10), = the number of points
/// with unit weight in the unweighted law), so that the redistribution of Eq. (10) is built in and
/// the (3,3) entry of S_m and S_p is exactly 1: T(2,2) = 1 and the third coordinate of every q_i
/// is 1. The invariant space is in effect two-dimensional, and the n points of Q satisfy the five
/// constraints sum gamma_i^2 q_i q_i^T / n = I: s = (q_1 .. q_n) has 2n - 5 degrees of freedom,
/// so the law controls the six dof only from six points carrying weight (rank <= 2n - 5 below).
/// For coplanar points the rank is at most 3 whatever n (the 8 parameters of a homography minus
/// the 5 of an upper-triangular T); see `invariant_interaction_matrix`.

#include <Eigen/Core>
#include <cmath>

#include "wvs/camera.hpp"
#include "wvs/task.hpp"

namespace wvs {

using Matrix36d = Eigen::Matrix<double, 3, 6>;

/// Above this bound on its condition number (`InvariantSpace::condition_bound`) S is treated as
/// singular (collinear points): q = T^-1 p then loses about half of its digits to rounding
/// (error ~ eps sqrt(cond)).
inline constexpr double kMaxSConditionNumber = 1e12;

/// The upper-triangular factor of a symmetric positive-definite 3x3 matrix: S = T T^T with T
/// upper triangular and a positive diagonal (Eq. 14 as Eq. 15 needs it). Closed form, from the
/// last row and column up:
///   T = [a b c; 0 d e; 0 0 f]:  f = sqrt(S22), e = S12 / f, c = S02 / f,
///                               d = sqrt(S11 - e^2), b = (S01 - c e) / d, a = sqrt(S00 - b^2 - c^2).
/// (Equivalently T = J L J with J the reversal permutation and J S J = L L^T.)
/// Only the upper triangle of S is read.
/// @throws wvs::DegenerateConfiguration if a pivot is not positive (S not positive definite) or NaN.
Eigen::Matrix3d upper_triangular_factor(const Eigen::Ref<const Eigen::Matrix3d>& S);

/// Inverse of an upper-triangular 3x3 matrix with a non-zero diagonal, in closed form.
Eigen::Matrix3d upper_triangular_inverse(const Eigen::Ref<const Eigen::Matrix3d>& T);

/// One weighted projective space: S (Eq. 11 or 13), its upper factor T (Eq. 14) and T^-1.
struct InvariantSpace {
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();          ///< upper triangular, S = T T^T
  Eigen::Matrix3d T_inverse = Eigen::Matrix3d::Identity();  ///< upper triangular
  /// |S|_F trace(S^-1), between the condition number kappa of S and 3 sqrt(3) kappa (cheap).
  double condition_bound = 3.0 * std::sqrt(3.0);
  int weighted_points = 0;  ///< points with gamma_i > 0

  /// The condition number of S, largest over smallest eigenvalue (a 3x3 eigensolver, ~0.1 us).
  double condition_number() const;

  /// Eq. (16): q = T^-1 (p, 1).
  Eigen::Vector3d q(const Eigen::Ref<const Eigen::Vector2d>& p) const {
    return T_inverse.col(2) + T_inverse.leftCols<2>() * p;
  }
};

/// Eq. (11) alone: S of the points with the weights gamma (divided by sum gamma_i^2) into space.S,
/// and space.weighted_points; S is left as it was if no point carries weight. The first half of
/// build_invariant_space, for a caller that reads S (its conditioning) before it factors it.
/// @throws wvs::InvalidInput as build_invariant_space.
void set_second_moment(const Eigen::Ref<const Eigen::Matrix2Xd>& points, const Eigen::Ref<const Eigen::VectorXd>& gamma,
                       InvariantSpace& space);

/// The second half: T, T^-1 and the condition bound from space.S (Eq. 14).
/// @throws wvs::InsufficientFeatures, wvs::DegenerateConfiguration as build_invariant_space.
void factor_invariant_space(InvariantSpace& space);

/// invariant_space_rcond of the points space.S was set from: lambda_min / lambda_max of S, 0 with
/// fewer than three points carrying weight.
double second_moment_rcond(const InvariantSpace& space);

/// Builds the space of the points (column i: (u_i, v_i) or (x_i, y_i); the homogeneous 1 is
/// implied) with the weights gamma (Eq. 10 applied or not: S is divided by sum gamma_i^2). A
/// point whose weight is 0 is never read (its coordinates may be NaN). Allocates nothing.
/// @throws wvs::InvalidInput if the sizes differ or a weight is negative or NaN.
/// @throws wvs::InsufficientFeatures if fewer than three points carry weight.
/// @throws wvs::DegenerateConfiguration if S is singular (the weighted points are collinear):
///   condition bound above kMaxSConditionNumber.
void build_invariant_space(const Eigen::Ref<const Eigen::Matrix2Xd>& points,
                           const Eigen::Ref<const Eigen::VectorXd>& gamma, InvariantSpace& space);

/// The reciprocal condition number lambda_min / lambda_max of S (Eq. 11) of these points and
/// weights, in [0, 1]; 0 with fewer than three points carrying weight. Never throws on a degenerate
/// set (collinear points give ~0): InvariantLaw's blend towards the image-based law reads it.
/// Allocates nothing (a closed-form 3x3 eigensolver).
/// @throws wvs::InvalidInput as build_invariant_space on bad sizes, weights or coordinates.
double invariant_space_rcond(const Eigen::Ref<const Eigen::Matrix2Xd>& points, const Eigen::Ref<const Eigen::VectorXd>& gamma);

/// Convenience: `build_invariant_space` into a new value.
InvariantSpace make_invariant_space(const Eigen::Ref<const Eigen::Matrix2Xd>& points,
                                    const Eigen::Ref<const Eigen::VectorXd>& gamma);

/// Eq. (16) for every point with gamma_i > 0 (column i of q); the other columns are set to 0 and
/// their points are not read.
void invariant_points(const InvariantSpace& space, const Eigen::Ref<const Eigen::Matrix2Xd>& points,
                      const Eigen::Ref<const Eigen::VectorXd>& gamma, Eigen::Ref<Eigen::Matrix3Xd> q);

/// The interaction matrix of the weighted invariant points at fixed weights (W-dot ~ 0, Eq. 9),
/// stacked: rows 3i..3i+2 of L_q are L_qi, with q_i-dot = L_qi v_c.
///
///   L_qi = T_m^-1 (L_mi - C_i),   C_i v_c = T_m-dot q_i
///
/// (the paper prints L_qi = T_m (L_mi - C_i): the inverse is missing). Derivation: m_i = (x, y, 1)
/// has m_i-dot = L_mi v_c with L_mi the 2x6 point interaction matrix over a zero third row.
/// From q_i = T^-1 m_i, q_i-dot = T^-1 (m_i-dot - T-dot q_i). From S = T T^T,
/// S-dot = T-dot T^T + T T-dot^T, so T^-1 S-dot T^-T = X + X^T with X = T^-1 T-dot upper
/// triangular: X = Phi(T^-1 S-dot T^-T), Phi keeping the strict upper triangle and half the
/// diagonal (the derivative of the upper-triangular factor). At fixed weights
/// S-dot = (1/n) sum_j gamma_j^2 (m_j-dot m_j^T + m_j m_j-dot^T), hence, with G_j = T^-1 L_mj,
///   T^-1 S-dot_k T^-T = (1/n) sum_j gamma_j^2 (G_j e_k q_j^T + q_j (G_j e_k)^T)   (column k of v_c)
///   L_qi e_k = G_i e_k - Phi(T^-1 S-dot_k T^-T) q_i.
/// The cost is linear in n (no 3n x 3n matrix). The third row of every L_qi is zero (q_i(2) = 1).
///
/// @param T_m_inverse  T_m^-1 of the space built on the normalized points with the weights gamma
///   (T_m^-1 = T_p^-1 K when the space was built on pixels, Eq. 15); upper triangular, only its
///   upper-left 2x2 block is read (the third row of L_mi being zero).
/// @param m  normalized points (x_i, y_i) (column i), read where gamma_i > 0.
/// @param q  their invariant points (Eq. 16), read where gamma_i > 0.
/// @param depths  Z_i > 0 (metres), read where gamma_i > 0 (not checked here).
/// @param gamma  the weights the space was built with (any positive scale).
/// @param L_q  3n x 6 output; the rows of points with gamma_i = 0 are set to 0.
void invariant_interaction_matrix(const Eigen::Ref<const Eigen::Matrix3d>& T_m_inverse,
                                  const Eigen::Ref<const Eigen::Matrix2Xd>& m,
                                  const Eigen::Ref<const Eigen::Matrix3Xd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& depths,
                                  const Eigen::Ref<const Eigen::VectorXd>& gamma, Eigen::Ref<MatrixX6d> L_q);

/// The rate of the invariant points when the weights change and the points do not (the term
/// the paper neglects with W-dot ~ 0, and the rate of the reference space s* of Eq. (17) while
/// the weights of the current image change):
///   S-dot = sum_j 2 gamma_j gamma_j-dot (p_j p_j^T - S) / sum_j gamma_j^2,
///   q_i-dot = -Phi(T^-1 S-dot T^-T) q_i.
/// @param space  built with (points, gamma).
/// @param q  its invariant points, read where gamma_i > 0.
/// @param gamma_dot  d gamma_i / dt (same scale as gamma); read where gamma_i > 0.
/// @param q_dot  3n output, 0 on the rows of points with gamma_i = 0.
void invariant_points_weight_rate(const InvariantSpace& space, const Eigen::Ref<const Eigen::Matrix2Xd>& points,
                                  const Eigen::Ref<const Eigen::Matrix3Xd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& gamma,
                                  const Eigen::Ref<const Eigen::VectorXd>& gamma_dot,
                                  Eigen::Ref<Eigen::VectorXd> q_dot);

/// The upper-triangular change of pixel coordinates that maps the image bounds onto [-1, 1]^2
/// (Hartley's normalization). Being upper triangular with a positive diagonal it leaves q
/// unchanged (Eq. 15), and it makes the conditioning of S a property of the point set rather than
/// of the pixel units.
Eigen::Matrix3d image_normalization(const ImageBounds& bounds);

}  // namespace wvs

#pragma once
/// @file invariant_point_kernel.hpp
/// Implementation detail of wvs::InvariantLaw::compute (invariant_point_kernel.cpp), not installed:
/// the law's per-point passes over the points stored as a structure of arrays, four points to a
/// block as the image-based law's kernel (image_point_kernel.hpp), for the pseudo-inverse law with
/// L-hat current or desired. The law holds the reference's arrays, its workspace the current
/// points'. In order:
///
///   0. invariant_point_gather: the measurement into the arrays (pixels, depths, the measured
///      flags), with the checks of FeatureMeasurement::validate_point; then the law's
///      point_weights on the arrays (weighting on).
///   1. invariant_point_coordinates: the row weights (gamma_uv or 1 on measured points, 0
///      elsewhere), p~ = N p (image-normalized pixels) and, for L-hat current, m = K^-1 p and
///      1 / Z, lane by lane.
///   2. invariant_second_moments: the sums of Eq. (11) of both spaces with the same weights, in the
///      points' order (the lanes hold u and v of the current and the reference point, not other
///      points), so that S, S*, their factors T (Eq. 14) and the blend's conditioning are those of
///      set_second_moment bit for bit.
///   3. invariant_point_stacks: q_i = T^-1 p~_i and q_i* (Eq. 16, 17); L_q's first pass (the sums
///      of its correction C_i, invariant_rows.hpp); its second, L_qi = G_i - C_i weighted, with
///      W (q - q*), stored in A and b as the scalar loop stores them and added into G = A^T A and
///      A^T b at once (the normal equations of Eq. 9), so that the solve starts from G without
///      reading A again.
///
/// Each lane computes, operation for operation, what the scalar loops compute for its point: q,
/// q*, q - q*, W (q - q*) and G_i = T_m^-1 L_mi are those of the scalar path bit for bit given the
/// same S. The sums are not: those of G = A^T A are added in another order (point i in lane
/// i mod 4), and those of C as sum_j w_j q_jk L_mj, multiplied by T_m^-1 after the sum (the scalar
/// path sums the G_j = T_m^-1 L_mj): eight distinct entries of L_mj per coordinate k instead of
/// the eleven of G_j. Both orders are the same on both widths: the SSE2 and AVX2 copies agree bit
/// for bit (tests/core/invariant_point_kernel_test.cpp, which also bounds the gap to the scalar path).

#include <Eigen/Core>

#include "image_point_kernel.hpp"
#include "wvs/camera.hpp"
#include "wvs/features.hpp"
#include "wvs/invariant_space.hpp"
#include "wvs/point_kernel.hpp"

namespace wvs::detail {

/// The current image, one array per quantity (padded_points(n) entries each). A point not
/// measured, or past n, has u = v = 0, Z = 1 (finite, so that its zero weight gives exact zeros),
/// w = gamma = 0, measured = 0.
struct InvariantPointColumns {
  Eigen::VectorXd u, v;      ///< pixels
  Eigen::VectorXd Z;         ///< depth for L-hat current; 1 with L-hat desired (not read)
  /// Row weight: gamma_uv, or 1 without weighting; 0 if not measured (pass 1; gamma_uv of every
  /// point from point_weights before it).
  Eigen::VectorXd w;
  Eigen::VectorXd measured;  ///< 1 or 0: q = q* = 0 on a point not measured
  Eigen::VectorXd gamma;     ///< the weights of Eq. (10)
  Eigen::VectorXd p_u, p_v;  ///< the kernel's own: p~ = N p
  Eigen::VectorXd x, y;      ///< the kernel's own: m = K^-1 p (L-hat current)
  Eigen::VectorXd inv_Z;     ///< the kernel's own: 1 / Z (L-hat current)
  /// The kernel's own, from pass 3's first half to its second: the first two coordinates of the
  /// point L_q is taken at (q or q*) and of q - q* (the third are 1 and 0 on measured points).
  Eigen::VectorXd q_L0, q_L1, e0, e1;
  double sum_w = 0.0;        ///< sum gamma_i^2, in the points' order (invariant_second_moments)

  explicit InvariantPointColumns(int n = 0);
};

/// The reference, computed once by the law (padded_points(n) entries, zero past n).
struct InvariantReferenceColumns {
  Eigen::VectorXd p_u, p_v;  ///< p~* = N* p*
  Eigen::VectorXd x, y;      ///< m* = K*^-1 p*
  Eigen::VectorXd inv_Z;     ///< 1 / Z*, for L-hat desired
  Eigen::VectorXd pairs;     ///< p~* as (u_0, v_0, u_1, v_1, ...), for the second moment (pass 2)

  InvariantReferenceColumns() = default;
  /// From the law's p~* (2 x n), m* (2 x n) and Z* (n).
  InvariantReferenceColumns(const Eigen::Matrix2Xd& p, const Eigen::Matrix2Xd& m, const Eigen::VectorXd& Z);
};

/// Pass 0 of `kernel` (kGeneric or kAvx2): u, v, Z (the depth if `needs_depth`, else 1) and
/// measured of every point; 0, 0, 1 and 0 where not measured (its pixel and depth not used).
/// Returns the number of measured points, or -1 if a measured point fails
/// FeatureMeasurement::validate_point (the caller then calls it, in order, for the error).
int invariant_point_gather(PointKernel kernel, const FeatureMeasurement& measurement, bool needs_depth,
                           InvariantPointColumns& current);

/// Pass 1 of `kernel`: the row weights w (`weighting`: current.w as point_weights left it on a
/// measured point, 0 elsewhere; otherwise 1 on a measured point, 0 elsewhere), p~ = N p (N
/// diagonal plus offset, as the scalar normalize_pixel) and, with `L_current`, m = K^-1 p
/// (Intrinsics::normalized) and 1 / Z. Returns the number of points with w > 0.
int invariant_point_coordinates(PointKernel kernel, int n, const Eigen::Matrix3d& N, const Intrinsics& K,
                                bool L_current, bool weighting, InvariantPointColumns& current);

/// Pass 2 of `kernel`: S (Eq. 11) of the current points p~ and S* of the reference points p~*, both with the
/// weights current.gamma, into space.S and reference_space.S with their weighted_points (S left
/// as it was if no point carries weight), and current.sum_w: set_second_moment's sums in its
/// order, bit for bit. The points' coordinates and weights are finite (pass 0 checked them), so a
/// point with gamma_i = 0 adds exact zeros where set_second_moment skips it.
void invariant_second_moments(PointKernel kernel, int n, InvariantPointColumns& current,
                              const InvariantReferenceColumns& reference, InvariantSpace& space,
                              InvariantSpace& reference_space);

/// What pass 3 fills (the scalar path's quantities, in its layout): q and q* (3 x n, 0 on points
/// not measured), A = W L_q (3n x 6, the third row of each point 0), b = W (q - q*) and q - q*
/// (3n), and G = A^T A (both triangles), A^T b.
struct InvariantPointStacks {
  Eigen::Ref<Eigen::Matrix3Xd> q;
  Eigen::Ref<Eigen::Matrix3Xd> q_star;
  Eigen::Ref<Eigen::Matrix<double, Eigen::Dynamic, 6>> A;
  Eigen::Ref<Eigen::VectorXd> b;
  Eigen::Ref<Eigen::VectorXd> feature_error;
  Eigen::Matrix<double, 6, 6>& G;
  Eigen::Matrix<double, 6, 1>& A_t_b;
};

/// The spaces pass 3 reads: T^-1 of the current and of the reference space (Eq. 16, 17), and
/// T_m^-1 of the space L_q is taken in (Eq. 15: T_p~^-1 N K for L-hat current, T_p~*^-1 N* K* for
/// desired), all upper triangular.
struct InvariantSpaces {
  const Eigen::Matrix3d& T_inverse;
  const Eigen::Matrix3d& T_star_inverse;
  const Eigen::Matrix3d& T_m_inverse;
};

/// Pass 3 of `kernel` (kGeneric or kAvx2). L_q of the current points (m, Z, q) if `L_current`,
/// else of the reference points (m*, Z*, q*). At least one point carries weight (sum_w > 0).
void invariant_point_stacks(PointKernel kernel, int n, InvariantPointColumns& current,
                            const InvariantReferenceColumns& reference, const InvariantSpaces& spaces, bool L_current,
                            InvariantPointStacks& out);

}  // namespace wvs::detail

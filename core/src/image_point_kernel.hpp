#pragma once
/// @file image_point_kernel.hpp
/// Implementation detail of wvs::ImageBasedLaw::compute (image_point_kernel.cpp), not installed:
/// the per-point loop of the law as one vectorised pass over the points, stored as a structure of
/// arrays. The law holds the reference's arrays, its workspace the current points'.
///
/// For each point it forms the two rows of W L-hat (the point interaction matrix of
/// interaction.hpp, from the current point or from the reference) and of W (s - s*), stores them
/// in the workspace's A and b as the scalar loop does, and adds them into G = A^T A and A^T b at
/// once, the normal equations of Eq. (9) with C = (W L-hat)^+: the solve (task.cpp) then starts
/// from G without reading A again.

#include <Eigen/Core>

#include "wvs/camera.hpp"
#include "wvs/point_kernel.hpp"

namespace wvs::detail {

/// Points per block of the kernel: four doubles, one AVX register (two SSE2 registers in the
/// generic build). The arrays below hold a multiple of it, the points past n padded so that they
/// add exactly zero.
inline constexpr int kPointLanes = 4;

/// Points rounded up to a whole number of blocks.
inline int padded_points(int n) { return (n + kPointLanes - 1) / kPointLanes * kPointLanes; }

/// The current image, one array per quantity (padded_points(n) entries each), filled by the law's
/// scalar pass (validation, weights) before the kernel. A point not measured, or past n, has
/// u = v = 0, Z = 1 (finite, so that its zero weight gives exact zeros), w = 0, measured = 0.
struct ImagePointColumns {
  Eigen::VectorXd u, v;      ///< pixels
  Eigen::VectorXd Z;         ///< depth for L-hat current; 1 with L-hat desired (not read)
  Eigen::VectorXd w;         ///< row weight: gamma_uv, or 1 without weighting; 0 if not measured
  Eigen::VectorXd measured;  ///< 1 or 0: s - s* is 0 on a point not measured, whatever its weight
  Eigen::VectorXd x, y;      ///< the kernel's own: m = K^-1 p
  Eigen::VectorXd inv_Z;     ///< the kernel's own: 1 / Z (L-hat current)

  explicit ImagePointColumns(int n = 0);
};

/// The reference, computed once by the law (padded_points(n) entries, zero past n).
struct ReferencePointColumns {
  Eigen::VectorXd x, y;   ///< s* = m_i* (normalized)
  Eigen::VectorXd inv_Z;  ///< 1 / Z_i*, for L-hat desired

  ReferencePointColumns() = default;
  /// From s* stacked (2n) and Z* (n).
  ReferencePointColumns(const Eigen::Ref<const Eigen::VectorXd>& s_star,
                        const Eigen::Ref<const Eigen::VectorXd>& Z_star);
};

/// What the kernel fills: A = W L-hat (2n x 6, column-major), b = W (s - s*) and s - s* (2n),
/// and G = A^T A (both triangles), A^T b.
struct ImagePointStacks {
  Eigen::Ref<Eigen::Matrix<double, Eigen::Dynamic, 6>> A;
  Eigen::Ref<Eigen::VectorXd> b;
  Eigen::Ref<Eigen::VectorXd> feature_error;
  Eigen::Matrix<double, 6, 6>& G;
  Eigen::Matrix<double, 6, 1>& A_t_b;
};

/// The vectorised per-point pass of `kernel` (kGeneric or kAvx2, resolve_point_kernel's).
/// L-hat of the current point if `L_current`, else of the reference point.
void image_point_stacks(PointKernel kernel, int n, ImagePointColumns& current, const ReferencePointColumns& reference,
                        const Intrinsics& intrinsics, bool L_current, ImagePointStacks& out);

}  // namespace wvs::detail

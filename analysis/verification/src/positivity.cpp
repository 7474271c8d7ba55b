#include "wvs/verification/positivity.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "wvs/interaction.hpp"
#include "wvs/invariant_space.hpp"
#include "wvs/weight.hpp"

namespace wvs {

double min_symmetric_eigenvalue(const Matrix6d& M) {
  const Matrix6d S = 0.5 * (M + M.transpose());
  Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(S, Eigen::EigenvaluesOnly);
  return eigen.eigenvalues()(0);
}

Matrix6Xd pseudo_inverse(const MatrixX6d& A) {
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(A);
  cod.setThreshold(kRankThreshold);
  return cod.pseudoInverse();
}

Matrix6Xd reference_gain(const ImageBasedLaw& law) {
  const ReferenceFeatures& ref = law.reference();
  const int n = law.size();
  MatrixX6d WL(2 * n, 6);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d m = ref.camera.intrinsics.normalized(ref.pixels.col(i));
    const double w = law.options().weighting ? point_weight(ref.pixels.col(i), ref.camera.bounds, law.options().shape) : 1.0;
    WL.middleRows<2>(2 * i) = w * point_interaction_matrix(m.x(), m.y(), ref.depths(i));
  }
  return pseudo_inverse(WL);
}

namespace {

Eigen::Vector2d normalized_pixel(const Eigen::Matrix3d& N, const Eigen::Vector2d& p) {
  return {N(0, 0) * p.x() + N(0, 2), N(1, 1) * p.y() + N(1, 2)};
}

}  // namespace

Matrix6Xd reference_gain(const InvariantLaw& law) {
  const ReferenceFeatures& ref = law.reference();
  const int n = law.size();
  const Eigen::Matrix3d N = image_normalization(ref.camera.bounds);
  Eigen::Matrix2Xd p(2, n), m(2, n);
  Eigen::VectorXd w(n), gamma(n);
  for (int i = 0; i < n; ++i) {
    p.col(i) = normalized_pixel(N, ref.pixels.col(i));
    m.col(i) = ref.camera.intrinsics.normalized(ref.pixels.col(i));
    w(i) = law.options().weighting ? point_weight(ref.pixels.col(i), ref.camera.bounds, law.options().shape) : 1.0;
  }
  redistribute_weights(w, gamma);
  const InvariantSpace space = make_invariant_space(p, gamma);
  Eigen::Matrix3Xd q(3, n);
  invariant_points(space, p, gamma, q);
  MatrixX6d L(3 * n, 6);
  invariant_interaction_matrix(space.T_inverse * N * ref.camera.intrinsics.K(), m, q, ref.depths, gamma, L);
  for (int i = 0; i < n; ++i) L.middleRows<3>(3 * i) *= w(i);
  return pseudo_inverse(L);
}

}  // namespace wvs

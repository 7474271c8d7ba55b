#include "wvs/verification/positivity.hpp"

#include <Eigen/Eigenvalues>
#include <complex>
#include <string>

#include "wvs/errors.hpp"


namespace wvs {

double min_symmetric_eigenvalue(const Matrix6d& M) {
  const Matrix6d S = 0.5 * (M + M.transpose());
  Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(S, Eigen::EigenvaluesOnly);
  return eigen.eigenvalues()(0);
}

double delayed_spectral_radius(const Matrix6d& M, double a, int d) {
  if (d < 0 || d > kMaxDelayedFrames)
    throw InvalidInput("latency_frames", "a latency in [0, " + std::to_string(kMaxDelayedFrames) + "] frames",
                       std::to_string(d));
  const Eigen::Matrix<std::complex<double>, 6, 1> mu = M.eigenvalues();
  double radius = 0.0;
  for (int i = 0; i < 6; ++i) {
    const std::complex<double> c = a * mu(i);
    if (d == 0) {
      radius = std::max(radius, std::abs(1.0 - c));
      continue;
    }
    // Companion matrix of the monic z^{d+1} - z^d + c: ones below the diagonal, last column minus
    // the coefficients of z^0 .. z^d, that is (-c, 0, ..., 0, 1).
    Eigen::MatrixXcd companion = Eigen::MatrixXcd::Zero(d + 1, d + 1);
    companion.diagonal(-1).setOnes();
    companion(0, d) = -c;
    companion(d, d) = 1.0;
    const Eigen::VectorXcd roots = Eigen::ComplexEigenSolver<Eigen::MatrixXcd>(companion, false).eigenvalues();
    radius = std::max(radius, roots.cwiseAbs().maxCoeff());
  }
  return radius;
}

}  // namespace wvs

#include "wvs/verification/positivity.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>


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

}  // namespace wvs

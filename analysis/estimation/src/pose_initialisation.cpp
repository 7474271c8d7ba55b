#include "wvs/estimation/pose_initialisation.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

#include "estimation_support.hpp"

namespace wvs {
namespace {

/// Similarity T (3x3) that moves 2D points to centroid 0 and mean distance sqrt(2) (Hartley &
/// Zisserman, "Multiple View Geometry", 2nd ed., 2004, Sec. 4.4.4).
Eigen::Matrix3d normalising_2d(const Eigen::Ref<const Eigen::Matrix2Xd>& x) {
  const Eigen::Vector2d c = x.rowwise().mean();
  const double d = (x.colwise() - c).colwise().norm().mean();
  const double s = d > 0.0 ? std::sqrt(2.0) / d : 1.0;
  Eigen::Matrix3d T;
  T << s, 0.0, -s * c.x(), 0.0, s, -s * c.y(), 0.0, 0.0, 1.0;
  return T;
}

/// Same in 3D: centroid 0, mean distance sqrt(3).
Eigen::Matrix4d normalising_3d(const Eigen::Ref<const Eigen::Matrix3Xd>& X) {
  const Eigen::Vector3d c = X.rowwise().mean();
  const double d = (X.colwise() - c).colwise().norm().mean();
  const double s = d > 0.0 ? std::sqrt(3.0) / d : 1.0;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity() * s;
  T(3, 3) = 1.0;
  T.topRightCorner<3, 1>() = -s * c;
  return T;
}

/// The closest rotation to M (Frobenius), det = +1.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

/// Smallest right singular vector of A, with the ratio of the two smallest singular values
/// (near 1 means the null space is not one-dimensional).
Eigen::VectorXd null_vector(const Eigen::MatrixXd& A, double& second_smallest_over_largest) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const auto& sv = svd.singularValues();
  const auto k = A.cols();
  second_smallest_over_largest = sv(0) > 0.0 ? sv(k - 2) / sv(0) : 0.0;
  return svd.matrixV().col(k - 1);
}

constexpr double kRankTolerance = 1e-9;  // relative singular value below which a system is rank deficient

/// The direct linear transform (Hartley & Zisserman Alg. 4.1 and 7.1): the 3 x D matrix H, up to
/// scale, with x_i ~ H X_i, from the Hartley-normalised homogeneous image points x (3 x n) and
/// scene points X (D x n). Empty when the system's null space is not one-dimensional.
template <int D>
std::optional<Eigen::Matrix<double, 3, D>> solve_dlt(const Eigen::Matrix3Xd& x,
                                                     const Eigen::Matrix<double, D, Eigen::Dynamic>& X) {
  const auto n = x.cols();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * n, 3 * D);
  for (Eigen::Index i = 0; i < n; ++i) {
    A.template block<1, D>(2 * i, 0) = X.col(i).transpose();
    A.template block<1, D>(2 * i, 2 * D) = -x(0, i) / x(2, i) * X.col(i).transpose();
    A.template block<1, D>(2 * i + 1, D) = X.col(i).transpose();
    A.template block<1, D>(2 * i + 1, 2 * D) = -x(1, i) / x(2, i) * X.col(i).transpose();
  }
  double conditioning = 0.0;
  const Eigen::VectorXd h = null_vector(A, conditioning);
  if (conditioning < kRankTolerance) return std::nullopt;
  Eigen::Matrix<double, 3, D> H;
  H << h.template segment<D>(0).transpose(), h.template segment<D>(D).transpose(),
      h.template segment<D>(2 * D).transpose();
  return H;
}

}  // namespace

LinearPose dlt_pose(const Eigen::Ref<const Eigen::Matrix2Xd>& m, const Eigen::Ref<const Eigen::Matrix3Xd>& o_P) {
  // Hartley & Zisserman Alg. 7.1: m_i ~ P (o_P_i, 1) with P = lambda [R | t] in normalized coordinates.
  LinearPose out;
  out.method = PoseInitialisation::kDlt;
  const Eigen::Matrix3d T2 = normalising_2d(m);
  const Eigen::Matrix4d T3 = normalising_3d(o_P);
  const auto Pn = solve_dlt<4>(T2 * m.colwise().homogeneous(), T3 * o_P.colwise().homogeneous());
  if (!Pn) {
    out.status = DepthStatus::kDegenerateConfiguration;
    out.reason = "DLT system has a null space of dimension > 1";
    return out;
  }
  Eigen::Matrix<double, 3, 4> P = T2.inverse() * *Pn * T3;
  // P = lambda [R | t]: the sign that makes det(R) = +1, lambda the mean singular value.
  if (P.leftCols<3>().determinant() < 0.0) P = -P;
  const Eigen::Matrix3d M = P.leftCols<3>();
  const double lambda = Eigen::JacobiSVD<Eigen::Matrix3d>(M).singularValues().mean();
  if (!(lambda > 0.0)) {
    out.status = DepthStatus::kDegenerateConfiguration;
    out.reason = "DLT gave a singular rotation block";
    return out;
  }
  Pose cMo;
  cMo.R = nearest_rotation(M / lambda);
  cMo.t = P.col(3) / lambda;
  out.cMo = cMo;
  out.status = DepthStatus::kConverged;
  return out;
}

namespace {

LinearPose homography_pose(const Eigen::Ref<const Eigen::Matrix2Xd>& m, const Eigen::Ref<const Eigen::Matrix3Xd>& o_P,
                           const Eigen::Matrix3d& plane_axes, const Eigen::Vector3d& centroid) {
  // Z. Zhang, "A flexible new technique for camera calibration", IEEE PAMI 2000: in plane
  // coordinates (a, b, 0), m ~ H (a, b, 1) with H = lambda [r1 r2 t].
  LinearPose out;
  out.method = PoseInitialisation::kHomography;
  const auto n = m.cols();
  Pose oMp;  // plane frame p: x, y in the plane, z along its normal
  oMp.R = plane_axes;
  oMp.t = centroid;
  const Eigen::Matrix2Xd ab = (plane_axes.transpose() * (o_P.colwise() - centroid)).topRows<2>();
  const Eigen::Matrix3d T2 = normalising_2d(m);
  const Eigen::Matrix3d Ta = normalising_2d(ab);
  const auto Hn = solve_dlt<3>(T2 * m.colwise().homogeneous(), Ta * ab.colwise().homogeneous());
  if (!Hn) {
    out.status = DepthStatus::kDegenerateConfiguration;
    out.reason = "homography system has a null space of dimension > 1 (three points collinear?)";
    return out;
  }
  Eigen::Matrix3d H = T2.inverse() * *Hn * Ta;
  // Cheirality fixes the sign of lambda: the depths lambda^-1 H.row(2) (a, b, 1) must all be positive.
  int positive = 0;
  for (Eigen::Index i = 0; i < n; ++i) positive += H.row(2).dot(ab.col(i).homogeneous()) > 0.0 ? 1 : 0;
  if (positive != n && positive != 0) {
    out.status = DepthStatus::kPointBehindCamera;
    out.reason = "the plane that fits the measurements crosses the camera";
    return out;
  }
  if (positive == 0) H = -H;
  const double lambda = 0.5 * (H.col(0).norm() + H.col(1).norm());
  Eigen::Matrix3d R_cp;
  R_cp.col(0) = H.col(0) / lambda;
  R_cp.col(1) = H.col(1) / lambda;
  R_cp.col(2) = R_cp.col(0).cross(R_cp.col(1));
  Pose cMp;
  cMp.R = nearest_rotation(R_cp);
  cMp.t = H.col(2) / lambda;
  out.cMo = cMp * oMp.inverse();
  out.status = DepthStatus::kConverged;
  return out;
}

}  // namespace

LinearPose posit_pose(const Eigen::Ref<const Eigen::Matrix2Xd>& m, const Eigen::Ref<const Eigen::Matrix3Xd>& o_P) {
  // D. DeMenthon & L. Davis, "Model-based object pose in 25 lines of code", IJCV 1995: with
  // reference point P0 and eps_i = (P0Pi . k) / Z0,
  //   x_i (1 + eps_i) - x_0 = P0Pi . I,  y_i (1 + eps_i) - y_0 = P0Pi . J,  I = i / Z0, J = j / Z0,
  // solved for I, J by least squares, then eps_i updated until it settles.
  LinearPose out;
  out.method = PoseInitialisation::kPosit;
  const auto n = m.cols();
  const Eigen::MatrixX3d A = (o_P.rightCols(n - 1).colwise() - o_P.col(0)).transpose();
  const Eigen::JacobiSVD<Eigen::MatrixX3d> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  if (svd.singularValues()(2) < kRankTolerance * svd.singularValues()(0)) {
    out.status = DepthStatus::kDegenerateConfiguration;
    out.reason = "POSIT needs non-coplanar points";
    return out;
  }
  Eigen::VectorXd eps = Eigen::VectorXd::Zero(n - 1);
  Eigen::Vector3d i_axis;
  Eigen::Vector3d j_axis;
  Eigen::Vector3d k_axis;
  double Z0 = 1.0;
  double change = std::numeric_limits<double>::infinity();
  while (out.iterations < kPositMaxIterations && !(change < kPositTolerance)) {
    ++out.iterations;
    const Eigen::VectorXd xp = (m.row(0).tail(n - 1).transpose().array() * (1.0 + eps.array())).matrix() -
                               Eigen::VectorXd::Constant(n - 1, m(0, 0));
    const Eigen::VectorXd yp = (m.row(1).tail(n - 1).transpose().array() * (1.0 + eps.array())).matrix() -
                               Eigen::VectorXd::Constant(n - 1, m(1, 0));
    const Eigen::Vector3d I = svd.solve(xp);
    const Eigen::Vector3d J = svd.solve(yp);
    const double sI = I.norm();
    const double sJ = J.norm();
    if (!(sI > 0.0) || !(sJ > 0.0)) {
      out.status = DepthStatus::kDegenerateConfiguration;
      out.reason = "POSIT: the image points coincide";
      return out;
    }
    i_axis = I / sI;
    j_axis = J / sJ;
    k_axis = i_axis.cross(j_axis).normalized();
    Z0 = 1.0 / std::sqrt(sI * sJ);
    const Eigen::VectorXd eps_new = A * k_axis / Z0;
    change = (eps_new - eps).cwiseAbs().maxCoeff();
    eps = eps_new;
  }
  if (!(change < kPositTolerance)) {
    out.status = DepthStatus::kNoConvergence;
    out.reason = "POSIT did not settle in " + std::to_string(kPositMaxIterations) + " iterations (last change of eps " +
                 estimation_text(change) + "): the object is too deep for its distance";
    return out;
  }
  Eigen::Matrix3d R;
  R.row(0) = i_axis.transpose();
  R.row(1) = j_axis.transpose();
  R.row(2) = k_axis.transpose();
  Pose cMo;
  cMo.R = nearest_rotation(R);
  // The reference point lies on its ray at depth Z0: c_P0 = Z0 (x_0, y_0, 1) = R o_P0 + t.
  cMo.t = Z0 * m.col(0).homogeneous() - cMo.R * o_P.col(0);
  out.cMo = cMo;
  out.status = DepthStatus::kConverged;
  return out;
}

const char* to_string(PoseInitialisation init) {
  switch (init) {
    case PoseInitialisation::kNone:
      return "none";
    case PoseInitialisation::kWarmStart:
      return "warm start";
    case PoseInitialisation::kGiven:
      return "given";
    case PoseInitialisation::kDlt:
      return "DLT";
    case PoseInitialisation::kHomography:
      return "homography";
    case PoseInitialisation::kPosit:
      return "POSIT";
  }
  return "unknown";
}

LinearPose linear_pose(const Eigen::Ref<const Eigen::Matrix2Xd>& m, const Eigen::Ref<const Eigen::Matrix3Xd>& o_P,
                       const Intrinsics& intrinsics, double planarity_tolerance) {
  LinearPose out;
  const auto n = m.cols();
  if (n < 4 || o_P.cols() != n) {
    out.status = DepthStatus::kTooFewPoints;
    out.reason = "a pose needs at least 4 points, got " + std::to_string(n);
    return out;
  }
  if (!m.allFinite() || !o_P.allFinite()) {
    out.status = DepthStatus::kNonFiniteMeasurement;
    out.reason = "non-finite input to the linear pose";
    return out;
  }
  const Eigen::Vector3d centroid = o_P.rowwise().mean();
  const Eigen::JacobiSVD<Eigen::Matrix3Xd> shape(o_P.colwise() - centroid, Eigen::ComputeFullU);
  const Eigen::Vector3d s = shape.singularValues();
  if (!(s(0) > 0.0) || s(1) < planarity_tolerance * s(0)) {
    out.status = DepthStatus::kDegenerateConfiguration;
    out.reason = "the measured model points are collinear";
    return out;
  }
  if (s(2) < planarity_tolerance * s(0)) {
    Eigen::Matrix3d axes = shape.matrixU();
    axes.col(2) = axes.col(0).cross(axes.col(1));
    out = homography_pose(m, o_P, axes, centroid);
  } else if (n >= 6) {
    // DLT is exact on exact data but an outlier can throw it far; POSIT is biased by weak
    // perspective but stable, and always puts the points in front. Both are cheap: keep the one
    // with the lower truncated reprojection cost, sum min(|K x_i / z_i - K m_i|^2,
    // kPoseSelectionTruncationPx^2) in pixels of this camera, cheirality ignored so that data that
    // only fit behind the camera choose the DLT and are reported as such below.
    out = dlt_pose(m, o_P);
    const LinearPose posit = posit_pose(m, o_P);
    constexpr double truncation2 = kPoseSelectionTruncationPx * kPoseSelectionTruncationPx;
    auto cost = [&](const LinearPose& candidate) {
      if (!candidate.cMo) return std::numeric_limits<double>::infinity();
      double c = 0.0;
      for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector3d c_P = *candidate.cMo * o_P.col(i);
        if (c_P.z() == 0.0 || !c_P.allFinite()) return std::numeric_limits<double>::infinity();
        const Eigen::Vector2d e = intrinsics.pixel(c_P.head<2>() / c_P.z()) - intrinsics.pixel(m.col(i));
        c += std::min(e.squaredNorm(), truncation2);
      }
      return c;
    };
    if (cost(posit) < cost(out)) out = posit;
  } else {
    out = posit_pose(m, o_P);
  }
  if (out.cMo && !is_finite(*out.cMo)) {
    out.cMo.reset();
    out.status = DepthStatus::kDegenerateConfiguration;
    out.reason = std::string(to_string(out.method)) + " gave a non-finite pose";
    return out;
  }
  if (out.cMo) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if ((*out.cMo * o_P.col(i)).z() <= 0.0) {
        out.cMo.reset();
        out.status = DepthStatus::kPointBehindCamera;
        out.reason = std::string("the pose that fits the measurements (") + to_string(out.method) +
                     ") puts measured point " + std::to_string(i) + " of the fit behind the camera";
        return out;
      }
    }
  }
  return out;
}

}  // namespace wvs

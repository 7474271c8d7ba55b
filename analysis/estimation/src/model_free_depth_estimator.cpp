#include "wvs/analysis/depth_estimation.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "wvs/errors.hpp"

namespace wvs {
namespace {

using Clock = std::chrono::steady_clock;

std::string text(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

void require_positive(const char* field, double x) {
  if (!std::isfinite(x) || !(x > 0.0)) throw InvalidInput(field, "a finite number > 0", text(x));
}

void require_at_least(const char* field, int x, int minimum) {
  if (x < minimum) throw InvalidInput(field, "at least " + std::to_string(minimum), std::to_string(x));
}

bool is_finite(const Pose& pose) { return pose.R.allFinite() && pose.t.allFinite(); }

/// The robust loss on |r|^2, owned by the problem. nullptr is the plain squared loss.
ceres::LossFunction* make_loss(RobustLoss loss, double scale_px) {
  switch (loss) {
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(scale_px);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(scale_px);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

void set_solver_options(ceres::Solver::Options& solver, int max_iterations, double function_tolerance,
                        double parameter_tolerance, double gradient_tolerance) {
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = max_iterations;
  solver.function_tolerance = function_tolerance;
  solver.parameter_tolerance = parameter_tolerance;
  solver.gradient_tolerance = gradient_tolerance;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  solver.num_threads = 1;
}

/// RMS per coordinate of 2D residuals, and the count and RMS of those with |r| <= threshold.
struct ResidualStats {
  double rms = 0.0;
  double inlier_rms = 0.0;
  int inliers = 0;
  int outliers = 0;
};

ResidualStats residual_stats(const Eigen::Ref<const Eigen::Matrix2Xd>& r, double inlier_threshold) {
  ResidualStats s;
  const auto m = r.cols();
  if (m == 0) return s;
  double all = 0.0;
  double in = 0.0;
  for (Eigen::Index i = 0; i < m; ++i) {
    const double e2 = r.col(i).squaredNorm();
    all += e2;
    if (std::sqrt(e2) <= inlier_threshold) {
      in += e2;
      ++s.inliers;
    } else {
      ++s.outliers;
    }
  }
  s.rms = std::sqrt(all / (2.0 * static_cast<double>(m)));
  s.inlier_rms = s.inliers > 0 ? std::sqrt(in / (2.0 * s.inliers)) : 0.0;
  return s;
}

Eigen::Vector2d pixel_of(const Intrinsics& K, const Eigen::Vector3d& c_P) {
  return K.pixel(Eigen::Vector2d(c_P.x() / c_P.z(), c_P.y() / c_P.z()));
}

// ---- Linear initialisations ---------------------------------------------------------------------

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
  for (int iteration = 0; iteration < 200; ++iteration) {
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
    const double change = (eps_new - eps).cwiseAbs().maxCoeff();
    eps = eps_new;
    if (change < 1e-12) break;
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

// ---- Ceres cost functions ----------------------------------------------------------------------

/// Reprojection error (pixels) of one model point under cMo = (q, t), q = (w, x, y, z) unit.
struct PoseReprojection {
  PoseReprojection(const Eigen::Vector3d& o_P, const Eigen::Vector2d& p, const Intrinsics& K)
      : o_P_(o_P), p_(p), K_(K) {}

  template <typename T>
  bool operator()(const T* q, const T* t, T* r) const {
    const T o_P[3] = {T(o_P_.x()), T(o_P_.y()), T(o_P_.z())};
    T c_P[3];
    ceres::UnitQuaternionRotatePoint(q, o_P, c_P);
    c_P[0] += t[0];
    c_P[1] += t[1];
    c_P[2] += t[2];
    if (!(c_P[2] > T(1e-9))) return false;  // behind the camera: the step is rejected
    const T x = c_P[0] / c_P[2];
    const T y = c_P[1] / c_P[2];
    r[0] = K_.fx * x + K_.skew * y + K_.u0 - p_.x();
    r[1] = K_.fy * y + K_.v0 - p_.y();
    return true;
  }

  Eigen::Vector3d o_P_;
  Eigen::Vector2d p_;
  Intrinsics K_;
};

/// Reprojection error (pixels) in frame j of the point c_P = (m_c, 1) / rho anchored in the current
/// frame c: rho j_P = jR_c (m_c, 1) + rho jt_c = a + rho b.
struct InverseDepthReprojection {
  InverseDepthReprojection(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector2d& p,
                           const Intrinsics& K)
      : a_(a), b_(b), p_(p), K_(K) {}

  template <typename T>
  bool operator()(const T* rho, T* r) const {
    if (!(rho[0] > T(0.0))) return false;
    const T X = a_.x() + rho[0] * b_.x();
    const T Y = a_.y() + rho[0] * b_.y();
    const T Z = a_.z() + rho[0] * b_.z();
    if (!(Z > T(1e-9))) return false;
    const T x = X / Z;
    const T y = Y / Z;
    r[0] = K_.fx * x + K_.skew * y + K_.u0 - p_.x();
    r[1] = K_.fy * y + K_.v0 - p_.y();
    return true;
  }

  Eigen::Vector3d a_;
  Eigen::Vector3d b_;
  Eigen::Vector2d p_;
  Intrinsics K_;
};

template <typename Result>
Result sized_result(int n) {
  Result result;
  result.depths = Eigen::VectorXd::Zero(n);
  result.has_depth = MeasuredMask::Constant(n, false);
  return result;
}

template <typename Result>
Result& fail(Result& result, DepthStatus status, std::string reason) {
  result.status = status;
  result.reason = std::move(reason);
  result.depths.setZero();
  result.has_depth.setConstant(false);
  return result;
}

/// Checks sizes and finiteness of the measured pixels. Returns false with the result filled in.
template <typename Result>
bool check_measurement(const FeatureMeasurement& measurement, int n, Result& result) {
  if (measurement.pixels.cols() != n || measurement.measured.size() != n) {
    fail(result, DepthStatus::kSizeMismatch,
         "expected " + std::to_string(n) + " points, got " + std::to_string(measurement.pixels.cols()) +
             " pixel columns and " + std::to_string(measurement.measured.size()) + " flags");
    return false;
  }
  for (int i = 0; i < n; ++i) {
    if (measurement.measured(i) && !measurement.pixels.col(i).allFinite()) {
      fail(result, DepthStatus::kNonFiniteMeasurement,
           "point " + std::to_string(i) + " is measured but its pixel is (" + text(measurement.pixels(0, i)) + ", " +
               text(measurement.pixels(1, i)) + ")");
      return false;
    }
  }
  return true;
}

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

// ---- Names --------------------------------------------------------------------------------------

const char* to_string(DepthStatus status) {
  switch (status) {
    case DepthStatus::kConverged: return "converged";
    case DepthStatus::kKeptPrevious: return "kept previous";
    case DepthStatus::kTooFewPoints: return "too few points";
    case DepthStatus::kNonFiniteMeasurement: return "non-finite measurement";
    case DepthStatus::kPointBehindCamera: return "point behind camera";
    case DepthStatus::kNoParallax: return "no parallax";
    case DepthStatus::kDegenerateConfiguration: return "degenerate configuration";
    case DepthStatus::kNoConvergence: return "no convergence";
    case DepthStatus::kResidualTooLarge: return "residual too large";
    case DepthStatus::kSizeMismatch: return "size mismatch";
  }
  return "unknown";
}

const char* to_string(PoseInitialisation init) {
  switch (init) {
    case PoseInitialisation::kNone: return "none";
    case PoseInitialisation::kWarmStart: return "warm start";
    case PoseInitialisation::kDlt: return "DLT";
    case PoseInitialisation::kHomography: return "homography";
    case PoseInitialisation::kPosit: return "POSIT";
  }
  return "unknown";
}

const char* to_string(DepthOrigin source) {
  switch (source) {
    case DepthOrigin::kEstimated: return "estimated";
    case DepthOrigin::kLastGood: return "last good";
    case DepthOrigin::kReference: return "reference";
  }
  return "unknown";
}

std::string DepthEstimate::brief() const {
  std::ostringstream os;
  os.precision(3);
  os << to_string(status) << ": " << points_used << " points, " << iterations << " iterations, rms " << inlier_rms_px
     << " px (" << outliers << " outliers)";
  if (!reason.empty()) os << "; " << reason;
  return os.str();
}

// ---- Options ------------------------------------------------------------------------------------

void ModelBasedDepthOptions::validate() const {
  require_positive("loss_scale_px", loss_scale_px);
  require_positive("inlier_threshold_px", inlier_threshold_px);
  if (!(max_outlier_fraction >= 0.0) || !(max_outlier_fraction < 1.0))
    throw InvalidInput("max_outlier_fraction", "a number in [0, 1)", text(max_outlier_fraction));
  require_positive("max_rms_px", max_rms_px);
  require_positive("min_depth", min_depth);
  require_at_least("max_iterations", max_iterations, 1);
  require_positive("function_tolerance", function_tolerance);
  require_positive("parameter_tolerance", parameter_tolerance);
  require_positive("gradient_tolerance", gradient_tolerance);
  require_positive("warm_start_max_rms_px", warm_start_max_rms_px);
  require_positive("planarity_tolerance", planarity_tolerance);
  if (!(planarity_tolerance < 1.0)) throw InvalidInput("planarity_tolerance", "a number < 1", text(planarity_tolerance));
}

void ModelFreeDepthOptions::validate() const {
  require_at_least("window", window, 2);
  if (!std::isfinite(keyframe_spacing) || keyframe_spacing < 0.0)
    throw InvalidInput("keyframe_spacing", "a finite number >= 0", text(keyframe_spacing));
  require_positive("loss_scale_px", loss_scale_px);
  require_positive("inlier_threshold_px", inlier_threshold_px);
  require_positive("max_rms_px", max_rms_px);
  require_positive("min_baseline", min_baseline);
  require_positive("min_parallax_px", min_parallax_px);
  require_at_least("min_points", min_points, 1);
  require_positive("pixel_noise_px", pixel_noise_px);
  require_positive("max_relative_uncertainty", max_relative_uncertainty);
  require_positive("min_depth", min_depth);
  require_positive("max_depth", max_depth);
  if (!(max_depth > min_depth))
    throw InvalidInput("max_depth", "greater than min_depth = " + text(min_depth), text(max_depth));
  require_at_least("max_iterations", max_iterations, 1);
  require_positive("function_tolerance", function_tolerance);
  require_positive("parameter_tolerance", parameter_tolerance);
  require_positive("gradient_tolerance", gradient_tolerance);
}

void DepthFallbackOptions::validate() const { require_at_least("max_age", max_age, 0); }

// ---- Linear pose --------------------------------------------------------------------------------

LinearPose linear_pose(const Eigen::Ref<const Eigen::Matrix2Xd>& m, const Eigen::Ref<const Eigen::Matrix3Xd>& o_P,
                       double planarity_tolerance) {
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
    // with the lower truncated reprojection cost, sum min(|m_i - x_i / z_i|^2, (10 px / 500 px)^2)
    // in normalized coordinates, cheirality ignored so that data that only fit behind the camera
    // choose the DLT and are reported as such below.
    out = dlt_pose(m, o_P);
    const LinearPose posit = posit_pose(m, o_P);
    auto cost = [&](const LinearPose& candidate) {
      if (!candidate.cMo) return std::numeric_limits<double>::infinity();
      double c = 0.0;
      for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector3d c_P = *candidate.cMo * o_P.col(i);
        if (c_P.z() == 0.0 || !c_P.allFinite()) return std::numeric_limits<double>::infinity();
        c += std::min((c_P.head<2>() / c_P.z() - m.col(i)).squaredNorm(), 4e-4);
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

// ---- Model-based --------------------------------------------------------------------------------

ModelBasedDepthEstimator::ModelBasedDepthEstimator(const ModelBasedDepthOptions& options, Eigen::Matrix3Xd o_P)
    : options_(options), o_P_(std::move(o_P)) {
  options_.validate();
  if (o_P_.cols() < 4) throw InsufficientFeatures("model", 4, static_cast<int>(o_P_.cols()));
  for (int i = 0; i < o_P_.cols(); ++i)
    if (!o_P_.col(i).allFinite())
      throw InvalidInput("model[" + std::to_string(i) + "]", "finite coordinates", "a NaN or infinite one");
}

ModelBasedDepthResult ModelBasedDepthEstimator::estimate(const Camera& camera, const FeatureMeasurement& measurement,
                                                         const Pose* cprevMc) {
  if (options_.warm_start && last_cMo_) {
    // The camera moved by cprevMc since the last estimate: c_P = cprevMc^-1 * cprev_P.
    Pose cMo_predicted = *last_cMo_;
    if (cprevMc != nullptr && is_finite(*cprevMc)) cMo_predicted = cprevMc->inverse() * *last_cMo_;
    ModelBasedDepthResult warm = run(camera, measurement, &cMo_predicted, PoseInitialisation::kWarmStart);
    // A warm start that fails for a reason other than the measurement itself gets a cold retry.
    const bool measurement_problem = warm.status == DepthStatus::kSizeMismatch ||
                                     warm.status == DepthStatus::kNonFiniteMeasurement ||
                                     warm.status == DepthStatus::kTooFewPoints;
    if (warm.usable() || measurement_problem) return warm;
    const double warm_time = warm.solve_time_s;
    ModelBasedDepthResult cold = run(camera, measurement, nullptr, PoseInitialisation::kNone);
    cold.solve_time_s += warm_time;
    if (!cold.usable()) cold.reason += " (after a failed warm start: " + warm.reason + ")";
    return cold;
  }
  return run(camera, measurement, nullptr, PoseInitialisation::kNone);
}

ModelBasedDepthResult ModelBasedDepthEstimator::estimate_from(const Camera& camera,
                                                              const FeatureMeasurement& measurement,
                                                              const Pose& cMo_initial) {
  return run(camera, measurement, &cMo_initial, PoseInitialisation::kWarmStart);
}

ModelBasedDepthResult ModelBasedDepthEstimator::run(const Camera& camera, const FeatureMeasurement& measurement,
                                                    const Pose* cMo_initial, PoseInitialisation init) {
  const auto start = Clock::now();
  const int n = size();
  auto result = sized_result<ModelBasedDepthResult>(n);
  auto finish = [&](ModelBasedDepthResult& r) -> ModelBasedDepthResult& {
    r.solve_time_s = seconds_since(start);
    return r;
  };
  camera.validate();
  if (!check_measurement(measurement, n, result)) return finish(result);

  // Only the measured points enter the cost; the others' pixels are never read.
  std::vector<int> used;
  for (int i = 0; i < n; ++i)
    if (measurement.measured(i)) used.push_back(i);
  const int m = static_cast<int>(used.size());
  result.points_used = m;
  if (m < 4) {
    fail(result, DepthStatus::kTooFewPoints, "a pose needs at least 4 measured points, got " + std::to_string(m));
    return finish(result);
  }
  Eigen::Matrix2Xd pixels(2, m);
  Eigen::Matrix2Xd normalized(2, m);
  Eigen::Matrix3Xd model(3, m);
  for (int k = 0; k < m; ++k) {
    pixels.col(k) = measurement.pixels.col(used[k]);
    normalized.col(k) = camera.intrinsics.normalized(pixels.col(k));
    model.col(k) = o_P_.col(used[k]);
  }
  auto reprojection = [&](const Pose& cMo) {
    Eigen::Matrix2Xd r(2, m);
    for (int k = 0; k < m; ++k) r.col(k) = pixel_of(camera.intrinsics, cMo * model.col(k)) - pixels.col(k);
    return r;
  };
  auto all_in_front = [&](const Pose& cMo, int& first_behind) {
    for (int k = 0; k < m; ++k) {
      if (!((cMo * model.col(k)).z() > options_.min_depth)) {
        first_behind = used[k];
        return false;
      }
    }
    return true;
  };

  // Initial pose: the warm start if it is in front and close, else the linear method.
  std::optional<Pose> cMo0;
  int behind = -1;
  if (cMo_initial != nullptr && is_finite(*cMo_initial) && all_in_front(*cMo_initial, behind)) {
    const double rms0 = residual_stats(reprojection(*cMo_initial), options_.inlier_threshold_px).rms;
    if (rms0 <= options_.warm_start_max_rms_px || init != PoseInitialisation::kWarmStart) {
      cMo0 = *cMo_initial;
      result.initialisation = PoseInitialisation::kWarmStart;
      result.warm_started = true;
    }
  }
  if (!cMo0) {
    const LinearPose linear = linear_pose(normalized, model, options_.planarity_tolerance);
    result.initialisation = linear.method;
    if (!linear.cMo) {
      fail(result, linear.status, linear.reason);
      return finish(result);
    }
    cMo0 = linear.cMo;
  }
  result.initial_rms_px = residual_stats(reprojection(*cMo0), options_.inlier_threshold_px).rms;

  // Ceres: q = (w, x, y, z) on the unit sphere (QuaternionManifold), t free; Eq. "min sum rho(|r_i|^2)".
  const Eigen::Quaterniond q0(cMo0->R);
  double q[4] = {q0.w(), q0.x(), q0.y(), q0.z()};
  double t[3] = {cMo0->t.x(), cMo0->t.y(), cMo0->t.z()};
  ceres::Problem problem;
  ceres::LossFunction* loss = make_loss(options_.loss, options_.loss_scale_px);
  for (int k = 0; k < m; ++k) {
    auto* cost = new ceres::AutoDiffCostFunction<PoseReprojection, 2, 4, 3>(
        new PoseReprojection(model.col(k), pixels.col(k), camera.intrinsics));
    problem.AddResidualBlock(cost, loss, q, t);
  }
  problem.SetManifold(q, new ceres::QuaternionManifold);
  ceres::Solver::Options solver;
  set_solver_options(solver, options_.max_iterations, options_.function_tolerance, options_.parameter_tolerance,
                     options_.gradient_tolerance);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;

  Pose cMo;
  cMo.R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  cMo.t = Eigen::Vector3d(t[0], t[1], t[2]);
  result.cMo = cMo;
  if (summary.termination_type != ceres::CONVERGENCE || !is_finite(cMo)) {
    fail(result, DepthStatus::kNoConvergence, "Ceres: " + summary.message);
    return finish(result);
  }
  if (!all_in_front(cMo, behind)) {
    fail(result, DepthStatus::kPointBehindCamera,
         "the fitted pose puts measured point " + std::to_string(behind) + " behind the camera");
    return finish(result);
  }
  const ResidualStats stats = residual_stats(reprojection(cMo), options_.inlier_threshold_px);
  result.rms_px = stats.rms;
  result.inlier_rms_px = stats.inlier_rms;
  result.outliers = stats.outliers;
  if (stats.inliers < 4 || stats.outliers > options_.max_outlier_fraction * m) {
    fail(result, DepthStatus::kTooFewPoints,
         "only " + std::to_string(stats.inliers) + " of " + std::to_string(m) + " points fit within " +
             text(options_.inlier_threshold_px) + " px");
    return finish(result);
  }
  if (stats.inlier_rms > options_.max_rms_px) {
    fail(result, DepthStatus::kResidualTooLarge,
         "inlier rms " + text(stats.inlier_rms) + " px > max_rms_px = " + text(options_.max_rms_px));
    return finish(result);
  }
  // Every point's depth, visible or not, follows from the pose: Z_i = (cMo o_P_i).z. A point that
  // is not measured and lies behind the camera gets no depth (0), never a negative one.
  for (int i = 0; i < n; ++i) {
    const double Z = (cMo * o_P_.col(i)).z();
    result.has_depth(i) = Z > options_.min_depth;
    result.depths(i) = result.has_depth(i) ? Z : 0.0;
  }
  result.status = DepthStatus::kConverged;
  last_cMo_ = cMo;
  return finish(result);
}

// ---- Model-free ---------------------------------------------------------------------------------

ModelFreeDepthEstimator::ModelFreeDepthEstimator(const ModelFreeDepthOptions& options, int n)
    : options_(options), n_(n) {
  options_.validate();
  if (n < 1) throw InvalidInput("n", "at least 1 point", std::to_string(n));
  reset();
}

void ModelFreeDepthEstimator::reset() {
  window_.clear();
  wMc_ = Pose::identity();
  last_w_P_ = Eigen::Matrix3Xd::Zero(3, n_);
  last_valid_ = MeasuredMask::Constant(n_, false);
}

ModelFreeDepthResult ModelFreeDepthEstimator::estimate(const Camera& camera, const FeatureMeasurement& measurement,
                                                       const Pose& cprevMc) {
  const auto start = Clock::now();
  auto result = sized_result<ModelFreeDepthResult>(n_);
  result.parallax_px = Eigen::VectorXd::Zero(n_);
  result.relative_uncertainty = Eigen::VectorXd::Zero(n_);
  auto finish = [&](ModelFreeDepthResult& r) -> ModelFreeDepthResult& {
    r.frames = frames();
    r.solve_time_s = seconds_since(start);
    return r;
  };
  camera.validate();

  // Odometry: the current camera frame in w, from the commanded motion.
  if (!window_.empty()) {
    if (!is_finite(cprevMc)) {
      reset();
      fail(result, DepthStatus::kNonFiniteMeasurement, "the camera motion is not finite: window cleared");
      return finish(result);
    }
    wMc_ = wMc_ * cprevMc;
  }
  if (!check_measurement(measurement, n_, result)) return finish(result);  // the frame is not kept

  Frame frame{camera.intrinsics, measurement.pixels, measurement.measured, wMc_};
  for (int i = 0; i < n_; ++i)
    if (!frame.measured(i)) frame.pixels.col(i).setZero();  // never read; no NaN kept around
  // The newest frame so far was the current one; it stays as a keyframe only if it is far enough
  // from the keyframe before it.
  if (window_.size() >= 2 && options_.keyframe_spacing > 0.0 &&
      (window_[window_.size() - 2].wMc.inverse() * window_.back().wMc).t.norm() < options_.keyframe_spacing)
    window_.pop_back();
  window_.push_back(std::move(frame));
  while (static_cast<int>(window_.size()) > options_.window) window_.pop_front();
  const Frame& current = window_.back();
  const Pose cMw = current.wMc.inverse();

  // The previous estimate, moved into the current frame: c_P = cMw w_P.
  Eigen::VectorXd previous_Z = Eigen::VectorXd::Zero(n_);
  MeasuredMask has_previous = MeasuredMask::Constant(n_, false);
  for (int i = 0; i < n_; ++i) {
    if (!last_valid_(i)) continue;
    const double Z = (cMw * last_w_P_.col(i)).z();
    if (Z > options_.min_depth && Z < options_.max_depth) {
      previous_Z(i) = Z;
      has_previous(i) = true;
    }
  }
  auto keep_previous = [&](ModelFreeDepthResult& r, int i) {
    if (!has_previous(i)) return false;
    r.depths(i) = previous_Z(i);
    r.has_depth(i) = true;
    r.kept_previous = true;
    return true;
  };

  // jMc for every other frame of the window; the baseline is the largest |jt_c|.
  const int k = static_cast<int>(window_.size());
  std::vector<Pose> jMc(static_cast<std::size_t>(k - 1));
  for (int j = 0; j + 1 < k; ++j) {
    jMc[static_cast<std::size_t>(j)] = window_[static_cast<std::size_t>(j)].wMc.inverse() * current.wMc;
    result.baseline = std::max(result.baseline, jMc[static_cast<std::size_t>(j)].t.norm());
  }
  int measured_now = 0;
  for (int i = 0; i < n_; ++i) measured_now += current.measured(i) ? 1 : 0;

  if (k < 2 || result.baseline < options_.min_baseline) {
    int kept = 0;
    for (int i = 0; i < n_; ++i)
      if (current.measured(i) && keep_previous(result, i)) ++kept;
    const std::string why = k < 2 ? std::string("the window has one frame")
                                  : "the window has no translation (baseline " + text(result.baseline) +
                                        " m < min_baseline = " + text(options_.min_baseline) +
                                        " m: standing still or pure rotation)";
    result.reason = why + (kept > 0 ? "; kept the previous depths of " + std::to_string(kept) + " points" : "");
    // Usable when the kept depths cover as many measured points as an estimate would need.
    const int needed = std::min(options_.min_points, measured_now);
    if (kept > 0 && kept >= needed)
      result.status = DepthStatus::kKeptPrevious;
    else
      fail(result, DepthStatus::kNoParallax, result.reason);
    return finish(result);
  }

  // Per point: observations in the other frames, the rotation-compensated parallax (pixels of the
  // displacement between the observation and the point at infinity, a = jR_c m_c), and a linear
  // inverse depth from (m_j x a) + rho (m_j x b) = 0.
  struct Observation {
    Eigen::Vector3d a;
    Eigen::Vector3d b;
    Eigen::Vector2d p;
    const Intrinsics* K;
  };
  std::vector<std::vector<Observation>> observations(static_cast<std::size_t>(n_));
  std::vector<double> rho(static_cast<std::size_t>(n_), 0.0);
  Eigen::VectorXd point_rms = Eigen::VectorXd::Zero(n_);
  Eigen::VectorXd uncertainty = Eigen::VectorXd::Constant(n_, std::numeric_limits<double>::infinity());
  std::vector<int> estimable;
  int behind = 0;
  for (int i = 0; i < n_; ++i) {
    if (!current.measured(i)) continue;
    const Eigen::Vector3d m_c = current.intrinsics.normalized(current.pixels.col(i)).homogeneous();
    double numerator = 0.0;
    double denominator = 0.0;
    auto& obs = observations[static_cast<std::size_t>(i)];
    for (int j = 0; j + 1 < k; ++j) {
      const Frame& f = window_[static_cast<std::size_t>(j)];
      if (!f.measured(i)) continue;
      const Pose& jMc_j = jMc[static_cast<std::size_t>(j)];
      const Eigen::Vector3d a = jMc_j.R * m_c;
      const Eigen::Vector3d b = jMc_j.t;
      if (a.z() > 0.0)
        result.parallax_px(i) = std::max(result.parallax_px(i), (pixel_of(f.intrinsics, a) - f.pixels.col(i)).norm());
      const Eigen::Vector3d m_j = f.intrinsics.normalized(f.pixels.col(i)).homogeneous();
      const Eigen::Vector3d ma = m_j.cross(a);
      const Eigen::Vector3d mb = m_j.cross(b);
      numerator -= ma.dot(mb);
      denominator += mb.squaredNorm();
      obs.push_back({a, b, f.pixels.col(i), &f.intrinsics});
    }
    if (obs.empty() || result.parallax_px(i) < options_.min_parallax_px || !(denominator > 0.0)) continue;
    double rho_i = numerator / denominator;
    if (options_.warm_start && has_previous(i)) rho_i = 1.0 / previous_Z(i);
    if (!(rho_i > 1.0 / options_.max_depth) || !(rho_i < 1.0 / options_.min_depth)) {
      ++behind;  // the rays meet behind the camera (or not at all): no depth for this point
      continue;
    }
    rho[static_cast<std::size_t>(i)] = rho_i;
    estimable.push_back(i);
  }
  result.warm_started = options_.warm_start && has_previous.any();

  // Ceres: one inverse depth per point, the reprojection in the other frames of the window.
  int kept = 0;
  if (!estimable.empty()) {
    ceres::Problem problem;
    ceres::LossFunction* loss = make_loss(options_.loss, options_.loss_scale_px);
    double initial = 0.0;
    int residuals = 0;
    for (int i : estimable) {
      double* rho_i = &rho[static_cast<std::size_t>(i)];
      for (const Observation& o : observations[static_cast<std::size_t>(i)]) {
        const Eigen::Vector3d P = o.a + *rho_i * o.b;
        initial += (o.K->pixel(Eigen::Vector2d(P.x() / P.z(), P.y() / P.z())) - o.p).squaredNorm();
        ++residuals;
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<InverseDepthReprojection, 2, 1>(
                                     new InverseDepthReprojection(o.a, o.b, o.p, *o.K)),
                                 loss, rho_i);
      }
    }
    result.initial_rms_px = std::sqrt(initial / (2.0 * residuals));
    ceres::Solver::Options solver;
    set_solver_options(solver, options_.max_iterations, options_.function_tolerance, options_.parameter_tolerance,
                       options_.gradient_tolerance);
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
    if (summary.termination_type != ceres::CONVERGENCE) {
      fail(result, DepthStatus::kNoConvergence, "Ceres: " + summary.message);
      return finish(result);
    }
    Eigen::Matrix2Xd r(2, residuals);
    int c = 0;
    for (int i : estimable) {
      // Per point: its own residual RMS (an outlier in the current frame, the anchor, spoils all
      // of them) and the Gauss-Newton standard deviation of rho, sigma / sqrt(sum |dr/drho|^2),
      // with d(X/Z)/drho = (b_x Z - X b_z) / Z^2.
      double point_sum = 0.0;
      double information = 0.0;
      double best_information = 0.0;
      const double rho_i = rho[static_cast<std::size_t>(i)];
      const auto& obs = observations[static_cast<std::size_t>(i)];
      for (const Observation& o : obs) {
        const Eigen::Vector3d P = o.a + rho_i * o.b;
        if (!(P.z() > 0.0)) {
          r.col(c++).setConstant(std::numeric_limits<double>::infinity());
          point_sum = std::numeric_limits<double>::infinity();
          continue;
        }
        const Eigen::Vector2d e = o.K->pixel(Eigen::Vector2d(P.x() / P.z(), P.y() / P.z())) - o.p;
        r.col(c++) = e;
        point_sum += e.squaredNorm();
        if (e.norm() > options_.inlier_threshold_px) continue;
        const double dx = (o.b.x() * P.z() - P.x() * o.b.z()) / (P.z() * P.z());
        const double dy = (o.b.y() * P.z() - P.y() * o.b.z()) / (P.z() * P.z());
        const double info_j = std::pow(o.K->fx * dx + o.K->skew * dy, 2) + std::pow(o.K->fy * dy, 2);
        information += info_j;
        best_information = std::max(best_information, info_j);
      }
      point_rms(i) = std::sqrt(point_sum / (2.0 * static_cast<double>(obs.size())));
      // The anchor pixel m_c is noisy too and shifts every residual of the point alike: it adds
      // about the variance of the single most informative observation.
      uncertainty(i) = best_information > 0.0 && rho_i > 0.0
                           ? options_.pixel_noise_px * std::sqrt(1.0 / information + 1.0 / best_information) / rho_i
                           : std::numeric_limits<double>::infinity();
    }
    const ResidualStats stats = residual_stats(r, options_.inlier_threshold_px);
    result.rms_px = stats.rms;
    result.inlier_rms_px = stats.inlier_rms;
    result.outliers = stats.outliers;
  }
  int outlier_points = 0;
  int uncertain = 0;
  MeasuredMask estimated = MeasuredMask::Constant(n_, false);
  for (int i = 0; i < n_; ++i) {
    if (!current.measured(i)) continue;
    const double rho_i = rho[static_cast<std::size_t>(i)];
    result.relative_uncertainty(i) = std::isfinite(uncertainty(i)) ? uncertainty(i) : 0.0;
    bool good = false;
    if (rho_i == 0.0) {
      // not estimable: no parallax (or no other observation)
    } else if (!(rho_i > 1.0 / options_.max_depth && rho_i < 1.0 / options_.min_depth)) {
      ++behind;  // Ceres moved it out of [min_depth, max_depth]
    } else if (!(point_rms(i) <= options_.inlier_threshold_px)) {
      ++outlier_points;
    } else if (!(uncertainty(i) <= options_.max_relative_uncertainty)) {
      ++uncertain;
    } else {
      good = true;
    }
    if (good) {
      result.depths(i) = 1.0 / rho_i;
      result.has_depth(i) = true;
      estimated(i) = true;
      ++result.points_used;
    } else if (keep_previous(result, i)) {
      ++kept;
    }
  }
  const int with_depth = result.points_used + kept;
  const int needed = std::min(options_.min_points, std::max(measured_now, 1));
  if (with_depth < needed) {
    if (behind > 0)
      fail(result, DepthStatus::kPointBehindCamera,
           std::to_string(behind) + " points triangulate behind the camera (or beyond max_depth); " +
               std::to_string(with_depth) + " have a depth, " + std::to_string(needed) + " needed");
    else if (measured_now > 0 && result.points_used == 0)
      fail(result, DepthStatus::kNoParallax,
           "no measured point has " + text(options_.min_parallax_px) + " px of parallax in the window");
    else
      fail(result, DepthStatus::kTooFewPoints,
           std::to_string(with_depth) + " points have a depth, min_points = " + std::to_string(needed));
    return finish(result);
  }
  if (result.inlier_rms_px > options_.max_rms_px) {
    fail(result, DepthStatus::kResidualTooLarge,
         "inlier rms " + text(result.inlier_rms_px) + " px > max_rms_px = " + text(options_.max_rms_px));
    return finish(result);
  }
  result.status = result.points_used > 0 ? DepthStatus::kConverged : DepthStatus::kKeptPrevious;
  auto note = [&](int count, const std::string& what) {
    if (count == 0) return;
    result.reason += (result.reason.empty() ? "" : "; ") + std::to_string(count) + " " + what;
  };
  note(behind, "points behind the camera dropped");
  note(outlier_points, "points whose current pixel is an outlier dropped");
  note(uncertain, "points with too little parallax for max_relative_uncertainty not estimated");
  note(kept, "points kept their previous depth");
  // Remember the estimated points in w for the warm start and for keeping.
  for (int i = 0; i < n_; ++i) {
    if (!estimated(i)) continue;
    const Eigen::Vector3d c_P = result.depths(i) * current.intrinsics.normalized(current.pixels.col(i)).homogeneous();
    last_w_P_.col(i) = current.wMc * c_P;
    last_valid_(i) = true;
  }
  return finish(result);
}

// ---- Fallback -----------------------------------------------------------------------------------

DepthFallback::DepthFallback(Eigen::VectorXd reference_depths, const DepthFallbackOptions& options)
    : options_(options), reference_(std::move(reference_depths)) {
  options_.validate();
  for (int i = 0; i < reference_.size(); ++i)
    if (!std::isfinite(reference_(i)) || !(reference_(i) > 0.0))
      throw InvalidInput("reference_depths[" + std::to_string(i) + "]", "a finite depth > 0", text(reference_(i)));
  reset();
}

void DepthFallback::reset() {
  last_good_ = reference_;
  age_ = Eigen::VectorXi::Constant(reference_.size(), -1);
  report_ = DepthFallbackReport{};
  report_.sources.assign(static_cast<std::size_t>(reference_.size()), DepthOrigin::kReference);
}

const DepthFallbackReport& DepthFallback::apply(const DepthEstimate& estimate, FeatureMeasurement& measurement) {
  const int n = size();
  if (estimate.depths.size() != n || estimate.has_depth.size() != n)
    throw InvalidInput("estimate.depths", std::to_string(n) + " depths", std::to_string(estimate.depths.size()));
  if (measurement.measured.size() != n)
    throw InvalidInput("measurement.measured", std::to_string(n) + " flags", std::to_string(measurement.measured.size()));
  measurement.depths.resize(n);
  DepthFallbackReport& r = report_;
  r.estimated = r.last_good = r.reference = 0;
  r.estimate_status = estimate.status;
  r.estimate_usable = estimate.usable();
  r.worst = DepthOrigin::kEstimated;
  for (int i = 0; i < n; ++i) {
    const double Z = estimate.depths(i);
    DepthOrigin source;
    if (estimate.usable() && estimate.has_depth(i) && std::isfinite(Z) && Z > 0.0) {
      source = DepthOrigin::kEstimated;
      last_good_(i) = Z;
      age_(i) = 0;
    } else {
      if (age_(i) >= 0) ++age_(i);
      source = age_(i) >= 0 && age_(i) <= options_.max_age ? DepthOrigin::kLastGood : DepthOrigin::kReference;
    }
    measurement.depths(i) = source == DepthOrigin::kReference ? reference_(i) : last_good_(i);
    r.sources[static_cast<std::size_t>(i)] = source;
    if (!measurement.measured(i)) continue;
    switch (source) {
      case DepthOrigin::kEstimated: ++r.estimated; break;
      case DepthOrigin::kLastGood: ++r.last_good; break;
      case DepthOrigin::kReference: ++r.reference; break;
    }
    if (static_cast<int>(source) > static_cast<int>(r.worst)) r.worst = source;
  }
  return r;
}

}  // namespace wvs

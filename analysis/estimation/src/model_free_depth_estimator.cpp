#include "wvs/estimation/model_free_depth_estimator.hpp"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "estimation_support.hpp"
#include "pinhole_projection.hpp"
#include "wvs/errors.hpp"

namespace wvs {
namespace {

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
    return pinhole_residual(K_, X, Y, Z, p_.data(), r);
  }

  Eigen::Vector3d a_;
  Eigen::Vector3d b_;
  Eigen::Vector2d p_;
  Intrinsics K_;
};

}  // namespace

void ModelFreeDepthOptions::validate() const {
  require_at_least("window", window, 2);
  if (!std::isfinite(keyframe_spacing) || keyframe_spacing < 0.0)
    throw InvalidInput("keyframe_spacing", "a finite number >= 0", estimation_text(keyframe_spacing));
  require_positive("loss_scale_px", loss_scale_px);
  require_positive("inlier_threshold_px", inlier_threshold_px);
  require_positive("max_rms_px", max_rms_px);
  require_positive("min_baseline", min_baseline);
  require_positive("min_parallax_px", min_parallax_px);
  require_at_least("min_points", min_points, 1);
  require_positive("pixel_noise_px", pixel_noise_px);
  if (!std::isfinite(process_noise) || process_noise < 0.0)
    throw InvalidInput("process_noise", "a finite number >= 0", estimation_text(process_noise));
  require_positive("max_relative_uncertainty", max_relative_uncertainty);
  require_positive("min_depth", min_depth);
  require_positive("max_depth", max_depth);
  if (!(max_depth > min_depth))
    throw InvalidInput("max_depth", "greater than min_depth = " + estimation_text(min_depth),
                       estimation_text(max_depth));
  require_at_least("max_iterations", max_iterations, 1);
  require_positive("function_tolerance", function_tolerance);
  require_positive("parameter_tolerance", parameter_tolerance);
  require_positive("gradient_tolerance", gradient_tolerance);
}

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
  last_uncertainty_ = Eigen::VectorXd::Zero(n_);
}

ModelFreeDepthResult ModelFreeDepthEstimator::estimate(const Camera& camera, const FeatureMeasurement& measurement,
                                                       const Pose& cprevMc) {
  const auto start = EstimationClock::now();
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
    // The filter's prediction: the point does not move in w, its relative uncertainty grows by
    // process_noise per step (odometry drift): u^2 <- u^2 + q^2.
    last_uncertainty_(i) = std::hypot(last_uncertainty_(i), options_.process_noise);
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
                                  : "the window has no translation (baseline " + estimation_text(result.baseline) +
                                        " m < min_baseline = " + estimation_text(options_.min_baseline) +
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
      double rho_f = rho_i;
      double u_f = uncertainty(i);
      if (options_.filter && has_previous(i)) {
        // Kalman update of the inverse depth (scalar, measurement = this window's rho_i with
        // variance (u rho_i)^2): rho <- rho_p + K (rho_i - rho_p), K = P_p / (P_p + P_i),
        // P <- P_p P_i / (P_p + P_i). Near the goal the window's estimates carry little
        // information (small parallax, driven by the noise itself) and barely move the filter.
        const double rho_p = 1.0 / previous_Z(i);
        const double P_p = std::pow(last_uncertainty_(i) * rho_p, 2);
        const double P_i = std::pow(uncertainty(i) * rho_i, 2);
        const double gain = P_p / (P_p + P_i);
        rho_f = rho_p + gain * (rho_i - rho_p);
        u_f = std::sqrt(P_p * P_i / (P_p + P_i)) / rho_f;
      }
      result.relative_uncertainty(i) = u_f;
      last_uncertainty_(i) = u_f;
      result.depths(i) = 1.0 / rho_f;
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
           "no measured point has " + estimation_text(options_.min_parallax_px) + " px of parallax in the window");
    else
      fail(result, DepthStatus::kTooFewPoints,
           std::to_string(with_depth) + " points have a depth, min_points = " + std::to_string(needed));
    return finish(result);
  }
  if (result.inlier_rms_px > options_.max_rms_px) {
    fail(result, DepthStatus::kResidualTooLarge,
         "inlier rms " + estimation_text(result.inlier_rms_px) +
             " px > max_rms_px = " + estimation_text(options_.max_rms_px));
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

}  // namespace wvs

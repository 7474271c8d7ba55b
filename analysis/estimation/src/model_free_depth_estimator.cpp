#include "wvs/estimation/model_free_depth_estimator.hpp"

#include <ceres/ceres.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "estimation_support.hpp"
#include "model_free_depth_stages.hpp"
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

/// Point i keeps its previous depth, moved into the current frame, if it has one.
bool keep_previous(const detail::PreviousDepths& previous, int i, ModelFreeDepthResult& result) {
  if (!previous.has(i)) return false;
  result.depths(i) = previous.Z(i);
  result.has_depth(i) = true;
  result.kept_previous = true;
  return true;
}

// The stages below that read the window are templates on it only because its frame type is the
// estimator's private ModelFreeDepthEstimator::Frame (intrinsics, pixels, measured, wMc).

/// jMc for every other frame j of the window (oldest first): the current frame, the newest, in frame j.
template <typename Window>
std::vector<Pose> poses_in_window_frames(const Window& window) {
  const auto& current = window.back();
  std::vector<Pose> jMc(window.size() - 1);
  for (std::size_t j = 0; j + 1 < window.size(); ++j) jMc[j] = window[j].wMc.inverse() * current.wMc;
  return jMc;
}

/// The window's baseline (metres): the largest |jt_c|.
double largest_translation(const std::vector<Pose>& jMc) {
  double baseline = 0.0;
  for (const Pose& pose : jMc) baseline = std::max(baseline, pose.t.norm());
  return baseline;
}

/// Point i's observations in the window's other frames where it is measured, and its
/// rotation-compensated parallax: the largest displacement (pixels) between its pixel there and the
/// point at infinity of its current ray, a = jR_c m_c (0 without an observation).
template <typename Window>
double observe_point(const Window& window, const std::vector<Pose>& jMc, const Eigen::Vector3d& m_c, int i,
                     std::vector<detail::RayObservation>& observations) {
  double parallax_px = 0.0;
  for (std::size_t j = 0; j + 1 < window.size(); ++j) {
    const auto& f = window[j];
    if (!f.measured(i)) continue;
    const Eigen::Vector3d a = jMc[j].R * m_c;
    const Eigen::Vector3d b = jMc[j].t;
    if (a.z() > 0.0) parallax_px = std::max(parallax_px, (pixel_of(f.intrinsics, a) - f.pixels.col(i)).norm());
    observations.push_back({a, b, f.pixels.col(i), &f.intrinsics});
  }
  return parallax_px;
}

/// Per point of the current frame, what the window says of it.
struct PointEstimates {
  std::vector<std::vector<detail::RayObservation>> observations;  ///< in the window's other frames
  std::vector<double> rho;                                        ///< inverse depth; 0 where not estimable
  std::vector<detail::PointFit> fit;  ///< at the refined rho; {0, infinity} where not refined
  std::vector<int> estimable;         ///< the points with a rho, in increasing order
  int behind = 0;                     ///< measured points whose rays meet behind the camera (or not at all)
};

/// The triangulation of every measured point of the current frame: its observations, its parallax
/// (into parallax_px) and, if that is at least min_parallax_px, its linear inverse depth (the previous
/// one instead with warm_start), kept only inside (1 / max_depth, 1 / min_depth).
template <typename Window>
PointEstimates triangulate(const Window& window, const std::vector<Pose>& jMc, const detail::PreviousDepths& previous,
                           const ModelFreeDepthOptions& options, Eigen::Ref<Eigen::VectorXd> parallax_px) {
  const auto& current = window.back();
  const auto n = static_cast<std::size_t>(current.measured.size());
  PointEstimates points{std::vector<std::vector<detail::RayObservation>>(n),
                        std::vector<double>(n, 0.0),
                        std::vector<detail::PointFit>(n, {0.0, std::numeric_limits<double>::infinity()}),
                        {},
                        0};
  for (int i = 0; i < static_cast<int>(n); ++i) {
    if (!current.measured(i)) continue;
    const Eigen::Vector3d m_c = current.intrinsics.normalized(current.pixels.col(i)).homogeneous();
    auto& observations = points.observations[static_cast<std::size_t>(i)];
    parallax_px(i) = observe_point(window, jMc, m_c, i, observations);
    const std::optional<double> linear = detail::linear_inverse_depth(observations);
    if (parallax_px(i) < options.min_parallax_px || !linear) continue;
    double rho_i = *linear;
    if (options.warm_start && previous.has(i)) rho_i = 1.0 / previous.Z(i);
    if (!(rho_i > 1.0 / options.max_depth) || !(rho_i < 1.0 / options.min_depth)) {
      ++points.behind;  // the rays meet behind the camera (or not at all): no depth for this point
      continue;
    }
    points.rho[static_cast<std::size_t>(i)] = rho_i;
    points.estimable.push_back(i);
  }
  return points;
}

/// The refinement: Ceres moves the estimable points' inverse depths (in place) to the minimum of their
/// robust reprojection errors in the window's other frames; sets initial_rms_px and iterations. False,
/// the result failed (kNoConvergence), if Ceres did not converge.
bool refine_inverse_depths(PointEstimates& points, const ModelFreeDepthOptions& options, ModelFreeDepthResult& result) {
  ceres::Problem problem;
  ceres::LossFunction* loss = make_loss(options.loss, options.loss_scale_px);
  double initial = 0.0;
  int residuals = 0;
  for (int i : points.estimable) {
    double* rho_i = &points.rho[static_cast<std::size_t>(i)];
    for (const detail::RayObservation& o : points.observations[static_cast<std::size_t>(i)]) {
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
  set_solver_options(solver, options.max_iterations, options.function_tolerance, options.parameter_tolerance,
                     options.gradient_tolerance);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  if (summary.termination_type != ceres::CONVERGENCE) {
    fail(result, DepthStatus::kNoConvergence, "Ceres: " + summary.message);
    return false;
  }
  return true;
}

/// Each estimable point's fit at its refined inverse depth (fit_point), and the residual statistics
/// of all their observations into the result.
void fit_points(PointEstimates& points, const ModelFreeDepthOptions& options, ModelFreeDepthResult& result) {
  Eigen::Index residuals = 0;
  for (int i : points.estimable)
    residuals += static_cast<Eigen::Index>(points.observations[static_cast<std::size_t>(i)].size());
  Eigen::Matrix2Xd r(2, residuals);
  Eigen::Index c = 0;
  for (int i : points.estimable) {
    const auto& observations = points.observations[static_cast<std::size_t>(i)];
    const auto size = static_cast<Eigen::Index>(observations.size());
    points.fit[static_cast<std::size_t>(i)] =
        detail::fit_point(observations, points.rho[static_cast<std::size_t>(i)], options, r.middleCols(c, size));
    c += size;
  }
  const ResidualStats stats = residual_stats(r, options.inlier_threshold_px);
  result.rms_px = stats.rms;
  result.inlier_rms_px = stats.inlier_rms;
  result.outliers = stats.outliers;
}

/// The per-point verdict and the filter's update: each measured point gets its estimated depth
/// (filtered with its prediction when it has one and options.filter; its uncertainty into
/// `uncertainty` and `estimated` set), else its previous depth if it has one, else none; counted.
detail::PointCounts judge_and_filter(const Eigen::Ref<const MeasuredMask>& measured, const PointEstimates& points,
                                     const detail::PreviousDepths& previous, const ModelFreeDepthOptions& options,
                                     Eigen::Ref<Eigen::VectorXd> uncertainty, Eigen::Ref<MeasuredMask> estimated,
                                     ModelFreeDepthResult& result) {
  detail::PointCounts counts;
  counts.measured = static_cast<int>(measured.count());
  counts.behind = points.behind;
  for (int i = 0; i < static_cast<int>(measured.size()); ++i) {
    if (!measured(i)) continue;
    const double rho_i = points.rho[static_cast<std::size_t>(i)];
    const detail::PointFit& fit = points.fit[static_cast<std::size_t>(i)];
    result.relative_uncertainty(i) = std::isfinite(fit.relative_uncertainty) ? fit.relative_uncertainty : 0.0;
    switch (detail::judge_point(rho_i, fit, options)) {
      case detail::PointVerdict::kNotEstimable:
        break;
      case detail::PointVerdict::kOutOfRange:
        ++counts.behind;  // Ceres moved it out of [min_depth, max_depth]
        break;
      case detail::PointVerdict::kOutlier:
        ++counts.outliers;
        break;
      case detail::PointVerdict::kUncertain:
        ++counts.uncertain;
        break;
      case detail::PointVerdict::kEstimated: {
        detail::InverseDepth filtered{rho_i, fit.relative_uncertainty};
        if (options.filter && previous.has(i))
          filtered = detail::fuse_inverse_depth(previous.Z(i), uncertainty(i), rho_i, fit.relative_uncertainty);
        result.relative_uncertainty(i) = filtered.relative_uncertainty;
        uncertainty(i) = filtered.relative_uncertainty;
        result.depths(i) = 1.0 / filtered.rho;
        result.has_depth(i) = true;
        estimated(i) = true;
        ++result.points_used;
        continue;
      }
    }
    if (keep_previous(previous, i, result)) ++counts.kept;
  }
  return counts;
}

/// Remember the estimated points in w, for the warm start and for keeping: w_P = wMc Z K^-1 (u, v, 1).
template <typename Frame>
void remember_estimated(const Frame& current, const Eigen::Ref<const MeasuredMask>& estimated,
                        const Eigen::Ref<const Eigen::VectorXd>& depths, Eigen::Ref<Eigen::Matrix3Xd> w_P,
                        Eigen::Ref<MeasuredMask> valid) {
  for (int i = 0; i < static_cast<int>(estimated.size()); ++i) {
    if (!estimated(i)) continue;
    const Eigen::Vector3d c_P = depths(i) * current.intrinsics.normalized(current.pixels.col(i)).homogeneous();
    w_P.col(i) = current.wMc * c_P;
    valid(i) = true;
  }
}

}  // namespace

namespace detail {

PreviousDepths predict_previous_depths(const Pose& cMw, const Eigen::Ref<const Eigen::Matrix3Xd>& w_P,
                                       const Eigen::Ref<const MeasuredMask>& valid,
                                       Eigen::Ref<Eigen::VectorXd> uncertainty, const ModelFreeDepthOptions& options) {
  const Eigen::Index n = w_P.cols();
  assert(valid.size() == n && uncertainty.size() == n);
  PreviousDepths previous{Eigen::VectorXd::Zero(n), MeasuredMask::Constant(n, false)};
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!valid(i)) continue;
    // The point does not move in w; its relative uncertainty grows by process_noise per step
    // (odometry drift): u^2 <- u^2 + q^2.
    uncertainty(i) = std::hypot(uncertainty(i), options.process_noise);
    const double Z = (cMw * w_P.col(i)).z();
    if (Z > options.min_depth && Z < options.max_depth) {
      previous.Z(i) = Z;
      previous.has(i) = true;
    }
  }
  return previous;
}

std::optional<double> linear_inverse_depth(std::span<const RayObservation> observations) {
  double numerator = 0.0;
  double denominator = 0.0;
  for (const RayObservation& o : observations) {
    const Eigen::Vector3d m_j = o.K->normalized(o.p).homogeneous();
    const Eigen::Vector3d ma = m_j.cross(o.a);
    const Eigen::Vector3d mb = m_j.cross(o.b);
    numerator -= ma.dot(mb);
    denominator += mb.squaredNorm();
  }
  if (!(denominator > 0.0)) return std::nullopt;
  return numerator / denominator;
}

PointFit fit_point(std::span<const RayObservation> observations, double rho, const ModelFreeDepthOptions& options,
                   Eigen::Ref<Eigen::Matrix2Xd> r) {
  assert(r.cols() == static_cast<Eigen::Index>(observations.size()));
  // Its own residual RMS (an outlier in the current frame, the anchor, spoils all of them) and the
  // Gauss-Newton standard deviation of rho, sigma / sqrt(sum |dr/drho|^2), with
  // d(X/Z)/drho = (b_x Z - X b_z) / Z^2.
  double point_sum = 0.0;
  double information = 0.0;
  double best_information = 0.0;
  Eigen::Index c = 0;
  for (const RayObservation& o : observations) {
    const Eigen::Vector3d P = o.a + rho * o.b;
    if (!(P.z() > 0.0)) {
      r.col(c++).setConstant(std::numeric_limits<double>::infinity());
      point_sum = std::numeric_limits<double>::infinity();
      continue;
    }
    const Eigen::Vector2d e = o.K->pixel(Eigen::Vector2d(P.x() / P.z(), P.y() / P.z())) - o.p;
    r.col(c++) = e;
    point_sum += e.squaredNorm();
    if (e.norm() > options.inlier_threshold_px) continue;
    const double dx = (o.b.x() * P.z() - P.x() * o.b.z()) / (P.z() * P.z());
    const double dy = (o.b.y() * P.z() - P.y() * o.b.z()) / (P.z() * P.z());
    const double info_j = std::pow(o.K->fx * dx + o.K->skew * dy, 2) + std::pow(o.K->fy * dy, 2);
    information += info_j;
    best_information = std::max(best_information, info_j);
  }
  PointFit fit;
  fit.rms_px = std::sqrt(point_sum / (2.0 * static_cast<double>(observations.size())));
  // The anchor pixel m_c is noisy too and shifts every residual of the point alike: it adds about
  // the variance of the single most informative observation.
  fit.relative_uncertainty = best_information > 0.0 && rho > 0.0
                                 ? options.pixel_noise_px * std::sqrt(1.0 / information + 1.0 / best_information) / rho
                                 : std::numeric_limits<double>::infinity();
  return fit;
}

PointVerdict judge_point(double rho, const PointFit& fit, const ModelFreeDepthOptions& options) {
  if (rho == 0.0) return PointVerdict::kNotEstimable;
  if (!(rho > 1.0 / options.max_depth && rho < 1.0 / options.min_depth)) return PointVerdict::kOutOfRange;
  if (!(fit.rms_px <= options.inlier_threshold_px)) return PointVerdict::kOutlier;
  if (!(fit.relative_uncertainty <= options.max_relative_uncertainty)) return PointVerdict::kUncertain;
  return PointVerdict::kEstimated;
}

InverseDepth fuse_inverse_depth(double previous_Z, double previous_u, double rho, double u) {
  // The measurement is this window's rho with variance (u rho)^2. Near the goal the window's
  // estimates carry little information (small parallax, driven by the noise itself) and barely
  // move the filter.
  const double rho_p = 1.0 / previous_Z;
  const double P_p = std::pow(previous_u * rho_p, 2);
  const double P_i = std::pow(u * rho, 2);
  const double gain = P_p / (P_p + P_i);
  const double rho_f = rho_p + gain * (rho - rho_p);
  return {rho_f, std::sqrt(P_p * P_i / (P_p + P_i)) / rho_f};
}

bool window_verdict(const PointCounts& counts, const ModelFreeDepthOptions& options, ModelFreeDepthResult& result) {
  const int with_depth = result.points_used + counts.kept;
  const int needed = std::min(options.min_points, std::max(counts.measured, 1));
  if (with_depth < needed) {
    if (counts.behind > 0)
      fail(result, DepthStatus::kPointBehindCamera,
           std::to_string(counts.behind) + " points triangulate behind the camera (or beyond max_depth); " +
               std::to_string(with_depth) + " have a depth, " + std::to_string(needed) + " needed");
    else if (counts.measured > 0 && result.points_used == 0)
      fail(result, DepthStatus::kNoParallax,
           "no measured point has " + estimation_text(options.min_parallax_px) + " px of parallax in the window");
    else
      fail(result, DepthStatus::kTooFewPoints,
           std::to_string(with_depth) + " points have a depth, min_points = " + std::to_string(needed));
    return false;
  }
  if (result.inlier_rms_px > options.max_rms_px) {
    fail(result, DepthStatus::kResidualTooLarge,
         "inlier rms " + estimation_text(result.inlier_rms_px) +
             " px > max_rms_px = " + estimation_text(options.max_rms_px));
    return false;
  }
  result.status = result.points_used > 0 ? DepthStatus::kConverged : DepthStatus::kKeptPrevious;
  auto note = [&](int count, const std::string& what) {
    if (count == 0) return;
    result.reason += (result.reason.empty() ? "" : "; ") + std::to_string(count) + " " + what;
  };
  note(counts.behind, "points behind the camera dropped");
  note(counts.outliers, "points whose current pixel is an outlier dropped");
  note(counts.uncertain, "points with too little parallax for max_relative_uncertainty not estimated");
  note(counts.kept, "points kept their previous depth");
  return true;
}

void verdict_without_baseline(int frames, const Eigen::Ref<const MeasuredMask>& measured,
                              const PreviousDepths& previous, const ModelFreeDepthOptions& options,
                              ModelFreeDepthResult& result) {
  int kept = 0;
  for (int i = 0; i < static_cast<int>(measured.size()); ++i)
    if (measured(i) && keep_previous(previous, i, result)) ++kept;
  const std::string why = frames < 2 ? std::string("the window has one frame")
                                     : "the window has no translation (baseline " + estimation_text(result.baseline) +
                                           " m < min_baseline = " + estimation_text(options.min_baseline) +
                                           " m: standing still or pure rotation)";
  result.reason = why + (kept > 0 ? "; kept the previous depths of " + std::to_string(kept) + " points" : "");
  // Usable when the kept depths cover as many measured points as an estimate would need.
  const int needed = std::min(options.min_points, static_cast<int>(measured.count()));
  if (kept > 0 && kept >= needed)
    result.status = DepthStatus::kKeptPrevious;
  else
    fail(result, DepthStatus::kNoParallax, result.reason);
}

}  // namespace detail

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
  detail::push_to_window(window_, std::move(frame), options_.window, options_.keyframe_spacing);
  const Frame& current = window_.back();
  const detail::PreviousDepths previous =
      detail::predict_previous_depths(current.wMc.inverse(), last_w_P_, last_valid_, last_uncertainty_, options_);

  const std::vector<Pose> jMc = poses_in_window_frames(window_);
  result.baseline = largest_translation(jMc);
  if (window_.size() < 2 || result.baseline < options_.min_baseline) {
    detail::verdict_without_baseline(frames(), current.measured, previous, options_, result);
    return finish(result);
  }

  PointEstimates points = triangulate(window_, jMc, previous, options_, result.parallax_px);
  result.warm_started = options_.warm_start && previous.has.any();
  if (!points.estimable.empty()) {
    if (!refine_inverse_depths(points, options_, result)) return finish(result);
    fit_points(points, options_, result);
  }
  MeasuredMask estimated = MeasuredMask::Constant(n_, false);
  const detail::PointCounts counts =
      judge_and_filter(current.measured, points, previous, options_, last_uncertainty_, estimated, result);
  if (!detail::window_verdict(counts, options_, result)) return finish(result);
  remember_estimated(current, estimated, result.depths, last_w_P_, last_valid_);
  return finish(result);
}

}  // namespace wvs

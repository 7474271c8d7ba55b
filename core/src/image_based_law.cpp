#include "wvs/image_based_law.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "continuous_terms.hpp"
#include "image_point_kernel.hpp"
#include "pixel_weights.hpp"
#include "task_solver.hpp"
#include "wvs/check.hpp"
#include "wvs/interaction.hpp"

namespace wvs {

ImageBasedLaw::ImageBasedLaw(const ImageBasedLawOptions& options, ReferenceFeatures reference)
    : options_(options), reference_(std::move(reference)) {
  options_.validate();
  kernel_ = resolve_point_kernel(options_.point_kernel);
  if (options_.inverse == TaskInverse::kContinuous && options_.exact_weight_rate)
    throw InvalidInput("inverse", "pseudo with exact_weight_rate (Eq. 8 is derived for (W L-hat)^+ W)", "continuous");
  reference_.validate();
  const int n = size();
  if (n < 3) throw InsufficientFeatures("points", 3, n);
  options_.validate_user_interaction(2 * n);

  s_star_.resize(2 * n);
  L_star_.resize(2 * n, 6);
  Eigen::VectorXd w_star(2 * n);  // reference weights per row
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d m_star = reference_.camera.intrinsics.normalized(reference_.pixels.col(i));
    s_star_.segment<2>(2 * i) = m_star;
    L_star_.middleRows<2>(2 * i) = point_interaction_matrix(m_star.x(), m_star.y(), reference_.depths(i));
    const double w = options_.weighting
                         ? point_weight(reference_.pixels.col(i), reference_.camera.bounds, options_.shape)
                         : 1.0;
    w_star.segment<2>(2 * i).setConstant(w);
  }
  // C* = (W* L*)^+, computed once off-line (text after Eq. (9)); the law uses it with C fixed.
  WL_star_ = w_star.asDiagonal() * L_star_;
  // With a dof mask, C* = (W* L* S)^+ (vpServo::setCameraDoF's L cJc): zero rows on the dof left out.
  PseudoInverse C_star = pseudo_inverse(WL_star_ * options_.control.controlled_dof.cast<double>().matrix().asDiagonal());
  const auto controlled = options_.control.controlled_dof.count();
  if (options_.gain_matrix == GainMatrix::kFixedAtReference && C_star.rank < controlled)
    throw DegenerateConfiguration("W* L* has rank " + std::to_string(C_star.rank) + " < " + std::to_string(controlled) +
                                  " at the reference: C = (W* L*)^+ cannot control the " +
                                  std::to_string(controlled) + " controlled dof");
  C_star_ = std::move(C_star.matrix);
  reference_columns_ = std::make_shared<const detail::ReferencePointColumns>(s_star_, reference_.depths);
}

ImageBasedLaw::Workspace::Workspace() = default;
ImageBasedLaw::Workspace::Workspace(const Workspace&) = default;
ImageBasedLaw::Workspace& ImageBasedLaw::Workspace::operator=(const Workspace&) = default;
ImageBasedLaw::Workspace::~Workspace() = default;

ImageBasedLaw::Workspace ImageBasedLaw::make_workspace() const {
  const int n = size();
  Workspace ws;
  ws.A_ = MatrixX6d::Zero(2 * n, 6);
  ws.b_ = Eigen::VectorXd::Zero(2 * n);
  ws.f_ = Eigen::VectorXd::Zero(2 * n);
  // Eq. (8)'s D only when the law uses it (ws.D_ stays empty otherwise).
  if (options_.exact_weight_rate && options_.weighting) ws.D_ = MatrixX6d::Zero(2 * n, 6);
  if (options_.inverse == TaskInverse::kContinuous)
    ws.inverse_ =
        ContinuousInverse(n, 2, options_.max_transition_points, options_.inverse_damping, options_.full_diagnostics);
  *ws.points_ = detail::ImagePointColumns(n);
  ws.output.weights = Eigen::VectorXd::Zero(n);
  ws.output.feature_error = Eigen::VectorXd::Zero(2 * n);
  return ws;
}

namespace {

// One test for what FeatureMeasurement::validate_point checks (a finite pixel, a finite depth > 0;
// 1 for a depth not read), inline: only when it fails does validate_point name the field and throw.
inline bool point_is_valid(double u, double v, double Z) {
  return std::isfinite(u) && std::isfinite(v) && Z > 0.0 && Z <= std::numeric_limits<double>::max();
}

struct PointChecks {
  const FeatureMeasurement& measurement;
  bool needs_depth;
};
struct PointCounts {
  int measured = 0;
  int weighted = 0;
  double largest_weight = 0.0;  // of the measured points (weighting only): rescale_faded_weights' test
};

// The scalar part of the vectorised path: the checks, gamma_uv (Section III-A, computed before by
// point_weights) read with kWeighting,
// W s*-dot with kFeedForward, and the arrays the kernel reads. Its options are template
// parameters, so that the loop carries no branch on them, and its pointers are locals, so that
// the stores need not reload them.
template <bool kWeighting, bool kFeedForward>
PointCounts fill_columns(const PointChecks& checks, const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot,
                         detail::ImagePointColumns& points, Eigen::VectorXd& f, LawOutput& out) {
  const FeatureMeasurement& measurement = checks.measurement;
  const auto n = static_cast<int>(measurement.measured.size());
  const bool* const is_measured = measurement.measured.data();
  const double* const pixels = measurement.pixels.data();
  const double* const depths = measurement.depths.data();
  double* const u = points.u.data();
  double* const v = points.v.data();
  double* const Z = points.Z.data();
  double* const w = points.w.data();
  double* const measured = points.measured.data();
  double* const weights = out.weights.data();
  PointCounts counts;
  for (int i = 0; i < n; ++i) {
    if (!is_measured[i]) {
      // Not measured: weight 0, its coordinates are never read (finite stand-ins for the kernel).
      weights[i] = u[i] = v[i] = w[i] = measured[i] = 0.0;
      Z[i] = 1.0;
      f.segment<2>(2 * i).setZero();
      continue;
    }
    const double p_u = pixels[2 * i], p_v = pixels[2 * i + 1];
    const double depth = checks.needs_depth ? depths[i] : 1.0;
    if (!point_is_valid(p_u, p_v, depth)) {
      measurement.validate_point(i, checks.needs_depth);
      assert(false);  // validate_point has thrown
    }
    ++counts.measured;
    double weight = 1.0;
    if constexpr (kWeighting) {
      weight = weights[i];  // gamma_uv of the vectorised pass (point_weights), before this loop
      if (weight > 0.0) ++counts.weighted;
      counts.largest_weight = std::max(counts.largest_weight, weight);
    } else {
      ++counts.weighted;
    }
    weights[i] = w[i] = weight;
    u[i] = p_u;
    v[i] = p_v;
    Z[i] = depth;
    measured[i] = 1.0;
    if constexpr (kFeedForward) {
      FeatureMeasurement::validate_feed_forward(*s_star_dot, i, 2);
      f.segment<2>(2 * i) = weight * s_star_dot->segment<2>(2 * i);
    }
  }
  return counts;
}

}  // namespace

void ImageBasedLaw::stack_points(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                                 const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot) const {
  const int n = size();
  const bool exact = options_.exact_weight_rate && options_.weighting;
  const bool continuous = options_.inverse == TaskInverse::kContinuous;
  const bool needs_depth = options_.interaction == InteractionEstimate::kCurrent ||
                           options_.interaction == InteractionEstimate::kMean;
  const Eigen::Matrix2d K_2x2 = camera.intrinsics.K().topLeftCorner<2, 2>();
  LawOutput& out = ws.output;
  LawDiagnostics& diag = out.diagnostics;
  if (options_.weighting && !exact) {
    // gamma_uv first, so that faded weights can be rescaled before the rows are formed.
    double largest = 0.0;
    for (int i = 0; i < n; ++i) {
      out.weights(i) =
          measurement.measured(i) ? point_weight(measurement.pixels.col(i), camera.bounds, options_.shape) : 0.0;
      largest = std::max(largest, out.weights(i));
    }
    if (rescales_faded_weights(options_) && largest < std::exp(-kFadedWeightExponent))
      diag.weight_log_scale =
          rescale_faded_weights(measurement.pixels, measurement.measured, camera.bounds, options_.shape, out.weights);
  }
  for (int i = 0; i < n; ++i) {
    if (!measurement.measured(i)) {
      // Not measured: weight 0, its coordinates are never read.
      out.weights(i) = 0.0;
      ws.A_.middleRows<2>(2 * i).setZero();
      if (exact) ws.D_.middleRows<2>(2 * i).setZero();
      ws.b_.segment<2>(2 * i).setZero();
      ws.f_.segment<2>(2 * i).setZero();
      out.feature_error.segment<2>(2 * i).setZero();
      continue;
    }
    measurement.validate_point(i, needs_depth);
    const Eigen::Vector2d p = measurement.pixels.col(i);
    ++diag.measured_points;

    // The gradient only for Eq. (8): without it point_weight takes its one-exponential path.
    Eigen::Vector2d J_gamma_p = Eigen::Vector2d::Zero();
    const double w = !options_.weighting ? 1.0
                     : exact             ? point_weight(p, camera.bounds, options_.shape, J_gamma_p)
                                         : out.weights(i);
    out.weights(i) = w;
    if (w > 0.0) ++diag.weighted_points;

    const Eigen::Vector2d m = camera.intrinsics.normalized(p);
    Matrix26d L_hat;
    if (needs_depth) {
      L_hat = point_interaction_matrix(m.x(), m.y(), measurement.depths(i));
      if (options_.interaction == InteractionEstimate::kMean) L_hat = 0.5 * (L_hat + L_star_.middleRows<2>(2 * i));
    } else if (options_.interaction == InteractionEstimate::kUserDefined) {
      L_hat = options_.user_interaction.middleRows<2>(2 * i);
    } else {
      L_hat = L_star_.middleRows<2>(2 * i);
    }
    // Eq. (4): rows of W L-hat and of W (s - s*).
    const Eigen::Vector2d error = m - s_star_.segment<2>(2 * i);
    out.feature_error.segment<2>(2 * i) = error;
    // The continuous inverse takes L-hat and s - s* unweighted, the weights as activations.
    const double row_weight = continuous ? 1.0 : w;
    ws.A_.middleRows<2>(2 * i) = row_weight * L_hat;
    ws.b_.segment<2>(2 * i) = row_weight * error;
    if (s_star_dot) {
      FeatureMeasurement::validate_feed_forward(*s_star_dot, i, 2);
      ws.f_.segment<2>(2 * i) = row_weight * s_star_dot->segment<2>(2 * i);
    }
    if (exact) {
      // Eq. (8): w_i-dot = grad gamma_uv . p_i-dot, p_i-dot = K_2x2 m_i-dot = K_2x2 L-hat_i v.
      const Eigen::Matrix<double, 1, 6> J_gamma_v = J_gamma_p.transpose() * K_2x2 * L_hat;
      ws.D_.middleRows<2>(2 * i).noalias() = error * J_gamma_v;
    }
  }
}

void ImageBasedLaw::stack_points_vectorised(const Camera& camera, const FeatureMeasurement& measurement,
                                            Workspace& ws,
                                            const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot,
                                            Matrix6d& G, Vector6d& A_t_b) const {
  const int n = size();
  const bool L_current = options_.interaction == InteractionEstimate::kCurrent;
  detail::ImagePointColumns& points = *ws.points_;
  LawOutput& out = ws.output;
  LawDiagnostics& diag = out.diagnostics;
  // Point by point what has a branch: the checks (the same errors, in the same order, as the
  // scalar loop), the weights and the feed-forward. The arithmetic of Eq. (4) is the kernel's.
  const PointChecks checks{measurement, L_current};
  const bool weight = options_.weighting;
  if (weight) {
    // gamma_uv of every point in one vectorised pass (weight.hpp), read from the pixels in place
    // (u and v its scratch); fill_columns reads it for the measured points (and overwrites u, v).
    detail::point_weights_of_pixels(measurement.pixels, camera.bounds, options_.shape, out.weights, kernel_,
                                    points.u.head(n), points.v.head(n));
  }
  const auto fill = [&] {
    return weight ? (s_star_dot ? fill_columns<true, true>(checks, s_star_dot, points, ws.f_, out)
                                : fill_columns<true, false>(checks, s_star_dot, points, ws.f_, out))
                  : (s_star_dot ? fill_columns<false, true>(checks, s_star_dot, points, ws.f_, out)
                                : fill_columns<false, false>(checks, s_star_dot, points, ws.f_, out));
  };
  PointCounts counts = fill();
  // Faded weights (weight.hpp): tested on the largest weight fill_columns found, so that the
  // nominal path pays one comparison; rescaled (a rare path) and the columns filled again.
  if (weight && rescales_faded_weights(options_) && counts.measured > 0 &&
      counts.largest_weight < std::exp(-kFadedWeightExponent)) {
    diag.weight_log_scale =
        rescale_faded_weights(measurement.pixels, measurement.measured, camera.bounds, options_.shape, out.weights);
    if (diag.weight_log_scale > 0.0) counts = fill();
  }
  diag.measured_points = counts.measured;
  diag.weighted_points = counts.weighted;
  detail::ImagePointStacks stacks{ws.A_, ws.b_, out.feature_error, G, A_t_b};
  detail::image_point_stacks(kernel_, n, points, *reference_columns_, camera.intrinsics, L_current, stacks);
}

const LawOutput& ImageBasedLaw::compute(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                                        const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot) const {
  solve_terms(camera, measurement, ws, s_star_dot);
  apply_control(options_.control, options_.lambda, ws.terms_, ws.control, ws.output.v_c, ws.output.diagnostics);
  return ws.output;
}

void ImageBasedLaw::solve_terms(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                                const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot) const {
  const int n = size();
  measurement.validate_sizes(n, 2, s_star_dot);
  const bool exact = options_.exact_weight_rate && options_.weighting;
  const bool continuous = options_.inverse == TaskInverse::kContinuous;
  if (ws.A_.rows() != 2 * n || (exact && ws.D_.rows() != 2 * n) || (continuous && ws.inverse_.points() != n) ||
      ws.points_->u.size() != detail::padded_points(n))
    throw InvalidInput("workspace", "one made by this law's make_workspace", "another size");
  camera.validate();

  LawOutput& out = ws.output;
  LawDiagnostics& diag = out.diagnostics;
  diag = LawDiagnostics{};
  // The vectorised kernel covers the pseudo-inverse laws without Eq. (8)'s D, L-hat current or
  // desired (the point interaction matrix of a single point); the others take the scalar loop.
  const bool vectorised = !continuous && !exact &&
                          (options_.interaction == InteractionEstimate::kCurrent ||
                           options_.interaction == InteractionEstimate::kDesired) &&
                          kernel_ != PointKernel::kReference;
  Matrix6d G;
  Vector6d A_t_b;
  if (vectorised) {
    stack_points_vectorised(camera, measurement, ws, s_star_dot, G, A_t_b);
  } else {
    stack_points(camera, measurement, ws, s_star_dot);
  }
  // Below the minimum the law stops; above it, whatever the rank, it servos what the points fix.
  if (diag.weighted_points < options_.minimum_weighted_points)
    throw InsufficientFeatures("points", options_.minimum_weighted_points, diag.weighted_points);
  // Two independent rows per point: three weighted points make W L-hat square (6 x 6), (W L)^+ W =
  // L^-1 and the weights cancel.
  diag.weights_effective = weights_effective(options_, 2 * diag.weighted_points);

  // W s*-dot, with feed-forward only.
  std::optional<Eigen::Ref<const Eigen::VectorXd>> f;
  if (s_star_dot) f.emplace(ws.f_);
  if (continuous) {
    detail::solve_continuous_terms(ws.A_, out.weights, ws.b_, f, options_.control.controlled_dof, ws.inverse_,
                                   ws.terms_, diag);
  } else {
    WeightedTaskInput in = detail::pseudo_inverse_input(ws.A_, ws.b_, f, options_, C_star_);
    if (exact) in.D.emplace(ws.D_);
    if (vectorised) {
      detail::solve_weighted_task_terms_from_gram(in, G, A_t_b, ws.solver_, ws.terms_, diag);
    } else {
      solve_weighted_task_terms(in, ws.solver_, ws.terms_, diag);
    }
  }
  out.task_error = ws.terms_.e;
}

}  // namespace wvs

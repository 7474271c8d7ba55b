#include "wvs/invariant_law.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "continuous_terms.hpp"
#include "gram_sweep.hpp"
#include "invariant_point_kernel.hpp"
#include "invariant_rows.hpp"
#include "pixel_weights.hpp"
#include "task_solver.hpp"
#include "wvs/check.hpp"
#include "wvs/interaction.hpp"

namespace wvs {
namespace {

// p~ = N p for an image normalization N (diagonal scale plus offset).
inline Eigen::Vector2d normalize_pixel(const Eigen::Matrix3d& N, const Eigen::Vector2d& p) {
  return {N(0, 0) * p.x() + N(0, 2), N(1, 1) * p.y() + N(1, 2)};
}

// The share beta of the invariant law in the blend (invariant_law.hpp): 0 at r <= r_low, 1 at
// r >= r_high, a smoothstep of log r between (C1: the twist and its first derivative in r are
// continuous).
double invariant_share(double rcond, double rcond_low, double rcond_high) {
  if (!(rcond > rcond_low)) return 0.0;
  if (rcond >= rcond_high) return 1.0;
  const double s = std::log(rcond / rcond_low) / std::log(rcond_high / rcond_low);
  return s * s * (3.0 - 2.0 * s);
}

// The weight of the k-th strongest point (k <= 6), without allocating: the six largest weights,
// kept in decreasing order as the weights are read.
double kth_largest_weight(const Eigen::Ref<const Eigen::VectorXd>& weights, int k) {
  assert(k >= 1 && k <= 6);
  std::array<double, 6> top{};  // zeros: fewer than k points carrying weight give w_k = 0
  for (Eigen::Index i = 0; i < weights.size(); ++i) {
    double w = weights(i);
    // Not above the k-th largest so far (nor above 0, nor NaN): it would swap with none of them.
    // Once k strong points are read, most weights stop here.
    if (!(w > top[k - 1])) continue;
    for (int j = 0; j < k; ++j)
      if (w > top[j]) std::swap(w, top[j]);
  }
  return top[k - 1];
}

// The second factor of beta (LawOptions::blend_weight_low, _high): a smoothstep of w_k, the weight
// of the k-th strongest point, k = min(6, n), the points L_q needs for the rank of the whole target
// (2k - 5 >= 6 from six points). C1 in the weights, as the first factor is in r.
double rank_share(const Eigen::Ref<const Eigen::VectorXd>& weights, double low, double high) {
  const int k = std::min<int>(6, static_cast<int>(weights.size()));
  const double w = kth_largest_weight(weights, k);
  if (w >= high) return 1.0;  // first: high = 0 turns the factor off
  if (!(w > low)) return 0.0;
  const double s = (w - low) / (high - low);
  return s * s * (3.0 - 2.0 * s);
}

// A lower bound on lambda_min / lambda_max of a second moment S (Eq. 11) without an eigensolver:
// for S positive definite, lambda_max <= |S|_F and 1 / lambda_min <= trace(S^-1) = (sum of the
// principal 2 x 2 minors) / det S, so r >= det S / (|S|_F (M_00 + M_11 + M_22)). Positive
// definite by Sylvester's criterion on the minors that contain S(2, 2) = 1; 0 otherwise (and with
// fewer than three points carrying weight, as second_moment_rcond).
double rcond_lower_bound(const InvariantSpace& space) {
  if (space.weighted_points < 3) return 0.0;
  const Eigen::Matrix3d& S = space.S;
  const double M00 = S(1, 1) * S(2, 2) - S(1, 2) * S(1, 2);
  const double M11 = S(0, 0) * S(2, 2) - S(0, 2) * S(0, 2);
  const double M22 = S(0, 0) * S(1, 1) - S(0, 1) * S(0, 1);
  const double det = S(0, 0) * M00 - S(0, 1) * (S(0, 1) * S(2, 2) - S(1, 2) * S(0, 2)) +
                     S(0, 2) * (S(0, 1) * S(1, 2) - S(1, 1) * S(0, 2));
  if (!(M00 > 0.0) || !(det > 0.0)) return 0.0;
  const double bound = det / (S.norm() * (M00 + M11 + M22));
  return std::isfinite(bound) ? bound : 0.0;
}

// Where rcond_lower_bound of both spaces is at least this many times max(blend_rcond_high,
// kSmallestCertainRcond), the first factor of beta is 1 without the two eigensolvers (it is 1 for
// every r >= blend_rcond_high). The factor 2 covers the rounding of the bound and of the
// eigensolver's r: on S of condition number kappa <= 1 / kSmallestCertainRcond = 1e6 the computed
// det, minors and norm are within a few eps kappa^2 <= 1e-3 of their values (relative), and the
// eigensolver's r within a few eps (absolute) of r.
constexpr double kBoundMargin = 2.0;
constexpr double kSmallestCertainRcond = 1e-6;

// The options of the image-based law the blend hands over to: this law's, with a user-defined
// L-hat (the invariant task's, 3n rows of q) replaced by L(s*, Z*), constant and read without a
// depth as the user's is. Eq. (8) is the image-based law's alone and stays off.
ImageBasedLawOptions fallback_options(const InvariantLawOptions& options) {
  ImageBasedLawOptions image;
  static_cast<LawOptions&>(image) = options;
  if (image.interaction == InteractionEstimate::kUserDefined) {
    image.interaction = InteractionEstimate::kDesired;
    image.user_interaction.resize(0, 6);
  }
  return image;
}

}  // namespace

// The stages of InvariantLaw::compute, in order: static members of a friend of the workspace,
// which is opaque to everything else.
namespace detail {
struct InvariantStages {
  // Stage 1, the points: the checks of each measured point, its weight gamma_uv (Section III-A; 1 on
  // every measured point without weighting), p~ = N p and, for L-hat current or mean, m = K^-1 p.
  // Fills ws.p_, ws.m_, out.weights and the counts of `diag`.
  static void weigh_points(const LawOptions& options, const Camera& camera, const FeatureMeasurement& measurement,
                           bool needs_current, InvariantLaw::Workspace& ws) {
    const Eigen::Matrix3d N = image_normalization(camera.bounds);
    LawOutput& out = ws.output;
    LawDiagnostics& diag = out.diagnostics;
    if (options.weighting) {
      // gamma_uv of every point in one vectorised pass (weight.hpp), on contiguous copies of the
      // pixels; the loop below reads it for the measured points.
      detail::point_weights_of_pixels(measurement.pixels, camera.bounds, options.shape, out.weights,
                                      options.point_kernel, ws.pixel_u_, ws.pixel_v_);
    }
    double largest = 0.0;  // of the measured points' weights: the faded-weights test below
    for (int i = 0; i < static_cast<int>(measurement.measured.size()); ++i) {
      if (!measurement.measured(i)) {
        // Not measured: weight 0, its pixels and depth are never read.
        out.weights(i) = 0.0;
        ws.p_.col(i).setZero();
        ws.m_.col(i).setZero();
        continue;
      }
      measurement.validate_point(i, needs_current);
      const Eigen::Vector2d p = measurement.pixels.col(i);
      ++diag.measured_points;
      const double w = options.weighting ? out.weights(i) : 1.0;
      out.weights(i) = w;
      if (w > 0.0) ++diag.weighted_points;
      largest = std::max(largest, w);
      ws.p_.col(i) = normalize_pixel(N, p);
      if (needs_current) ws.m_.col(i) = camera.intrinsics.normalized(p);
    }
    // Faded weights (weight.hpp), tested on the largest weight the loop found, so that the nominal
    // path pays one comparison a point; rescaled on the rare path, and counted again.
    if (rescales_faded_weights(options) && diag.measured_points > 0 && largest < std::exp(-kFadedWeightExponent)) {
      diag.weight_log_scale =
          rescale_faded_weights(measurement.pixels, measurement.measured, camera.bounds, options.shape, out.weights);
      diag.weighted_points = static_cast<int>((out.weights.array() > 0.0).count());
    }
  }

  // Stage 1 of the vectorised passes (InvariantLaw::vectorised): as weigh_points, into the
  // workspace's arrays (invariant_point_kernel.hpp) instead of ws.p_ and ws.m_: the measurement
  // and its checks (the first point that fails names the error, as in weigh_points), gamma_uv of
  // every point by point_weights (weight.hpp) on the arrays (rescaled where all have faded), then
  // the row weights, p~ = N p and, for L-hat current, m = K^-1 p and 1 / Z.
  static void weigh_points_vectorised(const LawOptions& options, PointKernel kernel, const Camera& camera,
                                      const FeatureMeasurement& measurement, InvariantLaw::Workspace& ws) {
    const auto n = static_cast<int>(measurement.measured.size());
    const bool L_current = options.interaction == InteractionEstimate::kCurrent;
    detail::InvariantPointColumns& points = *ws.points_;
    LawOutput& out = ws.output;
    const int measured = detail::invariant_point_gather(kernel, measurement, L_current, points);
    if (measured < 0) {
      for (int i = 0; i < n; ++i)
        if (measurement.measured(i)) measurement.validate_point(i, L_current);
      assert(false);  // validate_point has thrown
    }
    if (options.weighting)
      point_weights(points.u.head(n), points.v.head(n), camera.bounds, options.shape, points.w.head(n), kernel);
    const Eigen::Matrix3d N = image_normalization(camera.bounds);
    out.diagnostics.measured_points = measured;
    out.diagnostics.weighted_points =
        detail::invariant_point_coordinates(kernel, n, N, camera.intrinsics, L_current, options.weighting, points);
    // As weigh_points: weights that have all faded towards underflow, rescaled to their ratios.
    // Pass 1 left the row weights (0 on points not measured), whose largest is one vectorised
    // reduction; on the rare path the weights are rescaled and pass 1 run again.
    if (rescales_faded_weights(options) && measured > 0 &&
        points.w.head(n).maxCoeff() < std::exp(-kFadedWeightExponent)) {
      out.diagnostics.weight_log_scale = rescale_faded_weights(measurement.pixels, measurement.measured, camera.bounds,
                                                               options.shape, points.w.head(n));
      out.diagnostics.weighted_points =
          detail::invariant_point_coordinates(kernel, n, N, camera.intrinsics, L_current, options.weighting, points);
    }
    out.weights = points.w.head(n);
  }

  // Eq. (11) of both spaces with the weights of Eq. (10) (ws.gamma_), as set_second_moment sets
  // them (bit for bit), from the arrays.
  static void second_moments_vectorised(PointKernel kernel, const detail::InvariantReferenceColumns& reference,
                                        InvariantLaw::Workspace& ws) {
    detail::InvariantPointColumns& points = *ws.points_;
    const auto n = static_cast<int>(ws.gamma_.size());
    points.gamma.head(n) = ws.gamma_;
    detail::invariant_second_moments(kernel, n, points, reference, ws.space_, ws.reference_space_);
  }

  // Stage 2, the blend (invariant_law.hpp): beta from the conditioning of both S and from the weight
  // of the k-th strongest point; `rcond_current` that of the current S.
  // Both second moments are set (set_second_moment).
  static double blend_share(const LawOptions& options, const InvariantLaw::Workspace& ws, double& rcond_current) {
    rcond_current = second_moment_rcond(ws.space_);
    const double rcond = std::min(rcond_current, second_moment_rcond(ws.reference_space_));
    return invariant_share(rcond, options.blend_rcond_low, options.blend_rcond_high) *
           rank_share(ws.output.weights, options.blend_weight_low, options.blend_weight_high);
  }

  // The same beta, with the eigensolvers only where rcond_lower_bound cannot tell that r >=
  // blend_rcond_high (the first factor is then 1 exactly, as blend_share computes it), and
  // `rcond_current` only where beta = 0 reads it (image_based_only).
  static double blend_share_bounded(const LawOptions& options, const InvariantLaw::Workspace& ws,
                                    double& rcond_current) {
    const double certain = kBoundMargin * std::max(options.blend_rcond_high, kSmallestCertainRcond);
    if (!(rcond_lower_bound(ws.space_) >= certain && rcond_lower_bound(ws.reference_space_) >= certain))
      return blend_share(options, ws, rcond_current);
    const double beta = rank_share(ws.output.weights, options.blend_weight_low, options.blend_weight_high);
    if (beta == 0.0) rcond_current = second_moment_rcond(ws.space_);
    return beta;
  }

  // What the invariant task reads of the reference, as the law holds it.
  struct ReferenceView {
    const Eigen::Matrix2Xd& p;      // reference pixels, image-normalized
    const Eigen::Matrix2Xd& m;      // m_i* = K*^-1 p_i*
    const Eigen::Matrix3d& N_K;     // N* K*
    const Eigen::VectorXd& depths;  // Z_i*
  };

  // Stage 3: both spaces with the same weights, q and q* (Eq. 16-17), and L-hat (unweighted) into ws.A_.
  // With `fused` (L-hat current or desired), L_q's first pass only: ws.A_ holds the rows G_i and the
  // returned correction C the rest, applied by weigh_and_sum_rows.
  static detail::InvariantCorrection invariant_task(const LawOptions& options, const ReferenceView& reference,
                                                    const Camera& camera, const FeatureMeasurement& measurement,
                                                    bool fused, InvariantLaw::Workspace& ws) {
    const auto n = static_cast<int>(measurement.measured.size());
    // Their second moments are set (set_second_moment, before the blend).
    factor_invariant_space(ws.space_);
    factor_invariant_space(ws.reference_space_);
    // Exact with the full diagnostics, NaN otherwise (as the singular values of W L-hat).
    ws.output.diagnostics.S_condition_number =
        options.full_diagnostics ? ws.space_.condition_number() : std::numeric_limits<double>::quiet_NaN();
    for (int i = 0; i < n; ++i) {
      if (measurement.measured(i)) {
        // Eq. (16) and (17): q_i = T_p^-1 p_i, q_i* = T_p*^-1 p_i*.
        ws.q_.col(i) = ws.space_.q(ws.p_.col(i));
        ws.q_star_.col(i) = ws.reference_space_.q(reference.p.col(i));
      } else {
        ws.q_.col(i).setZero();
        ws.q_star_.col(i).setZero();
      }
    }

    // L-hat: L_q of the current points (needs K: T_m^-1 = T_p^-1 K, Eq. 15, and m = K^-1 p), of the
    // reference points in the space of the current weights (needs K* only), or their mean.
    const auto T_m_inverse_current = [&] { return current_T_m_inverse(camera, ws); };
    const auto T_m_inverse_desired = [&] { return desired_T_m_inverse(reference, ws); };
    if (fused && options.interaction == InteractionEstimate::kCurrent)
      return detail::invariant_rows_uncorrected(T_m_inverse_current(), ws.m_, ws.q_, measurement.depths, ws.gamma_,
                                                ws.A_);
    if (fused)
      return detail::invariant_rows_uncorrected(T_m_inverse_desired(), reference.m, ws.q_star_, reference.depths,
                                                ws.gamma_, ws.A_);
    const auto current_L = [&](Eigen::Ref<MatrixX6d> L) {
      invariant_interaction_matrix(T_m_inverse_current(), ws.m_, ws.q_, measurement.depths, ws.gamma_, L);
    };
    const auto desired_L = [&](Eigen::Ref<MatrixX6d> L) {
      invariant_interaction_matrix(T_m_inverse_desired(), reference.m, ws.q_star_, reference.depths, ws.gamma_, L);
    };
    switch (options.interaction) {
      case InteractionEstimate::kCurrent:
        current_L(ws.A_);
        break;
      case InteractionEstimate::kDesired:
        desired_L(ws.A_);
        break;
      case InteractionEstimate::kMean:
        current_L(ws.A_);
        desired_L(ws.L_other_);
        ws.A_ = 0.5 * (ws.A_ + ws.L_other_);
        break;
      case InteractionEstimate::kUserDefined:
        ws.A_ = options.user_interaction;  // same size: no allocation
        break;
    }
    return {};
  }

  // T_m^-1 of the current space (Eq. 15): T_p~^-1 N K, N the image normalization.
  static Eigen::Matrix3d current_T_m_inverse(const Camera& camera, const InvariantLaw::Workspace& ws) {
    const Eigen::Matrix3d N = image_normalization(camera.bounds);
    return ws.space_.T_inverse * (N * camera.intrinsics.K());
  }
  // T_m*^-1 of the reference space with the current weights (Eq. 15, 17): T_p~*^-1 N* K*.
  static Eigen::Matrix3d desired_T_m_inverse(const ReferenceView& reference, const InvariantLaw::Workspace& ws) {
    return ws.reference_space_.T_inverse * reference.N_K;
  }

  // Stage 3 and 4 of the vectorised passes (L-hat current or desired, the pseudo-inverse law):
  // both spaces factored, q and q* (Eq. 16-17), L_q in its two passes weighted into A, W (q - q*)
  // into b, q - q* and G = A^T A, A^T b, all in the kernel's third pass; then W s*-dot point by point.
  static void invariant_stacks_vectorised(const LawOptions& options, PointKernel kernel, const ReferenceView& reference,
                                          const detail::InvariantReferenceColumns& reference_columns,
                                          const Camera& camera, const FeatureMeasurement& measurement,
                                          const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot,
                                          InvariantLaw::Workspace& ws, Matrix6d& G, Vector6d& A_t_b) {
    const auto n = static_cast<int>(measurement.measured.size());
    factor_invariant_space(ws.space_);
    factor_invariant_space(ws.reference_space_);
    ws.output.diagnostics.S_condition_number =
        options.full_diagnostics ? ws.space_.condition_number() : std::numeric_limits<double>::quiet_NaN();
    const bool L_current = options.interaction == InteractionEstimate::kCurrent;
    const Eigen::Matrix3d T_m_inverse =
        L_current ? current_T_m_inverse(camera, ws) : desired_T_m_inverse(reference, ws);
    detail::InvariantPointStacks stacks{ws.q_, ws.q_star_, ws.A_, ws.b_, ws.output.feature_error, G, A_t_b};
    detail::invariant_point_stacks(kernel, n, *ws.points_, reference_columns,
                                   {ws.space_.T_inverse, ws.reference_space_.T_inverse, T_m_inverse}, L_current,
                                   stacks);
    if (s_star_dot)
      for (int i = 0; i < n; ++i) weigh_feed_forward(measurement, *s_star_dot, i, ws.output.weights(i), ws);
  }

  // Point i's rows of W s*-dot (feed-forward).
  static void weigh_feed_forward(const FeatureMeasurement& measurement,
                                 const Eigen::Ref<const Eigen::VectorXd>& s_star_dot, int i, double row_weight,
                                 InvariantLaw::Workspace& ws) {
    if (!measurement.measured(i)) {
      // Not measured: its s*-dot rows are never read (0 * NaN would be NaN, not 0).
      ws.f_.segment<3>(3 * i).setZero();
      return;
    }
    FeatureMeasurement::validate_feed_forward(s_star_dot, i, 3);
    ws.f_.segment<3>(3 * i) = row_weight * s_star_dot.segment<3>(3 * i);
  }

  // Stage 4, Eq. (4): rows of W L-hat (ws.A_ holds L-hat), W (s - s*) and W s*-dot, W = gamma_uv on the
  // three rows of a point; the continuous inverse takes L_q and q - q* unweighted, the weights as
  // activations.
  static void weigh_rows(bool continuous, const FeatureMeasurement& measurement,
                         const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot,
                         InvariantLaw::Workspace& ws) {
    LawOutput& out = ws.output;
    for (int i = 0; i < static_cast<int>(measurement.measured.size()); ++i) {
      const Eigen::Vector3d error = ws.q_.col(i) - ws.q_star_.col(i);
      out.feature_error.segment<3>(3 * i) = error;
      const double row_weight = continuous ? 1.0 : out.weights(i);
      ws.A_.middleRows<3>(3 * i) *= row_weight;
      ws.b_.segment<3>(3 * i) = row_weight * error;
      if (s_star_dot) weigh_feed_forward(measurement, *s_star_dot, i, row_weight, ws);
    }
  }

  // Stage 4 fused with L_q's second pass and with G = A^T A, A^T b (the pseudo-inverse law, L-hat
  // current or desired): point by point, L_qi = G_i - C_i as invariant_interaction_matrix computes it,
  // then weigh_rows' rows of W L-hat, W (s - s*) and W s*-dot, and the point's two rows of W L_q
  // (the third is zero) into the normal equations of Eq. (9), so that the solve does not read A
  // again. `q_L`: the points L_q is taken at (q for L-hat current, q* for desired).
  static void weigh_and_sum_rows(const detail::InvariantCorrection& C, const Eigen::Matrix3Xd& q_L,
                                 const FeatureMeasurement& measurement,
                                 const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot,
                                 InvariantLaw::Workspace& ws, Matrix6d& G, Vector6d& A_t_b) {
    LawOutput& out = ws.output;
    detail::GramSweep sweep;
    for (int i = 0; i < static_cast<int>(measurement.measured.size()); ++i) {
      const Eigen::Vector3d error = ws.q_.col(i) - ws.q_star_.col(i);
      out.feature_error.segment<3>(3 * i) = error;
      const double row_weight = out.weights(i);
      ws.b_.segment<3>(3 * i) = row_weight * error;
      // A point that carries no weight has zero rows, and so has the third row of every point.
      if (ws.gamma_(i) > 0.0 && C.valid) {
        const detail::GramSweep::RowPair rows = row_weight * C.corrected(q_L.col(i), ws.A_.middleRows<2>(3 * i));
        ws.A_.middleRows<2>(3 * i) = rows;
        sweep.add(rows, ws.b_.segment<2>(3 * i));
      }
      if (s_star_dot) weigh_feed_forward(measurement, *s_star_dot, i, row_weight, ws);
    }
    sweep.finish(G, A_t_b);
  }
};
}  // namespace detail

InvariantLaw::InvariantLaw(const InvariantLawOptions& options, ReferenceFeatures reference)
    : options_(options), reference_(std::move(reference)) {
  options_.validate();
  kernel_ = resolve_point_kernel(options_.point_kernel);
  reference_.validate();
  const int n = size();
  if (n < 3) throw InsufficientFeatures("points", 3, n);
  options_.validate_user_interaction(3 * n);

  N_ref_ = image_normalization(reference_.camera.bounds);
  N_ref_K_ref_ = N_ref_ * reference_.camera.intrinsics.K();
  p_ref_.resize(2, n);
  m_ref_.resize(2, n);
  Eigen::VectorXd gamma_uv(n);
  for (int i = 0; i < n; ++i) {
    p_ref_.col(i) = normalize_pixel(N_ref_, reference_.pixels.col(i));
    m_ref_.col(i) = reference_.camera.intrinsics.normalized(reference_.pixels.col(i));
    gamma_uv(i) = options_.weighting
                      ? point_weight(reference_.pixels.col(i), reference_.camera.bounds, options_.shape)
                      : 1.0;
  }
  // The reference space with all its points must exist (non-collinear reference points).
  InvariantSpace space = make_invariant_space(p_ref_, Eigen::VectorXd::Ones(n));

  // C* = (W* L_q*)^+ with the reference weights gamma_uv(p*), computed once (text after Eq. (9));
  // the law uses it with C fixed.
  Eigen::VectorXd gamma(n);
  redistribute_weights(gamma_uv, gamma);
  build_invariant_space(p_ref_, gamma, space);
  Eigen::Matrix3Xd q_star(3, n);
  invariant_points(space, p_ref_, gamma, q_star);
  WL_star_.resize(3 * n, 6);
  const Eigen::Matrix3d T_m_inverse = space.T_inverse * N_ref_K_ref_;  // Eq. (15)
  invariant_interaction_matrix(T_m_inverse, m_ref_, q_star, reference_.depths, gamma, WL_star_);
  for (int i = 0; i < n; ++i) WL_star_.middleRows<3>(3 * i) *= gamma_uv(i);
  // With a dof mask, C* = (W* L_q* S)^+ (vpServo::setCameraDoF's L cJc).
  PseudoInverse C_star = pseudo_inverse(WL_star_ * options_.control.controlled_dof.cast<double>().matrix().asDiagonal());
  if (options_.gain_matrix == GainMatrix::kFixedAtReference && C_star.rank < options_.control.controlled_dof.count())
    throw DegenerateConfiguration("W* L_q* has rank " + std::to_string(C_star.rank) +
                                  " < 6 at the reference: C = (W* L_q*)^+ cannot control the six dof "
                                  "(the invariant law needs six non-coplanar points carrying weight)");
  C_star_ = std::move(C_star.matrix);
  if (options_.invariant_fallback == InvariantFallback::kBlendToImageBased) image_based_.emplace(fallback_options(options_), reference_);
  reference_columns_ = std::make_shared<const detail::InvariantReferenceColumns>(p_ref_, m_ref_, reference_.depths);
}

InvariantLaw::Workspace::Workspace() = default;
InvariantLaw::Workspace::Workspace(const Workspace&) = default;
InvariantLaw::Workspace& InvariantLaw::Workspace::operator=(const Workspace&) = default;
InvariantLaw::Workspace::~Workspace() = default;

bool InvariantLaw::vectorised() const {
  // The kernel covers what the scalar path fuses (weigh_and_sum_rows): the pseudo-inverse law with
  // L-hat current or desired; the others (mean, user-defined, the continuous inverse) keep the
  // scalar stages.
  return kernel_ != PointKernel::kReference && options_.inverse == TaskInverse::kPseudo &&
         (options_.interaction == InteractionEstimate::kCurrent ||
          options_.interaction == InteractionEstimate::kDesired);
}

InvariantLaw::Workspace InvariantLaw::make_workspace() const {
  const int n = size();
  Workspace ws;
  ws.A_ = MatrixX6d::Zero(3 * n, 6);
  if (options_.interaction == InteractionEstimate::kMean) ws.L_other_ = MatrixX6d::Zero(3 * n, 6);
  ws.b_ = Eigen::VectorXd::Zero(3 * n);
  ws.f_ = Eigen::VectorXd::Zero(3 * n);
  ws.gamma_ = Eigen::VectorXd::Zero(n);
  ws.pixel_u_ = Eigen::VectorXd::Zero(n);
  ws.pixel_v_ = Eigen::VectorXd::Zero(n);
  ws.p_ = Eigen::Matrix2Xd::Zero(2, n);
  ws.m_ = Eigen::Matrix2Xd::Zero(2, n);
  ws.q_ = Eigen::Matrix3Xd::Zero(3, n);
  ws.q_star_ = Eigen::Matrix3Xd::Zero(3, n);
  ws.output.weights = Eigen::VectorXd::Zero(n);
  ws.output.feature_error = Eigen::VectorXd::Zero(3 * n);
  const bool continuous = options_.inverse == TaskInverse::kContinuous;
  if (continuous)
    ws.inverse_ =
        ContinuousInverse(n, 3, options_.max_transition_points, options_.inverse_damping, options_.full_diagnostics);
  if (image_based_) ws.image_based_ = image_based_->make_workspace();
  if (vectorised()) *ws.points_ = detail::InvariantPointColumns(n);
  return ws;
}

const LawOutput& InvariantLaw::compute(const Camera& camera, const FeatureMeasurement& measurement, Workspace& ws,
                                       const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot) const {
  const int n = size();
  measurement.validate_sizes(n, 3, s_star_dot);
  const bool continuous = options_.inverse == TaskInverse::kContinuous;
  const bool blend = options_.invariant_fallback == InvariantFallback::kBlendToImageBased;
  if (ws.A_.rows() != 3 * n || ws.gamma_.size() != n || ws.pixel_u_.size() != n || ws.pixel_v_.size() != n ||
      (options_.interaction == InteractionEstimate::kMean && ws.L_other_.rows() != 3 * n) ||
      (continuous && ws.inverse_.points() != n) || (blend && ws.image_based_.A_.rows() != 2 * n) ||
      (vectorised() && ws.points_->u.size() != detail::padded_points(n)))
    throw InvalidInput("workspace", "one made by this law's make_workspace", "another size");
  camera.validate();

  const bool needs_current = options_.interaction == InteractionEstimate::kCurrent ||
                             options_.interaction == InteractionEstimate::kMean;
  LawOutput& out = ws.output;
  LawDiagnostics& diag = out.diagnostics;
  diag = LawDiagnostics{};
  const bool use_kernel = vectorised();
  if (use_kernel) {
    detail::InvariantStages::weigh_points_vectorised(options_, kernel_, camera, measurement, ws);
  } else {
    detail::InvariantStages::weigh_points(options_, camera, measurement, needs_current, ws);
  }
  if (diag.weighted_points < options_.minimum_weighted_points)
    throw InsufficientFeatures("points", options_.minimum_weighted_points, diag.weighted_points);
  if (!blend && diag.weighted_points < 3) throw InsufficientFeatures("points", 3, diag.weighted_points);

  // Eq. (10), then the current space (Eq. 11, 14) and the reference space with the same weights
  // (Eq. 17). Unweighted: the measured points with equal weights, rebuilt when one leaves.
  redistribute_weights(out.weights, ws.gamma_);
  if (use_kernel) {
    detail::InvariantStages::second_moments_vectorised(kernel_, *reference_columns_, ws);
  } else {
    set_second_moment(ws.p_, ws.gamma_, ws.space_);
    set_second_moment(p_ref_, ws.gamma_, ws.reference_space_);
  }
  // The blend: the invariant law only where beta > 0.
  double beta = 1.0;
  if (blend) {
    double rcond_current = 0.0;
    beta = use_kernel ? detail::InvariantStages::blend_share_bounded(options_, ws, rcond_current)
                      : detail::InvariantStages::blend_share(options_, ws, rcond_current);
    diag.invariant_blend = beta;
    if (beta == 0.0) return image_based_only(camera, measurement, rcond_current, ws);
  }
  invariant_terms(camera, measurement, s_star_dot, ws);
  if (beta < 1.0) blend_terms(beta, camera, measurement, ws);
  out.task_error = ws.terms_.e;
  apply_control(options_.control, options_.lambda, ws.terms_, ws.control, out.v_c, diag);
  return out;
}

const LawOutput& InvariantLaw::image_based_only(const Camera& camera, const FeatureMeasurement& measurement,
                                                double rcond_current, Workspace& ws) const {
  // The image-based law alone: its twist and the diagnostics of its task, in this law's mode.
  LawOutput& out = ws.output;
  image_based_terms(camera, measurement, ws);
  LawDiagnostics& diag = out.diagnostics;
  diag = ws.image_based_.output.diagnostics;
  diag.mode = LawMode::kImageBased;
  diag.invariant_blend = 0.0;
  diag.S_condition_number = !options_.full_diagnostics ? std::numeric_limits<double>::quiet_NaN()
                            : rcond_current > 0.0      ? 1.0 / rcond_current
                                                       : std::numeric_limits<double>::infinity();
  out.feature_error.setZero();
  out.task_error = ws.image_based_.terms_.e;
  apply_control(options_.control, options_.lambda, ws.image_based_.terms_, ws.control, out.v_c, diag);
  return out;
}

void InvariantLaw::invariant_terms(const Camera& camera, const FeatureMeasurement& measurement,
                                   const std::optional<Eigen::Ref<const Eigen::VectorXd>>& s_star_dot,
                                   Workspace& ws) const {
  const bool continuous = options_.inverse == TaskInverse::kContinuous;
  LawOutput& out = ws.output;
  LawDiagnostics& diag = out.diagnostics;
  // The pseudo-inverse law with L-hat current or desired forms its normal equations as it weighs
  // its rows (weigh_and_sum_rows, or the vectorised kernel); the others weigh them, and the solve
  // forms them from A.
  const bool fused = !continuous && (options_.interaction == InteractionEstimate::kCurrent ||
                                     options_.interaction == InteractionEstimate::kDesired);
  const detail::InvariantStages::ReferenceView reference{p_ref_, m_ref_, N_ref_K_ref_, reference_.depths};
  Matrix6d G;
  Vector6d A_t_b;
  if (vectorised()) {
    detail::InvariantStages::invariant_stacks_vectorised(options_, kernel_, reference, *reference_columns_, camera,
                                                         measurement, s_star_dot, ws, G, A_t_b);
  } else {
    const detail::InvariantCorrection C =
        detail::InvariantStages::invariant_task(options_, reference, camera, measurement, fused, ws);
    if (fused) {
      detail::InvariantStages::weigh_and_sum_rows(
          C, options_.interaction == InteractionEstimate::kCurrent ? ws.q_ : ws.q_star_, measurement, s_star_dot, ws, G,
          A_t_b);
    } else {
      detail::InvariantStages::weigh_rows(continuous, measurement, s_star_dot, ws);
    }
  }
  // L_q of k weighted points has rank <= 2k - 5: six weighted points at least for the weights to act.
  diag.weights_effective = weights_effective(options_, 2 * diag.weighted_points - 5);

  // Stage 5, Eq. (9): the terms. W s*-dot, with feed-forward only.
  std::optional<Eigen::Ref<const Eigen::VectorXd>> f;
  if (s_star_dot) f.emplace(ws.f_);
  if (continuous) {
    detail::solve_continuous_terms(ws.A_, out.weights, ws.b_, f, options_.control.controlled_dof, ws.inverse_,
                                   ws.terms_, diag);
  } else {
    WeightedTaskInput in = detail::pseudo_inverse_input(ws.A_, ws.b_, f, options_, C_star_);
    if (fused) {
      detail::solve_weighted_task_terms_from_gram(in, G, A_t_b, ws.solver_, ws.terms_, diag);
    } else {
      solve_weighted_task_terms(in, ws.solver_, ws.terms_, diag);
    }
  }
}

void InvariantLaw::blend_terms(double beta, const Camera& camera, const FeatureMeasurement& measurement,
                               Workspace& ws) const {
  // 0 < beta < 1: the terms of v = beta v_invariant + (1 - beta) v_image_based (both linear in e, d
  // and the feed-forward), the diagnostics the invariant law's.
  image_based_terms(camera, measurement, ws);
  const TaskTerms& image = ws.image_based_.terms_;
  ws.terms_.e = beta * ws.terms_.e + (1.0 - beta) * image.e;
  ws.terms_.d = beta * ws.terms_.d + (1.0 - beta) * image.d;
  ws.terms_.v_ff = beta * ws.terms_.v_ff + (1.0 - beta) * image.v_ff;
  LawDiagnostics& diag = ws.output.diagnostics;
  diag.controlled_dof = std::max(diag.controlled_dof, ws.image_based_.output.diagnostics.controlled_dof);
  diag.mode = LawMode::kBlended;
}

void InvariantLaw::image_based_terms(const Camera& camera, const FeatureMeasurement& measurement,
                                     Workspace& ws) const {
  // s = m = K^-1 p, s* = m*, no feed-forward (this law's s*-dot is in q); the gain and the other
  // control options are applied once, by compute, to the terms blended or not.
  assert(image_based_);
  image_based_->solve_terms(camera, measurement, ws.image_based_, std::nullopt);
}

void InvariantLaw::reference_rate(const Eigen::Ref<const Eigen::VectorXd>& weights,
                                  const Eigen::Ref<const Eigen::VectorXd>& weights_rate, Workspace& ws,
                                  Eigen::Ref<Eigen::VectorXd> s_star_dot) const {
  const int n = size();
  if (weights.size() != n) throw InvalidInput("weights", std::to_string(n) + " weights", std::to_string(weights.size()));
  if (weights_rate.size() != n)
    throw InvalidInput("weights_rate", std::to_string(n) + " rates", std::to_string(weights_rate.size()));
  if (s_star_dot.size() != 3 * n)
    throw InvalidInput("s_star_dot", std::to_string(3 * n) + " rows", std::to_string(s_star_dot.size()));
  if (ws.q_star_.cols() != n) throw InvalidInput("workspace", "one made by this law's make_workspace", "another size");
  build_invariant_space(p_ref_, weights, ws.reference_space_);
  invariant_points(ws.reference_space_, p_ref_, weights, ws.q_star_);
  invariant_points_weight_rate(ws.reference_space_, p_ref_, ws.q_star_, weights, weights_rate, s_star_dot);
}

}  // namespace wvs

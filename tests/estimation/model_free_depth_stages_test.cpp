// Tests of analysis/estimation/src/model_free_depth_stages.hpp, each stage of ModelFreeDepthEstimator::estimate held
// to its own contract: the window keeps exactly the frames it should, the prediction grows the uncertainty and gates
// the depths, the triangulation recovers a known depth from exact rays and refuses a degenerate baseline, the fit's
// uncertainty is the Gauss-Newton one (derivatives against finite differences), the per-point verdict and the
// window's verdicts draw their lines where the options say, and the filter's update is the Kalman one.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <deque>
#include <limits>
#include <vector>

// Internal to wvs::estimation (not installed), reached from here by its path in the checkout.
#include "../../analysis/estimation/src/model_free_depth_stages.hpp"

BOOST_AUTO_TEST_SUITE(model_free_depth_stages_test)

namespace {

using wvs::Pose;
using wvs::detail::RayObservation;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A window frame reduced to what the window reads: its pose in w, and a name.
struct TaggedFrame {
  int id;
  Pose wMc;
};

TaggedFrame frame_at(int id, double x) {
  return {id, Pose::from_translation_rotation_vector(Eigen::Vector3d(x, 0.0, 0.0), Eigen::Vector3d::Zero())};
}

std::vector<int> ids(const std::deque<TaggedFrame>& window) {
  std::vector<int> out;
  for (const TaggedFrame& f : window) out.push_back(f.id);
  return out;
}

/// The exact observations of c_P (current frame) from frames j: a = jR_c m_c, b = jt_c, p = K (jMc c_P) / Z.
std::vector<RayObservation> observations_of(const Eigen::Vector3d& c_P, const std::vector<Pose>& jMc,
                                            const wvs::Intrinsics& K) {
  const Eigen::Vector3d m_c = c_P / c_P.z();
  std::vector<RayObservation> out;
  for (const Pose& pose : jMc) {
    const Eigen::Vector3d j_P = pose * c_P;
    out.push_back({pose.R * m_c, pose.t, K.pixel(Eigen::Vector2d(j_P.x() / j_P.z(), j_P.y() / j_P.z())), &K});
  }
  return out;
}

/// Three frames around the current one: 1 to 3 cm of baseline, a few degrees of rotation.
std::vector<Pose> three_frames() {
  return {
      Pose::from_translation_rotation_vector(Eigen::Vector3d(0.03, -0.01, 0.005), Eigen::Vector3d(0.01, 0.05, -0.02)),
      Pose::from_translation_rotation_vector(Eigen::Vector3d(-0.02, 0.01, 0.0), Eigen::Vector3d(-0.02, -0.03, 0.01)),
      Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.015, -0.01), Eigen::Vector3d(0.03, 0.0, 0.02))};
}

/// The reprojection errors of the observations at inverse depth rho (pixels, stacked).
Eigen::VectorXd residuals_at(const std::vector<RayObservation>& observations, double rho) {
  Eigen::VectorXd r(2 * static_cast<Eigen::Index>(observations.size()));
  for (std::size_t j = 0; j < observations.size(); ++j) {
    const RayObservation& o = observations[j];
    const Eigen::Vector3d P = o.a + rho * o.b;
    r.segment<2>(2 * static_cast<Eigen::Index>(j)) = o.K->pixel(Eigen::Vector2d(P.x() / P.z(), P.y() / P.z())) - o.p;
  }
  return r;
}

wvs::ModelFreeDepthResult sized_result(int n) {
  wvs::ModelFreeDepthResult result;
  result.depths = Eigen::VectorXd::Zero(n);
  result.has_depth = wvs::MeasuredMask::Constant(n, false);
  return result;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(window)

BOOST_AUTO_TEST_CASE(without_keyframes_the_window_keeps_the_last_k_frames) {
  std::deque<TaggedFrame> window;
  for (int id = 0; id < 7; ++id) wvs::detail::push_to_window(window, frame_at(id, 0.01 * id), 3, 0.0);
  BOOST_TEST(ids(window) == (std::vector<int>{4, 5, 6}), boost::test_tools::per_element());
}

BOOST_AUTO_TEST_CASE(a_frame_too_close_to_the_one_before_it_is_replaced_by_the_next) {
  // Frames at x = 0, 2, 2.5, 3.5, 6 cm with keyframes 1 cm apart: frame 2 is 0.5 cm from frame 1 and
  // gives way to frame 3 (1.5 cm from frame 1, kept), and k = 3 drops frame 0.
  const double x[] = {0.0, 0.02, 0.025, 0.035, 0.06};
  std::deque<TaggedFrame> window;
  for (int id = 0; id < 5; ++id) wvs::detail::push_to_window(window, frame_at(id, x[id]), 3, 0.01);
  BOOST_TEST(ids(window) == (std::vector<int>{1, 3, 4}), boost::test_tools::per_element());
  // Negative control: without keyframes the same frames leave the last three.
  std::deque<TaggedFrame> every;
  for (int id = 0; id < 5; ++id) wvs::detail::push_to_window(every, frame_at(id, x[id]), 3, 0.0);
  BOOST_TEST(ids(every) == (std::vector<int>{2, 3, 4}), boost::test_tools::per_element());
}

BOOST_AUTO_TEST_CASE(the_newest_frame_is_kept_however_close_it_is) {
  // Standing still: each new frame replaces the one before it, never the first keyframe.
  std::deque<TaggedFrame> window;
  for (int id = 0; id < 5; ++id) wvs::detail::push_to_window(window, frame_at(id, 0.0), 4, 0.01);
  BOOST_TEST(ids(window) == (std::vector<int>{0, 4}), boost::test_tools::per_element());
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(prediction)

BOOST_AUTO_TEST_CASE(the_prediction_grows_the_uncertainty_and_keeps_the_depths_in_range) {
  wvs::ModelFreeDepthOptions options;
  options.process_noise = 0.04;
  Eigen::Matrix3Xd w_P(3, 3);
  w_P.col(0) << 0.1, 0.2, 1.0;     // Z = 1.5 in c
  w_P.col(1) << 0.0, 0.0, 2000.0;  // beyond max_depth = 1000 m
  w_P.col(2) << 0.0, 0.0, 1.0;     // not remembered
  wvs::MeasuredMask valid(3);
  valid << true, true, false;
  Eigen::VectorXd u(3);
  u << 0.03, 0.04, 0.07;
  const Pose cMw = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.0, 0.5), Eigen::Vector3d::Zero());
  const auto previous = wvs::detail::predict_previous_depths(cMw, w_P, valid, u, options);
  BOOST_TEST(previous.has(0));
  BOOST_TEST(!previous.has(1));
  BOOST_TEST(!previous.has(2));
  // 2 eps: R is the identity up to its rounding, and 1.0 + 0.5 is exact.
  BOOST_TEST(previous.Z(0) == 1.5, boost::test_tools::tolerance(2 * std::numeric_limits<double>::epsilon()));
  BOOST_TEST(previous.Z(1) == 0.0);
  BOOST_TEST(previous.Z(2) == 0.0);
  // u^2 <- u^2 + q^2: hypot(0.03, 0.04) = 0.05 and hypot(0.04, 0.04) = 0.04 sqrt(2), to a few eps
  // (hypot is accurate to 1 ulp; 0.03, 0.04 are not exact in binary).
  BOOST_TEST(u(0) == 0.05, boost::test_tools::tolerance(4 * std::numeric_limits<double>::epsilon()));
  BOOST_TEST(u(1) == 0.04 * std::sqrt(2.0), boost::test_tools::tolerance(4 * std::numeric_limits<double>::epsilon()));
  BOOST_TEST(u(2) == 0.07);  // not remembered: not predicted
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(triangulation)

BOOST_AUTO_TEST_CASE(the_triangulation_recovers_a_known_depth_from_exact_rays) {
  const wvs::Intrinsics K{500.0, 500.0, 0.0, 250.0, 250.0};
  for (const double Z : {0.3, 0.8, 2.5}) {
    const Eigen::Vector3d c_P(0.1 * Z, -0.05 * Z, Z);
    const auto rho = wvs::detail::linear_inverse_depth(observations_of(c_P, three_frames(), K));
    BOOST_TEST_REQUIRE(rho.has_value());
    // 1e-12 relative: exact rays, so only the rounding of pixels and rotations (~1e-16), amplified
    // by at most Z / baseline ~ 250 for 2.5 m seen over 1 cm.
    BOOST_TEST(*rho == 1.0 / Z, boost::test_tools::tolerance(1e-12));
  }
}

BOOST_AUTO_TEST_CASE(the_triangulation_refuses_a_degenerate_baseline) {
  const wvs::Intrinsics K{500.0, 500.0, 0.0, 250.0, 250.0};
  const Eigen::Vector3d c_P(0.05, -0.02, 0.7);
  const Eigen::Vector3d turn(0.02, -0.04, 0.01);
  // Pure rotation: b = 0.
  const Pose rotation = Pose::from_translation_rotation_vector(Eigen::Vector3d::Zero(), turn);
  BOOST_TEST(!wvs::detail::linear_inverse_depth(observations_of(c_P, {rotation}, K)).has_value());
  // A translation along the point's own ray, m_j x b = 0: on the optical axis, where it is exact in
  // binary too (off the axis rounding leaves |m_j x b| ~ 1e-17 and the estimator's parallax gate,
  // not this stage, refuses the point).
  const Pose along = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.0, -0.05), Eigen::Vector3d::Zero());
  BOOST_TEST(
      !wvs::detail::linear_inverse_depth(observations_of(Eigen::Vector3d(0.0, 0.0, 0.7), {along}, K)).has_value());
  BOOST_TEST(!wvs::detail::linear_inverse_depth({}).has_value());  // no other observation
  // Negative control: the same rotation with 1 cm of sideways baseline has a depth.
  const Pose moved = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.01, 0.0, 0.0), turn);
  const auto rho = wvs::detail::linear_inverse_depth(observations_of(c_P, {moved}, K));
  BOOST_TEST_REQUIRE(rho.has_value());
  BOOST_TEST(*rho == 1.0 / 0.7, boost::test_tools::tolerance(1e-12));  // as above
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(fit)

BOOST_AUTO_TEST_CASE(the_uncertainty_is_the_gauss_newton_one_with_finite_difference_derivatives) {
  wvs::ModelFreeDepthOptions options;
  options.pixel_noise_px = 0.7;
  wvs::Intrinsics K{500.0, 500.0, 0.0, 250.0, 250.0};
  K.skew = 3.0;  // so that the skew term of dr/drho is exercised
  const Eigen::Vector3d c_P(0.08, 0.03, 0.9);
  const auto observations = observations_of(c_P, three_frames(), K);
  const double rho = 1.0 / c_P.z();
  Eigen::Matrix2Xd r(2, 3);
  const auto fit = wvs::detail::fit_point(observations, rho, options, r);
  // Exact observations at the true rho: rounding only (pixels of ~250, eps ~ 1e-16 relative).
  BOOST_TEST(fit.rms_px < 1e-9, fit.rms_px);
  BOOST_TEST(r.cwiseAbs().maxCoeff() < 1e-9, r);
  // I_j = |dr_j/drho|^2 by central differences, step cbrt(eps) rho.
  const double h = std::cbrt(std::numeric_limits<double>::epsilon()) * rho;
  const Eigen::VectorXd dr = (residuals_at(observations, rho + h) - residuals_at(observations, rho - h)) / (2.0 * h);
  double information = 0.0;
  double best = 0.0;
  for (int j = 0; j < 3; ++j) {
    const double info_j = dr.segment<2>(2 * j).squaredNorm();
    information += info_j;
    best = std::max(best, info_j);
  }
  const double expected = options.pixel_noise_px * std::sqrt(1.0 / information + 1.0 / best) / rho;
  // 1e-7 relative: central differences at h = cbrt(eps) rho err by ~eps^(2/3) ~ 4e-11 relative,
  // times the ratio of the third derivative to the first (r is a ratio of affine functions of rho).
  BOOST_TEST(fit.relative_uncertainty == expected, boost::test_tools::tolerance(1e-7));
  BOOST_TEST(fit.relative_uncertainty > 0.0);
}

BOOST_AUTO_TEST_CASE(an_outlier_observation_adds_no_information_and_spoils_the_points_rms) {
  const wvs::ModelFreeDepthOptions options;  // inlier_threshold_px = 6
  const wvs::Intrinsics K{500.0, 500.0, 0.0, 250.0, 250.0};
  const Eigen::Vector3d c_P(-0.04, 0.06, 0.6);
  auto observations = observations_of(c_P, three_frames(), K);
  const double rho = 1.0 / c_P.z();
  Eigen::Matrix2Xd r2(2, 2);
  const auto first_two = wvs::detail::fit_point(std::span(observations).first(2), rho, options, r2);
  Eigen::Matrix2Xd r3(2, 3);
  const auto clean = wvs::detail::fit_point(observations, rho, options, r3);
  BOOST_TEST(clean.relative_uncertainty < first_two.relative_uncertainty);  // negative control: it counts when inlier
  observations[2].p += Eigen::Vector2d(8.0, 0.0);                           // 8 px > 6 px
  const auto with_outlier = wvs::detail::fit_point(observations, rho, options, r3);
  // The same sums in the same order without the outlier's information: equal to the last bit.
  BOOST_TEST(with_outlier.relative_uncertainty == first_two.relative_uncertainty);
  // sqrt(64 / 6) px: the outlier's 8 px over 3 observations of 2 coordinates (the others exact, 1e-9 as above).
  BOOST_TEST(with_outlier.rms_px == std::sqrt(64.0 / 6.0), boost::test_tools::tolerance(1e-9));
  BOOST_TEST(r3(0, 2) == -8.0, boost::test_tools::tolerance(1e-9));
}

BOOST_AUTO_TEST_CASE(a_frame_that_sees_the_point_behind_it_makes_its_rms_infinite) {
  const wvs::ModelFreeDepthOptions options;
  const wvs::Intrinsics K{500.0, 500.0, 0.0, 250.0, 250.0};
  // Frame 1 sits 1 m in front of the current camera, beyond the point at 0.6 m, looking the same way.
  const Pose beyond = Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.0, -1.0), Eigen::Vector3d::Zero());
  const Eigen::Vector3d c_P(0.02, 0.01, 0.6);
  auto observations = observations_of(c_P, {three_frames()[0]}, K);
  observations.push_back({c_P / c_P.z(), beyond.t, Eigen::Vector2d(250.0, 250.0), &K});
  Eigen::Matrix2Xd r(2, 2);
  const auto fit = wvs::detail::fit_point(observations, 1.0 / c_P.z(), options, r);
  BOOST_TEST(std::isinf(fit.rms_px));
  BOOST_TEST(std::isinf(r(0, 1)));
  BOOST_TEST(std::isfinite(fit.relative_uncertainty));  // the frame in front still informs rho
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(point_verdict)

BOOST_AUTO_TEST_CASE(each_check_draws_its_line_where_the_options_say_in_order) {
  using wvs::detail::PointVerdict;
  wvs::ModelFreeDepthOptions options;
  options.min_depth = 0.1;
  options.max_depth = 10.0;
  options.inlier_threshold_px = 6.0;
  options.max_relative_uncertainty = 0.25;
  auto judge = [&](double rho, double rms, double u) { return wvs::detail::judge_point(rho, {rms, u}, options); };
  BOOST_TEST((judge(1.0, 1.0, 0.1) == PointVerdict::kEstimated));
  BOOST_TEST((judge(0.0, 0.0, kInf) == PointVerdict::kNotEstimable));
  BOOST_TEST((judge(0.09, 1.0, 0.1) == PointVerdict::kOutOfRange));  // Z = 11 m > max_depth
  BOOST_TEST((judge(10.5, 1.0, 0.1) == PointVerdict::kOutOfRange));  // Z = 9.5 cm < min_depth
  BOOST_TEST((judge(-1.0, 1.0, 0.1) == PointVerdict::kOutOfRange));  // behind the camera
  BOOST_TEST((judge(1.0, 6.0, 0.1) == PointVerdict::kEstimated));    // at the threshold: an inlier
  BOOST_TEST((judge(1.0, 6.01, 0.1) == PointVerdict::kOutlier));
  BOOST_TEST((judge(1.0, kInf, 0.1) == PointVerdict::kOutlier));
  BOOST_TEST((judge(1.0, std::nan(""), 0.1) == PointVerdict::kOutlier));
  BOOST_TEST((judge(1.0, 1.0, 0.25) == PointVerdict::kEstimated));  // at the bound: estimated
  BOOST_TEST((judge(1.0, 1.0, 0.26) == PointVerdict::kUncertain));
  BOOST_TEST((judge(1.0, 1.0, kInf) == PointVerdict::kUncertain));
  // The first failed check names it: out of range before an outlier before an uncertain one.
  BOOST_TEST((judge(-1.0, kInf, kInf) == PointVerdict::kOutOfRange));
  BOOST_TEST((judge(1.0, kInf, kInf) == PointVerdict::kOutlier));
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(filter)

BOOST_AUTO_TEST_CASE(equal_variances_average_the_inverse_depths_and_halve_the_variance) {
  // rho_p = 1 / 0.5 = 2 with sigma_p = 0.1 * 2 = 0.2; rho = 2.2 with sigma = 0.2: K = 1/2.
  const auto fused = wvs::detail::fuse_inverse_depth(0.5, 0.1, 2.2, 0.2 / 2.2);
  // 1e-14 relative: a handful of roundings of inputs that are not exact in binary.
  BOOST_TEST(fused.rho == 2.1, boost::test_tools::tolerance(1e-14));
  BOOST_TEST(fused.relative_uncertainty * fused.rho == 0.2 / std::sqrt(2.0), boost::test_tools::tolerance(1e-14));
}

BOOST_AUTO_TEST_CASE(the_update_moves_towards_the_more_certain_of_the_two) {
  // rho_p = 2 with sigma 0.02 (1 %), measurements of rho = 3 with 10 % and with 0.1 %.
  const auto vague = wvs::detail::fuse_inverse_depth(0.5, 0.01, 3.0, 0.1);
  const auto sharp = wvs::detail::fuse_inverse_depth(0.5, 0.01, 3.0, 0.001);
  // K = P_p / (P_p + P_i): 4e-4 / (4e-4 + 0.09) for the vague one, 4e-4 / (4e-4 + 9e-6) for the sharp one.
  const double K_vague = 4e-4 / (4e-4 + 0.09);
  const double K_sharp = 4e-4 / (4e-4 + 9e-6);
  BOOST_TEST(vague.rho == 2.0 + K_vague, boost::test_tools::tolerance(1e-12));  // as above, with more terms
  BOOST_TEST(sharp.rho == 2.0 + K_sharp, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(vague.rho < 2.01);  // barely moved
  BOOST_TEST(sharp.rho > 2.97);  // nearly the measurement
  // The fused sigma is below both.
  BOOST_TEST(vague.relative_uncertainty * vague.rho < 0.02);
  BOOST_TEST(sharp.relative_uncertainty * sharp.rho < 0.003);
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(verdict)

BOOST_AUTO_TEST_CASE(a_window_with_enough_depths_converges_and_notes_what_it_dropped) {
  wvs::ModelFreeDepthOptions options;  // min_points = 3, max_rms_px = 5
  auto result = sized_result(6);
  result.depths.setConstant(0.7);
  result.points_used = 2;
  result.inlier_rms_px = 5.0;  // at max_rms_px: accepted
  wvs::detail::PointCounts counts;
  counts.measured = 6;
  counts.behind = 1;
  counts.outliers = 2;
  counts.kept = 1;
  BOOST_TEST(wvs::detail::window_verdict(counts, options, result));
  BOOST_TEST((result.status == wvs::DepthStatus::kConverged), result.brief());
  BOOST_TEST(
      result.reason ==
      "1 points behind the camera dropped; 2 points whose current pixel is an outlier dropped; 1 points kept their "
      "previous depth");
  BOOST_TEST(result.depths(0) == 0.7);  // untouched
  // Every depth kept: usable, but kKeptPrevious.
  result.points_used = 0;
  counts.kept = 3;
  BOOST_TEST(wvs::detail::window_verdict(counts, options, result));
  BOOST_TEST((result.status == wvs::DepthStatus::kKeptPrevious), result.brief());
}

BOOST_AUTO_TEST_CASE(too_few_depths_are_named_for_why_and_clear_the_depths) {
  const wvs::ModelFreeDepthOptions options;  // min_points = 3
  wvs::detail::PointCounts counts;
  counts.measured = 5;
  auto verdict = [&](int used, int kept, int behind) {
    auto result = sized_result(5);
    result.depths.setConstant(0.7);
    result.has_depth.setConstant(true);
    result.points_used = used;
    counts.kept = kept;
    counts.behind = behind;
    const bool usable = wvs::detail::window_verdict(counts, options, result);
    BOOST_TEST(usable == result.usable());
    if (!usable) BOOST_TEST(((result.depths.array() == 0.0).all() && !result.has_depth.any()));
    return result.status;
  };
  BOOST_TEST((verdict(2, 0, 1) == wvs::DepthStatus::kPointBehindCamera));
  BOOST_TEST((verdict(0, 0, 0) == wvs::DepthStatus::kNoParallax));
  BOOST_TEST((verdict(0, 2, 0) == wvs::DepthStatus::kNoParallax));  // kept some, estimated none
  BOOST_TEST((verdict(1, 1, 0) == wvs::DepthStatus::kTooFewPoints));
  BOOST_TEST((verdict(2, 1, 0) == wvs::DepthStatus::kConverged));  // negative control: 3 = min_points
  // Fewer points measured than min_points: all of them are enough.
  counts.measured = 2;
  BOOST_TEST((verdict(2, 0, 0) == wvs::DepthStatus::kConverged));
  BOOST_TEST((verdict(1, 0, 0) == wvs::DepthStatus::kTooFewPoints));
}

BOOST_AUTO_TEST_CASE(an_inlier_rms_above_max_rms_px_is_not_usable) {
  wvs::ModelFreeDepthOptions options;
  options.max_rms_px = 2.0;
  auto result = sized_result(4);
  result.points_used = 4;
  result.inlier_rms_px = 2.01;
  wvs::detail::PointCounts counts;
  counts.measured = 4;
  BOOST_TEST(!wvs::detail::window_verdict(counts, options, result));
  BOOST_TEST((result.status == wvs::DepthStatus::kResidualTooLarge), result.brief());
  BOOST_TEST(result.reason.find("max_rms_px = 2") != std::string::npos, result.reason);
}

BOOST_AUTO_TEST_CASE(without_a_baseline_the_measured_points_keep_their_previous_depths) {
  wvs::ModelFreeDepthOptions options;  // min_points = 3
  wvs::detail::PreviousDepths previous{Eigen::VectorXd(5), wvs::MeasuredMask(5)};
  previous.Z << 0.5, 0.6, 0.0, 0.8, 0.9;
  previous.has << true, true, false, true, true;
  wvs::MeasuredMask measured(5);
  measured << true, true, true, true, false;  // point 4 has a previous depth but is not measured
  auto result = sized_result(5);
  result.baseline = 2e-5;
  wvs::detail::verdict_without_baseline(3, measured, previous, options, result);
  BOOST_TEST((result.status == wvs::DepthStatus::kKeptPrevious), result.brief());
  BOOST_TEST(result.kept_previous);
  BOOST_TEST(result.reason.find("no translation") != std::string::npos, result.reason);
  BOOST_TEST(result.reason.find("kept the previous depths of 3 points") != std::string::npos, result.reason);
  const Eigen::VectorXd expected = (Eigen::VectorXd(5) << 0.5, 0.6, 0.0, 0.8, 0.0).finished();
  BOOST_TEST(result.depths == expected, result.depths.transpose());
  BOOST_TEST(!result.has_depth(2));
  BOOST_TEST(!result.has_depth(4));
  // Two kept of three measured (point 2 has none), min_points = 3: not enough, and nothing is handed on.
  measured(3) = false;
  measured(2) = true;
  auto too_few = sized_result(5);
  wvs::detail::verdict_without_baseline(1, measured, previous, options, too_few);
  BOOST_TEST((too_few.status == wvs::DepthStatus::kNoParallax), too_few.brief());
  BOOST_TEST(too_few.reason.find("one frame; kept the previous depths of 2 points") != std::string::npos,
             too_few.reason);
  BOOST_TEST(!too_few.has_depth.any());
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE_END()  // model_free_depth_stages_test

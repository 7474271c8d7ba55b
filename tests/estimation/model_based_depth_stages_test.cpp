// Tests of analysis/estimation/src/model_based_depth_stages.hpp, the stages of ModelBasedDepthEstimator::run that have
// a contract of their own: the robust scale makes a residual's squared norm the loss, the residual verdict draws its
// lines at max_outlier_fraction, 4 inliers and max_rms_px, and every point's depth follows from the pose, never
// negative.
#include <boost/test/unit_test.hpp>
#include <cmath>
#include <limits>
#include <string>

// Internal to wvs::estimation (not installed), reached from here by its path in the checkout.
#include "../../analysis/estimation/src/model_based_depth_stages.hpp"

BOOST_AUTO_TEST_SUITE(model_based_depth_stages_test)

using wvs::DepthStatus;
using wvs::RobustLoss;

namespace {

wvs::ModelBasedDepthResult sized_result(int n) {
  wvs::ModelBasedDepthResult result;
  result.depths = Eigen::VectorXd::Constant(n, 0.7);
  result.has_depth = wvs::MeasuredMask::Constant(n, true);
  return result;
}

wvs::ResidualStats stats_of(int inliers, int outliers, double inlier_rms) {
  wvs::ResidualStats stats;
  stats.inliers = inliers;
  stats.outliers = outliers;
  stats.inlier_rms = inlier_rms;
  stats.rms = 2.0 * inlier_rms;
  return stats;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_robust_scale_makes_the_squared_residual_the_loss) {
  const double a = 2.0;
  for (const double s : {1e-3, 0.5, 3.9, 4.0, 4.1, 25.0, 900.0, 1e6}) {
    const double cauchy = wvs::detail::robust_scale(RobustLoss::kCauchy, a, s);
    const double huber = wvs::detail::robust_scale(RobustLoss::kHuber, a, s);
    BOOST_TEST_INFO("s = " << s);
    // 1e-14 relative: a square root and a square of a few correctly rounded operations.
    BOOST_TEST(cauchy * cauchy * s == a * a * std::log1p(s / (a * a)), boost::test_tools::tolerance(1e-14));
    const double huber_rho = s <= a * a ? s : 2.0 * a * std::sqrt(s) - a * a;
    BOOST_TEST(huber * huber * s == huber_rho, boost::test_tools::tolerance(1e-14));
    BOOST_TEST(wvs::detail::robust_scale(RobustLoss::kNone, a, s) == 1.0);
  }
  // Cauchy's series below s = 1e-12 a^2 meets the closed form: 1 - s / (4 a^2) against
  // sqrt(a^2 log1p(s / a^2) / s), both 1 - 1e-12 / 4 there, to the rounding of the closed form (1e-15).
  const double s0 = 1e-12 * a * a;
  const double below = wvs::detail::robust_scale(RobustLoss::kCauchy, a, std::nextafter(s0, 0.0));
  const double above = wvs::detail::robust_scale(RobustLoss::kCauchy, a, s0);
  BOOST_TEST(below == above, boost::test_tools::tolerance(1e-15));
  BOOST_TEST(below < 1.0);  // the series' first-order term is there
}

BOOST_AUTO_TEST_CASE(the_residual_verdict_refuses_too_many_outliers_and_too_large_a_residual) {
  const wvs::ModelBasedDepthOptions options;  // max_outlier_fraction = 0.34, max_rms_px = 5
  auto verdict = [&](int inliers, int outliers, double inlier_rms) {
    auto result = sized_result(9);
    const bool usable =
        wvs::detail::residual_verdict(stats_of(inliers, outliers, inlier_rms), inliers + outliers, options, result);
    BOOST_TEST(result.outliers == outliers);
    BOOST_TEST(result.inlier_rms_px == inlier_rms);
    BOOST_TEST(result.rms_px == 2.0 * inlier_rms);
    if (!usable) BOOST_TEST(!result.has_depth.any());  // fail() leaves no depth behind
    return usable ? DepthStatus::kConverged : result.status;
  };
  BOOST_TEST((verdict(6, 3, 1.0) == DepthStatus::kConverged));  // 3 <= 0.34 * 9 = 3.06
  BOOST_TEST((verdict(5, 4, 1.0) == DepthStatus::kTooManyOutliers));
  BOOST_TEST((verdict(3, 0, 1.0) == DepthStatus::kTooManyOutliers));  // no outlier, but 3 inliers cannot fix a pose
  BOOST_TEST((verdict(4, 0, 1.0) == DepthStatus::kConverged));
  BOOST_TEST((verdict(9, 0, 5.0) == DepthStatus::kConverged));  // at max_rms_px
  BOOST_TEST((verdict(9, 0, 5.01) == DepthStatus::kResidualTooLarge));
  BOOST_TEST((verdict(5, 4, 9.0) == DepthStatus::kTooManyOutliers));  // outliers are checked first
  auto result = sized_result(9);
  wvs::detail::residual_verdict(stats_of(5, 4, 1.0), 9, options, result);
  BOOST_TEST(result.reason.find("only 5 of 9 points fit within 6 px") != std::string::npos, result.reason);
}

BOOST_AUTO_TEST_CASE(every_depth_follows_from_the_pose_and_none_is_negative) {
  const wvs::Pose cMo =
      wvs::Pose::from_translation_rotation_vector(Eigen::Vector3d(0.0, 0.0, 0.5), Eigen::Vector3d::Zero());
  Eigen::Matrix3Xd o_P(3, 4);
  o_P << 0.1, 0.0, 0.0, 0.2,                  //
      0.0, 0.1, 0.0, -0.1,                    //
      0.3, -0.7, -0.4995, -0.5;               // Z = 0.8, -0.2 (behind), 5e-4 (< min_depth), 0
  const wvs::ModelBasedDepthOptions options;  // min_depth = 1e-3
  auto result = sized_result(4);
  wvs::detail::depths_from_pose(cMo, o_P, options.min_depth, result);
  BOOST_TEST(result.has_depth(0));
  BOOST_TEST(result.depths(0) == 0.8, boost::test_tools::tolerance(1e-15));  // 0.3 + 0.5, one rounding
  for (int i = 1; i < 4; ++i) {
    BOOST_TEST_INFO("point " << i << ", Z = " << (cMo * o_P.col(i)).z());
    BOOST_TEST(!result.has_depth(i));
    BOOST_TEST(result.depths(i) == 0.0);
  }
}

BOOST_AUTO_TEST_SUITE_END()  // model_based_depth_stages_test
